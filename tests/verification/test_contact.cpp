// Verification of the sub-contact law in assembled models: tension, direct shear, sliding.

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include <Eigen/Core>

#include "engine/core/diagnostics.hpp"
#include "engine/geometry/specimen.hpp"
#include "engine/geometry/tessellation.hpp"
#include "engine/geometry/zoning.hpp"
#include "engine/model/model.hpp"
#include "engine/solver/solver.hpp"
#include "tests/support/shapes.hpp"

using namespace gbm;

namespace {

using geometry::Boundary;
using solver::Drive;

constexpr double edge = test::cube_edge;
using test::two_cubes;

/// The paper's material with nu = 0: a uniaxial or shear load then needs no lateral restraint.
model::Material paper_material() {
  model::Material m;
  m.grain.poisson = 0.0;
  return m;
}

double interface_area(const model::Model& m) {
  double a = 0.0;
  for (const double v : m.contacts.area) a += v;
  return a;
}

}  // namespace

// 6. Two bonded cubes in tension. The paper's 2.5 mm cubes (E = 12 GPa, Kn = 40 GPa/mm,
// T = 7.6 MPa; nu = 0 so that the fixed platens restrain nothing), bottom fixed in x, y, z, top
// fixed in x, y and pulled up at 1e-9 m per cycle (after a 100-cycle ramp): the stress rises by
// 1e-9 / (2 L / E + 1 / Kn) = 2.3 kPa, 0.03 % of T, per cycle. The state is uniaxial and uniform,
// so every sub-contact carries the same normal stress. Analytic answer: the largest top reaction
// over the interface area is T, after which every sub-contact is broken in tension and
// failures() lists each once, with its cycle and the tension mode. Tolerance 1 % (the stress
// step per cycle bounds the overshoot to 0.03 %).
TEST_CASE("Two bonded cubes in tension break at the tensile strength",
          "[verification][contact][fast]") {
  model::Model m = two_cubes(paper_material(), geometry::ZoningSpec{});
  const double area = interface_area(m);
  REQUIRE(area == Approx(edge * edge).epsilon(1e-12));
  const double strength = m.material.contact.tensile_strength;
  const std::vector<solver::BoundaryCondition> conditions = {
      {Boundary::bottom, 0, Drive::fixed, 0}, {Boundary::bottom, 1, Drive::fixed, 0},
      {Boundary::bottom, 2, Drive::fixed, 0}, {Boundary::top, 0, Drive::fixed, 0},
      {Boundary::top, 1, Drive::fixed, 0},    {Boundary::top, 2, Drive::velocity, 0.0}};
  solver::Solver s(m, solver::Settings{}, conditions);
  // The real-time clock of a creep test runs apart from the cycles: every failure carries it.
  CHECK(s.real_time() == 0.0);
  s.set_real_time(1234.5);
  CHECK_THROWS_AS(s.set_real_time(1000.0), InputError);  // it does not run back
  CHECK_THROWS_AS(s.set_real_time(std::nan("")), InputError);
  double peak = 0.0, previous = 0.0, largest_step = 0.0;
  long peak_cycle = 0;
  const double velocity = 1.0e-9;
  const long ramp = 100;
  for (long n = 0; n < 6000; ++n) {
    // A sudden start would strain the top zones before the rest follows: ramp the velocity up.
    s.set_velocity(Boundary::top, 2, velocity * std::min(1.0, (n + 0.5) / ramp));
    s.cycle(1);
    const double stress = s.boundary_force(Boundary::top).z() / area;
    if (stress > peak) {
      peak = stress;
      peak_cycle = s.cycles();
    }
    if (s.failures().empty()) largest_step = std::max(largest_step, stress - previous);
    previous = stress;
  }
  INFO("tension: peak " << peak << " Pa at cycle " << peak_cycle << ", T " << strength << " ("
                        << peak / strength - 1 << "); " << s.failures().size() << " failures of "
                        << m.contacts.size() << " sub-contacts, first at cycle "
                        << (s.failures().empty() ? -1 : s.failures().front().cycle)
                        << "; final top stress " << s.boundary_force(Boundary::top).z() / area
                        << "; largest stress step before failure " << largest_step);
  CHECK(peak == Approx(strength).epsilon(0.01));
  // The loading was as slow as intended: less than 0.1 % of T per cycle.
  CHECK(largest_step < 1.0e-3 * strength);
  // Every sub-contact broke, in tension, once, after the peak; the model records the same cycle.
  REQUIRE(s.failures().size() == m.contacts.size());
  std::vector<int> seen(m.contacts.size(), 0);
  for (const auto& f : s.failures()) {
    CHECK(f.mode == model::ContactState::broken_tension);
    CHECK(f.cycle >= peak_cycle);
    CHECK(f.cycle <= peak_cycle + 100);
    CHECK(f.time == Approx(static_cast<double>(f.cycle)));  // dt = 1 in quasi-static mode
    CHECK(f.real_time == 1234.5);
    CHECK(m.contacts.failure_real_time[f.sub_contact] == 1234.5);
    ++seen[f.sub_contact];
    CHECK(m.contacts.failure_cycle[f.sub_contact] == f.cycle);
    CHECK(m.contacts.state[f.sub_contact] == model::ContactState::broken_tension);
  }
  CHECK(std::all_of(seen.begin(), seen.end(), [](int k) { return k == 1; }));
  // The broken interface carries nothing.
  CHECK(std::abs(s.boundary_force(Boundary::top).z()) / area < 1e-3 * strength);
}

// 7. Direct shear. The two cubes with the paper's interface (Kn = 40, Ks = 20 GPa/mm,
// c = 31.2 MPa, phi = 27 deg, phi_r = 6 deg), nu = 0 and lateral faces free; bottom fixed in x, y,
// z, top fixed in y. The top is first pressed down (z velocity for 2000 cycles, then held and
// solved) to a normal stress sn = 5 MPa, then driven in x with z held, the shear stress rising by
// 0.03 % of the strength per cycle after a 200-cycle ramp of the velocity. Analytic answer: the
// peak shear stress (top x reaction / area) is c + sn tan(phi); after failure the interface
// slides at sn tan(phi_r); with nu = 0 the normal stress stays sn. Tolerance 1 % for each.
// - The blocks are made 1000 times stiffer than the paper's grains (E = 12 TPa) so that they
//   act as the rigid shear boxes of a laboratory direct shear test. With E = 12 GPa the blocks,
//   not the interface, set how the shear spreads over the face: the free lateral faces carry no
//   shear, so the sub-contacts in the middle reach the strength first and the brittle interface
//   fails progressively, with a peak 3.5 % (fan zoning) to 12 % (refined, h = 1 mm) below
//   c + sn tan(phi). With E = 12 TPa the sub-contact shear stresses differ by 0.04 % at failure.
// - The peak is the largest reaction up to the cycle in which the first sub-contact fails: the
//   quasi-static part of the test. After it the mass-scaled cycles are a dynamic release (the
//   top platen keeps straining the top zones for a few cycles before the news arrives), in which
//   the top reaction overshoots the strength by 2.4 %: an inertial transient, not a strength.
// - The sliding stress is the mean over the last 1000 of 10,000 cycles after the last failure,
//   when the release has died out, against the normal stress measured over the same cycles.
TEST_CASE("Direct shear of two bonded cubes: peak c + sn tan(phi), sliding sn tan(phi_r)",
          "[verification][contact][fast]") {
  model::Material material = paper_material();
  material.grain.young = 12.0e12;
  model::Model m = two_cubes(material, geometry::ZoningSpec{});
  const double area = interface_area(m);
  const auto& cm = material.contact;
  const double normal_stress = 5.0e6;
  const double strength = cm.cohesion + normal_stress * std::tan(cm.friction);
  const double normal_compliance = 2.0 * edge / material.grain.young + 1.0 / cm.normal_stiffness;
  const double shear_compliance =
      2.0 * edge / (material.grain.young / 2.0) + 1.0 / cm.shear_stiffness;
  const long press_cycles = 2000;
  const std::vector<solver::BoundaryCondition> conditions = {
      {Boundary::bottom, 0, Drive::fixed, 0},
      {Boundary::bottom, 1, Drive::fixed, 0},
      {Boundary::bottom, 2, Drive::fixed, 0},
      {Boundary::top, 0, Drive::velocity, 0},
      {Boundary::top, 1, Drive::fixed, 0},
      {Boundary::top, 2, Drive::velocity, -normal_stress * normal_compliance / press_cycles}};
  solver::Solver s(m, solver::Settings{}, conditions);
  s.cycle(press_cycles);
  s.set_velocity(Boundary::top, 2, 0.0);
  const solver::SolveResult pressed = s.solve(1e-8, 20000);
  const double pressed_normal = -s.boundary_force(Boundary::top).z() / area;
  REQUIRE(pressed.converged);
  REQUIRE(pressed_normal == Approx(normal_stress).epsilon(0.01));

  const double velocity = 3.0e-4 * strength * shear_compliance;
  const long ramp = 200;
  const long slide_cycles = 10000;
  double peak = 0, peak_normal = 0;
  long first_failure = -1, end = -1;
  double sliding = 0, sliding_normal = 0;
  long window = 0;
  for (long n = 0; n < 20000 + slide_cycles; ++n) {
    s.set_velocity(Boundary::top, 0, velocity * std::min(1.0, (n + 0.5) / ramp));
    s.cycle(1);
    const Eigen::Vector3d f = s.boundary_force(Boundary::top) / area;
    if (first_failure < 0) {
      if (f.x() > peak) {
        peak = f.x();
        peak_normal = -f.z();
      }
      if (!s.failures().empty()) first_failure = s.cycles();
    }
    if (end < 0 && s.failures().size() == m.contacts.size()) end = n + slide_cycles;
    if (end >= 0 && n > end - 1000) {
      sliding += f.x();
      sliding_normal -= f.z();
      ++window;
    }
    if (n == end) break;
  }
  REQUIRE(window == 1000);
  sliding /= static_cast<double>(window);
  sliding_normal /= static_cast<double>(window);
  const double peak_expected = cm.cohesion + peak_normal * std::tan(cm.friction);
  const double sliding_expected = sliding_normal * std::tan(cm.residual_friction);
  INFO("direct shear: normal " << pressed_normal << " Pa after pressing, " << peak_normal
                               << " at the peak, " << sliding_normal << " sliding; peak " << peak
                               << " vs c + sn tan(phi) " << peak_expected << " ("
                               << peak / peak_expected - 1 << ") first failure at cycle "
                               << first_failure << "; sliding " << sliding << " vs sn tan(phi_r) "
                               << sliding_expected << " (" << sliding / sliding_expected - 1
                               << ")");
  CHECK(peak == Approx(peak_expected).epsilon(0.01));
  CHECK(sliding == Approx(sliding_expected).epsilon(0.01));
  // The normal stress stays at the value it was pressed to.
  CHECK(peak_normal == Approx(normal_stress).epsilon(0.01));
  CHECK(sliding_normal == Approx(normal_stress).epsilon(0.01));
  // Every sub-contact broke in shear, once.
  REQUIRE(s.failures().size() == m.contacts.size());
  for (const auto& f : s.failures()) CHECK(f.mode == model::ContactState::broken_shear);
}

// 8. Sliding block. Dynamic mode (real masses), no damping: a 2.5 mm cube resting on a fixed cube
// (bottom face fixed in x, y, z) through an unbonded interface (ContactState::unbonded, T = c = 0,
// tan(phi) = tan(phi_r) = tan 20 deg), under gravity g = 9.81 m/s2 tilted by a = 30 deg in the
// x-z plane, which is the same as resting on a plane inclined by a. First the normal contact is
// settled under the normal component g cos(a) alone (damping 0.8, solved to a max ratio of 1e-6);
// then a second solver with no damping applies the tilted gravity. Analytic answer: tan(a) >
// tan(phi), so the block slides with acceleration g (sin(a) - cos(a) tan(phi)) = 1.813 m/s2.
// Measured: the slope of a least-squares line through the block's mean x velocity (momentum over
// mass) over the second half of 20,000 cycles; by then the sliding velocity is far above the
// elastic vibration of the blocks, so every sub-contact slides forward at sn tan(phi). Tolerance
// 1 %: the vibration of the normal force averages out over the many periods of the window.
TEST_CASE("A block slides down an inclined plane at g (sin a - cos a tan phi)",
          "[verification][contact][fast]") {
  model::Model m = two_cubes(model::Material{}, geometry::ZoningSpec{});
  const double tan_phi = std::tan(20.0 * std::numbers::pi / 180.0);
  auto& c = m.contacts;
  for (std::size_t i = 0; i < c.size(); ++i) {
    c.state[i] = model::ContactState::unbonded;
    c.tensile_strength[i] = c.tensile_strength0[i] = 0.0;
    c.cohesion[i] = c.cohesion0[i] = 0.0;
    c.tan_friction[i] = c.tan_residual[i] = tan_phi;
  }
  const double g = 9.81;
  const double a = 30.0 * std::numbers::pi / 180.0;
  const std::vector<solver::BoundaryCondition> fixed_base = {
      {Boundary::bottom, 0, Drive::fixed, 0},
      {Boundary::bottom, 1, Drive::fixed, 0},
      {Boundary::bottom, 2, Drive::fixed, 0}};
  solver::Settings settings;
  settings.mode = solver::Mode::dynamic;
  {
    settings.gravity = Eigen::Vector3d(0.0, 0.0, -g * std::cos(a));
    solver::Solver settle(m, settings, fixed_base);
    const solver::SolveResult r = settle.solve(1e-6, 100000);
    INFO("settling: " << r.cycles << " cycles, ratio " << r.max_ratio);
    REQUIRE(r.converged);
  }
  settings.damping = 0.0;
  settings.gravity = Eigen::Vector3d(g * std::sin(a), 0.0, -g * std::cos(a));
  solver::Solver s(m, settings, fixed_base);
  const auto& p = m.points;
  double block_mass = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.grain[i] == 1) block_mass += p.mass[i];
  }
  const long cycles = 20000;
  double st = 0, sv = 0, stt = 0, stv = 0;
  long count = 0;
  for (long n = 0; n < cycles; ++n) {
    s.cycle(1);
    if (n < cycles / 2) continue;
    double momentum = 0.0;
    for (std::size_t i = 0; i < p.size(); ++i) {
      if (p.grain[i] == 1) momentum += p.mass[i] * p.vx[i];
    }
    const double t = s.time() - 0.5 * s.time_step();  // the velocities belong to the half step
    const double v = momentum / block_mass;
    st += t;
    sv += v;
    stt += t * t;
    stv += t * v;
    ++count;
  }
  const double k = static_cast<double>(count);
  const double acceleration = (k * stv - st * sv) / (k * stt - st * st);
  const double expected = g * (std::sin(a) - std::cos(a) * tan_phi);
  double sliding = 0;
  for (std::size_t i = 0; i < c.size(); ++i) {
    const double strength = c.sn[i] * tan_phi;
    if (std::hypot(c.tx[i], c.ty[i], c.tz[i]) >= (1 - 1e-9) * strength) ++sliding;
  }
  INFO("sliding block: dt " << s.time_step() << " s, " << cycles << " cycles (" << s.time()
                            << " s); acceleration " << acceleration << " vs " << expected << " ("
                            << acceleration / expected - 1 << "); " << sliding << " of " << c.size()
                            << " sub-contacts at the friction limit");
  CHECK(acceleration == Approx(expected).epsilon(0.01));
}
