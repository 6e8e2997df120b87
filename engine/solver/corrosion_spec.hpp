#pragma once
/// @file corrosion_spec.hpp
/// The stress-corrosion constants of a scene (docs/corrosion.md): a plain spec struct that io
/// fills from the [corrosion] section; solver/corrosion.hpp applies it to a model.

#include <cstdint>

#include "kernels/corrosion.hpp"

namespace gbm::solver {

/// What Eq. 4's threshold s0 = threshold_fraction x sigma_c is a fraction of (docs/corrosion.md,
/// "Thresholds"): each sub-contact's own initial strength in each mode, or the specimen's peak
/// strength (its UCS, the same s0 for every sub-contact in both modes).
enum class ThresholdOf : std::uint8_t { sub_contact = 0, peak = 1 };

struct CorrosionSpec {
  kernels::CorrosionLaw law;
  /// Threshold s0 of each mode as a fraction of `threshold_of` (the paper's 0.4), used where the
  /// absolute threshold below is 0.
  double threshold_fraction = 0.4;
  double threshold_tension = 0.0;  ///< absolute s0 in tension (Pa); 0: threshold_fraction x T0
  double threshold_shear = 0.0;    ///< absolute s0 in shear (Pa); 0: threshold_fraction x c0
  ThresholdOf threshold_of = ThresholdOf::sub_contact;
  /// The specimen's peak strength (Pa) that `peak` takes the fraction of (the creep protocol sets
  /// it from protocol.ucs).
  double peak_strength = 0.0;
};

}  // namespace gbm::solver
