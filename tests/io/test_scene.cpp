#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include <fmt/format.h>

#include "engine/core/bound.hpp"
#include "engine/core/diagnostics.hpp"
#include "engine/geometry/specimen.hpp"
#include "engine/protocols/creep.hpp"
#include "io/scene.hpp"
#include "io/scene_edit.hpp"

namespace {

namespace fs = std::filesystem;
using gbm::Diagnostic;
using gbm::InputError;
using gbm::io::parse_scene;
using gbm::io::Scene;

constexpr double degree = std::numbers::pi / 180.0;

/// Parses `text`, requires an InputError and returns its diagnostics.
std::vector<Diagnostic> problems_of(const std::string& text) {
  try {
    parse_scene(text, "test.toml");
  } catch (const InputError& error) {
    return error.diagnostics();
  }
  FAIL("expected an InputError for:\n" << text);
  return {};
}

/// The only diagnostic of `text`; requires that there is exactly one.
Diagnostic problem_of(const std::string& text) {
  const auto problems = problems_of(text);
  std::string all;
  for (const auto& d : problems) all += d.format() + "\n";
  INFO("scene:\n" << text << "problems:\n" << all);
  REQUIRE(problems.size() == 1);
  return problems.front();
}

/// Checks key, line, and the value/unit/range fields a diagnostic should carry.
void check_problem(const Diagnostic& d, const std::string& key, int line, bool has_unit = true,
                   bool has_range = true, bool has_value = true) {
  INFO(d.format());
  CHECK(d.file == "test.toml");
  CHECK(d.key == key);
  CHECK(d.line == line);
  CHECK(d.column > 0);
  CHECK_FALSE(d.message.empty());
  if (has_value) CHECK_FALSE(d.value.empty());
  if (has_unit) CHECK_FALSE(d.unit.empty());
  if (has_range) CHECK_FALSE(d.range.empty());
}

/// A fresh empty folder under the system temporary folder.
fs::path scratch_folder() {
  static std::atomic<int> counter{0};
  const auto stamp = std::chrono::steady_clock::now().time_since_epoch().count();
  const fs::path dir = fs::temp_directory_path() / ("gbm_test_scene_" + std::to_string(stamp) +
                                                    "_" + std::to_string(++counter));
  fs::create_directories(dir);
  return dir;
}

void write_file(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

}  // namespace

TEST_CASE("the default scene parses and equals the struct defaults", "[io][fast]") {
  const Scene scene = gbm::io::default_scene();
  CHECK(scene.name == "yunnan-sandstone");
  CHECK(scene.source == "<default>");
  CHECK(scene.text == gbm::io::default_scene_text());

  const gbm::geometry::SpecimenSpec defaults;
  const auto& domain = scene.specimen.domain;
  CHECK(domain.kind == gbm::geometry::DomainKind::cylinder);
  CHECK(domain.diameter == Approx(0.05));
  CHECK(domain.height == Approx(0.1));
  CHECK(domain.diameter == Approx(defaults.domain.diameter));
  CHECK(domain.height == Approx(defaults.domain.height));
  CHECK(domain.facets == 64);
  CHECK(domain.facets == defaults.domain.facets);
  CHECK(domain.polyhedra.empty());

  const auto& grains = scene.specimen.grains;
  CHECK(grains.count == 5300);
  CHECK(grains.count == defaults.grains.count);
  CHECK(grains.seed == 1);
  CHECK(grains.method == gbm::geometry::SeedMethod::laguerre);
  CHECK(grains.regularisation == Approx(0.1));
  CHECK(grains.tess_file.empty());
  CHECK(grains.tess_length_scale == Approx(1.0));
  CHECK(grains.morphology.diameq_mean == Approx(defaults.grains.morphology.diameq_mean));
  CHECK(grains.morphology.diameq_sd == Approx(0.35));
  CHECK(grains.morphology.roundness_mean == Approx(0.145));
  CHECK(grains.morphology.roundness_sd == Approx(0.03));
  CHECK(grains.morphology.iterations == 40);
  CHECK(scene.specimen.zoning.mode == gbm::geometry::ZoningMode::fan);

  const gbm::model::Material material_defaults;
  const auto& grain = scene.material.grain;
  CHECK(grain.young == Approx(13.0391e9));
  CHECK(grain.young == Approx(material_defaults.grain.young));
  CHECK(grain.poisson == Approx(0.27));
  CHECK(grain.density == Approx(2188.0));
  const auto& contact = scene.material.contact;
  CHECK(contact.normal_stiffness == Approx(43.4635e12));
  CHECK(contact.normal_stiffness == Approx(material_defaults.contact.normal_stiffness));
  CHECK(contact.shear_stiffness == Approx(21.7318e12));
  CHECK(contact.tensile_strength == Approx(4.3668e6));
  CHECK(contact.tensile_strength == Approx(material_defaults.contact.tensile_strength));
  CHECK(contact.cohesion == Approx(28.9e6));
  CHECK(contact.cohesion == Approx(material_defaults.contact.cohesion));
  CHECK(contact.strength_scatter == 0.3);
  CHECK(contact.strength_scatter == material_defaults.contact.strength_scatter);
  CHECK(contact.strength_seed == material_defaults.contact.strength_seed);
  CHECK(contact.friction == Approx(27.0 * degree));
  CHECK(contact.friction == Approx(material_defaults.contact.friction));
  CHECK(contact.residual_friction == Approx(6.0 * degree));
  CHECK(contact.residual_friction == Approx(material_defaults.contact.residual_friction));

  // [solver] equals the Settings defaults.
  const gbm::solver::Settings solver_defaults;
  const auto& solver = scene.solver;
  CHECK(solver.mode == gbm::solver::Mode::quasi_static);
  CHECK(solver.damping == solver_defaults.damping);
  CHECK(solver.safety == solver_defaults.safety);
  CHECK(solver.threads == solver_defaults.threads);
  CHECK(solver.serial == solver_defaults.serial);
  CHECK(solver.gravity == solver_defaults.gravity);
  CHECK(solver.runaway_fraction == solver_defaults.runaway_fraction);
  CHECK(solver.contact_search == solver_defaults.contact_search);
  CHECK(solver.skin == Approx(solver_defaults.skin));
  CHECK(solver.contact_gap == Approx(solver_defaults.contact_gap));
  CHECK(solver.damping == 0.7);
  CHECK(solver.mass_bound == gbm::solver::MassBound::measured);
  CHECK(solver.mass_bound == solver_defaults.mass_bound);

  // [protocol] equals the UcsSpec defaults.
  const gbm::protocols::UcsSpec ucs_defaults;
  CHECK(scene.protocol == Scene::Protocol::ucs);
  CHECK(scene.ucs.strain_rate == Approx(1e-7));
  CHECK(scene.ucs.strain_rate == Approx(ucs_defaults.strain_rate));
  CHECK(scene.ucs.displacement_per_cycle == ucs_defaults.displacement_per_cycle);
  CHECK(scene.ucs.platen_friction == ucs_defaults.platen_friction);
  CHECK(scene.ucs.stop_fraction == Approx(ucs_defaults.stop_fraction));
  CHECK(scene.ucs.strain_limit == Approx(ucs_defaults.strain_limit));
  CHECK(scene.ucs.record_interval == ucs_defaults.record_interval);
  CHECK(scene.ucs.max_cycles == ucs_defaults.max_cycles);
  CHECK(scene.ucs.snapshot_fractions == ucs_defaults.snapshot_fractions);
  CHECK(scene.ucs.gauges.end_offset == Approx(ucs_defaults.gauges.end_offset));
  CHECK(scene.ucs.post_peak == gbm::protocols::PostPeak::lateral);
  CHECK(scene.ucs.post_peak == ucs_defaults.post_peak);
  CHECK(scene.ucs.lateral_from == Approx(40e6));
  CHECK(scene.ucs.lateral_from == ucs_defaults.lateral_from);
  CHECK(scene.ucs.lateral_rate == ucs_defaults.lateral_rate);
  CHECK(scene.ucs.lateral_response == ucs_defaults.lateral_response);
  CHECK(scene.ucs.lateral_limit == ucs_defaults.lateral_limit);
  const auto& a = scene.ucs.adaptive;
  CHECK(a.on);
  CHECK(a.on == ucs_defaults.adaptive.on);
  CHECK(a.max_strain_rate == Approx(4e-7));
  CHECK(a.crack_target == Approx(6e-6));
  CHECK(a.max_strain_rate == Approx(ucs_defaults.adaptive.max_strain_rate));
  CHECK(a.min_strain_rate == Approx(ucs_defaults.adaptive.min_strain_rate));
  CHECK(a.crack_target == Approx(ucs_defaults.adaptive.crack_target));
  CHECK(a.ratio_target == Approx(ucs_defaults.adaptive.ratio_target));
  CHECK(a.sample_interval == ucs_defaults.adaptive.sample_interval);
}

TEST_CASE("apps/scenes/ucs.toml is the built-in default scene's test", "[io][fast]") {
  // The example scene states its values; they must be the defaults it claims to be.
  const Scene d = gbm::io::default_scene();
  const Scene u = gbm::io::load_scene(GBM_SCENES "/ucs.toml");
  CHECK(u.specimen.domain.diameter == d.specimen.domain.diameter);
  CHECK(u.specimen.domain.height == d.specimen.domain.height);
  CHECK(u.specimen.domain.facets == d.specimen.domain.facets);
  CHECK(u.specimen.grains.count == d.specimen.grains.count);
  CHECK(u.specimen.grains.seed == d.specimen.grains.seed);
  CHECK(u.material == d.material);
  CHECK(u.protocol == d.protocol);
  CHECK(u.ucs.strain_rate == d.ucs.strain_rate);
  CHECK(u.ucs.adaptive.on == d.ucs.adaptive.on);
  CHECK(u.ucs.adaptive.max_strain_rate == d.ucs.adaptive.max_strain_rate);
  CHECK(u.ucs.adaptive.min_strain_rate == d.ucs.adaptive.min_strain_rate);
  CHECK(u.ucs.adaptive.crack_target == d.ucs.adaptive.crack_target);
  CHECK(u.ucs.adaptive.ratio_target == d.ucs.adaptive.ratio_target);
  CHECK(u.solver.damping == d.solver.damping);
  CHECK(u.solver.mass_bound == d.solver.mass_bound);
  CHECK(u.ucs.platen_friction == d.ucs.platen_friction);
  CHECK(u.ucs.stop_fraction == d.ucs.stop_fraction);
  CHECK(u.ucs.strain_limit == d.ucs.strain_limit);
  CHECK(u.ucs.record_interval == d.ucs.record_interval);
  CHECK(u.ucs.snapshot_fractions == d.ucs.snapshot_fractions);
  CHECK(u.ucs.gauges.end_offset == d.ucs.gauges.end_offset);
  CHECK(u.ucs.post_peak == d.ucs.post_peak);
  CHECK(u.ucs.lateral_from == d.ucs.lateral_from);
  CHECK(u.ucs.lateral_rate == d.ucs.lateral_rate);
  CHECK(u.ucs.lateral_limit == d.ucs.lateral_limit);
}

TEST_CASE("the [solver] section maps into the solver settings", "[io][fast]") {
  const Scene scene = parse_scene(
      "[solver]\nmode = \"dynamic\"\ndamping = 0\nsafety = 0.8\nthreads = 2\nserial = true\n"
      "gravity = [0, \"0.5 m/s2\", -9.81]\nrunaway_fraction = 0.1\ncontact_search = true\n"
      "skin = \"0.2 mm\"\ncontact_gap = \"0.3 mm\"\nmass_bound = \"worst-case\"\n",
      "solver.toml");
  const auto& s = scene.solver;
  CHECK(s.mass_bound == gbm::solver::MassBound::worst_case);
  CHECK(parse_scene("[solver]\nmass_bound = \"measured\"\n", "m.toml").solver.mass_bound ==
        gbm::solver::MassBound::measured);
  CHECK(s.mode == gbm::solver::Mode::dynamic);
  CHECK(s.damping == 0.0);
  CHECK(s.safety == Approx(0.8));
  CHECK(s.threads == 2);
  CHECK(s.serial);
  CHECK(s.gravity.x() == 0.0);
  CHECK(s.gravity.y() == Approx(0.5));
  CHECK(s.gravity.z() == Approx(-9.81));
  CHECK(s.runaway_fraction == Approx(0.1));
  CHECK(s.contact_search);
  CHECK(s.skin == Approx(2e-4));
  CHECK(s.contact_gap == Approx(3e-4));
}

TEST_CASE("impossible [solver] values are rejected with key, value, unit and range", "[io][fast]") {
  SECTION("damping of 1") {
    const auto d = problem_of("[solver]\ndamping = 1.0\n");
    check_problem(d, "solver.damping", 2, false);
    CHECK(d.range == ">= 0 and < 1");
  }
  SECTION("negative damping") {
    check_problem(problem_of("[solver]\ndamping = -0.1\n"), "solver.damping", 2, false);
  }
  SECTION("zero safety") {
    check_problem(problem_of("[solver]\nsafety = 0\n"), "solver.safety", 2, false);
  }
  SECTION("unknown mode") {
    const auto d = problem_of("[solver]\nmode = \"static\"\n");
    check_problem(d, "solver.mode", 2, false);
    CHECK(d.range.find("quasi-static") != std::string::npos);
  }
  SECTION("negative threads") {
    check_problem(problem_of("[solver]\nthreads = -1\n"), "solver.threads", 2, false);
  }
  SECTION("threads as a float") {
    check_problem(problem_of("[solver]\nthreads = 2.0\n"), "solver.threads", 2, false);
  }
  SECTION("contact_search not a boolean") {
    check_problem(problem_of("[solver]\ncontact_search = \"yes\"\n"), "solver.contact_search", 2,
                  false);
  }
  SECTION("zero skin") {
    const auto d = problem_of("[solver]\nskin = 0\n");
    check_problem(d, "solver.skin", 2);
    CHECK(d.unit == "length (m)");
  }
  SECTION("gap above twice the skin") {
    const auto d = problem_of("[solver]\nskin = \"0.1 mm\"\ncontact_gap = \"0.3 mm\"\n");
    check_problem(d, "solver.contact_gap", 3);
    CHECK(d.range.find("2 skin") != std::string::npos);
  }
  SECTION("gravity of the wrong dimension") {
    const auto d = problem_of("[solver]\ngravity = [0, 0, \"9.81 m/s\"]\n");
    check_problem(d, "solver.gravity[2]", 2);
    CHECK(d.unit == "acceleration (m/s2)");
  }
  SECTION("gravity with two components") {
    check_problem(problem_of("[solver]\ngravity = [0, -9.81]\n"), "solver.gravity", 2);
  }
  SECTION("an unknown key") {
    check_problem(problem_of("[solver]\nsteps = 10\n"), "solver.steps", 2, false, false);
  }
  SECTION("an unknown mass bound") {
    const auto d = problem_of("[solver]\nmass_bound = \"exact\"\n");
    check_problem(d, "solver.mass_bound", 2, false);
    CHECK(d.range.find("measured") != std::string::npos);
  }
}

TEST_CASE("the adaptive loading rate's keys map into the protocols and are range-checked",
          "[io][fast]") {
  const Scene u = parse_scene(
      "[protocol]\nkind = \"ucs\"\nrate_control = \"adaptive\"\nmax_strain_rate = \"8e-7 1/s\"\n"
      "min_strain_rate = \"6e-8 1/s\"\nratio_target = 0.03\ncrack_target = \"2e-6 1/s\"\n"
      "ratio_interval = 20\n",
      "adaptive.toml");
  CHECK(u.ucs.adaptive.on);
  CHECK(u.ucs.adaptive.max_strain_rate == Approx(8e-7));
  CHECK(u.ucs.adaptive.min_strain_rate == Approx(6e-8));
  CHECK(u.ucs.adaptive.ratio_target == Approx(0.03));
  CHECK(u.ucs.adaptive.crack_target == Approx(2e-6));
  CHECK(u.ucs.adaptive.sample_interval == 20);
  // A fixed strain rate (or a displacement per cycle) alone means a fixed rate.
  const Scene f = parse_scene("[protocol]\nstrain_rate = \"2e-7 1/s\"\n", "f.toml");
  CHECK_FALSE(f.ucs.adaptive.on);
  CHECK(f.ucs.strain_rate == Approx(2e-7));
  CHECK_FALSE(
      parse_scene("[protocol]\ndisplacement_per_cycle = \"1 nm\"\n", "d.toml").ucs.adaptive.on);
  // Adaptive by default.
  CHECK(parse_scene("[protocol]\nkind = \"brazilian\"\n", "b.toml").brazilian.adaptive.on);
  const Scene b = parse_scene(
      "[protocol]\nkind = \"brazilian\"\nrate_control = \"fixed\"\nmin_strain_rate = "
      "\"1e-8 1/s\"\n",
      "b.toml");
  CHECK_FALSE(b.brazilian.adaptive.on);
  CHECK(b.brazilian.adaptive.min_strain_rate == Approx(1e-8));
  SECTION("a floor above the ceiling") {
    const auto d =
        problem_of("[protocol]\nmax_strain_rate = \"1e-7 1/s\"\nmin_strain_rate = \"2e-7 1/s\"\n");
    check_problem(d, "protocol.min_strain_rate", 3);
    CHECK(d.range.find("max_strain_rate") != std::string::npos);
  }
  SECTION("a sample interval longer than the record interval") {
    check_problem(problem_of("[protocol]\nrecord_interval = 50\nratio_interval = 60\n"),
                  "protocol.ratio_interval", 3);
  }
  SECTION("a ratio target of 1") {
    check_problem(problem_of("[protocol]\nratio_target = 1\n"), "protocol.ratio_target", 2, false);
  }
  SECTION("a fixed rate with an adaptive one") {
    check_problem(problem_of("[protocol]\nrate_control = \"adaptive\"\n"
                             "strain_rate = \"1e-7 1/s\"\n"),
                  "protocol.strain_rate", 3, false);
  }
  SECTION("an unknown rate control") {
    check_problem(problem_of("[protocol]\nrate_control = \"servo\"\n"), "protocol.rate_control", 2,
                  false);
  }
}

TEST_CASE("the confinement keys map into the UCS and are range-checked", "[io][fast]") {
  CHECK(parse_scene("", "d.toml").ucs.confining.pressure == 0.0);
  const Scene t = parse_scene(
      "[protocol]\nconfining_pressure = \"20 MPa\"\nconfining_rate = \"5 kPa/s\"\n"
      "confining_ratio = 2e-3\nconfining_cycles = 5000\n",
      "t.toml");
  CHECK(t.ucs.confining.pressure == Approx(20e6));
  CHECK(t.ucs.confining.rate == Approx(5e3));
  CHECK(t.ucs.confining.ratio == Approx(2e-3));
  CHECK(t.ucs.confining.cycles == 5000);
  SECTION("a negative pressure") {
    check_problem(problem_of("[protocol]\nconfining_pressure = \"-5 MPa\"\n"),
                  "protocol.confining_pressure", 2);
  }
  SECTION("a pressure that is not a pressure") {
    check_problem(problem_of("[protocol]\nconfining_pressure = \"5 mm\"\n"),
                  "protocol.confining_pressure", 2);
  }
  SECTION("a rate of zero") {
    check_problem(problem_of("[protocol]\nconfining_rate = \"0 Pa/s\"\n"),
                  "protocol.confining_rate", 2);
  }
  SECTION("a rate that is not a pressure rate") {
    check_problem(problem_of("[protocol]\nconfining_rate = \"1 MPa\"\n"), "protocol.confining_rate",
                  2);
  }
  SECTION("a ratio of one") {
    check_problem(problem_of("[protocol]\nconfining_ratio = 1\n"), "protocol.confining_ratio", 2,
                  false);
  }
  SECTION("no cycles") {
    check_problem(problem_of("[protocol]\nconfining_cycles = 0\n"), "protocol.confining_cycles", 2,
                  false);
  }
}

TEST_CASE("the post-peak control keys map into the UCS and are range-checked", "[io][fast]") {
  using gbm::protocols::PostPeak;
  CHECK(parse_scene("", "d.toml").ucs.post_peak == PostPeak::lateral);
  CHECK(parse_scene("[protocol]\npost_peak = \"continue\"\n", "c.toml").ucs.post_peak ==
        PostPeak::keep_loading);
  CHECK(parse_scene("[protocol]\npost_peak = \"relax\"\n", "r.toml").ucs.post_peak ==
        PostPeak::relax);
  const Scene u = parse_scene(
      "[protocol]\npost_peak = \"lateral\"\nlateral_rate = \"3e-8 1/s\"\n"
      "lateral_response = 250\nlateral_limit = 0.003\nlateral_from = \"30 MPa\"\n",
      "lateral.toml");
  CHECK(u.ucs.post_peak == PostPeak::lateral);
  CHECK(u.ucs.lateral_rate == Approx(3e-8));
  CHECK(u.ucs.lateral_response == Approx(250));
  CHECK(u.ucs.lateral_limit == Approx(0.003));
  CHECK(u.ucs.lateral_from == Approx(30e6));
  SECTION("an unknown control") {
    check_problem(problem_of("[protocol]\npost_peak = \"servo\"\n"), "protocol.post_peak", 2,
                  false);
  }
  SECTION("a lateral rate of zero") {
    check_problem(problem_of("[protocol]\nlateral_rate = 0\n"), "protocol.lateral_rate", 2);
  }
  SECTION("a lateral rate that is not a rate") {
    check_problem(problem_of("[protocol]\nlateral_rate = \"1 mm\"\n"), "protocol.lateral_rate", 2);
  }
  SECTION("a switch stress that is not a stress") {
    check_problem(problem_of("[protocol]\nlateral_from = \"30 mm\"\n"), "protocol.lateral_from", 2);
  }
  SECTION("a response below one cycle") {
    check_problem(problem_of("[protocol]\nlateral_response = 0.5\n"), "protocol.lateral_response",
                  2, false);
  }
}

TEST_CASE("an empty scene takes every default", "[io][fast]") {
  const Scene scene = parse_scene("", "empty.toml");
  CHECK(scene.name == "default");
  CHECK(scene.source == "empty.toml");
  CHECK(scene.specimen.domain.diameter == Approx(0.05));
  CHECK(scene.specimen.grains.count == 5300);
  CHECK(scene.material.contact.friction == Approx(27.0 * degree));
}

TEST_CASE("a scene with units and SI numbers maps into the specs", "[io][fast]") {
  const std::string text = R"(
[scene]
name = "small-box"
[specimen]
shape = "box"
size = ["10 mm", 0.012, "2 cm"]
[grains]
count = 40
seed = 7
method = "poisson"
regularisation = 0
[grains.morphology]
diameq_sd = 0.2
roundness_mean = 0.2
roundness_sd = 0.01
iterations = 0
[zoning]
mode = "refined"
max_edge = "1 mm"
[material.grain]
young = 3e10
poisson = -0.2
density = "2.5 g/cm3"
[material.contact]
normal_stiffness = "1 GPa/mm"
shear_stiffness = 5e11
tensile_strength = 0
cohesion = "1 kPa"
friction = 0.5
residual_friction = "0.1 rad"
)";
  const Scene scene = parse_scene(text, "box.toml");
  CHECK(scene.name == "small-box");
  CHECK(scene.text == text);
  const auto& d = scene.specimen.domain;
  CHECK(d.kind == gbm::geometry::DomainKind::box);
  CHECK(d.box_size.x() == Approx(0.010));
  CHECK(d.box_size.y() == Approx(0.012));
  CHECK(d.box_size.z() == Approx(0.020));
  const auto& g = scene.specimen.grains;
  CHECK(g.count == 40);
  CHECK(g.seed == 7);
  CHECK(g.method == gbm::geometry::SeedMethod::poisson);
  CHECK(g.regularisation == 0.0);
  CHECK(g.morphology.diameq_sd == Approx(0.2));
  CHECK(g.morphology.roundness_mean == Approx(0.2));
  CHECK(g.morphology.roundness_sd == Approx(0.01));
  CHECK(g.morphology.iterations == 0);
  CHECK(scene.specimen.zoning.mode == gbm::geometry::ZoningMode::refined);
  CHECK(scene.specimen.zoning.max_edge == Approx(1e-3));
  const auto& m = scene.material;
  CHECK(m.grain.young == Approx(3e10));
  CHECK(m.grain.poisson == Approx(-0.2));
  CHECK(m.grain.density == Approx(2500.0));
  CHECK(m.contact.normal_stiffness == Approx(1e12));
  CHECK(m.contact.shear_stiffness == Approx(5e11));
  CHECK(m.contact.tensile_strength == 0.0);
  CHECK(m.contact.cohesion == Approx(1e3));
  CHECK(m.contact.friction == Approx(0.5));
  CHECK(m.contact.residual_friction == Approx(0.1));
}

TEST_CASE("range checks report key, line, value, unit and range", "[io][fast]") {
  SECTION("zero diameter") {
    const auto d = problem_of("[specimen]\ndiameter = 0\n");
    check_problem(d, "specimen.diameter", 2);
    CHECK(d.value == "0");
    CHECK(d.unit == "length (m)");
    CHECK(d.range == "> 0 and <= 10 m");
  }
  SECTION("negative diameter with a unit") {
    const auto d = problem_of("[specimen]\ndiameter = \"-50 mm\"\n");
    check_problem(d, "specimen.diameter", 2);
    CHECK(d.value == "\"-50 mm\"");
  }
  SECTION("diameter above 10 m") {
    check_problem(problem_of("[specimen]\ndiameter = \"11 m\"\n"), "specimen.diameter", 2);
  }
  SECTION("negative height") {
    check_problem(problem_of("[specimen]\nshape = \"cylinder\"\nheight = \"-1 mm\"\n"),
                  "specimen.height", 3);
  }
  SECTION("two facets") {
    const auto d = problem_of("[specimen]\nfacets = 2\n");
    check_problem(d, "specimen.facets", 2, false);
    CHECK(d.value == "2");
    CHECK(d.range == ">= 3 and <= 256");
  }
  SECTION("a box side of zero") {
    check_problem(problem_of("[specimen]\nshape = \"box\"\nsize = [\"1 mm\", 0, \"1 mm\"]\n"),
                  "specimen.size[1]", 3);
  }
  SECTION("a box size with two entries") {
    check_problem(problem_of("[specimen]\nshape = \"box\"\nsize = [0.01, 0.01]\n"), "specimen.size",
                  3);
  }
  SECTION("zero grains") {
    check_problem(problem_of("[grains]\ncount = 0\n"), "grains.count", 2, false);
  }
  SECTION("negative seed") {
    check_problem(problem_of("[grains]\nseed = -1\n"), "grains.seed", 2, false);
  }
  SECTION("regularisation above 0.5") {
    check_problem(problem_of("[grains]\nregularisation = 0.6\n"), "grains.regularisation", 2,
                  false);
  }
  SECTION("roundness mean of 1") {
    check_problem(problem_of("[grains.morphology]\nroundness_mean = 1.0\n"),
                  "grains.morphology.roundness_mean", 2, false);
  }
  SECTION("Poisson's ratio 0.5") {
    const auto d = problem_of("[material.grain]\npoisson = 0.5\n");
    check_problem(d, "material.grain.poisson", 2, false);
    CHECK(d.range == "> -1 and < 0.5");
  }
  SECTION("Young's modulus of zero") {
    check_problem(problem_of("[material.grain]\nyoung = \"0 GPa\"\n"), "material.grain.young", 2);
  }
  SECTION("negative cohesion") {
    check_problem(problem_of("[material.contact]\ncohesion = \"-1 MPa\"\n"),
                  "material.contact.cohesion", 2);
  }
  SECTION("friction of 90 deg") {
    const auto d = problem_of("[material.contact]\nfriction = \"90 deg\"\n");
    check_problem(d, "material.contact.friction", 2);
    CHECK(d.value == "\"90 deg\"");
    CHECK(d.unit == "angle (rad, deg)");
    CHECK(d.range == ">= 0 and < 90 deg");
  }
  SECTION("residual friction above friction") {
    const auto d =
        problem_of("[material.contact]\nfriction = \"20 deg\"\nresidual_friction = \"25 deg\"\n");
    check_problem(d, "material.contact.residual_friction", 3);
    CHECK_THAT(d.range, Catch::Contains("friction"));
  }
  SECTION("residual friction above the default friction") {
    check_problem(problem_of("[material.contact]\nresidual_friction = \"30 deg\"\n"),
                  "material.contact.residual_friction", 2);
  }
  SECTION("refined zoning without max_edge") {
    const auto d = problem_of("[zoning]\nmode = \"refined\"\n");
    check_problem(d, "zoning.max_edge", 2, true, true, false);
    CHECK_THAT(d.message, Catch::Contains("refined"));
  }
  SECTION("max_edge larger than a grain") {
    // 5300 grains in a 50 mm x 100 mm cylinder: mean equivalent diameter about 4.1 mm.
    const auto d = problem_of("[zoning]\nmode = \"refined\"\nmax_edge = \"5 mm\"\n");
    check_problem(d, "zoning.max_edge", 3);
    CHECK_THAT(d.range, Catch::Contains("mean equivalent grain diameter"));
    CHECK_NOTHROW(parse_scene("[zoning]\nmode = \"refined\"\nmax_edge = \"4 mm\"\n", "t.toml"));
  }
  SECTION("zero max_edge") {
    check_problem(problem_of("[zoning]\nmode = \"refined\"\nmax_edge = 0\n"), "zoning.max_edge", 3);
  }
}

TEST_CASE("a unit that cancels does not pass for a length, a modulus or an angle", "[io][fast]") {
  const auto problems = problems_of(
      "[specimen]\ndiameter = \"10 mm/m\"\nheight = \"0.01 1\"\n[material.grain]\n"
      "young = \"13 GPa/Pa\"\n[material.contact]\nfriction = \"0.47 m/m\"\n");
  REQUIRE(problems.size() == 4);
  const char* keys[] = {"specimen.diameter", "specimen.height", "material.grain.young",
                        "material.contact.friction"};
  for (std::size_t i = 0; i < 4; ++i) {
    INFO(problems[i].format());
    CHECK(problems[i].key == keys[i]);
    CHECK_THAT(problems[i].message, Catch::Contains("is dimensionless"));
    CHECK_FALSE(problems[i].unit.empty());
    CHECK_FALSE(problems[i].range.empty());
  }
  // A dimensionless key still takes one ("0.3 1" for a Poisson's ratio).
  const Scene scene = parse_scene("[material.grain]\npoisson = \"0.3 1\"\n", "test.toml");
  CHECK(scene.material.grain.poisson == Approx(0.3));
}

TEST_CASE("keys and headers of too many parts are refused before TOML parses them", "[io][fast]") {
  // 1e5 parts once overflowed the stack inside the TOML parser.
  std::string key;
  for (int k = 0; k < 100000; ++k) key += "a.";
  const auto dotted = problems_of("[scene]\nname = \"x\"\n" + key + "b = 1\n");
  REQUIRE(dotted.size() == 1);
  CHECK(dotted[0].line == 3);
  CHECK_THAT(dotted[0].message, Catch::Contains("100001 parts") && Catch::Contains("at most 64"));
  const auto header = problems_of("[" + key + "b]\nx = 1\n");
  REQUIRE(header.size() == 1);
  CHECK(header[0].line == 1);
  // Dots in strings, comments and numbers do not count, and 64 parts are still TOML's to judge.
  const std::string dots(200, '.');
  const Scene ok = parse_scene("# " + dots + "\n[scene]\nname = \"" + dots +
                                   "\"\n[specimen]\ndiameter = 0.05 # " + dots + "\n",
                               "test.toml");
  CHECK(ok.name == dots);
  std::string parts = "p";
  for (int k = 1; k < 64; ++k) parts += ".p";
  const auto sixty_four = problems_of(parts + " = 1\n");
  REQUIRE_FALSE(sixty_four.empty());
  CHECK_THAT(sixty_four[0].message, !Catch::Contains("at most 64"));
}

TEST_CASE("structural problems are diagnosed", "[io][fast]") {
  SECTION("unknown key lists the accepted keys") {
    const auto d = problem_of("[specimen]\ndiameter = \"50 mm\"\ncolour = \"red\"\n");
    check_problem(d, "specimen.colour", 3, false, false);
    CHECK(d.value == "\"red\"");
    CHECK_THAT(d.message, Catch::Contains("colour") && Catch::Contains("diameter") &&
                              Catch::Contains("facets"));
  }
  SECTION("unknown section") {
    const auto d = problem_of("[scene]\nname = \"x\"\n\n[loading]\nsteps = 3\n");
    check_problem(d, "loading", 4, false, false, false);
    CHECK_THAT(d.message, Catch::Contains("unknown section") && Catch::Contains("specimen"));
  }
  SECTION("unknown key at the top level") {
    check_problem(problem_of("steps = 3\n"), "steps", 1, false, false);
  }
  SECTION("unknown sub-section") {
    check_problem(problem_of("[material.fluid]\nviscosity = 1\n"), "material.fluid", 1, false,
                  false, false);
  }
  SECTION("an integer written as a string") {
    const auto d = problem_of("[specimen]\nfacets = \"64\"\n");
    check_problem(d, "specimen.facets", 2, false);
    CHECK_THAT(d.message, Catch::Contains("integer") && Catch::Contains("string"));
  }
  SECTION("an integer written as a float") {
    const auto d = problem_of("[grains]\ncount = 5300.0\n");
    check_problem(d, "grains.count", 2, false);
    CHECK_THAT(d.message, Catch::Contains("integer"));
  }
  SECTION("a boolean for a length") {
    const auto d = problem_of("[specimen]\ndiameter = true\n");
    check_problem(d, "specimen.diameter", 2);
    CHECK(d.value == "true");
    CHECK_THAT(d.message, Catch::Contains("boolean"));
  }
  SECTION("a section that is not a table") {
    check_problem(problem_of("specimen = 3\n"), "specimen", 1, false, false);
  }
  SECTION("unknown shape") {
    const auto d = problem_of("[specimen]\nshape = \"sphere\"\n");
    check_problem(d, "specimen.shape", 2, false);
    CHECK_THAT(d.message, Catch::Contains("cylinder") && Catch::Contains("polyhedra"));
  }
  SECTION("a unit of the wrong dimension") {
    const auto d = problem_of("[material.contact]\nfriction = \"27 mm\"\n");
    check_problem(d, "material.contact.friction", 2);
    CHECK(d.value == "\"27 mm\"");
    CHECK(d.unit == "angle (rad, deg)");
    CHECK_THAT(d.message, Catch::Contains("wrong dimension") && Catch::Contains("angle"));
  }
  SECTION("a pressure given for a stiffness") {
    const auto d = problem_of("[material.contact]\nnormal_stiffness = \"40 GPa\"\n");
    check_problem(d, "material.contact.normal_stiffness", 2);
    CHECK(d.unit == "stiffness per area (Pa/m)");
  }
  SECTION("an unknown unit") {
    const auto d = problem_of("[specimen]\nheight = \"100 furlong\"\n");
    check_problem(d, "specimen.height", 2);
    CHECK_THAT(d.message, Catch::Contains("furlong"));
  }
  SECTION("a missing tess_file") {
    const auto d = problem_of("[grains]\ntess_file = \"no/such/file.tess\"\n");
    check_problem(d, "grains.tess_file", 2, false);
    CHECK(d.value == "\"no/such/file.tess\"");
    CHECK_THAT(d.message, Catch::Contains("not found") && Catch::Contains("file.tess"));
  }
  SECTION("a TOML syntax error") {
    const auto problems = problems_of("[specimen]\nfacets = 64\ndiameter = = 3\n");
    REQUIRE(problems.size() == 1);
    CHECK(problems[0].file == "test.toml");
    CHECK(problems[0].line == 3);
    CHECK(problems[0].column > 0);
    CHECK_THAT(problems[0].message, Catch::Contains("syntax"));
  }
  SECTION("a duplicated key") {
    const auto problems = problems_of("[grains]\ncount = 3\ncount = 4\n");
    REQUIRE(problems.size() == 1);
    CHECK(problems[0].line == 3);
  }
}

TEST_CASE("every problem of a scene is reported at once, in file order", "[io][fast]") {
  const std::string text = R"([specimen]
diameter = 0
facets = 2
colour = "red"
[grains]
count = 5300.5
[material.grain]
poisson = 0.5
[material.contact]
friction = "27 mm"
[loading]
steps = 1
)";
  try {
    parse_scene(text, "many.toml");
    FAIL("expected an InputError");
  } catch (const InputError& error) {
    const auto& problems = error.diagnostics();
    REQUIRE(problems.size() == 7);
    const std::vector<std::string> keys = {
        "specimen.diameter",      "specimen.facets",           "specimen.colour", "grains.count",
        "material.grain.poisson", "material.contact.friction", "loading"};
    const std::vector<int> lines = {2, 3, 4, 6, 8, 10, 11};
    for (std::size_t i = 0; i < problems.size(); ++i) {
      CHECK(problems[i].key == keys[i]);
      CHECK(problems[i].line == lines[i]);
      CHECK(problems[i].file == "many.toml");
    }
    const std::string what = error.what();
    CHECK(std::count(what.begin(), what.end(), '\n') == 6);
    CHECK_THAT(what, Catch::Contains("many.toml:2:") && Catch::Contains("specimen.diameter = 0"));
  }
}

TEST_CASE("explicit polyhedra parse into vertices in metres", "[io][fast]") {
  const std::string text = R"([specimen]
shape = "polyhedra"

[[specimen.polyhedron]]
unit = "mm"
vertices = [[0, 0, 0], [2.5, 0, 0], [2.5, 2.5, 0], [0, 2.5, 0],
            [0, 0, 2.5], [2.5, 0, 2.5], [2.5, 2.5, 2.5], [0, 2.5, 2.5]]

[[specimen.polyhedron]]
vertices = [["0 mm", "0 mm", "2.5 mm"], ["2.5 mm", "0 mm", "2.5 mm"],
            ["2.5 mm", "2.5 mm", "2.5 mm"], ["0 mm", "2.5 mm", "2.5 mm"],
            ["0 mm", "0 mm", "5 mm"], ["2.5 mm", "0 mm", "5 mm"],
            ["2.5 mm", "2.5 mm", "5 mm"], ["0 mm", "2.5 mm", "5 mm"]]

[zoning]
mode = "refined"
max_edge = "1 mm"
)";
  const Scene scene = parse_scene(text, "cubes.toml");
  const auto& domain = scene.specimen.domain;
  CHECK(domain.kind == gbm::geometry::DomainKind::polyhedra);
  REQUIRE(domain.polyhedra.size() == 2);
  for (std::size_t k = 0; k < 2; ++k) {
    const auto& vertices = domain.polyhedra[k].vertices;
    REQUIRE(vertices.size() == 8);
    const double z0 = 0.0025 * static_cast<double>(k);
    double zmin = 1.0;
    double zmax = -1.0;
    for (const auto& v : vertices) {
      CHECK(v.x() >= -1e-12);
      CHECK(v.x() <= 0.0025 + 1e-12);
      CHECK(v.y() <= 0.0025 + 1e-12);
      zmin = std::min(zmin, v.z());
      zmax = std::max(zmax, v.z());
    }
    CHECK(zmin == Approx(z0));
    CHECK(zmax == Approx(z0 + 0.0025));
  }
  CHECK(domain.polyhedra[0].vertices[6].x() == Approx(0.0025));
  CHECK(domain.polyhedra[0].vertices[6].z() == Approx(0.0025));
  CHECK(domain.polyhedra[1].vertices[4].z() == Approx(0.005));
}

TEST_CASE("polyhedra problems are diagnosed", "[io][fast]") {
  SECTION("shape polyhedra without polyhedra") {
    const auto d = problem_of("[specimen]\nshape = \"polyhedra\"\n");
    CHECK(d.key == "specimen.polyhedron");
    CHECK(d.line == 2);
  }
  SECTION("too few vertices") {
    const auto d = problem_of(
        "[specimen]\nshape = \"polyhedra\"\n[[specimen.polyhedron]]\n"
        "vertices = [[0,0,0],[1,0,0],[0,1,0]]\n");
    check_problem(d, "specimen.polyhedron[0].vertices", 4);
  }
  SECTION("coplanar vertices") {
    const auto d = problem_of(
        "[specimen]\nshape = \"polyhedra\"\n[[specimen.polyhedron]]\nunit = \"mm\"\n"
        "vertices = [[0,0,0],[1,0,0],[0,1,0],[1,1,0]]\n");
    check_problem(d, "specimen.polyhedron[0].vertices", 5);
    CHECK_THAT(d.message, Catch::Contains("coplanar"));
  }
  SECTION("a point with two coordinates, in the second polyhedron") {
    const auto d = problem_of(
        "[specimen]\nshape = \"polyhedra\"\n"
        "[[specimen.polyhedron]]\nvertices = [[0,0,0],[1,0,0],[0,1,0],[0,0,1]]\n"
        "[[specimen.polyhedron]]\nvertices = [[0,0,0],[1,0,0],[0,1],[0,0,1]]\n");
    check_problem(d, "specimen.polyhedron[1].vertices[2]", 6);
  }
  SECTION("a coordinate of the wrong dimension") {
    const auto d = problem_of(
        "[specimen]\nshape = \"polyhedra\"\n"
        "[[specimen.polyhedron]]\nvertices = [[0,0,0],[1,0,0],[0,\"1 deg\",0],[0,0,1]]\n");
    check_problem(d, "specimen.polyhedron[0].vertices[2][1]", 4);
  }
  SECTION("a unit that is not a length") {
    const auto d = problem_of(
        "[specimen]\nshape = \"polyhedra\"\n"
        "[[specimen.polyhedron]]\nunit = \"s\"\nvertices = [[0,0,0],[1,0,0],[0,1,0],[0,0,1]]\n");
    check_problem(d, "specimen.polyhedron[0].unit", 4);
  }
  SECTION("polyhedra with a cylinder") {
    const auto d =
        problem_of("[[specimen.polyhedron]]\nvertices = [[0,0,0],[1,0,0],[0,1,0],[0,0,1]]\n");
    CHECK(d.key == "specimen.polyhedron");
    CHECK(d.line > 0);
  }
}

TEST_CASE("tess_file is resolved against the scene file's folder", "[io][fast]") {
  const fs::path dir = scratch_folder();
  fs::create_directories(dir / "grains");
  // The scene loader reads the .tess file, so it must be a valid one.
  fs::copy_file(std::string(GBM_TEST_DATA) + "/two_cubes.tess", dir / "grains" / "cells.tess");
  write_file(dir / "scene.toml",
             "[grains]\ntess_file = \"grains/cells.tess\"\ntess_unit = \"1 mm\"\n");
  const Scene scene = gbm::io::load_scene((dir / "scene.toml").string());
  CHECK(scene.source == (dir / "scene.toml").string());
  CHECK(fs::equivalent(scene.specimen.grains.tess_file, dir / "grains" / "cells.tess"));
  CHECK(fs::path(scene.specimen.grains.tess_file).is_absolute());
  CHECK(scene.specimen.grains.tess_length_scale == Approx(1e-3));
  REQUIRE(scene.specimen.grains.imported_cells != nullptr);
  CHECK(scene.specimen.grains.imported_cells->vertices[2].x() == Approx(2e-3));

  // A bare unit is accepted for tess_unit too; a missing file is reported with the resolved path.
  write_file(dir / "other.toml", "[grains]\ntess_file = \"missing.tess\"\ntess_unit = \"mm\"\n");
  try {
    gbm::io::load_scene((dir / "other.toml").string());
    FAIL("expected an InputError");
  } catch (const InputError& error) {
    REQUIRE(error.diagnostics().size() == 1);
    const auto& d = error.diagnostics()[0];
    CHECK(d.key == "grains.tess_file");
    CHECK(d.line == 2);
    CHECK(d.file == (dir / "other.toml").string());
    CHECK_THAT(d.message, Catch::Contains((dir / "missing.tess").string()));
  }
  fs::remove_all(dir);
}

TEST_CASE("tess_unit rejects non-lengths and non-positive values", "[io][fast]") {
  check_problem(problem_of("[grains]\ntess_unit = \"1 s\"\n"), "grains.tess_unit", 2);
  check_problem(problem_of("[grains]\ntess_unit = 0\n"), "grains.tess_unit", 2);
}

TEST_CASE("load_scene reads a file and names a missing one", "[io][fast]") {
  const fs::path dir = scratch_folder();
  const std::string text = "[specimen]\ndiameter = \"25 mm\"\n";
  write_file(dir / "s.toml", text);
  const Scene scene = gbm::io::load_scene((dir / "s.toml").string());
  CHECK(scene.text == text);
  CHECK(scene.specimen.domain.diameter == Approx(0.025));

  const std::string missing = (dir / "absent.toml").string();
  try {
    gbm::io::load_scene(missing);
    FAIL("expected an InputError");
  } catch (const InputError& error) {
    REQUIRE(error.diagnostics().size() == 1);
    CHECK(error.diagnostics()[0].file == missing);
    CHECK_THAT(std::string(error.what()), Catch::Contains(missing));
  }
  CHECK_THROWS_AS(gbm::io::load_scene(dir.string()), InputError);

  // Problems in a loaded file name that file.
  write_file(dir / "bad.toml", "[specimen]\nfacets = 1\n");
  try {
    gbm::io::load_scene((dir / "bad.toml").string());
    FAIL("expected an InputError");
  } catch (const InputError& error) {
    REQUIRE(error.diagnostics().size() == 1);
    CHECK(error.diagnostics()[0].file == (dir / "bad.toml").string());
    CHECK(error.diagnostics()[0].line == 2);
  }
  fs::remove_all(dir);
}

TEST_CASE("Every scene shipped in apps/scenes is valid", "[io][fast]") {
  int n = 0;
  for (const auto& entry : fs::directory_iterator(GBM_SCENES)) {
    if (entry.path().extension() != ".toml") continue;
    INFO(entry.path().string());
    CHECK_NOTHROW(gbm::io::load_scene(entry.path().string()));
    ++n;
  }
  CHECK(n >= 5);
  // The calibration's start is the paper's Table 2, exactly.
  const Scene t2 = gbm::io::load_scene(GBM_SCENES "/ucs-small-table2.toml");
  const gbm::model::Material table2 = gbm::model::table2_material();
  CHECK(t2.material.grain.young == Approx(table2.grain.young).epsilon(1e-12));
  CHECK(t2.material.contact.normal_stiffness ==
        Approx(table2.contact.normal_stiffness).epsilon(1e-12));
  CHECK(t2.material.contact.shear_stiffness ==
        Approx(table2.contact.shear_stiffness).epsilon(1e-12));
  CHECK(t2.material.contact.tensile_strength ==
        Approx(table2.contact.tensile_strength).epsilon(1e-12));
  CHECK(t2.material.contact.cohesion == Approx(table2.contact.cohesion).epsilon(1e-12));
  CHECK(t2.material.contact.friction == Approx(table2.contact.friction).epsilon(1e-12));
  CHECK(t2.material.contact.strength_scatter == table2.contact.strength_scatter);
}

TEST_CASE("a line of 1e5 bad values is diagnosed in linear time and listed in part", "[io][fast]") {
  // Each diagnostic once walked its line from the start to its column: minutes for this.
  std::string vertices;
  for (int k = 0; k < 100000; ++k) vertices += k == 0 ? "[\"x\",1,1]" : ",[\"x\",1,1]";
  const std::string text =
      "[specimen]\nshape = \"polyhedra\"\n[[specimen.polyhedron]]\nvertices = [" + vertices + "]\n";
  try {
    parse_scene(text, "long.toml");
    FAIL("expected an InputError");
  } catch (const InputError& error) {
    const auto& all = error.diagnostics();
    REQUIRE(all.size() >= 100000);
    // The last one sits at the column of the last "x", counted in characters.
    CHECK(all[99999].line == 4);
    CHECK(all[0].column == 14);                   // vertices = [["x"
    CHECK(all[99999].column == 14 + 10 * 99999);  // ten characters per ,["x",1,1]
    CHECK(all[99999].value == "\"x\"");
    const std::string what = error.what();
    CHECK(std::count(what.begin(), what.end(), '\n') == 200);
    CHECK_THAT(what, Catch::Contains("more problems (the first 200 are listed)"));
  }
}

TEST_CASE("The scene refuses the quasi-static limits of docs/limits.md, with their lines",
          "[io][fast]") {
  auto problems = [](const std::string& text) {
    try {
      gbm::io::parse_scene(text, "limits.toml");
    } catch (const gbm::InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  const std::string damped0 = problems("[solver]\ndamping = 0\n");
  CHECK(damped0.find("limits.toml:2:11: solver.damping = 0") != std::string::npos);
  CHECK(damped0.find(">= 0.01 and < 1 in quasi-static mode") != std::string::npos);
  CHECK(problems("[solver]\nmode = \"dynamic\"\ndamping = 0\n").empty());
  CHECK(problems("[solver]\ndamping = 0.02\n").empty());
  const std::string unsafe = problems("[solver]\nsafety = 0.8\n");
  CHECK(unsafe.find("limits.toml:2:10: solver.safety = 0.8") != std::string::npos);
  CHECK(unsafe.find("> 0 and <= 0.5 in quasi-static mode") != std::string::npos);
  CHECK(problems("[solver]\nsafety = 0.5\n").empty());
  const std::string fast = problems("[protocol]\nmax_strain_rate = \"2e-4 1/s\"\n");
  CHECK(fast.find("limits.toml:2:19: protocol.max_strain_rate") != std::string::npos);
  CHECK(fast.find("<= 0.0001 per cycle in quasi-static mode") != std::string::npos);
  const std::string fixed =
      problems("[protocol]\nrate_control = \"fixed\"\nstrain_rate = \"1e-3 1/s\"\n");
  CHECK(fixed.find("limits.toml:3:15: protocol.strain_rate") != std::string::npos);
  CHECK(problems("[protocol]\nrate_control = \"fixed\"\nstrain_rate = \"1e-4 1/s\"\n").empty());
}

TEST_CASE("the built-in default scene's values are the struct defaults to the last bit",
          "[io][fast]") {
  // `gbm run` with no scene parses the default text; a scene file that omits a key takes the
  // struct default. A brittle peak follows the last bits, so the two must be the same numbers.
  const Scene d = gbm::io::default_scene();
  const gbm::model::Material m;
  CHECK(d.material.grain.young == m.grain.young);
  CHECK(d.material.grain.poisson == m.grain.poisson);
  CHECK(d.material.grain.density == m.grain.density);
  CHECK(d.material.contact.normal_stiffness == m.contact.normal_stiffness);
  CHECK(d.material.contact.shear_stiffness == m.contact.shear_stiffness);
  CHECK(d.material.contact.tensile_strength == m.contact.tensile_strength);
  CHECK(d.material.contact.cohesion == m.contact.cohesion);
  CHECK(d.material.contact.friction == m.contact.friction);
  CHECK(d.material.contact.residual_friction == m.contact.residual_friction);
  CHECK(d.material == m);
  const gbm::protocols::UcsSpec u;
  CHECK(d.ucs.strain_rate == u.strain_rate);
  CHECK(d.ucs.adaptive.max_strain_rate == u.adaptive.max_strain_rate);
  CHECK(d.ucs.adaptive.min_strain_rate == u.adaptive.min_strain_rate);
  CHECK(d.ucs.adaptive.crack_target == u.adaptive.crack_target);
  CHECK(d.ucs.adaptive.ratio_target == u.adaptive.ratio_target);
  CHECK(d.ucs.gauges.end_offset == u.gauges.end_offset);
  CHECK(d.ucs.lateral_from == u.lateral_from);
  CHECK(d.ucs.lateral_rate == u.lateral_rate);
  CHECK(d.ucs.lateral_limit == u.lateral_limit);
  const gbm::solver::Settings s;
  CHECK(d.solver.damping == s.damping);
  CHECK(d.solver.skin == s.skin);
  CHECK(d.solver.contact_gap == s.contact_gap);
  CHECK(d.specimen.domain.diameter == gbm::io::Scene{}.specimen.domain.diameter);
  CHECK(d.specimen.domain.height == gbm::io::Scene{}.specimen.domain.height);
}

TEST_CASE("A creep scene maps its load, its corrosion and its integrator into the spec",
          "[io][fast]") {
  const Scene s = parse_scene(
      "[protocol]\nkind = \"creep\"\nucs = \"52 MPa\"\nstress_fraction = 0.85\n"
      "load_rate = \"2e-7 1/s\"\nhold_tolerance = 2e-3\nmax_time = \"100 h\"\n"
      "snapshot_times = [\"1 h\", \"1e5 s\"]\ngauge_lateral_pairs = 12\ngauge_axial_pairs = 4\n"
      "[corrosion]\nb1_tension = \"1.8e-3 MPa/s\"\nb2 = \"3.5e-8 1/Pa\"\nb1_shear = \"2e-3 "
      "MPa/s\"\n"
      "threshold_fraction = 0.5\nintegrator = \"event\"\nwindow = 0.01\nrelax_cycles = 5000\n"
      "relaxation = \"whole\"\nwake_fraction = 0.5\nring = 2\nsweep_cycles = 40\n"
      "relax_damping = 0.9\n",
      "creep.toml");
  REQUIRE(s.protocol == Scene::Protocol::creep);
  const gbm::protocols::CreepSpec& c = s.creep;
  CHECK(c.ucs == Approx(52e6));
  CHECK(gbm::protocols::creep_target(c) == Approx(0.85 * 52e6));
  CHECK(c.load_rate == Approx(2e-7));
  CHECK(c.hold_tolerance == Approx(2e-3));
  CHECK(c.max_time == Approx(3.6e5));
  REQUIRE(c.snapshot_times.size() == 2);
  CHECK(c.snapshot_times[0] == Approx(3600));
  CHECK(c.gauges.lateral_pairs == 12);
  CHECK(c.gauges.axial_pairs == 4);
  // B1 in Pa/s, B2 in 1/Pa: a shared key sets both modes, a mode's own key one.
  CHECK(c.corrosion.law.b1_tension == Approx(1.8e3));
  CHECK(c.corrosion.law.b1_shear == Approx(2e3));
  CHECK(c.corrosion.law.b2_tension == Approx(3.5e-8));
  CHECK(c.corrosion.law.b2_shear == Approx(3.5e-8));
  CHECK(c.corrosion.threshold_fraction == Approx(0.5));
  CHECK(c.integrator.integrator == gbm::solver::CreepIntegrator::event);
  CHECK(c.integrator.window == Approx(0.01));
  CHECK(c.integrator.relax_cycles == 5000);
  CHECK_FALSE(c.integrator.local);
  CHECK(c.integrator.wake_fraction == Approx(0.5));
  CHECK(c.integrator.ring == 2);
  CHECK(c.integrator.sweep_cycles == 40);
  CHECK(c.integrator.relax_damping == Approx(0.9));
  // The coupled integrator, its step and the threshold of the peak strength.
  const Scene k = parse_scene(
      "[protocol]\nkind = \"creep\"\nucs = \"52 MPa\"\n[corrosion]\nb1 = \"1.8e-3 MPa/s\"\n"
      "integrator = \"coupled\"\nstep_cycles = 500\nthreshold_of = \"peak\"\nmin_step = "
      "\"0.01 s\"\nmax_step = \"1e4 s\"\nratio_threshold = 1e-4\n",
      "k.toml");
  CHECK(k.creep.integrator.integrator == gbm::solver::CreepIntegrator::coupled);
  CHECK(k.creep.integrator.step_cycles == 500);
  CHECK(k.creep.integrator.ratio_threshold == Approx(1e-4));
  CHECK(k.creep.corrosion.threshold_of == gbm::solver::ThresholdOf::peak);
  // The defaults: a local relaxation with its sweep, the platens still within 1e-4 of the target.
  const Scene d = parse_scene("[protocol]\nkind = \"creep\"\nucs = \"52 MPa\"\n", "d.toml");
  CHECK(d.creep.integrator.step_cycles == 200);
  CHECK(problem_of("[protocol]\nkind = \"creep\"\nucs = \"52 MPa\"\n[corrosion]\nintegrator = "
                   "\"coupled\"\nstep_cycles = 15\n")
            .key == "corrosion.step_cycles");
  CHECK(problem_of("[protocol]\nkind = \"creep\"\nucs = \"52 MPa\"\n[corrosion]\nthreshold_of = "
                   "\"ucs\"\n")
            .key == "corrosion.threshold_of");
  // The shear platen's normal: a choice, for a shear test on platens only.
  CHECK(parse_scene("[protocol]\nkind = \"creep\"\nloading = \"shear\"\nstress = \"4 MPa\"\n"
                    "shear_normal = \"unloaded\"\n",
                    "n.toml")
            .creep.shear_normal == gbm::protocols::ShearNormal::unloaded);
  CHECK(problem_of("[protocol]\nkind = \"creep\"\nloading = \"tension\"\nstress = \"4 MPa\"\n"
                   "shear_normal = \"free\"\n")
            .key == "protocol.shear_normal");
  // The peak strength is protocol.ucs: refused without it, before any run.
  CHECK(problem_of("[protocol]\nkind = \"creep\"\nstress = \"40 MPa\"\n[corrosion]\nthreshold_of = "
                   "\"peak\"\n")
            .key == "corrosion.threshold_of");
  CHECK(d.creep.corrosion.threshold_of == gbm::solver::ThresholdOf::sub_contact);
  CHECK(d.creep.integrator.local);
  CHECK(d.creep.integrator.sweep_cycles == 20);
  CHECK(d.creep.hold_deadband == Approx(1e-4));
  CHECK_FALSE(d.creep.traction);
  CHECK(parse_scene("[protocol]\nkind = \"creep\"\nloading = \"tension\"\nboundary = "
                    "\"traction\"\nstress = \"2 MPa\"\n",
                    "t.toml")
            .creep.traction);
  // An absolute target.
  CHECK(gbm::protocols::creep_target(
            parse_scene("[protocol]\nkind = \"creep\"\nstress = \"40 MPa\"\n", "a.toml").creep) ==
        Approx(40e6));
}

TEST_CASE("The corrosion's temperature and humidity keys map into its environment", "[io][fast]") {
  const std::string creep = "[protocol]\nkind = \"creep\"\nucs = \"52 MPa\"\n";
  const Scene r = parse_scene(creep +
                                  "[corrosion]\nb1 = \"1 MPa/s\"\nb2 = \"3e-8 1/Pa\"\n"
                                  "temperature = \"60 degC\"\nactivation_energy = "
                                  "\"60 kJ/mol\"\nhumidity = 0.5\nhumidity_order = 1.5\n",
                              "t.toml");
  const auto& e = r.creep.corrosion.environment;
  CHECK_FALSE(e.activation);
  CHECK(e.temperature == Approx(333.15));
  CHECK(e.reference_temperature == Approx(293.15));
  CHECK(e.activation_energy == Approx(60e3));
  CHECK(e.humidity == 0.5);
  CHECK(e.humidity_order == 1.5);
  CHECK(parse_scene(creep + "[corrosion]\ntemperature = \"300 K\"\nactivation_energy = "
                            "\"1 kJ/mol\"\n",
                    "k.toml")
            .creep.corrosion.environment.temperature == Approx(300.0));
  const Scene a = parse_scene(creep +
                                  "[corrosion]\nrate_prefactor = \"1e12 Pa/s\"\n"
                                  "activation_volume = \"85 cm3/mol\"\nactivation_energy = "
                                  "\"80 kJ/mol\"\nsurface_term = \"5 kJ/mol\"\n",
                              "a.toml");
  const auto& ea = a.creep.corrosion.environment;
  CHECK(ea.activation);
  CHECK(ea.prefactor_tension == Approx(1e12));
  CHECK(ea.prefactor_shear == Approx(1e12));
  CHECK(ea.activation_volume_tension == Approx(85e-6));
  CHECK(ea.surface_term == Approx(5e3));
  SECTION("a temperature without its activation energy") {
    check_problem(problem_of(creep + "[corrosion]\ntemperature = \"60 degC\"\n"),
                  "corrosion.temperature", 5);
  }
  SECTION("a temperature that is not one") {
    check_problem(problem_of(creep + "[corrosion]\ntemperature = \"60 MPa\"\n"),
                  "corrosion.temperature", 5);
  }
  SECTION("zero kelvin") {
    check_problem(problem_of(creep + "[corrosion]\ntemperature = \"-273.15 degC\"\n"),
                  "corrosion.temperature", 5);
  }
  SECTION("an activation energy that is not a molar energy") {
    check_problem(problem_of(creep + "[corrosion]\nactivation_energy = \"60 kJ\"\n"),
                  "corrosion.activation_energy", 5);
  }
  SECTION("a humidity of zero") {
    check_problem(problem_of(creep + "[corrosion]\nhumidity = 0\n"), "corrosion.humidity", 5,
                  false);
  }
  SECTION("both forms") {
    check_problem(problem_of(creep + "[corrosion]\nb1 = \"1 MPa/s\"\nrate_prefactor = "
                                     "\"1e12 Pa/s\"\n"),
                  "corrosion.b1", 5, false, false);
  }
  SECTION("a surface term in the reference form") {
    check_problem(problem_of(creep + "[corrosion]\nsurface_term = \"5 kJ/mol\"\n"),
                  "corrosion.surface_term", 5, false, false);
  }
}

TEST_CASE("Creep and corrosion keys out of place or out of range are refused", "[io][fast]") {
  const std::string creep = "[protocol]\nkind = \"creep\"\nucs = \"52 MPa\"\n";
  SECTION("[corrosion] without a creep protocol") {
    check_problem(problem_of("[corrosion]\nb1 = \"1 MPa/s\"\n"), "corrosion", 1, false, true,
                  false);
  }
  SECTION("a negative B1") {
    check_problem(problem_of(creep + "[corrosion]\nb1 = \"-1 MPa/s\"\n"), "corrosion.b1", 5);
  }
  SECTION("a B1 that is not a stress rate") {
    check_problem(problem_of(creep + "[corrosion]\nb1 = \"1 MPa\"\n"), "corrosion.b1", 5);
  }
  SECTION("a B2 that is not an inverse stress") {
    check_problem(problem_of(creep + "[corrosion]\nb2 = \"3.5e-8 1/s\"\n"), "corrosion.b2", 5);
  }
  SECTION("a shared and a per-mode B1") {
    check_problem(problem_of(creep + "[corrosion]\nb1 = \"1 MPa/s\"\nb1_tension = \"1 MPa/s\"\n"),
                  "corrosion.b1_tension", 6, false, false);
  }
  SECTION("a threshold fraction above 1") {
    check_problem(problem_of(creep + "[corrosion]\nthreshold_fraction = 1.5\n"),
                  "corrosion.threshold_fraction", 5, false);
  }
  SECTION("an unknown integrator") {
    check_problem(problem_of(creep + "[corrosion]\nintegrator = \"euler\"\n"),
                  "corrosion.integrator", 5, false);
  }
  SECTION("a negative window") {
    check_problem(problem_of(creep + "[corrosion]\nwindow = -0.1\n"), "corrosion.window", 5, false);
  }
  SECTION("an unknown key") {
    check_problem(problem_of(creep + "[corrosion]\nb3 = 1\n"), "corrosion.b3", 5, false, false);
  }
  SECTION("an unknown boundary") {
    check_problem(problem_of(creep + "boundary = \"rollers\"\n"), "protocol.boundary", 4, false);
  }
  SECTION("an unknown relaxation, a wake fraction of 0, a ring out of range") {
    check_problem(problem_of(creep + "[corrosion]\nrelaxation = \"partial\"\n"),
                  "corrosion.relaxation", 5, false);
    check_problem(problem_of(creep + "[corrosion]\nwake_fraction = 0\n"), "corrosion.wake_fraction",
                  5, false);
    check_problem(problem_of(creep + "[corrosion]\nring = 65\n"), "corrosion.ring", 5, false);
    check_problem(problem_of(creep + "[corrosion]\nsweep_cycles = -1\n"), "corrosion.sweep_cycles",
                  5, false);
    // Inside [0, 1), but undamped enough never to settle.
    check_problem(problem_of(creep + "[corrosion]\nrelax_damping = 0.005\n"),
                  "corrosion.relax_damping", 5, false);
  }
  SECTION("snapshot times that are not an array, or not times") {
    check_problem(problem_of(creep + "snapshot_times = \"1 h\"\n"), "protocol.snapshot_times", 4,
                  false);
    check_problem(problem_of(creep + "snapshot_times = [\"1 h\", \"2 mm\"]\n"),
                  "protocol.snapshot_times[1]", 4);
  }
  SECTION("a first step above the longest") {
    check_problem(problem_of(creep + "[corrosion]\nmax_step = \"10 s\"\nfirst_step = \"20 s\"\n"),
                  "corrosion.first_step", 6);
  }
  SECTION("a target stress at the UCS") {
    check_problem(problem_of(creep + "stress = \"52 MPa\"\n"), "protocol.stress", 4);
  }
  SECTION("a target fraction of 1") {
    check_problem(problem_of(creep + "stress_fraction = 1\n"), "protocol.stress_fraction", 4,
                  false);
  }
  SECTION("gauge pairs out of range, in a creep and in a UCS scene") {
    check_problem(problem_of(creep + "gauge_lateral_pairs = 0\n"), "protocol.gauge_lateral_pairs",
                  4, false);
    check_problem(problem_of(creep + "gauge_axial_pairs = 65\n"), "protocol.gauge_axial_pairs", 4,
                  false);
    check_problem(problem_of("[protocol]\nkind = \"ucs\"\ngauge_lateral_pairs = 1.5\n"),
                  "protocol.gauge_lateral_pairs", 3, false);
  }
  SECTION("no target at all") {
    const auto d = problems_of("[protocol]\nkind = \"creep\"\n");
    REQUIRE(d.size() == 1);
    CHECK(d[0].key == "protocol.ucs");
  }
  SECTION("a UCS key in a creep protocol is fine, a UCS-test key is not") {
    check_problem(problem_of(creep + "post_peak = \"lateral\"\n"), "protocol.post_peak", 4, false,
                  false);
  }
}

TEST_CASE("Snapshots that would share a name are refused, naming the element they repeat",
          "[io][fast]") {
  // A UCS snapshot is named by its fraction to the nearest percent: 1.0 twice, or 0.501 beside
  // 0.5, would write one file twice.
  const Diagnostic same = problem_of("[protocol]\nsnapshots = [0.5, 1.0, 1.0]\n");
  check_problem(same, "protocol.snapshots[2]", 2, false);
  CHECK(same.value == "1.0");
  CHECK(same.message.find("protocol.snapshots[1]") != std::string::npos);
  CHECK(same.message.find("\"peak\"") != std::string::npos);
  const Diagnostic near = problem_of("[protocol]\nsnapshots = [0.5, 0.501]\n");
  check_problem(near, "protocol.snapshots[1]", 2, false);
  CHECK(near.message.find("pre_peak_50") != std::string::npos);
  CHECK(parse_scene("[protocol]\nsnapshots = [0.5, 0.51, 1.0]\n", "ok.toml")
            .ucs.snapshot_fractions.size() == 3);
  // A creep snapshot is named by its real time to the whole second.
  const std::string creep = "[protocol]\nkind = \"creep\"\nucs = \"52 MPa\"\nsnapshot_times = ";
  const Diagnostic time = problem_of(creep + "[\"1e4 s\", \"10000.4 s\"]\n");
  check_problem(time, "protocol.snapshot_times[1]", 4, false);
  CHECK(time.message.find("\"t_10000\"") != std::string::npos);
  CHECK(parse_scene(creep + "[\"1e4 s\", \"10001 s\"]\n", "ok.toml").creep.snapshot_times.size() ==
        2);
}

TEST_CASE("A rule between two keys is judged on the values after defaults, at the key written",
          "[io][fast]") {
  // Each scene writes one key of a pair; the other keeps its default, and the pair breaks the
  // rule: gbm scene refuses it (before, gbm run did, without a file or line).
  const std::string creep = "[protocol]\nkind = \"creep\"\nucs = \"52 MPa\"\n";
  struct Case {
    std::string text;
    std::string key;
    int line;
  };
  const Case cases[] = {
      {"[protocol]\nrecord_interval = 7\n", "protocol.record_interval", 2},
      {creep + "hold_tolerance = 1e-5\n", "protocol.hold_tolerance", 4},
      {creep + "fail_drop = 1e-4\n", "protocol.fail_drop", 4},
      {creep + "[corrosion]\nmax_step = \"1e-2 s\"\n", "corrosion.max_step", 5},
      {creep + "[corrosion]\nmin_step = \"10 s\"\n", "corrosion.min_step", 5},
      {"[solver]\ncontact_search = true\nskin = \"1e-9 m\"\n", "solver.skin", 3},
  };
  for (const Case& c : cases) {
    INFO(c.text);
    const Diagnostic d = problem_of(c.text);
    check_problem(d, c.key, c.line, c.key.find("interval") == std::string::npos);
    CHECK(d.range.find('=') != std::string::npos);  // it quotes the other key's value
  }
  // The same keys within the rule are accepted.
  CHECK_NOTHROW(parse_scene("[protocol]\nrecord_interval = 10\n", "ok.toml"));
  CHECK_NOTHROW(parse_scene(creep + "fail_drop = 0.01\nhold_tolerance = 5e-4\n", "ok.toml"));
  CHECK_NOTHROW(parse_scene(creep + "[corrosion]\nmax_step = \"1 s\"\n", "ok.toml"));
}

TEST_CASE("A gauge end offset the scene writes must fit a quarter of the specimen's height",
          "[io][fast]") {
  // On a 20 mm specimen the offset is cut to 5 mm: a written 9.9 mm or 1 m was silently the
  // default's result. Now it is refused; the default is still cut to fit a short specimen.
  const std::string cylinder =
      "[specimen]\nshape = \"cylinder\"\ndiameter = \"10 mm\"\nheight = \"20 mm\"\n";
  for (const char* value : {"\"9.9 mm\"", "\"1 m\""}) {
    const Diagnostic d = problem_of(cylinder + "[protocol]\ngauge_end_offset = " + value + "\n");
    check_problem(d, "protocol.gauge_end_offset", 6);
    CHECK(d.range.find("0.005 m") != std::string::npos);
  }
  CHECK(parse_scene(cylinder + "[protocol]\ngauge_end_offset = \"5 mm\"\n", "ok.toml")
            .ucs.gauges.end_offset == Approx(0.005));
  CHECK_NOTHROW(parse_scene(cylinder, "default.toml"));
  const Diagnostic creep =
      problem_of(cylinder +
                 "[protocol]\nkind = \"creep\"\nucs = \"70 MPa\"\ngauge_end_offset = "
                 "\"6 mm\"\n");
  check_problem(creep, "protocol.gauge_end_offset", 8);
}

TEST_CASE("gbm scene assembles the grains a scene gives itself and refuses those that make none",
          "[io][fast]") {
  // Each was accepted by the scene reader and refused only when the specimen was built.
  // A cube of edge `size` (m) at the origin.
  auto cube = [](const std::string& size) {
    std::string s = "[[specimen.polyhedron]]\nunit = \"m\"\nvertices = [";
    for (int c = 0; c < 8; ++c) {
      s += c > 0 ? ", [" : "[";
      for (int k = 0; k < 3; ++k) s += std::string(k > 0 ? "," : "") + ((c >> k) & 1 ? size : "0");
      s += "]";
    }
    return s + "]\n";
  };
  const std::string head = "[specimen]\nshape = \"polyhedra\"\n";
  // A cube of 1e-100 m: its hull has no volume at the engine's tolerance.
  try {
    gbm::io::parse_scene(head + cube("1e-100"), "tiny.toml");
    FAIL("expected an InputError");
  } catch (const InputError& e) {
    CHECK(e.diagnostics().front().key == "specimen.polyhedron[0].vertices");
    CHECK(e.diagnostics().front().file == "tiny.toml");
    CHECK(e.diagnostics().front().line == 3);
  }
  // Two identical cubes do not make one specimen.
  try {
    gbm::io::parse_scene(head + cube("0.001") + cube("0.001"), "twin.toml");
    FAIL("expected an InputError");
  } catch (const InputError& e) {
    CHECK(e.diagnostics().front().key == "specimen.polyhedron");
    CHECK_THAT(e.diagnostics().front().message, Catch::Contains("do not make a specimen"));
  }
  // One cube is a specimen.
  CHECK(gbm::io::parse_scene(head + cube("0.001"), "one.toml").specimen.domain.polyhedra.size() ==
        1);

  // A .tess file scaled to 1e-300 m, and one flattened onto z = 0.
  const fs::path dir = scratch_folder();
  fs::copy_file(std::string(GBM_TEST_DATA) + "/two_cubes.tess", dir / "cells.tess");
  write_file(dir / "unit.toml", "[grains]\ntess_file = \"cells.tess\"\ntess_unit = \"1e-300 m\"\n");
  CHECK_THROWS_AS(gbm::io::load_scene((dir / "unit.toml").string()), InputError);
  std::ifstream in(dir / "cells.tess");
  std::string line, flat;
  bool vertices = false;
  while (std::getline(in, line)) {
    if (line.find("**") != std::string::npos) vertices = line.find("**vertex") != std::string::npos;
    std::istringstream words(line);
    std::vector<std::string> w{std::istream_iterator<std::string>(words), {}};
    if (vertices && w.size() == 5) line = w[0] + " " + w[1] + " " + w[2] + " 0 " + w[4];
    flat += line + "\n";
  }
  write_file(dir / "flat.tess", flat);
  write_file(dir / "flat.toml", "[grains]\ntess_file = \"flat.tess\"\n");
  CHECK_THROWS_AS(gbm::io::load_scene((dir / "flat.toml").string()), InputError);
  write_file(dir / "good.toml", "[grains]\ntess_file = \"cells.tess\"\ntess_unit = \"1 mm\"\n");
  CHECK(gbm::io::load_scene((dir / "good.toml").string()).specimen.grains.imported_cells !=
        nullptr);
  fs::remove_all(dir);
}

TEST_CASE("The scene reader and the engine take a key's range from the one bound beside its spec",
          "[io][fast]") {
  // Each bound's ends, written into the default scene: an inclusive end is read, an open one is
  // refused with the bound's own words; the engine's check (gbm::check) agrees on both.
  struct Case {
    const gbm::Bound& bound;
    const char* unit;    // the SI unit the value is written in ("" for a number)
    bool creep = false;  // written into creep-small.toml, not the default scene
  };
  namespace mb = gbm::model::bounds;
  namespace sb = gbm::solver::bounds;
  namespace pb = gbm::protocols::bounds;
  namespace cb = gbm::protocols::creep_bounds;
  namespace ib = gbm::solver::creep_settings_bounds;
  namespace gb = gbm::geometry::bounds;
  const std::vector<Case> cases{{gb::diameter, "m"},
                                {gb::height, "m"},
                                {gb::facets, ""},
                                {gb::count, ""},
                                {gb::regularisation, ""},
                                {gb::diameq_sd, ""},
                                {gb::roundness_mean, ""},
                                {gb::roundness_sd, ""},
                                {gb::iterations, ""},
                                {pb::stop_fraction, ""},
                                {pb::strain_limit, ""},
                                {pb::max_cycles, ""},
                                {pb::ratio_target, ""},
                                {pb::crack_target, "1/s"},
                                {pb::max_strain_rate, "1/s"},
                                {pb::min_strain_rate, "1/s"},
                                {pb::relax_ratio, ""},
                                {pb::lateral_limit, ""},
                                {pb::lateral_response, ""},
                                {pb::lateral_from, "Pa"},
                                {pb::lateral_rate, "1/s"},
                                {mb::grain_young, "Pa"},
                                {mb::grain_poisson, ""},
                                {mb::grain_density, "kg/m3"},
                                {mb::normal_stiffness, "Pa/m"},
                                {mb::shear_stiffness, "Pa/m"},
                                {mb::tensile_strength, "Pa"},
                                {mb::cohesion, "Pa"},
                                {mb::friction, "rad"},
                                {mb::strength_scatter, ""},
                                {sb::damping, ""},
                                {sb::safety, ""},
                                {sb::runaway_fraction, ""},
                                {cb::precrack_width, "m", true},
                                {cb::stress_fraction, "", true},
                                {cb::ucs, "Pa", true},
                                {cb::load_rate, "1/s", true},
                                {cb::load_response, "", true},
                                {cb::hold_tolerance, "", true},
                                {cb::creep_strain_limit, "", true},
                                {cb::lateral_limit, "", true},
                                {cb::max_time, "s", true},
                                {cb::max_steps, "", true},
                                {pb::max_cycles, "", true},
                                {cb::load_cycles, "", true},
                                {ib::shrink, "", true},
                                {ib::grow, "", true},
                                {ib::ratio_threshold, "", true},
                                {ib::max_loss, "", true},
                                {ib::window, "", true},
                                {ib::step_cycles, "", true},
                                {ib::relax_ratio, "", true},
                                {ib::relax_cycles, "", true},
                                {ib::wake_fraction, "", true},
                                {ib::ring, "", true},
                                {ib::sweep_cycles, "", true},
                                {ib::relax_damping, "", true}};
  const std::string ucs(gbm::io::default_scene_text());
  std::ifstream in(std::string(GBM_SCENES) + "/creep-small.toml");
  const std::string creep{std::istreambuf_iterator<char>(in), {}};
  for (const Case& c : cases) {
    const std::string& base = c.creep ? creep : ucs;
    for (const bool lower : {true, false}) {
      const double end = lower ? c.bound.interval.lower : c.bound.interval.upper;
      const bool inclusive =
          lower ? c.bound.interval.lower_inclusive : c.bound.interval.upper_inclusive;
      if (!std::isfinite(end)) continue;
      // The quasi-static limits, residual friction <= friction and hold_tolerance < fail_drop
      // are rules between keys: write the ends in dynamic mode, without residual friction, and
      // with fail_drop at its largest.
      std::string text = gbm::io::set_scene_key(base, "solver.mode", "dynamic", "bound");
      text = gbm::io::set_scene_key(text, "material.contact.residual_friction", "0", "bound");
      if (c.creep) text = gbm::io::set_scene_key(text, "protocol.fail_drop", "0.99", "bound");
      const std::string value =
          *c.unit ? fmt::format("\"{:.17g} {}\"", end, c.unit) : fmt::format("{:.17g}", end);
      text = gbm::io::set_scene_key(text, c.bound.key, value, "bound");
      INFO(c.bound.key << " = " << value);
      std::vector<Diagnostic> engine;
      gbm::check(engine, c.bound, end);
      CHECK(engine.empty() == inclusive);
      if (inclusive) {
        CHECK_NOTHROW(gbm::io::parse_scene(text, "bound"));
      } else {
        try {
          gbm::io::parse_scene(text, "bound");
          FAIL("expected an InputError");
        } catch (const InputError& e) {
          CHECK(e.diagnostics().front().key == c.bound.key);
          CHECK(e.diagnostics().front().range == c.bound.range);
        }
      }
    }
  }
}

namespace {

/// A [minerals] section of two minerals, "a" (40 %) and "b" (60 %), and the a-b interface.
std::string two_minerals(const std::string& a_extra = "", const std::string& ab_extra = "") {
  return "[minerals]\nseed = 3\n"                                                      // 1-2
         "[[minerals.mineral]]\nname = \"a\"\nfraction = 0.4\nyoung = \"30 GPa\"\n" +  // 3-6
         a_extra +
         "[[minerals.mineral]]\nname = \"b\"\nfraction = 0.6\n"
         "[[minerals.interface]]\nbetween = [\"a\", \"b\"]\nnormal_stiffness = \"10 GPa/mm\"\n" +
         ab_extra;
}

}  // namespace

TEST_CASE("A [minerals] section maps its minerals and interfaces, with [material]'s defaults",
          "[io][fast]") {
  const Scene s =
      parse_scene("[material.grain]\npoisson = 0.2\n[material.contact]\ncohesion = \"20 MPa\"\n" +
                      two_minerals("density = \"2650 kg/m3\"\n", "friction = \"35 deg\"\n"),
                  "test.toml");
  const gbm::model::Minerals& m = s.material.minerals;
  REQUIRE(m.list.size() == 2);
  CHECK(m.seed == 3);
  CHECK(m.list[0].name == "a");
  CHECK(m.list[0].fraction == 0.4);
  CHECK(m.list[0].grain.young == Approx(30e9));
  CHECK(m.list[0].grain.poisson == 0.2);  // [material.grain]'s
  CHECK(m.list[0].grain.density == Approx(2650));
  CHECK(m.list[1].grain.young == s.material.grain.young);
  REQUIRE(m.interfaces.size() == 3);
  const auto& ab = m.interfaces[gbm::model::interface_index(0, 1)];
  CHECK(ab.normal_stiffness == Approx(10e12));
  CHECK(ab.friction == Approx(35 * degree));
  CHECK(ab.cohesion == Approx(20e6));  // [material.contact]'s
  CHECK_FALSE(ab.b1_tension.has_value());
  // A pair the scene leaves out is [material.contact]'s.
  CHECK(m.interfaces[gbm::model::interface_index(1, 1)] ==
        gbm::model::interface_of(s.material.contact));
  // No [minerals]: none.
  CHECK(parse_scene("", "test.toml").material.minerals.empty());
}

TEST_CASE("[minerals] keys out of place or out of range are refused with their keys",
          "[io][fast]") {
  SECTION("fractions that do not add up to 1") {
    const Diagnostic d = problem_of(
        "[minerals]\n[[minerals.mineral]]\nname = \"a\"\nfraction = 0.4\n"
        "[[minerals.mineral]]\nname = \"b\"\nfraction = 0.5\n");
    CHECK(d.key == "minerals.mineral.fraction");
    CHECK(d.value == "0.9");
  }
  SECTION("a fraction above 1, a negative Young's modulus") {
    const auto d = problems_of(
        "[minerals]\n[[minerals.mineral]]\nname = \"a\"\nfraction = 1.5\nyoung = \"-3 GPa\"\n");
    bool fraction = false, young = false;
    for (const Diagnostic& x : d) {
      fraction = fraction || x.key == "minerals.mineral[0].fraction";
      young = young || (x.key == "minerals.mineral[0].young" && x.line == 5);
    }
    CHECK(fraction);
    CHECK(young);
  }
  SECTION("a mineral without a name, or a name twice") {
    check_problem(problem_of("[minerals]\n[[minerals.mineral]]\nfraction = 1\n"),
                  "minerals.mineral[0].name", 2, false, true, false);
    check_problem(problem_of("[minerals]\n[[minerals.mineral]]\nname = \"a\"\nfraction = 0.5\n"
                             "[[minerals.mineral]]\nname = \"a\"\nfraction = 0.5\n"),
                  "minerals.mineral[1].name", 6, false);
  }
  SECTION("no minerals") {
    check_problem(problem_of("[minerals]\nseed = 1\n"), "minerals.mineral", 1, false, true, false);
  }
  SECTION("an interface of an unknown mineral, of one mineral, or given twice") {
    check_problem(
        problem_of(two_minerals() + "[[minerals.interface]]\nbetween = [\"a\", \"quartz\"]\n"),
        "minerals.interface[1].between", 14, false);
    check_problem(problem_of(two_minerals() + "[[minerals.interface]]\nbetween = [\"a\"]\n"),
                  "minerals.interface[1].between", 14, false);
    check_problem(problem_of(two_minerals() + "[[minerals.interface]]\nbetween = [\"b\", \"a\"]\n"),
                  "minerals.interface[1].between", 14, false);
  }
  SECTION("an interface's stiffness, friction and an unknown key") {
    check_problem(problem_of(two_minerals("", "shear_stiffness = \"0 GPa/mm\"\n")),
                  "minerals.interface[0].shear_stiffness", 13);
    check_problem(problem_of(two_minerals("", "residual_friction = \"40 deg\"\n")),
                  "minerals.interface[0].residual_friction", 13);
    check_problem(problem_of(two_minerals("", "kn = 3\n")), "minerals.interface[0].kn", 13, false,
                  false);
  }
  SECTION("an interface's corrosion constants outside a creep test, or not a stress rate") {
    check_problem(problem_of(two_minerals("", "b1_tension = \"1 MPa/s\"\n")),
                  "minerals.interface[0]", 10, false, true, false);
    check_problem(problem_of("[protocol]\nkind = \"creep\"\nucs = \"52 MPa\"\n" +
                             two_minerals("", "b1_tension = \"1 MPa\"\n")),
                  "minerals.interface[0].b1_tension", 16);
  }
}

TEST_CASE("Sub-grains and [material.intragranular] map into the spec, and are refused out of range",
          "[io][fast]") {
  const Scene s = parse_scene(
      "[grains]\ncount = 100\nsubgrains = 4\n[material.contact]\ncohesion = \"20 MPa\"\n"
      "[material.intragranular]\ntensile_strength = \"9 MPa\"\nnormal_stiffness = \"170 GPa/mm\"\n",
      "test.toml");
  CHECK(s.specimen.grains.subgrains == 4);
  REQUIRE(s.material.intragranular.has_value());
  CHECK(s.material.intragranular->tensile_strength == Approx(9e6));
  CHECK(s.material.intragranular->normal_stiffness == Approx(170e12));
  CHECK(s.material.intragranular->cohesion == Approx(20e6));  // [material.contact]'s
  CHECK_FALSE(parse_scene("", "test.toml").material.intragranular.has_value());
  CHECK(parse_scene("", "test.toml").specimen.grains.subgrains == 1);
  check_problem(problem_of("[grains]\nsubgrains = 0\n"), "grains.subgrains", 2, false);
  check_problem(problem_of("[grains]\nsubgrains = 65\n"), "grains.subgrains", 2, false);
  check_problem(problem_of("[grains]\ncount = 1000000\nsubgrains = 4\n"), "grains.subgrains", 3,
                false);
  check_problem(problem_of("[material.intragranular]\ncohesion = \"-1 MPa\"\n"),
                "material.intragranular.cohesion", 2);
  check_problem(problem_of("[material.intragranular]\nfriction = \"3 deg\"\n"),
                "material.intragranular.friction", 2);
  check_problem(problem_of("[material.intragranular]\nb1_shear = \"1 MPa/s\"\n"),
                "material.intragranular", 1, false, true, false);
  check_problem(problem_of("[material.intragranular]\nkn = 1\n"), "material.intragranular.kn", 2,
                false, false);
}
