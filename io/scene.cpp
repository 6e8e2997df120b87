#include "io/scene.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <limits>
#include <numbers>
#include <optional>
#include <sstream>
#include <string_view>
#include <system_error>
#include <unordered_map>
#include <utility>
#include <vector>

#include <fmt/format.h>
#include <toml++/toml.h>
#include <Eigen/Geometry>

#include "engine/core/diagnostics.hpp"
#include "io/units.hpp"

namespace gbm::io {
namespace {

namespace fs = std::filesystem;

constexpr double infinity = std::numeric_limits<double>::infinity();
constexpr double degree = std::numbers::pi / 180.0;

/// Largest specimen dimension accepted (m).
constexpr double max_specimen_length = 10.0;

/// An interval of accepted values, in SI.
struct Bounds {
  double lower = -infinity;
  bool lower_inclusive = true;
  double upper = infinity;
  bool upper_inclusive = true;

  bool contains(double v) const {
    const bool above = lower_inclusive ? v >= lower : v > lower;
    const bool below = upper_inclusive ? v <= upper : v < upper;
    return above && below;
  }
};

/// What a quantity key accepts: its dimension, interval and the interval in words.
struct QuantityRule {
  Dimension dimension;
  Bounds bounds;
  std::string range;
};

/// A platen strain rate (fixed, or the adaptive rate's ceiling): per unit time, which is per
/// cycle in quasi-static mode.
const QuantityRule loading_rate{
    dimensions::rate,
    {.lower = 0.0, .lower_inclusive = false, .upper = 1e-2, .upper_inclusive = false},
    "> 0 and < 0.01 1/s (per cycle in quasi-static mode)"};

/// An integer key's interval.
struct IntegerRule {
  std::int64_t lower;
  std::int64_t upper;
  std::string range;
};

std::string join(std::initializer_list<std::string_view> items) {
  std::string s;
  for (const auto item : items) {
    if (!s.empty()) s += ", ";
    s += item;
  }
  return s;
}

std::string quoted_list(std::initializer_list<std::string_view> items) {
  std::string s;
  for (const auto item : items) {
    if (!s.empty()) s += ", ";
    s += '"';
    s += item;
    s += '"';
  }
  return s;
}

std::string_view type_name(const toml::node& node) {
  switch (node.type()) {
    case toml::node_type::string:
      return "a string";
    case toml::node_type::integer:
      return "an integer";
    case toml::node_type::floating_point:
      return "a floating-point number";
    case toml::node_type::boolean:
      return "a boolean";
    case toml::node_type::table:
      return "a table";
    case toml::node_type::array:
      return "an array";
    case toml::node_type::date:
      return "a date";
    case toml::node_type::time:
      return "a time";
    case toml::node_type::date_time:
      return "a date-time";
    default:
      return "nothing";
  }
}

/// Most parts a dotted key or a table header may have. toml++ builds one nested table per part,
/// recursively, so a key of 1e5 parts overflows the stack; no scene needs more than four.
constexpr int max_key_parts = 64;

/// The first dotted key or table header in `text` with more than max_key_parts parts: its line
/// (1-based) and its number of parts, or {0, 0}. A key is a run of bare-key characters, quoted
/// parts, spaces and dots that ends at "=" (a key) or "]" (a header); strings and comments are
/// skipped, so dots inside them do not count.
std::pair<int, int> overlong_key(std::string_view text) {
  int line = 1, dots = 0;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '"' || c == '\'') {
      const bool triple = text.substr(i, 3) == std::string(3, c);
      const std::size_t open = triple ? 3 : 1;
      std::size_t j = i + open;
      for (; j < text.size(); ++j) {
        if (text[j] == '\n') {
          ++line;
          if (!triple) break;  // an unterminated string: toml++ reports it
        }
        if (c == '"' && text[j] == '\\') {
          if (j + 1 < text.size() && text[j + 1] == '\n') ++line;
          ++j;
          continue;
        }
        if (text[j] == c && (!triple || text.substr(j, 3) == std::string(3, c))) break;
      }
      i = std::min(text.size(), j + (triple ? 2 : 0));
      if (i < text.size() && text[i] == '\n') dots = 0;
      continue;  // a quoted key part continues the run
    }
    const auto u = static_cast<unsigned char>(c);
    if (std::isalnum(u) || c == '_' || c == '-' || c == ' ' || c == '\t') continue;
    if (c == '.') {
      ++dots;
      continue;
    }
    if ((c == '=' || c == ']') && dots + 1 > max_key_parts) return {line, dots + 1};
    if (c == '#') {
      while (i + 1 < text.size() && text[i + 1] != '\n') ++i;
    }
    if (c == '\n') ++line;
    dots = 0;
  }
  return {0, 0};
}

/// A typical way to write a quantity of a dimension, for messages.
std::string example_of(Dimension dimension) {
  if (dimension == dimensions::length) return "\"50 mm\"";
  if (dimension == dimensions::pressure) return "\"7.6 MPa\"";
  if (dimension == dimensions::stiffness_per_area) return "\"40 GPa/mm\"";
  if (dimension == dimensions::density) return "\"2188 kg/m3\"";
  if (dimension == dimensions::angle) return "\"27 deg\"";
  if (dimension == dimensions::time) return "\"1e4 s\"";
  return "\"1 " + si_unit(dimension) + "\"";
}

/// A value in SI with its SI unit; angles also in degrees.
std::string display(double value, Dimension dimension) {
  const std::string unit = si_unit(dimension);
  std::string s = unit.empty() ? fmt::format("{:g}", value) : fmt::format("{:g} {}", value, unit);
  if (dimension == dimensions::angle) s += fmt::format(" ({:g} deg)", value / degree);
  return s;
}

std::string child_path(std::string_view parent, std::string_view key) {
  if (parent.empty()) return std::string(key);
  return std::string(parent) + "." + std::string(key);
}

std::string element_path(std::string_view parent, std::size_t index) {
  return fmt::format("{}[{}]", parent, index);
}

/// Reads one scene: collects every problem as a Diagnostic, throws them together at the end.
class SceneReader {
 public:
  SceneReader(std::string_view text, std::string source, fs::path base_dir)
      : text_(text), source_(std::move(source)), base_dir_(std::move(base_dir)) {
    line_starts_.push_back(0);
    for (std::size_t i = 0; i < text_.size(); ++i) {
      if (text_[i] == '\n') line_starts_.push_back(i + 1);
    }
  }

  Scene read() {
    Scene scene;
    scene.source = source_;
    scene.text = std::string(text_);

    if (const auto [line, parts] = overlong_key(text_); line > 0) {
      Diagnostic d;
      d.file = source_;
      d.line = line;
      d.message = fmt::format("a dotted key or table header of {} parts; at most {} are accepted",
                              parts, max_key_parts);
      throw InputError(std::move(d));
    }
    toml::table root;
    try {
      root = toml::parse(text_, std::string_view(source_));
    } catch (const toml::parse_error& error) {
      Diagnostic d;
      d.file = source_;
      d.line = static_cast<int>(error.source().begin.line);
      d.column = static_cast<int>(error.source().begin.column);
      d.message = "TOML syntax error: " + std::string(error.description());
      throw InputError(std::move(d));
    }

    check_keys(root, "",
               {"scene", "specimen", "grains", "zoning", "material", "solver", "protocol"});
    if (const toml::table* t = section(root, "", "scene")) read_scene(*t, scene);
    if (const toml::table* t = section(root, "", "specimen")) read_specimen(*t, scene);
    if (const toml::table* t = section(root, "", "grains")) read_grains(*t, scene);
    if (const toml::table* t = section(root, "", "zoning")) read_zoning(*t, scene);
    if (const toml::table* t = section(root, "", "material")) read_material(*t, scene);
    if (const toml::table* t = section(root, "", "solver")) read_solver(*t, scene);
    if (const toml::table* t = section(root, "", "protocol")) read_protocol(*t, scene);
    check_combinations(root, scene);

    if (!problems_.empty()) {
      std::stable_sort(
          problems_.begin(), problems_.end(), [](const Diagnostic& a, const Diagnostic& b) {
            const auto key = [](const Diagnostic& d) {
              return std::pair(d.line > 0 ? d.line : std::numeric_limits<int>::max(), d.column);
            };
            return key(a) < key(b);
          });
      throw InputError(std::move(problems_));
    }
    return scene;
  }

 private:
  // ---- reporting ---------------------------------------------------------------------------

  struct Report {
    const toml::source_region* where = nullptr;
    std::string key;
    std::string value;
    std::string unit;
    std::string range;
    std::string message;
  };

  void report(Report r) {
    Diagnostic d;
    d.file = source_;
    if (r.where != nullptr) {
      d.line = static_cast<int>(r.where->begin.line);
      d.column = static_cast<int>(r.where->begin.column);
    }
    d.key = std::move(r.key);
    d.value = std::move(r.value);
    d.unit = std::move(r.unit);
    d.range = std::move(r.range);
    d.message = std::move(r.message);
    problems_.push_back(std::move(d));
  }

  /// Byte offset in the text of a toml++ position (1-based line, 1-based column in characters).
  /// The byte offsets of a line's characters, made once per line that a diagnostic names (so
  /// that 1e5 diagnostics on one long line cost one pass over it, not one each).
  const std::vector<std::size_t>& character_offsets(std::uint32_t line) const {
    auto [it, fresh] = character_offsets_.try_emplace(line);
    if (fresh) {
      std::size_t i = line_starts_[line - 1];
      while (i < text_.size() && text_[i] != '\n') {
        it->second.push_back(i);
        ++i;
        while (i < text_.size() && (static_cast<unsigned char>(text_[i]) & 0xC0) == 0x80) ++i;
      }
      it->second.push_back(i);  // the line's end
    }
    return it->second;
  }

  std::size_t offset_of(const toml::source_position& p) const {
    if (p.line == 0 || p.line > line_starts_.size()) return text_.size();
    const std::vector<std::size_t>& at = character_offsets(p.line);
    const std::size_t column = std::max<std::size_t>(p.column, 1);
    return at[std::min(column - 1, at.size() - 1)];
  }

  /// The value as written in the text, comments dropped and whitespace collapsed.
  std::string written(const toml::node& node) const {
    if (node.is_table()) return "";
    const toml::source_region& r = node.source();
    if (r.begin.line == 0) return formatted(node);
    const std::size_t begin = offset_of(r.begin);
    const std::size_t end = std::max(begin, offset_of(r.end));
    std::string s;
    char quote = 0;
    bool comment = false;
    bool space = false;
    for (std::size_t i = begin; i < end; ++i) {
      const char c = text_[i];
      if (comment) {
        if (c == '\n') comment = false;
        continue;
      }
      if (quote == 0 && c == '#') {
        comment = true;
        continue;
      }
      if (quote == 0 && (c == ' ' || c == '\t' || c == '\r' || c == '\n')) {
        space = true;
        continue;
      }
      if (space && !s.empty() && s.back() != '[' && c != ']' && c != ',') s += ' ';
      space = false;
      if (quote == 0 && (c == '"' || c == '\'')) {
        quote = c;
      } else if (quote != 0 && c == quote && !(quote == '"' && i > begin && text_[i - 1] == '\\')) {
        quote = 0;
      }
      s += c;
    }
    if (s.empty()) return formatted(node);
    constexpr std::size_t max_length = 100;
    if (s.size() > max_length) s = s.substr(0, max_length - 3) + "...";
    return s;
  }

  static std::string formatted(const toml::node& node) {
    if (const auto* s = node.as_string()) return "\"" + s->get() + "\"";
    if (const auto* i = node.as_integer()) return std::to_string(i->get());
    if (const auto* f = node.as_floating_point()) return fmt::format("{:g}", f->get());
    if (const auto* b = node.as_boolean()) return b->get() ? "true" : "false";
    return std::string(type_name(node));
  }

  // ---- structure ---------------------------------------------------------------------------

  /// Reports every key of `table` that is not in `accepted`.
  void check_keys(const toml::table& table, std::string_view path,
                  std::initializer_list<std::string_view> accepted) {
    for (auto&& [key, node] : table) {
      const std::string_view name = key.str();
      if (std::find(accepted.begin(), accepted.end(), name) != accepted.end()) continue;
      const std::string full = child_path(path, name);
      std::string message;
      if (path.empty()) {
        message =
            node.is_table()
                ? fmt::format("unknown section [{}]; accepted sections: {}", full, join(accepted))
                : fmt::format("unknown key \"{}\" at the top level; accepted sections: {}", full,
                              join(accepted));
      } else {
        message = node.is_table() ? fmt::format("unknown section [{}]; accepted keys of [{}]: {}",
                                                full, path, join(accepted))
                                  : fmt::format("unknown key \"{}\" in [{}]; accepted keys: {}",
                                                name, path, join(accepted));
      }
      const toml::source_region& where = key.source().begin.line > 0 ? key.source() : node.source();
      report({&where, full, written(node), "", "", std::move(message)});
    }
  }

  /// The sub-table `key` of `parent`, or nullptr when absent or not a table (then reported).
  const toml::table* section(const toml::table& parent, std::string_view path,
                             std::string_view key) {
    const toml::node* node = parent.get(key);
    if (node == nullptr) return nullptr;
    if (const toml::table* t = node->as_table()) return t;
    report({&node->source(), child_path(path, key), written(*node), "", "",
            fmt::format("expected a table [{}], got {}", child_path(path, key), type_name(*node))});
    return nullptr;
  }

  // ---- values ------------------------------------------------------------------------------

  /// Converts a number or a quantity string to SI. Plain numbers (and strings without a unit) are
  /// multiplied by `number_scale`. Returns false (and reports) on any problem.
  bool to_quantity(const toml::node& node, const std::string& path, const QuantityRule& rule,
                   double& out, double number_scale = 1.0) {
    const std::string unit = rule.dimension == dimensions::dimensionless
                                 ? std::string()
                                 : dimension_name(rule.dimension);
    const auto fail = [&](std::string message) {
      report({&node.source(), path, written(node), unit, rule.range, std::move(message)});
      return false;
    };
    double value = 0.0;
    if (const auto* i = node.as_integer()) {
      value = static_cast<double>(i->get()) * number_scale;
    } else if (const auto* f = node.as_floating_point()) {
      if (!std::isfinite(f->get())) return fail("expected a finite number");
      value = f->get() * number_scale;
    } else if (const auto* s = node.as_string()) {
      const ParsedQuantity q = parse_quantity(s->get());
      if (!q.ok()) return fail("cannot read the quantity: " + q.error);
      if (!q.has_unit) {
        value = q.value * number_scale;
      } else if (q.dimension != rule.dimension) {
        // A unit that cancels ("10 mm/m", "0.01 1", "13 GPa/Pa") is no length, modulus or angle.
        return fail(fmt::format("wrong dimension: \"{}\" is {}, expected {}", s->get(),
                                dimension_name(q.dimension), dimension_name(rule.dimension)));
      } else {
        value = q.value;
      }
    } else if (rule.dimension == dimensions::dimensionless) {
      return fail(fmt::format("expected a number, got {}", type_name(node)));
    } else {
      return fail(
          fmt::format("expected {}: a number in {} or a string with a unit such as {}; "
                      "got {}",
                      dimension_name(rule.dimension), si_unit(rule.dimension),
                      example_of(rule.dimension), type_name(node)));
    }
    if (!std::isfinite(value)) return fail("the value is out of range");
    if (!rule.bounds.contains(value)) {
      return fail(fmt::format("value {} is out of range", display(value, rule.dimension)));
    }
    out = value;
    return true;
  }

  bool read_quantity(const toml::table& table, std::string_view path, std::string_view key,
                     const QuantityRule& rule, double& out) {
    const toml::node* node = table.get(key);
    if (node == nullptr) return false;
    return to_quantity(*node, child_path(path, key), rule, out);
  }

  bool read_integer(const toml::table& table, std::string_view path, std::string_view key,
                    const IntegerRule& rule, std::int64_t& out) {
    const toml::node* node = table.get(key);
    if (node == nullptr) return false;
    const std::string full = child_path(path, key);
    const auto* i = node->as_integer();
    if (i == nullptr) {
      std::string message = fmt::format("expected a TOML integer, got {}", type_name(*node));
      if (const auto* f = node->as_floating_point();
          f != nullptr && std::isfinite(f->get()) && std::floor(f->get()) == f->get()) {
        message += fmt::format(" (write {:.0f} without a decimal point)", f->get());
      }
      report({&node->source(), full, written(*node), "", rule.range, std::move(message)});
      return false;
    }
    if (i->get() < rule.lower || i->get() > rule.upper) {
      report({&node->source(), full, written(*node), "", rule.range,
              fmt::format("value {} is out of range", i->get())});
      return false;
    }
    out = i->get();
    return true;
  }

  bool read_string(const toml::table& table, std::string_view path, std::string_view key,
                   std::string& out) {
    const toml::node* node = table.get(key);
    if (node == nullptr) return false;
    if (const auto* s = node->as_string()) {
      out = s->get();
      return true;
    }
    report({&node->source(), child_path(path, key), written(*node), "", "",
            fmt::format("expected a string, got {}", type_name(*node))});
    return false;
  }

  bool read_boolean(const toml::table& table, std::string_view path, std::string_view key,
                    bool& out) {
    const toml::node* node = table.get(key);
    if (node == nullptr) return false;
    if (const auto* b = node->as_boolean()) {
      out = b->get();
      return true;
    }
    report({&node->source(), child_path(path, key), written(*node), "", "true or false",
            fmt::format("expected a boolean (true or false), got {}", type_name(*node))});
    return false;
  }

  /// Reads a string that must be one of `choices`; returns its index.
  std::optional<std::size_t> read_choice(const toml::table& table, std::string_view path,
                                         std::string_view key,
                                         std::initializer_list<std::string_view> choices) {
    std::string value;
    if (!read_string(table, path, key, value)) return std::nullopt;
    const auto it = std::find(choices.begin(), choices.end(), value);
    if (it != choices.end()) return static_cast<std::size_t>(it - choices.begin());
    const toml::node* node = table.get(key);
    report(
        {&node->source(), child_path(path, key), written(*node), "",
         "one of " + quoted_list(choices),
         fmt::format("unknown {} \"{}\"; expected one of {}", key, value, quoted_list(choices))});
    return std::nullopt;
  }

  /// A length scale: a number (m), a quantity string ("1 mm") or a unit ("mm"); must be > 0.
  bool read_length_scale(const toml::table& table, std::string_view path, std::string_view key,
                         double& out) {
    const toml::node* node = table.get(key);
    if (node == nullptr) return false;
    const QuantityRule rule{dimensions::length, {.lower = 0.0, .lower_inclusive = false}, "> 0"};
    if (const auto* s = node->as_string()) {
      const ParsedQuantity q = parse_unit(s->get());
      if (q.ok()) {
        if (q.dimension != dimensions::length) {
          report({&node->source(), child_path(path, key), written(*node),
                  dimension_name(dimensions::length), rule.range,
                  fmt::format("wrong dimension: \"{}\" is {}, expected a length unit such as "
                              "\"mm\"",
                              s->get(), dimension_name(q.dimension))});
          return false;
        }
        out = q.value;
        return true;
      }
    }
    return to_quantity(*node, child_path(path, key), rule, out);
  }

  // ---- sections ----------------------------------------------------------------------------

  void read_scene(const toml::table& t, Scene& scene) {
    check_keys(t, "scene", {"name"});
    std::string name;
    if (read_string(t, "scene", "name", name)) {
      if (name.empty()) {
        report({&t.get("name")->source(), "scene.name", written(*t.get("name")), "",
                "a non-empty string", "the scene name must not be empty"});
      } else {
        scene.name = std::move(name);
      }
    }
  }

  static QuantityRule specimen_length_rule() {
    return {dimensions::length,
            {.lower = 0.0, .lower_inclusive = false, .upper = max_specimen_length},
            "> 0 and <= 10 m"};
  }

  void read_specimen(const toml::table& t, Scene& scene) {
    constexpr std::string_view path = "specimen";
    check_keys(t, path, {"shape", "diameter", "height", "facets", "size", "polyhedron"});
    geometry::DomainSpec& domain = scene.specimen.domain;
    if (const auto shape = read_choice(t, path, "shape", {"cylinder", "box", "polyhedra"})) {
      constexpr std::array kinds{geometry::DomainKind::cylinder, geometry::DomainKind::box,
                                 geometry::DomainKind::polyhedra};
      domain.kind = kinds[*shape];
    }
    read_quantity(t, path, "diameter", specimen_length_rule(), domain.diameter);
    read_quantity(t, path, "height", specimen_length_rule(), domain.height);
    std::int64_t facets = 0;
    if (read_integer(t, path, "facets", {3, 4096, ">= 3 and <= 4096"}, facets)) {
      domain.facets = static_cast<int>(facets);
    }
    if (const toml::node* size = t.get("size")) read_box_size(*size, domain);
    if (const toml::node* list = t.get("polyhedron")) read_polyhedra(*list, domain);
  }

  void read_box_size(const toml::node& node, geometry::DomainSpec& domain) {
    const std::string path = "specimen.size";
    const toml::array* array = node.as_array();
    if (array == nullptr || array->size() != 3) {
      report({&node.source(), path, written(node), dimension_name(dimensions::length),
              "3 lengths, each > 0 and <= 10 m",
              array == nullptr
                  ? fmt::format("expected an array of 3 lengths [x, y, z], got {}", type_name(node))
                  : fmt::format("expected 3 lengths [x, y, z], got {}", array->size())});
      return;
    }
    Eigen::Vector3d size = domain.box_size;
    bool ok = true;
    for (std::size_t i = 0; i < 3; ++i) {
      ok = to_quantity((*array)[i], element_path(path, i), specimen_length_rule(), size[i]) && ok;
    }
    if (ok) domain.box_size = size;
  }

  void read_polyhedra(const toml::node& node, geometry::DomainSpec& domain) {
    const std::string path = "specimen.polyhedron";
    const toml::array* array = node.as_array();
    if (array == nullptr || !array->is_array_of_tables()) {
      report({&node.source(), path, written(node), "", "",
              fmt::format("expected an array of tables, one [[specimen.polyhedron]] per grain; "
                          "got {}",
                          type_name(node))});
      return;
    }
    for (std::size_t i = 0; i < array->size(); ++i) {
      const toml::table& t = *(*array)[i].as_table();
      geometry::ConvexPolyhedronSpec polyhedron;
      if (read_polyhedron(t, element_path(path, i), polyhedron)) {
        domain.polyhedra.push_back(std::move(polyhedron));
      }
    }
  }

  bool read_polyhedron(const toml::table& t, const std::string& path,
                       geometry::ConvexPolyhedronSpec& polyhedron) {
    check_keys(t, path, {"unit", "vertices"});
    double scale = 1.0;
    if (t.contains("unit") && !read_length_scale(t, path, "unit", scale)) return false;
    const std::string vertices_path = child_path(path, "vertices");
    const toml::node* node = t.get("vertices");
    const std::string range = ">= 4 points [x, y, z], each coordinate >= -10 m and <= 10 m";
    const std::string unit = dimension_name(dimensions::length);
    if (node == nullptr) {
      report({&t.source(), vertices_path, "", unit, range,
              "a polyhedron needs vertices, at least 4 points of 3 coordinates"});
      return false;
    }
    const toml::array* points = node->as_array();
    if (points == nullptr || points->size() < 4) {
      report({&node->source(), vertices_path, written(*node), unit, range,
              points == nullptr
                  ? fmt::format("expected an array of points [[x, y, z], ...], got {}",
                                type_name(*node))
                  : fmt::format("expected at least 4 points, got {}", points->size())});
      return false;
    }
    const QuantityRule coordinate{dimensions::length,
                                  {.lower = -max_specimen_length, .upper = max_specimen_length},
                                  ">= -10 m and <= 10 m"};
    bool ok = true;
    for (std::size_t i = 0; i < points->size(); ++i) {
      const toml::node& point_node = (*points)[i];
      const std::string point_path = element_path(vertices_path, i);
      const toml::array* point = point_node.as_array();
      if (point == nullptr || point->size() != 3) {
        report({&point_node.source(), point_path, written(point_node), unit, range,
                point == nullptr
                    ? fmt::format("expected a point [x, y, z], got {}", type_name(point_node))
                    : fmt::format("expected 3 coordinates, got {}", point->size())});
        ok = false;
        continue;
      }
      Eigen::Vector3d p;
      for (std::size_t k = 0; k < 3; ++k) {
        ok = to_quantity((*point)[k], element_path(point_path, k), coordinate, p[k], scale) && ok;
      }
      polyhedron.vertices.push_back(p);
    }
    if (!ok) return false;
    if (const auto problem = degeneracy(polyhedron.vertices)) {
      report({&node->source(), vertices_path, written(*node), unit, range, *problem});
      return false;
    }
    return true;
  }

  /// Why the convex hull of `points` has no volume, or nullopt when it has.
  static std::optional<std::string> degeneracy(const std::vector<Eigen::Vector3d>& points) {
    constexpr double tolerance = 1e-9;
    const Eigen::Vector3d& p0 = points.front();
    std::size_t i1 = 0;
    for (std::size_t i = 1; i < points.size(); ++i) {
      if ((points[i] - p0).squaredNorm() > (points[i1] - p0).squaredNorm()) i1 = i;
    }
    const double extent = (points[i1] - p0).norm();
    if (extent == 0.0) return "all vertices coincide: the convex hull has no volume";
    const Eigen::Vector3d axis = (points[i1] - p0) / extent;
    Eigen::Vector3d normal = Eigen::Vector3d::Zero();
    for (const auto& p : points) {
      const Eigen::Vector3d n = axis.cross(p - p0);
      if (n.norm() > normal.norm()) normal = n;
    }
    if (normal.norm() <= tolerance * extent) {
      return "the vertices are collinear: the convex hull has no volume";
    }
    normal.normalize();
    double height = 0.0;
    for (const auto& p : points) height = std::max(height, std::abs(normal.dot(p - p0)));
    if (height <= tolerance * extent) {
      return "the vertices are coplanar: the convex hull has no volume";
    }
    return std::nullopt;
  }

  void read_grains(const toml::table& t, Scene& scene) {
    constexpr std::string_view path = "grains";
    check_keys(
        t, path,
        {"count", "seed", "method", "regularisation", "tess_file", "tess_unit", "morphology"});
    geometry::GrainSpec& grains = scene.specimen.grains;
    std::int64_t value = 0;
    if (read_integer(t, path, "count", {1, 2'000'000, ">= 1 and <= 2000000"}, value)) {
      grains.count = static_cast<int>(value);
    }
    if (read_integer(t, path, "seed", {0, std::numeric_limits<std::int64_t>::max(), ">= 0"},
                     value)) {
      grains.seed = static_cast<std::uint64_t>(value);
    }
    if (const auto method = read_choice(t, path, "method", {"laguerre", "poisson"})) {
      constexpr std::array methods{geometry::SeedMethod::laguerre, geometry::SeedMethod::poisson};
      grains.method = methods[*method];
    }
    read_quantity(t, path, "regularisation",
                  {dimensions::dimensionless, {.lower = 0.0, .upper = 0.5}, ">= 0 and <= 0.5"},
                  grains.regularisation);
    read_tess_file(t, grains);
    read_length_scale(t, path, "tess_unit", grains.tess_length_scale);
    if (const toml::table* m = section(t, path, "morphology")) read_morphology(*m, grains);
  }

  void read_tess_file(const toml::table& t, geometry::GrainSpec& grains) {
    std::string file;
    if (!read_string(t, "grains", "tess_file", file) || file.empty()) return;
    const toml::node* node = t.get("tess_file");
    std::error_code ec;
    fs::path resolved = fs::path(file);
    if (resolved.is_relative()) resolved = base_dir_ / resolved;
    const fs::path absolute = fs::absolute(resolved, ec);
    if (!ec) resolved = absolute;
    resolved = resolved.lexically_normal();
    const auto fail = [&](std::string message) {
      report({&node->source(), "grains.tess_file", written(*node), "",
              "a readable Neper .tess file; relative paths start from the scene file's folder",
              std::move(message)});
    };
    if (!fs::exists(resolved, ec)) {
      fail(fmt::format("file not found: {}", resolved.string()));
      return;
    }
    if (!fs::is_regular_file(resolved, ec)) {
      fail(fmt::format("not a regular file: {}", resolved.string()));
      return;
    }
    std::ifstream in(resolved, std::ios::binary);
    if (!in) {
      fail(fmt::format("cannot read file: {}", resolved.string()));
      return;
    }
    grains.tess_file = resolved.string();
  }

  void read_morphology(const toml::table& t, geometry::GrainSpec& grains) {
    constexpr std::string_view path = "grains.morphology";
    check_keys(t, path, {"diameq_sd", "roundness_mean", "roundness_sd", "iterations"});
    geometry::MorphologySpec& m = grains.morphology;
    read_quantity(t, path, "diameq_sd",
                  {dimensions::dimensionless, {.lower = 0.0, .upper = 2.0}, ">= 0 and <= 2"},
                  m.diameq_sd);
    read_quantity(t, path, "roundness_mean",
                  {dimensions::dimensionless,
                   {.lower = 0.0, .lower_inclusive = false, .upper = 1.0, .upper_inclusive = false},
                   "> 0 and < 1"},
                  m.roundness_mean);
    read_quantity(t, path, "roundness_sd",
                  {dimensions::dimensionless, {.lower = 0.0, .upper = 0.5}, ">= 0 and <= 0.5"},
                  m.roundness_sd);
    std::int64_t iterations = 0;
    if (read_integer(t, path, "iterations", {0, 10000, ">= 0 and <= 10000"}, iterations)) {
      m.iterations = static_cast<int>(iterations);
    }
  }

  void read_zoning(const toml::table& t, Scene& scene) {
    constexpr std::string_view path = "zoning";
    check_keys(t, path, {"mode", "max_edge"});
    geometry::ZoningSpec& zoning = scene.specimen.zoning;
    if (const auto mode = read_choice(t, path, "mode", {"fan", "refined"})) {
      constexpr std::array modes{geometry::ZoningMode::fan, geometry::ZoningMode::refined};
      zoning.mode = modes[*mode];
    }
    max_edge_ok_ = read_quantity(t, path, "max_edge",
                                 {dimensions::length,
                                  {.lower = 0.0, .lower_inclusive = false},
                                  "> 0 and <= the mean equivalent grain diameter"},
                                 zoning.max_edge);
  }

  void read_material(const toml::table& t, Scene& scene) {
    check_keys(t, "material", {"grain", "contact"});
    if (const toml::table* g = section(t, "material", "grain")) {
      constexpr std::string_view path = "material.grain";
      check_keys(*g, path, {"young", "poisson", "density"});
      model::GrainMaterial& grain = scene.material.grain;
      read_quantity(*g, path, "young",
                    {dimensions::pressure,
                     {.lower = 0.0, .lower_inclusive = false, .upper = 1e13},
                     "> 0 and <= 1e13 Pa"},
                    grain.young);
      read_quantity(
          *g, path, "poisson",
          {dimensions::dimensionless,
           {.lower = -1.0, .lower_inclusive = false, .upper = 0.5, .upper_inclusive = false},
           "> -1 and < 0.5"},
          grain.poisson);
      read_quantity(*g, path, "density",
                    {dimensions::density,
                     {.lower = 0.0, .lower_inclusive = false, .upper = 1e5},
                     "> 0 and <= 1e5 kg/m3"},
                    grain.density);
    }
    if (const toml::table* c = section(t, "material", "contact")) {
      constexpr std::string_view path = "material.contact";
      check_keys(*c, path,
                 {"normal_stiffness", "shear_stiffness", "tensile_strength", "cohesion", "friction",
                  "residual_friction", "strength_scatter", "strength_seed"});
      model::ContactMaterial& contact = scene.material.contact;
      const QuantityRule stiffness{
          dimensions::stiffness_per_area, {.lower = 0.0, .lower_inclusive = false}, "> 0"};
      const QuantityRule strength{dimensions::pressure, {.lower = 0.0}, ">= 0"};
      read_quantity(*c, path, "normal_stiffness", stiffness, contact.normal_stiffness);
      read_quantity(*c, path, "shear_stiffness", stiffness, contact.shear_stiffness);
      read_quantity(*c, path, "tensile_strength", strength, contact.tensile_strength);
      read_quantity(*c, path, "cohesion", strength, contact.cohesion);
      const bool friction_given = c->contains("friction");
      const bool friction_ok =
          read_quantity(*c, path, "friction",
                        {dimensions::angle,
                         {.lower = 0.0, .upper = 90.0 * degree, .upper_inclusive = false},
                         ">= 0 and < 90 deg"},
                        contact.friction);
      friction_valid_ = friction_ok || !friction_given;
      const bool residual_given = c->contains("residual_friction");
      const bool residual_ok = read_quantity(
          *c, path, "residual_friction",
          {dimensions::angle, {.lower = 0.0}, ">= 0 and <= friction"}, contact.residual_friction);
      residual_valid_ = residual_ok || !residual_given;
      read_quantity(*c, path, "strength_scatter",
                    {dimensions::dimensionless, {.lower = 0.0, .upper = 1.0}, ">= 0 and <= 1"},
                    contact.strength_scatter);
      std::int64_t seed = 0;
      if (read_integer(*c, path, "strength_seed",
                       {0, std::numeric_limits<std::int64_t>::max(), ">= 0"}, seed)) {
        contact.strength_seed = static_cast<std::uint64_t>(seed);
      }
    }
  }

  void read_solver(const toml::table& t, Scene& scene) {
    constexpr std::string_view path = "solver";
    check_keys(t, path,
               {"mode", "damping", "safety", "mass_bound", "threads", "serial", "gravity",
                "runaway_fraction", "contact_search", "skin", "contact_gap"});
    solver::Settings& s = scene.solver;
    if (const auto mode = read_choice(t, path, "mode", {"quasi-static", "dynamic"})) {
      constexpr std::array modes{solver::Mode::quasi_static, solver::Mode::dynamic};
      s.mode = modes[*mode];
    }
    read_quantity(t, path, "damping",
                  {dimensions::dimensionless,
                   {.lower = 0.0, .upper = 1.0, .upper_inclusive = false},
                   ">= 0 and < 1"},
                  s.damping);
    read_quantity(t, path, "safety",
                  {dimensions::dimensionless,
                   {.lower = 0.0, .lower_inclusive = false, .upper = 1.0},
                   "> 0 and <= 1"},
                  s.safety);
    if (const auto bound = read_choice(t, path, "mass_bound", {"worst-case", "measured"})) {
      constexpr std::array bounds{solver::MassBound::worst_case, solver::MassBound::measured};
      s.mass_bound = bounds[*bound];
    }
    std::int64_t threads = 0;
    if (read_integer(t, path, "threads", {0, 1024, ">= 0 and <= 1024 (0 = all cores)"}, threads)) {
      s.threads = static_cast<int>(threads);
    }
    read_boolean(t, path, "serial", s.serial);
    if (const toml::node* node = t.get("gravity")) {
      const std::string full = child_path(path, "gravity");
      const toml::array* array = node->as_array();
      if (array == nullptr || array->size() != 3) {
        report({&node->source(), full, written(*node), "acceleration (m/s2)",
                "an array of 3 accelerations",
                "expected [gx, gy, gz], for example [0, 0, \"-9.81 m/s2\"]"});
      } else {
        const QuantityRule rule{dimensions::acceleration,
                                {.lower = -1e6, .upper = 1e6},
                                ">= -1e6 and <= 1e6 m/s2 per component"};
        for (std::size_t i = 0; i < 3; ++i) {
          double value = 0.0;
          if (to_quantity(*array->get(i), element_path(full, i), rule, value))
            s.gravity[static_cast<Eigen::Index>(i)] = value;
        }
      }
    }
    read_quantity(t, path, "runaway_fraction",
                  {dimensions::dimensionless,
                   {.lower = 0.0, .lower_inclusive = false, .upper = 10.0},
                   "> 0 and <= 10"},
                  s.runaway_fraction);
    read_boolean(t, path, "contact_search", s.contact_search);
    const bool skin_ok = read_quantity(t, path, "skin",
                                       {dimensions::length,
                                        {.lower = 0.0, .lower_inclusive = false, .upper = 1.0},
                                        "> 0 and <= 1 m"},
                                       s.skin);
    const bool gap_ok =
        read_quantity(t, path, "contact_gap",
                      {dimensions::length, {.lower = 0.0}, ">= 0 and <= 2 skin"}, s.contact_gap);
    const bool skin_valid = skin_ok || !t.contains("skin");
    if (gap_ok && skin_valid && s.contact_gap > 2.0 * s.skin) {
      const toml::node* node = t.get("contact_gap");
      report({&node->source(), child_path(path, "contact_gap"), written(*node), "length (m)",
              fmt::format(">= 0 and <= 2 skin = {}", display(2.0 * s.skin, dimensions::length)),
              "the detection gap must not exceed twice the skin distance"});
    }
  }

  void read_protocol(const toml::table& t, Scene& scene) {
    constexpr std::string_view path = "protocol";
    if (const auto kind = read_choice(t, path, "kind", {"ucs", "brazilian"})) {
      scene.protocol = *kind == 0 ? Scene::Protocol::ucs : Scene::Protocol::brazilian;
    }
    const bool ucs = scene.protocol == Scene::Protocol::ucs;
    if (ucs) {
      check_keys(t, path,
                 {"kind", "rate_control", "max_strain_rate", "min_strain_rate", "strain_rate",
                  "displacement_per_cycle", "ratio_target", "crack_target", "ratio_interval",
                  "platen_friction", "stop_fraction", "strain_limit", "record_interval",
                  "max_cycles", "snapshots", "gauge_end_offset", "post_peak", "relax_ratio",
                  "relax_cycles"});
    } else {
      check_keys(t, path,
                 {"kind", "rate_control", "max_strain_rate", "min_strain_rate", "strain_rate",
                  "displacement_per_cycle", "ratio_target", "crack_target", "ratio_interval",
                  "platen_friction", "stop_fraction", "strain_limit", "record_interval",
                  "max_cycles", "contact_half_angle"});
    }
    double strain_rate = 0, displacement = 0, stop = 0, limit = 0;
    bool friction = false;
    std::int64_t interval = 0, max_cycles = 0;
    const bool has_rate = read_quantity(t, path, "strain_rate", loading_rate, strain_rate);
    const bool has_displacement =
        read_quantity(t, path, "displacement_per_cycle",
                      {dimensions::length,
                       {.lower = 0.0, .lower_inclusive = false, .upper = 1e-3},
                       "> 0 and <= 1 mm"},
                      displacement);
    if (t.contains("strain_rate") && t.contains("displacement_per_cycle")) {
      const toml::node* node = t.get("displacement_per_cycle");
      report({&node->source(), child_path(path, "displacement_per_cycle"), written(*node), "", "",
              "give either strain_rate or displacement_per_cycle, not both"});
    }
    std::optional<bool> adaptive;
    if (const auto control = read_choice(t, path, "rate_control", {"fixed", "adaptive"}))
      adaptive = *control == 1;
    double max_rate = 0, min_rate = 0, ratio_target = 0;
    std::int64_t ratio_interval = 0;
    const bool has_max_rate = read_quantity(t, path, "max_strain_rate", loading_rate, max_rate);
    const bool has_min_rate = read_quantity(
        t, path, "min_strain_rate",
        {dimensions::rate,
         {.lower = 0.0, .lower_inclusive = false, .upper = 1e-2, .upper_inclusive = false},
         "> 0 and <= max_strain_rate (per cycle in quasi-static mode)"},
        min_rate);
    // A fixed rate or a displacement per cycle without rate_control means a fixed rate; with
    // rate_control = "adaptive" they are contradictions.
    if (!adaptive && (t.contains("strain_rate") || t.contains("displacement_per_cycle")))
      adaptive = false;
    if (adaptive && *adaptive) {
      for (const char* key : {"strain_rate", "displacement_per_cycle"}) {
        if (const toml::node* node = t.get(key)) {
          report({&node->source(), child_path(path, key), written(*node), "",
                  "absent with rate_control = \"adaptive\"",
                  fmt::format("{} sets a fixed rate; an adaptive rate takes max_strain_rate and "
                              "min_strain_rate (or set rate_control = \"fixed\")",
                              key)});
        }
      }
    }
    const bool has_target = read_quantity(
        t, path, "ratio_target",
        {dimensions::dimensionless,
         {.lower = 0.0, .lower_inclusive = false, .upper = 1.0, .upper_inclusive = false},
         "> 0 and < 1"},
        ratio_target);
    double crack_target = 0;
    const bool has_crack_target = read_quantity(
        t, path, "crack_target",
        {dimensions::rate,
         {.lower = 0.0, .lower_inclusive = false, .upper = 1.0, .upper_inclusive = false},
         "> 0 and < 1 (share of sub-contacts per cycle in quasi-static mode)"},
        crack_target);
    const bool has_ratio_interval = read_integer(
        t, path, "ratio_interval", {1, 1000000, ">= 1 and <= record_interval"}, ratio_interval);
    const bool has_friction = read_boolean(t, path, "platen_friction", friction);
    const bool has_stop = read_quantity(
        t, path, "stop_fraction",
        {dimensions::dimensionless,
         {.lower = 0.0, .lower_inclusive = false, .upper = 1.0, .upper_inclusive = false},
         "> 0 and < 1"},
        stop);
    const bool has_limit = read_quantity(
        t, path, "strain_limit",
        {dimensions::dimensionless,
         {.lower = 0.0, .lower_inclusive = false, .upper = 1.0, .upper_inclusive = false},
         "> 0 and < 1"},
        limit);
    const bool has_interval =
        read_integer(t, path, "record_interval", {1, 1000000, ">= 1 and <= 1000000"}, interval);
    const bool has_max =
        read_integer(t, path, "max_cycles", {1, 1000000000000, ">= 1 and <= 1e12"}, max_cycles);
    auto apply = [&](auto& spec) {
      if (has_rate) spec.strain_rate = strain_rate;
      if (has_displacement) spec.displacement_per_cycle = displacement;
      if (has_friction) spec.platen_friction = friction;
      if (has_stop) spec.stop_fraction = stop;
      if (has_limit) spec.strain_limit = limit;
      if (has_interval) spec.record_interval = static_cast<long>(interval);
      if (has_max) spec.max_cycles = static_cast<long>(max_cycles);
      if (adaptive) spec.adaptive.on = *adaptive;
      if (has_max_rate) spec.adaptive.max_strain_rate = max_rate;
      if (has_min_rate) spec.adaptive.min_strain_rate = min_rate;
      if (has_target) spec.adaptive.ratio_target = ratio_target;
      if (has_crack_target) spec.adaptive.crack_target = crack_target;
      if (has_ratio_interval) spec.adaptive.sample_interval = static_cast<long>(ratio_interval);
    };
    // Keys that bound each other: the adaptive floor and sample interval.
    auto check_adaptive = [&](const auto& spec) {
      if (const toml::node* node = t.get("min_strain_rate");
          node && has_min_rate && spec.adaptive.min_strain_rate > spec.adaptive.max_strain_rate) {
        report({&node->source(), child_path(path, "min_strain_rate"), written(*node), "rate (1/s)",
                "> 0 and <= max_strain_rate = " +
                    display(spec.adaptive.max_strain_rate, dimensions::rate),
                "the adaptive rate's floor must not exceed its ceiling, max_strain_rate"});
      }
      if (const toml::node* node = t.get("ratio_interval");
          node && has_ratio_interval && spec.adaptive.sample_interval > spec.record_interval) {
        report({&node->source(), child_path(path, "ratio_interval"), written(*node), "cycles",
                fmt::format(">= 1 and <= record_interval = {}", spec.record_interval),
                "the ratio must be sampled at least once per record"});
      }
    };
    if (ucs) {
      apply(scene.ucs);
      check_adaptive(scene.ucs);
      read_quantity(t, path, "gauge_end_offset",
                    {dimensions::length,
                     {.lower = 0.0, .lower_inclusive = false, .upper = 1.0},
                     "> 0 and <= 1 m"},
                    scene.ucs.gauges.end_offset);
      if (const auto post = read_choice(t, path, "post_peak", {"continue", "relax"}))
        scene.ucs.post_peak_relax = *post == 1;
      read_quantity(t, path, "relax_ratio",
                    {dimensions::dimensionless,
                     {.lower = 0.0, .lower_inclusive = false, .upper = 1.0,
                      .upper_inclusive = false},
                     "> 0 and < 1"},
                    scene.ucs.relax_ratio);
      std::int64_t relax_cycles = 0;
      if (read_integer(t, path, "relax_cycles", {1, 100'000'000, ">= 1 and <= 1e8"},
                       relax_cycles)) {
        scene.ucs.relax_cycles = static_cast<long>(relax_cycles);
      }
      if (const toml::node* node = t.get("snapshots")) {
        const std::string full = child_path(path, "snapshots");
        const toml::array* array = node->as_array();
        if (array == nullptr) {
          report({&node->source(), full, written(*node), "", "an array of fractions in (0, 1]",
                  "expected an array such as [0.5, 1.0]"});
        } else {
          std::vector<double> fractions;
          const QuantityRule rule{dimensions::dimensionless,
                                  {.lower = 0.0, .lower_inclusive = false, .upper = 1.0},
                                  "> 0 and <= 1 (fractions of the peak)"};
          bool ok = true;
          for (std::size_t i = 0; i < array->size(); ++i) {
            double f = 0;
            ok = to_quantity(*array->get(i), element_path(full, i), rule, f) && ok;
            fractions.push_back(f);
          }
          if (ok) scene.ucs.snapshot_fractions = fractions;
        }
      }
    } else {
      apply(scene.brazilian);
      check_adaptive(scene.brazilian);
      read_quantity(t, path, "contact_half_angle",
                    {dimensions::angle,
                     {.lower = 0.0, .lower_inclusive = false, .upper = 30.0 * degree},
                     "> 0 and <= 30 deg"},
                    scene.brazilian.contact_half_angle);
    }
  }

  // ---- checks across keys --------------------------------------------------------------------

  void check_combinations(const toml::table& root, const Scene& scene) {
    const geometry::SpecimenSpec& spec = scene.specimen;
    const toml::node_view<const toml::node> specimen = root["specimen"];
    const toml::node_view<const toml::node> grains = root["grains"];
    const toml::node_view<const toml::node> zoning = root["zoning"];
    const bool polyhedra = spec.domain.kind == geometry::DomainKind::polyhedra;

    // Explicit polyhedra.
    const toml::node* polyhedron_list = specimen["polyhedron"].node();
    if (polyhedra && polyhedron_list == nullptr) {
      const toml::node* shape = specimen["shape"].node();
      report({shape != nullptr ? &shape->source() : nullptr, "specimen.polyhedron", "", "",
              "at least 1 [[specimen.polyhedron]] table",
              "shape = \"polyhedra\" needs at least one [[specimen.polyhedron]] table"});
    }
    if (!polyhedra && polyhedron_list != nullptr) {
      report({&polyhedron_list->source(), "specimen.polyhedron", "", "", "",
              "[[specimen.polyhedron]] tables need shape = \"polyhedra\" in [specimen]"});
    }
    const toml::node* tess = grains["tess_file"].node();
    if (polyhedra && !spec.grains.tess_file.empty()) {
      report({&tess->source(), "grains.tess_file", written(*tess), "", "",
              "grains.tess_file cannot be combined with shape = \"polyhedra\": both define the "
              "grains"});
    }

    // Refined zoning.
    const toml::node* mode = zoning["mode"].node();
    const toml::node* max_edge = zoning["max_edge"].node();
    if (spec.zoning.mode == geometry::ZoningMode::refined && max_edge == nullptr) {
      report({mode != nullptr ? &mode->source() : nullptr, "zoning.max_edge", "",
              dimension_name(dimensions::length), "> 0 and <= the mean equivalent grain diameter",
              "zoning.mode = \"refined\" needs max_edge, the longest zone edge"});
    }
    if (max_edge != nullptr && max_edge_ok_ && spec.grains.tess_file.empty()) {
      if (const auto bound = grain_size_bound(spec)) {
        if (spec.zoning.max_edge > bound->first) {
          report({&max_edge->source(), "zoning.max_edge", written(*max_edge),
                  dimension_name(dimensions::length),
                  fmt::format("> 0 and <= {} ({})", bound->second,
                              display(bound->first, dimensions::length)),
                  fmt::format("max_edge {} is larger than a grain: it must not exceed {} ({})",
                              display(spec.zoning.max_edge, dimensions::length), bound->second,
                              display(bound->first, dimensions::length))});
        }
      }
    }

    // Friction angles.
    const model::ContactMaterial& contact = scene.material.contact;
    if (friction_valid_ && residual_valid_ && contact.residual_friction > contact.friction) {
      const toml::node_view<const toml::node> c = root["material"]["contact"];
      const toml::node* where = c["residual_friction"].node();
      if (where == nullptr) where = c["friction"].node();
      report(
          {where != nullptr ? &where->source() : nullptr, "material.contact.residual_friction",
           where != nullptr ? written(*where) : "", dimension_name(dimensions::angle),
           fmt::format(">= 0 and <= friction ({})", display(contact.friction, dimensions::angle)),
           fmt::format("residual friction {} exceeds the friction angle {}",
                       display(contact.residual_friction, dimensions::angle),
                       display(contact.friction, dimensions::angle))});
    }
  }

  /// The largest accepted zone edge and its description, or nullopt when the domain was invalid.
  static std::optional<std::pair<double, std::string>> grain_size_bound(
      const geometry::SpecimenSpec& spec) {
    const geometry::DomainSpec& d = spec.domain;
    if (d.kind == geometry::DomainKind::polyhedra) {
      if (d.polyhedra.empty()) return std::nullopt;
      double smallest = infinity;
      for (const auto& p : d.polyhedra) {
        Eigen::Vector3d lo = p.vertices.front();
        Eigen::Vector3d hi = p.vertices.front();
        for (const auto& v : p.vertices) {
          lo = lo.cwiseMin(v);
          hi = hi.cwiseMax(v);
        }
        smallest = std::min(smallest, (hi - lo).norm());
      }
      return std::pair(smallest, std::string("the smallest polyhedron's bounding-box diagonal"));
    }
    const double volume = d.kind == geometry::DomainKind::cylinder
                              ? std::numbers::pi * d.diameter * d.diameter * d.height / 4.0
                              : d.box_size.prod();
    const double n = static_cast<double>(spec.grains.count);
    const double diameter = std::cbrt(6.0 * volume / (std::numbers::pi * n));
    return std::pair(diameter, std::string("the mean equivalent grain diameter"));
  }

  std::string_view text_;
  std::string source_;
  fs::path base_dir_;
  mutable std::unordered_map<std::uint32_t, std::vector<std::size_t>> character_offsets_;
  std::vector<std::size_t> line_starts_;
  std::vector<Diagnostic> problems_;
  bool max_edge_ok_ = false;
  bool friction_valid_ = true;
  bool residual_valid_ = true;
};

/// Folder against which relative paths inside a scene are resolved.
fs::path base_directory(const std::string& source) {
  if (source.empty() || source.front() == '<') return fs::path(".");
  const fs::path parent = fs::path(source).parent_path();
  return parent.empty() ? fs::path(".") : parent;
}

}  // namespace

Scene parse_scene(std::string_view text, const std::string& source) {
  return SceneReader(text, source, base_directory(source)).read();
}

Scene load_scene(const std::string& path) {
  const auto fail = [&](const std::string& why) {
    Diagnostic d;
    d.file = path;
    d.message = fmt::format("cannot read scene file \"{}\": {}", path, why);
    throw InputError(std::move(d));
  };
  std::error_code ec;
  if (!fs::exists(path, ec)) fail("no such file");
  if (fs::is_directory(path, ec)) fail("it is a folder, not a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) fail("the file cannot be opened");
  std::ostringstream content;
  content << in.rdbuf();
  if (in.bad()) fail("reading failed");
  return parse_scene(content.str(), path);
}

Scene default_scene() {
  return parse_scene(default_scene_text(), "<default>");
}

}  // namespace gbm::io
