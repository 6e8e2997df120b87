// Tests of engine/protocols/confinement (and the triaxial UCS): the hydrostatic state's closed
// forms, thread determinism, the envelope's direction and the refusals.

#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <vector>

#include "engine/core/diagnostics.hpp"
#include "engine/geometry/tessellation.hpp"
#include "engine/geometry/zoning.hpp"
#include "engine/model/model.hpp"
#include "engine/protocols/creep.hpp"
#include "engine/protocols/ucs.hpp"
#include "io/scene.hpp"
#include "tests/support/bits.hpp"

using namespace gbm;

namespace {

struct Specimen {
  io::Scene scene;
  geometry::Mesh mesh;
};

/// apps/scenes/triaxial-small.toml and its zoned mesh.
Specimen triaxial_small() {
  io::Scene scene = io::load_scene(GBM_SCENES "/triaxial-small.toml");
  geometry::Mesh mesh =
      geometry::zone_tessellation(geometry::tessellate(scene.specimen), scene.specimen.zoning);
  return {std::move(scene), std::move(mesh)};
}

using gbm::test::same_bits;

}  // namespace

TEST_CASE(
    "The membrane is the lateral surface: its triangles face outwards and close with the "
    "ends",
    "[protocols][fast]") {
  const Specimen s = triaxial_small();
  const auto membrane = protocols::membrane_triangles(s.mesh);
  const auto top = protocols::top_triangles(s.mesh);
  REQUIRE(!membrane.empty());
  REQUIRE(!top.empty());
  const model::Model m = model::build_model(s.mesh, s.scene.material);
  // Every membrane triangle's normal points away from the axis (x = y = 0) and lies in the
  // horizontal plane (the facets are vertical).
  for (const auto& t : membrane) {
    const auto p = [&](int k) {
      return Eigen::Vector3d(m.points.x0[t[k]], m.points.y0[t[k]], m.points.z0[t[k]]);
    };
    const Eigen::Vector3d n = (p(1) - p(0)).cross(p(2) - p(0));
    const Eigen::Vector3d c = (p(0) + p(1) + p(2)) / 3.0;
    CHECK(n.x() * c.x() + n.y() * c.y() > 0.0);
    CHECK(std::abs(n.z()) < 1e-9 * n.norm());
  }
}

TEST_CASE(
    "Under hydrostatic pressure the specimen carries p laterally and axially and compacts "
    "by p / K",
    "[protocols][slow]") {
  Specimen s = triaxial_small();
  const double p = s.scene.ucs.confining.pressure;
  // The uniaxial test's E and nu give K = E / (3 (1 - 2 nu)).
  io::Scene uniaxial = s.scene;
  uniaxial.ucs.confining.pressure = 0.0;
  model::Model mu = model::build_model(s.mesh, uniaxial.material);
  protocols::Observer none;
  const protocols::UcsResult u =
      protocols::run_ucs(mu, &s.mesh, uniaxial.solver, uniaxial.ucs, none);
  REQUIRE(u.properties.valid);
  const double bulk = u.properties.young_secant / (3.0 * (1.0 - 2.0 * u.properties.poisson));
  // The triaxial test, stopped soon after the hydrostatic state.
  s.scene.ucs.max_cycles = 4000;
  model::Model m = model::build_model(s.mesh, s.scene.material);
  const protocols::UcsResult r = protocols::run_ucs(m, &s.mesh, s.scene.solver, s.scene.ucs, none);
  const protocols::HydrostaticState& h = r.hydrostatic;
  INFO("hydrostatic after " << h.cycles << " cycles (ratio " << h.ratio << "): axial "
                            << h.axial_stress * 1e-6 << " MPa, lateral " << h.lateral_stress * 1e-6
                            << " MPa, platen " << h.platen_stress * 1e-6 << " MPa; volumetric "
                            << h.volumetric_strain << " against p / K = " << p / bulk << " (K "
                            << bulk * 1e-9 << " GPa from E " << u.properties.young_secant << ", nu "
                            << u.properties.poisson << ")");
  CHECK(h.converged);
  CHECK(h.lateral_stress == Approx(p).epsilon(0.01));
  CHECK(h.platen_stress == Approx(p).epsilon(0.01));
  CHECK(h.axial_stress == Approx(p).epsilon(0.02));
  // Isotropic: the axial and lateral strains alike, to 5 %.
  CHECK(h.axial_strain == Approx(h.lateral_strain).epsilon(0.05));
  // K from the UCS's secant E and nu (over 20-50 % of its peak, with its first cracks): 5 %.
  CHECK(h.volumetric_strain == Approx(p / bulk).epsilon(0.05));
  // Nothing broke under 10 MPa of hydrostatic pressure.
  CHECK(r.series[9].front() + r.series[10].front() == 0.0);
}

TEST_CASE("Confinement raises the strength and the residual stress", "[protocols][slow]") {
  Specimen s = triaxial_small();
  auto run = [&](double p) {
    io::Scene scene = s.scene;
    scene.ucs.confining.pressure = p;
    model::Model m = model::build_model(s.mesh, scene.material);
    protocols::Observer none;
    return protocols::run_ucs(m, &s.mesh, scene.solver, scene.ucs, none);
  };
  const protocols::UcsResult u = run(0.0), t = run(10e6);
  INFO("sigma1 " << u.peak_axial_stress * 1e-6 << " -> " << t.peak_axial_stress * 1e-6
                 << " MPa; residual " << u.residual_fraction << " -> " << t.residual_fraction);
  // A friction angle above 20 degrees: sigma1 rises by more than 2 sigma3.
  CHECK(t.peak_axial_stress > u.peak_axial_stress + 2.0 * 10e6);
  CHECK(t.peak_axial_stress == Approx(t.properties.peak + 10e6));
  CHECK(t.residual_fraction > u.residual_fraction);
}

TEST_CASE("A triaxial test is bit-identical at 1 and 2 threads", "[protocols][fast]") {
  Specimen s = triaxial_small();
  s.scene.ucs.max_cycles = 3000;
  auto run = [&](int threads) {
    solver::Settings settings = s.scene.solver;
    settings.threads = threads;
    model::Model m = model::build_model(s.mesh, s.scene.material);
    protocols::Observer none;
    protocols::UcsResult r = protocols::run_ucs(m, &s.mesh, settings, s.scene.ucs, none);
    return std::pair{std::move(m), std::move(r)};
  };
  const auto [m1, r1] = run(1);
  const auto [m2, r2] = run(2);
  REQUIRE(r1.series.size() == 16);
  REQUIRE(r1.series[0].size() > 10);
  for (std::size_t c = 0; c < r1.series.size(); ++c) {
    INFO("column " << c);
    CHECK(same_bits(r1.series[c], r2.series[c]));
  }
  CHECK(same_bits(m1.points.x, m2.points.x));
  CHECK(same_bits(m1.zones.sxx, m2.zones.sxx));
  CHECK(r1.hydrostatic.volumetric_strain == r2.hydrostatic.volumetric_strain);
}

TEST_CASE("Impossible confinements are refused before cycling", "[protocols][fast]") {
  Specimen s = triaxial_small();
  model::Model m = model::build_model(s.mesh, s.scene.material);
  protocols::Observer none;
  auto refused = [&](auto change) {
    protocols::UcsSpec spec = s.scene.ucs;
    change(spec.confining);
    CHECK_THROWS_AS(protocols::run_ucs(m, &s.mesh, s.scene.solver, spec, none), InputError);
  };
  refused([](protocols::ConfiningSpec& c) { c.pressure = -1e6; });
  refused([](protocols::ConfiningSpec& c) { c.pressure = 2e9; });
  refused([](protocols::ConfiningSpec& c) { c.rate = 0.0; });
  refused([](protocols::ConfiningSpec& c) { c.ratio = 1.0; });
  refused([](protocols::ConfiningSpec& c) { c.cycles = 0; });
  // A confining pressure needs the mesh (the membrane's triangles).
  CHECK_THROWS_AS(protocols::run_ucs(m, nullptr, s.scene.solver, s.scene.ucs, none), InputError);
  CHECK(m.points.x == m.points.x0);
}

TEST_CASE(
    "Triaxial creep holds the axial stress above the confining pressure and fails sooner "
    "nearer the strength",
    "[protocols][slow]") {
  io::Scene scene = io::load_scene(GBM_SCENES "/creep-triaxial-small.toml");
  const geometry::Mesh mesh =
      geometry::zone_tessellation(geometry::tessellate(scene.specimen), scene.specimen.zoning);
  const double p = scene.creep.confining.pressure;
  auto run = [&](double fraction) {
    protocols::CreepSpec spec = scene.creep;
    spec.stress_fraction = fraction;
    model::Model m = model::build_model(mesh, scene.material);
    protocols::Observer none;
    return protocols::run_creep(m, &mesh, scene.solver, spec, none);
  };
  const protocols::CreepResult high = run(0.95), higher = run(0.98);
  INFO("t_f " << high.time_to_failure << " s at 95 %, " << higher.time_to_failure << " s at 98 %");
  // The target is p + fraction (ucs - p), reached after the hydrostatic state.
  CHECK(high.target == Approx(p + 0.95 * (scene.creep.ucs - p)));
  CHECK(high.hydrostatic.lateral_stress == Approx(p).epsilon(0.01));
  CHECK(high.hydrostatic.cycles > 0);
  REQUIRE(high.failed);
  REQUIRE(higher.failed);
  CHECK_FALSE(high.failed_in_load_up);
  CHECK(higher.time_to_failure < high.time_to_failure);
}

TEST_CASE("Impossible triaxial creep settings are refused before cycling", "[protocols][fast]") {
  io::Scene scene = io::load_scene(GBM_SCENES "/creep-triaxial-small.toml");
  const geometry::Mesh mesh =
      geometry::zone_tessellation(geometry::tessellate(scene.specimen), scene.specimen.zoning);
  model::Model m = model::build_model(mesh, scene.material);
  protocols::Observer none;
  auto refused = [&](auto change) {
    protocols::CreepSpec spec = scene.creep;
    change(spec);
    CHECK_THROWS_AS(protocols::run_creep(m, &mesh, scene.solver, spec, none), InputError);
  };
  // A pressure at the strength, one on the two-block tension test, a held stress below it.
  refused([](protocols::CreepSpec& c) { c.confining.pressure = c.ucs; });
  refused([](protocols::CreepSpec& c) { c.loading = protocols::CreepLoading::tension; });
  refused([](protocols::CreepSpec& c) {
    c.stress = 5e6;
    c.stress_fraction = 0;
  });
  refused([](protocols::CreepSpec& c) { c.confining.rate = -1.0; });
  CHECK_THROWS_AS(protocols::run_creep(m, nullptr, scene.solver, scene.creep, none), InputError);
  CHECK(m.points.x == m.points.x0);
}
