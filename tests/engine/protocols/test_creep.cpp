// Tests of engine/protocols/creep: the small creep specimen of apps/scenes/creep-small.toml.

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "engine/core/diagnostics.hpp"
#include "engine/geometry/tessellation.hpp"
#include "engine/geometry/zoning.hpp"
#include "engine/model/model.hpp"
#include "engine/monitor/localisation.hpp"
#include "engine/protocols/creep.hpp"
#include "io/scene.hpp"

using namespace gbm;

namespace {

struct Recorder : protocols::Observer {
  std::vector<std::vector<double>> rows;
  std::vector<std::string> snapshots;
  std::vector<std::size_t> snapshot_cracks;  ///< the cracks that existed at each snapshot
  void record(std::span<const double> row) override { rows.emplace_back(row.begin(), row.end()); }
  void snapshot(const protocols::Snapshot& s, std::span<const monitor::Crack>) override {
    snapshots.push_back(s.name);
    snapshot_cracks.push_back(s.cracks);
  }
};

/// The column index of `name`.
std::size_t column(const std::string& name) {
  const auto c = protocols::creep_columns();
  for (std::size_t i = 0; i < c.size(); ++i)
    if (c[i].first == name) return i;
  FAIL("no column " << name);
  return 0;
}

struct SmallCreep {
  io::Scene scene;
  geometry::Mesh mesh;
  protocols::CreepResult run(const protocols::CreepSpec& spec, Recorder& rec, int threads = 2) {
    model::Model m = model::build_model(mesh, scene.material);
    solver::Settings settings = scene.solver;
    settings.threads = threads;
    return protocols::run_creep(m, &mesh, settings, spec, rec);
  }
};

SmallCreep& small_creep() {
  static SmallCreep s = [] {
    io::Scene scene = io::load_scene(GBM_SCENES "/creep-small.toml");
    geometry::Mesh mesh =
        geometry::zone_tessellation(geometry::tessellate(scene.specimen), scene.specimen.zoning);
    return SmallCreep{std::move(scene), std::move(mesh)};
  }();
  return s;
}

/// The small specimen's creep spec at 95 % with the paper's constants (B1 = 1.8e-3 MPa/s,
/// B2 = 3.5e-8 1/Pa in both modes).
protocols::CreepSpec paper_constants_at_95(const SmallCreep& s) {
  protocols::CreepSpec spec = s.scene.creep;
  spec.stress_fraction = 0.95;
  spec.corrosion.law = {1.8e3, 3.5e-8, 1.8e3, 3.5e-8};
  return spec;
}

}  // namespace

TEST_CASE("A creep test loads to its target, holds it and fails later at a higher stress",
          "[creep]") {
  SmallCreep& s = small_creep();
  std::vector<double> times;
  for (const double f : {0.8, 0.9, 0.95}) {
    protocols::CreepSpec spec = s.scene.creep;
    spec.stress_fraction = f;
    Recorder rec;
    const protocols::CreepResult r = s.run(spec, rec);
    INFO("fraction " << f << ": " << r.stop_reason);
    REQUIRE(r.failed);
    REQUIRE(r.stop_reason.rfind("failure", 0) == 0);
    times.push_back(r.time_to_failure);
    // The load-up reached the target without corrosion (real time 0), then the servo held it at
    // every step but the failing one.
    const std::size_t phase = column("phase"), stress = column("platen_stress"),
                      real = column("real_time");
    std::size_t held = 0;
    for (std::size_t i = 0; i + 1 < rec.rows.size(); ++i) {
      const auto& row = rec.rows[i];
      if (row[phase] == 0) CHECK(row[real] == 0);
      if (row[phase] == 1) {
        ++held;
        CHECK(std::abs(row[stress] / r.target - 1) <= s.scene.creep.hold_tolerance + 1e-12);
      }
    }
    CHECK(held + 1 == static_cast<std::size_t>(r.creep_steps));
    CHECK(r.strain_at_load_up > 0);
    CHECK(r.cracks_tensile > r.cracks_shear);  // tensile cracking dominates, as in the paper
    // The damage grows through the hold, and is read from the record: the load-up's is the first
    // hold row's predecessor, the one before the runaway lies between it and the last record's.
    const std::size_t broken = column("broken_fraction");
    CHECK(r.broken_at_load_up > 0);
    CHECK(r.broken_before_runaway >= r.broken_at_load_up);
    CHECK(r.broken_before_runaway <= rec.rows.back()[broken]);
    CHECK(r.axial.creep_strain >= 0);
    CHECK(std::find(rec.snapshots.begin(), rec.snapshots.end(), "before_failure") !=
          rec.snapshots.end());
  }
  // Time to failure falls with the stress.
  CHECK(times[0] > times[1]);
  CHECK(times[1] > times[2]);
  // With the constants fitted to the lab (creep-small.toml), 70 % holds for the lab's 100 h.
  protocols::CreepSpec low = s.scene.creep;
  low.stress_fraction = 0.7;
  Recorder rec;
  const protocols::CreepResult r = s.run(low, rec);
  CHECK_FALSE(r.failed);
  CHECK(r.stop_reason == "time limit");
  CHECK(r.real_time >= 3.6e5);
}

TEST_CASE("Without corrosion a held specimen does not creep", "[creep]") {
  SmallCreep& s = small_creep();
  protocols::CreepSpec spec = s.scene.creep;
  spec.corrosion.law = {};  // B1 = 0 in both modes
  SECTION("event: nothing ever fails, the test stops at once") {
    Recorder rec;
    const protocols::CreepResult r = s.run(spec, rec);
    CHECK(r.stop_reason == "no corrosion");
    CHECK_FALSE(r.failed);
    CHECK(r.creep_steps == 0);
    CHECK(r.real_time == 0);
  }
  SECTION("adaptive: the clock runs, the strain and the cracks do not change") {
    spec.integrator.integrator = solver::CreepIntegrator::adaptive;
    spec.max_time = 1e4;
    Recorder rec;
    const protocols::CreepResult r = s.run(spec, rec);
    CHECK(r.stop_reason == "time limit");
    CHECK_FALSE(r.failed);
    CHECK(r.real_time >= 1e4);
    // The load-up ends at a ratio of 1e-3, not at exact equilibrium: the first relaxations of
    // the hold finish its settling and may break a few sub-contacts that were at their strength.
    // After that nothing breaks.
    const std::size_t cracks = r.cracks_tensile + r.cracks_shear;
    CHECK(cracks <= r.cracks_at_load_up + r.cracks_at_load_up / 100);
    const std::size_t step = column("step"), tensile = column("cracks_tensile"),
                      shear = column("cracks_shear");
    for (const auto& row : rec.rows)
      if (row[step] >= 10) CHECK(row[tensile] + row[shear] == static_cast<double>(cracks));
    // The strain moves only as far as the servo's tolerance on the stress lets it.
    const std::size_t axial = column("axial_strain");
    for (const auto& row : rec.rows)
      if (row[column("phase")] == 1)
        CHECK(row[axial] == Approx(r.strain_at_load_up).epsilon(2 * s.scene.creep.hold_tolerance));
  }
}

TEST_CASE("A creep test's cycle cap holds inside a step's relaxation and sweep", "[creep]") {
  // A sweep of a million cycles after each local relaxation: without the cap inside the step the
  // first step ran past max_cycles by a million cycles.
  SmallCreep& s = small_creep();
  protocols::CreepSpec spec = s.scene.creep;
  spec.integrator.sweep_cycles = 1'000'000;
  spec.max_cycles = 150'000;
  Recorder rec;
  const protocols::CreepResult r = s.run(spec, rec);
  INFO("load-up " << r.load_cycles << " cycles, all " << r.cycles << ", " << r.creep_steps
                  << " steps");
  REQUIRE(r.load_cycles < spec.max_cycles);
  CHECK(r.stop_reason == "cycle limit");
  CHECK_FALSE(r.failed);
  // At most the one cycle with which a step meets its lowered strengths runs past the cap.
  CHECK(r.cycles <= spec.max_cycles + 1);
  CHECK(r.creep_steps >= 1);
}

TEST_CASE("A creep test is bit-identical at 1 and 2 threads", "[creep]") {
  SmallCreep& s = small_creep();
  protocols::CreepSpec spec = s.scene.creep;
  spec.stress_fraction = 0.85;
  Recorder one, two;
  const protocols::CreepResult a = s.run(spec, one, 1);
  const protocols::CreepResult b = s.run(spec, two, 2);
  CHECK(a.time_to_failure == b.time_to_failure);
  CHECK(a.cycles == b.cycles);
  REQUIRE(one.rows.size() == two.rows.size());
  for (std::size_t i = 0; i < one.rows.size(); ++i) CHECK(one.rows[i] == two.rows[i]);
}

TEST_CASE(
    "With the paper's constants the coupled integrator fails the small specimen as the event "
    "one does once its ratio threshold is tight, bit-identical at 1 and 2 threads",
    "[creep]") {
  SmallCreep& s = small_creep();
  protocols::CreepSpec spec = paper_constants_at_95(s);
  Recorder event_rec;
  const protocols::CreepResult event = s.run(spec, event_rec);
  REQUIRE(event.failed);
  spec.integrator.integrator = solver::CreepIntegrator::coupled;
  Recorder one, two;
  const protocols::CreepResult a = s.run(spec, one, 1);
  const protocols::CreepResult b = s.run(spec, two, 2);
  REQUIRE(a.failed);
  // The failure pattern of the hold's cracks (a spread on this 150-grain specimen, measured
  // index 1.04 at 80 %, where a fracture zone scores 2 or more).
  REQUIRE(a.localisation.valid);
  CHECK(a.localisation.cracks > 20);
  CHECK(a.localisation.index > 0.5);
  CHECK(a.localisation.index == b.localisation.index);
  CHECK(a.time_to_failure == b.time_to_failure);
  CHECK(a.cycles == b.cycles);
  REQUIRE(one.rows.size() == two.rows.size());
  for (std::size_t i = 0; i < one.rows.size(); ++i) CHECK(one.rows[i] == two.rows[i]);
  // Real time runs with the cycles: every hold record advanced it, by the step's dt.
  const std::size_t phase = column("phase"), real = column("real_time"), dt = column("dt");
  double previous = 0;
  for (const auto& row : one.rows) {
    if (row[phase] < 1) continue;
    CHECK(row[real] == Approx(previous + row[dt]).epsilon(1e-12));
    previous = row[real];
  }
  // A tight ratio threshold keeps dt small while the model is out of balance, and the coupled
  // time to failure comes to the event one's (measured: 243 s against 216 s).
  spec.integrator.ratio_threshold = 1e-5;
  Recorder tight_rec;
  const protocols::CreepResult tight = s.run(spec, tight_rec);
  REQUIRE(tight.failed);
  INFO("event " << event.time_to_failure << " s, coupled " << a.time_to_failure
                << " s, coupled with ratio threshold 1e-5 " << tight.time_to_failure << " s");
  CHECK(tight.time_to_failure == Approx(event.time_to_failure).epsilon(0.25));
  CHECK(tight.cycles > a.cycles);
}

TEST_CASE(
    "A threshold of 0.4 of the peak strength corrodes only the most stressed boundaries, and "
    "the specimen holds longer than with 0.4 of each boundary's own strength",
    "[creep]") {
  SmallCreep& s = small_creep();
  protocols::CreepSpec spec = paper_constants_at_95(s);
  Recorder own_rec, peak_rec;
  const protocols::CreepResult own = s.run(spec, own_rec);
  spec.corrosion.threshold_of = solver::ThresholdOf::peak;
  const protocols::CreepResult peak = s.run(spec, peak_rec);
  INFO("own strength: " << own.stop_reason << " at " << own.time_to_failure << " s; peak: "
                        << peak.stop_reason << " at " << peak.time_to_failure << " s");
  REQUIRE(own.failed);
  // s0 = 0.4 x 71 MPa = 28 MPa is above every tensile strength: only shear corrodes, and only
  // where the shear above friction exceeds 28 MPa (measured: 1,927 s against 216 s).
  CHECK((!peak.failed || peak.time_to_failure > 3 * own.time_to_failure));
  CHECK(peak.forced < own.forced);
}

TEST_CASE("A creep spec out of range is refused before any cycling", "[creep]") {
  SmallCreep& s = small_creep();
  const auto refused = [&](protocols::CreepSpec spec, const std::string& key) {
    Recorder rec;
    try {
      s.run(spec, rec);
    } catch (const InputError& e) {
      CHECK(rec.rows.empty());
      return std::string(e.what()).find(key) != std::string::npos;
    }
    return false;
  };
  protocols::CreepSpec spec = s.scene.creep;
  spec.stress_fraction = 1.0;
  CHECK(refused(spec, "protocol.stress_fraction"));
  spec = s.scene.creep;
  spec.stress = 80e6;  // above the UCS of 71 MPa
  CHECK(refused(spec, "protocol.stress"));
  spec = s.scene.creep;
  spec.stress = -1e6;
  CHECK(refused(spec, "protocol.stress"));
  spec = s.scene.creep;
  spec.ucs = 0;
  CHECK(refused(spec, "protocol.ucs"));
  spec = s.scene.creep;
  spec.corrosion.law.b1_tension = -1;
  CHECK(refused(spec, "b1"));
  spec = s.scene.creep;
  // Above every strength in both modes: nothing can corrode. Above every tensile strength alone
  // is the reading of s0 as a fraction of the peak strength, and runs (see below).
  spec.corrosion.threshold_tension = 1e9;
  spec.corrosion.threshold_shear = 1e9;
  CHECK(refused(spec, "corrosion.threshold_tension"));
  spec = s.scene.creep;
  spec.corrosion.threshold_of = solver::ThresholdOf::peak;
  spec.ucs = 0;
  spec.stress = 50e6;
  CHECK(refused(spec, "corrosion.threshold_of"));
  spec = s.scene.creep;
  spec.integrator.integrator = solver::CreepIntegrator::coupled;
  spec.integrator.step_cycles = 15;
  CHECK(refused(spec, "corrosion.step_cycles"));
  spec = s.scene.creep;
  spec.integrator.window = -0.1;
  CHECK(refused(spec, "corrosion.window"));
  spec = s.scene.creep;
  spec.hold_deadband = spec.hold_tolerance;  // the load would leave its tolerance unmoved
  CHECK(refused(spec, "protocol.hold_deadband"));
  spec = s.scene.creep;
  spec.integrator.wake_fraction = 0;
  CHECK(refused(spec, "corrosion.wake_fraction"));
  spec = s.scene.creep;
  spec.integrator.ring = -1;
  CHECK(refused(spec, "corrosion.ring"));
  spec = s.scene.creep;
  spec.integrator.sweep_cycles = -1;
  CHECK(refused(spec, "corrosion.sweep_cycles"));
  spec = s.scene.creep;
  spec.traction = true;  // the uniaxial test is loaded by its platens
  CHECK(refused(spec, "protocol.boundary"));
}

TEST_CASE("A local relaxation fails the specimen when a whole-model one does, for less work",
          "[creep]") {
  SmallCreep& s = small_creep();
  protocols::CreepSpec spec = s.scene.creep;
  spec.stress_fraction = 0.9;
  Recorder a, b;
  spec.integrator.local = false;
  const protocols::CreepResult whole = s.run(spec, a);
  spec.integrator.local = true;
  const protocols::CreepResult local = s.run(spec, b);
  REQUIRE(whole.failed);
  REQUIRE(local.failed);
  INFO("whole: " << whole.time_to_failure << " s, work " << whole.hold_work
                 << "; local: " << local.time_to_failure << " s, work " << local.hold_work);
  // A single run resolves its time to failure to about 4 % (docs/corrosion.md): the order of the
  // breakages moves the path of the damage.
  CHECK(local.time_to_failure == Approx(whole.time_to_failure).epsilon(0.1));
  CHECK(whole.hold_work == Approx(static_cast<double>(whole.hold_cycles)));
  CHECK(local.hold_work < static_cast<double>(local.hold_cycles));
  CHECK(local.largest_active_fraction <= 1.0);
}

namespace {

/// The two-block tension scene, zoned coarsely (81 sub-contacts on the face) to run in seconds.
/// Its spec runs the exact event integrator, whose laws the tests below check; the scene ships the
/// paper's scheme (the coupled integrator), tested by itself at the end.
struct TwoBlock {
  io::Scene scene;
  geometry::Mesh mesh;
  solver::CreepSettings shipped;  ///< the scene's own integrator settings
  protocols::CreepResult run(const protocols::CreepSpec& spec, Recorder* into = nullptr) {
    model::Model m = model::build_model(mesh, scene.material);
    Recorder rec;
    return protocols::run_creep(m, &mesh, scene.solver, spec, into ? *into : rec);
  }
};

TwoBlock& two_block() {
  static TwoBlock s = [] {
    io::Scene scene = io::load_scene(GBM_SCENES "/two-block-tension.toml");
    const solver::CreepSettings shipped = scene.creep.integrator;
    scene.creep.integrator.integrator = solver::CreepIntegrator::event;
    scene.specimen.zoning.max_edge = 0.6e-3;
    scene.solver.threads = 2;
    geometry::Mesh mesh =
        geometry::zone_tessellation(geometry::tessellate(scene.specimen), scene.specimen.zoning);
    return TwoBlock{std::move(scene), std::move(mesh), shipped};
  }();
  return s;
}

}  // namespace

TEST_CASE("A notch lowers the two blocks' tensile strength", "[creep]") {
  TwoBlock& s = two_block();
  protocols::CreepSpec spec = s.scene.creep;
  spec.stress = 20e6;  // above the strength: the load-up breaks the blocks
  const protocols::CreepResult notched = s.run(spec);
  CHECK(notched.failed_in_load_up);
  CHECK(notched.stop_reason == "failure during the load-up");
  CHECK(notched.precracked > 0);
  CHECK(notched.precracked < 81 / 4);
  spec.precrack_width = 0;
  const protocols::CreepResult intact = s.run(spec);
  CHECK(intact.failed_in_load_up);
  CHECK(intact.precracked == 0);
  // Without the notch the platens pull the face apart evenly and it holds the sub-contacts'
  // tensile strength, 7.6 MPa (to the overshoot of the last record).
  CHECK(intact.load_peak > notched.load_peak);
  CHECK(intact.load_peak == Approx(7.6e6).epsilon(0.01));
}

TEST_CASE("Two blocks held in tension fail by corrosion, sooner at a higher load and as 1/B1",
          "[creep]") {
  TwoBlock& s = two_block();
  const protocols::CreepSpec base = s.scene.creep;  // 2.2 MPa, B1t = 4.3e-4 MPa/s
  const protocols::CreepResult r = s.run(base);
  REQUIRE(r.failed);
  CHECK(r.cracks_shear == 0);
  // The most stressed sub-contact loses T0 - s of its strength at about B1: at most T0 / B1.
  const double v = base.corrosion.law.b1_tension;
  CHECK(r.time_to_failure < 7.6e6 / v);
  CHECK(r.time_to_failure > (7.6e6 - r.load_peak * 4) / v);
  protocols::CreepSpec higher = base;
  higher.stress = 3.0e6;
  CHECK(s.run(higher).time_to_failure < r.time_to_failure);
  // The event integrator's times scale exactly as 1/B1.
  protocols::CreepSpec faster = base;
  faster.corrosion.law.b1_tension *= 2;
  CHECK(s.run(faster).time_to_failure == 0.5 * r.time_to_failure);
}

TEST_CASE("On a traction boundary the blocks hold a constant load and fail by corrosion",
          "[creep]") {
  TwoBlock& s = two_block();
  protocols::CreepSpec spec = s.scene.creep;  // 2.2 MPa, the paper's B1t and B2t
  spec.traction = true;
  model::Model m = model::build_model(s.mesh, s.scene.material);
  Recorder rec;
  const protocols::CreepResult r = protocols::run_creep(m, &s.mesh, s.scene.solver, spec, rec);
  INFO(r.stop_reason << ": " << r.creep_steps << " steps, " << r.time_to_failure << " s");
  REQUIRE(r.failed);
  CHECK(r.stop_reason == "failure: axial creep strain limit");
  // The applied traction is the target through the hold: a constant load, no servo.
  const std::size_t phase = column("phase"), stress = column("platen_stress");
  for (const auto& row : rec.rows)
    if (row[phase] == 1) CHECK(row[stress] == Approx(2.2e6));
  // The most stressed sub-contact loses T0 - s of its strength at about B1.
  CHECK(r.time_to_failure < 7.6e6 / spec.corrosion.law.b1_tension);
  // The notch side fails no later than the far side (under a constant load the first breakage
  // sets off the rest of the face within its relaxation: docs/corrosion.md, "Two-block tests").
  const std::vector<monitor::Point> sites = monitor::crack_sites(m);
  const double x_min = *std::min_element(m.points.x0.begin(), m.points.x0.end());
  double near = 0, far = 0;
  int n_near = 0, n_far = 0;
  for (std::size_t i = 0; i < sites.size(); ++i) {
    const double t = m.contacts.failure_real_time[i];
    if (!std::isfinite(t) || t <= 0) continue;  // the notch, or intact
    if (sites[i][0] - x_min < 1.25e-3) {
      near += t;
      ++n_near;
    } else {
      far += t;
      ++n_far;
    }
  }
  REQUIRE(n_near > 0);
  REQUIRE(n_far > 0);
  CHECK(near / n_near <= far / n_far);
  // Pulled past its strength by the traction, the notched face breaks in the load-up, below the
  // sub-contacts' 7.6 MPa.
  spec.stress = 20e6;
  const protocols::CreepResult strength = s.run(spec);
  CHECK(strength.failed_in_load_up);
  CHECK(strength.load_peak < 0.9 * 7.6e6);
  CHECK(strength.load_peak > 0.3 * 7.6e6);
}

TEST_CASE(
    "In shear, a top platen held along the normal, one free and one unloaded by its servo give "
    "the two blocks different strengths",
    "[creep][slow]") {
  TwoBlock& s = two_block();
  protocols::CreepSpec spec = s.scene.creep;
  spec.loading = protocols::CreepLoading::shear;
  spec.precrack_width = 0;
  spec.stress = 60e6;  // above the strength: the load-up breaks the blocks
  spec.corrosion.law = {};
  spec.corrosion.threshold_tension = 0;
  std::vector<double> peak;
  for (const auto normal : {protocols::ShearNormal::fixed, protocols::ShearNormal::unloaded,
                            protocols::ShearNormal::free}) {
    spec.shear_normal = normal;
    const protocols::CreepResult r = s.run(spec);
    INFO("shear_normal " << static_cast<int>(normal) << ": " << r.stop_reason << ", peak "
                         << r.load_peak);
    CHECK(r.failed_in_load_up);
    peak.push_back(r.load_peak);
  }
  // Measured on the refined scene (289 sub-contacts): 21.8 MPa held or unloaded (the face fails
  // in shear either way: the platen's normal force is not what holds it), 1.42 MPa free (the top
  // block tilts and the face opens in tension from one edge).
  CHECK(peak[1] == Approx(peak[0]).epsilon(0.1));
  CHECK(peak[2] < 0.2 * peak[0]);
  // Only a shear test on platens takes the option.
  spec.loading = protocols::CreepLoading::tension;
  spec.shear_normal = protocols::ShearNormal::unloaded;
  CHECK_THROWS_AS(s.run(spec), InputError);
}

TEST_CASE("Under the paper's scheme the two blocks' crack front crosses the face over real time",
          "[creep]") {
  TwoBlock& s = two_block();
  protocols::CreepSpec spec = s.scene.creep;  // 2.2 MPa, the paper's B1t, B2t and threshold
  // The exact integrator: the first breakage sets off the whole face within its relaxation, at
  // one real time (docs/corrosion.md, "Two-block tests").
  const protocols::CreepResult exact = s.run(spec);
  REQUIRE(exact.failed);
  CHECK(exact.front.t10 == exact.front.t90);
  CHECK(exact.front.spread == 0);
  // The scene's own scheme: real time runs with the cycles at up to 300 s a cycle, and the
  // cascade's shrinking dt spreads the front over about 10 x 300 s. Measured at this zoning:
  // t_f 15,038 s, 10 % of the intact face at 12,035 s, 90 % at 13,989 s (spread 0.13).
  REQUIRE(s.shipped.integrator == solver::CreepIntegrator::coupled);
  spec.integrator = s.shipped;
  Recorder rec;
  const protocols::CreepResult paper = s.run(spec, &rec);
  INFO(paper.stop_reason << ": t_f " << paper.time_to_failure << " s, front " << paper.front.t10
                         << " to " << paper.front.t90 << " s");
  REQUIRE(paper.failed);
  CHECK(paper.front.t10 >= exact.time_to_failure);  // never before the exact first breakage
  CHECK(paper.front.t90 <= paper.time_to_failure);
  CHECK(paper.front.spread > 0.05);
  CHECK(paper.front.t90 - paper.front.t10 <= 10 * s.shipped.max_step * 1.01);
  // The paper's 1.36e4 s within the factor 1.5.
  CHECK(paper.time_to_failure == Approx(1.36e4).epsilon(0.5));
  // The snapshot before the failure shows the face before the servo lost the load, not after:
  // the coupled integrator's failure test spans several of its short steps.
  const auto at = [&](const std::string& name) {
    const auto i = std::find(rec.snapshots.begin(), rec.snapshots.end(), name);
    REQUIRE(i != rec.snapshots.end());
    return rec.snapshot_cracks[static_cast<std::size_t>(i - rec.snapshots.begin())];
  };
  CHECK(at("before_failure") < at("end"));
}
