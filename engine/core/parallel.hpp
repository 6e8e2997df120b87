#pragma once
/// @file parallel.hpp
/// The one parallel loop of the engine: run a body once over each of a number of blocks, on an
/// Executor. Every parallel stage is written this way, so that a result never depends on the
/// thread count: a block writes only its own data (or its own slot of a per-block output that
/// the caller combines in block order), and which thread runs it changes nothing.
///
/// Executors: SerialExecutor (in order, on the calling thread), ThreadExecutor (std::thread
/// workers, each a contiguous run of blocks: geometry's, which may not use TBB) and the solver's
/// TBB executor (engine/solver/tbb_executor.hpp, work-stealing in the solver's task arena: the
/// only TBB in the engine, as DESIGN.md section 3 asks).

#include <algorithm>
#include <cstddef>
#include <exception>
#include <thread>
#include <vector>

namespace gbm::parallel {

/// A non-owning reference to a callable body(block), without allocation (the hot loops pass
/// lambdas here every cycle). The callable must outlive the call it is passed to.
class BlockBody {
 public:
  template <class F>
  BlockBody(const F& f)  // NOLINT: implicit, as a function parameter
      : object_(&f), call_([](const void* o, std::size_t b) { (*static_cast<const F*>(o))(b); }) {}
  void operator()(std::size_t block) const { call_(object_, block); }

 private:
  const void* object_;
  void (*call_)(const void*, std::size_t);
};

/// Runs a body over blocks.
class Executor {
 public:
  virtual ~Executor() = default;
  /// Runs body(b) once for each b in [0, blocks) and returns when all have run. An exception of
  /// a body is rethrown here (the first block's where several throw, on executors that keep
  /// running the others).
  virtual void run(std::size_t blocks, BlockBody body) const = 0;
};

/// In block order, on the calling thread.
class SerialExecutor final : public Executor {
 public:
  void run(std::size_t blocks, BlockBody body) const override {
    for (std::size_t b = 0; b < blocks; ++b) body(b);
  }
};

/// On up to `threads` std::threads (the calling one among them), each a contiguous run of blocks:
/// worker w of W runs blocks [blocks w / W, blocks (w + 1) / W).
class ThreadExecutor final : public Executor {
 public:
  explicit ThreadExecutor(int threads) : threads_(std::max(threads, 1)) {}
  void run(std::size_t blocks, BlockBody body) const override {
    const std::size_t workers = std::min<std::size_t>(static_cast<std::size_t>(threads_), blocks);
    if (workers <= 1) {
      SerialExecutor().run(blocks, body);
      return;
    }
    std::vector<std::exception_ptr> errors(workers);
    auto work = [&](std::size_t w) {
      try {
        for (std::size_t b = blocks * w / workers; b < blocks * (w + 1) / workers; ++b) body(b);
      } catch (...) {
        errors[w] = std::current_exception();
      }
    };
    std::vector<std::thread> pool;
    for (std::size_t w = 1; w < workers; ++w) pool.emplace_back(work, w);
    work(0);
    for (auto& t : pool) t.join();
    for (const auto& e : errors)
      if (e) std::rethrow_exception(e);
  }

 private:
  int threads_;
};

/// Runs body(b, begin, end) over the fixed blocks of `size` items of [first, n): block b holds
/// [first + b size, min(n, first + (b + 1) size)). The blocks depend on `size` only, never on the
/// executor or the thread count.
template <class Body>
void for_blocks(const Executor& e, std::size_t first, std::size_t n, std::size_t size,
                const Body& body) {
  const std::size_t count = n > first ? n - first : 0;
  const std::size_t blocks = (count + size - 1) / size;
  const auto block = [&](std::size_t b) {
    body(b, first + b * size, first + std::min(count, (b + 1) * size));
  };
  e.run(blocks, block);
}

}  // namespace gbm::parallel
