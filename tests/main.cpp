// The test binary's main: Catch2's session, then the count of test parts skipped because a tool
// was missing (tests/support/skip.hpp), so that no skip passes silently.
#define CATCH_CONFIG_RUNNER
#include <catch2/catch.hpp>

#include <iostream>

#include "tests/support/skip.hpp"

int main(int argc, char* argv[]) {
  const int result = Catch::Session().run(argc, argv);
  if (gbm::test::skipped_parts() > 0)
    std::cerr << gbm::test::skipped_parts()
              << " test part(s) SKIPPED: a tool is missing (see the warnings above; "
                 "bash scripts/setup.sh installs them)\n";
  return result;
}
