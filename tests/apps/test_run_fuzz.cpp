// A seeded run-time fuzz of valid scenes: the small UCS, Brazilian and creep scenes with one to
// five keys set to values inside their ranges: the specimen's, material's, solver's, protocol's and
// integrators' keys drawn from the Bounds the scene reader and the engine check them with
// (engine/core/bound.hpp), the rest from the ranges docs/scenes.md gives, narrowed for time (an end
// now and then). Every scene that `gbm scene` accepts must run to a clean end: no late refusal
// (exit 2), no other failure (exit 1), a summary.json with its stop reason after every exit (0, or
// 4 for a run the solver stopped), no NaN or infinity in summary.json or series.csv, and its caps
// held. Each run is capped at a few thousand cycles so that the whole fuzz takes under a minute.
// GBM_FUZZ_SEED=N in the environment draws another set, to explore.

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdlib>
#include <functional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "engine/geometry/specimen.hpp"
#include "engine/model/material.hpp"
#include "engine/protocols/brazilian_spec.hpp"
#include "engine/protocols/creep_spec.hpp"
#include "engine/protocols/ucs_spec.hpp"
#include "engine/solver/creep_settings.hpp"
#include "engine/solver/settings.hpp"
#include "io/scene_edit.hpp"
#include "tests/apps/cli_helpers.hpp"

using namespace gbm;
using gbm::test::TempDir;

namespace {

using Rng = std::mt19937_64;

/// A key and how to draw a value of it in its documented range.
struct Knob {
  const char* key;
  std::function<std::string(Rng&)> draw;
};

/// A uniform draw in [lo, hi], or one of the ends one time in eight.
double in_range(Rng& rng, double lo, double hi, bool log_scale) {
  const int end = static_cast<int>(rng() % 16);
  if (end == 0) return lo;
  if (end == 1) return hi;
  const double u = std::uniform_real_distribution<double>(0.0, 1.0)(rng);
  return log_scale ? lo * std::pow(hi / lo, u) : lo + (hi - lo) * u;
}

Knob number(const char* key, double lo, double hi, const char* unit = "", bool log = false) {
  return {key, [=](Rng& rng) {
            const double v = in_range(rng, lo, hi, log);
            return *unit ? fmt::format("\"{:.6g} {}\"", v, unit) : fmt::format("{:.6g}", v);
          }};
}

/// A key drawn from the Bound the scene reader and the engine check it with
/// (engine/core/bound.hpp): anywhere in its interval (an open end is only approached), its
/// inclusive ends one time in sixteen each. `log` draws the magnitude evenly, from `floor` when the
/// lower end is 0. An unbounded upper end is drawn up to `ceiling` (and never reached).
Knob bounded(const Bound& b, const char* unit = "", bool log = false, bool whole = false,
             double floor = 0.0, double ceiling = intervals::infinity) {
  return {b.key, [=, &b](Rng& rng) {
            const double lo = log && !(b.interval.lower > 0) ? floor : b.interval.lower;
            const double hi = std::isfinite(b.interval.upper) ? b.interval.upper : ceiling;
            const int end = static_cast<int>(rng() % 16);
            double v = 0.0;
            if (end == 0 && b.interval.lower_inclusive) {
              v = b.interval.lower;
            } else if (end == 1 && b.interval.upper_inclusive && std::isfinite(b.interval.upper)) {
              v = hi;
            } else {
              const double u = std::uniform_real_distribution<double>(0.0, 1.0)(rng);
              v = log ? lo * std::pow(hi / lo, u) : lo + (hi - lo) * u;
            }
            if (whole) return fmt::format("{:.0f}", std::floor(v));
            return *unit ? fmt::format("\"{:.6g} {}\"", v, unit) : fmt::format("{:.6g}", v);
          }};
}

Knob integer(const char* key, long lo, long hi) {
  return {key, [=](Rng& rng) {
            return std::to_string(
                lo + static_cast<long>(rng() % static_cast<unsigned long>(hi - lo + 1)));
          }};
}

Knob choice(const char* key, std::vector<std::string> values) {
  return {key, [=](Rng& rng) { return "\"" + values[rng() % values.size()] + "\""; }};
}

/// Keys every protocol reads: the specimen's, the material's and the solver's from their Bounds
/// (fewer grains and facets than their bounds allow, for time).
std::vector<Knob> common() {
  namespace gb = geometry::bounds;
  namespace mb = model::bounds;
  namespace sb = solver::bounds;
  return {integer("specimen.facets", static_cast<long>(gb::facets.interval.lower), 64),
          integer("grains.count", 20, 200),
          integer("grains.seed", 0, 1000),
          bounded(gb::regularisation),
          bounded(gb::diameq_sd),
          bounded(mb::grain_young, "Pa", true, false, 1e8),
          bounded(mb::grain_poisson),
          bounded(mb::tensile_strength, "Pa", true, false, 1e4, 1e9),
          bounded(mb::friction, "rad"),
          bounded(mb::strength_scatter),
          bounded(sb::damping),
          bounded(sb::safety),
          bounded(sb::runaway_fraction, "", true, false, 1e-3)};
}

std::vector<Knob> loading() {
  namespace pb = protocols::bounds;
  return {choice("protocol.rate_control", {"fixed", "adaptive"}),
          bounded(pb::max_strain_rate, "1/s", true, false, 1e-9),
          bounded(pb::min_strain_rate, "1/s", true, false, 1e-10),
          bounded(pb::strain_rate, "1/s", true, false, 1e-9),
          bounded(protocols::bounds::ratio_target),
          bounded(protocols::bounds::crack_target, "1/s", true, false, 1e-9),
          integer("protocol.ratio_interval", 1, 100),
          bounded(protocols::bounds::stop_fraction),
          bounded(pb::strain_limit, "", true, false, 1e-4),
          integer("protocol.record_interval", 1, 200)};
}

std::vector<Knob> ucs() {
  namespace pb = protocols::bounds;
  auto k = loading();
  for (Knob n :
       {choice("protocol.post_peak", {"continue", "relax", "lateral"}),
        bounded(pb::lateral_rate, "1/s", true, false, 1e-9),
        bounded(pb::lateral_limit, "", true, false, 1e-4), bounded(pb::lateral_from, "Pa"),
        bounded(pb::lateral_response, "", true), bounded(pb::relax_ratio, "", true, false, 1e-4),
        integer("protocol.relax_cycles", 1, 5000),
        number("protocol.gauge_end_offset", 0.5, 5.0, "mm"),
        integer("protocol.gauge_axial_pairs", 1, 8), integer("protocol.gauge_lateral_pairs", 1, 8)})
    k.push_back(std::move(n));
  return k;
}

std::vector<Knob> brazilian() {
  auto k = loading();
  k.push_back(bounded(protocols::bounds::contact_half_angle, "rad"));
  return k;
}

std::vector<Knob> creep() {
  namespace cb = protocols::creep_bounds;
  namespace ib = solver::creep_settings_bounds;
  return {bounded(cb::stress_fraction),
          bounded(cb::load_rate, "1/s", true, false, 1e-8),
          bounded(cb::load_response),
          bounded(cb::hold_tolerance, "", true, false, 1e-6),
          number("protocol.hold_deadband", 0.0, 1e-3),
          bounded(cb::fail_drop),
          bounded(cb::creep_strain_limit, "", true, false, 1e-6),
          bounded(cb::lateral_limit, "", true, false, 1e-6),
          bounded(cb::precrack_width, "m"),
          bounded(ib::shrink),
          bounded(ib::grow),
          bounded(ib::ratio_threshold, "", true, false, 1e-8),
          bounded(ib::wake_fraction),
          integer("protocol.record_interval", 10, 2000),
          choice("corrosion.integrator", {"adaptive", "event", "coupled"}),
          number("corrosion.threshold_fraction", 0.0, 1.0),
          number("corrosion.b1", 1e-9, 1e-1, "MPa/s", true),
          number("corrosion.b2", 1e-9, 1e-6, "1/Pa", true),
          choice("corrosion.relaxation", {"local", "whole"}),
          bounded(ib::ring, "", false, true),
          bounded(ib::sweep_cycles, "", true, true, 1.0),
          bounded(ib::relax_damping),
          bounded(ib::window),
          bounded(ib::max_loss),
          bounded(ib::relax_ratio, "", true, false, 1e-8),
          bounded(ib::relax_cycles, "", true, true)};
}

struct Case {
  const char* scene;
  std::vector<Knob> knobs;
  /// The caps every case runs under: set after the draws.
  std::vector<std::pair<const char*, long>> caps;
};

/// The values that are not finite ("nan", "inf"): summary.json's values (after a key's colon;
/// a quoted text may say "NaN") or series.csv's cells.
std::vector<std::string> not_finite(const std::string& text, bool json) {
  std::vector<std::string> bad;
  std::stringstream lines(text);
  std::string line;
  while (std::getline(lines, line)) {
    std::vector<std::string> cells;
    if (json) {
      const auto colon = line.find("\": ");
      if (colon == std::string::npos) continue;
      const std::string value = line.substr(colon + 3);
      if (value.find('"') == std::string::npos) cells.push_back(value);
    } else {
      std::stringstream s(line);
      std::string cell;
      while (std::getline(s, cell, ',')) cells.push_back(cell);
    }
    for (const std::string& cell : cells)
      for (const char* word : {"nan", "inf"})
        if (cell.find(word) != std::string::npos) bad.push_back(line);
  }
  return bad;
}

}  // namespace

TEST_CASE("Every valid scene of a seeded fuzz runs to a clean end and keeps what it measured",
          "[apps][fuzz]") {
  const std::vector<Case> cases{
      {"ucs-small.toml", ucs(), {{"protocol.max_cycles", 4000}}},
      {"brazilian-small.toml", brazilian(), {{"protocol.max_cycles", 3000}}},
      {"creep-small.toml",
       creep(),
       {{"protocol.max_cycles", 40000},
        {"protocol.max_steps", 40},
        {"protocol.load_cycles", 20000}}}};
  // GBM_FUZZ_SEED draws another set (to explore; the default set is the test's).
  const char* seed = std::getenv("GBM_FUZZ_SEED");
  Rng rng(seed != nullptr && *seed != 0 ? std::strtoull(seed, nullptr, 10) : 20261223);
  constexpr int per_scene = 20;
  int valid = 0, refused = 0, stopped = 0;
  for (const Case& c : cases) {
    const std::string base = test::read_file(std::string(GBM_SCENES) + "/" + c.scene);
    std::vector<Knob> knobs = common();
    knobs.insert(knobs.end(), c.knobs.begin(), c.knobs.end());
    for (int k = 0; k < per_scene; ++k) {
      std::string text = base;
      std::string edits;
      const int n = 1 + static_cast<int>(rng() % 5);
      for (int e = 0; e < n; ++e) {
        const Knob& knob = knobs[rng() % knobs.size()];
        const std::string value = knob.draw(rng);
        edits += std::string(knob.key) + " = " + value + "; ";
        text = io::set_scene_key(text, knob.key, value, "fuzz");
      }
      for (const auto& [key, cap] : c.caps)
        text = io::set_scene_key(text, key, std::to_string(cap), "fuzz");
      INFO(c.scene << ": " << edits);
      TempDir dir;
      const auto scene = dir.path / "scene.toml";
      test::write_file(scene, text);
      const test::Run check = test::run_cli("scene " + test::quoted(scene), dir);
      REQUIRE((check.code == 0 || check.code == 2));
      if (check.code == 2) {
        ++refused;
        continue;
      }
      ++valid;
      const auto out = dir.path / "run";
      const test::Run run = test::run_cli(
          "run " + test::quoted(scene) + " --out " + test::quoted(out) + " --threads 2 --quiet",
          dir);
      INFO("exit " << run.code << ": " << run.err);
      CHECK((run.code == 0 || run.code == 4));  // not a late refusal (2), not a failure (1)
      if (run.code == 4) ++stopped;
      REQUIRE(std::filesystem::exists(out / "summary.json"));
      const std::string summary = test::read_file(out / "summary.json");
      CHECK(summary.find(test::json_key("stop_reason")) != std::string::npos);
      CHECK(not_finite(summary, true).empty());
      if (std::filesystem::exists(out / "series.csv")) {
        const auto bad = not_finite(test::read_file(out / "series.csv"), false);
        INFO("series.csv: " << (bad.empty() ? "" : bad.front()));
        CHECK(bad.empty());
      }
      // The caps held.
      CHECK(test::json_number(summary, "cycles") <= static_cast<double>(c.caps.front().second));
      if (c.caps.size() > 1 && run.code == 0)
        CHECK(test::json_number(summary, "creep_steps") <= static_cast<double>(c.caps[1].second));
    }
  }
  // The fuzz must reach runs, not only refusals.
  WARN("run-time fuzz: " << valid << " valid, " << refused << " refused by gbm scene, " << stopped
                         << " stopped by the solver (exit 4)");
  CHECK(valid >= 30);
}
