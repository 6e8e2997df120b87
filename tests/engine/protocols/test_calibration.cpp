// Tests of engine/protocols/calibration: the bracketed secant search, and the calibration rounds on
// the small specimens.

#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include "engine/core/diagnostics.hpp"
#include "engine/protocols/calibration.hpp"
#include "io/scene.hpp"

using namespace gbm;

TEST_CASE("The secant search solves monotonic equations and logs every evaluation",
          "[protocols][fast]") {
  std::vector<double> xs;
  auto log = [&xs](double x, double) { xs.push_back(x); };
  // Increasing and curved: 3 x^1.2 = 10.
  const auto up = protocols::secant_search([](double x) { return 3.0 * std::pow(x, 1.2); }, 10.0,
                                           1.0, 1.1, 1e-8, 20, log);
  CHECK(up.converged);
  CHECK(up.x == Approx(std::pow(10.0 / 3.0, 1.0 / 1.2)).epsilon(1e-7));
  CHECK(up.evaluations == static_cast<int>(xs.size()));
  CHECK(up.evaluations <= 10);
  // Decreasing, with the root far from the start: steps are limited to a factor 4 and stay > 0.
  xs.clear();
  const auto down =
      protocols::secant_search([](double x) { return 100.0 / x; }, 0.5, 1.0, 1.2, 1e-6, 30, log);
  CHECK(down.converged);
  CHECK(down.x == Approx(200.0).epsilon(1e-5));
  for (std::size_t i = 1; i < xs.size(); ++i) {
    CHECK(xs[i] > 0.0);
    CHECK(xs[i] <= 4.0 * xs[i - 1] + 1e-12);
  }
  // No root: stops at the evaluation budget, not converged.
  const auto none =
      protocols::secant_search([](double) { return 1.0; }, 2.0, 1.0, 1.5, 1e-3, 7, {});
  CHECK_FALSE(none.converged);
  CHECK(none.evaluations == 7);
  // Already there: one evaluation.
  const auto done = protocols::secant_search([](double x) { return x; }, 1.0, 1.0, 2.0, 1e-9, 5);
  CHECK(done.converged);
  CHECK(done.evaluations == 1);
}

TEST_CASE(
    "Calibration on the small specimens moves E, UCS and Brazilian strength to their "
    "targets",
    "[protocols][slow]") {
  // The small scenes of apps/scenes (150-grain cylinder, 100-grain disc), as `gbm calibrate` uses
  // by default. A disc much smaller than that fails under its strips, where T hardly matters.
  const io::Scene ucs = io::load_scene(GBM_SCENES "/ucs-small.toml");
  const io::Scene disc = io::load_scene(GBM_SCENES "/brazilian-small.toml");
  protocols::CalibrationSpec spec;
  spec.ucs_specimen = ucs.specimen;
  spec.brazilian_specimen = disc.specimen;
  spec.ucs = ucs.ucs;
  spec.brazilian = disc.brazilian;
  spec.settings = ucs.solver;
  spec.rounds = 3;
  protocols::CalibrationTargets targets;  // the paper's Table 1
  std::vector<protocols::CalibrationStep> steps;
  const auto r = protocols::calibrate(model::table2_material(), spec, targets,
                                      [&steps](const auto& s) { steps.push_back(s); });
  INFO("E " << r.last.young * 1e-9 << " GPa, UCS " << r.last.ucs * 1e-6 << " MPa, BTS "
            << r.last.bts * 1e-6 << " MPa after " << r.evaluations << " runs");
  CHECK(r.met);
  CHECK(r.last.young == Approx(targets.young).epsilon(targets.young_tolerance));
  CHECK(r.last.ucs == Approx(targets.ucs).epsilon(targets.ucs_tolerance));
  CHECK(r.last.bts == Approx(targets.bts).epsilon(targets.bts_tolerance));
  CHECK(static_cast<int>(steps.size()) == r.evaluations);
  // No run is repeated: a check of a material just run reuses that run.
  for (std::size_t i = 0; i < steps.size(); ++i) {
    for (std::size_t j = i + 1; j < steps.size(); ++j) {
      const bool both_ucs = steps[i].ucs > 0 && steps[j].ucs > 0;
      const bool both_bts = steps[i].bts > 0 && steps[j].bts > 0;
      if (both_ucs || both_bts) CHECK_FALSE(steps[i].material == steps[j].material);
    }
  }
  CHECK(steps.front().stage == "start");
  CHECK(steps.front().round == 0);
  CHECK(r.rounds >= 1);
  // The grain modulus rose above 12 GPa: grains and contacts in series are softer than the grains.
  CHECK(r.material.grain.young > 12e9);
  // Started from its own result, the calibration stops after the start's two runs: a last stage on
  // the full specimen costs no more when the small one's material already meets the targets.
  const auto again = protocols::calibrate(r.material, spec, targets);
  CHECK(again.met);
  CHECK(again.evaluations == 2);
  CHECK(again.rounds == 0);
  CHECK(again.last.ucs == r.last.ucs);  // the same runs: the results are deterministic
  CHECK(again.last.bts == r.last.bts);
}

TEST_CASE("Impossible calibration targets are rejected", "[protocols][fast]") {
  protocols::CalibrationSpec spec;
  protocols::CalibrationTargets t;
  t.bts = 60e6;  // above the UCS
  CHECK_THROWS_AS(protocols::calibrate(model::Material{}, spec, t), InputError);
  t = {};
  t.ucs_tolerance = 0;
  CHECK_THROWS_AS(protocols::calibrate(model::Material{}, spec, t), InputError);
  t = {};
  t.bts = -1e6;  // 0 is "none"; below it is refused
  CHECK_THROWS_AS(protocols::calibrate(model::Material{}, spec, t), InputError);
}

TEST_CASE(
    "Calibration of a mineral specimen to E and UCS alone scales every mineral and interface, "
    "keeping their ratios",
    "[protocols][slow]") {
  const io::Scene ucs = io::load_scene(GBM_SCENES "/ucs-minerals-small.toml");
  const io::Scene disc = io::load_scene(GBM_SCENES "/brazilian-small.toml");
  protocols::CalibrationSpec spec;
  spec.ucs_specimen = ucs.specimen;
  spec.brazilian_specimen = disc.specimen;
  spec.ucs = ucs.ucs;
  spec.brazilian = disc.brazilian;
  spec.settings = ucs.solver;
  spec.rounds = 2;
  protocols::CalibrationTargets targets;
  targets.bts = 0;  // no Brazilian target
  std::vector<protocols::CalibrationStep> steps;
  const auto r = protocols::calibrate(ucs.material, spec, targets,
                                      [&steps](const auto& s) { steps.push_back(s); });
  INFO("E " << r.last.young * 1e-9 << " GPa, UCS " << r.last.ucs * 1e-6 << " MPa, BTS "
            << r.last.bts * 1e-6 << " MPa after " << r.evaluations << " runs");
  CHECK(r.met);
  CHECK(r.last.young == Approx(targets.young).epsilon(targets.young_tolerance));
  CHECK(r.last.ucs == Approx(targets.ucs).epsilon(targets.ucs_tolerance));
  CHECK(r.last.bts > 0);  // measured, not searched
  for (const auto& s : steps) CHECK(s.stage != "bts");
  // One factor on every stiffness and one on every strength: the minerals' contrasts are kept.
  const model::Minerals& a = ucs.material.minerals;
  const model::Minerals& b = r.material.minerals;
  REQUIRE(b.list.size() == a.list.size());
  const double stiffness = b.list[0].grain.young / a.list[0].grain.young;
  const double strength = b.interfaces[0].cohesion / a.interfaces[0].cohesion;
  CHECK(stiffness != 1.0);
  CHECK(strength != 1.0);
  for (std::size_t k = 0; k < a.list.size(); ++k)
    CHECK(b.list[k].grain.young / a.list[k].grain.young == Approx(stiffness).epsilon(1e-12));
  for (std::size_t k = 0; k < a.interfaces.size(); ++k) {
    CHECK(b.interfaces[k].normal_stiffness / a.interfaces[k].normal_stiffness ==
          Approx(stiffness).epsilon(1e-12));
    CHECK(b.interfaces[k].tensile_strength / a.interfaces[k].tensile_strength ==
          Approx(strength).epsilon(1e-12));
    CHECK(b.interfaces[k].cohesion / a.interfaces[k].cohesion == Approx(strength).epsilon(1e-12));
  }
}
