/// @file ucs.cpp
/// Uniaxial compression between platens.

#include "engine/protocols/ucs.hpp"
#include "engine/core/state.hpp"
#include "engine/protocols/runner.hpp"

#include <algorithm>
#include <array>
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
  c_lateral_stress,  // triaxial only, as the next
  c_deviatoric,
  c_count
};

/// The columns a test records: the uniaxial test's, or all.
std::size_t column_count(const UcsSpec& s) {
  return s.confining.on() ? c_count : c_lateral_stress;
}

void validate(const UcsSpec& s) {
  std::vector<Diagnostic> d;
  check_loading(d, s);
  for (const double f : s.snapshot_fractions) check(d, bounds::snapshot_fraction, f);
  check(d, bounds::relax_ratio, s.relax_ratio);
  check(d, bounds::lateral_rate, s.lateral_rate);
  check(d, bounds::lateral_response, s.lateral_response);
  check(d, bounds::lateral_limit, s.lateral_limit);
  check(d, bounds::lateral_from, s.lateral_from);
  check(d, bounds::relax_cycles, static_cast<double>(s.relax_cycles));
  check_confinement(d, s.confining);
  if (!d.empty()) throw InputError(std::move(d));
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

std::vector<std::pair<std::string, std::string>> ucs_columns(bool confined) {
  std::vector<std::pair<std::string, std::string>> c{{"cycle", ""},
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
  if (confined) c.insert(c.end(), {{"lateral_stress", "Pa"}, {"deviatoric_stress", "Pa"}});
  return c;
}

namespace {

/// The test's state: the result's counters so far and the drive's, written to a checkpoint by
/// name.
struct UcsState {
  UcsResult r;                ///< its scalars so far (the series live in the runner)
  double closure = 0.0;       ///< closure of the platens so far (m): the integral of their speed
  double platen_speed = 0.0;  ///< the closure speed in force (m per unit time)
  double peak = 0.0;          ///< the largest region stress so far (Pa)
  double relaxed_time = 0.0;  ///< time spent with the platens stopped (PostPeak::relax)
  double servo_target = 0.0;  ///< the lateral expansion the servo aims at (positive)
  bool peak_passed = false;
  bool servo = false;            ///< the lateral servo drives (PostPeak::lateral)
  HydrostaticState hydrostatic;  ///< a triaxial test's hydrostatic state

  template <class Self, class V>
  static void fields(Self& s, V&& v) {
    v("closure", s.closure);
    v("platen_speed", s.platen_speed);
    v("peak", s.peak);
    v("relaxed_time", s.relaxed_time);
    v("servo_target", s.servo_target);
    v("peak_passed", s.peak_passed);
    v("servo", s.servo);
    v("cracks_tensile_pre_peak", s.r.cracks_tensile_pre_peak);
    v("cracks_shear_pre_peak", s.r.cracks_shear_pre_peak);
    v("servo_cycle", s.r.servo_cycle);
    v("servo_handbacks", s.r.servo_handbacks);
    v("relaxation_cycles", s.r.relaxation_cycles);
    HydrostaticState::fields(s.hydrostatic, v);
  }
};

/// The platens: each moves at half the closure speed; with friction their x and y are held.
std::vector<solver::BoundaryCondition> platen_conditions(const UcsSpec& spec, double speed) {
  using geometry::Boundary;
  using solver::Drive;
  const double v = 0.5 * speed;
  std::vector<solver::BoundaryCondition> c{{Boundary::top, 2, Drive::velocity, -v},
                                           {Boundary::bottom, 2, Drive::velocity, v}};
  if (spec.platen_friction) {
    for (const Boundary b : {Boundary::top, Boundary::bottom}) {
      c.push_back({b, 0, Drive::fixed, 0.0});
      c.push_back({b, 1, Drive::fixed, 0.0});
    }
  }
  return c;
}

/// One UCS test: its drive, its records and its stop rules, over the runner.
class UcsTest {
 public:
  UcsTest(model::Model& m, const geometry::Mesh* mesh, const solver::Settings& settings,
          const UcsSpec& spec, Observer& observer)
      : m_(m),
        spec_(spec),
        gauges_(monitor::place_gauges(m, spec.gauges)),
        rate_(spec.adaptive, spec.strain_rate, m.contacts.size()),
        // With an adaptive rate the closure rate is set at every record from the controller's.
        closure_per_time_(spec.displacement_per_cycle > 0
                              ? spec.displacement_per_cycle  // dt = 1 in quasi-static mode
                              : rate_.rate() * gauges_.height),
        solver_(m, settings, platen_conditions(spec, closure_per_time_), mesh),
        run_(m, solver_, observer, column_count(spec)),
        mesh_(mesh),
        ladder_(spec.snapshot_fractions),
        switch_(spec.lateral_from),
        sites_(monitor::crack_sites(m)),
        band_width_(2.0 * monitor::equivalent_grain_diameter(m)) {
    // In dynamic mode the rate is per second; a displacement per cycle becomes a velocity.
    s_.platen_speed = closure_per_time_;
    if (spec.displacement_per_cycle > 0 && settings.mode == solver::Mode::dynamic)
      s_.platen_speed = spec.displacement_per_cycle / solver_.time_step();
    drive(s_.platen_speed);
    fastest_ = spec.adaptive.on ? spec.adaptive.max_strain_rate : s_.platen_speed / gauges_.height;
    run_.add_part(part_of(rate_, "protocol.rate"));
    run_.add_part(part_of(ladder_, "protocol.ladder"));
    run_.add_part(part_of(switch_));
  }

  UcsResult run(const StateBag* resume) {
    if (resume) {
      run_.resume(*resume, s_);
    } else if (spec_.confining.on()) {
      // The hydrostatic load-up with the platens at rest, then the axial loading from there.
      const double before = solver_.time();
      s_.hydrostatic = load_hydrostatic(m_, *mesh_, solver_, gauges_, spec_.confining);
      s_.relaxed_time += solver_.time() - before;
      drive(s_.platen_speed);
    }
    const std::string stop = run_.run([this] { return step(); }, s_);
    return finish(stop);
  }

 private:
  void drive(double speed) {
    solver_.set_velocity(geometry::Boundary::top, 2, -0.5 * speed);
    solver_.set_velocity(geometry::Boundary::bottom, 2, 0.5 * speed);
  }

  /// One record of cycles at the platens' rate, or under the lateral servo.
  double cycle(long n) {
    if (s_.servo) {
      // The platens move at (target - expansion) / response, clamped to [-100, 1] x fastest,
      // and the target grows at lateral_rate.
      const double response = spec_.lateral_response * solver_.time_step();
      const long sample = std::min(spec_.adaptive.sample_interval, spec_.record_interval);
      return cycle_record(
          solver_, rate_, n, sample, s_.platen_speed,
          [&](long, long) {
            const double expansion = -monitor::lateral_strain(m_, gauges_);
            const double strain_rate =
                std::clamp((s_.servo_target - expansion) / response, -100.0 * fastest_, fastest_);
            s_.platen_speed = strain_rate * gauges_.height;
            drive(s_.platen_speed);
          },
          [&](double dt) { s_.servo_target += spec_.lateral_rate * dt; });
    }
    return cycle_record(solver_, rate_, n, rate_.sample_cycles(spec_.record_interval),
                        s_.platen_speed, [&](long done, long k) {
                          // The platens move to the new rate in equal steps over the record.
                          if (!rate_.adaptive()) return;
                          s_.platen_speed = rate_.rate_within(done + k, n) * gauges_.height;
                          drive(s_.platen_speed);
                        });
  }

  /// One record and the stop rules. @return the stop reason, empty to go on
  std::string step() {
    const long n = std::min<long>(spec_.record_interval, spec_.max_cycles - solver_.cycles());
    // A post-peak relaxation may have run to the cap: no cycle is left for another record (whose
    // rate would be 0 / 0).
    if (n <= 0) return "cycle limit";
    const double time_before = solver_.time();
    const double closure_before = s_.closure;
    const double added = cycle(n);
    // A fixed rate's closure is its speed times the time, as one product.
    s_.closure = spec_.adaptive.on || s_.servo
                     ? s_.closure + added
                     : s_.platen_speed * (solver_.time() - s_.relaxed_time);
    const monitor::GaugeReading g = monitor::read_gauges(m_, gauges_);
    // The stress the rules read: the deviatoric one (the axial stress itself without a pressure).
    const double q = g.axial_stress - spec_.confining.pressure;
    const std::size_t fresh = run_.catalogue_cracks(g.axial_strain);
    const auto& catalogue = run_.catalogue();
    const double top = solver_.boundary_force(geometry::Boundary::top).z();
    const double bottom = solver_.boundary_force(geometry::Boundary::bottom).z();
    std::array<double, c_count> row{};
    row[c_cycle] = static_cast<double>(solver_.cycles());
    row[c_time] = solver_.time();
    row[c_closure] = s_.closure;
    row[c_platen_strain] = s_.closure / gauges_.height;
    row[c_axial] = g.axial_strain;
    row[c_lateral] = g.lateral_strain;
    row[c_volumetric] = g.volumetric_strain;
    row[c_stress] = g.axial_stress;
    row[c_platen_stress] = 0.5 * (bottom - top) / gauges_.cross_section;
    row[c_tensile] = static_cast<double>(catalogue.tensile());
    row[c_shear] = static_cast<double>(catalogue.shear());
    row[c_ratio] = solver_.max_ratio();
    rate_.update(fresh, n);
    row[c_sampled_ratio] = rate_.mean_ratio();
    row[c_rate] = (s_.closure - closure_before) / (solver_.time() - time_before) / gauges_.height;
    row[c_lateral_stress] = g.lateral_stress;
    row[c_deviatoric] = q;
    run_.record(std::span<const double>(row.data(), column_count(spec_)));
    if (q > s_.peak) {
      s_.peak = q;
      s_.r.cracks_tensile_pre_peak = catalogue.tensile();
      s_.r.cracks_shear_pre_peak = catalogue.shear();
    }
    if (!s_.peak_passed) ladder_.offer(m_, solver_.cycles(), solver_.time(), q, catalogue.size());
    // Under a confining pressure the deviatoric stress starts at the hydrostatic state's noise
    // (a few tenths of a MPa at 40 MPa): a peak counts once the axial loading has cracked
    // something. Without a pressure the rule is the UCS's, as it was.
    const bool loaded =
        !spec_.confining.on() || static_cast<long>(catalogue.size()) > s_.hydrostatic.cracks;
    if (loaded && s_.peak > 0 && q < spec_.stop_fraction * s_.peak) {
      s_.peak_passed = true;
      return "post-peak";
    }
    if (row[c_platen_strain] >= spec_.strain_limit) return "strain limit";
    if (s_.servo && -row[c_lateral] >= spec_.lateral_limit) return "lateral limit";
    if (solver_.cycles() >= spec_.max_cycles) return "cycle limit";
    after_record(q, loaded);
    return "";
  }

  /// Past a record that did not stop the test: the lateral servo's switch, or a relaxation.
  void after_record(double q, bool loaded) {
    if (spec_.post_peak == PostPeak::lateral) {
      const bool was = s_.servo;
      // Cracked: by the axial loading (the hydrostatic load-up's cracks do not count).
      const bool cracked = static_cast<long>(run_.catalogue().size()) > s_.hydrostatic.cracks;
      s_.servo = switch_.update(run_.column(c_axial), run_.column(c_lateral), q, s_.peak, cracked);
      if (s_.servo && !was) {
        s_.servo_target = -run_.column(c_lateral).back();
        s_.r.servo_cycle = solver_.cycles();
      } else if (!s_.servo && was) {
        s_.r.servo_cycle = -1;  // handed back: the dip was not the peak
      }
      s_.r.servo_handbacks = switch_.handbacks();
    }
    if (spec_.post_peak == PostPeak::relax && loaded && q < 0.99 * s_.peak &&
        solver_.max_ratio() > spec_.relax_ratio) {
      // Past the peak and out of balance: hold the platens while the model settles.
      const double before_relax = solver_.time();
      drive(0.0);
      const long cap = std::min(spec_.relax_cycles, spec_.max_cycles - solver_.cycles());
      s_.r.relaxation_cycles += solver_.solve(spec_.relax_ratio, cap).cycles;
      drive(s_.platen_speed);
      s_.relaxed_time += solver_.time() - before_relax;
    }
  }

  UcsResult finish(const std::string& stop) {
    UcsResult& r = s_.r;
    r.stop_reason = stop;
    r.series = run_.series();
    const auto& catalogue = run_.catalogue();
    r.cycles = solver_.cycles();
    r.time = solver_.time();
    r.cracks_tensile = catalogue.tensile();
    r.cracks_shear = catalogue.shear();
    if (spec_.confining.on()) {
      // The deviatoric loading's: the stress above p, the strains since the hydrostatic state.
      const HydrostaticState& h = s_.hydrostatic;
      std::vector<double> axial = r.series[c_axial], lateral = r.series[c_lateral],
                          volumetric = r.series[c_volumetric];
      for (double& e : axial) e -= h.axial_strain;
      for (double& e : lateral) e -= h.lateral_strain;
      for (double& e : volumetric) e -= h.volumetric_strain;
      r.properties = monitor::compression_properties(r.series[c_deviatoric], axial, lateral);
      r.dilatancy =
          monitor::dilatancy_onset(r.series[c_deviatoric], volumetric, r.properties.peak_index);
      r.confining_pressure = spec_.confining.pressure;
      r.hydrostatic = h;
    } else {
      r.properties = monitor::compression_properties(r.series[c_stress], r.series[c_axial],
                                                     r.series[c_lateral]);
      r.dilatancy = monitor::dilatancy_onset(r.series[c_stress], r.series[c_volumetric],
                                             r.properties.peak_index);
    }
    const double last = r.series[c_stress].back() - spec_.confining.pressure;
    r.residual_fraction = r.properties.peak > 0 ? last / r.properties.peak : 0.0;
    r.peak_axial_stress = *std::max_element(r.series[c_stress].begin(), r.series[c_stress].end());
    // The platens' (in a triaxial test their stress above p; their strain is the axial loading's).
    std::vector<double> platen = r.series[c_platen_stress];
    if (spec_.confining.on())
      for (double& v : platen) v -= spec_.confining.pressure;
    r.platen =
        monitor::compression_properties(platen, r.series[c_platen_strain], r.series[c_lateral]);
    // The catalogue is in order of failure: the first cracks_*_pre_peak entries came before the
    // peak record.
    const std::size_t pre = r.cracks_tensile_pre_peak + r.cracks_shear_pre_peak;
    std::vector<monitor::Point> before, after;
    for (std::size_t i = 0; i < catalogue.size(); ++i)
      (i < pre ? before : after).push_back(catalogue.cracks()[i].position);
    r.localisation = monitor::localisation(after, sites_, band_width_);
    r.localisation_pre_peak = monitor::localisation(before, sites_, band_width_);
    for (const double f : spec_.snapshot_fractions) {
      if (const Snapshot* s = ladder_.nearest(f)) {
        Snapshot copy = *s;
        copy.name = fraction_name(f);
        copy.label = fraction_label(f) + (f < 1 ? ", pre-peak" : "");
        run_.snapshot(std::move(copy), false);
      }
    }
    Snapshot end = run_.take(r.series[c_stress].back());
    end.name = "end";
    end.label = "end of the test (" + r.stop_reason + ")";
    run_.snapshot(std::move(end), false);
    return std::move(r);
  }

  model::Model& m_;
  const UcsSpec& spec_;
  const monitor::Gauges gauges_;
  RateController rate_;
  const double closure_per_time_;
  solver::Solver solver_;
  Runner run_;
  const geometry::Mesh* mesh_;  ///< the zoned mesh (the membrane's triangles)
  SnapshotLadder ladder_;
  LateralSwitch switch_;
  // Where cracks can form, and the band width of the localisation measure, on the intact model.
  const std::vector<monitor::Point> sites_;
  const double band_width_;
  double fastest_ = 0.0;  ///< the servo's fastest platen strain rate
  UcsState s_;
};

}  // namespace

UcsResult run_ucs(model::Model& m, const geometry::Mesh* mesh, const solver::Settings& settings,
                  const UcsSpec& spec, Observer& observer, const StateBag* resume) {
  validate(spec);
  if (spec.confining.on() && mesh == nullptr) {
    throw InputError(Diagnostic{"", 0, 0, "protocol.confining_pressure",
                                std::to_string(spec.confining.pressure), "pressure (Pa)",
                                "0 without the zoned mesh",
                                "a confining pressure needs the specimen's zoned mesh"});
  }
  check_quasi_static_rate(spec.adaptive, spec.strain_rate, spec.displacement_per_cycle,
                          settings.mode == solver::Mode::quasi_static);
  return UcsTest(m, mesh, settings, spec, observer).run(resume);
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
