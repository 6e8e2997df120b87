// Tests of `gbm run`, run as a separate process on a tiny scene written to a temporary folder.

#include <string>

#include <catch2/catch.hpp>

#include "tests/apps/cli_helpers.hpp"

namespace {

using namespace gbm::test;

/// Data lines of a CSV file (without the header).
std::size_t csv_rows(const fs::path& path) {
  std::ifstream in(path);
  std::string line;
  std::size_t n = 0;
  while (std::getline(in, line)) n += line.empty() ? 0 : 1;
  return n == 0 ? 0 : n - 1;
}

}  // namespace

TEST_CASE("gbm run performs a UCS test and writes the whole run folder", "[apps][fast]") {
  TempDir dir;
  const fs::path scene = dir.path / "tiny.toml";
  const fs::path out = dir.path / "run";
  write_file(scene, tiny_ucs);
  const Run r = run_cli("run " + quoted(scene) + " --out " + quoted(out) + " --quiet", dir);
  INFO(r.err);
  REQUIRE(r.code == 0);
  for (const char* file : {"results.h5", "series.csv", "summary.json", "snapshot_peak.xdmf",
                           "snapshot_pre_peak_50.xdmf", "snapshot_end.xdmf"}) {
    INFO(file);
    CHECK(fs::exists(out / file));
  }
  const std::string summary = read_file(out / "summary.json");
  CHECK(summary == r.out);  // printed and written alike
  for (const char* key : {"ucs_MPa", "E_GPa", "poisson", "strain_at_peak", "cracks_tensile",
                          "cracks_shear", "cycles", "wall_s"}) {
    INFO(key);
    CHECK(std::isfinite(json_number(summary, key)));
  }
  // Where the time went: building, output and cycling add up to the wall time (each printed to 6
  // significant digits).
  const double build_s = json_number(summary, "build_s"),
               output_s = json_number(summary, "output_s"),
               cycle_s = json_number(summary, "cycle_s");
  CHECK(build_s > 0);
  CHECK(output_s > 0);
  CHECK(cycle_s > 0);
  CHECK(build_s + output_s + cycle_s == Approx(json_number(summary, "wall_s")).epsilon(2e-5));
  CHECK(json_number(summary, "cycles_per_s") ==
        Approx(json_number(summary, "cycles") / cycle_s).epsilon(2e-5));
  CHECK(json_number(summary, "peak_rss_MiB") > 1.0);
  CHECK(json_number(summary, "ucs_MPa") > 1.0);
  CHECK(json_number(summary, "E_GPa") > 1.0);
  // One CSV row per record of 40 cycles (the last record may be shorter).
  const double cycles = json_number(summary, "cycles");
  CHECK(static_cast<double>(csv_rows(out / "series.csv")) == std::ceil(cycles / 40.0));
  CHECK(summary.find("\"stop_reason\": \"post-peak\"") != std::string::npos);
}

TEST_CASE("gbm run rejects an impossible protocol before cycling", "[apps][fast]") {
  TempDir dir;
  const fs::path scene = dir.path / "bad.toml";
  write_file(scene, std::string(tiny_ucs) + "stop_fraction = 1.5\n");
  const Run r = run_cli("run " + quoted(scene) + " --out " + quoted(dir.path / "run"), dir);
  CHECK(r.code == 2);
  CHECK(r.err.find("protocol.stop_fraction") != std::string::npos);
  CHECK(r.err.find("> 0 and < 1") != std::string::npos);
  CHECK_FALSE(fs::exists(dir.path / "run" / "results.h5"));
}

TEST_CASE("gbm scene and gbm run refuse a specimen no tessellation can zone, before building",
          "[apps][fast]") {
  TempDir dir;
  const fs::path scene = dir.path / "needle.toml";
  std::string text = tiny_ucs;
  text.replace(text.find("diameter = \"8 mm\""), 17, "diameter = \"1 nm\"");
  text.replace(text.find("height = \"16 mm\""), 16, "height = \"10 m\"");
  write_file(scene, text);
  for (const std::string& command :
       {"scene " + quoted(scene), "run --quiet " + quoted(scene) + " --out " + quoted(dir.path)}) {
    INFO(command);
    const Run r = run_cli(command, dir);
    CHECK(r.code == 2);
    CHECK(r.err.find("specimen.height = 10 m (diameter 1e-09 m)") != std::string::npos);
  }
}

TEST_CASE("gbm run performs a creep test and writes its time to failure", "[apps][creep]") {
  TempDir dir;
  const fs::path out = dir.path / "run";
  const Run r = run_cli("run " + quoted(fs::path(GBM_SCENES) / "creep-small.toml") + " --out " +
                            quoted(out) + " --quiet",
                        dir);
  INFO(r.err);
  REQUIRE(r.code == 0);
  for (const char* file : {"results.h5", "series.csv", "summary.json", "snapshot_load_up.xdmf",
                           "snapshot_before_failure.xdmf", "snapshot_end.xdmf"}) {
    INFO(file);
    CHECK(fs::exists(out / file));
  }
  const std::string summary = read_file(out / "summary.json");
  CHECK(summary.find("\"protocol\": \"creep\"") != std::string::npos);
  CHECK(summary.find("\"failed\": true") != std::string::npos);
  CHECK(summary.find("\"integrator\": \"event\"") != std::string::npos);
  for (const char* key :
       {"time_to_failure_s", "min_axial_strain_rate_per_s", "min_lateral_strain_rate_per_s",
        "mean_axial_strain_rate_per_s", "mean_lateral_strain_rate_per_s", "strain_at_load_up",
        "cracks_tensile", "cracks_shear", "creep_steps", "cycles", "wall_s"}) {
    INFO(key);
    CHECK(std::isfinite(json_number(summary, key)));
  }
  // A time to failure between the first step and the 100 h limit, reached by steps.
  CHECK(json_number(summary, "time_to_failure_s") > 1.0);
  CHECK(json_number(summary, "time_to_failure_s") < 3.6e5);
  CHECK(json_number(summary, "creep_steps") > 10);
  CHECK(json_number(summary, "strain_at_load_up") > 1e-3);
  // One record per 500 load-up cycles and one per creep step.
  CHECK(static_cast<double>(csv_rows(out / "series.csv")) > json_number(summary, "creep_steps"));
}

TEST_CASE("A snapshot of gbm run opens in ParaView's XDMF reader with its cells and fields",
          "[apps][fast]") {
  // pvpython where ParaView ships it, pvbatch on Debian (scripts/setup.sh --with-paraview).
  std::string paraview;
  for (const char* exe : {"/usr/bin/pvpython", "/usr/bin/pvbatch"})
    if (fs::exists(exe)) paraview = exe;
  if (paraview.empty()) {
    WARN("ParaView is not installed (scripts/setup.sh --with-paraview): XDMF not opened");
    return;
  }
  TempDir dir;
  const fs::path scene = dir.path / "tiny.toml";
  const fs::path out = dir.path / "run";
  write_file(scene, tiny_ucs);
  const Run r = run_cli("run " + quoted(scene) + " --out " + quoted(out) + " --quiet", dir);
  REQUIRE(r.code == 0);
  const fs::path log = dir.path / "paraview.txt";
  const std::string command = "cd " + quoted(out) + " && " + paraview + " " +
                              quoted(fs::path(GBM_SOURCE_DIR) / "tests/apps/paraview_open.py") +
                              " snapshot_end.xdmf > " + quoted(log) + " 2>&1";
  CHECK(std::system(command.c_str()) == 0);
  const std::string text = read_file(log);
  INFO(text);
  const std::string json = text.substr(std::min(text.size(), text.rfind("{\"blocks\"")));
  // Every zone a cell of the "zones" block; every crack a triangle of the "cracks" block.
  const auto at = json.find("\"zones\": {\"cells\": ");
  REQUIRE(at != std::string::npos);
  CHECK(std::stod(json.substr(at + 19)) == json_number(r.out, "zones"));
  const auto ct = json.find("\"cracks\": {\"cells\": ");
  REQUIRE(ct != std::string::npos);
  CHECK(std::stod(json.substr(ct + 20)) ==
        json_number(r.out, "cracks_tensile") + json_number(r.out, "cracks_shear"));
  for (const char* field :
       {"\"stress_xx\"", "\"stress_zx\"", "\"grain\"", "\"crack_mode\"", "\"displacement\""}) {
    INFO(field);
    CHECK(json.find(field) != std::string::npos);
  }
}
