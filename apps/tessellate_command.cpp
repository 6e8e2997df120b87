/// @file tessellate_command.cpp
/// `gbm tessellate`.

#include "apps/tessellate_command.hpp"

#include <chrono>

#include <fmt/format.h>

#include "engine/geometry/tessellation.hpp"
#include "engine/geometry/zoning.hpp"
#include "io/geometry_writer.hpp"

namespace gbm::apps {

std::string run_tessellate(const io::Scene& scene, const std::string& out_dir,
                           const std::string& build) {
  using clock = std::chrono::steady_clock;
  const auto start = clock::now();
  geometry::TessellationReport report;
  const geometry::Tessellation t = geometry::tessellate(scene.specimen, &report);
  const auto tessellated = clock::now();
  const geometry::Mesh mesh = geometry::zone_tessellation(t, scene.specimen.zoning);
  const geometry::ZoneQuality quality = geometry::zone_quality(mesh);
  const auto zoned = clock::now();
  if (!out_dir.empty()) io::write_geometry(out_dir, t, mesh, scene.text, build);
  const auto written = clock::now();

  std::size_t shared = 0;
  for (std::size_t f = 0; f < t.face_count(); ++f) shared += t.shared(f) ? 1 : 0;
  const double seconds = std::chrono::duration<double>(written - start).count();
  const auto& m = report.morphology;
  const auto& before = report.before_regularisation;
  const auto& after = report.after_regularisation;
  std::string json = "{\n";
  auto add = [&json](const char* key, const std::string& value) {
    if (json.size() > 2) json += ",\n";
    json += fmt::format("  \"{}\": {}", key, value);
  };
  auto number = [](double v) { return fmt::format("{:.6g}", v); };
  add("scene", fmt::format("\"{}\"", scene.name));
  add("grains", std::to_string(t.grain_count()));
  add("seeds", std::to_string(report.seeds));
  add("hidden_seeds", std::to_string(report.hidden_seeds));
  add("faces", std::to_string(t.face_count()));
  add("shared_faces", std::to_string(shared));
  add("boundary_faces", std::to_string(t.face_count() - shared));
  add("vertices", std::to_string(t.vertices.size()));
  add("zones", std::to_string(mesh.zones.size()));
  add("grid_points", std::to_string(mesh.points.size()));
  add("interface_pairs", std::to_string(mesh.pair_front.size()));
  add("domain_volume_mm3", number(t.domain_volume * 1e9));
  add("volume_error", number(quality.total_volume / t.domain_volume - 1.0));
  add("diameq_mean", number(m.diameq_mean * 1e3));
  add("diameq_sd", number(m.diameq_sd));
  add("sphericity_mean", number(m.sphericity_mean));
  add("sphericity_sd", number(m.sphericity_sd));
  add("ks_diameq", number(m.ks_diameq));
  add("ks_roundness", number(m.ks_roundness));
  add("optimisation_iterations", std::to_string(report.iterations));
  add("regularisation_length_mm", number(report.regularisation_length * 1e3));
  add("collapsed_edges", std::to_string(report.collapsed_edges));
  add("rejected_collapses", std::to_string(report.rejected_collapses));
  add("shortest_edge_before_mm", number(before.shortest_edge * 1e3));
  add("shortest_edge_after_mm", number(after.shortest_edge * 1e3));
  add("smallest_face_before_mm2", number(before.smallest_face * 1e6));
  add("smallest_face_after_mm2", number(after.smallest_face * 1e6));
  add("zone_shortest_edge_mm", number(quality.shortest_edge * 1e3));
  add("zone_longest_edge_mm", number(quality.longest_edge * 1e3));
  add("zone_smallest_volume_mm3", number(quality.smallest_volume * 1e9));
  add("zone_worst_aspect", number(quality.worst_aspect));
  add("zone_mean_aspect", number(quality.mean_aspect));
  add("tessellate_s", number(std::chrono::duration<double>(tessellated - start).count()));
  add("zoning_s", number(std::chrono::duration<double>(zoned - tessellated).count()));
  add("write_s", number(std::chrono::duration<double>(written - zoned).count()));
  add("wall_s", number(seconds));
  json += "\n}\n";
  return json;
}

}  // namespace gbm::apps
