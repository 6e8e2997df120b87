#pragma once
/// @file creep_calibration.hpp
/// Calibration of the corrosion constants B1 and B2 (shared by tension and shear, as the paper
/// does) to a laboratory's times to failure at several creep stresses (docs/corrosion.md,
/// "Calibration").
///
/// THE SEARCH rests on two facts of the event integrator:
/// - every rate is B1 x exp(B2 s), so at a fixed B2 every time of a run scales exactly as 1/B1:
///   one run per level at any B1 gives ln t_f(B1) = ln t_f(B1_run) + ln B1_run - ln B1, and the B1
///   that fits the levels best in the least-squares sense of ln t_f is a mean: no search;
/// - B2 sets how fast ln t_f falls with the stress. With B1 fitted, the misfit left is the slope of
///   ln t_f against the stress fraction, and B2 is found by a bracketed secant search
///   (secant_search) on that slope, in ln B2.
/// Each evaluation runs every level once (`run(b1, b2, fraction)` returns the time to failure in s,
/// or a non-positive value when the level did not fail). It stops when every level is within
/// `tolerance` (a factor) of its target, or after `max_evaluations` evaluations of B2.

#include <functional>
#include <string>
#include <vector>

namespace gbm::protocols {

/// One laboratory creep test: the stress as a fraction of the UCS, and its time to failure (s).
struct CreepTarget {
  double fraction = 0;
  double time = 0;
};

struct CreepCalibrationSpec {
  /// The lab's times to failure (the paper's section 4.3): 80, 85, 90 and 95 % of the UCS.
  std::vector<CreepTarget> targets = {
      {0.80, 3.14e5}, {0.85, 9.72e4}, {0.90, 4.45e4}, {0.95, 1.60e4}};
  double b1 = 1.8e3;       ///< B1 of the first runs (Pa/s); the paper's 1.8e-3 MPa/s
  double b2 = 3.5e-8;      ///< the first B2 (1/Pa); the paper's
  double b2_second = 0;    ///< the second B2 of the search; 0: 4 x b2
  double tolerance = 1.2;  ///< every level within this factor of its target
  int max_evaluations = 8;
};

/// One run of the calibration.
struct CreepCalibrationRun {
  int evaluation = 0;
  double b1 = 0, b2 = 0;  ///< the constants run (Pa/s, 1/Pa)
  double fraction = 0;
  double time = 0;  ///< its time to failure (s), <= 0 when it did not fail
};

struct CreepCalibrationResult {
  double b1 = 0, b2 = 0;      ///< the fitted constants
  std::vector<double> times;  ///< the fitted times to failure of each target (s)
  double worst = 0;           ///< the largest factor between a fitted and a target time
  bool met = false;           ///< worst <= tolerance
  int evaluations = 0;        ///< evaluations of B2 (each runs every level)
  std::vector<CreepCalibrationRun> runs;
};

/// The time-to-failure misfit of one B2: the runs at b1 and the B1 that fits them.
struct CreepFit {
  double b1 = 0;
  std::vector<double> times;  ///< at the fitted B1
  double slope = 0;           ///< of ln t_f against the fraction, least squares, fitted
  double target_slope = 0;    ///< the targets'
  double worst = 0;           ///< largest factor to a target
  bool failed_all = false;    ///< every level failed
};

/// Fits B1 to the times `times` (s) run at `b1` and evaluates the misfit (pure; see the header).
CreepFit fit_creep_b1(const std::vector<CreepTarget>& targets, const std::vector<double>& times,
                      double b1);

/// Runs one creep test per fraction, every one with the constants b1 (Pa/s) and b2 (1/Pa) in both
/// modes, and returns their times to failure (s) in the fractions' order, <= 0 for a level that
/// did not fail. The levels of one evaluation are independent, so a caller may run them at once
/// (gbm calibrate creep runs them as child processes, or as a Slurm job array).
using CreepLevelsRun =
    std::function<std::vector<double>(double b1, double b2, const std::vector<double>& fractions)>;

/// The search. `run` is called once per evaluation (a value of B2) with every level;
/// `log(run)` after it, once per level. @throws InputError for an empty or impossible target list
/// (fractions outside (0, 1), times not positive, fewer than two levels for B2), non-positive B1
/// or B2, or a tolerance not above 1; std::logic_error for a `run` that returns another number of
/// times than it was given levels.
CreepCalibrationResult calibrate_creep(
    const CreepCalibrationSpec& spec, const CreepLevelsRun& run,
    const std::function<void(const CreepCalibrationRun&)>& log = {});

/// The same search with one run per call, level after level.
CreepCalibrationResult calibrate_creep(
    const CreepCalibrationSpec& spec,
    const std::function<double(double b1, double b2, double fraction)>& run,
    const std::function<void(const CreepCalibrationRun&)>& log = {});

}  // namespace gbm::protocols
