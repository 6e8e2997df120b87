// Verification of the elastic grain: patch test, rigid rotation, energy, wave speed, column.

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "engine/geometry/specimen.hpp"
#include "engine/geometry/tessellation.hpp"
#include "engine/geometry/zoning.hpp"
#include "engine/model/model.hpp"
#include "engine/solver/solver.hpp"
#include "kernels/tetrahedron.hpp"
#include "tests/support/shapes.hpp"

using namespace gbm;

namespace {

using test::box;

using geometry::Boundary;
using solver::Drive;

/// The model of explicit polyhedra, zoned as `zoning` says.
model::Model polyhedra_model(std::vector<geometry::ConvexPolyhedronSpec> polyhedra,
                             const geometry::ZoningSpec& zoning, const model::Material& material) {
  geometry::SpecimenSpec spec;
  spec.domain.kind = geometry::DomainKind::polyhedra;
  spec.domain.polyhedra = std::move(polyhedra);
  spec.grains.regularisation = 0.0;
  spec.zoning = zoning;
  return model::build_model(geometry::zone_tessellation(geometry::tessellate(spec), spec.zoning),
                            material);
}

geometry::ZoningSpec refined(double max_edge) {
  return {geometry::ZoningMode::refined, max_edge};
}

model::Material elastic(double young, double poisson) {
  model::Material m;
  m.grain.young = young;
  m.grain.poisson = poisson;
  return m;
}

/// Isotropic linear elasticity: lambda tr(e) I + 2 G e.
Eigen::Matrix3d hooke(const Eigen::Matrix3d& strain, double young, double poisson) {
  const double shear = kernels::shear_modulus(young, poisson);
  const double lame = kernels::bulk_modulus(young, poisson) - 2.0 * shear / 3.0;
  return lame * strain.trace() * Eigen::Matrix3d::Identity() + 2.0 * shear * strain;
}

Eigen::Matrix3d zone_stress(const model::Model& m, std::size_t z) {
  const auto& s = m.zones;
  Eigen::Matrix3d t;
  t << s.sxx[z], s.sxy[z], s.szx[z], s.sxy[z], s.syy[z], s.syz[z], s.szx[z], s.syz[z], s.szz[z];
  return t;
}

Eigen::Vector3d position(const model::Model& m, std::size_t p) {
  return {m.points.x[p], m.points.y[p], m.points.z[p]};
}

Eigen::Vector3d initial_position(const model::Model& m, std::size_t p) {
  return {m.points.x0[p], m.points.y0[p], m.points.z0[p]};
}

/// Largest |a_ij - b_ij| over the largest |b_ij|.
double relative_difference(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return (a - b).cwiseAbs().maxCoeff() / b.cwiseAbs().maxCoeff();
}

/// Drives the grid points in `points` so that each moves by `displacement(point)` over `cycles`
/// cycles at a constant velocity (dt of the solver), then holds them for one more cycle: the zone
/// pass of a cycle takes the increment the grid-point pass of the previous cycle made, so that
/// cycle brings the last increment into the stresses.
template <class Field>
void impose(solver::Solver& s, const std::vector<std::uint32_t>& points, long cycles,
            const Field& displacement) {
  const double rate = 1.0 / (static_cast<double>(cycles) * s.time_step());
  for (const std::uint32_t p : points) {
    const Eigen::Vector3d u = displacement(p);
    for (int d = 0; d < 3; ++d) s.set_point_drive(p, d, Drive::velocity, u[d] * rate);
  }
  s.cycle(cycles);
  for (const std::uint32_t p : points) {
    for (int d = 0; d < 3; ++d) s.set_point_drive(p, d, Drive::fixed);
  }
  s.cycle(1);
}

/// A small symmetric strain tensor with all six components different.
Eigen::Matrix3d test_strain(double scale) {
  Eigen::Matrix3d e;
  e << 1.0, 0.3, -0.2,  //
      0.3, -0.5, 0.4,   //
      -0.2, 0.4, 0.8;
  return scale * e;
}

/// I1, J2, J3 of a stress tensor.
Eigen::Vector3d invariants(const Eigen::Matrix3d& s) {
  const double i1 = s.trace();
  const Eigen::Matrix3d dev = s - i1 / 3.0 * Eigen::Matrix3d::Identity();
  return {i1, 0.5 * (dev * dev).trace(), dev.determinant()};
}

}  // namespace

// 1. Patch test. A single 10 mm cube (E = 12 GPa, nu = 0.25), refined zoning with max_edge 3.5 mm
// so that it has interior grid points. Every boundary grid point is moved along the linear field
// u = E x0 (E a symmetric strain of order 1e-7) by prescribed velocities E x0 / N over N = 100
// cycles and then held; the interior grid points are free and the model is solved to a max ratio
// of 1e-10. Analytic answer: the linear field is the exact solution (constant-strain tetrahedra
// reproduce it), so every zone's stress is lambda tr(E) I + 2 G E. Tolerance 1e-6 of the largest
// stress component: geometric nonlinearity is of the order of the strain (1e-7), and the
// unbalanced forces left at a ratio of 1e-10 perturb the stress by far less.
TEST_CASE("Patch test: a linear boundary displacement gives the uniform elastic stress",
          "[verification][fast]") {
  const double young = 12.0e9;
  const double poisson = 0.25;
  model::Model m = polyhedra_model({box({0, 0, 0}, {0.01, 0.01, 0.01})}, refined(0.0035),
                                   elastic(young, poisson));
  std::vector<std::uint32_t> boundary;
  std::size_t interior = 0;
  for (std::uint32_t p = 0; p < m.points.size(); ++p) {
    if (m.points.boundary[p] != 0) {
      boundary.push_back(p);
    } else {
      ++interior;
    }
  }
  REQUIRE(interior > 0);
  const Eigen::Matrix3d strain = test_strain(1.0e-7);
  solver::Solver s(m, solver::Settings{}, {});
  impose(s, boundary, 100,
         [&](std::uint32_t p) -> Eigen::Vector3d { return strain * initial_position(m, p); });
  const solver::SolveResult r = s.solve(1.0e-10, 50000);
  const Eigen::Matrix3d exact = hooke(strain, young, poisson);
  double worst = 0.0;
  for (std::size_t z = 0; z < m.zones.size(); ++z)
    worst = std::max(worst, relative_difference(zone_stress(m, z), exact));
  // The free interior grid points found the linear field too (to 1e-6 of the largest
  // displacement).
  double worst_point = 0.0, largest = 0.0;
  for (std::uint32_t p = 0; p < m.points.size(); ++p) {
    const Eigen::Vector3d u = strain * initial_position(m, p);
    largest = std::max(largest, u.norm());
    worst_point = std::max(worst_point, (position(m, p) - initial_position(m, p) - u).norm());
  }
  INFO("patch: " << m.points.size() << " points (" << interior << " interior), " << m.zones.size()
                 << " zones, " << r.cycles << " cycles, ratio " << r.max_ratio
                 << "; worst relative stress error " << worst << ", displacement error "
                 << worst_point / largest);
  CHECK(r.converged);
  CHECK(worst < 1.0e-6);
  CHECK(worst_point < 1.0e-6 * largest);
}

namespace {

/// Rotates every grid point of `m` rigidly about the z axis through `centre` by `angle`, in
/// `steps` cycles: in each, every grid point gets the velocity that takes it exactly to its
/// rotated position (R x + (I - R) c), and a last cycle with all points held brings the last
/// increment into the stresses.
void rotate(solver::Solver& s, model::Model& m, const Eigen::Vector3d& centre, double angle,
            long steps) {
  const Eigen::Matrix3d rotation =
      Eigen::AngleAxisd(angle / static_cast<double>(steps), Eigen::Vector3d::UnitZ()).matrix();
  for (long k = 0; k < steps; ++k) {
    for (std::uint32_t p = 0; p < m.points.size(); ++p) {
      const Eigen::Vector3d r = position(m, p) - centre;
      const Eigen::Vector3d du = rotation * r - r;
      for (int d = 0; d < 3; ++d) s.set_point_drive(p, d, Drive::velocity, du[d] / s.time_step());
    }
    s.cycle(1);
  }
  for (std::uint32_t p = 0; p < m.points.size(); ++p) {
    for (int d = 0; d < 3; ++d) s.set_point_drive(p, d, Drive::fixed);
  }
  s.cycle(1);
}

}  // namespace

// 2. Rigid rotation. A single 10 mm cube is given a uniform stress by moving all its grid points
// along u = E x0 (E of order 1e-4, stress of order 1 MPa); then all grid points are rotated
// rigidly about the z axis through its centre by 0.2 rad in 2000 steps (exact rotations of the
// current positions). Analytic answer: the stress turns with the body, sigma' = R sigma R^T, and
// its invariants I1, J2, J3 do not change. Tolerance 1e-3 (relative to the largest component, or
// to the invariant itself): the Jaumann update is first-order accurate and drifts by about
// theta^2 / n = 2e-5, and mid-step gradients give a rigid rotation no strain.
TEST_CASE("Rigid rotation turns a uniform stress with the body", "[verification][fast]") {
  const double young = 12.0e9;
  const double poisson = 0.25;
  model::Model m = polyhedra_model({box({-0.005, -0.005, -0.005}, {0.005, 0.005, 0.005})},
                                   refined(0.005), elastic(young, poisson));
  std::vector<std::uint32_t> all(m.points.size());
  for (std::uint32_t p = 0; p < all.size(); ++p) all[p] = p;
  const Eigen::Matrix3d strain = test_strain(1.0e-4);
  solver::Solver s(m, solver::Settings{}, {});
  impose(s, all, 100,
         [&](std::uint32_t p) -> Eigen::Vector3d { return strain * initial_position(m, p); });
  const Eigen::Matrix3d before = zone_stress(m, 0);
  REQUIRE(relative_difference(before, hooke(strain, young, poisson)) < 1.0e-3);
  const double angle = 0.2;
  rotate(s, m, Eigen::Vector3d::Zero(), angle, 2000);
  const Eigen::Matrix3d r = Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()).matrix();
  const Eigen::Matrix3d expected = r * before * r.transpose();
  // The rotation changes the tensor: the check is not empty.
  REQUIRE(relative_difference(before, expected) > 0.05);
  const Eigen::Vector3d i0 = invariants(before);
  double worst_tensor = 0.0;
  Eigen::Vector3d worst_invariant = Eigen::Vector3d::Zero();
  for (std::size_t z = 0; z < m.zones.size(); ++z) {
    const Eigen::Matrix3d after = zone_stress(m, z);
    worst_tensor = std::max(worst_tensor, relative_difference(after, expected));
    const Eigen::Vector3d i = invariants(after);
    for (int k = 0; k < 3; ++k) {
      worst_invariant[k] = std::max(worst_invariant[k], std::abs(i[k] - i0[k]) / std::abs(i0[k]));
    }
  }
  INFO("rotation: " << m.zones.size() << " zones; R s R^T error " << worst_tensor
                    << "; I1, J2, J3 errors " << worst_invariant.transpose());
  CHECK(worst_tensor < 1.0e-3);
  CHECK(worst_invariant.maxCoeff() < 1.0e-3);
}

// 3. Energy. Dynamic mode (real masses), no damping, no boundary conditions: a bonded Laguerre box
// of 30 grains (5 x 5 x 10 mm, fan zoning) starts with a smooth velocity field of amplitude
// 1 mm/s (strains of order 1e-6, so the response is linear) and runs 10,000 cycles. Analytic
// answer: the mechanical energy K + U is constant. Central differences keep it only up to an
// oscillation of order (omega dt)^2 when the kinetic energy is taken at the integer steps where
// the strain energy is: after a cycle the stresses belong to the positions x(t) that cycle's
// forces came from, the velocities are v(t + dt / 2), so K(t) uses the mean of the velocities
// before and after the cycle. Measure: (max - min) / mean of K + U over all cycles; tolerance
// 1e-3 (measured: 1e-5). With the half-step velocities alone (kinetic_energy() after a cycle)
// the sum swings by 0.6 %, an O(omega dt) offset between the two halves, not a drift; with
// K = m v(t - dt / 2) . v(t + dt / 2) / 2, the scheme's exact invariant for a linear system, it
// stays within 1.4e-7.
TEST_CASE("Undamped dynamics conserves kinetic plus strain energy", "[verification][fast]") {
  geometry::SpecimenSpec spec;
  spec.domain.kind = geometry::DomainKind::box;
  spec.domain.box_size = Eigen::Vector3d(0.005, 0.005, 0.01);
  spec.grains.count = 30;
  spec.grains.morphology.iterations = 4;
  model::Model m = model::build_model(
      geometry::zone_tessellation(geometry::tessellate(spec), spec.zoning), model::Material{});
  REQUIRE(m.contacts.size() > 0);
  const double amplitude = 1.0e-3;
  const double pi = std::numbers::pi;
  auto& p = m.points;
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.vx[i] = 0.5 * amplitude * std::sin(pi * p.y[i] / 0.005);
    p.vy[i] = 0.5 * amplitude * std::sin(pi * p.x[i] / 0.005);
    p.vz[i] = amplitude * std::cos(pi * p.z[i] / 0.01);
  }
  solver::Settings settings;
  settings.mode = solver::Mode::dynamic;
  settings.damping = 0.0;
  solver::Solver s(m, settings, {});
  const std::size_t np = p.size();
  std::vector<double> vx(np), vy(np), vz(np);
  double lo_mean = 1e300, hi_mean = -1e300, sum_mean = 0;
  double lo_product = 1e300, hi_product = -1e300;
  double lo_raw = 1e300, hi_raw = -1e300;
  double max_kinetic = 0.0, max_strain = 0.0;
  const long cycles = 10000;
  for (long n = 0; n < cycles; ++n) {
    vx = p.vx;
    vy = p.vy;
    vz = p.vz;
    s.cycle(1);
    double mean = 0.0, product = 0.0;
    for (std::size_t i = 0; i < np; ++i) {
      const Eigen::Vector3d before(vx[i], vy[i], vz[i]);
      const Eigen::Vector3d after(p.vx[i], p.vy[i], p.vz[i]);
      mean += 0.5 * p.mass[i] * (0.5 * (before + after)).squaredNorm();
      product += 0.5 * p.mass[i] * before.dot(after);
    }
    const double strain = s.strain_energy();
    const double raw = s.kinetic_energy();
    lo_mean = std::min(lo_mean, mean + strain);
    hi_mean = std::max(hi_mean, mean + strain);
    sum_mean += mean + strain;
    lo_product = std::min(lo_product, product + strain);
    hi_product = std::max(hi_product, product + strain);
    lo_raw = std::min(lo_raw, raw + strain);
    hi_raw = std::max(hi_raw, raw + strain);
    max_kinetic = std::max(max_kinetic, mean);
    max_strain = std::max(max_strain, strain);
  }
  const double average = sum_mean / static_cast<double>(cycles);
  const double spread = (hi_mean - lo_mean) / average;
  INFO("energy: " << np << " points, " << m.zones.size() << " zones, " << m.contacts.size()
                  << " sub-contacts, dt " << s.time_step() << " s; spread mean-velocity " << spread
                  << ", product " << (hi_product - lo_product) / average << ", raw "
                  << (hi_raw - lo_raw) / average << "; max K " << max_kinetic << " max U "
                  << max_strain << " mean " << average);
  // Energy went back and forth between the two forms: the check is not empty.
  CHECK(max_strain > 0.1 * average);
  CHECK(spread < 1.0e-3);
}

namespace {

/// Mean z velocity of the grid points whose initial z lies within `half` of `z`.
double station_velocity(const model::Model& m, double z, double half) {
  double sum = 0.0;
  int count = 0;
  for (std::size_t i = 0; i < m.points.size(); ++i) {
    if (std::abs(m.points.z0[i] - z) <= half) {
      sum += m.points.vz[i];
      ++count;
    }
  }
  return count > 0 ? sum / count : 0.0;
}

}  // namespace

// 4. Wave speed. Dynamic mode, no damping, nu = 0 (so the bar modulus and the P-wave modulus both
// equal E): a bar 2 x 2 x 80 mm made of 40 bonded 2 mm cubes with very stiff interfaces
// (Kn = Ks = 1e15 Pa/m, 25 times the paper's), each cube refined-zoned with h = 1.1 mm. (A single
// grain would be the cleaner bar, but refined zoning of one 40:1 grain bisects the slivers of its
// fan: 56,000 zones with aspect ratios up to 68 at h = 1.5 mm, a step 100 times below the zone
// size estimate and 80 s of cycling.) The bottom face gets a velocity pulse v0 sin^2(pi t / tp)
// along z for tp, a wavelength c tp of 15 mm, and is then held. Stations at z1 = 20 mm and
// z2 = 60 mm record the mean z velocity of the grid points within 0.2 mm of them. Analytic
// answer: the pulse travels at c = sqrt(E / rho); the interfaces add a compliance 1 / Kn per cube
// length L, which slows a long wave by 1 - sqrt(1 / (1 + E / (Kn L))) = 0.3 %. Measured:
// (z2 - z1) / (t2 - t1) with t the time the station velocity first exceeds 10 % of v0 and,
// separately, the time of its peak (a parabola through the three samples around the largest).
// Tolerance 2 %: the lumped-mass mesh is dispersive for wavelengths of a few zones (a 10 mm pulse
// already puts the peak 1.5 % late); at 15 mm the front and the peak move at c to well within it.
TEST_CASE("A pulse travels along an elastic bar at sqrt(E / rho)", "[verification][fast]") {
  const double young = 12.0e9;
  const double l = 0.002;
  std::vector<geometry::ConvexPolyhedronSpec> cubes;
  for (int k = 0; k < 40; ++k)
    cubes.push_back(box({-l / 2, -l / 2, k * l}, {l / 2, l / 2, (k + 1) * l}));
  model::Material material = elastic(young, 0.0);
  material.contact.normal_stiffness = 1.0e15;
  material.contact.shear_stiffness = 1.0e15;
  model::Model m = polyhedra_model(cubes, refined(0.0011), material);
  const double c = std::sqrt(young / m.material.grain.density);
  solver::Settings settings;
  settings.mode = solver::Mode::dynamic;
  settings.damping = 0.0;
  solver::Solver s(m, settings, {{Boundary::bottom, 2, Drive::velocity, 0.0}});
  const double dt = s.time_step();
  const double v0 = 1.0e-3;
  const double tp = 0.015 / c;
  const double z1 = 0.02, z2 = 0.06;
  const double threshold = 0.1 * v0;
  double cross[2] = {-1, -1};
  double peak_time[2] = {0, 0};
  double peak[2] = {0, 0};
  std::vector<double> history[2];
  const long cycles = static_cast<long>(std::ceil(0.075 / c / dt));
  for (long n = 0; n < cycles; ++n) {
    const double t_mid = (static_cast<double>(n) + 0.5) * dt;
    const double pulse = t_mid < tp ? std::pow(std::sin(std::numbers::pi * t_mid / tp), 2) : 0.0;
    s.set_velocity(Boundary::bottom, 2, v0 * pulse);
    s.cycle(1);
    // The velocities after the cycle belong to the half step t_mid.
    for (int k = 0; k < 2; ++k) {
      const double v = station_velocity(m, k == 0 ? z1 : z2, 0.0002);
      const std::vector<double>& hk = history[k];
      if (cross[k] < 0 && v > threshold) {
        const double previous = hk.empty() ? 0.0 : hk.back();
        cross[k] = t_mid - dt * (v - threshold) / (v - previous);
      }
      history[k].push_back(v);
    }
  }
  for (int k = 0; k < 2; ++k) {
    const auto& hk = history[k];
    const auto top = static_cast<std::size_t>(std::max_element(hk.begin(), hk.end()) - hk.begin());
    REQUIRE(top > 0);
    REQUIRE(top + 1 < hk.size());
    const double a = hk[top - 1], b = hk[top], d = hk[top + 1];
    const double shift = 0.5 * (a - d) / (a - 2.0 * b + d);
    peak_time[k] = (static_cast<double>(top) + 0.5 + shift) * dt;
    peak[k] = b;
  }
  const double front_speed = (z2 - z1) / (cross[1] - cross[0]);
  const double peak_speed = (z2 - z1) / (peak_time[1] - peak_time[0]);
  INFO("bar: " << m.points.size() << " points, " << m.zones.size() << " zones, dt " << dt << " s, "
               << cycles << " cycles; c " << c << " front " << front_speed << " ("
               << front_speed / c - 1 << ") peak " << peak_speed << " (" << peak_speed / c - 1
               << "); peaks " << peak[0] / v0 << " " << peak[1] / v0);
  REQUIRE(cross[0] > 0);
  REQUIRE(cross[1] > 0);
  // The pulse arrives whole at both stations.
  CHECK(peak[0] == Approx(v0).epsilon(0.05));
  CHECK(peak[1] == Approx(v0).epsilon(0.05));
  CHECK(front_speed == Approx(c).epsilon(0.02));
  CHECK(peak_speed == Approx(c).epsilon(0.02));
}

// 5. Column of cubes. Four bonded 2.5 mm cubes stacked in z (fan zoning), nu = 0, bottom fixed in
// x, y, z, top fixed in x, y and moved down by D = 1 um (1e-9 m per cycle for 1000 cycles), then
// held and solved to a max ratio of 1e-9. The state is uniaxial stress: with nu = 0 there is no
// lateral strain to restrain, and both the uniform zone stress and the uniform interface
// traction are exact in the discrete model. Analytic answer: four cubes and three interfaces in
// series, D = sigma (N L / E + (N - 1) / Kn), so N L / E_eff = N L / E + (N - 1) / Kn with
// E_eff = sigma / (D / (N L)) and sigma = |top reaction| / area. (The form 1 / E_eff =
// 1 / E + 1 / (Kn L) is the limit of one interface per cube, N -> infinity.) With the paper's
// Kn = 40 GPa/mm the interfaces soften the column by 8 %, so the 1 % tolerance tells them apart.
TEST_CASE("A column of bonded cubes has the modulus of cubes and interfaces in series",
          "[verification][fast]") {
  const double young = 12.0e9;
  const double l = 0.0025;
  const int n = 4;
  std::vector<geometry::ConvexPolyhedronSpec> cubes;
  for (int k = 0; k < n; ++k)
    cubes.push_back(box({-l / 2, -l / 2, k * l}, {l / 2, l / 2, (k + 1) * l}));
  model::Model m = polyhedra_model(cubes, geometry::ZoningSpec{}, elastic(young, 0.0));
  REQUIRE(m.contacts.size() > 0);
  const double kn = m.material.contact.normal_stiffness;
  const std::vector<solver::BoundaryCondition> conditions = {
      {Boundary::bottom, 0, Drive::fixed, 0}, {Boundary::bottom, 1, Drive::fixed, 0},
      {Boundary::bottom, 2, Drive::fixed, 0}, {Boundary::top, 0, Drive::fixed, 0},
      {Boundary::top, 1, Drive::fixed, 0},    {Boundary::top, 2, Drive::velocity, -1.0e-9}};
  solver::Solver s(m, solver::Settings{}, conditions);
  s.cycle(1000);
  s.set_velocity(Boundary::top, 2, 0.0);
  const solver::SolveResult r = s.solve(1.0e-9, 50000);
  const double displacement = 1.0e-9 * 1000;
  const double sigma = -s.boundary_force(Boundary::top).z() / (l * l);
  const double e_eff = sigma / (displacement / (n * l));
  const double analytic = n * l / (n * l / young + (n - 1) / kn);
  INFO("column: " << r.cycles << " cycles, ratio " << r.max_ratio << "; E_eff " << e_eff
                  << " analytic " << analytic << " (" << e_eff / analytic - 1 << "), E " << young
                  << "; bottom " << s.boundary_force(Boundary::bottom).z() / (l * l));
  CHECK(r.converged);
  CHECK(e_eff == Approx(analytic).epsilon(0.01));
}

// 5b. The same column of four 2.5 mm cubes (nu = 0), each cube one of two minerals (E 6 and
// 24 GPa, half the volume each), the interfaces' Kn 20, 40 and 80 GPa/mm for soft-soft,
// soft-stiff and stiff-stiff. Analytic answer: springs in series, E_eff = n l / (sum over the cubes
// of l / E_k + sum over the three interfaces of 1 / Kn_j), from the model's own assignment of
// minerals. Tolerance 1 %, as for one mineral.
TEST_CASE("A column of two minerals has the modulus of its cubes and interfaces in series",
          "[verification][fast]") {
  const double l = 0.0025;
  const int n = 4;
  std::vector<geometry::ConvexPolyhedronSpec> cubes;
  for (int k = 0; k < n; ++k)
    cubes.push_back(box({-l / 2, -l / 2, k * l}, {l / 2, l / 2, (k + 1) * l}));
  model::Material material = elastic(12e9, 0.0);
  model::Mineral soft{"soft", 0.5, material.grain}, stiff{"stiff", 0.5, material.grain};
  soft.grain.young = 6e9;
  stiff.grain.young = 24e9;
  material.minerals.list = {soft, stiff};
  material.minerals.seed = 2;
  material.minerals.interfaces.assign(3, model::interface_of(material.contact));
  for (std::size_t k = 0; k < 3; ++k) {
    material.minerals.interfaces[k].normal_stiffness = 20e12 * static_cast<double>(1 << k);
    material.minerals.interfaces[k].shear_stiffness = 10e12 * static_cast<double>(1 << k);
  }
  model::Model m = polyhedra_model(cubes, geometry::ZoningSpec{}, material);
  REQUIRE(m.has_minerals());
  // Each cube's grain, bottom to top, from the height of its grid points.
  std::vector<double> height(m.grains.size(), 0.0);
  for (std::size_t g = 0; g < m.grains.size(); ++g) {
    for (std::uint32_t p = m.grains.point_offsets[g]; p < m.grains.point_offsets[g + 1]; ++p)
      height[g] += m.points.z[p] / (m.grains.point_offsets[g + 1] - m.grains.point_offsets[g]);
  }
  std::vector<std::size_t> order(m.grains.size());
  for (std::size_t g = 0; g < order.size(); ++g) order[g] = g;
  std::sort(order.begin(), order.end(), [&](auto a, auto b) { return height[a] < height[b]; });
  double compliance = 0.0;  // (m/Pa)
  int soft_cubes = 0;
  for (int k = 0; k < n; ++k) {
    const std::size_t g = order[static_cast<std::size_t>(k)];
    compliance += l / m.grain_material(g).young;
    soft_cubes += m.grains.mineral[g] == 0;
    if (k + 1 < n) {
      const std::size_t h = order[static_cast<std::size_t>(k + 1)];
      compliance +=
          1.0 / material.minerals
                    .interfaces[model::interface_index(m.grains.mineral[g], m.grains.mineral[h])]
                    .normal_stiffness;
    }
  }
  CHECK(soft_cubes == 2);  // half the volume each
  const std::vector<solver::BoundaryCondition> conditions = {
      {Boundary::bottom, 0, Drive::fixed, 0}, {Boundary::bottom, 1, Drive::fixed, 0},
      {Boundary::bottom, 2, Drive::fixed, 0}, {Boundary::top, 0, Drive::fixed, 0},
      {Boundary::top, 1, Drive::fixed, 0},    {Boundary::top, 2, Drive::velocity, -1.0e-9}};
  solver::Solver s(m, solver::Settings{}, conditions);
  s.cycle(1000);
  s.set_velocity(Boundary::top, 2, 0.0);
  const solver::SolveResult r = s.solve(1.0e-9, 50000);
  const double sigma = -s.boundary_force(Boundary::top).z() / (l * l);
  const double e_eff = sigma / (1.0e-9 * 1000 / (n * l));
  const double analytic = n * l / compliance;
  INFO("two minerals: " << r.cycles << " cycles; E_eff " << e_eff << " analytic " << analytic);
  CHECK(r.converged);
  CHECK(e_eff == Approx(analytic).epsilon(0.01));
}

namespace {

/// One refined 10 mm cube with its mesh (for its surface triangles).
struct Cube {
  geometry::Mesh mesh;
  model::Model m;
};

Cube pressure_cube(double young, double poisson) {
  geometry::SpecimenSpec spec;
  spec.domain.kind = geometry::DomainKind::polyhedra;
  spec.domain.polyhedra = {box({0, 0, 0}, {0.01, 0.01, 0.01})};
  spec.grains.regularisation = 0.0;
  spec.zoning = refined(0.0035);
  Cube c;
  c.mesh = geometry::zone_tessellation(geometry::tessellate(spec), spec.zoning);
  c.m = model::build_model(c.mesh, elastic(young, poisson));
  return c;
}

std::uint8_t tag_bits(std::initializer_list<Boundary> tags) {
  std::uint8_t b = 0;
  for (const Boundary t : tags) b |= static_cast<std::uint8_t>(1u << static_cast<unsigned>(t));
  return b;
}

/// The volume of the zones now over their initial volume, minus 1.
double volume_change(const model::Model& m) {
  double v = 0.0, v0 = 0.0;
  for (std::size_t z = 0; z < m.zones.size(); ++z) {
    const auto p = [&](std::uint32_t i) { return position(m, i); };
    const double vol =
        (p(m.zones.n1[z]) - p(m.zones.n0[z]))
            .dot((p(m.zones.n2[z]) - p(m.zones.n0[z])).cross(p(m.zones.n3[z]) - p(m.zones.n0[z]))) /
        6.0;
    v += vol;
    v0 += m.zones.volume0[z];
  }
  return v / v0 - 1.0;
}

}  // namespace

// 6. Hydrostatic pressure. A single 10 mm cube (E = 12 GPa, nu = 0.25) carries a follower pressure
// p = 10 MPa on its whole surface (kernels/pressure.hpp), ramped over 200 cycles; one corner is
// held (no rigid motion), everything else is free, solved to a ratio of 1e-10. Analytic answer:
// the stress is -p I (tension positive) in every zone and the volume shrinks by p / K,
// K = E / (3 (1 - 2 nu)). Tolerances: 1e-3 of p on the stress (measured 2e-7) and 1e-3 on the
// volume change; the strain, 8e-4 in volume, is small enough that the follower load's change of
// area and the incremental stress update's logarithmic strain differ from small strain by less.
TEST_CASE("A follower pressure on the whole surface gives -p I and a volume change of p / K",
          "[verification][fast]") {
  const double young = 12.0e9, poisson = 0.25, p = 10e6;
  Cube c = pressure_cube(young, poisson);
  model::Model& m = c.m;
  solver::Solver s(m, solver::Settings{}, {});
  for (int d = 0; d < 3; ++d) s.set_point_drive(0, d, Drive::fixed);
  s.set_pressure(geometry::surface_triangles(
                     c.mesh, tag_bits({Boundary::top, Boundary::bottom, Boundary::lateral})),
                 0.0);
  for (int k = 1; k <= 200; ++k) {
    s.set_pressure_value(p * k / 200.0);
    s.cycle(1);
  }
  const solver::SolveResult r = s.solve(1.0e-10, 50000);
  const Eigen::Matrix3d exact = -p * Eigen::Matrix3d::Identity();
  double worst = 0.0;
  for (std::size_t z = 0; z < m.zones.size(); ++z)
    worst = std::max(worst, relative_difference(zone_stress(m, z), exact));
  const double bulk = young / (3.0 * (1.0 - 2.0 * poisson));
  const double dv = volume_change(m);
  INFO("hydrostatic: " << r.cycles << " cycles, ratio " << r.max_ratio << "; stress error " << worst
                       << ", volume change " << dv << " against " << -p / bulk);
  CHECK(r.converged);
  CHECK(worst < 1e-3);
  CHECK(dv == Approx(-p / bulk).epsilon(1e-3));
}

// 7. Confinement without axial strain. The cube carries the pressure p = 10 MPa on its four sides
// only (the "lateral" tag of explicit polyhedra), its top and bottom held in z and free in x and
// y (frictionless platens). Analytic answer: sxx = syy = -p, ezz = 0, so szz = -2 nu p and the
// lateral strain is -p (1 - nu - 2 nu^2) / E; the bottom pushes with 2 nu p times the area.
TEST_CASE("A lateral follower pressure between fixed platens gives szz = -2 nu p",
          "[verification][fast]") {
  const double young = 12.0e9, poisson = 0.25, p = 10e6, l = 0.01;
  Cube c = pressure_cube(young, poisson);
  model::Model& m = c.m;
  solver::Solver s(
      m, solver::Settings{},
      {{Boundary::top, 2, Drive::fixed, 0.0}, {Boundary::bottom, 2, Drive::fixed, 0.0}});
  // No rigid motion in x and y: one bottom corner held.
  s.set_point_drive(0, 0, Drive::fixed);
  s.set_point_drive(0, 1, Drive::fixed);
  s.set_pressure(geometry::surface_triangles(c.mesh, tag_bits({Boundary::lateral})), 0.0);
  for (int k = 1; k <= 200; ++k) {
    s.set_pressure_value(p * k / 200.0);
    s.cycle(1);
  }
  const solver::SolveResult r = s.solve(1.0e-10, 50000);
  Eigen::Matrix3d exact = Eigen::Matrix3d::Zero();
  exact(0, 0) = exact(1, 1) = -p;
  exact(2, 2) = -2.0 * poisson * p;
  double worst = 0.0;
  for (std::size_t z = 0; z < m.zones.size(); ++z)
    worst = std::max(worst, relative_difference(zone_stress(m, z), exact));
  // The width along x now, over the initial width: the mean x of the points on the side x = l
  // minus that of the side x = 0 (a rigid turn about z, which the held corner leaves free, moves
  // both sides' means alike).
  double lo = 0.0, hi = 0.0;
  int nlo = 0, nhi = 0;
  for (std::uint32_t i = 0; i < m.points.size(); ++i) {
    if (m.points.x0[i] < 1e-9 * l) lo += m.points.x[i], ++nlo;
    if (m.points.x0[i] > (1.0 - 1e-9) * l) hi += m.points.x[i], ++nhi;
  }
  REQUIRE(nlo > 0);
  REQUIRE(nhi > 0);
  lo /= nlo;
  hi /= nhi;
  const double lateral = (hi - lo) / l - 1.0;
  const double expected = -p * (1.0 - poisson - 2.0 * poisson * poisson) / young;
  INFO("confined: " << r.cycles << " cycles, ratio " << r.max_ratio << "; stress error " << worst
                    << ", lateral strain " << lateral << " against " << expected);
  CHECK(r.converged);
  CHECK(worst < 1e-3);
  CHECK(lateral == Approx(expected).epsilon(1e-3));
  // The stress is Cauchy's: the bottom's force is it times the current area.
  const double area = l * l * (1.0 + lateral) * (1.0 + lateral);
  CHECK(s.boundary_force(Boundary::bottom).z() == Approx(2.0 * poisson * p * area).epsilon(1e-4));
}
