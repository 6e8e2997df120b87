#pragma once
/// @file solver_impl.hpp
/// The solver's private state (Solver::Impl) and the block helpers its passes share. Included only
/// by the solver's own sources: solver.cpp (the stage table and the cycle), validate.cpp,
/// mass_scaling.cpp, pass_views.cpp, active_set.cpp, drives.cpp, energy.cpp and
/// solver_state.cpp.

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/task_arena.h>

#include "engine/core/diagnostics.hpp"
#include "engine/solver/communicator.hpp"
#include "engine/solver/contact_search.hpp"
#include "engine/solver/solver.hpp"
#include "engine/solver/step_graph.hpp"
#include "engine/solver/tbb_executor.hpp"
#include "kernels/contact_law.hpp"
#include "kernels/contact_pass.hpp"
#include "kernels/grid_point.hpp"
#include "kernels/point_pass.hpp"
#include "kernels/pressure.hpp"
#include "kernels/zone_pass.hpp"

namespace gbm::solver {

namespace detail {

/// Items per block: parallel loops and reductions work on fixed blocks of about this many items,
/// so results do not depend on the number of threads.
constexpr std::size_t block_size = 2048;

/// Measured mass bound: Lanczos steps, and the margin on the eigenvalue they find.
constexpr int lanczos_steps = 30;
constexpr double measured_margin = 1.1;

inline std::size_t block_count(std::size_t n) {
  return (n + block_size - 1) / block_size;
}

inline std::string number(double v) {
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

/// Block boundaries over items 0..n of a CSR list: consecutive groups (grains, faces) are taken
/// until a block holds at least block_size of the counted items (zones, sub-contacts), so a block
/// never splits a group. Returns the first group of every block and n at the end.
inline std::vector<std::uint32_t> group_blocks(const std::vector<std::uint32_t>& offsets) {
  std::vector<std::uint32_t> blocks{0};
  const std::size_t groups = offsets.empty() ? 0 : offsets.size() - 1;
  for (std::size_t g = 0; g < groups; ++g) {
    if (offsets[g + 1] - offsets[blocks.back()] >= block_size)
      blocks.push_back(static_cast<std::uint32_t>(g + 1));
  }
  if (blocks.back() != groups) blocks.push_back(static_cast<std::uint32_t>(groups));
  return blocks;
}

/// Runs of consecutive ids from a sorted list, grouped in chunks of about block_size counted
/// items (offsets: a CSR list of the items of each id); a run never crosses a chunk. The local
/// relaxation's passes work chunk by chunk, each over its runs.
struct Runs {
  std::vector<std::uint32_t> first, last;  ///< [first, last) of each run
  std::vector<std::uint32_t> chunks{0};    ///< first run of every chunk, then the run count
  std::size_t count = 0;                   ///< the items counted
  std::size_t chunk_count() const { return chunks.size() - 1; }
};

inline Runs make_runs(const std::vector<std::uint32_t>& ids,
                      const std::vector<std::uint32_t>& offsets) {
  Runs r;
  std::size_t weight = 0;
  for (const std::uint32_t id : ids) {
    if (!r.first.empty() && r.last.back() == id && weight < block_size) {
      r.last.back() = id + 1;
    } else {
      if (weight >= block_size) {
        r.chunks.push_back(static_cast<std::uint32_t>(r.first.size()));
        weight = 0;
      }
      r.first.push_back(id);
      r.last.push_back(id + 1);
    }
    const std::size_t n = offsets[id + 1] - offsets[id];
    weight += n;
    r.count += n;
  }
  if (r.chunks.back() != r.first.size())
    r.chunks.push_back(static_cast<std::uint32_t>(r.first.size()));
  return r;
}

/// A solver spread over ranks (Solver::distribute; distributed.cpp): what this rank cycles,
/// its halo, and every rank's owned items for gathering the state.
struct Distributed {
  std::shared_ptr<Communicator> comm;
  int rank = 0, size = 1;
  std::vector<std::uint32_t> grain_rank;
  std::vector<std::uint32_t> own_grains, own_faces;  // ascending
  // What this rank cycles: its grains and faces, or with the local relaxation those in the
  // active set, and its grains at rest (measured on measuring cycles).
  Runs grains, faces, idle;
  std::vector<std::uint8_t> zone_bad, face_event;   // per chunk
  std::vector<kernels::PointSummary> point_chunks;  // per chunk of grains, then of idle
  std::vector<int> neighbours;                      // ascending
  // Forward: grid points sent to (received from) each neighbour, concatenated in neighbour
  // order; reverse: sub-contacts whose forces go the other way.
  std::vector<std::uint32_t> forward_send, forward_recv, reverse_send, reverse_recv;
  std::vector<int> forward_send_n, forward_recv_n, reverse_send_n, reverse_recv_n;  // items
  // The same as message lengths in doubles, per neighbour, fixed at distribute: forward 6 a grid
  // point; reverse 3 a sub-contact, 4 on measuring cycles ([1]).
  std::vector<int> forward_send_d, forward_recv_d;
  std::array<std::vector<int>, 2> reverse_send_d, reverse_recv_d;
  std::vector<double> send, recv;  // message buffers
  // Every rank's owned items (ascending within a rank, ranks in order), and their counts.
  std::vector<std::uint32_t> points, zones, contacts, faces_owned;
  std::vector<int> point_n, zone_n, contact_n, face_n;
  std::size_t first_contact = 0;               // this rank's first in `contacts`
  std::vector<double> magnitude, applied;      // per grid point, the measuring cycle's
  std::vector<std::uint32_t> pressure_points;  // indices into Impl::pressure_points it loads
  std::vector<double> mine, all;               // gathering buffers
  long exchanges = 0;                          // halo exchanges so far (forward + reverse)
  long synchronisations = 0;                   // gatherings of the whole state
  double halo_doubles = 0;                     // doubles this rank sent in them
  // Wall time in the halo exchanges, the checks' agreement, the measuring cycles' gathering of
  // the grid points' measures, and the state's gathering (s).
  double halo_seconds = 0, agree_seconds = 0, measure_seconds = 0, sync_seconds = 0;
};

/// The damping factor's range, and its floor in quasi-static mode (validate.cpp).
void check_damping(std::vector<Diagnostic>& d, const Settings& settings);

}  // namespace detail

struct Solver::Impl {
  model::Model& m;
  Settings settings;
  std::vector<BoundaryCondition> conditions;
  double dt = 1.0;
  double time = 0.0;
  double real_time = 0.0;  // the creep clock (set_real_time)
  long cycle = 0;
  CycleHook hook;  // run before every cycle (set_cycle_hook)
  double max_ratio = 0.0;
  double mean_ratio = 0.0;
  double runaway_step = 0.0;   // runaway_fraction x the median zone edge (m)
  double shortest_edge = 1.0;  // the shortest zone edge at set-up (m)
  double bulk = 0.0, shear = 0.0;
  kernels::ContactLawParams contact_params{};
  /// True on the cycle that measures: ratios, unbalanced forces, reactions (the last cycle of each
  /// cycle(n) call).
  bool measure = true;

  // Zone stage
  std::vector<double> grain_bulk, grain_shear;
  std::vector<std::uint32_t> zone_blocks;  // first grain of every block, then the grain count
  std::vector<double> zone_fx, zone_fy, zone_fz, zone_applied;  // per grid point
  std::vector<std::uint8_t> zone_status;
  std::vector<std::uint8_t> zone_block_bad;

  // Sub-contact stage
  std::size_t twin_contacts = 0;           // sub-contacts of the faces: [0, twin_contacts)
  std::vector<std::uint32_t> face_blocks;  // first face of every block, then the face count
  std::vector<double> contact_fx, contact_fy, contact_fz;
  std::vector<double> contact_magnitude;  // |force| of each sub-contact, for the applied force
  std::vector<std::uint8_t> contact_event;
  std::vector<std::uint8_t> contact_block_event;  // face blocks, then blocks of general ones
  std::vector<double> point_contact_weight;       // signed weight of each gather entry

  // Grid-point stage
  std::vector<double> dux, duy, duz;
  std::vector<double> inverse_mass, real_mass;
  std::vector<double> nodal_stiffness;  // k_i of mass scaling (N/m)
  double largest_eigenvalue = 4.0;      // the bound on lambda_max(diag(k)^-1 K) the masses use
  std::vector<std::uint8_t> drive_x, drive_y, drive_z;
  std::vector<double> drive_vx, drive_vy, drive_vz;
  std::vector<double> reaction_x, reaction_y, reaction_z;  // -force on driven components, else 0
  std::vector<kernels::PointSummary> point_blocks;
  std::vector<double> load_x, load_y, load_z;  // external loads (N); empty until set_point_load
  // Follower pressure (set_pressure): its triangles, the loaded points with their triangle lists,
  // and the constant loads beside it (set_point_load's while a pressure acts).
  bool pressure_on = false;      // a pressure acts: the pressure stage runs every cycle
  bool pressure_staged = false;  // the stage table has the pressure stage
  double pressure = 0.0;         // (Pa)
  std::vector<std::uint32_t> pressure_t0, pressure_t1, pressure_t2;
  std::vector<std::uint32_t> pressure_points, pressure_offsets, pressure_entries;
  std::vector<double> base_x, base_y, base_z;
  std::array<Eigen::Vector3d, geometry::boundary_count> reaction;

  std::vector<Failure> failures;
  std::unique_ptr<ContactSearch> search;
  long searches = 0;
  /// Upper bound on how far any grid point has moved since the last search (m): the sum of the
  /// largest step of every cycle, reset by an exact measurement when it passes skin / 2.
  double moved_bound = 0.0;
  std::unique_ptr<tbb::task_arena> arena;
  std::unique_ptr<StepGraph> graph;

  // Local relaxation (set_local)
  LocalRelaxation local;
  bool local_enabled = false;              // wake_ratio > 0 and no contact search
  bool local_now = false;                  // this cycle runs over the active set
  double mean_applied = 0.0;               // of the last measuring cycle (N)
  std::vector<std::uint8_t> grain_active;  // 1: cycled (all 1 while whole-model cycles run)
  std::vector<std::uint32_t> face_grain_a, face_grain_b;
  std::vector<std::uint32_t> neighbour_offsets, neighbours;  // grains sharing a face
  detail::Runs active_grains, idle_grains, active_faces;
  std::vector<std::uint8_t> local_zone_bad, local_face_event;  // per chunk
  LocalStats local_stats;
  std::unique_ptr<detail::Distributed> dist;  // Solver::distribute; null in one process

  Impl(model::Model& model, const Settings& s, std::vector<BoundaryCondition> c)
      : m(model), settings(s), conditions(std::move(c)) {
    reaction.fill(Eigen::Vector3d::Zero());
  }

  /// How the passes run their blocks: in order when serial, else over TBB in the arena.
  const parallel::Executor& executor() const {
    static const parallel::SerialExecutor serial;
    static const detail::TbbExecutor tbb;
    return settings.serial ? static_cast<const parallel::Executor&>(serial) : tbb;
  }
  /// Runs body(b) for b in [0, blocks) on the executor.
  template <class Body>
  void for_each_block(std::size_t blocks, const Body& body) const {
    executor().run(blocks, body);
  }
  /// Runs body(b, begin, end) over fixed blocks of [first, n).
  template <class Body>
  void for_blocks(std::size_t first, std::size_t n, const Body& body) const {
    parallel::for_blocks(executor(), first, n, detail::block_size, body);
  }

  void validate() const;
  void setup();
  /// The stage table and its flow graph, for the stages the scene needs so far.
  void build_graph();
  void size_contact_arrays();
  /// The drive and prescribed-velocity columns of one component (0 = x, 1 = y, 2 = z).
  std::vector<std::uint8_t>& drive_of(int component) {
    return component == 0 ? drive_x : component == 1 ? drive_y : drive_z;
  }
  std::vector<double>& velocity_of(int component) {
    return component == 0 ? drive_vx : component == 1 ? drive_vy : drive_vz;
  }
  bool broad_phase_due();
  void broad_phase_stage();
  void set_masses();
  /// Largest eigenvalue of diag(stiffness)^-1 K, K the elastic stiffness of the bonded model at
  /// the current configuration, by `steps` Lanczos steps (a lower bound that converges from below).
  double scaled_eigenvalue(const std::vector<double>& stiffness, int steps);
  /// The columns the zone and sub-contact passes read and write: the model's and the solver's
  /// (state()), or the scratch copies of the eigenvalue measurement.
  struct PassColumns {
    std::span<const double> x, y, z, dux, duy, duz;
    std::array<std::span<double>, 6> stress;  // xx, yy, zz, xy, yz, zx
    std::span<std::uint8_t> zone_status;
    std::span<double> zone_fx, zone_fy, zone_fz, zone_applied;
    std::span<double> face_nx, face_ny, face_nz;
    std::span<double> sn, tx, ty, tz, gap, tensile_strength, cohesion, tan_friction;
    std::span<const double> tan_residual;
    std::span<model::ContactState> state;
    std::span<double> fx, fy, fz, magnitude;
    std::span<std::uint8_t> event;
  };
  PassColumns state();
  kernels::ZonePassView zone_view(const PassColumns& s);
  kernels::ContactColumns contact_columns(const PassColumns& s, std::size_t begin, std::size_t end);
  kernels::FaceContactView face_view(const PassColumns& s);
  kernels::PointContactView general_view(const PassColumns& s);
  kernels::PointPassView point_view();
  void setup_local();
  /// After a measuring cycle with the local relaxation on: the new active set (LocalRelaxation).
  void update_active();
  void rebuild_runs();  // the active set's runs from grain_active
  void set_whole();
  void zone_stage();
  void contact_stage();
  void point_stage();
  /// Steps the grid points of `cycled`'s runs and, on a measuring cycle, measures those of
  /// `idle`'s (point_balance): out[b] is chunk b's summary, the cycled chunks first.
  void step_runs(const kernels::PointPassView& view, const detail::Runs& cycled,
                 const detail::Runs& idle, std::vector<kernels::PointSummary>& out);
  void pressure_stage();
  kernels::PressureView pressure_view();
  /// Lists `triangles` (flat, three grid points each) as the pressure's and turns it on.
  void install_pressure(std::vector<std::uint32_t> flat, double p);
  /// A distributed solver's share of the loaded points (its grains').
  void own_pressure_points();
  void check_stage();
  // Distributed cycles (distributed.cpp)
  void distribute(std::shared_ptr<Communicator> comm, std::vector<std::uint32_t> grain_rank);
  void distributed_zone_stage();
  void distributed_contact_stage();
  void distributed_point_stage();
  void distributed_check_stage();
  /// This rank's runs from its owned grains and faces (and the active set when local_now).
  void distributed_runs();
  /// The measuring cycle's point_blocks, as the single process's blocks or chunks sum them.
  void distributed_summaries(const kernels::PointPassView& view);
  void forward_exchange();
  void reverse_exchange();
  /// Every rank's owned columns to every rank: afterwards each holds the whole state.
  void synchronise();
  /// Runs n cycles (the last one measures); a distributed solver gathers its state at the end.
  void run_cycles(long n);
  [[noreturn]] void throw_bad_point(std::uint32_t i, const double (&force)[3],
                                    const double (&step)[3]) const;
  void record_failure(std::uint32_t i, std::uint8_t event);
  void ratio_stage();
};

}  // namespace gbm::solver
