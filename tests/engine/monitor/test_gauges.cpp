// Tests of engine/monitor/gauges: placement and readings under a known deformation.

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>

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

model::Model small_box() {
  geometry::SpecimenSpec spec;
  spec.domain.kind = geometry::DomainKind::box;
  spec.domain.box_size = Eigen::Vector3d(0.010, 0.008, 0.020);
  spec.grains.count = 120;
  spec.grains.morphology.iterations = 4;
  return model::build_model(geometry::zone_tessellation(geometry::tessellate(spec), spec.zoning),
                            model::Material{});
}

bool tagged(const model::Model& m, std::uint32_t i, geometry::Boundary b) {
  return (m.points.boundary[i] & (1u << static_cast<unsigned>(b))) != 0;
}

/// Shortens by e along z and widens by nu e about the points' centre in x and y.
void strain_uniformly(model::Model& m, double e, double nu) {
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
  // The loaded area is the end face the tessellation made: the inscribed 32-gon, 0.6 % under
  // pi r^2.
  const double polygon = 16.0 * 0.005 * 0.005 * std::sin(2.0 * std::acos(-1.0) / 32.0);
  CHECK(g.cross_section == Approx(polygon).epsilon(1e-9));
  for (const auto& pair : g.lateral) {
    CHECK(tagged(m, pair.a, geometry::Boundary::lateral));
    CHECK(tagged(m, pair.b, geometry::Boundary::lateral));
  }
}

TEST_CASE("On a box the gauges and the loaded area follow its faces", "[monitor][fast]") {
  const model::Model m = small_box();
  const monitor::Gauges g = monitor::place_gauges(m);
  REQUIRE(g.axial.size() == 2);
  REQUIRE(g.lateral.size() == 3);
  // Width x depth, not pi r^2 from the bounding box (27 % more for a square).
  CHECK(g.cross_section == Approx(0.010 * 0.008).epsilon(1e-9));
  CHECK(g.height == Approx(0.020).epsilon(1e-9));
  using geometry::Boundary;
  // Axial pairs at 0 and 180 deg: on the x_max and x_min sides, near their centre lines.
  const auto& p = m.points;
  const auto [ylo, yhi] = std::minmax_element(p.y0.begin(), p.y0.end());
  const double y_mid = 0.5 * (*ylo + *yhi);
  CHECK(*yhi - *ylo == Approx(0.008).epsilon(1e-9));
  const monitor::GaugePair& east = g.axial[0];
  const monitor::GaugePair& west = g.axial[1];
  for (const std::uint32_t i : {east.a, east.b}) {
    CHECK(tagged(m, i, Boundary::x_max));
    CHECK(std::abs(p.y0[i] - y_mid) < 0.002);
  }
  for (const std::uint32_t i : {west.a, west.b}) {
    CHECK(tagged(m, i, Boundary::x_min));
    CHECK(std::abs(p.y0[i] - y_mid) < 0.002);
  }
  // Lateral pairs: at 0 deg across the width (10 mm); at 60 and 120 deg from the y sides, where
  // a ray from the axis leaves the 8 mm depth: 8 / sin 60 = 9.24 mm apart.
  const monitor::GaugePair& across = g.lateral[0];
  CHECK(tagged(m, across.a, Boundary::x_max));
  CHECK(tagged(m, across.b, Boundary::x_min));
  CHECK(across.length0 == Approx(0.010).margin(0.0015));
  for (int k = 1; k < 3; ++k) {
    const monitor::GaugePair& pair = g.lateral[static_cast<std::size_t>(k)];
    CHECK((tagged(m, pair.a, Boundary::y_max) || tagged(m, pair.a, Boundary::y_min)));
    CHECK((tagged(m, pair.b, Boundary::y_max) || tagged(m, pair.b, Boundary::y_min)));
    CHECK(pair.length0 == Approx(0.008 / std::sin(std::acos(-1.0) / 3.0)).margin(0.002));
  }
  // A uniform strain reads exactly on the box too.
  model::Model d = m;
  strain_uniformly(d, 1e-3, 0.25);
  const monitor::GaugeReading r = monitor::read_gauges(d, g);
  CHECK(r.axial_strain == Approx(1e-3).epsilon(1e-9));
  CHECK(r.lateral_strain == Approx(-0.25e-3).epsilon(1e-9));
}

TEST_CASE("Gauges read a uniform strain and a uniform stress exactly", "[monitor][fast]") {
  model::Model m = small_cylinder();
  const monitor::Gauges g = monitor::place_gauges(m);
  const double e = 1e-3, nu = 0.25;
  strain_uniformly(m, e, nu);
  for (std::size_t k = 0; k < m.zones.size(); ++k) m.zones.szz[k] = -5e6;
  const monitor::GaugeReading r = monitor::read_gauges(m, g);
  CHECK(r.axial_strain == Approx(e).epsilon(1e-9));
  CHECK(r.lateral_strain == Approx(-nu * e).epsilon(1e-9));
  CHECK(r.volumetric_strain == Approx(e * (1 - 2 * nu)).epsilon(1e-9));
  CHECK(r.axial_stress == Approx(5e6).epsilon(1e-12));
}

TEST_CASE("More lateral pairs read the same uniform strain and dilute one point's jump",
          "[monitor][fast]") {
  model::Model m = small_cylinder();
  monitor::GaugeSpec twelve;
  twelve.lateral_pairs = 12;
  const monitor::Gauges g3 = monitor::place_gauges(m);
  const monitor::Gauges g12 = monitor::place_gauges(m, twelve);
  REQUIRE(g3.lateral.size() == 3);
  REQUIRE(g12.lateral.size() == 12);
  const double e = 1e-3, nu = 0.25;
  strain_uniformly(m, e, nu);
  CHECK(monitor::read_gauges(m, g12).lateral_strain == Approx(-nu * e).epsilon(1e-9));

  // A crack that opens at one gauge point (moving it outwards by delta) changes a mean over N
  // pairs by delta / (N d0) for each pair that uses the point: 12 pairs dilute it about fourfold.
  const std::uint32_t point = g3.lateral[0].a;
  const auto uses = [&](const monitor::Gauges& g) {
    double weight = 0;
    for (const auto& pair : g.lateral)
      weight += static_cast<double>((pair.a == point) + (pair.b == point)) / pair.length0;
    return weight / static_cast<double>(g.lateral.size());
  };
  const double before3 = monitor::read_gauges(m, g3).lateral_strain;
  const double before12 = monitor::read_gauges(m, g12).lateral_strain;
  const double delta = 1e-6;
  const double cx = 0.5 * (m.points.x[g3.lateral[0].a] + m.points.x[g3.lateral[0].b]);
  const double cy = 0.5 * (m.points.y[g3.lateral[0].a] + m.points.y[g3.lateral[0].b]);
  const double rx = m.points.x[point] - cx, ry = m.points.y[point] - cy;
  const double r = std::hypot(rx, ry);
  m.points.x[point] += delta * rx / r;
  m.points.y[point] += delta * ry / r;
  const double jump3 = monitor::read_gauges(m, g3).lateral_strain - before3;
  const double jump12 = monitor::read_gauges(m, g12).lateral_strain - before12;
  CHECK(jump3 == Approx(-delta * uses(g3)).epsilon(1e-3));
  CHECK(jump12 == Approx(-delta * uses(g12)).epsilon(1e-3));
  CHECK(std::abs(jump12) < 0.5 * std::abs(jump3));
}
