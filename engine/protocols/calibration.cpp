/// @file calibration.cpp
/// Bracketed secant search and the calibration rounds.

#include "engine/protocols/calibration.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include <fmt/format.h>

#include "engine/core/diagnostics.hpp"
#include "engine/geometry/tessellation.hpp"
#include "engine/geometry/zoning.hpp"
#include "engine/model/model.hpp"

namespace gbm::protocols {

SearchResult secant_search(const std::function<double(double)>& f, double target, double x0,
                           double x1, double tolerance, int max_evaluations,
                           const std::function<void(double, double)>& log) {
  SearchResult r;
  auto eval = [&](double x) {
    const double v = f(x);
    ++r.evaluations;
    r.x = x;
    r.value = v;
    r.converged = std::abs(v - target) <= tolerance * std::abs(target);
    if (log) log(x, v);
    return v - target;
  };
  auto clamp_step = [](double from, double to) {
    if (!std::isfinite(to) || to <= 0) return from * 2.0;
    return std::clamp(to, 0.25 * from, 4.0 * from);
  };
  double xa = x0, fa = eval(x0);
  if (r.converged || r.evaluations >= max_evaluations) return r;
  double xb = x1 > 0 ? x1 : 2.0 * x0;
  double fb = eval(xb);
  bool bracketed = (fa < 0) != (fb < 0);
  while (!r.converged && r.evaluations < max_evaluations) {
    double xn;
    if (bracketed) {
      xn = (xa * fb - xb * fa) / (fb - fa);
    } else if (fb != fa) {
      xn = clamp_step(xb, xb - fb * (xb - xa) / (fb - fa));
    } else {
      xn = clamp_step(xb, xb * target / (fb + target));  // proportional guess
    }
    const double fn = eval(xn);
    if (bracketed) {
      if ((fn < 0) != (fb < 0)) {
        xa = xb;
        fa = fb;
      } else {
        fa *= 0.5;  // Illinois: the retained end's weight is halved
      }
    } else if ((fn < 0) != (fb < 0)) {
      bracketed = true;
      xa = xb;
      fa = fb;
    } else {
      xa = xb;
      fa = fb;
    }
    xb = xn;
    fb = fn;
  }
  return r;
}

namespace {

void validate(const CalibrationTargets& t, const CalibrationSpec& s) {
  std::vector<Diagnostic> d;
  auto check = [&d](bool ok, const std::string& key, double value, const std::string& unit,
                    const std::string& range, const std::string& message) {
    check_value(d, ok, key, value, unit, range, message);
  };
  check(t.young > 0, "calibrate.young", t.young, "pressure (Pa)", "> 0",
        "the target E must be positive");
  check(t.ucs > 0, "calibrate.ucs", t.ucs, "pressure (Pa)", "> 0",
        "the target UCS must be positive");
  check(t.bts == 0 || (t.bts > 0 && t.bts < t.ucs), "calibrate.bts", t.bts, "pressure (Pa)",
        "0 (none), or > 0 and < ucs",
        "the target Brazilian strength must be positive and below the UCS, or 0 for none");
  for (const double tol : {t.young_tolerance, t.ucs_tolerance, t.bts_tolerance}) {
    check(tol > 0 && tol < 1, "calibrate.tolerance", tol, "dimensionless", "> 0 and < 1",
          "tolerances are relative and below 1");
  }
  check(s.rounds >= 1 && s.rounds <= 20, "calibrate.rounds", s.rounds, "", ">= 1 and <= 20",
        "the number of rounds");
  check(s.max_evaluations >= 2 && s.max_evaluations <= 50, "calibrate.max_evaluations",
        s.max_evaluations, "", ">= 2 and <= 50", "evaluations per search");
  if (!d.empty()) throw InputError(std::move(d));
}

}  // namespace

bool same_search_point(const model::Material& a, const model::Material& b) {
  return a.grain.young == b.grain.young &&
         a.contact.normal_stiffness == b.contact.normal_stiffness &&
         a.contact.shear_stiffness == b.contact.shear_stiffness &&
         a.contact.tensile_strength == b.contact.tensile_strength &&
         a.contact.cohesion == b.contact.cohesion;
}

CalibrationResult calibrate(const model::Material& start, const CalibrationSpec& spec,
                            const CalibrationTargets& targets,
                            const std::function<void(const CalibrationStep&)>& log,
                            const CalibrationReplay& replay) {
  validate(targets, spec);
  const geometry::Mesh ucs_mesh = geometry::zone_tessellation(
      geometry::tessellate(spec.ucs_specimen), spec.ucs_specimen.zoning);
  const geometry::Mesh bz_mesh = geometry::zone_tessellation(
      geometry::tessellate(spec.brazilian_specimen), spec.brazilian_specimen.zoning);
  CalibrationResult result;
  result.material = start;
  Observer quiet;
  int round = 0;
  // The last UCS and Brazilian runs: a check of a material that was just run reuses the run (the
  // runs are deterministic). The Brazilian search usually ends on the round's material, and when
  // it needs no search the UCS search did too: each saves a run per round.
  CalibrationStep last_ucs, last_bts;
  // The replay: the next earlier run, while it is the run asked for.
  std::size_t replayed = 0;
  bool replaying = !replay.empty();
  auto recall = [&](const model::Material& mat, const std::string& stage,
                    bool ucs) -> const CalibrationStep* {
    if (!replaying || replayed >= replay.size()) return nullptr;
    const CalibrationStep& r = replay[replayed];
    if (r.stage != stage || (r.ucs > 0) != ucs || (r.bts > 0) == ucs ||
        !same_search_point(r.material, mat)) {
      replaying = false;
      return nullptr;
    }
    ++replayed;
    return &r;
  };
  auto finish = [&](CalibrationStep step, CalibrationStep& last) {
    ++result.evaluations;
    if (log) log(step);
    last = step;
    return step;
  };
  auto run_ucs_with = [&](const model::Material& mat, const std::string& stage) {
    if (stage == "check" && last_ucs.ucs > 0 && last_ucs.material == mat) return last_ucs;
    if (const CalibrationStep* r = recall(mat, stage, true))
      return finish({stage, round, mat, r->young, r->poisson, r->ucs, 0.0, r->cycles}, last_ucs);
    model::Model m = model::build_model(ucs_mesh, mat);
    const UcsResult u = run_ucs(m, &ucs_mesh, spec.settings, spec.ucs, quiet);
    return finish({stage, round, mat, u.properties.young_secant, u.properties.poisson,
                   u.properties.peak, 0.0, u.cycles},
                  last_ucs);
  };
  auto run_bts_with = [&](const model::Material& mat, const std::string& stage) {
    if (stage == "check" && last_bts.bts > 0 && last_bts.material == mat) return last_bts;
    if (const CalibrationStep* r = recall(mat, stage, false))
      return finish({stage, round, mat, 0.0, 0.0, 0.0, r->bts, r->cycles}, last_bts);
    model::Model m = model::build_model(bz_mesh, mat);
    const BrazilianResult b = run_brazilian(m, &bz_mesh, spec.settings, spec.brazilian, quiet);
    return finish({stage, round, mat, 0.0, 0.0, 0.0, b.tensile_strength, b.cycles}, last_bts);
  };
  using model::scaled_stiffness;
  using model::scaled_strength;
  auto within = [&](const CalibrationStep& s) {
    return std::abs(s.young / targets.young - 1) <= targets.young_tolerance &&
           std::abs(s.ucs / targets.ucs - 1) <= targets.ucs_tolerance &&
           (targets.bts == 0 || std::abs(s.bts / targets.bts - 1) <= targets.bts_tolerance);
  };
  // The start: every property of the starting material. A material that already meets the targets
  // (a stage on the full specimen after one on small specimens, say) costs these two runs only.
  {
    CalibrationStep start = run_ucs_with(result.material, "start");
    start.bts = run_bts_with(result.material, "start").bts;
    result.last = start;
    result.met = within(start);
  }
  for (round = 1; round <= spec.rounds && !result.met; ++round) {
    // 1. Stiffness, in one step (E is linear in a common stiffness factor), from the UCS run of
    // the last check: this material's, so it need not run again.
    const CalibrationStep first = result.last;
    if (first.young > 0)
      result.material = scaled_stiffness(result.material, targets.young / first.young);
    // 2. UCS: a common factor on T and c. UCS is close to proportional to it.
    const model::Material base = result.material;
    const double guess = first.ucs > 0 ? targets.ucs / first.ucs : 1.0;
    const SearchResult su = secant_search(
        [&](double s) { return run_ucs_with(scaled_strength(base, s, true), "ucs").ucs; },
        targets.ucs, guess, guess * 0.97, 0.5 * targets.ucs_tolerance, spec.max_evaluations);
    result.material = scaled_strength(base, su.x, true);
    // 3. Brazilian strength: T alone (none without a Brazilian target).
    const model::Material base_t = result.material;
    const CalibrationStep bts0 = targets.bts > 0 ? run_bts_with(base_t, "bts") : CalibrationStep{};
    const double guess_t = bts0.bts > 0 ? targets.bts / bts0.bts : 1.0;
    if (targets.bts > 0 && std::abs(bts0.bts / targets.bts - 1) > 0.5 * targets.bts_tolerance) {
      const SearchResult st = secant_search(
          [&](double t) { return run_bts_with(scaled_strength(base_t, t, false), "bts").bts; },
          targets.bts, guess_t, guess_t * 0.95, 0.5 * targets.bts_tolerance, spec.max_evaluations);
      result.material = scaled_strength(base_t, st.x, false);
    }
    // Check: every property with the material of this round.
    CalibrationStep check = run_ucs_with(result.material, "check");
    check.bts = run_bts_with(result.material, "check").bts;
    result.last = check;
    result.met = within(check);
    result.rounds = round;
  }
  result.replayed = static_cast<int>(replayed);
  return result;
}

}  // namespace gbm::protocols
