#pragma once
/// @file creep_settings.hpp
/// The creep time integrators' settings (docs/corrosion.md, "The time integrators"): a plain
/// spec struct that io fills from the [corrosion] section; solver/creep.hpp runs them.

#include <cstdint>

namespace gbm::solver {

enum class CreepIntegrator : std::uint8_t { adaptive = 0, event = 1, coupled = 2 };

/// The scene's name of an integrator ("adaptive", "event", "coupled").
inline const char* integrator_name(CreepIntegrator i) {
  constexpr const char* names[] = {"adaptive", "event", "coupled"};
  return names[static_cast<int>(i)];
}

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
};

}  // namespace gbm::solver
