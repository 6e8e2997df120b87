/// @file scene_corrosion.cpp
/// The creep test's scene keys: [protocol] of kind "creep" (the load and its hold) and
/// [corrosion] (the degradation law, its thresholds and the time integrator).

#include "io/scene_sections.hpp"

#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <fmt/format.h>

namespace gbm::io::detail {
namespace {

/// Reads an integer key into a long.
void read_long(SceneReader& reader, const toml::table& t, std::string_view path,
               std::string_view key, const IntegerRule& rule, long& out) {
  std::int64_t v = 0;
  if (reader.read_integer(t, path, key, rule, v)) out = static_cast<long>(v);
}

}  // namespace

void read_creep_protocol(SceneReader& reader, const toml::table& t, Scene& scene) {
  constexpr std::string_view path = "protocol";
  protocols::CreepSpec& c = scene.creep;
  reader.check_keys(t, path,
                    {"kind",
                     "loading",
                     "boundary",
                     "shear_normal",
                     "precrack_width",
                     "stress",
                     "stress_fraction",
                     "ucs",
                     "load_rate",
                     "load_response",
                     "hold_tolerance",
                     "hold_deadband",
                     "load_cycles",
                     "record_interval",
                     "fail_drop",
                     "creep_strain_limit",
                     "lateral_limit",
                     "max_time",
                     "max_steps",
                     "max_cycles",
                     "snapshot_times",
                     "gauge_end_offset",
                     "gauge_axial_pairs",
                     "gauge_lateral_pairs",
                     "confining_pressure",
                     "confining_rate",
                     "confining_ratio",
                     "confining_cycles"});
  if (const auto l = reader.read_choice(t, path, "loading", {"compression", "tension", "shear"}))
    c.loading = std::array{protocols::CreepLoading::compression, protocols::CreepLoading::tension,
                           protocols::CreepLoading::shear}[*l];
  if (const auto b = reader.read_choice(t, path, "boundary", {"platens", "traction"}))
    c.traction = *b == 1;
  if (const auto n = reader.read_choice(t, path, "shear_normal", {"fixed", "free", "unloaded"}))
    c.shear_normal = std::array{protocols::ShearNormal::fixed, protocols::ShearNormal::free,
                                protocols::ShearNormal::unloaded}[*n];
  if (const toml::node* node = t.get("shear_normal");
      node && c.shear_normal != protocols::ShearNormal::fixed &&
      (c.loading != protocols::CreepLoading::shear || c.traction)) {
    reader.report({&node->source(), "protocol.shear_normal", reader.written(*node), "",
                   "\"fixed\" unless loading = \"shear\" on platens",
                   "only a shear platen can be left free along the normal"});
  }
  read_confinement(reader, t, path, c.confining);
  if (const toml::node* node = t.get("confining_pressure"); node && c.confining.on()) {
    if (c.loading != protocols::CreepLoading::compression) {
      reader.report({&node->source(), "protocol.confining_pressure", reader.written(*node),
                     dimension_name(dimensions::pressure), "0 unless loading = \"compression\"",
                     "a confining pressure acts on the lateral surface in compression"});
    }
  }
  namespace b = protocols::creep_bounds;
  reader.read_quantity(t, path, "precrack_width", rule_of(b::precrack_width, dimensions::length),
                       c.precrack_width);
  reader.read_quantity(t, path, "stress", rule_of(b::held_stress, dimensions::pressure), c.stress);
  reader.read_quantity(t, path, "stress_fraction",
                       rule_of(b::stress_fraction, dimensions::dimensionless), c.stress_fraction);
  reader.read_quantity(t, path, "ucs", rule_of(b::ucs, dimensions::pressure), c.ucs);
  if (t.contains("stress") && t.contains("stress_fraction")) {
    const toml::node* node = t.get("stress_fraction");
    reader.report({&node->source(), "protocol.stress_fraction", reader.written(*node), "", "",
                   "give either stress or stress_fraction (of ucs), not both"});
  }
  if (const toml::node* node = t.get("stress"); node && c.ucs > 0 && c.stress >= c.ucs) {
    reader.report({&node->source(), "protocol.stress", reader.written(*node),
                   dimension_name(dimensions::pressure),
                   "> 0 and < ucs = " + display(c.ucs, dimensions::pressure),
                   "a held stress at or above the UCS fails during the load-up"});
  }
  if (!t.contains("stress") && !t.contains("ucs")) {
    reader.report({&t.source(), "protocol.ucs", "", dimension_name(dimensions::pressure), "> 0",
                   "a creep test needs its target: protocol.ucs (the specimen's UCS, measured "
                   "by a UCS test of the same scene) with stress_fraction, or protocol.stress"});
  }
  reader.read_quantity(t, path, "load_rate", rule_of(b::load_rate, dimensions::rate), c.load_rate);
  reader.read_quantity(t, path, "load_response",
                       rule_of(b::load_response, dimensions::dimensionless), c.load_response);
  reader.read_quantity(t, path, "hold_tolerance",
                       rule_of(b::hold_tolerance, dimensions::dimensionless), c.hold_tolerance);
  reader.read_quantity(t, path, "hold_deadband",
                       rule_of(b::hold_deadband, dimensions::dimensionless), c.hold_deadband);
  read_long(reader, t, path, "load_cycles", integer_rule_of(b::load_cycles), c.load_cycles);
  read_long(reader, t, path, "record_interval", integer_rule_of(b::record_interval),
            c.record_interval);
  reader.read_quantity(t, path, "fail_drop", rule_of(b::fail_drop, dimensions::dimensionless),
                       c.fail_drop);
  // The hold's three stress tolerances against each other, on the values after defaults.
  reader.check_pair(t, path, c.hold_deadband < c.hold_tolerance,
                    {"hold_deadband", "dimensionless",
                     fmt::format(">= 0 and < hold_tolerance = {:g}", c.hold_tolerance)},
                    {"hold_tolerance", "dimensionless",
                     fmt::format("> hold_deadband = {:g} and < 0.1", c.hold_deadband)},
                    "the platens' deadband must lie inside the tolerance of a held load");
  reader.check_pair(
      t, path, c.fail_drop > c.hold_tolerance,
      {"fail_drop", "dimensionless",
       fmt::format("> hold_tolerance = {:g} and < 1", c.hold_tolerance)},
      {"hold_tolerance", "dimensionless", fmt::format("< fail_drop = {:g}", c.fail_drop)},
      "a shortfall that counts as failure must exceed the tolerance of a held load");
  reader.read_quantity(t, path, "creep_strain_limit",
                       rule_of(b::creep_strain_limit, dimensions::dimensionless),
                       c.creep_strain_limit);
  reader.read_quantity(t, path, "lateral_limit",
                       rule_of(b::lateral_limit, dimensions::dimensionless), c.lateral_limit);
  reader.read_quantity(t, path, "max_time", rule_of(b::max_time, dimensions::time), c.max_time);
  read_long(reader, t, path, "max_steps", integer_rule_of(b::max_steps), c.max_steps);
  read_long(reader, t, path, "max_cycles", integer_rule_of(protocols::bounds::max_cycles),
            c.max_cycles);
  read_gauges(reader, t, path, c.gauges);
  reader.read_quantity_array(t, path, "snapshot_times", rule_of(b::snapshot_time, dimensions::time),
                             "[\"1e4 s\", \"1 d\"]", c.snapshot_times);
  reader.refuse_repeated_names(t, path, "snapshot_times", c.snapshot_times,
                               protocols::snapshot_time_name, "time, to the whole second,");
}

namespace {

/// The temperature and humidity keys of [corrosion] (kernels::CorrosionEnvironment): the
/// reference form (b1, b2 at reference_temperature and reference_humidity, with
/// activation_energy) or the activation form (rate_prefactor and activation_volume).
void read_environment(SceneReader& reader, const toml::table& t, kernels::CorrosionEnvironment& e) {
  constexpr std::string_view path = "corrosion";
  namespace kb = solver::corrosion_bounds;
  const auto temperature = rule_of(kb::temperature, dimensions::temperature);
  reader.read_quantity(t, path, "temperature", temperature, e.temperature);
  reader.read_quantity(t, path, "reference_temperature",
                       rule_of(kb::reference_temperature, dimensions::temperature),
                       e.reference_temperature);
  const auto molar = rule_of(kb::activation_energy, dimensions::molar_energy);
  reader.read_quantity(t, path, "activation_energy", molar, e.activation_energy);
  reader.read_quantity(t, path, "surface_term", rule_of(kb::surface_term, dimensions::molar_energy),
                       e.surface_term);
  const Dimension none = dimensions::dimensionless;
  reader.read_quantity(t, path, "humidity", rule_of(kb::humidity, none), e.humidity);
  reader.read_quantity(t, path, "reference_humidity", rule_of(kb::reference_humidity, none),
                       e.reference_humidity);
  reader.read_quantity(t, path, "humidity_order", rule_of(kb::humidity_order, none),
                       e.humidity_order);
  const QuantityRule prefactor = rule_of(kb::prefactor, stress_rate);
  const QuantityRule volume = rule_of(kb::activation_volume, dimensions::molar_volume);
  double v = 0;
  if (reader.read_quantity(t, path, "rate_prefactor", prefactor, v))
    e.prefactor_tension = e.prefactor_shear = v;
  if (reader.read_quantity(t, path, "activation_volume", volume, v))
    e.activation_volume_tension = e.activation_volume_shear = v;
  reader.read_quantity(t, path, "rate_prefactor_tension", prefactor, e.prefactor_tension);
  reader.read_quantity(t, path, "rate_prefactor_shear", prefactor, e.prefactor_shear);
  reader.read_quantity(t, path, "activation_volume_tension", volume, e.activation_volume_tension);
  reader.read_quantity(t, path, "activation_volume_shear", volume, e.activation_volume_shear);
  static constexpr const char* activation_keys[] = {
      "rate_prefactor",    "rate_prefactor_tension",    "rate_prefactor_shear",
      "activation_volume", "activation_volume_tension", "activation_volume_shear"};
  for (const char* key : activation_keys) e.activation = e.activation || t.contains(key);
  // One form or the other, each with what it needs.
  if (e.activation) {
    for (const char* key : {"b1", "b2", "b1_tension", "b2_tension", "b1_shear", "b2_shear",
                            "reference_temperature", "reference_humidity"}) {
      if (const toml::node* node = t.get(key)) {
        reader.report({&node->source(), std::string("corrosion.") + key, reader.written(*node), "",
                       "absent with rate_prefactor or activation_volume",
                       "give B1 and B2 at a reference (b1, b2, reference_temperature) or the "
                       "activation quantities (rate_prefactor, activation_volume), not both"});
      }
    }
  } else {
    if (const toml::node* node = t.get("surface_term")) {
      reader.report({&node->source(), "corrosion.surface_term", reader.written(*node), "",
                     "absent without rate_prefactor",
                     "the reference form's activation_energy is the whole E+ + v_M gamma / rho"});
    }
    if (const toml::node* node = t.get("temperature");
        node && e.temperature != e.reference_temperature && !t.contains("activation_energy")) {
      reader.report({&node->source(), "corrosion.temperature", reader.written(*node),
                     dimension_name(dimensions::temperature),
                     "the reference_temperature, or another with activation_energy",
                     "B1 at another temperature than its reference needs the activation energy"});
    }
  }
}

}  // namespace

void read_corrosion(SceneReader& reader, const toml::table& t, Scene& scene) {
  constexpr std::string_view path = "corrosion";
  solver::CorrosionSpec& k = scene.creep.corrosion;
  solver::CreepSettings& s = scene.creep.integrator;
  reader.check_keys(t, path,
                    {"b1",
                     "b2",
                     "b1_tension",
                     "b2_tension",
                     "b1_shear",
                     "b2_shear",
                     "threshold_fraction",
                     "threshold_tension",
                     "threshold_shear",
                     "threshold_of",
                     "integrator",
                     "step_cycles",
                     "first_step",
                     "min_step",
                     "max_step",
                     "shrink",
                     "grow",
                     "ratio_threshold",
                     "max_loss",
                     "window",
                     "relax_ratio",
                     "relax_cycles",
                     "relaxation",
                     "wake_fraction",
                     "ring",
                     "sweep_cycles",
                     "relax_damping",
                     "temperature",
                     "reference_temperature",
                     "activation_energy",
                     "surface_term",
                     "humidity",
                     "reference_humidity",
                     "humidity_order",
                     "rate_prefactor",
                     "rate_prefactor_tension",
                     "rate_prefactor_shear",
                     "activation_volume",
                     "activation_volume_tension",
                     "activation_volume_shear"});
  read_environment(reader, t, k.environment);
  namespace kb = solver::corrosion_bounds;
  const QuantityRule b1 = rule_of(kb::b1_tension, stress_rate);
  const QuantityRule b2 = rule_of(kb::b2_tension, inverse_stress);
  // b1 and b2 set both modes, as the paper's UCS specimen does; the per-mode keys override them.
  double v = 0;
  if (reader.read_quantity(t, path, "b1", b1, v)) k.law.b1_tension = k.law.b1_shear = v;
  if (reader.read_quantity(t, path, "b2", b2, v)) k.law.b2_tension = k.law.b2_shear = v;
  for (const auto& [shared, own] : {std::pair{"b1", "b1_tension"}, std::pair{"b1", "b1_shear"},
                                    std::pair{"b2", "b2_tension"}, std::pair{"b2", "b2_shear"}}) {
    if (t.contains(shared) && t.contains(own)) {
      const toml::node* node = t.get(own);
      reader.report({&node->source(), std::string("corrosion.") + own, reader.written(*node), "",
                     "", fmt::format("give either {} (both modes) or {}, not both", shared, own)});
    }
  }
  reader.read_quantity(t, path, "b1_tension", b1, k.law.b1_tension);
  reader.read_quantity(t, path, "b2_tension", b2, k.law.b2_tension);
  reader.read_quantity(t, path, "b1_shear", rule_of(kb::b1_shear, stress_rate), k.law.b1_shear);
  reader.read_quantity(t, path, "b2_shear", rule_of(kb::b2_shear, inverse_stress), k.law.b2_shear);
  reader.read_quantity(t, path, "threshold_fraction",
                       rule_of(kb::threshold_fraction, dimensions::dimensionless),
                       k.threshold_fraction);
  reader.read_quantity(t, path, "threshold_tension",
                       rule_of(kb::threshold_tension, dimensions::pressure), k.threshold_tension);
  reader.read_quantity(t, path, "threshold_shear",
                       rule_of(kb::threshold_shear, dimensions::pressure), k.threshold_shear);
  if (const auto i = reader.read_choice(t, path, "threshold_of", {"sub_contact", "peak"}))
    k.threshold_of = *i == 0 ? solver::ThresholdOf::sub_contact : solver::ThresholdOf::peak;
  // [protocol] is read first: the peak strength is its ucs.
  if (const toml::node* node = t.get("threshold_of");
      node && k.threshold_of == solver::ThresholdOf::peak && !(scene.creep.ucs > 0)) {
    reader.report({&node->source(), "corrosion.threshold_of", reader.written(*node), "",
                   "\"sub_contact\", or \"peak\" with protocol.ucs",
                   "a threshold of the peak strength needs the specimen's UCS (protocol.ucs)"});
  }
  // Of each sub-contact's own strength, a fraction of 1 puts every threshold at its strength:
  // where neither mode has an absolute threshold, nothing could ever corrode (a threshold of the
  // peak, or an absolute one, is checked against the model's strengths before any cycling).
  if (const toml::node* node = t.get("threshold_fraction");
      node && k.threshold_of == solver::ThresholdOf::sub_contact && k.threshold_fraction >= 1 &&
      !(k.threshold_tension > 0) && !(k.threshold_shear > 0) &&
      (k.law.b1_tension > 0 || k.law.b1_shear > 0)) {
    reader.report({&node->source(), "corrosion.threshold_fraction", reader.written(*node),
                   "dimensionless", ">= 0 and < 1 of each sub-contact's strength",
                   "at 1 every threshold equals its sub-contact's strength: nothing can corrode"});
  }
  if (const auto i = reader.read_choice(t, path, "integrator", {"adaptive", "event", "coupled"}))
    s.integrator = std::array{solver::CreepIntegrator::adaptive, solver::CreepIntegrator::event,
                              solver::CreepIntegrator::coupled}[*i];
  namespace ib = solver::creep_settings_bounds;
  read_long(reader, t, path, "step_cycles", integer_rule_of(ib::step_cycles), s.step_cycles);
  if (const toml::node* node = t.get("step_cycles"); node && s.step_cycles % 10 != 0)
    reader.report({&node->source(), "corrosion.step_cycles", reader.written(*node), "cycles",
                   "a multiple of 10",
                   "a coupled step is a whole number of the ratio's 10-cycle measuring intervals"});
  const Dimension none = dimensions::dimensionless;
  reader.read_quantity(t, path, "first_step", rule_of(ib::first_step, dimensions::time),
                       s.first_step);
  reader.read_quantity(t, path, "min_step", rule_of(ib::min_step, dimensions::time), s.min_step);
  reader.read_quantity(t, path, "max_step", rule_of(ib::max_step, dimensions::time), s.max_step);
  reader.read_quantity(t, path, "shrink", rule_of(ib::shrink, none), s.shrink);
  reader.read_quantity(t, path, "grow", rule_of(ib::grow, none), s.grow);
  reader.read_quantity(t, path, "ratio_threshold", rule_of(ib::ratio_threshold, none),
                       s.ratio_threshold);
  reader.read_quantity(t, path, "max_loss", rule_of(ib::max_loss, none), s.max_loss);
  reader.read_quantity(t, path, "window", rule_of(ib::window, none), s.window);
  reader.read_quantity(t, path, "relax_ratio", rule_of(ib::relax_ratio, none), s.relax_ratio);
  read_long(reader, t, path, "relax_cycles", integer_rule_of(ib::relax_cycles), s.relax_cycles);
  if (const auto i = reader.read_choice(t, path, "relaxation", {"local", "whole"}))
    s.local = *i == 0;
  reader.read_quantity(t, path, "wake_fraction", rule_of(ib::wake_fraction, none), s.wake_fraction);
  long ring = s.ring;
  read_long(reader, t, path, "ring", integer_rule_of(ib::ring), ring);
  s.ring = static_cast<int>(ring);
  read_long(reader, t, path, "sweep_cycles", integer_rule_of(ib::sweep_cycles), s.sweep_cycles);
  reader.read_quantity(t, path, "relax_damping", rule_of(ib::relax_damping, none), s.relax_damping);
  if (const toml::node* node = t.get("relax_damping");
      node != nullptr && !ib::relax_damping_settles(s.relax_damping))
    reader.report({&node->source(), "corrosion.relax_damping", reader.written(*node),
                   "dimensionless", ib::relax_damping.range, ib::relax_damping_message});
  // The adaptive steps' bounds against each other (the integrator checks them again before any
  // cycling, for specs built in code).
  auto order = [&](const char* key, bool ok, const std::string& range, const char* message) {
    const toml::node* node = t.get(key);
    if (node != nullptr && !ok)
      reader.report({&node->source(), std::string("corrosion.") + key, reader.written(*node),
                     dimension_name(dimensions::time), range, message});
  };
  order("max_step", s.max_step >= s.min_step,
        ">= min_step = " + display(s.min_step, dimensions::time),
        "the longest creep step must not be below the shortest");
  const std::string first_range = ">= min_step = " + display(s.min_step, dimensions::time) +
                                  " and <= max_step = " + display(s.max_step, dimensions::time);
  const char* first_message = "the first creep step must lie between the bounds";
  if (t.contains("first_step")) {
    order("first_step", s.first_step >= s.min_step && s.first_step <= s.max_step, first_range,
          first_message);
  } else if (s.max_step >= s.min_step) {
    // The default first step against a bound the scene moved past it.
    reader.check_pair(
        t, path, s.first_step <= s.max_step,
        {"max_step", "time (s)", ">= first_step = " + display(s.first_step, dimensions::time)},
        {"first_step", "", ""}, first_message);
    reader.check_pair(
        t, path, s.first_step >= s.min_step,
        {"min_step", "time (s)", "<= first_step = " + display(s.first_step, dimensions::time)},
        {"first_step", "", ""}, first_message);
  }
}

}  // namespace gbm::io::detail
