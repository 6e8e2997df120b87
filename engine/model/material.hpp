#pragma once
/// @file material.hpp
/// Material parameters in SI units, as plain structs. Filled and validated by `io/scene`.
/// The defaults are the Yunnan-sandstone material calibrated to the paper's Table 1 on the default
/// specimens (docs/protocols.md, "Calibration"); table2_material() gives the paper's own
/// micro-parameters (its Table 2), where the calibration started.

#include <cstddef>
#include <cstdint>
#include <limits>
#include <numbers>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "engine/core/bound.hpp"

namespace gbm::model {

/// Linear-elastic grain material.
struct GrainMaterial {
  double young = 13.0391e9;  ///< Young's modulus E (Pa)
  double poisson = 0.27;     ///< Poisson's ratio nu (-), in (-1, 0.5)
  double density = 2188.0;   ///< density (kg/m3)
  bool operator==(const GrainMaterial&) const = default;
};

/// Sub-contact (grain interface) material: springs with a Coulomb slip law and tension cut-off.
struct ContactMaterial {
  double normal_stiffness = 43.4635e12;  ///< Kn (Pa/m); 43.4635 GPa/mm
  double shear_stiffness = 21.7318e12;   ///< Ks (Pa/m)
  double tensile_strength = 4.3668e6;    ///< T (Pa), the mean over faces
  double cohesion = 28.9e6;              ///< c (Pa), the mean over faces
  /// Angles as the scene reader converts "27 deg" (27 x pi / 180), to the last bit: a scene that
  /// omits them then runs exactly as the built-in scene that states them.
  double friction = 27.0 * (std::numbers::pi / 180.0);          ///< phi (rad)
  double residual_friction = 6.0 * (std::numbers::pi / 180.0);  ///< phi_r (rad)
  /// Scatter of the strengths over grain boundaries: T and c of every tessellation face are
  /// multiplied by one factor drawn from a normal distribution of mean 1 and this standard
  /// deviation, cut to [max(0, 1 - 3 sd), 1 + 3 sd]. 0: every face has T and c. The default
  /// 0.3 is what lets the default specimen fail along a fracture (docs/protocols.md, "Failure
  /// and localisation"); T and c above are calibrated with it.
  double strength_scatter = 0.3;
  std::uint64_t strength_seed = 1;  ///< seed of the factors
  bool operator==(const ContactMaterial&) const = default;
};

/// One mineral of a mineral specimen: its name, its share of the specimen's volume and the
/// elastic constants and density of its grains (docs/minerals.md).
struct Mineral {
  std::string name;
  double fraction = 0.0;  ///< volume fraction (-), in (0, 1]; the minerals' sum to 1
  GrainMaterial grain;
  bool operator==(const Mineral&) const = default;
};

/// The interface between grains of two minerals (or of one): the springs, strengths and friction
/// of its sub-contacts, and optionally its own corrosion constants (at the [corrosion] section's
/// reference temperature and humidity; absent: the section's own).
struct Interface {
  double normal_stiffness = 0.0;   ///< Kn (Pa/m)
  double shear_stiffness = 0.0;    ///< Ks (Pa/m)
  double tensile_strength = 0.0;   ///< T (Pa), before the face's scatter factor
  double cohesion = 0.0;           ///< c (Pa), before the face's scatter factor
  double friction = 0.0;           ///< phi (rad)
  double residual_friction = 0.0;  ///< phi_r (rad)
  std::optional<double> b1_tension, b2_tension, b1_shear, b2_shear;  ///< Pa/s and 1/Pa
  /// True when the interface gives any corrosion constant of its own.
  bool own_corrosion() const { return b1_tension || b2_tension || b1_shear || b2_shear; }
  bool operator==(const Interface&) const = default;
};

/// The interface of a material without minerals: [material.contact]'s.
inline Interface interface_of(const ContactMaterial& c) {
  Interface i;
  i.normal_stiffness = c.normal_stiffness;
  i.shear_stiffness = c.shear_stiffness;
  i.tensile_strength = c.tensile_strength;
  i.cohesion = c.cohesion;
  i.friction = c.friction;
  i.residual_friction = c.residual_friction;
  return i;
}

/// The index of the interface between minerals i and j (either order) in Minerals::interfaces:
/// the upper triangle of the symmetric table, row by row.
inline std::size_t interface_index(std::size_t i, std::size_t j) {
  if (i > j) std::swap(i, j);
  return j * (j + 1) / 2 + i;
}

/// A specimen of several minerals ([minerals] of a scene). Empty: one mineral, the
/// [material.grain] and [material.contact] of the Material, as before minerals existed.
struct Minerals {
  std::vector<Mineral> list;
  /// Every pair's interface (interface_index), n (n + 1) / 2 of them for n minerals.
  std::vector<Interface> interfaces;
  std::uint64_t seed = 1;  ///< seed of the assignment of minerals to grains
  bool empty() const { return list.empty(); }
  bool operator==(const Minerals&) const = default;
};

/// At most this many minerals (a grain's mineral is one byte).
inline constexpr std::size_t max_minerals = 16;

struct Material {
  GrainMaterial grain;
  ContactMaterial contact;
  Minerals minerals;
  /// The sub-contacts between sub-grains of one grain (GrainSpec::subgrains > 1): their springs,
  /// strengths, friction and corrosion constants ([material.intragranular]); absent:
  /// [material.contact]'s. The face's strength scatter factor applies on top, as on a boundary.
  std::optional<Interface> intragranular;
  bool operator==(const Material&) const = default;
};

/// `m` with every stiffness (the grains' Young's moduli, the springs' Kn and Ks, the minerals' and
/// their interfaces' too) times `a`: the calibration's one knob of the specimen's E.
inline Material scaled_stiffness(Material m, double a) {
  m.grain.young *= a;
  m.contact.normal_stiffness *= a;
  m.contact.shear_stiffness *= a;
  for (Mineral& x : m.minerals.list) x.grain.young *= a;
  for (Interface& i : m.minerals.interfaces) {
    i.normal_stiffness *= a;
    i.shear_stiffness *= a;
  }
  if (m.intragranular) {
    m.intragranular->normal_stiffness *= a;
    m.intragranular->shear_stiffness *= a;
  }
  return m;
}

/// `m` with every tensile strength (and, when `cohesion`, every cohesion) times `s`, the
/// minerals' interfaces' with them: the calibration's knobs of UCS and BTS.
inline Material scaled_strength(Material m, double s, bool cohesion) {
  m.contact.tensile_strength *= s;
  if (cohesion) m.contact.cohesion *= s;
  for (Interface& i : m.minerals.interfaces) {
    i.tensile_strength *= s;
    if (cohesion) i.cohesion *= s;
  }
  if (m.intragranular) {
    m.intragranular->tensile_strength *= s;
    if (cohesion) m.intragranular->cohesion *= s;
  }
  return m;
}

/// The material keys' accepted ranges (engine/core/bound.hpp): the scene reader and the
/// solver's check of a model use these, and no other.
namespace bounds {
inline constexpr double degree = std::numbers::pi / 180.0;
inline constexpr Bound grain_young{"material.grain.young", Interval::open_closed(0.0, 1e14),
                                   "> 0 and <= 1e14 Pa", "pressure (Pa)",
                                   "the grain Young's modulus"};
inline constexpr Bound grain_poisson{"material.grain.poisson", Interval::open(-1.0, 0.5),
                                     "> -1 and < 0.5", "dimensionless",
                                     "the grain Poisson's ratio"};
inline constexpr Bound grain_density{"material.grain.density", Interval::open_closed(0.0, 1e5),
                                     "> 0 and <= 1e5 kg/m3", "density (kg/m3)",
                                     "the grain density"};
using intervals::positive;
inline constexpr Bound normal_stiffness{"material.contact.normal_stiffness", positive, "> 0",
                                        "stiffness per area (Pa/m)", "the normal stiffness"};
inline constexpr Bound shear_stiffness{"material.contact.shear_stiffness", positive, "> 0",
                                       "stiffness per area (Pa/m)", "the shear stiffness"};
/// T and c: not negative, finite.
inline constexpr Interval strength = intervals::non_negative;
inline constexpr Bound tensile_strength{"material.contact.tensile_strength", strength, ">= 0",
                                        "pressure (Pa)", "the tensile strength"};
inline constexpr Bound cohesion{"material.contact.cohesion", strength, ">= 0", "pressure (Pa)",
                                "the cohesion"};
inline constexpr Bound friction{
    "material.contact.friction", Interval::closed_open(0.0, 90.0 * degree),
    ">= 0 and < 90 deg",         "deg",
    "the friction angle",        1.0 / degree};
/// And at most the friction angle (a rule between the two keys, checked where both are known).
inline constexpr Bound residual_friction{"material.contact.residual_friction",
                                         Interval::closed_open(0.0, 90.0 * degree),
                                         ">= 0 and <= friction",
                                         "deg",
                                         "the residual friction angle",
                                         1.0 / degree};
inline constexpr Bound mineral_fraction{"minerals.<name>.fraction", Interval::open_closed(0.0, 1.0),
                                        "> 0 and <= 1", "dimensionless",
                                        "the mineral's volume fraction"};
inline constexpr Bound strength_scatter{"material.contact.strength_scatter",
                                        Interval::closed(0.0, 1.0), ">= 0 and <= 1",
                                        "dimensionless", "the strengths' scatter"};
}  // namespace bounds

/// The paper's Table 2 micro-parameters: grain E 12 GPa, nu 0.27; Kn 40 GPa/mm, Ks 20 GPa/mm;
/// T 7.6 MPa, c 31.2 MPa, phi 27 deg, phi_r 6 deg; no scatter.
inline Material table2_material() {
  Material m;
  m.grain.young = 12.0e9;
  m.contact.normal_stiffness = 40.0e12;
  m.contact.shear_stiffness = 20.0e12;
  m.contact.tensile_strength = 7.6e6;
  m.contact.cohesion = 31.2e6;
  m.contact.strength_scatter = 0.0;  // the paper gives every sub-contact the same strengths
  return m;
}

}  // namespace gbm::model
