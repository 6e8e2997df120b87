// Tests of kernels/proximity.hpp: point-triangle projection, cell keys and hashes, box overlap.

#include <array>
#include <cmath>
#include <cstdint>
#include <random>
#include <set>

#include <catch2/catch.hpp>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "kernels/proximity.hpp"

namespace {

using gbm::kernels::boxes_overlap;
using gbm::kernels::cell_hash;
using gbm::kernels::cell_key;
using gbm::kernels::project_point_triangle;

}  // namespace

TEST_CASE("projection weights sum to 1 and rebuild the projected point", "[kernels][fast]") {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  auto random_point = [&] { return Eigen::Vector3d(u(rng), u(rng), u(rng)); };
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::Vector3d a = random_point(), b = random_point(), c = random_point();
    const Eigen::Vector3d p = random_point();
    const Eigen::Vector3d cross = (b - a).cross(c - a);
    if (cross.norm() < 1e-3) continue;
    const Eigen::Vector3d n = cross.normalized();
    Eigen::Vector3d w;
    double d = 0.0;
    const bool inside = project_point_triangle(p, a, b, c, w, d);
    CHECK(w.sum() == Approx(1.0).margin(1e-12));
    CHECK(d == Approx((p - a).dot(n)).margin(1e-12));
    const Eigen::Vector3d q = w[0] * a + w[1] * b + w[2] * c;
    CHECK((q - (p - d * n)).norm() <= 1e-10);
    CHECK(std::abs((q - a).dot(n)) <= 1e-10);
    CHECK(inside == (w.minCoeff() >= -gbm::kernels::projection_tolerance));
  }
}

TEST_CASE("projection: inside, outside, on an edge, and the sign of the distance",
          "[kernels][fast]") {
  const Eigen::Vector3d a(0, 0, 0), b(2, 0, 0), c(0, 2, 0);  // normal +z
  Eigen::Vector3d w;
  double d = 0.0;

  // Above the triangle: positive distance, inside, exact weights.
  REQUIRE(project_point_triangle({0.5, 0.5, 0.3}, a, b, c, w, d));
  CHECK(d == Approx(0.3));
  CHECK(w[0] == Approx(0.5));
  CHECK(w[1] == Approx(0.25));
  CHECK(w[2] == Approx(0.25));

  // Below: negative distance; reversing the triangle flips the sign.
  REQUIRE(project_point_triangle({0.5, 0.5, -0.2}, a, b, c, w, d));
  CHECK(d == Approx(-0.2));
  REQUIRE(project_point_triangle({0.5, 0.5, -0.2}, a, c, b, w, d));
  CHECK(d == Approx(0.2));

  // Outside across the hypotenuse, and beyond a corner.
  CHECK_FALSE(project_point_triangle({1.5, 1.5, 0.0}, a, b, c, w, d));
  CHECK(w.minCoeff() < 0.0);
  CHECK_FALSE(project_point_triangle({-0.1, 0.5, 0.1}, a, b, c, w, d));

  // On an edge and on a corner: inside (the tolerance takes rounding).
  CHECK(project_point_triangle({1.0, 1.0, 0.0}, a, b, c, w, d));
  CHECK(w[0] == Approx(0.0).margin(1e-15));
  CHECK(project_point_triangle(b, a, b, c, w, d));
  CHECK(w[1] == Approx(1.0));
  CHECK(d == 0.0);

  // A degenerate triangle is never hit.
  CHECK_FALSE(project_point_triangle({0.5, 0.0, 0.1}, a, b, Eigen::Vector3d(1, 0, 0), w, d));
  CHECK(w.isZero());
  CHECK(d == 0.0);
}

TEST_CASE("cell keys floor towards minus infinity and equal keys hash equally", "[kernels][fast]") {
  const Eigen::Vector3d origin(-1.0, 0.0, 2.0);
  const auto k = cell_key({0.25, -0.01, 2.5}, origin, 0.5);
  CHECK(k == std::array<std::int64_t, 3>{2, -1, 1});
  CHECK(cell_key(origin, origin, 0.5) == std::array<std::int64_t, 3>{0, 0, 0});
  CHECK(cell_hash(k) == cell_hash({2, -1, 1}));

  // Neighbouring keys and permutations get distinct hashes.
  std::set<std::uint64_t> hashes;
  int count = 0;
  for (std::int64_t i = -4; i <= 4; ++i) {
    for (std::int64_t j = -4; j <= 4; ++j) {
      for (std::int64_t l = -4; l <= 4; ++l) {
        hashes.insert(cell_hash({i, j, l}));
        ++count;
      }
    }
  }
  CHECK(hashes.size() == static_cast<std::size_t>(count));
  CHECK(cell_hash({1, 2, 3}) != cell_hash({3, 2, 1}));
}

TEST_CASE("boxes overlap when their gap is within the margin on every axis", "[kernels][fast]") {
  const Eigen::Vector3d lo(0, 0, 0), hi(1, 1, 1);
  CHECK(boxes_overlap(lo, hi, {0.5, 0.5, 0.5}, {2, 2, 2}, 0.0));
  CHECK(boxes_overlap(lo, hi, {1, 0, 0}, {2, 1, 1}, 0.0));  // touching
  CHECK_FALSE(boxes_overlap(lo, hi, {1.1, 0, 0}, {2, 1, 1}, 0.0));
  CHECK(boxes_overlap(lo, hi, {1.1, 0, 0}, {2, 1, 1}, 0.1 + 1e-12));
  CHECK(boxes_overlap({1.1, 0, 0}, {2, 1, 1}, lo, hi, 0.1 + 1e-12));    // symmetric
  CHECK_FALSE(boxes_overlap(lo, hi, {1.1, 0, 1.5}, {2, 1, 2}, 0.2));    // apart along z
  CHECK(boxes_overlap(lo, hi, {0.2, 0.2, 0.2}, {0.3, 0.3, 0.3}, 0.0));  // contained
}
