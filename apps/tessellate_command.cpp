/// @file tessellate_command.cpp
/// `gbm tessellate`.

#include "apps/tessellate_command.hpp"
#include "apps/build_progress.hpp"

#include <chrono>

#include <fmt/format.h>

#include "engine/geometry/tessellation.hpp"
#include "engine/geometry/zoning.hpp"
#include "io/geometry_writer.hpp"
#include "io/json.hpp"

namespace gbm::apps {

std::string run_tessellate(const io::Scene& scene, const std::string& out_dir,
                           const std::string& build) {
  using clock = std::chrono::steady_clock;
  const auto start = clock::now();
  BuildProgress building(true, fmt::format("{} grains", scene.specimen.grains.count));
  geometry::TessellationReport report;
  report.progress = [&building](const std::string& stage) { building(stage); };
  const geometry::Tessellation t = geometry::tessellate(scene.specimen, &report);
  const auto tessellated = clock::now();
  building("zoning");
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
  io::Json json = io::Json::object();
  auto add = [&json](const char* key, io::Json value) { json[key] = std::move(value); };
  auto number = [](double v) { return io::json_number(v); };
  add("scene", scene.name);
  add("grains", t.grain_count());
  add("seeds", report.seeds);
  add("hidden_seeds", report.hidden_seeds);
  add("faces", t.face_count());
  add("shared_faces", shared);
  add("boundary_faces", t.face_count() - shared);
  add("vertices", t.vertices.size());
  add("zones", mesh.zones.size());
  add("grid_points", mesh.points.size());
  add("interface_pairs", mesh.pair_front.size());
  add("domain_volume_mm3", number(t.domain_volume * 1e9));
  add("volume_error", number(quality.total_volume / t.domain_volume - 1.0));
  add("diameq_mean", number(m.diameq_mean * 1e3));
  add("diameq_sd", number(m.diameq_sd));
  add("sphericity_mean", number(m.sphericity_mean));
  add("sphericity_sd", number(m.sphericity_sd));
  add("ks_diameq", number(m.ks_diameq));
  add("ks_roundness", number(m.ks_roundness));
  add("optimisation_iterations", report.iterations);
  add("regularisation_length_mm", number(report.regularisation_length * 1e3));
  add("collapsed_edges", report.collapsed_edges);
  add("rejected_collapses", report.rejected_collapses);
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
  return io::json_text(json);
}

}  // namespace gbm::apps
