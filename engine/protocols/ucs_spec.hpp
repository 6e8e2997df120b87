#pragma once
/// @file ucs_spec.hpp
/// The uniaxial compression test's settings (ucs.hpp runs them): a plain spec struct that io
/// fills from the [protocol] section.

#include <cmath>
#include <string>
#include <vector>

#include "engine/monitor/gauge_spec.hpp"
#include "engine/protocols/adaptive_rate.hpp"
#include "engine/protocols/confining_spec.hpp"

namespace gbm::protocols {

/// Control past the peak. keep_loading: the platens keep closing at the loading rate. relax:
/// after every record past the peak (stress below 99 % of it) whose unbalanced-force ratio is
/// above relax_ratio, the platens stop until the model has relaxed. lateral: from the onset of
/// dilatancy (a record whose lateral expansion grows by more than half its axial shortening) or
/// the first record past the peak, whichever comes first, a servo moves the platens so that the
/// lateral expansion grows at lateral_rate; the platens back off when the specimen dilates
/// faster, as a laboratory's circumferential-strain control does on a class II rock. A servo
/// that took over at a dip is handed back to the loading rate if the stress then passes the
/// peak before the dip: the dip was a burst of cracks on the way up, not the peak.
enum class PostPeak { keep_loading, relax, lateral };

/// The UCS's own keys' ranges (engine/core/bound.hpp; the shared ones are in adaptive_rate.hpp).
namespace bounds {
inline constexpr Bound snapshot_fraction{"protocol.snapshots", Interval::open_closed(0.0, 1.0),
                                         "> 0 and <= 1 (fractions of the peak)", "dimensionless",
                                         "a snapshot's fraction of the peak"};
inline constexpr Bound relax_ratio{"protocol.relax_ratio", open_fraction, "> 0 and < 1",
                                   "dimensionless", "the ratio to relax to past the peak"};
inline constexpr Bound relax_cycles{"protocol.relax_cycles", Interval::closed(1.0, 1e8),
                                    ">= 1 and <= 1e8", "cycles",
                                    "the cycles one relaxation may take"};
inline constexpr Bound lateral_rate{"protocol.lateral_rate", loading_rate,
                                    "> 0 and < 0.01 1/s (per cycle in quasi-static mode)",
                                    "rate (1/s; per cycle in quasi-static mode)",
                                    "the rate at which the lateral servo lets the specimen expand"};
inline constexpr Bound lateral_response{"protocol.lateral_response", Interval::closed(1.0, 1e6),
                                        ">= 1 and <= 1e6 cycles", "cycles",
                                        "the lateral servo's time constant"};
inline constexpr Bound lateral_limit{
    "protocol.lateral_limit", open_fraction, "> 0 and < 1", "dimensionless",
    "the lateral expansion at which a servo-controlled test stops"};
inline constexpr Bound lateral_from{"protocol.lateral_from", Interval::closed(0.0, 1e10),
                                    ">= 0 and <= 10 GPa", "pressure (Pa)",
                                    "the axial stress at which the lateral servo takes over"};
}  // namespace bounds

struct UcsSpec {
  /// Adaptive loading rate (protocol.hpp), on by default; off: the rate is fixed.
  AdaptiveRate adaptive;
  /// The fixed platen strain rate (1/s; per cycle in quasi-static mode), when the rate is not
  /// adaptive and displacement_per_cycle is 0.
  double strain_rate = 1e-7;
  /// Closure of the platens per cycle (m); overrides strain_rate when > 0.
  double displacement_per_cycle = 0;
  bool platen_friction = false;
  double stop_fraction = 0.7;  ///< stop once the stress is below this fraction of its peak
  double strain_limit = 0.02;  ///< stop at this platen strain
  long record_interval = 100;  ///< cycles between records
  long max_cycles = 5'000'000;
  std::vector<double> snapshot_fractions = {0.5, 1.0};  ///< of peak, pre-peak; the end is added
  monitor::GaugeSpec gauges;
  /// What drives the platens past the peak (docs/protocols.md, "Failure and localisation"): by
  /// default the lateral servo, from lateral_from.
  PostPeak post_peak = PostPeak::lateral;
  /// relax: the ratio to relax to, and the most cycles one relaxation may take.
  double relax_ratio = 0.01;
  long relax_cycles = 20'000;
  /// lateral: the rate at which the servo lets the lateral expansion grow (1/s; per cycle in
  /// quasi-static mode), and the servo's time constant (cycles): the platens move at
  /// (target - measured expansion) / (lateral_response x dt), between -100 x and +1 x the
  /// loading's largest rate.
  double lateral_rate = 2e-8;
  double lateral_response = 100;
  /// lateral: stop once the lateral expansion passes this (the platen strain need not grow under
  /// the servo, so strain_limit may never be reached).
  double lateral_limit = 0.005;
  /// lateral: the axial stress (Pa) at which the servo takes over, as a laboratory switches at a
  /// chosen load (a specimen that never reaches it is loaded as without the servo); 0: at the
  /// onset of dilatancy or the peak (PostPeak). The default, 40 MPa, is 78 % of the default
  /// material's UCS: set it to about 0.8 of the expected UCS of another rock.
  double lateral_from = 40e6;
  /// A triaxial test: the confining pressure on the lateral surface and its hydrostatic load-up
  /// (confinement.hpp). With a pressure p the stop rules, the snapshot ladder and lateral_from
  /// read the deviatoric stress (axial - p), and the moduli are the deviatoric loading's. Off
  /// (p = 0): the uniaxial test, bit for bit.
  ConfiningSpec confining;
};

/// The name of the snapshot at `fraction` of the peak: "peak" for 1, "pre_peak_50" for 0.5, to the
/// nearest percent. Two fractions with one name would be one file written twice, so the scene
/// reader refuses them.
inline std::string fraction_name(double fraction) {
  if (fraction >= 1.0) return "peak";
  return "pre_peak_" + std::to_string(static_cast<int>(std::lround(100.0 * fraction)));
}

}  // namespace gbm::protocols
