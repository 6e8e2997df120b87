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

/// Whether the test is past its peak: the last stress is below `fraction` of the peak so far.
bool past_peak(std::span<const double> stress, double fraction);

}  // namespace gbm::monitor
