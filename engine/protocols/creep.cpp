/// @file creep.cpp
/// Uniaxial creep: servo load-up to a target stress, then the hold under stress corrosion.

#include "engine/protocols/creep.hpp"
#include "engine/core/state.hpp"
#include "engine/protocols/runner.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <optional>

#include "engine/core/diagnostics.hpp"
#include "engine/monitor/localisation.hpp"
#include "engine/solver/solver.hpp"

namespace gbm::protocols {

namespace {

enum Column : std::size_t {
  c_phase,
  c_step,
  c_cycle,
  c_time,
  c_real_time,
  c_dt,
  c_axial,
  c_lateral,
  c_volumetric,
  c_stress,
  c_platen_stress,
  c_platen_strain,
  c_broken,
  c_tensile,
  c_shear,
  c_axial_rate,
  c_lateral_rate,
  c_ratio,
  c_step_cycles,
  c_forced,
  c_step_work,
  c_active_fraction,
  c_count
};

/// The corrosion spec with the peak strength its thresholds may take their fraction of.
solver::CorrosionSpec corrosion_spec(const CreepSpec& s) {
  solver::CorrosionSpec k = s.corrosion;
  if (k.threshold_of == solver::ThresholdOf::peak && !(k.peak_strength > 0))
    k.peak_strength = s.ucs;
  return k;
}

void validate(const CreepSpec& s) {
  namespace b = creep_bounds;
  std::vector<Diagnostic> d;
  // A held stress of 0 is not given: the target is stress_fraction x ucs.
  if (s.stress != 0) {
    check(d, b::held_stress, s.stress);
    if (s.ucs > 0)
      check_value(d, s.stress < s.ucs, "protocol.stress", s.stress, "pressure (Pa)",
                  "> 0 and < protocol.ucs",
                  "a held stress at or above the UCS fails during the load-up");
  } else {
    check(d, b::stress_fraction, s.stress_fraction);
    check(d, b::ucs, s.ucs);
  }
  check(d, b::precrack_width, s.precrack_width);
  check_confinement(d, s.confining);
  if (s.confining.on()) {
    check_value(d, s.loading == CreepLoading::compression, "protocol.confining_pressure",
                s.confining.pressure, "pressure (Pa)", "0 unless loading = \"compression\"",
                "a confining pressure acts on the cylinder's lateral surface in compression");
    check_value(d,
                s.stress > s.confining.pressure || (s.stress == 0 && s.ucs > s.confining.pressure),
                "protocol.confining_pressure", s.confining.pressure, "pressure (Pa)",
                "< the held stress (or protocol.ucs)",
                "the axial stress held must be above the confining pressure");
  }
  check(d, b::load_rate, s.load_rate);
  check(d, b::load_response, s.load_response);
  check(d, b::hold_tolerance, s.hold_tolerance);
  check(d, b::hold_deadband, s.hold_deadband);
  check(d, b::load_cycles, static_cast<double>(s.load_cycles));
  check(d, b::record_interval, static_cast<double>(s.record_interval));
  check(d, b::fail_drop, s.fail_drop);
  check(d, b::creep_strain_limit, s.creep_strain_limit);
  check(d, b::lateral_limit, s.lateral_limit);
  check(d, b::max_time, s.max_time);
  check(d, b::max_steps, static_cast<double>(s.max_steps));
  check(d, bounds::max_cycles, static_cast<double>(s.max_cycles));
  for (const double t : s.snapshot_times) check(d, b::snapshot_time, t);
  // The rules between keys.
  check_value(d, !s.traction || s.loading != CreepLoading::compression, "protocol.boundary", 1, "",
              "\"platens\" for compression",
              "a traction boundary loads the two-block tests (tension or shear); the uniaxial "
              "test is loaded by its platens");
  check_value(
      d, s.shear_normal == ShearNormal::fixed || (s.loading == CreepLoading::shear && !s.traction),
      "protocol.shear_normal", 1, "", "\"fixed\" unless loading = \"shear\" on platens",
      "only a shear platen can be left free along the normal");
  check_value(d, !(s.hold_deadband >= s.hold_tolerance), "protocol.hold_deadband", s.hold_deadband,
              "dimensionless", ">= 0 and < hold_tolerance",
              "the platens must move before the stress leaves its tolerance");
  check_value(d, !(s.fail_drop <= s.hold_tolerance), "protocol.fail_drop", s.fail_drop,
              "dimensionless", "> hold_tolerance and < 1",
              "the stress shortfall at which the servo can no longer hold the load");
  // The thresholds against the strengths (a spec in which no mode can corrode is refused) are
  // checked by solver::Corrosion, which fixes them, before any cycling.
  if (!d.empty()) throw InputError(std::move(d));
}

/// How the platens load: the driven component, its sense and the specimen's size.
struct Frame {
  int component = 2;  ///< z, or x in shear
  double sense = -1;  ///< the top platen moves at sense x speed / 2: -1 closes (compression)
  double height = 0;  ///< z extent (m): strain = closure / height
  double area = 0;    ///< the loaded area (m2)
};

Frame frame_of(const model::Model& m, const CreepSpec& spec, const monitor::Gauges* gauges) {
  Frame f;
  f.component = spec.loading == CreepLoading::shear ? 0 : 2;
  f.sense = spec.loading == CreepLoading::compression ? -1.0 : 1.0;
  if (gauges != nullptr) {
    f.height = gauges->height;
    f.area = gauges->cross_section;
    return f;
  }
  // The two blocks: the xy extent of the specimen and its height.
  const auto& p = m.points;
  const auto [x0, x1] = std::minmax_element(p.x0.begin(), p.x0.end());
  const auto [y0, y1] = std::minmax_element(p.y0.begin(), p.y0.end());
  const auto [z0, z1] = std::minmax_element(p.z0.begin(), p.z0.end());
  f.height = *z1 - *z0;
  f.area = (*x1 - *x0) * (*y1 - *y0);
  return f;
}

/// The platens and the servo that drives them towards a target platen stress.
class Servo {
 public:
  Servo(solver::Solver& solver, const Frame& f, double target, double modulus,
        const CreepSpec& spec)
      : solver_(solver), g_(f), target_(target), modulus_(modulus), spec_(spec) {}

  /// A traction boundary instead of the top platen: the top face's grid points carry the
  /// traction times their tributary areas `weights` (m2) in the loading component and sense.
  /// The load-up then raises the traction by E x load_rate per cycle while the model is near
  /// balance, and the hold keeps it at the target: a constant load, with no servo.
  void use_traction(const model::Model& m, std::vector<std::uint32_t> points,
                    std::vector<double> weights) {
    traction_ = true;
    model_ = &m;
    points_ = std::move(points);
    weights_ = std::move(weights);
  }
  bool traction() const { return traction_; }

  /// Platen stress of the last measuring cycle (Pa; positive in the sense of the loading); the
  /// applied traction on a traction boundary.
  double stress() const {
    if (traction_) return applied_;
    using geometry::Boundary;
    const int c = g_.component;
    return 0.5 * g_.sense *
           (solver_.boundary_force(Boundary::top)[c] -
            solver_.boundary_force(Boundary::bottom)[c]) /
           g_.area;
  }
  double error() const { return (target_ - stress()) / target_; }
  bool holding() const { return std::abs(error()) <= tolerance_; }
  /// The relative stress error within which the load counts as held.
  void set_tolerance(double tolerance) { tolerance_ = tolerance; }
  /// The relative stress error within which the platens stand still (0: they always move).
  void set_deadband(double deadband) { deadband_ = deadband; }
  /// Closure of the platens (m; in the sense of the loading); on a traction boundary the mean
  /// displacement of the loaded face (the bottom is fixed).
  double closure() const {
    if (!traction_) return closure_;
    const auto& p = model_->points;
    const int c = g_.component;
    double sum = 0.0;
    for (const std::uint32_t i : points_) {
      const double u = c == 0 ? p.x[i] - p.x0[i] : c == 1 ? p.y[i] - p.y0[i] : p.z[i] - p.z0[i];
      sum += u;
    }
    // Tension opens (+z), shear moves +x: the sense of the load.
    return points_.empty() ? 0.0 : g_.sense * sum / static_cast<double>(points_.size());
  }
  double platen_strain() const { return closure() / g_.height; }
  double target() const { return target_; }

  /// Cycles `n` cycles in chunks, setting the platen speed from the stress before each.
  void run(long n) {
    for (long done = 0; done < n;) {
      const long k = std::min(chunk, n - done);
      drive();
      const double t0 = solver_.time();
      solver_.cycle(k);
      closure_ += speed_ * (solver_.time() - t0);
      done += k;
    }
  }

  /// Cycles until the ratio is below `ratio` and the load is held, or `max_cycles` have run
  /// (checked at the end of every chunk). With a `failing` check (the hold), it also stops, not
  /// converged, at the first chunk at which failing() is true.
  solver::SolveResult settle(double ratio, long max_cycles,
                             const std::function<bool(long)>& failing = {}) {
    solver::SolveResult r;
    while (r.cycles < max_cycles) {
      const long k = std::min(chunk, max_cycles - r.cycles);
      run(k);
      r.cycles += k;
      r.max_ratio = solver_.max_ratio();
      r.mean_ratio = solver_.mean_ratio();
      if (r.max_ratio < ratio && holding()) {
        r.converged = true;
        break;
      }
      if (failing && failing(r.cycles)) break;
    }
    return r;
  }

  /// Stops the platens (before a step that measures nothing).
  void stop() {
    speed_ = 0.0;
    set_speed();
  }

  /// The servo's state for a checkpoint.
  void save_state(StateBag& b) const {
    b.put("servo", std::vector<double>{speed_, closure_, tolerance_, deadband_, applied_});
  }
  void load_state(const StateBag& b) {
    std::vector<double> v;
    b.get("servo", v, 5);
    speed_ = v[0];
    closure_ = v[1];
    tolerance_ = v[2];
    deadband_ = v[3];
    applied_ = v[4];
  }

 private:
  static constexpr long chunk = 10;

  void drive() {
    if (traction_) {
      // Raise the traction only near balance, so that it stops at the strength while the model
      // runs away (the short-term strength is the last traction held).
      if (applied_ < target_ && solver_.max_ratio() < ramp_ratio) {
        applied_ =
            std::min(target_, applied_ + modulus_ * spec_.load_rate * chunk * solver_.time_step());
        Eigen::Vector3d direction = Eigen::Vector3d::Zero();
        direction[g_.component] = g_.sense;
        for (std::size_t k = 0; k < points_.size(); ++k)
          solver_.set_point_load(points_[k], applied_ * weights_[k] * direction);
      }
      return;
    }
    const double response = spec_.load_response * solver_.time_step();
    if (spec_.loading == CreepLoading::shear && spec_.shear_normal == ShearNormal::unloaded) {
      // The top platen follows the face's opening or closing so that its normal force is zero:
      // a compressive reaction (negative) lifts it.
      const double normal = solver_.boundary_force(geometry::Boundary::top).z() / g_.area;
      const double lift =
          std::clamp(-normal / (modulus_ * response), -spec_.load_rate, spec_.load_rate);
      solver_.set_velocity(geometry::Boundary::top, 2, lift * g_.height);
    }
    const double rate = std::abs(error()) <= deadband_
                            ? 0.0
                            : std::clamp((target_ - stress()) / (modulus_ * response),
                                         -spec_.load_rate, spec_.load_rate);
    speed_ = rate * g_.height;
    set_speed();
  }
  void set_speed() {
    if (traction_) return;
    solver_.set_velocity(geometry::Boundary::top, g_.component, 0.5 * g_.sense * speed_);
    solver_.set_velocity(geometry::Boundary::bottom, g_.component, -0.5 * g_.sense * speed_);
  }

  solver::Solver& solver_;
  Frame g_;
  double target_;
  double modulus_;
  const CreepSpec& spec_;
  double speed_ = 0.0;
  double closure_ = 0.0;
  double tolerance_ = 0.0;
  double deadband_ = 0.0;
  // Traction boundary
  static constexpr double ramp_ratio = 1e-2;  ///< the traction rises only below this max ratio
  bool traction_ = false;
  const model::Model* model_ = nullptr;
  double applied_ = 0.0;
  std::vector<std::uint32_t> points_;
  std::vector<double> weights_;
};

/// The grid points of the top face and their tributary areas (m2): a third of every zone face
/// whose three corners carry the top tag.
std::pair<std::vector<std::uint32_t>, std::vector<double>> top_face(const model::Model& m) {
  const std::uint8_t bit =
      static_cast<std::uint8_t>(1u << static_cast<unsigned>(geometry::Boundary::top));
  const auto& p = m.points;
  const auto& z = m.zones;
  std::vector<double> area(p.size(), 0.0);
  for (std::size_t i = 0; i < z.size(); ++i) {
    const std::uint32_t n[4] = {z.n0[i], z.n1[i], z.n2[i], z.n3[i]};
    for (int skip = 0; skip < 4; ++skip) {
      std::uint32_t f[3];
      int k = 0;
      for (int j = 0; j < 4; ++j)
        if (j != skip) f[k++] = n[j];
      if (!((p.boundary[f[0]] & bit) && (p.boundary[f[1]] & bit) && (p.boundary[f[2]] & bit)))
        continue;
      const Eigen::Vector3d a(p.x0[f[0]], p.y0[f[0]], p.z0[f[0]]);
      const Eigen::Vector3d b(p.x0[f[1]], p.y0[f[1]], p.z0[f[1]]);
      const Eigen::Vector3d c(p.x0[f[2]], p.y0[f[2]], p.z0[f[2]]);
      const double third = 0.5 * (b - a).cross(c - a).norm() / 3.0;
      for (const std::uint32_t q : f) area[q] += third;
    }
  }
  std::vector<std::uint32_t> points;
  std::vector<double> weights;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (area[i] > 0) {
      points.push_back(static_cast<std::uint32_t>(i));
      weights.push_back(area[i]);
    }
  }
  return {points, weights};
}

}  // namespace

double creep_target(const CreepSpec& spec) {
  if (spec.stress > 0) return spec.stress;
  const double p = spec.confining.pressure;  // 0 without confinement: fraction x ucs
  return p > 0 ? p + spec.stress_fraction * (spec.ucs - p) : spec.stress_fraction * spec.ucs;
}

std::vector<std::pair<std::string, std::string>> creep_columns() {
  return {{"phase", ""},
          {"step", ""},
          {"cycle", ""},
          {"time", "s"},
          {"real_time", "s"},
          {"dt", "s"},
          {"axial_strain", ""},
          {"lateral_strain", ""},
          {"volumetric_strain", ""},
          {"axial_stress", "Pa"},
          {"platen_stress", "Pa"},
          {"platen_strain", ""},
          {"broken_fraction", ""},
          {"cracks_tensile", ""},
          {"cracks_shear", ""},
          {"axial_strain_rate", "1/s"},
          {"lateral_strain_rate", "1/s"},
          {"max_ratio", ""},
          {"step_cycles", ""},
          {"forced", ""},
          {"step_work", ""},
          {"active_fraction", ""}};
}

namespace {

/// The test's state: the result's counters so far and the hold's bookkeeping, written to a
/// checkpoint by name.
struct CreepState {
  CreepResult r;                    ///< its scalars so far (the series live in the runner)
  double t0 = 0.0;                  ///< real time at the end of the load-up (s)
  double closure_at_load_up = 0.0;  ///< the platens' closure then (m)
  monitor::GaugeReading last{};     ///< the last record's reading
  std::size_t next_snapshot = 0;    ///< the next of the sorted snapshot_times
  /// The coupled integrator's steps are short: its shortfall is counted over the cycles since the
  /// stress first fell short, across steps (-1: it is not short).
  long short_since = -1;
  bool lost = false;             ///< the servo could not hold the load (coupled)
  HydrostaticState hydrostatic;  ///< a triaxial creep test's hydrostatic state

  template <class Self, class V>
  static void fields(Self& s, V&& v) {
    v("t0", s.t0);
    v("closure_at_load_up", s.closure_at_load_up);
    v("load_peak", s.r.load_peak);
    v("strain_at_load_up", s.r.strain_at_load_up);
    v("lateral_at_load_up", s.r.lateral_at_load_up);
    v("hold_work", s.r.hold_work);
    v("largest_active_fraction", s.r.largest_active_fraction);
    v("last.axial_strain", s.last.axial_strain);
    v("last.lateral_strain", s.last.lateral_strain);
    v("last.volumetric_strain", s.last.volumetric_strain);
    v("last.axial_stress", s.last.axial_stress);
    v("step", s.r.creep_steps);
    v("next_snapshot", s.next_snapshot);
    v("cracks_at_load_up", s.r.cracks_at_load_up);
    v("load_cycles", s.r.load_cycles);
    v("precracked", s.r.precracked);
    v("forced", s.r.forced);
    v("unconverged", s.r.unconverged);
    v("hold_cycles", s.r.hold_cycles);
    v("short_since", s.short_since);
    v("lost", s.lost);
    HydrostaticState::fields(s.hydrostatic, v);
  }
};

/// The platens' conditions: the driven component on both platens (and y, and z but where the
/// shear platen is free along the normal, held in shear); with a traction boundary the bottom
/// block's base is fixed and the top face is loaded and otherwise free (a shear traction on it
/// makes a couple about the bonded face, which the face carries in bending).
std::vector<solver::BoundaryCondition> creep_conditions(const CreepSpec& spec, int c) {
  using geometry::Boundary;
  using solver::Drive;
  std::vector<solver::BoundaryCondition> conditions;
  if (spec.traction) {
    for (int k = 0; k < 3; ++k) conditions.push_back({Boundary::bottom, k, Drive::fixed, 0.0});
    return conditions;
  }
  conditions = {{Boundary::top, c, Drive::velocity, 0.0},
                {Boundary::bottom, c, Drive::velocity, 0.0}};
  if (spec.loading == CreepLoading::shear) {
    for (const Boundary b : {Boundary::top, Boundary::bottom}) {
      conditions.push_back({b, 1, Drive::fixed, 0.0});
      if (b == Boundary::bottom || spec.shear_normal == ShearNormal::fixed)
        conditions.push_back({b, 2, Drive::fixed, 0.0});
      else if (spec.shear_normal == ShearNormal::unloaded)
        conditions.push_back({b, 2, Drive::velocity, 0.0});
    }
  }
  return conditions;
}

/// One creep test: the load-up, the hold's creep steps and their stop rules, over the runner.
class CreepTest {
 public:
  CreepTest(model::Model& m, const geometry::Mesh* mesh, const solver::Settings& settings,
            const CreepSpec& spec, const solver::Corrosion& corrosion, Observer& observer)
      : m_(m),
        spec_(spec),
        compression_(spec.loading == CreepLoading::compression),
        // The uniaxial test reads the paper's gauges; the two-block tests the platens only.
        gauges_(compression_ ? std::optional(monitor::place_gauges(m, spec.gauges)) : std::nullopt),
        frame_(frame_of(m, spec, gauges_ ? &*gauges_ : nullptr)),
        solver_(m, settings, creep_conditions(spec, frame_.component), mesh),
        creep_(solver_, m, corrosion, spec.integrator),
        target_(creep_target(spec)),
        servo_(solver_, frame_, target_, m.material.grain.young, spec),
        coupled_(spec.integrator.integrator == solver::CreepIntegrator::coupled),
        run_(m, solver_, observer, c_count),
        mesh_(mesh) {
    if (spec.traction) {
      auto [points, weights] = top_face(m);
      servo_.use_traction(m, std::move(points), std::move(weights));
    }
    // Where cracks can form, on the intact model, for the localisation of the hold's cracks.
    if (compression_) sites_ = monitor::crack_sites(m);
    times_ = spec.snapshot_times;
    std::sort(times_.begin(), times_.end());
    run_.add_part(part_of(creep_));  // before the solver's: it may turn the local relaxation on
    run_.add_part(part_of(servo_));
  }

  CreepResult run(const StateBag* resume) {
    bool loaded = true;
    if (resume) {
      // Continue from a checkpoint taken after a creep step.
      run_.resume(*resume, s_);
    } else {
      precrack();
      if (spec_.confining.on()) {
        // Triaxial: the hydrostatic load-up first; the servo then raises the axial stress.
        s_.hydrostatic = load_hydrostatic(m_, *mesh_, solver_, *gauges_, spec_.confining);
      }
      loaded = load_up();
    }
    if (loaded) s_.r.stop_reason = hold();
    finish();
    return std::move(s_.r);
  }

 private:
  /// The notch: broken before anything moves, the first entries of the crack catalogue.
  void precrack() {
    if (!(spec_.precrack_width > 0)) return;
    const std::vector<monitor::Point> centres = monitor::crack_sites(m_);
    const double x_min = *std::min_element(m_.points.x0.begin(), m_.points.x0.end());
    for (std::size_t i = 0; i < centres.size(); ++i) {
      if (m_.contacts.state[i] != model::ContactState::intact) continue;
      if (centres[i][0] - x_min <= spec_.precrack_width) {
        solver_.break_sub_contact(static_cast<std::uint32_t>(i),
                                  model::ContactState::broken_tension);
        ++s_.r.precracked;
      }
    }
  }

  monitor::GaugeReading read() const {
    if (gauges_) return monitor::read_gauges(m_, *gauges_);
    monitor::GaugeReading g;
    g.axial_strain = servo_.platen_strain();
    g.axial_stress = servo_.stress();
    return g;
  }

  /// One record: phase 0 (load-up) or 1 (a creep step of `dt`).
  monitor::GaugeReading record(int phase, long step, double dt, long step_cycles,
                               std::size_t forced, double work, double active) {
    const monitor::GaugeReading g = read();
    run_.catalogue_cracks(g.axial_strain);
    const auto& catalogue = run_.catalogue();
    const double sub_contacts = static_cast<double>(std::max<std::size_t>(m_.contacts.size(), 1));
    const monitor::GaugeReading& last = s_.last;
    std::array<double, c_count> row{};
    row[c_phase] = phase;
    row[c_step] = static_cast<double>(step);
    row[c_cycle] = static_cast<double>(solver_.cycles());
    row[c_time] = solver_.time();
    row[c_real_time] = solver_.real_time();
    row[c_dt] = dt;
    row[c_axial] = g.axial_strain;
    row[c_lateral] = g.lateral_strain;
    row[c_volumetric] = g.volumetric_strain;
    row[c_stress] = g.axial_stress;
    row[c_platen_stress] = servo_.stress();
    row[c_platen_strain] = servo_.platen_strain();
    row[c_broken] = static_cast<double>(catalogue.size()) / sub_contacts;
    row[c_tensile] = static_cast<double>(catalogue.tensile());
    row[c_shear] = static_cast<double>(catalogue.shear());
    const bool timed = phase == 1 && dt > 0 && std::isfinite(dt);
    row[c_axial_rate] = timed ? (g.axial_strain - last.axial_strain) / dt : 0.0;
    row[c_lateral_rate] = timed ? -(g.lateral_strain - last.lateral_strain) / dt : 0.0;
    row[c_ratio] = solver_.max_ratio();
    row[c_step_cycles] = static_cast<double>(step_cycles);
    row[c_forced] = static_cast<double>(forced);
    row[c_step_work] = work;
    row[c_active_fraction] = active;
    run_.record(row);
    s_.last = g;
    return g;
  }

  /// A snapshot of the model now; all but the end are written again on resuming.
  void snapshot(const std::string& name, const std::string& label) {
    Snapshot s = run_.take(servo_.stress());
    s.name = name;
    s.label = label;
    run_.snapshot(std::move(s), name != "end");
  }

  /// The servo to the target, no corrosion. It settles to a tenth of the hold's tolerance, so
  /// that the hold starts at the target: a load-up that stopped at the edge of the tolerance
  /// would go on closing in on the target during the hold, and the strain (and the cracks) that
  /// this adds would read as creep. @return whether the load is held
  bool load_up() {
    CreepResult& r = s_.r;
    bool loaded = false;
    servo_.set_tolerance(0.1 * spec_.hold_tolerance);
    while (solver_.cycles() < spec_.load_cycles && solver_.cycles() < spec_.max_cycles) {
      const long n = std::min({spec_.record_interval, spec_.load_cycles - solver_.cycles(),
                               spec_.max_cycles - solver_.cycles()});
      const solver::SolveResult s = servo_.settle(spec_.integrator.relax_ratio, n);
      record(0, 0, 0.0, s.cycles, 0, static_cast<double>(s.cycles), 1.0);
      s_.r.load_peak = std::max(s_.r.load_peak, servo_.stress());
      if (s.converged) {
        loaded = true;
        break;
      }
      // On a traction boundary the load does not drop: the specimen runs away instead.
      const bool runaway = servo_.traction() && servo_.platen_strain() > spec_.creep_strain_limit;
      if (runaway || (servo_.stress() < (1 - spec_.fail_drop) * s_.r.load_peak &&
                      s_.r.load_peak > 0 && run_.catalogue().size() > s_.r.precracked)) {
        // Broken on the way up (a drop after sub-contacts broke, not a wave of the start): the
        // target is above the specimen's strength.
        r.failed_in_load_up = true;
        break;
      }
    }
    s_.r.load_cycles = solver_.cycles();
    s_.r.strain_at_load_up = s_.last.axial_strain;
    s_.r.lateral_at_load_up = s_.last.lateral_strain;
    s_.r.cracks_at_load_up = run_.catalogue().size();
    snapshot("load_up", "end of the load-up");
    if (!loaded)
      r.stop_reason = r.failed_in_load_up ? "failure during the load-up" : "load-up did not settle";
    s_.closure_at_load_up = servo_.closure();
    s_.t0 = solver_.real_time();
    return loaded;
  }

  /// A relaxation stops early once the specimen has failed: the strains are past their limits,
  /// or, after the servo has had time to respond, the stress is still more than fail_drop short.
  bool failing(long cycles) {
    if (coupled_) {
      if (servo_.error() <= spec_.fail_drop) {
        s_.short_since = -1;
      } else {
        if (s_.short_since < 0) s_.short_since = solver_.cycles();
        s_.lost = solver_.cycles() - s_.short_since >= 2 * static_cast<long>(spec_.load_response);
      }
      if (s_.lost) return true;
    } else if (servo_.error() > spec_.fail_drop &&
               cycles >= 2 * static_cast<long>(spec_.load_response)) {
      return true;
    }
    if ((servo_.closure() - s_.closure_at_load_up) / frame_.height > spec_.creep_strain_limit)
      return true;
    return gauges_ && -monitor::lateral_strain(m_, *gauges_) > spec_.lateral_limit;
  }

  /// The hold: creep steps, each relaxed under the servo. The platens stand still while the
  /// stress is within hold_deadband, so that a breakage far from them leaves them (and the grains
  /// they drive) at rest for the local relaxation. @return the stop reason
  std::string hold() {
    servo_.set_tolerance(spec_.hold_tolerance);
    servo_.set_deadband(spec_.hold_deadband);
    creep_.set_relaxation([this](double ratio, long max_cycles) {
      return servo_.settle(ratio, max_cycles, [this](long cycles) { return failing(cycles); });
    });
    creep_.set_time_limit(s_.t0 + spec_.max_time);
    creep_.set_cycle_limit(spec_.max_cycles);
    return run_.run([this] { return hold_step(); }, s_);
  }

  /// One creep step and the stop rules. @return the stop reason, empty to go on
  std::string hold_step() {
    if (s_.r.creep_steps >= spec_.max_steps) return "step limit";
    if (solver_.cycles() >= spec_.max_cycles) return "cycle limit";
    if (solver_.real_time() - s_.t0 >= spec_.max_time) return "time limit";
    // A coupled step is short, and the servo's failure test spans several: the state before the
    // failure is the last at the start of a step with the load held (within hold_tolerance).
    if (!coupled_ || servo_.error() <= spec_.hold_tolerance) previous_ = run_.take(servo_.stress());
    const solver::CreepStep s = creep_.step();
    if (!s.corroding && !std::isfinite(s.dt)) return "no corrosion";
    ++s_.r.creep_steps;
    s_.r.forced += static_cast<long>(s.forced);
    if (!s.converged) ++s_.r.unconverged;
    const double zones = static_cast<double>(solver_.zone_count());
    s_.r.hold_cycles += s.cycles;
    s_.r.hold_work += s.zone_cycles / zones;
    const double active = static_cast<double>(s.largest_active_zones) / zones;
    s_.r.largest_active_fraction = std::max(s_.r.largest_active_fraction, active);
    const monitor::GaugeReading g =
        record(1, s_.r.creep_steps, s.dt, s.cycles, s.forced, s.zone_cycles / zones, active);
    while (s_.next_snapshot < times_.size() &&
           solver_.real_time() - s_.t0 >= times_[s_.next_snapshot]) {
      snapshot(snapshot_time_name(times_[s_.next_snapshot]),
               "real time " + std::to_string(times_[s_.next_snapshot]) + " s");
      ++s_.next_snapshot;
    }
    std::string why;
    if (coupled_ ? s_.lost : !s.converged && servo_.error() > spec_.fail_drop)
      why = "the servo cannot hold the load";
    if (g.axial_strain - s_.r.strain_at_load_up > spec_.creep_strain_limit ||
        (servo_.closure() - s_.closure_at_load_up) / frame_.height > spec_.creep_strain_limit)
      why = "axial creep strain limit";
    if (-g.lateral_strain > spec_.lateral_limit) why = "lateral limit";
    if (why.empty()) return "";
    s_.r.failed = true;
    s_.r.time_to_failure = solver_.real_time() - s_.t0;
    return "failure: " + why;
  }

  /// The result: counts, the failure pattern, the creep curves and the last snapshots.
  void finish() {
    s_.r.hydrostatic = s_.hydrostatic;
    CreepResult& r = s_.r;
    const auto& catalogue = run_.catalogue();
    r.target = target_;
    r.cycles = solver_.cycles();
    r.real_time = solver_.real_time();
    r.cracks_tensile = catalogue.tensile();
    r.cracks_shear = catalogue.shear();
    r.series = run_.series();
    pattern(r);
    curves(r);
    if (r.failed && previous_) {
      previous_->name = "before_failure";
      previous_->label = "the last step before failure";
      run_.snapshot(std::move(*previous_), false);
    }
    snapshot("end", "end of the test (" + r.stop_reason + ")");
  }

  /// How localised the hold's cracks are (compression), or how the front crossed the face.
  void pattern(CreepResult& r) const {
    const auto& catalogue = run_.catalogue();
    if (compression_) {
      // The cracks after the load-up (the catalogue is in order of failure).
      std::vector<monitor::Point> hold;
      for (std::size_t i = r.cracks_at_load_up; i < catalogue.size(); ++i)
        hold.push_back(catalogue.cracks()[i].position);
      r.localisation =
          monitor::localisation(hold, sites_, 2.0 * monitor::equivalent_grain_diameter(m_));
    } else if (r.failed) {
      // The front across the shared face: the real times (from the start of the hold) at which
      // the sub-contacts intact at the start broke; the catalogue is in order of failure.
      std::vector<double> times;
      for (std::size_t i = r.precracked; i < catalogue.size(); ++i)
        times.push_back(catalogue.cracks()[i].real_time - s_.t0);
      const std::size_t bonded =
          m_.contact_faces.contact_offsets.empty() ? 0 : m_.contact_faces.contact_offsets.back();
      r.front =
          monitor::crack_front(times, bonded - std::min(bonded, r.precracked), r.time_to_failure);
    }
  }

  /// The creep curves from the end of the load-up, the servo's jitter taken out: a platen stress
  /// off the target by d sigma adds d sigma / E to the axial strain and nu d sigma / E to the
  /// lateral expansion, E and nu the specimen's secant values at the end of the load-up.
  void curves(CreepResult& r) const {
    const double target = target_;
    const double modulus = r.strain_at_load_up > 0 ? target / r.strain_at_load_up : 0.0;
    const double poisson =
        r.strain_at_load_up > 0 ? -r.lateral_at_load_up / r.strain_at_load_up : 0.0;
    // The curve starts at the end of the load-up (time 0), the last record before the hold.
    const auto& phase = r.series[c_phase];
    std::vector<double> t, axial, expansion, broken;
    for (std::size_t i = 0; i < phase.size(); ++i) {
      const bool start = i + 1 < phase.size() && phase[i] < 1 && phase[i + 1] >= 1;
      if (phase[i] < 1 && !start) continue;
      const double jitter = modulus > 0 ? (r.series[c_platen_stress][i] - target) / modulus : 0.0;
      t.push_back(r.series[c_real_time][i] - s_.t0);
      axial.push_back(r.series[c_axial][i] - jitter);
      expansion.push_back(-r.series[c_lateral][i] - poisson * jitter);
      broken.push_back(r.series[c_broken][i]);
    }
    const double end = r.failed ? r.time_to_failure : (t.empty() ? 0.0 : t.back());
    // The failing step itself is the runaway, not part of the curve whose minimum is sought.
    if (r.failed && !t.empty()) {
      t.pop_back();
      axial.pop_back();
      expansion.pop_back();
      broken.pop_back();
    }
    r.axial = monitor::creep_curve(t, axial, end);
    r.lateral = monitor::creep_curve(t, expansion, end);
    if (!broken.empty()) {
      r.broken_at_load_up = broken.front();
      r.broken_before_runaway = monitor::value_at(t, broken, monitor::runaway_fraction * end);
    }
  }

  model::Model& m_;
  const CreepSpec& spec_;
  const bool compression_;
  const std::optional<monitor::Gauges> gauges_;
  const Frame frame_;
  solver::Solver solver_;
  solver::Creep creep_;
  const double target_;
  Servo servo_;
  const bool coupled_;
  Runner run_;
  const geometry::Mesh* mesh_;  ///< the zoned mesh (a triaxial test's membrane)
  std::vector<monitor::Point> sites_;
  std::vector<double> times_;         ///< snapshot_times, sorted
  std::optional<Snapshot> previous_;  ///< the state after the last step: "before failure"
  CreepState s_;
};

}  // namespace

CreepResult run_creep(model::Model& m, const geometry::Mesh* mesh, const solver::Settings& settings,
                      const CreepSpec& spec, Observer& observer, const StateBag* resume) {
  validate(spec);
  if (spec.confining.on() && mesh == nullptr) {
    throw InputError(Diagnostic{"", 0, 0, "protocol.confining_pressure",
                                std::to_string(spec.confining.pressure), "pressure (Pa)",
                                "0 without the zoned mesh",
                                "a confining pressure needs the specimen's zoned mesh"});
  }
  // Corrosion and the integrator check their own settings before any cycling.
  const solver::Corrosion corrosion(m, corrosion_spec(spec));
  return CreepTest(m, mesh, settings, spec, corrosion, observer).run(resume);
}

}  // namespace gbm::protocols
