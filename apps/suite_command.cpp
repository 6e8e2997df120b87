/// @file suite_command.cpp
/// `gbm suite`: the standard tests as `gbm run` child processes, then the report.

#include "apps/suite_command.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <thread>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "apps/files.hpp"
#include "apps/jobs.hpp"
#include "apps/refuse.hpp"
#include "apps/slurm.hpp"
#include "apps/study_command.hpp"
#include "engine/core/diagnostics.hpp"
#include "engine/geometry/estimate.hpp"
#include "io/json.hpp"
#include "io/scene.hpp"
#include "io/scene_edit.hpp"
#include "suite_scenes.hpp"  // kSuiteScenes, generated at configure time from apps/scenes

namespace gbm::apps {

namespace fs = std::filesystem;

namespace {

[[noreturn]] void refuse(const std::string& key, const std::string& value, const std::string& range,
                         const std::string& message) {
  refuse_option("gbm suite", key, value, range, message);
}

/// The loads of the Fig. 8 sweeps (the tension blocks; docs/corrosion.md, "Fig. 8") and the
/// swept values: B1t at the paper's B2t, B2t at the paper's B1t.
const std::vector<std::string> sweep_loads{"1.8 MPa", "2.2 MPa", "2.6 MPa"};
const std::vector<std::string> sweep_b1{"1e-4 MPa/s", "4.3e-4 MPa/s", "1e-3 MPa/s", "4.3e-3 MPa/s"};
const std::vector<std::string> sweep_b2{"3.5e-9 1/Pa", "3.5e-8 1/Pa", "3.5e-7 1/Pa", "1e-6 1/Pa"};
const std::vector<std::string> ladder_levels{"0.7", "0.8", "0.85", "0.9", "0.95"};
/// The optional triaxial test: the envelope's pressures and the triaxial creep ladder's levels
/// (fractions of the deviatoric strength at 10 MPa).
const std::vector<std::string> triaxial_pressures{"0 MPa", "5 MPa", "10 MPa", "20 MPa", "40 MPa"};
const std::vector<std::string> triaxial_levels{"0.85", "0.9", "0.95"};
/// The optional temperature test's temperatures.
const std::vector<std::string> temperatures{"20 degC", "60 degC", "100 degC"};
/// The optional mineral test's specimens: three grain seeds of the mineral and the one-mineral
/// specimen.
const std::vector<std::string> mineral_seeds{"1", "2", "3"};

/// A run of the suite.
struct Planned {
  std::string test;
  fs::path folder;
  bool finished = false;
  double weight = 1;    ///< estimated cost: the runs go longest first
  bool resume = false;  ///< an interrupted run with a checkpoint of this scene
};

/// The figures of a finished run, from its summary.json (empty when there is none).
nlohmann::json summary_of(const fs::path& folder) {
  const std::string text = read_text(folder / "summary.json");
  if (text.empty()) return nlohmann::json::object();
  try {
    return nlohmann::json::parse(text);
  } catch (const std::exception&) {
    return nlohmann::json::object();
  }
}

double number(const nlohmann::json& s, const char* key) {
  const auto it = s.find(key);
  return it != s.end() && it->is_number() ? it->get<double>() : NAN;
}

std::string time_text(const nlohmann::json& s) {
  if (s.value("failed", false)) return fmt::format("{:.4g} s", number(s, "time_to_failure_s"));
  return fmt::format("no failure in {:.4g} s", number(s, "real_time_s"));
}

/// One line on a finished test, from its runs' summaries.
std::string test_line(const std::string& test, const std::vector<fs::path>& folders) {
  if (folders.empty()) return "";
  if (test == "ucs") {
    const auto s = summary_of(folders[0]);
    return fmt::format("UCS {:.2f} MPa, E {:.2f} GPa, Poisson's ratio {:.3f}", number(s, "ucs_MPa"),
                       number(s, "E_GPa"), number(s, "poisson"));
  }
  if (test == "brazilian")
    return fmt::format("tensile strength {:.2f} MPa", number(summary_of(folders[0]), "bts_MPa"));
  if (test == "tension" || test == "shear")
    return "time to failure " + time_text(summary_of(folders[0]));
  if (test == "temperature") {
    std::string out = "time to failure";
    for (std::size_t i = 0; i < folders.size(); ++i) {
      const auto s = summary_of(folders[i]);
      out += fmt::format("{} {:.0f} degC, humidity {:.2g}: {}", i ? "," : "",
                         number(s, "temperature_K") - 273.15, number(s, "humidity"), time_text(s));
    }
    return out;
  }
  if (test == "intragranular") {
    std::string ucs, cut;
    for (const auto& f : folders) {
      const auto s = summary_of(f);
      ucs += fmt::format("{}{:.1f}", ucs.empty() ? "" : ", ", number(s, "ucs_MPa"));
      if (s.contains("grains_cut"))
        cut += fmt::format("{}{:.0f}", cut.empty() ? "" : ", ", number(s, "grains_cut"));
    }
    return fmt::format("UCS {} MPa (sub-grains, seeds 1-3, then whole grains); grains cut {}", ucs,
                       cut);
  }
  if (test == "minerals") {
    std::string ucs, times;
    for (const auto& f : folders) {
      const auto s = summary_of(f);
      if (s.contains("ucs_MPa"))
        ucs += fmt::format("{}{:.1f}", ucs.empty() ? "" : ", ", number(s, "ucs_MPa"));
      else if (s.contains("failed"))
        times += (times.empty() ? "" : ", ") + time_text(s);
    }
    return fmt::format("UCS {} MPa (minerals, seeds 1-3, then one mineral); creep at 80 %: {}", ucs,
                       times);
  }
  if (test == "triaxial") {
    std::string peaks, times;
    for (const auto& f : folders) {
      const auto s = summary_of(f);
      if (s.contains("peak_axial_stress_MPa"))
        peaks +=
            fmt::format("{}{:.1f}", peaks.empty() ? "" : ", ", number(s, "peak_axial_stress_MPa"));
      else if (s.contains("failed"))
        times += (times.empty() ? "" : ", ") + time_text(s);
    }
    return fmt::format("sigma1 at peak {} MPa; creep at 10 MPa: {}", peaks, times);
  }
  if (test == "ladder") {
    std::string out = "time to failure";
    for (std::size_t i = 0; i < folders.size(); ++i) {
      const auto s = summary_of(folders[i]);
      out += fmt::format("{} {:.0f} %: {}", i ? "," : "", 100 * std::stod(ladder_levels.at(i)),
                         time_text(s));
    }
    return out;
  }
  double lo = INFINITY, hi = 0;
  std::size_t failed = 0;
  for (const auto& f : folders) {
    const auto s = summary_of(f);
    if (!s.value("failed", false)) continue;
    ++failed;
    lo = std::min(lo, number(s, "time_to_failure_s"));
    hi = std::max(hi, number(s, "time_to_failure_s"));
  }
  if (failed == 0) return fmt::format("{} runs, no failure", folders.size());
  return fmt::format("{} runs, {} broke, times to failure from {:.4g} to {:.4g} s", folders.size(),
                     failed, lo, hi);
}

std::string now_text() {
  const std::time_t t = std::time(nullptr);
  char buf[64];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  return buf;
}

/// Draws DIR/report.html with apps/report.py; "" on success, else why not.
std::string draw_report(const fs::path& dir) {
#ifdef GBM_REPORT_SCRIPT
  const std::string script = GBM_REPORT_SCRIPT;
#else
  const std::string script;
#endif
  const std::string python = "/usr/bin/python3";
  std::error_code ec;
  if (script.empty() || !fs::exists(script, ec) || !fs::exists(python, ec))
    return "no report: apps/report.py or /usr/bin/python3 not found";
  const int status = wait_for(spawn(python, {script, dir.string()}, dir / "report.log"));
  if (succeeded(status)) return "";
  return fmt::format("report.py failed ({}; see {})", status_text(status),
                     (dir / "report.log").string());
}

}  // namespace

const std::vector<std::string>& suite_tests() {
  static const std::vector<std::string> names{"ucs",      "brazilian",    "tension",  "shear",
                                              "sweeps",   "ladder",       "triaxial", "temperature",
                                              "minerals", "intragranular"};
  return names;
}

bool optional_suite_test(const std::string& name) {
  return name == "triaxial" || name == "temperature" || name == "minerals" ||
         name == "intragranular";
}

std::string builtin_scene(const std::string& name) {
  for (const auto& [n, text] : kSuiteScenes) {
    if (name == n) return std::string(text);
  }
  refuse("scene", name, "a scene of apps/scenes built into gbm", "no such built-in scene");
}

std::string run_suite(const SuiteOptions& o, const std::string& build, const std::string& exe) {
  using clock = std::chrono::steady_clock;
  const auto start = clock::now();
  const fs::path dir = o.out_dir;

  // Options, before anything is written.
  const auto& all = suite_tests();
  std::vector<std::string> tests;
  std::string names;
  for (const auto& t : all) names += (names.empty() ? "" : ", ") + t;
  for (const auto& t : o.only) {
    if (std::find(all.begin(), all.end(), t) == all.end())
      refuse("--only", t, "a comma-separated list of " + names, "no such test");
  }
  for (const auto& t : all) {
    const bool named = std::find(o.only.begin(), o.only.end(), t) != o.only.end();
    if (named || (o.only.empty() && !optional_suite_test(t))) tests.push_back(t);
  }
  if (o.threads < 0) refuse("--threads", std::to_string(o.threads), ">= 0", "negative threads");
  const int hardware = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const int threads = o.threads > 0 ? o.threads : hardware;
  const std::string mode = o.full ? "full" : "quick";
  if (o.slurm.enabled) check_slurm_options(o.slurm);
  if (o.slurm.enabled && o.gather)
    refuse("--gather", "with --slurm", "one of them",
           "--slurm writes the array, --gather reads it");

  // The scenes: every one validated (and its specimen checked against this machine's memory)
  // before the first run starts.
  const std::string ucs_scene = o.full ? "ucs" : "ucs-small";
  const std::string bz_scene = o.full ? "brazilian" : "brazilian-small";
  const std::string creep_scene = o.full ? "creep-80" : "creep-small";
  // Seconds of one run at one thread, measured on the 2-core machine (docs/suite.md): they only
  // order the runs, longest first, so that the long ones do not end alone.
  const std::map<std::string, double> weight{{"ucs", o.full ? 634.0 : 7.4},
                                             {"brazilian", o.full ? 114.0 : 2.7},
                                             {"tension", 3.9},
                                             {"shear", 22.8},
                                             {"sweeps", 0.7},
                                             {"triaxial", o.full ? 500.0 : 6.0},
                                             {"temperature", o.full ? 500.0 : 2.0},
                                             {"minerals", o.full ? 634.0 : 7.4},
                                             {"intragranular", o.full ? 5000.0 : 30.0}};
  // The ladder by level, 70 to 95 %.
  const std::vector<double> ladder_weight = o.full ? std::vector<double>{680, 1044, 735, 497, 355}
                                                   : std::vector<double>{2.3, 3.3, 2.8, 3.1, 2.6};
  fs::create_directories(dir);
  // The defaults every scene's missing keys take, for the report's settings table.
  write_text(dir / "default-scene.toml", std::string(io::default_scene_text()));
  std::vector<Planned> runs;
  std::map<std::string, std::vector<fs::path>> folders;
  std::vector<fs::path> studies;  // gathered into study.csv and study.md at the end
  nlohmann::ordered_json plan_json = nlohmann::ordered_json::object();
  auto single = [&](const std::string& test, const std::string& scene_name) {
    const std::string text =
        fmt::format("# gbm suite --{}: {} (apps/scenes/{}.toml)\n", mode, test, scene_name) +
        builtin_scene(scene_name);
    const std::string label = fmt::format("gbm suite: {} (apps/scenes/{}.toml)", test, scene_name);
    const io::Scene s = io::parse_scene(text, label);
    geometry::check_size(s.specimen, geometry::physical_memory(), label);
    const fs::path folder = dir / test;
    fs::create_directories(folder);
    std::error_code ec;
    const bool kept = run_ended(folder) && read_text(folder / "scene.toml") == text;
    const bool same = read_text(folder / "scene.toml") == text;
    if (!kept) {
      fs::remove(folder / "summary.json", ec);
      if (!same) fs::remove(folder / "checkpoint.h5", ec);
      write_text(folder / "scene.toml", text);
    }
    runs.push_back({test, folder, kept, weight.at(test),
                    !kept && same && fs::exists(folder / "checkpoint.h5", ec)});
    folders[test].push_back(folder);
    plan_json[test] = {{"scene", "apps/scenes/" + scene_name + ".toml"}, {"folders", {test}}};
  };
  auto study = [&](const std::string& test, const fs::path& sub, const std::string& scene_name,
                   const std::string& knob, const std::vector<std::string>& values,
                   const std::vector<std::string>& sets) {
    StudyOptions so;
    so.scene_text = builtin_scene(scene_name);
    so.scene_label = "apps/scenes/" + scene_name + ".toml";
    so.knob = knob;
    so.values = values;
    so.sets = sets;
    so.out_dir = (dir / sub).string();
    so.threads = 1;
    const StudyPlan p = prepare_study(so, build);
    studies.push_back(dir / sub);
    for (std::size_t i = 0; i < p.runs.size(); ++i) {
      const double w = test == "ladder" ? ladder_weight.at(i) : weight.at(test);
      std::error_code ec;
      runs.push_back({test, p.runs[i], p.finished[i], w,
                      !p.finished[i] && fs::exists(p.runs[i] / "checkpoint.h5", ec)});
      folders[test].push_back(p.runs[i]);
    }
    if (!plan_json.contains(test))
      plan_json[test] = {{"scene", so.scene_label}, {"folders", nlohmann::json::array()}};
    plan_json[test]["folders"].push_back(sub.string());
  };
  for (const auto& test : tests) {
    if (test == "ucs") single(test, ucs_scene);
    if (test == "brazilian") single(test, bz_scene);
    if (test == "tension") single(test, "two-block-tension");
    if (test == "shear") single(test, "two-block-shear");
    if (test == "sweeps") {
      // The coarser zoning of docs/corrosion.md's Fig. 8 (81 sub-contacts on the face), with the
      // exact event integrator: the sweeps measure the law's times, which the coupled scheme
      // the scene ships would round to its 10-cycle intervals of up to 3,000 s.
      for (const auto& load : sweep_loads) {
        const std::string tag = load.substr(0, load.find(' ')) + "MPa";
        const std::vector<std::string> sets{"zoning.max_edge=\"0.6 mm\"",
                                            "protocol.stress=\"" + load + "\"",
                                            "corrosion.integrator=\"event\""};
        study(test, fs::path("sweeps") / ("b1-" + tag), "two-block-tension", "corrosion.b1_tension",
              sweep_b1, sets);
        study(test, fs::path("sweeps") / ("b2-" + tag), "two-block-tension", "corrosion.b2_tension",
              sweep_b2, sets);
      }
    }
    if (test == "ladder") {
      // The lab stopped its 70 % test after 100 h; every level stops there.
      study(test, "ladder", creep_scene, "protocol.stress_fraction", ladder_levels,
            {"protocol.max_time=\"100 h\""});
    }
    if (test == "triaxial") {
      // The strength envelope, and the creep ladder at 10 MPa (docs/protocols.md, "Triaxial").
      study(test, fs::path("triaxial") / "envelope", o.full ? "triaxial" : "triaxial-small",
            "protocol.confining_pressure", triaxial_pressures, {});
      study(test, fs::path("triaxial") / "creep",
            o.full ? "creep-triaxial" : "creep-triaxial-small", "protocol.stress_fraction",
            triaxial_levels, {"protocol.max_time=\"100 h\""});
    }
    if (test == "minerals") {
      // The mineral specimen against the one-mineral default over three grain seeds, and each at
      // 80 % in creep (docs/minerals.md).
      study(test, fs::path("minerals") / "ucs-minerals",
            o.full ? "ucs-minerals" : "ucs-minerals-small", "grains.seed", mineral_seeds, {});
      study(test, fs::path("minerals") / "ucs", o.full ? "ucs" : "ucs-small", "grains.seed",
            mineral_seeds, {});
      study(test, fs::path("minerals") / "creep-minerals",
            o.full ? "creep-minerals" : "creep-minerals-small", "protocol.stress_fraction", {"0.8"},
            {"protocol.max_time=\"100 h\""});
      study(test, fs::path("minerals") / "creep", creep_scene, "protocol.stress_fraction", {"0.8"},
            {"protocol.max_time=\"100 h\""});
    }
    if (test == "intragranular") {
      // Breakable grains against whole ones over three grain seeds (docs/intragranular.md).
      study(test, fs::path("intragranular") / "subgrains",
            o.full ? "ucs-intragranular" : "ucs-intragranular-small", "grains.seed", mineral_seeds,
            {});
      study(test, fs::path("intragranular") / "whole", o.full ? "ucs" : "ucs-small", "grains.seed",
            mineral_seeds, {});
    }
    if (test == "temperature") {
      // The 80 % creep test at three temperatures, and (quick) at half the humidity too
      // (docs/corrosion.md, "Temperature and humidity").
      const std::string scene = o.full ? "creep-temperature" : "creep-temperature-small";
      study(test, fs::path("temperature") / "humidity-1", scene, "corrosion.temperature",
            temperatures, {"protocol.max_time=\"100 h\""});
      if (!o.full)
        study(test, fs::path("temperature") / "humidity-0.5", scene, "corrosion.temperature",
              temperatures, {"protocol.max_time=\"100 h\"", "corrosion.humidity=0.5"});
    }
  }

  // The runs, longest first (a stable sort keeps the tests' order among equals).
  std::vector<std::size_t> order;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    if (!runs[i].finished) order.push_back(i);
  }
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return runs[a].weight > runs[b].weight; });
  if (o.slurm.enabled) {
    // Every run of the suite is a task (a finished one does nothing), longest first; the
    // gathering step is this suite again with --gather.
    std::vector<fs::path> folders_in_order;
    for (const std::size_t i : order) folders_in_order.push_back(runs[i].folder);
    for (const auto& r : runs) {
      if (r.finished) folders_in_order.push_back(r.folder);
    }
    std::vector<std::string> gather{"suite", "--" + mode};
    if (!o.only.empty()) {
      std::string only;
      for (const auto& t : o.only) only += (only.empty() ? "" : ",") + t;
      gather.insert(gather.end(), {"--only", only});
    }
    gather.insert(gather.end(),
                  {"--out", fs::absolute(dir).lexically_normal().string(), "--gather", "--quiet"});
    if (!o.report) gather.push_back("--no-report");
    return write_slurm_array(
        {"gbm-suite", fmt::format("gbm suite --{}", mode), dir, folders_in_order, gather}, o.slurm,
        exe);
  }
  if (o.gather) order.clear();  // the runs have run elsewhere: only their folders are read
  const int at_once = std::max(1, std::min<int>(threads, static_cast<int>(order.size())));
  const int per_run = std::max(1, threads / at_once);
  std::vector<RunJob> jobs;
  std::size_t resumed = 0;
  for (const std::size_t i : order) {
    jobs.push_back({runs[i].folder, per_run, {}, runs[i].resume});
    resumed += runs[i].resume ? 1 : 0;
  }
  std::map<std::string, std::size_t> left;
  for (const auto& r : runs) left[r.test] += r.finished ? 0 : 1;
  std::map<std::string, clock::time_point> test_start;
  std::map<std::string, std::vector<std::string>> failures;
  std::map<std::string, double> run_wall;
  auto say = [&](const std::string& line) {
    if (!o.quiet) std::cerr << "gbm suite: " << line << "\n" << std::flush;
  };
  const std::size_t kept = runs.size() - order.size();
  say(fmt::format("--{}: {} tests, {} runs{}{} in {}, {} at a time, {} thread{} each", mode,
                  tests.size(), runs.size(),
                  kept ? fmt::format(" ({} kept from an earlier suite)", kept) : "",
                  resumed ? fmt::format(" ({} resumed from their checkpoints)", resumed) : "",
                  dir.string(), at_once, per_run, per_run > 1 ? "s" : ""));
  for (const auto& d : studies) gather_study(d.string());
  for (const auto& test : tests) {
    if (left[test] == 0) say(fmt::format("{}: kept: {}", test, test_line(test, folders[test])));
  }
  for (const auto& test : tests) test_start[test] = clock::now();
  run_jobs(exe, jobs, threads, [&](std::size_t k, int status, double seconds) {
    const Planned& r = runs[order[k]];
    run_wall[r.folder.string()] = seconds;
    if (!succeeded(status))
      failures[r.test].push_back(fmt::format("{} ({}; see {})", r.folder.string(),
                                             status_text(status), (r.folder / "run.log").string()));
    if (--left[r.test] > 0) return;
    for (const auto& d : studies) {
      if (d.lexically_relative(dir).begin()->string() == r.test) gather_study(d.string());
    }
    const double wall = std::chrono::duration<double>(clock::now() - test_start[r.test]).count();
    if (failures[r.test].empty())
      say(fmt::format("{}: done in {:.0f} s: {}", r.test, wall,
                      test_line(r.test, folders[r.test])));
    else
      say(fmt::format("{}: {} run{} failed: {}", r.test, failures[r.test].size(),
                      failures[r.test].size() > 1 ? "s" : "", failures[r.test].front()));
  });
  const double wall_s = std::chrono::duration<double>(clock::now() - start).count();

  // suite.json: what ran, with every run's status, cost and place.
  nlohmann::ordered_json j;
  j["format"] = "gbm-suite-1";
  j["mode"] = mode;
  j["build"] = build;
  j["threads"] = threads;
  j["runs_at_once"] = at_once;
  j["threads_per_run"] = per_run;
  j["finished_at"] = now_text();
  j["wall_s"] = io::json_number(wall_s);
  j["tests"] = plan_json;
  nlohmann::ordered_json list = nlohmann::ordered_json::array();
  std::size_t failed = 0;
  for (const auto& r : runs) {
    const auto s = summary_of(r.folder);
    nlohmann::ordered_json e;
    e["test"] = r.test;
    e["folder"] = fs::relative(r.folder, dir).string();
    e["status"] = s.empty()    ? "failed"
                  : o.gather   ? "gathered"
                  : r.finished ? "kept"
                  : r.resume   ? "resumed"
                               : "ok";
    if (s.empty()) ++failed;
    if (s.empty() && o.gather)
      failures[r.test].push_back(fmt::format("{} (no summary.json; see {})", r.folder.string(),
                                             (r.folder / "run.log").string()));
    const auto it = run_wall.find(r.folder.string());
    e["suite_wall_s"] = it != run_wall.end() ? io::json_number(it->second) : io::Json();
    e["wall_s"] = s.contains("wall_s") ? s["wall_s"] : nlohmann::json();
    e["cycles"] = s.contains("cycles") ? s["cycles"] : nlohmann::json();
    e["threads"] = s.contains("threads") ? s["threads"] : nlohmann::json();
    list.push_back(e);
  }
  j["runs"] = list;
  write_text(dir / "suite.json", io::json_text(j));

  std::string out = fmt::format("gbm suite --{}: {} runs ({} failed) in {:.0f} s; folder {}\n",
                                mode, runs.size(), failed, wall_s, dir.string());
  if (o.report) {
    const std::string note = draw_report(dir);
    if (note.empty())
      out += fmt::format("report: {}\n", (dir / "report.html").string());
    else
      out += note + "\n";
    say(note.empty() ? "report: " + (dir / "report.html").string() : note);
  }
  if (failed > 0) {
    std::string what;
    for (const auto& [test, list_of] : failures)
      for (const auto& f : list_of) what += "\n  " + f;
    throw std::runtime_error(
        fmt::format("{} of {} runs of the suite failed:{}\n{}", failed, runs.size(), what, out));
  }
  return out;
}

}  // namespace gbm::apps
