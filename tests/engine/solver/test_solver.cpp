// Tests of engine/solver: stage graph, executors, thread determinism, run-time checks, validation.

#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <tuple>

#include "engine/core/diagnostics.hpp"
#include "engine/geometry/tessellation.hpp"
#include "engine/geometry/zoning.hpp"
#include "engine/model/model.hpp"
#include "engine/solver/solver.hpp"
#include "engine/solver/step_graph.hpp"
#include "kernels/contact_law.hpp"
#include "kernels/grid_point.hpp"
#include "kernels/tetrahedron.hpp"
#include "tests/support/shapes.hpp"

#include <Eigen/Eigenvalues>
#include "tests/support/bits.hpp"

using namespace gbm;

namespace {

model::Model small_model(int grains = 40) {
  return test::small_box(grains);
}
using test::platens;

using gbm::test::same_bits;

}  // namespace

TEST_CASE("The cycle's stage graph runs zones and sub-contacts concurrently", "[solver][fast]") {
  model::Model m = small_model();
  solver::Solver s(m, solver::Settings{}, platens(-1e-9));
  const std::string dot = s.graph_dot();
  // Without contact search there is no broad phase at all. zones (s0) and sub_contacts (s1) both
  // lead to grid_points (s2), which leads to checks (s3) and ratios (s4); there is no edge
  // between zones and sub_contacts.
  CHECK(dot.find("broad_phase") == std::string::npos);
  CHECK(dot.find("s0 [label=\"zones\"]") != std::string::npos);
  CHECK(dot.find("s4 [label=\"ratios\"]") != std::string::npos);
  CHECK(dot.find("s0 -> s2") != std::string::npos);
  CHECK(dot.find("s1 -> s2") != std::string::npos);
  CHECK(dot.find("s2 -> s3") != std::string::npos);
  CHECK(dot.find("s2 -> s4") != std::string::npos);
  CHECK(dot.find("s0 -> s1") == std::string::npos);
}

TEST_CASE("With contact search the broad phase leads to the sub-contacts, not to the zones",
          "[solver][fast]") {
  geometry::SpecimenSpec spec;
  spec.domain.kind = geometry::DomainKind::box;
  spec.domain.box_size = Eigen::Vector3d(0.005, 0.005, 0.01);
  spec.grains.count = 20;
  spec.grains.morphology.iterations = 4;
  const geometry::Mesh mesh = geometry::zone_tessellation(geometry::tessellate(spec), spec.zoning);
  model::Model m = model::build_model(mesh, model::Material{});
  solver::Settings settings;
  settings.contact_search = true;
  solver::Solver s(m, settings, platens(-1e-9), &mesh);
  const std::string dot = s.graph_dot();
  CHECK(dot.find("s0 [label=\"broad_phase\"]") != std::string::npos);
  CHECK(dot.find("s0 -> s2") != std::string::npos);  // broad_phase -> sub_contacts
  CHECK(dot.find("s0 -> s1") == std::string::npos);  // not -> zones
  CHECK(dot.find("s1 -> s3") != std::string::npos);  // zones -> grid_points
}

TEST_CASE("Stages a cycle does not need do not run: ratios only on the cycles that measure",
          "[solver][fast]") {
  model::Model m = small_model();
  solver::Solver s(m, solver::Settings{}, platens(-1e-9));
  s.cycle(25);       // measures once, on its last cycle
  s.cycle(1);        // measures
  s.solve(0.0, 30);  // cycles in tens: measures 3 times
  for (const auto& stage : s.stage_times()) {
    INFO(stage.name);
    if (stage.name == "ratios") {
      CHECK(stage.runs == 5);
    } else {
      CHECK(stage.runs == 56);
    }
  }
}

TEST_CASE("A step graph rejects concurrent stages that write the same data", "[solver][fast]") {
  std::vector<solver::Stage> ok{{"a", [] {}, {"x"}, {"y"}, {}}, {"b", [] {}, {"y"}, {"z"}, {}}};
  solver::StepGraph chain(ok);
  REQUIRE(chain.edges().size() == 1);
  CHECK(chain.edges()[0] == std::make_pair<std::size_t, std::size_t>(0, 1));
  // Two stages writing the same data are ordered (an edge), never concurrent.
  std::vector<solver::Stage> both{{"a", [] {}, {}, {"y"}, {}}, {"b", [] {}, {}, {"y"}, {}}};
  solver::StepGraph ordered(both);
  CHECK(ordered.edges().size() == 1);
}

TEST_CASE("A step graph counts the runs and time of each stage, skipping inactive ones",
          "[solver][fast]") {
  bool on = false;
  long work = 0;
  std::vector<solver::Stage> stages{
      {"always", [&work] { ++work; }, {}, {"x"}, {}},
      {"sometimes", [&work] { work += 100; }, {"x"}, {"y"}, [&on] { return on; }}};
  solver::StepGraph g(stages);
  g.run_serial();
  g.run_graph();
  on = true;
  g.run_graph();
  CHECK(work == 103);
  REQUIRE(g.stage_runs().size() == 2);
  CHECK(g.stage_runs()[0] == 3);
  CHECK(g.stage_runs()[1] == 1);
  CHECK(g.stage_seconds()[0] >= 0.0);
  CHECK(g.stage_seconds()[1] >= 0.0);
}

TEST_CASE("Cycling is bit-identical for the serial executor, 1, 2 and 3 threads",
          "[solver][fast]") {
  // 300 grains: about 10,000 zones and 8,000 sub-contacts, several blocks of every pass, loaded
  // fast enough to break bonds, so that failures and the broken-contact law are compared too.
  struct Run {
    model::Model m;
    std::vector<solver::Failure> failures;
    double ratio = 0;
    Eigen::Vector3d top = Eigen::Vector3d::Zero();
  };
  auto run = [](bool serial, int threads) {
    Run r{small_model(300), {}, 0, Eigen::Vector3d::Zero()};
    solver::Settings settings;
    settings.serial = serial;
    settings.threads = threads;
    solver::Solver s(r.m, settings, platens(-4e-8));
    for (int k = 0; k < 8; ++k) s.cycle(50);
    r.failures = s.failures();
    r.ratio = s.max_ratio();
    r.top = s.boundary_force(geometry::Boundary::top);
    return r;
  };
  const Run serial = run(true, 1);
  REQUIRE(serial.m.zones.size() > 4 * 2048);
  REQUIRE(serial.failures.size() > 20);
  for (const int threads : {1, 2, 3}) {
    INFO(threads << " threads");
    const Run other = run(false, threads);
    CHECK(same_bits(serial.m.points.x, other.m.points.x));
    CHECK(same_bits(serial.m.points.z, other.m.points.z));
    CHECK(same_bits(serial.m.points.vz, other.m.points.vz));
    CHECK(same_bits(serial.m.points.fz, other.m.points.fz));
    CHECK(same_bits(serial.m.zones.szz, other.m.zones.szz));
    CHECK(same_bits(serial.m.zones.sxy, other.m.zones.sxy));
    CHECK(same_bits(serial.m.contacts.sn, other.m.contacts.sn));
    CHECK(same_bits(serial.m.contacts.tx, other.m.contacts.tx));
    CHECK(same_bits(serial.m.contact_faces.nx, other.m.contact_faces.nx));
    CHECK(serial.ratio == other.ratio);
    CHECK(serial.top == other.top);
    REQUIRE(serial.failures.size() == other.failures.size());
    for (std::size_t i = 0; i < serial.failures.size(); ++i) {
      CHECK(serial.failures[i].sub_contact == other.failures[i].sub_contact);
      CHECK(serial.failures[i].cycle == other.failures[i].cycle);
    }
  }
  // The loading did something.
  double largest = 0.0;
  for (double v : serial.m.zones.szz) largest = std::max(largest, std::abs(v));
  CHECK(largest > 0.0);
}

TEST_CASE("Compression between platens relaxes towards equilibrium", "[solver][fast]") {
  model::Model m = small_model();
  solver::Solver s(m, solver::Settings{}, platens(-1e-8));
  s.cycle(200);
  s.set_velocity(geometry::Boundary::top, 2, 0.0);
  const solver::SolveResult r = s.solve(1e-5, 20000);
  INFO("max ratio " << r.max_ratio << " after " << r.cycles << " cycles");
  CHECK(r.converged);
  // Top and bottom reactions balance; the top pushes down on the specimen.
  const Eigen::Vector3d top = s.boundary_force(geometry::Boundary::top);
  const Eigen::Vector3d bottom = s.boundary_force(geometry::Boundary::bottom);
  CHECK(top.z() < 0);
  CHECK(top.z() == Approx(-bottom.z()).epsilon(1e-3));
}

TEST_CASE("A break forced from outside the law leaves the sub-contact as the law's own break does",
          "[solver][fast]") {
  // Solver::break_sub_contact (corrosion's breaks) and the contact law share one rule
  // (kernels::break_bond): the same state, strengths, friction and stresses.
  model::Model m = small_model(10);
  solver::Solver s(m, solver::Settings{}, platens(-1e-8));
  s.cycle(200);
  auto& c = m.contacts;
  // Three intact sub-contacts with set stresses: compressed and sheared past its residual
  // friction, compressed within it, and in tension.
  const double sn[3] = {4e6, 4e6, -2e6};
  const double tx[3] = {3e6, 1e5, 1e6};
  const model::ContactState mode[3] = {model::ContactState::broken_shear,
                                       model::ContactState::broken_shear,
                                       model::ContactState::broken_tension};
  for (std::uint32_t i = 0; i < 3; ++i) {
    REQUIRE(c.state[i] == model::ContactState::intact);
    c.sn[i] = sn[i];
    c.tx[i] = tx[i];
    c.ty[i] = -0.5 * tx[i];
    c.tz[i] = 0.25 * tx[i];
    kernels::ContactStress law;
    law.sn = c.sn[i];
    law.ts = Eigen::Vector3d(c.tx[i], c.ty[i], c.tz[i]);
    law.tensile_strength = c.tensile_strength[i];
    law.cohesion = c.cohesion[i];
    law.tan_friction = c.tan_friction[i];
    law.tan_residual_friction = c.tan_residual[i];
    law.state = c.state[i];
    kernels::break_bond(law, mode[i]);
    s.break_sub_contact(i, mode[i]);
    INFO("sub-contact " << i);
    CHECK(c.state[i] == mode[i]);
    CHECK(c.tensile_strength[i] == 0.0);
    CHECK(c.cohesion[i] == 0.0);
    CHECK(c.tan_friction[i] == c.tan_residual[i]);
    CHECK(c.sn[i] == Approx(law.sn).margin(1e-9));
    CHECK(c.tx[i] == Approx(law.ts.x()).margin(1e-9));
    CHECK(c.ty[i] == Approx(law.ts.y()).margin(1e-9));
    CHECK(c.tz[i] == Approx(law.ts.z()).margin(1e-9));
    CHECK(c.failure_cycle[i] == s.cycles());
  }
  // The physics of the rule: a tensile crack carries nothing; a shear crack keeps its
  // compression, its shear capped at sn tan(phi_r) where it was above, untouched where below.
  CHECK(c.sn[2] == 0.0);
  CHECK(std::hypot(c.tx[2], c.ty[2], c.tz[2]) == 0.0);
  CHECK(c.sn[0] == 4e6);
  CHECK(std::hypot(c.tx[0], c.ty[0], c.tz[0]) == Approx(4e6 * c.tan_residual[0]).epsilon(1e-12));
  CHECK(c.tx[1] == 1e5);
  CHECK(s.failures().size() == 3);
}

TEST_CASE("The measured mass bound is the largest eigenvalue of diag(k)^-1 K", "[solver][fast]") {
  // Two bonded grains: the dense stiffness of their zones (tetrahedron.hpp's reference functions)
  // and twin-pair springs kn n n^T + ks (I - n n^T) per unit area, against the solver's Lanczos
  // estimate; and masses scaled to it.
  model::Model m = small_model(2);
  const std::size_t np = m.points.size();
  const auto n = static_cast<Eigen::Index>(3 * np);
  const double bulk = kernels::bulk_modulus(m.material.grain.young, m.material.grain.poisson);
  const double shear = kernels::shear_modulus(m.material.grain.young, m.material.grain.poisson);
  Eigen::MatrixXd k = Eigen::MatrixXd::Zero(n, n);
  std::vector<double> nodal(np, 0.0);
  for (std::size_t z = 0; z < m.zones.size(); ++z) {
    const std::uint32_t q[4] = {m.zones.n0[z], m.zones.n1[z], m.zones.n2[z], m.zones.n3[z]};
    std::array<Eigen::Vector3d, 4> p;
    for (int l = 0; l < 4; ++l) p[l] = {m.points.x[q[l]], m.points.y[q[l]], m.points.z[q[l]]};
    kernels::TetGradients t;
    REQUIRE(kernels::tet_gradients(p, t));
    const auto kz = kernels::zone_stiffness_contribution(t, bulk, shear);
    for (int l = 0; l < 4; ++l) nodal[q[l]] += kz[l];
    for (int b = 0; b < 4; ++b) {
      for (int j = 0; j < 3; ++j) {
        std::array<Eigen::Vector3d, 4> du;
        for (auto& d : du) d.setZero();
        du[b][j] = 1.0;
        Eigen::Matrix3d strain, spin, stress = Eigen::Matrix3d::Zero();
        kernels::strain_rotation_increment(t, du, strain, spin);
        kernels::stress_update(stress, strain, spin, bulk, shear);
        std::array<Eigen::Vector3d, 4> f;
        kernels::nodal_forces(t, stress, f);
        for (int a = 0; a < 4; ++a)
          for (int i = 0; i < 3; ++i) k(3 * q[a] + i, 3 * q[b] + j) -= f[a][i];
      }
    }
  }
  const auto& c = m.contacts;
  const double kn = m.material.contact.normal_stiffness, ks = m.material.contact.shear_stiffness;
  REQUIRE(c.size() > 0);
  for (std::size_t i = 0; i < c.size(); ++i) {
    const std::array<double, 3> normal = m.contact_normal(i);
    const Eigen::Vector3d nn(normal[0], normal[1], normal[2]);
    const Eigen::Matrix3d spring =
        c.area[i] *
        (kn * nn * nn.transpose() + ks * (Eigen::Matrix3d::Identity() - nn * nn.transpose()));
    const std::uint32_t ends[2] = {c.a[i], c.b0[i]};
    for (int r = 0; r < 2; ++r)
      for (int q = 0; q < 2; ++q)
        k.block<3, 3>(3 * ends[r], 3 * ends[q]) += (r == q ? 1.0 : -1.0) * spring;
    nodal[c.a[i]] += std::max(kn, ks) * c.area[i];
    nodal[c.b0[i]] += std::max(kn, ks) * c.area[i];
  }
  Eigen::VectorXd root(n);
  for (Eigen::Index i = 0; i < n; ++i)
    root[i] = 1.0 / std::sqrt(nodal[static_cast<std::size_t>(i / 3)]);
  const Eigen::MatrixXd a = root.asDiagonal() * k * root.asDiagonal();
  const double exact = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(a, Eigen::EigenvaluesOnly)
                           .eigenvalues()
                           .maxCoeff();
  solver::Settings settings;
  settings.mass_bound = solver::MassBound::measured;
  solver::Solver s(m, settings, {});
  INFO("dense " << exact << ", Lanczos " << s.scaled_eigenvalue(60));
  CHECK(exact < 4.0);  // the worst-case bound holds
  CHECK(s.scaled_eigenvalue(60) == Approx(exact).epsilon(1e-6));
  // The masses are scaled to the measured value with its margin of 10 %: m = (lambda / 2) k
  // (at the default safety 0.5, where the worst case gives m = 2 k).
  CHECK(s.eigenvalue_bound() == Approx(1.1 * exact).epsilon(1e-3));
  for (std::size_t i = 0; i < np; ++i)
    CHECK(m.points.mass[i] == Approx(0.5 * s.eigenvalue_bound() * nodal[i]).epsilon(1e-9));
}

TEST_CASE("Impossible parameters are rejected before cycling", "[solver][fast]") {
  model::Model m = small_model(10);
  m.material.grain.poisson = 0.5;
  m.material.contact.normal_stiffness = -1;
  solver::Settings settings;
  settings.damping = 1.0;
  try {
    solver::Solver s(m, settings, {});
    FAIL("no error");
  } catch (const InputError& e) {
    std::vector<std::string> keys;
    for (const auto& d : e.diagnostics()) keys.push_back(d.key);
    CHECK(std::find(keys.begin(), keys.end(), "material.grain.poisson") != keys.end());
    CHECK(std::find(keys.begin(), keys.end(), "material.contact.normal_stiffness") != keys.end());
    CHECK(std::find(keys.begin(), keys.end(), "solver.damping") != keys.end());
    for (const auto& d : e.diagnostics()) {
      CHECK(!d.range.empty());
      CHECK(!d.value.empty());
    }
  }
}

TEST_CASE(
    "A damping set between cycles is checked as the settings' is, and leaves the solver as it was "
    "when refused",
    "[solver][fast]") {
  model::Model m = small_model(10);
  solver::Solver s(m, solver::Settings{}, platens(-1e-8));
  const double load = s.damping();
  for (const double bad : {0.005, 1.0, -0.1, std::nan("")}) {
    INFO("damping " << bad);
    try {
      s.set_damping(bad);
      FAIL("not refused");
    } catch (const InputError& e) {
      REQUIRE_FALSE(e.diagnostics().empty());
      CHECK(e.diagnostics().front().key == "solver.damping");
    }
    CHECK(s.damping() == load);
  }
  s.set_damping(0.9);
  CHECK(s.damping() == 0.9);
  // Cycled at 0.9 the model moves otherwise than at the load's damping.
  model::Model other = small_model(10);
  solver::Solver t(other, solver::Settings{}, platens(-1e-8));
  s.cycle(50);
  t.cycle(50);
  CHECK(m.points.z != other.points.z);
}

TEST_CASE("A runaway stops the run with an error naming the grid point and the cycle",
          "[solver][fast]") {
  model::Model m = small_model(10);
  solver::Solver s(m, solver::Settings{}, platens(-1.0));  // 1 m per step: far beyond any zone
  try {
    s.cycle(5);
    FAIL("no error");
  } catch (const solver::SolverError& e) {
    const std::string what = e.what();
    CHECK(what.find("cycle 1") != std::string::npos);
    CHECK(what.find("grid point") != std::string::npos);
  }
}

namespace {

/// Two 2.5 mm cubes stacked in z with a gap of 0.05 mm between them, fan-zoned.
geometry::Mesh separated_cubes() {
  geometry::SpecimenSpec spec;
  spec.domain.kind = geometry::DomainKind::polyhedra;
  const double e = 0.0025;
  const double gap = 0.00005;
  for (int k = 0; k < 2; ++k) {
    geometry::ConvexPolyhedronSpec cube;
    const double z0 = k * (e + gap);
    // The upper cube is shifted by a quarter edge in x and y, so that its lower corners lie over
    // the inside of the lower cube's top face (a corner exactly over the rim of the other face is
    // found or missed by the nanometres the cube bulges under its load).
    const double shift = k * 0.25 * e;
    for (int c = 0; c < 8; ++c) {
      cube.vertices.emplace_back(shift + (c & 1) * e, shift + ((c >> 1) & 1) * e,
                                 z0 + ((c >> 2) & 1) * e);
    }
    spec.domain.polyhedra.push_back(cube);
  }
  return geometry::zone_tessellation(geometry::tessellate(spec), spec.zoning);
}

}  // namespace

TEST_CASE("With contact search, grains that were apart come into contact and push back",
          "[solver][fast]") {
  const geometry::Mesh mesh = separated_cubes();
  auto press = [&mesh](bool search) {
    model::Model m = model::build_model(mesh, model::Material{});
    REQUIRE(m.contacts.size() == 0);  // nothing shared: no bonded sub-contacts
    solver::Settings settings;
    settings.contact_search = search;
    settings.skin = 2e-5;
    settings.contact_gap = 1e-5;
    using geometry::Boundary;
    using solver::Drive;
    solver::Solver s(m, settings,
                     {{Boundary::bottom, 0, Drive::fixed, 0},
                      {Boundary::bottom, 1, Drive::fixed, 0},
                      {Boundary::bottom, 2, Drive::fixed, 0},
                      {Boundary::top, 0, Drive::fixed, 0},
                      {Boundary::top, 1, Drive::fixed, 0},
                      {Boundary::top, 2, Drive::velocity, -1e-7}},
                     &mesh);
    s.cycle(600);  // the top moves down 0.06 mm: it closes the 0.05 mm gap
    s.set_velocity(Boundary::top, 2, 0.0);
    s.solve(1e-5, 20000);
    return std::make_tuple(m.contacts.size(), s.boundary_force(Boundary::top).z(),
                           s.boundary_force(Boundary::bottom).z(), s.contact_searches());
  };
  const auto [contacts, top, bottom, searches] = press(true);
  INFO("contacts " << contacts << ", top " << top << " N, bottom " << bottom << " N, searches "
                   << searches);
  CHECK(searches > 1);
  CHECK(contacts > 0);
  // The overlap of about 0.01 mm is held by the unbonded contacts: the platens push on the
  // specimen.
  CHECK(top < -1.0);
  CHECK(bottom == Approx(-top).epsilon(1e-3));
  // Without contact search the cubes pass through each other: no force.
  const auto [none, top_free, bottom_free, no_search] = press(false);
  CHECK(none == 0);
  CHECK(no_search == 0);
  CHECK(std::abs(top_free) < 1e-6 * std::abs(top));
}

TEST_CASE("Contact search through the solver is the same at 1, 2 and 3 threads", "[solver][fast]") {
  // 300 grains: the first search gives unbonded sub-contacts wherever grains touch only along an
  // edge or at a vertex, over hundreds of grain pairs; loading then moves points past skin / 2.
  geometry::SpecimenSpec spec;
  spec.domain.kind = geometry::DomainKind::box;
  spec.domain.box_size = Eigen::Vector3d(0.005, 0.005, 0.01);
  spec.grains.count = 300;
  spec.grains.morphology.iterations = 4;
  const geometry::Mesh mesh = geometry::zone_tessellation(geometry::tessellate(spec), spec.zoning);
  auto run = [&mesh](bool serial, int threads) {
    model::Model m = model::build_model(mesh, model::Material{});
    solver::Settings settings;
    settings.serial = serial;
    settings.threads = threads;
    settings.contact_search = true;
    settings.skin = 2e-6;
    settings.contact_gap = 2e-6;
    solver::Solver s(m, settings, platens(-5e-8), &mesh);
    s.cycle(300);
    return std::make_pair(std::move(m), s.contact_searches());
  };
  const auto [serial, searches] = run(true, 1);
  const std::size_t bonded = mesh.pair_front.size();
  INFO("sub-contacts " << serial.contacts.size() << " (bonded " << bonded << "), searches "
                       << searches);
  REQUIRE(serial.contacts.size() > bonded + 100);
  REQUIRE(searches > 1);
  for (const int threads : {1, 2, 3}) {
    INFO(threads << " threads");
    const auto [other, other_searches] = run(false, threads);
    CHECK(other_searches == searches);
    CHECK(other.contacts.a == serial.contacts.a);
    CHECK(other.contacts.b0 == serial.contacts.b0);
    CHECK(other.contacts.b2 == serial.contacts.b2);
    CHECK(same_bits(other.contacts.w1, serial.contacts.w1));
    CHECK(same_bits(other.contacts.area, serial.contacts.area));
    CHECK(same_bits(other.contacts.sn, serial.contacts.sn));
    CHECK(same_bits(other.points.z, serial.points.z));
  }
}

TEST_CASE("Contact search needs a mesh and a positive skin", "[solver][fast]") {
  const geometry::Mesh mesh = separated_cubes();
  model::Model m = model::build_model(mesh, model::Material{});
  solver::Settings settings;
  settings.contact_search = true;
  settings.skin = 0.0;
  CHECK_THROWS_AS(solver::Solver(m, settings, {}, &mesh), InputError);
  settings.skin = 1e-5;
  settings.contact_gap = 3e-5;  // more than 2 skin
  CHECK_THROWS_AS(solver::Solver(m, settings, {}, &mesh), InputError);
  settings.contact_gap = 1e-5;
  CHECK_THROWS_AS(solver::Solver(m, settings, {}, nullptr), InputError);
  CHECK_NOTHROW(solver::Solver(m, settings, {}, &mesh));
}

TEST_CASE("The reaction of a set of driven grid points sums their boundary forces",
          "[solver][fast]") {
  model::Model m = small_model();
  solver::Solver s(m, solver::Settings{}, platens(-2e-9));
  s.cycle(200);
  std::vector<std::uint32_t> top, bottom, all;
  const std::uint8_t top_bit = 1u << static_cast<unsigned>(geometry::Boundary::top);
  const std::uint8_t bottom_bit = 1u << static_cast<unsigned>(geometry::Boundary::bottom);
  for (std::uint32_t i = 0; i < m.points.size(); ++i) {
    if (m.points.boundary[i] & top_bit) top.push_back(i);
    if (m.points.boundary[i] & bottom_bit) bottom.push_back(i);
    all.push_back(i);
  }
  const Eigen::Vector3d t = s.reaction(top);
  const Eigen::Vector3d expected = s.boundary_force(geometry::Boundary::top);
  REQUIRE(expected.z() < 0);  // the platen pushes the specimen down
  CHECK((t - expected).norm() <= 1e-9 * expected.norm());
  // Free points add nothing: the sum over all points is that of both platens.
  const Eigen::Vector3d both = s.reaction(top) + s.reaction(bottom);
  CHECK((s.reaction(all) - both).norm() <= 1e-9 * expected.norm());
  const std::vector<std::uint32_t> bad{static_cast<std::uint32_t>(m.points.size())};
  CHECK_THROWS_AS(s.reaction(bad), InputError);
}

TEST_CASE("A cycle's compulsory traffic is the sum of its passes', and a measuring cycle's is more",
          "[solver][fast]") {
  model::Model m = small_model();
  solver::Solver s(m, solver::Settings{}, platens(-1e-8));
  for (const bool measured : {false, true}) {
    const solver::PassBytes b = s.bytes_per_pass(measured);
    CHECK(b.zones + b.sub_contacts + b.grid_points == s.bytes_per_cycle(measured));
    // A zone reads at least its four corner indices and its six stresses.
    const double per_zone = static_cast<double>(b.zones) / static_cast<double>(m.zones.size());
    CHECK(per_zone >= 4 * 4 + 6 * 8);
    CHECK(per_zone < 1000);
    CHECK(b.sub_contacts > 0);
    // A grid point reads at least its position and writes its increment (3 + 3 doubles).
    CHECK(static_cast<double>(b.grid_points) / static_cast<double>(m.points.size()) >= 6 * 8);
  }
  const solver::PassBytes plain = s.bytes_per_pass(false), measuring = s.bytes_per_pass(true);
  CHECK(measuring.zones > plain.zones);  // the force norms of Eq. 9
  CHECK(measuring.sub_contacts > plain.sub_contacts);
  CHECK(measuring.grid_points >= plain.grid_points);
}
