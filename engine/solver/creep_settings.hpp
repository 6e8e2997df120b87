#pragma once
/// @file creep_settings.hpp
/// The creep time integrators' settings (docs/corrosion.md, "The time integrators"): a plain
/// spec struct that io fills from the [corrosion] section; solver/creep.hpp runs them.

#include <cstdint>

#include "engine/core/bound.hpp"
#include "engine/solver/settings.hpp"

namespace gbm::solver {

enum class CreepIntegrator : std::uint8_t { adaptive = 0, event = 1, coupled = 2 };

/// The scene's name of an integrator ("adaptive", "event", "coupled").
inline const char* integrator_name(CreepIntegrator i) {
  constexpr const char* names[] = {"adaptive", "event", "coupled"};
  return names[static_cast<int>(i)];
}

/// The integrators' [corrosion] keys' ranges (engine/core/bound.hpp): the scene reader and
/// solver::Creep use these, and no other. min_step <= first_step <= max_step and step_cycles a
/// multiple of 10 are rules of their own, checked where the values are known.
namespace creep_settings_bounds {
using intervals::open_fraction;
inline constexpr Interval positive_time = Interval::open_closed(0.0, 1e12);
inline constexpr Bound first_step{"corrosion.first_step", positive_time, "> 0 and <= 1e12 s",
                                  "time (s)", "the first creep step"};
inline constexpr Bound min_step{"corrosion.min_step", positive_time, "> 0 and <= 1e12 s",
                                "time (s)", "the shortest creep step"};
inline constexpr Bound max_step{"corrosion.max_step", positive_time, "> 0 and <= 1e12 s",
                                "time (s)", "the longest creep step"};
inline constexpr Bound shrink{"corrosion.shrink", open_fraction, "> 0 and < 1", "dimensionless",
                              "the step's factor when out of balance"};
inline constexpr Bound grow{"corrosion.grow", Interval::open_closed(1.0, 10.0), "> 1 and <= 10",
                            "dimensionless", "the step's factor when in balance"};
inline constexpr Bound ratio_threshold{"corrosion.ratio_threshold", open_fraction, "> 0 and < 1",
                                       "dimensionless", "Eq. 9's ratio that decides the step"};
inline constexpr Bound max_loss{"corrosion.max_loss", Interval::closed_open(0.0, 1.0),
                                ">= 0 and < 1 (0: off)", "dimensionless",
                                "the cap on the strength lost per step"};
inline constexpr Bound window{"corrosion.window", Interval::closed(0.0, 10.0), ">= 0 and <= 10",
                              "dimensionless", "the event integrator's relative time window"};
inline constexpr Bound step_cycles{"corrosion.step_cycles", Interval::closed(10.0, 1e8),
                                   ">= 10 and <= 1e8 cycles", "cycles",
                                   "the cycles of one coupled step"};
inline constexpr Bound relax_ratio{"corrosion.relax_ratio", open_fraction, "> 0 and < 1",
                                   "dimensionless", "the relaxation's ratio target"};
inline constexpr Bound relax_cycles{"corrosion.relax_cycles", Interval::closed(2.0, 1e8),
                                    ">= 2 and <= 1e8", "cycles",
                                    "the most cycles of one relaxation"};
inline constexpr Bound wake_fraction{"corrosion.wake_fraction", Interval::open_closed(0.0, 1.0),
                                     "> 0 and <= 1 (of relax_ratio)", "dimensionless",
                                     "the fraction of the ratio target at which a grain wakes"};
inline constexpr Bound ring{"corrosion.ring", Interval::closed(0.0, 64.0), "0 to 64 layers",
                            "layers", "the face-neighbour layers around the grains out of balance"};
inline constexpr Bound relax_damping{"corrosion.relax_damping", Interval::closed_open(0.0, 1.0),
                                     ">= 0.01 and < 1, or 0 (solver.damping)", "dimensionless",
                                     "the local damping of the cycles after each creep step"};
/// Inside relax_damping's interval, 0 (the solver's damping) or a damping that settles.
inline constexpr bool relax_damping_settles(double alpha) {
  return alpha == 0.0 || damping_settles(alpha);
}
inline constexpr const char* relax_damping_message =
    "a creep step's relaxation must be damped to settle";
inline constexpr Bound sweep_cycles{"corrosion.sweep_cycles", Interval::closed(0.0, 1e6),
                                    "0 to 1e6 cycles", "cycles",
                                    "the whole-model cycles after a local relaxation"};
}  // namespace creep_settings_bounds

struct CreepSettings {
  CreepIntegrator integrator = CreepIntegrator::adaptive;
  // adaptive
  double first_step = 1.0;        ///< first creep step (s)
  double min_step = 1e-2;         ///< (s)
  double max_step = 1e4;          ///< (s)
  double shrink = 0.9;            ///< factor on dt when the ratio is above its threshold
  double grow = 1.1;              ///< factor on dt when it is below
  double ratio_threshold = 1e-3;  ///< Eq. 9's max ratio that decides shrink or grow
  double max_loss = 0.0;          ///< cap on the strength lost per step, as a fraction; 0: off
  // event
  double window = 0.0;  ///< relative time window of the breakages taken in one step (>= 0)
  // coupled (first_step, min_step, max_step, shrink, grow and ratio_threshold as for adaptive)
  long step_cycles = 200;  ///< cycles of one coupled step (a multiple of 10, >= 10)
  // both
  double relax_ratio = 1e-3;   ///< the relaxation after a step stops below this max ratio...
  long relax_cycles = 20'000;  ///< ...or after this many cycles
  /// Local relaxation (Solver::set_local): cycle only the grains out of balance after a step, with
  /// `ring` layers of neighbours; a grain is out of balance while one of its grid points has an
  /// unbalanced force above wake_fraction x relax_ratio x the mean applied force. Off: every
  /// relaxation cycles the whole model.
  bool local = true;
  double wake_fraction = 1.0;  ///< (0, 1]
  int ring = 1;                ///< 0 to 64
  /// Whole-model cycles after each local relaxation, so that the far field, whose unbalanced
  /// forces stay below the wake ratio, follows the damage (0: none).
  long sweep_cycles = 20;
  /// Local damping of every cycle a creep step runs (its relaxation, sweep and coupled cycles),
  /// in [min_quasi_static_damping, 1); 0: the solver's damping (solver.damping), as in the
  /// load-up. It sets how far each breakage's released energy overshoots, so it moves the time to
  /// failure (docs/corrosion.md, "What a creep step's cycles cost").
  double relax_damping = 0.0;
};

}  // namespace gbm::solver
