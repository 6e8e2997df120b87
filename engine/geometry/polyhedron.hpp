#pragma once
/// @file polyhedron.hpp
/// A convex polyhedron that remembers which plane made each face, clipped by half-spaces.
/// Internal to engine/geometry: the cell of one seed while a tessellation is built.

#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace gbm::geometry {

/// Convex polyhedron with labelled faces. Face loops are counter-clockwise seen from outside.
struct ConvexCell {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<std::uint32_t> face_offsets{0};  ///< CSR into face_vertices
  std::vector<std::uint32_t> face_vertices;
  std::vector<std::int64_t>
      face_label;  ///< who made the face: a neighbour id or a domain-plane label

  std::size_t face_count() const { return face_label.size(); }
  bool empty() const { return face_label.size() < 4; }

  /// Axis-aligned box [lo, hi]; each face gets the label given for -x, +x, -y, +y, -z, +z.
  static ConvexCell box(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
                        const std::int64_t labels[6]);

  /// Keeps the part where normal . x <= offset; the new face gets `label`. Vertices within
  /// `tolerance` of the plane count as inside. Returns false when nothing was cut.
  bool clip(const Eigen::Vector3d& normal, double offset, std::int64_t label, double tolerance);

  /// Volume, surface and centroid from a fan triangulation of each face about its vertex centroid.
  void measure(double& volume, double& surface, Eigen::Vector3d& centroid) const;
};

/// The convex hull of `points` as a ConvexCell (a box clipped by the hull's facet planes, so
/// coplanar facets form one face). Face labels are facet-plane indices. Empty when the points span
/// no volume.
ConvexCell polyhedron_hull(const std::vector<Eigen::Vector3d>& points, double tolerance);

}  // namespace gbm::geometry
