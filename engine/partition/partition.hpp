#pragma once
/// @file partition.hpp
/// The decomposition of one model over ranks (docs/scaling.md): the grain graph, its partition by
/// METIS, and what each rank would hold and exchange in one distributed cycle under the
/// ownership rule below. METIS is used here only.
///
/// OWNERSHIP. A rank owns whole grains: their grid points and zones. A sub-contact is owned by the
/// rank of its side A's grain, which keeps its history (damage, corroded strengths), so nothing
/// has to agree on two sides. Its side-B grid points that lie on another rank are that rank's
/// ghosts here.
///
/// ONE CYCLE (as Solver::distribute runs it). Forward: each ghost's position and displacement
/// increment (48 bytes) comes from its owner; the ghosts are the side-B grid points of a rank's
/// sub-contacts and of its faces' triangles. Then the local zones and the owned sub-contacts.
/// Reverse: the force of each owned sub-contact with a side-B point on another rank (24 bytes)
/// goes to that rank, which gathers it into its grid points in the single process's order. The
/// checks, failures, platen forces and the unbalanced-force ratio are agreed on by every rank.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "engine/model/model.hpp"

namespace gbm::partition {

/// Bytes per cycle: per ghost grid point, position and displacement increment forward (3 + 3
/// doubles); per cut sub-contact, its force back (3 doubles; a measuring cycle adds its
/// magnitude).
inline constexpr std::size_t forward_bytes_per_point = 48;
inline constexpr std::size_t reverse_bytes_per_contact = 24;

/// The grain graph in CSR form (METIS's idx_t is 32 bits in Debian's build): a vertex per grain
/// weighted by its zones, an edge per pair of grains that share sub-contacts, weighted by their
/// number.
struct GrainGraph {
  std::vector<std::int32_t> offsets;     ///< size grains + 1
  std::vector<std::int32_t> neighbours;  ///< grain ids, ascending within a vertex
  std::vector<std::int32_t> edge_weights;
  std::vector<std::int32_t> vertex_weights;
  std::size_t grains() const { return offsets.empty() ? 0 : offsets.size() - 1; }
};

GrainGraph grain_graph(const model::Model& m);

/// Each grain's part, 0 to parts - 1: METIS's multilevel k-way partition minimising the weight
/// of the cut edges (the sub-contacts cut), with the zones balanced within 3 %, from a fixed seed,
/// so that the same model gives the same partition (also when threads call it at once: METIS's
/// random state is global, so calls take turns). One part: every grain in part 0.
/// @throws InputError for parts < 1 or above the grains; std::runtime_error when METIS fails.
std::vector<std::uint32_t> partition_grains(const GrainGraph& g, int parts, int seed = 1);

/// What one rank holds and exchanges per cycle.
struct RankLoad {
  std::size_t grains = 0, zones = 0, grid_points = 0, sub_contacts = 0;  ///< owned
  std::size_t ghost_points = 0;         ///< other ranks' grid points its sub-contacts read
  std::size_t shared_points = 0;        ///< its own grid points that other ranks read
  std::size_t remote_sub_contacts = 0;  ///< owned, with a side-B point on another rank
  std::size_t neighbours = 0;           ///< ranks it exchanges with
  /// Bytes it receives and sends per cycle: forward for its ghosts and its shared points, reverse
  /// for the cut sub-contacts of other ranks and its own.
  std::size_t bytes_received = 0, bytes_sent = 0;
  /// The model's bytes for its share: its owned items at the model's bytes per item, and its
  /// ghosts at the grid points' (an estimate of a rank's memory before MPI's own).
  std::size_t model_bytes = 0;
};

struct Decomposition {
  std::vector<RankLoad> ranks;
  std::size_t cut_sub_contacts = 0;  ///< sub-contacts with a side-B point on another rank
  std::size_t halo_bytes = 0;        ///< per cycle, summed over ranks (each message once)
  double zone_imbalance = 0;         ///< largest rank's zones / the mean, minus 1
  std::size_t max_neighbours = 0;
};

/// The loads of `part` (a part per grain, as partition_grains gives) over `parts` ranks.
/// @throws InputError when `part` has another size than the grains or a part >= parts.
Decomposition decompose(const model::Model& m, const std::vector<std::uint32_t>& part, int parts);

}  // namespace gbm::partition
