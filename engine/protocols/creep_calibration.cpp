/// @file creep_calibration.cpp
/// B1 and B2 fitted to a laboratory's times to failure.

#include "engine/protocols/creep_calibration.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "engine/core/diagnostics.hpp"
#include "engine/protocols/calibration.hpp"
#include "engine/protocols/protocol.hpp"

namespace gbm::protocols {

namespace {

/// Least-squares slope of y against x.
double slope(const std::vector<double>& x, const std::vector<double>& y) {
  const double n = static_cast<double>(x.size());
  double mx = 0, my = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    mx += x[i] / n;
    my += y[i] / n;
  }
  double sxy = 0, sxx = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    sxy += (x[i] - mx) * (y[i] - my);
    sxx += (x[i] - mx) * (x[i] - mx);
  }
  return sxx > 0 ? sxy / sxx : 0.0;
}

}  // namespace

CreepFit fit_creep_b1(const std::vector<CreepTarget>& targets, const std::vector<double>& times,
                      double b1) {
  CreepFit f;
  std::vector<double> x, model, lab;
  double shift = 0;  // mean of ln t_run - ln t_lab over the levels that failed
  for (std::size_t i = 0; i < targets.size() && i < times.size(); ++i) {
    if (!(times[i] > 0)) continue;
    x.push_back(targets[i].fraction);
    model.push_back(std::log(times[i]));
    lab.push_back(std::log(targets[i].time));
    shift += model.back() - lab.back();
  }
  f.failed_all = x.size() == targets.size();
  if (x.empty()) {
    f.worst = std::numeric_limits<double>::infinity();
    return f;
  }
  shift /= static_cast<double>(x.size());
  // t scales as 1/B1: multiplying B1 by exp(shift) moves every ln t by -shift.
  f.b1 = b1 * std::exp(shift);
  for (std::size_t i = 0; i < targets.size(); ++i) {
    const bool ran = i < times.size() && times[i] > 0;
    f.times.push_back(ran ? times[i] * std::exp(-shift) : 0.0);
  }
  std::vector<double> fitted;
  for (const double m : model) fitted.push_back(m - shift);
  f.slope = slope(x, fitted);
  f.target_slope = slope(x, lab);
  f.worst = f.failed_all ? 1.0 : std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < x.size(); ++i)
    f.worst = std::max(f.worst, std::exp(std::abs(fitted[i] - lab[i])));
  return f;
}

CreepCalibrationResult calibrate_creep(
    const CreepCalibrationSpec& spec,
    const std::function<double(double b1, double b2, double fraction)>& run,
    const std::function<void(const CreepCalibrationRun&)>& log) {
  return calibrate_creep(
      spec, CreepLevelsRun([&](double b1, double b2, const std::vector<double>& fractions) {
        std::vector<double> times;
        for (const double f : fractions) times.push_back(run(b1, b2, f));
        return times;
      }),
      log);
}

CreepCalibrationResult calibrate_creep(const CreepCalibrationSpec& spec, const CreepLevelsRun& run,
                                       const std::function<void(const CreepCalibrationRun&)>& log) {
  std::vector<Diagnostic> d;
  check_value(d, spec.targets.size() >= 2, "targets", static_cast<double>(spec.targets.size()),
              "levels", ">= 2", "B2 is fitted to the slope of the times against the stress");
  for (const CreepTarget& t : spec.targets) {
    check_value(d, t.fraction > 0 && t.fraction < 1, "targets.fraction", t.fraction,
                "dimensionless", "> 0 and < 1", "a creep stress as a fraction of the UCS");
    check_value(d, t.time > 0 && std::isfinite(t.time), "targets.time", t.time, "time (s)", "> 0",
                "a time to failure");
  }
  check_value(d, spec.b1 > 0 && std::isfinite(spec.b1), "b1", spec.b1, "stress rate (Pa/s)", "> 0",
              "the B1 of the first runs");
  check_value(d, spec.b2 > 0 && std::isfinite(spec.b2), "b2", spec.b2, "inverse stress (1/Pa)",
              "> 0", "the first B2");
  check_value(d, spec.b2_second >= 0 && std::isfinite(spec.b2_second), "b2_second", spec.b2_second,
              "inverse stress (1/Pa)", ">= 0", "the second B2 (0: 4 x b2)");
  check_value(d, spec.tolerance > 1, "tolerance", spec.tolerance, "factor", "> 1",
              "the largest accepted factor between a model's and the lab's time");
  check_value(d, spec.max_evaluations >= 1, "max_evaluations",
              static_cast<double>(spec.max_evaluations), "evaluations", ">= 1",
              "the most B2 values tried");
  if (!d.empty()) throw InputError(std::move(d));

  CreepCalibrationResult result;
  result.worst = std::numeric_limits<double>::infinity();
  double b1 = spec.b1;  // each evaluation runs at the B1 the last one fitted
  auto evaluate = [&](double b2) {
    ++result.evaluations;
    std::vector<double> fractions;
    for (const CreepTarget& t : spec.targets) fractions.push_back(t.fraction);
    const std::vector<double> times = run(b1, b2, fractions);
    if (times.size() != fractions.size()) {
      throw std::logic_error("calibrate_creep: the runs of an evaluation returned " +
                             std::to_string(times.size()) + " times for " +
                             std::to_string(fractions.size()) + " levels");
    }
    for (std::size_t i = 0; i < times.size(); ++i) {
      const CreepCalibrationRun r{result.evaluations, b1, b2, fractions[i], times[i]};
      result.runs.push_back(r);
      if (log) log(r);
    }
    const CreepFit f = fit_creep_b1(spec.targets, times, b1);
    if (f.worst < result.worst) {
      result.worst = f.worst;
      result.b1 = f.b1;
      result.b2 = b2;
      result.times = f.times;
    }
    if (f.b1 > 0) b1 = f.b1;
    return f;
  };
  const double target_slope = fit_creep_b1(
                                  spec.targets,
                                  [&] {
                                    std::vector<double> t;
                                    for (const CreepTarget& x : spec.targets) t.push_back(x.time);
                                    return t;
                                  }(),
                                  1.0)
                                  .target_slope;
  // The search on the slope stops at 2 % of it, or once every level is within the tolerance.
  secant_search(
      [&](double b2) {
        const CreepFit f = evaluate(b2);
        if (f.worst <= spec.tolerance) return target_slope;
        return f.slope;
      },
      target_slope, spec.b2, spec.b2_second > 0 ? spec.b2_second : 4 * spec.b2, 0.02,
      spec.max_evaluations);
  result.met = result.worst <= spec.tolerance;
  return result;
}

}  // namespace gbm::protocols
