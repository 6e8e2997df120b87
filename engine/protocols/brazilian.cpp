/// @file brazilian.cpp
/// Brazilian test of a disc between loading strips.

#include "engine/protocols/brazilian.hpp"
#include "engine/core/state.hpp"
#include "engine/protocols/runner.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <span>

#include <fmt/format.h>

#include "engine/core/diagnostics.hpp"
#include "engine/monitor/cracks.hpp"
#include "engine/solver/solver.hpp"

namespace gbm::protocols {

namespace {

enum Column : std::size_t {
  c_cycle,
  c_time,
  c_closure,
  c_load,
  c_stress,
  c_tensile,
  c_shear,
  c_ratio,
  c_sampled_ratio,
  c_rate,
  c_count
};

void validate(const BrazilianSpec& s) {
  std::vector<Diagnostic> d;
  check_loading(d, s);
  check(d, bounds::contact_half_angle, s.contact_half_angle);
  if (!d.empty()) throw InputError(std::move(d));
}

}  // namespace

std::vector<std::pair<std::string, std::string>> brazilian_columns() {
  return {{"cycle", ""},
          {"time", "s"},
          {"platen_displacement", "m"},
          {"load", "N"},
          {"tensile_stress", "Pa"},
          {"cracks_tensile", ""},
          {"cracks_shear", ""},
          {"max_ratio", ""},
          {"mean_sampled_ratio", ""},
          {"strain_rate", "1/s"}};
}

namespace {

/// The test's scalar state, written to a checkpoint by name.
struct BrazilianState {
  double closure = 0.0;  ///< closure of the strips so far (m): the integral of their speed
  double speed = 0.0;    ///< the closure speed in force (m per unit time)
  double peak_load = 0.0;
  double closure_at_peak = 0.0;

  template <class Self, class V>
  static void fields(Self& s, V&& v) {
    v("closure", s.closure);
    v("speed", s.speed);
    v("peak_load", s.peak_load);
    v("closure_at_peak", s.closure_at_peak);
  }
};

/// The disc: its diameter, thickness and centre from the points' extent, and the surface points
/// under each loading strip (within the contact arc about +x and -x).
struct Disc {
  double diameter = 0, thickness = 0, cx = 0, cy = 0;
  std::vector<std::uint32_t> right, left;
};

Disc disc_of(const model::Model& m, double half_angle) {
  const auto& p = m.points;
  double x_lo = std::numeric_limits<double>::infinity(), x_hi = -x_lo;
  double y_lo = x_lo, y_hi = -x_lo, z_lo = x_lo, z_hi = -x_lo;
  for (std::size_t i = 0; i < p.size(); ++i) {
    x_lo = std::min(x_lo, p.x0[i]);
    x_hi = std::max(x_hi, p.x0[i]);
    y_lo = std::min(y_lo, p.y0[i]);
    y_hi = std::max(y_hi, p.y0[i]);
    z_lo = std::min(z_lo, p.z0[i]);
    z_hi = std::max(z_hi, p.z0[i]);
  }
  Disc d;
  d.diameter = 0.5 * ((x_hi - x_lo) + (y_hi - y_lo));
  d.thickness = z_hi - z_lo;
  d.cx = 0.5 * (x_lo + x_hi);
  d.cy = 0.5 * (y_lo + y_hi);
  const std::uint8_t lateral = 1u << static_cast<unsigned>(geometry::Boundary::lateral);
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!(p.boundary[i] & lateral)) continue;
    const double dx = p.x0[i] - d.cx;
    const double dy = p.y0[i] - d.cy;
    if (std::atan2(std::abs(dy), std::abs(dx)) > half_angle) continue;
    (dx > 0 ? d.right : d.left).push_back(static_cast<std::uint32_t>(i));
  }
  if (d.right.empty() || d.left.empty()) {
    throw InputError(Diagnostic{"", 0, 0, "protocol.contact_half_angle",
                                fmt::format("{:g}", half_angle * 180 / std::numbers::pi), "deg",
                                "wide enough to hold surface grid points",
                                "no surface grid point lies under a loading strip; widen the arc"});
  }
  return d;
}

/// One Brazilian test: its drive, its records and its stop rules, over the runner.
class BrazilianTest {
 public:
  BrazilianTest(model::Model& m, const geometry::Mesh* mesh, const solver::Settings& settings,
                const BrazilianSpec& spec, Observer& observer)
      : m_(m),
        spec_(spec),
        disc_(disc_of(m, spec.contact_half_angle)),
        rate_(spec.adaptive, spec.strain_rate, m.contacts.size()),
        solver_(m, settings, {}, mesh),
        run_(m, solver_, observer, c_count),
        ladder_({1.0}),
        strength_factor_(2.0 / (std::numbers::pi * disc_.diameter * disc_.thickness)) {
    s_.speed = spec.displacement_per_cycle > 0 ? spec.displacement_per_cycle
                                               : rate_.rate() * disc_.diameter;
    // In dynamic mode the rate is per second; a displacement per cycle becomes a velocity.
    if (spec.displacement_per_cycle > 0 && settings.mode == solver::Mode::dynamic)
      s_.speed = spec.displacement_per_cycle / solver_.time_step();
    drive(s_.speed, true);
    run_.add_part(part_of(rate_, "protocol.rate"));
    run_.add_part(part_of(ladder_, "protocol.ladder"));
  }

  BrazilianResult run(const StateBag* resume) {
    if (resume) run_.resume(*resume, s_);
    const std::string stop = run_.run([this] { return step(); }, s_);
    return finish(stop);
  }

 private:
  /// The strips close at `closure_speed`, each at half of it; `hold` also holds y and z under
  /// platen friction.
  void drive(double closure_speed, bool hold) {
    for (const auto* strip : {&disc_.right, &disc_.left}) {
      const double v = strip == &disc_.right ? -0.5 * closure_speed : 0.5 * closure_speed;
      for (const std::uint32_t i : *strip) {
        solver_.set_point_drive(i, 0, solver::Drive::velocity, v);
        if (hold && spec_.platen_friction) {
          solver_.set_point_drive(i, 1, solver::Drive::fixed);
          solver_.set_point_drive(i, 2, solver::Drive::fixed);
        }
      }
    }
  }

  /// One record and the stop rules. @return the stop reason, empty to go on
  std::string step() {
    const long n = std::min<long>(spec_.record_interval, spec_.max_cycles - solver_.cycles());
    const double time_before = solver_.time();
    const double closure_before = s_.closure;
    const double added = cycle_record(solver_, rate_, n, rate_.sample_cycles(spec_.record_interval),
                                      s_.speed, [&](long done, long k) {
                                        // The strips move to the new rate in equal steps over the
                                        // record.
                                        if (!rate_.adaptive()) return;
                                        s_.speed = rate_.rate_within(done + k, n) * disc_.diameter;
                                        drive(s_.speed, false);
                                      });
    // A fixed rate's closure is its speed times the time, as one product.
    s_.closure = spec_.adaptive.on ? s_.closure + added : s_.speed * solver_.time();
    const std::size_t fresh = run_.catalogue_cracks(s_.closure / disc_.diameter);
    const auto& catalogue = run_.catalogue();
    // The right strip pushes in -x (its reaction is negative), the left in +x.
    const double load =
        0.5 * (solver_.reaction(disc_.left).x() - solver_.reaction(disc_.right).x());
    std::array<double, c_count> row{};
    row[c_cycle] = static_cast<double>(solver_.cycles());
    row[c_time] = solver_.time();
    row[c_closure] = s_.closure;
    row[c_load] = load;
    row[c_stress] = strength_factor_ * load;
    row[c_tensile] = static_cast<double>(catalogue.tensile());
    row[c_shear] = static_cast<double>(catalogue.shear());
    row[c_ratio] = solver_.max_ratio();
    rate_.update(fresh, n);
    row[c_sampled_ratio] = rate_.mean_ratio();
    row[c_rate] = (s_.closure - closure_before) / (solver_.time() - time_before) / disc_.diameter;
    run_.record(row);
    if (load > s_.peak_load) {
      s_.peak_load = load;
      s_.closure_at_peak = s_.closure;
      ladder_.offer(m_, solver_.cycles(), solver_.time(), row[c_stress], catalogue.size());
    }
    if (s_.peak_load > 0 && load < spec_.stop_fraction * s_.peak_load) return "post-peak";
    if (s_.closure >= spec_.strain_limit * disc_.diameter) return "strain limit";
    if (solver_.cycles() >= spec_.max_cycles) return "cycle limit";
    return "";
  }

  BrazilianResult finish(const std::string& stop) {
    BrazilianResult r;
    r.stop_reason = stop;
    r.series = run_.series();
    r.diameter = disc_.diameter;
    r.thickness = disc_.thickness;
    r.strip_points = std::min(disc_.right.size(), disc_.left.size());
    r.peak_load = s_.peak_load;
    r.closure_at_peak = s_.closure_at_peak;
    r.tensile_strength = strength_factor_ * r.peak_load;
    r.cycles = solver_.cycles();
    r.time = solver_.time();
    r.cracks_tensile = run_.catalogue().tensile();
    r.cracks_shear = run_.catalogue().shear();
    if (const Snapshot* s = ladder_.nearest(1.0)) {
      Snapshot copy = *s;
      copy.name = "peak";
      copy.label = "peak load";
      run_.snapshot(std::move(copy), false);
    }
    const auto& stress = r.series[c_stress];
    Snapshot end = run_.take(stress.empty() ? 0.0 : stress.back());
    end.name = "end";
    end.label = "end of the test (" + r.stop_reason + ")";
    run_.snapshot(std::move(end), false);
    return r;
  }

  model::Model& m_;
  const BrazilianSpec& spec_;
  const Disc disc_;
  RateController rate_;
  solver::Solver solver_;
  Runner run_;
  SnapshotLadder ladder_;
  const double strength_factor_;
  BrazilianState s_;
};

}  // namespace

BrazilianResult run_brazilian(model::Model& m, const geometry::Mesh* mesh,
                              const solver::Settings& settings, const BrazilianSpec& spec,
                              Observer& observer, const StateBag* resume) {
  validate(spec);
  check_quasi_static_rate(spec.adaptive, spec.strain_rate, spec.displacement_per_cycle,
                          settings.mode == solver::Mode::quasi_static);
  return BrazilianTest(m, mesh, settings, spec, observer).run(resume);
}

}  // namespace gbm::protocols
