// Tests of engine/protocols/runner: a small protocol written against the runner (a direct
// tension test, which gbm does not ship), its physics, and its checkpoint written by field name
// and resumed bit for bit.

#include <catch2/catch.hpp>

#include <string>
#include <vector>

#include "engine/geometry/tessellation.hpp"
#include "engine/geometry/zoning.hpp"
#include "engine/model/model.hpp"
#include "engine/monitor/gauges.hpp"
#include "engine/protocols/runner.hpp"
#include "io/scene.hpp"

using namespace gbm;

namespace {

// ---- The protocol: about 80 lines, all a new test needs. ----

/// Direct tension between the platens at a fixed strain rate (per cycle, quasi-static) until the
/// platen stress falls below half its peak. Records: cycle, platen strain, platen stress
/// (tension positive, Pa), tensile and shear cracks.
class TensionTest {
 public:
  enum Column : std::size_t { c_cycle, c_strain, c_stress, c_tensile, c_shear, c_count };

  struct State {
    double peak = 0.0;  ///< the largest platen stress so far (Pa)
    long peak_cycle = 0;
    template <class Self, class V>
    static void fields(Self& s, V&& v) {
      v("peak", s.peak);
      v("peak_cycle", s.peak_cycle);
    }
  };

  TensionTest(model::Model& m, const geometry::Mesh& mesh, const solver::Settings& settings,
              double rate, long record_interval, long max_cycles, protocols::Observer& observer)
      : gauges_(monitor::place_gauges(m, {})),
        speed_(rate * gauges_.height),
        solver_(m, settings, conditions(speed_), &mesh),
        run_(m, solver_, observer, c_count),
        record_interval_(record_interval),
        max_cycles_(max_cycles) {}

  std::string run(const StateBag* resume) {
    if (resume) run_.resume(*resume, s_);
    return run_.run([this] { return step(); }, s_);
  }
  const protocols::Runner& runner() const { return run_; }
  const State& state() const { return s_; }

 private:
  /// The platens part at `speed`, each at half of it.
  static std::vector<solver::BoundaryCondition> conditions(double speed) {
    using geometry::Boundary;
    return {{Boundary::top, 2, solver::Drive::velocity, 0.5 * speed},
            {Boundary::bottom, 2, solver::Drive::velocity, -0.5 * speed}};
  }

  std::string step() {
    solver_.cycle(std::min(record_interval_, max_cycles_ - solver_.cycles()));
    const double strain = speed_ * solver_.time() / gauges_.height;
    run_.catalogue_cracks(-strain);  // compression-positive, as the catalogue's strains
    const double top = solver_.boundary_force(geometry::Boundary::top).z();
    const double bottom = solver_.boundary_force(geometry::Boundary::bottom).z();
    const double stress = 0.5 * (top - bottom) / gauges_.cross_section;
    const double row[c_count] = {static_cast<double>(solver_.cycles()), strain, stress,
                                 static_cast<double>(run_.catalogue().tensile()),
                                 static_cast<double>(run_.catalogue().shear())};
    run_.record(row);
    if (stress > s_.peak) {
      s_.peak = stress;
      s_.peak_cycle = solver_.cycles();
    }
    if (stress < 0.5 * s_.peak) return "post-peak";
    if (solver_.cycles() >= max_cycles_) return "cycle limit";
    return "";
  }

  const monitor::Gauges gauges_;
  const double speed_;
  solver::Solver solver_;
  protocols::Runner run_;
  const long record_interval_, max_cycles_;
  State s_;
};

// ---- The tests. ----

struct Keeper : protocols::Observer {
  long due_at = -1;  ///< the record after which one checkpoint is due (-1: never)
  long records = 0;
  std::vector<std::vector<double>> rows;
  std::size_t crack_count = 0;
  StateBag saved;
  void record(std::span<const double> row) override {
    rows.emplace_back(row.begin(), row.end());
    ++records;
  }
  void cracks(std::span<const monitor::Crack> fresh) override { crack_count += fresh.size(); }
  long stop_at = -1;  ///< the record after which the run is asked to stop (-1: never)
  long checkpoints = 0;
  bool checkpoint_due() override { return records == due_at; }
  void checkpoint(const StateBag& state) override {
    saved = state;
    ++checkpoints;
  }
  std::string stop_requested() override {
    return records == stop_at ? "interrupted by a test" : std::string();
  }
};

struct Specimen {
  io::Scene scene;
  geometry::Mesh mesh;
  model::Model model;
};

Specimen specimen() {
  io::Scene scene = io::load_scene(GBM_SCENES "/ucs-small.toml");
  geometry::Mesh mesh =
      geometry::zone_tessellation(geometry::tessellate(scene.specimen), scene.specimen.zoning);
  model::Model m = model::build_model(mesh, scene.material);
  return {std::move(scene), std::move(mesh), std::move(m)};
}

constexpr double rate = 5e-7;  // per cycle
constexpr long interval = 20, cap = 20000;

}  // namespace

TEST_CASE("A tension test written against the runner pulls the small specimen apart in tension",
          "[protocols][runner]") {
  Specimen s = specimen();
  Keeper k;
  TensionTest test(s.model, s.mesh, s.scene.solver, rate, interval, cap, k);
  const std::string stop = test.run(nullptr);
  CHECK(stop == "post-peak");
  const auto& series = test.runner().series();
  REQUIRE(series[TensionTest::c_stress].size() == k.rows.size());
  // Its direct tensile strength is a small fraction of the UCS (71.0 MPa,
  // tests/regression/small_scenes.json), as in rock (UCS / tensile strength 5-30).
  const double peak = test.state().peak;
  INFO("tensile strength " << peak * 1e-6 << " MPa");
  CHECK(peak > 71.03e6 / 30);
  CHECK(peak < 71.03e6 / 5);
  // Before the first crack the response is the specimen's elastic one: the secant modulus at a
  // third of the peak is the UCS's Young's modulus (11.63 GPa) within 15 %.
  const auto& strain = series[TensionTest::c_strain];
  const auto& stress = series[TensionTest::c_stress];
  std::size_t i = 0;
  while (stress[i] < peak / 3) ++i;
  CHECK(stress[i] / strain[i] == Approx(11.63e9).epsilon(0.15));
  // It fails in tension: most cracks are tensile, and every one reached the observer.
  CHECK(test.runner().catalogue().tensile() > 2 * test.runner().catalogue().shear());
  CHECK(k.crack_count == test.runner().catalogue().size());
}

TEST_CASE("The runner checkpoints a protocol's state by field name and resumes it bit for bit",
          "[protocols][runner]") {
  Specimen a = specimen();
  Keeper whole;
  whole.due_at = 10;
  TensionTest first(a.model, a.mesh, a.scene.solver, rate, interval, cap, whole);
  first.run(nullptr);
  const StateBag& b = whole.saved;
  // The protocol's fields, by name; the model's, the solver's and the records beside them.
  CHECK(b.scalar("protocol.state.peak") > 0);
  CHECK(b.integer("protocol.state.peak_cycle") > 0);
  CHECK(b.integer("protocol.snapshots") == 0);
  std::vector<double> cycles;
  b.get("protocol.series.0", cycles, 10);
  CHECK(cycles.back() == 10 * interval);

  // A fresh model, resumed from the checkpoint, ends as the run that was not interrupted.
  Specimen c = specimen();
  Keeper resumed;
  TensionTest second(c.model, c.mesh, c.scene.solver, rate, interval, cap, resumed);
  second.run(&b);
  CHECK(resumed.rows == whole.rows);  // the first ten written again, then the rest
  CHECK(resumed.crack_count == whole.crack_count);
  CHECK(second.state().peak == first.state().peak);
  CHECK(second.runner().series() == first.runner().series());
  CHECK(c.model.points.x == a.model.points.x);

  // A checkpoint without a field of the state is refused, naming it.
  StateBag missing = b;
  missing.f64.erase("protocol.state.peak");
  Specimen d = specimen();
  Keeper none;
  TensionTest third(d.model, d.mesh, d.scene.solver, rate, interval, cap, none);
  CHECK_THROWS_WITH(third.run(&missing), Catch::Contains("protocol.state.peak"));
}

TEST_CASE(
    "A stop asked between records checkpoints the run there and ends it, and the resume ends as "
    "the run that was not stopped",
    "[protocols][runner]") {
  Specimen a = specimen();
  Keeper whole;
  TensionTest first(a.model, a.mesh, a.scene.solver, rate, interval, cap, whole);
  first.run(nullptr);
  REQUIRE(whole.records > 12);

  Specimen b = specimen();
  Keeper stopped;
  stopped.stop_at = 12;
  TensionTest second(b.model, b.mesh, b.scene.solver, rate, interval, cap, stopped);
  CHECK_THROWS_AS(second.run(nullptr), protocols::Interrupted);
  // It stopped right after the record it was asked at, with one checkpoint there.
  CHECK(stopped.records == 12);
  CHECK(stopped.checkpoints == 1);
  std::vector<double> cycles;
  stopped.saved.get("protocol.series.0", cycles, 12);
  CHECK(cycles.back() == 12 * interval);

  Specimen c = specimen();
  Keeper resumed;
  TensionTest third(c.model, c.mesh, c.scene.solver, rate, interval, cap, resumed);
  third.run(&stopped.saved);
  CHECK(resumed.rows == whole.rows);
  CHECK(third.runner().series() == first.runner().series());
  CHECK(c.model.points.x == a.model.points.x);
}
