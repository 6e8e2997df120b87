// Stability at the extremes: each input pushed to its limits on a small specimen. The engine must
// either run stably (finite values, no inverted zone, kinetic energy small against the work of the
// platens, the unbalanced-force ratio falling once loading stops) or refuse the scene before any
// cycle with an error naming the key, the value and the accepted range. docs/limits.md records
// what each case does.

#include <catch2/catch.hpp>

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "engine/core/diagnostics.hpp"
#include "engine/geometry/tessellation.hpp"
#include "engine/geometry/zoning.hpp"
#include "engine/model/model.hpp"
#include "engine/protocols/ucs.hpp"
#include "engine/solver/solver.hpp"
#include "io/scene.hpp"
#include "io/scene_edit.hpp"

using namespace gbm;

namespace {

/// A 60-grain cylinder, 10 mm x 20 mm, of the default material.
const char* small_scene = R"toml(
[scene]
name = "extreme"
[specimen]
shape = "cylinder"
diameter = "10 mm"
height = "20 mm"
facets = 24
[grains]
count = 60
seed = 3
[grains.morphology]
iterations = 4
[protocol]
kind = "ucs"
)toml";

using Sets = std::vector<std::pair<std::string, std::string>>;

std::string test_data_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

io::Scene scene_with(const Sets& sets) {
  std::string text = small_scene;
  for (const auto& [key, value] : sets) text = io::set_scene_key(text, key, value, "extreme");
  return io::parse_scene(text, "extreme");
}

/// What an elastic loading and a relaxation did.
struct Elastic {
  double strain = 0;           ///< platen strain reached
  double stress = 0;           ///< platen stress (Pa)
  double modulus = 0;          ///< stress / strain (Pa)
  double kinetic_max = 0;      ///< largest kinetic energy while loading (J)
  double work = 0;             ///< work of the platens (J), the strain energy at the end
  double ratio_loaded = 0;     ///< max ratio at the end of loading
  double ratio_relaxed = 0;    ///< after relaxing with the platens held
  double modulus_relaxed = 0;  ///< platen stress / strain after relaxing (Pa)
  long relax_cycles = 0;
  double worst_aspect = 0;  ///< of the zones
  bool finite = true;
};

/// Loads `scene`'s specimen between frictionless platens at `rate` per cycle for `cycles`
/// cycles, then holds the platens and relaxes for up to `relax` cycles.
Elastic load(const io::Scene& scene, double rate, long cycles, long relax = 3000) {
  const geometry::Tessellation t = geometry::tessellate(scene.specimen);
  const geometry::Mesh mesh = geometry::zone_tessellation(t, scene.specimen.zoning);
  model::Model m = model::build_model(mesh, scene.material);
  const double aspect = geometry::zone_quality(mesh).worst_aspect;
  double lo = 1e300, hi = -1e300;
  for (const double z : m.points.z) {
    lo = std::min(lo, z);
    hi = std::max(hi, z);
  }
  const double height = hi - lo;
  double area = 0.0;  // of the platens: pi r^2 of the bounding radius is enough here
  {
    double r = 0.0;
    for (std::size_t i = 0; i < m.points.size(); ++i)
      r = std::max(r, std::hypot(m.points.x[i], m.points.y[i]));
    area = 3.141592653589793 * r * r;
  }
  const double v = 0.5 * rate * height;
  using geometry::Boundary;
  solver::Solver s(m, scene.solver,
                   {{Boundary::top, 2, solver::Drive::velocity, -v},
                    {Boundary::bottom, 2, solver::Drive::velocity, v}});
  Elastic e;
  e.worst_aspect = aspect;
  const long chunk = 20;
  for (long done = 0; done < cycles; done += chunk) {
    s.cycle(chunk);
    const double k = s.kinetic_energy();
    e.finite = e.finite && std::isfinite(k) && std::isfinite(s.max_ratio());
    e.kinetic_max = std::max(e.kinetic_max, k);
  }
  e.ratio_loaded = s.max_ratio();
  e.strain = 2.0 * v * s.time() / height;
  const double force =
      0.5 * (s.boundary_force(Boundary::bottom).z() - s.boundary_force(Boundary::top).z());
  e.stress = force / area;
  e.modulus = e.stress / e.strain;
  e.work = s.strain_energy();
  s.set_velocity(Boundary::top, 2, 0.0);
  s.set_velocity(Boundary::bottom, 2, 0.0);
  const solver::SolveResult r = s.solve(1e-3, relax);
  e.ratio_relaxed = r.max_ratio;
  const double held =
      0.5 * (s.boundary_force(Boundary::bottom).z() - s.boundary_force(Boundary::top).z());
  e.modulus_relaxed = held / area / e.strain;
  e.relax_cycles = r.cycles;
  e.finite = e.finite && std::isfinite(e.stress) && std::isfinite(e.work);
  return e;
}

/// The UCS protocol to its end (or `cap` cycles).
protocols::UcsResult ucs(const io::Scene& scene, long cap) {
  const geometry::Tessellation t = geometry::tessellate(scene.specimen);
  const geometry::Mesh mesh = geometry::zone_tessellation(t, scene.specimen.zoning);
  model::Model m = model::build_model(mesh, scene.material);
  protocols::UcsSpec spec = scene.ucs;
  spec.max_cycles = cap;
  protocols::Observer quiet;
  return protocols::run_ucs(m, &mesh, scene.solver, spec, quiet);
}

/// The series estimate of the specimen's modulus: grains and one interface per grain in series,
/// 1 / E_est = 1 / E + 1 / (Kn d), d the equivalent grain diameter.
double series_modulus(const io::Scene& scene) {
  const geometry::Tessellation t = geometry::tessellate(scene.specimen);
  const double d = std::cbrt(6.0 * t.domain_volume / (3.141592653589793 * t.grain_count()));
  return 1.0 /
         (1.0 / scene.material.grain.young + 1.0 / (scene.material.contact.normal_stiffness * d));
}

/// The checks of a stable elastic loading: finite, kinetic energy a small part of the work, and
/// the ratio falling to `settled` (1e-3 by default) once the platens stop.
void check_stable(const Elastic& e, double kinetic_share, double settled = 1e-3) {
  INFO("loading modulus " << e.modulus * 1e-9 << " GPa, held " << e.modulus_relaxed * 1e-9
                          << " GPa, kinetic / work " << e.kinetic_max / e.work << ", ratio "
                          << e.ratio_loaded << " -> " << e.ratio_relaxed << " in " << e.relax_cycles
                          << " cycles");
  CHECK(e.finite);
  CHECK(e.work > 0.0);
  CHECK(e.kinetic_max < kinetic_share * e.work);
  CHECK(e.ratio_relaxed < settled);
  CHECK(e.ratio_relaxed < e.ratio_loaded);
}

}  // namespace

TEST_CASE("Extremes: contact stiffness from 1e-3 to 1e3 of the default ratio to the grains'",
          "[protocols][extremes][slow]") {
  const Elastic base = load(scene_with({}), 1e-6, 600, 20000);
  check_stable(base, 0.01);
  for (const double f : {1e-3, 1e3}) {
    INFO("Kn, Ks x " << f);
    const io::Scene scene =
        scene_with({{"material.contact.normal_stiffness", std::to_string(43.4635e12 * f)},
                    {"material.contact.shear_stiffness", std::to_string(21.7318e12 * f)}});
    const Elastic e = load(scene, 1e-6, 600, 20000);
    // Soft contacts: the specimen follows the series estimate (0.16 GPa). Stiff ones: loading
    // at 1e-6 per cycle outruns the slow modes (the ratio passes 1 and the loading modulus reads
    // 2.6 times high), yet the held specimen settles to the grains' modulus, slowly (the ratio
    // falls 500-fold in 20,000 cycles: the stiffness contrast widens the spectrum).
    check_stable(e, f < 1 ? 0.2 : 0.5, f < 1 ? 1e-3 : 5e-3);
    CHECK(e.modulus_relaxed == Approx(series_modulus(scene)).epsilon(0.1));
  }
}

TEST_CASE("Extremes: sliver zones and tiny faces with regularisation off",
          "[protocols][extremes][fast]") {
  const Elastic regular = load(scene_with({}), 1e-6, 600);
  const Elastic raw = load(scene_with({{"grains.regularisation", "0"}}), 1e-6, 600);
  // Without regularisation the zoning keeps slivers of aspect above 1,000 (134 with it).
  CHECK(raw.worst_aspect > 1000.0);
  CHECK(regular.worst_aspect > 100.0);
  check_stable(raw, 0.01);
  CHECK(raw.modulus_relaxed == Approx(regular.modulus_relaxed).epsilon(0.02));
}

TEST_CASE("Extremes: with regularisation off a UCS runs through its peak: slivers are no runaway",
          "[protocols][extremes]") {
  // ucs-small.toml with regularisation = 0 has zone edges of 2.3 um. Judged against the shortest
  // edge, the runaway limit (0.58 um) stopped it at its peak's cascade of breakages, with a step
  // of 0.63 um; judged against the median edge it runs on to its post-peak stop, as a limit of
  // 4 x the old one does (58.2 MPa), and its modulus is the regularised specimen's.
  std::string text = test_data_text(GBM_SCENES "/ucs-small.toml");
  text = io::set_scene_key(text, "grains.regularisation", "0", "ucs-small");
  const io::Scene scene = io::parse_scene(text, "ucs-small");
  const geometry::Mesh mesh =
      geometry::zone_tessellation(geometry::tessellate(scene.specimen), scene.specimen.zoning);
  model::Model m = model::build_model(mesh, scene.material);
  protocols::Observer quiet;
  solver::Settings settings = scene.solver;
  settings.threads = 2;
  const protocols::UcsResult r = protocols::run_ucs(m, &mesh, settings, scene.ucs, quiet);
  CHECK(r.stop_reason == "post-peak");
  CHECK(r.properties.peak == Approx(58.0e6).epsilon(0.05));
  CHECK(r.properties.young_secant == Approx(11.63e9).epsilon(0.03));  // the regularised E
}

TEST_CASE("Extremes: Poisson's ratio 0 and 0.49 of the grains", "[protocols][extremes][fast]") {
  const Elastic base = load(scene_with({}), 1e-6, 600);
  for (const char* nu : {"0", "0.49"}) {
    INFO("nu " << nu);
    const Elastic e = load(scene_with({{"material.grain.poisson", nu}}), 1e-6, 600);
    check_stable(e, 0.02);
    CHECK(e.modulus_relaxed == Approx(base.modulus_relaxed).epsilon(0.05));
  }
}

TEST_CASE("Extremes: zero tensile strength, zero cohesion, zero friction",
          "[protocols][extremes][slow]") {
  const protocols::UcsResult base = ucs(scene_with({}), 200000);
  REQUIRE(base.properties.valid);
  // No tensile strength: cracks open at the first tension, the peak falls by more than half.
  const protocols::UcsResult t0 =
      ucs(scene_with({{"material.contact.tensile_strength", "0"}}), 200000);
  CHECK(std::isfinite(t0.properties.peak));
  CHECK(t0.properties.peak < 0.5 * base.properties.peak);
  CHECK(t0.cracks_tensile > base.cracks_tensile);
  // No cohesion: no bond carries shear at zero normal stress; the specimen has no strength.
  const protocols::UcsResult c0 = ucs(scene_with({{"material.contact.cohesion", "0"}}), 200000);
  CHECK(std::isfinite(c0.properties.peak));
  CHECK(c0.properties.peak < 0.01 * base.properties.peak);
  CHECK(c0.stop_reason == "post-peak");
  // No friction: weaker, still a peak.
  const protocols::UcsResult f0 = ucs(
      scene_with({{"material.contact.friction", "0"}, {"material.contact.residual_friction", "0"}}),
      200000);
  CHECK(f0.properties.valid);
  CHECK(f0.properties.peak < base.properties.peak);
  CHECK(f0.properties.peak > 0.2 * base.properties.peak);
}

TEST_CASE("Extremes: loading rates from 1e-9 to 1e-4 per cycle run, faster ones are refused",
          "[protocols][extremes][fast]") {
  const io::Scene scene = scene_with({});
  const Elastic slow = load(scene, 1e-9, 600);
  check_stable(slow, 0.01);
  // 1e-4 for 20 cycles (0.2 % strain, below the peak's 0.5 %): the specimen lags the platens, the
  // loading modulus reads high; held, it settles to the slow modulus.
  const Elastic fast = load(scene, 1e-4, 20, 20000);
  check_stable(fast, 0.5);
  CHECK(fast.modulus_relaxed == Approx(slow.modulus_relaxed).epsilon(0.03));
  CHECK(fast.modulus > slow.modulus);
  // Above 1e-4 per cycle a quasi-static test is refused before any cycle.
  for (const auto& [key, value] :
       Sets{{"protocol.strain_rate", "1e-3"}, {"protocol.max_strain_rate", "2e-4"}}) {
    INFO(key << " = " << value);
    Sets sets{{key, value}};
    if (key == "protocol.strain_rate") sets.push_back({"protocol.rate_control", "\"fixed\""});
    try {
      ucs(scene_with(sets), 1000);
      FAIL("not refused");
    } catch (const InputError& e) {
      CHECK(std::string(e.what()).find(key) != std::string::npos);
      CHECK(std::string(e.what()).find("<= 0.0001 per cycle in quasi-static mode") !=
            std::string::npos);
    }
  }
}

TEST_CASE("Extremes: a 1 mm and a 10 m specimen", "[protocols][extremes][slow]") {
  for (const auto& [d, h] :
       {std::pair<const char*, const char*>{"1 mm", "2 mm"}, {"5 m", "10 m"}}) {
    INFO("diameter " << d);
    const io::Scene scene = scene_with({{"specimen.diameter", d}, {"specimen.height", h}});
    const Elastic e = load(scene, 1e-6, 600, 20000);
    // Kn is per unit area, so the interfaces' share of the compliance scales with 1 / d: the
    // 1 mm specimen is softer (the series estimate), the 10 m one as stiff as its grains. At
    // 10 m the slow modes lag the platens as with stiff contacts.
    check_stable(e, 0.5);
    CHECK(e.modulus_relaxed == Approx(series_modulus(scene)).epsilon(0.1));
  }
}

TEST_CASE("Extremes: one grain, and 20,000 grains", "[protocols][extremes][slow]") {
  // One grain: the elastic grain between frictionless platens, E exactly, no cracks; loaded to
  // the strain limit at the loading rate (the lateral servo would take over at 40 MPa).
  const io::Scene one = scene_with({{"grains.count", "1"}, {"protocol.post_peak", "\"continue\""}});
  const protocols::UcsResult r = ucs(one, 200000);
  CHECK(r.stop_reason == "strain limit");
  CHECK(r.cracks_tensile + r.cracks_shear == 0);
  CHECK(r.properties.young_secant == Approx(one.material.grain.young).epsilon(0.02));
  // 20,000 grains in a 20 x 40 mm cylinder (670,000 zones): built, and stable over 200 cycles.
  const io::Scene many = scene_with({{"grains.count", "20000"},
                                     {"specimen.diameter", "20 mm"},
                                     {"specimen.height", "40 mm"},
                                     {"specimen.facets", "32"}});
  const Elastic e = load(many, 1e-6, 200, 0);
  // 200 cycles are still the start-up transient of so large a model: bounded, not settled.
  CHECK(e.finite);
  CHECK(e.kinetic_max < e.work);
  CHECK(e.modulus > 0.5 * series_modulus(many));
}

TEST_CASE("Extremes: damping 0 is refused in quasi-static mode, 0.02 and 0.99 settle",
          "[protocols][extremes][fast]") {
  for (const char* d : {"0.02", "0.99"}) {
    INFO("damping " << d);
    check_stable(load(scene_with({{"solver.damping", d}}), 1e-6, 600, 20000), 0.01);
  }
  try {
    load(scene_with({{"solver.damping", "0"}}), 1e-6, 10);
    FAIL("not refused");
  } catch (const InputError& e) {
    CHECK(std::string(e.what()).find("solver.damping") != std::string::npos);
    CHECK(std::string(e.what()).find(">= 0.01 and < 1 in quasi-static mode") != std::string::npos);
  }
  // Dynamic mode takes an undamped model.
  const Elastic dynamic =
      load(scene_with({{"solver.mode", "\"dynamic\""}, {"solver.damping", "0"}}), 1e-6, 10, 0);
  CHECK(dynamic.finite);
}
