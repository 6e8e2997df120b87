#pragma once
/// @file tbb_executor.hpp
/// The solver's parallel::Executor: oneTBB's work-stealing parallel_for over the blocks, one
/// block a task, in the task arena of the calling thread (the solver runs its cycle in its own).
/// The only place the engine's parallel loops meet TBB (engine/core/parallel.hpp).

#include <tbb/parallel_for.h>

#include "engine/core/parallel.hpp"

namespace gbm::solver::detail {

class TbbExecutor final : public parallel::Executor {
 public:
  void run(std::size_t blocks, parallel::BlockBody body) const override {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, blocks, 1),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                        for (std::size_t b = r.begin(); b < r.end(); ++b) body(b);
                      });
  }
};

}  // namespace gbm::solver::detail
