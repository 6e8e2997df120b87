#pragma once
/// @file units.hpp
/// Quantities with units, as written in scene files: "50 mm", "40 GPa/mm", "27 deg", "2188 kg/m3".
///
/// A quantity is a number, optional spaces, then an optional unit expression. A unit expression is
/// a product (`*`, `.` or `·`) and quotient (`/`, left to right) of units, each with an optional
/// power (`^2`, `^-1`, or trailing digits as in `m3`, `mm2`; also `²` and `³`), with parentheses
/// for grouping and `1` as a unit-less factor ("1/s"). A unit is a base unit (m, g, s, Pa, N, J,
/// rad) with an optional SI prefix (p n u µ m c k M G T), or one of deg (also °), min, h, d, which
/// take no prefix. A token is first looked up as a whole unit, then as prefix + unit, so "m" and
/// "m3" are metres, "mm" millimetres, "ms" milliseconds, "min" minutes and "Pa" pascals.
///
/// Values are returned in coherent SI units (m, kg, s, rad, and their products). Angles are kept as
/// their own dimension so that a length cannot be given where an angle is expected.

#include <string>
#include <string_view>

namespace gbm::io {

/// Physical dimension as integer exponents of length, mass, time, angle, temperature and amount
/// of substance.
struct Dimension {
  int length = 0;       ///< exponent of length (m)
  int mass = 0;         ///< exponent of mass (kg)
  int time = 0;         ///< exponent of time (s)
  int angle = 0;        ///< exponent of plane angle (rad)
  int temperature = 0;  ///< exponent of temperature (K)
  int amount = 0;       ///< exponent of amount of substance (mol)

  friend constexpr bool operator==(const Dimension&, const Dimension&) = default;

  /// Dimension of a product.
  friend constexpr Dimension operator*(const Dimension& a, const Dimension& b) {
    return {a.length + b.length,           a.mass + b.mass,    a.time + b.time, a.angle + b.angle,
            a.temperature + b.temperature, a.amount + b.amount};
  }
  /// Dimension of a quotient.
  friend constexpr Dimension operator/(const Dimension& a, const Dimension& b) {
    return {a.length - b.length,           a.mass - b.mass,    a.time - b.time, a.angle - b.angle,
            a.temperature - b.temperature, a.amount - b.amount};
  }
  /// Dimension raised to an integer power.
  constexpr Dimension pow(int exponent) const {
    return {length * exponent, mass * exponent,        time * exponent,
            angle * exponent,  temperature * exponent, amount * exponent};
  }
};

/// Dimensions used by scene files.
namespace dimensions {
inline constexpr Dimension dimensionless{};
inline constexpr Dimension length{1, 0, 0, 0};
inline constexpr Dimension mass{0, 1, 0, 0};
inline constexpr Dimension time{0, 0, 1, 0};
inline constexpr Dimension angle{0, 0, 0, 1};
inline constexpr Dimension area{2, 0, 0, 0};
inline constexpr Dimension volume{3, 0, 0, 0};
inline constexpr Dimension force{1, 1, -2, 0};                ///< N
inline constexpr Dimension energy{2, 1, -2, 0};               ///< J
inline constexpr Dimension pressure{-1, 1, -2, 0};            ///< Pa
inline constexpr Dimension stiffness_per_area{-2, 1, -2, 0};  ///< Pa/m
inline constexpr Dimension stiffness{0, 1, -2, 0};            ///< N/m
inline constexpr Dimension density{-3, 1, 0, 0};              ///< kg/m3
inline constexpr Dimension rate{0, 0, -1, 0};                 ///< 1/s
inline constexpr Dimension velocity{1, 0, -1, 0};             ///< m/s
inline constexpr Dimension acceleration{1, 0, -2, 0};         ///< m/s2
inline constexpr Dimension pressure_rate{-1, 1, -3, 0};       ///< Pa/s
inline constexpr Dimension temperature{0, 0, 0, 0, 1, 0};     ///< K (also degC, an offset)
inline constexpr Dimension molar_energy{2, 1, -2, 0, 0, -1};  ///< J/mol
inline constexpr Dimension molar_volume{3, 0, 0, 0, 0, -1};   ///< m3/mol
}  // namespace dimensions

/// Result of parsing a quantity or a unit expression: a value in SI and its dimension, or an error.
struct ParsedQuantity {
  double value = 0.0;     ///< value in coherent SI units (m, kg, s, rad); the factor for a unit
  Dimension dimension{};  ///< dimension of the unit expression (dimensionless for a bare number)
  bool has_unit = false;  ///< true when a unit expression followed the number
  std::string error;      ///< why parsing failed, naming the offending token; empty on success

  /// True when parsing succeeded.
  bool ok() const { return error.empty(); }
};

/// Parses a quantity such as "50 mm", "40 GPa/mm", "-3.5", "1e4 s", "2188 kg/m3".
/// @param[in] text number, optional spaces, optional unit expression; surrounding spaces ignored
/// @return the value in SI and the dimension of its unit, or an error message
ParsedQuantity parse_quantity(std::string_view text);

/// Parses a unit expression alone, such as "mm", "GPa/mm" or "kg/m3".
/// @param[in] text the unit expression
/// @return the SI value of one such unit (e.g. 1e-3 for "mm") and its dimension, or an error
ParsedQuantity parse_unit(std::string_view text);

/// A human-readable name of a dimension with its SI unit: "length (m)", "pressure (Pa)",
/// "stiffness per area (Pa/m)", "density (kg/m3)", "angle (rad, deg)", "time (s)",
/// "dimensionless"; dimensions without a name give their SI unit, e.g. "kg*m^-1*s^-1".
std::string dimension_name(Dimension dimension);

/// The coherent SI unit of a dimension, written in the syntax `parse_unit` accepts, e.g. "Pa",
/// "Pa/m", "kg/m3", "m", "rad"; "" for dimensionless.
std::string si_unit(Dimension dimension);

}  // namespace gbm::io
