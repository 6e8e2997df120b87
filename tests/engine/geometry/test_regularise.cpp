#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <numbers>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Geometry>
#include <catch2/catch.hpp>

#include "engine/geometry/regularise.hpp"
#include "engine/geometry/tessellation.hpp"
#include "engine/geometry/zoning.hpp"

using gbm::geometry::Boundary;
using gbm::geometry::DomainKind;
using gbm::geometry::Plane;
using gbm::geometry::RegularisationResult;
using gbm::geometry::SeedMethod;
using gbm::geometry::SpecimenSpec;
using gbm::geometry::Tessellation;
using gbm::geometry::TessellationReport;

namespace {

constexpr double mm = 1e-3;

SpecimenSpec unregularised_box(int count, SeedMethod method, std::uint64_t seed) {
  SpecimenSpec s;
  s.domain.kind = DomainKind::box;
  s.domain.box_size = Eigen::Vector3d(10 * mm, 10 * mm, 10 * mm);
  s.grains.count = count;
  s.grains.seed = seed;
  s.grains.method = method;
  s.grains.morphology.iterations = 6;
  s.grains.regularisation = 0.0;
  return s;
}

SpecimenSpec unregularised_cylinder(int count, SeedMethod method, std::uint64_t seed) {
  SpecimenSpec s;
  s.domain.kind = DomainKind::cylinder;
  s.domain.diameter = 10 * mm;
  s.domain.height = 20 * mm;
  s.grains.count = count;
  s.grains.seed = seed;
  s.grains.method = method;
  s.grains.morphology.iterations = 6;
  s.grains.regularisation = 0.0;
  return s;
}

double mean_diameq(const Tessellation& t) {
  return std::cbrt(6.0 * t.domain_volume /
                   (std::numbers::pi * static_cast<double>(t.grain_count())));
}

double length_scale(const Tessellation& t) {
  Eigen::Vector3d lo = t.vertices.front();
  Eigen::Vector3d hi = t.vertices.front();
  for (const auto& v : t.vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  return (hi - lo).norm();
}

/// Distinct undirected edges and their lengths.
std::vector<double> edge_lengths(const Tessellation& t) {
  std::set<std::pair<std::uint32_t, std::uint32_t>> edges;
  for (std::size_t f = 0; f < t.face_count(); ++f) {
    const auto loop = t.face(f);
    for (std::size_t k = 0; k < loop.size(); ++k) {
      const std::uint32_t a = loop[k];
      const std::uint32_t b = loop[(k + 1) % loop.size()];
      edges.insert({std::min(a, b), std::max(a, b)});
    }
  }
  std::vector<double> lengths;
  for (const auto& [a, b] : edges) lengths.push_back((t.vertices[a] - t.vertices[b]).norm());
  return lengths;
}

std::size_t count_shorter(const std::vector<double>& lengths, double length) {
  return static_cast<std::size_t>(
      std::count_if(lengths.begin(), lengths.end(), [&](double l) { return l < length; }));
}

/// Vertices that lie on three or more domain planes: the corners of the domain.
std::vector<Eigen::Vector3d> domain_corners(const Tessellation& t, double tolerance) {
  std::vector<Eigen::Vector3d> corners;
  for (const auto& v : t.vertices) {
    int on = 0;
    for (const Plane& p : t.domain_planes)
      on += std::abs(p.normal.dot(v) - p.offset) <= tolerance ? 1 : 0;
    if (on >= 3) corners.push_back(v);
  }
  return corners;
}

void check_identical(const Tessellation& a, const Tessellation& b) {
  REQUIRE(a.vertices.size() == b.vertices.size());
  CHECK(std::memcmp(a.vertices.data(), b.vertices.data(),
                    a.vertices.size() * sizeof(Eigen::Vector3d)) == 0);
  CHECK(a.face_offsets == b.face_offsets);
  CHECK(a.face_vertices == b.face_vertices);
  CHECK(a.face_front == b.face_front);
  CHECK(a.face_back == b.face_back);
  CHECK(a.face_boundary == b.face_boundary);
  CHECK(a.grain_face_offsets == b.grain_face_offsets);
  CHECK(a.grain_faces == b.grain_faces);
}

/// Regularises a copy of `before` with edges shorter than `fraction` of the mean grain size and
/// checks what regularise() promises.
void check_regularise(const Tessellation& before, double fraction) {
  const double length = fraction * mean_diameq(before);
  const double scale = length_scale(before);
  const double on_plane = 1e-12 * scale;
  const std::vector<double> edges_before = edge_lengths(before);
  const double shortest_before = *std::min_element(edges_before.begin(), edges_before.end());
  const std::size_t short_before = count_shorter(edges_before, length);
  REQUIRE(short_before > 0);

  Tessellation t = before;
  const RegularisationResult r = regularise(t, length, t.domain_planes);
  INFO("length " << length << " m: " << short_before << " short edges of " << edges_before.size()
                 << ", collapsed " << r.collapsed << ", rejected " << r.rejected);

  const auto problems = check_tessellation(t);
  std::string all;
  for (const auto& p : problems) all += p + "\n";
  INFO(all);
  CHECK(problems.empty());
  CHECK(r.collapsed > 0);
  CHECK(t.grain_count() == before.grain_count());
  // Each collapse removes one vertex; no other vertex is lost.
  CHECK(t.vertices.size() + r.collapsed == before.vertices.size());
  CHECK(t.face_count() <= before.face_count());

  // The grains still fill the domain: faces are shared, so moving a vertex moves both sides.
  const auto geometry = measure_grains(t);
  double volume = 0.0;
  for (double v : geometry.volume) volume += v;
  CHECK(std::abs(volume / t.domain_volume - 1.0) <= 1e-9);
  CHECK(t.domain_volume == before.domain_volume);

  // Short edges: the shortest one grew, and every edge still shorter than the length is one whose
  // collapse was rejected. `rejected` counts rejected attempts (an edge is queued once per face
  // that lists it, and again when an end moves), so it bounds the surviving short edges loosely.
  const std::vector<double> edges_after = edge_lengths(t);
  const double shortest_after = *std::min_element(edges_after.begin(), edges_after.end());
  const std::size_t short_after = count_shorter(edges_after, length);
  INFO("shortest edge " << shortest_before << " -> " << shortest_after << " m, short edges "
                        << short_before << " -> " << short_after);
  CHECK(shortest_after > shortest_before);
  CHECK(short_after <= r.rejected);
  CHECK(short_after < short_before);
  CHECK(edges_after.size() < edges_before.size());

  // Boundary faces stay on their domain plane: every vertex of a boundary face lies on one domain
  // plane with the face's tag (for the cylinder: one of the 64 facets).
  for (std::size_t f = 0; f < t.face_count(); ++f) {
    if (t.shared(f)) {
      CHECK(t.face_boundary[f] == Boundary::interior);
      continue;
    }
    bool found = false;
    for (const Plane& p : t.domain_planes) {
      if (p.tag != t.face_boundary[f]) continue;
      bool on = true;
      for (auto v : t.face(f))
        on = on && std::abs(p.normal.dot(t.vertices[v]) - p.offset) <= on_plane;
      if (on) {
        found = true;
        CHECK((face_normal(t, f) - p.normal).norm() <= 1e-9);
        break;
      }
    }
    INFO("boundary face " << f << " (" << boundary_name(t.face_boundary[f]) << ")");
    CHECK(found);
  }
  // The corners of the domain are on three planes and cannot move (beyond the rounding of the
  // solve that puts a merged vertex on its planes).
  const auto corners_before = domain_corners(before, on_plane);
  const auto corners_after = domain_corners(t, on_plane);
  CHECK(corners_after.size() == corners_before.size());
  for (const auto& c : corners_before) {
    double nearest = std::numeric_limits<double>::infinity();
    for (const auto& d : corners_after) nearest = std::min(nearest, (c - d).norm());
    CHECK(nearest <= on_plane);
  }

  // Shared faces stay shared: the count of faces of each kind can only fall, and the interface of
  // the grains keeps (nearly) its area: collapsing an edge of length < h changes it by O(h^2) per
  // face, and the boundary area exactly not at all.
  std::size_t shared_before = 0;
  std::size_t shared_after = 0;
  double boundary_before = 0.0;
  double boundary_after = 0.0;
  for (std::size_t f = 0; f < before.face_count(); ++f) {
    shared_before += before.shared(f) ? 1 : 0;
    if (!before.shared(f)) boundary_before += face_area(before, f);
  }
  for (std::size_t f = 0; f < t.face_count(); ++f) {
    shared_after += t.shared(f) ? 1 : 0;
    if (!t.shared(f)) boundary_after += face_area(t, f);
  }
  CHECK(shared_after > 0);
  CHECK(shared_after <= shared_before);
  CHECK(boundary_after == Approx(boundary_before).epsilon(1e-12));

  // The fan zones that zoning builds (grain centroid + each face triangle) have positive volume.
  for (std::size_t g = 0; g < t.grain_count(); ++g) {
    for (auto f : t.grain(g)) {
      for (const auto& tri : face_triangles(t, f)) {
        double v = gbm::geometry::tetrahedron_volume(geometry.centroid[g], t.vertices[tri[0]],
                                                     t.vertices[tri[1]], t.vertices[tri[2]]);
        if (!t.outward(f, g)) v = -v;
        CHECK(v > 0);
      }
    }
  }

  // Deterministic: the same input gives the same output.
  Tessellation again = before;
  const RegularisationResult r2 = regularise(again, length, again.domain_planes);
  CHECK(r2.collapsed == r.collapsed);
  CHECK(r2.rejected == r.rejected);
  check_identical(t, again);
}

}  // namespace

TEST_CASE("regularise collapses short edges of a box tessellation", "[geometry][fast]") {
  for (const auto method : {SeedMethod::laguerre, SeedMethod::poisson}) {
    const SpecimenSpec spec = unregularised_box(150, method, 2);
    TessellationReport report;
    const Tessellation t = tessellate(spec, &report);
    CHECK(report.collapsed_edges == 0);
    CHECK(report.regularisation_length == 0.0);
    for (const double fraction : {0.05, 0.15}) {
      INFO((method == SeedMethod::laguerre ? "laguerre" : "poisson") << ", fraction " << fraction);
      check_regularise(t, fraction);
    }
  }
}

TEST_CASE("regularise keeps cylinder grains on the facets", "[geometry][fast]") {
  for (const auto method : {SeedMethod::laguerre, SeedMethod::poisson}) {
    const Tessellation t = tessellate(unregularised_cylinder(200, method, 4));
    for (const double fraction : {0.05, 0.15}) {
      INFO((method == SeedMethod::laguerre ? "laguerre" : "poisson") << ", fraction " << fraction);
      check_regularise(t, fraction);
    }
  }
}

TEST_CASE("regularise with length 0 changes nothing", "[geometry][fast]") {
  const Tessellation before = tessellate(unregularised_cylinder(120, SeedMethod::poisson, 9));
  Tessellation t = before;
  const RegularisationResult r = regularise(t, 0.0, t.domain_planes);
  CHECK(r.collapsed == 0);
  CHECK(r.rejected == 0);
  check_identical(t, before);
  // A length below the shortest edge changes nothing either.
  const auto lengths = edge_lengths(before);
  const RegularisationResult tiny =
      regularise(t, 0.5 * *std::min_element(lengths.begin(), lengths.end()), t.domain_planes);
  CHECK(tiny.collapsed == 0);
  CHECK(tiny.rejected == 0);
  check_identical(t, before);
}

TEST_CASE("tessellate regularises with grains.regularisation", "[geometry][fast]") {
  for (const auto& base : {unregularised_box(150, SeedMethod::poisson, 6),
                           unregularised_cylinder(200, SeedMethod::laguerre, 6)}) {
    SpecimenSpec spec = base;
    spec.grains.regularisation = 0.05;
    TessellationReport report;
    const Tessellation t = tessellate(spec, &report);
    INFO("shortest edge " << report.before_regularisation.shortest_edge << " -> "
                          << report.after_regularisation.shortest_edge << " m, collapsed "
                          << report.collapsed_edges << ", rejected " << report.rejected_collapses);
    CHECK(check_tessellation(t).empty());
    CHECK(report.regularisation_length == Approx(0.05 * mean_diameq(t)).epsilon(1e-12));
    CHECK(report.collapsed_edges > 0);
    CHECK(report.after_regularisation.shortest_edge > report.before_regularisation.shortest_edge);
    CHECK(report.after_regularisation.edges < report.before_regularisation.edges);
    // The same as tessellating without regularisation and regularising afterwards.
    Tessellation manual = tessellate(base);
    const RegularisationResult r =
        regularise(manual, report.regularisation_length, manual.domain_planes);
    CHECK(r.collapsed == report.collapsed_edges);
    CHECK(r.rejected == report.rejected_collapses);
    check_identical(t, manual);
  }
}
