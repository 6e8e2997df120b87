#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include <catch2/catch.hpp>

#include <Eigen/Geometry>

#include "engine/monitor/localisation.hpp"

namespace {

using gbm::monitor::band_share;
using gbm::monitor::densest_band;
using gbm::monitor::localisation;
using gbm::monitor::Point;

/// n points spread evenly (at random) in a cylinder of radius r and height h centred at 0.
std::vector<Point> cylinder(std::size_t n, double r, double h, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Point> out;
  while (out.size() < n) {
    const double x = r * u(rng), y = r * u(rng), z = 0.5 * h * u(rng);
    if (x * x + y * y <= r * r) out.push_back({x, y, z});
  }
  return out;
}

}  // namespace

TEST_CASE("localisation: an even spread scores near 1, a fracture zone far above",
          "[engine][monitor][fast]") {
  // The default specimen's size: 50 mm x 100 mm, bands 8 mm wide (two grains of 4 mm).
  std::mt19937 rng(5);
  const double r = 0.025, h = 0.1, width = 0.008;
  const std::vector<Point> sites = cylinder(40000, r, h, rng);

  SECTION("cracks spread evenly over the specimen") {
    const std::vector<Point> cracks = cylinder(20000, r, h, rng);
    const auto l = localisation(cracks, sites, width);
    REQUIRE(l.valid);
    CHECK(l.index > 0.95);
    CHECK(l.index < 1.1);
    // The densest band of an even spread runs along the axis through a diameter, where an 8 mm
    // band holds w 2 r / (pi r^2) = 20 % of the cylinder.
    CHECK(l.even_share == Approx(0.2).margin(0.02));
    CHECK(l.angle_to_axis < 10.0);
    CHECK(l.planarity == Approx(1.0).margin(0.1));
  }

  SECTION("cracks gathered in the core: concentrated, but not a plane") {
    // Half the cracks within r / 2 of the axis, half spread evenly.
    std::vector<Point> cracks = cylinder(10000, r, h, rng);
    for (const Point& p : cylinder(10000, 0.5 * r, h, rng)) cracks.push_back(p);
    const auto l = localisation(cracks, sites, width);
    REQUIRE(l.valid);
    CHECK(l.index > 1.3);
    CHECK(l.planarity == Approx(1.0).margin(0.1));
  }

  SECTION("a shear zone inclined at 30 degrees to the axis, with scatter around it") {
    // The zone: normal at 60 degrees from the axis (its plane 30 degrees from it), 6 mm thick;
    // 70 % of the cracks in it, the rest spread evenly.
    const double dip = 60.0 * std::numbers::pi / 180.0;
    const Eigen::Vector3d n(std::sin(dip), 0.0, std::cos(dip));
    std::uniform_real_distribution<double> across(-0.003, 0.003);
    std::vector<Point> cracks;
    for (const Point& p : cylinder(40000, r, h, rng)) {
      const Eigen::Vector3d x(p[0], p[1], p[2]);
      const double s = x.dot(n);
      if (std::abs(s) < 0.003 || cracks.size() % 10 < 3) cracks.push_back(p);
      if (cracks.size() >= 12000) break;
    }
    const auto l = localisation(cracks, sites, width);
    REQUIRE(l.valid);
    const Eigen::Vector3d found(l.band.normal[0], l.band.normal[1], l.band.normal[2]);
    CHECK(std::abs(found.dot(n)) > std::cos(3.0 * std::numbers::pi / 180.0));
    CHECK(l.angle_to_axis == Approx(30.0).margin(3.0));
    CHECK(std::abs(l.band.offset) < 0.002);
    CHECK(l.band.share > 0.7);
    // The band holds 2 w / h = 16 % of the sites: 0.75 / 0.16.
    CHECK(l.even_share == Approx(0.16).margin(0.015));
    CHECK(l.index > 4.0);
    // Turned about the axis the zone leaves its band.
    CHECK(l.planarity > 2.5);
    // The reported share is what the band holds.
    CHECK(band_share(cracks, l.band.normal, l.band.offset, width) ==
          Approx(l.band.share).margin(0.03));
  }
}

TEST_CASE("localisation: a horizontal layer of points is found across the axis",
          "[engine][monitor][fast]") {
  std::vector<Point> points;
  for (int i = 0; i < 1000; ++i) points.push_back({0.001 * (i % 37), 0.001 * (i % 23), 0.02});
  for (int i = 0; i < 100; ++i) points.push_back({0.0, 0.0, -0.05 + 0.001 * i});
  const auto band = densest_band(points, 0.004);
  // Any normal within a few degrees of the axis fits the whole layer in 4 mm.
  CHECK(band.normal[2] > std::cos(10.0 * std::numbers::pi / 180.0));
  CHECK(band.inside >= 1000);
  CHECK(band_share(points, band.normal, band.offset, 0.004) >= 1000.0 / points.size());
  CHECK(band.share == Approx(static_cast<double>(band.inside) / points.size()));
}

TEST_CASE("localisation: too few cracks or no sites give no index", "[engine][monitor][fast]") {
  std::vector<Point> few{{0, 0, 0}, {1, 0, 0}};
  std::vector<Point> sites{{0, 0, 0}};
  CHECK_FALSE(localisation(few, sites, 0.01).valid);
  CHECK_FALSE(localisation({}, sites, 0.01).valid);
  std::vector<Point> many(50, Point{0, 0, 0});
  CHECK_FALSE(localisation(many, {}, 0.01).valid);
  CHECK(localisation(many, sites, 0.01).valid);
}
