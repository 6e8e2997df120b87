/// @file ucs.cpp
/// Uniaxial compression between platens.

#include "engine/protocols/ucs.hpp"
#include "engine/core/state.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <span>

#include <fmt/format.h>

#include "engine/core/diagnostics.hpp"
#include "engine/solver/solver.hpp"

namespace gbm::protocols {

namespace {

enum Column : std::size_t {
  c_cycle,
  c_time,
  c_closure,
  c_platen_strain,
  c_axial,
  c_lateral,
  c_volumetric,
  c_stress,
  c_platen_stress,
  c_tensile,
  c_shear,
  c_ratio,
  c_sampled_ratio,
  c_rate,
  c_count
};

void validate(const UcsSpec& s) {
  std::vector<Diagnostic> d;
  check_loading(d, s.strain_rate, s.displacement_per_cycle, s.stop_fraction, s.strain_limit,
                s.record_interval, s.max_cycles);
  check_adaptive(d, s.adaptive, s.displacement_per_cycle, s.record_interval);
  for (const double f : s.snapshot_fractions) {
    check_value(d, f > 0 && f <= 1, "protocol.snapshots", f, "dimensionless", "> 0 and <= 1",
                "snapshots are taken at fractions of the peak");
  }
  check_value(d, s.relax_ratio > 0 && s.relax_ratio < 1, "protocol.relax_ratio", s.relax_ratio,
              "dimensionless", "> 0 and < 1", "the ratio to relax to past the peak");
  check_value(d, s.lateral_rate > 0 && s.lateral_rate < 1e-2, "protocol.lateral_rate",
              s.lateral_rate, "rate (1/s; per cycle in quasi-static mode)", "> 0 and < 0.01",
              "the rate at which the lateral servo lets the specimen expand");
  check_value(d, s.lateral_response >= 1 && s.lateral_response <= 1e6, "protocol.lateral_response",
              s.lateral_response, "cycles", ">= 1 and <= 1e6", "the lateral servo's time constant");
  check_value(d, s.lateral_limit > 0 && s.lateral_limit < 1, "protocol.lateral_limit",
              s.lateral_limit, "dimensionless", "> 0 and < 1",
              "the lateral expansion at which a servo-controlled test stops");
  check_value(d, s.lateral_from >= 0 && std::isfinite(s.lateral_from), "protocol.lateral_from",
              s.lateral_from, "pressure (Pa)", ">= 0",
              "the axial stress at which the lateral servo takes over (0: automatic)");
  check_value(d, s.relax_cycles >= 1, "protocol.relax_cycles", static_cast<double>(s.relax_cycles),
              "cycles", ">= 1", "the cycles one relaxation may take");
  if (!d.empty()) throw InputError(std::move(d));
}

/// One record under the lateral servo (UcsSpec::lateral_rate): in chunks of `sample` cycles the
/// platens move at (target - expansion) / response, clamped to [-100, 1] x `fastest`, and the
/// target grows at `lateral_rate`. `speed` is the closure speed in force (m per unit time).
/// @return the closure over the record (m)
double run_servo_record(solver::Solver& solver, const model::Model& m,
                        const monitor::Gauges& gauges, RateController& rate, const UcsSpec& spec,
                        long n, long sample, double fastest, double& target, double& speed,
                        const std::function<void(double)>& drive) {
  const double response = spec.lateral_response * solver.time_step();
  double closure = 0.0;
  for (long done = 0; done < n;) {
    const long k = std::min(sample, n - done);
    const double expansion = -monitor::lateral_strain(m, gauges);
    const double strain_rate =
        std::clamp((target - expansion) / response, -100.0 * fastest, fastest);
    speed = strain_rate * gauges.height;
    drive(speed);
    const double t0 = solver.time();
    solver.cycle(k);
    const double dt = solver.time() - t0;
    closure += speed * dt;
    target += spec.lateral_rate * dt;
    rate.sample(solver.max_ratio());
    done += k;
  }
  return closure;
}

}  // namespace

ServoTrigger lateral_trigger(std::span<const double> axial_strain,
                             std::span<const double> lateral_strain, double stress, double peak,
                             bool cracked) {
  if (!cracked) return ServoTrigger::none;
  constexpr std::size_t records = 5;  // the span of the dilatancy test
  const std::size_t k = std::min(axial_strain.size(), lateral_strain.size());
  if (k > records) {
    const double axial = axial_strain[k - 1] - axial_strain[k - 1 - records];
    const double expansion = -(lateral_strain[k - 1] - lateral_strain[k - 1 - records]);
    if (axial > 0 && expansion > 0.5 * axial) return ServoTrigger::dilatancy;
  }
  return stress < 0.99 * peak ? ServoTrigger::dip : ServoTrigger::none;
}

bool LateralSwitch::update(std::span<const double> axial_strain,
                           std::span<const double> lateral_strain, double stress, double peak,
                           bool cracked) {
  if (on_ && trigger_ == ServoTrigger::dip && stress > peak_at_switch_) {
    on_ = false;
    trigger_ = ServoTrigger::none;
    ++handbacks_;
  }
  if (!on_) {
    if (from_ > 0) {
      if (stress >= from_) trigger_ = ServoTrigger::stress;
    } else {
      trigger_ = lateral_trigger(axial_strain, lateral_strain, stress, peak, cracked);
    }
    if (trigger_ != ServoTrigger::none) {
      on_ = true;
      peak_at_switch_ = peak;
    }
  }
  return on_;
}

std::vector<std::pair<std::string, std::string>> ucs_columns() {
  return {{"cycle", ""},
          {"time", "s"},
          {"platen_displacement", "m"},
          {"platen_strain", ""},
          {"axial_strain", ""},
          {"lateral_strain", ""},
          {"volumetric_strain", ""},
          {"axial_stress", "Pa"},
          {"platen_stress", "Pa"},
          {"cracks_tensile", ""},
          {"cracks_shear", ""},
          {"max_ratio", ""},
          {"mean_sampled_ratio", ""},
          {"strain_rate", "1/s"}};
}

UcsResult run_ucs(model::Model& m, const geometry::Mesh* mesh, const solver::Settings& settings,
                  const UcsSpec& spec, Observer& observer, const StateBag* resume) {
  validate(spec);
  check_quasi_static_rate(spec.adaptive, spec.strain_rate, spec.displacement_per_cycle,
                          settings.mode == solver::Mode::quasi_static);
  using geometry::Boundary;
  using solver::Drive;
  const monitor::Gauges gauges = monitor::place_gauges(m, spec.gauges);
  // The platens close at `closure_per_time`, each moving at half of it. With an adaptive rate
  // the closure rate is set at every record from the controller's strain rate.
  RateController rate(spec.adaptive, spec.strain_rate, m.contacts.size());
  const double closure_per_time = spec.displacement_per_cycle > 0
                                      ? spec.displacement_per_cycle  // dt = 1 in quasi-static mode
                                      : rate.rate() * gauges.height;
  const double v = 0.5 * closure_per_time;
  std::vector<solver::BoundaryCondition> conditions{{Boundary::top, 2, Drive::velocity, -v},
                                                    {Boundary::bottom, 2, Drive::velocity, v}};
  if (spec.platen_friction) {
    for (const Boundary b : {Boundary::top, Boundary::bottom}) {
      conditions.push_back({b, 0, Drive::fixed, 0.0});
      conditions.push_back({b, 1, Drive::fixed, 0.0});
    }
  }
  solver::Solver solver(m, settings, conditions, mesh);
  // In dynamic mode the rate is per second; a displacement per cycle becomes a velocity.
  double platen_speed = closure_per_time;
  if (spec.displacement_per_cycle > 0 && settings.mode == solver::Mode::dynamic)
    platen_speed = spec.displacement_per_cycle / solver.time_step();
  auto drive_platens = [&](double speed) {
    solver.set_velocity(Boundary::top, 2, -0.5 * speed);
    solver.set_velocity(Boundary::bottom, 2, 0.5 * speed);
  };
  drive_platens(platen_speed);
  double closure = 0.0;  // closure of the platens so far (m): the integral of their speed

  UcsResult r;
  r.series.assign(c_count, {});
  // Where cracks can form, and the band width of the localisation measure, on the intact model.
  const std::vector<monitor::Point> sites = monitor::crack_sites(m);
  const double band_width = 2.0 * monitor::equivalent_grain_diameter(m);
  monitor::CrackCatalogue catalogue;
  SnapshotLadder ladder(spec.snapshot_fractions);
  std::vector<double> row(c_count, 0.0);
  double peak = 0;
  bool peak_passed = false;
  double relaxed_time = 0.0;  // time spent with the platens stopped (PostPeak::relax)
  // The lateral servo (PostPeak::lateral): on once the specimen dilates or passes its peak.
  bool servo = false;
  double servo_target = 0.0;  // the lateral expansion it aims at (positive)
  LateralSwitch lateral_switch(spec.lateral_from);
  const long servo_sample = std::min(spec.adaptive.sample_interval, spec.record_interval);
  const double fastest =
      spec.adaptive.on ? spec.adaptive.max_strain_rate : platen_speed / gauges.height;
  // The whole state after a record, for a checkpoint, and back.
  auto save = [&] {
    StateBag b;
    model::save_state(m, b);
    solver.save_state(b);
    catalogue.save_state(b, "protocol.catalogue");
    rate.save_state(b, "protocol.rate");
    ladder.save_state(b, "protocol.ladder");
    lateral_switch.save_state(b);
    save_series(b, r.series);
    b.put("protocol.values",
          std::vector<double>{closure, platen_speed, peak, relaxed_time, servo_target});
    b.put("protocol.counts",
          std::vector<std::int64_t>{peak_passed ? 1 : 0, servo ? 1 : 0,
                                    static_cast<std::int64_t>(r.cracks_tensile_pre_peak),
                                    static_cast<std::int64_t>(r.cracks_shear_pre_peak),
                                    r.servo_cycle, r.servo_handbacks, r.relaxation_cycles});
    observer.checkpoint(b);
  };
  if (resume) {
    model::load_state(m, *resume);
    solver.load_state(*resume);
    catalogue.load_state(*resume, "protocol.catalogue");
    rate.load_state(*resume, "protocol.rate");
    ladder.load_state(*resume, "protocol.ladder");
    lateral_switch.load_state(*resume);
    load_series(*resume, r.series);
    std::vector<double> v;
    resume->get("protocol.values", v, 5);
    closure = v[0];
    platen_speed = v[1];
    peak = v[2];
    relaxed_time = v[3];
    servo_target = v[4];
    std::vector<std::int64_t> n;
    resume->get("protocol.counts", n, 7);
    peak_passed = n[0] != 0;
    servo = n[1] != 0;
    r.cracks_tensile_pre_peak = static_cast<std::size_t>(n[2]);
    r.cracks_shear_pre_peak = static_cast<std::size_t>(n[3]);
    r.servo_cycle = n[4];
    r.servo_handbacks = n[5];
    r.relaxation_cycles = n[6];
    replay(observer, r.series, catalogue);  // into the fresh run folder
  }
  for (;;) {
    const long n = std::min<long>(spec.record_interval, spec.max_cycles - solver.cycles());
    // A post-peak relaxation may have run to the cap: no cycle is left for another record (whose
    // rate would be 0 / 0).
    if (n <= 0) {
      r.stop_reason = "cycle limit";
      break;
    }
    const double time_before = solver.time();
    const double closure_before = closure;
    const double added = servo
                             ? run_servo_record(solver, m, gauges, rate, spec, n, servo_sample,
                                                fastest, servo_target, platen_speed, drive_platens)
                             : run_record(solver, rate, n, spec.record_interval, gauges.height,
                                          platen_speed, drive_platens);
    // A fixed rate's closure is its speed times the time, as one product.
    closure =
        spec.adaptive.on || servo ? closure + added : platen_speed * (solver.time() - relaxed_time);
    const double record_rate =
        (closure - closure_before) / (solver.time() - time_before) / gauges.height;
    const monitor::GaugeReading g = monitor::read_gauges(m, gauges);
    const std::size_t before = catalogue.size();
    catalogue.update(m, g.axial_strain);
    const double top = solver.boundary_force(Boundary::top).z();
    const double bottom = solver.boundary_force(Boundary::bottom).z();
    row[c_cycle] = static_cast<double>(solver.cycles());
    row[c_time] = solver.time();
    row[c_closure] = closure;
    row[c_platen_strain] = closure / gauges.height;
    row[c_axial] = g.axial_strain;
    row[c_lateral] = g.lateral_strain;
    row[c_volumetric] = g.volumetric_strain;
    row[c_stress] = g.axial_stress;
    row[c_platen_stress] = 0.5 * (bottom - top) / gauges.cross_section;
    row[c_tensile] = static_cast<double>(catalogue.tensile());
    row[c_shear] = static_cast<double>(catalogue.shear());
    row[c_ratio] = solver.max_ratio();
    rate.update(catalogue.size() - before, n);
    row[c_sampled_ratio] = rate.mean_ratio();
    row[c_rate] = record_rate;
    for (std::size_t k = 0; k < c_count; ++k) r.series[k].push_back(row[k]);
    if (catalogue.size() > before) {
      observer.cracks(std::span(catalogue.cracks()).subspan(before));
    }
    observer.record(row);
    if (g.axial_stress > peak) {
      peak = g.axial_stress;
      r.cracks_tensile_pre_peak = catalogue.tensile();
      r.cracks_shear_pre_peak = catalogue.shear();
    }
    if (!peak_passed)
      ladder.offer(m, solver.cycles(), solver.time(), g.axial_stress, catalogue.size());
    if (peak > 0 && g.axial_stress < spec.stop_fraction * peak) {
      peak_passed = true;
      r.stop_reason = "post-peak";
      break;
    }
    if (row[c_platen_strain] >= spec.strain_limit) {
      r.stop_reason = "strain limit";
      break;
    }
    if (servo && -row[c_lateral] >= spec.lateral_limit) {
      r.stop_reason = "lateral limit";
      break;
    }
    if (solver.cycles() >= spec.max_cycles) {
      r.stop_reason = "cycle limit";
      break;
    }
    if (spec.post_peak == PostPeak::lateral) {
      const bool was = servo;
      servo = lateral_switch.update(r.series[c_axial], r.series[c_lateral], g.axial_stress, peak,
                                    catalogue.size() > 0);
      if (servo && !was) {
        servo_target = -g.lateral_strain;
        r.servo_cycle = solver.cycles();
      } else if (!servo && was) {
        r.servo_cycle = -1;  // handed back: the dip was not the peak
      }
      r.servo_handbacks = lateral_switch.handbacks();
    }
    if (spec.post_peak == PostPeak::relax && g.axial_stress < 0.99 * peak &&
        solver.max_ratio() > spec.relax_ratio) {
      // Past the peak and out of balance: hold the platens while the model settles.
      const double before_relax = solver.time();
      drive_platens(0.0);
      const long cap = std::min(spec.relax_cycles, spec.max_cycles - solver.cycles());
      r.relaxation_cycles += solver.solve(spec.relax_ratio, cap).cycles;
      drive_platens(platen_speed);
      relaxed_time += solver.time() - before_relax;
    }
    if (observer.checkpoint_due()) save();
  }
  r.cycles = solver.cycles();
  r.time = solver.time();
  r.cracks_tensile = catalogue.tensile();
  r.cracks_shear = catalogue.shear();
  r.properties =
      monitor::compression_properties(r.series[c_stress], r.series[c_axial], r.series[c_lateral]);
  r.platen = monitor::compression_properties(r.series[c_platen_stress], r.series[c_platen_strain],
                                             r.series[c_lateral]);
  {
    // The catalogue is in order of failure: the first cracks_*_pre_peak entries came before the
    // peak record.
    const std::size_t pre = r.cracks_tensile_pre_peak + r.cracks_shear_pre_peak;
    std::vector<monitor::Point> before, after;
    for (std::size_t i = 0; i < catalogue.size(); ++i)
      (i < pre ? before : after).push_back(catalogue.cracks()[i].position);
    r.localisation = monitor::localisation(after, sites, band_width);
    r.localisation_pre_peak = monitor::localisation(before, sites, band_width);
  }
  for (const double f : spec.snapshot_fractions) {
    if (const Snapshot* s = ladder.nearest(f)) {
      Snapshot copy = *s;
      copy.name = fraction_name(f);
      copy.label = fraction_label(f) + (f < 1 ? ", pre-peak" : "");
      observer.snapshot(copy, catalogue.cracks());
    }
  }
  Snapshot end = Snapshot::take(m, solver.cycles(), solver.time(), r.series[c_stress].back(),
                                catalogue.size());
  end.name = "end";
  end.label = "end of the test (" + r.stop_reason + ")";
  observer.snapshot(end, catalogue.cracks());
  return r;
}

void LateralSwitch::save_state(StateBag& b) const {
  b.put("protocol.lateral_switch",
        std::vector<double>{on_ ? 1.0 : 0.0, static_cast<double>(trigger_), peak_at_switch_,
                            static_cast<double>(handbacks_)});
}

void LateralSwitch::load_state(const StateBag& b) {
  std::vector<double> v;
  b.get("protocol.lateral_switch", v, 4);
  on_ = v[0] != 0;
  trigger_ = static_cast<ServoTrigger>(static_cast<int>(v[1]));
  peak_at_switch_ = v[2];
  handbacks_ = static_cast<long>(v[3]);
}

}  // namespace gbm::protocols
