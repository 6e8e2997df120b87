// Tests of engine/monitor/cracks: catalogue order and counts, damage, crack triangles.

#include <catch2/catch.hpp>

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
