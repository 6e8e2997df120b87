#pragma once
/// @file contact_search.hpp
/// Contact search between grains that were not neighbours (DESIGN section 6; reference/method.md
/// 2.1, 2.2): after grains separate or slide, a surface grid point of one grain can meet a surface
/// triangle of another. The search makes unbonded vertex-to-triangle sub-contacts for such pairs
/// and retires sub-contacts that are no longer intact and have opened far.
///
/// METHOD
/// - Surfaces: every grain keeps its surface triangles (from the mesh: the front triangles of each
///   tessellation face belong to its front grain; the back triangles of a shared face, with their
///   orientation reversed, to its back grain; boundary-face triangles to their grain), each CCW
///   seen from outside its grain, and its surface grid points (the corners of those triangles).
///   The tributary area of a surface grid point is one third of the area of its grain's surface
///   triangles around it (at the mesh positions).
/// - Trigger: needed() is true when some grid point has moved more than skin / 2 since the last
///   search (or since construction, before the first one). Between two searches two grid points
///   then approach each other by at most the skin.
/// - Broad phase: grain boxes over the current surface grid points, inflated by the skin on every
///   side; a uniform hash grid of cell edge = the largest inflated box extent (so a box touches at
///   most 2 x 2 x 2 cells) lists the grains of every cell; two grains of a cell whose inflated
///   boxes overlap are a pair, counted only in the cell that holds the larger of their low
///   corners (so once), and the pairs, sorted, go to the narrow phase.
/// - Narrow phase, for a pair (G, H) with G < H, first the surface grid points of G against the
///   triangles of H, then those of H against the triangles of G; grid points ascending. A grid
///   point p of G that no sub-contact couples to H yet, and that lies within `gap` of H's box, is
///   projected onto every surface triangle of H (kernels::project_point_triangle); a triangle
///   qualifies when the projection lies inside it and the signed distance d (positive outside H)
///   satisfies -(skin + gap) <= d <= gap (the lower bound keeps the far side of H out: a point
///   that approached from outside cannot have gone deeper between two searches) and some of p's
///   own surface faces it (its facing area, below, is > 0: a triangle seen edge-on or from behind
///   by p's faces is passed over, so a grid point pressed across an edge of H is not given H's side
///   face). Of the qualifying triangles the one with the largest d (the nearest face of a convex
///   grain) wins, the first one on ties; p gets one new sub-contact with that triangle.
/// - Coupling: a sub-contact couples its side-A grid point to the grain of b0, and each side-B
///   grid point with a positive weight to the grain of a. A grid point is never given a second
///   sub-contact with a grain it is already coupled to: bonded and broken sub-contacts of the
///   tessellation are not duplicated, and the second direction of a pair skips the grid points
///   that the first direction's new sub-contacts already reach (so a face met from both sides
///   is counted once where the two meshes match).
/// - New sub-contact (appended at the end, in the order of the narrow phase): a = p, b0..b2 = the
///   triangle's corners in its stored (outward CCW) order, w0..w2 = the barycentric weights with
///   weights below kernels::projection_tolerance set to 0 and the rest renormalised to sum 1,
///   normal n = minus the triangle's outward unit normal (from A's grain into B's), area = p's
///   tributary area projected on the contact plane, (1/3) sum_t max(0, S_t . n) over the surface
///   triangles t of p's grain around p (S_t the outward area vector at the current positions),
///   so a grid point on one face that faces the triangle gets the tributary area a bonded
///   sub-contact has, and faces of the grain turned away add nothing (one third of every
///   triangle around a polyhedron corner would count all faces meeting there), sn = ts = 0, T = c =
///   T0 = c0 = 0, tan_friction = tan_residual = tan(material residual friction), state unbonded,
///   failure_cycle -1, failure_time and failure_real_time NaN, face invalid_id.
/// - Retirement (done before the new sub-contacts are made, so a retired one never blocks a new
///   one): a sub-contact that is not intact (Retirement::not_intact; Retirement::search_made
///   limits this to face == invalid_id), whose normal stress is exactly 0 and whose gap
///   (sum_k w_k x_bk - x_a) . n exceeds 2 skin is removed. All columns of SubContactStore are
///   compacted in order, ContactFaceStore::contact_offsets is remapped so each face keeps its
///   (shrunk) contiguous range, and contact_map() tells where every old sub-contact went.
///
/// FOR THE CALLER (the solver)
/// - After a search with created + retired > 0, sub-contact ids have changed: ids of kept
///   sub-contacts are contact_map()[old] (ascending, so the order is kept), retired ones map to
///   model::invalid_id, and the new ones are the last `created` ids. Per-sub-contact scratch
///   arrays must be resized to model.contacts.size(), arrays that hold history by sub-contact id
///   remapped with contact_map(), and the sub-contact -> contact-face table rebuilt from
///   contact_faces.contact_offsets. The gather lists are rebuilt by search() itself.
/// - Sub-contacts with face == invalid_id keep their stored normal in the contact stage; call
///   update_normals() before it each cycle so they follow their triangle.
/// - Ids kept elsewhere (Solver::failures(), crack catalogues) refer to the old numbering;
///   Retirement::search_made keeps every tessellation sub-contact, and so every id below the first
///   search-made one, in place.
/// - Construction takes the positions of the model as the reference of needed(); call search()
///   once before cycling when grains may already lie close without a shared face. In a fresh
///   tessellation that happens wherever grains touch only along an edge or at a vertex (four or
///   more grains around an edge): the first search gives those grid points unbonded sub-contacts
///   at zero gap (on the default 5,300-grain specimen 5,365 of them, 5 % of the bonded area).
///
/// LIMITS: the area is not clipped to the overlap of the two surfaces (a grid point at the rim of
/// an overlap gets its whole facing area); the weights stay those of creation (side B is the
/// material point first touched, so after a slide of the order of a triangle the sub-contact no
/// longer lies over its triangle, and it goes only when it opens); where the meshes of the two
/// sides differ a face can be met from both sides.
/// Parallel (oneTBB, in the caller's task arena) over grains for the boxes, over cell buckets for
/// the box pairing and over grain pairs for the narrow phase, and deterministic: pairs are
/// independent (a pair (G, H) couples only G's points to H and H's to G), each fixed chunk of pairs
/// collects its own new sub-contacts and the chunks are appended in pair order, so the same model
/// gives the same sub-contacts in the same order at any thread count.

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "engine/geometry/zoning.hpp"
#include "engine/model/model.hpp"

namespace gbm::solver {

/// What one search did.
struct SearchResult {
  std::size_t pairs_tested = 0;  ///< grain pairs whose inflated boxes overlap (narrow phase run)
  std::size_t created = 0;       ///< new unbonded sub-contacts, appended at the end
  std::size_t retired = 0;       ///< sub-contacts removed
};

/// Which sub-contacts retirement may remove (besides the gap and stress conditions).
enum class Retirement : std::uint8_t {
  not_intact = 0,   ///< every sub-contact that is not intact (broken or unbonded)
  search_made = 1,  ///< only those made by a search (face == invalid_id): tessellation ids stay
};

class ContactSearch {
 public:
  /// Takes the surface triangles and grid points of every grain from `mesh`, whose grid points
  /// must be the model's (the mesh the model was built from), and the model's current positions
  /// as the reference of needed().
  /// @param[in] m the model
  /// @param[in] mesh the zoned mesh of the model
  /// @param[in] skin skin distance (m), > 0: search trigger, box inflation, retirement gap / 2
  /// @param[in] gap detection gap (m), in [0, 2 skin]: a grid point within `gap` of a triangle
  ///   gets a sub-contact; at most 2 skin, so a new sub-contact is not retired at the next search
  ///   (a gap of at least the skin leaves no approach between two searches undetected)
  /// @param[in] retirement which sub-contacts retirement may remove
  /// @throws InputError for a skin or gap out of range or a mesh that does not match the model.
  ContactSearch(const model::Model& m, const geometry::Mesh& mesh, double skin, double gap,
                Retirement retirement = Retirement::not_intact);

  /// True when some grid point moved more than skin / 2 since the last search (or construction),
  /// or when the model's number of grid points differs from the one searched.
  bool needed(const model::Model& m) const;
  /// The largest distance (m) any grid point has moved since the last search (or construction).
  double largest_displacement(const model::Model& m) const;

  /// Retires far-open sub-contacts, makes new unbonded ones, rebuilds the gather lists when
  /// anything changed and takes the current positions as the reference of needed() (see the
  /// header for the method and for what the caller must resize).
  /// @param[in,out] m the model: its sub-contacts, contact-face offsets and gather lists change
  /// @throws InputError when the model's grid points do not match the mesh of construction.
  SearchResult search(model::Model& m);

  /// Sets the normal of every sub-contact with face == invalid_id and three side-B grid points to
  /// minus the unit normal of the triangle (b0, b1, b2) at the current positions (a degenerate
  /// triangle keeps the stored normal). Sub-contacts below `first` are left alone (the solver
  /// passes its first search-made one).
  void update_normals(model::Model& m, std::size_t first = 0) const;

  /// Where the sub-contacts present before the last search went: new id, or model::invalid_id for
  /// a retired one (empty before the first search).
  const std::vector<std::uint32_t>& contact_map() const { return contact_map_; }

  double skin() const { return skin_; }  ///< (m)
  double gap() const { return gap_; }    ///< (m)
  /// Surface grid points of grain g, ascending.
  std::span<const std::uint32_t> surface_points(std::size_t g) const;
  /// Number of surface triangles of grain g.
  std::size_t surface_triangle_count(std::size_t g) const;
  /// Tributary surface area of grid point p at the mesh positions (m2): one third of every
  /// surface triangle of its grain around it; 0 for an interior grid point.
  double tributary_area(std::uint32_t p) const { return tributary_area_[p]; }
  /// Tributary area of grid point p projected on a plane of unit normal n at the current
  /// positions (m2): (1/3) sum_t max(0, S_t . n) over its grain's surface triangles t around p.
  double facing_area(const model::Model& m, std::uint32_t p, const Eigen::Vector3d& n) const;

 private:
  void retire(model::Model& m, SearchResult& result);
  void make_boxes(const model::Model& m);
  /// Grain pairs (g << 32 | h, g < h) whose inflated boxes overlap, ascending.
  std::vector<std::uint64_t> overlapping_pairs() const;
  /// A surface triangle with its box grown by skin + gap (m).
  struct NearTriangle {
    std::uint32_t triangle;
    Eigen::Vector3d lo, hi;
  };
  /// A sub-contact the narrow phase found, appended to the store after all pairs are done.
  struct NewContact {
    std::uint32_t a;
    std::array<std::uint32_t, 3> b;
    std::array<double, 3> w;
    double area;
    std::array<double, 3> normal;
    /// Initial gap (m): the separation found, or 0 where the point already overlaps (an overlap
    /// found late is forgiven rather than released as an impulse).
    double gap;
  };
  void narrow_phase(const model::Model& m, std::uint32_t g, std::uint32_t h,
                    std::vector<std::uint64_t>& added, std::vector<NearTriangle>& near,
                    std::vector<NewContact>& made) const;

  double skin_ = 0.0;
  double gap_ = 0.0;
  Retirement retirement_ = Retirement::not_intact;
  std::size_t point_count_ = 0;

  // Surfaces, CSR per grain
  std::vector<std::uint32_t> triangle_offsets_;                      ///< size grains + 1
  std::vector<std::uint32_t> triangle_a_, triangle_b_, triangle_c_;  ///< CCW seen from outside
  std::vector<std::uint32_t> surface_offsets_;                       ///< size grains + 1
  std::vector<std::uint32_t> surface_points_;
  std::vector<double> tributary_area_;                 ///< per grid point (m2)
  std::vector<std::uint32_t> point_triangle_offsets_;  ///< size grid points + 1
  std::vector<std::uint32_t> point_triangles_;         ///< surface triangles around each point

  // State of the last search
  std::vector<double> last_x_, last_y_, last_z_;  ///< positions (m)
  std::vector<std::uint32_t> contact_map_;

  // Scratch of search()
  std::vector<Eigen::Vector3d> box_lo_, box_hi_;    ///< current boxes of the surface points (m)
  std::vector<Eigen::Vector3d> surface_positions_;  ///< current positions of surface_points_ (m)
  std::vector<std::uint32_t> coupled_offsets_;      ///< size grid points + 1
  std::vector<std::uint32_t> coupled_grains_;       ///< grains each grid point is coupled to
  std::vector<std::uint32_t> coupled_fill_;         ///< next free slot of each grid point
};

}  // namespace gbm::solver
