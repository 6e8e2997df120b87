#pragma once
/// @file calibration.hpp
/// Calibration of the grain and sub-contact parameters to laboratory properties (E, UCS,
/// Brazilian strength), by runs of the UCS and Brazilian protocols on given specimens.
///
/// THE SEARCH. It starts with a check of the starting material (one UCS and one Brazilian run,
/// stage "start", round 0) and stops there if every property is within its tolerance: this is what
/// makes a last stage on the full specimens, started from a calibration on small ones, cheap when
/// the small specimens already transfer. Otherwise, per round (each step keeps what the others
/// found):
/// 1. Stiffness: E of a UCS run scales linearly with a common factor on the grain modulus and the
///    contact stiffnesses Kn, Ks (the elastic response is linear and the masses are scaled), so the
///    last check's UCS run gives the factor E_target / E.
/// 2. UCS: a common factor s on the tensile strength T and the cohesion c, found by a bracketed
///    secant search (secant_search) on the UCS.
/// 3. Brazilian strength: a factor on T alone, by the same search on the Brazilian strength (no
///    search when the first run is within half the tolerance).
/// 4. Check: one UCS and one Brazilian run of the round's material (stage "check"). A run of this
///    very material in steps 2 or 3 is reused instead of repeated (runs are deterministic): the
///    Brazilian search usually ends on it, and the UCS search did when step 3 needed no search.
/// Rounds repeat until a check meets every tolerance, or `rounds` is reached.
/// Poisson's ratio is reported, not searched (it follows Kn / Ks and the grain nu).

#include <functional>
#include <string>
#include <vector>

#include "engine/geometry/specimen.hpp"
#include "engine/model/material.hpp"
#include "engine/protocols/brazilian.hpp"
#include "engine/protocols/ucs.hpp"
#include "engine/solver/settings.hpp"

namespace gbm::protocols {

struct SearchResult {
  double x = 0;      ///< the last argument tried
  double value = 0;  ///< f(x)
  int evaluations = 0;
  bool converged = false;  ///< |f(x) - target| <= tolerance x |target|
};

/// Solves f(x) = target for a monotonic f, from x0 and x1 (> 0): secant steps until a sign change
/// brackets the root, then the Illinois variant of regula falsi inside the bracket. Each new x is
/// kept within [x / 4, 4 x] of the last one and positive. `log(x, f(x))` is called after each
/// evaluation. Stops at the tolerance or after `max_evaluations`.
SearchResult secant_search(const std::function<double(double)>& f, double target, double x0,
                           double x1, double tolerance, int max_evaluations,
                           const std::function<void(double, double)>& log = {});

struct CalibrationTargets {
  double young = 12.0e9;          ///< Pa (paper Table 1)
  double young_tolerance = 0.05;  ///< relative
  double ucs = 52.1e6;            ///< Pa
  double ucs_tolerance = 0.03;    ///< relative
  /// Pa; 0: no Brazilian target, E and UCS only (T and c keep their ratio; the Brazilian
  /// strength is still measured and reported).
  double bts = 3.5e6;
  double bts_tolerance = 0.15;      ///< relative
  double poisson = 0.25;            ///< reported only
  double poisson_tolerance = 0.03;  ///< absolute
};

struct CalibrationSpec {
  geometry::SpecimenSpec ucs_specimen;
  geometry::SpecimenSpec brazilian_specimen;
  UcsSpec ucs;
  BrazilianSpec brazilian;
  solver::Settings settings;
  int rounds = 3;
  int max_evaluations = 6;  ///< per secant search
};

struct CalibrationStep;

/// The search point of a step: the grain modulus, Kn, Ks, T and c of its material. Every material
/// of a search is its start scaled by a stiffness and two strength factors, so two steps of one
/// search with the same point ran the same material (minerals and interfaces included).
bool same_search_point(const model::Material& a, const model::Material& b);

/// One evaluation of the search, as logged.
struct CalibrationStep {
  std::string stage;  ///< "start", "ucs", "bts" or "check"
  int round = 0;      ///< 0 for the start
  model::Material material;
  double young = 0, poisson = 0, ucs = 0, bts = 0;  ///< measured (Pa); 0 when not run
  long cycles = 0;
};

/// Runs an earlier calibration of the same inputs made, in its order (gbm calibrate reads them
/// back after an interruption). The search is deterministic, so it asks for these very runs
/// first: each is taken from here instead of run again while its stage, its kind (UCS: `ucs` >
/// 0; Brazilian: `bts` > 0) and its search point match; the first that does not ends the replay.
using CalibrationReplay = std::vector<CalibrationStep>;

struct CalibrationResult {
  model::Material material;
  CalibrationStep last;  ///< the final check (or the start), with every property measured
  bool met = false;      ///< E, UCS and BTS within their tolerances at the final check
  int rounds = 0;        ///< rounds of searching run (0: the start already met the targets)
  int evaluations = 0;
  int replayed = 0;  ///< of the evaluations, those taken from the replay rather than run
};

/// @throws InputError for impossible targets or specs; solver::SolverError from a run.
CalibrationResult calibrate(const model::Material& start, const CalibrationSpec& spec,
                            const CalibrationTargets& targets,
                            const std::function<void(const CalibrationStep&)>& log = {},
                            const CalibrationReplay& replay = {});

}  // namespace gbm::protocols
