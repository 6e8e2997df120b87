#pragma once
// Skipping a part of a test that cannot run on this machine (a tool that scripts/setup.sh installs
// is missing), visibly: Catch2 2.13 has no SKIP, so GBM_SKIP reports the reason as a warning and
// counts it, and the test binary's main prints the count at the end of the run. A skip never
// passes silently.

#include <catch2/catch.hpp>

namespace gbm::test {

/// The number of test parts skipped in this run of the test binary.
inline int& skipped_parts() {
  static int count = 0;
  return count;
}

}  // namespace gbm::test

#define GBM_SKIP(reason)            \
  do {                              \
    ++::gbm::test::skipped_parts(); \
    WARN("SKIPPED: " << reason);    \
  } while (false)
