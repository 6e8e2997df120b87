#pragma once
// Bit-for-bit equality of two columns, the check behind every "bit-identical at 1 and 2 threads"
// and "at 1, 2 and 3 ranks" test. Written once: an empty column has no data() to compare (memcmp
// of a null pointer is undefined even for zero bytes, and the sanitizer build says so).

#include <cstring>
#include <vector>

namespace gbm::test {

template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  if (a.size() != b.size()) return false;
  if (a.empty()) return true;
  return std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0;
}

}  // namespace gbm::test
