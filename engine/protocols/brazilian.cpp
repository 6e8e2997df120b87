/// @file brazilian.cpp
/// Brazilian test of a disc between loading strips.

#include "engine/protocols/brazilian.hpp"
#include "engine/core/state.hpp"

#include <algorithm>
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
  check_loading(d, s.strain_rate, s.displacement_per_cycle, s.stop_fraction, s.strain_limit,
                s.record_interval, s.max_cycles);
  check_adaptive(d, s.adaptive, s.displacement_per_cycle, s.record_interval);
  const double deg = 180.0 / std::numbers::pi;
  check_value(d, s.contact_half_angle > 0 && s.contact_half_angle <= std::numbers::pi / 6,
              "protocol.contact_half_angle", s.contact_half_angle * deg, "deg", "> 0 and <= 30 deg",
              "the loading strips cover a small arc");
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

BrazilianResult run_brazilian(model::Model& m, const geometry::Mesh* mesh,
                              const solver::Settings& settings, const BrazilianSpec& spec,
                              Observer& observer, const StateBag* resume) {
  validate(spec);
  check_quasi_static_rate(spec.adaptive, spec.strain_rate, spec.displacement_per_cycle,
                          settings.mode == solver::Mode::quasi_static);
  using solver::Drive;
  const auto& p = m.points;
  BrazilianResult r;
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
  r.diameter = 0.5 * ((x_hi - x_lo) + (y_hi - y_lo));
  r.thickness = z_hi - z_lo;
  const double cx = 0.5 * (x_lo + x_hi);
  const double cy = 0.5 * (y_lo + y_hi);
  // Strips: surface points within the contact arc about +x and -x.
  const std::uint8_t lateral = 1u << static_cast<unsigned>(geometry::Boundary::lateral);
  std::vector<std::uint32_t> right, left;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!(p.boundary[i] & lateral)) continue;
    const double dx = p.x0[i] - cx;
    const double dy = p.y0[i] - cy;
    if (std::atan2(std::abs(dy), std::abs(dx)) > spec.contact_half_angle) continue;
    (dx > 0 ? right : left).push_back(static_cast<std::uint32_t>(i));
  }
  r.strip_points = std::min(right.size(), left.size());
  if (right.empty() || left.empty()) {
    throw InputError(
        Diagnostic{"", 0, 0, "protocol.contact_half_angle",
                   fmt::format("{:g}", spec.contact_half_angle * 180 / std::numbers::pi), "deg",
                   "wide enough to hold surface grid points",
                   "no surface grid point lies under a loading strip; widen the arc"});
  }
  RateController rate(spec.adaptive, spec.strain_rate, m.contacts.size());
  const double closure_per_time =
      spec.displacement_per_cycle > 0 ? spec.displacement_per_cycle : rate.rate() * r.diameter;
  solver::Solver solver(m, settings, {}, mesh);
  double speed = closure_per_time;
  if (spec.displacement_per_cycle > 0 && settings.mode == solver::Mode::dynamic)
    speed = spec.displacement_per_cycle / solver.time_step();
  auto drive_strips = [&](double closure_speed, bool hold) {
    for (const auto* strip : {&right, &left}) {
      const double v = strip == &right ? -0.5 * closure_speed : 0.5 * closure_speed;
      for (const std::uint32_t i : *strip) {
        solver.set_point_drive(i, 0, Drive::velocity, v);
        if (hold && spec.platen_friction) {
          solver.set_point_drive(i, 1, Drive::fixed);
          solver.set_point_drive(i, 2, Drive::fixed);
        }
      }
    }
  };
  drive_strips(speed, true);
  double closure = 0.0;  // closure of the strips so far (m): the integral of their speed

  r.series.assign(c_count, {});
  monitor::CrackCatalogue catalogue;
  SnapshotLadder ladder({1.0});
  std::vector<double> row(c_count, 0.0);
  const double strength_factor = 2.0 / (std::numbers::pi * r.diameter * r.thickness);
  // The whole state after a record, for a checkpoint, and back.
  auto save = [&] {
    StateBag b;
    model::save_state(m, b);
    solver.save_state(b);
    catalogue.save_state(b, "protocol.catalogue");
    rate.save_state(b, "protocol.rate");
    ladder.save_state(b, "protocol.ladder");
    save_series(b, r.series);
    b.put("protocol.values", std::vector<double>{closure, speed, r.peak_load, r.closure_at_peak});
    observer.checkpoint(b);
  };
  if (resume) {
    model::load_state(m, *resume);
    solver.load_state(*resume);
    catalogue.load_state(*resume, "protocol.catalogue");
    rate.load_state(*resume, "protocol.rate");
    ladder.load_state(*resume, "protocol.ladder");
    load_series(*resume, r.series);
    std::vector<double> v;
    resume->get("protocol.values", v, 4);
    closure = v[0];
    speed = v[1];
    r.peak_load = v[2];
    r.closure_at_peak = v[3];
    replay(observer, r.series, catalogue);  // into the fresh run folder
  }
  for (;;) {
    const long n = std::min<long>(spec.record_interval, spec.max_cycles - solver.cycles());
    const double time_before = solver.time();
    const double closure_before = closure;
    const double added = run_record(solver, rate, n, spec.record_interval, r.diameter, speed,
                                    [&](double v) { drive_strips(v, false); });
    // A fixed rate's closure is its speed times the time, as one product.
    closure = spec.adaptive.on ? closure + added : speed * solver.time();
    const double record_rate =
        (closure - closure_before) / (solver.time() - time_before) / r.diameter;
    const std::size_t before = catalogue.size();
    catalogue.update(m, closure / r.diameter);
    // The right strip pushes in -x (its reaction is negative), the left in +x.
    const double load = 0.5 * (solver.reaction(left).x() - solver.reaction(right).x());
    row[c_cycle] = static_cast<double>(solver.cycles());
    row[c_time] = solver.time();
    row[c_closure] = closure;
    row[c_load] = load;
    row[c_stress] = strength_factor * load;
    row[c_tensile] = static_cast<double>(catalogue.tensile());
    row[c_shear] = static_cast<double>(catalogue.shear());
    row[c_ratio] = solver.max_ratio();
    rate.update(catalogue.size() - before, n);
    row[c_sampled_ratio] = rate.mean_ratio();
    row[c_rate] = record_rate;
    for (std::size_t k = 0; k < c_count; ++k) r.series[k].push_back(row[k]);
    if (catalogue.size() > before) observer.cracks(std::span(catalogue.cracks()).subspan(before));
    observer.record(row);
    if (load > r.peak_load) {
      r.peak_load = load;
      r.closure_at_peak = closure;
      ladder.offer(m, solver.cycles(), solver.time(), row[c_stress], catalogue.size());
    }
    if (r.peak_load > 0 && load < spec.stop_fraction * r.peak_load) {
      r.stop_reason = "post-peak";
      break;
    }
    if (closure >= spec.strain_limit * r.diameter) {
      r.stop_reason = "strain limit";
      break;
    }
    if (solver.cycles() >= spec.max_cycles) {
      r.stop_reason = "cycle limit";
      break;
    }
    if (observer.checkpoint_due()) save();
  }
  r.tensile_strength = strength_factor * r.peak_load;
  r.cycles = solver.cycles();
  r.time = solver.time();
  r.cracks_tensile = catalogue.tensile();
  r.cracks_shear = catalogue.shear();
  if (const Snapshot* s = ladder.nearest(1.0)) {
    Snapshot copy = *s;
    copy.name = "peak";
    copy.label = "peak load";
    observer.snapshot(copy, catalogue.cracks());
  }
  Snapshot end = Snapshot::take(m, solver.cycles(), solver.time(), row[c_stress], catalogue.size());
  end.name = "end";
  end.label = "end of the test (" + r.stop_reason + ")";
  observer.snapshot(end, catalogue.cracks());
  return r;
}

}  // namespace gbm::protocols
