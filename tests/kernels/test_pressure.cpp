// Tests of kernels/pressure.hpp: the follower pressure's corner forces.

#include <catch2/catch.hpp>

#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include "kernels/pressure.hpp"

using namespace gbm;

namespace {

/// A tetrahedron's four points and its four faces, CCW seen from outside, as a pressure's lists.
struct Tetrahedron {
  std::vector<double> x{0.0, 1.0, 0.0, 0.0}, y{0.0, 0.0, 1.0, 0.0}, z{0.0, 0.0, 0.0, 1.0};
  std::vector<std::uint32_t> t0{0, 0, 0, 1}, t1{2, 1, 3, 2}, t2{1, 3, 2, 3};
  std::vector<std::uint32_t> points{0, 1, 2, 3};
  std::vector<std::uint32_t> offsets{0, 3, 6, 9, 12};
  std::vector<std::uint32_t> entries{0, 1, 2, 0, 1, 3, 0, 2, 3, 1, 2, 3};
  std::vector<double> lx = std::vector<double>(4, 0.0), ly = lx, lz = lx;
  kernels::PressureView view(double p) {
    kernels::PressureView v;
    v.x = x;
    v.y = y;
    v.z = z;
    v.t0 = t0;
    v.t1 = t1;
    v.t2 = t2;
    v.points = points;
    v.offsets = offsets;
    v.entries = entries;
    v.load_x = lx;
    v.load_y = ly;
    v.load_z = lz;
    v.pressure = p;
    return v;
  }
};

}  // namespace

TEST_CASE("A pressure pushes each triangle inwards with p times its area, a third on each corner",
          "[kernels][fast]") {
  Tetrahedron t;
  const double p = 2e6;
  kernels::pressure_pass(t.view(p), 0, 4);
  // The origin's three faces lie in the coordinate planes, each of area 1/2 with outward normals
  // -x, -y, -z: the origin is pushed by p / 6 along +x, +y and +z.
  CHECK(t.lx[0] == Approx(p / 6.0));
  CHECK(t.ly[0] == Approx(p / 6.0));
  CHECK(t.lz[0] == Approx(p / 6.0));
  // Point 1 (on the x axis) has the faces z = 0, y = 0 and the slanted one (outward (1, 1, 1) / 2):
  // x: -p / 6 from the slanted face alone; y and z: +p / 6 - p / 6.
  CHECK(t.lx[1] == Approx(-p / 6.0));
  CHECK(std::abs(t.ly[1]) < 1e-9 * p);
  CHECK(std::abs(t.lz[1]) < 1e-9 * p);
  // A closed surface: the forces sum to zero.
  for (const auto* c : {&t.lx, &t.ly, &t.lz}) {
    double sum = 0.0;
    for (const double f : *c) sum += f;
    CHECK(std::abs(sum) < 1e-12 * p);
  }
}

TEST_CASE("The pressure follows the surface and adds to the constant loads", "[kernels][fast]") {
  Tetrahedron t;
  const double p = 1e6;
  // Stretch the tetrahedron along x: the faces y = 0 and z = 0 double their area.
  t.x[1] = 2.0;
  std::vector<double> bx{1.0, 2.0, 3.0, 4.0}, by(4, 0.0), bz(4, -5.0);
  kernels::PressureView v = t.view(p);
  v.base_x = bx;
  v.base_y = by;
  v.base_z = bz;
  kernels::pressure_pass(v, 0, 4);
  // The origin: face x = 0 (area 1/2) pushes along +x; y = 0 and z = 0 (area 1 each) along +y, +z.
  CHECK(t.lx[0] == Approx(1.0 + p / 6.0));
  CHECK(t.ly[0] == Approx(2.0 * p / 6.0));
  CHECK(t.lz[0] == Approx(-5.0 + 2.0 * p / 6.0));
  // Only the listed range is written.
  Tetrahedron u;
  u.lx.assign(4, 7.0);
  kernels::pressure_pass(u.view(p), 1, 3);
  CHECK(u.lx[0] == 7.0);
  CHECK(u.lx[3] == 7.0);
  CHECK(u.lx[1] != 7.0);
}
