/// @file scene_reader.cpp
/// The generic scene reader: TOML parsing, diagnostics with line and column, typed and unit-checked
/// values (see scene_reader.hpp).

#include "io/scene_reader.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <utility>

#include <fmt/format.h>

namespace gbm::io::detail {
namespace {

namespace fs = std::filesystem;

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

std::string formatted(const toml::node& node) {
  if (const auto* s = node.as_string()) return "\"" + s->get() + "\"";
  if (const auto* i = node.as_integer()) return std::to_string(i->get());
  if (const auto* f = node.as_floating_point()) return fmt::format("{:g}", f->get());
  if (const auto* b = node.as_boolean()) return b->get() ? "true" : "false";
  return std::string(type_name(node));
}

}  // namespace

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

SceneReader::SceneReader(std::string_view text, std::string source, fs::path base_dir)
    : text_(text), source_(std::move(source)), base_dir_(std::move(base_dir)) {
  line_starts_.push_back(0);
  for (std::size_t i = 0; i < text_.size(); ++i) {
    if (text_[i] == '\n') line_starts_.push_back(i + 1);
  }
}

toml::table SceneReader::parse() {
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
  return root;
}

void SceneReader::report(Report r) {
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

void SceneReader::report_other_file(const std::vector<Diagnostic>& problems) {
  other_problems_.insert(other_problems_.end(), problems.begin(), problems.end());
}

void SceneReader::throw_problems() {
  if (problems_.empty() && other_problems_.empty()) return;
  std::stable_sort(
      problems_.begin(), problems_.end(), [](const Diagnostic& a, const Diagnostic& b) {
        const auto key = [](const Diagnostic& d) {
          return std::pair(d.line > 0 ? d.line : std::numeric_limits<int>::max(), d.column);
        };
        return key(a) < key(b);
      });
  problems_.insert(problems_.end(), other_problems_.begin(), other_problems_.end());
  throw InputError(std::move(problems_));
}

const std::vector<std::size_t>& SceneReader::character_offsets(std::uint32_t line) const {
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

std::size_t SceneReader::offset_of(const toml::source_position& p) const {
  if (p.line == 0 || p.line > line_starts_.size()) return text_.size();
  const std::vector<std::size_t>& at = character_offsets(p.line);
  const std::size_t column = std::max<std::size_t>(p.column, 1);
  return at[std::min(column - 1, at.size() - 1)];
}

std::string SceneReader::written(const toml::node& node) const {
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

void SceneReader::check_keys(const toml::table& table, std::string_view path,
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
                                : fmt::format("unknown key \"{}\" in [{}]; accepted keys: {}", name,
                                              path, join(accepted));
    }
    const toml::source_region& where = key.source().begin.line > 0 ? key.source() : node.source();
    report({&where, full, written(node), "", "", std::move(message)});
  }
}

const toml::table* SceneReader::section(const toml::table& parent, std::string_view path,
                                        std::string_view key) {
  const toml::node* node = parent.get(key);
  if (node == nullptr) return nullptr;
  if (const toml::table* t = node->as_table()) return t;
  report({&node->source(), child_path(path, key), written(*node), "", "",
          fmt::format("expected a table [{}], got {}", child_path(path, key), type_name(*node))});
  return nullptr;
}

bool SceneReader::to_quantity(const toml::node& node, const std::string& path,
                              const QuantityRule& rule, double& out, double number_scale) {
  const std::string unit =
      rule.dimension == dimensions::dimensionless ? std::string() : dimension_name(rule.dimension);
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

bool SceneReader::read_quantity(const toml::table& table, std::string_view path,
                                std::string_view key, const QuantityRule& rule, double& out) {
  const toml::node* node = table.get(key);
  if (node == nullptr) return false;
  return to_quantity(*node, child_path(path, key), rule, out);
}

bool SceneReader::read_integer(const toml::table& table, std::string_view path,
                               std::string_view key, const IntegerRule& rule, std::int64_t& out) {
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

bool SceneReader::read_string(const toml::table& table, std::string_view path, std::string_view key,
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

bool SceneReader::read_quantity_array(const toml::table& table, std::string_view path,
                                      std::string_view key, const QuantityRule& rule,
                                      const std::string& example, std::vector<double>& out) {
  const toml::node* node = table.get(key);
  if (node == nullptr) return false;
  const std::string full = child_path(path, key);
  const toml::array* array = node->as_array();
  if (array == nullptr) {
    report({&node->source(), full, written(*node), "", "an array: " + rule.range,
            "expected an array such as " + example});
    return false;
  }
  std::vector<double> values;
  bool ok = true;
  for (std::size_t i = 0; i < array->size(); ++i) {
    double v = 0;
    ok = to_quantity(*array->get(i), element_path(full, i), rule, v) && ok;
    values.push_back(v);
  }
  if (ok) out = std::move(values);
  return ok;
}

void SceneReader::check_pair(const toml::table& table, std::string_view path, bool ok,
                             const PairSide& a, const PairSide& b, const std::string& message) {
  if (ok) return;
  for (const PairSide* side : {&a, &b}) {
    const toml::node* node = table.get(side->key);
    if (node == nullptr) continue;
    report({&node->source(), child_path(path, side->key), written(*node), side->unit, side->range,
            message});
    return;
  }
}

void SceneReader::refuse_repeated_names(const toml::table& table, std::string_view path,
                                        std::string_view key, const std::vector<double>& values,
                                        const std::function<std::string(double)>& name,
                                        std::string_view what) {
  const toml::node* node = table.get(key);
  const toml::array* array = node != nullptr ? node->as_array() : nullptr;
  if (array == nullptr || array->size() != values.size()) return;
  const std::string full = child_path(path, key);
  for (std::size_t i = 0; i < values.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j) {
      if (name(values[i]) != name(values[j])) continue;
      const toml::node& element = *array->get(i);
      report({&element.source(), element_path(full, i), written(element), "",
              "each " + std::string(what) + " once",
              fmt::format("repeats {} (both name the snapshot \"{}\")", element_path(full, j),
                          name(values[i]))});
      break;
    }
  }
}

bool SceneReader::read_boolean(const toml::table& table, std::string_view path,
                               std::string_view key, bool& out) {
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

std::optional<std::size_t> SceneReader::read_choice(
    const toml::table& table, std::string_view path, std::string_view key,
    std::initializer_list<std::string_view> choices) {
  std::string value;
  if (!read_string(table, path, key, value)) return std::nullopt;
  const auto it = std::find(choices.begin(), choices.end(), value);
  if (it != choices.end()) return static_cast<std::size_t>(it - choices.begin());
  const toml::node* node = table.get(key);
  report({&node->source(), child_path(path, key), written(*node), "",
          "one of " + quoted_list(choices),
          fmt::format("unknown {} \"{}\"; expected one of {}", key, value, quoted_list(choices))});
  return std::nullopt;
}

bool SceneReader::read_length_scale(const toml::table& table, std::string_view path,
                                    std::string_view key, double& out) {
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

}  // namespace gbm::io::detail
