#pragma once
/// @file bound.hpp
/// A scene key's accepted range, written once, beside the spec struct it bounds (the material's
/// in engine/model/material.hpp, the solver's in engine/solver/settings.hpp, a protocol's in its
/// spec header). Both checks of a key use it:
/// - io's, where the scene is read, which names the file, the line and the value as written
///   (io/scene_reader.hpp: `rule_of`);
/// - the engine's, for a spec built in code (`check` below), which names the key, the value, the
///   unit and the range in the same words.
/// So a bound lives in one place, and a scene the reader accepts passes the engine's check.

#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "engine/core/diagnostics.hpp"

namespace gbm {

/// An interval of accepted values, in SI. NaN is in none.
struct Interval {
  double lower = -std::numeric_limits<double>::infinity();
  bool lower_inclusive = true;
  double upper = std::numeric_limits<double>::infinity();
  bool upper_inclusive = true;

  /// [a, b], (a, b), (a, b] and [a, b).
  static constexpr Interval closed(double a, double b) { return {a, true, b, true}; }
  static constexpr Interval open(double a, double b) { return {a, false, b, false}; }
  static constexpr Interval open_closed(double a, double b) { return {a, false, b, true}; }
  static constexpr Interval closed_open(double a, double b) { return {a, true, b, false}; }

  constexpr bool contains(double v) const {
    const bool above = lower_inclusive ? v >= lower : v > lower;
    const bool below = upper_inclusive ? v <= upper : v < upper;
    return above && below;
  }
};

/// The intervals many keys share.
namespace intervals {
inline constexpr double infinity = std::numeric_limits<double>::infinity();
/// (0, 1): fractions, targets, limits.
inline constexpr Interval open_fraction{
    .lower = 0.0, .lower_inclusive = false, .upper = 1.0, .upper_inclusive = false};
/// (0, inf): positive and finite.
inline constexpr Interval positive{
    .lower = 0.0, .lower_inclusive = false, .upper = infinity, .upper_inclusive = false};
/// [0, inf): not negative, finite.
inline constexpr Interval non_negative{.lower = 0.0, .upper = infinity, .upper_inclusive = false};
}  // namespace intervals

/// One key's range.
struct Bound {
  const char* key;      ///< the scene key, "material.grain.young"
  Interval interval;    ///< in SI
  const char* range;    ///< the interval in words, as messages and docs/scenes.md give it
  const char* unit;     ///< as the engine's message names it: "pressure (Pa)", "dimensionless"
  const char* meaning;  ///< what the key is: "the grain Young's modulus"
  /// The engine's message shows the value times this (180 / pi: an angle in degrees).
  double display = 1.0;

  constexpr bool holds(double v) const { return interval.contains(v); }
};

/// Adds a Diagnostic naming the key, the value, the unit and the range unless `b` holds `value`.
/// The same under another key: one of several items a bound applies to
/// ("minerals.quartz.young" of material.grain.young's range).
inline void check(std::vector<Diagnostic>& d, const Bound& b, double value,
                  const std::string& key) {
  if (b.holds(value)) return;
  char shown[32];
  std::snprintf(shown, sizeof shown, "%g", value * b.display);
  d.push_back(Diagnostic{"", 0, 0, key, shown, b.unit, b.range,
                         std::string(b.meaning) + " is out of range"});
}
inline void check(std::vector<Diagnostic>& d, const Bound& b, double value) {
  check(d, b, value, b.key);
}

}  // namespace gbm
