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
/// - coupled (the paper's scheme read literally, section 3.2 around its Eq. 9): real time runs
///   with the mechanical cycles. Every cycle advances the clock by dt and lowers every strength by
///   v_D dt; dt is multiplied by `shrink` on every cycle while the last measured unbalanced-force
///   ratio is above `ratio_threshold`, by `grow` while it is below, within [min_step, max_step].
///   A cascade therefore spreads over the real time its cycles advance, which shrinks while the
///   model is out of balance but never stops. The ratio is measured every 10 cycles (the solver's
///   and the servo's interval), so the corrosion is applied once every 10 cycles over the real
///   time those 10 cycles advance, from the stresses of the cycle before. A sub-contact whose
///   strength has fallen to its stress is broken there (Solver::break_sub_contact), so that one
///   at rest under the local relaxation fails as one cycled would. A step is `step_cycles` cycles
///   (one record each), and never runs the clock past set_time_limit.
///
/// The adaptive integrator judges the ratio after its relaxation has converged, so its shrink
/// acts only after a relaxation that ran out of cycles: in a model that relaxes, dt only grows
/// (up to max_step or the max_loss cap). That is the reading of the paper's rule with real time
/// frozen during the relaxation; the coupled integrator is the reading with real time running.
///
/// The event integrator breaks the sub-contacts it steps to with Solver::break_sub_contact, in the
/// mode whose strength meets its stress, at the new real time; the relaxation then carries the
/// load they shed, and any further failures are the contact law's.

#include <cstddef>
#include <functional>
#include <limits>
#include <utility>

#include "engine/model/model.hpp"
#include "engine/solver/corrosion.hpp"
#include "engine/solver/creep_settings.hpp"
#include "engine/solver/solver.hpp"

namespace gbm::solver {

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
  /// The adaptive integrator's next dt (s); the coupled one's dt of the next cycle.
  double next_dt() const { return dt_; }
  /// The coupled integrator stops its clock at this real time (s), so that a step does not run
  /// past a protocol's time limit; the cycles of that step still run. Infinite by default.
  void set_time_limit(double real_time) { time_limit_ = real_time; }
  /// A step's relaxation, sweep and coupled cycles stop once the solver has run this many cycles
  /// in all (the protocol's max_cycles), so that a cap holds inside a step; a step past the cap
  /// still runs the one cycle that meets the lowered strengths. Unlimited by default.
  void set_cycle_limit(long total_cycles) { cycle_limit_ = total_cycles; }
  /// The number of cycles between two measurements of the ratio, over which the coupled
  /// integrator applies one corrosion (the solver's and the servo's interval).
  static constexpr long measure_interval = 10;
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
  /// One step of the coupled integrator.
  CreepStep coupled_step(std::size_t before);
  /// The coupled integrator's corrosion of one measuring interval (run by the cycle hook): the
  /// real time it advances (s) and the sub-contacts it broke.
  std::pair<double, std::size_t> corrode_interval();
  LocalRelaxation local_settings() const;
  Solver& solver_;
  model::Model& m_;
  const Corrosion& corrosion_;
  CreepSettings settings_;
  double dt_;
  std::vector<double> rate_;  ///< v_D of each sub-contact (Pa/s)
  std::vector<double> time_;  ///< its time to failure at that rate (s; event)
  /// coupled: the sub-contacts current inside the cycles (Solver::own_sub_contacts; all of them
  /// in one process), the only ones its cycle hook corrodes and breaks.
  std::vector<std::uint32_t> own_;
  Relaxation relaxation_;
  double time_limit_ = std::numeric_limits<double>::infinity();
  long cycle_limit_ = std::numeric_limits<long>::max();
  /// n, or the cycles left before cycle_limit_ when fewer (never below 0).
  long within_limit(long n) const;
  bool local_on_ = false;  ///< coupled: the local relaxation runs across steps
};

}  // namespace gbm::solver
