#pragma once
// Helpers for the tests of the `gbm` command line: temporary folders, running the CLI as a
// separate process, reading its output.

#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "tests/support/skip.hpp"

namespace gbm::test {

namespace fs = std::filesystem;

/// A fresh folder under the system temporary folder, removed at the end of the test.
struct TempDir {
  fs::path path;
  TempDir() {
    static int counter = 0;
    path = fs::temp_directory_path() /
           ("gbm_cli_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() {
    std::error_code ignored;
    fs::remove_all(path, ignored);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
};

inline std::string read_file(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

inline void write_file(const fs::path& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
}

/// The path in single quotes, for the shell. (Built with += : GCC 12 warns falsely about
/// -Wrestrict on "literal" + std::string.)
inline std::string quoted(const fs::path& path) {
  std::string q = "'";
  q += path.string();
  q += '\'';
  return q;
}

/// `"key": `, as the JSON summary writes it.
inline std::string json_key(const std::string& key) {
  std::string k = "\"";
  k += key;
  k += "\": ";
  return k;
}

struct Run {
  int code = -1;
  std::string out;
  std::string err;
};

/// Runs `gbm ARGS` with stdout and stderr redirected to files in `dir`; returns the exit code.
inline Run run_cli(const std::string& args, const TempDir& dir) {
  const fs::path out = dir.path / "stdout.txt";
  const fs::path err = dir.path / "stderr.txt";
  const std::string command =
      quoted(GBM_CLI) + " " + args + " > " + quoted(out) + " 2> " + quoted(err);
  const int status = std::system(command.c_str());
  Run r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = read_file(out);
  r.err = read_file(err);
  return r;
}

/// The number after `"key": ` in the JSON text; NaN when the key is missing.
inline double json_number(const std::string& json, const std::string& key) {
  const std::string pattern = json_key(key);
  const auto at = json.find(pattern);
  if (at == std::string::npos) return std::nan("");
  return std::strtod(json.c_str() + at + pattern.size(), nullptr);
}

/// A 40-grain UCS scene that runs in seconds, for the tests of `gbm run` and `gbm calibrate`.
inline const char* tiny_ucs = R"toml(
[scene]
name = "tiny-ucs"

[specimen]
shape = "cylinder"
diameter = "8 mm"
height = "16 mm"
facets = 24

[grains]
count = 40
seed = 2

[grains.morphology]
iterations = 4

[protocol]
kind = "ucs"
strain_rate = "1e-6 1/s"
record_interval = 40
)toml";

}  // namespace gbm::test
