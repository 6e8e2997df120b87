// Tests of kernels/point_pass.hpp: the gather of zone and sub-contact forces, local damping and
// central differences through grid_point.hpp's functions, driven components and their reactions,
// the measuring sums and the runaway check.

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include <catch2/catch.hpp>

#include "kernels/grid_point.hpp"
#include "kernels/point_pass.hpp"

namespace {

using namespace gbm::kernels;

/// Three grid points and two sub-contacts: a twin pair (0 on side A, 1 on side B) and a general
/// one (point 2 on side A, points 0 and 1 on side B with weights 0.25 and 0.75).
struct Points {
  std::vector<double> x{0, 1, 2}, y{0, 0, 0}, z{0, 0, 0};
  std::vector<double> vx{0.5, -0.5, 0}, vy{0, 0, 0}, vz{0, 0, 0};
  std::vector<double> dux{9, 9, 9}, duy{9, 9, 9}, duz{9, 9, 9};
  std::vector<double> fx{9, 9, 9}, fy{9, 9, 9}, fz{9, 9, 9};
  std::vector<double> zone_fx{1.0, -2.0, 0.5}, zone_fy{0.25, 0, 0}, zone_fz{0, 0, -1.0};
  std::vector<double> zone_applied{3.0, 2.5, 1.5};
  // Entries: 4 x sub-contact + slot, ascending sub-contact per point.
  std::vector<std::uint32_t> offsets{0, 2, 4, 5};
  std::vector<std::uint32_t> entries{4 * 0 + 0, 4 * 1 + 1, 4 * 0 + 1, 4 * 1 + 2, 4 * 1 + 0};
  std::vector<double> weight{-1, 0.25, 1, 0.75, -1};
  std::vector<double> cfx{2.0, 4.0}, cfy{0, 1.0}, cfz{0, 0}, magnitude{2.0, std::sqrt(17.0)};
  std::vector<double> inverse_mass{0.5, 0.25, 1.0}, real_mass{2, 4, 1};
  std::vector<std::uint8_t> drive_x{0, 0, 0}, drive_y{0, 0, 0}, drive_z{0, 0, 2};
  std::vector<double> drive_vx{0, 0, 0}, drive_vy{0, 0, 0}, drive_vz{0, 0, -0.125};
  std::vector<double> reaction_x{0, 0, 0}, reaction_y{0, 0, 0}, reaction_z{7, 7, 7};
  std::vector<std::uint8_t> boundary{0, 0, 1u << 1};
  PointPassView view() {
    PointPassView v;
    v.x = x;
    v.y = y;
    v.z = z;
    v.vx = vx;
    v.vy = vy;
    v.vz = vz;
    v.dux = dux;
    v.duy = duy;
    v.duz = duz;
    v.fx = fx;
    v.fy = fy;
    v.fz = fz;
    v.zone_fx = zone_fx;
    v.zone_fy = zone_fy;
    v.zone_fz = zone_fz;
    v.zone_applied = zone_applied;
    v.contact_offsets = offsets;
    v.contact_entries = entries;
    v.entry_weight = weight;
    v.contact_fx = cfx;
    v.contact_fy = cfy;
    v.contact_fz = cfz;
    v.contact_magnitude = magnitude;
    v.inverse_mass = inverse_mass;
    v.real_mass = real_mass;
    v.drive_x = drive_x;
    v.drive_y = drive_y;
    v.drive_z = drive_z;
    v.drive_vx = drive_vx;
    v.drive_vy = drive_vy;
    v.drive_vz = drive_vz;
    v.reaction_x = reaction_x;
    v.reaction_y = reaction_y;
    v.reaction_z = reaction_z;
    v.boundary = boundary;
    v.dt = 1.0;
    v.alpha = 0.8;
    v.runaway_step = 10.0;
    return v;
  }
};

}  // namespace

TEST_CASE("point_pass: forces gathered with their signs and weights, then damped and integrated",
          "[kernels][fast]") {
  Points p;
  const PointPassView v = p.view();
  const PointSummary s = point_pass<true>(v, 0, 3);
  // Point 0: zone (1, 0.25, 0) - twin F (2, 0, 0) + 0.25 general F (4, 1, 0) = (0, 0.5, 0).
  // Point 1: zone (-2, 0, 0) + twin F + 0.75 general F = (3, 0.75, 0).
  // Point 2: zone (0.5, 0, -1) - general F = (-3.5, -1, -1); z driven.
  const std::array<std::array<double, 3>, 3> force{
      {{0.0, 0.5, 0.0}, {3.0, 0.75, 0.0}, {-3.5, -1.0, -1.0}}};
  const double v0[3][3] = {{0.5, 0, 0}, {-0.5, 0, 0}, {0, 0, 0}};
  const double x0[3] = {0, 1, 2};
  for (int i = 0; i < 3; ++i) {
    INFO("point " << i);
    for (int d = 0; d < 3; ++d) {
      const bool driven = i == 2 && d == 2;
      double x = d == 0 ? x0[i] : 0.0, vel = v0[i][d], du = 0.0;
      if (driven) {
        vel = -0.125;
        du = vel;
        x += du;
      } else {
        integrate_component(x, vel, du, force[i][d], p.inverse_mass[i], 1.0, 0.8);
      }
      const std::vector<double>* xs[3] = {&p.x, &p.y, &p.z};
      const std::vector<double>* vs[3] = {&p.vx, &p.vy, &p.vz};
      const std::vector<double>* us[3] = {&p.dux, &p.duy, &p.duz};
      const std::vector<double>* fs[3] = {&p.fx, &p.fy, &p.fz};
      CHECK((*xs[d])[i] == x);
      CHECK((*vs[d])[i] == vel);
      CHECK((*us[d])[i] == du);
      CHECK((*fs[d])[i] == Approx(driven ? 0.0 : force[i][d]).margin(1e-15));
    }
  }
  // The driven component's reaction is minus its force, and it adds to its tag (bit 1).
  CHECK(p.reaction_z[2] == Approx(1.0));
  CHECK(p.reaction_z[0] == 7.0);  // free components keep theirs
  CHECK(s.reaction[1][2] == Approx(1.0));
  CHECK(s.reaction[0][2] == 0.0);
  // Sums of the ratio: unbalanced magnitudes (point 2 without its driven z) and applied forces.
  const double m0 = 0.5, m1 = std::hypot(3.0, 0.75), m2 = std::hypot(3.5, 1.0);
  CHECK(s.max_unbalanced == Approx(m2));
  CHECK(s.sum_unbalanced == Approx(m0 + m1 + m2));
  const double applied = (3.0 + 2.0 + 0.25 * std::sqrt(17.0)) +
                         (2.5 + 2.0 + 0.75 * std::sqrt(17.0)) + (1.5 + std::sqrt(17.0));
  CHECK(s.sum_applied == Approx(applied));
  CHECK(s.bad_point == std::numeric_limits<std::uint32_t>::max());
  CHECK(s.max_step ==
        Approx(std::max({std::hypot(p.dux[0], p.duy[0]), std::hypot(p.dux[1], p.duy[1]),
                         std::hypot(p.dux[2], p.duy[2], p.duz[2])})));
}

TEST_CASE("point_pass: a plain cycle moves the same, but leaves the measured columns alone",
          "[kernels][fast]") {
  Points measured, plain;
  point_pass<true>(measured.view(), 0, 3);
  const PointSummary s = point_pass<false>(plain.view(), 0, 3);
  CHECK(plain.x == measured.x);
  CHECK(plain.vy == measured.vy);
  CHECK(plain.duz == measured.duz);
  CHECK(plain.fx == std::vector<double>{9, 9, 9});
  CHECK(plain.reaction_z == std::vector<double>{7, 7, 7});
  CHECK(s.sum_applied == 0.0);
  CHECK(s.max_unbalanced == 0.0);
}

TEST_CASE("point_pass: a runaway or a NaN marks the first bad grid point", "[kernels][fast]") {
  Points p;
  PointPassView v = p.view();
  v.runaway_step = 0.6;  // point 0 steps by 0.56, point 1 by 0.87
  PointSummary s = point_pass<false>(v, 0, 3);
  CHECK(s.bad_point == 1);
  CHECK(s.bad_force[0] == Approx(3.0));
  Points q;
  q.zone_fx[2] = std::numeric_limits<double>::quiet_NaN();
  s = point_pass<false>(q.view(), 0, 3);
  CHECK(s.bad_point == 2);
  // A range reports its own points only.
  Points r;
  PointPassView w = r.view();
  w.runaway_step = 0.6;
  s = point_pass<false>(w, 0, 1);
  CHECK(s.bad_point == std::numeric_limits<std::uint32_t>::max());
  CHECK(r.x[0] == 0.5);
  CHECK(r.dux[1] == 9.0);
  CHECK(r.x[2] == 2.0);
}

TEST_CASE("point_pass: gravity acts on the real mass", "[kernels][fast]") {
  Points p;
  PointPassView v = p.view();
  v.gravity_z = -10.0;
  const PointSummary s = point_pass<true>(v, 0, 2);
  // Point 0: force z = -10 x 2, damped from rest (v = 0: no damping), dv = f / m.
  CHECK(p.vz[0] == Approx(-20.0 * 0.5));
  CHECK(p.fz[1] == Approx(-40.0));
  CHECK(s.sum_applied == Approx((3.0 + 2.0 + 0.25 * std::sqrt(17.0) + 20.0) +
                                (2.5 + 2.0 + 0.75 * std::sqrt(17.0) + 40.0)));
}

TEST_CASE("point_balance measures what point_pass<true> measures and moves nothing",
          "[kernels][point_pass][fast]") {
  Points stepped, measured;
  const PointSummary a = point_pass<true>(stepped.view(), 0, 3);
  const PointSummary b = point_balance(measured.view(), 0, 3);
  // The same unbalanced forces, sums and reactions...
  CHECK(measured.fx == stepped.fx);
  CHECK(measured.fy == stepped.fy);
  CHECK(measured.fz == stepped.fz);
  CHECK(measured.reaction_z == stepped.reaction_z);
  CHECK(b.max_unbalanced == a.max_unbalanced);
  CHECK(b.sum_unbalanced == a.sum_unbalanced);
  CHECK(b.sum_applied == a.sum_applied);
  CHECK(b.reaction == a.reaction);
  // ...with positions, velocities and increments left as they were.
  const Points untouched;
  CHECK(measured.x == untouched.x);
  CHECK(measured.z == untouched.z);
  CHECK(measured.vx == untouched.vx);
  CHECK(measured.vz == untouched.vz);
  CHECK(measured.dux == untouched.dux);
  CHECK(b.max_step == 0.0);
  CHECK(b.bad_point == std::numeric_limits<std::uint32_t>::max());
}

TEST_CASE("Summaries of consecutive ranges merge into the summary of their union",
          "[kernels][point_pass][fast]") {
  Points whole, parts;
  const PointSummary all = point_pass<true>(whole.view(), 0, 3);
  PointSummary merged = point_pass<true>(parts.view(), 0, 2);
  merge(merged, point_pass<true>(parts.view(), 2, 3));
  CHECK(merged.max_unbalanced == all.max_unbalanced);
  CHECK(merged.sum_unbalanced == Approx(all.sum_unbalanced).epsilon(1e-15));
  CHECK(merged.sum_applied == Approx(all.sum_applied).epsilon(1e-15));
  CHECK(merged.max_step == all.max_step);
  for (int tag = 0; tag < boundary_tags; ++tag)
    for (int d = 0; d < 3; ++d) CHECK(merged.reaction[tag][d] == all.reaction[tag][d]);
  // The first bad point of the earlier range stays.
  PointSummary first, later;
  first.bad_point = 4;
  later.bad_point = 9;
  merge(first, later);
  CHECK(first.bad_point == 4);
  PointSummary none;
  merge(none, later);
  CHECK(none.bad_point == 9);
}

TEST_CASE("measure_summary sums the columns a measuring pass wrote to the pass's own bits",
          "[kernels][point_pass][fast]") {
  // A distributed solver steps a range's grid points on several ranks and sums them again from
  // the gathered columns: the sums must be the pass's, to the bit.
  Points p;
  std::vector<double> magnitude(3, -1.0), applied(3, -1.0);
  PointPassView v = p.view();
  v.magnitude = magnitude;
  v.applied = applied;
  const PointSummary pass = point_pass<true>(v, 0, 3);
  for (int i = 0; i < 3; ++i) {
    CHECK(magnitude[i] == std::sqrt(p.fx[i] * p.fx[i] + p.fy[i] * p.fy[i] + p.fz[i] * p.fz[i]));
    CHECK(applied[i] > 0.0);
  }
  const PointSummary again = measure_summary(v, 0, 3);
  CHECK(again.max_unbalanced == pass.max_unbalanced);
  CHECK(again.sum_unbalanced == pass.sum_unbalanced);
  CHECK(again.sum_applied == pass.sum_applied);
  CHECK(again.reaction == pass.reaction);
  CHECK(pass.reaction[1][2] != 0.0);  // the driven point's tag carries its reaction
  // point_balance writes the same columns.
  Points q;
  std::vector<double> m2(3, -1.0), a2(3, -1.0);
  PointPassView w = q.view();
  w.magnitude = m2;
  w.applied = a2;
  point_balance(w, 0, 3);
  CHECK(m2 == magnitude);
  CHECK(a2 == applied);
}
