#pragma once
/// @file creep_spec.hpp
/// The creep test's settings (creep.hpp runs them): a plain spec struct that io fills from the
/// [protocol] and [corrosion] sections.

#include <string>
#include <vector>

#include "engine/core/bound.hpp"
#include "engine/monitor/gauge_spec.hpp"
#include "engine/protocols/adaptive_rate.hpp"
#include "engine/protocols/confining_spec.hpp"
#include "engine/solver/corrosion_spec.hpp"
#include "engine/solver/creep_settings.hpp"

namespace gbm::protocols {

/// The creep test's [protocol] keys' ranges (engine/core/bound.hpp): the scene reader and the
/// protocol's check use these, and no other. Rules between keys (stress < ucs, hold_deadband <
/// hold_tolerance < fail_drop, the loading against the boundary) are checked where both are known.
namespace creep_bounds {
using intervals::open_fraction;
inline constexpr Interval stress = Interval::open_closed(0.0, 1e10);
inline constexpr Bound precrack_width{"protocol.precrack_width", Interval::closed(0.0, 1.0),
                                      ">= 0 and <= 1 m", "length (m)",
                                      "the width of the notch broken before the load-up"};
inline constexpr Bound held_stress{"protocol.stress", stress, "> 0 and <= 10 GPa", "pressure (Pa)",
                                   "the held axial stress"};
inline constexpr Bound stress_fraction{"protocol.stress_fraction", open_fraction, "> 0 and < 1",
                                       "dimensionless", "the held stress as a fraction of the UCS"};
inline constexpr Bound ucs{"protocol.ucs", stress, "> 0 and <= 10 GPa", "pressure (Pa)",
                           "the specimen's UCS, needed for a target given as a fraction"};
inline constexpr Bound load_rate{"protocol.load_rate", Interval::open_closed(0.0, 1e-4),
                                 "> 0 and <= 1e-4 1/s (per cycle in quasi-static mode)",
                                 "rate (1/s; per cycle in quasi-static mode)",
                                 "the load-up's fastest platen strain rate"};
inline constexpr Bound load_response{"protocol.load_response", Interval::closed(1.0, 1e6),
                                     ">= 1 and <= 1e6 cycles", "cycles",
                                     "the servo's time constant"};
inline constexpr Bound hold_tolerance{
    "protocol.hold_tolerance", Interval::open(0.0, 0.1), "> 0 and < 0.1", "dimensionless",
    "the relative stress error within which the load counts as held"};
inline constexpr Bound hold_deadband{"protocol.hold_deadband", Interval::closed_open(0.0, 0.1),
                                     ">= 0 and < hold_tolerance", "dimensionless",
                                     "the relative stress error within which the platens stand"};
inline constexpr Bound load_cycles{"protocol.load_cycles", Interval::closed(1.0, 1e9),
                                   ">= 1 and <= 1e9", "cycles",
                                   "the most cycles the load-up may take"};
inline constexpr Bound record_interval{"protocol.record_interval", Interval::closed(10.0, 1e6),
                                       ">= 10 and <= 1e6", "cycles",
                                       "the load-up cycles between records"};
inline constexpr Bound fail_drop{"protocol.fail_drop", open_fraction, "> hold_tolerance and < 1",
                                 "dimensionless",
                                 "the stress shortfall at which the servo can no longer hold"};
inline constexpr Bound creep_strain_limit{
    "protocol.creep_strain_limit", open_fraction, "> 0 and < 1", "dimensionless",
    "the axial creep strain at which the specimen has failed"};
inline constexpr Bound lateral_limit{"protocol.lateral_limit", open_fraction, "> 0 and < 1",
                                     "dimensionless",
                                     "the lateral expansion at which the specimen has failed"};
inline constexpr Bound max_time{"protocol.max_time", Interval::open_closed(0.0, 1e12),
                                "> 0 and <= 1e12 s", "time (s)",
                                "the longest real time of the hold"};
inline constexpr Bound max_steps{"protocol.max_steps", Interval::closed(1.0, 1e9),
                                 ">= 1 and <= 1e9", "steps", "the most creep steps"};
inline constexpr Bound max_cycles{"protocol.max_cycles", Interval::closed(1.0, 1e12),
                                  ">= 1 and <= 1e12", "cycles",
                                  "the most cycles of the whole test"};
inline constexpr Bound snapshot_time{"protocol.snapshot_times", Interval::closed(0.0, 1e12),
                                     ">= 0 and <= 1e12 s (real times)", "time (s)",
                                     "a real time of the hold at which a snapshot is kept"};
}  // namespace creep_bounds

/// How the platens load the specimen: compression along z (the uniaxial creep test), tension
/// along z, or shear along x with z and y held (the paper's two-block tests, Figs. 7-9).
enum class CreepLoading { compression, tension, shear };

/// How the shear test's top platen moves along the face's normal (CreepSpec::shear_normal).
enum class ShearNormal { fixed, free, unloaded };

struct CreepSpec {
  CreepLoading loading = CreepLoading::compression;
  /// A notch before the load-up: every intact sub-contact whose centre lies within this distance
  /// (m) of the specimen's lowest x is broken in tension (T = c = 0), as the paper's two-block
  /// tension test's 0.2 mm pre-existing crack. 0: none.
  double precrack_width = 0.0;
  /// Tension and shear only: load the top face by a uniform traction (each grid point of it its
  /// tributary share; the bottom face fixed, the top otherwise free), which the load-up raises to
  /// the target and the hold keeps constant, instead of by a rigid platen under the servo. The
  /// blocks can then bend: a notched face opens at the notch, and a shear load makes a couple.
  bool traction = false;
  /// Shear on rigid platens only, the top platen along z (the normal of the bonded face): held
  /// (`fixed`, the default), each of its grid points free (`free`: the top block may open, close
  /// and tilt), or moved as one rigid platen so that its normal force stays zero (`unloaded`: a
  /// servo on the normal reaction, as a direct-shear box with no normal load). The platens move
  /// as one along x and are held along y in every case.
  ShearNormal shear_normal = ShearNormal::fixed;
  /// Triaxial creep (compression only): the confining pressure on the lateral surface and its
  /// hydrostatic load-up before the axial one (confinement.hpp). Off (p = 0): as without.
  ConfiningSpec confining;
  /// The target: stress_fraction x ucs, unless `stress` > 0 (Pa) is given. `ucs` is the
  /// specimen's short-term strength (Pa), measured by a UCS test of the same scene. Under a
  /// confining pressure p, `ucs` is the triaxial strength (the peak axial stress of the triaxial
  /// test at p), `stress` the axial stress held, and the fraction is of the deviatoric strength:
  /// the target is p + stress_fraction x (ucs - p).
  double stress = 0.0;
  double stress_fraction = 0.8;
  double ucs = 0.0;
  /// Load-up: the fastest platen strain rate (1/s; per cycle in quasi-static mode), the servo's
  /// time constant (cycles), the relative stress error within which the load counts as held, and
  /// the most cycles the load-up may take.
  double load_rate = 4e-7;
  double load_response = 200;
  double hold_tolerance = 1e-3;
  /// Relative stress error within which the platens stand still during the hold (a fraction of
  /// the target, below hold_tolerance): a breakage far from them then leaves them, and the grains
  /// they drive, at rest for the local relaxation. 0: they always move.
  double hold_deadband = 1e-4;
  long load_cycles = 1'000'000;
  long record_interval = 500;  ///< load-up cycles between records
  /// Corrosion and its time integrator.
  solver::CorrosionSpec corrosion;
  solver::CreepSettings integrator;
  /// Failure.
  double fail_drop = 0.05;            ///< the stress shortfall of a servo that can no longer hold
  double creep_strain_limit = 0.005;  ///< axial creep strain at which the specimen has failed
  double lateral_limit = 0.005;       ///< lateral expansion at which the specimen has failed
  /// Limits.
  double max_time = 3.6e5;  ///< real time (s): the lab stopped its 70 % test after 100 h
  long max_steps = 1'000'000;
  long max_cycles = 200'000'000;
  std::vector<double> snapshot_times;  ///< real times (s) of extra snapshots
  monitor::GaugeSpec gauges;
};

/// The name of the snapshot at real time `t` (s) of CreepSpec::snapshot_times: "t_10000", to the
/// whole second. Two times with one name would be one file written twice, so the scene reader
/// refuses them.
inline std::string snapshot_time_name(double t) {
  return "t_" + std::to_string(static_cast<long long>(t));
}

}  // namespace gbm::protocols
