#include "io/units.hpp"

#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <numbers>
#include <system_error>

#include <fmt/format.h>

namespace gbm::io {
namespace {

/// A unit symbol and its value in coherent SI units.
struct UnitEntry {
  std::string_view symbol;
  double factor;
  Dimension dimension;
  bool prefixable;  ///< whether SI prefixes may be put in front of it
};

constexpr double degree = std::numbers::pi / 180.0;

constexpr std::array<UnitEntry, 14> unit_table{{
    {"m", 1.0, dimensions::length, true},
    {"g", 1.0e-3, dimensions::mass, true},
    {"s", 1.0, dimensions::time, true},
    {"Pa", 1.0, dimensions::pressure, true},
    {"N", 1.0, dimensions::force, true},
    {"J", 1.0, dimensions::energy, true},
    {"rad", 1.0, dimensions::angle, true},
    {"deg", degree, dimensions::angle, false},
    {"\xC2\xB0", degree, dimensions::angle, false},  // degree sign
    {"min", 60.0, dimensions::time, false},
    {"h", 3600.0, dimensions::time, false},
    {"d", 86400.0, dimensions::time, false},
    {"K", 1.0, dimensions::temperature, false},
    {"mol", 1.0, Dimension{0, 0, 0, 0, 0, 1}, true},
}};

/// A temperature in degrees Celsius ("20 degC", "20 \xC2\xB0C"): an offset from kelvin, so it is
/// a unit of its own, not a factor in a product.
constexpr double celsius_zero = 273.15;

struct Prefix {
  std::string_view symbol;
  double factor;
};

constexpr std::array<Prefix, 11> prefix_table{{
    {"p", 1.0e-12},
    {"n", 1.0e-9},
    {"u", 1.0e-6},
    {"\xC2\xB5", 1.0e-6},  // micro sign
    {"\xCE\xBC", 1.0e-6},  // Greek small letter mu
    {"m", 1.0e-3},
    {"c", 1.0e-2},
    {"k", 1.0e3},
    {"M", 1.0e6},
    {"G", 1.0e9},
    {"T", 1.0e12},
}};

constexpr std::string_view known_units_hint =
    "known units: m, g, s, Pa, N, J, rad, mol with prefixes p n u \xC2\xB5 m c k M G T, and deg, "
    "min, h, d, K and (alone) degC";

constexpr std::string_view middle_dot = "\xC2\xB7";
constexpr std::string_view superscript_two = "\xC2\xB2";
constexpr std::string_view superscript_three = "\xC2\xB3";

/// Largest power accepted after a unit: keeps factors finite.
constexpr int max_exponent = 12;
/// Deepest nesting of parentheses: the parser recurses once per level.
constexpr int max_depth = 16;
/// Largest exponent of a base dimension in a unit expression (pressure per area is m^-3), so that
/// exponent arithmetic cannot wrap around an integer.
constexpr int max_dimension_exponent = 24;

/// Length in bytes of the UTF-8 character starting with `lead`.
std::size_t utf8_length(unsigned char lead) {
  if (lead >= 0xF0) return 4;
  if (lead >= 0xE0) return 3;
  if (lead >= 0xC0) return 2;
  return 1;
}

/// Recursive-descent parser of unit expressions.
class UnitParser {
 public:
  explicit UnitParser(std::string_view text, std::size_t pos = 0) : text_(text), pos_(pos) {}

  /// expression := term { ('*' | '.' | '·' | '/') term }
  bool parse_expression(double& factor, Dimension& dimension) {
    if (!parse_term(factor, dimension)) return false;
    for (;;) {
      skip_spaces();
      bool divide = false;
      std::string_view op;
      if (at('*') || at('.')) {
        op = text_.substr(pos_, 1);
        ++pos_;
      } else if (at('/')) {
        op = "/";
        divide = true;
        ++pos_;
      } else if (starts_with(middle_dot)) {
        op = middle_dot;
        pos_ += middle_dot.size();
      } else {
        return true;
      }
      skip_spaces();
      if (pos_ >= text_.size()) {
        error_ = fmt::format("missing unit after \"{}\"", op);
        return false;
      }
      double term_factor = 1.0;
      Dimension term_dimension;
      if (!parse_term(term_factor, term_dimension)) return false;
      if (divide) {
        factor /= term_factor;
        dimension = dimension / term_dimension;
      } else {
        factor *= term_factor;
        dimension = dimension * term_dimension;
      }
      if (!in_range(factor, dimension)) return false;
    }
  }

  std::size_t position() const { return pos_; }
  const std::string& error() const { return error_; }
  void skip_spaces() {
    while (pos_ < text_.size() && (text_[pos_] == ' ' || text_[pos_] == '\t')) ++pos_;
  }

 private:
  bool at(char c) const { return pos_ < text_.size() && text_[pos_] == c; }

  /// False (with the error set) when a factor is no longer a finite positive number or an
  /// exponent of the dimension leaves [-max_dimension_exponent, max_dimension_exponent].
  bool in_range(double factor, const Dimension& d) {
    const auto fits = [](int e) {
      return e >= -max_dimension_exponent && e <= max_dimension_exponent;
    };
    if (!fits(d.length) || !fits(d.mass) || !fits(d.time) || !fits(d.angle)) {
      error_ =
          fmt::format("the unit's powers are out of range (each base unit between ^-{} and ^{})",
                      max_dimension_exponent, max_dimension_exponent);
      return false;
    }
    if (!std::isfinite(factor) || !(factor > 0.0)) {
      error_ = "the unit's size is out of range";
      return false;
    }
    return true;
  }
  bool starts_with(std::string_view s) const { return text_.substr(pos_).starts_with(s); }

  bool is_identifier_char() const {
    if (pos_ >= text_.size()) return false;
    const auto c = static_cast<unsigned char>(text_[pos_]);
    if ((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z')) return true;
    if (c < 0x80) return false;
    return !starts_with(middle_dot) && !starts_with(superscript_two) &&
           !starts_with(superscript_three);
  }

  /// The character at the current position, for error messages.
  std::string current_char() const {
    const std::size_t n = utf8_length(static_cast<unsigned char>(text_[pos_]));
    return std::string(text_.substr(pos_, n));
  }

  /// term := primary [power]
  bool parse_term(double& factor, Dimension& dimension) {
    skip_spaces();
    if (pos_ >= text_.size()) {
      error_ = "missing unit";
      return false;
    }
    bool identifier = false;
    std::string_view token;
    if (at('(')) {
      if (depth_ == max_depth) {
        error_ = fmt::format("parentheses nested deeper than {}", max_depth);
        return false;
      }
      ++pos_;
      skip_spaces();
      ++depth_;
      const bool inner = parse_expression(factor, dimension);
      --depth_;
      if (!inner) return false;
      skip_spaces();
      if (!at(')')) {
        error_ = pos_ < text_.size() ? fmt::format("expected \")\" before \"{}\"", current_char())
                                     : std::string("missing \")\"");
        return false;
      }
      ++pos_;
      token = ")";
    } else if (at('1') && (pos_ + 1 >= text_.size() ||
                           !std::isdigit(static_cast<unsigned char>(text_[pos_ + 1])))) {
      ++pos_;
      factor = 1.0;
      dimension = {};
      token = "1";
    } else if (is_identifier_char()) {
      const std::size_t start = pos_;
      while (is_identifier_char()) ++pos_;
      token = text_.substr(start, pos_ - start);
      if (!lookup(token, factor, dimension)) {
        error_ = fmt::format("unknown unit \"{}\" ({})", token, known_units_hint);
        return false;
      }
      identifier = true;
    } else {
      error_ = fmt::format("unexpected \"{}\" where a unit was expected", current_char());
      return false;
    }
    return parse_power(token, identifier, factor, dimension);
  }

  /// power := '^' ['+' | '-'] digits | digits (right after a unit name) | '²' | '³'
  bool parse_power(std::string_view token, bool identifier, double& factor, Dimension& dimension) {
    int exponent = 1;
    if (starts_with(superscript_two)) {
      pos_ += superscript_two.size();
      exponent = 2;
    } else if (starts_with(superscript_three)) {
      pos_ += superscript_three.size();
      exponent = 3;
    } else if (at('^') || (identifier && pos_ < text_.size() &&
                           std::isdigit(static_cast<unsigned char>(text_[pos_])))) {
      const bool caret = at('^');
      if (caret) {
        ++pos_;
        skip_spaces();
      }
      const std::size_t start = pos_;
      if (caret && (at('-') || at('+'))) ++pos_;
      const std::size_t digits = pos_;
      while (pos_ < text_.size() && std::isdigit(static_cast<unsigned char>(text_[pos_]))) ++pos_;
      if (pos_ == digits) {
        error_ = fmt::format("expected an integer exponent after \"{}^\"", token);
        return false;
      }
      const std::string_view number = text_.substr(start, pos_ - start);
      const char* first = number.data() + (number.front() == '+' ? 1 : 0);
      const auto [end, ec] = std::from_chars(first, number.data() + number.size(), exponent);
      if (ec != std::errc() || end != number.data() + number.size() ||
          std::abs(exponent) > max_exponent) {
        error_ = fmt::format("exponent \"{}\" of \"{}\" is not an integer between -{} and {}",
                             number, token, max_exponent, max_exponent);
        return false;
      }
    }
    if (exponent != 1) {
      // Bounded before multiplying: |exponent| <= 12 and every exponent of `dimension` <= 24.
      factor = std::pow(factor, exponent);
      dimension = dimension.pow(exponent);
      return in_range(factor, dimension);
    }
    return true;
  }

  /// Whole token as a unit first, then prefix + unit.
  static bool lookup(std::string_view token, double& factor, Dimension& dimension) {
    for (const auto& unit : unit_table) {
      if (unit.symbol == token) {
        factor = unit.factor;
        dimension = unit.dimension;
        return true;
      }
    }
    for (const auto& prefix : prefix_table) {
      if (!token.starts_with(prefix.symbol)) continue;
      const std::string_view rest = token.substr(prefix.symbol.size());
      for (const auto& unit : unit_table) {
        if (unit.prefixable && unit.symbol == rest) {
          factor = prefix.factor * unit.factor;
          dimension = unit.dimension;
          return true;
        }
      }
    }
    return false;
  }

  std::string_view text_;
  std::size_t pos_ = 0;
  int depth_ = 0;
  std::string error_;
};

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

/// Parses a unit expression that must cover `text` from `pos` to the end.
ParsedQuantity parse_unit_from(std::string_view text, std::size_t pos) {
  ParsedQuantity result;
  UnitParser parser(text, pos);
  double factor = 1.0;
  Dimension dimension;
  if (!parser.parse_expression(factor, dimension)) {
    result.error = parser.error();
    return result;
  }
  parser.skip_spaces();
  if (parser.position() < text.size()) {
    const std::string rest(text.substr(parser.position()));
    result.error = fmt::format("unexpected \"{}\" after the unit \"{}\"", rest,
                               trim(text.substr(pos, parser.position() - pos)));
    return result;
  }
  if (!std::isfinite(factor) || factor == 0.0) {
    result.error = fmt::format("unit \"{}\" is out of range", trim(text.substr(pos)));
    return result;
  }
  result.value = factor;
  result.dimension = dimension;
  result.has_unit = true;
  return result;
}

}  // namespace

ParsedQuantity parse_quantity(std::string_view text) {
  ParsedQuantity result;
  const std::string_view s = trim(text);
  if (s.empty()) {
    result.error = "empty quantity: expected a number, optionally followed by a unit";
    return result;
  }
  std::size_t pos = 0;
  bool negative = false;
  if (s[pos] == '+' || s[pos] == '-') {
    negative = s[pos] == '-';
    ++pos;
  }
  const auto is_digit = [&](std::size_t i) {
    return i < s.size() && std::isdigit(static_cast<unsigned char>(s[i]));
  };
  if (!is_digit(pos) && !(pos < s.size() && s[pos] == '.' && is_digit(pos + 1))) {
    result.error = fmt::format("\"{}\" does not start with a number", s);
    return result;
  }
  double magnitude = 0.0;
  const auto [end, ec] =
      std::from_chars(s.data() + pos, s.data() + s.size(), magnitude, std::chars_format::general);
  const std::size_t number_end = static_cast<std::size_t>(end - s.data());
  if (ec != std::errc() || !std::isfinite(magnitude)) {
    result.error = fmt::format("number \"{}\" is out of range", s.substr(0, number_end));
    return result;
  }
  const double number = negative ? -magnitude : magnitude;
  std::size_t unit_start = number_end;
  while (unit_start < s.size() && (s[unit_start] == ' ' || s[unit_start] == '\t')) ++unit_start;
  if (unit_start == s.size()) {
    result.value = number;
    return result;
  }
  if (const std::string_view u = s.substr(unit_start); u == "degC" || u == "\xC2\xB0C") {
    result.value = number + celsius_zero;
    result.dimension = dimensions::temperature;
    result.has_unit = true;
    return result;
  }
  ParsedQuantity unit = parse_unit_from(s, unit_start);
  if (!unit.ok()) {
    result.error = unit.error;
    return result;
  }
  result.value = number * unit.value;
  result.dimension = unit.dimension;
  result.has_unit = true;
  if (!std::isfinite(result.value)) {
    result.error = fmt::format("\"{}\" is out of range", s);
  }
  return result;
}

ParsedQuantity parse_unit(std::string_view text) {
  const std::string_view s = trim(text);
  if (s.empty()) {
    ParsedQuantity result;
    result.error = "empty unit";
    return result;
  }
  return parse_unit_from(s, 0);
}

namespace {

struct NamedDimension {
  Dimension dimension;
  std::string_view unit;
  std::string_view name;
};

constexpr std::array<NamedDimension, 20> named_dimensions{{
    {dimensions::dimensionless, "", "dimensionless"},
    {dimensions::length, "m", "length (m)"},
    {dimensions::mass, "kg", "mass (kg)"},
    {dimensions::time, "s", "time (s)"},
    {dimensions::angle, "rad", "angle (rad, deg)"},
    {dimensions::area, "m2", "area (m2)"},
    {dimensions::volume, "m3", "volume (m3)"},
    {dimensions::force, "N", "force (N)"},
    {dimensions::energy, "J", "energy (J)"},
    {dimensions::pressure, "Pa", "pressure (Pa)"},
    {dimensions::stiffness_per_area, "Pa/m", "stiffness per area (Pa/m)"},
    {dimensions::stiffness, "N/m", "stiffness (N/m)"},
    {dimensions::density, "kg/m3", "density (kg/m3)"},
    {dimensions::rate, "1/s", "rate (1/s)"},
    {dimensions::velocity, "m/s", "velocity (m/s)"},
    {dimensions::acceleration, "m/s2", "acceleration (m/s2)"},
    {dimensions::pressure_rate, "Pa/s", "pressure rate (Pa/s)"},
    {dimensions::temperature, "K", "temperature (K, degC)"},
    {dimensions::molar_energy, "J/mol", "molar energy (J/mol)"},
    {dimensions::molar_volume, "m3/mol", "molar volume (m3/mol)"},
}};

}  // namespace

std::string si_unit(Dimension dimension) {
  for (const auto& named : named_dimensions) {
    if (named.dimension == dimension) return std::string(named.unit);
  }
  std::string unit;
  const auto append = [&](std::string_view symbol, int exponent) {
    if (exponent == 0) return;
    if (!unit.empty()) unit += '*';
    unit += symbol;
    if (exponent != 1) unit += '^' + std::to_string(exponent);
  };
  append("kg", dimension.mass);
  append("m", dimension.length);
  append("s", dimension.time);
  append("rad", dimension.angle);
  append("K", dimension.temperature);
  append("mol", dimension.amount);
  return unit;
}

std::string dimension_name(Dimension dimension) {
  for (const auto& named : named_dimensions) {
    if (named.dimension == dimension) return std::string(named.name);
  }
  return si_unit(dimension);
}

}  // namespace gbm::io
