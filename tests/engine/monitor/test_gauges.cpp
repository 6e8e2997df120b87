// Tests of engine/monitor/gauges: placement and readings under a known deformation.

#include <catch2/catch.hpp>

#include <cmath>

#include "engine/geometry/tessellation.hpp"
#include "engine/geometry/zoning.hpp"
#include "engine/model/model.hpp"
#include "engine/monitor/gauges.hpp"

using namespace gbm;

namespace {

model::Model small_cylinder() {
  geometry::SpecimenSpec spec;
  spec.domain.kind = geometry::DomainKind::cylinder;
  spec.domain.diameter = 0.010;
  spec.domain.height = 0.020;
  spec.domain.facets = 32;
  spec.grains.count = 120;
  spec.grains.morphology.iterations = 4;
  return model::build_model(geometry::zone_tessellation(geometry::tessellate(spec), spec.zoning),
                            model::Material{});
}

}  // namespace

TEST_CASE("Gauges sit on the surface at the paper's positions", "[monitor][fast]") {
  const model::Model m = small_cylinder();
  const monitor::Gauges g = monitor::place_gauges(m);
  REQUIRE(g.axial.size() == 2);
  REQUIRE(g.lateral.size() == 3);
  CHECK(g.radius == Approx(0.005).epsilon(0.01));
  CHECK(g.height == Approx(0.020).epsilon(1e-9));
  // 10 mm from each end is clamped to a quarter of the 20 mm height: points near z = 5 and 15 mm.
  for (const auto& pair : g.axial) {
    CHECK(std::abs(m.points.z0[pair.a] - 0.005) < 0.002);
    CHECK(std::abs(m.points.z0[pair.b] - 0.015) < 0.002);
    CHECK(pair.length0 > 0.006);
  }
  for (const auto& pair : g.lateral) {
    CHECK(std::abs(m.points.z0[pair.a] - 0.010) < 0.002);
    CHECK(pair.length0 > 0.008);  // nearly a diameter
  }
  CHECK_FALSE(g.region_zones.empty());
  CHECK(g.region_volume > 0);
  CHECK(g.region_volume < 0.3 * std::acos(-1.0) * 0.005 * 0.005 * 0.020);
}

TEST_CASE("Gauges read a uniform strain and a uniform stress exactly", "[monitor][fast]") {
  model::Model m = small_cylinder();
  const monitor::Gauges g = monitor::place_gauges(m);
  // Shorten by e along z and widen by nu e radially about the axis (x, y centred on 0).
  const double e = 1e-3, nu = 0.25;
  double cx = 0, cy = 0;
  for (std::size_t i = 0; i < m.points.size(); ++i) {
    cx += m.points.x0[i];
    cy += m.points.y0[i];
  }
  cx /= static_cast<double>(m.points.size());
  cy /= static_cast<double>(m.points.size());
  for (std::size_t i = 0; i < m.points.size(); ++i) {
    m.points.x[i] = cx + (m.points.x0[i] - cx) * (1 + nu * e);
    m.points.y[i] = cy + (m.points.y0[i] - cy) * (1 + nu * e);
    m.points.z[i] = m.points.z0[i] * (1 - e);
  }
  for (std::size_t k = 0; k < m.zones.size(); ++k) m.zones.szz[k] = -5e6;
  const monitor::GaugeReading r = monitor::read_gauges(m, g);
  CHECK(r.axial_strain == Approx(e).epsilon(1e-9));
  CHECK(r.lateral_strain == Approx(-nu * e).epsilon(1e-9));
  CHECK(r.volumetric_strain == Approx(e * (1 - 2 * nu)).epsilon(1e-9));
  CHECK(r.axial_stress == Approx(5e6).epsilon(1e-12));
}
