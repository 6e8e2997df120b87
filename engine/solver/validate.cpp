/// @file validate.cpp
/// The solver's checks of its settings and of the model it is given, before any cycle.

#include "engine/solver/solver_impl.hpp"

#include <cmath>
#include "engine/core/diagnostics.hpp"

namespace gbm::solver {

using namespace detail;

void detail::check_damping(std::vector<Diagnostic>& d, const Settings& settings) {
  gbm::check(d, bounds::damping, settings.damping);
  // Undamped, a quasi-static model never settles (docs/limits.md: at 0 the ratio stays at 0.02;
  // at 0.02 it falls below 1e-3 within 3,000 cycles).
  if (settings.mode == Mode::quasi_static && !damping_settles(settings.damping))
    d.push_back(Diagnostic{"", 0, 0, "solver.damping", number(settings.damping), "dimensionless",
                           quasi_static_damping_range, quasi_static_damping_message});
}

void Solver::Impl::validate() const {
  std::vector<Diagnostic> d;
  auto check = [&d](bool ok, const std::string& key, double value, const std::string& unit,
                    const std::string& range, const std::string& message) {
    if (!ok) d.push_back(Diagnostic{"", 0, 0, key, number(value), unit, range, message});
  };
  const auto& g = m.material.grain;
  const auto& c = m.material.contact;
  // The material's ranges, as the scene reader checks them (engine/model/material.hpp).
  namespace mb = model::bounds;
  gbm::check(d, mb::grain_young, g.young);
  gbm::check(d, mb::grain_poisson, g.poisson);
  gbm::check(d, mb::grain_density, g.density);
  gbm::check(d, mb::normal_stiffness, c.normal_stiffness);
  gbm::check(d, mb::shear_stiffness, c.shear_stiffness);
  gbm::check(d, mb::tensile_strength, c.tensile_strength);
  gbm::check(d, mb::cohesion, c.cohesion);
  gbm::check(d, mb::friction, c.friction);
  gbm::check(d, mb::residual_friction, c.residual_friction);
  gbm::check(d, mb::strength_scatter, c.strength_scatter);
  // A mineral specimen's minerals and interfaces, under the [minerals] keys of the scene.
  const model::Minerals& minerals = m.material.minerals;
  for (std::size_t k = 0; k < minerals.list.size(); ++k) {
    const model::Mineral& x = minerals.list[k];
    const std::string key = "minerals.mineral[" + std::to_string(k) + "].";
    gbm::check(d, mb::mineral_fraction, x.fraction, key + "fraction");
    gbm::check(d, mb::grain_young, x.grain.young, key + "young");
    gbm::check(d, mb::grain_poisson, x.grain.poisson, key + "poisson");
    gbm::check(d, mb::grain_density, x.grain.density, key + "density");
  }
  const std::size_t n = minerals.list.size();
  check(n <= model::max_minerals && (n == 0 || minerals.interfaces.size() == n * (n + 1) / 2),
        "minerals", static_cast<double>(n), "", "at most 16 minerals, with every pair's interface",
        "the minerals' table of interfaces is incomplete");
  for (std::size_t k = 0; k < minerals.interfaces.size(); ++k) {
    const model::Interface& f = minerals.interfaces[k];
    const std::string key = "minerals.interface[" + std::to_string(k) + "].";
    gbm::check(d, mb::normal_stiffness, f.normal_stiffness, key + "normal_stiffness");
    gbm::check(d, mb::shear_stiffness, f.shear_stiffness, key + "shear_stiffness");
    gbm::check(d, mb::tensile_strength, f.tensile_strength, key + "tensile_strength");
    gbm::check(d, mb::cohesion, f.cohesion, key + "cohesion");
    gbm::check(d, mb::friction, f.friction, key + "friction");
    gbm::check(d, mb::residual_friction, f.residual_friction, key + "residual_friction");
  }
  namespace sb = bounds;
  check_damping(d, settings);
  gbm::check(d, sb::safety, settings.safety);
  // Quasi-static masses give omega_max dt = 4 safety at most; central differences need <= 2
  // (docs/limits.md: the default specimen runs away at 0.8 by cycle 15, the small one at 0.6).
  check(settings.mode != Mode::quasi_static || settings.safety <= max_quasi_static_safety,
        "solver.safety", settings.safety, "dimensionless", "> 0 and <= 0.5 in quasi-static mode",
        "above 0.5 the scaled masses allow omega dt > 2 and the cycle runs away");
  gbm::check(d, sb::runaway_fraction, settings.runaway_fraction);
  check(settings.gravity.allFinite(), "solver.gravity", settings.gravity.norm(),
        "acceleration (m/s2)", "finite", "gravity must be finite");
  gbm::check(d, sb::threads, settings.threads);
  if (settings.contact_search) {
    gbm::check(d, sb::skin, settings.skin);
    gbm::check(d, sb::contact_gap, settings.contact_gap);
    check(settings.contact_gap <= 2 * settings.skin, "solver.contact_gap", settings.contact_gap,
          "length (m)", ">= 0 and <= 2 skin", "the detection gap must not exceed twice the skin");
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
