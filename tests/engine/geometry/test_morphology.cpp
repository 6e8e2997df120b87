#include <array>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <vector>

#include <catch2/catch.hpp>

#include "engine/geometry/tessellation.hpp"

using gbm::geometry::Boundary;
using gbm::geometry::DomainKind;
using gbm::geometry::GrainGeometry;
using gbm::geometry::MorphologySpec;
using gbm::geometry::MorphologyStats;
using gbm::geometry::SeedMethod;
using gbm::geometry::SpecimenSpec;
using gbm::geometry::Tessellation;

namespace {

/// Standard normal CDF.
double normal_cdf(double x) {
  return 0.5 * std::erfc(-x / std::numbers::sqrt2);
}

/// Standard normal quantile by bisection: slow but exact to rounding, and independent of the code
/// under test.
double normal_quantile(double p) {
  double lo = -40.0;
  double hi = 40.0;
  for (int k = 0; k < 200; ++k) {
    const double mid = 0.5 * (lo + hi);
    (normal_cdf(mid) < p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

/// Quantile of the log-normal variable with arithmetic mean m and standard deviation s (Neper's
/// parameters): sigma^2 = ln(1 + s^2 / m^2), mu = ln m - sigma^2 / 2.
double lognormal_quantile(double p, double m, double s) {
  const double sigma2 = std::log1p(s * s / (m * m));
  return std::exp(std::log(m) - 0.5 * sigma2 + std::sqrt(sigma2) * normal_quantile(p));
}

/// The deterministic "sample" of n evenly spaced quantiles (i + 1/2) / n of the log-normal target.
std::vector<double> quantile_sample(std::size_t n, double m, double s) {
  std::vector<double> x(n);
  for (std::size_t i = 0; i < n; ++i) {
    x[i] = lognormal_quantile((static_cast<double>(i) + 0.5) / static_cast<double>(n), m, s);
  }
  return x;
}

/// Grains with the given equivalent diameters (m) and sphericities.
GrainGeometry grains(const std::vector<double>& diameq, const std::vector<double>& sphericity) {
  GrainGeometry g;
  g.diameq = diameq;
  g.sphericity = sphericity;
  for (double d : diameq) {
    g.volume.push_back(std::numbers::pi * d * d * d / 6.0);
    g.surface.push_back(std::numbers::pi * d * d);
    g.centroid.emplace_back(0.0, 0.0, 0.0);
  }
  for (std::size_t i = 0; i < diameq.size(); ++i) g.surface[i] /= sphericity[i];
  return g;
}

double sample_mean(const std::vector<double>& x) {
  double s = 0.0;
  for (double v : x) s += v;
  return s / static_cast<double>(x.size());
}

double sample_sd(const std::vector<double>& x) {
  const double m = sample_mean(x);
  double s = 0.0;
  for (double v : x) s += (v - m) * (v - m);
  return std::sqrt(s / static_cast<double>(x.size() - 1));
}

/// A tessellation of the given grains, each a list of face loops CCW seen from outside it; a loop
/// listed by two grains (reversed in the second) must be given once, with both grains.
struct FaceInput {
  std::vector<std::uint32_t> loop;
  std::int32_t front;
  std::int32_t back;
};

Tessellation make_tessellation(std::vector<Eigen::Vector3d> vertices,
                               const std::vector<FaceInput>& faces, std::size_t grain_count) {
  Tessellation t;
  t.vertices = std::move(vertices);
  t.face_offsets.push_back(0);
  std::vector<std::vector<std::uint32_t>> of(grain_count);
  for (std::size_t f = 0; f < faces.size(); ++f) {
    t.face_vertices.insert(t.face_vertices.end(), faces[f].loop.begin(), faces[f].loop.end());
    t.face_offsets.push_back(static_cast<std::uint32_t>(t.face_vertices.size()));
    t.face_front.push_back(faces[f].front);
    t.face_back.push_back(faces[f].back);
    t.face_boundary.push_back(faces[f].back >= 0 ? Boundary::interior : Boundary::lateral);
    of[static_cast<std::size_t>(faces[f].front)].push_back(static_cast<std::uint32_t>(f));
    if (faces[f].back >= 0)
      of[static_cast<std::size_t>(faces[f].back)].push_back(static_cast<std::uint32_t>(f));
  }
  t.grain_face_offsets.push_back(0);
  for (const auto& list : of) {
    t.grain_faces.insert(t.grain_faces.end(), list.begin(), list.end());
    t.grain_face_offsets.push_back(static_cast<std::uint32_t>(t.grain_faces.size()));
  }
  for (std::size_t g = 0; g < grain_count; ++g) {
    // Any point works as the reference of the signed tetrahedra; use a vertex of the grain.
    t.seeds.push_back(t.vertices[t.face(t.grain(g)[0])[0]]);
    t.weights.push_back(0.0);
  }
  return t;
}

/// The faces of the box with corners id(i, j, k), i, j, k in {0, 1}, CCW seen from outside.
std::array<std::vector<std::uint32_t>, 6> box_loops(const std::array<std::uint32_t, 8>& id) {
  return {{{id[0], id[4], id[6], id[2]},
           {id[1], id[3], id[7], id[5]},
           {id[0], id[1], id[5], id[4]},
           {id[2], id[6], id[7], id[3]},
           {id[0], id[2], id[3], id[1]},
           {id[4], id[5], id[7], id[6]}}};
}

/// Sphericity of a cube: the area of the sphere of equal volume, pi^(1/3) 6^(2/3), over 6.
const double cube_sphericity = std::cbrt(std::numbers::pi) * std::cbrt(36.0) / 6.0;

}  // namespace

TEST_CASE("a quantile sample of the target has a KS distance of 1/(2n)", "[geometry][fast]") {
  const std::size_t n = 1000;
  MorphologySpec target;  // diameq sd 0.35 relative; roundness 0.145 +- 0.03
  const double d = 2.5e-3;
  std::vector<double> diameq = quantile_sample(n, 1.0, target.diameq_sd);
  for (auto& x : diameq) x *= d;
  const std::vector<double> roundness =
      quantile_sample(n, target.roundness_mean, target.roundness_sd);
  std::vector<double> sphericity;
  for (double r : roundness) sphericity.push_back(1.0 - r);
  const MorphologyStats s = morphology_stats(grains(diameq, sphericity), target);
  INFO("ks_diameq " << s.ks_diameq << ", ks_roundness " << s.ks_roundness << ", diameq_mean "
                    << s.diameq_mean << ", diameq_sd " << s.diameq_sd << ", sphericity "
                    << s.sphericity_mean << " +- " << s.sphericity_sd);
  // The empirical CDF of the quantiles (i + 1/2)/n is 1/(2n) from the CDF at every sample point;
  // diameters are compared relative to their sample mean, which is slightly below 1 (the quantile
  // sample misses the tail beyond 1 - 1/(2n)), and that shift adds well under 1e-3.
  CHECK(s.ks_roundness == Approx(0.5 / n).epsilon(1e-6));
  CHECK(s.ks_diameq >= 0.5 / n * (1.0 - 1e-9));
  CHECK(s.ks_diameq < 1.0 / n + 1e-3);
  // Moments: the sample's own moments exactly, and the targets to the truncation of the tails
  // (measured: mean 0.99991 d, sd 0.3495 relative, sphericity 0.855004 +- 0.029983).
  CHECK(s.diameq_mean == Approx(sample_mean(diameq)).epsilon(1e-12));
  CHECK(s.diameq_mean == Approx(d).epsilon(2e-4));
  CHECK(s.diameq_sd == Approx(sample_sd(diameq) / sample_mean(diameq)).epsilon(1e-12));
  CHECK(s.diameq_sd == Approx(target.diameq_sd).epsilon(5e-3));
  CHECK(s.sphericity_mean == Approx(sample_mean(sphericity)).epsilon(1e-12));
  CHECK(s.sphericity_mean == Approx(1.0 - target.roundness_mean).epsilon(1e-4));
  CHECK(s.sphericity_sd == Approx(sample_sd(sphericity)).epsilon(1e-12));
  CHECK(s.sphericity_sd == Approx(target.roundness_sd).epsilon(3e-3));
}

TEST_CASE("a sample of equal grains is far from the log-normal target", "[geometry][fast]") {
  const std::size_t n = 500;
  MorphologySpec target;
  const MorphologyStats s =
      morphology_stats(grains(std::vector<double>(n, 3e-3), std::vector<double>(n, 0.855)), target);
  // All relative diameters are 1: the KS distance is max(F(1), 1 - F(1)) with F the target CDF.
  // For the log-normal of mean 1, F(1) = Phi(sigma / 2) with sigma^2 = ln(1 + sd^2): 0.5675 for sd
  // 0.35, near one half because the target's median is close to its mean.
  const double sigma = std::sqrt(std::log1p(target.diameq_sd * target.diameq_sd));
  CHECK(s.ks_diameq == Approx(normal_cdf(0.5 * sigma)).epsilon(1e-12));
  CHECK(s.ks_diameq > 0.5);
  CHECK(s.ks_diameq < 0.6);
  // The same for roundness, all at the target mean 0.145.
  const double ratio = target.roundness_sd / target.roundness_mean;
  CHECK(s.ks_roundness ==
        Approx(normal_cdf(0.5 * std::sqrt(std::log1p(ratio * ratio)))).epsilon(1e-12));
  // Zero spread, up to the rounding of a sum of 500 terms.
  CHECK(s.diameq_mean == Approx(3e-3).epsilon(1e-12));
  CHECK(s.diameq_sd < 1e-12);
  CHECK(s.sphericity_mean == Approx(0.855).epsilon(1e-12));
  CHECK(s.sphericity_sd < 1e-12);
}

TEST_CASE("diameq_sd is relative to the mean and the statistics are scale-free",
          "[geometry][fast]") {
  MorphologySpec target;
  // Diameters 1, 2, 3 mm: mean 2 mm, sample standard deviation 1 mm, so 0.5 relative.
  const MorphologyStats s = morphology_stats(grains({1e-3, 2e-3, 3e-3}, {0.8, 0.85, 0.9}), target);
  CHECK(s.diameq_mean == Approx(2e-3).epsilon(1e-14));
  CHECK(s.diameq_sd == Approx(0.5).epsilon(1e-14));
  CHECK(s.sphericity_mean == Approx(0.85).epsilon(1e-14));
  CHECK(s.sphericity_sd == Approx(0.05).epsilon(1e-12));
  // Scaling every grain by 1000 changes the mean only.
  const MorphologyStats big = morphology_stats(grains({1.0, 2.0, 3.0}, {0.8, 0.85, 0.9}), target);
  CHECK(big.diameq_mean == Approx(2.0).epsilon(1e-14));
  CHECK(big.diameq_sd == Approx(s.diameq_sd).epsilon(1e-14));
  CHECK(big.ks_diameq == Approx(s.ks_diameq).epsilon(1e-12));
  CHECK(big.ks_roundness == Approx(s.ks_roundness).epsilon(1e-12));
  // A wider target moves the KS distance of the same sample.
  MorphologySpec wide = target;
  wide.diameq_sd = 1.0;
  CHECK(morphology_stats(grains({1e-3, 2e-3, 3e-3}, {0.8, 0.85, 0.9}), wide).ks_diameq !=
        Approx(s.ks_diameq));
}

TEST_CASE("measure_grains of hand-built cubes and a tetrahedron is exact", "[geometry][fast]") {
  // Two unit cubes stacked in z, sharing the face z = 1 (front: the lower cube).
  std::vector<Eigen::Vector3d> v;
  for (int k = 0; k < 3; ++k) {
    for (int j = 0; j < 2; ++j) {
      for (int i = 0; i < 2; ++i) v.emplace_back(i, j, k);
    }
  }
  auto cube = [](std::uint32_t base) {
    std::array<std::uint32_t, 8> id;
    for (std::uint32_t k = 0; k < 8; ++k) id[k] = base + k;
    return box_loops(id);
  };
  const auto lower = cube(0);
  const auto upper = cube(4);
  std::vector<FaceInput> faces;
  for (int f = 0; f < 6; ++f) {
    faces.push_back({lower[f], 0, f == 5 ? 1 : -1});
  }
  for (int f = 0; f < 6; ++f) {
    if (f != 4) faces.push_back({upper[f], 1, -1});  // its -z face is the lower cube's +z face
  }
  const Tessellation t = make_tessellation(v, faces, 2);
  REQUIRE(check_tessellation(t).empty());
  const GrainGeometry g = measure_grains(t);
  for (std::size_t i = 0; i < 2; ++i) {
    CHECK(g.volume[i] == Approx(1.0).epsilon(1e-14));
    CHECK(g.surface[i] == Approx(6.0).epsilon(1e-14));
    CHECK(g.diameq[i] == Approx(std::cbrt(6.0 / std::numbers::pi)).epsilon(1e-14));
    // (pi^(1/3) 6^(2/3)) / 6 = 0.806
    CHECK(std::abs(g.sphericity[i] - cube_sphericity) <= 1e-12);
  }
  CHECK(cube_sphericity == Approx(0.806).margin(5e-4));
  CHECK((g.centroid[0] - Eigen::Vector3d(0.5, 0.5, 0.5)).norm() <= 1e-14);
  CHECK((g.centroid[1] - Eigen::Vector3d(0.5, 0.5, 1.5)).norm() <= 1e-14);

  // The corner tetrahedron with legs 1: volume 1/6, surface 3/2 + sqrt(3)/2; its sphericity is
  // pi^(1/3) (6 V)^(2/3) / A = pi^(1/3) / A.
  const Tessellation tet = make_tessellation(
      {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}},
      {{{0, 2, 1}, 0, -1}, {{0, 1, 3}, 0, -1}, {{0, 3, 2}, 0, -1}, {{1, 2, 3}, 0, -1}}, 1);
  REQUIRE(check_tessellation(tet).empty());
  const GrainGeometry h = measure_grains(tet);
  const double area = 1.5 + 0.5 * std::sqrt(3.0);
  CHECK(h.volume[0] == Approx(1.0 / 6.0).epsilon(1e-14));
  CHECK(h.surface[0] == Approx(area).epsilon(1e-14));
  CHECK(std::abs(h.sphericity[0] - std::cbrt(std::numbers::pi) / area) <= 1e-12);
  CHECK((h.centroid[0] - Eigen::Vector3d::Constant(0.25)).norm() <= 1e-14);
}

TEST_CASE("a one-grain box from tessellate() is a cube of sphericity 0.806", "[geometry][fast]") {
  for (const auto method : {SeedMethod::poisson, SeedMethod::laguerre}) {
    SpecimenSpec spec;
    spec.domain.kind = DomainKind::box;
    spec.domain.box_size = Eigen::Vector3d::Constant(4e-3);
    spec.grains.count = 1;
    spec.grains.method = method;
    spec.grains.morphology.iterations = 2;
    const Tessellation t = tessellate(spec);
    REQUIRE(t.grain_count() == 1);
    CHECK(t.face_count() == 6);
    const GrainGeometry g = measure_grains(t);
    CHECK(g.volume[0] == Approx(64e-9).epsilon(1e-13));
    CHECK(g.surface[0] == Approx(6.0 * 16e-6).epsilon(1e-13));
    CHECK(std::abs(g.sphericity[0] - cube_sphericity) <= 1e-12);
    CHECK((g.centroid[0] - Eigen::Vector3d(0.0, 0.0, 2e-3)).norm() <= 1e-12 * 4e-3);
  }
}
