// Tests of engine/protocols/creep_calibration: the fit of B1 and B2 on synthetic creep laws.

#include <catch2/catch.hpp>

#include <cmath>
#include <functional>
#include <vector>

#include "engine/core/diagnostics.hpp"
#include "engine/protocols/creep_calibration.hpp"

using namespace gbm;

namespace {

/// A synthetic specimen whose times to failure follow ln t = ln(A / B1) - B2 S f + q f^2: exact
/// 1/B1 scaling (as the event integrator's), a slope set by B2, and some curvature the fit
/// cannot remove.
struct Synthetic {
  double a = 1.0e3, s = 4.0e7, q = 0.0;
  int runs = 0;
  double operator()(double b1, double b2, double f) {
    ++runs;
    return a / b1 * std::exp(-b2 * s * f + q * f * f);
  }
};

}  // namespace

TEST_CASE("B1 is fitted in closed form from runs at any B1", "[creep][fast]") {
  const std::vector<protocols::CreepTarget> targets{{0.8, 3.0e5}, {0.9, 3.0e4}};
  // Runs at B1 = 1 that are 10 times too long at both levels: B1 must be 10 times larger.
  const protocols::CreepFit f = protocols::fit_creep_b1(targets, {3.0e6, 3.0e5}, 1.0);
  CHECK(f.b1 == Approx(10.0));
  CHECK(f.times[0] == Approx(3.0e5));
  CHECK(f.times[1] == Approx(3.0e4));
  CHECK(f.worst == Approx(1.0));
  CHECK(f.slope == Approx(f.target_slope));
  CHECK(f.target_slope == Approx(std::log(0.1) / 0.1));
  // A level that did not fail leaves the fit to the others and counts as a miss.
  const protocols::CreepFit g = protocols::fit_creep_b1(targets, {3.0e6, 0.0}, 1.0);
  CHECK(g.b1 == Approx(10.0));
  CHECK_FALSE(g.failed_all);
  CHECK(std::isinf(g.worst));
}

TEST_CASE("The calibration recovers the B1 and B2 that made the lab's times", "[creep][fast]") {
  Synthetic model;
  const double b1 = 2.0e-3, b2 = 3.0e-7;
  protocols::CreepCalibrationSpec spec;
  spec.targets.clear();
  for (const double f : {0.8, 0.85, 0.9, 0.95}) spec.targets.push_back({f, model(b1, b2, f)});
  model.runs = 0;
  spec.b1 = 1.8e3;  // far from the answer
  spec.b2 = 3.5e-8;
  spec.tolerance = 1.01;
  std::vector<protocols::CreepCalibrationRun> log;
  const protocols::CreepCalibrationResult r = protocols::calibrate_creep(
      spec, std::ref(model), [&](const protocols::CreepCalibrationRun& x) { log.push_back(x); });
  CHECK(r.met);
  CHECK(r.b2 == Approx(b2).epsilon(0.02));
  CHECK(r.b1 == Approx(b1).epsilon(0.1));
  CHECK(r.worst <= 1.01);
  // Every level is run once per evaluation, and every run is logged.
  CHECK(model.runs == 4 * r.evaluations);
  CHECK(log.size() == static_cast<std::size_t>(model.runs));
  CHECK(r.evaluations <= spec.max_evaluations);
}

TEST_CASE("The calibration with the paper's lab times meets a factor 1.5 on a curved law",
          "[creep][fast]") {
  Synthetic model;
  model.q = 4.0;  // ln t curves against the stress: no B2 fits every level exactly
  protocols::CreepCalibrationSpec spec;  // the paper's targets
  const protocols::CreepCalibrationResult r = protocols::calibrate_creep(spec, model);
  CHECK(r.worst <= 1.5);
  REQUIRE(r.times.size() == spec.targets.size());
  for (std::size_t i = 0; i < spec.targets.size(); ++i)
    CHECK(r.times[i] / spec.targets[i].time == Approx(1.0).margin(0.5));
}

TEST_CASE("Impossible calibration targets are refused", "[creep][fast]") {
  Synthetic model;
  protocols::CreepCalibrationSpec spec;
  spec.targets = {{0.8, 3e5}};
  CHECK_THROWS_AS(protocols::calibrate_creep(spec, std::ref(model)), InputError);
  spec = {};
  spec.targets[0].fraction = 1.2;
  CHECK_THROWS_AS(protocols::calibrate_creep(spec, std::ref(model)), InputError);
  spec = {};
  spec.tolerance = 1.0;
  CHECK_THROWS_AS(protocols::calibrate_creep(spec, std::ref(model)), InputError);
  spec = {};
  spec.b2 = 0;
  CHECK_THROWS_AS(protocols::calibrate_creep(spec, std::ref(model)), InputError);
  CHECK(model.runs == 0);
}
