// Tests of apps/slurm.cpp: the options every --slurm command shares, and the job array, its
// gathering step and its submission script, run end to end through a stand-in for sbatch that
// runs each task at once (tests/apps/fake_sbatch.hpp; the real scheduler:
// tests/apps/slurm_cluster.sh).

#include <sstream>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "apps/files.hpp"
#include "apps/slurm.hpp"
#include "engine/core/diagnostics.hpp"
#include "tests/apps/cli_helpers.hpp"
#include "tests/apps/fake_sbatch.hpp"

namespace {

using namespace gbm::test;

/// The CSV without the columns of cost that differ from run to run (wall time, memory).
std::string results_of(const std::string& csv) {
  std::istringstream in(csv);
  std::string line, out;
  std::vector<bool> keep;
  while (std::getline(in, line)) {
    std::vector<std::string> fields;
    std::string f;
    std::istringstream l(line);
    while (std::getline(l, f, ',')) fields.push_back(f);
    if (keep.empty()) {
      for (const auto& h : fields) keep.push_back(h != "wall_s" && h != "peak_rss_MiB");
    }
    for (std::size_t k = 0; k < fields.size(); ++k) {
      if (k < keep.size() && keep[k]) out += fields[k] + ",";
    }
    out += "\n";
  }
  return out;
}

}  // namespace

TEST_CASE("Slurm options are refused with the option, its value and the accepted range",
          "[apps][fast]") {
  using gbm::apps::SlurmOptions;
  auto refused = [](const SlurmOptions& o, const std::string& key) {
    try {
      gbm::apps::check_slurm_options(o);
    } catch (const gbm::InputError& e) {
      return std::string(e.what()).find(key) != std::string::npos;
    }
    return false;
  };
  SlurmOptions o;
  CHECK_NOTHROW(gbm::apps::check_slurm_options(o));
  for (const char* t : {"30", "10:00", "12:00:00", "2-0", "2-12:30", "1-00:00:00"}) {
    o.time = t;
    INFO(t);
    CHECK_NOTHROW(gbm::apps::check_slurm_options(o));
  }
  o = SlurmOptions{};
  o.cpus = 0;
  CHECK(refused(o, "--slurm-cpus"));
  o.cpus = 1025;
  CHECK(refused(o, "--slurm-cpus"));
  o = SlurmOptions{};
  for (const char* t : {"", "12h", "1:2:3:4", "-5", "1-"}) {
    o.time = t;
    INFO(t);
    CHECK(refused(o, "--slurm-time"));
  }
  o = SlurmOptions{};
  o.partition = "a b;rm";
  CHECK(refused(o, "--slurm-partition"));
}

TEST_CASE("gbm suite --slurm writes its runs as one array, gathered by gbm suite --gather",
          "[apps][fast]") {
  TempDir dir;
  const fs::path out = dir.path / "suite";
  const Run r =
      run_cli("suite --quick --only ladder --slurm --slurm-cpus 2 --out " + quoted(out), dir);
  INFO(r.err);
  REQUIRE(r.code == 0);
  CHECK(r.out.find("Slurm job array of 5 runs (2 cores each)") != std::string::npos);
  const std::string runs = read_file(out / "slurm/runs.txt");
  for (int i = 0; i < 5; ++i) {
    CHECK(runs.find("ladder/runs/0" + std::to_string(i) + "\n") != std::string::npos);
    CHECK(fs::exists(out / ("ladder/runs/0" + std::to_string(i) + "/scene.toml")));
    CHECK_FALSE(fs::exists(out / ("ladder/runs/0" + std::to_string(i) + "/summary.json")));
  }
  const std::string array = read_file(out / "slurm/array.sbatch");
  CHECK(array.find("#SBATCH --array=0-4\n") != std::string::npos);
  CHECK(array.find("#SBATCH --cpus-per-task=2\n") != std::string::npos);
  const std::string root = fs::absolute(out).lexically_normal().string();
  CHECK(read_file(out / "slurm/gather.sbatch")
            .find("'suite' '--quick' '--only' 'ladder' '--out' '" + root + "' '--gather'") !=
        std::string::npos);
  // Gathering before the runs: every run is named as missing, and the exit status says so.
  const Run g =
      run_cli("suite --quick --only ladder --gather --no-report --out " + quoted(out), dir);
  CHECK(g.code != 0);
  CHECK(g.err.find("no summary.json") != std::string::npos);
  CHECK(read_file(out / "suite.json").find("\"failed\"") != std::string::npos);
  // --slurm and --gather together, and a bad time limit, are refused before anything is written.
  const Run both =
      run_cli("suite --quick --only ladder --slurm --gather --out " + quoted(out), dir);
  CHECK(both.code == 2);
  CHECK(both.err.find("--gather") != std::string::npos);
  const Run t = run_cli("study --knob grains.count --values 20 --slurm --slurm-time 12h --out " +
                            quoted(dir.path / "bad"),
                        dir);
  CHECK(t.code == 2);
  CHECK(t.err.find("--slurm-time") != std::string::npos);
  CHECK_FALSE(fs::exists(dir.path / "bad" / "runs"));
}

TEST_CASE(
    "A study's job array runs, gathers the local run's table, and resubmits only what is "
    "left",
    "[apps][slow]") {
  TempDir dir;
  const fs::path scene = dir.path / "tiny.toml";
  write_file(scene, tiny_ucs);
  const std::string sweep = "study " + quoted(scene) + " --knob grains.count --values 30,40";
  const Run local =
      run_cli(sweep + " --threads 2 --jobs 2 --out " + quoted(dir.path / "local"), dir);
  REQUIRE(local.code == 0);

  const fs::path out = dir.path / "array";
  const Run w = run_cli(sweep + " --slurm --slurm-cpus 1 --out " + quoted(out), dir);
  INFO(w.err);
  REQUIRE(w.code == 0);
  REQUIRE(submit(out / "slurm/submit.sh", dir, "--wait") == 0);
  const std::string log = read_file(dir.path / "sbatch.log");
  INFO(log);
  CHECK(log.find("--parsable --array=0,1 slurm/array.sbatch\n") != std::string::npos);
  CHECK(log.find("--wait --parsable --dependency=afterany:7 slurm/gather.sbatch\n") !=
        std::string::npos);
  // The gathered table is the local one, to the digit, but for wall time and memory.
  const std::string table = read_file(out / "study.csv");
  CHECK(table.find("\"ok\"") != std::string::npos);
  CHECK(results_of(table) == results_of(read_file(dir.path / "local/study.csv")));

  // Resubmitted after one run was lost: only that run is submitted; the other is untouched.
  const std::string kept = read_file(out / "runs/00/summary.json");
  fs::remove(out / "runs/01/summary.json");
  fs::remove(dir.path / "sbatch.log");
  REQUIRE(submit(out / "slurm/submit.sh", dir, "--wait") == 0);
  CHECK(read_file(dir.path / "sbatch.log").find("--array=1 slurm/array.sbatch") !=
        std::string::npos);
  CHECK(read_file(out / "runs/00/summary.json") == kept);
  CHECK(results_of(read_file(out / "study.csv")) == results_of(table));
  // An interrupted run (SIGTERM at a time limit: its summary says so) has not ended: it is
  // submitted again, and its task runs it (here afresh: no checkpoint was left).
  write_file(out / "runs/01/summary.json",
             "{\n  \"stop_reason\": \"interrupted by SIGTERM: resume with gbm run --resume "
             "runs/01\"\n}\n");
  CHECK_FALSE(gbm::apps::run_ended(out / "runs/01"));
  CHECK(gbm::apps::run_ended(out / "runs/00"));
  fs::remove(dir.path / "sbatch.log");
  REQUIRE(submit(out / "slurm/submit.sh", dir, "--wait") == 0);
  CHECK(read_file(dir.path / "sbatch.log").find("--array=1 slurm/array.sbatch") !=
        std::string::npos);
  CHECK(gbm::apps::run_ended(out / "runs/01"));
  CHECK(results_of(read_file(out / "study.csv")) == results_of(table));
  // A task whose run has ended does nothing.
  const std::string again = "SLURM_ARRAY_TASK_ID=0 bash " + quoted(out / "slurm/array.sbatch") +
                            " > " + quoted(dir.path / "task.out");
  CHECK(std::system(again.c_str()) == 0);
  CHECK(read_file(dir.path / "task.out").find("has ended: kept") != std::string::npos);
  CHECK(read_file(out / "runs/00/summary.json") == kept);

  // Every run ended: the resubmission is the gathering step alone.
  fs::remove(dir.path / "sbatch.log");
  REQUIRE(submit(out / "slurm/submit.sh", dir) == 0);
  const std::string only = read_file(dir.path / "sbatch.log");
  CHECK(only.find("--array") == std::string::npos);
  CHECK(only.find("slurm/gather.sbatch") != std::string::npos);
}
