#pragma once
/// @file files.hpp
/// Small text files of the command line's folders (scene.toml, study.json, suite.json).

#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

namespace gbm::apps {

/// The whole file; empty when it cannot be read.
inline std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) return {};
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// Writes the file through a temporary one and a rename, so that a reader never sees half of it.
/// @throws std::runtime_error when writing fails.
inline void write_text(const std::filesystem::path& p, const std::string& text) {
  const std::filesystem::path tmp = p.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary);
    out << text;
    if (!out) throw std::runtime_error("cannot write " + tmp.string());
  }
  std::filesystem::rename(tmp, p);
}

/// The head of an interrupted run's stop reason in its summary.json (apps/run_command.hpp).
inline constexpr const char* interrupted_reason = "interrupted";

/// The line of summary.json (io::write_summary's) that says a run was interrupted.
inline std::string interrupted_line() {
  return std::string("\"stop_reason\": \"") + interrupted_reason;
}

/// Whether the run of `folder` has ended: its summary.json is there and does not say that it
/// was interrupted (such a run continues from its checkpoint). The rule of every command that
/// keeps finished runs (study, suite, calibrate creep, and the Slurm scripts, slurm.cpp).
inline bool run_ended(const std::filesystem::path& folder) {
  std::error_code ec;
  if (!std::filesystem::exists(folder / "summary.json", ec)) return false;
  return read_text(folder / "summary.json").find(interrupted_line()) == std::string::npos;
}

}  // namespace gbm::apps
