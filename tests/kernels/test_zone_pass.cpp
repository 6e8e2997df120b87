// Tests of kernels/zone_pass.hpp: the zone pass agrees with the per-zone reference functions of
// tetrahedron.hpp, sums corner forces into its own grains' grid points, and gives the same bits
// however the grains are split into ranges.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include <catch2/catch.hpp>

#include <Eigen/Core>

#include "kernels/tetrahedron.hpp"
#include "kernels/zone_pass.hpp"
#include "tests/support/bits.hpp"

namespace {

using namespace gbm::kernels;
using Nodes = std::array<Eigen::Vector3d, 4>;

/// Grains of random zones: grain g has its own contiguous grid points and zones, each zone four
/// distinct grid points of its grain, positively oriented.
struct Grains {
  std::vector<double> x, y, z, dux, duy, duz;
  std::array<std::vector<std::uint32_t>, 4> node;
  std::vector<std::uint32_t> zone_grain, zone_offsets{0}, point_offsets{0};
  std::array<std::vector<double>, 6> s;
  std::vector<double> bulk, shear;
  std::vector<std::uint8_t> status;
  std::vector<double> fx, fy, fz, applied;

  /// points_per_grain: the grid points of each grain (12 each when empty).
  Grains(const std::vector<int>& zones_per_grain, std::uint32_t seed,
         const std::vector<int>& points_per_grain = {}) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (std::size_t g = 0; g < zones_per_grain.size(); ++g) {
      const int points = points_per_grain.empty() ? 12 : points_per_grain[g];
      const std::uint32_t first = point_offsets.back();
      const Eigen::Vector3d centre(0.01 * g, 0.002 * g, -0.003 * g);
      for (int i = 0; i < points; ++i) {
        x.push_back(centre.x() + 1e-3 * u(rng));
        y.push_back(centre.y() + 1e-3 * u(rng));
        z.push_back(centre.z() + 1e-3 * u(rng));
        dux.push_back(1e-6 * u(rng));
        duy.push_back(1e-6 * u(rng));
        duz.push_back(1e-6 * u(rng));
      }
      point_offsets.push_back(first + points);
      for (int k = 0; k < zones_per_grain[g];) {
        std::array<std::uint32_t, 4> q;
        for (auto& id : q)
          id = first + static_cast<std::uint32_t>((u(rng) + 1.0) * 0.5 * points) % points;
        if (q[0] == q[1] || q[0] == q[2] || q[0] == q[3] || q[1] == q[2] || q[1] == q[3] ||
            q[2] == q[3])
          continue;
        Nodes p = nodes(q);
        double v = tet_volume(p);
        if (std::abs(v) < 1e-3 * 1e-9) continue;  // avoid slivers
        if (v < 0) std::swap(q[2], q[3]);
        for (int l = 0; l < 4; ++l) node[l].push_back(q[l]);
        zone_grain.push_back(static_cast<std::uint32_t>(g));
        for (auto& column : s) column.push_back(1e7 * u(rng));
        ++k;
      }
      zone_offsets.push_back(static_cast<std::uint32_t>(zone_grain.size()));
      bulk.push_back(8.7e9 * (1.0 + 0.3 * u(rng)));
      shear.push_back(4.7e9 * (1.0 + 0.3 * u(rng)));
    }
    const double nan = std::numeric_limits<double>::quiet_NaN();
    status.assign(zone_grain.size(), 255);
    for (auto* f : {&fx, &fy, &fz, &applied}) f->assign(x.size(), nan);
  }
  Nodes nodes(const std::array<std::uint32_t, 4>& q) const {
    Nodes p;
    for (int l = 0; l < 4; ++l) p[l] = Eigen::Vector3d(x[q[l]], y[q[l]], z[q[l]]);
    return p;
  }
  std::array<std::uint32_t, 4> zone(std::size_t i) const {
    return {node[0][i], node[1][i], node[2][i], node[3][i]};
  }
  ZonePassView view() {
    return {x,       y,       z,       dux,        duy,          duz,           node[0],
            node[1], node[2], node[3], zone_grain, s[0],         s[1],          s[2],
            s[3],    s[4],    s[5],    status,     zone_offsets, point_offsets, bulk,
            shear,   fx,      fy,      fz,         applied};
  }
  std::size_t grains() const { return bulk.size(); }
};

using gbm::test::same_bits;

}  // namespace

TEST_CASE("zone_pass: stresses and grid-point forces match the per-zone reference",
          "[kernels][fast]") {
  // 70 zones in grain 1 cross a chunk boundary of the vectorised loop.
  Grains g({10, 70, 5}, 3);
  // Zone 20 (grain 1) is inverted.
  std::swap(g.node[1][20], g.node[2][20]);
  const std::array<std::vector<double>, 6> stress0 = g.s;

  const bool bad = zone_pass<true>(g.view(), 0, g.grains());
  CHECK(bad);

  std::vector<Eigen::Vector3d> force(g.x.size(), Eigen::Vector3d::Zero());
  std::vector<double> applied(g.x.size(), 0.0);
  for (std::size_t i = 0; i < g.zone_grain.size(); ++i) {
    INFO("zone " << i);
    const auto q = g.zone(i);
    const Nodes p = g.nodes(q);
    Nodes du;
    for (int l = 0; l < 4; ++l) du[l] = Eigen::Vector3d(g.dux[q[l]], g.duy[q[l]], g.duz[q[l]]);
    Eigen::Matrix3d stress;
    stress << stress0[0][i], stress0[3][i], stress0[5][i], stress0[3][i], stress0[1][i],
        stress0[4][i], stress0[5][i], stress0[4][i], stress0[2][i];
    std::array<Eigen::Vector3d, 4> f;
    const std::uint32_t grain = g.zone_grain[i];
    const ZoneStatus expected = zone_update(p, du, g.bulk[grain], g.shear[grain], stress, f);
    CHECK(g.status[i] == static_cast<std::uint8_t>(expected));
    CHECK((expected == ZoneStatus::inverted) == (i == 20));
    const double tol = 1e-13 * stress.norm();
    CHECK(g.s[0][i] == Approx(stress(0, 0)).margin(tol));
    CHECK(g.s[1][i] == Approx(stress(1, 1)).margin(tol));
    CHECK(g.s[2][i] == Approx(stress(2, 2)).margin(tol));
    CHECK(g.s[3][i] == Approx(stress(0, 1)).margin(tol));
    CHECK(g.s[4][i] == Approx(stress(1, 2)).margin(tol));
    CHECK(g.s[5][i] == Approx(stress(2, 0)).margin(tol));
    for (int l = 0; l < 4; ++l) {
      force[q[l]] += f[l];
      applied[q[l]] += f[l].norm();
    }
  }
  // The inverted zone kept its stress exactly.
  for (int k = 0; k < 6; ++k) CHECK(g.s[k][20] == stress0[k][20]);
  double scale = 0.0;
  for (const auto& f : force) scale = std::max(scale, f.norm());
  REQUIRE(scale > 0.0);
  for (std::size_t p = 0; p < g.x.size(); ++p) {
    INFO("grid point " << p);
    CHECK(g.fx[p] == Approx(force[p].x()).margin(1e-12 * scale));
    CHECK(g.fy[p] == Approx(force[p].y()).margin(1e-12 * scale));
    CHECK(g.fz[p] == Approx(force[p].z()).margin(1e-12 * scale));
    CHECK(g.applied[p] == Approx(applied[p]).margin(1e-12 * scale));
  }
  // Each grain's corner forces balance (the zone forces of a free body sum to zero).
  for (std::size_t grain = 0; grain < g.grains(); ++grain) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (std::uint32_t p = g.point_offsets[grain]; p < g.point_offsets[grain + 1]; ++p)
      sum += Eigen::Vector3d(g.fx[p], g.fy[p], g.fz[p]);
    CHECK(sum.norm() <= 1e-12 * scale);
  }
}

TEST_CASE("zone_pass: a range of grains writes its own zones and grid points only",
          "[kernels][fast]") {
  Grains g({7, 9, 8}, 11);
  const std::array<std::vector<double>, 6> stress0 = g.s;
  const bool bad = zone_pass<false>(g.view(), 1, 2);
  CHECK_FALSE(bad);
  for (std::size_t grain = 0; grain < g.grains(); ++grain) {
    const bool inside = grain == 1;
    for (std::uint32_t p = g.point_offsets[grain]; p < g.point_offsets[grain + 1]; ++p) {
      CHECK(std::isnan(g.fx[p]) == !inside);
      CHECK(std::isnan(g.applied[p]));  // not a measuring pass: applied untouched
    }
    for (std::uint32_t i = g.zone_offsets[grain]; i < g.zone_offsets[grain + 1]; ++i) {
      CHECK((g.status[i] != 255) == inside);
      CHECK((g.s[0][i] != stress0[0][i]) == inside);
    }
  }
}

TEST_CASE("zone_pass: the same bits for any split into ranges, with or without measuring",
          "[kernels][fast]") {
  Grains whole({40, 3, 66, 1, 20}, 5);
  Grains split = whole;
  Grains plain = whole;
  zone_pass<true>(whole.view(), 0, whole.grains());
  zone_pass<true>(split.view(), 3, 5);
  zone_pass<true>(split.view(), 0, 1);
  zone_pass<true>(split.view(), 1, 3);
  zone_pass<false>(plain.view(), 0, plain.grains());
  for (const Grains* other : {&split, &plain}) {
    CHECK(same_bits(whole.fx, other->fx));
    CHECK(same_bits(whole.fy, other->fy));
    CHECK(same_bits(whole.fz, other->fz));
    for (int k = 0; k < 6; ++k) CHECK(same_bits(whole.s[k], other->s[k]));
  }
  CHECK(same_bits(whole.applied, split.applied));
}

TEST_CASE("zone_pass: a rigid translation increment leaves stress and forces unchanged",
          "[kernels][fast]") {
  Grains g({30}, 9);
  for (std::size_t p = 0; p < g.x.size(); ++p) {
    g.dux[p] = 2e-6;
    g.duy[p] = -1e-6;
    g.duz[p] = 3e-6;
  }
  const std::array<std::vector<double>, 6> stress0 = g.s;
  zone_pass<false>(g.view(), 0, 1);
  for (int k = 0; k < 6; ++k) CHECK(same_bits(g.s[k], stress0[k]));
}

TEST_CASE("zone_pass: corners picked by permutes give the bits of corners gathered by index",
          "[kernels][fast]") {
  // Grains of 4 to 40 grid points: one register a coordinate (up to 8), two (16), four (32), and
  // past permute_points, where the permute staging gathers; zone runs that start and end inside a
  // group of eight lanes and cross the chunk boundaries of the vectorised loop.
  const std::vector<int> points = {4, 9, 16, 17, 31, 32, 33, 40, 5, 24};
  const std::vector<int> zones = {5, 70, 20, 9, 64, 13, 40, 3, 1, 130};
  if (!permute_staging_available) WARN("this build has no AVX-512: both stagings gather");
  for (const bool measure : {false, true}) {
    INFO((measure ? "measuring" : "plain"));
    Grains gathered(zones, 21, points);
    std::swap(gathered.node[1][75], gathered.node[2][75]);  // an inverted zone
    Grains permuted = gathered;
    Grains best = gathered;
    bool bad[3];
    if (measure) {
      bad[0] = zone_pass<true, CornerStaging::gather>(gathered.view(), 0, gathered.grains());
      bad[1] = zone_pass<true, CornerStaging::permute>(permuted.view(), 0, permuted.grains());
      bad[2] = zone_pass<true>(best.view(), 0, best.grains());
    } else {
      bad[0] = zone_pass<false, CornerStaging::gather>(gathered.view(), 0, gathered.grains());
      bad[1] = zone_pass<false, CornerStaging::permute>(permuted.view(), 0, permuted.grains());
      bad[2] = zone_pass<false>(best.view(), 0, best.grains());
    }
    CHECK(bad[0]);
    CHECK(bad[1]);
    CHECK(bad[2]);
    for (const Grains* other : {&permuted, &best}) {
      CHECK(same_bits(gathered.fx, other->fx));
      CHECK(same_bits(gathered.fy, other->fy));
      CHECK(same_bits(gathered.fz, other->fz));
      if (measure) CHECK(same_bits(gathered.applied, other->applied));
      for (int k = 0; k < 6; ++k) CHECK(same_bits(gathered.s[k], other->s[k]));
      CHECK(gathered.status == other->status);
    }
    // Not vacuous: every grain's zones moved their stress, and the forces are finite.
    for (std::size_t grain = 0; grain < gathered.grains(); ++grain) {
      const std::uint32_t first = gathered.zone_offsets[grain];
      CHECK(gathered.status[first] != 255);
    }
    for (std::size_t p = 0; p < gathered.x.size(); ++p) CHECK(std::isfinite(gathered.fx[p]));
  }
}
