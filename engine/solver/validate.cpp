/// @file validate.cpp
/// The solver's checks of its settings and of the model it is given, before any cycle.

#include "engine/solver/solver_impl.hpp"

#include <cmath>
#include "engine/core/diagnostics.hpp"

namespace gbm::solver {

using namespace detail;

void Solver::Impl::validate() const {
  std::vector<Diagnostic> d;
  auto check = [&d](bool ok, const std::string& key, double value, const std::string& unit,
                    const std::string& range, const std::string& message) {
    if (!ok) d.push_back(Diagnostic{"", 0, 0, key, number(value), unit, range, message});
  };
  const auto& g = m.material.grain;
  const auto& c = m.material.contact;
  const double deg = 180.0 / std::numbers::pi;
  check(g.young > 0 && std::isfinite(g.young), "material.grain.young", g.young, "pressure (Pa)",
        "> 0", "the grain Young's modulus must be positive");
  check(g.poisson > -1.0 && g.poisson < 0.5, "material.grain.poisson", g.poisson, "dimensionless",
        "> -1 and < 0.5", "Poisson's ratio must lie in (-1, 0.5)");
  check(g.density > 0 && std::isfinite(g.density), "material.grain.density", g.density,
        "density (kg/m3)", "> 0", "the grain density must be positive");
  check(c.normal_stiffness > 0 && std::isfinite(c.normal_stiffness),
        "material.contact.normal_stiffness", c.normal_stiffness, "stiffness per area (Pa/m)", "> 0",
        "the normal stiffness must be positive");
  check(c.shear_stiffness > 0 && std::isfinite(c.shear_stiffness),
        "material.contact.shear_stiffness", c.shear_stiffness, "stiffness per area (Pa/m)", "> 0",
        "the shear stiffness must be positive");
  check(c.tensile_strength >= 0, "material.contact.tensile_strength", c.tensile_strength,
        "pressure (Pa)", ">= 0", "the tensile strength must not be negative");
  check(c.cohesion >= 0, "material.contact.cohesion", c.cohesion, "pressure (Pa)", ">= 0",
        "the cohesion must not be negative");
  check(c.friction >= 0 && c.friction < std::numbers::pi / 2, "material.contact.friction",
        c.friction * deg, "deg", ">= 0 and < 90 deg", "the friction angle must lie in [0, 90) deg");
  check(c.residual_friction >= 0 && c.residual_friction < std::numbers::pi / 2,
        "material.contact.residual_friction", c.residual_friction * deg, "deg", ">= 0 and < 90 deg",
        "the residual friction angle must lie in [0, 90) deg");
  check(settings.damping >= 0 && settings.damping < 1, "solver.damping", settings.damping,
        "dimensionless", ">= 0 and < 1", "local damping must lie in [0, 1)");
  // Undamped, a quasi-static model never settles (docs/limits.md: at 0 the ratio stays at 0.02;
  // at 0.02 it falls below 1e-3 within 3,000 cycles).
  check(settings.mode != Mode::quasi_static || settings.damping >= min_quasi_static_damping,
        "solver.damping", settings.damping, "dimensionless", ">= 0.01 and < 1 in quasi-static mode",
        "without damping a quasi-static model never settles; use mode = \"dynamic\" for an "
        "undamped model");
  check(settings.safety > 0 && settings.safety <= 1, "solver.safety", settings.safety,
        "dimensionless", "> 0 and <= 1", "the time-step safety factor must lie in (0, 1]");
  // Quasi-static masses give omega_max dt = 4 safety at most; central differences need <= 2
  // (docs/limits.md: the default specimen runs away at 0.8 by cycle 15, the small one at 0.6).
  check(settings.mode != Mode::quasi_static || settings.safety <= max_quasi_static_safety,
        "solver.safety", settings.safety, "dimensionless", "> 0 and <= 0.5 in quasi-static mode",
        "above 0.5 the scaled masses allow omega dt > 2 and the cycle runs away");
  check(settings.runaway_fraction > 0 && std::isfinite(settings.runaway_fraction),
        "solver.runaway_fraction", settings.runaway_fraction, "dimensionless", "> 0",
        "the runaway limit must be a positive fraction of the median zone edge");
  check(settings.gravity.allFinite(), "solver.gravity", settings.gravity.norm(),
        "acceleration (m/s2)", "finite", "gravity must be finite");
  check(settings.threads >= 0, "solver.threads", settings.threads, "", ">= 0",
        "the thread count must not be negative");
  if (settings.contact_search) {
    check(settings.skin > 0 && std::isfinite(settings.skin), "solver.skin", settings.skin,
          "length (m)", "> 0", "contact search needs a positive skin distance");
    check(settings.contact_gap >= 0 && settings.contact_gap <= 2 * settings.skin,
          "solver.contact_gap", settings.contact_gap, "length (m)", ">= 0 and <= 2 skin",
          "the detection gap must lie in [0, 2 skin]");
  }
  for (const auto& bc : conditions) {
    check(bc.component >= 0 && bc.component <= 2, "boundary.component", bc.component, "",
          "0, 1 or 2", "a boundary condition acts on x (0), y (1) or z (2)");
    check(std::isfinite(bc.velocity), "boundary.velocity", bc.velocity, "velocity (m/s)", "finite",
          "a prescribed velocity must be finite");
  }
  if (!m.consistent()) {
    d.push_back(Diagnostic{"", 0, 0, "model", "", "", "", "the model's stores are inconsistent"});
  }
  if (!d.empty()) throw InputError(std::move(d));
}

}  // namespace gbm::solver
