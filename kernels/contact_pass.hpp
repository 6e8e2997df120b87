#pragma once
/// @file contact_pass.hpp
/// The sub-contact pass of the mechanical cycle, in two kinds:
/// - face_contact_pass: the bonded twin pairs of the tessellation's shared faces. Every such
///   sub-contact couples one grid point a of the face's front grain to its twin b on the back
///   grain (weight 1), and all sub-contacts of a face share the face's normal. The pass takes the
///   face's current normal from the mid-surface of its two sides, then runs the contact law of
///   every sub-contact of the face. It reads no weights, no third grid points and no per-contact
///   normal: a twin pair needs none of them.
/// - point_contact_pass: the general vertex-to-triangle sub-contacts that contact search makes
///   (a on side A, up to three weighted grid points b0..b2 on side B, a normal of their own).
///
/// EQUATIONS
/// - Face normal: n = S / |S|, S = sum over the face's triangles of (q1 - q0) x (q2 - q0), where q
///   is the mid-point of a triangle corner on side A and its twin on side B (the mid-surface). A
///   face whose S is 0 keeps S = 0 as its normal (no triangles), which no sub-contact reads.
/// - Relative displacement increment of B with respect to A: du = du_b - du_a (twin pair) or
///   sum_k w_k du_bk - du_a (general).
/// - The contact law (contact_law.hpp) from the previous normal to the current one, then the force
///   on B, F = (sn n + ts) area (A receives -F), and on Measure cycles |F|.
///
/// UNITS: m, m2, Pa, N; kn, ks in Pa/m: the view's ContactLawParams, or each sub-contact's own
/// (ContactColumns::kn, ks) in a mineral specimen.
///
/// DATA LAYOUT ASSUMPTIONS
/// - Faces: contact_offsets (size faces + 1) gives each face's contiguous range of sub-contacts;
///   triangle_offsets (size faces + 1) its range of triangles, whose corners are ta0..ta2 on side
///   A and tb0..tb2 (the twins, same order) on side B.
/// - Face normals nx, ny, nz hold the previous cycle's normal on entry and the current one on exit.
/// - Sub-contact columns are indexed by sub-contact id; a twin pair's side-B point is `b`.
///
/// face_contact_pass READS x, y, z, dux, duy, duz, the face offsets and triangle corners, a, b,
/// area, tan_residual; READS AND WRITES nx, ny, nz of its faces, and sn, tx, ty, tz, gap, state,
/// tensile_strength, cohesion, tan_friction of their sub-contacts (the last four only when a bond
/// breaks); WRITES fx, fy, fz, event (and magnitude, when Measure) of those sub-contacts.
/// point_contact_pass reads and writes the same sub-contact columns over a range of sub-contacts,
/// and reads b0..b2, w0..w2 and the normal nx, ny, nz of each sub-contact (set by contact search).
/// Disjoint ranges of faces, or of general sub-contacts, may run concurrently.
/// No allocation, no I/O, no exceptions, no globals.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "kernels/contact_law.hpp"
#include "kernels/traffic.hpp"

namespace gbm::kernels {

/// Marks an unused side-B grid point of a general sub-contact.
inline constexpr std::uint32_t no_point = std::numeric_limits<std::uint32_t>::max();

/// The stress and strength columns that both kinds of sub-contact update, and their forces.
struct ContactColumns {
  std::span<const double> area;  ///< (m2)
  std::span<double> sn;          ///< normal stress (Pa), compression-positive
  std::span<double> tx, ty, tz;  ///< shear stress vector (Pa)
  std::span<double> gap;         ///< normal gap (m), opening positive (contact_law.hpp)
  std::span<double> tensile_strength, cohesion, tan_friction;  ///< written when a bond breaks
  std::span<const double> tan_residual;                        ///< tan(phi_r)
  std::span<ContactState> state;                               ///< written when a bond breaks
  std::span<double> fx, fy, fz;   ///< force on side B (N); side A receives minus it
  std::span<double> magnitude;    ///< |force| (N); written when Measure
  std::span<std::uint8_t> event;  ///< ContactEvent of this step
  /// Spring stiffnesses of each sub-contact (Pa/m), a mineral specimen's; empty: every
  /// sub-contact has the view's ContactLawParams.
  std::span<const double> kn = {}, ks = {};
};

/// View for face_contact_pass (see DATA LAYOUT ASSUMPTIONS above).
struct FaceContactView {
  // Grid points
  std::span<const double> x, y, z;        ///< current positions (m)
  std::span<const double> dux, duy, duz;  ///< displacement increments of this step (m)
  // Faces
  std::span<const std::uint32_t> contact_offsets;   ///< size faces + 1
  std::span<const std::uint32_t> triangle_offsets;  ///< size faces + 1
  std::span<const std::uint32_t> ta0, ta1, ta2;     ///< triangle corners on side A
  std::span<const std::uint32_t> tb0, tb1, tb2;     ///< their twins on side B
  std::span<double> nx, ny, nz;                     ///< face normal: previous in, current out
  // Sub-contacts
  std::span<const std::uint32_t> a, b;  ///< grid points on side A and B
  ContactColumns c;
  ContactLawParams law;
};

/// View for point_contact_pass (see DATA LAYOUT ASSUMPTIONS above).
struct PointContactView {
  std::span<const double> dux, duy, duz;      ///< displacement increments of this step (m)
  std::span<const std::uint32_t> a;           ///< grid point on side A
  std::span<const std::uint32_t> b0, b1, b2;  ///< side-B grid points (no_point when unused)
  std::span<const double> w0, w1, w2;         ///< their weights
  std::span<const double> nx, ny, nz;         ///< unit normal A to B (previous = current)
  ContactColumns c;
  ContactLawParams law;
};

/// Sub-contacts per chunk of the vectorised law (the chunk buffers hold 13 x contact_chunk
/// doubles).
inline constexpr std::size_t contact_chunk = 64;

/// The law's inputs that vary per sub-contact and are not columns: both normals and the relative
/// increment, gathered for a chunk of consecutive sub-contacts.
struct ContactChunk {
  alignas(64) double nx[contact_chunk], ny[contact_chunk], nz[contact_chunk];  ///< current normal
  /// The plane's rotation from the previous normal o to n (the same for all sub-contacts of a
  /// face): w = o x n and 1 / (1 + o . n), both 0 when there is nothing to rotate or the normal
  /// turned by 180 degrees (o . n <= -1 + 1e-12), as contact_law.hpp's rotate_shear says.
  alignas(64) double wx[contact_chunk], wy[contact_chunk], wz[contact_chunk];
  alignas(64) double inverse[contact_chunk];
  alignas(64) double ux[contact_chunk], uy[contact_chunk], uz[contact_chunk];  ///< du of B - A (m)
  alignas(64) double state[contact_chunk];  ///< ContactState as a number
  alignas(64) double event[contact_chunk];  ///< out: ContactEvent as a number
};

/// The rotation terms of the plane from the previous unit normal o to the current n (see
/// ContactChunk): w = o x n and 1 / (1 + o . n), or zeros when o . n <= -1 + 1e-12.
inline void plane_rotation(const double (&o)[3], const double (&n)[3], double (&w)[3],
                           double& inverse) noexcept {
  const double c = (o[0] * n[0] + o[1] * n[1]) + o[2] * n[2];
  const bool turn = c > -1.0 + 1.0e-12;
  w[0] = turn ? o[1] * n[2] - o[2] * n[1] : 0.0;
  w[1] = turn ? o[2] * n[0] - o[0] * n[2] : 0.0;
  w[2] = turn ? o[0] * n[1] - o[1] * n[0] : 0.0;
  inverse = turn ? 1.0 / (1.0 + c) : 0.0;
}

/// One sub-contact's step of the contact law (contact_law.hpp's contact_update) and its force,
/// written out in scalars with selects instead of branches so that a loop over sub-contacts
/// vectorises. The same operations as contact_update, rotate_shear, limit_broken and
/// contact_traction, except that the rotation's division by 1 + o . n is a multiplication by its
/// inverse, taken once per face (tested against them to round-off).
/// @param[in] n current unit normal; @param[in] w, inverse the plane's rotation (plane_rotation)
/// @param[in] u relative displacement increment of B with respect to A (m)
/// @param[in,out] sn, t normal and shear stress (Pa)
/// @param[in,out] gap normal gap (m), opening positive
/// @param[in] tensile, cohesion, tan_friction, tan_residual strengths of the sub-contact
/// @param[in] state ContactState as a number (0 intact, 1 and 2 broken, 3 unbonded)
/// @param[out] f force on side B (N) for area `area`
/// @return ContactEvent as a number (0 none, 1 broke in tension, 2 broke in shear)
inline double contact_law_item(const ContactLawParams& law, const double (&n)[3],
                               const double (&w)[3], double inverse, const double (&u)[3],
                               double& sn, double (&t)[3], double& gap, double tensile,
                               double cohesion, double tan_friction, double tan_residual,
                               double state, double area, double (&f)[3]) noexcept {
  // 1. Shear stress follows the plane (rotate_shear): t + w x t + w x (w x t) / (1 + c).
  const double tx = t[0], ty = t[1], tz = t[2];
  const double magnitude2 = (tx * tx + ty * ty) + tz * tz;
  const double wx = w[0], wy = w[1], wz = w[2];
  const double vx = wy * tz - wz * ty, vy = wz * tx - wx * tz, vz = wx * ty - wy * tx;
  const double qx = wy * vz - wz * vy, qy = wz * vx - wx * vz, qz = wx * vy - wy * vx;
  double rx = (tx + vx) + qx * inverse;
  double ry = (ty + vy) + qy * inverse;
  double rz = (tz + vz) + qz * inverse;
  const double along = (rx * n[0] + ry * n[1]) + rz * n[2];
  rx = rx - along * n[0];
  ry = ry - along * n[1];
  rz = rz - along * n[2];
  const double rotated2 = (rx * rx + ry * ry) + rz * rz;
  const double rescale = std::sqrt(magnitude2 / rotated2);
  const bool keep = magnitude2 == 0.0;
  const bool lost = !(rotated2 > 0.0);
  double sx = keep ? tx : (lost ? 0.0 : rx * rescale);
  double sy = keep ? ty : (lost ? 0.0 : ry * rescale);
  double sz = keep ? tz : (lost ? 0.0 : rz * rescale);
  // 2. Gap and springs: intact sn - kn dun, broken or unbonded -kn g.
  const double dun = (u[0] * n[0] + u[1] * n[1]) + u[2] * n[2];
  const double g = gap + dun;
  const bool intact = state == 0.0;
  double s = intact ? sn - law.kn * dun : -law.kn * g;
  gap = g;
  sx = sx - law.ks * (u[0] - dun * n[0]);
  sy = sy - law.ks * (u[1] - dun * n[1]);
  sz = sz - law.ks * (u[2] - dun * n[2]);
  // 3. Strength. (Bit operators on bools, not && and ||, keep the function free of branches.)
  const bool tension = intact & (-s > tensile);
  const double compression = s > 0.0 ? s : 0.0;
  const double strength = cohesion + compression * tan_friction;
  const double shear2 = (sx * sx + sy * sy) + sz * sz;
  const bool slip = intact & !tension & (shear2 > strength * strength);
  // The rule of a non-intact sub-contact (limit_broken), for broken ones and for a shear break.
  const bool open = s < 0.0;
  const double limit = s * tan_residual;
  const double scale = limit / std::sqrt(shear2);
  const bool capped = !open & (shear2 > limit * limit);
  const bool limited = !intact | slip;
  const bool zero = tension | (limited & open);
  const bool cap = !zero & limited & capped;
  s = zero ? 0.0 : s;
  sx = zero ? 0.0 : (cap ? sx * scale : sx);
  sy = zero ? 0.0 : (cap ? sy * scale : sy);
  sz = zero ? 0.0 : (cap ? sz * scale : sz);
  sn = s;
  t[0] = sx;
  t[1] = sy;
  t[2] = sz;
  // Force on B: (sn n + ts) area.
  f[0] = (s * n[0] + sx) * area;
  f[1] = (s * n[1] + sy) * area;
  f[2] = (s * n[2] + sz) * area;
  return tension ? 1.0 : (slip ? 2.0 : 0.0);
}

/// The vectorised loop of contact_chunk_pass: with Own, each sub-contact's stiffnesses c.kn and
/// c.ks; without, `law`'s for all (the same instructions as before per-contact stiffness was).
template <bool Measure, bool Own>
inline void contact_chunk_loop(const ContactColumns& c, const ContactLawParams& law,
                               std::size_t first, std::size_t count, ContactChunk& k) noexcept {
  double* __restrict sn = c.sn.data() + first;
  double* __restrict tx = c.tx.data() + first;
  double* __restrict ty = c.ty.data() + first;
  double* __restrict tz = c.tz.data() + first;
  double* __restrict gap = c.gap.data() + first;
  const double* __restrict tensile = c.tensile_strength.data() + first;
  const double* __restrict cohesion = c.cohesion.data() + first;
  const double* __restrict tan_friction = c.tan_friction.data() + first;
  const double* __restrict tan_residual = c.tan_residual.data() + first;
  const double* __restrict area = c.area.data() + first;
  const double* __restrict kn = Own ? c.kn.data() + first : nullptr;
  const double* __restrict ks = Own ? c.ks.data() + first : nullptr;
  double* __restrict fx = c.fx.data() + first;
  double* __restrict fy = c.fy.data() + first;
  double* __restrict fz = c.fz.data() + first;
  double* __restrict magnitude = Measure ? c.magnitude.data() + first : nullptr;
#pragma GCC ivdep
  for (std::size_t i = 0; i < count; ++i) {
    const double n[3] = {k.nx[i], k.ny[i], k.nz[i]};
    const double w[3] = {k.wx[i], k.wy[i], k.wz[i]};
    const double u[3] = {k.ux[i], k.uy[i], k.uz[i]};
    double s = sn[i];
    double t[3] = {tx[i], ty[i], tz[i]};
    double g = gap[i];
    double f[3];
    ContactLawParams own = law;
    if constexpr (Own) own = {kn[i], ks[i]};
    const double e = contact_law_item(own, n, w, k.inverse[i], u, s, t, g, tensile[i], cohesion[i],
                                      tan_friction[i], tan_residual[i], k.state[i], area[i], f);
    gap[i] = g;
    sn[i] = s;
    tx[i] = t[0];
    ty[i] = t[1];
    tz[i] = t[2];
    fx[i] = f[0];
    fy[i] = f[1];
    fz[i] = f[2];
    if constexpr (Measure) magnitude[i] = std::sqrt((f[0] * f[0] + f[1] * f[1]) + f[2] * f[2]);
    k.event[i] = e;
  }
}

/// The law over the `count` sub-contacts from `first` whose normals, increments and states are in
/// `k`: stresses and forces into the columns (magnitudes when Measure), events into k.event; the
/// strengths and state of a sub-contact that broke are written after the vectorised loop. The
/// stiffnesses are c.kn and c.ks where those are given, `law`'s otherwise.
/// @return nonzero when some bond broke
template <bool Measure>
inline std::uint8_t contact_chunk_pass(const ContactColumns& c, const ContactLawParams& law,
                                       std::size_t first, std::size_t count,
                                       ContactChunk& k) noexcept {
  if (c.kn.empty())
    contact_chunk_loop<Measure, false>(c, law, first, count, k);
  else
    contact_chunk_loop<Measure, true>(c, law, first, count, k);
  bool any = false;
  for (std::size_t i = 0; i < count; ++i) {
    const auto e = static_cast<std::uint8_t>(k.event[i]);
    c.event[first + i] = e;
    if (e == 0) continue;
    // A bond broke (its stress already follows the broken rule, above): it loses its bond.
    any = true;
    const std::size_t j = first + i;
    lose_bond(e == 1 ? ContactState::broken_tension : ContactState::broken_shear, c.state[j],
              c.tensile_strength[j], c.cohesion[j], c.tan_friction[j], c.tan_residual[j]);
  }
  return any ? 1 : 0;
}

/// The current unit normal of face f from the mid-surface of its two sides (zero when the face has
/// no triangles).
inline void face_normal(const FaceContactView& v, std::size_t f, double (&n)[3]) noexcept {
  double sx = 0.0, sy = 0.0, sz = 0.0;
  for (std::uint32_t k = v.triangle_offsets[f]; k < v.triangle_offsets[f + 1]; ++k) {
    const std::uint32_t a0 = v.ta0[k], a1 = v.ta1[k], a2 = v.ta2[k];
    const std::uint32_t b0 = v.tb0[k], b1 = v.tb1[k], b2 = v.tb2[k];
    const double q0x = 0.5 * (v.x[a0] + v.x[b0]), q0y = 0.5 * (v.y[a0] + v.y[b0]),
                 q0z = 0.5 * (v.z[a0] + v.z[b0]);
    const double ex = 0.5 * (v.x[a1] + v.x[b1]) - q0x, ey = 0.5 * (v.y[a1] + v.y[b1]) - q0y,
                 ez = 0.5 * (v.z[a1] + v.z[b1]) - q0z;
    const double gx = 0.5 * (v.x[a2] + v.x[b2]) - q0x, gy = 0.5 * (v.y[a2] + v.y[b2]) - q0y,
                 gz = 0.5 * (v.z[a2] + v.z[b2]) - q0z;
    sx += ey * gz - ez * gy;
    sy += ez * gx - ex * gz;
    sz += ex * gy - ey * gx;
  }
  const double norm = std::sqrt((sx * sx + sy * sy) + sz * sz);
  if (norm > 0) {
    sx /= norm;
    sy /= norm;
    sz /= norm;
  }
  n[0] = sx;
  n[1] = sy;
  n[2] = sz;
}

/// Twin-pair sub-contacts of the faces [face_begin, face_end).
/// @return nonzero when some bond of the range broke in this step
template <bool Measure>
inline std::uint8_t face_contact_pass(const FaceContactView& v, std::size_t face_begin,
                                      std::size_t face_end) noexcept {
  std::uint8_t any = 0;
  ContactChunk k;
  std::size_t first = v.contact_offsets[face_begin];
  std::size_t count = 0;
  for (std::size_t f = face_begin; f < face_end; ++f) {
    // The side-B points of the next face belong to another grain than this face's: ask for their
    // cache lines now (positions for its normal, increments for its sub-contacts).
    if (f + 1 < face_end) {
      for (std::uint32_t i = v.contact_offsets[f + 1]; i < v.contact_offsets[f + 2]; ++i) {
        const std::uint32_t b = v.b[i];
        for (const double* column :
             {v.x.data(), v.y.data(), v.z.data(), v.dux.data(), v.duy.data(), v.duz.data()})
          __builtin_prefetch(column + b);
      }
    }
    const double o[3] = {v.nx[f], v.ny[f], v.nz[f]};
    double n[3], w[3], inverse;
    face_normal(v, f, n);
    plane_rotation(o, n, w, inverse);
    v.nx[f] = n[0];
    v.ny[f] = n[1];
    v.nz[f] = n[2];
    for (std::uint32_t i = v.contact_offsets[f]; i < v.contact_offsets[f + 1]; ++i) {
      const std::uint32_t a = v.a[i], b = v.b[i];
      k.wx[count] = w[0];
      k.wy[count] = w[1];
      k.wz[count] = w[2];
      k.inverse[count] = inverse;
      k.nx[count] = n[0];
      k.ny[count] = n[1];
      k.nz[count] = n[2];
      k.ux[count] = v.dux[b] - v.dux[a];
      k.uy[count] = v.duy[b] - v.duy[a];
      k.uz[count] = v.duz[b] - v.duz[a];
      k.state[count] = static_cast<double>(v.c.state[i]);
      if (++count == contact_chunk) {
        any |= contact_chunk_pass<Measure>(v.c, v.law, first, count, k);
        first += count;
        count = 0;
      }
    }
  }
  if (count > 0) any |= contact_chunk_pass<Measure>(v.c, v.law, first, count, k);
  return any;
}

/// General sub-contacts [begin, end).
/// @return nonzero when some bond of the range broke in this step
template <bool Measure>
inline std::uint8_t point_contact_pass(const PointContactView& v, std::size_t begin,
                                       std::size_t end) noexcept {
  std::uint8_t any = 0;
  ContactChunk k;
  for (std::size_t first = begin; first < end; first += contact_chunk) {
    const std::size_t count = std::min(contact_chunk, end - first);
    for (std::size_t j = 0; j < count; ++j) {
      const std::size_t i = first + j;
      // The normal follows its triangle (contact search updates it): nothing to rotate.
      k.nx[j] = v.nx[i];
      k.ny[j] = v.ny[i];
      k.nz[j] = v.nz[i];
      k.wx[j] = k.wy[j] = k.wz[j] = k.inverse[j] = 0.0;
      // sum_k w_k du_bk - du_a, in the order of contact search's weights.
      double ux = v.w0[i] * v.dux[v.b0[i]], uy = v.w0[i] * v.duy[v.b0[i]],
             uz = v.w0[i] * v.duz[v.b0[i]];
      if (v.b1[i] != no_point) {
        ux += v.w1[i] * v.dux[v.b1[i]];
        uy += v.w1[i] * v.duy[v.b1[i]];
        uz += v.w1[i] * v.duz[v.b1[i]];
      }
      if (v.b2[i] != no_point) {
        ux += v.w2[i] * v.dux[v.b2[i]];
        uy += v.w2[i] * v.duy[v.b2[i]];
        uz += v.w2[i] * v.duz[v.b2[i]];
      }
      k.ux[j] = ux - v.dux[v.a[i]];
      k.uy[j] = uy - v.duy[v.a[i]];
      k.uz[j] = uz - v.duz[v.a[i]];
      k.state[j] = static_cast<double>(v.c.state[i]);
    }
    any |= contact_chunk_pass<Measure>(v.c, v.law, first, count, k);
  }
  return any;
}

/// The stress columns both kinds move: stresses read and written, strengths and state read (they
/// are written only when a bond breaks), forces and events written.
inline void count_traffic(const ContactColumns& c, bool measure, Traffic& t) {
  t.read(c.area);
  for (const auto& col : {c.sn, c.tx, c.ty, c.tz, c.gap}) t.update(col);
  for (const auto& col : {c.tensile_strength, c.cohesion, c.tan_friction}) t.read(col);
  t.read(c.tan_residual);
  if (!c.kn.empty()) {
    t.read(c.kn);
    t.read(c.ks);
  }
  t.read(c.state);
  for (const auto& col : {c.fx, c.fy, c.fz}) t.write(col);
  if (measure) t.write(c.magnitude);
  t.write(c.event);
}

/// The columns face_contact_pass moves over all faces. `c` spans the twin pairs only.
inline void count_traffic(const FaceContactView& v, bool measure, Traffic& t) {
  for (const auto& col : {v.x, v.y, v.z, v.dux, v.duy, v.duz}) t.read(col);
  t.read(v.contact_offsets);
  t.read(v.triangle_offsets);
  for (const auto& col : {v.ta0, v.ta1, v.ta2, v.tb0, v.tb1, v.tb2}) t.read(col);
  for (const auto& col : {v.nx, v.ny, v.nz}) t.update(col);
  t.read(v.a);
  t.read(v.b);
  count_traffic(v.c, measure, t);
}

/// The columns point_contact_pass moves over its sub-contacts. `c` spans those only.
inline void count_traffic(const PointContactView& v, bool measure, Traffic& t) {
  if (v.a.empty()) return;
  for (const auto& col : {v.dux, v.duy, v.duz}) t.read(col);
  for (const auto& col : {v.a, v.b0, v.b1, v.b2}) t.read(col);
  for (const auto& col : {v.w0, v.w1, v.w2, v.nx, v.ny, v.nz}) t.read(col);
  count_traffic(v.c, measure, t);
}

}  // namespace gbm::kernels
