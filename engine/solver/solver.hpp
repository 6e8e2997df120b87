#pragma once
/// @file solver.hpp
/// The explicit mechanical cycle of bonded deformable grains.
///
/// One cycle: [zones: strain, objective stress update, corner forces summed into the grid points
/// of each grain] and [sub-contacts: face normals, relative displacement, contact law, forces] run
/// concurrently (they read positions and displacement increments only), then [grid points: zone
/// forces plus sub-contact forces gathered in a fixed order, body forces, local non-viscous
/// damping, central differences, boundary conditions], then [checks: failures, inverted zones,
/// runaways] and, on the cycle that measures, [ratios: unbalanced-force ratios and boundary
/// reactions]. The passes are the kernels zone_pass, face_contact_pass / point_contact_pass and
/// point_pass; each stage runs its pass over fixed blocks of independent items, so results are
/// bit-for-bit the same for the serial executor and any thread count (reductions are summed over
/// fixed blocks in a fixed order).
///
/// Measuring: the ratios, the unbalanced forces, boundary_force() and reaction() are computed on
/// the last cycle of every cycle(n) call (every 10th cycle inside solve()), the only cycles whose
/// values a caller can read; the other cycles skip the force magnitudes and sums they need.
///
/// Quasi-static mode: dt = 1 and every grid point's mass is set from the stiffness it sees so that
/// the unit step is stable (mass scaling). Dynamic mode: real lumped masses (rho V / 4 per zone
/// corner) and dt = safety x the smallest critical step 2 sqrt(m / k).

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "engine/geometry/tessellation.hpp"
#include "engine/model/model.hpp"
#include "engine/solver/settings.hpp"

namespace gbm {
struct StateBag;
}

namespace gbm::solver {

class Communicator;

/// How one velocity component of the grid points on a tagged boundary is driven.
enum class Drive : std::uint8_t { free = 0, fixed = 1, velocity = 2 };

struct BoundaryCondition {
  geometry::Boundary tag = geometry::Boundary::bottom;
  int component = 2;  ///< 0 = x, 1 = y, 2 = z
  Drive drive = Drive::fixed;
  double velocity = 0.0;  ///< prescribed velocity (m per unit time; m/s in dynamic mode)
};

struct SolveResult {
  long cycles = 0;  ///< cycles run by this call
  bool converged = false;
  double max_ratio = 0;   ///< largest unbalanced grid-point force / mean grid-point force (Eq. 9)
  double mean_ratio = 0;  ///< mean unbalanced force / mean grid-point force
};

/// A sub-contact that failed.
struct Failure {
  std::uint32_t sub_contact = 0;
  long cycle = 0;
  double time = 0;       ///< mechanical time (s)
  double real_time = 0;  ///< real (corrosion) time (s): Solver::real_time() when it failed
  model::ContactState mode = model::ContactState::broken_tension;
};

/// Time spent in one stage of the cycle.
/// Compulsory memory traffic of one cycle, pass by pass (bytes; Solver::bytes_per_pass).
struct PassBytes {
  std::size_t zones = 0;
  std::size_t sub_contacts = 0;
  std::size_t grid_points = 0;
};

struct StageTime {
  std::string name;
  double seconds = 0;  ///< wall time in the stage's work (s)
  long runs = 0;       ///< cycles in which it ran
};

/// Local relaxation (Solver::set_local): after a disturbance that touches a few grains (a
/// breakage), cycle only the grains out of balance and a ring of neighbours around them, and
/// measure the whole model on every cycle that measures.
///
/// - Every measuring cycle measures every grid point: the grains cycled by point_pass, the ones
///   at rest by point_balance (their increments are 0, so their zones and the sub-contacts
///   between them keep their stresses exactly). The ratios, reactions and boundary forces are
///   therefore the whole model's, as in a whole-model cycle.
/// - After it, the active set is rebuilt: the grains with a grid point whose unbalanced force is
///   above wake_ratio x the mean applied force (Eq. 9's normalisation), the grains within `ring`
///   face-neighbours of them, and every grain with a grid point driven at a nonzero velocity (a
///   moving platen). A grain that leaves the set is put at rest at the state its stresses were
///   computed from (its last step undone, velocity 0).
/// - When the set holds at least full_fraction of the zones, the whole model is cycled instead.
/// - The first cycle after set_local is a whole-model cycle, so every sub-contact meets its
///   current strength; later cycles break only sub-contacts in the active set, which are the only
///   ones whose stresses change.
/// Off (whole-model cycles) while wake_ratio is 0, and always with contact search.
struct LocalRelaxation {
  double wake_ratio = 0.0;     ///< > 0 turns it on
  int ring = 1;                ///< face-neighbour layers cycled around the grains out of balance
  double full_fraction = 0.5;  ///< active share of the zones from which whole-model cycles run
};

/// What the cycles did so far (cumulative), whether the local relaxation was on or not.
struct LocalStats {
  long local_cycles = 0;                 ///< cycles over an active set
  long whole_cycles = 0;                 ///< whole-model cycles
  double zone_cycles = 0;                ///< zones cycled, summed over those cycles
  std::size_t largest_active_zones = 0;  ///< the largest active set since set_local (zones)
  std::size_t last_active_zones = 0;     ///< the active set after the last measuring cycle
};

/// Thrown when cycling meets a NaN, an inverted zone or a runaway; the message names the item, the
/// cycle and the values.
class SolverError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// What a distributed solver's rank did (Solver::distributed_stats).
struct DistributedStats {
  int rank = 0, ranks = 1;
  std::size_t grains = 0, zones = 0, grid_points = 0, sub_contacts = 0;  ///< owned
  std::size_t ghost_points = 0;         ///< received every cycle (forward)
  std::size_t remote_sub_contacts = 0;  ///< whose forces are received every cycle (reverse)
  std::size_t neighbours = 0;
  long exchanges = 0;     ///< halo exchanges so far, forward and reverse
  double halo_bytes = 0;  ///< bytes this rank sent in them
  /// Wall time (s) in the halo exchanges (forward and reverse), the agreement on each cycle's
  /// checks and failures, the measuring cycles' gathering of the grid points' measures, and the
  /// gathering of the whole state at the end of each cycle() and solve() call.
  double halo_seconds = 0, agree_seconds = 0, measure_seconds = 0, sync_seconds = 0;
  double comm_seconds() const {
    return halo_seconds + agree_seconds + measure_seconds + sync_seconds;
  }
  long synchronisations = 0;  ///< gatherings of the whole state
};

class Solver {
 public:
  /// Validates material and settings (InputError naming the key, value, unit and range, before any
  /// cycling), sets masses and the time step.
  /// `mesh` (the model's zoned mesh) is needed only when settings.contact_search is on.
  Solver(model::Model& model, const Settings& settings, std::vector<BoundaryCondition> conditions,
         const geometry::Mesh* mesh = nullptr);
  ~Solver();
  Solver(const Solver&) = delete;
  Solver& operator=(const Solver&) = delete;

  /// Runs n cycles; the last one measures (ratios, unbalanced forces, reactions). @throws
  /// SolverError.
  void cycle(long n = 1);
  /// Cycles until the max ratio is below `ratio_target` (checked every 10 cycles) or `max_cycles`.
  SolveResult solve(double ratio_target, long max_cycles);
  /// An action run before every cycle from now on (empty: none), between cycles, so it may change
  /// strengths, break sub-contacts, set the real time or the local relaxation. The coupled creep
  /// integrator advances its clock and corrodes the sub-contacts this way (creep.hpp).
  using CycleHook = std::function<void()>;
  void set_cycle_hook(CycleHook hook);

  /// Largest eigenvalue of diag(k)^-1 K after `steps` Lanczos steps: K the elastic stiffness of
  /// the model at its current configuration with every sub-contact bonded, k the nodal stiffness
  /// estimates of mass scaling (grid_point.hpp bounds it by 4).
  double scaled_eigenvalue(int steps) const;
  /// The bound on the largest eigenvalue of diag(k)^-1 K that the quasi-static masses are scaled
  /// with: 4 (worst case) or the measured value with its margin (Settings::mass_bound).
  double eigenvalue_bound() const;
  double time_step() const;
  /// Mechanical time: the sum of the time steps cycled (s; one per cycle in quasi-static mode).
  double time() const;
  /// Real time: the clock of a creep test, apart from the mechanical time of the cycles that
  /// relax the model; set by the time integrator, 0 until then. Every failure carries both.
  double real_time() const;
  /// Sets the real time (s). @throws InputError for a non-finite value or one below the current
  /// real time (the clock does not run back).
  void set_real_time(double t);
  long cycles() const;
  double max_ratio() const;
  double mean_ratio() const;
  /// Kinetic energy with the inertial masses (J).
  double kinetic_energy() const;
  /// Elastic energy stored in zones and intact or compressed sub-contacts (J).
  double strain_energy() const;
  /// Sum of boundary reaction forces on grid points of `tag` (N): the force the boundary exerts,
  /// in the last cycle that measured.
  Eigen::Vector3d boundary_force(geometry::Boundary tag) const;
  /// Sum of the reactions on the driven components of `points` in the last cycle that measured
  /// (N): the force
  /// the drives exert on them (a platen made of a set of grid points). Free components add 0.
  /// @throws InputError for a point out of range.
  Eigen::Vector3d reaction(std::span<const std::uint32_t> points) const;
  /// Contact searches run so far (the broad-phase stage's activations, plus the first one).
  long contact_searches() const;
  /// Failures so far, in the order they happened (within a cycle, by sub-contact id).
  const std::vector<Failure>& failures() const;
  /// Breaks an intact sub-contact in `mode` (broken_tension or broken_shear) now, as the contact
  /// law would (T = c = 0, residual friction; an open crack carries nothing, a closed one at most
  /// its residual friction), and records the failure at the current cycle, time and real time.
  /// The event creep integrator breaks the sub-contact whose strength meets its stress this way.
  /// @throws InputError for an id out of range, a sub-contact not intact, or another mode.
  void break_sub_contact(std::uint32_t i, model::ContactState mode);
  /// The sub-contacts whose state this process keeps current while it cycles, ascending: all of
  /// them in one process; across ranks (distribute), those of the faces its grains own. Between
  /// cycle() and solve() calls every process's model is whole; inside them (a cycle hook) only
  /// these sub-contacts' stresses and strengths are current here.
  std::vector<std::uint32_t> own_sub_contacts() const;
  /// Breaks the sub-contacts `breaking` names (id, mode) as break_sub_contact does each, in id
  /// order, and returns how many broke. Across ranks each rank names some of its own (from a
  /// cycle hook, where only they are current) and every rank breaks every rank's, so that the
  /// models and the failures stay the same everywhere. Collective across ranks.
  /// @throws InputError as break_sub_contact.
  std::size_t break_sub_contacts(
      std::vector<std::pair<std::uint32_t, model::ContactState>> breaking);
  /// Completes per-sub-contact columns (one entry per sub-contact) of which each rank computed
  /// its own_sub_contacts' entries: every rank gets every owner's. Nothing in one process.
  /// Collective across ranks.
  void share_sub_contact_columns(const std::vector<std::vector<double>*>& columns);
  /// Applies a constant external force to one grid point from the next cycle on (a traction
  /// boundary's share of it), on top of whatever drives it; a driven component's load goes into
  /// its reaction. Zero removes it. @throws InputError for a point out of range or a force that is
  /// not finite.
  void set_point_load(std::uint32_t point, const Eigen::Vector3d& force);
  /// The external force on a grid point set by set_point_load (N); zero when none was set.
  Eigen::Vector3d point_load(std::uint32_t point) const;
  /// A follower pressure `pressure` (Pa, compression positive) on surface triangles, from the next
  /// cycle on: a membrane's, which follows the deformed surface (kernels/pressure.hpp). Each
  /// triangle (CCW seen from outside: geometry::surface_triangles) pushes inwards with -p times
  /// its current area vector, a third on each corner, recomputed every cycle before the
  /// grid-point pass and added to the corner's point load. Replaces the triangles and pressure set
  /// before; no triangles removes it. A driven component's share goes into its reaction, as for
  /// set_point_load. @throws InputError for a grid point out of range, a degenerate triangle
  /// (a point twice) or a pressure that is not finite.
  void set_pressure(std::span<const std::array<std::uint32_t, 3>> triangles, double pressure);
  /// Changes the pressure on the triangles set (a ramp calls it every cycle). @throws InputError
  /// for a value that is not finite, or when no triangles were set.
  void set_pressure_value(double pressure);
  /// The pressure in force (Pa); 0 when none was set.
  double pressure() const;
  /// The force the pressure puts on the triangles now (N), summed over the loaded points: -p
  /// times the surface's area vector (zero over a closed surface).
  Eigen::Vector3d pressure_force() const;
  /// Turns the local relaxation on (settings.wake_ratio > 0) or off (0); see LocalRelaxation.
  /// Either way the next cycle runs over the whole model. @throws InputError for settings out of
  /// range.
  void set_local(const LocalRelaxation& settings);
  /// The local damping factor of the cycles from now on (settings.damping at construction).
  /// @throws InputError naming solver.damping when out of [0, 1), or below
  ///   min_quasi_static_damping in quasi-static mode
  void set_damping(double alpha);
  double damping() const;
  const LocalStats& local_stats() const;
  std::size_t zone_count() const;
  /// Changes a prescribed velocity (e.g. a platen's), keeping the drive.
  void set_velocity(geometry::Boundary tag, int component, double velocity);
  /// Drives one velocity component of one grid point from the next cycle on, whatever its tags:
  /// Drive::velocity prescribes `velocity`, Drive::fixed holds it (velocity 0), Drive::free
  /// releases it. This is how a field that varies from point to point is imposed (a linear
  /// displacement field, a rigid rotation). The reaction of a driven point is added to
  /// boundary_force() of every tag it has, as for tagged drives; an untagged point's is not
  /// reported. @throws InputError for a point or component out of range or a non-finite velocity.
  void set_point_drive(std::uint32_t point, int component, Drive drive, double velocity = 0.0);
  /// Compulsory memory traffic of one cycle (bytes), counted from the columns of the passes' views
  /// (kernels/traffic.hpp): every column a pass reads counted once, every column it writes once,
  /// read-modify-write columns twice; gathers through index lists count the indices too. A lower
  /// bound on what a cycle moves between memory and the cores. `measured`: of a cycle that
  /// measures (force magnitudes, unbalanced forces), otherwise of a plain one.
  std::size_t bytes_per_cycle(bool measured = false) const;
  /// The same traffic pass by pass: the zones, the sub-contacts (bonded faces and search-made
  /// contacts) and the grid points; their sum is bytes_per_cycle().
  PassBytes bytes_per_pass(bool measured = false) const;

  /// Writes what cycling changes in the solver (its clocks, the last measured ratios and
  /// reactions, drives, loads, the last increments, the failures, the active set) into `b`
  /// under "solver.". With the model's (model::save_state), a solver constructed again on the
  /// same scene's model with the same conditions and settings and then loaded continues bit for
  /// bit. @throws std::runtime_error with contact search (its sub-contacts are not saved).
  void save_state(StateBag& b) const;
  /// Reads what save_state wrote. @throws std::runtime_error for a column that does not fit.
  void load_state(const StateBag& b);
  /// Spreads the cycles over the ranks of `comm` (docs/scaling.md, "One model across
  /// processes"): every rank holds this same model and solver (built from the same scene) and
  /// calls the same functions in the same order; `grain_rank` gives each grain's rank (the same
  /// on every rank: partition::partition_grains). A rank then cycles its own grains' zones and
  /// grid points and the sub-contacts of the faces whose side-A grain it owns; every cycle it
  /// sends its grid points' positions and increments to the ranks whose sub-contacts read them
  /// (forward) and its sub-contacts' forces to the ranks that own their side B (reverse), and
  /// the ranks agree on failures, runaways and (measuring cycles) the Eq. 9 ratio and reactions,
  /// summed in the one order of a single process. Results are bit for bit those of the threaded
  /// run at any number of ranks and threads. At the end of every cycle() and solve() call every
  /// rank gathers the whole state, so everything read between calls is the single process's.
  /// Collective. @throws InputError for a grain_rank of another size or a rank out of range,
  /// and for what does not run across ranks yet: contact search and search-made sub-contacts.
  /// The local relaxation runs across ranks (every rank grows the same active set and cycles its
  /// part of it), and so does a follower pressure (each rank loads its own surface points).
  void distribute(std::shared_ptr<Communicator> comm, std::vector<std::uint32_t> grain_rank);
  /// True after distribute.
  bool distributed() const;
  /// This rank's share and traffic; one rank of one for a solver that was not distributed.
  DistributedStats distributed_stats() const;
  /// The cycle's stage graph in DOT form.
  std::string graph_dot() const;
  /// Wall time spent in each stage so far (where a cycle's time goes). Zones and sub-contacts run
  /// concurrently, so their times overlap.
  std::vector<StageTime> stage_times() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace gbm::solver
