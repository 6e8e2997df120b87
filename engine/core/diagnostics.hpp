#pragma once
/// @file diagnostics.hpp
/// Errors about user input (scenes, imported geometry files, impossible parameters).
///
/// Every problem found in an input is one `Diagnostic` that names where it is (file, line, column),
/// which key, the value as written, the unit expected and the accepted range. Validators collect
/// all of them and throw one `InputError` holding the whole list, so a user sees every mistake at
/// once, before any work starts.

#include <algorithm>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace gbm {

/// One problem in an input.
struct Diagnostic {
  std::string file;     ///< input file ("<default>" for the embedded scene); empty if none
  int line = 0;         ///< 1-based line, 0 if unknown
  int column = 0;       ///< 1-based column, 0 if unknown
  std::string key;      ///< dotted key path, e.g. "specimen.diameter"; empty if none
  std::string value;    ///< the offending value as written; empty if none
  std::string unit;     ///< expected unit or dimension, e.g. "m (length)"; empty if dimensionless
  std::string range;    ///< accepted range in words, e.g. "> 0 and <= 10 m"
  std::string message;  ///< what is wrong, in one sentence

  /// "file:line:column: key = value: message [unit: ..., accepted: ...]"
  std::string format() const {
    std::ostringstream s;
    if (!file.empty()) {
      s << file;
      if (line > 0) {
        s << ':' << line;
        if (column > 0) s << ':' << column;
      }
      s << ": ";
    }
    if (!key.empty()) {
      s << key;
      if (!value.empty()) s << " = " << value;
      s << ": ";
    }
    s << message;
    if (!unit.empty() || !range.empty()) {
      s << " [";
      if (!unit.empty()) s << "unit: " << unit;
      if (!unit.empty() && !range.empty()) s << ", ";
      if (!range.empty()) s << "accepted: " << range;
      s << ']';
    }
    return s.str();
  }
};

/// Thrown when an input has one or more problems. `diagnostics()` holds them all; `what()` lists
/// them one per line, the first `max_listed` of them, and then how many more there are (a
/// malformed file can hold 1e5 problems on one line, and nobody reads past the first few).
class InputError : public std::runtime_error {
 public:
  static constexpr std::size_t max_listed = 200;

  explicit InputError(std::vector<Diagnostic> diagnostics)
      : std::runtime_error(join(diagnostics)), diagnostics_(std::move(diagnostics)) {}
  explicit InputError(Diagnostic diagnostic)
      : InputError(std::vector<Diagnostic>{std::move(diagnostic)}) {}

  const std::vector<Diagnostic>& diagnostics() const { return diagnostics_; }

 private:
  static std::string join(const std::vector<Diagnostic>& diagnostics) {
    std::string text;
    const std::size_t listed = std::min(diagnostics.size(), max_listed);
    for (std::size_t i = 0; i < listed; ++i) {
      if (!text.empty()) text += '\n';
      text += diagnostics[i].format();
    }
    if (diagnostics.size() > listed) {
      text += "\n... and " + std::to_string(diagnostics.size() - listed) +
              " more problems (the first " + std::to_string(listed) + " are listed)";
    }
    return text;
  }
  std::vector<Diagnostic> diagnostics_;
};

/// Thrown when geometry construction fails for a reason that is not a user's typo
/// (a degenerate configuration, an inconsistency that a different seed would avoid).
class GeometryError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace gbm
