#pragma once
/// @file corrosion.hpp
/// Stress corrosion of intact sub-contacts: the degradation rate v_D of the paper's Eqs. 4-8 and
/// what it does to the strengths over a span of real time (DESIGN section 8; reference/method.md
/// 4.3; docs/corrosion.md).
///
/// CONVENTIONS (those of contact_law.hpp)
/// - sn is the normal stress, compression-positive (Pa); |ts| the magnitude of the shear stress.
/// - The reaction-site stresses of a sub-contact are
///   - sigma = -sn, its tension (Pa; negative in compression), and
///   - tau = |ts| - max(sn, 0) tan(phi), its shear above friction (Eq. 8; Eqs. 6-7 with no
///     friction term under tension, as the contact law cuts its Coulomb line at sn = 0).
///   The contact law breaks an intact sub-contact when sigma > T (tension) or tau > c (shear), so
///   these are exactly the stresses that meet the strengths.
///
/// EQUATIONS
/// - v_D = [sigma >= s0t] B1t exp(B2t sigma) + [tau >= s0s] B1s exp(B2s tau)   (Eqs. 5-8; the two
///   modes add, Eq. 7), in Pa/s; each term is zero below its threshold (s0t for tension, s0s for
///   shear) and a mode whose stress is not positive never contributes.
/// - Both strengths fall at v_D (the paper: "the tensile strength and cohesion ... are weakened at
///   a uniform rate"): T(t) = max(T - v_D t, 0), c(t) = max(c - v_D t, 0), the friction angle
///   unchanged.
/// - With the stresses held (between breakages, at equilibrium), the sub-contact fails at the
///   first time its falling strength meets its stress: t_f = min over the modes with a positive
///   stress of (strength - stress) / v_D; 0 if a strength is already at or below its stress.
///   Infinite when v_D = 0 (below both thresholds) or no mode has a positive stress.
/// - Eq. 4's "infinite rate above the peak strength" is the contact law's brittle failure, not
///   a rate here.
///
/// UNITS: stresses, strengths and thresholds in Pa; B1 in Pa/s; B2 in 1/Pa; times in s.
/// Assumes B1 >= 0, finite B2, thresholds >= 0, tan_friction >= 0. No allocation, no I/O, no
/// exceptions, no globals.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <span>

namespace gbm::kernels {

/// Constants of the degradation law, in SI.
struct CorrosionLaw {
  double b1_tension = 0.0;  ///< B1t (Pa/s): the tensile rate extrapolated to zero stress
  double b2_tension = 0.0;  ///< B2t (1/Pa): its growth with the tensile stress
  double b1_shear = 0.0;    ///< B1s (Pa/s)
  double b2_shear = 0.0;    ///< B2s (1/Pa)
};

/// The reaction-site stresses of one sub-contact (Pa).
struct ReactionStress {
  double tension = 0.0;  ///< sigma = -sn: positive in tension
  double shear = 0.0;    ///< tau = |ts| - max(sn, 0) tan(phi): the shear above friction
};

/// The reaction-site stresses from the contact law's sn (compression-positive), |ts| and
/// tan(phi).
inline ReactionStress reaction_stress(double sn, double shear_magnitude, double tan_friction) {
  return {-sn, shear_magnitude - std::max(sn, 0.0) * tan_friction};
}

/// v_D (Pa/s) of Eq. 7 for the stresses `s`, with the thresholds of tension (s0t) and shear
/// (s0s), in Pa.
inline double degradation_rate(const CorrosionLaw& law, ReactionStress s, double threshold_tension,
                               double threshold_shear) {
  double rate = 0.0;
  if (s.tension > 0.0 && s.tension >= threshold_tension)
    rate += law.b1_tension * std::exp(law.b2_tension * s.tension);
  if (s.shear > 0.0 && s.shear >= threshold_shear)
    rate += law.b1_shear * std::exp(law.b2_shear * s.shear);
  return rate;
}

/// The time (s) after which a sub-contact with strengths T and c, both falling at `rate`, meets
/// its stresses `s` (the equations above).
inline double time_to_failure(ReactionStress s, double tensile_strength, double cohesion,
                              double rate) {
  constexpr double never = std::numeric_limits<double>::infinity();
  double t = never;
  if (s.tension > 0.0) t = std::min(t, tensile_strength <= s.tension ? 0.0 : never);
  if (s.shear > 0.0) t = std::min(t, cohesion <= s.shear ? 0.0 : never);
  if (t == 0.0 || !(rate > 0.0)) return t;
  if (s.tension > 0.0) t = std::min(t, (tensile_strength - s.tension) / rate);
  if (s.shear > 0.0) t = std::min(t, (cohesion - s.shear) / rate);
  return t;
}

/// Lowers the strengths by rate x dt over a span of sub-contacts, never below zero: T and c
/// share the rate of each item. Spans of equal size; items with rate 0 are left as they are.
inline void corrode(std::span<double> tensile_strength, std::span<double> cohesion,
                    std::span<const double> rate, double dt) {
  for (std::size_t i = 0; i < rate.size(); ++i) {
    if (!(rate[i] > 0.0)) continue;
    const double loss = rate[i] * dt;
    tensile_strength[i] = std::max(tensile_strength[i] - loss, 0.0);
    cohesion[i] = std::max(cohesion[i] - loss, 0.0);
  }
}

/// The gas constant R (J/(mol K)), CODATA 2018's exact value.
inline constexpr double gas_constant = 8.314462618;

/// The temperature and humidity the corrosion acts at (docs/corrosion.md, "Temperature and
/// humidity"). The paper writes Eq. 4's constants as B1 = A v0 exp(-(E+ + v_M gamma / rho) /
/// (R T)) and B2 = v+ / (R T); the water enters through the rate constant as its activity to the
/// power n (the reaction's order in water), a_w = the relative humidity for water vapour.
/// - Reference form (activation = false): the scene's B1 and B2 hold at (reference_temperature,
///   reference_humidity), and activation_energy is the whole E+ + v_M gamma / rho:
///     B1(T, h) = B1_ref exp(-(E_a / R) (1 / T - 1 / T_ref)) (h / h_ref)^n,
///     B2(T) = B2_ref T_ref / T   (v+ = B2_ref R T_ref fixed).
/// - Activation form (activation = true): the quantities themselves, per mode,
///     B1 = prefactor h^n exp(-(activation_energy + surface_term) / (R T)),
///     B2 = activation_volume / (R T).
struct CorrosionEnvironment {
  double temperature = 293.15;            ///< T (K)
  double reference_temperature = 293.15;  ///< T_ref (K), the reference form's
  double activation_energy = 0.0;         ///< E_a (reference form) or E+ (activation form), J/mol
  double surface_term = 0.0;              ///< v_M gamma / rho (J/mol), activation form only
  double humidity = 1.0;                  ///< h, the relative humidity (the water activity)
  double reference_humidity = 1.0;        ///< h_ref, the reference form's
  double humidity_order = 1.0;            ///< n
  bool activation = false;
  double prefactor_tension = 0.0, prefactor_shear = 0.0;                  ///< A v0 at h = 1 (Pa/s)
  double activation_volume_tension = 0.0, activation_volume_shear = 0.0;  ///< v+ (m3/mol)
};

/// The law at the environment `e`, from the law `ref` at its reference (the reference form) or
/// from e's activation quantities. At the reference temperature and humidity the reference form
/// returns `ref` itself, bit for bit.
inline CorrosionLaw law_at(const CorrosionLaw& ref, const CorrosionEnvironment& e) {
  if (e.activation) {
    const double rt = gas_constant * e.temperature;
    const double b1 = std::pow(e.humidity, e.humidity_order) *
                      std::exp(-(e.activation_energy + e.surface_term) / rt);
    return {e.prefactor_tension * b1, e.activation_volume_tension / rt, e.prefactor_shear * b1,
            e.activation_volume_shear / rt};
  }
  const bool same_t = e.temperature == e.reference_temperature;
  const bool same_h = e.humidity == e.reference_humidity;
  if (same_t && same_h) return ref;
  const double thermal = same_t ? 1.0
                                : std::exp(-e.activation_energy / gas_constant *
                                           (1.0 / e.temperature - 1.0 / e.reference_temperature));
  const double water = same_h ? 1.0 : std::pow(e.humidity / e.reference_humidity, e.humidity_order);
  const double b2 = e.reference_temperature / e.temperature;
  return {ref.b1_tension * thermal * water, ref.b2_tension * b2, ref.b1_shear * thermal * water,
          ref.b2_shear * b2};
}

}  // namespace gbm::kernels
