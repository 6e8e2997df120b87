/// @file runner.cpp
/// The runner the protocols share: records, cracks, snapshots and checkpoints.

#include "engine/protocols/runner.hpp"

#include <algorithm>

namespace gbm::protocols {

namespace {

/// The records in a checkpoint ("protocol.series.K", one column per record column).
void save_series(StateBag& b, const std::vector<std::vector<double>>& series) {
  for (std::size_t k = 0; k < series.size(); ++k)
    b.put("protocol.series." + std::to_string(k), series[k]);
}

void load_series(const StateBag& b, std::vector<std::vector<double>>& series) {
  for (std::size_t k = 0; k < series.size(); ++k)
    b.get("protocol.series." + std::to_string(k), series[k]);
}

void replay(Observer& observer, const std::vector<std::vector<double>>& series,
            const monitor::CrackCatalogue& catalogue) {
  std::vector<double> row(series.size());
  const std::size_t records = series.empty() ? 0 : series[0].size();
  for (std::size_t i = 0; i < records; ++i) {
    for (std::size_t k = 0; k < series.size(); ++k) row[k] = series[k][i];
    observer.record(row);
  }
  if (catalogue.size() > 0) observer.cracks(catalogue.cracks());
}

}  // namespace

Runner::Runner(model::Model& m, solver::Solver& solver, Observer& observer, std::size_t columns)
    : m_(m), solver_(solver), observer_(observer), series_(columns) {}

std::size_t Runner::catalogue_cracks(double strain) {
  const std::size_t before = catalogue_.size();
  catalogue_.update(m_, strain);
  return catalogue_.size() - before;
}

void Runner::record(std::span<const double> row) {
  for (std::size_t k = 0; k < series_.size(); ++k) series_[k].push_back(row[k]);
  if (catalogue_.size() > reported_) {
    observer_.cracks(std::span(catalogue_.cracks()).subspan(reported_));
    reported_ = catalogue_.size();
  }
  observer_.record(row);
}

Snapshot Runner::take(double stress) const {
  return Snapshot::take(m_, solver_.cycles(), solver_.time(), stress, catalogue_.size());
}

void Runner::snapshot(Snapshot s, bool keep) {
  observer_.snapshot(s, catalogue_.cracks());
  if (keep) kept_.push_back(std::move(s));
}

StateBag Runner::save_common() const {
  StateBag b;
  model::save_state(m_, b);
  solver_.save_state(b);
  for (const Part& p : parts_) p.save(b);
  catalogue_.save_state(b, "protocol.catalogue");
  save_series(b, series_);
  b.put_int("protocol.snapshots", static_cast<std::int64_t>(kept_.size()));
  for (std::size_t k = 0; k < kept_.size(); ++k)
    kept_[k].save_state(b, "protocol.snapshot." + std::to_string(k));
  return b;
}

void Runner::load_common(const StateBag& b) {
  model::load_state(m_, b);
  for (const Part& p : parts_) p.load(b);
  solver_.load_state(b);
  catalogue_.load_state(b, "protocol.catalogue");
  load_series(b, series_);
  kept_.clear();
  const std::int64_t n = b.integer("protocol.snapshots");
  for (std::int64_t k = 0; k < n; ++k)
    kept_.push_back(Snapshot::load_state(b, "protocol.snapshot." + std::to_string(k)));
  replay(observer_, series_, catalogue_);
  reported_ = catalogue_.size();
  for (const Snapshot& s : kept_) observer_.snapshot(s, catalogue_.cracks());
}

double cycle_record(solver::Solver& solver, RateController& rate, long n, long sample,
                    double& speed, const std::function<void(long done, long k)>& pace,
                    const std::function<void(double dt)>& after) {
  double closure = 0.0;
  for (long done = 0; done < n;) {
    const long k = std::min(sample, n - done);
    pace(done, k);
    const double t0 = solver.time();
    solver.cycle(k);
    const double dt = solver.time() - t0;
    closure += speed * dt;
    if (after) after(dt);
    rate.sample(solver.max_ratio());
    done += k;
  }
  return closure;
}

}  // namespace gbm::protocols
