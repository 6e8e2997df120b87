/// @file calibrate_creep_command.cpp
/// `gbm calibrate creep`.

#include "apps/calibrate_creep_command.hpp"

#include <chrono>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <vector>

#include <fmt/format.h>

#include "engine/core/diagnostics.hpp"
#include "engine/geometry/tessellation.hpp"
#include "engine/geometry/zoning.hpp"
#include "engine/model/model.hpp"
#include "engine/protocols/creep.hpp"
#include "io/json.hpp"

namespace gbm::apps {

std::string run_calibrate_creep(const io::Scene& scene, const protocols::CreepCalibrationSpec& spec,
                                const std::string& out_dir, int threads) {
  namespace fs = std::filesystem;
  if (scene.protocol != io::Scene::Protocol::creep) {
    throw InputError({Diagnostic{scene.source, 0, 0, "protocol.kind", "", "", "\"creep\"",
                                 "gbm calibrate creep needs a creep scene"}});
  }
  const geometry::Mesh mesh =
      geometry::zone_tessellation(geometry::tessellate(scene.specimen), scene.specimen.zoning);
  solver::Settings settings = scene.solver;
  if (threads >= 0) settings.threads = threads;
  fs::create_directories(out_dir);
  const fs::path csv_path = fs::path(out_dir) / "calibration-creep.csv";
  std::ofstream csv(csv_path);
  if (!csv) throw std::runtime_error("cannot write " + csv_path.string());
  csv << "evaluation,b1_MPa_per_s,b2_per_Pa,fraction,failed,time_to_failure_s,creep_steps,cycles,"
         "wall_s,stop_reason\n";
  csv.flush();
  struct Last {
    protocols::CreepResult r;
    double wall = 0;
  } last;
  protocols::Observer quiet;
  auto run = [&](double b1, double b2, double fraction) {
    protocols::CreepSpec c = scene.creep;
    c.corrosion.law = {b1, b2, b1, b2};
    c.integrator.integrator = solver::CreepIntegrator::event;
    c.stress_fraction = fraction;
    c.stress = 0;
    // Every level may fail (with the event integrator time costs nothing): the longest hold a
    // scene may ask for, 1e12 s.
    c.max_time = protocols::creep_bounds::max_time.interval.upper;
    c.snapshot_times.clear();
    model::Model m = model::build_model(mesh, scene.material);
    const auto start = std::chrono::steady_clock::now();
    last.r = protocols::run_creep(m, &mesh, settings, c, quiet);
    last.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return last.r.failed ? last.r.time_to_failure : 0.0;
  };
  auto log = [&](const protocols::CreepCalibrationRun& x) {
    csv << fmt::format("{},{:.6g},{:.6g},{:.4g},{},{:.6g},{},{},{:.3f},\"{}\"\n", x.evaluation,
                       x.b1 * 1e-6, x.b2, x.fraction, last.r.failed ? 1 : 0, x.time,
                       last.r.creep_steps, last.r.cycles, last.wall, last.r.stop_reason);
    csv.flush();
  };
  const protocols::CreepCalibrationResult r = protocols::calibrate_creep(spec, run, log);

  const fs::path fragment = fs::path(out_dir) / "corrosion.toml";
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
  std::ofstream(fs::path(out_dir) / "summary.json") << text;
  return text;
}

}  // namespace gbm::apps
