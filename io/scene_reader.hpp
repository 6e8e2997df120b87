#pragma once
/// @file scene_reader.hpp
/// The generic half of the scene parser (internal to gbm_io): a TOML reader that checks types,
/// units and ranges and collects every problem as a Diagnostic with its line and column.
///
/// It knows no section. The schema of each section lives in its own file (`scene_specimen.cpp`,
/// `scene_material.cpp`, `scene_solver.cpp`, `scene_protocol.cpp`, declared in
/// `scene_sections.hpp`), and `scene.cpp` calls them in order and then checks keys against each
/// other. A section reader reports through `report` or the `read_*` helpers and never throws;
/// `throw_problems` throws them all together at the end.

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <initializer_list>
#include <limits>
#include <numbers>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include <toml++/toml.h>

#include "engine/core/bound.hpp"
#include "engine/core/diagnostics.hpp"
#include "io/units.hpp"

namespace gbm::io::detail {

inline constexpr double infinity = std::numeric_limits<double>::infinity();
inline constexpr double degree = std::numbers::pi / 180.0;

/// An interval of accepted values, in SI (engine/core/bound.hpp).
using Bounds = Interval;

/// What a quantity key accepts: its dimension, interval and the interval in words.
struct QuantityRule {
  Dimension dimension;
  Bounds bounds;
  std::string range;
};

/// An integer key's interval.
struct IntegerRule {
  std::int64_t lower;
  std::int64_t upper;
  std::string range;
};

/// The rule of a key whose range is written beside its spec struct (engine/core/bound.hpp).
inline QuantityRule rule_of(const Bound& b, Dimension dimension) {
  return {dimension, b.interval, b.range};
}
/// The same for an integer key: the whole numbers of the bound's interval.
inline IntegerRule integer_rule_of(const Bound& b) {
  const auto end = [](double v, bool inclusive, double step) {
    constexpr double most = 9.2e18;  // within std::int64_t
    if (!(std::abs(v) < most)) return static_cast<std::int64_t>(v < 0 ? -most : most);
    const double whole = step > 0 ? std::ceil(v) : std::floor(v);
    return static_cast<std::int64_t>(whole == v && !inclusive ? whole + step : whole);
  };
  return {end(b.interval.lower, b.interval.lower_inclusive, 1.0),
          end(b.interval.upper, b.interval.upper_inclusive, -1.0), b.range};
}

/// "a, b, c".
std::string join(std::initializer_list<std::string_view> items);
/// "\"a\", \"b\", \"c\"".
std::string quoted_list(std::initializer_list<std::string_view> items);
/// "a string", "an integer", ...: the TOML type of a node, for messages.
std::string_view type_name(const toml::node& node);
/// A value in SI with its SI unit; angles also in degrees.
std::string display(double value, Dimension dimension);
/// "parent.key", or "key" at the top level.
std::string child_path(std::string_view parent, std::string_view key);
/// "parent[index]".
std::string element_path(std::string_view parent, std::size_t index);

/// Reads one scene: collects every problem as a Diagnostic, throws them together at the end.
class SceneReader {
 public:
  /// @param[in] text the scene text; it must outlive the reader
  /// @param[in] source the name of the scene in diagnostics (a file path or "<default>")
  /// @param[in] base_dir the folder against which relative paths in the scene are resolved
  SceneReader(std::string_view text, std::string source, std::filesystem::path base_dir);

  /// Parses the text as TOML. Dotted keys and table headers of more than 64 parts are refused
  /// first (toml++ would recurse once per part).
  /// @throws InputError at once for those and for a TOML syntax error, with line and column.
  toml::table parse();

  const std::string& source() const { return source_; }
  const std::filesystem::path& base_dir() const { return base_dir_; }

  // ---- reporting ---------------------------------------------------------------------------

  /// One problem at a node of the scene; `where` null when it has no place in the text.
  struct Report {
    const toml::source_region* where = nullptr;
    std::string key;
    std::string value;
    std::string unit;
    std::string range;
    std::string message;
  };

  /// Records a problem of the scene file.
  void report(Report r);

  /// Records problems of another file that the scene names (a grains.tess_file), each with that
  /// file's name and line: they are listed after the scene's own, in the order given.
  void report_other_file(const std::vector<Diagnostic>& problems);

  /// The value as written in the text, comments dropped and whitespace collapsed.
  std::string written(const toml::node& node) const;

  /// Throws every problem recorded, those of the scene sorted by line and column (those without a
  /// line last), then those of other files, or returns when there is none.
  /// @throws InputError listing them all.
  void throw_problems();

  // ---- structure ---------------------------------------------------------------------------

  /// Reports every key of `table` that is not in `accepted`.
  void check_keys(const toml::table& table, std::string_view path,
                  std::initializer_list<std::string_view> accepted);

  /// The sub-table `key` of `parent`, or nullptr when absent or not a table (then reported).
  const toml::table* section(const toml::table& parent, std::string_view path,
                             std::string_view key);

  // ---- values ------------------------------------------------------------------------------
  // Each read_* returns false when the key is absent or has a problem (then reported) and leaves
  // `out` as it was; on success it writes `out` and returns true.

  /// Converts a number or a quantity string to SI. Plain numbers (and strings without a unit) are
  /// multiplied by `number_scale`. Returns false (and reports) on any problem.
  bool to_quantity(const toml::node& node, const std::string& path, const QuantityRule& rule,
                   double& out, double number_scale = 1.0);

  bool read_quantity(const toml::table& table, std::string_view path, std::string_view key,
                     const QuantityRule& rule, double& out);

  bool read_integer(const toml::table& table, std::string_view path, std::string_view key,
                    const IntegerRule& rule, std::int64_t& out);

  bool read_string(const toml::table& table, std::string_view path, std::string_view key,
                   std::string& out);

  bool read_boolean(const toml::table& table, std::string_view path, std::string_view key,
                    bool& out);

  /// Reads an array of quantities, each checked against `rule`; `example` shows the expected
  /// form in the message when the value is not an array. `out` is written only when every
  /// element is valid.
  bool read_quantity_array(const toml::table& table, std::string_view path, std::string_view key,
                           const QuantityRule& rule, const std::string& example,
                           std::vector<double>& out);
  /// One side of a rule between two keys (check_pair): the key, its unit and the range it must
  /// lie in given the other's value.
  struct PairSide {
    std::string_view key;
    std::string unit;
    std::string range;
  };
  /// A rule between two keys of one table, checked on the values after defaults, so that a scene
  /// that writes only one of them is judged against the other's default: when `ok` is false it
  /// is reported at `a` if the scene wrote it, else at `b` if it wrote that; nothing when it
  /// wrote neither (the defaults agree).
  void check_pair(const toml::table& table, std::string_view path, bool ok, const PairSide& a,
                  const PairSide& b, const std::string& message);

  /// Refuses the elements of the array `key` (already read into `values`) whose `name` repeats
  /// an earlier element's: each names one output (a snapshot file), so two with one name would
  /// write it twice. `what` says what the name is, for the message.
  void refuse_repeated_names(const toml::table& table, std::string_view path, std::string_view key,
                             const std::vector<double>& values,
                             const std::function<std::string(double)>& name, std::string_view what);

  /// Reads a string that must be one of `choices`; returns its index.
  std::optional<std::size_t> read_choice(const toml::table& table, std::string_view path,
                                         std::string_view key,
                                         std::initializer_list<std::string_view> choices);

  /// A length scale: a number (m), a quantity string ("1 mm") or a unit ("mm"); must be > 0.
  bool read_length_scale(const toml::table& table, std::string_view path, std::string_view key,
                         double& out);

 private:
  /// The byte offsets of a line's characters, made once per line that a diagnostic names (so
  /// that 1e5 diagnostics on one long line cost one pass over it, not one each).
  const std::vector<std::size_t>& character_offsets(std::uint32_t line) const;
  /// Byte offset in the text of a toml++ position (1-based line, 1-based column in characters).
  std::size_t offset_of(const toml::source_position& p) const;

  std::string_view text_;
  std::string source_;
  std::filesystem::path base_dir_;
  mutable std::unordered_map<std::uint32_t, std::vector<std::size_t>> character_offsets_;
  std::vector<std::size_t> line_starts_;
  std::vector<Diagnostic> problems_;        ///< of the scene
  std::vector<Diagnostic> other_problems_;  ///< of files the scene names
};

}  // namespace gbm::io::detail
