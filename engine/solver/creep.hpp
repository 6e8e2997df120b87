#pragma once
/// @file creep.hpp
/// Time integrators of stress corrosion (DESIGN section 8; docs/corrosion.md): they advance the
/// solver's real-time clock, lower the strengths of the intact sub-contacts over it and relax the
/// model after each step. Whatever holds the load (fixed or driven boundaries, a servo of the
/// protocol) stays as the caller set it up.
///
/// - adaptive (the paper's): a step of dt (first_step to start) lowers every strength by
///   v_D dt, with v_D from the stresses of the last equilibrium; then the model is relaxed. dt is
///   multiplied by `shrink` when the unbalanced-force ratio after the relaxation is above
///   `ratio_threshold`, by `grow` when it is below, and clamped to [min_step, max_step]. With
///   `max_loss` > 0, dt is also cut so that no sub-contact loses more than that fraction of its
///   current strength in the mode that corrodes (T in tension, c in shear, the smaller when
///   both) in one step.
/// - event (ours): between breakages the stresses are constant, so each strength falls linearly
///   and the time at which it meets its stress is known (kernels/corrosion.hpp). A step jumps to
///   the earliest such time t1, lowers every strength by v_D t1, breaks the sub-contact that meets
///   its stress there and every other one whose own time is within (1 + window) t1, then relaxes
///   the model (where the failures may set off others). With window 0 it is exact up to the
///   relaxation.
///
/// The event integrator breaks the sub-contacts it steps to with Solver::break_sub_contact, in the
/// mode whose strength meets its stress, at the new real time; the relaxation then carries the
/// load they shed, and any further failures are the contact law's.

#include <cstddef>
#include <functional>
#include <limits>

#include "engine/model/model.hpp"
#include "engine/solver/corrosion.hpp"
#include "engine/solver/solver.hpp"

namespace gbm::solver {

enum class CreepIntegrator : std::uint8_t { adaptive = 0, event = 1 };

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

/// What one creep step did.
struct CreepStep {
  double dt = 0;             ///< real time advanced (s); infinite when nothing corrodes (event)
  double real_time = 0;      ///< the clock after the step (s)
  std::size_t forced = 0;    ///< sub-contacts broken by the integrator (event)
  std::size_t failures = 0;  ///< failures in the relaxation (the forced ones included)
  long cycles = 0;           ///< cycles of the relaxation
  bool converged = false;    ///< the relaxation reached relax_ratio
  double max_ratio = 0;      ///< after the relaxation
  bool corroding = true;     ///< some intact sub-contact has a positive rate
  /// Zones cycled in the relaxation, summed over its cycles (cycles x all zones when whole).
  double zone_cycles = 0;
  std::size_t largest_active_zones = 0;  ///< the largest active set of the relaxation (zones)
};

class Creep {
 public:
  /// @throws InputError for settings out of range, naming the key (creep.*).
  Creep(Solver& solver, model::Model& m, const Corrosion& corrosion, const CreepSettings& settings);
  /// One creep step (see the file comment).
  CreepStep step();
  /// The adaptive integrator's next dt (s).
  double next_dt() const { return dt_; }
  /// How the model is relaxed after a step, after the one cycle that meets the lowered strengths:
  /// `relax(ratio, max_cycles)` cycles until the max ratio is below `ratio` or `max_cycles` have
  /// run. By default Solver::solve; a protocol that holds a load with a servo passes its own,
  /// which moves the platens between chunks of cycles and counts as converged only once the load
  /// is held too.
  using Relaxation = std::function<SolveResult(double ratio, long max_cycles)>;
  void set_relaxation(Relaxation relax) { relaxation_ = std::move(relax); }
  /// The integrator's state for a checkpoint (its dt and the last step's rates and times).
  void save_state(StateBag& b) const;
  void load_state(const StateBag& b);

 private:
  /// Relaxes after a step; `before` is the failure count when the step began.
  CreepStep relax(CreepStep s, std::size_t before);
  Solver& solver_;
  model::Model& m_;
  const Corrosion& corrosion_;
  CreepSettings settings_;
  double dt_;
  std::vector<double> rate_;  ///< v_D of each sub-contact (Pa/s)
  std::vector<double> time_;  ///< its time to failure at that rate (s; event)
  Relaxation relaxation_;
};

}  // namespace gbm::solver
