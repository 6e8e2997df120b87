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
#include <limits>
#include <span>
#include <vector>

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

/// The share of the time to failure up to which a creep curve counts as creep, not runaway: the
/// creep strain and the damage "before the runaway" are read at this fraction of `end`.
inline constexpr double runaway_fraction = 0.98;

/// The value at time x of a record sampled at `time` (non-decreasing), linear between records and
/// held at the first and last values outside them; 0 for an empty record.
double value_at(std::span<const double> time, std::span<const double> values, double x);

/// What a creep curve (strain against real time at constant stress) shows, the paper's Fig. 10:
/// - strain rates over `windows` windows of equal length in linear time, end / windows each: the
///   rate of a window is the least-squares slope of the strain on time over the records inside
///   it and the strains interpolated at its two edges (so a window that the event integrator's
///   sparse steps leave with no record inside reads as the secant across it), with the slope's
///   standard error (0 when it has only its two edges). Only windows that end by the last record
///   count. A rate of fixed-length windows does not fall as the noise of a long curve is averaged
///   over longer windows, as one over windows in log time does; the caller takes the servo's
///   jitter out of the strain first (the protocol subtracts (sigma - sigma_target) / E);
/// - the minimum positive rate of those windows whose rate exceeds twice its error (of every
///   positive one when none does), with its error and the start of its window, and the rate of
///   the first window (the start of the hold);
/// - the phases: primary (decelerating) creep ends at the start of the first window whose rate is
///   within `band` x the minimum; tertiary (accelerating) creep starts at the end of the last
///   window past the minimum whose rate is still within it. Secondary creep lies between.
/// - the mean rate over the middle of the curve: the secant from 10 % to 90 % of `end`, the
///   strains interpolated linearly between records;
/// - the creep strain before the runaway: the strain at runaway_fraction x `end` less the first
///   record's (the paper's 3.57e-3 to 3.64e-3 at 80 %, about 7e-5, is read the same way).
struct CreepCurve {
  double min_rate = 0;        ///< minimum strain rate (1/s); positive strain grows
  double min_rate_error = 0;  ///< its standard error (1/s)
  double min_rate_time = 0;   ///< start of its window (s)
  double initial_rate = 0;    ///< the first window's rate (1/s)
  double primary_end = 0;     ///< (s)
  double tertiary_start = 0;  ///< (s)
  double mean_rate = 0;       ///< secant rate from 0.1 end to 0.9 end (1/s)
  double creep_strain = 0;    ///< strain(runaway_fraction end) - strain(0)
  std::size_t windows = 0;    ///< windows the minimum was taken over
  bool valid = false;         ///< at least one window with a positive rate
  std::vector<double> window_start, window_rate, window_error;  ///< every counted window
};

/// @param time real time of each record (s), non-decreasing, 0 at the start of the hold
/// @param strain the strain (axial: compression-positive; lateral: pass its negative) per record
/// @param end the last time that counts (s): the failure, or the last record
CreepCurve creep_curve(std::span<const double> time, std::span<const double> strain, double end,
                       std::size_t windows = 20, double band = 2.0);

/// How a crack front crosses a face over real time (the paper's Fig. 9): the real times at which
/// 10 % and 90 % of the face's intact sub-contacts (those not broken at the start, the pre-crack
/// excluded) have broken, and the spread between them over the time to failure. The 10 % point is
/// the ceil(0.1 n)-th breakage of the n intact sub-contacts, the 90 % point the ceil(0.9 n)-th;
/// a point the run did not reach is NaN, and so is the spread then.
struct CrackFront {
  double t10 = std::numeric_limits<double>::quiet_NaN();     ///< (s)
  double t90 = std::numeric_limits<double>::quiet_NaN();     ///< (s)
  double spread = std::numeric_limits<double>::quiet_NaN();  ///< (t90 - t10) / time to failure
};

/// @param break_times real time of each breakage of the face's intact sub-contacts (s), any order
/// @param intact the face's intact sub-contacts at the start
/// @param time_to_failure (s), > 0 for a spread
CrackFront crack_front(std::span<const double> break_times, std::size_t intact,
                       double time_to_failure);

/// Whether the test is past its peak: the last stress is below `fraction` of the peak so far.
bool past_peak(std::span<const double> stress, double fraction);

/// The onset of dilatancy of a compression test: the record of the largest volumetric strain
/// (compaction positive) up to the peak, where the specimen stops compacting and its cracks start
/// to open it (the crack-damage threshold of Martin and Chandler 1994).
struct DilatancyOnset {
  std::size_t index = 0;
  double stress = 0;             ///< the stress there (Pa)
  double volumetric_strain = 0;  ///< the largest compaction
  bool valid = false;            ///< false for no record up to the peak
};

/// @param stress per record (Pa), @param volumetric strain per record (compaction positive),
/// @param peak_index the record of the peak (CompressionProperties::peak_index)
DilatancyOnset dilatancy_onset(std::span<const double> stress, std::span<const double> volumetric,
                               std::size_t peak_index);

/// A Mohr-Coulomb envelope fitted to triaxial peaks: sigma1 = ucs + k sigma3 by least squares, so
/// that k = (1 + sin phi) / (1 - sin phi) and the cohesion c = ucs / (2 sqrt k) (compression
/// positive, Pa; phi in rad).
struct MohrCoulombFit {
  double ucs = 0, slope = 0, friction_angle = 0, cohesion = 0;
  double r2 = 0;       ///< the coefficient of determination of the fit
  bool valid = false;  ///< at least two distinct confining pressures and a slope above 1
};
MohrCoulombFit mohr_coulomb_fit(std::span<const double> sigma3, std::span<const double> sigma1);

/// The Hoek-Brown criterion of intact rock (s = 1, a = 1/2; Hoek and Brown 1980, Hoek, Carranza-
/// Torres and Corkum 2002), sigma1 = sigma3 + ucs sqrt(m_i sigma3 / ucs + 1), fitted as Hoek and
/// Brown do: (sigma1 - sigma3)^2 = m_i ucs sigma3 + ucs^2 is a straight line in sigma3, fitted by
/// least squares (its intercept ucs^2, its slope m_i ucs).
struct HoekBrownFit {
  double ucs = 0, m_i = 0;
  double r2 = 0;       ///< of the straight-line fit
  bool valid = false;  ///< two distinct pressures, a positive intercept and slope
};
HoekBrownFit hoek_brown_fit(std::span<const double> sigma3, std::span<const double> sigma1);

}  // namespace gbm::monitor
