#pragma once
/// @file adaptive_rate.hpp
/// The adaptive loading rate's settings (protocol.hpp's RateController runs them): a plain spec
/// struct that io fills from a scene; and the ranges of the keys every loading protocol (UCS,
/// Brazilian) shares.

#include "engine/core/bound.hpp"

namespace gbm::protocols {

/// Adaptive loading rate (docs/protocols.md, "Adaptive loading rate"). With `on`, the rate of a
/// loading protocol follows how fast the specimen cracks and how far it is from equilibrium:
/// - the paper's unbalanced-force ratio (Eq. 9) is sampled every `sample_interval` cycles;
/// - at every record the rate is multiplied by min(sqrt(crack_target / crack rate),
///   sqrt(ratio_target / mean sampled ratio)), the crack rate being the sub-contacts broken per
///   cycle over the record as a fraction of all sub-contacts; the factor is clamped to [0.5, 1.25]
///   and the rate to [min_strain_rate, max_strain_rate];
/// - the platens reach the new rate in equal steps at the samples of the next record, not at once,
///   so that the change itself does not shake the specimen;
/// - the brake: once the mean of a record's samples so far (two at least) passes ratio_target,
///   the rate drops to min_strain_rate at once, so that the platens do not push on through the
///   cascade of breakages at the peak.
/// While the specimen is elastic the rate climbs to its maximum; once cracks form it follows the
/// crack target, and where they run away (or the ratio rises above its target) it falls, by at
/// most half per record, towards the minimum. It starts at the minimum.
/// The defaults are the measured choice of docs/protocols.md: on the default specimen they give
/// the UCS, E, Poisson's ratio and strain at peak of a fixed 5e-8 per cycle within 1 % in 40 %
/// of its cycles.
struct AdaptiveRate {
  bool on = true;
  double max_strain_rate = 4e-7;  ///< the largest rate (1/s; per cycle in quasi-static mode)
  double min_strain_rate = 5e-8;  ///< the smallest rate (1/s; per cycle in quasi-static mode)
  double crack_target = 6e-6;     ///< sub-contacts broken per cycle, as a fraction of all
  double ratio_target = 0.1;      ///< the mean sampled Eq. 9 ratio above which the rate falls
  long sample_interval = 10;      ///< cycles between ratio samples
};

/// The largest platen strain per cycle a quasi-static test accepts (docs/limits.md: at 1e-4 the
/// loading modulus of a small specimen is 7 % high, at 1e-3 three times too high).
inline constexpr double max_quasi_static_rate = 1e-4;

/// The loading protocols' shared keys' ranges (engine/core/bound.hpp): the scene reader and the
/// protocols' checks use these, and no other. Rules between keys (min_strain_rate <=
/// max_strain_rate, ratio_interval <= record_interval, the quasi-static rate) are checked where
/// both are known.
namespace bounds {
/// A platen strain rate: per unit time, which is per cycle in quasi-static mode.
inline constexpr Interval loading_rate{
    .lower = 0.0, .lower_inclusive = false, .upper = 1e-2, .upper_inclusive = false};
using intervals::open_fraction;
inline constexpr Bound strain_rate{"protocol.strain_rate", loading_rate,
                                   "> 0 and < 0.01 1/s (per cycle in quasi-static mode)",
                                   "rate (1/s)", "the fixed loading rate"};
inline constexpr Bound displacement_per_cycle{"protocol.displacement_per_cycle",
                                              Interval::open_closed(0.0, 1e-3), "> 0 and <= 1 mm",
                                              "length (m)", "the platen displacement per cycle"};
inline constexpr Bound stop_fraction{"protocol.stop_fraction", open_fraction, "> 0 and < 1",
                                     "dimensionless",
                                     "the fraction of the peak below which the test stops"};
inline constexpr Bound strain_limit{"protocol.strain_limit", open_fraction, "> 0 and < 1",
                                    "dimensionless", "the strain limit"};
inline constexpr Bound record_interval{"protocol.record_interval", Interval::closed(1.0, 1e6),
                                       ">= 1 and <= 1000000", "cycles",
                                       "the cycles between records"};
inline constexpr Bound max_cycles{"protocol.max_cycles", Interval::closed(1.0, 1e12),
                                  ">= 1 and <= 1e12", "cycles", "the cycle cap"};
inline constexpr Bound max_strain_rate{"protocol.max_strain_rate", loading_rate,
                                       "> 0 and < 0.01 1/s (per cycle in quasi-static mode)",
                                       "rate (1/s)", "the adaptive rate's ceiling"};
inline constexpr Bound min_strain_rate{
    "protocol.min_strain_rate", loading_rate,
    "> 0 and <= max_strain_rate (per cycle in quasi-static mode)", "rate (1/s)",
    "the adaptive rate's floor"};
inline constexpr Bound ratio_target{"protocol.ratio_target", open_fraction, "> 0 and < 1",
                                    "dimensionless",
                                    "the sampled ratio above which the adaptive rate falls"};
inline constexpr Bound crack_target{
    "protocol.crack_target", open_fraction,
    "> 0 and < 1 (share of sub-contacts per cycle in quasi-static mode)",
    "rate (1/s; per cycle quasi-static)", "the share of sub-contacts allowed to break per cycle"};
inline constexpr Bound ratio_interval{"protocol.ratio_interval", Interval::closed(1.0, 1e6),
                                      ">= 1 and <= record_interval", "cycles",
                                      "the cycles between ratio samples"};
}  // namespace bounds

}  // namespace gbm::protocols
