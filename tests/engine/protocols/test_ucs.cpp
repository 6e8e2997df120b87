// Tests of engine/protocols/ucs: the small UCS specimen of apps/scenes/ucs-small.toml.

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include "engine/core/diagnostics.hpp"
#include "engine/geometry/tessellation.hpp"
#include "engine/geometry/zoning.hpp"
#include "engine/model/model.hpp"
#include "engine/protocols/ucs.hpp"
#include "io/scene.hpp"

using namespace gbm;

namespace {

struct Recorder : protocols::Observer {
  std::vector<std::vector<double>> rows;
  std::size_t crack_count = 0;
  std::vector<std::string> snapshots;
  void record(std::span<const double> row) override { rows.emplace_back(row.begin(), row.end()); }
  void cracks(std::span<const monitor::Crack> fresh) override { crack_count += fresh.size(); }
  void snapshot(const protocols::Snapshot& s, std::span<const monitor::Crack>) override {
    snapshots.push_back(s.name);
  }
};

/// Linear interpolation of `y` where `x` first reaches `level`.
double at(const std::vector<double>& x, const std::vector<double>& y, double level) {
  for (std::size_t i = 1; i < x.size(); ++i) {
    if (x[i] >= level && x[i - 1] < level)
      return y[i - 1] + (level - x[i - 1]) / (x[i] - x[i - 1]) * (y[i] - y[i - 1]);
  }
  return y.back();
}

/// The small UCS scene and its zoned mesh.
struct SmallUcs {
  io::Scene scene;
  geometry::Mesh mesh;
};

SmallUcs small_ucs() {
  io::Scene scene = io::load_scene(GBM_SCENES "/ucs-small.toml");
  geometry::Mesh mesh =
      geometry::zone_tessellation(geometry::tessellate(scene.specimen), scene.specimen.zoning);
  return {std::move(scene), std::move(mesh)};
}

}  // namespace

TEST_CASE(
    "A small UCS test has the elastic modulus of its grains and contacts, a clear peak and "
    "tensile cracking before it",
    "[protocols][slow]") {
  const io::Scene scene = io::load_scene(GBM_SCENES "/ucs-small.toml");
  const geometry::Tessellation t = geometry::tessellate(scene.specimen);
  const geometry::Mesh mesh = geometry::zone_tessellation(t, scene.specimen.zoning);
  model::Model m = model::build_model(mesh, scene.material);
  Recorder rec;
  const protocols::UcsResult r = protocols::run_ucs(m, &mesh, scene.solver, scene.ucs, rec);
  const auto& p = r.properties;
  INFO("UCS " << p.peak * 1e-6 << " MPa, E " << p.young_secant * 1e-9 << " GPa, nu " << p.poisson
              << ", cycles " << r.cycles << ", cracks " << r.cracks_tensile << " / "
              << r.cracks_shear);
  REQUIRE(p.valid);

  // Elastic slope: grains and contacts in series over one grain per interface,
  // 1 / E_est = 1 / E + 1 / (Kn d) with d the mean equivalent diameter. The spacing of interfaces
  // along a line lies between the mean chord (about 2 d / 3) and d, which moves E_est by 4 %;
  // lateral coupling and the grains' shapes add a few per cent: 10 %.
  const double d = std::cbrt(6.0 * t.domain_volume / (std::numbers::pi * t.grain_count()));
  const double E = scene.material.grain.young;
  const double kn = scene.material.contact.normal_stiffness;
  const double estimate = 1.0 / (1.0 / E + 1.0 / (kn * d));
  CHECK(p.young_secant == Approx(estimate).epsilon(0.10));
  CHECK(p.poisson > 0.0);
  CHECK(p.poisson < 0.5);

  // A clear peak: the test stopped on the post-peak branch.
  CHECK(r.stop_reason == "post-peak");
  const auto& stress = r.series[7];
  CHECK(stress.back() < 0.75 * p.peak);
  CHECK(p.peak > 10e6);

  // Cracks grow with strain, tensile ones dominate before the peak.
  const auto& axial = r.series[4];
  const auto& tensile = r.series[9];
  const auto& shear = r.series[10];
  const double half = at(stress, axial, 0.5 * p.peak);
  const double cracks_half = at(axial, tensile, half) + at(axial, shear, half);
  const double cracks_peak = tensile[p.peak_index] + shear[p.peak_index];
  const double cracks_end = tensile.back() + shear.back();
  CHECK(cracks_peak > cracks_half);
  CHECK(cracks_end > cracks_peak);
  for (std::size_t i = 1; i < tensile.size(); ++i) {
    CHECK(tensile[i] >= tensile[i - 1]);
    CHECK(shear[i] >= shear[i - 1]);
  }
  CHECK(r.cracks_tensile_pre_peak > r.cracks_shear_pre_peak);

  // Gauges against the platens in the elastic range: strain at 50 % of peak within 5 %.
  const auto& platen_strain = r.series[3];
  const double gauge_half = at(stress, axial, 0.5 * p.peak);
  const double platen_half = at(r.series[8], platen_strain, 0.5 * p.peak);
  CHECK(gauge_half == Approx(platen_half).epsilon(0.05));

  // What the observer saw.
  CHECK(rec.rows.size() == stress.size());
  CHECK(rec.crack_count == r.cracks_tensile + r.cracks_shear);
  CHECK(rec.snapshots == std::vector<std::string>{"pre_peak_50", "peak", "end"});
}

TEST_CASE("Impossible UCS settings are rejected before cycling", "[protocols][fast]") {
  geometry::SpecimenSpec spec;
  spec.domain.kind = geometry::DomainKind::cylinder;
  spec.domain.diameter = 0.01;
  spec.domain.height = 0.02;
  spec.grains.count = 30;
  spec.grains.morphology.iterations = 2;
  const geometry::Mesh mesh = geometry::zone_tessellation(geometry::tessellate(spec), spec.zoning);
  model::Model m = model::build_model(mesh, model::Material{});
  protocols::Observer none;
  protocols::UcsSpec bad;
  bad.strain_rate = -1e-7;
  CHECK_THROWS_AS(protocols::run_ucs(m, &mesh, solver::Settings{}, bad, none), InputError);
  bad = {};
  bad.stop_fraction = 1.2;
  CHECK_THROWS_AS(protocols::run_ucs(m, &mesh, solver::Settings{}, bad, none), InputError);
  bad = {};
  bad.snapshot_fractions = {0.0};
  CHECK_THROWS_AS(protocols::run_ucs(m, &mesh, solver::Settings{}, bad, none), InputError);
  // Nothing cycled: the model is untouched.
  CHECK(m.points.x == m.points.x0);
}

TEST_CASE(
    "On a box specimen the platen stress is the region's stress (the loaded area follows "
    "the shape)",
    "[protocols][fast]") {
  // The small UCS scene's grains and material in a 10 x 10 x 20 mm box, loaded elastically.
  io::Scene scene = io::load_scene(GBM_SCENES "/ucs-small.toml");
  scene.specimen.domain.kind = geometry::DomainKind::box;
  scene.specimen.domain.box_size = Eigen::Vector3d(0.010, 0.010, 0.020);
  scene.ucs.adaptive.on = false;
  scene.ucs.strain_rate = 1e-6;
  scene.ucs.max_cycles = 1000;
  scene.ucs.snapshot_fractions.clear();
  const geometry::Tessellation t = geometry::tessellate(scene.specimen);
  const geometry::Mesh mesh = geometry::zone_tessellation(t, scene.specimen.zoning);
  model::Model m = model::build_model(mesh, scene.material);
  Recorder rec;
  const protocols::UcsResult r = protocols::run_ucs(m, &mesh, scene.solver, scene.ucs, rec);
  REQUIRE(r.stop_reason == "cycle limit");
  const double region = r.series[7].back(), platen = r.series[8].back();
  INFO("region " << region * 1e-6 << " MPa, platen " << platen * 1e-6 << " MPa");
  REQUIRE(region > 5e6);  // well loaded, still elastic
  CHECK(r.cracks_tensile + r.cracks_shear < m.contacts.size() / 100);
  // With pi r^2 of the bounding box as the area the platen stress read 4 / pi = 1.27 times
  // the region's.
  CHECK(platen / region == Approx(1.0).margin(0.05));
}

TEST_CASE("Post-peak relaxation: the platens stop while the model settles, the rise is unchanged",
          "[protocols][slow]") {
  const SmallUcs small = small_ucs();
  const io::Scene& scene = small.scene;
  const geometry::Mesh& mesh = small.mesh;
  auto run = [&](bool relax) {
    model::Model m = model::build_model(mesh, scene.material);
    protocols::UcsSpec spec = scene.ucs;
    spec.post_peak = relax ? protocols::PostPeak::relax : protocols::PostPeak::keep_loading;
    spec.relax_cycles = 5000;
    Recorder rec;
    return std::make_pair(protocols::run_ucs(m, &mesh, scene.solver, spec, rec), rec.rows);
  };
  const auto [plain, plain_rows] = run(false);
  const auto [relaxed, relaxed_rows] = run(true);
  // Up to the peak nothing differs.
  CHECK(relaxed.properties.peak == plain.properties.peak);
  CHECK(relaxed.cracks_tensile_pre_peak == plain.cracks_tensile_pre_peak);
  CHECK(plain.relaxation_cycles == 0);
  REQUIRE(relaxed.relaxation_cycles > 0);
  CHECK(relaxed.cycles >= relaxed.relaxation_cycles);
  // The platens did not move while it relaxed: the platen closure per cycle of loading is the
  // plain run's, so the closure at the end is below plain's closure at the same cycle count.
  const std::size_t c_cycle = 0, c_closure = 2;
  CHECK(relaxed_rows.back()[c_closure] <
        relaxed_rows.back()[c_cycle] / plain_rows.back()[c_cycle] * plain_rows.back()[c_closure]);
  CHECK(relaxed.stop_reason == "post-peak");
}

TEST_CASE(
    "Lateral-strain control: the same rise until the specimen dilates, then the lateral expansion "
    "grows at the servo's rate and the platens back off as it fails",
    "[protocols][slow]") {
  const SmallUcs small = small_ucs();
  const io::Scene& scene = small.scene;
  const geometry::Mesh& mesh = small.mesh;
  auto run = [&](protocols::PostPeak post) {
    model::Model m = model::build_model(mesh, scene.material);
    protocols::UcsSpec spec = scene.ucs;
    spec.post_peak = post;
    spec.lateral_from = 0;  // automatic
    Recorder rec;
    return std::make_pair(protocols::run_ucs(m, &mesh, scene.solver, spec, rec), rec.rows);
  };
  const auto [plain, plain_rows] = run(protocols::PostPeak::keep_loading);
  const auto [servo, rows] = run(protocols::PostPeak::lateral);
  CHECK(plain.servo_cycle == -1);
  REQUIRE(servo.servo_cycle > 0);
  const std::size_t c_cycle = 0, c_closure = 2, c_lateral = 5, c_stress = 7;
  // Identical records up to the one at which the servo took over.
  std::size_t on = 0;
  while (on < rows.size() && rows[on][c_cycle] < static_cast<double>(servo.servo_cycle)) ++on;
  REQUIRE(on < rows.size());
  REQUIRE(on < plain_rows.size());
  for (std::size_t i = 0; i <= on; ++i) REQUIRE(rows[i] == plain_rows[i]);
  // The servo took over at the onset of dilatancy (over the last five records the lateral
  // expansion grew by more than half the axial shortening) or just past the peak, with some
  // cracks, late on the rising branch: with strengths scattered, the onset of dilatancy comes
  // at 0.68 of the peak on this specimen.
  const std::size_t c_axial = 4;
  const double stress_at_switch = rows[on][c_stress];
  CHECK(stress_at_switch > 0.5 * servo.properties.peak);
  REQUIRE(on >= 5);
  double peak_before = 0;
  for (std::size_t i = 0; i < on; ++i) peak_before = std::max(peak_before, rows[i][c_stress]);
  const double shortening = rows[on][c_axial] - rows[on - 5][c_axial];
  const double expansion = -(rows[on][c_lateral] - rows[on - 5][c_lateral]);
  CHECK((expansion > 0.5 * shortening || stress_at_switch < 0.99 * peak_before));
  // While it holds the specimen (from 500 cycles after the switch to the last record before the
  // final collapse, the highest stress after the switch), the lateral expansion grows at the
  // servo's rate: the proportional servo lags its target by a steady error, so the rate is
  // within a factor 1.5 of it.
  std::size_t top = on;
  for (std::size_t i = on; i < rows.size(); ++i)
    if (rows[i][c_stress] >= rows[top][c_stress]) top = i;
  std::size_t from = on;
  while (from < top && rows[from][c_cycle] < rows[on][c_cycle] + 500) ++from;
  INFO("switch at cycle " << servo.servo_cycle << ", " << stress_at_switch * 1e-6
                          << " MPa; held to cycle " << rows[top][c_cycle]);
  REQUIRE(rows[top][c_cycle] - rows[from][c_cycle] >= 1000);
  const double rate =
      -(rows[top][c_lateral] - rows[from][c_lateral]) / (rows[top][c_cycle] - rows[from][c_cycle]);
  CHECK(rate > scene.ucs.lateral_rate / 1.5);
  CHECK(rate < scene.ucs.lateral_rate * 1.5);
  // In the collapse the platens back off: the closure falls from its largest value.
  double most = 0;
  for (const auto& row : rows) most = std::max(most, row[c_closure]);
  CHECK(rows.back()[c_closure] < 0.95 * most);
  CHECK(servo.stop_reason == "post-peak");
}

TEST_CASE("Lateral-strain control from a chosen stress takes over at the first record above it",
          "[protocols][slow]") {
  const SmallUcs small = small_ucs();
  const io::Scene& scene = small.scene;
  const geometry::Mesh& mesh = small.mesh;
  model::Model m = model::build_model(mesh, scene.material);
  protocols::UcsSpec spec = scene.ucs;
  spec.post_peak = protocols::PostPeak::lateral;
  spec.lateral_from = 30e6;
  Recorder rec;
  const protocols::UcsResult r = protocols::run_ucs(m, &mesh, scene.solver, spec, rec);
  const std::size_t c_cycle = 0, c_stress = 7;
  std::size_t first = 0;
  while (first < rec.rows.size() && rec.rows[first][c_stress] < spec.lateral_from) ++first;
  REQUIRE(first < rec.rows.size());
  CHECK(r.servo_cycle == static_cast<long>(rec.rows[first][c_cycle]));
  // Under the servo from 30 MPa the specimen still reaches a peak well above it.
  CHECK(r.properties.peak > 40e6);
}

TEST_CASE(
    "The lateral servo's automatic trigger: dilatancy over five records, a dip below the "
    "peak, nothing before the first crack",
    "[protocols]") {
  using protocols::ServoTrigger;
  // Six records of an elastic rise: the lateral strain grows at 0.25 of the axial.
  std::vector<double> axial, lateral;
  for (int i = 0; i < 6; ++i) {
    axial.push_back(1e-4 * i);
    lateral.push_back(-0.25e-4 * i);
  }
  CHECK(protocols::lateral_trigger(axial, lateral, 50e6, 50e6, true) == ServoTrigger::none);
  // A dip: 1 % below the peak is not yet one, just past it is; before any crack it is elastic.
  CHECK(protocols::lateral_trigger(axial, lateral, 0.991 * 50e6, 50e6, true) == ServoTrigger::none);
  CHECK(protocols::lateral_trigger(axial, lateral, 0.989 * 50e6, 50e6, true) == ServoTrigger::dip);
  CHECK(protocols::lateral_trigger(axial, lateral, 0.9 * 50e6, 50e6, false) == ServoTrigger::none);
  // Dilatancy: over the last five records the expansion grew by more than half the shortening
  // (an apparent Poisson's ratio above 0.5), whatever the stress does.
  lateral.back() = lateral[0] - 0.51 * (axial.back() - axial[0]);
  CHECK(protocols::lateral_trigger(axial, lateral, 50e6, 50e6, true) == ServoTrigger::dilatancy);
  lateral.back() = lateral[0] - 0.49 * (axial.back() - axial[0]);
  CHECK(protocols::lateral_trigger(axial, lateral, 50e6, 50e6, true) == ServoTrigger::none);
  // Fewer than six records: no dilatancy test yet.
  const std::vector<double> a5(axial.begin() + 1, axial.end());
  std::vector<double> l5(a5.size(), 0.0);
  l5.back() = -a5.back();
  CHECK(protocols::lateral_trigger(a5, l5, 50e6, 50e6, true) == ServoTrigger::none);
}

TEST_CASE(
    "The lateral servo's switch: a take-over at a dip is handed back when the stress climbs "
    "past the old peak, a take-over at dilatancy or at lateral_from holds",
    "[protocols][fast]") {
  using protocols::LateralSwitch;
  using protocols::ServoTrigger;
  // Records of an elastic rise (lateral strain 0.25 of the axial), stress 1 MPa per record.
  std::vector<double> axial, lateral, stress;
  double peak = 0;
  auto record = [&](LateralSwitch& s, double sigma, double expansion_ratio = 0.25) {
    const double a = axial.empty() ? 0.0 : axial.back() + 1e-4;
    const double l = lateral.empty() ? 0.0 : lateral.back() - expansion_ratio * 1e-4;
    axial.push_back(a);
    lateral.push_back(l);
    stress.push_back(sigma);
    peak = std::max(peak, sigma);
    return s.update(axial, lateral, sigma, peak, true);
  };
  auto reset = [&] {
    axial.clear();
    lateral.clear();
    stress.clear();
    peak = 0;
  };
  SECTION("a burst on the way up") {
    LateralSwitch s(0.0);
    for (int k = 1; k <= 10; ++k) CHECK_FALSE(record(s, k * 1e6));
    CHECK(record(s, 9.8e6));  // a 2 % dip: the servo takes over
    CHECK(s.trigger() == ServoTrigger::dip);
    CHECK(record(s, 9.9e6));         // still below the old peak: held
    CHECK(record(s, 10e6));          // at it: held
    CHECK_FALSE(record(s, 10.5e6));  // past it: handed back
    CHECK(s.handbacks() == 1);
    CHECK(s.trigger() == ServoTrigger::none);
    for (int k = 11; k <= 20; ++k) CHECK_FALSE(record(s, k * 1e6));
    CHECK(record(s, 19.7e6));  // the real peak: taken over again and held as it falls
    for (int k = 1; k <= 5; ++k) CHECK(record(s, (19.7 - k) * 1e6));
    CHECK(s.handbacks() == 1);
  }
  reset();
  SECTION("dilatancy holds past the peak") {
    LateralSwitch s(0.0);
    for (int k = 1; k <= 10; ++k) CHECK_FALSE(record(s, k * 1e6));
    for (int k = 0; k < 4; ++k) record(s, (11 + k) * 1e6, 0.6);
    CHECK(record(s, 15e6, 0.6));  // five records of apparent Poisson's ratio 0.6
    CHECK(s.trigger() == ServoTrigger::dilatancy);
    CHECK(record(s, 16e6));  // the stress still rises under the servo: held
    CHECK(s.handbacks() == 0);
  }
  reset();
  SECTION("lateral_from takes over at the first record at or above it, and holds") {
    LateralSwitch s(5e6);
    for (int k = 1; k <= 4; ++k) CHECK_FALSE(record(s, k * 1e6));
    CHECK(record(s, 5e6));
    CHECK(s.trigger() == ServoTrigger::stress);
    CHECK(record(s, 4.9e6));
    CHECK(record(s, 6e6));
    CHECK(s.handbacks() == 0);
  }
}

TEST_CASE("A post-peak relaxation that runs to the cycle cap ends the test with finite records",
          "[protocols]") {
  // A 5 mm tall ucs-small whose post-peak relaxations sample the ratio every 50 cycles: a
  // relaxation took the last cycles of max_cycles, and one more record of no cycles had a rate of
  // 0 / 0 (NaN in series.csv).
  io::Scene scene = io::load_scene(GBM_SCENES "/ucs-small.toml");
  scene.specimen.domain.height = 0.005;
  const geometry::Mesh mesh =
      geometry::zone_tessellation(geometry::tessellate(scene.specimen), scene.specimen.zoning);
  protocols::UcsSpec spec = scene.ucs;
  spec.post_peak = protocols::PostPeak::relax;
  spec.adaptive.sample_interval = 50;
  spec.max_cycles = 30'000;
  model::Model m = model::build_model(mesh, scene.material);
  Recorder rec;
  const protocols::UcsResult r = protocols::run_ucs(m, &mesh, scene.solver, spec, rec);
  CHECK(r.stop_reason == "cycle limit");
  REQUIRE(r.relaxation_cycles > 0);
  CHECK(r.cycles <= spec.max_cycles);
  REQUIRE_FALSE(rec.rows.empty());
  for (const auto& row : rec.rows)
    for (const double v : row) REQUIRE(std::isfinite(v));
}

namespace {

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](double x, double y) {
           return std::memcmp(&x, &y, sizeof(double)) == 0;
         });
}

/// The small mineral specimen of apps/scenes/ucs-minerals-small.toml.
SmallUcs small_minerals() {
  io::Scene scene = io::load_scene(GBM_SCENES "/ucs-minerals-small.toml");
  geometry::Mesh mesh =
      geometry::zone_tessellation(geometry::tessellate(scene.specimen), scene.specimen.zoning);
  return {std::move(scene), std::move(mesh)};
}

}  // namespace

TEST_CASE("A mineral UCS test is bit-identical at 1 and 2 threads", "[protocols][fast]") {
  SmallUcs s = small_minerals();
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
  REQUIRE(m1.has_minerals());
  REQUIRE(r1.series[0].size() > 10);
  for (std::size_t c = 0; c < r1.series.size(); ++c) {
    INFO("column " << c);
    CHECK(same_bits(r1.series[c], r2.series[c]));
  }
  CHECK(same_bits(m1.points.x, m2.points.x));
  CHECK(same_bits(m1.contacts.sn, m2.contacts.sn));
}

TEST_CASE("One mineral with [material]'s constants runs as no minerals, to the bit",
          "[protocols][fast]") {
  // The per-sub-contact springs and per-grain moduli of a mineral specimen, all equal to the
  // one-mineral values, give the same bits as the shared ones.
  SmallUcs s = small_ucs();
  s.scene.ucs.max_cycles = 3000;
  model::Material one = s.scene.material;
  one.minerals.list = {{"rock", 1.0, one.grain}};
  one.minerals.interfaces = {model::interface_of(one.contact)};
  auto run = [&](const model::Material& material) {
    model::Model m = model::build_model(s.mesh, material);
    protocols::Observer none;
    protocols::UcsResult r = protocols::run_ucs(m, &s.mesh, s.scene.solver, s.scene.ucs, none);
    return std::pair{std::move(m), std::move(r)};
  };
  const auto [plain, rp] = run(s.scene.material);
  const auto [mineral, rm] = run(one);
  REQUIRE(mineral.has_minerals());
  REQUIRE_FALSE(plain.has_minerals());
  for (std::size_t c = 0; c < rp.series.size(); ++c) {
    INFO("column " << c);
    CHECK(same_bits(rp.series[c], rm.series[c]));
  }
  CHECK(same_bits(plain.points.x, mineral.points.x));
  CHECK(same_bits(plain.contacts.tx, mineral.contacts.tx));
}

TEST_CASE("Elastic contrast between minerals weakens the specimen at about the same stiffness",
          "[protocols][slow]") {
  // Yunnan sandstone's four minerals (ucs-minerals-small.toml), with grain moduli and interface
  // stiffnesses whose means are within 4 % of the one-mineral default's and boundaries 1.48
  // times as strong (the calibration's, docs/minerals.md): the stiff quartz grains and the soft
  // cement concentrate the stress at their boundaries, so the specimen is still weaker (59.2
  // against 71.0 MPa), at about the same Young's modulus.
  SmallUcs minerals = small_minerals();
  SmallUcs plain = small_ucs();
  auto run = [](SmallUcs& s) {
    model::Model m = model::build_model(s.mesh, s.scene.material);
    protocols::Observer none;
    return protocols::run_ucs(m, &s.mesh, s.scene.solver, s.scene.ucs, none);
  };
  const protocols::UcsResult rm = run(minerals), rp = run(plain);
  INFO("minerals: UCS " << rm.properties.peak * 1e-6 << " MPa, E "
                        << rm.properties.young_secant * 1e-9 << " GPa; one mineral: UCS "
                        << rp.properties.peak * 1e-6 << " MPa, E "
                        << rp.properties.young_secant * 1e-9 << " GPa");
  REQUIRE(rm.properties.valid);
  CHECK(rm.properties.young_secant == Approx(rp.properties.young_secant).epsilon(0.15));
  CHECK(rm.properties.peak < 0.85 * rp.properties.peak);
}

TEST_CASE("A UCS test of sub-grains is bit-identical at 1 and 2 threads", "[protocols][fast]") {
  io::Scene scene = io::load_scene(GBM_SCENES "/ucs-intragranular-small.toml");
  const geometry::Mesh mesh =
      geometry::zone_tessellation(geometry::tessellate(scene.specimen), scene.specimen.zoning);
  scene.ucs.max_cycles = 2000;
  auto run = [&](int threads) {
    solver::Settings settings = scene.solver;
    settings.threads = threads;
    model::Model m = model::build_model(mesh, scene.material);
    protocols::Observer none;
    protocols::UcsResult r = protocols::run_ucs(m, &mesh, settings, scene.ucs, none);
    return std::pair{std::move(m), std::move(r)};
  };
  const auto [m1, r1] = run(1);
  const auto [m2, r2] = run(2);
  REQUIRE(m1.has_subgrains());
  for (std::size_t c = 0; c < r1.series.size(); ++c) {
    INFO("column " << c);
    CHECK(same_bits(r1.series[c], r2.series[c]));
  }
  CHECK(same_bits(m1.points.x, m2.points.x));
  CHECK(same_bits(m1.contacts.sn, m2.contacts.sn));
}
