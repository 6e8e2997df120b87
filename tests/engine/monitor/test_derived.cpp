// Tests of engine/monitor/derived: peak, moduli and Poisson's ratio of known curves.

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

#include "engine/monitor/derived.hpp"

using namespace gbm;

TEST_CASE("A linear curve with a peak gives its modulus, Poisson's ratio and peak",
          "[monitor][fast]") {
  // Linear to 50 MPa at E = 12 GPa, nu = 0.25, then softening.
  const double E = 12e9, nu = 0.25;
  std::vector<double> stress, axial, lateral;
  for (int i = 0; i <= 100; ++i) {
    const double s = 0.5e6 * i;
    stress.push_back(s);
    axial.push_back(s / E);
    lateral.push_back(-nu * s / E);
  }
  for (int i = 1; i <= 20; ++i) {
    stress.push_back(50e6 - 1.5e6 * i);
    axial.push_back(axial.back() + 1e-5);
    lateral.push_back(lateral.back() - 1e-5);
  }
  const auto p = monitor::compression_properties(stress, axial, lateral);
  REQUIRE(p.valid);
  CHECK(p.peak == 50e6);
  CHECK(p.peak_index == 100);
  CHECK(p.strain_at_peak == Approx(50e6 / E));
  CHECK(p.young_secant == Approx(E).epsilon(1e-9));
  CHECK(p.young_tangent == Approx(E).epsilon(1e-9));
  CHECK(p.poisson == Approx(nu).epsilon(1e-9));
  CHECK(monitor::past_peak(stress, 0.7));
  CHECK_FALSE(monitor::past_peak(stress, 0.2));
}

TEST_CASE("A stiffening curve gives a tangent above its secant", "[monitor][fast]") {
  // Crack closure: stress = k strain^2 has tangent 2x the secant slope locally.
  std::vector<double> stress, axial, lateral;
  for (int i = 0; i <= 200; ++i) {
    const double e = 1e-5 * i;
    axial.push_back(e);
    stress.push_back(1e15 * e * e);
    lateral.push_back(-0.2 * e);
  }
  const auto p = monitor::compression_properties(stress, axial, lateral);
  REQUIRE(p.valid);
  CHECK(p.young_tangent > p.young_secant);
  CHECK(p.poisson == Approx(0.2).epsilon(1e-9));
}

TEST_CASE("A series too short for the moduli is not valid", "[monitor][fast]") {
  const std::vector<double> one{1.0};
  CHECK_FALSE(monitor::compression_properties(one, one, one).valid);
  const std::vector<double> falling{5, 4, 3}, strain{0, 1e-4, 2e-4};
  CHECK_FALSE(monitor::compression_properties(falling, strain, strain).valid);
}

TEST_CASE("A creep curve gives its minimum strain rate and its three phases", "[monitor][fast]") {
  // Primary (a saturating term), secondary (a steady rate r) and tertiary (a term that runs away
  // at tf) creep, sampled at log-spaced times as the event integrator's steps fall.
  const double tf = 1e5, tau = 1e3, A = 1e-4, r = 1e-10, B = 0.025;
  const auto strain = [&](double t) {
    return 3e-3 + A * (1 - std::exp(-t / tau)) + r * t + B / (tf - t) - B / tf;
  };
  std::vector<double> t{0.0}, e{strain(0)};
  for (double x = 1; x < 0.999 * tf; x *= 1.02) {
    t.push_back(x);
    e.push_back(strain(x));
  }
  const monitor::CreepCurve c = monitor::creep_curve(t, e, tf);
  REQUIRE(c.valid);
  // The true minimum of A/tau exp(-t/tau) + r + B/(tf-t)^2 lies near t = 2e4, at about 1.04 r.
  CHECK(c.min_rate == Approx(1.04 * r).epsilon(0.15));
  CHECK(c.min_rate_time > 5e3);
  CHECK(c.min_rate_time < 5e4);
  CHECK(c.primary_end < c.min_rate_time);
  CHECK(c.primary_end > tau);
  CHECK(c.tertiary_start > c.min_rate_time);
  CHECK(c.tertiary_start < tf);
  // Where the rate has doubled from the minimum: B/(tf-t)^2 = r at t = tf - sqrt(B/r).
  CHECK(c.tertiary_start == Approx(tf - std::sqrt(B / r)).epsilon(0.1));
  // The mean rate over 10-90 % of tf is the curve's secant there.
  const double secant = (strain(0.9 * tf) - strain(0.1 * tf)) / (0.8 * tf);
  CHECK(c.mean_rate == Approx(secant).epsilon(0.02));
  CHECK(c.mean_rate > c.min_rate);
  // The creep before the runaway: the strain at 0.98 tf, interpolated between the records, less
  // the first record's. Against the closed form it is high by the chord's error over one 2 %
  // step of a curve that bends up there (a convex curve's chord lies above it): within 5 %.
  const double at = monitor::runaway_fraction * tf;
  CHECK(c.creep_strain == Approx(monitor::value_at(t, e, at) - e.front()).epsilon(1e-12));
  CHECK(c.creep_strain == Approx(strain(at) - strain(0)).epsilon(0.05));
  CHECK(c.creep_strain >= strain(at) - strain(0));
  const std::size_t k =
      static_cast<std::size_t>(std::upper_bound(t.begin(), t.end(), at) - t.begin());
  REQUIRE(k > 0);
  REQUIRE(k < t.size());
  CHECK(monitor::value_at(t, e, at) ==
        Approx(e[k - 1] + (e[k] - e[k - 1]) * (at - t[k - 1]) / (t[k] - t[k - 1])).epsilon(1e-12));
  CHECK(monitor::value_at(t, e, t[k]) == e[k]);
  CHECK(monitor::value_at(t, e, -1.0) == e.front());
  CHECK(monitor::value_at(t, e, 2 * tf) == e.back());
  CHECK(monitor::value_at(std::vector<double>{}, std::vector<double>{}, 1.0) == 0.0);

  // A curve that never accelerates has no tertiary phase before its end.
  std::vector<double> flat;
  for (const double x : t) flat.push_back(3e-3 + A * (1 - std::exp(-x / tau)) + r * x);
  const monitor::CreepCurve d = monitor::creep_curve(t, flat, t.back());
  REQUIRE(d.valid);
  CHECK(d.min_rate == Approx(r).epsilon(0.05));
  CHECK(d.tertiary_start == t.back());
  // Over 10-90 % of the curve, the primary creep (tau = end / 100 here) is spent: the mean
  // rate is the steady one.
  CHECK(d.mean_rate ==
        Approx(r + A / (0.8 * t.back()) *
                       (std::exp(-0.1 * t.back() / tau) - std::exp(-0.9 * t.back() / tau)))
            .epsilon(0.01));

  // No positive rate, no curve.
  const std::vector<double> zero(t.size(), 1e-3);
  CHECK_FALSE(monitor::creep_curve(t, zero, t.back()).valid);
}

TEST_CASE("A creep curve's rates over fixed windows are not fooled by jitter in the strain",
          "[monitor][fast]") {
  // A steady creep rate r under a servo whose jitter adds +-d to the strain at every record
  // (d = 50 r x the record interval): over windows of end / 20 the least-squares rate is r within
  // its standard error, which the scatter sets.
  const double r = 1e-10, step = 100, end = 1e6, d = 50 * r * step;
  std::vector<double> t, e;
  for (double x = 0; x <= end; x += step) {
    t.push_back(x);
    const double jitter = (static_cast<long>(x / step) % 2 == 0 ? 1 : -1) * d;
    e.push_back(3e-3 + r * x + jitter);
  }
  const monitor::CreepCurve c = monitor::creep_curve(t, e, end);
  REQUIRE(c.valid);
  CHECK(c.windows == 20);
  CHECK(c.window_rate.size() == 20);
  CHECK(c.min_rate_error > 0);
  CHECK(std::abs(c.min_rate - r) <= 3 * c.min_rate_error);
  CHECK(c.min_rate == Approx(r).epsilon(0.1));
  for (std::size_t k = 0; k < c.windows; ++k) CHECK(c.window_rate[k] == Approx(r).epsilon(0.15));
  // The first window's rate, the start of the hold.
  CHECK(c.initial_rate == Approx(r).epsilon(0.15));
}

TEST_CASE("A creep curve's minimum rate passes over windows whose rate is within its error",
          "[monitor][fast]") {
  // A steady rate r with one window of large scatter whose slope happens to be small: the
  // minimum is taken over the windows that stand clear of their errors.
  const double r = 1e-10, step = 100, end = 1e6;
  std::vector<double> t, e;
  for (double x = 0; x <= end; x += step) {
    t.push_back(x);
    double v = 3e-3 + r * x;
    // Window 5 (2.5e5 to 3e5 s): noise of 100 times the rate's rise over a record interval, and
    // a flat trend there.
    if (x > 2.5e5 && x < 3e5)
      v = 3e-3 + r * 2.5e5 + (static_cast<long>(x / step) % 2 ? 1 : -1) * 1e-6;
    e.push_back(v);
  }
  const monitor::CreepCurve c = monitor::creep_curve(t, e, end);
  REQUIRE(c.valid);
  CHECK(c.min_rate == Approx(r).epsilon(0.2));
  CHECK(c.min_rate > 2 * c.min_rate_error);
}

TEST_CASE("A crack front's 10 % and 90 % points are the breakages that reach those shares",
          "[monitor][fast]") {
  // Ten intact sub-contacts breaking one a second from 1 s, given out of order: 10 % is the
  // first breakage, 90 % the ninth.
  const std::vector<double> times{5, 1, 9, 3, 2, 10, 4, 8, 7, 6};
  const monitor::CrackFront f = monitor::crack_front(times, 10, 20.0);
  CHECK(f.t10 == 1.0);
  CHECK(f.t90 == 9.0);
  CHECK(f.spread == Approx(0.4));
  // 255 intact (the notched tension face): the 26th and the 230th breakage.
  std::vector<double> many(255);
  for (std::size_t i = 0; i < many.size(); ++i) many[i] = static_cast<double>(i + 1);
  const monitor::CrackFront g = monitor::crack_front(many, 255, 1000.0);
  CHECK(g.t10 == 26.0);
  CHECK(g.t90 == 230.0);
  // A face that breaks at once has no spread.
  const monitor::CrackFront once = monitor::crack_front(std::vector<double>(10, 7.0), 10, 7.0);
  CHECK(once.spread == 0.0);
  // Points the run did not reach, no time to failure, or no face: NaN.
  const monitor::CrackFront part = monitor::crack_front(std::vector<double>{1, 2, 3}, 10, 5.0);
  CHECK(part.t10 == 1.0);
  CHECK(std::isnan(part.t90));
  CHECK(std::isnan(part.spread));
  CHECK(std::isnan(monitor::crack_front(times, 10, 0.0).spread));
  CHECK(std::isnan(monitor::crack_front({}, 0, 1.0).t10));
}

TEST_CASE("The envelope fits return the Mohr-Coulomb and Hoek-Brown constants they were made of",
          "[monitor][fast]") {
  using namespace gbm;
  const std::vector<double> s3{0.0, 5e6, 10e6, 20e6, 40e6};
  // Mohr-Coulomb: sigma1 = 50 MPa + 4 sigma3, so sin phi = 3 / 5 and c = 50 / (2 x 2) MPa.
  std::vector<double> s1;
  for (const double p : s3) s1.push_back(50e6 + 4.0 * p);
  const monitor::MohrCoulombFit mc = monitor::mohr_coulomb_fit(s3, s1);
  REQUIRE(mc.valid);
  CHECK(mc.ucs == Approx(50e6));
  CHECK(mc.slope == Approx(4.0));
  CHECK(mc.friction_angle == Approx(std::asin(0.6)));
  CHECK(mc.cohesion == Approx(12.5e6));
  CHECK(mc.r2 == Approx(1.0));
  // Hoek-Brown of intact rock with sigma_ci = 60 MPa and m_i = 15.
  std::vector<double> hb1;
  for (const double p : s3) hb1.push_back(p + 60e6 * std::sqrt(15.0 * p / 60e6 + 1.0));
  const monitor::HoekBrownFit hb = monitor::hoek_brown_fit(s3, hb1);
  REQUIRE(hb.valid);
  CHECK(hb.ucs == Approx(60e6));
  CHECK(hb.m_i == Approx(15.0));
  // One pressure, or an envelope that does not rise: no fit.
  CHECK_FALSE(monitor::mohr_coulomb_fit(std::vector<double>{1e6, 1e6}, s1).valid);
  const std::vector<double> flat{50e6, 50e6, 50e6, 50e6, 50e6};
  CHECK_FALSE(monitor::mohr_coulomb_fit(s3, flat).valid);
}

TEST_CASE("The onset of dilatancy is the largest compaction up to the peak", "[monitor][fast]") {
  using namespace gbm;
  const std::vector<double> stress{0, 10, 20, 30, 40, 35};
  const std::vector<double> volumetric{0, 1e-4, 2e-4, 2.5e-4, 2e-4, -1e-3};
  const monitor::DilatancyOnset d = monitor::dilatancy_onset(stress, volumetric, 4);
  REQUIRE(d.valid);
  CHECK(d.index == 3);
  CHECK(d.stress == 30);
  CHECK(d.volumetric_strain == 2.5e-4);
  // Only the records up to the peak count.
  CHECK(monitor::dilatancy_onset(stress, volumetric, 1).index == 1);
  CHECK_FALSE(monitor::dilatancy_onset({}, {}, 0).valid);
}
