/// @file scene_specimen.cpp
/// Scene sections of the specimen: [specimen] (with [[specimen.polyhedron]]), [grains] (with
/// grains.tess_file and [grains.morphology]) and [zoning].

#include "io/scene_sections.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include <fmt/format.h>
#include <Eigen/Geometry>

#include "io/neper_tess.hpp"

namespace gbm::io::detail {
namespace {

namespace fs = std::filesystem;

namespace gb = geometry::bounds;

/// Why the convex hull of `points` has no volume, or nullopt when it has.
std::optional<std::string> degeneracy(const std::vector<Eigen::Vector3d>& points) {
  constexpr double tolerance = 1e-9;
  const Eigen::Vector3d& p0 = points.front();
  std::size_t i1 = 0;
  for (std::size_t i = 1; i < points.size(); ++i) {
    if ((points[i] - p0).squaredNorm() > (points[i1] - p0).squaredNorm()) i1 = i;
  }
  const double extent = (points[i1] - p0).norm();
  if (extent == 0.0) return "all vertices coincide: the convex hull has no volume";
  const Eigen::Vector3d axis = (points[i1] - p0) / extent;
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  for (const auto& p : points) {
    const Eigen::Vector3d n = axis.cross(p - p0);
    if (n.norm() > normal.norm()) normal = n;
  }
  if (normal.norm() <= tolerance * extent) {
    return "the vertices are collinear: the convex hull has no volume";
  }
  normal.normalize();
  double height = 0.0;
  for (const auto& p : points) height = std::max(height, std::abs(normal.dot(p - p0)));
  if (height <= tolerance * extent) {
    return "the vertices are coplanar: the convex hull has no volume";
  }
  return std::nullopt;
}

void read_box_size(SceneReader& reader, const toml::node& node, geometry::DomainSpec& domain) {
  const std::string path = "specimen.size";
  const toml::array* array = node.as_array();
  if (array == nullptr || array->size() != 3) {
    reader.report(
        {&node.source(), path, reader.written(node), dimension_name(dimensions::length),
         fmt::format("3 lengths, each {}", gb::box_edge.range),
         array == nullptr
             ? fmt::format("expected an array of 3 lengths [x, y, z], got {}", type_name(node))
             : fmt::format("expected 3 lengths [x, y, z], got {}", array->size())});
    return;
  }
  Eigen::Vector3d size = domain.box_size;
  bool ok = true;
  for (std::size_t i = 0; i < 3; ++i) {
    ok = reader.to_quantity((*array)[i], element_path(path, i),
                            rule_of(gb::box_edge, dimensions::length), size[i]) &&
         ok;
  }
  if (ok) domain.box_size = size;
}

bool read_polyhedron(SceneReader& reader, const toml::table& t, const std::string& path,
                     geometry::ConvexPolyhedronSpec& polyhedron) {
  reader.check_keys(t, path, {"unit", "vertices"});
  double scale = 1.0;
  if (t.contains("unit") && !reader.read_length_scale(t, path, "unit", scale)) return false;
  const std::string vertices_path = child_path(path, "vertices");
  const toml::node* node = t.get("vertices");
  const std::string range =
      fmt::format(">= 4 points [x, y, z], each coordinate {}", gb::vertex_coordinate.range);
  const std::string unit = dimension_name(dimensions::length);
  if (node == nullptr) {
    reader.report({&t.source(), vertices_path, "", unit, range,
                   "a polyhedron needs vertices, at least 4 points of 3 coordinates"});
    return false;
  }
  const toml::array* points = node->as_array();
  if (points == nullptr || points->size() < 4) {
    reader.report(
        {&node->source(), vertices_path, reader.written(*node), unit, range,
         points == nullptr
             ? fmt::format("expected an array of points [[x, y, z], ...], got {}", type_name(*node))
             : fmt::format("expected at least 4 points, got {}", points->size())});
    return false;
  }
  const QuantityRule coordinate = rule_of(gb::vertex_coordinate, dimensions::length);
  bool ok = true;
  for (std::size_t i = 0; i < points->size(); ++i) {
    const toml::node& point_node = (*points)[i];
    const std::string point_path = element_path(vertices_path, i);
    const toml::array* point = point_node.as_array();
    if (point == nullptr || point->size() != 3) {
      reader.report({&point_node.source(), point_path, reader.written(point_node), unit, range,
                     point == nullptr
                         ? fmt::format("expected a point [x, y, z], got {}", type_name(point_node))
                         : fmt::format("expected 3 coordinates, got {}", point->size())});
      ok = false;
      continue;
    }
    Eigen::Vector3d p;
    for (std::size_t k = 0; k < 3; ++k) {
      ok = reader.to_quantity((*point)[k], element_path(point_path, k), coordinate, p[k], scale) &&
           ok;
    }
    polyhedron.vertices.push_back(p);
  }
  if (!ok) return false;
  if (const auto problem = degeneracy(polyhedron.vertices)) {
    reader.report({&node->source(), vertices_path, reader.written(*node), unit, range, *problem});
    return false;
  }
  return true;
}

void read_polyhedra(SceneReader& reader, const toml::node& node, geometry::DomainSpec& domain) {
  const std::string path = "specimen.polyhedron";
  const toml::array* array = node.as_array();
  if (array == nullptr || !array->is_array_of_tables()) {
    reader.report(
        {&node.source(), path, reader.written(node), "", "",
         fmt::format("expected an array of tables, one [[specimen.polyhedron]] per grain; "
                     "got {}",
                     type_name(node))});
    return;
  }
  for (std::size_t i = 0; i < array->size(); ++i) {
    const toml::table& t = *(*array)[i].as_table();
    geometry::ConvexPolyhedronSpec polyhedron;
    if (read_polyhedron(reader, t, element_path(path, i), polyhedron)) {
      domain.polyhedra.push_back(std::move(polyhedron));
    }
  }
}

void read_tess_file(SceneReader& reader, const toml::table& t, geometry::GrainSpec& grains) {
  std::string file;
  if (!reader.read_string(t, "grains", "tess_file", file) || file.empty()) return;
  const toml::node* node = t.get("tess_file");
  std::error_code ec;
  fs::path resolved = fs::path(file);
  if (resolved.is_relative()) resolved = reader.base_dir() / resolved;
  const fs::path absolute = fs::absolute(resolved, ec);
  if (!ec) resolved = absolute;
  resolved = resolved.lexically_normal();
  const auto fail = [&](std::string message) {
    reader.report({&node->source(), "grains.tess_file", reader.written(*node), "",
                   "a readable Neper .tess file; relative paths start from the scene file's folder",
                   std::move(message)});
  };
  if (!fs::exists(resolved, ec)) {
    fail(fmt::format("file not found: {}", resolved.string()));
    return;
  }
  if (!fs::is_regular_file(resolved, ec)) {
    fail(fmt::format("not a regular file: {}", resolved.string()));
    return;
  }
  std::ifstream in(resolved, std::ios::binary);
  if (!in) {
    fail(fmt::format("cannot read file: {}", resolved.string()));
    return;
  }
  grains.tess_file = resolved.string();
}

/// Reads the cells of grains.tess_file (in m, by grains.tess_length_scale). A problem of the .tess
/// file is reported with that file's name and line.
void read_tess_cells(SceneReader& reader, geometry::GrainSpec& grains) {
  try {
    grains.imported_cells = std::make_shared<const geometry::ImportedCells>(
        read_neper_tess(grains.tess_file, grains.tess_length_scale));
  } catch (const InputError& error) {
    reader.report_other_file(error.diagnostics());
  }
}

void read_morphology(SceneReader& reader, const toml::table& t, geometry::GrainSpec& grains) {
  constexpr std::string_view path = "grains.morphology";
  reader.check_keys(t, path, {"diameq_sd", "roundness_mean", "roundness_sd", "iterations"});
  geometry::MorphologySpec& m = grains.morphology;
  const auto ratio = [](const Bound& b) { return rule_of(b, dimensions::dimensionless); };
  reader.read_quantity(t, path, "diameq_sd", ratio(gb::diameq_sd), m.diameq_sd);
  reader.read_quantity(t, path, "roundness_mean", ratio(gb::roundness_mean), m.roundness_mean);
  reader.read_quantity(t, path, "roundness_sd", ratio(gb::roundness_sd), m.roundness_sd);
  std::int64_t iterations = 0;
  if (reader.read_integer(t, path, "iterations", integer_rule_of(gb::iterations), iterations)) {
    m.iterations = static_cast<int>(iterations);
  }
}

}  // namespace

void read_specimen(SceneReader& reader, const toml::table& t, Scene& scene) {
  constexpr std::string_view path = "specimen";
  reader.check_keys(t, path, {"shape", "diameter", "height", "facets", "size", "polyhedron"});
  geometry::DomainSpec& domain = scene.specimen.domain;
  if (const auto shape = reader.read_choice(t, path, "shape", {"cylinder", "box", "polyhedra"})) {
    constexpr std::array kinds{geometry::DomainKind::cylinder, geometry::DomainKind::box,
                               geometry::DomainKind::polyhedra};
    domain.kind = kinds[*shape];
  }
  reader.read_quantity(t, path, "diameter", rule_of(gb::diameter, dimensions::length),
                       domain.diameter);
  reader.read_quantity(t, path, "height", rule_of(gb::height, dimensions::length), domain.height);
  std::int64_t facets = 0;
  // At most geometry::max_facets (engine/geometry/specimen.hpp says why).
  if (reader.read_integer(t, path, "facets", integer_rule_of(gb::facets), facets)) {
    domain.facets = static_cast<int>(facets);
  }
  if (const toml::node* size = t.get("size")) read_box_size(reader, *size, domain);
  if (const toml::node* list = t.get("polyhedron")) read_polyhedra(reader, *list, domain);
}

void read_grains(SceneReader& reader, const toml::table& t, Scene& scene) {
  constexpr std::string_view path = "grains";
  reader.check_keys(t, path,
                    {"count", "seed", "method", "regularisation", "tess_file", "tess_unit",
                     "morphology", "subgrains"});
  geometry::GrainSpec& grains = scene.specimen.grains;
  std::int64_t value = 0;
  if (reader.read_integer(t, path, "count", integer_rule_of(gb::count), value)) {
    grains.count = static_cast<int>(value);
  }
  if (reader.read_integer(t, path, "seed", integer_rule_of(gb::seed), value)) {
    grains.seed = static_cast<std::uint64_t>(value);
  }
  if (const auto method = reader.read_choice(t, path, "method", {"laguerre", "poisson"})) {
    constexpr std::array methods{geometry::SeedMethod::laguerre, geometry::SeedMethod::poisson};
    grains.method = methods[*method];
  }
  reader.read_quantity(t, path, "regularisation",
                       rule_of(gb::regularisation, dimensions::dimensionless),
                       grains.regularisation);
  if (reader.read_integer(t, path, "subgrains", integer_rule_of(gb::subgrains), value)) {
    grains.subgrains = static_cast<int>(value);
    // Sub-grains are cut from generated grains; count x subgrains cells must fit the count's
    // bound.
    const toml::node* node = t.get("subgrains");
    if (grains.subgrains > 1 &&
        (t.contains("tess_file") || scene.specimen.domain.kind == geometry::DomainKind::polyhedra))
      reader.report({&node->source(), "grains.subgrains", reader.written(*node), "",
                     "1 for explicit polyhedra and imported cells",
                     "sub-grains are made for generated grains only"});
    if (static_cast<double>(grains.count) * grains.subgrains > gb::count.interval.upper)
      reader.report({&node->source(), "grains.subgrains", reader.written(*node), "",
                     "count x subgrains <= 2000000", "too many sub-grains in all"});
  }
  read_tess_file(reader, t, grains);
  reader.read_length_scale(t, path, "tess_unit", grains.tess_length_scale);
  if (!grains.tess_file.empty()) read_tess_cells(reader, grains);
  if (const toml::table* m = reader.section(t, path, "morphology"))
    read_morphology(reader, *m, grains);
}

void read_zoning(SceneReader& reader, const toml::table& t, Scene& scene, ReadFacts& facts) {
  constexpr std::string_view path = "zoning";
  reader.check_keys(t, path, {"mode", "max_edge"});
  geometry::ZoningSpec& zoning = scene.specimen.zoning;
  if (const auto mode = reader.read_choice(t, path, "mode", {"fan", "refined"})) {
    constexpr std::array modes{geometry::ZoningMode::fan, geometry::ZoningMode::refined};
    zoning.mode = modes[*mode];
  }
  facts.max_edge_ok = reader.read_quantity(
      t, path, "max_edge", rule_of(gb::max_edge, dimensions::length), zoning.max_edge);
}

}  // namespace gbm::io::detail
