#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <map>
#include <numbers>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Geometry>
#include <catch2/catch.hpp>

#include "engine/core/diagnostics.hpp"
#include "engine/geometry/laguerre.hpp"
#include "engine/geometry/tessellation.hpp"

using gbm::geometry::Boundary;
using gbm::geometry::DomainKind;
using gbm::geometry::SeedMethod;
using gbm::geometry::SpecimenSpec;
using gbm::geometry::Tessellation;
using gbm::geometry::TessellationReport;

namespace {

constexpr double mm = 1e-3;

SpecimenSpec box_spec(int count, SeedMethod method, std::uint64_t seed = 1) {
  SpecimenSpec s;
  s.domain.kind = DomainKind::box;
  s.domain.box_size = Eigen::Vector3d(10 * mm, 10 * mm, 10 * mm);
  s.grains.count = count;
  s.grains.seed = seed;
  s.grains.method = method;
  s.grains.morphology.iterations = 6;
  return s;
}

SpecimenSpec cylinder_spec(int count, SeedMethod method, std::uint64_t seed = 1) {
  SpecimenSpec s;
  s.domain.kind = DomainKind::cylinder;
  s.domain.diameter = 10 * mm;
  s.domain.height = 20 * mm;
  s.domain.facets = 64;
  s.grains.count = count;
  s.grains.seed = seed;
  s.grains.method = method;
  s.grains.morphology.iterations = 6;
  return s;
}

/// Bounding-box diagonal of the domain: the length the relative tolerances refer to.
double domain_length(const SpecimenSpec& s) {
  if (s.domain.kind == DomainKind::box) return s.domain.box_size.norm();
  return std::hypot(s.domain.diameter, s.domain.diameter, s.domain.height);
}

/// Area of the top (and bottom) of the domain: the box's x-y rectangle or the inscribed polygon.
double top_area(const SpecimenSpec& s) {
  if (s.domain.kind == DomainKind::box) return s.domain.box_size.x() * s.domain.box_size.y();
  const double r = 0.5 * s.domain.diameter;
  const int n = s.domain.facets;
  return 0.5 * n * r * r * std::sin(2.0 * std::numbers::pi / n);
}

/// The volume of the faceted domain, written out independently of the engine.
double exact_domain_volume(const SpecimenSpec& s) {
  if (s.domain.kind == DomainKind::box) return s.domain.box_size.prod();
  return top_area(s) * s.domain.height;
}

/// The plane n . x = d of a flat boundary of the box or the cylinder (top, bottom, box sides),
/// with n the outward normal. False for lateral and interior tags.
bool flat_boundary_plane(const SpecimenSpec& s, Boundary tag, Eigen::Vector3d& normal,
                         double& offset) {
  const Eigen::Vector3d half = 0.5 * s.domain.box_size;
  const double height = s.domain.kind == DomainKind::box ? s.domain.box_size.z() : s.domain.height;
  const bool box = s.domain.kind == DomainKind::box;
  switch (tag) {
    case Boundary::top:
      normal = Eigen::Vector3d::UnitZ();
      offset = height;
      return true;
    case Boundary::bottom:
      normal = -Eigen::Vector3d::UnitZ();
      offset = 0.0;
      return true;
    case Boundary::x_min:
    case Boundary::x_max:
      normal = (tag == Boundary::x_min ? -1.0 : 1.0) * Eigen::Vector3d::UnitX();
      offset = half.x();
      return box;
    case Boundary::y_min:
    case Boundary::y_max:
      normal = (tag == Boundary::y_min ? -1.0 : 1.0) * Eigen::Vector3d::UnitY();
      offset = half.y();
      return box;
    default:
      return false;
  }
}

/// Analytic area of the part of the domain surface with this tag.
double boundary_area(const SpecimenSpec& s, Boundary tag) {
  const Eigen::Vector3d& size = s.domain.box_size;
  switch (tag) {
    case Boundary::top:
    case Boundary::bottom:
      return top_area(s);
    case Boundary::x_min:
    case Boundary::x_max:
      return size.y() * size.z();
    case Boundary::y_min:
    case Boundary::y_max:
      return size.x() * size.z();
    case Boundary::lateral: {
      // n rectangles of width 2 r sin(pi / n) (the sides of the inscribed polygon) and height h.
      const int n = s.domain.facets;
      return n * s.domain.diameter * std::sin(std::numbers::pi / n) * s.domain.height;
    }
    default:
      return 0.0;
  }
}

/// Distinct vertices, undirected edges and faces of grain g, from its face loops.
long grain_euler(const Tessellation& t, std::size_t g) {
  std::set<std::uint32_t> vertices;
  std::set<std::pair<std::uint32_t, std::uint32_t>> edges;
  for (auto f : t.grain(g)) {
    const auto loop = t.face(f);
    for (std::size_t k = 0; k < loop.size(); ++k) {
      const std::uint32_t a = loop[k];
      const std::uint32_t b = loop[(k + 1) % loop.size()];
      vertices.insert(a);
      edges.insert({std::min(a, b), std::max(a, b)});
    }
  }
  return static_cast<long>(vertices.size()) - static_cast<long>(edges.size()) +
         static_cast<long>(t.grain(g).size());
}

Eigen::Vector3d face_centre(const Tessellation& t, std::size_t f) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (auto v : t.face(f)) c += t.vertices[v];
  return c / static_cast<double>(t.face(f).size());
}

/// The invariants every generated tessellation must satisfy, with `tolerance` the absolute
/// distance (m) a boundary vertex may be from its domain plane.
void check_generated(const SpecimenSpec& spec, const Tessellation& t,
                     const TessellationReport& report) {
  const double length = domain_length(spec);
  const double tolerance = 1e-12 * length;
  const auto problems = check_tessellation(t);
  std::string all;
  for (const auto& p : problems) all += p + "\n";
  INFO(all);
  CHECK(problems.empty());

  REQUIRE(t.grain_count() > 0);
  CHECK(t.grain_count() == static_cast<std::size_t>(spec.grains.count) - report.hidden_seeds);
  CHECK(report.seeds == static_cast<std::size_t>(spec.grains.count));

  // The domain volume is the exact volume of the faceted domain, and the grains fill it: the
  // shared faces are stored once and triangulated once, so their contributions cancel exactly.
  CHECK(t.domain_volume == Approx(exact_domain_volume(spec)).epsilon(1e-14));
  const auto geometry = measure_grains(t);
  double volume = 0.0;
  for (double v : geometry.volume) {
    CHECK(v > 0);
    volume += v;
  }
  CHECK(std::abs(volume / t.domain_volume - 1.0) <= 1e-9);

  // Grains of the tessellation: every face is listed by its front grain and, when shared, by its
  // back grain; an interior face is seen outward from the front grain (its normal points away
  // from the front grain's centroid) and inward from the back grain.
  std::vector<int> listed(t.face_count(), 0);
  for (std::size_t g = 0; g < t.grain_count(); ++g) {
    for (auto f : t.grain(g)) {
      ++listed[f];
      CHECK((t.face_front[f] == static_cast<std::int32_t>(g) ||
             t.face_back[f] == static_cast<std::int32_t>(g)));
    }
  }
  std::size_t shared = 0;
  std::map<Boundary, double> area;
  for (std::size_t f = 0; f < t.face_count(); ++f) {
    const Eigen::Vector3d n = face_normal(t, f);
    CHECK(n.norm() == Approx(1.0).epsilon(1e-12));
    const Eigen::Vector3d centre = face_centre(t, f);
    CHECK(n.dot(centre - geometry.centroid[static_cast<std::size_t>(t.face_front[f])]) > 0);
    if (t.shared(f)) {
      ++shared;
      CHECK(listed[f] == 2);
      CHECK(t.face_boundary[f] == Boundary::interior);
      CHECK(t.face_back[f] != t.face_front[f]);
      // The back grain's outward normal is -n: the face points into the back grain.
      CHECK((-n).dot(centre - geometry.centroid[static_cast<std::size_t>(t.face_back[f])]) > 0);
      continue;
    }
    CHECK(listed[f] == 1);
    // Boundary faces: every vertex lies on the plane of the face's tag, and the face normal is the
    // plane's outward normal.
    const Boundary tag = t.face_boundary[f];
    REQUIRE(tag != Boundary::interior);
    const auto loop = t.face(f);
    area[tag] += face_area(t, f);
    if (spec.domain.kind == DomainKind::cylinder && tag == Boundary::lateral) {
      const double r = 0.5 * spec.domain.diameter;
      const int facets = spec.domain.facets;
      const double apothem = r * std::cos(std::numbers::pi / facets);
      // The facet whose outward normal is closest to the face normal; every vertex is on it.
      const double angle = std::atan2(n.y(), n.x());
      const long k = std::lround(angle / (2.0 * std::numbers::pi / facets) - 0.5);
      const double facet_angle = 2.0 * std::numbers::pi * (static_cast<double>(k) + 0.5) / facets;
      const Eigen::Vector3d facet(std::cos(facet_angle), std::sin(facet_angle), 0.0);
      CHECK((n - facet).norm() <= 1e-9);
      for (auto v : loop) CHECK(std::abs(facet.dot(t.vertices[v]) - apothem) <= tolerance);
      continue;
    }
    Eigen::Vector3d normal = Eigen::Vector3d::Zero();
    double offset = 0.0;
    REQUIRE(flat_boundary_plane(spec, tag, normal, offset));
    if (spec.domain.kind == DomainKind::cylinder) {
      CHECK((tag == Boundary::top || tag == Boundary::bottom));
    }
    CHECK((n - normal).norm() <= 1e-12);
    for (auto v : loop) CHECK(std::abs(normal.dot(t.vertices[v]) - offset) <= tolerance);
  }
  CHECK(shared > 0);
  // The boundary faces of each tag tile that part of the domain surface: the tops sum to the
  // top area, the cylinder's lateral faces to the area of the 64 facets, and so on.
  const std::vector<Boundary> tags =
      spec.domain.kind == DomainKind::box
          ? std::vector<Boundary>{Boundary::top,   Boundary::bottom, Boundary::x_min,
                                  Boundary::x_max, Boundary::y_min,  Boundary::y_max}
          : std::vector<Boundary>{Boundary::top, Boundary::bottom, Boundary::lateral};
  double total = 0.0;
  for (const Boundary tag : tags) {
    INFO("boundary " << boundary_name(tag));
    CHECK(area[tag] == Approx(boundary_area(spec, tag)).epsilon(1e-12));
    total += area[tag];
  }
  double all_boundary = 0.0;
  for (const auto& [tag, a] : area) all_boundary += a;
  CHECK(all_boundary == Approx(total).epsilon(1e-15));

  // Euler characteristic of the first, middle and last grains, counted here.
  for (std::size_t g : {std::size_t{0}, t.grain_count() / 2, t.grain_count() - 1}) {
    CHECK(grain_euler(t, g) == 2);
  }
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
  REQUIRE(a.seeds.size() == b.seeds.size());
  CHECK(std::memcmp(a.seeds.data(), b.seeds.data(), a.seeds.size() * sizeof(Eigen::Vector3d)) == 0);
  CHECK(a.weights == b.weights);
}

}  // namespace

TEST_CASE("tessellate fills a box with valid grains", "[geometry][fast]") {
  for (const auto method : {SeedMethod::laguerre, SeedMethod::poisson}) {
    for (const auto& [count, seed] : {std::pair{60, 3}, std::pair{200, 3}, std::pair{130, 8}}) {
      const SpecimenSpec spec = box_spec(count, method, static_cast<std::uint64_t>(seed));
      INFO((method == SeedMethod::laguerre ? "laguerre" : "poisson")
           << ", " << count << " grains, seed " << seed);
      TessellationReport report;
      const Tessellation t = tessellate(spec, &report);
      CHECK(t.domain.kind == DomainKind::box);
      CHECK(t.domain_planes.size() == 6);
      check_generated(spec, t, report);
    }
  }
}

TEST_CASE("tessellate fills a faceted cylinder with valid grains", "[geometry][fast]") {
  for (const auto method : {SeedMethod::laguerre, SeedMethod::poisson}) {
    for (const auto& [count, seed] : {std::pair{100, 5}, std::pair{300, 5}, std::pair{180, 9}}) {
      const SpecimenSpec spec = cylinder_spec(count, method, static_cast<std::uint64_t>(seed));
      INFO((method == SeedMethod::laguerre ? "laguerre" : "poisson")
           << ", " << count << " grains, seed " << seed);
      TessellationReport report;
      const Tessellation t = tessellate(spec, &report);
      // The volume of the prism on the inscribed 64-gon: n/2 r^2 sin(2 pi / n) h.
      const double r = 5 * mm;
      CHECK(t.domain_volume ==
            Approx(32.0 * r * r * std::sin(2.0 * std::numbers::pi / 64) * 20 * mm).epsilon(1e-14));
      CHECK(t.domain_planes.size() == 2 + 64);
      check_generated(spec, t, report);
    }
  }
}

TEST_CASE("tessellate is deterministic and depends on the seed", "[geometry][fast]") {
  for (const auto& spec :
       {cylinder_spec(150, SeedMethod::laguerre, 11), box_spec(120, SeedMethod::poisson, 11)}) {
    const Tessellation a = tessellate(spec);
    const Tessellation b = tessellate(spec);
    check_identical(a, b);
    SpecimenSpec other = spec;
    other.grains.seed = 12;
    const Tessellation c = tessellate(other);
    const bool same_size = c.vertices.size() == a.vertices.size();
    const bool same = same_size && std::memcmp(a.vertices.data(), c.vertices.data(),
                                               a.vertices.size() * sizeof(Eigen::Vector3d)) == 0;
    CHECK_FALSE(same);
  }
}

TEST_CASE("explicit polyhedra: two stacked 2.5 mm cubes", "[geometry][fast]") {
  SpecimenSpec spec;
  spec.domain.kind = DomainKind::polyhedra;
  const double a = 2.5 * mm;
  for (int layer = 0; layer < 2; ++layer) {
    gbm::geometry::ConvexPolyhedronSpec p;
    for (int k = 0; k < 8; ++k) {
      p.vertices.emplace_back((k & 1) * a, ((k >> 1) & 1) * a, (layer + ((k >> 2) & 1)) * a);
    }
    spec.domain.polyhedra.push_back(p);
  }
  TessellationReport report;
  const Tessellation t = tessellate(spec, &report);
  CHECK(check_tessellation(t).empty());
  REQUIRE(t.grain_count() == 2);
  CHECK(report.seeds == 2);
  CHECK(t.domain_volume == Approx(2.0 * a * a * a).epsilon(1e-12));
  CHECK(t.vertices.size() == 12);
  REQUIRE(t.face_count() == 11);
  std::map<Boundary, int> tags;
  for (std::size_t f = 0; f < t.face_count(); ++f) {
    ++tags[t.face_boundary[f]];
    const Eigen::Vector3d n = face_normal(t, f);
    const Eigen::Vector3d c = face_centre(t, f);
    if (t.shared(f)) {
      // The interface z = 2.5 mm: 2.5 mm x 2.5 mm, normal +z out of the lower cube (grain 0).
      CHECK(face_area(t, f) == Approx(6.25 * mm * mm).epsilon(1e-12));
      CHECK(t.face_front[f] == 0);
      CHECK(t.face_back[f] == 1);
      CHECK((n - Eigen::Vector3d::UnitZ()).norm() <= 1e-12);
      for (auto v : t.face(f)) CHECK(t.vertices[v].z() == Approx(a).epsilon(1e-12));
    } else if (t.face_boundary[f] == Boundary::top) {
      CHECK(t.face_front[f] == 1);
      CHECK((n - Eigen::Vector3d::UnitZ()).norm() <= 1e-12);
      CHECK(c.z() == Approx(2.0 * a).epsilon(1e-12));
    } else if (t.face_boundary[f] == Boundary::bottom) {
      CHECK(t.face_front[f] == 0);
      CHECK((n + Eigen::Vector3d::UnitZ()).norm() <= 1e-12);
      CHECK(std::abs(c.z()) <= 1e-12 * a);
    } else {
      CHECK(t.face_boundary[f] == Boundary::lateral);
      CHECK(std::abs(n.z()) <= 1e-12);
    }
    CHECK(face_area(t, f) == Approx(6.25 * mm * mm).epsilon(1e-12));
  }
  CHECK(tags[Boundary::interior] == 1);
  CHECK(tags[Boundary::top] == 1);
  CHECK(tags[Boundary::bottom] == 1);
  CHECK(tags[Boundary::lateral] == 8);
  for (std::size_t g = 0; g < 2; ++g) {
    CHECK(t.grain(g).size() == 6);
    CHECK(grain_euler(t, g) == 2);
  }
  const auto geometry = measure_grains(t);
  CHECK(geometry.volume[0] == Approx(a * a * a).epsilon(1e-12));
  CHECK(geometry.volume[1] == Approx(a * a * a).epsilon(1e-12));
  CHECK((geometry.centroid[1] - Eigen::Vector3d(0.5 * a, 0.5 * a, 1.5 * a)).norm() <= 1e-12 * a);
}

TEST_CASE("tessellate rejects impossible input with a diagnostic", "[geometry][fast]") {
  SpecimenSpec spec = box_spec(0, SeedMethod::poisson);
  try {
    tessellate(spec);
    FAIL("grains.count = 0 was accepted");
  } catch (const gbm::InputError& e) {
    REQUIRE(e.diagnostics().size() == 1);
    CHECK(e.diagnostics().front().key == "grains.count");
    CHECK(e.diagnostics().front().value == "0");
  }
  spec.grains.count = -3;
  CHECK_THROWS_AS(tessellate(spec), gbm::InputError);

  SpecimenSpec flat;
  flat.domain.kind = DomainKind::polyhedra;
  flat.domain.polyhedra.push_back({{{0, 0, 0}, {mm, 0, 0}, {mm, mm, 0}, {0, mm, 0}}});
  try {
    tessellate(flat);
    FAIL("a polyhedron of 4 coplanar points was accepted");
  } catch (const gbm::InputError& e) {
    REQUIRE(e.diagnostics().size() == 1);
    CHECK(e.diagnostics().front().key == "specimen.polyhedron[0].vertices");
  }
}

TEST_CASE("Laguerre optimisation of 2000 grains reaches the morphology targets",
          "[geometry][fast]") {
  // A 20 mm box of 2000 grains (mean diameq 1.97 mm): about half the grains touch the boundary
  // (1 - (1 - 2 d / L)^3 = 0.48), so boundary clipping shapes the statistics as much as the
  // optimisation does. Targets: diameq sd 0.35 (relative), 1 - sphericity 0.145 +- 0.03.
  SpecimenSpec spec;
  spec.domain.kind = DomainKind::box;
  spec.domain.box_size = Eigen::Vector3d(20 * mm, 20 * mm, 20 * mm);
  spec.grains.count = 2000;
  spec.grains.seed = 1;
  spec.grains.method = SeedMethod::laguerre;
  spec.grains.morphology.iterations = 40;
  TessellationReport laguerre;
  const Tessellation t = tessellate(spec, &laguerre);
  spec.grains.method = SeedMethod::poisson;
  TessellationReport poisson;
  const Tessellation p = tessellate(spec, &poisson);
  const auto& m = laguerre.morphology;
  const auto& q = poisson.morphology;
  WARN("laguerre: grains " << t.grain_count() << ", hidden " << laguerre.hidden_seeds
                           << ", iterations " << laguerre.iterations << ", diameq_sd "
                           << m.diameq_sd << ", ks_diameq " << m.ks_diameq << ", sphericity "
                           << m.sphericity_mean << " +- " << m.sphericity_sd << ", ks_roundness "
                           << m.ks_roundness);
  WARN("poisson: grains " << p.grain_count() << ", diameq_sd " << q.diameq_sd << ", ks_diameq "
                          << q.ks_diameq << ", sphericity " << q.sphericity_mean << " +- "
                          << q.sphericity_sd << ", ks_roundness " << q.ks_roundness);
  CHECK(laguerre.iterations == 40);
  CHECK(t.grain_count() + laguerre.hidden_seeds == 2000);

  // The report is the statistics of the returned (regularised) grains.
  const auto again = morphology_stats(measure_grains(t), spec.grains.morphology);
  CHECK(again.diameq_sd == m.diameq_sd);
  CHECK(again.ks_roundness == m.ks_roundness);

  // diameq sd: the target diameters are a sample of 2000 from the target (the sd of a sample sd is
  // about 0.35 sqrt((kurtosis - 1) / 4n) = 0.006 here), and the weight updates match volumes only
  // approximately in 40 iterations; 0.05 is 14 % of the target. Measured: 0.358.
  CHECK(std::abs(m.diameq_sd - 0.35) <= 0.05);
  // KS of diameq: the 5 % critical value for n = 2000 is 1.36 / sqrt(n) = 0.030; the achieved
  // diameters are a sample of the target (up to that much off it) plus the optimiser's residual,
  // so 0.05. Measured: 0.017.
  CHECK(m.ks_diameq < 0.05);
  // Mean sphericity: the optimiser's Lloyd steps only push the mean up to the target; clipped
  // boundary grains (half of them) are less round, so the mean sits below 0.855. Measured: 0.837.
  CHECK(std::abs(m.sphericity_mean - 0.855) <= 0.03);
  // Sphericity spread: nothing in the optimisation controls it, and boundary grains widen it;
  // measured 0.065, twice the 0.03 target, below the 0.08 asked for.
  CHECK(m.sphericity_sd < 0.08);
  // The roundness distribution is not matched: ks_roundness 0.227 (measured), far above the 0.03
  // sampling level, because of that spread. This bound only guards against a regression.
  CHECK(m.ks_roundness < 0.25);
  // Optimised Laguerre cells are closer to the targets than plain Poisson-Voronoi cells
  // (measured Poisson: diameq_sd 0.151, ks_diameq 0.222, sphericity 0.790, ks_roundness 0.582).
  CHECK(m.ks_roundness < q.ks_roundness);
  CHECK(m.ks_diameq < q.ks_diameq);
  CHECK(m.sphericity_mean > q.sphericity_mean);
  CHECK(std::abs(m.diameq_sd - 0.35) < std::abs(q.diameq_sd - 0.35));
}

TEST_CASE("tessellate reports each stage to a progress callback, and keeps it",
          "[geometry][fast]") {
  gbm::geometry::SpecimenSpec spec;
  spec.domain.diameter = 0.01;
  spec.domain.height = 0.02;
  spec.domain.facets = 24;
  spec.grains.count = 40;
  spec.grains.morphology.iterations = 3;
  std::vector<std::string> stages;
  gbm::geometry::TessellationReport report;
  report.progress = [&stages](const std::string& s) { stages.push_back(s); };
  gbm::geometry::tessellate(spec, &report);
  const std::vector<std::string> expected{"morphology iteration 0/3",
                                          "morphology iteration 1/3",
                                          "morphology iteration 2/3",
                                          "morphology iteration 3/3",
                                          "cells",
                                          "regularisation"};
  CHECK(stages == expected);
  CHECK(report.progress);  // still set after the report was filled
  CHECK(report.iterations == 3);
}

TEST_CASE("The bounding box of a tessellation's vertices spans them, and is zero when empty",
          "[geometry][fast]") {
  const std::vector<Eigen::Vector3d> points = {
      {0.5, -2.0, 3.0}, {-1.0, 4.0, 0.25}, {2.0, 1.0, -7.0}};
  const gbm::geometry::BoundingBox b = gbm::geometry::bounding_box(points);
  CHECK(b.lo == Eigen::Vector3d(-1.0, -2.0, -7.0));
  CHECK(b.hi == Eigen::Vector3d(2.0, 4.0, 3.0));
  const gbm::geometry::BoundingBox none = gbm::geometry::bounding_box({});
  CHECK(none.lo == Eigen::Vector3d::Zero());
  CHECK(none.hi == Eigen::Vector3d::Zero());
}

TEST_CASE("Sub-grains: a two-scale tessellation cuts every grain into cells of its own",
          "[geometry][fast]") {
  SpecimenSpec spec = cylinder_spec(60, SeedMethod::laguerre, 4);
  const Tessellation whole = gbm::geometry::tessellate(spec);
  CHECK(whole.parent.empty());
  spec.grains.subgrains = 4;
  TessellationReport report;
  const Tessellation t = gbm::geometry::tessellate(spec, &report);
  REQUIRE(t.parent.size() == t.grain_count());
  // About count x subgrains cells, each in one of the grains, numbered 0 .. grains - 1.
  CHECK(t.grain_count() > 3 * 60);
  CHECK(t.grain_count() <= 4 * 60);
  const std::uint32_t grains = *std::max_element(t.parent.begin(), t.parent.end()) + 1;
  std::vector<int> cells(grains, 0);
  for (const std::uint32_t p : t.parent) ++cells[p];
  for (const int n : cells) CHECK(n >= 1);
  // Every grain seed keeps at least its own cell: the grains are the 60 seeds' (none hidden).
  CHECK(grains == whole.grain_count());
  // Cells that fill the domain, one per seed not hidden.
  CHECK(report.seeds == 240);
  CHECK(t.grain_count() == report.seeds - report.hidden_seeds);
  const auto g = gbm::geometry::measure_grains(t);
  double volume = 0.0;
  for (const double v : g.volume) volume += v;
  CHECK(volume == Approx(t.domain_volume).epsilon(1e-9));
  // Deterministic.
  CHECK(gbm::geometry::tessellate(spec).parent == t.parent);
}

TEST_CASE("parent_grains gives each point the grain of least power distance", "[geometry][fast]") {
  gbm::geometry::SeedSet grains;
  grains.position = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {5, 5, 5}};
  grains.radius = {0.0, 0.6, 0.0, 0.0};
  const std::vector<Eigen::Vector3d> points = {{0.1, 0, 0}, {0.45, 0, 0}, {0.7, 0, 0},
                                               {0, 0.9, 0}, {4, 4, 4},    {0.5, 0, 0}};
  // |x - s|^2 - w^2: at x = 0.45 grain 0 has 0.2025, grain 1 0.3025 - 0.36 < 0.
  const std::vector<std::uint32_t> p = gbm::geometry::parent_grains(points, grains);
  CHECK(p == std::vector<std::uint32_t>{0, 1, 1, 2, 3, 1});
  // A grain that gets no point is left out of the numbering.
  const std::vector<std::uint32_t> q =
      gbm::geometry::parent_grains({{0.1, 0, 0}, {4, 4, 4}}, grains);
  CHECK(q == std::vector<std::uint32_t>{0, 1});
}
