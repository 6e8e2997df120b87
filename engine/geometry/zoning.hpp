#pragma once
/// @file zoning.hpp
/// Cuts every grain into tetrahedral zones, with face triangulations that match on both sides of
/// every shared face, and lists the matching grid-point pairs of each shared face (the input of the
/// sub-contacts).
///
/// DATA LAYOUT
/// - Grid points belong to one grain each (grains share no grid points); the grid points of a
///   grain are contiguous (grain_point_offsets), and so are its zones (grain_zone_offsets).
/// - A zone lists four grid points of its grain with positive orientation:
///   det[p1 - p0, p2 - p0, p3 - p0] > 0.
/// - Surface triangles are grouped per tessellation face (face_triangle_offsets). For a shared
///   face, triangle k is stored twice, once with the front grain's grid points (front_triangles)
///   and once with the back grain's (back_triangles), in the same vertex order, so
///   front_triangles[k][i] and back_triangles[k][i] sit at the same position. The order is CCW seen
///   from outside the front grain. For a boundary face, back_triangles holds invalid_point.
/// - Interface pairs are grouped per shared face (pair_offsets, indexed by the position of the face
///   in shared_faces). Each pair is a grid point of the front grain, its twin of the back grain at
///   the same position, and the tributary area: one third of every triangle of the face around the
///   point, so the areas of a face sum to the face area.

#include <array>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "engine/geometry/tessellation.hpp"

namespace gbm::geometry {

inline constexpr std::uint32_t invalid_point = 0xffffffffu;

struct Mesh {
  // Grid points
  std::vector<Eigen::Vector3d> points;     ///< (m)
  std::vector<std::uint32_t> point_grain;  ///< owning grain
  std::vector<std::uint8_t>
      point_boundary;  ///< bit (1 << Boundary) for every boundary tag it lies on
  std::vector<std::uint32_t> grain_point_offsets;  ///< size grains + 1

  // Zones
  std::vector<std::array<std::uint32_t, 4>> zones;  ///< positively oriented tetrahedra
  std::vector<std::uint32_t> zone_grain;            ///< owning grain
  std::vector<std::uint32_t> grain_zone_offsets;    ///< size grains + 1

  // Surface triangles per tessellation face
  std::vector<std::uint32_t> face_triangle_offsets;  ///< size faces + 1
  std::vector<std::array<std::uint32_t, 3>> front_triangles;
  std::vector<std::array<std::uint32_t, 3>> back_triangles;
  /// The boundary tag of every tessellation face (Boundary::interior for a shared one), so a
  /// surface load finds its triangles (surface_triangles).
  std::vector<Boundary> face_boundary;

  // Interface pairs per shared face
  std::vector<std::uint32_t>
      shared_faces;  ///< tessellation face ids of the shared faces, ascending
  std::vector<Eigen::Vector3d> shared_face_normal;  ///< unit normal, out of the front grain
  std::vector<double> shared_face_area;             ///< (m2), the sum of its triangles
  std::vector<std::uint32_t> pair_offsets;          ///< size shared_faces + 1
  std::vector<std::uint32_t> pair_front;            ///< grid point on the front grain
  std::vector<std::uint32_t> pair_back;             ///< its twin on the back grain
  std::vector<double> pair_area;                    ///< tributary area (m2)

  /// The grain each cell is a sub-grain of (Tessellation::parent); empty when every cell is a
  /// grain of its own.
  std::vector<std::uint32_t> grain_parent;

  std::size_t grain_count() const {
    return grain_point_offsets.empty() ? 0 : grain_point_offsets.size() - 1;
  }
};

/// The triangles of the specimen's surface whose face carries one of the tags in `tags` (a bit
/// 1 << Boundary per tag), as grid points of their grain, CCW seen from outside: the cross product
/// (p1 - p0) x (p2 - p0) points out of the specimen. In face order, then triangle order.
std::vector<std::array<std::uint32_t, 3>> surface_triangles(const Mesh& m, std::uint8_t tags);

/// Zone quality over the whole mesh.
struct ZoneQuality {
  double shortest_edge = 0;    ///< (m)
  double longest_edge = 0;     ///< (m)
  double smallest_volume = 0;  ///< (m3)
  double total_volume = 0;     ///< (m3)
  /// Worst aspect ratio: longest edge over the smallest height, normalised so that the regular
  /// tetrahedron has 1 (aspect = longest_edge / min_height * sqrt(2/3)).
  double worst_aspect = 0;
  double mean_aspect = 0;
};

/// Zones every grain of `t` as `spec` says.
/// fan: one point at the grain centroid plus the face vertices; one zone per face triangle.
/// refined: the fan, then longest-edge bisection (every zone containing the bisected edge is split;
/// a bisected surface edge is bisected in every grain that has it) until no zone edge is longer
/// than spec.max_edge.
/// @throws InputError when spec.max_edge is not positive in refined mode; GeometryError when a
/// grain cannot be zoned with positive volumes.
Mesh zone_tessellation(const Tessellation& t, const ZoningSpec& spec);

ZoneQuality zone_quality(const Mesh& m);

/// Signed volume of a tetrahedron (m3): det[b - a, c - a, d - a] / 6.
double tetrahedron_volume(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                          const Eigen::Vector3d& c, const Eigen::Vector3d& d);

}  // namespace gbm::geometry
