/// @file protocol.cpp
/// Snapshots and the snapshot ladder.

#include "engine/protocols/protocol.hpp"
#include "engine/core/state.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>

namespace gbm::protocols {

Snapshot Snapshot::take(const model::Model& m, std::int64_t cycle, double time, double stress,
                        std::size_t cracks) {
  Snapshot s;
  s.cycle = cycle;
  s.time = time;
  s.stress = stress;
  s.cracks = cracks;
  const auto& p = m.points;
  s.x = p.x;
  s.y = p.y;
  s.z = p.z;
  s.ux.resize(p.size());
  s.uy.resize(p.size());
  s.uz.resize(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) {
    s.ux[i] = p.x[i] - p.x0[i];
    s.uy[i] = p.y[i] - p.y0[i];
    s.uz[i] = p.z[i] - p.z0[i];
  }
  const auto& z = m.zones;
  s.sxx = z.sxx;
  s.syy = z.syy;
  s.szz = z.szz;
  s.sxy = z.sxy;
  s.syz = z.syz;
  s.szx = z.szx;
  return s;
}

std::size_t Snapshot::bytes() const {
  return sizeof(double) * (6 * x.size() + 6 * sxx.size());
}

SnapshotLadder::SnapshotLadder(std::vector<double> fractions, double spacing)
    : fractions_(std::move(fractions)), spacing_(spacing) {}

void SnapshotLadder::offer(const model::Model& m, std::int64_t cycle, double time, double stress,
                           std::size_t cracks) {
  if (!(stress > max_)) return;
  max_ = stress;
  peak_ = Snapshot::take(m, cycle, time, stress, cracks);
  have_peak_ = true;
  double lowest = 1.0;
  for (const double f : fractions_) lowest = std::min(lowest, f);
  if (lowest < 1.0 && (rungs_.empty() || stress >= rungs_.back().stress + spacing_ * max_)) {
    rungs_.push_back(peak_);
  }
  const double floor = (lowest - spacing_) * max_;
  while (rungs_.size() > 1 && rungs_[1].stress <= floor) rungs_.erase(rungs_.begin());
}

const Snapshot* SnapshotLadder::nearest(double fraction) const {
  if (!have_peak_) return nullptr;
  if (fraction >= 1.0) return &peak_;
  const double target = fraction * max_;
  const Snapshot* best = nullptr;
  double best_gap = std::numeric_limits<double>::infinity();
  for (const auto& s : rungs_) {
    const double gap = std::abs(s.stress - target);
    if (gap < best_gap) {
      best_gap = gap;
      best = &s;
    }
  }
  return best;
}

std::size_t SnapshotLadder::bytes() const {
  std::size_t b = have_peak_ ? peak_.bytes() : 0;
  for (const auto& s : rungs_) b += s.bytes();
  return b;
}

void check_value(std::vector<Diagnostic>& d, bool ok, const std::string& key, double value,
                 const std::string& unit, const std::string& range, const std::string& message) {
  if (!ok) d.push_back(Diagnostic{"", 0, 0, key, fmt::format("{:g}", value), unit, range, message});
}

void check_loading(std::vector<Diagnostic>& d, double strain_rate, double displacement_per_cycle,
                   double stop_fraction, double strain_limit, long record_interval,
                   long max_cycles) {
  // A displacement per cycle of 0 is not given: the strain rate drives.
  if (displacement_per_cycle > 0 || !(displacement_per_cycle >= 0))
    check(d, bounds::displacement_per_cycle, displacement_per_cycle);
  else
    check(d, bounds::strain_rate, strain_rate);
  check(d, bounds::stop_fraction, stop_fraction);
  check(d, bounds::strain_limit, strain_limit);
  check(d, bounds::record_interval, static_cast<double>(record_interval));
  check(d, bounds::max_cycles, static_cast<double>(max_cycles));
}

void check_quasi_static_rate(const AdaptiveRate& a, double strain_rate,
                             double displacement_per_cycle, bool quasi_static) {
  if (!quasi_static) return;
  std::vector<Diagnostic> d;
  const std::string range =
      fmt::format("<= {:g} per cycle in quasi-static mode", max_quasi_static_rate);
  const std::string why =
      "faster than this the platens outrun the relaxation and the response "
      "is dynamic, not quasi-static (docs/limits.md)";
  if (a.on) {
    check_value(d, a.max_strain_rate <= max_quasi_static_rate, "protocol.max_strain_rate",
                a.max_strain_rate, "rate (1/s; per cycle quasi-static)", range, why);
  } else if (!(displacement_per_cycle > 0)) {
    check_value(d, strain_rate <= max_quasi_static_rate, "protocol.strain_rate", strain_rate,
                "rate (1/s; per cycle quasi-static)", range, why);
  }
  if (!d.empty()) throw InputError(std::move(d));
}

RateController::RateController(const AdaptiveRate& spec, double fixed_rate,
                               std::size_t sub_contacts)
    : spec_(spec),
      max_rate_(spec.on ? spec.max_strain_rate : fixed_rate),
      sub_contacts_(static_cast<double>(std::max<std::size_t>(sub_contacts, 1))),
      previous_(spec.on ? spec.min_strain_rate : fixed_rate),
      rate_(previous_) {}

double RateController::rate_within(long done, long n) const {
  if (!spec_.on || n <= 0) return rate_;
  const double f = std::clamp(static_cast<double>(done) / static_cast<double>(n), 0.0, 1.0);
  return previous_ + (rate_ - previous_) * f;
}

long RateController::sample_cycles(long record_interval) const {
  return spec_.on ? std::min(spec_.sample_interval, record_interval) : record_interval;
}

void RateController::sample(double ratio) {
  sum_ += ratio;
  ++samples_;
  // The brake: a cascade of breakages at the peak shows in the ratio within tens of cycles, long
  // before the record ends, and the platens must not push on through it.
  if (spec_.on && samples_ >= 2 && sum_ / static_cast<double>(samples_) > spec_.ratio_target) {
    previous_ = spec_.min_strain_rate;
    rate_ = spec_.min_strain_rate;
  }
}

void RateController::update(std::size_t new_cracks, long cycles) {
  if (samples_ == 0) return;
  last_mean_ = sum_ / static_cast<double>(samples_);
  sum_ = 0;
  samples_ = 0;
  if (!spec_.on) return;
  previous_ = rate_;
  constexpr double fastest = 1.25, slowest = 0.5;
  double factor = last_mean_ > 0 ? std::sqrt(spec_.ratio_target / last_mean_) : fastest;
  const double crack_rate =
      static_cast<double>(new_cracks) / static_cast<double>(std::max(cycles, 1L)) / sub_contacts_;
  if (crack_rate > 0) factor = std::min(factor, std::sqrt(spec_.crack_target / crack_rate));
  rate_ =
      std::clamp(rate_ * std::clamp(factor, slowest, fastest), spec_.min_strain_rate, max_rate_);
}

void check_adaptive(std::vector<Diagnostic>& d, const AdaptiveRate& a,
                    double displacement_per_cycle, long record_interval) {
  if (!a.on) return;
  check_value(d, !(displacement_per_cycle > 0), "protocol.rate_control", 1.0, "",
              "\"fixed\" with displacement_per_cycle",
              "an adaptive rate is a strain rate: remove displacement_per_cycle");
  check(d, bounds::max_strain_rate, a.max_strain_rate);
  check(d, bounds::min_strain_rate, a.min_strain_rate);
  check_value(d, !(a.min_strain_rate > a.max_strain_rate), "protocol.min_strain_rate",
              a.min_strain_rate, "rate (1/s)",
              fmt::format("> 0 and <= max_strain_rate = {:g} 1/s", a.max_strain_rate),
              "the adaptive rate's floor must not be above its ceiling");
  check(d, bounds::ratio_target, a.ratio_target);
  check(d, bounds::crack_target, a.crack_target);
  check(d, bounds::ratio_interval, static_cast<double>(a.sample_interval));
  check_value(d, !(a.sample_interval > record_interval), "protocol.ratio_interval",
              static_cast<double>(a.sample_interval), "cycles",
              fmt::format(">= 1 and <= record_interval = {}", record_interval),
              "the ratio is sampled at least once per record");
}

std::string fraction_label(double fraction) {
  return std::to_string(static_cast<int>(std::lround(100.0 * fraction))) + " % of peak";
}

namespace {

template <class S, class V>
void snapshot_columns(S& s, const V& visit) {
  visit("x", s.x);
  visit("y", s.y);
  visit("z", s.z);
  visit("ux", s.ux);
  visit("uy", s.uy);
  visit("uz", s.uz);
  visit("sxx", s.sxx);
  visit("syy", s.syy);
  visit("szz", s.szz);
  visit("sxy", s.sxy);
  visit("syz", s.syz);
  visit("szx", s.szx);
}

}  // namespace

void Snapshot::save_state(StateBag& b, const std::string& k) const {
  b.put_text(k + ".name", name);
  b.put_text(k + ".label", label);
  b.put(k + ".head",
        std::vector<double>{static_cast<double>(cycle), time, stress, static_cast<double>(cracks)});
  snapshot_columns(*this,
                   [&](const char* n, const std::vector<double>& v) { b.put(k + "." + n, v); });
}

Snapshot Snapshot::load_state(const StateBag& b, const std::string& k) {
  Snapshot s;
  s.name = b.string(k + ".name");
  s.label = b.string(k + ".label");
  std::vector<double> head;
  b.get(k + ".head", head, 4);
  s.cycle = static_cast<std::int64_t>(head[0]);
  s.time = head[1];
  s.stress = head[2];
  s.cracks = static_cast<std::size_t>(head[3]);
  snapshot_columns(s, [&](const char* n, std::vector<double>& v) { b.get(k + "." + n, v); });
  return s;
}

void SnapshotLadder::save_state(StateBag& b, const std::string& prefix) const {
  b.put(prefix + ".values",
        std::vector<double>{max_, have_peak_ ? 1.0 : 0.0, static_cast<double>(rungs_.size())});
  for (std::size_t k = 0; k < rungs_.size(); ++k)
    rungs_[k].save_state(b, prefix + ".rung." + std::to_string(k));
  if (have_peak_) peak_.save_state(b, prefix + ".peak");
}

void SnapshotLadder::load_state(const StateBag& b, const std::string& prefix) {
  std::vector<double> v;
  b.get(prefix + ".values", v, 3);
  max_ = v[0];
  have_peak_ = v[1] != 0;
  rungs_.clear();
  for (std::size_t k = 0; k < static_cast<std::size_t>(v[2]); ++k)
    rungs_.push_back(Snapshot::load_state(b, prefix + ".rung." + std::to_string(k)));
  if (have_peak_) peak_ = Snapshot::load_state(b, prefix + ".peak");
}

void RateController::save_state(StateBag& b, const std::string& prefix) const {
  b.put(prefix,
        std::vector<double>{previous_, rate_, sum_, static_cast<double>(samples_), last_mean_});
}

void RateController::load_state(const StateBag& b, const std::string& prefix) {
  std::vector<double> v;
  b.get(prefix, v, 5);
  previous_ = v[0];
  rate_ = v[1];
  sum_ = v[2];
  samples_ = static_cast<long>(v[3]);
  last_mean_ = v[4];
}

}  // namespace gbm::protocols
