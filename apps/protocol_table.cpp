/// @file protocol_table.cpp
/// The protocols' rows: each runs its test and writes its summary.

#include "apps/protocol_table.hpp"

#include <algorithm>
#include <array>
#include <cstdint>
#include <limits>
#include <stdexcept>

#include "engine/monitor/cracks.hpp"
#include "engine/protocols/brazilian.hpp"
#include "engine/protocols/creep.hpp"
#include "engine/protocols/ucs.hpp"

namespace gbm::apps {

namespace {

/// `v` where `valid`, else NaN (written as null).
double or_null(bool valid, double v) {
  return valid ? v : std::numeric_limits<double>::quiet_NaN();
}

/// A mineral specimen's summary keys: each mineral's share of the specimen's volume as assigned
/// (mineral_<name>_volume_fraction), and each interface's bonded sub-contacts and cracks
/// (sub_contacts_<a>_<b>, cracks_<a>_<b>_tensile, cracks_<a>_<b>_shear). Nothing otherwise.
void mineral_summary(const model::Model& m, Summary& summary) {
  if (!m.has_minerals()) return;
  const auto& list = m.material.minerals.list;
  std::vector<double> volume(list.size(), 0.0);
  double total = 0.0;
  for (std::size_t z = 0; z < m.zones.size(); ++z) {
    volume[m.grains.mineral[m.zones.grain[z]]] += m.zones.volume0[z];
    total += m.zones.volume0[z];
  }
  for (std::size_t k = 0; k < list.size(); ++k)
    summary.emplace_back("mineral_" + list[k].name + "_volume_fraction", volume[k] / total);
  const std::vector<monitor::InterfaceCracks> cracks = monitor::cracks_by_interface(m);
  for (std::size_t j = 0; j < list.size(); ++j) {
    for (std::size_t i = 0; i <= j; ++i) {
      const monitor::InterfaceCracks& k = cracks[model::interface_index(i, j)];
      const std::string pair = list[i].name + "_" + list[j].name;
      summary.emplace_back("sub_contacts_" + pair, static_cast<std::int64_t>(k.sub_contacts));
      summary.emplace_back("cracks_" + pair + "_tensile", static_cast<std::int64_t>(k.tensile));
      summary.emplace_back("cracks_" + pair + "_shear", static_cast<std::int64_t>(k.shear));
    }
  }
}

/// A specimen of sub-grains' summary keys: the grains and sub-grains, the cracks by kind
/// (cracks_intergranular_*, cracks_intragranular_*, which include cracks_transgranular) and the
/// grains the cracks cut through (monitor::crack_kinds). Nothing otherwise.
void subgrain_summary(const model::Model& m, Summary& summary) {
  if (!m.has_subgrains()) return;
  const monitor::CrackKinds k = monitor::crack_kinds(m);
  const std::uint32_t grains =
      *std::max_element(m.grains.parent.begin(), m.grains.parent.end()) + 1;
  summary.emplace_back("parent_grains", static_cast<std::int64_t>(grains));
  summary.emplace_back("subgrains", static_cast<std::int64_t>(m.grains.size()));
  summary.emplace_back("intragranular_sub_contacts",
                       static_cast<std::int64_t>(k.intragranular_sub_contacts));
  summary.emplace_back("cracks_intergranular_tensile",
                       static_cast<std::int64_t>(k.intergranular_tensile));
  summary.emplace_back("cracks_intergranular_shear",
                       static_cast<std::int64_t>(k.intergranular_shear));
  summary.emplace_back("cracks_intragranular_tensile",
                       static_cast<std::int64_t>(k.intragranular_tensile));
  summary.emplace_back("cracks_intragranular_shear",
                       static_cast<std::int64_t>(k.intragranular_shear));
  summary.emplace_back("cracks_transgranular", static_cast<std::int64_t>(k.transgranular));
  summary.emplace_back("grains_cut", static_cast<std::int64_t>(k.grains_cut));
}

/// The summary keys of the optional material features a model has (minerals, sub-grains).
void material_summary(const model::Model& m, Summary& summary) {
  mineral_summary(m, summary);
  subgrain_summary(m, summary);
}

ProgressLimits ucs_limits(const io::Scene& scene) {
  ProgressLimits l;
  l.test = "ucs";
  l.strain_limit = scene.ucs.strain_limit;
  if (scene.ucs.post_peak == protocols::PostPeak::lateral)
    l.lateral_limit = scene.ucs.lateral_limit;
  l.stop_fraction = scene.ucs.stop_fraction;
  return l;
}

long run_ucs(const io::Scene& scene, model::Model& m, const geometry::Mesh& mesh,
             const solver::Settings& settings, protocols::Observer& observer,
             const StateBag* resume, Summary& summary) {
  const protocols::UcsResult r =
      protocols::run_ucs(m, &mesh, settings, scene.ucs, observer, resume);
  const auto& p = r.properties;
  summary.emplace_back("ucs_MPa", p.peak * 1e-6);
  summary.emplace_back("E_GPa", p.young_secant * 1e-9);
  summary.emplace_back("E_tangent_GPa", p.young_tangent * 1e-9);
  summary.emplace_back("poisson", p.poisson);
  summary.emplace_back("strain_at_peak", p.strain_at_peak);
  summary.emplace_back("platen_ucs_MPa", r.platen.peak * 1e-6);
  summary.emplace_back("platen_E_GPa", r.platen.young_secant * 1e-9);
  summary.emplace_back("platen_strain_at_peak", r.platen.strain_at_peak);
  summary.emplace_back("cracks_tensile", static_cast<std::int64_t>(r.cracks_tensile));
  summary.emplace_back("cracks_shear", static_cast<std::int64_t>(r.cracks_shear));
  summary.emplace_back("cracks_tensile_pre_peak",
                       static_cast<std::int64_t>(r.cracks_tensile_pre_peak));
  summary.emplace_back("cracks_shear_pre_peak", static_cast<std::int64_t>(r.cracks_shear_pre_peak));
  // Localisation (monitor/localisation.hpp): null where too few cracks.
  const monitor::Localisation& l = r.localisation;
  summary.emplace_back("localisation_band_mm", l.band.width * 1e3);
  summary.emplace_back("localisation_post_peak_cracks", static_cast<std::int64_t>(l.cracks));
  summary.emplace_back("localisation_post_peak_share", or_null(l.valid, l.band.share));
  summary.emplace_back("localisation_even_share", or_null(l.valid, l.even_share));
  summary.emplace_back("localisation_index", or_null(l.valid, l.index));
  summary.emplace_back("localisation_band_angle_to_axis_deg", or_null(l.valid, l.angle_to_axis));
  summary.emplace_back("localisation_rotated_share", or_null(l.valid, l.rotated_share));
  summary.emplace_back("localisation_planarity", or_null(l.valid, l.planarity));
  summary.emplace_back("localisation_band_normal_x", or_null(l.valid, l.band.normal[0]));
  summary.emplace_back("localisation_band_normal_y", or_null(l.valid, l.band.normal[1]));
  summary.emplace_back("localisation_band_normal_z", or_null(l.valid, l.band.normal[2]));
  summary.emplace_back("localisation_band_offset_mm", or_null(l.valid, l.band.offset * 1e3));
  const monitor::Localisation& lp = r.localisation_pre_peak;
  summary.emplace_back("localisation_pre_peak_share", or_null(lp.valid, lp.band.share));
  summary.emplace_back("localisation_pre_peak_index", or_null(lp.valid, lp.index));
  summary.emplace_back("cycles", static_cast<std::int64_t>(r.cycles));
  summary.emplace_back("relaxation_cycles", static_cast<std::int64_t>(r.relaxation_cycles));
  summary.emplace_back("servo_cycle", static_cast<std::int64_t>(r.servo_cycle));
  summary.emplace_back("servo_handbacks", static_cast<std::int64_t>(r.servo_handbacks));
  summary.emplace_back("stop_reason", r.stop_reason);
  summary.emplace_back("properties_valid", p.valid);
  // The onset of dilatancy and how brittle the post-peak branch is (docs/protocols.md).
  summary.emplace_back("dilatancy_onset_stress_MPa",
                       or_null(r.dilatancy.valid, r.dilatancy.stress * 1e-6));
  summary.emplace_back("dilatancy_onset_fraction_of_peak",
                       or_null(r.dilatancy.valid && p.peak > 0, r.dilatancy.stress / p.peak));
  summary.emplace_back("dilatancy_onset_volumetric_strain",
                       or_null(r.dilatancy.valid, r.dilatancy.volumetric_strain));
  summary.emplace_back("residual_fraction", r.residual_fraction);
  if (scene.ucs.confining.on()) {
    // A triaxial test: the strength, the deviatoric loading's moduli (E_GPa, poisson above) and
    // the hydrostatic state's closed-form check (docs/protocols.md, "Triaxial compression").
    const protocols::HydrostaticState& h = r.hydrostatic;
    const double pc = r.confining_pressure;
    summary.emplace_back("confining_pressure_MPa", pc * 1e-6);
    summary.emplace_back("peak_axial_stress_MPa", r.peak_axial_stress * 1e-6);
    summary.emplace_back("peak_deviatoric_stress_MPa", p.peak * 1e-6);
    summary.emplace_back("hydrostatic_cycles", static_cast<std::int64_t>(h.cycles));
    summary.emplace_back("hydrostatic_converged", h.converged);
    summary.emplace_back("hydrostatic_ratio", h.ratio);
    summary.emplace_back("hydrostatic_axial_strain", h.axial_strain);
    summary.emplace_back("hydrostatic_lateral_strain", h.lateral_strain);
    summary.emplace_back("hydrostatic_volumetric_strain", h.volumetric_strain);
    summary.emplace_back("hydrostatic_axial_stress_MPa", h.axial_stress * 1e-6);
    summary.emplace_back("hydrostatic_lateral_stress_MPa", h.lateral_stress * 1e-6);
    summary.emplace_back("hydrostatic_platen_stress_MPa", h.platen_stress * 1e-6);
    summary.emplace_back("hydrostatic_bulk_modulus_GPa",
                         or_null(h.volumetric_strain > 0, pc / h.volumetric_strain * 1e-9));
  } else {
    summary.emplace_back("peak_axial_stress_MPa", r.peak_axial_stress * 1e-6);
  }
  material_summary(m, summary);
  return r.cycles;
}

ProgressLimits creep_limits(const io::Scene& scene) {
  ProgressLimits l;
  l.test = "creep";
  l.target = protocols::creep_target(scene.creep);
  l.max_time = scene.creep.max_time;
  return l;
}

long run_creep(const io::Scene& scene, model::Model& m, const geometry::Mesh& mesh,
               const solver::Settings& settings, protocols::Observer& observer,
               const StateBag* resume, Summary& summary) {
  const protocols::CreepResult r =
      protocols::run_creep(m, &mesh, settings, scene.creep, observer, resume);
  const solver::CreepSettings& i = scene.creep.integrator;
  summary.emplace_back("failed", r.failed);
  summary.emplace_back("time_to_failure_s", or_null(r.failed, r.time_to_failure));
  summary.emplace_back("target_stress_MPa", r.target * 1e-6);
  // Under a confining pressure p the fraction is of the deviatoric strength, (target - p) /
  // (ucs - p), with ucs the triaxial strength at p.
  const double pc = scene.creep.confining.pressure;
  summary.emplace_back("target_fraction_of_ucs",
                       or_null(scene.creep.ucs > pc, (r.target - pc) / (scene.creep.ucs - pc)));
  for (const auto& [name, curve] :
       {std::pair{"axial", &r.axial}, std::pair{"lateral", &r.lateral}}) {
    const std::string key = std::string(name) + "_strain_rate";
    summary.emplace_back("min_" + key + "_per_s", or_null(curve->valid, curve->min_rate));
    summary.emplace_back("min_" + key + "_time_s", or_null(curve->valid, curve->min_rate_time));
    summary.emplace_back("min_" + key + "_error_per_s",
                         or_null(curve->valid, curve->min_rate_error));
    summary.emplace_back("initial_" + key + "_per_s", or_null(curve->valid, curve->initial_rate));
  }
  summary.emplace_back("strain_rate_windows", static_cast<std::int64_t>(r.axial.windows));
  summary.emplace_back("mean_axial_strain_rate_per_s", r.axial.mean_rate);
  summary.emplace_back("mean_lateral_strain_rate_per_s", r.lateral.mean_rate);
  // The creep before the runaway (monitor::runaway_fraction of t_f): strains and damage.
  summary.emplace_back("axial_creep_strain_before_runaway", r.axial.creep_strain);
  summary.emplace_back("lateral_creep_strain_before_runaway", r.lateral.creep_strain);
  summary.emplace_back("broken_fraction_at_load_up", r.broken_at_load_up);
  summary.emplace_back("broken_fraction_before_runaway", r.broken_before_runaway);
  summary.emplace_back("primary_creep_end_s", or_null(r.axial.valid, r.axial.primary_end));
  summary.emplace_back("tertiary_creep_start_s", or_null(r.axial.valid, r.axial.tertiary_start));
  summary.emplace_back("loading",
                       std::string(std::array{"compression", "tension",
                                              "shear"}[static_cast<int>(scene.creep.loading)]));
  summary.emplace_back("precracked_sub_contacts", static_cast<std::int64_t>(r.precracked));
  // The crack front across a two-block face (null in compression, or where it was not reached).
  summary.emplace_back("front_10_percent_s", r.front.t10);
  summary.emplace_back("front_90_percent_s", r.front.t90);
  summary.emplace_back("front_spread", r.front.spread);
  // The failure pattern: how localised the cracks after the load-up are (null for too few).
  const monitor::Localisation& l = r.localisation;
  summary.emplace_back("localisation_cracks", static_cast<std::int64_t>(l.cracks));
  summary.emplace_back("localisation_index", or_null(l.valid, l.index));
  summary.emplace_back("localisation_band_angle_to_axis_deg", or_null(l.valid, l.angle_to_axis));
  summary.emplace_back("localisation_planarity", or_null(l.valid, l.planarity));
  summary.emplace_back("load_peak_MPa", r.load_peak * 1e-6);
  summary.emplace_back("failed_in_load_up", r.failed_in_load_up);
  summary.emplace_back("strain_at_load_up", r.strain_at_load_up);
  summary.emplace_back("lateral_strain_at_load_up", r.lateral_at_load_up);
  summary.emplace_back("cracks_at_load_up", static_cast<std::int64_t>(r.cracks_at_load_up));
  summary.emplace_back("cracks_tensile", static_cast<std::int64_t>(r.cracks_tensile));
  summary.emplace_back("cracks_shear", static_cast<std::int64_t>(r.cracks_shear));
  summary.emplace_back("creep_steps", static_cast<std::int64_t>(r.creep_steps));
  summary.emplace_back("forced_breakages", static_cast<std::int64_t>(r.forced));
  summary.emplace_back("unconverged_relaxations", static_cast<std::int64_t>(r.unconverged));
  summary.emplace_back("load_cycles", static_cast<std::int64_t>(r.load_cycles));
  summary.emplace_back("cycles", static_cast<std::int64_t>(r.cycles));
  summary.emplace_back("hold_cycles", static_cast<std::int64_t>(r.hold_cycles));
  summary.emplace_back("hold_work_whole_cycles", r.hold_work);
  summary.emplace_back("mean_active_fraction",
                       r.hold_cycles > 0 ? r.hold_work / static_cast<double>(r.hold_cycles) : 0.0);
  summary.emplace_back("largest_active_fraction", r.largest_active_fraction);
  summary.emplace_back("relaxation", std::string(i.local ? "local" : "whole"));
  summary.emplace_back("real_time_s", r.real_time);
  summary.emplace_back("integrator", std::string(solver::integrator_name(i.integrator)));
  summary.emplace_back(
      "threshold_of",
      std::string(scene.creep.corrosion.threshold_of == solver::ThresholdOf::peak ? "peak"
                                                                                  : "sub_contact"));
  summary.emplace_back("min_step_s", i.min_step);
  summary.emplace_back("max_step_s", i.max_step);
  summary.emplace_back("ratio_threshold", i.ratio_threshold);
  summary.emplace_back("step_cycles", static_cast<std::int64_t>(i.step_cycles));
  summary.emplace_back("window", i.window);
  summary.emplace_back("max_loss", i.max_loss);
  summary.emplace_back("relax_ratio", i.relax_ratio);
  // The corrosion's environment and the law the sub-contacts corroded by (the scene's B1 and B2
  // at its reference).
  const kernels::CorrosionEnvironment& env = scene.creep.corrosion.environment;
  const kernels::CorrosionLaw law = kernels::law_at(scene.creep.corrosion.law, env);
  summary.emplace_back("temperature_K", env.temperature);
  summary.emplace_back("humidity", env.humidity);
  summary.emplace_back("activation_energy_J_per_mol", env.activation_energy + env.surface_term);
  summary.emplace_back("b1_tension_Pa_per_s", law.b1_tension);
  summary.emplace_back("b2_tension_per_Pa", law.b2_tension);
  summary.emplace_back("b1_shear_Pa_per_s", law.b1_shear);
  summary.emplace_back("b2_shear_per_Pa", law.b2_shear);
  if (scene.creep.confining.on()) {
    const protocols::HydrostaticState& h = r.hydrostatic;
    summary.emplace_back("confining_pressure_MPa", pc * 1e-6);
    summary.emplace_back("hydrostatic_cycles", static_cast<std::int64_t>(h.cycles));
    summary.emplace_back("hydrostatic_volumetric_strain", h.volumetric_strain);
    summary.emplace_back("hydrostatic_lateral_stress_MPa", h.lateral_stress * 1e-6);
    summary.emplace_back("hydrostatic_axial_stress_MPa", h.axial_stress * 1e-6);
  }
  summary.emplace_back("stop_reason", r.stop_reason);
  material_summary(m, summary);
  return r.cycles;
}

ProgressLimits brazilian_limits(const io::Scene& scene) {
  ProgressLimits l;
  l.test = "brazilian";
  l.stop_fraction = scene.brazilian.stop_fraction;
  return l;
}

long run_brazilian(const io::Scene& scene, model::Model& m, const geometry::Mesh& mesh,
                   const solver::Settings& settings, protocols::Observer& observer,
                   const StateBag* resume, Summary& summary) {
  const protocols::BrazilianResult r =
      protocols::run_brazilian(m, &mesh, settings, scene.brazilian, observer, resume);
  summary.emplace_back("bts_MPa", r.tensile_strength * 1e-6);
  summary.emplace_back("peak_load_kN", r.peak_load * 1e-3);
  summary.emplace_back("closure_at_peak_mm", r.closure_at_peak * 1e3);
  summary.emplace_back("diameter_mm", r.diameter * 1e3);
  summary.emplace_back("thickness_mm", r.thickness * 1e3);
  summary.emplace_back("strip_points", static_cast<std::int64_t>(r.strip_points));
  summary.emplace_back("cracks_tensile", static_cast<std::int64_t>(r.cracks_tensile));
  summary.emplace_back("cracks_shear", static_cast<std::int64_t>(r.cracks_shear));
  summary.emplace_back("cycles", static_cast<std::int64_t>(r.cycles));
  summary.emplace_back("stop_reason", r.stop_reason);
  material_summary(m, summary);
  return r.cycles;
}

using io::Scene;
const std::array<ProtocolRow, 3> rows{{
    {Scene::Protocol::ucs, "ucs", true,
     [](const Scene& s) { return protocols::ucs_columns(s.ucs.confining.on()); }, ucs_limits,
     run_ucs},
    {Scene::Protocol::creep, "creep", false,
     [](const Scene&) { return protocols::creep_columns(); }, creep_limits, run_creep},
    {Scene::Protocol::brazilian, "brazilian", false,
     [](const Scene&) { return protocols::brazilian_columns(); }, brazilian_limits, run_brazilian},
}};

}  // namespace

const ProtocolRow& protocol_row(io::Scene::Protocol kind) {
  for (const ProtocolRow& r : rows)
    if (r.kind == kind) return r;
  throw std::logic_error("protocol_row: a protocol without a row");
}

}  // namespace gbm::apps
