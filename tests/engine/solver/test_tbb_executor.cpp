// Tests of engine/solver/tbb_executor.hpp: the solver's TBB executor runs every block once at any
// arena size, and a per-block sum combined in block order is the serial one to the bit.

#include <catch2/catch.hpp>

#include <atomic>
#include <cmath>
#include <vector>

#include <tbb/task_arena.h>

#include "engine/solver/tbb_executor.hpp"

using namespace gbm;

TEST_CASE("The TBB executor runs every block once, bit-identical at 1 and 2 threads",
          "[parallel][solver][fast]") {
  const solver::detail::TbbExecutor tbb;
  constexpr std::size_t n = 100000, size = 2048;
  std::vector<double> x(n);
  for (std::size_t i = 0; i < n; ++i) x[i] = std::sin(0.001 * static_cast<double>(i));
  auto sum = [&](const parallel::Executor& e) {
    std::vector<double> partial((n + size - 1) / size, 0.0);
    std::vector<std::atomic<int>> runs(partial.size());
    parallel::for_blocks(e, 0, n, size, [&](std::size_t b, std::size_t begin, std::size_t end) {
      ++runs[b];
      for (std::size_t i = begin; i < end; ++i) partial[b] += x[i] * x[i];
    });
    for (const auto& r : runs) CHECK(r == 1);
    double total = 0.0;
    for (const double p : partial) total += p;
    return total;
  };
  const double serial = sum(parallel::SerialExecutor());
  for (const int threads : {1, 2}) {
    tbb::task_arena arena(threads);
    double parallel_sum = 0.0;
    arena.execute([&] { parallel_sum = sum(tbb); });
    CHECK(parallel_sum == serial);  // the same blocks, combined in the same order
  }
}
