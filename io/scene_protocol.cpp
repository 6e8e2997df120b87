/// @file scene_protocol.cpp
/// Scene section [protocol]: the laboratory test, UCS or Brazilian, and how it is driven.

#include "io/scene_sections.hpp"

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <fmt/format.h>

namespace gbm::io::detail {

void read_protocol(SceneReader& reader, const toml::table& t, Scene& scene) {
  constexpr std::string_view path = "protocol";
  if (const auto kind = reader.read_choice(t, path, "kind", {"ucs", "brazilian", "creep"})) {
    scene.protocol =
        std::array{Scene::Protocol::ucs, Scene::Protocol::brazilian, Scene::Protocol::creep}[*kind];
  }
  if (scene.protocol == Scene::Protocol::creep) {
    read_creep_protocol(reader, t, scene);
    return;
  }
  const bool ucs = scene.protocol == Scene::Protocol::ucs;
  if (ucs) {
    reader.check_keys(t, path,
                      {"kind",
                       "rate_control",
                       "max_strain_rate",
                       "min_strain_rate",
                       "strain_rate",
                       "displacement_per_cycle",
                       "ratio_target",
                       "crack_target",
                       "ratio_interval",
                       "platen_friction",
                       "stop_fraction",
                       "strain_limit",
                       "record_interval",
                       "max_cycles",
                       "snapshots",
                       "gauge_end_offset",
                       "gauge_axial_pairs",
                       "gauge_lateral_pairs",
                       "post_peak",
                       "relax_ratio",
                       "relax_cycles",
                       "lateral_rate",
                       "lateral_response",
                       "lateral_limit",
                       "lateral_from",
                       "confining_pressure",
                       "confining_rate",
                       "confining_ratio",
                       "confining_cycles"});
  } else {
    reader.check_keys(t, path,
                      {"kind", "rate_control", "max_strain_rate", "min_strain_rate", "strain_rate",
                       "displacement_per_cycle", "ratio_target", "crack_target", "ratio_interval",
                       "platen_friction", "stop_fraction", "strain_limit", "record_interval",
                       "max_cycles", "contact_half_angle"});
  }
  double strain_rate = 0, displacement = 0, stop = 0, limit = 0;
  bool friction = false;
  std::int64_t interval = 0, max_cycles = 0;
  namespace b = protocols::bounds;
  const bool has_rate = reader.read_quantity(
      t, path, "strain_rate", rule_of(b::strain_rate, dimensions::rate), strain_rate);
  const bool has_displacement =
      reader.read_quantity(t, path, "displacement_per_cycle",
                           rule_of(b::displacement_per_cycle, dimensions::length), displacement);
  if (t.contains("strain_rate") && t.contains("displacement_per_cycle")) {
    const toml::node* node = t.get("displacement_per_cycle");
    reader.report({&node->source(), child_path(path, "displacement_per_cycle"),
                   reader.written(*node), "", "",
                   "give either strain_rate or displacement_per_cycle, not both"});
  }
  std::optional<bool> adaptive;
  if (const auto control = reader.read_choice(t, path, "rate_control", {"fixed", "adaptive"}))
    adaptive = *control == 1;
  double max_rate = 0, min_rate = 0, ratio_target = 0;
  std::int64_t ratio_interval = 0;
  const bool has_max_rate = reader.read_quantity(
      t, path, "max_strain_rate", rule_of(b::max_strain_rate, dimensions::rate), max_rate);
  const bool has_min_rate = reader.read_quantity(
      t, path, "min_strain_rate", rule_of(b::min_strain_rate, dimensions::rate), min_rate);
  // A fixed rate or a displacement per cycle without rate_control means a fixed rate; with
  // rate_control = "adaptive" they are contradictions.
  if (!adaptive && (t.contains("strain_rate") || t.contains("displacement_per_cycle")))
    adaptive = false;
  if (adaptive && *adaptive) {
    for (const char* key : {"strain_rate", "displacement_per_cycle"}) {
      if (const toml::node* node = t.get(key)) {
        reader.report(
            {&node->source(), child_path(path, key), reader.written(*node), "",
             "absent with rate_control = \"adaptive\"",
             fmt::format("{} sets a fixed rate; an adaptive rate takes max_strain_rate and "
                         "min_strain_rate (or set rate_control = \"fixed\")",
                         key)});
      }
    }
  }
  const bool has_target = reader.read_quantity(
      t, path, "ratio_target", rule_of(b::ratio_target, dimensions::dimensionless), ratio_target);
  double crack_target = 0;
  const bool has_crack_target = reader.read_quantity(
      t, path, "crack_target", rule_of(b::crack_target, dimensions::rate), crack_target);
  const bool has_ratio_interval = reader.read_integer(
      t, path, "ratio_interval", integer_rule_of(b::ratio_interval), ratio_interval);
  const bool has_friction = reader.read_boolean(t, path, "platen_friction", friction);
  const bool has_stop = reader.read_quantity(
      t, path, "stop_fraction", rule_of(b::stop_fraction, dimensions::dimensionless), stop);
  const bool has_limit = reader.read_quantity(
      t, path, "strain_limit", rule_of(b::strain_limit, dimensions::dimensionless), limit);
  const bool has_interval = reader.read_integer(t, path, "record_interval",
                                                integer_rule_of(b::record_interval), interval);
  const bool has_max =
      reader.read_integer(t, path, "max_cycles", integer_rule_of(b::max_cycles), max_cycles);
  auto apply = [&](auto& spec) {
    if (has_rate) spec.strain_rate = strain_rate;
    if (has_displacement) spec.displacement_per_cycle = displacement;
    if (has_friction) spec.platen_friction = friction;
    if (has_stop) spec.stop_fraction = stop;
    if (has_limit) spec.strain_limit = limit;
    if (has_interval) spec.record_interval = static_cast<long>(interval);
    if (has_max) spec.max_cycles = static_cast<long>(max_cycles);
    if (adaptive) spec.adaptive.on = *adaptive;
    if (has_max_rate) spec.adaptive.max_strain_rate = max_rate;
    if (has_min_rate) spec.adaptive.min_strain_rate = min_rate;
    if (has_target) spec.adaptive.ratio_target = ratio_target;
    if (has_crack_target) spec.adaptive.crack_target = crack_target;
    if (has_ratio_interval) spec.adaptive.sample_interval = static_cast<long>(ratio_interval);
  };
  // Keys that bound each other: the adaptive floor and sample interval.
  auto check_adaptive = [&](const auto& spec) {
    if (const toml::node* node = t.get("min_strain_rate");
        node && has_min_rate && spec.adaptive.min_strain_rate > spec.adaptive.max_strain_rate) {
      reader.report({&node->source(), child_path(path, "min_strain_rate"), reader.written(*node),
                     "rate (1/s)",
                     "> 0 and <= max_strain_rate = " +
                         display(spec.adaptive.max_strain_rate, dimensions::rate),
                     "the adaptive rate's floor must not exceed its ceiling, max_strain_rate"});
    }
    reader.check_pair(t, path, spec.adaptive.sample_interval <= spec.record_interval,
                      {"ratio_interval", "cycles",
                       fmt::format(">= 1 and <= record_interval = {}", spec.record_interval)},
                      {"record_interval", "cycles",
                       fmt::format(">= ratio_interval = {}", spec.adaptive.sample_interval)},
                      "the ratio must be sampled at least once per record");
  };
  if (ucs) {
    apply(scene.ucs);
    check_adaptive(scene.ucs);
    read_gauges(reader, t, path, scene.ucs.gauges);
    if (const auto post =
            reader.read_choice(t, path, "post_peak", {"continue", "relax", "lateral"})) {
      scene.ucs.post_peak =
          std::array{protocols::PostPeak::keep_loading, protocols::PostPeak::relax,
                     protocols::PostPeak::lateral}[*post];
    }
    reader.read_quantity(t, path, "lateral_rate", rule_of(b::lateral_rate, dimensions::rate),
                         scene.ucs.lateral_rate);
    reader.read_quantity(t, path, "lateral_response",
                         rule_of(b::lateral_response, dimensions::dimensionless),
                         scene.ucs.lateral_response);
    reader.read_quantity(t, path, "lateral_limit",
                         rule_of(b::lateral_limit, dimensions::dimensionless),
                         scene.ucs.lateral_limit);
    reader.read_quantity(t, path, "lateral_from", rule_of(b::lateral_from, dimensions::pressure),
                         scene.ucs.lateral_from);
    reader.read_quantity(t, path, "relax_ratio", rule_of(b::relax_ratio, dimensions::dimensionless),
                         scene.ucs.relax_ratio);
    read_confinement(reader, t, path, scene.ucs.confining);
    std::int64_t relax_cycles = 0;
    if (reader.read_integer(t, path, "relax_cycles", integer_rule_of(b::relax_cycles),
                            relax_cycles)) {
      scene.ucs.relax_cycles = static_cast<long>(relax_cycles);
    }
    reader.read_quantity_array(t, path, "snapshots",
                               rule_of(b::snapshot_fraction, dimensions::dimensionless),
                               "[0.5, 1.0]", scene.ucs.snapshot_fractions);
    reader.refuse_repeated_names(t, path, "snapshots", scene.ucs.snapshot_fractions,
                                 protocols::fraction_name, "fraction, to the nearest percent,");
  } else {
    apply(scene.brazilian);
    check_adaptive(scene.brazilian);
    reader.read_quantity(t, path, "contact_half_angle",
                         rule_of(b::contact_half_angle, dimensions::angle),
                         scene.brazilian.contact_half_angle);
  }
}

void read_confinement(SceneReader& reader, const toml::table& t, std::string_view path,
                      protocols::ConfiningSpec& c) {
  namespace b = protocols::bounds;
  reader.read_quantity(t, path, "confining_pressure",
                       rule_of(b::confining_pressure, dimensions::pressure), c.pressure);
  reader.read_quantity(t, path, "confining_rate",
                       rule_of(b::confining_rate, dimensions::pressure_rate), c.rate);
  reader.read_quantity(t, path, "confining_ratio",
                       rule_of(b::confining_ratio, dimensions::dimensionless), c.ratio);
  std::int64_t cycles = 0;
  if (reader.read_integer(t, path, "confining_cycles", integer_rule_of(b::confining_cycles),
                          cycles))
    c.cycles = static_cast<long>(cycles);
}

void read_gauges(SceneReader& reader, const toml::table& t, std::string_view path,
                 monitor::GaugeSpec& gauges) {
  reader.read_quantity(t, path, "gauge_end_offset",
                       {dimensions::length, Interval::open_closed(0.0, 1.0), "> 0 and <= 1 m"},
                       gauges.end_offset);
  std::int64_t pairs = 0;
  if (reader.read_integer(t, path, "gauge_axial_pairs", {1, 64, ">= 1 and <= 64"}, pairs))
    gauges.axial_pairs = static_cast<int>(pairs);
  if (reader.read_integer(t, path, "gauge_lateral_pairs", {1, 64, ">= 1 and <= 64"}, pairs))
    gauges.lateral_pairs = static_cast<int>(pairs);
}

}  // namespace gbm::io::detail
