// Verification of the creep integrators (engine/solver/creep) on the paper's two bonded 2.5 mm
// cubes, pulled apart to a tensile stress below their strength and held there (fixed platens):
// every sub-contact carries the same stress s, so all fail when the strength T, falling at
// v_D = B1 exp(B2 s), meets s: t = (T - s) / v_D (closed form).

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "engine/core/diagnostics.hpp"
#include "engine/geometry/specimen.hpp"
#include "engine/geometry/tessellation.hpp"
#include "engine/geometry/zoning.hpp"
#include "engine/model/model.hpp"
#include "engine/solver/corrosion.hpp"
#include "engine/solver/creep.hpp"
#include "engine/solver/solver.hpp"
#include "tests/support/shapes.hpp"

using namespace gbm;

namespace {

using geometry::Boundary;
using solver::Drive;

model::Model two_cubes() {
  model::Material material;
  material.grain.poisson = 0.0;  // no lateral restraint from the fixed platens
  return test::two_cubes(material);
}

/// The paper's UCS-specimen constants, B1 1.8e-3 MPa/s and B2 3.5e-8 1/Pa, in both modes.
const kernels::CorrosionLaw law{1.8e3, 3.5e-8, 1.8e3, 3.5e-8};

/// Pulls the top cube to `fraction` of the interface's tensile strength, then holds it there
/// and relaxes; the solver keeps the platens fixed from then on.
struct Pulled {
  model::Model m = two_cubes();
  solver::Settings settings;
  std::vector<solver::BoundaryCondition> conditions = {
      {Boundary::bottom, 0, Drive::fixed, 0}, {Boundary::bottom, 1, Drive::fixed, 0},
      {Boundary::bottom, 2, Drive::fixed, 0}, {Boundary::top, 0, Drive::fixed, 0},
      {Boundary::top, 1, Drive::fixed, 0},    {Boundary::top, 2, Drive::velocity, 0.0}};
  double area = 0;
  double strength = 0;
  explicit Pulled(int threads) { settings.threads = threads; }
  double pull(solver::Solver& s, double fraction) {
    for (const double a : m.contacts.area) area += a;
    strength = m.contacts.tensile_strength[0];
    for (long n = 0; n < 20000; ++n) {
      s.set_velocity(Boundary::top, 2, 1e-9 * std::min(1.0, (n + 0.5) / 100));
      s.cycle(1);
      if (s.boundary_force(Boundary::top).z() / area >= fraction * strength) break;
    }
    s.set_velocity(Boundary::top, 2, 0.0);
    s.solve(1e-7, 50000);
    return s.boundary_force(Boundary::top).z() / area;
  }
};

}  // namespace

TEST_CASE(
    "Creep of two bonded cubes held at 0.6 T: the event integrator fails them at (T - s) / "
    "v_D in one step, the adaptive one within its last step",
    "[verification][creep][fast]") {
  const kernels::CorrosionLaw l = law;
  double event_time = 0;
  {
    Pulled p(1);
    solver::Solver s(p.m, p.settings, p.conditions);
    const double stress = p.pull(s, 0.6);
    REQUIRE(s.failures().empty());
    REQUIRE(stress == Approx(0.6 * p.strength).epsilon(0.01));
    const double exact = (p.strength - stress) / (l.b1_tension * std::exp(l.b2_tension * stress));
    const solver::Corrosion corrosion(p.m, {l});
    solver::CreepSettings cs;
    cs.integrator = solver::CreepIntegrator::event;
    solver::Creep creep(s, p.m, corrosion, cs);
    const solver::CreepStep step = creep.step();
    INFO("held at " << stress << " Pa of T " << p.strength << "; exact t " << exact << " s, event "
                    << step.dt << " s; failures " << step.failures << " of "
                    << p.m.contacts.size());
    // The sub-contacts' stresses differ from the mean by the zoning's small non-uniformity.
    CHECK(step.dt == Approx(exact).epsilon(0.01));
    CHECK(step.forced >= 1);
    CHECK(step.real_time == step.dt);
    // Held at fixed platens, the first failures overload the rest: the interface goes at once.
    CHECK(step.failures == p.m.contacts.size());
    for (const auto& f : s.failures()) {
      CHECK(f.real_time == step.dt);
      CHECK(f.mode == model::ContactState::broken_tension);
    }
    // Only an intact sub-contact can be broken.
    CHECK_THROWS_AS(s.break_sub_contact(0, model::ContactState::broken_tension), InputError);
    // Nothing left to corrode: the next step reports it.
    const solver::CreepStep after = creep.step();
    CHECK_FALSE(after.corroding);
    CHECK(std::isinf(after.dt));
    event_time = step.dt;
  }
  {
    Pulled p(1);
    solver::Solver s(p.m, p.settings, p.conditions);
    p.pull(s, 0.6);
    const solver::Corrosion corrosion(p.m, {l});
    solver::Creep creep(s, p.m, corrosion, solver::CreepSettings{});
    double last_dt = 0;
    int steps = 0;
    while (s.failures().empty() && steps < 500) {
      last_dt = creep.step().dt;
      ++steps;
    }
    REQUIRE_FALSE(s.failures().empty());
    const double t = s.failures().front().real_time;
    INFO("adaptive: failed at " << t << " s after " << steps << " steps, last " << last_dt
                                << " s; event " << event_time << " s");
    CHECK(steps > 10);  // the step grew from 1 s
    CHECK(t >= event_time * (1 - 1e-9));
    CHECK(t <= event_time + last_dt);
  }
}

TEST_CASE(
    "The event integrator is bit-identical at 1 and 2 threads, and twice B1 halves its "
    "time exactly",
    "[verification][creep][fast]") {
  auto run = [](int threads, double b1_factor) {
    Pulled p(threads);
    solver::Solver s(p.m, p.settings, p.conditions);
    p.pull(s, 0.6);
    kernels::CorrosionLaw l = law;
    l.b1_tension *= b1_factor;
    l.b1_shear *= b1_factor;
    const solver::Corrosion corrosion(p.m, {l});
    solver::CreepSettings cs;
    cs.integrator = solver::CreepIntegrator::event;
    solver::Creep creep(s, p.m, corrosion, cs);
    return std::make_pair(creep.step().dt, p.m.contacts.sn);
  };
  const auto one = run(1, 1.0);
  const auto two = run(2, 1.0);
  CHECK(one.first == two.first);
  CHECK(one.second == two.second);
  CHECK(run(1, 2.0).first == 0.5 * one.first);
}

TEST_CASE("Creep settings out of range are refused by key", "[verification][creep][fast]") {
  Pulled p(1);
  solver::Solver s(p.m, p.settings, p.conditions);
  const solver::Corrosion corrosion(p.m, {law});
  auto refused = [&](solver::CreepSettings cs, const char* key) {
    try {
      solver::Creep c(s, p.m, corrosion, cs);
      FAIL("not refused");
    } catch (const InputError& e) {
      CHECK(std::string(e.what()).find(key) != std::string::npos);
    }
  };
  solver::CreepSettings cs;
  cs.min_step = 0;
  refused(cs, "creep.min_step");
  cs = {};
  cs.first_step = 1e5;
  refused(cs, "creep.first_step");
  cs = {};
  cs.shrink = 1.2;
  refused(cs, "creep.shrink");
  cs = {};
  cs.grow = 0.9;
  refused(cs, "creep.grow");
  cs = {};
  cs.max_loss = 1;
  refused(cs, "creep.max_loss");
  cs = {};
  cs.window = -1;
  refused(cs, "creep.window");
}

TEST_CASE("Adaptive creep capped per step converges on the event time as the cap tightens",
          "[verification][creep][fast]") {
  auto adaptive = [](double max_loss) {
    Pulled p(1);
    solver::Solver s(p.m, p.settings, p.conditions);
    p.pull(s, 0.6);
    const solver::Corrosion corrosion(p.m, {law});
    solver::CreepSettings cs;
    cs.max_loss = max_loss;
    solver::Creep creep(s, p.m, corrosion, cs);
    int steps = 0;
    while (s.failures().empty() && steps < 5000) {
      creep.step();
      ++steps;
    }
    REQUIRE_FALSE(s.failures().empty());
    return std::make_pair(s.failures().front().real_time, steps);
  };
  Pulled p(1);
  solver::Solver s(p.m, p.settings, p.conditions);
  p.pull(s, 0.6);
  const solver::Corrosion corrosion(p.m, {law});
  solver::CreepSettings cs;
  cs.integrator = solver::CreepIntegrator::event;
  const double exact = solver::Creep(s, p.m, corrosion, cs).step().dt;
  double previous_error = HUGE_VAL;
  for (const double cap : {0.1, 0.03, 0.01}) {
    const auto [t, steps] = adaptive(cap);
    const double error = t / exact - 1;
    INFO("max_loss " << cap << ": failed at " << t << " s (" << error * 100 << " %) in " << steps
                     << " steps; event " << exact << " s");
    // Late by at most one step, and a step loses at most `cap` of the strength T.
    CHECK(error >= -1e-9);
    CHECK(t - exact <=
          cap * p.strength / (law.b1_tension * std::exp(law.b2_tension * 0.6 * p.strength)) * 1.05);
    CHECK(error <= previous_error);
    previous_error = error;
  }
}
