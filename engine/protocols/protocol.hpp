#pragma once
/// @file protocol.hpp
/// What the laboratory protocols share: the observer that receives records, cracks and snapshots as
/// they are made (the app writes them to disk at once), the snapshot itself, and the ladder that
/// keeps the snapshots a test needs at fractions of a peak it does not know in advance.

#include <cstdint>
#include <functional>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/core/diagnostics.hpp"
#include "engine/model/model.hpp"
#include "engine/monitor/cracks.hpp"
#include "engine/protocols/adaptive_rate.hpp"
#include "engine/solver/solver.hpp"

namespace gbm {
struct StateBag;
}

namespace gbm::protocols {

/// The state of the specimen at one moment: positions, displacements, zone stress, cracks so far.
struct Snapshot {
  std::string name;   ///< e.g. "peak"
  std::string label;  ///< e.g. "100 % of peak"
  std::int64_t cycle = 0;
  double time = 0;
  double stress = 0;  ///< the test's stress measure then (Pa)
  std::vector<double> x, y, z, ux, uy, uz;
  std::vector<double> sxx, syy, szz, sxy, syz, szx;
  std::size_t cracks = 0;  ///< the first `cracks` entries of the catalogue existed then

  /// Copies the model's state now.
  static Snapshot take(const model::Model& m, std::int64_t cycle, double time, double stress,
                       std::size_t cracks);
  /// The snapshot in a checkpoint, under `key`.
  void save_state(StateBag& b, const std::string& key) const;
  static Snapshot load_state(const StateBag& b, const std::string& key);
  std::size_t bytes() const;
};

/// Receives a protocol's output as it is produced. Default implementations ignore it.
class Observer {
 public:
  virtual ~Observer() = default;
  /// One record, values in the order of the protocol's columns().
  virtual void record(std::span<const double> row) {}
  /// Cracks catalogued since the last call, in order.
  virtual void cracks(std::span<const monitor::Crack> fresh) {}
  /// A snapshot the test decided to keep, with the whole catalogue (the snapshot shows the first
  /// s.cracks entries).
  virtual void snapshot(const Snapshot& s, std::span<const monitor::Crack> catalogue) {}
  /// Asked where the protocol could continue from a checkpoint (a creep test: after every creep
  /// step): true to have checkpoint() called now. By default never.
  virtual bool checkpoint_due() { return false; }
  /// The protocol's whole state (with the model's and the solver's), to write atomically.
  virtual void checkpoint(const StateBag& state) {}
  /// Asked at the same places as checkpoint_due: a non-empty reason to end the run there (a
  /// signal: a scheduler's time limit, an interrupt), after a checkpoint, by throwing
  /// Interrupted with it. Across ranks every rank must give the same answer. By default never.
  virtual std::string stop_requested() { return {}; }
};

/// The run was asked to stop (Observer::stop_requested) where it could continue from its
/// checkpoint, which has just been written: what it measured so far stands, and a resume
/// finishes it.
class Interrupted : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Keeps snapshots on the rising branch of a test so that, once the peak is known, the ones nearest
/// given fractions of it are at hand. A rung is taken at a new running maximum at least `spacing`
/// x max above the last rung; rungs below min(fractions) x max - spacing x max can never be
/// needed again and are dropped. The peak snapshot is replaced at every new maximum.
class SnapshotLadder {
 public:
  SnapshotLadder(std::vector<double> fractions, double spacing = 0.05);
  /// Offers the state at a record with stress `stress`; copies the model only when needed.
  void offer(const model::Model& m, std::int64_t cycle, double time, double stress,
             std::size_t cracks);
  /// The kept snapshot nearest fraction f of the peak (pre-peak), or nullptr. f = 1 is the peak.
  const Snapshot* nearest(double fraction) const;
  double peak() const { return max_; }
  std::size_t bytes() const;
  /// The ladder's rungs and peak for a checkpoint, under `prefix`.
  void save_state(StateBag& b, const std::string& prefix) const;
  void load_state(const StateBag& b, const std::string& prefix);

 private:
  std::vector<double> fractions_;
  double spacing_;
  double max_ = 0;
  std::vector<Snapshot> rungs_;
  Snapshot peak_;
  bool have_peak_ = false;
};

/// The rate of one loading protocol over its records: fixed, or adaptive (AdaptiveRate).
class RateController {
 public:
  /// @param[in] fixed_rate the protocol's strain_rate, used when the rate is not adaptive
  /// @param[in] sub_contacts the model's sub-contacts (the crack rate's reference)
  RateController(const AdaptiveRate& spec, double fixed_rate, std::size_t sub_contacts);
  /// Strain rate the last update chose (1/s; per cycle in quasi-static mode).
  double rate() const { return rate_; }
  /// True for an adaptive rate.
  bool adaptive() const { return spec_.on; }
  /// Strain rate of the sample chunk ending `done` cycles into a record of `n` cycles: the
  /// previous record's rate moved towards rate() in equal steps (rate() itself when fixed).
  double rate_within(long done, long n) const;
  /// Cycles between calls to sample() within a record: the record itself when fixed.
  long sample_cycles(long record_interval) const;
  /// One ratio sample (the Eq. 9 ratio of a measuring cycle).
  void sample(double ratio);
  /// At a record of `cycles` cycles in which `new_cracks` sub-contacts broke: the mean of the
  /// ratio samples since the last record, and the rate from it and from the crack rate.
  void update(std::size_t new_cracks, long cycles);
  /// Mean of the samples of the last record (0 before the first).
  double mean_ratio() const { return last_mean_; }

  /// The controller's state for a checkpoint, under `prefix`.
  void save_state(StateBag& b, const std::string& prefix) const;
  void load_state(const StateBag& b, const std::string& prefix);

 private:
  AdaptiveRate spec_;
  double max_rate_;
  double sub_contacts_;
  double previous_;
  double rate_;
  double sum_ = 0;
  long samples_ = 0;
  double last_mean_ = 0;
};

/// The checks of an AdaptiveRate; none when it is off.
void check_adaptive(std::vector<Diagnostic>& d, const AdaptiveRate& a,
                    double displacement_per_cycle, long record_interval);

/// Adds a Diagnostic for `key` (value printed with %g) unless `ok`.
void check_value(std::vector<Diagnostic>& d, bool ok, const std::string& key, double value,
                 const std::string& unit, const std::string& range, const std::string& message);

/// The checks every loading protocol shares: the rate (strain rate, unless a displacement per cycle
/// > 0 is given), the stop fraction, the strain limit, the record interval and the cycle cap.
void check_loading(std::vector<Diagnostic>& d, double strain_rate, double displacement_per_cycle,
                   double stop_fraction, double strain_limit, long record_interval,
                   long max_cycles);

/// The same checks, and the adaptive rate's, for a loading protocol's spec (UcsSpec,
/// BrazilianSpec).
template <class LoadingSpec>
void check_loading(std::vector<Diagnostic>& d, const LoadingSpec& s) {
  check_loading(d, s.strain_rate, s.displacement_per_cycle, s.stop_fraction, s.strain_limit,
                s.record_interval, s.max_cycles);
  check_adaptive(d, s.adaptive, s.displacement_per_cycle, s.record_interval);
}

/// In quasi-static mode (dt = 1, rates per cycle): the fixed strain rate and an adaptive rate's
/// ceiling must not exceed max_quasi_static_rate. Throws InputError listing what does.
void check_quasi_static_rate(const AdaptiveRate& a, double strain_rate,
                             double displacement_per_cycle, bool quasi_static);

/// A percentage label, e.g. "50 % of peak".
std::string fraction_label(double fraction);

}  // namespace gbm::protocols
