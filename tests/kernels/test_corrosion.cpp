// Tests of kernels/corrosion.hpp: the degradation rate of the paper's Eqs. 4-8, the closed-form
// time to failure at constant stress, and the strength loss over a step.

#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include <catch2/catch.hpp>

#include "kernels/corrosion.hpp"

namespace {

using gbm::kernels::corrode;
using gbm::kernels::CorrosionLaw;
using gbm::kernels::degradation_rate;
using gbm::kernels::reaction_stress;
using gbm::kernels::ReactionStress;
using gbm::kernels::time_to_failure;

constexpr double deg = std::numbers::pi / 180.0;
constexpr double never = std::numeric_limits<double>::infinity();

/// The paper's UCS-specimen values (B1 1.8e-3 MPa/s, B2 3.5e-8 1/Pa) for tension, and a shear
/// law of its own so that the two modes can be told apart.
const CorrosionLaw law{1.8e3, 3.5e-8, 4.0e3, 1.0e-7};

}  // namespace

TEST_CASE("reaction-site stresses: tension is -sn, shear is |ts| above friction under compression",
          "[kernels][corrosion][fast]") {
  const double tan_phi = std::tan(27 * deg);
  // Tension: no friction term (the Coulomb line is cut at sn = 0).
  const ReactionStress t = reaction_stress(-2e6, 3e6, tan_phi);
  CHECK(t.tension == 2e6);
  CHECK(t.shear == 3e6);
  // Compression: Eq. 8's effective shear, tau - sn tan(phi); the tension is negative.
  const ReactionStress c = reaction_stress(4e6, 5e6, tan_phi);
  CHECK(c.tension == -4e6);
  CHECK(c.shear == Approx(5e6 - 4e6 * tan_phi).epsilon(1e-15));
  // Friction above the shear: a negative driving stress.
  CHECK(reaction_stress(10e6, 1e6, tan_phi).shear < 0);
}

TEST_CASE("each branch of Eqs. 5-8 against its formula, with its threshold",
          "[kernels][corrosion][fast]") {
  const double s0 = 1.4e6;  // the two-block tension run's threshold
  SECTION("tension alone (Eq. 5)") {
    const ReactionStress s{2.2e6, 0.0};
    CHECK(degradation_rate(law, s, s0, s0) == law.b1_tension * std::exp(law.b2_tension * 2.2e6));
  }
  SECTION("shear alone (Eq. 6), and under compression with the stress above friction (Eq. 8)") {
    CHECK(degradation_rate(law, {0.0, 3.6e6}, s0, s0) ==
          law.b1_shear * std::exp(law.b2_shear * 3.6e6));
    const double tan_phi = std::tan(27 * deg);
    const ReactionStress c = reaction_stress(2e6, 6e6, tan_phi);
    CHECK(degradation_rate(law, c, s0, s0) ==
          law.b1_shear * std::exp(law.b2_shear * (6e6 - 2e6 * tan_phi)));
  }
  SECTION("tension and shear add (Eq. 7)") {
    const ReactionStress s{2.2e6, 3.6e6};
    CHECK(degradation_rate(law, s, s0, s0) == law.b1_tension * std::exp(law.b2_tension * 2.2e6) +
                                                  law.b1_shear * std::exp(law.b2_shear * 3.6e6));
    // A mode below its own threshold drops out; the other still acts.
    CHECK(degradation_rate(law, s, 2.3e6, s0) == law.b1_shear * std::exp(law.b2_shear * 3.6e6));
    CHECK(degradation_rate(law, s, s0, 3.7e6) == law.b1_tension * std::exp(law.b2_tension * 2.2e6));
  }
  SECTION("the threshold: zero below it, active at it (s0 <= s)") {
    CHECK(degradation_rate(law, {std::nextafter(s0, 0.0), 0.0}, s0, s0) == 0.0);
    CHECK(degradation_rate(law, {s0, 0.0}, s0, s0) > 0.0);
    CHECK(degradation_rate(law, {0.0, std::nextafter(s0, 0.0)}, s0, s0) == 0.0);
    CHECK(degradation_rate(law, {0.0, s0}, s0, s0) > 0.0);
  }
  SECTION("no positive stress, no corrosion, even with a zero threshold") {
    CHECK(degradation_rate(law, {-5e6, -1e6}, 0.0, 0.0) == 0.0);
    CHECK(degradation_rate(law, {0.0, 0.0}, 0.0, 0.0) == 0.0);
  }
  SECTION("corrosion off (B1 = 0) gives no rate at any stress") {
    CHECK(degradation_rate(CorrosionLaw{}, {3e6, 20e6}, 0.0, 0.0) == 0.0);
  }
}

TEST_CASE("a corroding sub-contact at constant stress fails at t = (S0 - s) / v_D",
          "[kernels][corrosion][fast]") {
  const double T = 3.6e6, c = 20e6;
  SECTION("in tension") {
    const ReactionStress s{2.2e6, 0.0};
    const double v = degradation_rate(law, s, 1.4e6, 1.4e6);
    CHECK(time_to_failure(s, T, c, v) == (T - 2.2e6) / v);
  }
  SECTION("in shear, and the earlier of two modes when both act") {
    const ReactionStress shear{0.0, 15e6};
    const double vs = degradation_rate(law, shear, 1e6, 1e6);
    CHECK(time_to_failure(shear, T, c, vs) == (c - 15e6) / vs);
    // Tension margin 1.4 MPa, shear margin 5 MPa: tension first.
    const ReactionStress both{2.2e6, 15e6};
    const double v = degradation_rate(law, both, 1e6, 1e6);
    CHECK(time_to_failure(both, T, c, v) == (T - 2.2e6) / v);
    // Shear margin 0.5 MPa: shear first.
    const ReactionStress close{2.2e6, 19.5e6};
    const double w = degradation_rate(law, close, 1e6, 1e6);
    CHECK(time_to_failure(close, T, c, w) == (c - 19.5e6) / w);
  }
  SECTION("at or past its strength: now; below the thresholds or unstressed: never") {
    CHECK(time_to_failure({3.6e6, 0.0}, T, c, 1.0) == 0.0);
    CHECK(time_to_failure({0.0, 25e6}, T, c, 0.0) == 0.0);
    CHECK(time_to_failure({2.2e6, 0.0}, T, c, 0.0) == never);
    CHECK(time_to_failure({-1e6, -1e6}, T, c, 1e3) == never);
  }
  SECTION("stepping the strength down meets the closed form") {
    const ReactionStress s{2.2e6, 0.0};
    const double v = degradation_rate(law, s, 1.4e6, 1.4e6);
    const double tf = time_to_failure(s, T, c, v);
    std::vector<double> t{T}, co{c};
    const std::vector<double> rate{v};
    const int steps = 1000;
    const double dt = tf / steps;
    for (int k = 0; k < steps - 1; ++k) corrode(t, co, rate, dt);
    CHECK(t[0] > s.tension);  // one step before the failure time: still above the stress
    corrode(t, co, rate, dt);
    CHECK(t[0] == Approx(s.tension).epsilon(1e-9));
    CHECK(c - co[0] == Approx(T - t[0]).epsilon(1e-12));  // c fell by as much as T
  }
}

TEST_CASE("every rate is proportional to B1: doubling B1 halves the time to failure exactly",
          "[kernels][corrosion][fast]") {
  CorrosionLaw twice = law;
  twice.b1_tension *= 2;
  twice.b1_shear *= 2;
  for (const ReactionStress s : {ReactionStress{2.2e6, 0.0}, ReactionStress{0.0, 15e6},
                                 ReactionStress{2.9e6, 17e6}, ReactionStress{1.5e6, 1.5e6}}) {
    const double v1 = degradation_rate(law, s, 1.4e6, 1.4e6);
    const double v2 = degradation_rate(twice, s, 1.4e6, 1.4e6);
    CHECK(v2 == 2 * v1);
    CHECK(time_to_failure(s, 3.6e6, 20e6, v2) == 0.5 * time_to_failure(s, 3.6e6, 20e6, v1));
  }
}

TEST_CASE("corrode never takes a strength below zero and leaves items at rate 0 alone",
          "[kernels][corrosion][fast]") {
  std::vector<double> T{1e6, 5e6, 2e6}, c{10e6, 0.5e6, 3e6};
  const std::vector<double> rate{1e3, 1e3, 0.0};
  corrode(T, c, rate, 2e3);  // a loss of 2 MPa
  CHECK(T[0] == 0.0);
  CHECK(c[0] == 8e6);
  CHECK(T[1] == 3e6);
  CHECK(c[1] == 0.0);
  CHECK(T[2] == 2e6);
  CHECK(c[2] == 3e6);
}

TEST_CASE(
    "The corrosion law at a temperature and humidity: Arrhenius B1, B2 = v+ / (R T), water "
    "activity to its order",
    "[kernels][fast]") {
  using namespace gbm::kernels;
  const CorrosionLaw ref{1.8e3, 3.5e-8, 900.0, 2.0e-8};
  CorrosionEnvironment e;  // 20 degC, humidity 1: the reference itself, bit for bit
  const CorrosionLaw same = law_at(ref, e);
  CHECK(same.b1_tension == ref.b1_tension);
  CHECK(same.b2_tension == ref.b2_tension);
  CHECK(same.b1_shear == ref.b1_shear);
  CHECK(same.b2_shear == ref.b2_shear);
  // 60 degC with 60 kJ/mol: B1 x exp(-(Ea / R)(1 / T - 1 / T_ref)), B2 x T_ref / T.
  e.temperature = 333.15;
  e.activation_energy = 60e3;
  const CorrosionLaw hot = law_at(ref, e);
  const double factor = std::exp(-60e3 / gas_constant * (1.0 / 333.15 - 1.0 / 293.15));
  CHECK(factor == Approx(19.2).epsilon(0.01));  // about 19 times faster
  CHECK(hot.b1_tension == Approx(1.8e3 * factor).epsilon(1e-12));
  CHECK(hot.b1_shear == Approx(900.0 * factor).epsilon(1e-12));
  CHECK(hot.b2_tension == Approx(3.5e-8 * 293.15 / 333.15).epsilon(1e-12));
  // Half the humidity at order 1 halves B1, and leaves B2.
  e.temperature = 293.15;
  e.humidity = 0.5;
  const CorrosionLaw dry = law_at(ref, e);
  CHECK(dry.b1_tension == Approx(0.9e3).epsilon(1e-12));
  CHECK(dry.b2_tension == ref.b2_tension);
  e.humidity_order = 2.0;
  CHECK(law_at(ref, e).b1_tension == Approx(0.45e3).epsilon(1e-12));
  // The activation form: the quantities themselves; at T_ref it gives back the reference law
  // whose quantities they are.
  CorrosionEnvironment a;
  a.activation = true;
  a.activation_energy = 50e3;
  a.surface_term = 10e3;
  const double rt = gas_constant * 293.15;
  a.prefactor_tension = 1.8e3 * std::exp(60e3 / rt);
  a.prefactor_shear = 900.0 * std::exp(60e3 / rt);
  a.activation_volume_tension = 3.5e-8 * rt;
  a.activation_volume_shear = 2.0e-8 * rt;
  const CorrosionLaw back = law_at(CorrosionLaw{}, a);
  CHECK(back.b1_tension == Approx(1.8e3).epsilon(1e-9));
  CHECK(back.b1_shear == Approx(900.0).epsilon(1e-9));
  CHECK(back.b2_tension == Approx(3.5e-8).epsilon(1e-12));
  // ... and at 60 degC the reference form's law.
  a.temperature = 333.15;
  const CorrosionLaw ahot = law_at(CorrosionLaw{}, a);
  CHECK(ahot.b1_tension == Approx(hot.b1_tension).epsilon(1e-9));
  CHECK(ahot.b2_tension == Approx(hot.b2_tension).epsilon(1e-12));
}
