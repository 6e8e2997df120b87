#include <cmath>
#include <numbers>
#include <random>

#include <catch2/catch.hpp>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "kernels/contact_law.hpp"

namespace {

using gbm::kernels::contact_traction;
using gbm::kernels::contact_update;
using gbm::kernels::ContactEvent;
using gbm::kernels::ContactLawParams;
using gbm::kernels::ContactState;
using gbm::kernels::ContactStress;
using gbm::kernels::rotate_shear;
using gbm::kernels::shear_strength;

constexpr double deg = std::numbers::pi / 180.0;
const ContactLawParams params{4.0e13, 2.0e13};  // 40 GPa/mm, Kn/Ks = 2

/// An intact sub-contact with the paper's strengths (T 7.6 MPa, c 31.2 MPa, phi 27, phi_r 6 deg).
ContactStress intact() {
  ContactStress s;
  s.tensile_strength = 7.6e6;
  s.cohesion = 31.2e6;
  s.tan_friction = std::tan(27.0 * deg);
  s.tan_residual_friction = std::tan(6.0 * deg);
  s.state = ContactState::intact;
  return s;
}

/// A unit vector in the plane of n.
Eigen::Vector3d tangent(const Eigen::Vector3d& n) {
  return n.unitOrthogonal();
}

const Eigen::Vector3d normal = Eigen::Vector3d(0.3, -0.5, 0.8).normalized();

}  // namespace

TEST_CASE("contact_law: zero relative displacement changes nothing", "[kernels][fast]") {
  const Eigen::Vector3d zero = Eigen::Vector3d::Zero();
  ContactStress s = intact();
  CHECK(contact_update(params, normal, normal, zero, s) == ContactEvent::none);
  CHECK(s.sn == 0.0);
  CHECK(s.ts.isZero(0.0));

  // A loaded intact contact and a loaded broken one keep their stresses.
  for (const ContactState state : {ContactState::intact, ContactState::broken_shear}) {
    ContactStress loaded = intact();
    loaded.state = state;
    if (state != ContactState::intact) {
      loaded.tensile_strength = loaded.cohesion = 0.0;
      loaded.tan_friction = loaded.tan_residual_friction;
    }
    loaded.sn = 5e6;
    loaded.gap = -5e6 / params.kn;
    loaded.ts = 0.4e6 * tangent(normal);
    const ContactStress before = loaded;
    for (int step = 0; step < 100; ++step)
      CHECK(contact_update(params, normal, normal, zero, loaded) == ContactEvent::none);
    CHECK(loaded.sn == before.sn);
    CHECK((loaded.ts - before.ts).norm() <= 1e-15 * before.ts.norm());
    CHECK(loaded.state == state);
  }
}

TEST_CASE("contact_law: opening breaks in tension at the first step beyond T", "[kernels][fast]") {
  SECTION("exact arithmetic: -sn == T holds, the next step breaks") {
    ContactStress s = intact();
    const ContactLawParams p{std::ldexp(1.0, 40), std::ldexp(1.0, 39)};
    s.tensile_strength = 7.0 * std::ldexp(1.0, 20);
    const Eigen::Vector3d n = Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d du = std::ldexp(1.0, -20) * n;  // each step: -2^20 Pa
    for (int step = 1; step <= 7; ++step) {
      CHECK(contact_update(p, n, n, du, s) == ContactEvent::none);
      CHECK(s.sn == -step * std::ldexp(1.0, 20));
    }
    CHECK(-s.sn == s.tensile_strength);  // at the strength, still intact
    CHECK(s.state == ContactState::intact);
    CHECK(contact_update(p, n, n, du, s) == ContactEvent::broke_tension);
    CHECK(s.state == ContactState::broken_tension);
  }
  SECTION("the paper's values") {
    ContactStress s = intact();
    const Eigen::Vector3d du = 1.5e-8 * normal;  // -0.6 MPa per step: T is passed at step 13
    // A little shear too, well below the cohesion.
    const Eigen::Vector3d slip = 1e-9 * tangent(normal);
    for (int step = 1; step <= 12; ++step) {
      INFO("step " << step);
      CHECK(contact_update(params, normal, normal, du + slip, s) == ContactEvent::none);
      CHECK(s.sn == Approx(-0.6e6 * step).epsilon(1e-12));
      CHECK(s.ts.norm() == Approx(0.02e6 * step).epsilon(1e-9));
    }
    CHECK(-s.sn < s.tensile_strength);
    CHECK(contact_update(params, normal, normal, du + slip, s) == ContactEvent::broke_tension);
    CHECK(s.state == ContactState::broken_tension);
    CHECK(s.sn == 0.0);
    CHECK(s.ts.isZero(0.0));
    CHECK(s.tensile_strength == 0.0);
    CHECK(s.cohesion == 0.0);
    CHECK(s.tan_friction == s.tan_residual_friction);
  }
}

TEST_CASE("contact_law: broken contacts carry no tension", "[kernels][fast]") {
  for (const ContactState state :
       {ContactState::broken_tension, ContactState::broken_shear, ContactState::unbonded}) {
    INFO("state " << static_cast<int>(state));
    ContactStress s = intact();
    s.state = state;
    s.tensile_strength = s.cohesion = 0.0;
    s.tan_friction = s.tan_residual_friction;
    const Eigen::Vector3d t = tangent(normal);
    // Opening, with or without slip: open, no stress.
    for (int step = 0; step < 10; ++step) {
      CHECK(contact_update(params, normal, normal, 1e-8 * normal + 1e-8 * t, s) ==
            ContactEvent::none);
      CHECK(s.sn == 0.0);
      CHECK(s.ts.isZero(0.0));
    }
    CHECK(s.gap == Approx(1e-7).epsilon(1e-12));
    // Closing by 2.5e-7 after opening by 1e-7: compression from the overlap of 1.5e-7 only.
    CHECK(contact_update(params, normal, normal, -2.5e-7 * normal, s) == ContactEvent::none);
    CHECK(s.sn == Approx(params.kn * 1.5e-7).epsilon(1e-9));
    for (int step = 0; step < 50; ++step) {
      CHECK(contact_update(params, normal, normal, 1e-8 * t, s) == ContactEvent::none);
      CHECK(s.ts.norm() <= s.sn * s.tan_residual_friction * (1.0 + 1e-15));
    }
    CHECK(s.ts.norm() == Approx(s.sn * std::tan(6.0 * deg)).epsilon(1e-12));
    CHECK(s.ts.dot(t) < 0.0);  // against the slip of B
    CHECK(s.state == state);
    // Re-opening releases everything.
    CHECK(contact_update(params, normal, normal, 3e-7 * normal, s) == ContactEvent::none);
    CHECK(s.sn == 0.0);
    CHECK(s.ts.isZero(0.0));
  }
}

TEST_CASE("contact_law: a crack carries compression only once its faces overlap again",
          "[kernels][fast]") {
  // Two points A and B of a twin pair, moved along random paths; the crack's normal stress must
  // follow the geometric overlap -(x_B - x_A) . n at every step, however far it opened before.
  std::mt19937 rng(41);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Eigen::Vector3d t = tangent(normal);
  for (const ContactState state : {ContactState::broken_tension, ContactState::unbonded}) {
    INFO("state " << static_cast<int>(state));
    ContactStress s = intact();
    if (state == ContactState::broken_tension) {
      // Break it in tension first: the opening at the break stays in the gap.
      const Eigen::Vector3d pull = (1.01 * s.tensile_strength / params.kn) * normal;
      REQUIRE(contact_update(params, normal, normal, pull, s) == ContactEvent::broke_tension);
    } else {
      s.state = state;
      s.tensile_strength = s.cohesion = 0.0;
      s.tan_friction = s.tan_residual_friction;
    }
    Eigen::Vector3d xa = Eigen::Vector3d::Zero();
    Eigen::Vector3d xb = s.gap * normal;
    int closed = 0, open = 0;
    for (int step = 0; step < 2000; ++step) {
      // Wide excursions: the gap swings by +-0.4 um about its start, with slip.
      const double phase = std::cos(step * 0.01);
      const Eigen::Vector3d dub = (4e-9 * phase + 3e-10 * u(rng)) * normal + 1e-9 * u(rng) * t;
      const Eigen::Vector3d dua = 1e-10 * Eigen::Vector3d(u(rng), u(rng), u(rng));
      xb += dub;
      xa += dua;
      REQUIRE(contact_update(params, normal, normal, dub - dua, s) == ContactEvent::none);
      const double geometric_gap = (xb - xa).dot(normal);
      CHECK(s.gap == Approx(geometric_gap).margin(1e-18));
      const double expected = std::max(0.0, -params.kn * geometric_gap);
      CHECK(s.sn == Approx(expected).margin(1e-6));  // Pa
      if (geometric_gap < 0.0) {
        ++closed;
      } else {
        ++open;
        CHECK(s.ts.isZero(0.0));
      }
    }
    CHECK(closed > 100);
    CHECK(open > 100);
  }
}

TEST_CASE("contact_law: shear peaks at c + sn tan(phi), slides at sn tan(phi_r)",
          "[kernels][fast]") {
  ContactStress s = intact();
  const double sn0 = 10e6;
  CHECK(contact_update(params, normal, normal, -(sn0 / params.kn) * normal, s) ==
        ContactEvent::none);
  CHECK(s.sn == Approx(sn0).epsilon(1e-14));
  const double peak = s.cohesion + sn0 * s.tan_friction;
  const double residual = sn0 * std::tan(6.0 * deg);
  CHECK(shear_strength(s) == Approx(peak).epsilon(1e-15));

  // 1000 increments reach (1 - 1e-10) of the peak, the next one passes it.
  const Eigen::Vector3d t = tangent(normal);
  const Eigen::Vector3d slip = (peak / params.ks / 1000.0) * (1.0 - 1e-10) * t;
  double largest = 0.0;
  for (int step = 1; step <= 1000; ++step) {
    REQUIRE(contact_update(params, normal, normal, slip, s) == ContactEvent::none);
    largest = std::max(largest, s.ts.norm());
  }
  CHECK(largest == Approx(peak).epsilon(1e-9));
  CHECK(largest < peak);
  CHECK(s.state == ContactState::intact);
  CHECK(contact_update(params, normal, normal, slip, s) == ContactEvent::broke_shear);
  CHECK(s.state == ContactState::broken_shear);
  CHECK(s.tensile_strength == 0.0);
  CHECK(s.cohesion == 0.0);
  CHECK(s.ts.norm() == Approx(residual).epsilon(1e-9));
  CHECK(s.sn == Approx(sn0).epsilon(1e-14));  // no dilation
  CHECK(shear_strength(s) == Approx(residual).epsilon(1e-15));

  // Sliding on: the residual holds, against the slip, in the plane.
  for (int step = 0; step < 100; ++step) {
    REQUIRE(contact_update(params, normal, normal, slip, s) == ContactEvent::none);
    CHECK(s.ts.norm() == Approx(residual).epsilon(1e-9));
  }
  CHECK(s.ts.normalized().dot(-t) == Approx(1.0).epsilon(1e-12));
  CHECK(std::abs(s.ts.dot(normal)) <= 1e-12 * residual);
  // Reversing the slip unloads elastically first.
  CHECK(contact_update(params, normal, normal, -slip, s) == ContactEvent::none);
  CHECK(s.ts.norm() == Approx(residual - params.ks * slip.norm()).epsilon(1e-9));

  // Under tension below T friction gives no strength: shear fails at c, then the crack is open.
  ContactStress pulled = intact();
  CHECK(contact_update(params, normal, normal, (3e6 / params.kn) * normal, pulled) ==
        ContactEvent::none);
  CHECK(shear_strength(pulled) == pulled.cohesion);
  CHECK(contact_update(params, normal, normal, (pulled.cohesion * 1.001 / params.ks) * t, pulled) ==
        ContactEvent::broke_shear);
  CHECK(pulled.sn == 0.0);
  CHECK(pulled.ts.isZero(0.0));
}

TEST_CASE("contact_law: the shear stress follows a rotating plane", "[kernels][fast]") {
  const double magnitude = 2e6;
  std::mt19937 rng(31);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  SECTION("one rotation about an arbitrary axis") {
    for (int trial = 0; trial < 20; ++trial) {
      ContactStress s = intact();
      s.sn = 5e6;
      const Eigen::Vector3d t = tangent(normal);
      s.ts = magnitude * (std::cos(trial) * t + std::sin(trial) * normal.cross(t));
      const Eigen::Vector3d axis = Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
      const Eigen::Vector3d turned = Eigen::AngleAxisd(0.1, axis) * normal;
      CHECK(contact_update(params, normal, turned, Eigen::Vector3d::Zero(), s) ==
            ContactEvent::none);
      CHECK(std::abs(s.ts.dot(turned)) <= 1e-15 * magnitude);
      CHECK(s.ts.norm() == Approx(magnitude).epsilon(1e-14));
      CHECK(s.sn == 5e6);
    }
  }
  SECTION("a tilt of the plane carries the shear with it exactly") {
    const Eigen::Vector3d t = tangent(normal);
    const Eigen::Vector3d ts = magnitude * (0.6 * t + 0.8 * normal.cross(t));
    const Eigen::Vector3d axis = (0.3 * t + normal.cross(t)).normalized();  // in the plane
    const Eigen::Matrix3d r = Eigen::AngleAxisd(0.2, axis).toRotationMatrix();
    const Eigen::Vector3d rotated = rotate_shear(ts, normal, r * normal);
    CHECK((rotated - r * ts).norm() <= 1e-14 * magnitude);
  }
  SECTION("many small random rotations") {
    ContactStress s = intact();
    s.sn = 5e6;
    s.ts = magnitude * tangent(normal);
    Eigen::Vector3d n = normal;
    for (int step = 0; step < 1000; ++step) {
      const Eigen::Vector3d axis = Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
      const Eigen::Vector3d next = (Eigen::AngleAxisd(0.01, axis) * n).normalized();
      REQUIRE(contact_update(params, n, next, Eigen::Vector3d::Zero(), s) == ContactEvent::none);
      n = next;
    }
    CHECK(std::abs(s.ts.dot(n)) <= 1e-14 * magnitude);
    CHECK(s.ts.norm() == Approx(magnitude).epsilon(1e-12));
  }
  SECTION("a reversed normal falls back to projection") {
    const Eigen::Vector3d ts = magnitude * tangent(normal);
    const Eigen::Vector3d rotated = rotate_shear(ts, normal, -normal);
    CHECK((rotated - ts).norm() <= 1e-15 * magnitude);
  }
}

TEST_CASE("contact_law: traction convention, equal and opposite, restoring", "[kernels][fast]") {
  const double area = 2e-6;
  const Eigen::Vector3d t = tangent(normal);
  // A compressed contact pushes B away from A (along +n) and A along -n.
  ContactStress s = intact();
  contact_update(params, normal, normal, -1e-7 * normal, s);
  REQUIRE(s.sn > 0.0);
  const Eigen::Vector3d on_b = contact_traction(s, normal) * area;
  const Eigen::Vector3d on_a = -on_b;
  CHECK(on_b.dot(normal) == Approx(s.sn * area).epsilon(1e-15));
  CHECK(on_a.dot(normal) < 0.0);
  CHECK((on_a + on_b).norm() == 0.0);

  // Shear resists the slip of B; the force on B does negative work on any elastic increment from
  // rest (the springs store energy) and points back along it for a pure opening or slip.
  std::mt19937 rng(32);
  std::uniform_real_distribution<double> u(-1e-7, 1e-7);
  for (int trial = 0; trial < 50; ++trial) {
    ContactStress fresh = intact();
    fresh.tensile_strength = 1e12;  // stay elastic
    fresh.cohesion = 1e12;
    const Eigen::Vector3d du(u(rng), u(rng), u(rng));
    REQUIRE(contact_update(params, normal, normal, du, fresh) == ContactEvent::none);
    const Eigen::Vector3d force_b = contact_traction(fresh, normal) * area;
    const double dun = du.dot(normal);
    const Eigen::Vector3d dus = du - dun * normal;
    CHECK(force_b.dot(du) ==
          Approx(-area * (params.kn * dun * dun + params.ks * dus.squaredNorm())).epsilon(1e-12));
  }
  ContactStress slid = intact();
  contact_update(params, normal, normal, 1e-8 * t, slid);
  CHECK(contact_traction(slid, normal).normalized().dot(-t) == Approx(1.0).epsilon(1e-15));
  ContactStress opened = intact();
  contact_update(params, normal, normal, 1e-8 * normal, opened);
  CHECK(contact_traction(opened, normal).normalized().dot(-normal) == Approx(1.0).epsilon(1e-15));
}
