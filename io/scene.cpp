/// @file scene.cpp
/// Scene files: the sections in order (their schemas are in scene_specimen.cpp, scene_material.cpp,
/// scene_solver.cpp and scene_protocol.cpp), then the checks of keys against each other.

#include "io/scene.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>

#include <fmt/format.h>
#include <toml++/toml.h>
#include <Eigen/Geometry>

#include "engine/core/diagnostics.hpp"
#include "engine/geometry/tessellation.hpp"
#include "io/scene_reader.hpp"
#include "io/scene_sections.hpp"
#include "io/units.hpp"

namespace gbm::io {
namespace {

namespace fs = std::filesystem;
using namespace detail;

/// [scene]: the scene's name.
void read_scene(SceneReader& reader, const toml::table& t, Scene& scene) {
  reader.check_keys(t, "scene", {"name"});
  std::string name;
  if (reader.read_string(t, "scene", "name", name)) {
    if (name.empty()) {
      reader.report({&t.get("name")->source(), "scene.name", reader.written(*t.get("name")), "",
                     "a non-empty string", "the scene name must not be empty"});
    } else {
      scene.name = std::move(name);
    }
  }
}

// ---- checks across keys ----------------------------------------------------------------------

/// The largest accepted zone edge and its description, or nullopt when the domain was invalid.
std::optional<std::pair<double, std::string>> grain_size_bound(const geometry::SpecimenSpec& spec) {
  const geometry::DomainSpec& d = spec.domain;
  if (d.kind == geometry::DomainKind::polyhedra) {
    if (d.polyhedra.empty()) return std::nullopt;
    double smallest = infinity;
    for (const auto& p : d.polyhedra) {
      Eigen::Vector3d lo = p.vertices.front();
      Eigen::Vector3d hi = p.vertices.front();
      for (const auto& v : p.vertices) {
        lo = lo.cwiseMin(v);
        hi = hi.cwiseMax(v);
      }
      smallest = std::min(smallest, (hi - lo).norm());
    }
    return std::pair(smallest, std::string("the smallest polyhedron's bounding-box diagonal"));
  }
  const double volume = d.kind == geometry::DomainKind::cylinder
                            ? std::numbers::pi * d.diameter * d.diameter * d.height / 4.0
                            : d.box_size.prod();
  const double n = static_cast<double>(spec.grains.count);
  const double diameter = std::cbrt(6.0 * volume / (std::numbers::pi * n));
  return std::pair(diameter, std::string("the mean equivalent grain diameter"));
}

/// Keys of different sections that bound each other.
void check_combinations(SceneReader& reader, const toml::table& root, const Scene& scene,
                        const ReadFacts& facts) {
  const geometry::SpecimenSpec& spec = scene.specimen;
  const toml::node_view<const toml::node> specimen = root["specimen"];
  const toml::node_view<const toml::node> grains = root["grains"];
  const toml::node_view<const toml::node> zoning = root["zoning"];
  const bool polyhedra = spec.domain.kind == geometry::DomainKind::polyhedra;

  // The gauges' end offset, where the scene writes it, fits the specimen's height (the default
  // is cut to fit a short specimen; a value the scene wrote is refused instead of being cut).
  if (const toml::node* offset = root["protocol"]["gauge_end_offset"].node();
      offset != nullptr && !polyhedra && spec.grains.tess_file.empty()) {
    const double height = spec.domain.kind == geometry::DomainKind::box ? spec.domain.box_size.z()
                                                                        : spec.domain.height;
    const monitor::GaugeSpec& g =
        scene.protocol == Scene::Protocol::creep ? scene.creep.gauges : scene.ucs.gauges;
    const double most = monitor::max_end_offset_fraction * height;
    if (scene.protocol != Scene::Protocol::brazilian && g.end_offset > most) {
      reader.report(
          {&offset->source(), "protocol.gauge_end_offset", reader.written(*offset), "length (m)",
           "> 0 and <= a quarter of the specimen's height, " + display(most, dimensions::length),
           "the axial gauges must sit inside the specimen's ends"});
    }
  }

  // Explicit polyhedra.
  const toml::node* polyhedron_list = specimen["polyhedron"].node();
  if (polyhedra && polyhedron_list == nullptr) {
    const toml::node* shape = specimen["shape"].node();
    reader.report({shape != nullptr ? &shape->source() : nullptr, "specimen.polyhedron", "", "",
                   "at least 1 [[specimen.polyhedron]] table",
                   "shape = \"polyhedra\" needs at least one [[specimen.polyhedron]] table"});
  }
  if (!polyhedra && polyhedron_list != nullptr) {
    reader.report({&polyhedron_list->source(), "specimen.polyhedron", "", "", "",
                   "[[specimen.polyhedron]] tables need shape = \"polyhedra\" in [specimen]"});
  }
  const toml::node* tess = grains["tess_file"].node();
  if (polyhedra && !spec.grains.tess_file.empty()) {
    reader.report(
        {&tess->source(), "grains.tess_file", reader.written(*tess), "", "",
         "grains.tess_file cannot be combined with shape = \"polyhedra\": both define the "
         "grains"});
  }

  // Refined zoning.
  const toml::node* mode = zoning["mode"].node();
  const toml::node* max_edge = zoning["max_edge"].node();
  if (spec.zoning.mode == geometry::ZoningMode::refined && max_edge == nullptr) {
    reader.report({mode != nullptr ? &mode->source() : nullptr, "zoning.max_edge", "",
                   dimension_name(dimensions::length),
                   "> 0 and <= the mean equivalent grain diameter",
                   "zoning.mode = \"refined\" needs max_edge, the longest zone edge"});
  }
  if (max_edge != nullptr && facts.max_edge_ok && spec.grains.tess_file.empty()) {
    if (const auto bound = grain_size_bound(spec)) {
      if (spec.zoning.max_edge > bound->first) {
        reader.report({&max_edge->source(), "zoning.max_edge", reader.written(*max_edge),
                       dimension_name(dimensions::length),
                       fmt::format("> 0 and <= {} ({})", bound->second,
                                   display(bound->first, dimensions::length)),
                       fmt::format("max_edge {} is larger than a grain: it must not exceed {} ({})",
                                   display(spec.zoning.max_edge, dimensions::length), bound->second,
                                   display(bound->first, dimensions::length))});
      }
    }
  }

  // Friction angles.
  const model::ContactMaterial& contact = scene.material.contact;
  if (facts.friction_valid && facts.residual_valid &&
      contact.residual_friction > contact.friction) {
    const toml::node_view<const toml::node> c = root["material"]["contact"];
    const toml::node* where = c["residual_friction"].node();
    if (where == nullptr) where = c["friction"].node();
    reader.report(
        {where != nullptr ? &where->source() : nullptr, "material.contact.residual_friction",
         where != nullptr ? reader.written(*where) : "", dimension_name(dimensions::angle),
         fmt::format(">= 0 and <= friction ({})", display(contact.friction, dimensions::angle)),
         fmt::format("residual friction {} exceeds the friction angle {}",
                     display(contact.residual_friction, dimensions::angle),
                     display(contact.friction, dimensions::angle))});
  }

  // Quasi-static limits (docs/limits.md): damping and the platen rate per cycle. The same checks
  // run again when a run starts (solver, protocols).
  if (scene.solver.mode == solver::Mode::quasi_static) {
    const toml::node* damping = root["solver"]["damping"].node();
    if (scene.solver.damping >= 0 && !solver::damping_settles(scene.solver.damping)) {
      reader.report({damping != nullptr ? &damping->source() : nullptr, "solver.damping",
                     damping != nullptr ? reader.written(*damping) : "", "",
                     solver::quasi_static_damping_range, solver::quasi_static_damping_message});
    }
    const toml::node* safety = root["solver"]["safety"].node();
    if (scene.solver.safety > solver::max_quasi_static_safety && scene.solver.safety <= 1) {
      reader.report({safety != nullptr ? &safety->source() : nullptr, "solver.safety",
                     safety != nullptr ? reader.written(*safety) : "", "",
                     "> 0 and <= 0.5 in quasi-static mode",
                     "above 0.5 the scaled masses allow omega dt > 2 and the cycle runs away"});
    }
    const bool ucs = scene.protocol == Scene::Protocol::ucs;
    if (scene.protocol == Scene::Protocol::creep) return;  // its load rate is checked when read
    const protocols::AdaptiveRate& a = ucs ? scene.ucs.adaptive : scene.brazilian.adaptive;
    const double fixed = ucs ? scene.ucs.strain_rate : scene.brazilian.strain_rate;
    const double displacement =
        ucs ? scene.ucs.displacement_per_cycle : scene.brazilian.displacement_per_cycle;
    const char* key = a.on ? "max_strain_rate" : "strain_rate";
    const double rate = a.on ? a.max_strain_rate : fixed;
    if ((a.on || !(displacement > 0)) && rate > protocols::max_quasi_static_rate) {
      const toml::node* node = root["protocol"][key].node();
      reader.report(
          {node != nullptr ? &node->source() : nullptr, std::string("protocol.") + key,
           node != nullptr ? reader.written(*node) : "", dimension_name(dimensions::rate),
           fmt::format("<= {:g} per cycle in quasi-static mode", protocols::max_quasi_static_rate),
           "faster than this the platens outrun the relaxation and the response is dynamic, not "
           "quasi-static (docs/limits.md)"});
    }
  }
}

/// Reads the sections in order, then checks them against each other.
/// @throws InputError listing every problem.
/// Grains the scene gives itself (explicit polyhedra, or a .tess file's cells) are assembled
/// here, as `gbm tessellate` assembles them, so that `gbm scene` refuses a set that cannot make a
/// specimen (a cell of no volume, two polyhedra in one place, a face used twice): the same checks,
/// run once, in the engine. A generated specimen needs no such check.
void check_given_grains(const Scene& scene, const toml::table& root) {
  const geometry::SpecimenSpec& spec = scene.specimen;
  const bool imported = spec.grains.imported_cells != nullptr;
  if (!imported && spec.domain.kind != geometry::DomainKind::polyhedra) return;
  const std::string key = imported ? "grains.tess_file" : "specimen.polyhedron";
  const toml::node* node =
      imported ? root["grains"]["tess_file"].node() : root["specimen"]["polyhedron"].node();
  const int line = node != nullptr ? static_cast<int>(node->source().begin.line) : 0;
  const int column = node != nullptr ? static_cast<int>(node->source().begin.column) : 0;
  try {
    (void)geometry::tessellate(spec);
  } catch (const InputError& e) {
    std::vector<Diagnostic> d = e.diagnostics();
    for (Diagnostic& x : d) {
      if (x.file.empty()) {
        x.file = scene.source;
        x.line = line;
        x.column = column;
      }
    }
    throw InputError(std::move(d));
  } catch (const GeometryError& e) {
    throw InputError(Diagnostic{scene.source, line, column, key,
                                imported ? spec.grains.tess_file : "", "",
                                "cells that make a specimen",
                                std::string("the grains do not make a specimen: ") + e.what()});
  }
}

Scene read_scene_text(std::string_view text, const std::string& source, fs::path base_dir) {
  SceneReader reader(text, source, std::move(base_dir));
  Scene scene;
  scene.source = source;
  scene.text = std::string(text);
  const toml::table root = reader.parse();

  reader.check_keys(root, "",
                    {"scene", "specimen", "grains", "zoning", "material", "minerals", "solver",
                     "protocol", "corrosion"});
  ReadFacts facts;
  if (const toml::table* t = reader.section(root, "", "scene")) read_scene(reader, *t, scene);
  if (const toml::table* t = reader.section(root, "", "specimen")) read_specimen(reader, *t, scene);
  if (const toml::table* t = reader.section(root, "", "grains")) read_grains(reader, *t, scene);
  if (const toml::table* t = reader.section(root, "", "zoning"))
    read_zoning(reader, *t, scene, facts);
  if (const toml::table* t = reader.section(root, "", "material"))
    read_material(reader, *t, scene, facts);
  if (const toml::table* t = reader.section(root, "", "solver")) read_solver(reader, *t, scene);
  if (const toml::table* t = reader.section(root, "", "protocol")) read_protocol(reader, *t, scene);
  if (const toml::table* t = reader.section(root, "", "minerals")) read_minerals(reader, *t, scene);
  if (const toml::table* material = root["material"].as_table()) {
    if (const toml::table* t = reader.section(*material, "material", "intragranular"))
      read_intragranular(reader, *t, scene);
  }
  if (const toml::node* corrosion = root.get("corrosion")) {
    if (scene.protocol != Scene::Protocol::creep) {
      reader.report({&corrosion->source(), "corrosion", "", "", "a [protocol] of kind \"creep\"",
                     "[corrosion] acts only in a creep test: set [protocol] kind = \"creep\" or "
                     "remove the section"});
    } else if (const toml::table* t = reader.section(root, "", "corrosion")) {
      read_corrosion(reader, *t, scene);
    }
  }
  check_combinations(reader, root, scene, facts);
  reader.throw_problems();
  check_given_grains(scene, root);
  return scene;
}

/// Folder against which relative paths inside a scene are resolved.
fs::path base_directory(const std::string& source) {
  if (source.empty() || source.front() == '<') return fs::path(".");
  const fs::path parent = fs::path(source).parent_path();
  return parent.empty() ? fs::path(".") : parent;
}

}  // namespace

Scene parse_scene(std::string_view text, const std::string& source) {
  return read_scene_text(text, source, base_directory(source));
}

Scene load_scene(const std::string& path) {
  const auto fail = [&](const std::string& why) {
    Diagnostic d;
    d.file = path;
    d.message = fmt::format("cannot read scene file \"{}\": {}", path, why);
    throw InputError(std::move(d));
  };
  std::error_code ec;
  if (!fs::exists(path, ec)) fail("no such file");
  if (fs::is_directory(path, ec)) fail("it is a folder, not a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) fail("the file cannot be opened");
  std::ostringstream content;
  content << in.rdbuf();
  if (in.bad()) fail("reading failed");
  return parse_scene(content.str(), path);
}

Scene default_scene() {
  return parse_scene(default_scene_text(), "<default>");
}

}  // namespace gbm::io
