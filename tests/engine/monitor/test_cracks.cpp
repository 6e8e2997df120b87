// Tests of engine/monitor/cracks: catalogue order and counts, damage, crack triangles.

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

#include <Eigen/Geometry>

#include "engine/geometry/tessellation.hpp"
#include "engine/geometry/zoning.hpp"
#include "engine/model/model.hpp"
#include "engine/monitor/cracks.hpp"

using namespace gbm;

TEST_CASE("The crack catalogue takes each failure once, in order of failure", "[monitor][fast]") {
  geometry::SpecimenSpec spec;
  spec.domain.kind = geometry::DomainKind::box;
  spec.domain.box_size = Eigen::Vector3d(0.004, 0.004, 0.004);
  spec.grains.count = 12;
  spec.grains.morphology.iterations = 2;
  model::Model m = model::build_model(
      geometry::zone_tessellation(geometry::tessellate(spec), spec.zoning), model::Material{});
  REQUIRE(m.contacts.size() > 10);
  auto fail = [&](std::size_t i, std::int64_t cycle, model::ContactState mode) {
    m.contacts.state[i] = mode;
    m.contacts.failure_cycle[i] = cycle;
    m.contacts.failure_time[i] = static_cast<double>(cycle);
  };
  monitor::CrackCatalogue c;
  CHECK(c.update(m, 0.0) == 0);
  fail(7, 20, model::ContactState::broken_shear);
  fail(3, 10, model::ContactState::broken_tension);
  CHECK(c.update(m, 1e-3) == 2);
  REQUIRE(c.size() == 2);
  CHECK(c.cracks()[0].sub_contact == 3);  // cycle 10 before cycle 20
  CHECK(c.cracks()[1].sub_contact == 7);
  CHECK(c.cracks()[0].axial_strain == 1e-3);
  CHECK(c.cracks()[0].area == m.contacts.area[3]);
  CHECK(c.tensile() == 1);
  CHECK(c.shear() == 1);
  CHECK(c.update(m, 2e-3) == 0);  // nothing new
  fail(5, 30, model::ContactState::broken_tension);
  CHECK(c.update(m, 3e-3) == 1);
  CHECK(c.tensile() == 2);
  // The position is the mid-point of the two sides.
  const auto& k = c.cracks()[0];
  const auto& p = m.points;
  const std::uint32_t a = m.contacts.a[3], b = m.contacts.b0[3];
  CHECK(k.position[0] == Approx(0.5 * (p.x[a] + p.x[b])));
  CHECK(k.position[2] == Approx(0.5 * (p.z[a] + p.z[b])));
}

TEST_CASE("Damage is the fraction of the final crack count", "[monitor][fast]") {
  const std::vector<double> counts{0, 1, 3, 4};
  const auto d = monitor::damage(counts);
  REQUIRE(d.size() == 4);
  CHECK(d[0] == 0.0);
  CHECK(d[1] == 0.25);
  CHECK(d[2] == 0.75);
  CHECK(d[3] == 1.0);
  const std::vector<double> none{0, 0};
  CHECK(monitor::damage(none) == std::vector<double>{0, 0});
}

TEST_CASE("A crack triangle has the crack's area, centre and plane", "[monitor][fast]") {
  monitor::Crack c;
  c.position = {1.0, 2.0, 3.0};
  const Eigen::Vector3d n = Eigen::Vector3d(1, 2, 2).normalized();
  c.normal = {n.x(), n.y(), n.z()};
  c.area = 2.5e-6;
  const auto v = monitor::crack_triangle(c);
  const Eigen::Vector3d a(v[0], v[1], v[2]), b(v[3], v[4], v[5]), d(v[6], v[7], v[8]);
  const Eigen::Vector3d cross = (b - a).cross(d - a);
  CHECK(0.5 * cross.norm() == Approx(c.area).epsilon(1e-9));
  CHECK(std::abs(cross.normalized().dot(n)) == Approx(1.0).epsilon(1e-12));
  const Eigen::Vector3d centre = (a + b + d) / 3.0;
  CHECK((centre - Eigen::Vector3d(1, 2, 3)).norm() < 1e-12);
}

TEST_CASE(
    "Cracks by kind: a grain whose sub-grains part is cut through, its cracks "
    "transgranular",
    "[monitor][fast]") {
  geometry::SpecimenSpec spec;
  spec.domain.kind = geometry::DomainKind::box;
  spec.domain.box_size = Eigen::Vector3d(0.004, 0.004, 0.004);
  spec.grains.count = 12;
  spec.grains.subgrains = 4;
  spec.grains.morphology.iterations = 4;
  const geometry::Mesh mesh = geometry::zone_tessellation(geometry::tessellate(spec), spec.zoning);
  model::Model m = model::build_model(mesh, model::Material{});
  auto& c = m.contacts;
  // The grain with the most sub-grains: break every intragranular sub-contact of it (it falls
  // apart: transgranular), and one intragranular sub-contact of another grain whose other
  // sub-contacts hold it together (intragranular). One boundary crack.
  const auto parent = [&](std::size_t i, bool a) {
    return m.grains.parent[m.points.grain[a ? c.a[i] : c.b0[i]]];
  };
  std::vector<int> cells(*std::max_element(m.grains.parent.begin(), m.grains.parent.end()) + 1);
  for (const std::uint32_t p : m.grains.parent) ++cells[p];
  const auto cut =
      static_cast<std::uint32_t>(std::max_element(cells.begin(), cells.end()) - cells.begin());
  REQUIRE(cells[cut] >= 2);
  std::size_t broken_cut = 0, other = model::invalid_id, boundary = model::invalid_id;
  for (std::size_t i = 0; i < c.size(); ++i) {
    if (m.intragranular(i) && parent(i, true) == cut) {
      c.state[i] = model::ContactState::broken_tension;
      ++broken_cut;
    }
  }
  // Another grain's intragranular face with more than one sub-contact: break one of them only.
  for (std::size_t f = 0;
       f + 1 < m.contact_faces.contact_offsets.size() && other == model::invalid_id; ++f) {
    const std::uint32_t first = m.contact_faces.contact_offsets[f];
    const std::uint32_t last = m.contact_faces.contact_offsets[f + 1];
    if (last - first >= 2 && m.intragranular(first) && parent(first, true) != cut) other = first;
  }
  for (std::size_t i = 0; i < c.size() && boundary == model::invalid_id; ++i)
    if (!m.intragranular(i)) boundary = i;
  REQUIRE(other != model::invalid_id);
  c.state[other] = model::ContactState::broken_shear;
  c.state[boundary] = model::ContactState::broken_shear;
  const monitor::CrackKinds k = monitor::crack_kinds(m);
  CHECK(k.grains_cut == 1);
  CHECK(k.transgranular == broken_cut);
  CHECK(k.intragranular_tensile == broken_cut);
  CHECK(k.intragranular_shear == 1);
  CHECK(k.intergranular_shear == 1);
  CHECK(k.intergranular_tensile == 0);
  CHECK(k.kind[other] == static_cast<std::uint8_t>(monitor::CrackKind::intragranular));
  CHECK(k.kind[boundary] == static_cast<std::uint8_t>(monitor::CrackKind::intergranular));
  // The same from a catalogue that lists those cracks.
  std::vector<monitor::Crack> listed;
  for (std::size_t i = 0; i < c.size(); ++i) {
    if (c.state[i] != model::ContactState::intact)
      listed.push_back({static_cast<std::uint32_t>(i), 0, 0, 0, c.state[i]});
  }
  const monitor::CrackKinds l = monitor::crack_kinds(m, listed);
  CHECK(l.kind == k.kind);
  CHECK(l.grains_cut == 1);
  // Without sub-grains every crack is intergranular.
  model::Model plain = model::build_model(mesh, model::Material{});
  plain.grains.parent.clear();
  plain.contacts.kn.clear();
  plain.contacts.ks.clear();
  plain.contacts.state[0] = model::ContactState::broken_tension;
  const monitor::CrackKinds p = monitor::crack_kinds(plain);
  CHECK(p.intergranular_tensile == 1);
  CHECK(p.grains_cut == 0);
}
