#pragma once
/// @file traffic.hpp
/// Counts the compulsory memory traffic of a pass from the columns its view names: every column it
/// reads counted once, every column it writes once, every column it reads and writes twice. A
/// column gathered through an index list counts once (its whole length): the pass touches each
/// entry at least once per cycle, and caches serve the repeats when the ids are local. This is a
/// lower bound on what a cycle moves between memory and the cores, derived from the same spans the
/// kernels run on (each pass's count_traffic lists exactly the columns its loops touch).

#include <cstddef>
#include <span>

namespace gbm::kernels {

struct Traffic {
  std::size_t bytes = 0;
  template <class T>
  void read(std::span<T> column) {
    bytes += column.size_bytes();
  }
  template <class T>
  void write(std::span<T> column) {
    bytes += column.size_bytes();
  }
  template <class T>
  void update(std::span<T> column) {
    bytes += 2 * column.size_bytes();
  }
};

}  // namespace gbm::kernels
