#pragma once
/// @file tetrahedron.hpp
/// Constant-strain tetrahedral zone in the explicit finite-volume form of FLAC3D / 3DEC: shape-
/// function gradients, strain and spin increments, the objective (Jaumann) elastic stress update
/// and the forces a zone exerts on its four grid points.
///
/// EQUATIONS (node l = 0..3; face l is the face opposite node l, with area S_l and outward unit
/// normal n_l; V the volume)
/// - Volume: V = (p1 - p0) . ((p2 - p0) x (p3 - p0)) / 6, positive for a positively oriented zone.
/// - Shape-function gradients: g_l = grad N_l = -n_l S_l / (3 V). They sum to zero, and
///   sum_l p_l g_l^T = I, so any linear field u(p) = A p + b gives sum_l u_l g_l^T = A exactly.
/// - Displacement-increment gradient: L = sum_l du_l g_l^T (L_ij = d du_i / d x_j);
///   strain increment de = (L + L^T) / 2, spin increment dw = (L - L^T) / 2.
/// - Jaumann stress update (isotropic linear elasticity, incremental):
///     s <- s + dw s - s dw                          (rotation, from the old stress)
///     s <- s + 2 G de + (K - 2 G / 3) tr(de) I      (elastic increment)
///   For a rigid rotation R = exp(dw) the exact update is R s R^T = s + (dw s - s dw) + O(|dw|^2):
///   the correction is first-order accurate. tr(s) is kept exactly; the other invariants change by
///   O(|dw|^2 |s|) per step, so a total rotation theta taken in n increments drifts by about
///   theta^2 / n (relative). Small increments (as in quasi-static cycling) keep this negligible.
/// - Configurations (zone_update, zone_pass): p are the positions after the increment du, so the
///   increment ran from p - du to p. The strain and spin come from the gradients at the mid-step
///   configuration p - du / 2, the forces from the gradients at p. With mid-step gradients a rigid
///   rotation R gives L = 2 (R - I)(R + I)^-1 (a Cayley transform), which is exactly
///   antisymmetric: no spurious strain. Gradients at p (or at p - du) would give a strain of about
///   t^2 / 2 per step for a rotation of t per step, which adds up (0.5 rad in 1000 steps would put
///   2 G 1.25e-4 into the stress). The cost is a second gradient evaluation per zone.
/// - Nodal forces, the force ON node l FROM the zone: f_l = -V s g_l = s n_l S_l / 3. Under
///   tension this pulls node l towards the opposite face (restoring). The four forces sum to zero,
///   their moments about any point sum to zero for a symmetric s, and sum_l f_l . du_l = -V s : de.
///
/// UNITS: m, m2, m3, Pa, N; gradients in 1/m. Stress is tension-positive.
///
/// DATA LAYOUT ASSUMPTIONS (zone_pass)
/// - Grid-point columns x, y, z (current positions, after this step's increment was applied) and
///   dux, duy, duz (that increment, v dt, so the previous positions are x - dux) are indexed by
///   grid-point id. This is the state at the zone pass of a cycle (DESIGN section 6), after the
///   grid-point pass of the previous cycle moved the points.
/// - Zone columns n0..n3 (grid-point ids, positive orientation), stress sxx, syy, szz, sxy, syz,
///   szx and moduli bulk, shear (one value per zone, so grains of different materials need no
///   look-up table) are indexed by zone id.
/// - Corner forces: corner k (0..3, the order of n0..n3) of zone z is at index 4 z + k of
///   corner_fx, corner_fy, corner_fz. A later gather adds them into grid points in a fixed order.
/// - Status: one byte per zone, ZoneStatus::ok or ZoneStatus::inverted.
///
/// READS x, y, z, dux, duy, duz, n0..n3, bulk, shear; READS AND WRITES the six stress columns;
/// WRITES corner_fx, corner_fy, corner_fz, status, for zones in [begin, end) only.
/// An inverted or degenerate zone keeps its stress, gets zero corner forces and status inverted.
/// No allocation, no I/O, no exceptions, no globals.

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace gbm::kernels {

/// A zone is degenerate when V <= degenerate_volume_ratio * l^3, with l the longest of the three
/// edges from node 0: far below any usable zone, far above round-off in a flat one.
inline constexpr double degenerate_volume_ratio = 1.0e-12;

/// Shape-function gradients of one tetrahedron.
struct TetGradients {
  Eigen::Matrix<double, 4, 3> g;  ///< row l = g_l^T = (grad N_l)^T (1/m)
  double volume;                  ///< signed volume V (m3); > 0 when the gradients are valid
};

/// Outcome of a zone update, one byte per zone in ZoneView::status.
enum class ZoneStatus : std::uint8_t {
  ok = 0,        ///< stress and forces updated
  inverted = 1,  ///< non-positive or degenerate volume: nothing updated, forces zero
};

/// Bulk modulus K = E / (3 (1 - 2 nu)) (Pa) from Young's modulus E (Pa) and Poisson's ratio nu.
inline double bulk_modulus(double young, double poisson) noexcept {
  return young / (3.0 * (1.0 - 2.0 * poisson));
}

/// Shear modulus G = E / (2 (1 + nu)) (Pa) from Young's modulus E (Pa) and Poisson's ratio nu.
inline double shear_modulus(double young, double poisson) noexcept {
  return young / (2.0 * (1.0 + poisson));
}

/// P-wave (constrained) modulus K + 4 G / 3 = E (1 - nu) / ((1 + nu) (1 - 2 nu)) (Pa) from Young's
/// modulus E (Pa) and Poisson's ratio nu.
inline double p_wave_modulus(double young, double poisson) noexcept {
  return young * (1.0 - poisson) / ((1.0 + poisson) * (1.0 - 2.0 * poisson));
}

/// Signed volume (m3) of the tetrahedron p0..p3; positive when (p1 - p0, p2 - p0, p3 - p0) is a
/// right-handed triple.
inline double tet_volume(const std::array<Eigen::Vector3d, 4>& p) noexcept {
  return (p[1] - p[0]).dot((p[2] - p[0]).cross(p[3] - p[0])) / 6.0;
}

/// Shape-function gradients g_l = -n_l S_l / (3 V) of the tetrahedron p0..p3.
/// @param[in] p node positions (m)
/// @param[out] out gradients and volume. On failure g is zero and volume holds the signed volume
///   when it is <= 0, or 0 for a zone flat to round-off (see degenerate_volume_ratio).
/// @return false for a non-positive or degenerate volume.
inline bool tet_gradients(const std::array<Eigen::Vector3d, 4>& p, TetGradients& out) noexcept {
  const Eigen::Vector3d e1 = p[1] - p[0];
  const Eigen::Vector3d e2 = p[2] - p[0];
  const Eigen::Vector3d e3 = p[3] - p[0];
  // Area vectors S_l n_l (times 2) of the faces opposite nodes 1..3, outward for V > 0:
  // face 1 = (0, 3, 2), face 2 = (0, 1, 3), face 3 = (0, 2, 1).
  const Eigen::Vector3d a1 = e3.cross(e2);
  const Eigen::Vector3d a2 = e1.cross(e3);
  const Eigen::Vector3d a3 = e2.cross(e1);
  const double volume = -e1.dot(a1) / 6.0;  // e1 . (e2 x e3) / 6
  const double edge2 = std::max({e1.squaredNorm(), e2.squaredNorm(), e3.squaredNorm()});
  const double limit2 = degenerate_volume_ratio * degenerate_volume_ratio * edge2 * edge2 * edge2;
  if (!(volume > 0.0) || !(volume * volume > limit2)) {
    out.g.setZero();
    out.volume = volume > 0.0 ? 0.0 : volume;
    return false;
  }
  // g_l = -(a_l / 2) / (3 V); face 0 closes the surface: a0 = -(a1 + a2 + a3).
  const double scale = -1.0 / (6.0 * volume);
  out.g.row(1) = scale * a1.transpose();
  out.g.row(2) = scale * a2.transpose();
  out.g.row(3) = scale * a3.transpose();
  out.g.row(0) = -(out.g.row(1) + out.g.row(2) + out.g.row(3));
  out.volume = volume;
  return true;
}

/// Strain and spin increments from the grid-point displacement increments of one zone.
/// @param[in] t gradients of the zone (at the configuration the increment refers to)
/// @param[in] du displacement increments of the four nodes over the step (m)
/// @param[out] strain (L + L^T) / 2, L = sum_l du_l g_l^T (dimensionless)
/// @param[out] spin (L - L^T) / 2 (rad)
inline void strain_rotation_increment(const TetGradients& t,
                                      const std::array<Eigen::Vector3d, 4>& du,
                                      Eigen::Matrix3d& strain, Eigen::Matrix3d& spin) noexcept {
  Eigen::Matrix3d gradient = du[0] * t.g.row(0);
  gradient.noalias() += du[1] * t.g.row(1);
  gradient.noalias() += du[2] * t.g.row(2);
  gradient.noalias() += du[3] * t.g.row(3);
  strain = 0.5 * (gradient + gradient.transpose());
  spin = 0.5 * (gradient - gradient.transpose());
}

/// Objective (Jaumann) incremental elastic stress update, tension-positive.
/// First stress += spin stress - stress spin (from the old stress), then
/// stress += 2 G strain + (K - 2 G / 3) tr(strain) I.
/// @param[in,out] stress zone stress (Pa), symmetric
/// @param[in] strain strain increment (dimensionless), symmetric
/// @param[in] spin spin increment (rad), antisymmetric
/// @param[in] bulk bulk modulus K (Pa)
/// @param[in] shear shear modulus G (Pa)
inline void stress_update(Eigen::Matrix3d& stress, const Eigen::Matrix3d& strain,
                          const Eigen::Matrix3d& spin, double bulk, double shear) noexcept {
  const Eigen::Matrix3d rotated = spin * stress;
  stress += rotated + rotated.transpose();  // spin s - s spin = spin s + (spin s)^T
  const double lame = bulk - 2.0 * shear / 3.0;
  stress += 2.0 * shear * strain;
  stress.diagonal().array() += lame * strain.trace();
}

/// Forces ON the four nodes FROM the zone: f_l = -V stress g_l (N).
/// @param[in] t gradients and volume of the zone
/// @param[in] stress zone stress (Pa), tension-positive
/// @param[out] f force on node l
inline void nodal_forces(const TetGradients& t, const Eigen::Matrix3d& stress,
                         std::array<Eigen::Vector3d, 4>& f) noexcept {
  const Eigen::Matrix<double, 3, 4> vg = -t.volume * (stress * t.g.transpose());
  for (std::size_t l = 0; l < 4; ++l) f[l] = vg.col(static_cast<Eigen::Index>(l));
}

/// One zone, one step: strain and spin from du with the gradients at p - du / 2, stress update,
/// nodal forces with the gradients at p.
/// @param[in] p node positions after the increment (m)
/// @param[in] du node displacement increments over the step, from p - du to p (m)
/// @param[in] bulk bulk modulus K (Pa)
/// @param[in] shear shear modulus G (Pa)
/// @param[in,out] stress zone stress (Pa); unchanged when the zone is inverted
/// @param[out] f forces on the nodes (N); zero when the zone is inverted
/// @return ZoneStatus::ok, or ZoneStatus::inverted for a non-positive or degenerate volume at p
///   or at p - du / 2.
inline ZoneStatus zone_update(const std::array<Eigen::Vector3d, 4>& p,
                              const std::array<Eigen::Vector3d, 4>& du, double bulk, double shear,
                              Eigen::Matrix3d& stress, std::array<Eigen::Vector3d, 4>& f) noexcept {
  const std::array<Eigen::Vector3d, 4> mid = {p[0] - 0.5 * du[0], p[1] - 0.5 * du[1],
                                              p[2] - 0.5 * du[2], p[3] - 0.5 * du[3]};
  TetGradients t;
  TetGradients t_mid;
  if (!tet_gradients(p, t) || !tet_gradients(mid, t_mid)) {
    for (auto& fl : f) fl.setZero();
    return ZoneStatus::inverted;
  }
  Eigen::Matrix3d strain;
  Eigen::Matrix3d spin;
  strain_rotation_increment(t_mid, du, strain, spin);
  stress_update(stress, strain, spin, bulk, shear);
  nodal_forces(t, stress, f);
  return ZoneStatus::ok;
}

/// Structure-of-arrays view for zone_pass (see DATA LAYOUT ASSUMPTIONS above).
struct ZoneView {
  // Grid points, indexed by grid-point id
  std::span<const double> x, y, z;        ///< current positions (m)
  std::span<const double> dux, duy, duz;  ///< displacement increments of this step, v dt (m)
  // Zones, indexed by zone id
  std::span<const std::uint32_t> n0, n1, n2, n3;      ///< grid points, positive orientation
  std::span<const double> bulk, shear;                ///< moduli K, G (Pa)
  std::span<double> sxx, syy, szz, sxy, syz, szx;     ///< stress (Pa), tension-positive; in/out
  std::span<double> corner_fx, corner_fy, corner_fz;  ///< force on corner k at 4 z + k (N); out
  std::span<std::uint8_t> status;                     ///< ZoneStatus per zone; out
};

/// One zone of a ZoneView: the arithmetic of zone_update written out in scalars, with no
/// temporaries and one division. It uses, with d_l = du_l - du_0 and a_l the doubled area vectors
/// of tet_gradients (g_l = -a_l / (6 V), g_0 = -(g_1 + g_2 + g_3)):
///   L = sum_{l=1..3} d_l g_l^T = -(1 / (6 V_mid)) sum_{l=1..3} d_l a_l(mid)^T,
///   f_l = -V s g_l = s a_l / 6 for l = 1..3 (no division), f_0 = -(f_1 + f_2 + f_3).
/// It agrees with zone_update to round-off (tested), including the inverted/degenerate rule.
inline void zone_pass_item(const ZoneView& v, std::size_t zone) noexcept {
  const std::uint32_t n0 = v.n0[zone], n1 = v.n1[zone], n2 = v.n2[zone], n3 = v.n3[zone];
  // Increments relative to node 0, and edges from node 0 at the end of the step.
  const double u0x = v.dux[n0], u0y = v.duy[n0], u0z = v.duz[n0];
  const double d1x = v.dux[n1] - u0x, d1y = v.duy[n1] - u0y, d1z = v.duz[n1] - u0z;
  const double d2x = v.dux[n2] - u0x, d2y = v.duy[n2] - u0y, d2z = v.duz[n2] - u0z;
  const double d3x = v.dux[n3] - u0x, d3y = v.duy[n3] - u0y, d3z = v.duz[n3] - u0z;
  const double p0x = v.x[n0], p0y = v.y[n0], p0z = v.z[n0];
  const double e1x = v.x[n1] - p0x, e1y = v.y[n1] - p0y, e1z = v.z[n1] - p0z;
  const double e2x = v.x[n2] - p0x, e2y = v.y[n2] - p0y, e2z = v.z[n2] - p0z;
  const double e3x = v.x[n3] - p0x, e3y = v.y[n3] - p0y, e3z = v.z[n3] - p0z;
  // Mid-step edges: e - d / 2.
  const double m1x = e1x - 0.5 * d1x, m1y = e1y - 0.5 * d1y, m1z = e1z - 0.5 * d1z;
  const double m2x = e2x - 0.5 * d2x, m2y = e2y - 0.5 * d2y, m2z = e2z - 0.5 * d2z;
  const double m3x = e3x - 0.5 * d3x, m3y = e3y - 0.5 * d3y, m3z = e3z - 0.5 * d3z;
  // Doubled area vectors a1 = e3 x e2, a2 = e1 x e3, a3 = e2 x e1 (end and mid).
  const double a1x = e3y * e2z - e3z * e2y, a1y = e3z * e2x - e3x * e2z,
               a1z = e3x * e2y - e3y * e2x;
  const double a2x = e1y * e3z - e1z * e3y, a2y = e1z * e3x - e1x * e3z,
               a2z = e1x * e3y - e1y * e3x;
  const double a3x = e2y * e1z - e2z * e1y, a3y = e2z * e1x - e2x * e1z,
               a3z = e2x * e1y - e2y * e1x;
  const double b1x = m3y * m2z - m3z * m2y, b1y = m3z * m2x - m3x * m2z,
               b1z = m3x * m2y - m3y * m2x;
  const double b2x = m1y * m3z - m1z * m3y, b2y = m1z * m3x - m1x * m3z,
               b2z = m1x * m3y - m1y * m3x;
  const double b3x = m2y * m1z - m2z * m1y, b3y = m2z * m1x - m2x * m1z,
               b3z = m2x * m1y - m2y * m1x;
  const double volume = -(e1x * a1x + e1y * a1y + e1z * a1z) / 6.0;
  const double volume_mid = -(m1x * b1x + m1y * b1y + m1z * b1z) / 6.0;
  // The degenerate rule of tet_gradients, at both configurations.
  auto max3 = [](double a, double b, double c) { return std::max(std::max(a, b), c); };
  const double edge2 = max3(e1x * e1x + e1y * e1y + e1z * e1z, e2x * e2x + e2y * e2y + e2z * e2z,
                            e3x * e3x + e3y * e3y + e3z * e3z);
  const double edge2_mid =
      max3(m1x * m1x + m1y * m1y + m1z * m1z, m2x * m2x + m2y * m2y + m2z * m2z,
           m3x * m3x + m3y * m3y + m3z * m3z);
  constexpr double r2 = degenerate_volume_ratio * degenerate_volume_ratio;
  const bool ok = volume > 0.0 && volume * volume > r2 * edge2 * edge2 * edge2 &&
                  volume_mid > 0.0 &&
                  volume_mid * volume_mid > r2 * edge2_mid * edge2_mid * edge2_mid;
  const std::size_t c = 4 * zone;
  if (!ok) {
    v.status[zone] = static_cast<std::uint8_t>(ZoneStatus::inverted);
    for (std::size_t k = 0; k < 4; ++k) {
      v.corner_fx[c + k] = 0.0;
      v.corner_fy[c + k] = 0.0;
      v.corner_fz[c + k] = 0.0;
    }
    return;
  }
  v.status[zone] = static_cast<std::uint8_t>(ZoneStatus::ok);
  // L_ij = scale sum_l d_l,i b_l,j with scale = -1 / (6 V_mid).
  const double scale = -1.0 / (6.0 * volume_mid);
  const double lxx = scale * (d1x * b1x + d2x * b2x + d3x * b3x);
  const double lxy = scale * (d1x * b1y + d2x * b2y + d3x * b3y);
  const double lxz = scale * (d1x * b1z + d2x * b2z + d3x * b3z);
  const double lyx = scale * (d1y * b1x + d2y * b2x + d3y * b3x);
  const double lyy = scale * (d1y * b1y + d2y * b2y + d3y * b3y);
  const double lyz = scale * (d1y * b1z + d2y * b2z + d3y * b3z);
  const double lzx = scale * (d1z * b1x + d2z * b2x + d3z * b3x);
  const double lzy = scale * (d1z * b1y + d2z * b2y + d3z * b3y);
  const double lzz = scale * (d1z * b1z + d2z * b2z + d3z * b3z);
  // Spin w = (L - L^T) / 2: w_xy = -w_yx etc.
  const double wxy = 0.5 * (lxy - lyx), wyz = 0.5 * (lyz - lzy), wzx = 0.5 * (lzx - lxz);
  const double sxx = v.sxx[zone], syy = v.syy[zone], szz = v.szz[zone];
  const double sxy = v.sxy[zone], syz = v.syz[zone], szx = v.szx[zone];
  // Rotation s + w s - s w = s + r + r^T with r = w s (w antisymmetric, s symmetric):
  // r_ij = sum_k w_ik s_kj, with w_xx = 0, w_xy, w_xz = -w_zx, w_yx = -w_xy, w_yz, w_zx, w_zy =
  // -w_yz.
  const double rxx = wxy * sxy - wzx * szx;
  const double ryy = -wxy * sxy + wyz * syz;
  const double rzz = wzx * szx - wyz * syz;
  const double rxy = wxy * syy - wzx * syz;   // r_xy = w_xy s_yy + w_xz s_zy
  const double ryx = -wxy * sxx + wyz * szx;  // r_yx = w_yx s_xx + w_yz s_zx
  const double ryz = -wxy * szx + wyz * szz;  // r_yz = w_yx s_xz + w_yz s_zz
  const double rzy = wzx * sxy - wyz * syy;   // r_zy = w_zx s_xy + w_zy s_yy
  const double rzx = wzx * sxx - wyz * sxy;   // r_zx = w_zx s_xx + w_zy s_yx
  const double rxz = wxy * syz - wzx * szz;   // r_xz = w_xy s_yz + w_xz s_zz
  const double g = v.shear[zone];
  const double lame = v.bulk[zone] - 2.0 * g / 3.0;
  const double trace = lxx + lyy + lzz;
  const double nxx = sxx + 2.0 * rxx + 2.0 * g * lxx + lame * trace;
  const double nyy = syy + 2.0 * ryy + 2.0 * g * lyy + lame * trace;
  const double nzz = szz + 2.0 * rzz + 2.0 * g * lzz + lame * trace;
  const double nxy = sxy + (rxy + ryx) + g * (lxy + lyx);
  const double nyz = syz + (ryz + rzy) + g * (lyz + lzy);
  const double nzx = szx + (rzx + rxz) + g * (lzx + lxz);
  v.sxx[zone] = nxx;
  v.syy[zone] = nyy;
  v.szz[zone] = nzz;
  v.sxy[zone] = nxy;
  v.syz[zone] = nyz;
  v.szx[zone] = nzx;
  // f_l = s a_l / 6 at the end of the step.
  constexpr double sixth = 1.0 / 6.0;
  const double f1x = sixth * (nxx * a1x + nxy * a1y + nzx * a1z);
  const double f1y = sixth * (nxy * a1x + nyy * a1y + nyz * a1z);
  const double f1z = sixth * (nzx * a1x + nyz * a1y + nzz * a1z);
  const double f2x = sixth * (nxx * a2x + nxy * a2y + nzx * a2z);
  const double f2y = sixth * (nxy * a2x + nyy * a2y + nyz * a2z);
  const double f2z = sixth * (nzx * a2x + nyz * a2y + nzz * a2z);
  const double f3x = sixth * (nxx * a3x + nxy * a3y + nzx * a3z);
  const double f3y = sixth * (nxy * a3x + nyy * a3y + nyz * a3z);
  const double f3z = sixth * (nzx * a3x + nyz * a3y + nzz * a3z);
  v.corner_fx[c] = -(f1x + f2x + f3x);
  v.corner_fy[c] = -(f1y + f2y + f3y);
  v.corner_fz[c] = -(f1z + f2z + f3z);
  v.corner_fx[c + 1] = f1x;
  v.corner_fy[c + 1] = f1y;
  v.corner_fz[c + 1] = f1z;
  v.corner_fx[c + 2] = f2x;
  v.corner_fy[c + 2] = f2y;
  v.corner_fz[c + 2] = f2z;
  v.corner_fx[c + 3] = f3x;
  v.corner_fy[c + 3] = f3y;
  v.corner_fz[c + 3] = f3z;
}

/// Zone pass over zones [begin, end): strain, stress and corner forces of every zone.
/// Writes only entries of zones in the range, so disjoint ranges may run concurrently.
inline void zone_pass(const ZoneView& v, std::size_t begin, std::size_t end) noexcept {
  for (std::size_t zone = begin; zone < end; ++zone) zone_pass_item(v, zone);
}

}  // namespace gbm::kernels
