#pragma once
/// @file corrosion_spec.hpp
/// The stress-corrosion constants of a scene (docs/corrosion.md): a plain spec struct that io
/// fills from the [corrosion] section; solver/corrosion.hpp applies it to a model.

#include <cstdint>

#include "engine/core/bound.hpp"
#include "kernels/corrosion.hpp"

namespace gbm::solver {

/// What Eq. 4's threshold s0 = threshold_fraction x sigma_c is a fraction of (docs/corrosion.md,
/// "Thresholds"): each sub-contact's own initial strength in each mode, or the specimen's peak
/// strength (its UCS, the same s0 for every sub-contact in both modes).
enum class ThresholdOf : std::uint8_t { sub_contact = 0, peak = 1 };

/// The [corrosion] constants' ranges (engine/core/bound.hpp): the scene reader and
/// solver::Corrosion use these, and no other.
namespace corrosion_bounds {
inline constexpr Bound b1_tension{"corrosion.b1_tension", Interval::closed(0.0, 1e12),
                                  ">= 0 and <= 1e12 Pa/s (e.g. \"1.8e-3 MPa/s\")",
                                  "stress rate (Pa/s)", "B1 of the tensile mode"};
inline constexpr Bound b1_shear{"corrosion.b1_shear", Interval::closed(0.0, 1e12),
                                ">= 0 and <= 1e12 Pa/s (e.g. \"1.8e-3 MPa/s\")",
                                "stress rate (Pa/s)", "B1 of the shear mode"};
inline constexpr Bound b2_tension{"corrosion.b2_tension", Interval::closed(0.0, 1e-3),
                                  ">= 0 and <= 1e-3 1/Pa (e.g. \"3.5e-8 1/Pa\")",
                                  "inverse stress (1/Pa)", "B2 of the tensile mode"};
inline constexpr Bound b2_shear{"corrosion.b2_shear", Interval::closed(0.0, 1e-3),
                                ">= 0 and <= 1e-3 1/Pa (e.g. \"3.5e-8 1/Pa\")",
                                "inverse stress (1/Pa)", "B2 of the shear mode"};
inline constexpr Bound threshold_fraction{
    "corrosion.threshold_fraction", Interval::closed(0.0, 1.0), ">= 0 and <= 1", "dimensionless",
    "the threshold as a fraction of the strength"};
inline constexpr Bound threshold_tension{
    "corrosion.threshold_tension", Interval::closed(0.0, 1e10),
    ">= 0 and <= 10 GPa (0: threshold_fraction of the strength)", "pressure (Pa)",
    "the absolute threshold in tension"};
inline constexpr Bound threshold_shear{"corrosion.threshold_shear", Interval::closed(0.0, 1e10),
                                       ">= 0 and <= 10 GPa (0: threshold_fraction of the strength)",
                                       "pressure (Pa)", "the absolute threshold in shear"};
/// The environment's keys (kernels::CorrosionEnvironment).
inline constexpr Bound temperature{"corrosion.temperature", Interval::open_closed(0.0, 2000.0),
                                   "> 0 K and <= 2000 K (e.g. \"60 degC\")", "temperature (K)",
                                   "the temperature of the corrosion"};
inline constexpr Bound reference_temperature{
    "corrosion.reference_temperature", Interval::open_closed(0.0, 2000.0), "> 0 K and <= 2000 K",
    "temperature (K)", "the temperature B1 and B2 are given at"};
inline constexpr Bound activation_energy{"corrosion.activation_energy", Interval::closed(0.0, 1e7),
                                         ">= 0 and <= 10 MJ/mol (e.g. \"60 kJ/mol\")",
                                         "molar energy (J/mol)",
                                         "the activation energy of the corrosion"};
inline constexpr Bound surface_term{"corrosion.surface_term", Interval::closed(0.0, 1e7),
                                    ">= 0 and <= 10 MJ/mol", "molar energy (J/mol)",
                                    "v_M gamma / rho, the crack tip's surface energy term"};
inline constexpr Bound humidity{"corrosion.humidity", Interval::open_closed(0.0, 1.0),
                                "> 0 and <= 1", "dimensionless",
                                "the relative humidity (the water activity)"};
inline constexpr Bound reference_humidity{"corrosion.reference_humidity",
                                          Interval::open_closed(0.0, 1.0), "> 0 and <= 1",
                                          "dimensionless", "the humidity B1 is given at"};
inline constexpr Bound humidity_order{"corrosion.humidity_order", Interval::closed(0.0, 10.0),
                                      ">= 0 and <= 10", "dimensionless",
                                      "the reaction's order in water"};
inline constexpr Bound prefactor{"corrosion.rate_prefactor", Interval::closed(0.0, 1e40),
                                 ">= 0 and <= 1e40 Pa/s", "stress rate (Pa/s)",
                                 "A v0, the rate constant's prefactor"};
inline constexpr Bound activation_volume{"corrosion.activation_volume", Interval::closed(0.0, 10.0),
                                         ">= 0 and <= 10 m3/mol (e.g. \"85 cm3/mol\")",
                                         "molar volume (m3/mol)", "v+, the activation volume"};
}  // namespace corrosion_bounds

struct CorrosionSpec {
  /// B1 and B2 of each mode: at the environment's reference temperature and humidity (the
  /// reference form), unused in the activation form. solver::Corrosion acts with
  /// kernels::law_at(law, environment).
  kernels::CorrosionLaw law;
  /// Threshold s0 of each mode as a fraction of `threshold_of` (the paper's 0.4), used where the
  /// absolute threshold below is 0.
  double threshold_fraction = 0.4;
  double threshold_tension = 0.0;  ///< absolute s0 in tension (Pa); 0: threshold_fraction x T0
  double threshold_shear = 0.0;    ///< absolute s0 in shear (Pa); 0: threshold_fraction x c0
  ThresholdOf threshold_of = ThresholdOf::sub_contact;
  /// The specimen's peak strength (Pa) that `peak` takes the fraction of (the creep protocol sets
  /// it from protocol.ucs).
  double peak_strength = 0.0;
  /// The temperature and humidity the law acts at (last, so that aggregates listing the fields
  /// above keep their meaning).
  kernels::CorrosionEnvironment environment;
};

}  // namespace gbm::solver
