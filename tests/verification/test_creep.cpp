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
#include "engine/monitor/localisation.hpp"
#include "engine/protocols/creep.hpp"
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

/// The cubes pulled to 0.6 T and held at one thread, with the paper's law over their interface.
struct Held {
  Pulled p{1};
  solver::Solver s{p.m, p.settings, p.conditions};
  double stress = p.pull(s, 0.6);
  solver::Corrosion corrosion{p.m, {law}};
};

/// The event integrator's time to failure of the cubes held at 0.6 T (exact up to the zoning).
double event_time() {
  Held h;
  solver::CreepSettings cs;
  cs.integrator = solver::CreepIntegrator::event;
  return solver::Creep(h.s, h.p.m, h.corrosion, cs).step().dt;
}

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
    "Two bonded cubes held at 0.6 T at 20, 60 and 100 degC fail at (T - s) / v_D of the law at "
    "each temperature",
    "[verification][creep][fast]") {
  // The paper's law given at 20 degC with an activation energy of 60 kJ/mol: at T,
  // B1 = B1_ref exp(-(Ea / R)(1 / T - 1 / T_ref)) and B2 = B2_ref T_ref / T.
  std::vector<double> times;
  double stress = 0;
  for (const double celsius : {20.0, 60.0, 100.0}) {
    Pulled p(1);
    solver::Solver s(p.m, p.settings, p.conditions);
    stress = p.pull(s, 0.6);
    solver::CorrosionSpec spec{law};
    spec.environment.temperature = 273.15 + celsius;
    spec.environment.activation_energy = 60e3;
    const kernels::CorrosionLaw at = kernels::law_at(law, spec.environment);
    const double exact = (p.strength - stress) / (at.b1_tension * std::exp(at.b2_tension * stress));
    const solver::Corrosion corrosion(p.m, spec);
    solver::CreepSettings cs;
    cs.integrator = solver::CreepIntegrator::event;
    const double t = solver::Creep(s, p.m, corrosion, cs).step().dt;
    INFO(celsius << " degC: event " << t << " s, closed form " << exact << " s");
    CHECK(t == Approx(exact).epsilon(0.01));
    times.push_back(t);
  }
  // The same cubes and stresses: the ratios of the times are those of the rates, to rounding,
  // and the apparent activation energy, R ln(t1 / t2) / (1 / T1 - 1 / T2), is Ea - v+ s with
  // v+ = B2_ref R T_ref: the stress lowers the barrier.
  const double r = kernels::gas_constant;
  const double apparent = r * std::log(times[0] / times[2]) / (1.0 / 293.15 - 1.0 / 373.15);
  const double expected = 60e3 - law.b2_tension * r * 293.15 * stress;
  INFO("apparent activation energy " << apparent << " J/mol, Ea - v+ s = " << expected);
  CHECK(apparent == Approx(expected).epsilon(1e-3));
  CHECK(times[1] < times[0] / 10.0);
  CHECK(times[2] < times[1] / 5.0);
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
  refused(cs, "corrosion.min_step");
  cs = {};
  cs.first_step = 1e5;
  refused(cs, "corrosion.first_step");
  cs = {};
  cs.shrink = 1.2;
  refused(cs, "corrosion.shrink");
  cs = {};
  cs.grow = 0.9;
  refused(cs, "corrosion.grow");
  cs = {};
  cs.max_loss = 1;
  refused(cs, "corrosion.max_loss");
  cs = {};
  cs.window = -1;
  refused(cs, "corrosion.window");
  cs = {};
  cs.relax_damping = 0.005;  // inside [0, 1) but below the quasi-static floor
  refused(cs, "corrosion.relax_damping");
  cs = {};
  cs.relax_damping = 1.0;
  refused(cs, "corrosion.relax_damping");
}

TEST_CASE(
    "A creep step cycles at corrosion.relax_damping and hands the load's damping back, 0 is the "
    "solver's",
    "[verification][creep][fast]") {
  struct Outcome {
    solver::CreepStep step;
    std::vector<double> z;     ///< grid-point heights after the step
    std::vector<double> seen;  ///< the damping of every cycle of the step
    double after = 0;          ///< the solver's damping after it
  };
  auto run = [](double relax_damping) {
    Held h;
    solver::Solver& s = h.s;
    solver::CreepSettings cs;
    cs.integrator = solver::CreepIntegrator::event;
    cs.relax_damping = relax_damping;
    solver::Creep creep(s, h.p.m, h.corrosion, cs);
    Outcome o;
    s.set_cycle_hook([&] { o.seen.push_back(s.damping()); });
    o.step = creep.step();
    s.set_cycle_hook({});
    o.after = s.damping();
    o.z = h.p.m.points.z;
    return o;
  };
  const double load = solver::Settings{}.damping;
  const Outcome solver_own = run(0.0);
  const Outcome same = run(load);
  const Outcome heavier = run(0.95);
  INFO("cycles of the step: " << solver_own.step.cycles << " at the solver's " << load << ", "
                              << heavier.step.cycles << " at 0.95");
  REQUIRE(solver_own.step.failures > 0);
  // Every cycle of the step ran at its damping, and the load's came back after it.
  REQUIRE_FALSE(heavier.seen.empty());
  CHECK(std::all_of(heavier.seen.begin(), heavier.seen.end(), [](double a) { return a == 0.95; }));
  CHECK(std::all_of(solver_own.seen.begin(), solver_own.seen.end(),
                    [&](double a) { return a == load; }));
  CHECK(heavier.after == load);
  // The solver's own value is the default, bit for bit.
  CHECK(same.step.cycles == solver_own.step.cycles);
  CHECK(same.z == solver_own.z);
  // Heavier damping slows the relaxation of the broken interface: more cycles to the same ratio.
  CHECK(heavier.step.cycles > solver_own.step.cycles);
}

TEST_CASE("Adaptive creep capped per step converges on the event time as the cap tightens",
          "[verification][creep][fast]") {
  auto adaptive = [](double max_loss) {
    Held h;
    solver::Solver& s = h.s;
    solver::CreepSettings cs;
    cs.max_loss = max_loss;
    solver::Creep creep(s, h.p.m, h.corrosion, cs);
    int steps = 0;
    while (s.failures().empty() && steps < 5000) {
      creep.step();
      ++steps;
    }
    REQUIRE_FALSE(s.failures().empty());
    return std::make_pair(s.failures().front().real_time, steps);
  };
  const double exact = event_time();
  const double strength = Pulled(1).m.contacts.tensile_strength[0];
  double previous_error = HUGE_VAL;
  for (const double cap : {0.1, 0.03, 0.01}) {
    const auto [t, steps] = adaptive(cap);
    const double error = t / exact - 1;
    INFO("max_loss " << cap << ": failed at " << t << " s (" << error * 100 << " %) in " << steps
                     << " steps; event " << exact << " s");
    // Late by at most one step, and a step loses at most `cap` of the strength T.
    CHECK(error >= -1e-9);
    CHECK(t - exact <=
          cap * strength / (law.b1_tension * std::exp(law.b2_tension * 0.6 * strength)) * 1.05);
    CHECK(error <= previous_error);
    previous_error = error;
  }
}

// ---------------------------------------------------------------------------------------------
// The coupled integrator (real time running with the cycles, dt servoed on the ratio).

namespace {

/// Runs the coupled integrator on the held cubes until the first failure: its real time, the
/// largest real time one measuring interval advanced, and the solver's stresses then.
struct CoupledRun {
  double failure = 0;
  double largest_interval = 0;
  std::vector<double> sn;
};

CoupledRun coupled(double max_step, int threads = 1) {
  Pulled p(threads);
  solver::Solver s(p.m, p.settings, p.conditions);
  p.pull(s, 0.6);
  const solver::Corrosion corrosion(p.m, {law});
  solver::CreepSettings cs;
  cs.integrator = solver::CreepIntegrator::coupled;
  cs.max_step = max_step;
  cs.first_step = std::min(1.0, max_step);
  cs.min_step = std::min(cs.min_step, cs.first_step);
  cs.step_cycles = 100;
  solver::Creep creep(s, p.m, corrosion, cs);
  CoupledRun r;
  double clock = 0;
  for (int steps = 0; s.failures().empty() && steps < 20000; ++steps) {
    const solver::CreepStep step = creep.step();
    // The clock is the sum of the steps' real times.
    CHECK(step.real_time == Approx(clock + step.dt).epsilon(1e-12));
    clock = step.real_time;
  }
  REQUIRE_FALSE(s.failures().empty());
  r.failure = s.failures().front().real_time;
  // In balance dt only grows, to max_step: an interval advances at most 10 max_step.
  r.largest_interval = solver::Creep::measure_interval * max_step;
  r.sn = p.m.contacts.sn;
  return r;
}

}  // namespace

TEST_CASE(
    "The coupled integrator fails the held cubes at (T - s) / v_D within one measuring "
    "interval, converging as max_step falls, bit-identical at 1 and 2 threads",
    "[verification][creep][fast]") {
  const double exact = event_time();
  double previous = HUGE_VAL;
  for (const double max_step : {100.0, 10.0, 1.0}) {
    const CoupledRun r = coupled(max_step);
    const double error = r.failure - exact;
    INFO("max_step " << max_step << " s: failed at " << r.failure << " s, exact " << exact
                     << " s, error " << error << " s");
    // Never early (the strength is lowered in whole intervals), late by at most one interval.
    CHECK(error >= -1e-6 * exact);
    CHECK(error <= r.largest_interval);
    CHECK(std::abs(error) <= previous);
    previous = std::abs(error);
  }
  CHECK(previous / exact < 0.01);
  const CoupledRun one = coupled(10.0, 1), two = coupled(10.0, 2);
  CHECK(one.failure == two.failure);
  CHECK(one.sn == two.sn);
}

TEST_CASE(
    "The coupled integrator's dt shrinks while the model is out of balance and grows "
    "while it is in balance, within its bounds",
    "[verification][creep][fast]") {
  Pulled p(1);
  solver::Solver s(p.m, p.settings, p.conditions);
  p.pull(s, 0.6);
  // No corrosion: the model stays in balance, and dt grows by 1.1 a cycle to max_step.
  const solver::Corrosion none(p.m, {kernels::CorrosionLaw{}});
  solver::CreepSettings cs;
  cs.integrator = solver::CreepIntegrator::coupled;
  cs.step_cycles = 10;
  solver::Creep creep(s, p.m, none, cs);
  const solver::CreepStep first = creep.step();
  // Ten cycles from 1 s: 1 + 1.1 + ... + 1.1^9.
  CHECK(first.dt == Approx((std::pow(1.1, 10) - 1) / 0.1).epsilon(1e-12));
  CHECK(creep.next_dt() == Approx(std::pow(1.1, 10)).epsilon(1e-12));
  for (int k = 0; k < 20; ++k) creep.step();
  CHECK(creep.next_dt() == cs.max_step);
  // A disturbance puts the model out of balance: dt shrinks by 0.9 a cycle while it is.
  s.set_velocity(Boundary::top, 2, 1e-7);
  s.cycle(10);
  REQUIRE(s.max_ratio() > cs.ratio_threshold);
  s.set_velocity(Boundary::top, 2, 0.0);
  const double before = creep.next_dt();
  creep.step();
  CHECK(creep.next_dt() == Approx(before * std::pow(0.9, 10)).epsilon(1e-12));
}

// A row of bonds that fail one after the other: the two cubes, made nearly rigid, bonded on a
// face whose tensile strength rises along x, T(x) = T0 + G x, pulled by rigid platens under a
// constant force F (the creep protocol's servo) while every bond corrodes at v_D = B1 (B2 = 0,
// no threshold). Every intact bond carries the same stress F / A(t), A(t) the intact area, and
// every strength falls by B1 t, so the bond of strength T fails at the first t with
// T - B1 t <= F / A(t) (global load sharing). In the continuum, with the front at x_f on a face
// of width W and length L, B1 t = T0 + G x_f - F / (W (L - x_f)): the front advances at
//   dx_f/dt = B1 / (G - F / (W (L - x_f)^2)),
// steadily while the strength gradient G outruns the stress the breakages shed, and runs away at
// x_c = L - sqrt(F / (W G)), at t_f = (T0 + G L - 2 sqrt(F G / W)) / B1. In the discrete row,
// sorted by strength, t_k = max(t_{k-1}, (T_k - F / A_k) / B1), A_k the area of bond k and of
// the stronger ones.
namespace {

struct Row {
  static constexpr double t0 = 3e6, stress = 2e6, b1 = 1e3;  // Pa, Pa, Pa/s
  model::Model m;
  std::vector<double> x;  // bond centres from the face's lowest x (m)
  double gradient = 0;    // G (Pa/m)
  Row() {
    model::Material material;
    // Blocks ten times stiffer than the bonds: E / (edge) = 40 GPa/mm against 4 GPa/mm.
    material.grain.young = 1e11;
    material.grain.poisson = 0.0;
    material.contact.normal_stiffness = 4e12;
    material.contact.shear_stiffness = 2e12;
    material.contact.cohesion = 1e9;
    m = test::two_cubes(material, {geometry::ZoningMode::refined, 0.3e-3});
    const std::vector<monitor::Point> sites = monitor::crack_sites(m);
    double lo = HUGE_VAL;
    for (const auto& s : sites) lo = std::min(lo, s[0]);
    gradient = 4 * stress / test::cube_edge;  // x_c = L / 2
    for (std::size_t i = 0; i < sites.size(); ++i) {
      x.push_back(sites[i][0] - lo);
      m.contacts.tensile_strength[i] = m.contacts.tensile_strength0[i] = t0 + gradient * x[i];
    }
  }
  /// The discrete closed form: every bond's failure time (s).
  std::vector<double> closed_form() const {
    const auto& c = m.contacts;
    std::vector<std::size_t> order(c.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
      return c.tensile_strength0[a] < c.tensile_strength0[b];
    });
    const double force = stress * test::cube_edge * test::cube_edge;
    double area = 0;
    for (const double a : c.area) area += a;
    std::vector<double> t(c.size());
    double last = 0;
    for (const std::size_t i : order) {
      last = std::max(last, (c.tensile_strength0[i] - force / area) / b1);
      t[i] = last;
      area -= c.area[i];
    }
    return t;
  }
};

protocols::CreepSpec row_spec(solver::CreepIntegrator integrator) {
  protocols::CreepSpec spec;
  spec.loading = protocols::CreepLoading::tension;
  spec.stress = Row::stress;
  spec.load_rate = 2e-7;
  // The servo scales its response by the grains' modulus, six times the specimen's here, so it
  // restores the load slowly after a breakage: the stress may dip well below the target before
  // the row has failed.
  spec.fail_drop = 0.5;
  spec.record_interval = 20;
  spec.max_time = 1e5;
  spec.corrosion.law = {Row::b1, 0.0, 0.0, 0.0};
  spec.corrosion.threshold_fraction = 0.0;
  spec.integrator.integrator = integrator;
  spec.integrator.max_step = 1.0;
  spec.integrator.min_step = 1e-3;
  spec.integrator.first_step = 1.0;
  return spec;
}

struct NoOutput : protocols::Observer {};

}  // namespace

TEST_CASE(
    "A row of bonds of rising strength under a constant force: the front advances over real "
    "time as the closed form says, then runs away, under the event and coupled integrators",
    "[verification][creep][slow]") {
  for (const auto integrator : {solver::CreepIntegrator::event, solver::CreepIntegrator::coupled}) {
    Row row;
    const std::vector<double> expected = row.closed_form();
    solver::Settings settings;
    settings.threads = 2;
    NoOutput out;
    const protocols::CreepResult r =
        protocols::run_creep(row.m, nullptr, settings, row_spec(integrator), out);
    INFO(solver::integrator_name(integrator)
         << ": " << r.stop_reason << " at " << r.time_to_failure << " s");
    REQUIRE(r.failed);
    const double tf = (Row::t0 + row.gradient * test::cube_edge -
                       2 * std::sqrt(Row::stress * test::cube_edge * row.gradient)) /
                      Row::b1;
    const double first = (Row::t0 - Row::stress) / Row::b1;
    // The last stable failure of the discrete row lies near the continuum's runaway.
    const double discrete_tf = *std::max_element(expected.begin(), expected.end());
    CHECK(discrete_tf == Approx(tf).epsilon(0.1));
    // Every bond fails when the closed form says (the coupled integrator adds its intervals of
    // at most 10 s).
    const auto& c = row.m.contacts;
    std::size_t stable = 0;
    double worst = 0, worst_stable = 0;
    for (std::size_t i = 0; i < c.size(); ++i) {
      if (c.state[i] == model::ContactState::intact) {
        // Still holding when the servo let go: only a bond past the runaway.
        CHECK(expected[i] >= 0.9 * discrete_tf);
        continue;
      }
      const double error = std::abs(c.failure_real_time[i] - expected[i]);
      worst = std::max(worst, error);
      if (expected[i] < 0.9 * discrete_tf) {
        ++stable;
        worst_stable = std::max(worst_stable, error);
      }
    }
    INFO("worst failure-time error " << worst << " s, " << worst_stable
                                     << " s while stable, of t_f " << discrete_tf << " s");
    // An error d sigma in a bond's stress moves its time by d sigma / B1 wherever it is; the
    // blocks, ten times stiffer than the bonds but not rigid, spread the stress over the intact
    // part by up to about 5 % of the mean as it shrinks to half the face (measured: the worst
    // stable bond 5.7 % of t_f late or early, 184 s; the first ones within 0.1 %).
    CHECK(worst_stable < 0.07 * discrete_tf);
    CHECK(worst < 0.08 * discrete_tf);
    // The front advances over real time: a third of the bonds or more fail before 0.9 t_f,
    // starting at (T0 - F / A) / B1.
    CHECK(stable * 3 >= c.size());
    const double earliest =
        *std::min_element(c.failure_real_time.begin(), c.failure_real_time.end());
    CHECK(earliest == Approx(first).epsilon(0.03));
    CHECK(r.time_to_failure == Approx(discrete_tf).epsilon(0.05));
  }
}
