#pragma once
/// @file brazilian_spec.hpp
/// The Brazilian test's settings (brazilian.hpp runs them): a plain spec struct that io fills
/// from the [protocol] section.

#include <numbers>

#include "engine/protocols/adaptive_rate.hpp"

namespace gbm::protocols {

namespace bounds {
inline constexpr Bound contact_half_angle{"protocol.contact_half_angle",
                                          Interval::open_closed(0.0, std::numbers::pi / 6),
                                          "> 0 and <= 30 deg",
                                          "deg",
                                          "half the arc of each loading strip",
                                          180.0 / std::numbers::pi};
}  // namespace bounds

struct BrazilianSpec {
  /// Adaptive loading rate (protocol.hpp), on by default; off: the rate is fixed.
  AdaptiveRate adaptive;
  /// The fixed closure rate over the diameter (1/s; per cycle quasi-static), when the rate is not
  /// adaptive and displacement_per_cycle is 0.
  double strain_rate = 1e-7;
  double displacement_per_cycle = 0;  ///< closure per cycle (m); overrides strain_rate when > 0
  double contact_half_angle = 0.0872664626;  ///< alpha (rad), 5 deg
  bool platen_friction = true;
  double stop_fraction = 0.7;
  double strain_limit = 0.02;  ///< closure / D
  long record_interval = 50;
  long max_cycles = 5'000'000;
};

}  // namespace gbm::protocols
