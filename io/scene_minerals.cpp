/// @file scene_minerals.cpp
/// Scene section [minerals]: the minerals of a mineral specimen and the interfaces between them
/// (docs/minerals.md, docs/scenes.md).

#include "io/scene_sections.hpp"

#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <string_view>

#include <fmt/format.h>

#include "engine/solver/corrosion_spec.hpp"

namespace gbm::io::detail {
namespace {

/// Every [[minerals.mineral]] table: name, fraction and the grain keys ([material.grain]'s where
/// left out).
void read_mineral_list(SceneReader& reader, const toml::node& node, Scene& scene) {
  const std::string path = "minerals.mineral";
  const toml::array* array = node.as_array();
  if (array == nullptr || !array->is_array_of_tables() || array->empty()) {
    reader.report({&node.source(), path, reader.written(node), "", "1 to 16 tables",
                   fmt::format("expected an array of tables, one [[minerals.mineral]] per "
                               "mineral; got {}",
                               type_name(node))});
    return;
  }
  if (array->size() > model::max_minerals) {
    reader.report({&node.source(), path, std::to_string(array->size()), "", "1 to 16 tables",
                   fmt::format("at most {} minerals", model::max_minerals)});
    return;
  }
  namespace b = model::bounds;
  auto& list = scene.material.minerals.list;
  for (std::size_t i = 0; i < array->size(); ++i) {
    const toml::table& t = *(*array)[i].as_table();
    const std::string at = element_path(path, i);
    reader.check_keys(t, at, {"name", "fraction", "young", "poisson", "density"});
    model::Mineral x;
    x.grain = scene.material.grain;
    if (!reader.read_string(t, at, "name", x.name) || x.name.empty()) {
      if (!t.contains("name") || x.name.empty())
        reader.report({&t.source(), at + ".name", "", "", "a name of letters, digits, - or _",
                       "every mineral needs a name (its interfaces name it)"});
    }
    for (std::size_t j = 0; j < list.size(); ++j) {
      if (!x.name.empty() && list[j].name == x.name) {
        reader.report({&t.get("name")->source(), at + ".name", x.name, "", "a name of its own",
                       fmt::format("the name of minerals.mineral[{}] again", j)});
      }
    }
    if (!reader.read_quantity(t, at, "fraction",
                              rule_of(b::mineral_fraction, dimensions::dimensionless),
                              x.fraction) &&
        !t.contains("fraction")) {
      reader.report({&t.source(), at + ".fraction", "", "dimensionless", b::mineral_fraction.range,
                     "every mineral needs its volume fraction"});
    }
    reader.read_quantity(t, at, "young", rule_of(b::grain_young, dimensions::pressure),
                         x.grain.young);
    reader.read_quantity(t, at, "poisson", rule_of(b::grain_poisson, dimensions::dimensionless),
                         x.grain.poisson);
    reader.read_quantity(t, at, "density", rule_of(b::grain_density, dimensions::density),
                         x.grain.density);
    list.push_back(std::move(x));
  }
  double sum = 0.0;
  for (const model::Mineral& x : list) sum += x.fraction;
  if (std::abs(sum - 1.0) > 1e-6) {
    reader.report({&node.source(), "minerals.mineral.fraction", fmt::format("{:.9g}", sum),
                   "dimensionless", "a sum of 1 (to 1e-6)",
                   "the minerals' volume fractions must add up to 1"});
  }
}

/// The index of the mineral `name`, or none.
std::optional<std::size_t> mineral_named(const model::Minerals& m, const std::string& name) {
  for (std::size_t i = 0; i < m.list.size(); ++i)
    if (m.list[i].name == name) return i;
  return std::nullopt;
}

/// The values of an interface table (a [[minerals.interface]], [material.intragranular]) into
/// `f`, which holds the defaults: springs, strengths, friction and, in a creep test only, the
/// corrosion constants.
void read_interface_values(SceneReader& reader, const toml::table& t, const std::string& at,
                           const Scene& scene, model::Interface& f) {
  namespace b = model::bounds;
  namespace kb = solver::corrosion_bounds;
  reader.read_quantity(t, at, "normal_stiffness",
                       rule_of(b::normal_stiffness, dimensions::stiffness_per_area),
                       f.normal_stiffness);
  reader.read_quantity(t, at, "shear_stiffness",
                       rule_of(b::shear_stiffness, dimensions::stiffness_per_area),
                       f.shear_stiffness);
  reader.read_quantity(t, at, "tensile_strength",
                       rule_of(b::tensile_strength, dimensions::pressure), f.tensile_strength);
  reader.read_quantity(t, at, "cohesion", rule_of(b::cohesion, dimensions::pressure), f.cohesion);
  const bool friction_ok =
      reader.read_quantity(t, at, "friction", rule_of(b::friction, dimensions::angle),
                           f.friction) ||
      !t.contains("friction");
  const bool residual_ok =
      reader.read_quantity(t, at, "residual_friction",
                           rule_of(b::residual_friction, dimensions::angle), f.residual_friction) ||
      !t.contains("residual_friction");
  if (friction_ok && residual_ok) {
    reader.check_pair(
        t, at, f.residual_friction <= f.friction,
        {"residual_friction", "deg", fmt::format("<= friction ({:.6g} deg)", f.friction / degree)},
        {"friction", "deg",
         fmt::format(">= residual_friction ({:.6g} deg)", f.residual_friction / degree)},
        "the residual friction angle must not exceed the friction angle");
  }
  double v = 0.0;
  if (reader.read_quantity(t, at, "b1_tension", rule_of(kb::b1_tension, stress_rate), v))
    f.b1_tension = v;
  if (reader.read_quantity(t, at, "b2_tension", rule_of(kb::b2_tension, inverse_stress), v))
    f.b2_tension = v;
  if (reader.read_quantity(t, at, "b1_shear", rule_of(kb::b1_shear, stress_rate), v))
    f.b1_shear = v;
  if (reader.read_quantity(t, at, "b2_shear", rule_of(kb::b2_shear, inverse_stress), v))
    f.b2_shear = v;
  if (f.own_corrosion() && scene.protocol != Scene::Protocol::creep) {
    reader.report({&t.source(), at, "", "", "a [protocol] of kind \"creep\"",
                   "an interface's corrosion constants act only in a creep test"});
  }
}

/// Every [[minerals.interface]] table: which two minerals (`between`), and the keys that differ
/// from [material.contact]'s.
void read_interfaces(SceneReader& reader, const toml::node& node, Scene& scene) {
  const std::string path = "minerals.interface";
  model::Minerals& minerals = scene.material.minerals;
  const toml::array* array = node.as_array();
  if (array == nullptr || !array->is_array_of_tables()) {
    reader.report({&node.source(), path, reader.written(node), "", "",
                   fmt::format("expected an array of tables, one [[minerals.interface]] per pair "
                               "of minerals; got {}",
                               type_name(node))});
    return;
  }
  std::vector<int> given(minerals.interfaces.size(), -1);
  for (std::size_t i = 0; i < array->size(); ++i) {
    const toml::table& t = *(*array)[i].as_table();
    const std::string at = element_path(path, i);
    reader.check_keys(
        t, at,
        {"between", "normal_stiffness", "shear_stiffness", "tensile_strength", "cohesion",
         "friction", "residual_friction", "b1_tension", "b2_tension", "b1_shear", "b2_shear"});
    const toml::node* between = t.get("between");
    const toml::array* names = between ? between->as_array() : nullptr;
    const std::string range = "two names of [[minerals.mineral]], [\"quartz\", \"feldspar\"]";
    std::optional<std::size_t> first, second;
    if (names == nullptr || names->size() != 2 || !(*names)[0].is_string() ||
        !(*names)[1].is_string()) {
      reader.report({between ? &between->source() : &t.source(), at + ".between",
                     between ? reader.written(*between) : "", "", range,
                     "an interface names the two minerals it joins"});
      continue;
    }
    for (int k = 0; k < 2; ++k) {
      const std::string name = (*names)[static_cast<std::size_t>(k)].value_or(std::string());
      const auto index = mineral_named(minerals, name);
      if (!index) {
        reader.report({&between->source(), at + ".between", reader.written(*between), "", range,
                       fmt::format("no mineral is named \"{}\"", name)});
      }
      (k == 0 ? first : second) = index;
    }
    if (!first || !second) continue;
    const std::size_t index = model::interface_index(*first, *second);
    if (given[index] >= 0) {
      reader.report({&between->source(), at + ".between", reader.written(*between), "",
                     "each pair once",
                     fmt::format("the pair of minerals.interface[{}] again", given[index])});
      continue;
    }
    given[index] = static_cast<int>(i);
    read_interface_values(reader, t, at, scene, minerals.interfaces[index]);
  }
}

}  // namespace

void read_intragranular(SceneReader& reader, const toml::table& t, Scene& scene) {
  constexpr std::string_view path = "material.intragranular";
  reader.check_keys(
      t, path,
      {"normal_stiffness", "shear_stiffness", "tensile_strength", "cohesion", "friction",
       "residual_friction", "b1_tension", "b2_tension", "b1_shear", "b2_shear"});
  model::Interface f = model::interface_of(scene.material.contact);
  read_interface_values(reader, t, std::string(path), scene, f);
  scene.material.intragranular = f;
}

void read_minerals(SceneReader& reader, const toml::table& t, Scene& scene) {
  reader.check_keys(t, "minerals", {"seed", "mineral", "interface"});
  model::Minerals& minerals = scene.material.minerals;
  minerals = {};
  std::int64_t seed = 0;
  if (reader.read_integer(t, "minerals", "seed",
                          {0, std::numeric_limits<std::int64_t>::max(), ">= 0"}, seed))
    minerals.seed = static_cast<std::uint64_t>(seed);
  const toml::node* list = t.get("mineral");
  if (list == nullptr) {
    reader.report({&t.source(), "minerals.mineral", "", "", "1 to 16 tables",
                   "[minerals] needs its minerals, one [[minerals.mineral]] each"});
    return;
  }
  read_mineral_list(reader, *list, scene);
  // Every pair starts as [material.contact]; [[minerals.interface]] changes what it gives.
  const std::size_t n = minerals.list.size();
  minerals.interfaces.assign(n * (n + 1) / 2, model::interface_of(scene.material.contact));
  if (const toml::node* interfaces = t.get("interface"))
    read_interfaces(reader, *interfaces, scene);
}

}  // namespace gbm::io::detail
