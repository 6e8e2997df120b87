#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <utility>
#include <vector>

#include <catch2/catch.hpp>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "kernels/tetrahedron.hpp"

namespace {

using gbm::kernels::nodal_forces;
using gbm::kernels::strain_rotation_increment;
using gbm::kernels::stress_update;
using gbm::kernels::tet_gradients;
using gbm::kernels::tet_volume;
using gbm::kernels::TetGradients;
using gbm::kernels::zone_update;
using gbm::kernels::ZoneStatus;
using Nodes = std::array<Eigen::Vector3d, 4>;

constexpr double bulk = 8.7e9;   // Pa (E = 12 GPa, nu = 0.27)
constexpr double shear = 4.7e9;  // Pa

/// A random, positively oriented tetrahedron of about 1 mm near `centre`, with V > 0.01 l^3.
Nodes random_tet(std::mt19937& rng,
                 const Eigen::Vector3d& centre = Eigen::Vector3d(0.02, -0.01, 0.05)) {
  std::uniform_real_distribution<double> u(-1.0e-3, 1.0e-3);
  for (;;) {
    Nodes p;
    for (auto& q : p) q = centre + Eigen::Vector3d(u(rng), u(rng), u(rng));
    double v = tet_volume(p);
    if (v < 0.0) {
      std::swap(p[2], p[3]);
      v = -v;
    }
    if (v > 0.01 * 8.0e-9) return p;
  }
}

/// A random symmetric matrix with entries in [-scale, scale].
Eigen::Matrix3d random_symmetric(std::mt19937& rng, double scale) {
  std::uniform_real_distribution<double> u(-scale, scale);
  Eigen::Matrix3d a;
  for (int i = 0; i < 3; ++i)
    for (int j = i; j < 3; ++j) a(i, j) = a(j, i) = u(rng);
  return a;
}

/// Isotropic elasticity C : e.
Eigen::Matrix3d elastic_stress(const Eigen::Matrix3d& e, double k, double g) {
  return 2.0 * g * e + (k - 2.0 * g / 3.0) * e.trace() * Eigen::Matrix3d::Identity();
}

/// Area vector S_l n_l of the face opposite node l, oriented away from node l (computed directly).
Eigen::Vector3d face_area_vector(const Nodes& p, int l) {
  std::array<int, 3> f{};
  int k = 0;
  for (int i = 0; i < 4; ++i)
    if (i != l) f[k++] = i;
  Eigen::Vector3d a = 0.5 * (p[f[1]] - p[f[0]]).cross(p[f[2]] - p[f[0]]);
  if (a.dot(p[l] - p[f[0]]) > 0.0) a = -a;
  return a;
}

/// Stress invariants I1, I2, I3.
Eigen::Vector3d invariants(const Eigen::Matrix3d& s) {
  const double i1 = s.trace();
  const double i2 = 0.5 * (i1 * i1 - (s * s).trace());
  return {i1, i2, s.determinant()};
}

/// The six tetrahedra of the Kuhn split of the cube [0, h]^3 (corner c at (c&1, c>>1&1, c>>2&1) h),
/// all sharing the diagonal 0-7 and positively oriented.
std::vector<std::array<int, 4>> kuhn_cube(const std::array<Eigen::Vector3d, 8>& corner) {
  std::vector<std::array<int, 4>> tets;
  const int axes[6][3] = {{1, 2, 4}, {1, 4, 2}, {2, 1, 4}, {2, 4, 1}, {4, 1, 2}, {4, 2, 1}};
  for (const auto& a : axes) {
    std::array<int, 4> t = {0, a[0], a[0] + a[1], 7};
    const Nodes p = {corner[t[0]], corner[t[1]], corner[t[2]], corner[t[3]]};
    if (tet_volume(p) < 0.0) std::swap(t[1], t[2]);
    tets.push_back(t);
  }
  return tets;
}

std::array<Eigen::Vector3d, 8> cube_corners(double h) {
  std::array<Eigen::Vector3d, 8> c;
  for (int i = 0; i < 8; ++i) c[i] = h * Eigen::Vector3d(i & 1, (i >> 1) & 1, (i >> 2) & 1);
  return c;
}

}  // namespace

TEST_CASE("tetrahedron: gradients sum to zero and reproduce linear fields", "[kernels][fast]") {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 50; ++trial) {
    const Nodes p = random_tet(rng);
    TetGradients t;
    const bool t_valid = tet_gradients(p, t);
    REQUIRE(t_valid);
    CHECK(t.volume == Approx(tet_volume(p)).epsilon(1e-14));
    const double g_scale = t.g.norm();

    // Partition of unity: the gradients sum to zero.
    CHECK(t.g.colwise().sum().norm() <= 1e-13 * g_scale);

    // g_l = -n_l S_l / (3 V) with the outward face normal; g_l . (p_m - p_k) = delta_lm - delta_lk.
    for (int l = 0; l < 4; ++l) {
      const Eigen::Vector3d expected = -face_area_vector(p, l) / (3.0 * t.volume);
      CHECK((t.g.row(l).transpose() - expected).norm() <= 1e-12 * expected.norm());
      for (int m = 0; m < 4; ++m)
        CHECK(t.g.row(l).dot(p[m] - p[0]) ==
              Approx((l == m ? 1.0 : 0.0) - (l == 0 ? 1.0 : 0.0)).margin(1e-11));
    }

    // A linear field u = A p + b gives exactly sum_l u_l g_l^T = A.
    Eigen::Matrix3d a;
    for (int i = 0; i < 9; ++i) a(i) = u(rng);
    const Eigen::Vector3d b(u(rng), u(rng), u(rng));
    Eigen::Matrix3d gradient = Eigen::Matrix3d::Zero();
    for (int l = 0; l < 4; ++l) gradient += (a * p[l] + b) * t.g.row(l);
    CHECK((gradient - a).norm() <= 1e-10 * a.norm());
  }

  // The unit corner tetrahedron: N0 = 1 - x - y - z.
  const Nodes unit = {Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(),
                      Eigen::Vector3d::UnitZ()};
  TetGradients t;
  const bool t_valid = tet_gradients(unit, t);
  REQUIRE(t_valid);
  CHECK(t.volume == Approx(1.0 / 6.0));
  CHECK((t.g.row(0) - Eigen::RowVector3d(-1, -1, -1)).norm() < 1e-15);
  CHECK((t.g.bottomRows<3>() - Eigen::Matrix3d::Identity()).norm() < 1e-15);
}

TEST_CASE("tetrahedron: inverted and degenerate zones are rejected", "[kernels][fast]") {
  std::mt19937 rng(12);
  const Nodes p = random_tet(rng);
  TetGradients t;
  const bool t_valid = tet_gradients(p, t);
  REQUIRE(t_valid);
  const double volume = t.volume;

  Nodes inverted = p;
  std::swap(inverted[1], inverted[2]);
  CHECK_FALSE(tet_gradients(inverted, t));
  CHECK(t.volume == Approx(-volume).epsilon(1e-12));
  CHECK(t.g.isZero(0.0));

  // Exactly flat: node 3 in the plane of nodes 0..2.
  Nodes flat = p;
  flat[3] = p[0] + 0.3 * (p[1] - p[0]) + 0.4 * (p[2] - p[0]);
  CHECK_FALSE(tet_gradients(flat, t));
  CHECK(t.volume <= 0.0);

  // Flat to round-off: positive but far below degenerate_volume_ratio.
  const Nodes sliver = {Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(),
                        Eigen::Vector3d(0.3, 0.3, 1e-15)};
  CHECK(tet_volume(sliver) > 0.0);
  CHECK_FALSE(tet_gradients(sliver, t));
  CHECK(t.volume == 0.0);

  // Thin but valid.
  const Nodes thin = {Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(),
                      Eigen::Vector3d(0.3, 0.3, 1e-6)};
  CHECK(tet_gradients(thin, t));

  // Not a number.
  Nodes broken = p;
  broken[2].x() = std::numeric_limits<double>::quiet_NaN();
  CHECK_FALSE(tet_gradients(broken, t));

  // zone_update leaves the stress alone and gives zero forces.
  Eigen::Matrix3d stress = Eigen::Matrix3d::Identity() * 1e6;
  std::array<Eigen::Vector3d, 4> f;
  for (auto& fl : f) fl.setOnes();
  const Nodes du = {Eigen::Vector3d(1e-6, 0, 0), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(),
                    Eigen::Vector3d::Zero()};
  CHECK(zone_update(inverted, du, bulk, shear, stress, f) == ZoneStatus::inverted);
  CHECK(stress == Eigen::Matrix3d::Identity() * 1e6);
  for (const auto& fl : f) CHECK(fl.isZero(0.0));
}

TEST_CASE("tetrahedron: patch test, uniform strain gives C : strain", "[kernels][fast]") {
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 50; ++trial) {
    const Nodes p = random_tet(rng);
    TetGradients t;
    const bool t_valid = tet_gradients(p, t);
    REQUIRE(t_valid);
    const Eigen::Matrix3d e = random_symmetric(rng, 1e-4);
    const Eigen::Vector3d translation(u(rng) * 1e-5, u(rng) * 1e-5, u(rng) * 1e-5);
    Nodes du;
    for (int l = 0; l < 4; ++l) du[l] = e * p[l] + translation;

    Eigen::Matrix3d strain;
    Eigen::Matrix3d spin;
    strain_rotation_increment(t, du, strain, spin);
    CHECK((strain - e).norm() <= 1e-10 * e.norm());
    CHECK(spin.norm() <= 1e-10 * e.norm());

    Eigen::Matrix3d stress = Eigen::Matrix3d::Zero();
    stress_update(stress, e, Eigen::Matrix3d::Zero(), bulk, shear);
    const Eigen::Matrix3d expected = elastic_stress(e, bulk, shear);
    CHECK((stress - expected).norm() <= 1e-12 * expected.norm());

    // zone_update on the strained zone (positions after the increment) gives the same stress up to
    // the finite-increment term of mid-step gradients, L = e (I + e / 2)^-1 = e + O(|e|^2); a rigid
    // translation afterwards changes nothing.
    Nodes moved;
    for (int l = 0; l < 4; ++l) moved[l] = p[l] + du[l];
    Eigen::Matrix3d zone_stress = Eigen::Matrix3d::Zero();
    std::array<Eigen::Vector3d, 4> f;
    REQUIRE(zone_update(moved, du, bulk, shear, zone_stress, f) == ZoneStatus::ok);
    CHECK((zone_stress - expected).norm() <= 2.0 * e.norm() * expected.norm());
    const Eigen::Matrix3d before = zone_stress;
    const Nodes shift = {translation, translation, translation, translation};
    for (int l = 0; l < 4; ++l) moved[l] += translation;
    REQUIRE(zone_update(moved, shift, bulk, shear, zone_stress, f) == ZoneStatus::ok);
    CHECK((zone_stress - before).norm() <= 1e-12 * before.norm());

    // A pure infinitesimal rotation field gives spin and no strain.
    Eigen::Matrix3d w = Eigen::Matrix3d::Zero();
    w(0, 1) = 1e-4 * u(rng);
    w(0, 2) = 1e-4 * u(rng);
    w(1, 2) = 1e-4 * u(rng);
    w -= w.transpose().eval();
    for (int l = 0; l < 4; ++l) du[l] = w * p[l];
    strain_rotation_increment(t, du, strain, spin);
    CHECK(strain.norm() <= 1e-10 * w.norm());
    CHECK((spin - w).norm() <= 1e-10 * w.norm());
  }
}

TEST_CASE("tetrahedron: nodal forces balance, face forces, virtual work", "[kernels][fast]") {
  std::mt19937 rng(14);
  for (int trial = 0; trial < 50; ++trial) {
    const Nodes p = random_tet(rng);
    TetGradients t;
    const bool t_valid = tet_gradients(p, t);
    REQUIRE(t_valid);
    const Eigen::Matrix3d stress = random_symmetric(rng, 1e7);
    std::array<Eigen::Vector3d, 4> f;
    nodal_forces(t, stress, f);

    double force_scale = 0.0;
    for (const auto& fl : f) force_scale = std::max(force_scale, fl.norm());
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    Eigen::Vector3d moment = Eigen::Vector3d::Zero();
    for (int l = 0; l < 4; ++l) {
      sum += f[l];
      moment += p[l].cross(f[l]);
      // f_l = stress n_l S_l / 3: a third of the force on the opposite face.
      const Eigen::Vector3d face_force = stress * face_area_vector(p, l);
      CHECK((3.0 * f[l] - face_force).norm() <= 1e-12 * force_scale);
    }
    CHECK(sum.norm() <= 1e-13 * force_scale);
    CHECK(moment.norm() <= 1e-13 * force_scale * p[0].norm());

    // Virtual work: sum_l f_l . du_l = -V stress : strain, for any increment.
    Nodes du;
    std::uniform_real_distribution<double> u(-1e-6, 1e-6);
    for (auto& d : du) d = Eigen::Vector3d(u(rng), u(rng), u(rng));
    Eigen::Matrix3d strain;
    Eigen::Matrix3d spin;
    strain_rotation_increment(t, du, strain, spin);
    double work = 0.0;
    for (int l = 0; l < 4; ++l) work += f[l].dot(du[l]);
    const double expected = -t.volume * (stress.array() * strain.array()).sum();
    CHECK(work == Approx(expected).epsilon(1e-10));
  }
}

TEST_CASE("tetrahedron: uniaxial stress, the force on a face is stress times area",
          "[kernels][fast]") {
  // Corner tetrahedron with legs a, b, c along x, y, z and uniaxial sigma_xx = s (tension).
  const double a = 2e-3, b = 1e-3, c = 1.5e-3, s = 5e6;
  const Nodes p = {Eigen::Vector3d::Zero(), Eigen::Vector3d(a, 0, 0), Eigen::Vector3d(0, b, 0),
                   Eigen::Vector3d(0, 0, c)};
  TetGradients t;
  const bool t_valid = tet_gradients(p, t);
  REQUIRE(t_valid);
  Eigen::Matrix3d stress = Eigen::Matrix3d::Zero();
  stress(0, 0) = s;
  std::array<Eigen::Vector3d, 4> f;
  nodal_forces(t, stress, f);
  const double end_area = 0.5 * b * c;  // face x = 0, opposite node 1
  // Node 1 (the tip) is pulled back towards the end face: 3 f_1 = -s A e_x.
  CHECK(3.0 * f[1].x() == Approx(-s * end_area).epsilon(1e-14));
  // The sloping face (opposite node 0) has a projected area A on the x plane: 3 f_0 = s A e_x.
  CHECK(3.0 * f[0].x() == Approx(s * end_area).epsilon(1e-14));
  // Faces y = 0 and z = 0 carry no x traction.
  CHECK(f[2].norm() < 1e-12 * s * end_area);
  CHECK(f[3].norm() < 1e-12 * s * end_area);
  for (const auto& fl : f) CHECK(std::abs(fl.y()) + std::abs(fl.z()) < 1e-12 * s * end_area);

  // A cube of six zones, assembled: the zones pull the nodes of the face x = h back with -s h^2 and
  // those of x = 0 with +s h^2, and the same for any stress tensor (-sigma N A on face N).
  const double h = 1e-3;
  const auto corner = cube_corners(h);
  std::mt19937 rng(15);
  for (int trial = 0; trial < 4; ++trial) {
    Eigen::Matrix3d cube_stress = Eigen::Matrix3d::Zero();
    if (trial == 0)
      cube_stress(0, 0) = s;
    else
      cube_stress = random_symmetric(rng, 1e7);
    std::array<Eigen::Vector3d, 8> nodal;
    for (auto& n : nodal) n.setZero();
    for (const auto& tet : kuhn_cube(corner)) {
      const Nodes q = {corner[tet[0]], corner[tet[1]], corner[tet[2]], corner[tet[3]]};
      TetGradients tg;
      const bool tg_valid = tet_gradients(q, tg);
      REQUIRE(tg_valid);
      std::array<Eigen::Vector3d, 4> fz;
      nodal_forces(tg, cube_stress, fz);
      for (int k = 0; k < 4; ++k) nodal[tet[k]] += fz[k];
    }
    for (int axis = 0; axis < 3; ++axis) {
      Eigen::Vector3d far = Eigen::Vector3d::Zero();
      Eigen::Vector3d near = Eigen::Vector3d::Zero();
      for (int i = 0; i < 8; ++i) ((i >> axis) & 1 ? far : near) += nodal[i];
      const Eigen::Vector3d traction_force = cube_stress.col(axis) * h * h;
      CHECK((far + traction_force).norm() <= 1e-12 * cube_stress.norm() * h * h);
      CHECK((near - traction_force).norm() <= 1e-12 * cube_stress.norm() * h * h);
    }
  }
}

TEST_CASE("tetrahedron: Jaumann update keeps a rotating stress objective", "[kernels][fast]") {
  std::mt19937 rng(16);
  const Nodes start = random_tet(rng, Eigen::Vector3d::Zero());
  Eigen::Matrix3d stress0;
  stress0 << -20, 3, -2, 3, -10, 4, -2, 4, -5;
  stress0 *= 1e6;
  const Eigen::Vector3d axis = Eigen::Vector3d(1, 2, 3).normalized();
  const int steps = 1000;
  const double total_angle = 0.5;
  const Eigen::Matrix3d step_rotation =
      Eigen::AngleAxisd(total_angle / steps, axis).toRotationMatrix();
  const Eigen::Matrix3d total_rotation = Eigen::AngleAxisd(total_angle, axis).toRotationMatrix();
  const Eigen::Matrix3d expected = total_rotation * stress0 * total_rotation.transpose();
  const Eigen::Vector3d invariants0 = invariants(stress0);

  SECTION("gradients at the mid-step configuration: no strain, rotation alone") {
    Nodes p = start;
    Eigen::Matrix3d stress = stress0;
    double largest_strain = 0.0;
    for (int step = 0; step < steps; ++step) {
      Nodes next;
      Nodes mid;
      Nodes du;
      for (int l = 0; l < 4; ++l) {
        next[l] = step_rotation * p[l];
        du[l] = next[l] - p[l];
        mid[l] = 0.5 * (next[l] + p[l]);
      }
      TetGradients t;
      const bool t_valid = tet_gradients(mid, t);
      REQUIRE(t_valid);
      Eigen::Matrix3d strain;
      Eigen::Matrix3d spin;
      strain_rotation_increment(t, du, strain, spin);
      largest_strain = std::max(largest_strain, strain.norm());
      stress_update(stress, strain, spin, bulk, shear);
      p = next;
    }
    CHECK(largest_strain < 1e-13);
    const Eigen::Vector3d inv = invariants(stress);
    for (int i = 0; i < 3; ++i) CHECK(inv[i] == Approx(invariants0[i]).epsilon(1e-3));
    CHECK((stress - expected).norm() <= 1e-3 * stress0.norm());
    CHECK((stress - stress0).norm() > 0.1 * stress0.norm());  // it did rotate
  }

  SECTION("zone_update, given the positions after each increment") {
    Nodes p = start;
    Eigen::Matrix3d stress = stress0;
    std::array<Eigen::Vector3d, 4> f;
    for (int step = 0; step < steps; ++step) {
      Nodes du;
      for (int l = 0; l < 4; ++l) {
        const Eigen::Vector3d next = step_rotation * p[l];
        du[l] = next - p[l];
        p[l] = next;
      }
      REQUIRE(zone_update(p, du, bulk, shear, stress, f) == ZoneStatus::ok);
    }
    const Eigen::Vector3d inv = invariants(stress);
    for (int i = 0; i < 3; ++i) CHECK(inv[i] == Approx(invariants0[i]).epsilon(1e-3));
    CHECK((stress - expected).norm() <= 1e-3 * stress0.norm());
    // The forces of the rotated zone are the rotated forces of the original one.
    TetGradients t0;
    const bool t0_valid = tet_gradients(start, t0);
    REQUIRE(t0_valid);
    std::array<Eigen::Vector3d, 4> f0;
    nodal_forces(t0, stress0, f0);
    double force_scale = 0.0;
    for (const auto& fl : f0) force_scale = std::max(force_scale, fl.norm());
    for (int l = 0; l < 4; ++l) CHECK((f[l] - total_rotation * f0[l]).norm() <= 2e-3 * force_scale);
  }
}
