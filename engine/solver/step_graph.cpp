/// @file step_graph.cpp
/// Dependency edges from read/write sets, the serial executor and the oneTBB flow graph.

#include "engine/solver/step_graph.hpp"

#include <algorithm>
#include <chrono>
#include <exception>
#include <mutex>
#include <sstream>
#include <stdexcept>

#include <tbb/flow_graph.h>

namespace gbm::solver {

namespace {

bool intersects(const std::vector<std::string>& a, const std::vector<std::string>& b) {
  for (const auto& x : a) {
    if (std::find(b.begin(), b.end(), x) != b.end()) return true;
  }
  return false;
}

}  // namespace

struct StepGraph::Flow {
  tbb::flow::graph graph;
  tbb::flow::broadcast_node<tbb::flow::continue_msg> start{graph};
  std::vector<std::unique_ptr<tbb::flow::continue_node<tbb::flow::continue_msg>>> nodes;
  std::mutex error_mutex;
  std::exception_ptr error;
};

StepGraph::StepGraph(std::vector<Stage> stages) : stages_(std::move(stages)) {
  const std::size_t n = stages_.size();
  // Direct dependencies.
  std::vector<std::vector<bool>> depends(n, std::vector<bool>(n, false));
  for (std::size_t b = 0; b < n; ++b) {
    for (std::size_t a = 0; a < b; ++a) {
      const Stage& sa = stages_[a];
      const Stage& sb = stages_[b];
      if (intersects(sb.reads, sa.writes) || intersects(sb.writes, sa.reads) ||
          intersects(sb.writes, sa.writes)) {
        depends[b][a] = true;
      }
    }
  }
  // Transitive closure, then keep only the edges not implied by others (a clean graph).
  std::vector<std::vector<bool>> reach = depends;
  for (std::size_t k = 0; k < n; ++k) {
    for (std::size_t b = 0; b < n; ++b) {
      if (!reach[b][k]) continue;
      for (std::size_t a = 0; a < n; ++a) {
        if (reach[k][a]) reach[b][a] = true;
      }
    }
  }
  for (std::size_t b = 0; b < n; ++b) {
    for (std::size_t a = 0; a < b; ++a) {
      if (!depends[b][a]) continue;
      bool implied = false;
      for (std::size_t k = a + 1; k < b && !implied; ++k) implied = reach[b][k] && reach[k][a];
      if (!implied) edges_.emplace_back(a, b);
    }
  }
  // Concurrent stages (no path either way) must not write the same data. By construction two
  // stages that write the same data depend on each other, so this guards the table's invariants.
  for (std::size_t b = 0; b < n; ++b) {
    for (std::size_t a = 0; a < b; ++a) {
      if (!reach[b][a] && intersects(stages_[a].writes, stages_[b].writes)) {
        throw std::logic_error("stages " + stages_[a].name + " and " + stages_[b].name +
                               " both write the same data");
      }
    }
  }
  seconds_.assign(n, 0.0);
  runs_.assign(n, 0);
  flow_ = std::make_unique<Flow>();
  for (std::size_t i = 0; i < n; ++i) {
    Flow* flow = flow_.get();
    flow_->nodes.push_back(std::make_unique<tbb::flow::continue_node<tbb::flow::continue_msg>>(
        flow_->graph, [this, i, flow](const tbb::flow::continue_msg&) {
          try {
            run_stage(i);
          } catch (...) {
            std::lock_guard<std::mutex> lock(flow->error_mutex);
            if (!flow->error) flow->error = std::current_exception();
          }
          return tbb::flow::continue_msg();
        }));
  }
  std::vector<bool> has_predecessor(n, false);
  for (const auto& [a, b] : edges_) {
    tbb::flow::make_edge(*flow_->nodes[a], *flow_->nodes[b]);
    has_predecessor[b] = true;
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (!has_predecessor[i]) tbb::flow::make_edge(flow_->start, *flow_->nodes[i]);
  }
}

StepGraph::~StepGraph() = default;

void StepGraph::run_stage(std::size_t i) {
  Stage& stage = stages_[i];
  if (stage.active && !stage.active()) return;
  const auto start = std::chrono::steady_clock::now();
  stage.run();
  seconds_[i] += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ++runs_[i];
}

void StepGraph::run_serial() {
  for (std::size_t i = 0; i < stages_.size(); ++i) run_stage(i);
}

void StepGraph::run_graph() {
  flow_->start.try_put(tbb::flow::continue_msg());
  flow_->graph.wait_for_all();
  if (flow_->error) {
    std::exception_ptr error = flow_->error;
    flow_->error = nullptr;
    std::rethrow_exception(error);
  }
}

std::string StepGraph::dot() const {
  std::ostringstream s;
  s << "digraph cycle {\n  rankdir=TB;\n";
  for (std::size_t i = 0; i < stages_.size(); ++i)
    s << "  s" << i << " [label=\"" << stages_[i].name << "\"];\n";
  for (const auto& [a, b] : edges_) s << "  s" << a << " -> s" << b << ";\n";
  s << "}\n";
  return s.str();
}

}  // namespace gbm::solver
