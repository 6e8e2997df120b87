#pragma once
/// @file tessellation.hpp
/// Grains as convex polyhedra that share faces exactly.
///
/// DATA LAYOUT
/// - One global list of vertices. A face is a loop of vertex ids, stored once even when two
///   grains share it, so both grains see bit-identical coordinates.
/// - A face has a `front` grain and, when shared, a `back` grain. Its loop is counter-clockwise
///   seen from outside `front` (the right-hand normal points out of `front`, into `back`).
/// - A boundary face (on the specimen surface) has back == -1 and a boundary tag.
/// - Grains list their faces in CSR form (grain_face_offsets, grain_faces).
/// After regularisation a face can be slightly non-planar; its geometry is then defined by its
/// triangulation (face_triangles), which zoning uses on both sides.

#include <array>
#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "engine/geometry/specimen.hpp"

namespace gbm::geometry {

/// Which part of the specimen surface a face lies on.
enum class Boundary : std::uint8_t {
  interior = 0,  ///< shared by two grains
  top = 1,       ///< z = height (cylinder, box) or the highest faces (polyhedra)
  bottom = 2,    ///< z = 0 (cylinder, box) or the lowest faces (polyhedra)
  lateral = 3,   ///< curved surface of the cylinder; every other free face of polyhedra
  x_min = 4,     ///< box sides
  x_max = 5,
  y_min = 6,
  y_max = 7,
};
inline constexpr int boundary_count = 8;
const char* boundary_name(Boundary b);

/// A plane n . x = d with unit normal n pointing out of the half-space it bounds.
struct Plane {
  Eigen::Vector3d normal;
  double offset = 0.0;
  Boundary tag = Boundary::interior;
};

struct Tessellation {
  DomainSpec domain;  ///< the domain the grains fill
  std::vector<Plane>
      domain_planes;           ///< the bounding planes of a convex domain (empty for polyhedra)
  double domain_volume = 0.0;  ///< exact volume of the (faceted) domain (m3)

  std::vector<Eigen::Vector3d> vertices;  ///< (m)

  std::vector<std::uint32_t> face_offsets;   ///< CSR into face_vertices, size faces + 1
  std::vector<std::uint32_t> face_vertices;  ///< vertex loops, CCW seen from outside `front`
  std::vector<std::int32_t> face_front;      ///< grain the face normal points out of
  std::vector<std::int32_t> face_back;       ///< neighbouring grain, -1 on the boundary
  std::vector<Boundary> face_boundary;       ///< interior for shared faces

  std::vector<std::uint32_t> grain_face_offsets;  ///< CSR into grain_faces, size grains + 1
  std::vector<std::uint32_t> grain_faces;         ///< face ids of each grain, ascending

  std::vector<Eigen::Vector3d> seeds;  ///< generating point of each grain (m); centroid for imports
  std::vector<double> weights;  ///< Laguerre weight of each grain: a radius (m), 0 for Voronoi
  /// With sub-grains (GrainSpec::subgrains > 1): the grain each cell is a sub-grain of, numbered
  /// 0 .. grains - 1. The cells are then the sub-grains, the deformable blocks of the model; a
  /// face between cells of one grain is intragranular, one between grains a grain boundary.
  /// Empty when every cell is a grain.
  std::vector<std::uint32_t> parent;

  std::size_t grain_count() const {
    return grain_face_offsets.empty() ? 0 : grain_face_offsets.size() - 1;
  }
  std::size_t face_count() const { return face_front.size(); }
  std::span<const std::uint32_t> face(std::size_t f) const {
    return {face_vertices.data() + face_offsets[f], face_offsets[f + 1] - face_offsets[f]};
  }
  std::span<const std::uint32_t> grain(std::size_t g) const {
    return {grain_faces.data() + grain_face_offsets[g],
            grain_face_offsets[g + 1] - grain_face_offsets[g]};
  }
  bool shared(std::size_t f) const { return face_back[f] >= 0; }
  /// True when grain g sees face f with the stored orientation (g is the front grain).
  bool outward(std::size_t f, std::size_t g) const {
    return face_front[f] == static_cast<std::int32_t>(g);
  }
};

/// The triangles of face f, as vertex ids, CCW seen from outside the front grain. The rule is
/// deterministic and depends on the face loop only, so both grains of a shared face get the same
/// triangles. Faces are split as a fan from one vertex of their loop (no new points); the rule
/// picks the apex whose worst triangle has the best shape quality 4 sqrt(3) area / (sum of squared
/// edges), the first such apex on ties.
std::vector<std::array<std::uint32_t, 3>> face_triangles(const Tessellation& t, std::size_t f);

/// The rule of face_triangles applied to any vertex loop.
std::vector<std::array<std::uint32_t, 3>> triangulate_loop(
    const std::vector<Eigen::Vector3d>& vertices, std::span<const std::uint32_t> loop);

/// Area-weighted (Newell) normal of face f, unit length, pointing out of the front grain.
Eigen::Vector3d face_normal(const Tessellation& t, std::size_t f);
/// Area of face f (m2) as the sum of its triangles.
double face_area(const Tessellation& t, std::size_t f);

/// Per-grain measures computed from the triangulated faces.
struct GrainGeometry {
  std::vector<double> volume;             ///< (m3)
  std::vector<double> surface;            ///< (m2)
  std::vector<Eigen::Vector3d> centroid;  ///< volume centroid (m)
  std::vector<double> diameq;             ///< diameter of the sphere of equal volume (m)
  std::vector<double> sphericity;         ///< area of the equal-volume sphere / surface (-)
};
GrainGeometry measure_grains(const Tessellation& t);

/// Achieved morphology against the targets.
struct MorphologyStats {
  double diameq_mean = 0;  ///< (m)
  double diameq_sd = 0;    ///< relative to the mean
  double sphericity_mean = 0;
  double sphericity_sd = 0;
  double ks_diameq = 0;  ///< Kolmogorov-Smirnov distance of diameq/mean to lognormal(1, sd target)
  double ks_roundness = 0;  ///< KS distance of 1 - sphericity to its lognormal target
};
MorphologyStats morphology_stats(const GrainGeometry& g, const MorphologySpec& target);

/// Short-edge and small-face statistics.
struct EdgeFaceStats {
  double shortest_edge = 0;  ///< (m)
  double smallest_face = 0;  ///< (m2)
  std::size_t edges = 0;     ///< distinct edges
};
EdgeFaceStats edge_face_stats(const Tessellation& t);

/// What building a tessellation did.
struct TessellationReport {
  /// Called (when set) as each stage of a tessellation starts: "morphology iteration 3/40",
  /// "cells", "regularisation". Kept when tessellate() resets the rest of the report; how a
  /// long build shows progress.
  std::function<void(const std::string& stage)> progress;
  std::size_t seeds = 0;
  std::size_t hidden_seeds = 0;  ///< seeds whose Laguerre cell is empty in the domain
  int iterations = 0;            ///< morphology optimisation iterations run
  MorphologyStats morphology;
  EdgeFaceStats before_regularisation;
  EdgeFaceStats after_regularisation;
  std::size_t collapsed_edges = 0;
  std::size_t rejected_collapses = 0;  ///< short edges kept because collapsing them broke convexity
  double regularisation_length = 0;    ///< edges shorter than this were candidates (m)
};

/// Worker threads used to build Laguerre cells (0, the default, means one per hardware thread,
/// at most 16). Results are byte-identical for every count: each cell is computed on its own.
void set_geometry_threads(int threads);
int geometry_threads();

/// Builds the grains of a specimen: Laguerre or Poisson-Voronoi cells clipped to the domain,
/// explicit polyhedra, or imported cells (spec.grains.imported_cells, which the scene loader reads
/// from spec.grains.tess_file), then regularised.
/// Deterministic: the same spec gives byte-identical output.
/// @throws InputError for impossible specs (also for a tess_file whose cells were not read),
/// GeometryError for degenerate configurations.
Tessellation tessellate(const SpecimenSpec& spec, TessellationReport* report = nullptr);

struct SeedSet;

/// The grain of each cell of a two-scale tessellation: the grain seed (position, Laguerre radius
/// w) whose power distance |x - s|^2 - w^2 to the cell's own seed x is least, ties to the lower
/// seed, so each grain is the union of the cells whose seeds lie in its Laguerre cell. The
/// grains that receive a cell are numbered 0 .. grains - 1 in seed order.
std::vector<std::uint32_t> parent_grains(const std::vector<Eigen::Vector3d>& points,
                                         const SeedSet& grains);

/// Builds a Tessellation from imported cells (imported_cells.hpp), not regularised: matches the two
/// listings of each face (front: the polyhedron that lists it with a + sign), orients every loop
/// counter-clockwise seen from outside its front grain, sets the seeds (the cells' own, else the
/// grain centroids, with zero weights) and tags the boundary faces from their position: top and
/// bottom by z, the box sides when every other boundary face lies on a side of the bounding box (or
/// the domain type is "cube" or "box"), lateral otherwise. The domain is that box, or else a
/// cylinder of the bounding box's size with one facet per lateral plane.
/// @throws InputError naming the file and line of `cells.origin` for a face listed twice by one
/// polyhedron or twice with one sign, a face no polyhedron lists, or a polyhedron without a
/// positive volume; std::invalid_argument for cells whose sizes or ids do not fit together.
Tessellation build_tessellation(const ImportedCells& cells);

/// Checks the invariants every tessellation must satisfy and returns a list of violations
/// (empty when valid): every face has >= 3 vertices and a valid front grain, every shared face
/// is listed by both its grains, every grain is a closed surface (each edge used by two of its
/// faces, V - E + F = 2) with positive volume.
std::vector<std::string> check_tessellation(const Tessellation& t);

/// The axis-aligned box [lo, hi] of a set of points; both corners zero when there are none.
struct BoundingBox {
  Eigen::Vector3d lo;
  Eigen::Vector3d hi;
};
BoundingBox bounding_box(const std::vector<Eigen::Vector3d>& points);

}  // namespace gbm::geometry
