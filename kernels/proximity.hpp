#pragma once
/// @file proximity.hpp
/// Geometric tests of contact search (DESIGN section 6; reference/method.md 2.1, 2.2): the
/// projection of a grid point onto a surface triangle (narrow phase), and the cell keys, cell
/// hashes and box-overlap test of the broad phase.
///
/// EQUATIONS
/// - Triangle (a, b, c), CCW seen from the side its normal points to. Unit normal
///   n = (b - a) x (c - a) / |(b - a) x (c - a)|.
/// - Signed distance of p: d = (p - a) . n, positive on the side n points to (for a surface
///   triangle of a grain, outside the grain), negative behind it.
/// - Barycentric weights of the projection q = p - d n: with e1 = b - a, e2 = c - a, r = p - a,
///   d11 = e1.e1, d12 = e1.e2, d22 = e2.e2, r1 = r.e1, r2 = r.e2 and D = d11 d22 - d12^2,
///   evaluated as |e1 x e2|^2 (no cancellation for thin triangles):
///     wb = (d22 r1 - d12 r2) / D,  wc = (d11 r2 - d12 r1) / D,  wa = 1 - wb - wc,
///   so wa + wb + wc = 1 and wa a + wb b + wc c = q (the component of r along n drops out of
///   r1 and r2).
/// - Inside: every weight >= -projection_tolerance (dimensionless), so a point on an edge shared
///   by two triangles is inside both. Degenerate: D <= 1e-24 d11 d22 (a sliver or a point).
/// - Cells: key = floor((p - origin) / cell) per axis (signed 64-bit); cell_hash mixes the three
///   integers into 64 bits (splitmix64 finaliser), so equal keys give equal hashes. Different
///   keys can collide; a broad phase then tests one pair too many, never one too few.
/// - Boxes [lo, hi] overlap with a margin when, on every axis, the gap between them is at most
///   the margin: lo_a - margin <= hi_b and lo_b - margin <= hi_a.
///
/// UNITS: lengths in m (any consistent unit works); weights and tolerances dimensionless.
/// Pure functions of their arguments: no allocation, no I/O, no exceptions, no globals.

#include <array>
#include <cmath>
#include <cstdint>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace gbm::kernels {

/// Slack on the barycentric weights of the inside test (dimensionless).
inline constexpr double projection_tolerance = 1.0e-9;

/// Projects p onto the plane of the triangle (a, b, c) (see the header for the equations).
/// @param[in] p the point (m)
/// @param[in] a, b, c triangle corners (m), CCW seen from the side the normal points to
/// @param[out] weights barycentric weights (wa, wb, wc) of the projection, summing to 1; zero for
///   a degenerate triangle
/// @param[out] signed_distance (p - a) . n (m), n the unit normal; zero for a degenerate triangle
/// @return true when the projection lies inside the triangle (every weight >=
///   -projection_tolerance); false outside or for a degenerate (zero-area) triangle
inline bool project_point_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                   const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                                   Eigen::Vector3d& weights, double& signed_distance) noexcept {
  const Eigen::Vector3d e1 = b - a;
  const Eigen::Vector3d e2 = c - a;
  const Eigen::Vector3d r = p - a;
  const Eigen::Vector3d cross = e1.cross(e2);
  const double d11 = e1.squaredNorm();
  const double d22 = e2.squaredNorm();
  const double area2 = cross.squaredNorm();
  if (!(area2 > 1.0e-24 * d11 * d22)) {
    weights.setZero();
    signed_distance = 0.0;
    return false;
  }
  const double d12 = e1.dot(e2);
  const double r1 = r.dot(e1);
  const double r2 = r.dot(e2);
  const double wb = (d22 * r1 - d12 * r2) / area2;
  const double wc = (d11 * r2 - d12 * r1) / area2;
  weights = Eigen::Vector3d(1.0 - wb - wc, wb, wc);
  signed_distance = r.dot(cross) / std::sqrt(area2);
  return weights.minCoeff() >= -projection_tolerance;
}

/// Integer cell of p in a uniform grid of cubic cells of edge `cell` anchored at `origin`.
/// @param[in] p the point (m)
/// @param[in] origin a corner of cell (0, 0, 0) (m)
/// @param[in] cell cell edge (m), > 0
inline std::array<std::int64_t, 3> cell_key(const Eigen::Vector3d& p, const Eigen::Vector3d& origin,
                                            double cell) noexcept {
  return {static_cast<std::int64_t>(std::floor((p.x() - origin.x()) / cell)),
          static_cast<std::int64_t>(std::floor((p.y() - origin.y()) / cell)),
          static_cast<std::int64_t>(std::floor((p.z() - origin.z()) / cell))};
}

/// The splitmix64 finaliser: a bijection of 64-bit integers that spreads every input bit.
inline std::uint64_t mix_bits(std::uint64_t z) noexcept {
  z += 0x9e3779b97f4a7c15ull;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

/// 64-bit hash of a cell key (equal keys give equal hashes).
inline std::uint64_t cell_hash(const std::array<std::int64_t, 3>& key) noexcept {
  std::uint64_t h = mix_bits(static_cast<std::uint64_t>(key[0]));
  h = mix_bits(h ^ static_cast<std::uint64_t>(key[1]));
  return mix_bits(h ^ static_cast<std::uint64_t>(key[2]));
}

/// True when the boxes [lo_a, hi_a] and [lo_b, hi_b] are at most `margin` apart on every axis
/// (margin 0: they overlap or touch).
/// @param[in] lo_a, hi_a, lo_b, hi_b box corners (m), lo <= hi per axis
/// @param[in] margin allowed gap (m), >= 0
inline bool boxes_overlap(const Eigen::Vector3d& lo_a, const Eigen::Vector3d& hi_a,
                          const Eigen::Vector3d& lo_b, const Eigen::Vector3d& hi_b,
                          double margin) noexcept {
  for (int k = 0; k < 3; ++k) {
    if (lo_a[k] - margin > hi_b[k] || lo_b[k] - margin > hi_a[k]) return false;
  }
  return true;
}

}  // namespace gbm::kernels
