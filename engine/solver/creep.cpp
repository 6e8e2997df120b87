/// @file creep.cpp
/// The adaptive and event time integrators of stress corrosion (creep.hpp).

#include "engine/solver/creep.hpp"
#include "engine/core/state.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

#include "engine/core/diagnostics.hpp"
#include "kernels/corrosion.hpp"

namespace gbm::solver {
namespace {

/// The mode in which a sub-contact whose strengths fall at the same rate meets its stress first:
/// the one with the smaller margin.
model::ContactState failing_mode(const model::Model& m, std::size_t i) {
  const kernels::ReactionStress s = Corrosion::reaction(m, i);
  const auto& c = m.contacts;
  const double tension_margin = s.tension > 0 ? c.tensile_strength[i] - s.tension : HUGE_VAL;
  const double shear_margin = s.shear > 0 ? c.cohesion[i] - s.shear : HUGE_VAL;
  return tension_margin <= shear_margin ? model::ContactState::broken_tension
                                        : model::ContactState::broken_shear;
}

}  // namespace

Creep::Creep(Solver& solver, model::Model& m, const Corrosion& corrosion,
             const CreepSettings& settings)
    : solver_(solver),
      m_(m),
      corrosion_(corrosion),
      settings_(settings),
      dt_(settings.first_step),
      rate_(m.contacts.size(), 0.0),
      time_(m.contacts.size(), 0.0) {
  std::vector<Diagnostic> d;
  const CreepSettings& s = settings;
  namespace b = creep_settings_bounds;
  check(d, b::min_step, s.min_step);
  check(d, b::max_step, s.max_step);
  check(d, b::first_step, s.first_step);
  check_setting(d, !(s.max_step < s.min_step), "corrosion.max_step", s.max_step, "time (s)",
                ">= min_step", "the longest creep step must not be below the shortest");
  check_setting(d, !(s.first_step < s.min_step || s.first_step > s.max_step),
                "corrosion.first_step", s.first_step, "time (s)", ">= min_step and <= max_step",
                "the first creep step must lie between the bounds");
  check(d, b::shrink, s.shrink);
  check(d, b::grow, s.grow);
  check(d, b::ratio_threshold, s.ratio_threshold);
  check(d, b::max_loss, s.max_loss);
  check(d, b::window, s.window);
  check(d, b::relax_ratio, s.relax_ratio);
  check(d, b::relax_cycles, static_cast<double>(s.relax_cycles));
  check(d, b::wake_fraction, s.wake_fraction);
  check(d, b::sweep_cycles, static_cast<double>(s.sweep_cycles));
  check(d, b::relax_damping, s.relax_damping);
  check_setting(d, b::relax_damping_settles(s.relax_damping), "corrosion.relax_damping",
                s.relax_damping, "dimensionless", b::relax_damping.range, b::relax_damping_message);
  check(d, b::ring, s.ring);
  check(d, b::step_cycles, static_cast<double>(s.step_cycles));
  check_setting(d, s.step_cycles % measure_interval == 0, "corrosion.step_cycles",
                static_cast<double>(s.step_cycles), "cycles", ">= 10 and a multiple of 10",
                "a coupled step is a whole number of the ratio's 10-cycle measuring intervals");
  if (!d.empty()) throw InputError(std::move(d));
}

LocalRelaxation Creep::local_settings() const {
  LocalRelaxation local;
  if (settings_.local) {
    local.wake_ratio = settings_.wake_fraction * settings_.relax_ratio;
    local.ring = settings_.ring;
  }
  return local;
}

long Creep::within_limit(long n) const {
  return std::clamp(cycle_limit_ - solver_.cycles(), 0L, n);
}

CreepStep Creep::relax(CreepStep s, std::size_t before) {
  // The first cycle runs over the whole model (set_local, or whole-model cycles): the contact law
  // meets the lowered strengths everywhere, even in a model already in balance, which solve()
  // would leave without cycling. Then only what is out of balance is cycled, when local.
  const LocalRelaxation local = local_settings();
  solver_.set_local(local);
  const LocalStats before_stats = solver_.local_stats();
  solver_.cycle(1);
  const long cap = within_limit(settings_.relax_cycles - 1);
  const SolveResult r = relaxation_ ? relaxation_(settings_.relax_ratio, cap)
                                    : solver_.solve(settings_.relax_ratio, cap);
  const std::size_t largest = solver_.local_stats().largest_active_zones;
  solver_.set_local({});
  // The sweep: whole-model cycles under the same load, a fixed number (ratio target 0).
  long sweep = 0;
  double ratio = r.max_ratio;
  if (settings_.local && settings_.sweep_cycles > 0 && r.converged) {
    const long n = within_limit(settings_.sweep_cycles);
    const SolveResult w = relaxation_ ? relaxation_(0.0, n) : solver_.solve(0.0, n);
    sweep = w.cycles;
    ratio = w.max_ratio;
  }
  const LocalStats after = solver_.local_stats();
  s.zone_cycles = after.zone_cycles - before_stats.zone_cycles;
  s.largest_active_zones = largest;  // of the local part
  s.cycles = r.cycles + 1 + sweep;
  s.converged = r.converged;
  s.max_ratio = ratio;
  s.failures = solver_.failures().size() - before;
  s.real_time = solver_.real_time();
  return s;
}

std::pair<double, std::size_t> Creep::corrode_interval() {
  // dt of each cycle of the interval, servoed on the ratio the last measuring cycle left.
  const bool out = solver_.max_ratio() > settings_.ratio_threshold;
  double span = 0.0;
  for (long k = 0; k < measure_interval; ++k) {
    span += dt_;
    dt_ = std::clamp(dt_ * (out ? settings_.shrink : settings_.grow), settings_.min_step,
                     settings_.max_step);
  }
  span = std::min(span, std::max(time_limit_ - solver_.real_time(), 0.0));
  if (!(span > 0.0)) return {0.0, 0};
  // Inside the cycles only the own sub-contacts are current (all of them in one process; across
  // ranks a rank's): their rates, strengths and failures are computed here, the others' where
  // they are owned. The others' strengths fall by stale rates until the solve's end brings their
  // owners' values.
  corrosion_.rates(m_, own_, rate_);
  Corrosion::apply(m_, rate_, span);
  solver_.set_real_time(solver_.real_time() + span);
  // A strength at or below its stress now: broken here, whether its grains cycle or rest, on
  // every rank alike.
  corrosion_.failure_times(m_, own_, rate_, time_);
  std::vector<std::pair<std::uint32_t, model::ContactState>> breaking;
  for (const std::uint32_t i : own_)
    if (!(time_[i] > 0.0)) breaking.emplace_back(i, failing_mode(m_, i));
  return {span, solver_.break_sub_contacts(std::move(breaking))};
}

CreepStep Creep::coupled_step(std::size_t before) {
  CreepStep s;
  const LocalRelaxation local = local_settings();
  if (!local_on_) {
    solver_.set_local(local);
    local_on_ = true;
  }
  const LocalStats before_stats = solver_.local_stats();
  own_ = solver_.own_sub_contacts();
  std::size_t largest = 0;
  long cycle = 0;
  solver_.set_cycle_hook([&] {
    if (cycle++ % measure_interval != 0) return;
    const auto [span, broken] = corrode_interval();
    s.dt += span;
    s.forced += broken;
    if (broken > 0 && settings_.local) {
      // The grains of a breakage may be at rest: cycle the whole model until the next measuring
      // cycle finds what is out of balance.
      largest = std::max(largest, solver_.local_stats().largest_active_zones);
      solver_.set_local(local);
    }
  });
  // The hook refers to this frame: removed on every way out, a SolverError's included.
  struct Unhook {
    Solver& solver;
    ~Unhook() { solver.set_cycle_hook({}); }
  } unhook{solver_};
  const long n = within_limit(settings_.step_cycles);
  const SolveResult r = relaxation_ ? relaxation_(0.0, n) : solver_.solve(0.0, n);
  const LocalStats after = solver_.local_stats();
  s.zone_cycles = after.zone_cycles - before_stats.zone_cycles;
  s.largest_active_zones = std::max(largest, after.largest_active_zones);
  s.cycles = r.cycles;
  s.converged = r.max_ratio < settings_.relax_ratio;
  s.max_ratio = r.max_ratio;
  s.failures = solver_.failures().size() - before;
  s.real_time = solver_.real_time();
  // Every rank's rates and failure times of its own sub-contacts to every rank, so that the
  // model's state and the checkpoint are the single process's.
  solver_.share_sub_contact_columns({&rate_, &time_});
  s.corroding = std::any_of(rate_.begin(), rate_.end(), [](double v) { return v > 0.0; });
  return s;
}

CreepStep Creep::step() {
  // The step's cycles run at the relaxation's damping, and the load's damping returns after
  // (both values were checked, so neither call throws).
  struct Damping {
    Solver& solver;
    double saved;
    bool set;
    Damping(Solver& s, double alpha) : solver(s), saved(s.damping()), set(alpha > 0.0) {
      if (set) solver.set_damping(alpha);
    }
    ~Damping() {
      if (set) solver.set_damping(saved);
    }
  } damping(solver_, settings_.relax_damping);
  CreepStep s;
  const std::size_t before = solver_.failures().size();
  if (settings_.integrator == CreepIntegrator::coupled) return coupled_step(before);
  corrosion_.rates(m_, rate_);
  s.corroding = std::any_of(rate_.begin(), rate_.end(), [](double r) { return r > 0.0; });
  if (settings_.integrator == CreepIntegrator::event) {
    corrosion_.failure_times(m_, rate_, time_);
    const auto first = std::min_element(time_.begin(), time_.end());
    if (first == time_.end() || std::isinf(*first)) {
      s.dt = std::numeric_limits<double>::infinity();
      s.real_time = solver_.real_time();
      s.corroding = false;
      return s;
    }
    s.dt = *first;
    // Every sub-contact whose own time falls within the window breaks in this step.
    const double limit = s.dt * (1 + settings_.window);
    std::vector<std::pair<std::uint32_t, model::ContactState>> breaking;
    for (std::size_t i = 0; i < time_.size(); ++i)
      if (time_[i] <= limit)
        breaking.emplace_back(static_cast<std::uint32_t>(i), failing_mode(m_, i));
    Corrosion::apply(m_, rate_, s.dt);
    solver_.set_real_time(solver_.real_time() + s.dt);
    for (const auto& [i, mode] : breaking) solver_.break_sub_contact(i, mode);
    s.forced = breaking.size();
    return relax(s, before);
  }
  // adaptive
  double dt = dt_;
  if (settings_.max_loss > 0) {
    const auto& c = m_.contacts;
    for (std::size_t i = 0; i < c.size(); ++i) {
      if (!(rate_[i] > 0)) continue;
      // The strength of the mode (or modes) that corrode: T and c fall together, and a
      // sub-contact that corrodes in shear only may have lost its T long ago without harm
      // (capping on min(T, c) held such a model to steps of hundredths of a second).
      const kernels::ReactionStress r = Corrosion::reaction(m_, i);
      const auto id = static_cast<std::uint32_t>(i);
      const kernels::CorrosionLaw& law = corrosion_.law_of(i);
      const bool tension =
          law.b1_tension > 0 && r.tension > 0 && r.tension >= corrosion_.threshold_tension(id);
      const bool shear =
          law.b1_shear > 0 && r.shear > 0 && r.shear >= corrosion_.threshold_shear(id);
      double strength = HUGE_VAL;
      if (tension) strength = std::min(strength, c.tensile_strength[i]);
      if (shear) strength = std::min(strength, c.cohesion[i]);
      if (strength > 0 && std::isfinite(strength))
        dt = std::min(dt, settings_.max_loss * strength / rate_[i]);
    }
    dt = std::max(dt, settings_.min_step);
  }
  s.dt = dt;
  Corrosion::apply(m_, rate_, dt);
  solver_.set_real_time(solver_.real_time() + dt);
  s = relax(s, before);
  dt_ = std::clamp(
      dt_ * (s.max_ratio > settings_.ratio_threshold ? settings_.shrink : settings_.grow),
      settings_.min_step, settings_.max_step);
  return s;
}

void Creep::save_state(StateBag& b) const {
  b.put_scalar("creep.dt", dt_);
  b.put_scalar("creep.local_on", local_on_ ? 1.0 : 0.0);
  b.put("creep.rate", rate_);
  b.put("creep.time", time_);
}

void Creep::load_state(const StateBag& b) {
  // The coupled integrator keeps the local relaxation on from step to step: on before the
  // solver's state (whose active set it restores) is loaded.
  if (settings_.integrator == CreepIntegrator::coupled && b.scalar("creep.local_on") != 0) {
    solver_.set_local(local_settings());
    local_on_ = true;
  }
  dt_ = b.scalar("creep.dt");
  b.get("creep.rate", rate_);
  b.get("creep.time", time_);
}

}  // namespace gbm::solver
