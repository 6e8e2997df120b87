// Tests of `gbm study`, run as a separate process on the tiny UCS scene.

#include <cmath>
#include <string>

#include <catch2/catch.hpp>

#include "tests/apps/cli_helpers.hpp"

namespace {

using namespace gbm::test;

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line))
    if (!line.empty()) out.push_back(line);
  return out;
}

/// Field k of a CSV line without quoted commas.
std::string field(const std::string& line, std::size_t k) {
  std::size_t start = 0;
  for (std::size_t i = 0; i < k; ++i) start = line.find(',', start) + 1;
  const std::string f = line.substr(start, line.find(',', start) - start);
  return f.size() >= 2 && f.front() == '"' ? f.substr(1, f.size() - 2) : f;
}

std::size_t column(const std::string& header, const std::string& name) {
  std::istringstream in(header);
  std::string f;
  for (std::size_t k = 0; std::getline(in, f, ','); ++k)
    if (f == name) return k;
  return std::string::npos;
}

}  // namespace

TEST_CASE("gbm study sweeps a key, tabulates cost against error, and resumes", "[apps][slow]") {
  TempDir dir;
  const fs::path scene = dir.path / "tiny.toml";
  const fs::path out = dir.path / "study";
  write_file(scene, tiny_ucs);
  const std::string args = "study " + quoted(scene) +
                           " --knob protocol.strain_rate --values '4e-6,2e-6 1/s' --out " +
                           quoted(out) + " --threads 2 --jobs 2";
  const Run r = run_cli(args, dir);
  INFO(r.err);
  REQUIRE(r.code == 0);
  for (const char* file : {"study.json", "study.csv", "study.md", "runs/00/scene.toml",
                           "runs/00/summary.json", "runs/01/summary.json", "runs/01/run.log"}) {
    INFO(file);
    CHECK(fs::exists(out / file));
  }
  // Each run's scene holds its value; the rest of the scene is the tiny one.
  const std::string first = read_file(out / "runs/00/scene.toml");
  const auto at = first.find("\nstrain_rate = ");
  REQUIRE(at != std::string::npos);
  CHECK(std::stod(first.substr(at + 15)) == 4e-6);  // a number, written exactly
  CHECK(read_file(out / "runs/01/scene.toml").find("strain_rate = '2e-6 1/s'") !=
        std::string::npos);
  CHECK(read_file(out / "runs/01/scene.toml").find("name = 'tiny-ucs'") != std::string::npos);

  const auto csv = lines_of(read_file(out / "study.csv"));
  REQUIRE(csv.size() == 3);
  const std::size_t ucs = column(csv[0], "ucs_MPa");
  const std::size_t ucs_error = column(csv[0], "ucs_MPa_error_percent");
  const std::size_t cycles = column(csv[0], "cycles");
  const std::size_t reference = column(csv[0], "reference");
  REQUIRE(ucs != std::string::npos);
  REQUIRE(ucs_error != std::string::npos);
  CHECK(field(csv[1], 0) == "4e-6");
  CHECK(field(csv[1], 1) == "ok");
  CHECK(field(csv[2], reference) == "1");  // the last value by default
  CHECK(std::stod(field(csv[2], ucs_error)) == 0.0);
  // The error is the relative difference of the two runs' results, in per cent.
  const double fast = std::stod(field(csv[1], ucs)), slow = std::stod(field(csv[2], ucs));
  CHECK(std::stod(field(csv[1], ucs_error)) == Approx(100.0 * (fast - slow) / slow).epsilon(1e-4));
  // Half the rate takes more cycles; the summary's figures are the table's.
  CHECK(std::stod(field(csv[2], cycles)) > std::stod(field(csv[1], cycles)));
  const std::string summary = read_file(out / "runs/01/summary.json");
  CHECK(json_number(summary, "ucs_MPa") == Approx(slow).epsilon(1e-5));
  const std::string md = read_file(out / "study.md");
  CHECK(md.find("| protocol.strain_rate | cycles | wall (s) | memory (MiB) | UCS (MPa)") !=
        std::string::npos);
  CHECK(md.find("| 2e-6 1/s *") != std::string::npos);
  CHECK(r.out == md);

  // Again: both runs are kept, and the table is the same.
  const Run again = run_cli(args, dir);
  REQUIRE(again.code == 0);
  CHECK(again.err.find("1/2 protocol.strain_rate = 4e-6: kept from an earlier run") !=
        std::string::npos);
  CHECK(lines_of(read_file(out / "study.csv")) == csv);
}

TEST_CASE("gbm study checks every scene of the sweep before running any", "[apps][fast]") {
  TempDir dir;
  const fs::path scene = dir.path / "tiny.toml";
  write_file(scene, tiny_ucs);
  struct Case {
    std::string args, expect;
  };
  for (const Case& c :
       std::vector<Case>{{"--knob grains.count --values 20,0", "grains.count"},
                         {"--knob grains.colour --values 1,2", "grains.colour"},
                         {"--knob protocol.strain_rate --values '1e-6 m'", "protocol.strain_rate"},
                         {"--knob grains.count.x --values 1", "not a table"},
                         {"--knob 'grains..count' --values 1", "empty part"},
                         {"--knob grains.count --values 20,20", "listed twice"},
                         {"--knob grains.count --values 20,30 --reference 40", "--reference"},
                         {"--knob grains.count", "--values"},
                         {"--knob grains.count --values 20 --set nonsense", "--set"}}) {
    INFO(c.args);
    const fs::path out = dir.path / "study";
    const Run r = run_cli("study " + quoted(scene) + " " + c.args + " --out " + quoted(out), dir);
    CHECK(r.code == 2);
    CHECK(r.err.find(c.expect) != std::string::npos);
    CHECK_FALSE(fs::exists(out / "runs"));
  }
}

TEST_CASE("gbm study --slurm writes a job array and its gathering step", "[apps][fast]") {
  TempDir dir;
  const fs::path scene = dir.path / "tiny.toml";
  const fs::path out = dir.path / "study";
  write_file(scene, tiny_ucs);
  const Run r = run_cli("study " + quoted(scene) +
                            " --knob grains.count --values 20,30,40 --slurm --slurm-cpus 8"
                            " --slurm-time 02:00:00 --slurm-partition compute --out " +
                            quoted(out),
                        dir);
  INFO(r.err);
  REQUIRE(r.code == 0);
  CHECK_FALSE(fs::exists(out / "runs/00/summary.json"));  // nothing ran
  const std::string array = read_file(out / "slurm/array.sbatch");
  const std::string gather = read_file(out / "slurm/gather.sbatch");
  const std::string submit = read_file(out / "slurm/submit.sh");
  const std::string root = fs::absolute(out).lexically_normal().string();
  CHECK(array.rfind("#!/bin/bash\n", 0) == 0);
  for (const std::string& line :
       {std::string("#SBATCH --array=0-2\n"), std::string("#SBATCH --cpus-per-task=8\n"),
        std::string("#SBATCH --time=02:00:00\n"), std::string("#SBATCH --partition=compute\n"),
        "root='" + root + "'\n", std::string("run=\"$root/${runs[$SLURM_ARRAY_TASK_ID]}\"\n"),
        std::string(" run \"$run/scene.toml\" --out \"$run\" --threads \"$threads\" --quiet"),
        std::string(" run --resume \"$run\" --threads \"$threads\" --quiet")}) {
    INFO(line);
    CHECK(array.find(line) != std::string::npos);
  }
  CHECK(read_file(out / "slurm/runs.txt") == "runs/00\nruns/01\nruns/02\n");
  CHECK(array.find("'" + fs::canonical(GBM_CLI).string() + "' run") != std::string::npos);
  CHECK(gather.find(" 'study' '--gather' '--out' '" + root + "'\n") != std::string::npos);
  CHECK(submit.find("array=$(sbatch --parsable --array=\"$todo\" slurm/array.sbatch)\n") !=
        std::string::npos);
  CHECK(submit.find("--dependency=\"afterany:${array%%;*}\" slurm/gather.sbatch\n") !=
        std::string::npos);
  // Every scene of the array exists and holds its value.
  for (int i = 0; i < 3; ++i) {
    const std::string text = read_file(out / ("runs/0" + std::to_string(i) + "/scene.toml"));
    CHECK(text.find("count = " + std::to_string(20 + 10 * i)) != std::string::npos);
  }
  // Gathering before the runs: a table of runs without results, not an error.
  const Run g = run_cli("study --gather --out " + quoted(out), dir);
  CHECK(g.code == 0);
  CHECK(read_file(out / "study.csv").find("no summary.json") != std::string::npos);
}

TEST_CASE("gbm study runs a creep ladder, and the ladder and creep plots draw it",
          "[apps][creep]") {
  TempDir dir;
  const fs::path out = dir.path / "ladder";
  const Run r = run_cli("study " + quoted(fs::path(GBM_SCENES) / "creep-small.toml") +
                            " --knob protocol.stress_fraction --values 0.8,0.95 --threads 2 "
                            "--jobs 2 --out " +
                            quoted(out),
                        dir);
  INFO(r.err);
  REQUIRE(r.code == 0);
  // The table has the creep results: the time to failure falls with the stress.
  CHECK(r.out.find("time to failure (s)") != std::string::npos);
  const std::string low = read_file(out / "runs" / "00" / "summary.json");
  const std::string high = read_file(out / "runs" / "01" / "summary.json");
  CHECK(json_number(low, "time_to_failure_s") > json_number(high, "time_to_failure_s"));
  // Both creep (compression grows) over the middle of their hold. The 150 grains are too few for
  // the rates to order by stress: at 95 % the specimen fails after 8 steps with 30 times less
  // creep strain than at 80 %; on the default specimen they do (docs/corrosion.md, Table 3).
  CHECK(json_number(low, "mean_axial_strain_rate_per_s") > 0);
  CHECK(json_number(high, "mean_axial_strain_rate_per_s") > 0);
  if (!fs::exists("/usr/bin/python3")) {
    GBM_SKIP("/usr/bin/python3 is missing: the figures were not drawn");
    return;
  }
  const std::string python = "/usr/bin/python3 ";
  const std::string ladder = python + quoted(fs::path(GBM_APPS) / "plot_ladder.py") + " " +
                             quoted(out) + " > " + quoted(dir.path / "ladder.txt") + " 2>&1";
  CHECK(std::system(ladder.c_str()) == 0);
  CHECK(fs::file_size(out / "ladder.png") > 10000);
  const std::string creep = python + quoted(fs::path(GBM_APPS) / "plot_results.py") + " " +
                            quoted(out / "runs" / "00") + " > " + quoted(dir.path / "plot.txt") +
                            " 2>&1";
  CHECK(std::system(creep.c_str()) == 0);
  CHECK(fs::file_size(out / "runs" / "00" / "creep.png") > 10000);
}

TEST_CASE("gbm study sweeps B2 on the two blocks, and plot_sweeps.py draws Fig. 8",
          "[apps][creep]") {
  TempDir dir;
  const fs::path out = dir.path / "b2";
  const Run r = run_cli("study " + quoted(fs::path(GBM_SCENES) / "two-block-tension.toml") +
                            " --knob corrosion.b2_tension --values '\"3.5e-8 1/Pa\",\"3.5e-7 "
                            "1/Pa\",\"1e-6 1/Pa\"' --set 'zoning.max_edge=\"0.6 mm\"' "
                            "--set 'corrosion.integrator=\"event\"' --threads 2 "
                            "--jobs 2 --out " +
                            quoted(out),
                        dir);
  INFO(r.err);
  REQUIRE(r.code == 0);
  // A stronger stress dependence of the rate fails the blocks sooner (the paper's Fig. 8b).
  double previous = HUGE_VAL;
  for (const char* run : {"00", "01", "02"}) {
    const double t =
        json_number(read_file(out / "runs" / run / "summary.json"), "time_to_failure_s");
    CHECK(t > 0);
    CHECK(t < previous);
    previous = t;
  }
  if (!fs::exists("/usr/bin/python3")) {
    GBM_SKIP("/usr/bin/python3 is missing: the figures were not drawn");
    return;
  }
  const std::string plot = "/usr/bin/python3 " + quoted(fs::path(GBM_APPS) / "plot_sweeps.py") +
                           " " + quoted(dir.path / "fig8.png") + " " +
                           quoted(fs::path("2.2 MPa=" + out.string())) + " > " +
                           quoted(dir.path / "plot.txt") + " 2>&1";
  CHECK(std::system(plot.c_str()) == 0);
  CHECK(fs::file_size(dir.path / "fig8.png") > 10000);
  // The two grains' shared face (Fig. 9): its stresses, breakage order and crack front.
  const std::string face = "/usr/bin/python3 " + quoted(fs::path(GBM_APPS) / "plot_results.py") +
                           " " + quoted(out / "runs" / "02") + " > " +
                           quoted(dir.path / "face.txt") + " 2>&1";
  CHECK(std::system(face.c_str()) == 0);
  CHECK(read_file(dir.path / "face.txt").find("face.png") != std::string::npos);
  CHECK(fs::file_size(out / "runs" / "02" / "face.png") > 10000);
}

TEST_CASE("gbm study sweeps the confining pressure and fits the strength envelope",
          "[apps][slow]") {
  TempDir dir;
  const fs::path scene = dir.path / "tiny.toml";
  const fs::path out = dir.path / "envelope";
  // The tiny UCS under the lateral servo from the onset of dilatancy, so that each pressure
  // reaches a peak.
  write_file(scene,
             std::string(tiny_ucs) +
                 "post_peak = \"lateral\"\nlateral_from = \"0 MPa\"\n"
                 "lateral_rate = \"2e-7 1/s\"\nlateral_limit = 0.004\nstrain_limit = 0.04\n");
  const Run r = run_cli("study " + quoted(scene) +
                            " --knob protocol.confining_pressure --values '0 MPa,5 MPa,10 MPa' "
                            "--reference '0 MPa' --out " +
                            quoted(out) + " --threads 2 --jobs 2",
                        dir);
  INFO(r.err);
  REQUIRE(r.code == 0);
  const std::string md = read_file(out / "study.md");
  CHECK(md.find("sigma1 at peak (MPa)") != std::string::npos);
  CHECK(md.find("Mohr-Coulomb, sigma1 = ") != std::string::npos);
  CHECK(md.find("Hoek-Brown (intact") != std::string::npos);
  const std::string envelope = read_file(out / "envelope.json");
  INFO(envelope);
  // The strength rises with the pressure: a friction angle of a rock, and sigma1 of each run.
  const double phi = json_number(envelope, "friction_angle_deg");
  CHECK(phi > 15.0);
  CHECK(phi < 65.0);
  CHECK(json_number(envelope, "m_i") > 1.0);
  const double s0 = json_number(read_file(out / "runs/00/summary.json"), "peak_axial_stress_MPa");
  const double s10 = json_number(read_file(out / "runs/02/summary.json"), "peak_axial_stress_MPa");
  CHECK(s10 > s0 + 20.0);
  CHECK(json_number(read_file(out / "runs/02/summary.json"), "confining_pressure_MPa") == 10.0);
  // The envelope's figure, where Debian's matplotlib is there to draw it.
  if (fs::exists("/usr/bin/python3")) {
    CHECK(fs::exists(out / "envelope.png"));
    CHECK(fs::exists(out / "study.png"));
  }
}
