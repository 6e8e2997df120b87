#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <map>
#include <set>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <catch2/catch.hpp>

#include "engine/core/diagnostics.hpp"
#include "engine/geometry/tessellation.hpp"
#include "engine/geometry/zoning.hpp"

using gbm::geometry::Boundary;
using gbm::geometry::invalid_point;
using gbm::geometry::Mesh;
using gbm::geometry::Tessellation;
using gbm::geometry::ZoningMode;
using gbm::geometry::ZoningSpec;

namespace {

using Loop = std::vector<std::uint32_t>;
using Tagger = std::function<Boundary(const Eigen::Vector3d&)>;

/// Builds a tessellation from grains given as lists of face loops (any orientation). Faces with
/// the same vertex set are merged into one shared face (front = the first grain that lists it);
/// every loop is turned CCW seen from outside its front grain; boundary faces are tagged by `tag`
/// from their centroid.
Tessellation make_tessellation(std::vector<Eigen::Vector3d> vertices,
                               const std::vector<std::vector<Loop>>& grains, const Tagger& tag,
                               double domain_volume) {
  Tessellation t;
  t.vertices = std::move(vertices);
  t.domain_volume = domain_volume;
  t.face_offsets.push_back(0);
  std::map<Loop, std::size_t> index;
  std::vector<std::vector<std::uint32_t>> grain_faces(grains.size());
  for (std::size_t g = 0; g < grains.size(); ++g) {
    Eigen::Vector3d seed = Eigen::Vector3d::Zero();
    std::set<std::uint32_t> corners;
    for (const Loop& loop : grains[g]) corners.insert(loop.begin(), loop.end());
    for (std::uint32_t v : corners) seed += t.vertices[v];
    seed /= static_cast<double>(corners.size());
    t.seeds.push_back(seed);
    t.weights.push_back(0.0);
    for (const Loop& loop : grains[g]) {
      Loop key = loop;
      std::sort(key.begin(), key.end());
      auto it = index.find(key);
      if (it != index.end()) {
        t.face_back[it->second] = static_cast<std::int32_t>(g);
        t.face_boundary[it->second] = Boundary::interior;
        grain_faces[g].push_back(static_cast<std::uint32_t>(it->second));
        continue;
      }
      const std::size_t f = t.face_front.size();
      index[key] = f;
      Loop oriented = loop;
      Eigen::Vector3d normal = Eigen::Vector3d::Zero();
      Eigen::Vector3d centre = Eigen::Vector3d::Zero();
      for (std::size_t i = 0; i < loop.size(); ++i) {
        normal += t.vertices[loop[i]].cross(t.vertices[loop[(i + 1) % loop.size()]]);
        centre += t.vertices[loop[i]];
      }
      centre /= static_cast<double>(loop.size());
      if (normal.dot(centre - seed) < 0) std::reverse(oriented.begin(), oriented.end());
      t.face_vertices.insert(t.face_vertices.end(), oriented.begin(), oriented.end());
      t.face_offsets.push_back(static_cast<std::uint32_t>(t.face_vertices.size()));
      t.face_front.push_back(static_cast<std::int32_t>(g));
      t.face_back.push_back(-1);
      t.face_boundary.push_back(tag(centre));
      grain_faces[g].push_back(static_cast<std::uint32_t>(f));
    }
  }
  t.grain_face_offsets.push_back(0);
  for (auto& faces : grain_faces) {
    std::sort(faces.begin(), faces.end());
    t.grain_faces.insert(t.grain_faces.end(), faces.begin(), faces.end());
    t.grain_face_offsets.push_back(static_cast<std::uint32_t>(t.grain_faces.size()));
  }
  return t;
}

/// Tags the faces of the box [x0, x1] x [y0, y1] x [z0, z1].
Tagger box_tagger(const Eigen::Vector3d& low, const Eigen::Vector3d& high) {
  return [low, high](const Eigen::Vector3d& c) {
    const double eps = 1e-12;
    if (std::abs(c.x() - low.x()) < eps) return Boundary::x_min;
    if (std::abs(c.x() - high.x()) < eps) return Boundary::x_max;
    if (std::abs(c.y() - low.y()) < eps) return Boundary::y_min;
    if (std::abs(c.y() - high.y()) < eps) return Boundary::y_max;
    if (std::abs(c.z() - low.z()) < eps) return Boundary::bottom;
    if (std::abs(c.z() - high.z()) < eps) return Boundary::top;
    return Boundary::lateral;
  };
}

/// A box cut by the planes x = xs[1], y = ys[1], z = zs[1] into 2 x 2 x 2 sub-boxes.
Tessellation box_2x2x2(const std::array<double, 3>& xs, const std::array<double, 3>& ys,
                       const std::array<double, 3>& zs) {
  std::vector<Eigen::Vector3d> vertices;
  auto id = [](int i, int j, int k) { return static_cast<std::uint32_t>(i + 3 * j + 9 * k); };
  for (int k = 0; k < 3; ++k) {
    for (int j = 0; j < 3; ++j) {
      for (int i = 0; i < 3; ++i) vertices.emplace_back(xs[i], ys[j], zs[k]);
    }
  }
  std::vector<std::vector<Loop>> grains;
  for (int c = 0; c < 2; ++c) {
    for (int b = 0; b < 2; ++b) {
      for (int a = 0; a < 2; ++a) {
        std::vector<Loop> faces;
        for (int s = 0; s < 2; ++s) {
          faces.push_back(
              {id(a + s, b, c), id(a + s, b + 1, c), id(a + s, b + 1, c + 1), id(a + s, b, c + 1)});
          faces.push_back(
              {id(a, b + s, c), id(a + 1, b + s, c), id(a + 1, b + s, c + 1), id(a, b + s, c + 1)});
          faces.push_back(
              {id(a, b, c + s), id(a + 1, b, c + s), id(a + 1, b + 1, c + s), id(a, b + 1, c + s)});
        }
        grains.push_back(faces);
      }
    }
  }
  const double volume = (xs[2] - xs[0]) * (ys[2] - ys[0]) * (zs[2] - zs[0]);
  Tessellation t = make_tessellation(
      vertices, grains, box_tagger({xs[0], ys[0], zs[0]}, {xs[2], ys[2], zs[2]}), volume);
  t.domain.kind = gbm::geometry::DomainKind::box;
  t.domain.box_size = {xs[2] - xs[0], ys[2] - ys[0], zs[2] - zs[0]};
  return t;
}

/// The default uneven box [-0.5, 0.5] x [-0.4, 0.4] x [0, 1.2] of 8 grains.
Tessellation test_box() {
  return box_2x2x2({-0.5, 0.1, 0.5}, {-0.4, -0.15, 0.4}, {0.0, 0.7, 1.2});
}

/// The cube [0, 1]^3 cut by the plane y = x into two triangular prisms.
Tessellation two_prisms() {
  std::vector<Eigen::Vector3d> v;
  for (int k = 0; k < 2; ++k) {
    for (int j = 0; j < 2; ++j) {
      for (int i = 0; i < 2; ++i) v.emplace_back(i, j, k);
    }
  }
  auto id = [](int i, int j, int k) { return static_cast<std::uint32_t>(i + 2 * j + 4 * k); };
  const Loop diagonal{id(0, 0, 0), id(1, 1, 0), id(1, 1, 1), id(0, 0, 1)};
  std::vector<std::vector<Loop>> grains = {{diagonal,
                                            {id(0, 0, 0), id(1, 0, 0), id(1, 1, 0)},
                                            {id(0, 0, 1), id(1, 0, 1), id(1, 1, 1)},
                                            {id(0, 0, 0), id(1, 0, 0), id(1, 0, 1), id(0, 0, 1)},
                                            {id(1, 0, 0), id(1, 1, 0), id(1, 1, 1), id(1, 0, 1)}},
                                           {diagonal,
                                            {id(0, 0, 0), id(1, 1, 0), id(0, 1, 0)},
                                            {id(0, 0, 1), id(1, 1, 1), id(0, 1, 1)},
                                            {id(0, 0, 0), id(0, 1, 0), id(0, 1, 1), id(0, 0, 1)},
                                            {id(0, 1, 0), id(1, 1, 0), id(1, 1, 1), id(0, 1, 1)}}};
  return make_tessellation(v, grains, box_tagger({0, 0, 0}, {1, 1, 1}), 1.0);
}

/// The cube [0, 1]^3 cut into the six Kuhn tetrahedra around its main diagonal.
Tessellation kuhn_cube() {
  std::vector<Eigen::Vector3d> v;
  for (int k = 0; k < 2; ++k) {
    for (int j = 0; j < 2; ++j) {
      for (int i = 0; i < 2; ++i) v.emplace_back(i, j, k);
    }
  }
  std::array<int, 3> axes{0, 1, 2};
  std::vector<std::vector<Loop>> grains;
  do {
    std::array<std::uint32_t, 4> tet{};
    int corner = 0;
    tet[0] = 0;
    for (int i = 0; i < 3; ++i) {
      corner |= 1 << axes[i];
      tet[i + 1] = static_cast<std::uint32_t>(corner);
    }
    grains.push_back({{tet[0], tet[1], tet[2]},
                      {tet[0], tet[1], tet[3]},
                      {tet[0], tet[2], tet[3]},
                      {tet[1], tet[2], tet[3]}});
  } while (std::next_permutation(axes.begin(), axes.end()));
  return make_tessellation(v, grains, box_tagger({0, 0, 0}, {1, 1, 1}), 1.0);
}

/// One grain: the regular tetrahedron of edge 2 sqrt 2 centred on the origin.
Tessellation regular_tetrahedron() {
  std::vector<Eigen::Vector3d> v = {{1, 1, 1}, {1, -1, -1}, {-1, 1, -1}, {-1, -1, 1}};
  std::vector<std::vector<Loop>> grains = {{{0, 1, 2}, {0, 1, 3}, {0, 2, 3}, {1, 2, 3}}};
  Tessellation t = make_tessellation(
      v, grains, [](const Eigen::Vector3d&) { return Boundary::lateral; }, 8.0 / 3.0);
  t.domain.kind = gbm::geometry::DomainKind::polyhedra;
  return t;
}

ZoningSpec fan_spec() {
  return ZoningSpec{};
}

ZoningSpec refined_spec(double h) {
  ZoningSpec spec;
  spec.mode = ZoningMode::refined;
  spec.max_edge = h;
  return spec;
}

double zone_volume(const Mesh& m, std::size_t z) {
  const auto& q = m.zones[z];
  return gbm::geometry::tetrahedron_volume(m.points[q[0]], m.points[q[1]], m.points[q[2]],
                                           m.points[q[3]]);
}

/// Every zone positive, and the zones of all grains sum to the domain volume.
void check_volumes(const Tessellation& t, const Mesh& m) {
  double total = 0.0;
  std::size_t non_positive = 0;
  for (std::size_t z = 0; z < m.zones.size(); ++z) {
    const double v = zone_volume(m, z);
    if (!(v > 0.0)) ++non_positive;
    total += v;
  }
  CHECK(non_positive == 0);
  CHECK(total == Approx(t.domain_volume).epsilon(1e-9));
}

/// Points and zones of each grain are contiguous, owned by that grain and used by its zones.
void check_layout(const Tessellation& t, const Mesh& m) {
  const std::size_t n = t.grain_count();
  REQUIRE(m.grain_count() == n);
  REQUIRE(m.grain_zone_offsets.size() == n + 1);
  REQUIRE(m.points.size() == m.point_grain.size());
  REQUIRE(m.points.size() == m.point_boundary.size());
  REQUIRE(m.zones.size() == m.zone_grain.size());
  CHECK(m.grain_point_offsets.front() == 0);
  CHECK(m.grain_point_offsets.back() == m.points.size());
  CHECK(m.grain_zone_offsets.front() == 0);
  CHECK(m.grain_zone_offsets.back() == m.zones.size());
  std::size_t wrong = 0;
  for (std::size_t g = 0; g < n; ++g) {
    if (m.grain_point_offsets[g] > m.grain_point_offsets[g + 1]) ++wrong;
    if (m.grain_zone_offsets[g] >= m.grain_zone_offsets[g + 1]) ++wrong;
    for (std::uint32_t p = m.grain_point_offsets[g]; p < m.grain_point_offsets[g + 1]; ++p) {
      if (m.point_grain[p] != g) ++wrong;
    }
    std::vector<bool> used(m.grain_point_offsets[g + 1] - m.grain_point_offsets[g], false);
    for (std::uint32_t z = m.grain_zone_offsets[g]; z < m.grain_zone_offsets[g + 1]; ++z) {
      if (m.zone_grain[z] != g) ++wrong;
      for (std::uint32_t p : m.zones[z]) {
        if (p < m.grain_point_offsets[g] || p >= m.grain_point_offsets[g + 1]) {
          ++wrong;
        } else {
          used[p - m.grain_point_offsets[g]] = true;
        }
      }
    }
    wrong += static_cast<std::size_t>(std::count(used.begin(), used.end(), false));
  }
  CHECK(wrong == 0);
}

/// Front and back triangles of every shared face sit at bit-identical positions and belong to the
/// right grains; boundary faces have no back triangles; triangles are CCW out of the front grain.
void check_twins(const Tessellation& t, const Mesh& m) {
  REQUIRE(m.face_triangle_offsets.size() == t.face_count() + 1);
  REQUIRE(m.front_triangles.size() == m.face_triangle_offsets.back());
  REQUIRE(m.back_triangles.size() == m.front_triangles.size());
  std::size_t wrong = 0;
  for (std::size_t f = 0; f < t.face_count(); ++f) {
    if (m.face_triangle_offsets[f] >= m.face_triangle_offsets[f + 1]) ++wrong;
    const Eigen::Vector3d normal = gbm::geometry::face_normal(t, f);
    for (std::uint32_t k = m.face_triangle_offsets[f]; k < m.face_triangle_offsets[f + 1]; ++k) {
      const auto& front = m.front_triangles[k];
      const auto& back = m.back_triangles[k];
      const Eigen::Vector3d cross =
          (m.points[front[1]] - m.points[front[0]]).cross(m.points[front[2]] - m.points[front[0]]);
      if (!(cross.dot(normal) > 0.0)) ++wrong;
      for (int i = 0; i < 3; ++i) {
        if (m.point_grain[front[i]] != static_cast<std::uint32_t>(t.face_front[f])) ++wrong;
        if (!t.shared(f)) {
          if (back[i] != invalid_point) ++wrong;
          continue;
        }
        if (m.point_grain[back[i]] != static_cast<std::uint32_t>(t.face_back[f])) ++wrong;
        if (m.points[front[i]] != m.points[back[i]]) ++wrong;  // bit-identical
      }
    }
  }
  CHECK(wrong == 0);
}

/// Interface pairs: one per distinct point of each shared face, twins coincide, tributary areas sum
/// to the face area.
void check_pairs(const Tessellation& t, const Mesh& m) {
  std::vector<std::uint32_t> shared;
  for (std::size_t f = 0; f < t.face_count(); ++f) {
    if (t.shared(f)) shared.push_back(static_cast<std::uint32_t>(f));
  }
  REQUIRE(m.shared_faces == shared);
  REQUIRE(m.pair_offsets.size() == shared.size() + 1);
  REQUIRE(m.shared_face_area.size() == shared.size());
  REQUIRE(m.shared_face_normal.size() == shared.size());
  REQUIRE(m.pair_front.size() == m.pair_offsets.back());
  REQUIRE(m.pair_back.size() == m.pair_front.size());
  REQUIRE(m.pair_area.size() == m.pair_front.size());
  std::size_t wrong = 0;
  for (std::size_t i = 0; i < shared.size(); ++i) {
    const std::uint32_t f = shared[i];
    double sum = 0.0;
    std::set<std::uint32_t> expected;
    for (std::uint32_t k = m.face_triangle_offsets[f]; k < m.face_triangle_offsets[f + 1]; ++k) {
      expected.insert(m.front_triangles[k].begin(), m.front_triangles[k].end());
    }
    std::set<std::uint32_t> seen;
    for (std::uint32_t p = m.pair_offsets[i]; p < m.pair_offsets[i + 1]; ++p) {
      sum += m.pair_area[p];
      if (!(m.pair_area[p] > 0.0)) ++wrong;
      if (m.points[m.pair_front[p]] != m.points[m.pair_back[p]]) ++wrong;
      if (m.point_grain[m.pair_front[p]] != static_cast<std::uint32_t>(t.face_front[f])) ++wrong;
      if (m.point_grain[m.pair_back[p]] != static_cast<std::uint32_t>(t.face_back[f])) ++wrong;
      seen.insert(m.pair_front[p]);
    }
    if (seen != expected || seen.size() != m.pair_offsets[i + 1] - m.pair_offsets[i]) ++wrong;
    const double area = gbm::geometry::face_area(t, f);
    if (std::abs(sum - m.shared_face_area[i]) > 1e-12 * area) ++wrong;
    if (std::abs(m.shared_face_area[i] - area) > 1e-12 * area) ++wrong;
    if ((m.shared_face_normal[i] - gbm::geometry::face_normal(t, f)).norm() > 1e-12) ++wrong;
  }
  CHECK(wrong == 0);
}

/// Inside every grain the zones are conforming: each zone face is either shared by two zones with
/// opposite orientations or is one of the grain's surface triangles, oriented out of the grain.
void check_conforming(const Tessellation& t, const Mesh& m) {
  using Face = std::array<std::uint32_t, 3>;
  // Oriented faces of zone (p0, p1, p2, p3), CCW seen from outside the zone.
  static constexpr int faces[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};
  auto canonical = [](Face f) {
    std::rotate(f.begin(), std::min_element(f.begin(), f.end()), f.end());
    return f;
  };
  std::size_t wrong = 0;
  for (std::size_t g = 0; g < t.grain_count(); ++g) {
    std::map<Face, int> open;  // oriented face -> count not yet matched
    for (std::uint32_t z = m.grain_zone_offsets[g]; z < m.grain_zone_offsets[g + 1]; ++z) {
      for (const auto& c : faces) {
        const Face face = canonical({m.zones[z][c[0]], m.zones[z][c[1]], m.zones[z][c[2]]});
        const Face opposite = canonical({face[0], face[2], face[1]});
        auto it = open.find(opposite);
        if (it != open.end()) {
          open.erase(it);
        } else {
          ++open[face];
        }
      }
    }
    std::map<Face, int> surface;
    for (std::uint32_t f : t.grain(g)) {
      const bool front = t.outward(f, g);
      for (std::uint32_t k = m.face_triangle_offsets[f]; k < m.face_triangle_offsets[f + 1]; ++k) {
        const auto& tri = front ? m.front_triangles[k] : m.back_triangles[k];
        ++surface[canonical(front ? tri : Face{tri[0], tri[2], tri[1]})];
      }
    }
    if (open != surface) ++wrong;
  }
  CHECK(wrong == 0);
}

/// point_boundary bits on a box domain agree with the coordinates of the grid points.
void check_box_boundary(const Mesh& m, const Eigen::Vector3d& low, const Eigen::Vector3d& high) {
  std::size_t wrong = 0;
  std::size_t flagged = 0;
  for (std::size_t p = 0; p < m.points.size(); ++p) {
    const Eigen::Vector3d& x = m.points[p];
    std::uint8_t expected = 0;
    auto mark = [&](bool on, Boundary b) {
      if (on) expected |= static_cast<std::uint8_t>(1u << static_cast<unsigned>(b));
    };
    mark(x.x() == low.x(), Boundary::x_min);
    mark(x.x() == high.x(), Boundary::x_max);
    mark(x.y() == low.y(), Boundary::y_min);
    mark(x.y() == high.y(), Boundary::y_max);
    mark(x.z() == low.z(), Boundary::bottom);
    mark(x.z() == high.z(), Boundary::top);
    if (m.point_boundary[p] != expected) ++wrong;
    if (expected != 0) ++flagged;
  }
  CHECK(flagged > 0);
  CHECK(wrong == 0);
}

double longest_zone_edge(const Mesh& m) {
  return gbm::geometry::zone_quality(m).longest_edge;
}

void check_all(const Tessellation& t, const Mesh& m) {
  check_layout(t, m);
  check_volumes(t, m);
  check_twins(t, m);
  check_pairs(t, m);
  check_conforming(t, m);
}

bool same_mesh(const Mesh& a, const Mesh& b) {
  return a.points == b.points && a.point_grain == b.point_grain &&
         a.point_boundary == b.point_boundary && a.grain_point_offsets == b.grain_point_offsets &&
         a.zones == b.zones && a.zone_grain == b.zone_grain &&
         a.grain_zone_offsets == b.grain_zone_offsets &&
         a.face_triangle_offsets == b.face_triangle_offsets &&
         a.front_triangles == b.front_triangles && a.back_triangles == b.back_triangles &&
         a.shared_faces == b.shared_faces && a.shared_face_normal == b.shared_face_normal &&
         a.shared_face_area == b.shared_face_area && a.pair_offsets == b.pair_offsets &&
         a.pair_front == b.pair_front && a.pair_back == b.pair_back && a.pair_area == b.pair_area;
}

}  // namespace

TEST_CASE("tetrahedron_volume is signed", "[geometry][fast]") {
  const Eigen::Vector3d o(0, 0, 0), x(1, 0, 0), y(0, 1, 0), z(0, 0, 1);
  CHECK(gbm::geometry::tetrahedron_volume(o, x, y, z) == Approx(1.0 / 6.0));
  CHECK(gbm::geometry::tetrahedron_volume(o, y, x, z) == Approx(-1.0 / 6.0));
}

TEST_CASE("fan zoning of hand-built tessellations", "[geometry][fast]") {
  const std::vector<std::pair<std::string, Tessellation>> cases = {
      {"2x2x2 box", test_box()},
      {"two prisms", two_prisms()},
      {"Kuhn cube", kuhn_cube()},
      {"tetrahedron", regular_tetrahedron()}};
  for (const auto& [name, t] : cases) {
    SECTION(name) {
      const Mesh m = gbm::geometry::zone_tessellation(t, fan_spec());
      check_all(t, m);

      // One zone per face triangle and side; points are the centroid and the face vertices.
      const auto geometry = gbm::geometry::measure_grains(t);
      std::size_t wrong = 0;
      for (std::size_t g = 0; g < t.grain_count(); ++g) {
        std::set<std::uint32_t> vertices;
        std::size_t triangles = 0;
        for (std::uint32_t f : t.grain(g)) {
          vertices.insert(t.face(f).begin(), t.face(f).end());
          triangles += m.face_triangle_offsets[f + 1] - m.face_triangle_offsets[f];
        }
        const std::uint32_t p0 = m.grain_point_offsets[g];
        if (m.grain_point_offsets[g + 1] - p0 != vertices.size() + 1) ++wrong;
        if (m.grain_zone_offsets[g + 1] - m.grain_zone_offsets[g] != triangles) ++wrong;
        if ((m.points[p0] - geometry.centroid[g]).norm() > 1e-14) ++wrong;
        std::size_t i = 1;
        for (std::uint32_t v : vertices) {
          if (m.points[p0 + i++] != t.vertices[v]) ++wrong;  // ascending vertex ids, copied
        }
        double volume = 0.0;
        for (std::uint32_t z = m.grain_zone_offsets[g]; z < m.grain_zone_offsets[g + 1]; ++z) {
          if (m.zones[z][0] != p0) ++wrong;
          volume += zone_volume(m, z);
        }
        if (std::abs(volume - geometry.volume[g]) > 1e-12 * geometry.volume[g]) ++wrong;
      }
      CHECK(wrong == 0);
    }
  }
}

TEST_CASE("fan zoning marks the boundary grid points of a box", "[geometry][fast]") {
  const Tessellation t = test_box();
  const Mesh m = gbm::geometry::zone_tessellation(t, fan_spec());
  check_box_boundary(m, {-0.5, -0.4, 0.0}, {0.5, 0.4, 1.2});
  // A box corner lies on three boundary faces; a centroid on none.
  const std::uint8_t corner = (1u << static_cast<unsigned>(Boundary::x_min)) |
                              (1u << static_cast<unsigned>(Boundary::y_min)) |
                              (1u << static_cast<unsigned>(Boundary::bottom));
  CHECK(m.point_boundary[m.grain_point_offsets[0]] == 0);
  CHECK(m.point_boundary[m.grain_point_offsets[0] + 1] == corner);
}

TEST_CASE("fan zoning of a regular tetrahedron gives four equal zones", "[geometry][fast]") {
  const Tessellation t = regular_tetrahedron();
  const Mesh m = gbm::geometry::zone_tessellation(t, fan_spec());
  REQUIRE(m.zones.size() == 4);
  REQUIRE(m.points.size() == 5);
  for (std::size_t z = 0; z < 4; ++z) CHECK(zone_volume(m, z) == Approx(8.0 / 12.0));
  CHECK(m.shared_faces.empty());
  CHECK(m.pair_offsets.size() == 1);
  CHECK(m.point_boundary[0] == 0);
  CHECK(m.point_boundary[1] == (1u << static_cast<unsigned>(Boundary::lateral)));
}

TEST_CASE("zone_quality of a regular tetrahedron", "[geometry][fast]") {
  Mesh m;
  const double a = 2.0 * std::sqrt(2.0);
  m.points = {{1, 1, 1}, {1, -1, -1}, {-1, 1, -1}, {-1, -1, 1}};
  m.point_grain.assign(4, 0);
  m.point_boundary.assign(4, 0);
  m.grain_point_offsets = {0, 4};
  m.zones = {{0, 1, 2, 3}};
  if (gbm::geometry::tetrahedron_volume(m.points[0], m.points[1], m.points[2], m.points[3]) < 0) {
    std::swap(m.zones[0][2], m.zones[0][3]);
  }
  m.zone_grain = {0};
  m.grain_zone_offsets = {0, 1};
  const auto q = gbm::geometry::zone_quality(m);
  CHECK(q.worst_aspect == Approx(1.0));
  CHECK(q.mean_aspect == Approx(1.0));
  CHECK(q.shortest_edge == Approx(a));
  CHECK(q.longest_edge == Approx(a));
  CHECK(q.smallest_volume == Approx(a * a * a / (6.0 * std::sqrt(2.0))));
  CHECK(q.total_volume == Approx(8.0 / 3.0));

  // A flattened tetrahedron is worse.
  m.points[3] = {-1, -1, -0.8};
  if (gbm::geometry::tetrahedron_volume(m.points[0], m.points[1], m.points[2], m.points[3]) < 0) {
    std::swap(m.zones[0][2], m.zones[0][3]);
  }
  CHECK(gbm::geometry::zone_quality(m).worst_aspect > 2.0);
  CHECK(gbm::geometry::zone_quality(Mesh{}).total_volume == 0.0);
}

TEST_CASE("fan zoning rejects an inside-out grain", "[geometry][fast]") {
  Tessellation t = regular_tetrahedron();
  for (std::size_t f = 0; f < t.face_count(); ++f) {
    std::reverse(t.face_vertices.begin() + t.face_offsets[f],
                 t.face_vertices.begin() + t.face_offsets[f + 1]);
  }
  try {
    (void)gbm::geometry::zone_tessellation(t, fan_spec());
    FAIL("no GeometryError");
  } catch (const gbm::GeometryError& e) {
    const std::string what = e.what();
    CHECK(what.find("grain 0") != std::string::npos);
    CHECK(what.find("face 0") != std::string::npos);
  }
}

TEST_CASE("refined zoning needs a positive max_edge", "[geometry][fast]") {
  const Tessellation t = test_box();
  for (double h : {0.0, -0.1, std::nan("")}) {
    try {
      (void)gbm::geometry::zone_tessellation(t, refined_spec(h));
      FAIL("no InputError");
    } catch (const gbm::InputError& e) {
      REQUIRE(e.diagnostics().size() == 1);
      CHECK(e.diagnostics()[0].key == "zoning.max_edge");
    }
  }
  // Fan mode ignores max_edge.
  CHECK_NOTHROW(gbm::geometry::zone_tessellation(t, fan_spec()));
}

TEST_CASE("refined zoning bounds the zone edges and keeps faces matched", "[geometry][fast]") {
  const std::vector<std::pair<std::string, Tessellation>> cases = {
      {"2x2x2 box", test_box()},
      {"two prisms", two_prisms()},
      {"Kuhn cube", kuhn_cube()},
      {"tetrahedron", regular_tetrahedron()}};
  for (const auto& [name, t] : cases) {
    SECTION(name) {
      std::size_t previous = gbm::geometry::zone_tessellation(t, fan_spec()).zones.size();
      for (double h : {0.6, 0.35, 0.2}) {
        INFO("h = " << h);
        const Mesh m = gbm::geometry::zone_tessellation(t, refined_spec(h));
        check_all(t, m);
        CHECK(longest_zone_edge(m) <= h);
        CHECK(m.zones.size() > previous);
        previous = m.zones.size();
      }
    }
  }
}

TEST_CASE("refined zoning marks the boundary grid points of a box", "[geometry][fast]") {
  const Tessellation t = test_box();
  const Mesh m = gbm::geometry::zone_tessellation(t, refined_spec(0.25));
  check_box_boundary(m, {-0.5, -0.4, 0.0}, {0.5, 0.4, 1.2});
}

TEST_CASE("refined zoning keeps its quality bounded", "[geometry][fast]") {
  const Tessellation t = test_box();
  const double fan_worst =
      gbm::geometry::zone_quality(gbm::geometry::zone_tessellation(t, fan_spec())).worst_aspect;
  for (double h : {0.3, 0.15, 0.08}) {
    INFO("h = " << h);
    const auto q =
        gbm::geometry::zone_quality(gbm::geometry::zone_tessellation(t, refined_spec(h)));
    CHECK(q.longest_edge <= h);
    CHECK(q.smallest_volume > 0.0);
    CHECK(q.total_volume == Approx(t.domain_volume).epsilon(1e-9));
    CHECK(q.worst_aspect < 4.0 * fan_worst);
    CHECK(q.mean_aspect <= q.worst_aspect);
  }
}

TEST_CASE("refined zoning is deterministic", "[geometry][fast]") {
  const Tessellation t = kuhn_cube();
  const Mesh a = gbm::geometry::zone_tessellation(t, refined_spec(0.17));
  const Mesh b = gbm::geometry::zone_tessellation(t, refined_spec(0.17));
  CHECK(same_mesh(a, b));
  const Mesh c = gbm::geometry::zone_tessellation(test_box(), refined_spec(0.2));
  const Mesh d = gbm::geometry::zone_tessellation(test_box(), refined_spec(0.2));
  CHECK(same_mesh(c, d));
  // A refinement threshold above every edge gives the fan.
  const Mesh fan = gbm::geometry::zone_tessellation(t, fan_spec());
  CHECK(same_mesh(fan, gbm::geometry::zone_tessellation(t, refined_spec(10.0))));
}

TEST_CASE("zoning of small tessellate() specimens", "[geometry][fast]") {
  gbm::geometry::SpecimenSpec spec;
  spec.grains.count = 40;
  spec.grains.morphology.iterations = 5;
  SECTION("box") {
    spec.domain.kind = gbm::geometry::DomainKind::box;
    spec.domain.box_size = {0.01, 0.012, 0.014};
  }
  SECTION("cylinder") {
    spec.domain.kind = gbm::geometry::DomainKind::cylinder;
    spec.domain.diameter = 0.01;
    spec.domain.height = 0.02;
    spec.domain.facets = 24;
  }
  const Tessellation t = gbm::geometry::tessellate(spec);
  REQUIRE(gbm::geometry::check_tessellation(t).empty());
  const Mesh fan = gbm::geometry::zone_tessellation(t, fan_spec());
  check_all(t, fan);
  const Mesh refined = gbm::geometry::zone_tessellation(t, refined_spec(0.002));
  check_all(t, refined);
  CHECK(longest_zone_edge(refined) <= 0.002);
  CHECK(refined.zones.size() > fan.zones.size());
  CHECK(same_mesh(refined, gbm::geometry::zone_tessellation(t, refined_spec(0.002))));
  if (spec.domain.kind == gbm::geometry::DomainKind::box) {
    check_box_boundary(fan, {-0.005, -0.006, 0.0}, {0.005, 0.006, 0.014});
    check_box_boundary(refined, {-0.005, -0.006, 0.0}, {0.005, 0.006, 0.014});
  }
}
