// Tests of the command line (apps/main.cpp): every subcommand's help and option parsing, the exit
// codes, and the message, file and line of a malformed scene for each kind of mistake.

#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "tests/apps/cli_helpers.hpp"

using namespace gbm::test;

TEST_CASE("Every subcommand has its help, and bad command lines exit with a parse error",
          "[apps][fast]") {
  TempDir dir;
  for (const char* sub :
       {"tessellate", "scene", "run", "calibrate", "calibrate creep", "study", "suite", "info"}) {
    INFO(sub);
    const Run h = run_cli(std::string(sub) + " --help", dir);
    CHECK(h.code == 0);
    CHECK(h.out.find("Usage") != std::string::npos);
  }
  const Run version = run_cli("--version", dir);
  CHECK(version.code == 0);
  CHECK(version.out.find("gbm ") == 0);
  CHECK(run_cli("info", dir).code == 0);
  // Parse errors: CLI11's codes (above 100), apart from the input errors' 2.
  struct Case {
    const char* args;
    const char* message;
  };
  for (const Case& c :
       {Case{"", "A subcommand is required"}, Case{"frobnicate", "A subcommand is required"},
        Case{"run --bogus", "--bogus"}, Case{"run --threads many", "--threads"},
        Case{"tessellate --out", "--out"}, Case{"study --values", "--values"},
        Case{"suite --threads x", "--threads"}, Case{"suite --quick --full", "excludes"},
        Case{"calibrate --rounds two", "--rounds"},
        Case{"calibrate creep --tolerance high", "--tolerance"}}) {
    INFO(c.args);
    const Run r = run_cli(c.args, dir);
    CHECK(r.code > 100);
    CHECK(r.err.find(c.message) != std::string::npos);
  }
}

TEST_CASE("A malformed scene gets its message with file and line for each kind of mistake",
          "[apps][fast]") {
  TempDir dir;
  struct Case {
    const char* kind;
    const char* text;
    const char* where;    // file:line:column
    const char* message;  // what the message must say
  };
  const std::vector<Case> cases{
      {"wrong type", "[grains]\ncount = \"many\"\n", ":2:9:", "expected a TOML integer"},
      {"wrong unit", "[specimen]\ndiameter = \"50 kg\"\n", ":2:12:", "expected length (m)"},
      {"out of range", "[grains]\ncount = -5\n", ":2:9:", "accepted: >= 1"},
      {"unknown key", "[grains]\ncolour = 3\n", ":2:1:", "unknown key \"colour\""},
      {"missing section", "[specimen]\nshape = \"polyhedra\"\n",
       ":2:9:", "needs at least one [[specimen.polyhedron]]"},
      {"missing key", "[protocol]\nkind = \"creep\"\n", ":1:1:", "needs its target"},
      {"TOML syntax", "[grains\ncount = 3\n", ":1:8:", "TOML syntax error"},
  };
  for (const Case& c : cases) {
    INFO(c.kind);
    const fs::path scene = dir.path / "bad.toml";
    write_file(scene, c.text);
    for (const char* sub : {"scene", "run", "tessellate --no-write"}) {
      INFO(sub);
      const Run r = run_cli(
          std::string(sub) + " " + quoted(scene) + " --out " + quoted(dir.path / "out"), dir);
      if (std::string(sub) == "scene") {
        // `gbm scene FILE` takes no --out: validate without it.
        const Run v = run_cli("scene " + quoted(scene), dir);
        CHECK(v.code == 2);
        CHECK(v.err.find(scene.string() + c.where) != std::string::npos);
        CHECK(v.err.find(c.message) != std::string::npos);
        continue;
      }
      CHECK(r.code == 2);
      CHECK(r.err.find(scene.string() + c.where) != std::string::npos);
      CHECK(r.err.find(c.message) != std::string::npos);
      CHECK_FALSE(fs::exists(dir.path / "out" / "summary.json"));
    }
  }
  const Run missing = run_cli("run " + quoted(dir.path / "none.toml"), dir);
  CHECK(missing.code == 2);
  CHECK(missing.err.find("no such file") != std::string::npos);
}
