// Tests of engine/core/parallel.hpp: every executor runs each block once, for_blocks covers its
// range in fixed blocks whatever the executor, and a body's exception reaches the caller.

#include <catch2/catch.hpp>

#include <array>
#include <atomic>
#include <numeric>
#include <stdexcept>
#include <vector>

#include "engine/core/parallel.hpp"

using namespace gbm;

TEST_CASE("Each executor runs every block exactly once", "[parallel][fast]") {
  const parallel::SerialExecutor serial;
  const parallel::ThreadExecutor one(1), two(2), three(3), many(64);
  for (const parallel::Executor* e :
       std::vector<const parallel::Executor*>{&serial, &one, &two, &three, &many}) {
    for (const std::size_t blocks : {0u, 1u, 2u, 7u, 1000u}) {
      std::vector<std::atomic<int>> runs(blocks);
      e->run(blocks, [&](std::size_t b) { ++runs[b]; });
      for (std::size_t b = 0; b < blocks; ++b) CHECK(runs[b] == 1);
    }
  }
  // The serial executor keeps block order.
  std::vector<std::size_t> order;
  serial.run(5, [&](std::size_t b) { order.push_back(b); });
  CHECK(order == std::vector<std::size_t>{0, 1, 2, 3, 4});
}

TEST_CASE("for_blocks splits a range into the same fixed blocks on any executor",
          "[parallel][fast]") {
  const parallel::SerialExecutor serial;
  const parallel::ThreadExecutor three(3);
  for (const parallel::Executor* e : std::vector<const parallel::Executor*>{&serial, &three}) {
    // 10 items from 3 in blocks of 4: [3, 7), [7, 11), [11, 13).
    std::vector<std::array<std::size_t, 2>> blocks(3);
    std::vector<int> hits(13, 0);
    parallel::for_blocks(*e, 3, 13, 4, [&](std::size_t b, std::size_t begin, std::size_t end) {
      blocks[b] = {begin, end};
      for (std::size_t i = begin; i < end; ++i) ++hits[i];
    });
    CHECK(blocks[0] == std::array<std::size_t, 2>{3, 7});
    CHECK(blocks[1] == std::array<std::size_t, 2>{7, 11});
    CHECK(blocks[2] == std::array<std::size_t, 2>{11, 13});
    CHECK(std::accumulate(hits.begin(), hits.begin() + 3, 0) == 0);
    CHECK(std::accumulate(hits.begin() + 3, hits.end(), 0) == 10);
    // An empty range runs nothing.
    int calls = 0;
    parallel::for_blocks(*e, 5, 5, 4, [&](std::size_t, std::size_t, std::size_t) { ++calls; });
    parallel::for_blocks(*e, 6, 5, 4, [&](std::size_t, std::size_t, std::size_t) { ++calls; });
    CHECK(calls == 0);
  }
}

TEST_CASE("A body's exception reaches the caller after every worker has stopped",
          "[parallel][fast]") {
  const parallel::ThreadExecutor two(2);
  std::atomic<int> ran{0};
  CHECK_THROWS_WITH(two.run(100,
                            [&](std::size_t b) {
                              ++ran;
                              if (b == 10) throw std::runtime_error("block 10 failed");
                            }),
                    "block 10 failed");
  // The other worker ran its half; the failing one stopped at its failing block.
  CHECK(ran >= 50);
  CHECK(ran <= 61);
  CHECK_THROWS_AS(
      parallel::SerialExecutor().run(3, [](std::size_t) { throw std::invalid_argument("serial"); }),
      std::invalid_argument);
}
