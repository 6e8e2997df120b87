/// @file scene_material.cpp
/// Scene section [material]: [material.grain] and [material.contact].

#include "io/scene_sections.hpp"

#include <cstdint>
#include <limits>
#include <string_view>

namespace gbm::io::detail {

void read_material(SceneReader& reader, const toml::table& t, Scene& scene, ReadFacts& facts) {
  reader.check_keys(t, "material", {"grain", "contact"});
  if (const toml::table* g = reader.section(t, "material", "grain")) {
    constexpr std::string_view path = "material.grain";
    reader.check_keys(*g, path, {"young", "poisson", "density"});
    model::GrainMaterial& grain = scene.material.grain;
    reader.read_quantity(*g, path, "young",
                         {dimensions::pressure,
                          {.lower = 0.0, .lower_inclusive = false, .upper = 1e13},
                          "> 0 and <= 1e13 Pa"},
                         grain.young);
    reader.read_quantity(
        *g, path, "poisson",
        {dimensions::dimensionless,
         {.lower = -1.0, .lower_inclusive = false, .upper = 0.5, .upper_inclusive = false},
         "> -1 and < 0.5"},
        grain.poisson);
    reader.read_quantity(*g, path, "density",
                         {dimensions::density,
                          {.lower = 0.0, .lower_inclusive = false, .upper = 1e5},
                          "> 0 and <= 1e5 kg/m3"},
                         grain.density);
  }
  if (const toml::table* c = reader.section(t, "material", "contact")) {
    constexpr std::string_view path = "material.contact";
    reader.check_keys(*c, path,
                      {"normal_stiffness", "shear_stiffness", "tensile_strength", "cohesion",
                       "friction", "residual_friction", "strength_scatter", "strength_seed"});
    model::ContactMaterial& contact = scene.material.contact;
    const QuantityRule stiffness{
        dimensions::stiffness_per_area, {.lower = 0.0, .lower_inclusive = false}, "> 0"};
    const QuantityRule strength{dimensions::pressure, {.lower = 0.0}, ">= 0"};
    reader.read_quantity(*c, path, "normal_stiffness", stiffness, contact.normal_stiffness);
    reader.read_quantity(*c, path, "shear_stiffness", stiffness, contact.shear_stiffness);
    reader.read_quantity(*c, path, "tensile_strength", strength, contact.tensile_strength);
    reader.read_quantity(*c, path, "cohesion", strength, contact.cohesion);
    const bool friction_given = c->contains("friction");
    const bool friction_ok =
        reader.read_quantity(*c, path, "friction",
                             {dimensions::angle,
                              {.lower = 0.0, .upper = 90.0 * degree, .upper_inclusive = false},
                              ">= 0 and < 90 deg"},
                             contact.friction);
    facts.friction_valid = friction_ok || !friction_given;
    const bool residual_given = c->contains("residual_friction");
    const bool residual_ok = reader.read_quantity(
        *c, path, "residual_friction", {dimensions::angle, {.lower = 0.0}, ">= 0 and <= friction"},
        contact.residual_friction);
    facts.residual_valid = residual_ok || !residual_given;
    reader.read_quantity(*c, path, "strength_scatter",
                         {dimensions::dimensionless, {.lower = 0.0, .upper = 1.0}, ">= 0 and <= 1"},
                         contact.strength_scatter);
    std::int64_t seed = 0;
    if (reader.read_integer(*c, path, "strength_seed",
                            {0, std::numeric_limits<std::int64_t>::max(), ">= 0"}, seed)) {
      contact.strength_seed = static_cast<std::uint64_t>(seed);
    }
  }
}

}  // namespace gbm::io::detail
