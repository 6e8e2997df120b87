#pragma once
/// @file contact_law.hpp
/// The sub-contact law: linear normal and shear springs (stresses per unit area), a tension
/// cut-off, Coulomb slip with cohesion, and brittle loss of tension and cohesion on failure
/// (DESIGN section 7; reference/method.md 2.3, 2.4).
///
/// CONVENTIONS
/// - Side A and side B; the unit normal n points from A to B.
/// - du is the relative displacement increment of B with respect to A over the step (m):
///   dun = du . n (positive = opening), dus = du - dun n (slip of B relative to A).
/// - sn is the normal stress, compression-positive (Pa); ts is the shear stress vector in the
///   contact plane (Pa). Both describe the stress that A exerts on B.
/// - Traction on B (force per area, contact_traction): t_B = sn n + ts; A receives -t_B. A
///   compressed contact (sn > 0) pushes B along +n, away from A; ts builds up against the slip of
///   B, so it resists the relative motion. Forces: F = t_B area, +F (times the weights) on B's
///   points, -F on A's point.
///
/// EQUATIONS, per call
/// 1. Shear rotation with the plane: ts <- R ts, R the smallest rotation taking normal_old to
///    normal (R v = v + w x v + w x (w x v) / (1 + c), w = n_old x n, c = n_old . n); then any
///    component along the new normal is removed and ts is rescaled to its magnitude before the
///    call. So ts stays in the current plane with its magnitude kept, and a pure tilt of the plane
///    carries ts exactly with it. A normal that turned by 180 degrees (c <= -1 + 1e-12) falls back
///    to projection and rescaling alone.
/// 2. Gap and springs: g <- g + dun (the normal gap, opening positive); ts <- ts - ks dus; an
///    intact sub-contact takes sn <- sn - kn dun, a broken or unbonded one sn <- -kn g. A crack
///    remembers how far it has opened: it carries compression only once its gap has closed again
///    (g < 0), however it moved meanwhile. While intact the two forms agree (sn = -kn g when the
///    sub-contact started stress-free at g = 0), so the bonded response is the incremental one.
/// 3. Strength, in this order:
///    - intact and -sn > T: breaks in tension; T = c = 0, tan_friction = tan_residual_friction,
///      sn = 0, ts = 0 (the crack is open).
///    - intact and |ts| > c + max(sn, 0) tan(phi): breaks in shear; T = c = 0,
///      tan_friction = tan_residual_friction, then the broken rule below applies (ts scaled back to
///      sn tan(phi_r); sn = ts = 0 if sn < 0). Friction gives no strength under tension: the
///      Coulomb line is cut at sn = 0, so a contact in tension below T fails in shear at |ts| > c.
///    - not intact (broken in tension or shear, or unbonded): no tension: if sn < 0 then sn = 0 and
///      ts = 0 (open); otherwise |ts| <= sn tan(phi_r), ts scaled back along itself if beyond.
///    Strict inequalities: a stress exactly at a strength does not break the contact.
///
/// UNITS: kn, ks in Pa/m; sn, ts, T, c in Pa; displacements and g in m; tan of friction
/// dimensionless.
/// Assumes T >= 0, c >= 0, tan_friction >= 0, tan_residual_friction >= 0 and unit normals.
/// READS ContactLawParams, both normals, du; READS AND WRITES ContactStress. No allocation, no I/O,
/// no exceptions, no globals.

#include <cmath>
#include <cstdint>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace gbm::kernels {

/// Spring stiffnesses of a sub-contact, per unit area.
struct ContactLawParams {
  double kn;  ///< normal stiffness Kn (Pa/m)
  double ks;  ///< shear stiffness Ks (Pa/m)
};

/// Bond state of a sub-contact.
enum class ContactState : std::uint8_t {
  intact = 0,          ///< bonded, with tensile strength and cohesion
  broken_tension = 1,  ///< broken in tension (a tensile microcrack)
  broken_shear = 2,    ///< broken in shear (a shear microcrack)
  unbonded = 3,        ///< created by contact search: zero T and c, residual friction
};

/// What happened to a sub-contact in one contact_update call.
enum class ContactEvent : std::uint8_t {
  none = 0,           ///< no change of state
  broke_tension = 1,  ///< was intact, broke in tension
  broke_shear = 2,    ///< was intact, broke in shear
};

/// Stress and strength state of one sub-contact.
struct ContactStress {
  double sn = 0.0;                               ///< normal stress (Pa), compression-positive
  Eigen::Vector3d ts = Eigen::Vector3d::Zero();  ///< shear stress in the plane (Pa)
  double tensile_strength = 0.0;                 ///< current T (Pa); 0 once broken
  double cohesion = 0.0;                         ///< current c (Pa); 0 once broken
  double tan_friction = 0.0;                     ///< tan(phi); tan(phi_r) once broken
  double tan_residual_friction = 0.0;            ///< tan(phi_r)
  /// Normal gap g (m), opening positive: the sum of dun since the sub-contact was stress-free. A
  /// broken or unbonded sub-contact is in compression only while g < 0.
  double gap = 0.0;
  ContactState state = ContactState::intact;
};

/// Carries the shear stress from the plane of normal_old to the plane of normal, keeping its
/// magnitude (step 1 of the header).
/// @param[in] ts shear stress in the old plane (Pa)
/// @param[in] normal_old unit normal of the previous step
/// @param[in] normal unit normal of this step
/// @return the shear stress in the new plane (Pa)
inline Eigen::Vector3d rotate_shear(const Eigen::Vector3d& ts, const Eigen::Vector3d& normal_old,
                                    const Eigen::Vector3d& normal) noexcept {
  const double magnitude2 = ts.squaredNorm();
  if (magnitude2 == 0.0) return ts;
  Eigen::Vector3d rotated = ts;
  const double c = normal_old.dot(normal);
  if (c > -1.0 + 1.0e-12) {
    const Eigen::Vector3d w = normal_old.cross(normal);
    const Eigen::Vector3d wv = w.cross(ts);
    rotated = ts + wv + w.cross(wv) / (1.0 + c);
  }
  rotated -= rotated.dot(normal) * normal;
  const double rotated2 = rotated.squaredNorm();
  if (!(rotated2 > 0.0)) return Eigen::Vector3d::Zero();
  return rotated * std::sqrt(magnitude2 / rotated2);
}

/// Current shear strength (Pa): c + max(sn, 0) tan(phi) when intact, otherwise
/// max(sn, 0) tan(phi_r).
inline double shear_strength(const ContactStress& s) noexcept {
  const double compression = s.sn > 0.0 ? s.sn : 0.0;
  if (s.state == ContactState::intact) return s.cohesion + compression * s.tan_friction;
  return compression * s.tan_residual_friction;
}

/// Applies the rule of a non-intact sub-contact: no tension, |ts| <= sn tan(phi_r).
inline void limit_broken(ContactStress& s) noexcept {
  if (s.sn < 0.0) {
    s.sn = 0.0;
    s.ts.setZero();
    return;
  }
  const double limit = s.sn * s.tan_residual_friction;
  const double magnitude2 = s.ts.squaredNorm();
  if (magnitude2 > limit * limit) s.ts *= limit / std::sqrt(magnitude2);
}

/// What a bond loses when it breaks in `mode` (broken_tension or broken_shear): its tensile
/// strength and cohesion; its friction falls to the residual. The one statement of this rule:
/// contact_update, the vectorised pass (contact_pass.hpp) and a break forced from outside the
/// law (Solver::break_sub_contact, by corrosion) all call it.
inline void lose_bond(ContactState mode, ContactState& state, double& tensile_strength,
                      double& cohesion, double& tan_friction, double tan_residual) noexcept {
  state = mode;
  tensile_strength = 0.0;
  cohesion = 0.0;
  tan_friction = tan_residual;
}

/// Breaks an intact sub-contact in `mode`: it loses its bond (lose_bond), and its stress takes
/// the broken rule at once: a tensile crack carries nothing, a shear crack keeps its compression
/// and its shear capped at sn tan(phi_r) (limit_broken).
inline void break_bond(ContactStress& s, ContactState mode) noexcept {
  lose_bond(mode, s.state, s.tensile_strength, s.cohesion, s.tan_friction, s.tan_residual_friction);
  if (mode == ContactState::broken_tension) {
    s.sn = 0.0;
    s.ts.setZero();
    return;
  }
  limit_broken(s);
}

/// One step of the sub-contact law (see the header for the equations and conventions).
/// @param[in] p spring stiffnesses
/// @param[in] normal_old unit normal (A to B) of the previous step
/// @param[in] normal unit normal (A to B) of this step
/// @param[in] du relative displacement increment of B with respect to A over the step (m)
/// @param[in,out] s stress and strength state
/// @return the failure that happened in this step, if any
inline ContactEvent contact_update(const ContactLawParams& p, const Eigen::Vector3d& normal_old,
                                   const Eigen::Vector3d& normal, const Eigen::Vector3d& du,
                                   ContactStress& s) noexcept {
  // Shear stress follows the plane
  s.ts = rotate_shear(s.ts, normal_old, normal);

  // Gap and springs
  const double dun = du.dot(normal);
  const Eigen::Vector3d dus = du - dun * normal;
  s.gap += dun;
  s.sn = s.state == ContactState::intact ? s.sn - p.kn * dun : -p.kn * s.gap;
  s.ts -= p.ks * dus;

  // Strength
  if (s.state == ContactState::intact) {
    if (-s.sn > s.tensile_strength) {
      break_bond(s, ContactState::broken_tension);
      return ContactEvent::broke_tension;
    }
    const double strength = shear_strength(s);
    if (s.ts.squaredNorm() > strength * strength) {
      break_bond(s, ContactState::broken_shear);
      return ContactEvent::broke_shear;
    }
    return ContactEvent::none;
  }
  limit_broken(s);
  return ContactEvent::none;
}

/// Traction (Pa) that A exerts on B: sn n + ts. B receives +traction * area (shared among its
/// points by their weights), A receives -traction * area.
/// @param[in] s stress state of the sub-contact
/// @param[in] n unit normal from A to B
inline Eigen::Vector3d contact_traction(const ContactStress& s, const Eigen::Vector3d& n) noexcept {
  return s.sn * n + s.ts;
}

}  // namespace gbm::kernels
