// Tests of `gbm calibrate`, run as a separate process on tiny scenes written to a temporary
// folder: the two stages (small specimens first, the full ones last), the log, the fragments.

#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "tests/apps/cli_helpers.hpp"
#include "tests/apps/fake_sbatch.hpp"

namespace {

using namespace gbm::test;

const char* tiny_disc = R"toml(
[scene]
name = "tiny-disc"

[specimen]
shape = "cylinder"
diameter = "10 mm"
height = "5 mm"
facets = 32

[grains]
count = 40
seed = 3

[grains.morphology]
iterations = 4

[protocol]
kind = "brazilian"
strain_rate = "1e-6 1/s"
record_interval = 40
)toml";

std::vector<std::string> lines(const fs::path& path) {
  std::ifstream in(path);
  std::vector<std::string> out;
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty()) out.push_back(line);
  }
  return out;
}

/// A number as the command line takes it, to every digit.
std::string fmt_number(double x) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

/// Field `k` (from 0) of a CSV line.
std::string field(const std::string& line, int k) {
  std::size_t from = 0;
  for (int i = 0; i < k; ++i) from = line.find(',', from) + 1;
  return line.substr(from, line.find(',', from) - from);
}

/// The tiny UCS and Brazilian scenes written to DIR, and the UCS scene's own run (its E and UCS
/// are what the starting material gives).
struct TinyScenes {
  fs::path ucs, disc;
  Run start;
  explicit TinyScenes(const TempDir& dir)
      : ucs(dir.path / "ucs.toml"), disc(dir.path / "disc.toml") {
    write_file(ucs, tiny_ucs);
    write_file(disc, tiny_disc);
    start = run_cli("run " + quoted(ucs) + " --out " + quoted(dir.path / "u") + " --quiet", dir);
  }
};

}  // namespace

TEST_CASE("gbm calibrate runs the small stage, then the full one from its material",
          "[apps][fast]") {
  TempDir dir;
  // The targets are what the starting material gives on these specimens, so each stage's start
  // meets them and the calibration costs the two start runs per stage.
  const TinyScenes tiny(dir);
  const fs::path &ucs = tiny.ucs, &disc = tiny.disc;
  const Run& u = tiny.start;
  REQUIRE(u.code == 0);
  const Run b =
      run_cli("run " + quoted(disc) + " --out " + quoted(dir.path / "b") + " --quiet", dir);
  REQUIRE(b.code == 0);
  const double e = json_number(u.out, "E_GPa"), peak = json_number(u.out, "ucs_MPa"),
               bts = json_number(b.out, "bts_MPa");
  REQUIRE(e > 0);
  REQUIRE(peak > 0);
  REQUIRE(bts > 0);
  const fs::path out = dir.path / "cal";
  const std::string args = "calibrate --ucs-scene " + quoted(ucs) + " --brazilian-scene " +
                           quoted(disc) + " --full-ucs-scene " + quoted(ucs) +
                           " --full-brazilian-scene " + quoted(disc) + " --E " + std::to_string(e) +
                           " --ucs " + std::to_string(peak) + " --bts " + std::to_string(bts) +
                           " --out " + quoted(out);
  const Run c = run_cli(args, dir);
  INFO(c.err);
  REQUIRE(c.code == 0);
  CHECK(c.out.find(json_key("met") + "true") != std::string::npos);
  CHECK(json_number(c.out, "evaluations") == 4.0);
  CHECK(json_number(c.out, "ucs_MPa") == Approx(peak).epsilon(1e-4));
  CHECK(json_number(c.out, "bts_MPa") == Approx(bts).epsilon(1e-4));
  // The log: one line per run, the small stage's two start runs, then the full stage's.
  const auto log = lines(out / "calibration.csv");
  REQUIRE(log.size() == 5);
  CHECK(field(log[0], 1) == "specimens");
  CHECK(field(log[0], 3) == "stage");
  const std::vector<std::string> specimens{"small", "small", "full", "full"};
  for (std::size_t i = 1; i < log.size(); ++i) {
    INFO(log[i]);
    CHECK(field(log[i], 0) == std::to_string(i));
    CHECK(field(log[i], 1) == specimens[i - 1]);
    CHECK(field(log[i], 2) == "0");
    CHECK(field(log[i], 3) == "start");
  }
  // A fragment per stage and the final one; appended to a scene, it is a valid material.
  for (const char* f : {"material-small.toml", "material-full.toml", "material.toml"}) {
    INFO(f);
    CHECK(fs::exists(out / f));
  }
  const std::string fragment = read_file(out / "material.toml");
  CHECK(fragment.find("stage \"full\"") != std::string::npos);
  CHECK(fragment.find("targets met") != std::string::npos);
  const fs::path with = dir.path / "with-material.toml";
  write_file(with, std::string(tiny_ucs) + "\n" + fragment);
  const Run v = run_cli("scene " + quoted(with), dir);
  INFO(v.err);
  CHECK(v.code == 0);
}

TEST_CASE(
    "gbm calibrate, interrupted and run again, replays its finished runs, --slurm runs it "
    "as one job",
    "[apps][slow]") {
  TempDir dir;
  // Targets off the start, so that the stage searches: E 10 % up, the UCS 10 % down.
  const TinyScenes tiny(dir);
  const fs::path &ucs = tiny.ucs, &disc = tiny.disc;
  const Run& u = tiny.start;
  REQUIRE(u.code == 0);
  const fs::path out = dir.path / "cal";
  auto command = [&](double e_factor, const fs::path& folder) {
    return "calibrate --ucs-scene " + quoted(ucs) + " --brazilian-scene " + quoted(disc) +
           " --no-full --rounds 1 --bts 0 --E " +
           fmt_number(e_factor * json_number(u.out, "E_GPa")) + " --ucs " +
           fmt_number(0.9 * json_number(u.out, "ucs_MPa")) + " --out " + quoted(folder);
  };
  const std::string args = command(1.1, out);
  const Run first = run_cli(args + " --threads 1", dir);
  INFO(first.err);
  REQUIRE(first.code == 0);
  const double evaluations = json_number(first.out, "evaluations");
  REQUIRE(evaluations >= 4);
  CHECK(json_number(first.out, "replayed") == 0);
  const std::string material = read_file(out / "material.toml");
  const auto replay = lines(out / "replay-small.csv");
  REQUIRE(replay.size() == static_cast<std::size_t>(evaluations) + 1);  // the inputs, then runs
  CHECK(replay[0].rfind("# inputs ", 0) == 0);

  // Interrupted after three runs, the fourth half written: run again, it replays the three and
  // runs the rest, to the same material.
  {
    std::ofstream cut(out / "replay-small.csv");
    for (int i = 0; i < 4; ++i) cut << replay[static_cast<std::size_t>(i)] << "\n";
    cut << replay[4].substr(0, replay[4].size() / 2);
  }
  const Run again = run_cli(args + " --threads 2", dir);
  INFO(again.err);
  REQUIRE(again.code == 0);
  CHECK(json_number(again.out, "replayed") == 3);
  CHECK(json_number(again.out, "evaluations") == evaluations);
  CHECK(read_file(out / "material.toml") == material);
  CHECK(lines(out / "replay-small.csv") == replay);
  // Other targets are other inputs: nothing is replayed.
  const fs::path other_out = dir.path / "other";
  fs::create_directories(other_out);
  fs::copy_file(out / "replay-small.csv", other_out / "replay-small.csv");
  const Run other = run_cli(command(1.2, other_out), dir);
  REQUIRE(other.code == 0);
  CHECK(json_number(other.out, "replayed") == 0);

  // --slurm writes one job of this command line; run through the stand-in sbatch into the same
  // folder, it finds every run ended and replays them all.
  const Run w = run_cli(args + " --slurm --slurm-cpus 2", dir);
  INFO(w.err);
  REQUIRE(w.code == 0);
  CHECK(w.out.find("Slurm job (2 cores)") != std::string::npos);
  const std::string job = read_file(out / "slurm/job.sbatch");
  CHECK(job.find("#SBATCH --cpus-per-task=2\n") != std::string::npos);
  CHECK(job.find("'calibrate' '--ucs-scene' '" + fs::absolute(ucs).string() + "'") !=
        std::string::npos);
  CHECK(job.find("'--no-full'") != std::string::npos);
  CHECK(job.find("--threads \"${SLURM_CPUS_PER_TASK:-1}\"") != std::string::npos);
  REQUIRE(submit(out / "slurm/submit.sh", dir, "--wait") == 0);
  CHECK(read_file(dir.path / "sbatch.log").find("--wait --parsable slurm/job.sbatch") !=
        std::string::npos);
  const std::string log = read_file(out / "slurm/job.log");
  CHECK(json_number(log, "replayed") == evaluations);
  CHECK(read_file(out / "material.toml") == material);
}

TEST_CASE("gbm calibrate checks every stage's scenes before the first run", "[apps][fast]") {
  TempDir dir;
  const fs::path ucs = dir.path / "ucs.toml";
  const fs::path disc = dir.path / "disc.toml";
  write_file(ucs, tiny_ucs);
  write_file(disc, tiny_disc);
  const fs::path out = dir.path / "cal";
  // The full stage's UCS scene is a Brazilian one.
  const Run c = run_cli("calibrate --ucs-scene " + quoted(ucs) + " --brazilian-scene " +
                            quoted(disc) + " --full-ucs-scene " + quoted(disc) +
                            " --full-brazilian-scene " + quoted(disc) + " --out " + quoted(out),
                        dir);
  CHECK(c.code == 2);
  CHECK(c.err.find("protocol.kind") != std::string::npos);
  CHECK(c.err.find("\"full\" stage") != std::string::npos);
  CHECK_FALSE(fs::exists(out / "calibration.csv"));  // nothing ran
  // An impossible target is an input error too, before any run.
  const Run t = run_cli("calibrate --no-full --ucs-scene " + quoted(ucs) + " --brazilian-scene " +
                            quoted(disc) + " --bts 80 --out " + quoted(out),
                        dir);
  CHECK(t.code == 2);
  CHECK(t.err.find("calibrate.bts") != std::string::npos);
}

TEST_CASE("gbm calibrate creep fits B1 to the lab's times and logs every run", "[apps][creep]") {
  TempDir dir;
  const fs::path out = dir.path / "cal";
  // One value of B2 (the paper's): B1 alone is fitted, in closed form from the four runs.
  const Run r =
      run_cli("calibrate creep --scene " + quoted(fs::path(GBM_SCENES) / "creep-small.toml") +
                  " --out " + quoted(out) + " --rounds 1",
              dir);
  INFO(r.err);
  REQUIRE(r.code == 0);
  CHECK(fs::exists(out / "corrosion.toml"));
  CHECK(read_file(out / "corrosion.toml").find("[corrosion]") != std::string::npos);
  CHECK(json_number(r.out, "evaluations") == 1);
  CHECK(json_number(r.out, "runs") == 4);
  CHECK(json_number(r.out, "b2_per_Pa") == Approx(3.5e-8));
  // The paper's B1 makes this specimen fail far too soon: the fit lowers it.
  CHECK(json_number(r.out, "b1_MPa_per_s") < 1.8e-3);
  CHECK(json_number(r.out, "worst_factor") > 1.0);
  std::ifstream csv(out / "calibration-creep.csv");
  std::string line;
  int rows = -1;
  while (std::getline(csv, line)) rows += line.empty() ? 0 : 1;
  CHECK(rows == 4);
}

TEST_CASE(
    "gbm calibrate creep --slurm runs each evaluation's levels as array tasks, fits what "
    "the local run fits, and resumes",
    "[apps][creep][slow]") {
  TempDir dir;
  const std::string args = "calibrate creep --scene " +
                           quoted(fs::path(GBM_SCENES) / "creep-small.toml") + " --rounds 2";
  const Run local = run_cli(args + " --threads 2 --out " + quoted(dir.path / "local"), dir);
  INFO(local.err);
  REQUIRE(local.code == 0);
  // The same, its levels submitted through the stand-in sbatch (each call runs the tasks at once).
  const fs::path out = dir.path / "slurm";
  const std::string command = fake_sbatch_env(dir) + quoted(GBM_CLI) + " " + args +
                              " --slurm --slurm-cpus 1 --out " + quoted(out) + " > " +
                              quoted(dir.path / "slurm.json") + " 2> " +
                              quoted(dir.path / "slurm.err");
  REQUIRE(std::system(command.c_str()) == 0);
  const std::string submitted = read_file(dir.path / "sbatch.log");
  INFO(submitted);
  // Two evaluations of four levels: the second array's tasks number on from the first's.
  CHECK(submitted.find("--wait --parsable --array=0,1,2,3 ") != std::string::npos);
  CHECK(submitted.find("--wait --parsable --array=4,5,6,7 ") != std::string::npos);
  CHECK(read_file(out / "slurm/runs.txt").find("runs/e02-03\n") != std::string::npos);
  const std::string slurm = read_file(dir.path / "slurm.json");
  for (const char* key : {"evaluations", "b1_MPa_per_s", "b2_per_Pa", "worst_factor"}) {
    INFO(key);
    CHECK(json_number(slurm, key) == json_number(local.out, key));
  }
  CHECK(read_file(out / "corrosion.toml") == read_file(dir.path / "local/corrosion.toml"));
  // Run again, it finds every level ended: nothing is submitted, the fit is the same.
  fs::remove(dir.path / "sbatch.log");
  REQUIRE(std::system(command.c_str()) == 0);
  CHECK_FALSE(fs::exists(dir.path / "sbatch.log"));
  CHECK(read_file(out / "corrosion.toml") == read_file(dir.path / "local/corrosion.toml"));
}

TEST_CASE("gbm calibrate creep refuses a scene it cannot set the constants of", "[apps][fast]") {
  TempDir dir;
  // The activation form gives no B1 and B2 to fit.
  const fs::path scene = dir.path / "activation.toml";
  std::string text = read_file(fs::path(GBM_SCENES) / "creep-small.toml");
  const auto at = text.find("[corrosion]\n");
  REQUIRE(at != std::string::npos);
  text = text.substr(0, at);
  text +=
      "[corrosion]\nrate_prefactor = \"1e-3 MPa/s\"\nactivation_volume = \"1e-4 m3/mol\"\n"
      "activation_energy = \"60 kJ/mol\"\nintegrator = \"event\"\n";
  write_file(scene, text);
  const Run r = run_cli(
      "calibrate creep --scene " + quoted(scene) + " --out " + quoted(dir.path / "cal"), dir);
  INFO(r.err);
  CHECK(r.code == 2);
  CHECK(r.err.find("corrosion.b1") != std::string::npos);
  CHECK_FALSE(fs::exists(dir.path / "cal" / "runs"));
}

TEST_CASE("gbm calibrate creep refuses a scene that is not a creep test", "[apps][fast]") {
  TempDir dir;
  const Run r =
      run_cli("calibrate creep --scene " + quoted(fs::path(GBM_SCENES) / "ucs-small.toml") +
                  " --out " + quoted(dir.path / "cal"),
              dir);
  CHECK(r.code == 2);
  CHECK(r.err.find("protocol.kind") != std::string::npos);
}
