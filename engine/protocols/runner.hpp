#pragma once
/// @file runner.hpp
/// The runner every laboratory protocol is written against. It owns what all tests share:
/// - the records (one vector per column), and the observer that receives each as it is made;
/// - the crack catalogue, and the cracks handed to the observer with each record;
/// - the snapshots handed to the observer, and those kept to be written again on resuming;
/// - the checkpoint: the model, the solver, the protocol's parts (a rate controller, a servo, the
///   creep integrator), the catalogue, the records, the kept snapshots and the protocol's own
///   state, a struct whose fields are written by name ("protocol.state.<field>").
/// A protocol supplies its boundary conditions (it builds the solver), its drive, one step (a
/// record of cycles, or a creep step) that returns why it stops, and its state struct. The loop
/// is Runner::run: a step, then a checkpoint when the observer wants one, until a step stops.
/// tests/engine/protocols/test_runner.cpp writes a small protocol this way.
///
/// A protocol's state struct names its fields once, for saving and loading alike:
///
///     struct State {
///       double peak = 0;
///       long relaxations = 0;
///       template <class Self, class V> static void fields(Self& s, V&& v) {
///         v("peak", s.peak);
///         v("relaxations", s.relaxations);
///       }
///     };
///
/// Fields are double, bool or integers; an integer or bool is written as a 64-bit integer.

#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <type_traits>
#include <vector>

#include "engine/core/state.hpp"
#include "engine/model/model.hpp"
#include "engine/monitor/cracks.hpp"
#include "engine/protocols/protocol.hpp"
#include "engine/solver/solver.hpp"

namespace gbm::protocols {

/// The prefix of a protocol's named state in a checkpoint.
inline constexpr const char* state_prefix = "protocol.state.";

/// Writes the fields of `s` (S::fields) to `b` by name, under state_prefix.
template <class S>
void save_fields(StateBag& b, const S& s) {
  S::fields(s, [&b](const char* name, const auto& value) {
    using T = std::remove_cvref_t<decltype(value)>;
    if constexpr (std::is_floating_point_v<T>)
      b.put_scalar(std::string(state_prefix) + name, static_cast<double>(value));
    else
      b.put_int(std::string(state_prefix) + name, static_cast<std::int64_t>(value));
  });
}

/// Reads the fields of `s` from `b`, by name. @throws std::runtime_error naming a missing one.
template <class S>
void load_fields(const StateBag& b, S& s) {
  S::fields(s, [&b](const char* name, auto& value) {
    using T = std::remove_cvref_t<decltype(value)>;
    const std::string key = std::string(state_prefix) + name;
    if constexpr (std::is_floating_point_v<T>)
      value = static_cast<T>(b.scalar(key));
    else if constexpr (std::is_same_v<T, bool>)
      value = b.integer(key) != 0;
    else
      value = static_cast<T>(b.integer(key));
  });
}

/// One piece of a protocol's state with its own save_state and load_state.
struct Part {
  std::function<void(StateBag&)> save;
  std::function<void(const StateBag&)> load;
};

/// A part from an object with save_state(StateBag&) const and load_state(const StateBag&).
template <class T>
Part part_of(T& object) {
  return {[&object](StateBag& b) { object.save_state(b); },
          [&object](const StateBag& b) { object.load_state(b); }};
}

/// A part from an object whose save_state and load_state take a key prefix.
template <class T>
Part part_of(T& object, std::string prefix) {
  return {[&object, prefix](StateBag& b) { object.save_state(b, prefix); },
          [&object, prefix](const StateBag& b) { object.load_state(b, prefix); }};
}

class Runner {
 public:
  /// @param[in] columns the number of record columns
  Runner(model::Model& m, solver::Solver& solver, Observer& observer, std::size_t columns);

  model::Model& model() { return m_; }
  solver::Solver& solver() { return solver_; }
  const monitor::CrackCatalogue& catalogue() const { return catalogue_; }
  /// The records so far, one vector per column.
  const std::vector<std::vector<double>>& series() const { return series_; }
  std::span<const double> column(std::size_t k) const { return series_[k]; }

  /// Catalogues the sub-contacts broken since the last call (at axial strain `strain`).
  /// @return how many
  std::size_t catalogue_cracks(double strain);
  /// Appends `row` to the records, and hands the observer the cracks catalogued since the last
  /// record, then the row.
  void record(std::span<const double> row);

  /// The model now, with the test's stress measure and the cracks so far.
  Snapshot take(double stress) const;
  /// Hands `s` to the observer with the whole catalogue. A kept snapshot is saved with the
  /// checkpoints and written again on resuming.
  void snapshot(Snapshot s, bool keep);

  /// Adds a part to the checkpoint. On resuming parts are loaded in order, after the model and
  /// before the solver (the creep integrator's may turn the local relaxation on).
  void add_part(Part p) { parts_.push_back(std::move(p)); }

  /// Calls `step` until it returns a stop reason (a non-empty string), with a checkpoint of
  /// `state` after every step that did not stop, when the observer wants one or asks the run to
  /// stop. @return the stop reason. @throws Interrupted, after that checkpoint, when the
  /// observer asks the run to stop.
  template <class S>
  std::string run(const std::function<std::string()>& step, const S& state) {
    for (;;) {
      std::string why = step();
      if (!why.empty()) return why;
      const std::string stop = observer_.stop_requested();
      if (!stop.empty() || observer_.checkpoint_due()) {
        StateBag b = save_common();
        save_fields(b, state);
        observer_.checkpoint(b);
      }
      if (!stop.empty()) throw Interrupted(stop);
    }
  }

  /// Continues from checkpoint `b`: every state as it was then, `state` included, and the records,
  /// cracks and kept snapshots so far written again to the observer (into a fresh run folder).
  template <class S>
  void resume(const StateBag& b, S& state) {
    load_fields(b, state);
    load_common(b);
  }

 private:
  StateBag save_common() const;
  void load_common(const StateBag& b);

  model::Model& m_;
  solver::Solver& solver_;
  Observer& observer_;
  monitor::CrackCatalogue catalogue_;
  std::vector<std::vector<double>> series_;
  std::size_t reported_ = 0;    ///< cracks handed to the observer
  std::vector<Snapshot> kept_;  ///< snapshots written again on resuming
  std::vector<Part> parts_;
};

/// Cycles one record of `n` cycles in chunks of `sample`: before each chunk `pace(done, k)` may
/// set the drive (and `speed`, the closure speed in force), after it the Eq. 9 ratio is sampled
/// and `after(dt)` told the chunk's time. @return the closure over the record: the sum of speed x
/// time over the chunks (m)
double cycle_record(solver::Solver& solver, RateController& rate, long n, long sample,
                    double& speed, const std::function<void(long done, long k)>& pace,
                    const std::function<void(double dt)>& after = {});

}  // namespace gbm::protocols
