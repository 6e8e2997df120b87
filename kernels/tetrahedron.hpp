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
/// - Configurations (zone_update, and zone_pass.hpp): p are the positions after the increment du,
/// so the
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
/// The functions here work on one zone and are the reference the zone pass of the cycle
/// (zone_pass.hpp, the same arithmetic written out in scalars over structure-of-arrays spans) is
/// tested against.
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

/// Outcome of a zone update, one byte per zone in ZonePassView::status.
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

}  // namespace gbm::kernels
