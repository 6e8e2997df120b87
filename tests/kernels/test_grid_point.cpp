#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <random>
#include <utility>
#include <vector>

#include <catch2/catch.hpp>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>

#include "kernels/grid_point.hpp"
#include "kernels/tetrahedron.hpp"
#include "kernels/zone_pass.hpp"

namespace {

using gbm::kernels::critical_time_step;
using gbm::kernels::damped_force;
using gbm::kernels::integrate_component;
using gbm::kernels::mass_scaling_factor;
using gbm::kernels::nodal_forces;
using gbm::kernels::stable_mass;
using gbm::kernels::strain_rotation_increment;
using gbm::kernels::stress_update;
using gbm::kernels::tet_gradients;
using gbm::kernels::tet_volume;
using gbm::kernels::TetGradients;
using gbm::kernels::zone_critical_time_step;
using gbm::kernels::zone_mass_contribution;
using gbm::kernels::zone_pass;
using gbm::kernels::zone_stiffness_contribution;
using gbm::kernels::ZonePassView;
using Nodes = std::array<Eigen::Vector3d, 4>;

constexpr double bulk = 8.7e9;   // Pa
constexpr double shear = 4.7e9;  // Pa
constexpr double density = 2188.0;

/// A small mesh: points and positively oriented tetrahedra.
struct Mesh {
  std::vector<Eigen::Vector3d> points;
  std::vector<std::array<std::uint32_t, 4>> zones;
};

/// n x n x n cubes of side h, each split into the six Kuhn tetrahedra (shared diagonal).
Mesh cube_mesh(int n, double h) {
  Mesh mesh;
  const int m = n + 1;
  for (int k = 0; k < m; ++k)
    for (int j = 0; j < m; ++j)
      for (int i = 0; i < m; ++i) mesh.points.emplace_back(i * h, j * h, k * h);
  const int axes[6][3] = {{1, 2, 4}, {1, 4, 2}, {2, 1, 4}, {2, 4, 1}, {4, 1, 2}, {4, 2, 1}};
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        auto id = [&](int corner) {
          return static_cast<std::uint32_t>((i + (corner & 1)) + m * (j + ((corner >> 1) & 1)) +
                                            m * m * (k + ((corner >> 2) & 1)));
        };
        for (const auto& a : axes) {
          std::array<std::uint32_t, 4> t = {id(0), id(a[0]), id(a[0] + a[1]), id(7)};
          const Nodes p = {mesh.points[t[0]], mesh.points[t[1]], mesh.points[t[2]],
                           mesh.points[t[3]]};
          if (tet_volume(p) < 0.0) std::swap(t[1], t[2]);
          mesh.zones.push_back(t);
        }
      }
  return mesh;
}

Nodes zone_nodes(const Mesh& mesh, std::size_t zone) {
  const auto& t = mesh.zones[zone];
  return {mesh.points[t[0]], mesh.points[t[1]], mesh.points[t[2]], mesh.points[t[3]]};
}

/// Stiffness matrix K = -d f / d u of a mesh, built column by column from the kernels.
Eigen::MatrixXd assembled_stiffness(const Mesh& mesh) {
  const auto n = static_cast<Eigen::Index>(3 * mesh.points.size());
  Eigen::MatrixXd k = Eigen::MatrixXd::Zero(n, n);
  for (std::size_t zone = 0; zone < mesh.zones.size(); ++zone) {
    TetGradients t;
    const bool t_valid = tet_gradients(zone_nodes(mesh, zone), t);
    REQUIRE(t_valid);
    for (int b = 0; b < 4; ++b)
      for (int j = 0; j < 3; ++j) {
        Nodes du;
        for (auto& d : du) d.setZero();
        du[b][j] = 1.0;
        Eigen::Matrix3d strain;
        Eigen::Matrix3d spin;
        strain_rotation_increment(t, du, strain, spin);
        Eigen::Matrix3d stress = Eigen::Matrix3d::Zero();
        stress_update(stress, strain, spin, bulk, shear);
        std::array<Eigen::Vector3d, 4> f;
        nodal_forces(t, stress, f);
        for (int a = 0; a < 4; ++a)
          for (int i = 0; i < 3; ++i)
            k(3 * mesh.zones[zone][a] + i, 3 * mesh.zones[zone][b] + j) -= f[a][i];
      }
  }
  return k;
}

/// Nodal stiffness sums of a mesh (zone contributions only).
std::vector<double> nodal_stiffness(const Mesh& mesh) {
  std::vector<double> k(mesh.points.size(), 0.0);
  for (std::size_t zone = 0; zone < mesh.zones.size(); ++zone) {
    TetGradients t;
    const bool t_valid = tet_gradients(zone_nodes(mesh, zone), t);
    REQUIRE(t_valid);
    const auto kz = zone_stiffness_contribution(t, bulk, shear);
    for (int l = 0; l < 4; ++l) k[mesh.zones[zone][l]] += kz[l];
  }
  return k;
}

/// Largest eigenvalue of M^-1 K for a diagonal (lumped) mass, 3 equal entries per node.
double largest_frequency2(const Eigen::MatrixXd& k, const std::vector<double>& mass) {
  Eigen::VectorXd scale(k.rows());
  for (Eigen::Index i = 0; i < k.rows(); ++i) scale[i] = 1.0 / std::sqrt(mass[i / 3]);
  const Eigen::MatrixXd s = scale.asDiagonal() * k * scale.asDiagonal();
  return Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(s, Eigen::EigenvaluesOnly)
      .eigenvalues()
      .maxCoeff();
}

/// Single spring-mass x'' = -k x / m from x0 at rest; returns max |x| over `steps` steps (stops
/// early once |x| exceeds `stop`).
double spring_amplitude(double k, double m, double dt, double alpha, int steps, double stop) {
  double x = 1.0e-3;
  double v = 0.0;
  double largest = std::abs(x);
  for (int step = 0; step < steps && largest < stop; ++step) {
    integrate_component(x, v, -k * x, 1.0 / m, dt, alpha);
    largest = std::max(largest, std::abs(x));
  }
  return largest;
}

/// Runs the kernels (zone_pass, gather, integrate) on a mesh from a random deformation at rest
/// with the given masses, dt = 1, no damping; returns max |x - x0| / |u0| (stops beyond `stop`).
double mesh_amplitude_ratio(const Mesh& mesh, const std::vector<double>& mass, int steps,
                            double stop) {
  const std::size_t points = mesh.points.size();
  const std::size_t zones = mesh.zones.size();
  std::vector<double> x(points), y(points), z(points), dux(points), duy(points), duz(points);
  std::vector<double> vx(points, 0.0), vy(points, 0.0), vz(points, 0.0);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double u0 = 1e-9;
  for (std::size_t i = 0; i < points; ++i) {
    dux[i] = u0 * u(rng);
    duy[i] = u0 * u(rng);
    duz[i] = u0 * u(rng);
    x[i] = mesh.points[i].x() + dux[i];
    y[i] = mesh.points[i].y() + duy[i];
    z[i] = mesh.points[i].z() + duz[i];
  }
  std::array<std::vector<std::uint32_t>, 4> node;
  for (int k = 0; k < 4; ++k)
    for (const auto& t : mesh.zones) node[k].push_back(t[k]);
  // One grain holding every grid point and zone.
  std::vector<std::uint32_t> zone_grain(zones, 0),
      zone_offsets{0, static_cast<std::uint32_t>(zones)},
      point_offsets{0, static_cast<std::uint32_t>(points)};
  std::vector<double> k_grain{bulk}, g_grain{shear};
  std::array<std::vector<double>, 6> s;
  for (auto& col : s) col.assign(zones, 0.0);
  std::vector<double> fx(points), fy(points), fz(points), applied(points);
  std::vector<std::uint8_t> status(zones);
  const ZonePassView view{
      x,          y,       z,    dux,  duy,  duz,    node[0], node[1], node[2],      node[3],
      zone_grain, s[0],    s[1], s[2], s[3], s[4],   s[5],    status,  zone_offsets, point_offsets,
      k_grain,    g_grain, fx,   fy,   fz,   applied};
  double largest = 0.0;
  for (int step = 0; step < steps && largest < stop; ++step) {
    zone_pass<false>(view, 0, 1);
    for (std::size_t i = 0; i < points; ++i) {
      const Eigen::Vector3d force(fx[i], fy[i], fz[i]);
      const double inv_mass = 1.0 / mass[i];
      integrate_component(x[i], vx[i], dux[i], force.x(), inv_mass, 1.0, 0.0);
      integrate_component(y[i], vy[i], duy[i], force.y(), inv_mass, 1.0, 0.0);
      integrate_component(z[i], vz[i], duz[i], force.z(), inv_mass, 1.0, 0.0);
      const Eigen::Vector3d displacement = Eigen::Vector3d(x[i], y[i], z[i]) - mesh.points[i];
      largest = std::max(largest, displacement.norm() / u0);
    }
  }
  return largest;
}

}  // namespace

TEST_CASE("grid_point: local damping", "[kernels][fast]") {
  const double forces[] = {-3.0, -1e-300, 2.5, 1e10};
  const double velocities[] = {-1.0, -1e-300, 0.0, 2.0};
  const double alphas[] = {-0.99, -0.5, 0.0, 0.5, 0.8, 0.99};
  for (double f : forces)
    for (double v : velocities)
      for (double alpha : alphas) {
        INFO("f = " << f << ", v = " << v << ", alpha = " << alpha);
        const double fd = damped_force(f, v, alpha);
        // alpha = 0 and v = 0 leave the force alone.
        if (alpha == 0.0 || v == 0.0) CHECK(fd == f);
        // |alpha| < 1 never reverses the force.
        CHECK(std::signbit(fd) == std::signbit(f));
        CHECK(fd != 0.0);
        // Reduced when force and velocity agree, increased when they oppose.
        const double agree = (f > 0.0) == (v > 0.0) ? 1.0 : -1.0;
        const double expected = v == 0.0 ? std::abs(f) : (1.0 - alpha * agree) * std::abs(f);
        CHECK(std::abs(fd) == Approx(expected).epsilon(1e-13));
      }
  CHECK(damped_force(0.0, 1.0, 0.8) == 0.0);
}

TEST_CASE("grid_point: central difference step", "[kernels][fast]") {
  // v(t - dt/2) = 2, f(t) = 3, m = 2, dt = 0.1: v(t + dt/2) = 2.15, x(t + dt) = 1 + 0.215.
  double x = 1.0;
  double v = 2.0;
  integrate_component(x, v, 3.0, 0.5, 0.1, 0.0);
  CHECK(v == Approx(2.15).epsilon(1e-15));
  CHECK(x == Approx(1.215).epsilon(1e-15));
  // Damping acts on the force, from the sign of the old velocity.
  x = 1.0;
  v = -2.0;
  integrate_component(x, v, 3.0, 0.5, 0.1, 0.8);
  CHECK(v == Approx(-2.0 + 3.0 * 1.8 * 0.05).epsilon(1e-15));
  // A fixed point (inverse mass zero) keeps its velocity.
  x = 1.0;
  v = 0.5;
  integrate_component(x, v, 1e9, 0.0, 0.1, 0.8);
  CHECK(v == 0.5);
  CHECK(x == Approx(1.05).epsilon(1e-15));
}

TEST_CASE("grid_point: energy of a single oscillator", "[kernels][fast]") {
  const double k = 1.0e9;
  const double m = 100.0 * k;  // omega dt = 0.1 at dt = 1: about 63 steps per period
  auto energy = [&](double x, double v, double x_next) {
    return 0.5 * m * v * v + 0.5 * k * x * x_next;  // kept exactly by undamped leapfrog
  };
  SECTION("alpha = 0 is undamped") {
    double x = 1e-3;
    double v = 0.0;
    double x_old = x;
    integrate_component(x, v, -k * x, 1.0 / m, 1.0, 0.0);
    const double h0 = energy(x_old, v, x);
    double largest_error = 0.0;
    for (int step = 0; step < 10000; ++step) {
      x_old = x;
      integrate_component(x, v, -k * x, 1.0 / m, 1.0, 0.0);
      largest_error = std::max(largest_error, std::abs(energy(x_old, v, x) - h0));
    }
    CHECK(largest_error <= 1e-12 * h0);
  }
  SECTION("alpha = 0.8 removes energy period after period") {
    double x = 1e-3;
    double v = 0.0;
    double x_old = x;
    integrate_component(x, v, -k * x, 1.0 / m, 1.0, 0.8);
    const double h0 = energy(x_old, v, x);
    double previous = h0;
    for (int period = 0; period < 20; ++period) {
      for (int step = 0; step < 63; ++step) {
        x_old = x;
        integrate_component(x, v, -k * x, 1.0 / m, 1.0, 0.8);
      }
      const double h = energy(x_old, v, x);
      INFO("period " << period);
      CHECK(h < previous);
      CHECK(h >= 0.0);
      previous = h;
    }
    CHECK(previous < 1e-6 * h0);
  }
}

TEST_CASE("grid_point: mass scaling makes dt = 1 stable, with margin", "[kernels][fast]") {
  const double k = 4.0e9;
  const double m = stable_mass(k, 1.0);
  CHECK(m == Approx(mass_scaling_factor * k));
  CHECK(critical_time_step(m, k) == Approx(std::sqrt(2.0)).epsilon(1e-15));
  CHECK(stable_mass(k, 0.5) == Approx(0.25 * m));

  // One spring: bounded for 10,000 steps with the scaled mass, damped or not...
  const double x0 = 1e-3;
  CHECK(spring_amplitude(k, m, 1.0, 0.0, 10000, 1.0) <= 1.1 * x0);
  CHECK(spring_amplitude(k, m, 1.0, 0.8, 10000, 1.0) <= x0);
  // ...and growing without bound with a mass ten times smaller.
  CHECK(spring_amplitude(k, 0.1 * m, 1.0, 0.0, 200, 1e6 * x0) >= 1e6 * x0);
  CHECK(spring_amplitude(k, 0.1 * m, 1.0, 0.8, 200, 1e6 * x0) >= 1e6 * x0);

  // An assembled mesh of 48 zones: omega_max dt <= sqrt(2) with the scaled masses.
  const Mesh mesh = cube_mesh(2, 1e-3);
  const Eigen::MatrixXd stiffness = assembled_stiffness(mesh);
  CHECK((stiffness - stiffness.transpose()).norm() <= 1e-12 * stiffness.norm());
  const std::vector<double> k_sum = nodal_stiffness(mesh);
  std::vector<double> mass(k_sum.size());
  for (std::size_t i = 0; i < mass.size(); ++i) mass[i] = stable_mass(k_sum[i], 1.0);
  const double omega2 = largest_frequency2(stiffness, mass);
  CHECK(omega2 <= 4.0 / mass_scaling_factor);
  CHECK(omega2 > 0.25);  // the bound is not wildly loose either
  // Running the kernels: bounded for 10,000 steps; a ten times smaller mass blows up.
  CHECK(mesh_amplitude_ratio(mesh, mass, 10000, 1e3) < 10.0);
  std::vector<double> light(mass);
  for (auto& mi : light) mi *= 0.1;
  CHECK(4.0 < largest_frequency2(stiffness, light));
  CHECK(mesh_amplitude_ratio(mesh, light, 10000, 1e3) >= 1e3);
}

TEST_CASE("grid_point: nodal stiffness of a zone and the stability bound", "[kernels][fast]") {
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> u(-1e-3, 1e-3);
  for (int trial = 0; trial < 200; ++trial) {
    Nodes p;
    for (auto& q : p) q = Eigen::Vector3d(u(rng), u(rng), u(rng));
    if (tet_volume(p) < 0.0) std::swap(p[2], p[3]);
    if (tet_volume(p) < 1e-3 * 8e-9) continue;
    const Mesh mesh{{p.begin(), p.end()}, {{0, 1, 2, 3}}};
    const Eigen::MatrixXd stiffness = assembled_stiffness(mesh);
    const std::vector<double> k_sum = nodal_stiffness(mesh);
    // k_l is the largest eigenvalue of the node's diagonal 3x3 block.
    for (std::uint32_t l = 0; l < 4; ++l) {
      const Eigen::Matrix3d block = stiffness.block<3, 3>(3 * l, 3 * l);
      const double largest =
          Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(block).eigenvalues().maxCoeff();
      CHECK(k_sum[l] == Approx(largest).epsilon(1e-10));
    }
    // x^T K x <= 4 sum_l k_l |x_l|^2.
    CHECK(largest_frequency2(stiffness, k_sum) <= 4.0 * (1.0 + 1e-10));
  }
}

TEST_CASE("grid_point: critical time step with real masses", "[kernels][fast]") {
  // An isolated zone: the nodal form is 1 / (2 C_p max |g|), FLAC3D's V / (C_p A_max) is two
  // thirds of that.
  std::mt19937 rng(22);
  const Nodes p = {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1.1e-3, 0.1e-3, 0),
                   Eigen::Vector3d(0.2e-3, 0.9e-3, 0.1e-3), Eigen::Vector3d(0.3e-3, 0.2e-3, 1e-3)};
  TetGradients t;
  const bool t_valid = tet_gradients(p, t);
  REQUIRE(t_valid);
  const auto k = zone_stiffness_contribution(t, bulk, shear);
  const double m = zone_mass_contribution(t.volume, density);
  CHECK(m == Approx(0.25 * density * t.volume));
  double nodal = 1e300;
  for (double kl : k) nodal = std::min(nodal, critical_time_step(m, kl));
  const double flac = zone_critical_time_step(t, bulk, shear, density);
  const double wave_speed = std::sqrt((bulk + 4.0 * shear / 3.0) / density);
  double largest_face = 0.0;
  for (int l = 0; l < 4; ++l)
    largest_face = std::max(largest_face, 3.0 * t.volume * t.g.row(l).norm());
  CHECK(flac == Approx(t.volume / (wave_speed * largest_face)).epsilon(1e-12));
  CHECK(flac == Approx(2.0 / 3.0 * nodal).epsilon(1e-12));

  // An assembled mesh with lumped real masses: the nodal step is stable, so is FLAC3D's with 0.5.
  const Mesh mesh = cube_mesh(2, 1e-3);
  std::vector<double> mass(mesh.points.size(), 0.0);
  double flac_step = 1e300;
  for (std::size_t zone = 0; zone < mesh.zones.size(); ++zone) {
    TetGradients tz;
    const bool tz_valid = tet_gradients(zone_nodes(mesh, zone), tz);
    REQUIRE(tz_valid);
    for (int l = 0; l < 4; ++l)
      mass[mesh.zones[zone][l]] += zone_mass_contribution(tz.volume, density);
    flac_step = std::min(flac_step, zone_critical_time_step(tz, bulk, shear, density));
  }
  const std::vector<double> k_sum = nodal_stiffness(mesh);
  double step = 1e300;
  for (std::size_t i = 0; i < mass.size(); ++i)
    step = std::min(step, critical_time_step(mass[i], k_sum[i]));
  const double omega2 = largest_frequency2(assembled_stiffness(mesh), mass);
  CHECK(omega2 * step * step < 4.0);
  CHECK(omega2 * 0.25 * flac_step * flac_step < 4.0);
  CHECK(step > 1e-9);
  CHECK(step < 1e-6);
}
