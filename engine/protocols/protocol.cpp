/// @file protocol.cpp
/// Snapshots and the snapshot ladder.

#include "engine/protocols/protocol.hpp"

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
  if (!(displacement_per_cycle > 0)) {
    check_value(d, strain_rate > 0 && strain_rate < 1e-2, "protocol.strain_rate", strain_rate,
                "rate (1/s)", "> 0 and < 0.01", "the loading rate must be positive and small");
  }
  check_value(d, displacement_per_cycle >= 0 && std::isfinite(displacement_per_cycle),
              "protocol.displacement_per_cycle", displacement_per_cycle, "length (m)", ">= 0",
              "the platen displacement per cycle must not be negative");
  check_value(d, stop_fraction > 0 && stop_fraction < 1, "protocol.stop_fraction", stop_fraction,
              "dimensionless", "> 0 and < 1", "the test stops below this fraction of the peak");
  check_value(d, strain_limit > 0 && strain_limit < 1, "protocol.strain_limit", strain_limit,
              "dimensionless", "> 0 and < 1", "the strain limit must lie in (0, 1)");
  check_value(d, record_interval >= 1, "protocol.record_interval",
              static_cast<double>(record_interval), "cycles", ">= 1",
              "records are at least one cycle apart");
  check_value(d, max_cycles >= 1, "protocol.max_cycles", static_cast<double>(max_cycles), "cycles",
              ">= 1", "the test needs at least one cycle");
}

std::string fraction_label(double fraction) {
  return std::to_string(static_cast<int>(std::lround(100.0 * fraction))) + " % of peak";
}

std::string fraction_name(double fraction) {
  if (fraction >= 1.0) return "peak";
  return "pre_peak_" + std::to_string(static_cast<int>(std::lround(100.0 * fraction)));
}

}  // namespace gbm::protocols
