/// @file calibrate_command.cpp
/// `gbm calibrate`.

#include "apps/calibrate_command.hpp"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <tuple>
#include <vector>

#include <fmt/format.h>

#include "apps/files.hpp"
#include "engine/core/diagnostics.hpp"
#include "io/json.hpp"

namespace gbm::apps {

std::string material_fragment(const model::Material& m, const std::string& comment) {
  const double deg = 180.0 / std::numbers::pi;
  std::string s = "# " + comment + "\n";
  s += "[material.grain]\n";
  s += fmt::format("young = \"{:.6g} GPa\"\n", m.grain.young * 1e-9);
  s += fmt::format("poisson = {:.6g}\n", m.grain.poisson);
  s += fmt::format("density = \"{:.6g} kg/m3\"\n\n", m.grain.density);
  s += "[material.contact]\n";
  s += fmt::format("normal_stiffness = \"{:.6g} GPa/mm\"\n", m.contact.normal_stiffness * 1e-12);
  s += fmt::format("shear_stiffness = \"{:.6g} GPa/mm\"\n", m.contact.shear_stiffness * 1e-12);
  s += fmt::format("tensile_strength = \"{:.6g} MPa\"\n", m.contact.tensile_strength * 1e-6);
  s += fmt::format("cohesion = \"{:.6g} MPa\"\n", m.contact.cohesion * 1e-6);
  s += fmt::format("friction = \"{:.6g} deg\"\n", m.contact.friction * deg);
  s += fmt::format("residual_friction = \"{:.6g} deg\"\n", m.contact.residual_friction * deg);
  // A mineral specimen's minerals and every interface, so that the fragment replaces the scene's
  // [minerals] as it replaces [material].
  const model::Minerals& x = m.minerals;
  if (x.empty()) return s;
  s += fmt::format("\n[minerals]\nseed = {}\n", x.seed);
  for (const model::Mineral& k : x.list) {
    s += fmt::format("\n[[minerals.mineral]]\nname = \"{}\"\nfraction = {:.6g}\n", k.name,
                     k.fraction);
    s += fmt::format("young = \"{:.6g} GPa\"\npoisson = {:.6g}\ndensity = \"{:.6g} kg/m3\"\n",
                     k.grain.young * 1e-9, k.grain.poisson, k.grain.density);
  }
  for (std::size_t j = 0; j < x.list.size(); ++j) {
    for (std::size_t i = 0; i <= j; ++i) {
      const model::Interface& f = x.interfaces[model::interface_index(i, j)];
      s += fmt::format("\n[[minerals.interface]]\nbetween = [\"{}\", \"{}\"]\n", x.list[i].name,
                       x.list[j].name);
      s += fmt::format("normal_stiffness = \"{:.6g} GPa/mm\"\n", f.normal_stiffness * 1e-12);
      s += fmt::format("shear_stiffness = \"{:.6g} GPa/mm\"\n", f.shear_stiffness * 1e-12);
      s += fmt::format("tensile_strength = \"{:.6g} MPa\"\n", f.tensile_strength * 1e-6);
      s += fmt::format("cohesion = \"{:.6g} MPa\"\n", f.cohesion * 1e-6);
      s += fmt::format("friction = \"{:.6g} deg\"\n", f.friction * deg);
      s += fmt::format("residual_friction = \"{:.6g} deg\"\n", f.residual_friction * deg);
      for (const auto& [key, value, unit] : {std::tuple{"b1_tension", f.b1_tension, "Pa/s"},
                                             {"b2_tension", f.b2_tension, "1/Pa"},
                                             {"b1_shear", f.b1_shear, "Pa/s"},
                                             {"b2_shear", f.b2_shear, "1/Pa"}}) {
        if (value) s += fmt::format("{} = \"{:.6g} {}\"\n", key, *value, unit);
      }
    }
  }
  return s;
}

namespace {

namespace fs = std::filesystem;

io::Json stage_json(const std::string& name, const protocols::CalibrationResult& r, int evaluations,
                    const std::string& fragment_path) {
  io::Json j = io::Json::object();
  j["stage"] = name;
  j["met"] = r.met;
  j["evaluations"] = evaluations;
  j["rounds"] = r.rounds;
  j["E_GPa"] = io::json_number(r.last.young * 1e-9);
  j["poisson"] = io::json_number(r.last.poisson);
  j["ucs_MPa"] = io::json_number(r.last.ucs * 1e-6);
  j["bts_MPa"] = io::json_number(r.last.bts * 1e-6);
  j["material"] = fragment_path;
  return j;
}

/// The inputs of a stage, as one text: a replay is taken only from a calibration of the same.
std::string stage_inputs(const CalibrationStage& st, const protocols::CalibrationTargets& t,
                         int rounds, const model::Material& start) {
  auto text_of = [](const io::Scene& s) {
    return s.source == "<default>" ? std::string(io::default_scene_text()) : read_text(s.source);
  };
  const std::string all =
      st.name + "\n" + text_of(st.ucs) + "\n" + text_of(st.brazilian) + "\n" +
      fmt::format("{:a} {:a} {:a} {:a} {:a} {:a} {} {:a} {:a} {:a} {:a} {:a}", t.young,
                  t.young_tolerance, t.ucs, t.ucs_tolerance, t.bts, t.bts_tolerance, rounds,
                  start.grain.young, start.contact.normal_stiffness, start.contact.shear_stiffness,
                  start.contact.tensile_strength, start.contact.cohesion);
  return fmt::format("{:016x}", std::hash<std::string>{}(all));
}

/// DIR/replay-<stage>.csv: every run of the stage, exactly (hexadecimal floats), after a line
/// naming the inputs, so that a calibration run again after an interruption replays its finished
/// runs instead of running them (protocols::CalibrationReplay).
struct ReplayLog {
  fs::path path;
  std::ofstream out;

  /// Reads the runs of an earlier calibration of these inputs and starts the file anew.
  protocols::CalibrationReplay open(const fs::path& p, const std::string& inputs,
                                    const model::Material& start) {
    path = p;
    protocols::CalibrationReplay replay;
    std::istringstream in(read_text(p));
    std::string line;
    if (std::getline(in, line) && line == "# inputs " + inputs) {
      while (std::getline(in, line)) {
        std::istringstream l(line);
        std::string stage, field;
        std::vector<double> v;
        std::getline(l, stage, ',');
        while (std::getline(l, field, ',')) v.push_back(std::strtod(field.c_str(), nullptr));
        if (stage.empty() || v.size() != 10) break;  // a line cut short by the interruption
        protocols::CalibrationStep st;
        st.stage = stage;
        st.material = start;
        st.material.grain.young = v[0];
        st.material.contact.normal_stiffness = v[1];
        st.material.contact.shear_stiffness = v[2];
        st.material.contact.tensile_strength = v[3];
        st.material.contact.cohesion = v[4];
        st.young = v[5];
        st.poisson = v[6];
        st.ucs = v[7];
        st.bts = v[8];
        st.cycles = static_cast<long>(v[9]);
        replay.push_back(st);
      }
    }
    out.open(p);
    if (!out) throw std::runtime_error("cannot write " + p.string());
    out << "# inputs " << inputs << "\n";
    out.flush();
    return replay;
  }

  void write(const protocols::CalibrationStep& s) {
    const auto& m = s.material;
    out << fmt::format("{},{:a},{:a},{:a},{:a},{:a},{:a},{:a},{:a},{:a},{}\n", s.stage,
                       m.grain.young, m.contact.normal_stiffness, m.contact.shear_stiffness,
                       m.contact.tensile_strength, m.contact.cohesion, s.young, s.poisson, s.ucs,
                       s.bts, s.cycles);
    out.flush();
  }
};

}  // namespace

std::string run_calibrate(const std::vector<CalibrationStage>& stages,
                          const protocols::CalibrationTargets& targets, int rounds,
                          const std::string& out_dir, int threads) {
  std::vector<Diagnostic> d;
  if (stages.empty()) {
    d.push_back(Diagnostic{"", 0, 0, "calibrate.stages", "0", "", ">= 1",
                           "the calibration needs at least one stage"});
  }
  // Every scene is checked before the first run.
  for (const CalibrationStage& st : stages) {
    if (st.ucs.protocol != io::Scene::Protocol::ucs) {
      d.push_back(Diagnostic{st.ucs.source, 0, 0, "protocol.kind", "\"brazilian\"", "", "\"ucs\"",
                             "the UCS scene of the \"" + st.name + "\" stage must be a UCS scene"});
    }
    if (st.brazilian.protocol != io::Scene::Protocol::brazilian) {
      d.push_back(Diagnostic{
          st.brazilian.source, 0, 0, "protocol.kind", "\"ucs\"", "", "\"brazilian\"",
          "the Brazilian scene of the \"" + st.name + "\" stage must be a Brazilian scene"});
    }
  }
  if (!d.empty()) throw InputError(std::move(d));
  fs::create_directories(out_dir);
  const fs::path log_path = fs::path(out_dir) / "calibration.csv";
  std::ofstream log(log_path);
  if (!log) throw std::runtime_error("cannot write " + log_path.string());
  log << "evaluation,specimens,round,stage,grain_young_Pa,kn_Pa_per_m,ks_Pa_per_m,"
         "tensile_strength_Pa,cohesion_Pa,E_Pa,poisson,ucs_Pa,bts_Pa,cycles\n";
  int evaluation = 0;
  model::Material material = stages.front().ucs.material;
  protocols::CalibrationResult r;
  std::string fragment;
  io::Json stages_json = io::Json::array();
  std::size_t replayed = 0;
  for (const CalibrationStage& st : stages) {
    ReplayLog replay_log;
    const protocols::CalibrationReplay replay =
        replay_log.open(fs::path(out_dir) / ("replay-" + st.name + ".csv"),
                        stage_inputs(st, targets, rounds, material), material);
    auto on_step = [&](const protocols::CalibrationStep& s) {
      replay_log.write(s);
      const auto& m = s.material;
      log << fmt::format(
          "{},{},{},{},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{}\n",
          ++evaluation, st.name, s.round, s.stage, m.grain.young, m.contact.normal_stiffness,
          m.contact.shear_stiffness, m.contact.tensile_strength, m.contact.cohesion, s.young,
          s.poisson, s.ucs, s.bts, s.cycles);
      log.flush();
    };
    protocols::CalibrationSpec spec;
    spec.ucs_specimen = st.ucs.specimen;
    spec.brazilian_specimen = st.brazilian.specimen;
    spec.ucs = st.ucs.ucs;
    spec.brazilian = st.brazilian.brazilian;
    spec.settings = st.ucs.solver;
    if (threads >= 0) spec.settings.threads = threads;
    spec.rounds = rounds;
    r = protocols::calibrate(material, spec, targets, on_step, replay);
    replayed += static_cast<std::size_t>(r.replayed);
    material = r.material;
    fragment = material_fragment(
        r.material,
        fmt::format("gbm calibrate, stage \"{}\" on \"{}\" and \"{}\": E {:.4g} GPa, nu {:.3f}, "
                    "UCS {:.4g} MPa, BTS {:.4g} MPa ({})",
                    st.name, st.ucs.name, st.brazilian.name, r.last.young * 1e-9, r.last.poisson,
                    r.last.ucs * 1e-6, r.last.bts * 1e-6,
                    r.met ? "targets met" : "targets NOT met"));
    // Written at once, so that an interrupted calibration keeps every finished stage.
    const fs::path stage_path = fs::path(out_dir) / ("material-" + st.name + ".toml");
    std::ofstream(stage_path) << fragment;
    stages_json.push_back(stage_json(st.name, r, r.evaluations, stage_path.string()));
  }
  const fs::path fragment_path = fs::path(out_dir) / "material.toml";
  std::ofstream(fragment_path) << fragment;
  io::Json j = io::Json::object();
  j["met"] = r.met;
  j["evaluations"] = evaluation;
  // Of them, the runs an earlier, interrupted calibration of the same inputs had made.
  j["replayed"] = static_cast<std::int64_t>(replayed);
  j["E_GPa"] = io::json_number(r.last.young * 1e-9);
  j["poisson"] = io::json_number(r.last.poisson);
  j["ucs_MPa"] = io::json_number(r.last.ucs * 1e-6);
  j["bts_MPa"] = io::json_number(r.last.bts * 1e-6);
  j["grain_young_GPa"] = io::json_number(r.material.grain.young * 1e-9);
  j["normal_stiffness_GPa_per_mm"] = io::json_number(r.material.contact.normal_stiffness * 1e-12);
  j["shear_stiffness_GPa_per_mm"] = io::json_number(r.material.contact.shear_stiffness * 1e-12);
  j["tensile_strength_MPa"] = io::json_number(r.material.contact.tensile_strength * 1e-6);
  j["cohesion_MPa"] = io::json_number(r.material.contact.cohesion * 1e-6);
  j["material"] = fragment_path.string();
  j["stages"] = std::move(stages_json);
  return io::json_text(j);
}

}  // namespace gbm::apps
