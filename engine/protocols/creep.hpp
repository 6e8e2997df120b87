#pragma once
/// @file creep.hpp
/// Uniaxial creep (DESIGN section 10; docs/protocols.md, "Creep"): the specimen, axis z, is loaded
/// between two platens to a target axial stress and held there while its sub-contacts corrode
/// (engine/solver/corrosion.hpp) over real time (engine/solver/creep.hpp). The same protocol
/// pulls or shears the paper's two blocks (CreepLoading): then the stress is the platen force
/// over the specimen's xy extent, the strains are the platens' (no gauges), and a target above
/// the specimen's strength makes it a short-term strength test (failure during the load-up).
///
/// - Load-up: a servo drives the platens (the grid points tagged top and bottom, each at half the
///   closure speed) so that the platen stress (the mean of the two platen forces over the
///   initial cross-section) reaches the target: the platen strain rate is
///   (target - stress) / (E x load_response x dt), clamped to [-load_rate, load_rate], with E the
///   specimen's secant modulus so far (the grains' Young's modulus before the first record). No
///   corrosion acts. The load-up ends once the stress is within a tenth of hold_tolerance of the
///   target and the unbalanced-force ratio is below the integrator's relax_ratio (so that the
///   hold starts at the target, not at the edge of its tolerance).
/// - Hold: creep steps of the chosen integrator, each followed by a relaxation in which the same
///   servo keeps the stress within hold_tolerance of the target (the relaxation counts as
///   converged only when both the ratio and the stress are there). The platens stand still while
///   the stress is within hold_deadband. With `traction` (tension and shear) the top face carries
///   a constant traction instead, raised to the target in the load-up, and no servo acts.
/// - Failure: the servo can no longer hold the load (a relaxation that ended without converging
///   with the stress more than fail_drop below the target; a relaxation stops early once the
///   stress has stayed that far short for 2 load_response cycles), or the axial creep strain
///   since the end of the load-up (of the gauges or of the platens) passes creep_strain_limit, or
///   the lateral expansion passes lateral_limit. The time
///   to failure is the real time of that step: near failure the steps shrink so fast that which of
///   these fires first moves it by a negligible amount (docs/protocols.md).
/// - It stops at failure, at max_time of real time, after max_steps creep steps, at max_cycles,
///   or when nothing corrodes any more (the event integrator has no next failure).
/// - Records: one per `record_interval` cycles of the load-up, then one per creep step (see
///   creep_columns()). Snapshots: the end of the load-up ("load_up"), the first step at or after
///   each of snapshot_times, the step before failure ("before_failure") and the end.
/// Units: SI; real time in s; in quasi-static mode mechanical time is in cycles (dt = 1).

#include <span>
#include <string>
#include <utility>
#include <vector>

#include "engine/geometry/zoning.hpp"
#include "engine/model/model.hpp"
#include "engine/monitor/derived.hpp"
#include "engine/monitor/gauges.hpp"
#include "engine/monitor/localisation.hpp"
#include "engine/protocols/confinement.hpp"
#include "engine/protocols/creep_spec.hpp"
#include "engine/protocols/protocol.hpp"
#include "engine/solver/corrosion.hpp"
#include "engine/solver/creep.hpp"
#include "engine/solver/settings.hpp"

namespace gbm::protocols {

/// The target stress of a spec (Pa).
double creep_target(const CreepSpec& spec);

struct CreepResult {
  bool failed = false;
  double time_to_failure = 0;     ///< real time of the failing step (s); 0 when it did not fail
  double target = 0;              ///< the held stress (Pa)
  double strain_at_load_up = 0;   ///< axial strain at the end of the load-up
  double lateral_at_load_up = 0;  ///< lateral strain then
  std::size_t cracks_at_load_up = 0;
  std::size_t cracks_tensile = 0;
  std::size_t cracks_shear = 0;
  long load_cycles = 0;  ///< cycles of the load-up
  double load_peak = 0;  ///< the largest platen stress of the load-up (Pa)
  /// The load-up broke the specimen (the stress fell fail_drop below its peak before the target
  /// was held): load_peak is then its short-term strength.
  bool failed_in_load_up = false;
  std::size_t precracked = 0;  ///< sub-contacts of the notch
  long creep_steps = 0;
  long cycles = 0;       ///< all cycles
  long forced = 0;       ///< sub-contacts broken by the event integrator
  long unconverged = 0;  ///< relaxations that ran out of cycles
  long hold_cycles = 0;  ///< cycles of the creep steps' relaxations
  /// Their work in whole-model cycles: zones cycled / all zones, summed (the local relaxation's
  /// saving is hold_cycles / hold_work).
  double hold_work = 0;
  double largest_active_fraction = 0;  ///< the largest active set of any step / all zones
  double real_time = 0;                ///< the clock at the end (s)
  HydrostaticState hydrostatic;        ///< triaxial creep: the hydrostatic state
  /// How localised the cracks of the hold and the failure are (compression only; bands two
  /// grain diameters wide, as the UCS's after its peak): the paper's "macroscopic shear fracture"
  /// against a spread of cracks (monitor/localisation.hpp).
  monitor::Localisation localisation;
  /// How the crack front crossed the shared face of a two-block test (tension or shear; the
  /// whole contact is the face), from the real times of the hold's breakages: the paper's Fig. 9.
  /// Not measured in compression (all NaN).
  monitor::CrackFront front;
  monitor::CreepCurve axial;    ///< the axial creep curve (from the end of the load-up)
  monitor::CreepCurve lateral;  ///< the lateral one (expansion counted positive)
  /// The damage as broken sub-contacts over all: at the end of the load-up, and before the
  /// runaway (at monitor::runaway_fraction of the time to failure, or of the hold when it held).
  double broken_at_load_up = 0;
  double broken_before_runaway = 0;
  /// "failure: <why>", "failure during the load-up", "load-up did not settle", "time limit",
  /// "step limit", "cycle limit" or "no corrosion"
  std::string stop_reason;
  /// Columns recorded, in order (creep_columns()).
  std::vector<std::vector<double>> series;
};

/// Column names and units of the creep records: phase (0 load-up, 1 hold), step, cycle, time
/// (mechanical), real_time, dt, axial_strain, lateral_strain, volumetric_strain, axial_stress
/// (region), platen_stress, platen_strain, broken_fraction (broken sub-contacts of all),
/// cracks_tensile, cracks_shear, axial_strain_rate and lateral_strain_rate (over the step; the
/// lateral one of the expansion), max_ratio, step_cycles, forced, step_work (the step's cycles in
/// whole-model cycles: zones cycled / all zones) and active_fraction (its largest active set / all
/// zones; 1 for whole-model relaxations and the load-up).
std::vector<std::pair<std::string, std::string>> creep_columns();

/// Runs the test on `m` (its zoned mesh is needed when settings.contact_search is on).
/// @throws InputError for impossible spec values (a target above the UCS or below zero, a negative
///   B1, a threshold above a strength, an integrator setting out of range), before any cycling;
///   solver::SolverError when cycling fails.
///
/// Checkpoints: after every creep step the observer is asked whether one is due
/// (Observer::checkpoint_due), and given the whole state if so. With `resume` (such a state, of
/// the same scene on a model built again from it) the test continues from that step, writing the
/// records, cracks and snapshots of the steps before it to the observer first, and ends as the
/// uninterrupted run does, bit for bit at the same thread count.
CreepResult run_creep(model::Model& m, const geometry::Mesh* mesh, const solver::Settings& settings,
                      const CreepSpec& spec, Observer& observer, const StateBag* resume = nullptr);

}  // namespace gbm::protocols
