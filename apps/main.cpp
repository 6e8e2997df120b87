/// @file main.cpp
/// The gbm command line: `gbm tessellate`, `gbm run`, `gbm calibrate`, `gbm study`, `gbm scene`,
/// `gbm suite`, `gbm info`.

#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include "apps/calibrate_command.hpp"
#include "apps/calibrate_creep_command.hpp"
#include "apps/ranks.hpp"
#include "apps/run_command.hpp"
#include "apps/slurm.hpp"
#include "apps/study_command.hpp"
#include "apps/suite_command.hpp"
#include "apps/tessellate_command.hpp"
#include "build_id.hpp"  // GBM_BUILD, generated at build time
#include "engine/core/diagnostics.hpp"
#include "engine/geometry/estimate.hpp"
#include "engine/solver/solver.hpp"
#include "io/scene.hpp"
#ifdef GBM_WITH_MPI
#include "engine/mpi/mpi_communicator.hpp"
#endif

namespace {

constexpr const char* build = GBM_BUILD;

/// The scene, refused when its specimen cannot be built here (engine/geometry/estimate.hpp).
gbm::io::Scene checked(gbm::io::Scene s) {
  gbm::geometry::check_size(s.specimen, gbm::geometry::physical_memory(), s.source);
  return s;
}

gbm::io::Scene scene_from(const std::string& path) {
  return checked(path.empty() ? gbm::io::default_scene() : gbm::io::load_scene(path));
}

/// This executable's path, for the commands that start `gbm run`s.
std::string self_exe(const char* argv0) {
  std::error_code ec;
  std::string exe = std::filesystem::read_symlink("/proc/self/exe", ec).string();
  return ec || exe.empty() ? std::string(argv0) : exe;
}

/// A scene file's text (the built-in default's when the path is empty).
std::string read_scene_text(const std::string& path) {
  if (path.empty()) return std::string(gbm::io::default_scene_text());
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// The options of a command that can write a Slurm job array instead of running (apps/slurm.hpp).
void add_slurm_options(CLI::App& c, gbm::apps::SlurmOptions& o) {
  c.add_flag("--slurm", o.enabled,
             "write a Slurm job array and its gathering step instead of running");
  c.add_option("--slurm-cpus", o.cpus, "cores per array task")->capture_default_str();
  c.add_option("--slurm-time", o.time, "time limit per array task")->capture_default_str();
  c.add_option("--slurm-partition", o.partition, "Slurm partition");
}

}  // namespace

int command_line(int argc, char** argv) {
  CLI::App app{"gbm: grain-based discrete-element modelling of rock"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("gbm ") + build);

  std::string scene_path;
  std::string out_dir = "out";
  bool no_write = false;
  auto* tessellate =
      app.add_subcommand("tessellate", "build, regularise and zone the specimen's grains");
  tessellate->add_option("scene", scene_path,
                         "scene file (TOML); the built-in default when omitted");
  tessellate->add_option("--out", out_dir, "output folder for geometry.h5 and geometry.xdmf")
      ->capture_default_str();
  tessellate->add_flag("--no-write", no_write, "print the summary only");

  bool print_default = false;
  std::string check_path;
  auto* scene = app.add_subcommand("scene", "print the default scene, or check a scene file");
  scene->add_flag("--default", print_default, "print the built-in default scene");
  scene->add_option("file", check_path, "scene file to validate");

  std::string run_scene_path;
  std::string run_out = "out/run";
  int run_threads = -1;
  bool quiet = false;
  auto* run = app.add_subcommand(
      "run", "run the scene's laboratory test ([protocol]: ucs, brazilian, creep)");
  run->add_option("scene", run_scene_path, "scene file (TOML); the built-in default when omitted");
  run->add_option("--out", run_out, "run folder: results.h5, series.csv, XDMF, summary.json")
      ->capture_default_str();
  run->add_option("--threads", run_threads, "worker threads (overrides [solver] threads)");
  run->add_flag("--quiet", quiet, "no progress lines on stderr");
  std::string resume_dir;
  double checkpoint_s = 600;
  run->add_option("--resume", resume_dir,
                  "continue the interrupted run of folder DIR from its checkpoint.h5");
  run->add_option("--checkpoint", checkpoint_s,
                  "wall seconds between checkpoints of a creep test (0: none)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);

  std::string cal_ucs = "apps/scenes/ucs-small.toml";
  std::string cal_bz = "apps/scenes/brazilian-small.toml";
  std::string cal_full_ucs = "apps/scenes/ucs.toml";
  std::string cal_full_bz = "apps/scenes/brazilian.toml";
  bool cal_no_full = false;
  std::string cal_out = "out/calibration";
  int cal_rounds = 3;
  int cal_threads = -1;
  gbm::protocols::CalibrationTargets targets;
  double target_e_gpa = targets.young * 1e-9, target_ucs_mpa = targets.ucs * 1e-6,
         target_bts_mpa = targets.bts * 1e-6;
  auto* calibrate = app.add_subcommand(
      "calibrate", "search grain and contact parameters for target E, UCS and Brazilian strength");
  calibrate->add_option("--ucs-scene", cal_ucs, "small UCS scene (its material is the start)")
      ->capture_default_str();
  calibrate->add_option("--brazilian-scene", cal_bz, "small Brazilian scene")
      ->capture_default_str();
  calibrate
      ->add_option("--full-ucs-scene", cal_full_ucs,
                   "UCS scene of the last stage, from the small stage's material")
      ->capture_default_str();
  calibrate->add_option("--full-brazilian-scene", cal_full_bz, "Brazilian scene of the last stage")
      ->capture_default_str();
  calibrate->add_flag("--no-full", cal_no_full, "the small stage only");
  calibrate->add_option("--out", cal_out, "folder for calibration.csv and material.toml")
      ->capture_default_str();
  calibrate->add_option("--rounds", cal_rounds, "rounds of the three searches")
      ->capture_default_str();
  calibrate->add_option("--E", target_e_gpa, "target Young's modulus (GPa)")->capture_default_str();
  calibrate->add_option("--ucs", target_ucs_mpa, "target UCS (MPa)")->capture_default_str();
  calibrate
      ->add_option("--bts", target_bts_mpa,
                   "target Brazilian strength (MPa); 0: none, E and UCS only")
      ->capture_default_str();
  calibrate->add_option("--threads", cal_threads, "worker threads (overrides [solver] threads)");
  gbm::apps::SlurmOptions cal_slurm;
  add_slurm_options(*calibrate, cal_slurm);
  std::string creep_scene = "apps/scenes/creep-small.toml";
  std::string creep_out = "out/calibration-creep";
  gbm::protocols::CreepCalibrationSpec creep_spec;
  auto* cal_creep = calibrate->add_subcommand(
      "creep",
      "fit the corrosion constants B1 and B2 to the lab's times to failure (event "
      "integrator)");
  cal_creep->add_option("--scene", creep_scene, "creep scene whose levels are run")
      ->capture_default_str();
  cal_creep->add_option("--out", creep_out, "folder for calibration-creep.csv and corrosion.toml")
      ->capture_default_str();
  cal_creep
      ->add_option("--rounds", creep_spec.max_evaluations,
                   "most values of B2 tried (each runs every level)")
      ->capture_default_str();
  cal_creep
      ->add_option("--tolerance", creep_spec.tolerance,
                   "stop once every level is within this factor of the lab's time")
      ->capture_default_str();
  cal_creep->add_option("--b2", creep_spec.b2, "first B2 (1/Pa)")->capture_default_str();
  cal_creep->add_option("--threads", cal_threads,
                        "threads in all, shared by the levels that run at once (default: the "
                        "scene's [solver] threads, else all cores)");
  gbm::apps::SlurmOptions creep_slurm;
  add_slurm_options(*cal_creep, creep_slurm);

  gbm::apps::StudyOptions study_options;
  auto* study = app.add_subcommand(
      "study", "sweep one scene key and tabulate cost (cycles, time, memory) against error");
  study->add_option("scene", study_options.scene_path,
                    "scene file (TOML); the built-in default when omitted");
  study->add_option("--knob", study_options.knob, "dotted scene key to sweep, e.g. grains.count");
  study->add_option("--values", study_options.values, "its values, comma-separated")
      ->delimiter(',');
  study->add_option("--set", study_options.sets, "KEY=VALUE set in every run (repeatable)");
  study->add_option("--reference", study_options.reference,
                    "the value errors are relative to (default: the last)");
  study->add_option("--out", study_options.out_dir, "study folder")->capture_default_str();
  study->add_option("--threads", study_options.threads, "threads in all (default: all cores)");
  study->add_option("--jobs", study_options.jobs, "runs at a time (default: threads / 2)");
  add_slurm_options(*study, study_options.slurm);
  study->add_flag("--gather", study_options.gather,
                  "rebuild the table of the study folder --out from its runs");

  gbm::apps::SuiteOptions suite_options;
  bool suite_quick = false;
  bool suite_no_report = false;
  auto* suite = app.add_subcommand(
      "suite",
      "run the standard tests on the default material (UCS, Brazilian, two-block tension and "
      "shear creep, the B1/B2 sweeps, the creep ladder) and write report.html");
  auto* quick_flag =
      suite->add_flag("--quick", suite_quick, "small specimens, a few minutes (the default)");
  suite
      ->add_flag("--full", suite_options.full,
                 "the 5,300-grain cylinder and the 1,325-grain disc (hours)")
      ->excludes(quick_flag);
  suite
      ->add_option("--out", suite_options.out_dir, "suite folder: one folder per test, report.html")
      ->capture_default_str();
  suite->add_option("--threads", suite_options.threads, "threads in all (default: all cores)");
  suite
      ->add_option("--only", suite_options.only,
                   "tests to run, comma-separated (of ucs, brazilian, tension, shear, sweeps, "
                   "ladder; and triaxial, temperature, minerals and intragranular, which run only "
                   "when named)")
      ->delimiter(',');
  suite->add_flag("--quiet", suite_options.quiet, "no progress lines on stderr");
  suite->add_flag("--no-report", suite_no_report, "run the tests, write suite.json, no report");
  add_slurm_options(*suite, suite_options.slurm);
  suite->add_flag("--gather", suite_options.gather,
                  "run nothing: write suite.json and the report of the suite folder --out from "
                  "its runs (the gathering step of --slurm)");

  auto* info = app.add_subcommand("info", "print the version and build");

  CLI11_PARSE(app, argc, argv);
  const bool rank0 = gbm::apps::job_ranks().rank == 0;
  try {
    if (gbm::apps::job_ranks().many() && !*run) {
      throw gbm::InputError(gbm::Diagnostic{
          "", 0, 0, "mpirun", std::to_string(gbm::apps::job_ranks().size) + " ranks", "", "gbm run",
          "only gbm run spreads one model over ranks (docs/scaling.md)"});
    }
    if (*tessellate) {
      const auto s = scene_from(scene_path);
      std::cout << gbm::apps::run_tessellate(s, no_write ? std::string() : out_dir, build)
                << std::flush;
    } else if (*run) {
      if (!resume_dir.empty()) {
        std::cout << gbm::apps::resume_run(resume_dir, build, run_threads, !quiet, checkpoint_s)
                  << std::flush;
      } else {
        const auto s = scene_from(run_scene_path);
        gbm::apps::RunCheckpoints c;
        c.interval_s = checkpoint_s;
        std::cout << gbm::apps::run_scene(s, run_out, build, run_threads, !quiet, c) << std::flush;
      }
    } else if (*calibrate && *cal_creep) {
      gbm::apps::CreepCalibrationJob job;
      job.scene = scene_from(creep_scene);
      job.scene_text = read_scene_text(creep_scene);
      job.out_dir = creep_out;
      job.threads = cal_threads >= 0 ? cal_threads : job.scene.solver.threads;
      job.slurm = creep_slurm;
      job.exe = self_exe(argv[0]);
      // The first runs use the scene's B1 (any B1 does: the times scale as 1/B1).
      if (job.scene.creep.corrosion.law.b1_tension > 0)
        creep_spec.b1 = job.scene.creep.corrosion.law.b1_tension;
      std::cout << gbm::apps::run_calibrate_creep(job, creep_spec) << std::flush;
    } else if (*calibrate && cal_slurm.enabled) {
      // The search is sequential (each run waits on the one before): the whole calibration goes
      // to one node as one job, this command line without --slurm.
      gbm::apps::check_slurm_options(cal_slurm);
      scene_from(cal_ucs);
      scene_from(cal_bz);
      if (!cal_no_full) {
        scene_from(cal_full_ucs);
        scene_from(cal_full_bz);
      }
      auto absolute = [](const std::string& p) {
        return std::filesystem::absolute(p).lexically_normal().string();
      };
      std::vector<std::string> args{"calibrate",
                                    "--ucs-scene",
                                    absolute(cal_ucs),
                                    "--brazilian-scene",
                                    absolute(cal_bz),
                                    "--out",
                                    absolute(cal_out),
                                    "--rounds",
                                    std::to_string(cal_rounds),
                                    "--E",
                                    fmt::format("{:.17g}", target_e_gpa),
                                    "--ucs",
                                    fmt::format("{:.17g}", target_ucs_mpa),
                                    "--bts",
                                    fmt::format("{:.17g}", target_bts_mpa)};
      if (cal_no_full)
        args.push_back("--no-full");
      else
        args.insert(args.end(), {"--full-ucs-scene", absolute(cal_full_ucs),
                                 "--full-brazilian-scene", absolute(cal_full_bz)});
      std::cout << gbm::apps::write_slurm_job({"gbm-calibrate", "gbm calibrate", cal_out, args},
                                              cal_slurm, self_exe(argv[0]))
                << std::flush;
    } else if (*calibrate) {
      targets.young = target_e_gpa * 1e9;
      targets.ucs = target_ucs_mpa * 1e6;
      targets.bts = target_bts_mpa * 1e6;
      std::vector<gbm::apps::CalibrationStage> stages;
      stages.push_back({"small", scene_from(cal_ucs), scene_from(cal_bz)});
      if (!cal_no_full)
        stages.push_back({"full", scene_from(cal_full_ucs), scene_from(cal_full_bz)});
      std::cout << gbm::apps::run_calibrate(stages, targets, cal_rounds, cal_out, cal_threads)
                << std::flush;
    } else if (*scene) {
      if (print_default || check_path.empty()) {
        std::cout << gbm::io::default_scene_text();
      } else {
        const auto s = scene_from(check_path);
        std::cout << check_path << ": valid scene \"" << s.name << "\"\n";
      }
    } else if (*study) {
      const std::string exe = self_exe(argv[0]);
      std::cout << gbm::apps::run_study(study_options, build, exe) << std::flush;
    } else if (*suite) {
      suite_options.report = !suite_no_report;
      const std::string exe = self_exe(argv[0]);
      std::cout << gbm::apps::run_suite(suite_options, build, exe) << std::flush;
    } else if (*info) {
      std::cout << "gbm " << build << "\n";
#ifdef GBM_WITH_MPI
      std::cout << "mpi: on (mpirun -np N gbm run SCENE spreads one model over N ranks)\n";
#else
      std::cout << "mpi: off (bash scripts/setup.sh --with-mpi, then rebuild)\n";
#endif
    }
  } catch (const gbm::InputError& e) {
    // These three are met by every rank alike (the ranks agree on the cycle's checks): rank 0
    // reports them.
    if (rank0) std::cerr << "gbm: invalid input:\n" << e.what() << "\n";
    return 2;
  } catch (const gbm::solver::SolverError& e) {
    if (rank0) std::cerr << "gbm: the run stopped: " << e.what() << "\n";
    return 4;
  } catch (const gbm::protocols::Interrupted& e) {
    // Every rank stopped at the same record (apps/run_command.hpp).
    if (rank0) std::cerr << "gbm: " << e.what() << "\n";
    return 128 + gbm::apps::stop_signal();
  } catch (const gbm::GeometryError& e) {
    if (rank0) std::cerr << "gbm: geometry error: " << e.what() << "\n";
    return 3;
  } catch (const std::exception& e) {
    if (!gbm::apps::job_ranks().many()) {
      std::cerr << "gbm: error: " << e.what() << "\n";
      return 1;
    }
    // One rank alone (a file it could not write): the others would wait for it forever.
    std::cerr << "gbm: error on rank " << gbm::apps::job_ranks().rank << ": " << e.what() << "\n";
#ifdef GBM_WITH_MPI
    gbm::mpi::Session::abort(1);
#endif
    return 1;
  }
  return 0;
}

int main(int argc, char** argv) {
#ifdef GBM_WITH_MPI
  // Started by mpirun: one model over the job's ranks (apps/ranks.hpp). The communicator goes
  // before MPI_Finalize.
  std::unique_ptr<gbm::mpi::Session> session;
  struct Release {
    ~Release() { gbm::apps::job_ranks() = {}; }
  } release;
  if (gbm::mpi::launched_by_mpirun()) {
    try {
      session = std::make_unique<gbm::mpi::Session>(&argc, &argv);
    } catch (const std::exception& e) {
      std::cerr << "gbm: " << e.what() << "\n";
      return 1;
    }
    auto& ranks = gbm::apps::job_ranks();
    ranks.rank = session->rank();
    ranks.size = session->size();
    if (ranks.many()) ranks.communicator = gbm::mpi::world();
    if (ranks.rank != 0) std::cout.setstate(std::ios::failbit);  // rank 0 prints the summary
  }
  return command_line(argc, argv);  // `release` drops the communicator, then the session ends
#else
  return command_line(argc, argv);
#endif
}
