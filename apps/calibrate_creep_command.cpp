/// @file calibrate_creep_command.cpp
/// `gbm calibrate creep`.

#include "apps/calibrate_creep_command.hpp"
#include "apps/batch.hpp"
#include "apps/files.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <thread>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "engine/core/diagnostics.hpp"
#include "engine/protocols/creep_spec.hpp"
#include "io/json.hpp"
#include "io/scene_edit.hpp"

namespace gbm::apps {

namespace {

namespace fs = std::filesystem;

/// The figures of a run's summary.json; an empty object when there is none.
nlohmann::json summary_of(const fs::path& folder) {
  try {
    return nlohmann::json::parse(read_text(folder / "summary.json"));
  } catch (const std::exception&) {
    return nlohmann::json::object();
  }
}

}  // namespace

std::string run_calibrate_creep(const CreepCalibrationJob& job,
                                const protocols::CreepCalibrationSpec& spec) {
  const io::Scene& scene = job.scene;
  if (scene.protocol != io::Scene::Protocol::creep) {
    throw InputError({Diagnostic{scene.source, 0, 0, "protocol.kind", "", "", "\"creep\"",
                                 "gbm calibrate creep needs a creep scene"}});
  }
  if (job.slurm.enabled) check_slurm_options(job.slurm);
  const fs::path dir = job.out_dir;
  // Each level of each evaluation is a `gbm run` of the scene with the constants of both modes,
  // the exact event integrator, its stress fraction (the held stress removed), the longest hold a
  // scene may ask for (1e12 s: with the event integrator time costs nothing, so every level may
  // fail) and no snapshots. Every edit goes through the scene reader, so a scene that cannot take
  // them (one with the activation form) is refused here, before the first run.
  const std::string base = io::absolute_tess_file(
      job.scene_text, fs::absolute(fs::path(scene.source)).parent_path().string(), scene.source);
  auto level_scene = [&](double b1, double b2, double fraction) {
    std::string text = base;
    for (const char* key : {"protocol.stress", "protocol.snapshot_times", "corrosion.b1_tension",
                            "corrosion.b2_tension", "corrosion.b1_shear", "corrosion.b2_shear"})
      text = io::remove_scene_key(text, key, scene.source);
    const std::vector<std::pair<std::string, std::string>> keys{
        {"corrosion.b1", fmt::format("\"{:.17g} Pa/s\"", b1)},
        {"corrosion.b2", fmt::format("\"{:.17g} 1/Pa\"", b2)},
        {"corrosion.integrator", "\"event\""},
        {"protocol.stress_fraction", fmt::format("{:.17g}", fraction)},
        {"protocol.max_time",
         fmt::format("\"{:.17g} s\"", protocols::creep_bounds::max_time.interval.upper)}};
    for (const auto& [key, value] : keys) text = io::set_scene_key(text, key, value, scene.source);
    const std::string label =
        fmt::format("{} at B1 = {:.6g} Pa/s, B2 = {:.6g} 1/Pa, {:.4g} of the strength",
                    scene.source, b1, b2, fraction);
    io::parse_scene(text, label);  // refused here, before any run, if the edits do not fit
    return text;
  };
  for (const protocols::CreepTarget& t : spec.targets) level_scene(spec.b1, spec.b2, t.fraction);

  fs::create_directories(dir / "runs");
  const fs::path csv_path = dir / "calibration-creep.csv";
  std::ofstream csv(csv_path);
  if (!csv) throw std::runtime_error("cannot write " + csv_path.string());
  csv << "evaluation,b1_MPa_per_s,b2_per_Pa,fraction,failed,time_to_failure_s,creep_steps,cycles,"
         "wall_s,stop_reason,run\n";
  csv.flush();
  Batch batch;
  batch.dir = dir;
  batch.job_name = "gbm-calibrate-creep";
  batch.comment = fmt::format("gbm calibrate creep of {}", scene.name);
  batch.threads = job.threads > 0
                      ? job.threads
                      : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  batch.slurm = job.slurm;
  std::vector<fs::path> all;       // every run so far: the array's tasks keep their numbers
  std::vector<fs::path> this_one;  // the last evaluation's, in the levels' order
  int evaluation = 0;
  auto run = [&](double b1, double b2, const std::vector<double>& fractions) {
    ++evaluation;
    this_one.clear();
    for (std::size_t i = 0; i < fractions.size(); ++i) {
      const fs::path folder = dir / "runs" / fmt::format("e{:02d}-{:02d}", evaluation, i);
      const std::string text = level_scene(b1, b2, fractions[i]);
      fs::create_directories(folder);
      // A run of this very scene that has ended is kept (an interrupted calibration, run again,
      // goes through its finished runs at once: every run is deterministic).
      if (read_text(folder / "scene.toml") != text) {
        std::error_code ec;
        fs::remove(folder / "summary.json", ec);
        fs::remove(folder / "checkpoint.h5", ec);
        write_text(folder / "scene.toml", text);
      }
      this_one.push_back(folder);
      all.push_back(folder);
    }
    const std::vector<fs::path> failed =
        run_batch(batch, job.slurm.enabled ? all : this_one, job.exe);
    if (!failed.empty()) {
      throw std::runtime_error(fmt::format(
          "gbm calibrate creep: the run in {} did not end (no summary.json, or an interrupted "
          "one's: see its run.log{})",
          failed.front().string(),
          job.slurm.enabled ? ", and sbatch's answer in " + (dir / "slurm" / "submit.log").string()
                            : ""));
    }
    std::vector<double> times;
    for (const fs::path& f : this_one) {
      const nlohmann::json s = summary_of(f);
      const bool broke = s.value("failed", false) && s["time_to_failure_s"].is_number();
      times.push_back(broke ? s["time_to_failure_s"].get<double>() : 0.0);
    }
    return times;
  };
  std::size_t logged = 0;
  auto log = [&](const protocols::CreepCalibrationRun& x) {
    const fs::path& f = this_one.at(logged++ % this_one.size());
    const nlohmann::json s = summary_of(f);
    csv << fmt::format("{},{:.6g},{:.6g},{:.4g},{},{:.6g},{},{},{:.3f},\"{}\",{}\n", x.evaluation,
                       x.b1 * 1e-6, x.b2, x.fraction, s.value("failed", false) ? 1 : 0, x.time,
                       s.value("creep_steps", 0L), s.value("cycles", 0L), s.value("wall_s", 0.0),
                       s.value("stop_reason", std::string()), f.lexically_relative(dir).string());
    csv.flush();
  };
  const protocols::CreepCalibrationResult r =
      protocols::calibrate_creep(spec, protocols::CreepLevelsRun(run), log);

  const fs::path fragment = dir / "corrosion.toml";
  {
    std::ofstream f(fragment);
    f << fmt::format(
        "# B1 and B2 of both modes fitted by gbm calibrate creep on scene \"{}\" ({} evaluations, "
        "every level within a factor {:.3g} of the lab's time)\n[corrosion]\nb1 = \"{:.6g} "
        "MPa/s\"\nb2 = \"{:.6g} 1/Pa\"\n",
        scene.name, r.evaluations, r.worst, r.b1 * 1e-6, r.b2);
    if (!f) throw std::runtime_error("cannot write " + fragment.string());
  }
  io::Json j = io::Json::object();
  j["scene"] = scene.name;
  j["met"] = r.met;
  j["evaluations"] = r.evaluations;
  j["runs"] = static_cast<std::int64_t>(r.runs.size());
  j["b1_MPa_per_s"] = io::json_number(r.b1 * 1e-6);
  j["b2_per_Pa"] = io::json_number(r.b2);
  j["worst_factor"] = io::json_number(r.worst);
  io::Json levels = io::Json::array();
  for (std::size_t i = 0; i < spec.targets.size(); ++i) {
    io::Json l = io::Json::object();
    l["fraction"] = spec.targets[i].fraction;
    l["lab_s"] = spec.targets[i].time;
    const double t = i < r.times.size() ? r.times[i] : 0.0;
    l["model_s"] = io::json_number(t > 0 ? t : std::nan(""));
    l["ratio"] = io::json_number(t > 0 ? t / spec.targets[i].time : std::nan(""));
    levels.push_back(l);
  }
  j["levels"] = levels;
  j["log"] = csv_path.string();
  j["corrosion"] = fragment.string();
  const std::string text = j.dump(2) + "\n";
  write_text(dir / "summary.json", text);
  return text;
}

}  // namespace gbm::apps
