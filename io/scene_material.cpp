/// @file scene_material.cpp
/// Scene section [material]: [material.grain] and [material.contact].

#include "io/scene_sections.hpp"

#include <cstdint>
#include <limits>
#include <string_view>

namespace gbm::io::detail {

void read_material(SceneReader& reader, const toml::table& t, Scene& scene, ReadFacts& facts) {
  // [material.intragranular] is read after [protocol] (read_intragranular).
  reader.check_keys(t, "material", {"grain", "contact", "intragranular"});
  if (const toml::table* g = reader.section(t, "material", "grain")) {
    constexpr std::string_view path = "material.grain";
    reader.check_keys(*g, path, {"young", "poisson", "density"});
    model::GrainMaterial& grain = scene.material.grain;
    namespace b = model::bounds;
    reader.read_quantity(*g, path, "young", rule_of(b::grain_young, dimensions::pressure),
                         grain.young);
    reader.read_quantity(*g, path, "poisson", rule_of(b::grain_poisson, dimensions::dimensionless),
                         grain.poisson);
    reader.read_quantity(*g, path, "density", rule_of(b::grain_density, dimensions::density),
                         grain.density);
  }
  if (const toml::table* c = reader.section(t, "material", "contact")) {
    constexpr std::string_view path = "material.contact";
    reader.check_keys(*c, path,
                      {"normal_stiffness", "shear_stiffness", "tensile_strength", "cohesion",
                       "friction", "residual_friction", "strength_scatter", "strength_seed"});
    model::ContactMaterial& contact = scene.material.contact;
    namespace b = model::bounds;
    reader.read_quantity(*c, path, "normal_stiffness",
                         rule_of(b::normal_stiffness, dimensions::stiffness_per_area),
                         contact.normal_stiffness);
    reader.read_quantity(*c, path, "shear_stiffness",
                         rule_of(b::shear_stiffness, dimensions::stiffness_per_area),
                         contact.shear_stiffness);
    reader.read_quantity(*c, path, "tensile_strength",
                         rule_of(b::tensile_strength, dimensions::pressure),
                         contact.tensile_strength);
    reader.read_quantity(*c, path, "cohesion", rule_of(b::cohesion, dimensions::pressure),
                         contact.cohesion);
    const bool friction_given = c->contains("friction");
    const bool friction_ok = reader.read_quantity(
        *c, path, "friction", rule_of(b::friction, dimensions::angle), contact.friction);
    facts.friction_valid = friction_ok || !friction_given;
    const bool residual_given = c->contains("residual_friction");
    const bool residual_ok = reader.read_quantity(*c, path, "residual_friction",
                                                  rule_of(b::residual_friction, dimensions::angle),
                                                  contact.residual_friction);
    facts.residual_valid = residual_ok || !residual_given;
    reader.read_quantity(*c, path, "strength_scatter",
                         rule_of(b::strength_scatter, dimensions::dimensionless),
                         contact.strength_scatter);
    std::int64_t seed = 0;
    if (reader.read_integer(*c, path, "strength_seed",
                            {0, std::numeric_limits<std::int64_t>::max(), ">= 0"}, seed)) {
      contact.strength_seed = static_cast<std::uint64_t>(seed);
    }
  }
}

}  // namespace gbm::io::detail
