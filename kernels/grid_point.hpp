#pragma once
/// @file grid_point.hpp
/// Grid-point motion: local non-viscous damping, the explicit central-difference update, mass
/// scaling for quasi-static runs and the critical time step for runs with real masses
/// (reference/method.md 1.3 - 1.6).
///
/// EQUATIONS, per grid point and per component i
/// - Local damping: f_d = f - alpha |f| sign(v), sign(0) = 0. For |alpha| < 1 the damped force
///   keeps the sign of f; its magnitude is (1 - alpha) |f| when f and v agree (speeding up) and
///   (1 + alpha) |f| when they oppose (slowing down).
/// - Central differences: v(t + dt/2) = v(t - dt/2) + f_d(t) dt / m, x(t + dt) = x(t) + v(t + dt/2)
///   dt. The force f(t) is computed from the positions x(t); v is stored at half steps. Undamped,
///   the scheme keeps H = m v(t + dt/2)^2 / 2 + k x(t) x(t + dt) / 2 exactly for a linear spring.
///
/// NODAL STIFFNESS (used both for mass scaling and the critical step)
/// - Zone contribution to its node l: the 3x3 diagonal block of the zone stiffness matrix is
///   K_ll = V ((lambda + G) g_l g_l^T + G |g_l|^2 I), whose largest eigenvalue is
///   k_l = (K + 4 G / 3) V |g_l|^2 = (K + 4 G / 3) S_l^2 / (9 V) (the FLAC3D-style estimate of
///   method.md 1.5, derived here as an exact eigenvalue).
/// - Sub-contact contribution to a node with weight w (1 for the point on A, the barycentric
///   weight for a point of B): max(kn, ks) area w.
/// - Bound: for any element (zone or sub-contact) with n nodes,
///   x^T K_e x <= rho_e sum_l k_l |x_l|^2 with rho_e <= n (Cauchy-Schwarz). A tetrahedron
///   reaches rho close to 4 (random shapes give about 2 to 4), a sub-contact spring has rho = 2.
///   Summed over elements, with k_i the nodal sums: lambda_max(M^-1 K) <= 4 max_i k_i / m_i.
/// - Central differences are stable for dt < 2 / sqrt(lambda_max), which the bound guarantees
///   for dt < min_i sqrt(m_i / k_i): critical_time_step(m, k) = sqrt(m / k), the single-spring
///   limit 2 sqrt(m / k) divided by sqrt(4).
///
/// MASS SCALING (quasi-static runs)
/// - m_i = mass_scaling_factor k_i dt^2 with mass_scaling_factor = 2, so sqrt(m / k) =
///   sqrt(2) dt: the step is at most 1 / sqrt(2) = 0.71 of the guaranteed-stable step for any
///   assembly of zones and springs (omega_max dt <= sqrt(2), against the limit 2). Local damping
///   can act like a stiffness (1 + alpha) k; with alpha <= 1 this still keeps omega dt <= 2.
/// - For one spring of stiffness k on a mass m = 2 k dt^2 the limit is 2 sqrt(m / k) = 2.83 dt;
///   with a mass ten times smaller it is 0.89 dt, so dt is unstable there. The margin is a
///   factor of 2 in mass to the worst-case bound and of 8 to a single spring.
///
/// REAL MASSES (dynamic runs)
/// - Lumped mass: rho V / 4 to each node of a zone (zone_mass_contribution).
/// - Nodal form: dt_crit = min_i sqrt(m_i / k_i) (critical_time_step), guaranteed by the bound.
/// - FLAC3D zone form: dt_crit = V / (C_p A_max), C_p = sqrt((K + 4 G / 3) / rho), A_max the
///   largest face area (zone_critical_time_step); FLAC3D then applies a factor 0.5. For an
///   isolated zone the nodal form gives 1 / (2 C_p max |g_l|), the FLAC3D form
///   1 / (3 C_p max |g_l|).
///
/// UNITS: m, m/s, s, kg, N, Pa, N/m (stiffness). READS and WRITES scalars only; no allocation, no
/// I/O, no exceptions, no globals.

#include <algorithm>
#include <array>
#include <cmath>

#include "kernels/tetrahedron.hpp"

namespace gbm::kernels {

/// Scaled mass per unit of nodal stiffness times dt^2 (see MASS SCALING in the header).
inline constexpr double mass_scaling_factor = 2.0;

/// Local non-viscous damping of one force component: f - alpha |f| sign(v), sign(0) = 0.
/// @param[in] f unbalanced force component (N)
/// @param[in] v velocity component at t - dt/2 (m/s)
/// @param[in] alpha damping factor (0.8 for static work)
inline double damped_force(double f, double v, double alpha) noexcept {
  const double sign = v > 0.0 ? 1.0 : (v < 0.0 ? -1.0 : 0.0);
  return f - alpha * std::abs(f) * sign;
}

/// Central-difference update of one component of one grid point.
/// @param[in,out] x position (m): x(t) before, x(t + dt) after
/// @param[in,out] v velocity (m/s): v(t - dt/2) before, v(t + dt/2) after
/// @param[in] f unbalanced force at t (N)
/// @param[in] inv_mass 1 / m (1/kg)
/// @param[in] dt time step (s)
/// @param[in] alpha local damping factor
inline void integrate_component(double& x, double& v, double f, double inv_mass, double dt,
                                double alpha) noexcept {
  v += damped_force(f, v, alpha) * dt * inv_mass;
  x += v * dt;
}

/// Central-difference update of one component that also returns the increment du = v dt (m), the
/// displacement of the step that the next zone and sub-contact passes read.
inline void integrate_component(double& x, double& v, double& du, double f, double inv_mass,
                                double dt, double alpha) noexcept {
  v += damped_force(f, v, alpha) * dt * inv_mass;
  du = v * dt;
  x += du;
}

/// Scaled grid-point mass (kg) for which the step dt is stable: mass_scaling_factor k dt^2.
/// @param[in] stiffness_sum nodal stiffness k_i, summed over its zones and sub-contacts (N/m)
/// @param[in] dt time step (s); 1 for quasi-static runs
inline double stable_mass(double stiffness_sum, double dt) noexcept {
  return mass_scaling_factor * stiffness_sum * dt * dt;
}

/// Nodal stiffness that a zone adds to each of its nodes: (K + 4 G / 3) V |g_l|^2 (N/m), the
/// largest eigenvalue of the node's diagonal block of the zone stiffness matrix.
/// @param[in] t gradients and volume of the zone
/// @param[in] bulk bulk modulus K (Pa)
/// @param[in] shear shear modulus G (Pa)
/// @return stiffness for nodes 0..3
inline std::array<double, 4> zone_stiffness_contribution(const TetGradients& t, double bulk,
                                                         double shear) noexcept {
  const double modulus_volume = (bulk + 4.0 * shear / 3.0) * t.volume;
  std::array<double, 4> k;
  for (std::size_t l = 0; l < 4; ++l)
    k[l] = modulus_volume * t.g.row(static_cast<Eigen::Index>(l)).squaredNorm();
  return k;
}

/// Nodal stiffness that a sub-contact adds to one of its points: max(kn, ks) area weight (N/m).
/// @param[in] kn normal stiffness (Pa/m)
/// @param[in] ks shear stiffness (Pa/m)
/// @param[in] area sub-contact area (m2)
/// @param[in] weight the point's share: 1 on side A, its barycentric weight on side B
inline double contact_stiffness_contribution(double kn, double ks, double area,
                                             double weight) noexcept {
  return std::max(kn, ks) * area * weight;
}

/// Lumped mass (kg) that a zone gives to each of its four nodes: density V / 4.
/// @param[in] volume zone volume (m3)
/// @param[in] density (kg/m3)
inline double zone_mass_contribution(double volume, double density) noexcept {
  return 0.25 * density * volume;
}

/// Guaranteed-stable time step (s) of one grid point, sqrt(m / k); the model's step is the minimum
/// over grid points (times a safety factor of the caller's choice).
/// @param[in] mass grid-point mass (kg)
/// @param[in] stiffness_sum nodal stiffness k_i (N/m)
inline double critical_time_step(double mass, double stiffness_sum) noexcept {
  return std::sqrt(mass / stiffness_sum);
}

/// FLAC3D critical time step (s) of one zone with real density: V / (C_p A_max).
/// @param[in] t gradients and volume of the zone (A_max = 3 V max_l |g_l|)
/// @param[in] bulk bulk modulus K (Pa)
/// @param[in] shear shear modulus G (Pa)
/// @param[in] density (kg/m3)
inline double zone_critical_time_step(const TetGradients& t, double bulk, double shear,
                                      double density) noexcept {
  const double wave_speed = std::sqrt((bulk + 4.0 * shear / 3.0) / density);
  const double largest_gradient = t.g.rowwise().norm().maxCoeff();
  return 1.0 / (3.0 * wave_speed * largest_gradient);
}

}  // namespace gbm::kernels
