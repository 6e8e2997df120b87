#pragma once
/// @file derived.hpp
/// Properties derived from a compression test's series (DESIGN section 10), compression-positive:
/// - peak stress and the axial strain at peak;
/// - E_secant = 0.3 peak / (eps(0.5 peak) - eps(0.2 peak)), the strains found by linear
///   interpolation at the first crossing of each level on the pre-peak branch;
/// - E_tangent: the least-squares slope of stress on axial strain over the pre-peak records with
///   stress in [0.4, 0.6] peak (the secant of the 0.4 and 0.6 crossings when fewer than 3 records);
/// - Poisson's ratio -(eps_l(0.5 peak) - eps_l(0.2 peak)) / (eps_a(0.5 peak) - eps_a(0.2 peak)).
/// Units: stress in Pa, strains dimensionless.

#include <cstddef>
#include <span>

namespace gbm::monitor {

struct CompressionProperties {
  double peak = 0;             ///< peak stress (Pa)
  std::size_t peak_index = 0;  ///< record of the peak
  double strain_at_peak = 0;   ///< axial strain at peak
  double young_secant = 0;     ///< E, secant 20-50 % of peak (Pa)
  double young_tangent = 0;    ///< E, tangent at 50 % of peak (Pa)
  double poisson = 0;          ///< over 20-50 % of peak
  bool valid = false;          ///< false when the series has no pre-peak rise through 50 % of peak
};

/// @param stress axial stress per record (Pa)
/// @param axial axial strain per record
/// @param lateral lateral strain per record (negative in extension)
CompressionProperties compression_properties(std::span<const double> stress,
                                             std::span<const double> axial,
                                             std::span<const double> lateral);

/// What a creep curve (strain against real time at constant stress) shows, the paper's Fig. 10:
/// - strain rates over windows in log time, from the start and from the end: the rate at record
///   i is the secant slope from t_i to the first record at or after
///   t_i + (window - 1) min(t_i, end - t_i) (records with 0 < t_i < end only), so that a curve
///   sampled at very uneven steps (the event integrator's) reads as smoothly as one sampled
///   evenly, and the acceleration before a failure is resolved as finely as the deceleration
///   after the load-up;
/// - the minimum of those rates over the windows that end before the failure (the whole curve
///   when it did not fail), and when it happened;
/// - the phases: primary (decelerating) creep ends at the first window whose rate is within
///   `band` x the minimum; tertiary (accelerating) creep starts after the last window past the
///   minimum whose rate is still within it. Secondary creep lies between.
/// - the mean rate over the middle of the curve: the secant from 10 % to 90 % of `end`, the
///   strains interpolated linearly between records. It does not depend on how finely the records
///   sample the curve, so it compares between integrators and runs where the windowed minimum
///   (taken over a few sparse windows of an event-integrated curve) does not.
struct CreepCurve {
  double min_rate = 0;        ///< minimum strain rate (1/s); positive strain grows
  double min_rate_time = 0;   ///< start of its window (s)
  double primary_end = 0;     ///< (s)
  double tertiary_start = 0;  ///< (s)
  double mean_rate = 0;       ///< secant rate from 0.1 end to 0.9 end (1/s)
  std::size_t windows = 0;    ///< windows the minimum was taken over
  bool valid = false;         ///< at least one window with a positive rate
};

/// @param time real time of each record (s), non-decreasing, 0 at the start of the hold
/// @param strain the strain (axial: compression-positive; lateral: pass its negative) per record
/// @param end the last time that counts (s): the failure, or the last record
CreepCurve creep_curve(std::span<const double> time, std::span<const double> strain, double end,
                       double window = 1.25, double band = 2.0);

/// Whether the test is past its peak: the last stress is below `fraction` of the peak so far.
bool past_peak(std::span<const double> stress, double fraction);

}  // namespace gbm::monitor
