#pragma once
/// @file pressure.hpp
/// A follower pressure on surface triangles: the confining pressure of a triaxial test, carried
/// by a membrane that follows the deformed surface (not a rigid wall).
///
/// EQUATIONS
/// - A surface triangle (a, b, c), CCW seen from outside, has the outward area vector
///   A n = (b - a) x (c - a) / 2 at the current positions. A pressure p (compression positive)
///   pushes it inwards with the force -p A n, one third of it on each corner (the corner's
///   tributary area), so a grid point carries
///     F_i = base_i - (p / 6) sum over its triangles t of (b_t - a_t) x (c_t - a_t),
///   the triangles summed in the order of the point's entry list. base_i is whatever constant
///   load the point carries besides (Solver::set_point_load).
/// - Over a closed surface the forces sum to zero; over an open one (the lateral surface of a
///   cylinder) they sum to -p times its area vector.
///
/// UNITS: m, Pa, N.
///
/// DATA LAYOUT ASSUMPTIONS
/// - The loaded grid points are listed once each in `points` (ascending); point k's triangles are
///   entries[offsets[k] .. offsets[k + 1]), each a triangle id into t0, t1, t2.
/// - base_x .. base_z and load_x .. load_z are indexed by grid point.
///
/// READS positions, the triangle and entry lists and the base loads; WRITES load_x .. load_z of
/// the listed points [begin, end) only. No allocation, no I/O, no exceptions, no globals.

#include <cstddef>
#include <cstdint>
#include <span>

namespace gbm::kernels {

struct PressureView {
  std::span<const double> x, y, z;                 ///< current positions (m)
  std::span<const std::uint32_t> t0, t1, t2;       ///< triangle corners, CCW seen from outside
  std::span<const std::uint32_t> points;           ///< the loaded grid points
  std::span<const std::uint32_t> offsets;          ///< size points + 1, into entries
  std::span<const std::uint32_t> entries;          ///< triangle ids of each loaded point
  std::span<const double> base_x, base_y, base_z;  ///< constant loads (N); empty: none
  std::span<double> load_x, load_y, load_z;        ///< out: the total load (N)
  double pressure = 0.0;                           ///< (Pa), compression positive
};

/// Twice the outward area vector of triangle t, (b - a) x (c - a) (m2).
inline void doubled_area_vector(const PressureView& v, std::uint32_t t, double out[3]) noexcept {
  const std::uint32_t a = v.t0[t], b = v.t1[t], c = v.t2[t];
  const double ux = v.x[b] - v.x[a], uy = v.y[b] - v.y[a], uz = v.z[b] - v.z[a];
  const double wx = v.x[c] - v.x[a], wy = v.y[c] - v.y[a], wz = v.z[c] - v.z[a];
  out[0] = uy * wz - uz * wy;
  out[1] = uz * wx - ux * wz;
  out[2] = ux * wy - uy * wx;
}

/// The loads of the listed points [begin, end) at the current positions.
inline void pressure_pass(const PressureView& v, std::size_t begin, std::size_t end) noexcept {
  const double scale = -v.pressure / 6.0;
  const bool base = !v.base_x.empty();
  for (std::size_t k = begin; k < end; ++k) {
    double sx = 0.0, sy = 0.0, sz = 0.0;
    for (std::uint32_t e = v.offsets[k]; e < v.offsets[k + 1]; ++e) {
      double n[3];
      doubled_area_vector(v, v.entries[e], n);
      sx += n[0];
      sy += n[1];
      sz += n[2];
    }
    const std::uint32_t p = v.points[k];
    v.load_x[p] = (base ? v.base_x[p] : 0.0) + scale * sx;
    v.load_y[p] = (base ? v.base_y[p] : 0.0) + scale * sy;
    v.load_z[p] = (base ? v.base_z[p] : 0.0) + scale * sz;
  }
}

}  // namespace gbm::kernels
