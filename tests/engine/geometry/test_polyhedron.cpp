#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <random>
#include <set>
#include <utility>
#include <vector>

#include <Eigen/Geometry>
#include <catch2/catch.hpp>

#include "engine/geometry/polyhedron.hpp"

using gbm::geometry::ConvexCell;
using gbm::geometry::polyhedron_hull;

namespace {

constexpr std::int64_t cube_labels[6] = {10, 11, 12, 13, 14, 15};

ConvexCell unit_cube() {
  return ConvexCell::box(Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones(), cube_labels);
}

struct Measures {
  double volume = 0;
  double surface = 0;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
};

Measures measure(const ConvexCell& c) {
  Measures m;
  c.measure(m.volume, m.surface, m.centroid);
  return m;
}

std::vector<std::uint32_t> loop_of(const ConvexCell& c, std::size_t f) {
  return {c.face_vertices.begin() + c.face_offsets[f],
          c.face_vertices.begin() + c.face_offsets[f + 1]};
}

/// Newell normal (twice the area vector) of face f.
Eigen::Vector3d newell(const ConvexCell& c, std::size_t f) {
  const auto loop = loop_of(c, f);
  Eigen::Vector3d n = Eigen::Vector3d::Zero();
  for (std::size_t k = 0; k < loop.size(); ++k) {
    n += c.vertices[loop[k]].cross(c.vertices[loop[(k + 1) % loop.size()]]);
  }
  return n;
}

Eigen::Vector3d loop_centre(const ConvexCell& c, std::size_t f) {
  const auto loop = loop_of(c, f);
  Eigen::Vector3d s = Eigen::Vector3d::Zero();
  for (auto v : loop) s += c.vertices[v];
  return s / static_cast<double>(loop.size());
}

/// V - E + F counted from the face loops; also requires that every directed edge is used once and
/// its reverse once (a closed, consistently oriented surface) and that every stored vertex is used.
long euler_characteristic(const ConvexCell& c) {
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> directed;
  std::set<std::uint32_t> used;
  for (std::size_t f = 0; f < c.face_count(); ++f) {
    const auto loop = loop_of(c, f);
    REQUIRE(loop.size() >= 3);
    for (std::size_t k = 0; k < loop.size(); ++k) {
      ++directed[{loop[k], loop[(k + 1) % loop.size()]}];
      used.insert(loop[k]);
    }
  }
  std::size_t edges = 0;
  for (const auto& [edge, count] : directed) {
    CHECK(count == 1);
    const auto reverse = directed.find({edge.second, edge.first});
    REQUIRE(reverse != directed.end());
    CHECK(reverse->second == 1);
    if (edge.first < edge.second) ++edges;
  }
  CHECK(used.size() == c.vertices.size());
  return static_cast<long>(used.size()) - static_cast<long>(edges) +
         static_cast<long>(c.face_count());
}

/// Every face loop is planar, CCW seen from outside (its Newell normal points away from the
/// centroid), and every vertex of the cell is on the inner side of every face plane (convexity).
void check_faces_outward_and_convex(const ConvexCell& c, double tolerance) {
  const Eigen::Vector3d centroid = measure(c).centroid;
  for (std::size_t f = 0; f < c.face_count(); ++f) {
    const Eigen::Vector3d n = newell(c, f);
    REQUIRE(n.norm() > 0);
    const Eigen::Vector3d unit = n.normalized();
    const Eigen::Vector3d centre = loop_centre(c, f);
    CHECK(unit.dot(centre - centroid) > 0);
    for (auto v : loop_of(c, f)) CHECK(std::abs(unit.dot(c.vertices[v] - centre)) <= tolerance);
    for (const auto& x : c.vertices) CHECK(unit.dot(x - centre) <= tolerance);
  }
}

}  // namespace

TEST_CASE("ConvexCell::box has the exact volume, surface and centroid of the box",
          "[geometry][fast]") {
  const Eigen::Vector3d lo(-1.0, 0.5, 2.0);
  const Eigen::Vector3d hi(2.0, 1.5, 6.0);
  const ConvexCell c = ConvexCell::box(lo, hi, cube_labels);
  const Measures m = measure(c);
  // 3 x 1 x 4: the fan triangulation of planar rectangles is exact up to rounding.
  CHECK(m.volume == Approx(12.0).epsilon(1e-14));
  CHECK(m.surface == Approx(2.0 * (3.0 + 12.0 + 4.0)).epsilon(1e-14));
  CHECK((m.centroid - Eigen::Vector3d(0.5, 1.0, 4.0)).norm() <= 1e-14);
  CHECK(c.face_count() == 6);
  CHECK_FALSE(c.empty());
  CHECK(c.vertices.size() == 8);
  CHECK(euler_characteristic(c) == 2);
  check_faces_outward_and_convex(c, 1e-14);
  // Labels in the documented order -x, +x, -y, +y, -z, +z: the Newell normal of face k is the
  // matching axis direction.
  const Eigen::Vector3d axes[6] = {-Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitX(),
                                   -Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitY(),
                                   -Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitZ()};
  for (std::size_t f = 0; f < 6; ++f) {
    CHECK(c.face_label[f] == cube_labels[f]);
    CHECK((newell(c, f).normalized() - axes[f]).norm() <= 1e-15);
  }
}

TEST_CASE("clipping the unit cube by x + y + z <= 1.5 leaves the analytic half",
          "[geometry][fast]") {
  ConvexCell c = unit_cube();
  const Eigen::Vector3d normal = Eigen::Vector3d::Ones().normalized();
  const double offset = 1.5 / std::sqrt(3.0);
  REQUIRE(c.clip(normal, offset, 42, 1e-12));
  const Measures m = measure(c);
  // The cut-off piece is the corner tetrahedron at (1, 1, 1) with legs 1.5 (volume 1.5^3 / 6) less
  // the three tetrahedra with legs 0.5 that stick out of the cube (3 x 0.5^3 / 6): 0.5625 - 0.0625
  // = 0.5, so the kept part is exactly half the cube (x -> 1 - x maps one part onto the other).
  CHECK(m.volume == Approx(1.0 - (std::pow(1.5, 3) - 3.0 * std::pow(0.5, 3)) / 6.0).epsilon(1e-14));
  CHECK(m.volume == Approx(0.5).epsilon(1e-14));
  // The cut is a regular hexagon of side sqrt(2)/2 (area 3 sqrt(3) / 4); the six cube faces are cut
  // into complementary pieces, so the kept part has half of their area: 3.
  CHECK(m.surface == Approx(3.0 + 0.75 * std::sqrt(3.0)).epsilon(1e-14));
  // Centroid on the diagonal at 35/96: slices x = const of the kept half have area
  // A(x) = 1 - (x + 1/2)^2 / 2 for x <= 1/2 and (3/2 - x)^2 / 2 beyond, and
  // integral of x A(x) over [0, 1] = 31/384 + 39/384 = 35/192, divided by the volume 1/2.
  for (int k = 0; k < 3; ++k) CHECK(m.centroid[k] == Approx(35.0 / 96.0).epsilon(1e-14));
  // Faces: the six cube faces (each still cut) and the hexagon, labelled 42.
  CHECK(c.face_count() == 7);
  std::size_t hexagons = 0;
  for (std::size_t f = 0; f < c.face_count(); ++f) {
    if (c.face_label[f] != 42) continue;
    ++hexagons;
    CHECK(loop_of(c, f).size() == 6);
    for (auto v : loop_of(c, f)) CHECK(normal.dot(c.vertices[v]) == Approx(offset).epsilon(1e-14));
    // CCW seen from outside: the Newell normal of the new face is the clipping normal.
    CHECK((newell(c, f).normalized() - normal).norm() <= 1e-14);
    CHECK(0.5 * newell(c, f).norm() == Approx(0.75 * std::sqrt(3.0)).epsilon(1e-14));
  }
  CHECK(hexagons == 1);
  for (std::int64_t label : cube_labels) {
    CHECK(std::count(c.face_label.begin(), c.face_label.end(), label) == 1);
  }
  // 4 kept corners + 6 cut points, 15 edges, 7 faces.
  CHECK(c.vertices.size() == 10);
  CHECK(euler_characteristic(c) == 2);
  check_faces_outward_and_convex(c, 1e-14);
}

TEST_CASE("clipping a corner tetrahedron off the cube", "[geometry][fast]") {
  // x + y + z <= 0.6 keeps the corner tetrahedron with legs 0.6: volume 0.6^3 / 6, centroid 0.15.
  ConvexCell c = unit_cube();
  const Eigen::Vector3d normal = Eigen::Vector3d::Ones().normalized();
  REQUIRE(c.clip(normal, 0.6 / std::sqrt(3.0), 7, 1e-12));
  const Measures m = measure(c);
  CHECK(m.volume == Approx(0.036).epsilon(1e-13));
  CHECK((m.centroid - Eigen::Vector3d::Constant(0.15)).norm() <= 1e-14);
  // Three right triangles (0.18 each) and one equilateral triangle of side 0.6 sqrt(2).
  CHECK(m.surface == Approx(3.0 * 0.18 + std::sqrt(3.0) / 4.0 * 0.72).epsilon(1e-13));
  // The faces at x = 1, y = 1, z = 1 disappear.
  CHECK(c.face_count() == 4);
  CHECK(c.vertices.size() == 4);
  CHECK(euler_characteristic(c) == 2);
  CHECK(std::count(c.face_label.begin(), c.face_label.end(), 7) == 1);
  for (std::int64_t gone : {cube_labels[1], cube_labels[3], cube_labels[5]}) {
    CHECK(std::count(c.face_label.begin(), c.face_label.end(), gone) == 0);
  }
  check_faces_outward_and_convex(c, 1e-14);
}

TEST_CASE("random clips keep a closed, convex, consistently oriented cell", "[geometry][fast]") {
  std::mt19937_64 random(12345);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    ConvexCell c = unit_cube();
    double previous = 1.0;
    for (int k = 0; k < 12; ++k) {
      Eigen::Vector3d n(uniform(random), uniform(random), uniform(random));
      if (n.norm() < 1e-3) continue;
      n.normalize();
      // A plane through a point near the cube centre, so it cuts without emptying the cell.
      const Eigen::Vector3d through =
          Eigen::Vector3d::Constant(0.5) +
          0.35 * Eigen::Vector3d(uniform(random), uniform(random), uniform(random));
      const std::int64_t label = 100 + k;
      const bool cut = c.clip(n, n.dot(through), label, 1e-12);
      if (c.empty()) break;
      const Measures m = measure(c);
      INFO("trial " << trial << ", clip " << k);
      CHECK(euler_characteristic(c) == 2);
      check_faces_outward_and_convex(c, 1e-12);
      CHECK(m.volume > 0);
      CHECK(m.volume <= previous * (1.0 + 1e-14));
      if (cut) {
        CHECK(m.volume < previous);
        CHECK(std::count(c.face_label.begin(), c.face_label.end(), label) == 1);
        for (std::size_t f = 0; f < c.face_count(); ++f) {
          if (c.face_label[f] != label) continue;
          CHECK((newell(c, f).normalized() - n).norm() <= 1e-12);
        }
      }
      // Every vertex is inside the half-space.
      for (const auto& x : c.vertices) CHECK(n.dot(x) - n.dot(through) <= 1e-12);
      // The hull of the vertices is the same polyhedron.
      const ConvexCell hull = polyhedron_hull(c.vertices, 1e-12);
      REQUIRE_FALSE(hull.empty());
      CHECK(measure(hull).volume == Approx(m.volume).epsilon(1e-10));
      CHECK(measure(hull).surface == Approx(m.surface).epsilon(1e-10));
      previous = m.volume;
    }
  }
}

TEST_CASE("a plane that misses the cell changes nothing, one beyond it empties it",
          "[geometry][fast]") {
  ConvexCell c = unit_cube();
  const ConvexCell original = c;
  // The whole cube is on the inner side of x <= 2.
  CHECK_FALSE(c.clip(Eigen::Vector3d::UnitX(), 2.0, 1, 1e-12));
  // A plane through the face x = 1, and one just outside it by less than the tolerance.
  CHECK_FALSE(c.clip(Eigen::Vector3d::UnitX(), 1.0, 2, 1e-12));
  CHECK_FALSE(c.clip(Eigen::Vector3d::UnitX(), 1.0 - 1e-14, 3, 1e-12));
  CHECK(c.vertices == original.vertices);
  CHECK(c.face_offsets == original.face_offsets);
  CHECK(c.face_vertices == original.face_vertices);
  CHECK(c.face_label == original.face_label);

  // x <= -1 keeps nothing.
  CHECK(c.clip(Eigen::Vector3d::UnitX(), -1.0, 4, 1e-12));
  CHECK(c.empty());
  CHECK(c.face_count() == 0);
  CHECK(c.vertices.empty());
  const Measures m = measure(c);
  CHECK(m.volume == 0.0);
  CHECK(m.surface == 0.0);
}

TEST_CASE("polyhedron_hull merges coplanar facets and rejects flat input", "[geometry][fast]") {
  std::vector<Eigen::Vector3d> points;
  for (int k = 0; k < 8; ++k) points.emplace_back(k & 1, (k >> 1) & 1, (k >> 2) & 1);
  points.emplace_back(0.5, 0.5, 0.5);
  points.emplace_back(0.25, 0.75, 0.1);
  points.emplace_back(0.9, 0.2, 0.6);
  // A point on a face (not a corner) must not split it either.
  points.emplace_back(0.5, 0.5, 1.0);
  const ConvexCell cube = polyhedron_hull(points, 1e-12);
  REQUIRE_FALSE(cube.empty());
  // CGAL triangulates each square into two facets; coplanar facets give one face.
  CHECK(cube.face_count() == 6);
  CHECK(cube.vertices.size() == 8);
  for (std::size_t f = 0; f < cube.face_count(); ++f) {
    CHECK(loop_of(cube, f).size() == 4);
    CHECK(cube.face_label[f] >= 0);
  }
  for (const auto& v : cube.vertices) {
    const Eigen::Vector3d corner = v.array().round();
    CHECK((v - corner).norm() <= 1e-12);
  }
  const Measures m = measure(cube);
  CHECK(m.volume == Approx(1.0).epsilon(1e-12));
  CHECK(m.surface == Approx(6.0).epsilon(1e-12));
  CHECK((m.centroid - Eigen::Vector3d::Constant(0.5)).norm() <= 1e-12);
  CHECK(euler_characteristic(cube) == 2);
  check_faces_outward_and_convex(cube, 1e-12);

  // A tetrahedron: 4 faces of 3 vertices, volume 1/6.
  const ConvexCell tetra = polyhedron_hull({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}}, 1e-12);
  REQUIRE_FALSE(tetra.empty());
  CHECK(tetra.face_count() == 4);
  CHECK(measure(tetra).volume == Approx(1.0 / 6.0).epsilon(1e-12));

  // No volume: 4 coplanar points, 3 points, collinear points.
  CHECK(polyhedron_hull({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}}, 1e-12).empty());
  CHECK(
      polyhedron_hull({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0.5, 0.5, 0}}, 1e-12).empty());
  CHECK(polyhedron_hull({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, 1e-12).empty());
  CHECK(polyhedron_hull({{0, 0, 0}, {1, 1, 1}, {2, 2, 2}, {3, 3, 3}}, 1e-12).empty());
}
