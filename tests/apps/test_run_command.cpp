// Tests of `gbm run`, run as a separate process on a tiny scene written to a temporary folder.

#include <signal.h>
#include <sys/wait.h>

#include <chrono>
#include <fstream>
#include <random>
#include <string>
#include <thread>

#include <catch2/catch.hpp>

#include "apps/files.hpp"
#include "apps/jobs.hpp"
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

TEST_CASE("A run that stops itself (exit 4) still writes summary.json with what it measured",
          "[apps]") {
  // ucs-small with a runaway guard 2,500 times tighter than the default (1e-4 of the median zone
  // edge): the cycle stops itself on the rise, at about 35 of its 71 MPa.
  TempDir dir;
  std::string text = read_file(fs::path(GBM_SCENES) / "ucs-small.toml");
  const std::size_t at = text.find("[protocol]");
  REQUIRE(at != std::string::npos);
  text.insert(at, "[solver]\nrunaway_fraction = 1e-4\n\n");
  const fs::path scene = dir.path / "runaway.toml";
  write_file(scene, text);
  const fs::path out = dir.path / "run";
  const Run r = run_cli("run " + quoted(scene) + " --out " + quoted(out) + " --threads 1", dir);
  CHECK(r.code == 4);
  CHECK(r.err.find("a NaN or a runaway") != std::string::npos);
  REQUIRE(fs::exists(out / "summary.json"));
  const std::string summary = read_file(out / "summary.json");
  INFO(summary);
  CHECK(summary.find("\"stop_reason\": \"stopped: cycle ") != std::string::npos);
  CHECK(json_number(summary, "records") > 10);
  CHECK(json_number(summary, "cycles") > 1000);
  // Stopped on the rise: no UCS is claimed, and the modulus of the elastic part is the full
  // run's (11.63 GPa, tests/regression/small_scenes.json) within 2 %.
  CHECK(summary.find("\"peak_passed\": false") != std::string::npos);
  CHECK(summary.find("\"ucs_MPa\": null") != std::string::npos);
  CHECK(json_number(summary, "E_GPa") == Approx(11.63).epsilon(0.02));
  CHECK(json_number(summary, "largest_stress_MPa") > 20);
  CHECK(json_number(summary, "largest_stress_MPa") < 71);
  // The records up to the stop are kept.
  CHECK(static_cast<double>(csv_rows(out / "series.csv")) == json_number(summary, "records"));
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
    GBM_SKIP("ParaView is not installed (scripts/setup.sh --with-paraview): XDMF not opened");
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

namespace {

/// summary.json without the figures of wall time and memory, which no two runs share.
std::string without_timings(const std::string& summary) {
  std::string out;
  std::istringstream in(summary);
  std::string line;
  while (std::getline(in, line)) {
    bool timing = false;
    for (const char* key : {"\"wall_s\"", "\"build_s\"", "\"output_s\"", "\"cycle_s\"",
                            "\"cycles_per_s\"", "\"peak_rss_MiB\""})
      timing = timing || line.find(key) != std::string::npos;
    if (!timing) out += line + "\n";
  }
  return out;
}

}  // namespace

/// Kills `scene` (SIGKILL) at random moments after its first checkpoint, resumes it, and compares
/// everything it wrote with an uninterrupted run's; `snapshots` are its XDMF files.
/// With SIGKILL (a lost node) the run leaves its last checkpoint; with SIGTERM (a scheduler's
/// time limit) it stops at its next record with a checkpoint there, a summary.json that says it
/// was interrupted and exit 143. Either way the resume gives the uninterrupted run's bits.
static void kill_and_resume(const fs::path& scene, const std::vector<std::string>& snapshots,
                            int max_delay_ms, int signal = SIGKILL) {
  TempDir dir;
  const fs::path reference = dir.path / "reference";
  const Run ref =
      run_cli("run " + quoted(scene) + " --out " + quoted(reference) + " --threads 2 --quiet", dir);
  REQUIRE(ref.code == 0);
  CHECK_FALSE(fs::exists(reference / "checkpoint.h5"));  // removed once the run has ended
  // Every snapshot named is one the run writes: a comparison of two missing files would pass.
  for (const std::string& xdmf : snapshots) {
    INFO(xdmf);
    REQUIRE(fs::exists(reference / xdmf));
    CHECK(fs::file_size(reference / xdmf) > 0);
  }
  std::mt19937 random(20261222);
  int resumed = 0;
  for (int attempt = 0; attempt < 6 && resumed < 3; ++attempt) {
    INFO("attempt " << attempt);
    const fs::path out = dir.path / ("killed" + std::to_string(attempt));
    fs::create_directories(out);
    // A checkpoint every few steps; killed (SIGKILL) a random time after the first one.
    const pid_t pid = gbm::apps::spawn(GBM_CLI,
                                       {"run", scene.string(), "--out", out.string(), "--threads",
                                        "2", "--quiet", "--checkpoint", "0.02"},
                                       dir.path / "killed.log");
    while (!fs::exists(out / "checkpoint.h5") && !fs::exists(out / "summary.json"))
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    std::this_thread::sleep_for(
        std::chrono::milliseconds(std::uniform_int_distribution<int>(0, max_delay_ms)(random)));
    kill(pid, signal);
    const int status = gbm::apps::wait_for(pid);
    if (gbm::apps::run_ended(out)) continue;  // it ended before the signal
    ++resumed;
    if (signal == SIGTERM) {
      INFO(read_file(dir.path / "killed.log"));
      CHECK(gbm::apps::status_text(status) == "exit 143");
      const std::string summary = read_file(out / "summary.json");
      CHECK(summary.find("\"stop_reason\": \"interrupted by SIGTERM: resume with gbm run "
                         "--resume") != std::string::npos);
      REQUIRE(fs::exists(out / "checkpoint.h5"));
      // What it measured so far stands: every record in series.csv, read back whole.
      CHECK(fs::file_size(out / "series.csv") > 0);
      CHECK(fs::exists(out / "results.h5"));
    }
    const Run r = run_cli("run --resume " + quoted(out) + " --quiet", dir);
    INFO(r.err);
    REQUIRE(r.code == 0);
    CHECK(without_timings(read_file(out / "summary.json")) ==
          without_timings(read_file(reference / "summary.json")));
    CHECK(read_file(out / "series.csv") == read_file(reference / "series.csv"));
    for (const std::string& xdmf : snapshots) {
      INFO(xdmf);
      CHECK(read_file(out / xdmf) == read_file(reference / xdmf));
    }
    CHECK_FALSE(fs::exists(out / "checkpoint.h5"));
    CHECK_FALSE(fs::exists(out / "checkpoint.h5.tmp"));
    // Every dataset and attribute of results.h5 alike (hdf5-tools, from scripts/setup.sh).
    if (!fs::exists("/usr/bin/h5diff")) {
      GBM_SKIP("h5diff is not installed (hdf5-tools, scripts/setup.sh): results.h5 not compared");
    } else {
      const std::string diff = "/usr/bin/h5diff " + quoted(reference / "results.h5") + " " +
                               quoted(out / "results.h5") + " > " +
                               quoted(dir.path / "h5diff.txt") + " 2>&1";
      CHECK(std::system(diff.c_str()) == 0);
    }
  }
  CHECK(resumed >= 2);
}

TEST_CASE("gbm run --resume continues a creep run killed at a random moment, bit for bit",
          "[apps][creep]") {
  kill_and_resume(fs::path(GBM_SCENES) / "creep-small.toml",
                  {"snapshot_load_up.xdmf", "snapshot_before_failure.xdmf", "snapshot_end.xdmf"},
                  600);
}

TEST_CASE(
    "gbm run --resume continues a coupled-integrator creep run killed at a random moment, bit "
    "for bit",
    "[apps][creep]") {
  // creep-small.toml with the paper's constants under the coupled integrator (about 50 steps).
  std::string text = read_file(fs::path(GBM_SCENES) / "creep-small.toml");
  const auto replace = [&](const std::string& from, const std::string& to) {
    const std::size_t at = text.find(from);
    REQUIRE(at != std::string::npos);
    text.replace(at, text.find('\n', at) - at, to);
  };
  replace("b1 = ", "b1 = \"1.8e-3 MPa/s\"");
  replace("b2 = ", "b2 = \"3.5e-8 1/Pa\"");
  replace("integrator = ", "integrator = \"coupled\"");
  TempDir scenes;
  const fs::path scene = scenes.path / "creep-coupled.toml";
  std::ofstream(scene) << text;
  kill_and_resume(
      scene, {"snapshot_load_up.xdmf", "snapshot_before_failure.xdmf", "snapshot_end.xdmf"}, 400);
}

TEST_CASE(
    "SIGTERM stops gbm run at its next record with a checkpoint and a summary that says so, "
    "and the resume gives the uninterrupted run's bits",
    "[apps][creep]") {
  kill_and_resume(fs::path(GBM_SCENES) / "creep-small.toml",
                  {"snapshot_load_up.xdmf", "snapshot_before_failure.xdmf", "snapshot_end.xdmf"},
                  600, SIGTERM);
}

TEST_CASE("gbm run --resume continues a UCS killed at a random moment, bit for bit",
          "[apps][ucs]") {
  kill_and_resume(fs::path(GBM_SCENES) / "ucs-small.toml",
                  {"snapshot_pre_peak_50.xdmf", "snapshot_peak.xdmf", "snapshot_end.xdmf"}, 2500);
}

TEST_CASE("gbm run --resume continues a triaxial creep run killed at a random moment, bit for bit",
          "[apps][creep]") {
  kill_and_resume(fs::path(GBM_SCENES) / "creep-triaxial-small.toml",
                  {"snapshot_load_up.xdmf", "snapshot_end.xdmf"}, 2500);
}

TEST_CASE("gbm run --resume continues a triaxial test killed at a random moment, bit for bit",
          "[apps][ucs][slow]") {
  kill_and_resume(fs::path(GBM_SCENES) / "triaxial-small.toml",
                  {"snapshot_pre_peak_50.xdmf", "snapshot_peak.xdmf", "snapshot_end.xdmf"}, 6000);
}

TEST_CASE("gbm run --resume continues a Brazilian test killed at a random moment, bit for bit",
          "[apps][brazilian]") {
  kill_and_resume(fs::path(GBM_SCENES) / "brazilian-small.toml",
                  {"snapshot_peak.xdmf", "snapshot_end.xdmf"}, 900);
}

TEST_CASE("gbm run --resume refuses a folder without a checkpoint", "[apps][fast]") {
  TempDir dir;
  const Run r = run_cli("run --resume " + quoted(dir.path / "nothing"), dir);
  CHECK(r.code == 2);
  CHECK(r.err.find("--resume") != std::string::npos);
  CHECK(r.err.find("no such file") != std::string::npos);
}

TEST_CASE("gbm run --resume continues a mineral UCS killed at a random moment, bit for bit",
          "[apps][ucs][slow]") {
  kill_and_resume(fs::path(GBM_SCENES) / "ucs-minerals-small.toml",
                  {"snapshot_pre_peak_50.xdmf", "snapshot_peak.xdmf", "snapshot_end.xdmf"}, 2500);
}
