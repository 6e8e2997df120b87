#pragma once
/// @file step_graph.hpp
/// The one place that knows the order of work within a mechanical cycle.
///
/// A cycle is a table of stages, each with a name, the work, and the sets of data it reads and
/// writes. Stage B depends on an earlier stage A when B reads what A writes, or writes what A reads
/// or writes; stages with no path between them may run concurrently, so two concurrent stages that
/// write the same data are rejected when the graph is built. The same table drives a serial
/// executor (table order) and a oneTBB flow graph (one continue_node per stage), and prints as DOT.

#include <cstddef>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace gbm::solver {

struct Stage {
  std::string name;
  std::function<void()> run;
  std::vector<std::string> reads;
  std::vector<std::string> writes;
  /// When set and false at the start of a cycle, the stage is skipped (its successors still run).
  std::function<bool()> active;
};

class StepGraph {
 public:
  /// Builds the dependency edges of `stages` (in table order).
  /// @throws std::logic_error when two stages that could run concurrently write the same data.
  explicit StepGraph(std::vector<Stage> stages);
  ~StepGraph();
  StepGraph(const StepGraph&) = delete;
  StepGraph& operator=(const StepGraph&) = delete;

  /// Runs one cycle in table order on the calling thread.
  void run_serial();
  /// Runs one cycle as a oneTBB flow graph (in the caller's task arena). Exceptions thrown by a
  /// stage are rethrown here after the graph has drained.
  void run_graph();

  /// Edges as pairs (from, to) of stage indices.
  const std::vector<std::pair<std::size_t, std::size_t>>& edges() const { return edges_; }
  const std::vector<Stage>& stages() const { return stages_; }
  /// Wall time (s) spent in each stage's work so far, in table order. Concurrent stages overlap,
  /// so the sum can exceed the elapsed time; skipped stages add nothing.
  const std::vector<double>& stage_seconds() const { return seconds_; }
  /// Times each stage ran (skipped ones excluded), in table order.
  const std::vector<long>& stage_runs() const { return runs_; }
  /// The graph in Graphviz DOT form.
  std::string dot() const;

 private:
  struct Flow;
  std::vector<Stage> stages_;
  std::vector<std::pair<std::size_t, std::size_t>> edges_;
  std::vector<double> seconds_;  // written only by the stage's own node, read after a cycle
  std::vector<long> runs_;
  std::unique_ptr<Flow> flow_;
  void run_stage(std::size_t i);
};

}  // namespace gbm::solver
