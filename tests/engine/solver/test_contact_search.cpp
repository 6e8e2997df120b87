// Tests of engine/solver/contact_search: unbonded sub-contacts between grains that meet, no
// duplicates of existing ones, retirement with consistent stores, normals, determinism.

#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <set>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "engine/core/diagnostics.hpp"
#include "engine/geometry/specimen.hpp"
#include "engine/geometry/tessellation.hpp"
#include "engine/geometry/zoning.hpp"
#include "engine/model/model.hpp"
#include "engine/solver/contact_search.hpp"
#include "tests/support/shapes.hpp"

using namespace gbm;

namespace {

using test::box;

constexpr double mm = 1.0e-3;
constexpr double edge = 1.0 * mm;    // cube edge
constexpr double skin = 0.02 * mm;   // skin distance
constexpr double gap = 0.03 * mm;    // detection gap
constexpr double apart = 0.05 * mm;  // initial distance between separate cubes

struct Specimen {
  geometry::Mesh mesh;
  model::Model model;
};

/// Fan-zoned explicit polyhedra and their model.
Specimen polyhedra(std::vector<geometry::ConvexPolyhedronSpec> grains) {
  geometry::SpecimenSpec spec;
  spec.domain.kind = geometry::DomainKind::polyhedra;
  spec.domain.polyhedra = std::move(grains);
  spec.grains.regularisation = 0.0;
  Specimen s;
  s.mesh = geometry::zone_tessellation(geometry::tessellate(spec), spec.zoning);
  s.model = model::build_model(s.mesh, model::Material{});
  return s;
}

/// Cube 0 at [0, edge]^3 and cube 1 beside it along x, `distance` away, shifted by (dy, dz).
Specimen two_cubes(double distance, double dy = 0.0, double dz = 0.0) {
  const double x = edge + distance;
  return polyhedra(
      {box({0, 0, 0}, {edge, edge, edge}), box({x, dy, dz}, {x + edge, dy + edge, dz + edge})});
}

/// Moves every grid point of grain g by d.
void translate(model::Model& m, std::uint32_t g, const Eigen::Vector3d& d) {
  for (std::uint32_t i = m.grains.point_offsets[g]; i < m.grains.point_offsets[g + 1]; ++i) {
    m.points.x[i] += d.x();
    m.points.y[i] += d.y();
    m.points.z[i] += d.z();
  }
}

Eigen::Vector3d position(const model::Model& m, std::uint32_t i) {
  return {m.points.x[i], m.points.y[i], m.points.z[i]};
}

Eigen::Vector3d centroid(const model::Model& m, std::uint32_t g) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  const std::uint32_t begin = m.grains.point_offsets[g], end = m.grains.point_offsets[g + 1];
  for (std::uint32_t i = begin; i < end; ++i) sum += position(m, i);
  return sum / static_cast<double>(end - begin);
}

/// Checks the columns of every search-made sub-contact against the header's rules.
void check_unbonded(const model::Model& m) {
  const auto& c = m.contacts;
  const double tan_residual = std::tan(m.material.contact.residual_friction);
  for (std::size_t i = 0; i < c.size(); ++i) {
    if (c.face[i] != model::invalid_id) continue;
    CHECK(c.state[i] == model::ContactState::unbonded);
    const std::uint32_t ga = m.points.grain[c.a[i]];
    const std::uint32_t gb = m.points.grain[c.b0[i]];
    CHECK(ga != gb);
    REQUIRE(c.b1[i] != model::invalid_id);
    REQUIRE(c.b2[i] != model::invalid_id);
    CHECK(m.points.grain[c.b1[i]] == gb);
    CHECK(m.points.grain[c.b2[i]] == gb);
    for (const double w : {c.w0[i], c.w1[i], c.w2[i]}) {
      CHECK(w >= 0.0);
      CHECK(w <= 1.0);
    }
    CHECK(c.w0[i] + c.w1[i] + c.w2[i] == Approx(1.0).epsilon(1e-14));
    const Eigen::Vector3d n(c.nx[i], c.ny[i], c.nz[i]);
    CHECK(n.norm() == Approx(1.0).epsilon(1e-12));
    CHECK(n.dot(centroid(m, gb) - centroid(m, ga)) > 0.0);  // from A's grain into B's
    CHECK(c.area[i] > 0.0);
    CHECK(c.sn[i] == 0.0);
    CHECK(c.tx[i] == 0.0);
    CHECK(c.tensile_strength[i] == 0.0);
    CHECK(c.cohesion[i] == 0.0);
    CHECK(c.tensile_strength0[i] == 0.0);
    CHECK(c.cohesion0[i] == 0.0);
    CHECK(c.tan_friction[i] == Approx(tan_residual).epsilon(1e-15));
    CHECK(c.tan_residual[i] == Approx(tan_residual).epsilon(1e-15));
    CHECK(c.failure_cycle[i] == -1);
    CHECK(std::isnan(c.failure_time[i]));
  }
}

/// Number of gather entries the sub-contacts need.
std::size_t slots(const model::Model& m) {
  std::size_t n = 0;
  for (std::size_t i = 0; i < m.contacts.size(); ++i) {
    n += 2 + (m.contacts.b1[i] != model::invalid_id) + (m.contacts.b2[i] != model::invalid_id);
  }
  return n;
}

}  // namespace

TEST_CASE("contact search: surfaces, areas and the skin trigger", "[solver][fast]") {
  Specimen s = two_cubes(apart);
  model::Model& m = s.model;
  REQUIRE(m.contacts.size() == 0);
  solver::ContactSearch search(m, s.mesh, skin, gap);
  for (std::uint32_t g = 0; g < 2; ++g) {
    CHECK(search.surface_points(g).size() == 8);  // the fan's centroid is inside
    CHECK(search.surface_triangle_count(g) == 12);
    double area = 0.0;
    for (const std::uint32_t p : search.surface_points(g)) area += search.tributary_area(p);
    CHECK(area == Approx(6.0 * edge * edge).epsilon(1e-12));
  }

  CHECK_FALSE(search.needed(m));
  translate(m, 0, {0.009 * mm, 0, 0});  // 0.45 skin
  CHECK_FALSE(search.needed(m));
  translate(m, 0, {0.002 * mm, 0, 0});  // 0.55 skin
  CHECK(search.needed(m));
  search.search(m);
  CHECK_FALSE(search.needed(m));  // the reference moved with the search
  translate(m, 1, {0, 0.0101 * mm, 0});
  CHECK(search.needed(m));

  CHECK_THROWS_AS(solver::ContactSearch(m, s.mesh, 0.0, 0.0), InputError);
  CHECK_THROWS_AS(solver::ContactSearch(m, s.mesh, skin, 2.5 * skin), InputError);
  CHECK_THROWS_AS(solver::ContactSearch(m, s.mesh, skin, -gap), InputError);
  const Specimen other = polyhedra({box({0, 0, 0}, {edge, edge, edge})});
  CHECK_THROWS_AS(solver::ContactSearch(m, other.mesh, skin, gap), InputError);
}

TEST_CASE("contact search: cubes that approach get unbonded sub-contacts on their facing faces",
          "[solver][fast]") {
  Specimen s = two_cubes(apart);
  model::Model& m = s.model;
  solver::ContactSearch search(m, s.mesh, skin, gap);

  // 0.05 mm apart, more than two skins: the inflated boxes do not even overlap.
  solver::SearchResult r = search.search(m);
  CHECK(r.pairs_tested == 0);
  CHECK(r.created == 0);
  CHECK(m.contacts.size() == 0);

  // Each moves 0.011 mm towards the other: 0.028 mm apart, within the gap.
  const double shift = 0.011 * mm;
  translate(m, 0, {shift, 0, 0});
  translate(m, 1, {-shift, 0, 0});
  REQUIRE(search.needed(m));
  r = search.search(m);
  CHECK(r.pairs_tested == 1);
  CHECK(r.retired == 0);
  REQUIRE(r.created == 4);
  REQUIRE(m.contacts.size() == 4);
  REQUIRE(m.consistent());
  CHECK(m.point_contacts.size() == slots(m));
  check_unbonded(m);

  // Side A: the four corners of cube 0's face x = edge; side B: cube 1's face; normal +x; the
  // areas add up to the face (the meshes match, so each face is met once).
  const double face_a = edge + shift;
  const double face_b = edge + apart - shift;
  std::set<std::uint32_t> sides_a;
  double area = 0.0;
  const auto& c = m.contacts;
  for (std::size_t i = 0; i < c.size(); ++i) {
    CHECK(m.points.grain[c.a[i]] == 0);
    CHECK(m.points.x[c.a[i]] == Approx(face_a).epsilon(1e-12));
    for (const std::uint32_t b : {c.b0[i], c.b1[i], c.b2[i]})
      CHECK(m.points.x[b] == Approx(face_b).epsilon(1e-12));
    CHECK(c.nx[i] == Approx(1.0).epsilon(1e-12));
    // The side-B point with weight 1 is the twin position of a.
    const Eigen::Vector3d target = c.w0[i] * position(m, c.b0[i]) + c.w1[i] * position(m, c.b1[i]) +
                                   c.w2[i] * position(m, c.b2[i]);
    CHECK((target - position(m, c.a[i]) - Eigen::Vector3d(face_b - face_a, 0, 0)).norm() <=
          1e-12 * edge);
    sides_a.insert(c.a[i]);
    area += c.area[i];
  }
  CHECK(sides_a.size() == 4);
  CHECK(area == Approx(edge * edge).epsilon(1e-12));

  // Closer still, now overlapping by 0.004 mm: the next search makes no duplicates.
  translate(m, 0, {0.016 * mm, 0, 0});
  translate(m, 1, {-0.016 * mm, 0, 0});
  REQUIRE(search.needed(m));
  r = search.search(m);
  CHECK(r.created == 0);
  CHECK(r.retired == 0);
  CHECK(m.contacts.size() == 4);
  CHECK(search.contact_map() == std::vector<std::uint32_t>{0, 1, 2, 3});

  // Pulled 0.056 mm apart (> 2 skin): all four are retired, the stores stay consistent.
  translate(m, 0, {-0.03 * mm, 0, 0});
  translate(m, 1, {0.03 * mm, 0, 0});
  REQUIRE(search.needed(m));
  r = search.search(m);
  CHECK(r.retired == 4);
  CHECK(r.created == 0);
  CHECK(m.contacts.size() == 0);
  REQUIRE(m.consistent());
  CHECK(m.point_contacts.empty());
  CHECK(search.contact_map() == std::vector<std::uint32_t>(4, model::invalid_id));
}

TEST_CASE("contact search: a compressed contact is kept however far its points are",
          "[solver][fast]") {
  Specimen s = two_cubes(apart);
  model::Model& m = s.model;
  solver::ContactSearch search(m, s.mesh, skin, gap);
  translate(m, 0, {0.011 * mm, 0, 0});
  translate(m, 1, {-0.011 * mm, 0, 0});
  REQUIRE(search.search(m).created == 4);
  m.contacts.sn[2] = 1.0e3;  // still pressed
  translate(m, 1, {0.1 * mm, 0, 0});
  const solver::SearchResult r = search.search(m);
  CHECK(r.retired == 3);
  REQUIRE(m.contacts.size() == 1);
  CHECK(m.contacts.sn[0] == 1.0e3);
  CHECK(search.contact_map() ==
        std::vector<std::uint32_t>{model::invalid_id, model::invalid_id, 0, model::invalid_id});
  CHECK(m.consistent());
}

TEST_CASE("contact search: bonded cubes get nothing across their face, broken far ones retire",
          "[solver][fast]") {
  Specimen s = two_cubes(0.0);
  model::Model& m = s.model;
  REQUIRE(m.contacts.size() == 4);
  REQUIRE(m.contact_faces.size() == 1);
  const model::SubContactStore bonded = m.contacts;
  solver::ContactSearch strict(m, s.mesh, skin, gap, solver::Retirement::search_made);
  solver::ContactSearch search(m, s.mesh, skin, gap);

  // Touching, and pressed 0.004 mm into each other: still only the bonded pairs.
  solver::SearchResult r = search.search(m);
  CHECK(r.pairs_tested == 1);
  CHECK(r.created == 0);
  translate(m, 0, {0.002 * mm, 0, 0});
  translate(m, 1, {-0.002 * mm, 0, 0});
  r = search.search(m);
  CHECK(r.created == 0);
  CHECK(r.retired == 0);
  CHECK(m.contacts.a == bonded.a);

  // Normals of tessellation sub-contacts are the solver's business.
  search.update_normals(m);
  CHECK(m.contacts.nx == bonded.nx);

  // Two of the four break and the cubes part by 0.05 mm: those two are retired (in order, the
  // face range shrinks with them); intact ones are kept; search_made retirement keeps them all.
  for (const std::size_t i : {std::size_t{1}, std::size_t{3}}) {
    m.contacts.state[i] = model::ContactState::broken_tension;
    m.contacts.tensile_strength[i] = 0.0;
    m.contacts.cohesion[i] = 0.0;
  }
  translate(m, 0, {-0.027 * mm, 0, 0});
  translate(m, 1, {0.027 * mm, 0, 0});
  model::Model copy = m;
  CHECK(strict.search(copy).retired == 0);
  CHECK(copy.contacts.size() == 4);

  r = search.search(m);
  CHECK(r.retired == 2);
  CHECK(r.created == 0);
  REQUIRE(m.contacts.size() == 2);
  REQUIRE(m.consistent());
  CHECK(m.contacts.a == std::vector<std::uint32_t>{bonded.a[0], bonded.a[2]});
  CHECK(m.contacts.b0 == std::vector<std::uint32_t>{bonded.b0[0], bonded.b0[2]});
  CHECK(m.contacts.area == std::vector<double>{bonded.area[0], bonded.area[2]});
  CHECK(m.contacts.state == std::vector<model::ContactState>(2, model::ContactState::intact));
  CHECK(search.contact_map() ==
        std::vector<std::uint32_t>{0, model::invalid_id, 1, model::invalid_id});
  CHECK(m.contact_faces.contact_offsets == std::vector<std::uint32_t>{0, 2});
  CHECK(m.point_contacts.size() == slots(m));

  // Back together: the two grid-point pairs whose bonds were retired meet again and get unbonded
  // sub-contacts; the intact pairs are not duplicated.
  translate(m, 0, {0.027 * mm, 0, 0});
  translate(m, 1, {-0.027 * mm, 0, 0});
  r = search.search(m);
  CHECK(r.created == 2);
  REQUIRE(m.contacts.size() == 4);
  CHECK(m.consistent());
  check_unbonded(m);
  // Cube 0's side comes first; each grid point meets its former twin, which takes weight 1.
  for (const std::size_t k : {std::size_t{0}, std::size_t{1}}) {
    const std::size_t i = 2 + k;
    const std::size_t old = 1 + 2 * k;
    CHECK(m.contacts.face[i] == model::invalid_id);
    CHECK(m.contacts.a[i] == bonded.a[old]);
    const std::array<std::uint32_t, 3> b{m.contacts.b0[i], m.contacts.b1[i], m.contacts.b2[i]};
    const std::array<double, 3> w{m.contacts.w0[i], m.contacts.w1[i], m.contacts.w2[i]};
    for (int j = 0; j < 3; ++j) CHECK(w[j] == (b[j] == bonded.b0[old] ? 1.0 : 0.0));
    CHECK(m.contacts.area[i] == Approx(bonded.area[old]).epsilon(1e-12));
  }
}

TEST_CASE("contact search: normals follow their triangle", "[solver][fast]") {
  Specimen s = two_cubes(apart);
  model::Model& m = s.model;
  solver::ContactSearch search(m, s.mesh, skin, gap);
  translate(m, 0, {0.011 * mm, 0, 0});
  translate(m, 1, {-0.011 * mm, 0, 0});
  REQUIRE(search.search(m).created == 4);

  // Cube 1 (side B) turns by 0.1 rad about z through its centroid.
  const double angle = 0.1;
  const Eigen::Matrix3d rotation = Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()).matrix();
  const Eigen::Vector3d centre = centroid(m, 1);
  for (std::uint32_t i = m.grains.point_offsets[1]; i < m.grains.point_offsets[2]; ++i) {
    const Eigen::Vector3d x = centre + rotation * (position(m, i) - centre);
    m.points.x[i] = x.x();
    m.points.y[i] = x.y();
    m.points.z[i] = x.z();
  }
  search.update_normals(m);
  const Eigen::Vector3d expected = rotation * Eigen::Vector3d::UnitX();
  for (std::size_t i = 0; i < m.contacts.size(); ++i) {
    const Eigen::Vector3d n(m.contacts.nx[i], m.contacts.ny[i], m.contacts.nz[i]);
    CHECK((n - expected).norm() <= 1e-12);
  }
}

TEST_CASE("contact search: a small cube over a large face, and two runs are identical",
          "[solver][fast]") {
  // Cube 1, of edge 0.5 mm, faces the middle of cube 0's face x = edge: cube 0's corners lie
  // beyond its face, so only cube 1's corners get sub-contacts, inside cube 0's triangles.
  auto run = [] {
    const double x = edge + apart;
    Specimen s =
        polyhedra({box({0, 0, 0}, {edge, edge, edge}),
                   box({x, 0.2 * edge, 0.3 * edge}, {x + 0.5 * edge, 0.7 * edge, 0.8 * edge})});
    solver::ContactSearch search(s.model, s.mesh, skin, gap);
    translate(s.model, 0, {0.011 * mm, 0, 0});
    translate(s.model, 1, {-0.011 * mm, 0, 0});
    const solver::SearchResult r = search.search(s.model);
    CHECK(r.created == 4);
    return s.model;
  };
  const model::Model first = run();
  const model::Model second = run();
  REQUIRE(first.contacts.size() == 4);
  REQUIRE(first.consistent());
  check_unbonded(first);
  const auto& c = first.contacts;
  double area = 0.0;
  for (std::size_t i = 0; i < c.size(); ++i) {
    CHECK(first.points.grain[c.a[i]] == 1);
    CHECK(c.nx[i] == Approx(-1.0).epsilon(1e-12));
    CHECK(std::max({c.w0[i], c.w1[i], c.w2[i]}) < 1.0 - 1e-9);  // inside, not on a corner
    area += c.area[i];
  }
  CHECK(area == Approx(0.25 * edge * edge).epsilon(1e-12));

  const auto& d = second.contacts;
  CHECK(c.a == d.a);
  CHECK(c.b0 == d.b0);
  CHECK(c.b1 == d.b1);
  CHECK(c.b2 == d.b2);
  CHECK(c.w0 == d.w0);
  CHECK(c.w1 == d.w1);
  CHECK(c.w2 == d.w2);
  CHECK(c.area == d.area);
  CHECK(c.nx == d.nx);
  CHECK(c.ny == d.ny);
  CHECK(c.nz == d.nz);
  CHECK(first.point_contacts == second.point_contacts);
}
