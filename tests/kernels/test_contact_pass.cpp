// Tests of kernels/contact_pass.hpp: the vectorised law agrees with contact_law.hpp's reference
// contact_update, a face's normal comes from its mid-surface, twin pairs and general sub-contacts
// get the force of their relative displacement, and ranges write their own items only.

#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include <catch2/catch.hpp>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "kernels/contact_law.hpp"
#include "kernels/contact_pass.hpp"

namespace {

using namespace gbm::kernels;

constexpr ContactLawParams law{40e12, 20e12};  // Pa/m: 40 and 20 GPa/mm

/// Owned columns behind a ContactColumns view.
struct Columns {
  std::vector<double> area, sn, tx, ty, tz, gap, tensile, cohesion, tan_friction, tan_residual;
  std::vector<ContactState> state;
  std::vector<double> fx, fy, fz, magnitude;
  std::vector<std::uint8_t> event;
  explicit Columns(std::size_t n)
      : area(n, 1e-6),
        sn(n, 0.0),
        tx(n, 0.0),
        ty(n, 0.0),
        tz(n, 0.0),
        gap(n, 0.0),
        tensile(n, 5e6),
        cohesion(n, 20e6),
        tan_friction(n, std::tan(0.47)),
        tan_residual(n, std::tan(0.1)),
        state(n, ContactState::intact),
        fx(n, std::nan("")),
        fy(n, std::nan("")),
        fz(n, std::nan("")),
        magnitude(n, std::nan("")),
        event(n, 255) {}
  ContactColumns view() {
    return {area,         sn,           tx,    ty, tz, gap, tensile,   cohesion,
            tan_friction, tan_residual, state, fx, fy, fz,  magnitude, event};
  }
};

Eigen::Vector3d random_unit(std::mt19937& rng) {
  std::normal_distribution<double> g;
  return Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
}

}  // namespace

TEST_CASE("contact_pass: the vectorised law matches contact_update in every branch",
          "[kernels][fast]") {
  // Random sub-contacts in every state, with increments large enough to break some in tension and
  // in shear, to open broken ones, to cap slip and to tilt the plane.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const std::size_t n = 1000;
  Columns c(n);
  ContactChunk k;
  std::vector<ContactStress> expected(n);
  std::vector<ContactEvent> events(n);
  std::vector<Eigen::Vector3d> normals(n);
  std::array<int, 3> seen{};
  for (std::size_t base = 0; base < n; base += contact_chunk) {
    const std::size_t count = std::min(contact_chunk, n - base);
    for (std::size_t j = 0; j < count; ++j) {
      const std::size_t i = base + j;
      const Eigen::Vector3d o = random_unit(rng);
      // Mostly a small tilt; sometimes none, sometimes a turn of 180 degrees.
      Eigen::Vector3d nn = (o + 0.01 * random_unit(rng)).normalized();
      if (i % 97 == 0) nn = o;
      if (i % 211 == 0) nn = -o;
      normals[i] = nn;
      const Eigen::Vector3d du = 2e-7 * Eigen::Vector3d(u(rng), u(rng), u(rng));
      ContactStress s;
      s.sn = 1e7 * u(rng);
      // A gap of either sign, not tied to sn: a broken one's stress comes from it alone.
      s.gap = 3e-7 * u(rng);
      // A shear stress in the old plane (or none at all).
      Eigen::Vector3d t = 1e7 * Eigen::Vector3d(u(rng), u(rng), u(rng));
      t -= t.dot(o) * o;
      if (i % 13 == 0) t.setZero();
      s.ts = t;
      s.state = static_cast<ContactState>(i % 4);
      s.tensile_strength = s.state == ContactState::intact ? 5e6 : 0.0;
      s.cohesion = s.state == ContactState::intact ? 8e6 : 0.0;
      s.tan_friction = s.state == ContactState::intact ? std::tan(0.47) : std::tan(0.1);
      s.tan_residual_friction = std::tan(0.1);
      c.sn[i] = s.sn;
      c.tx[i] = t.x();
      c.ty[i] = t.y();
      c.tz[i] = t.z();
      c.gap[i] = s.gap;
      c.tensile[i] = s.tensile_strength;
      c.cohesion[i] = s.cohesion;
      c.tan_friction[i] = s.tan_friction;
      c.state[i] = s.state;
      c.area[i] = 1e-6 * (1.5 + u(rng));
      const double od[3] = {o.x(), o.y(), o.z()}, nd[3] = {nn.x(), nn.y(), nn.z()};
      double w[3];
      plane_rotation(od, nd, w, k.inverse[j]);
      k.wx[j] = w[0];
      k.wy[j] = w[1];
      k.wz[j] = w[2];
      k.nx[j] = nn.x();
      k.ny[j] = nn.y();
      k.nz[j] = nn.z();
      k.ux[j] = du.x();
      k.uy[j] = du.y();
      k.uz[j] = du.z();
      k.state[j] = static_cast<double>(s.state);
      events[i] = contact_update(law, o, nn, du, s);
      expected[i] = s;
      ++seen[static_cast<int>(events[i])];
    }
    contact_chunk_pass<true>(c.view(), law, base, count, k);
  }
  // Every branch was taken.
  CHECK(seen[0] > 100);
  CHECK(seen[1] > 10);
  CHECK(seen[2] > 10);
  for (std::size_t i = 0; i < n; ++i) {
    INFO("sub-contact " << i);
    const ContactStress& s = expected[i];
    const double scale = 1e-12 * (std::abs(s.sn) + s.ts.norm() + 1.0);
    CHECK(c.event[i] == static_cast<std::uint8_t>(events[i]));
    CHECK(c.state[i] == s.state);
    CHECK(c.tensile[i] == s.tensile_strength);
    CHECK(c.cohesion[i] == s.cohesion);
    CHECK(c.tan_friction[i] == s.tan_friction);
    CHECK(c.sn[i] == Approx(s.sn).margin(scale));
    CHECK(c.gap[i] == s.gap);
    CHECK(c.tx[i] == Approx(s.ts.x()).margin(scale));
    CHECK(c.ty[i] == Approx(s.ts.y()).margin(scale));
    CHECK(c.tz[i] == Approx(s.ts.z()).margin(scale));
    const Eigen::Vector3d f = contact_traction(s, normals[i]) * c.area[i];
    CHECK(c.fx[i] == Approx(f.x()).margin(scale * c.area[i]));
    CHECK(c.fy[i] == Approx(f.y()).margin(scale * c.area[i]));
    CHECK(c.fz[i] == Approx(f.z()).margin(scale * c.area[i]));
    CHECK(c.magnitude[i] == Approx(f.norm()).margin(scale * c.area[i]));
  }
}

TEST_CASE("contact_pass: a face's twin pairs open and slide with their grains", "[kernels][fast]") {
  // One square face in the plane z = 0 made of two triangles; side A (front grain) below, its
  // twins on side B above, at the same positions. Four twin pairs, one at each corner.
  const std::vector<double> x0{0, 1e-3, 1e-3, 0}, y0{0, 0, 1e-3, 1e-3};
  std::vector<double> x, y, z, dux(8, 0.0), duy(8, 0.0), duz(8, 0.0);
  for (int side = 0; side < 2; ++side) {
    for (int i = 0; i < 4; ++i) {
      x.push_back(x0[i]);
      y.push_back(y0[i]);
      z.push_back(0.0);
    }
  }
  // Side B (points 4..7) moves by du: opening along +z and a slip along +x.
  const double open = 1e-8, slip = 2e-8;
  for (int i = 4; i < 8; ++i) {
    z[i] += open;
    x[i] += slip;
    duz[i] = open;
    dux[i] = slip;
  }
  const std::vector<std::uint32_t> contact_offsets{0, 4}, triangle_offsets{0, 2};
  const std::vector<std::uint32_t> ta0{0, 0}, ta1{1, 2}, ta2{2, 3}, tb0{4, 4}, tb1{5, 6}, tb2{6, 7};
  std::vector<double> nx{0.0}, ny{0.0}, nz{1.0};
  const std::vector<std::uint32_t> a{0, 1, 2, 3}, b{4, 5, 6, 7};
  Columns c(4);
  const FaceContactView v{x,
                          y,
                          z,
                          dux,
                          duy,
                          duz,
                          contact_offsets,
                          triangle_offsets,
                          ta0,
                          ta1,
                          ta2,
                          tb0,
                          tb1,
                          tb2,
                          nx,
                          ny,
                          nz,
                          a,
                          b,
                          c.view(),
                          law};
  const std::uint8_t any = face_contact_pass<false>(v, 0, 1);
  CHECK(any == 0);
  // The face normal is still +z (both sides moved rigidly).
  CHECK(nz[0] == Approx(1.0));
  CHECK(std::abs(nx[0]) < 1e-12);
  for (int i = 0; i < 4; ++i) {
    // Opening gives tension (sn < 0), the slip a shear stress against it.
    CHECK(c.sn[i] == Approx(-law.kn * open));
    CHECK(c.tx[i] == Approx(-law.ks * slip));
    CHECK(c.fz[i] == Approx(-law.kn * open * c.area[i]));  // B is pulled back towards A
    CHECK(c.fx[i] == Approx(-law.ks * slip * c.area[i]));
    CHECK(c.event[i] == 0);
    CHECK(std::isnan(c.magnitude[i]));  // not a measuring pass
  }
}

TEST_CASE("contact_pass: a face range writes its own faces and sub-contacts only",
          "[kernels][fast]") {
  // Two faces of one triangle each, with one twin pair each.
  std::vector<double> x{0, 1e-3, 0, 0, 1e-3, 0, 5e-3, 6e-3, 5e-3, 5e-3, 6e-3, 5e-3};
  std::vector<double> y{0, 0, 1e-3, 0, 0, 1e-3, 0, 0, 1e-3, 0, 0, 1e-3};
  std::vector<double> z(12, 0.0), dux(12, 0.0), duy(12, 0.0), duz(12, 1e-9);
  const std::vector<std::uint32_t> contact_offsets{0, 1, 2}, triangle_offsets{0, 1, 2};
  const std::vector<std::uint32_t> ta0{0, 6}, ta1{1, 7}, ta2{2, 8}, tb0{3, 9}, tb1{4, 10},
      tb2{5, 11};
  std::vector<double> nx{0.0, 0.0}, ny{0.0, 0.0}, nz{1.0, 1.0};
  const std::vector<std::uint32_t> a{0, 6}, b{3, 9};
  for (int i : {3, 9}) duz[i] = 3e-9;
  Columns c(2);
  const FaceContactView v{x,
                          y,
                          z,
                          dux,
                          duy,
                          duz,
                          contact_offsets,
                          triangle_offsets,
                          ta0,
                          ta1,
                          ta2,
                          tb0,
                          tb1,
                          tb2,
                          nx,
                          ny,
                          nz,
                          a,
                          b,
                          c.view(),
                          law};
  face_contact_pass<true>(v, 1, 2);
  CHECK(c.event[0] == 255);
  CHECK(std::isnan(c.fx[0]));
  CHECK(c.sn[0] == 0.0);
  CHECK(c.event[1] == 0);
  CHECK(c.sn[1] == Approx(-law.kn * 2e-9));
  CHECK(c.magnitude[1] == Approx(law.kn * 2e-9 * c.area[1]));
}

TEST_CASE("contact_pass: a general sub-contact takes the weighted increment of its triangle",
          "[kernels][fast]") {
  // Point 0 on side A; a triangle 1, 2, 3 on side B with weights 0.2, 0.3, 0.5; normal +z.
  std::vector<double> dux{0, 0, 0, 0}, duy{0, 0, 0, 0}, duz{1e-9, 2e-9, -1e-9, 4e-9};
  const std::vector<std::uint32_t> a{0}, b0{1}, b1{2}, b2{3};
  const std::vector<double> w0{0.2}, w1{0.3}, w2{0.5}, nx{0.0}, ny{0.0}, nz{1.0};
  Columns c(1);
  c.state[0] = ContactState::unbonded;
  c.sn[0] = 1e6;  // in compression: closed by 1e6 / kn
  c.gap[0] = -1e6 / law.kn;
  c.tensile[0] = 0.0;
  c.cohesion[0] = 0.0;
  const PointContactView v{dux, duy, duz, a, b0, b1, b2, w0, w1, w2, nx, ny, nz, c.view(), law};
  point_contact_pass<false>(v, 0, 1);
  const double dun = 0.2 * 2e-9 + 0.3 * -1e-9 + 0.5 * 4e-9 - 1e-9;  // B relative to A, along +z
  CHECK(c.sn[0] == Approx(1e6 - law.kn * dun));
  CHECK(c.fz[0] == Approx((1e6 - law.kn * dun) * c.area[0]));
  CHECK(c.gap[0] == Approx(-1e6 / law.kn + dun));
  CHECK(c.state[0] == ContactState::unbonded);
}

TEST_CASE("contact_pass: the same bits for any split of the faces into ranges", "[kernels][fast]") {
  // A strip of faces with 1..5 twin pairs each, crossing several chunks of the law.
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<double> x, y, z, dux, duy, duz;
  std::vector<std::uint32_t> contact_offsets{0}, triangle_offsets{0}, ta0, ta1, ta2, tb0, tb1, tb2,
      a, b;
  std::vector<double> nx, ny, nz;
  const std::size_t faces = 60;
  for (std::size_t f = 0; f < faces; ++f) {
    const std::uint32_t first = static_cast<std::uint32_t>(x.size());
    for (int i = 0; i < 6; ++i) {  // 3 corners on A, their twins on B
      x.push_back(1e-3 * (f + (i % 3 == 1)));
      y.push_back(1e-3 * (i % 3 == 2));
      z.push_back(0.0);
      dux.push_back(1e-9 * u(rng));
      duy.push_back(1e-9 * u(rng));
      duz.push_back(1e-9 * u(rng));
    }
    ta0.push_back(first);
    ta1.push_back(first + 1);
    ta2.push_back(first + 2);
    tb0.push_back(first + 3);
    tb1.push_back(first + 4);
    tb2.push_back(first + 5);
    triangle_offsets.push_back(static_cast<std::uint32_t>(ta0.size()));
    const int pairs = 1 + static_cast<int>(f % 5);
    for (int k = 0; k < pairs; ++k) {
      a.push_back(first + static_cast<std::uint32_t>(k % 3));
      b.push_back(first + 3 + static_cast<std::uint32_t>(k % 3));
    }
    contact_offsets.push_back(static_cast<std::uint32_t>(a.size()));
    nx.push_back(0.0);
    ny.push_back(0.0);
    nz.push_back(1.0);
  }
  Columns whole(a.size()), split(a.size());
  std::vector<double> nx2 = nx, ny2 = ny, nz2 = nz;
  const FaceContactView vw{x,
                           y,
                           z,
                           dux,
                           duy,
                           duz,
                           contact_offsets,
                           triangle_offsets,
                           ta0,
                           ta1,
                           ta2,
                           tb0,
                           tb1,
                           tb2,
                           nx,
                           ny,
                           nz,
                           a,
                           b,
                           whole.view(),
                           law};
  const FaceContactView vs{x,
                           y,
                           z,
                           dux,
                           duy,
                           duz,
                           contact_offsets,
                           triangle_offsets,
                           ta0,
                           ta1,
                           ta2,
                           tb0,
                           tb1,
                           tb2,
                           nx2,
                           ny2,
                           nz2,
                           a,
                           b,
                           split.view(),
                           law};
  face_contact_pass<true>(vw, 0, faces);
  face_contact_pass<true>(vs, 17, faces);
  face_contact_pass<true>(vs, 0, 17);
  auto same = [](const std::vector<double>& p, const std::vector<double>& q) {
    return std::memcmp(p.data(), q.data(), p.size() * sizeof(double)) == 0;
  };
  CHECK(same(whole.sn, split.sn));
  CHECK(same(whole.tx, split.tx));
  CHECK(same(whole.fz, split.fz));
  CHECK(same(whole.magnitude, split.magnitude));
  CHECK(same(nx, nx2));
  CHECK(same(nz, nz2));
}

TEST_CASE("contact_pass: each sub-contact's own stiffnesses, and the same bits as the law's",
          "[kernels][fast]") {
  // One chunk of intact sub-contacts with random increments, passed three ways: with the law's
  // stiffnesses, with columns that hold the law's (same bits), and with stiffnesses of their own
  // (each as contact_update with its own ContactLawParams).
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const std::size_t n = contact_chunk;
  ContactChunk k;
  std::vector<Eigen::Vector3d> increments(n);
  for (std::size_t j = 0; j < n; ++j) {
    k.nx[j] = 0.0;
    k.ny[j] = 0.0;
    k.nz[j] = 1.0;
    k.wx[j] = k.wy[j] = k.wz[j] = k.inverse[j] = 0.0;
    increments[j] = 2e-7 * Eigen::Vector3d(u(rng), u(rng), u(rng));
    k.ux[j] = increments[j].x();
    k.uy[j] = increments[j].y();
    k.uz[j] = increments[j].z();
    k.state[j] = 0.0;
  }
  Columns plain(n), same(n), own(n);
  std::vector<double> kn_same(n, law.kn), ks_same(n, law.ks), kn_own(n), ks_own(n);
  for (std::size_t j = 0; j < n; ++j) {
    kn_own[j] = law.kn * (0.5 + static_cast<double>(j) / n);
    ks_own[j] = law.ks * (1.5 - static_cast<double>(j) / n);
  }
  ContactChunk k2 = k, k3 = k;
  contact_chunk_pass<true>(plain.view(), law, 0, n, k);
  ContactColumns vs = same.view();
  vs.kn = kn_same;
  vs.ks = ks_same;
  contact_chunk_pass<true>(vs, law, 0, n, k2);
  ContactColumns vo = own.view();
  vo.kn = kn_own;
  vo.ks = ks_own;
  contact_chunk_pass<true>(vo, law, 0, n, k3);
  int broke = 0;
  for (std::size_t j = 0; j < n; ++j) {
    INFO("sub-contact " << j);
    CHECK(std::memcmp(&same.sn[j], &plain.sn[j], sizeof(double)) == 0);
    CHECK(std::memcmp(&same.tx[j], &plain.tx[j], sizeof(double)) == 0);
    CHECK(std::memcmp(&same.fz[j], &plain.fz[j], sizeof(double)) == 0);
    CHECK(same.event[j] == plain.event[j]);
    ContactStress s;
    s.tensile_strength = 5e6;
    s.cohesion = 20e6;
    s.tan_friction = std::tan(0.47);
    s.tan_residual_friction = std::tan(0.1);
    const Eigen::Vector3d n3(0, 0, 1);
    const ContactEvent e =
        contact_update(ContactLawParams{kn_own[j], ks_own[j]}, n3, n3, increments[j], s);
    broke += e != ContactEvent::none;
    CHECK(own.event[j] == static_cast<std::uint8_t>(e));
    CHECK(own.sn[j] == Approx(s.sn).margin(1e-6));
    CHECK(own.tx[j] == Approx(s.ts.x()).margin(1e-6));
    CHECK(own.ty[j] == Approx(s.ts.y()).margin(1e-6));
  }
  // Some broke and some held: the stiffness decides which.
  CHECK(broke > 0);
  CHECK(broke < static_cast<int>(n));
}
