// Tests of the solver's follower pressure (Solver::set_pressure, engine/solver/pressure.cpp):
// thread determinism, checkpoints, the loads it adds, and its refusals.

#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>

#include "engine/core/diagnostics.hpp"
#include "engine/core/state.hpp"
#include "engine/geometry/tessellation.hpp"
#include "engine/geometry/zoning.hpp"
#include "engine/model/model.hpp"
#include "engine/solver/solver.hpp"
#include "tests/support/bits.hpp"

using namespace gbm;
using geometry::Boundary;

namespace {

struct Specimen {
  geometry::Mesh mesh;
  model::Model m;
};

/// A bonded Laguerre box of `grains` grains, fan-zoned, with its mesh.
Specimen box_specimen(int grains) {
  geometry::SpecimenSpec spec;
  spec.domain.kind = geometry::DomainKind::box;
  spec.domain.box_size = Eigen::Vector3d(0.005, 0.005, 0.01);
  spec.grains.count = grains;
  spec.grains.morphology.iterations = 4;
  Specimen s;
  s.mesh = geometry::zone_tessellation(geometry::tessellate(spec), spec.zoning);
  s.m = model::build_model(s.mesh, model::Material{});
  return s;
}

std::uint8_t bits(std::initializer_list<Boundary> tags) {
  std::uint8_t b = 0;
  for (const Boundary t : tags) b |= static_cast<std::uint8_t>(1u << static_cast<unsigned>(t));
  return b;
}

const std::uint8_t sides =
    bits({Boundary::x_min, Boundary::x_max, Boundary::y_min, Boundary::y_max});

/// The bottom held in z; the four sides and the top under pressure.
std::vector<solver::BoundaryCondition> bottom_held() {
  return {{Boundary::bottom, 2, solver::Drive::fixed, 0.0}};
}

using gbm::test::same_bits;

/// Ramps the pressure to `p` over `cycles` cycles, a step every cycle.
void ramp(solver::Solver& s, double p, long cycles) {
  for (long k = 1; k <= cycles; ++k) {
    s.set_pressure_value(p * static_cast<double>(k) / static_cast<double>(cycles));
    s.cycle(1);
  }
}

}  // namespace

TEST_CASE("The surface's triangles face outwards and close the specimen", "[solver][fast]") {
  const Specimen s = box_specimen(60);
  const auto all = geometry::surface_triangles(
      s.mesh, static_cast<std::uint8_t>(sides | bits({Boundary::top, Boundary::bottom})));
  const auto side = geometry::surface_triangles(s.mesh, sides);
  REQUIRE(side.size() > 50);
  REQUIRE(all.size() > side.size());
  model::Model m = s.m;
  solver::Solver solver(m, solver::Settings{}, {});
  const double p = 1e6;
  solver.set_pressure(all, p);
  // A closed surface: no net force (to rounding, against p times one face's area).
  CHECK(solver.pressure_force().norm() < 1e-9 * p * 0.005 * 0.01);
  // The four sides alone: still none (opposite sides cancel); point_load stays set_point_load's.
  solver.set_pressure(side, p);
  CHECK(solver.pressure_force().norm() < 1e-9 * p * 0.005 * 0.01);
  for (std::uint32_t i = 0; i < m.points.size(); ++i) CHECK(solver.point_load(i).norm() == 0.0);
  // The top alone: p times its area, downwards.
  solver.set_pressure(geometry::surface_triangles(s.mesh, bits({Boundary::top})), p);
  const Eigen::Vector3d top = solver.pressure_force();
  CHECK(top.z() == Approx(-p * 0.005 * 0.005).epsilon(1e-9));
  CHECK(std::abs(top.x()) < 1e-9 * p * 0.005 * 0.005);
}

TEST_CASE(
    "Cycling under a follower pressure is bit-identical for the serial executor, 1 and 2 "
    "threads",
    "[solver][fast]") {
  struct Run {
    model::Model m;
    Eigen::Vector3d bottom;
  };
  auto run = [](bool serial, int threads) {
    Specimen s = box_specimen(300);
    solver::Settings settings;
    settings.serial = serial;
    settings.threads = threads;
    solver::Solver solver(s.m, settings, bottom_held());
    solver.set_pressure(geometry::surface_triangles(
                            s.mesh, static_cast<std::uint8_t>(sides | bits({Boundary::top}))),
                        0.0);
    ramp(solver, 20e6, 300);
    solver.cycle(100);
    return Run{std::move(s.m), solver.boundary_force(Boundary::bottom)};
  };
  const Run serial = run(true, 1);
  for (const int threads : {1, 2}) {
    INFO(threads << " threads");
    const Run other = run(false, threads);
    CHECK(same_bits(serial.m.points.x, other.m.points.x));
    CHECK(same_bits(serial.m.points.y, other.m.points.y));
    CHECK(same_bits(serial.m.points.z, other.m.points.z));
    CHECK(same_bits(serial.m.zones.sxx, other.m.zones.sxx));
    CHECK(same_bits(serial.m.contacts.sn, other.m.contacts.sn));
    CHECK(serial.bottom == other.bottom);
  }
  // The bottom carries the top's pressure: about p times the cross-section, pushing up.
  CHECK(serial.bottom.z() > 0.5 * 20e6 * 0.005 * 0.005);
}

TEST_CASE("A checkpoint under a pressure resumes bit for bit, the pressure with it",
          "[solver][fast]") {
  const std::uint8_t loaded = static_cast<std::uint8_t>(sides | bits({Boundary::top}));
  Specimen a = box_specimen(100);
  StateBag bag;
  {
    solver::Solver s(a.m, solver::Settings{}, bottom_held());
    s.set_pressure(geometry::surface_triangles(a.mesh, loaded), 0.0);
    s.set_point_load(0, Eigen::Vector3d(0.0, 0.0, -0.5));
    ramp(s, 10e6, 100);
    model::save_state(a.m, bag);
    s.save_state(bag);
    s.cycle(150);
    CHECK(s.point_load(0).z() == -0.5);
    CHECK(s.pressure() == 10e6);
  }
  Specimen b = box_specimen(100);
  solver::Solver s(b.m, solver::Settings{}, bottom_held());
  model::load_state(b.m, bag);
  s.load_state(bag);  // sets the pressure itself
  CHECK(s.pressure() == 10e6);
  CHECK(s.point_load(0).z() == -0.5);
  s.cycle(150);
  CHECK(same_bits(a.m.points.x, b.m.points.x));
  CHECK(same_bits(a.m.points.z, b.m.points.z));
  CHECK(same_bits(a.m.zones.szz, b.m.zones.szz));
}

TEST_CASE("A scene without a pressure cycles as before: no pressure stage", "[solver][fast]") {
  Specimen s = box_specimen(40);
  solver::Solver solver(s.m, solver::Settings{}, bottom_held());
  auto names = [&] {
    std::vector<std::string> n;
    for (const auto& st : solver.stage_times()) n.push_back(st.name);
    return n;
  };
  const auto before = names();
  CHECK(std::find(before.begin(), before.end(), "pressure") == before.end());
  solver.set_pressure(geometry::surface_triangles(s.mesh, sides), 1e6);
  const auto after = names();
  CHECK(std::find(after.begin(), after.end(), "pressure") != after.end());
  // Removing it stops the loads: every point's load is its constant one again (none here).
  solver.set_pressure({}, 0.0);
  solver.cycle(2);
  CHECK(solver.pressure() == 0.0);
  CHECK(solver.pressure_force().norm() == 0.0);
}

TEST_CASE("Impossible pressures and triangles are refused", "[solver][fast]") {
  Specimen s = box_specimen(40);
  solver::Solver solver(s.m, solver::Settings{}, {});
  const std::uint32_t np = static_cast<std::uint32_t>(s.m.points.size());
  using Tri = std::array<std::uint32_t, 3>;
  CHECK_THROWS_AS(solver.set_pressure_value(1e6), InputError);  // none set
  const std::vector<Tri> outside{{0, 1, np}};
  CHECK_THROWS_AS(solver.set_pressure(outside, 1e6), InputError);
  const std::vector<Tri> twice{{0, 1, 1}};
  CHECK_THROWS_AS(solver.set_pressure(twice, 1e6), InputError);
  const std::vector<Tri> fine{{0, 1, 2}};
  CHECK_THROWS_AS(solver.set_pressure(fine, std::nan("")), InputError);
  solver.set_pressure(fine, 1e6);
  CHECK_THROWS_AS(solver.set_pressure_value(INFINITY), InputError);
}
