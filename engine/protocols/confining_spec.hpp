#pragma once
/// @file confining_spec.hpp
/// A triaxial test's confinement settings (confinement.hpp runs them): a plain spec struct that
/// io fills from the [protocol] section.

#include "engine/core/bound.hpp"

namespace gbm::protocols {

/// The confinement keys' ranges (engine/core/bound.hpp).
namespace bounds {
inline constexpr Bound confining_pressure{"protocol.confining_pressure", Interval::closed(0.0, 1e9),
                                          ">= 0 and <= 1 GPa", "pressure (Pa)",
                                          "the confining pressure"};
inline constexpr Bound confining_rate{"protocol.confining_rate", Interval::open_closed(0.0, 1e9),
                                      "> 0 and <= 1 GPa/s (per cycle in quasi-static mode)",
                                      "pressure rate (Pa/s)",
                                      "the hydrostatic load-up's pressure rate"};
inline constexpr Bound confining_ratio{"protocol.confining_ratio", intervals::open_fraction,
                                       "> 0 and < 1", "dimensionless",
                                       "the ratio the hydrostatic state is relaxed to"};
inline constexpr Bound confining_cycles{"protocol.confining_cycles", Interval::closed(1.0, 1e8),
                                        ">= 1 and <= 1e8", "cycles",
                                        "the cycles the hydrostatic relaxation may take"};
}  // namespace bounds

struct ConfiningSpec {
  double pressure = 0.0;  ///< Pa; 0: no confinement (a uniaxial test, exactly as without)
  /// The hydrostatic load-up's rate (Pa per unit time; per cycle in quasi-static mode): 10 kPa a
  /// cycle takes 10 MPa in 1,000 cycles, as fast as the default UCS's fastest platen rate loads
  /// its specimen axially.
  double rate = 1e4;
  double ratio = 1e-3;    ///< the unbalanced-force ratio the hydrostatic state is relaxed to
  long cycles = 200'000;  ///< the most cycles that relaxation may take
  bool on() const { return pressure > 0.0; }
};

}  // namespace gbm::protocols
