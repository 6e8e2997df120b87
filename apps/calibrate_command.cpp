/// @file calibrate_command.cpp
/// `gbm calibrate`.

#include "apps/calibrate_command.hpp"

#include <filesystem>
#include <fstream>
#include <numbers>
#include <stdexcept>
#include <vector>

#include <fmt/format.h>

#include "engine/core/diagnostics.hpp"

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
  return s;
}

std::string run_calibrate(const io::Scene& ucs_scene, const io::Scene& brazilian_scene,
                          const protocols::CalibrationTargets& targets, int rounds,
                          const std::string& out_dir, int threads) {
  namespace fs = std::filesystem;
  std::vector<Diagnostic> d;
  if (ucs_scene.protocol != io::Scene::Protocol::ucs) {
    d.push_back(Diagnostic{ucs_scene.source, 0, 0, "protocol.kind", "\"brazilian\"", "", "\"ucs\"",
                           "--ucs-scene must be a UCS scene"});
  }
  if (brazilian_scene.protocol != io::Scene::Protocol::brazilian) {
    d.push_back(Diagnostic{brazilian_scene.source, 0, 0, "protocol.kind", "\"ucs\"", "",
                           "\"brazilian\"", "--brazilian-scene must be a Brazilian scene"});
  }
  if (!d.empty()) throw InputError(std::move(d));
  fs::create_directories(out_dir);
  const fs::path log_path = fs::path(out_dir) / "calibration.csv";
  std::ofstream log(log_path);
  if (!log) throw std::runtime_error("cannot write " + log_path.string());
  log << "evaluation,round,stage,grain_young_Pa,kn_Pa_per_m,ks_Pa_per_m,tensile_strength_Pa,"
         "cohesion_Pa,E_Pa,poisson,ucs_Pa,bts_Pa,cycles\n";
  int evaluation = 0;
  auto on_step = [&](const protocols::CalibrationStep& s) {
    const auto& m = s.material;
    log << fmt::format(
        "{},{},{},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{}\n",
        ++evaluation, s.round, s.stage, m.grain.young, m.contact.normal_stiffness,
        m.contact.shear_stiffness, m.contact.tensile_strength, m.contact.cohesion, s.young,
        s.poisson, s.ucs, s.bts, s.cycles);
    log.flush();
  };
  protocols::CalibrationSpec spec;
  spec.ucs_specimen = ucs_scene.specimen;
  spec.brazilian_specimen = brazilian_scene.specimen;
  spec.ucs = ucs_scene.ucs;
  spec.brazilian = brazilian_scene.brazilian;
  spec.settings = ucs_scene.solver;
  if (threads >= 0) spec.settings.threads = threads;
  spec.rounds = rounds;
  const protocols::CalibrationResult r =
      protocols::calibrate(ucs_scene.material, spec, targets, on_step);
  const std::string fragment = material_fragment(
      r.material,
      fmt::format("gbm calibrate on \"{}\" and \"{}\": E {:.4g} GPa, nu {:.3f}, "
                  "UCS {:.4g} MPa, BTS {:.4g} MPa ({})",
                  ucs_scene.name, brazilian_scene.name, r.last.young * 1e-9, r.last.poisson,
                  r.last.ucs * 1e-6, r.last.bts * 1e-6, r.met ? "targets met" : "targets NOT met"));
  const fs::path fragment_path = fs::path(out_dir) / "material.toml";
  std::ofstream(fragment_path) << fragment;
  return fmt::format(
      "{{\n  \"met\": {},\n  \"evaluations\": {},\n  \"E_GPa\": {:.6g},\n  \"poisson\": {:.6g},\n"
      "  \"ucs_MPa\": {:.6g},\n  \"bts_MPa\": {:.6g},\n  \"grain_young_GPa\": {:.6g},\n"
      "  \"normal_stiffness_GPa_per_mm\": {:.6g},\n  \"shear_stiffness_GPa_per_mm\": {:.6g},\n"
      "  \"tensile_strength_MPa\": {:.6g},\n  \"cohesion_MPa\": {:.6g},\n  \"material\": "
      "\"{}\"\n}}\n",
      r.met ? "true" : "false", r.evaluations, r.last.young * 1e-9, r.last.poisson,
      r.last.ucs * 1e-6, r.last.bts * 1e-6, r.material.grain.young * 1e-9,
      r.material.contact.normal_stiffness * 1e-12, r.material.contact.shear_stiffness * 1e-12,
      r.material.contact.tensile_strength * 1e-6, r.material.contact.cohesion * 1e-6,
      fragment_path.string());
}

}  // namespace gbm::apps
