// Tests of engine/geometry/laguerre: power cells, hidden seeds, thread determinism.

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>

#include "engine/geometry/laguerre.hpp"
#include "engine/geometry/tessellation.hpp"

using namespace gbm::geometry;

namespace {

SeedSet random_seeds(const ConvexDomain& domain, std::size_t n, std::uint64_t seed,
                     double radius_scale) {
  std::mt19937_64 engine(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  SeedSet s;
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d span = domain.hi - domain.lo;
    s.position.emplace_back(domain.lo.x() + u(engine) * span.x(),
                            domain.lo.y() + u(engine) * span.y(),
                            domain.lo.z() + u(engine) * span.z());
    s.radius.push_back(radius_scale * u(engine));
  }
  return s;
}

double power(const SeedSet& s, std::size_t i, const Eigen::Vector3d& x) {
  return (x - s.position[i]).squaredNorm() - s.radius[i] * s.radius[i];
}

}  // namespace

TEST_CASE("Laguerre cells are the power cells of their seeds", "[geometry][fast]") {
  DomainSpec spec;
  spec.kind = DomainKind::box;
  spec.box_size = Eigen::Vector3d(0.01, 0.01, 0.01);
  const ConvexDomain domain = make_convex_domain(spec);
  const SeedSet seeds = random_seeds(domain, 200, 7, 0.001);
  std::size_t hidden = 0;
  const auto cells = laguerre_cells(seeds, domain, &hidden);
  REQUIRE(cells.size() == 200);
  double total = 0.0;
  for (std::size_t i = 0; i < cells.size(); ++i) {
    if (cells[i].empty()) continue;
    double volume, surface;
    Eigen::Vector3d centroid;
    cells[i].measure(volume, surface, centroid);
    total += volume;
    // The centroid of a convex cell is inside it, so seed i has the least power distance there.
    double best = std::numeric_limits<double>::infinity();
    std::size_t owner = 0;
    for (std::size_t j = 0; j < seeds.position.size(); ++j) {
      const double p = power(seeds, j, centroid);
      if (p < best) {
        best = p;
        owner = j;
      }
    }
    CHECK(owner == i);
    // Every vertex lies inside the domain.
    for (const auto& v : cells[i].vertices) {
      for (const auto& plane : domain.planes) CHECK(plane.normal.dot(v) - plane.offset <= 1e-15);
    }
  }
  // The cells partition the domain.
  CHECK(total == Approx(domain.volume).epsilon(1e-12));
}

TEST_CASE("A seed with a much smaller weight inside a large one is hidden", "[geometry][fast]") {
  DomainSpec spec;
  spec.kind = DomainKind::box;
  spec.box_size = Eigen::Vector3d(1, 1, 1);
  const ConvexDomain domain = make_convex_domain(spec);
  SeedSet s;
  s.position = {Eigen::Vector3d(-0.25, 0, 0.5), Eigen::Vector3d(0.25, 0, 0.5),
                Eigen::Vector3d(-0.24, 0.0, 0.5)};
  s.radius = {0.5, 0.5, 0.0};
  std::size_t hidden = 0;
  const auto cells = laguerre_cells(s, domain, &hidden);
  CHECK(hidden == 1);
  CHECK(cells[2].empty());
  double v0, v1, a, b;
  Eigen::Vector3d c;
  cells[0].measure(v0, a, c);
  cells[1].measure(v1, b, c);
  CHECK(v0 + v1 == Approx(1.0).epsilon(1e-12));
  CHECK(v0 == Approx(0.5).epsilon(1e-12));  // equal weights: the bisector is the plane x = 0
}

TEST_CASE("Tessellation is byte-identical at 1 and 2 threads", "[geometry][fast]") {
  SpecimenSpec spec;
  spec.domain.diameter = 0.01;
  spec.domain.height = 0.02;
  spec.grains.count = 400;
  spec.grains.morphology.iterations = 6;
  set_geometry_threads(1);
  const Tessellation one = tessellate(spec);
  set_geometry_threads(2);
  const Tessellation two = tessellate(spec);
  set_geometry_threads(0);
  REQUIRE(one.vertices.size() == two.vertices.size());
  CHECK(std::memcmp(one.vertices.data(), two.vertices.data(),
                    one.vertices.size() * sizeof(Eigen::Vector3d)) == 0);
  CHECK(one.face_vertices == two.face_vertices);
  CHECK(one.face_offsets == two.face_offsets);
  CHECK(one.face_front == two.face_front);
  CHECK(one.face_back == two.face_back);
  CHECK(one.grain_faces == two.grain_faces);
  CHECK(std::memcmp(one.seeds.data(), two.seeds.data(),
                    one.seeds.size() * sizeof(Eigen::Vector3d)) == 0);
}

TEST_CASE("Seeds ordered along a Morton curve keep their geometry and give neighbours near ids",
          "[geometry][fast]") {
  DomainSpec spec;
  spec.kind = DomainKind::box;
  spec.box_size = Eigen::Vector3d(0.01, 0.01, 0.01);
  const ConvexDomain domain = make_convex_domain(spec);
  const SeedSet original = random_seeds(domain, 400, 11, 0.0002);
  SeedSet ordered = original;
  order_along_curve(ordered, domain);
  REQUIRE(ordered.position.size() == original.position.size());
  // A permutation: every seed is still there, with its own weight.
  std::vector<bool> used(original.position.size(), false);
  for (std::size_t i = 0; i < ordered.position.size(); ++i) {
    bool found = false;
    for (std::size_t j = 0; j < original.position.size() && !found; ++j) {
      if (!used[j] && ordered.position[i] == original.position[j] &&
          ordered.radius[i] == original.radius[j]) {
        used[j] = found = true;
      }
    }
    CHECK(found);
  }
  // Face neighbours: the median id gap falls well below that of the random numbering (about n / 3).
  auto median_gap = [&](const SeedSet& s) {
    const auto cells = laguerre_cells(s, domain);
    std::vector<double> gaps;
    for (std::size_t i = 0; i < cells.size(); ++i) {
      for (std::int64_t label : cells[i].face_label) {
        if (label > static_cast<std::int64_t>(i)) gaps.push_back(static_cast<double>(label - i));
      }
    }
    std::sort(gaps.begin(), gaps.end());
    return gaps[gaps.size() / 2];
  };
  const double random_gap = median_gap(original);
  const double curve_gap = median_gap(ordered);
  INFO("median neighbour id gap: random " << random_gap << ", curve " << curve_gap);
  CHECK(random_gap > 80.0);
  CHECK(curve_gap < 0.25 * random_gap);
}
