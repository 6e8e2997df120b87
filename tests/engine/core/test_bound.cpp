// Tests of engine/core/bound.hpp: an interval's ends, and the engine's check naming the key, the
// value (in its display unit), the unit and the range.

#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <vector>

#include "engine/core/bound.hpp"
#include "engine/model/material.hpp"

using namespace gbm;

TEST_CASE("An interval holds its inclusive ends, not its open ones, and never NaN",
          "[bound][fast]") {
  constexpr Interval open_closed{.lower = 0.0, .lower_inclusive = false, .upper = 1.0};
  CHECK_FALSE(open_closed.contains(0.0));
  CHECK(open_closed.contains(1e-300));
  CHECK(open_closed.contains(1.0));
  CHECK_FALSE(open_closed.contains(std::nextafter(1.0, 2.0)));
  CHECK_FALSE(open_closed.contains(std::nan("")));
  constexpr Interval everything{};
  CHECK(everything.contains(-1e308));
  CHECK(everything.contains(std::numeric_limits<double>::infinity()));
  CHECK_FALSE(everything.contains(std::nan("")));
}

TEST_CASE("check names the key, the value in its display unit, the unit and the range",
          "[bound][fast]") {
  std::vector<Diagnostic> d;
  check(d, model::bounds::grain_young, 13e9);
  CHECK(d.empty());
  check(d, model::bounds::grain_young, 2e14);
  REQUIRE(d.size() == 1);
  CHECK(d[0].key == "material.grain.young");
  CHECK(d[0].value == "2e+14");
  CHECK(d[0].unit == "pressure (Pa)");
  CHECK(d[0].range == "> 0 and <= 1e14 Pa");
  CHECK_THAT(d[0].message, Catch::Contains("the grain Young's modulus"));
  // An angle is stored in radians and shown in degrees.
  check(d, model::bounds::friction, std::numbers::pi / 2);
  REQUIRE(d.size() == 2);
  CHECK(d[1].value == "90");
  CHECK(d[1].unit == "deg");
}
