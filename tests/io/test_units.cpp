#include <cmath>
#include <numbers>
#include <string>

#include <catch2/catch.hpp>

#include "io/units.hpp"

namespace {

using gbm::io::Dimension;
using gbm::io::parse_quantity;
using gbm::io::parse_unit;
using gbm::io::ParsedQuantity;
namespace dimensions = gbm::io::dimensions;

/// Parses `text`, requires success and returns the result.
ParsedQuantity parsed(const std::string& text) {
  INFO("quantity: " << text);
  const ParsedQuantity q = parse_quantity(text);
  INFO("error: " << q.error);
  REQUIRE(q.ok());
  return q;
}

}  // namespace

TEST_CASE("parse_quantity converts the scene examples to SI", "[io][fast]") {
  struct Case {
    const char* text;
    double value;
    Dimension dimension;
  };
  const Case cases[] = {
      {"50 mm", 0.05, dimensions::length},
      {"40 GPa/mm", 4.0e13, dimensions::stiffness_per_area},
      {"27 deg", 0.4712389, dimensions::angle},
      {"1e4 s", 1.0e4, dimensions::time},
      {"2188 kg/m3", 2188.0, dimensions::density},
      {"7.6 MPa", 7.6e6, dimensions::pressure},
      {"1 h", 3600.0, dimensions::time},
      {"0.5", 0.5, dimensions::dimensionless},
  };
  for (const auto& c : cases) {
    const ParsedQuantity q = parsed(c.text);
    INFO("quantity: " << c.text);
    CHECK(q.value == Approx(c.value).epsilon(1e-7));
    CHECK(q.dimension == c.dimension);
  }
  CHECK(parsed("40 GPa/mm").dimension == Dimension{-2, 1, -2, 0});
  CHECK(parsed("27 deg").value == Approx(27.0 * std::numbers::pi / 180.0));
}

TEST_CASE("parse_quantity reads plain numbers as dimensionless", "[io][fast]") {
  for (const auto& [text, value] :
       {std::pair{"50", 50.0}, std::pair{"1e4", 1e4}, std::pair{"-3.5", -3.5}, std::pair{"+2", 2.0},
        std::pair{".25", 0.25}, std::pair{"  7  ", 7.0}}) {
    const ParsedQuantity q = parsed(text);
    CHECK(q.value == Approx(value));
    CHECK(q.dimension == dimensions::dimensionless);
    CHECK_FALSE(q.has_unit);
  }
  CHECK(parsed("5 mm").has_unit);
}

TEST_CASE("parse_quantity tells metre from the milli prefix", "[io][fast]") {
  CHECK(parsed("1 m").value == Approx(1.0));
  CHECK(parsed("1 m").dimension == dimensions::length);
  CHECK(parsed("2 m3").value == Approx(2.0));
  CHECK(parsed("2 m3").dimension == dimensions::volume);
  CHECK(parsed("1 mm").value == Approx(1e-3));
  CHECK(parsed("3 mm2").value == Approx(3e-6));
  CHECK(parsed("3 mm2").dimension == dimensions::area);
  CHECK(parsed("1 ms").value == Approx(1e-3));
  CHECK(parsed("1 ms").dimension == dimensions::time);
  CHECK(parsed("1 min").value == Approx(60.0));
  CHECK(parsed("1 min").dimension == dimensions::time);
  CHECK(parsed("1 mPa").value == Approx(1e-3));
  CHECK(parsed("1 mPa").dimension == dimensions::pressure);
  CHECK(parsed("1 Pa").value == Approx(1.0));
  CHECK(parsed("1 Pa").dimension == dimensions::pressure);
  CHECK(parsed("1 mrad").dimension == dimensions::angle);
  CHECK(parsed("1 mrad").value == Approx(1e-3));
}

TEST_CASE("parse_quantity handles prefixes, products, quotients and powers", "[io][fast]") {
  CHECK(parsed("50mm").value == Approx(0.05));
  CHECK(parsed("1 \xC2\xB5m").value == Approx(1e-6));  // micro sign
  CHECK(parsed("1 \xCE\xBCm").value == Approx(1e-6));  // Greek mu
  CHECK(parsed("1 um").value == Approx(1e-6));
  CHECK(parsed("2 cm").value == Approx(0.02));
  CHECK(parsed("3 nm").value == Approx(3e-9));
  CHECK(parsed("4 pm").value == Approx(4e-12));
  CHECK(parsed("1 Tm").value == Approx(1e12));
  CHECK(parsed("1 kg").value == Approx(1.0));
  CHECK(parsed("1 kg").dimension == dimensions::mass);
  CHECK(parsed("1 g").value == Approx(1e-3));
  CHECK(parsed("1 d").value == Approx(86400.0));
  CHECK(parsed("2 kN").value == Approx(2000.0));
  CHECK(parsed("2 kN").dimension == dimensions::force);
  CHECK(parsed("3 MJ").dimension == dimensions::energy);
  CHECK(parsed("5 N*m").dimension == dimensions::energy);
  CHECK(parsed("5 N.m").dimension == dimensions::energy);
  CHECK(parsed("5 N\xC2\xB7m").dimension == dimensions::energy);  // middle dot
  CHECK(parsed("1 kg*m^-1*s^-2").dimension == dimensions::pressure);
  CHECK_FALSE(parse_quantity("1 kg m^-1").ok());  // a space is not a product
  CHECK(parsed("6 kg/m^3").dimension == dimensions::density);
  CHECK(parsed("6 kg/m\xC2\xB3").dimension == dimensions::density);  // superscript three
  CHECK(parsed("4 m^+2").dimension == dimensions::area);
  CHECK(parsed("5 GPa / mm").value == Approx(5e12));
  CHECK(parsed("2 1/s").dimension == dimensions::rate);
  CHECK(parsed("2 1/s").value == Approx(2.0));
  CHECK(parsed("3 m/s").dimension == dimensions::velocity);
  CHECK(parsed("1 J/(kg*s)").dimension == Dimension{2, 0, -3, 0});
  CHECK(parsed("2 (mm)^2").value == Approx(2e-6));
  CHECK(parsed("1 GPa/mm").value == Approx(1e12));
  CHECK(parsed("27\xC2\xB0").value == Approx(0.4712389));  // degree sign
}

TEST_CASE("parse_unit gives the SI value of one unit", "[io][fast]") {
  const ParsedQuantity mm = parse_unit("mm");
  REQUIRE(mm.ok());
  CHECK(mm.value == Approx(1e-3));
  CHECK(mm.dimension == dimensions::length);
  const ParsedQuantity stiffness = parse_unit("GPa/mm");
  REQUIRE(stiffness.ok());
  CHECK(stiffness.value == Approx(1e12));
  CHECK(stiffness.dimension == dimensions::stiffness_per_area);
  CHECK_FALSE(parse_unit("").ok());
  CHECK_FALSE(parse_unit("5 mm").ok());
}

TEST_CASE("parse_quantity rejects unknown units, naming the token", "[io][fast]") {
  for (const char* text : {"3 furlong", "1 PPa", "2 mmm", "1 md", "1 W", "1 kdeg", "1 Gh"}) {
    INFO("quantity: " << text);
    const ParsedQuantity q = parse_quantity(text);
    REQUIRE_FALSE(q.ok());
    CHECK_THAT(q.error, Catch::Contains("unknown unit"));
    const std::string token = std::string(text).substr(std::string(text).find(' ') + 1);
    CHECK_THAT(q.error, Catch::Contains("\"" + token + "\""));
  }
}

TEST_CASE("parse_quantity rejects malformed strings", "[io][fast]") {
  struct Case {
    const char* text;
    const char* token;
  };
  const Case cases[] = {
      {"", "empty"},
      {"   ", "empty"},
      {"mm", "\"mm\""},
      {"abc", "\"abc\""},
      {"inf", "\"inf\""},
      {"nan m", "\"nan m\""},
      {"5 mm extra", "\"extra\""},
      {"5 mm^", "\"mm^\""},
      {"5 mm^x", "\"mm^\""},
      {"5 m^99", "\"99\""},
      {"5 m/", "\"/\""},
      {"5 /s", "\"/\""},
      {"5 m/(s", "\")\""},
      {"1e400 m", "\"1e400\""},
      {"5 m_s", "\"_s\""},
      {"5 ^2", "\"^\""},
  };
  for (const auto& c : cases) {
    INFO("quantity: \"" << c.text << "\"");
    const ParsedQuantity q = parse_quantity(c.text);
    REQUIRE_FALSE(q.ok());
    CHECK_THAT(q.error, Catch::Contains(c.token));
  }
}

TEST_CASE("a quantity of the wrong dimension is detectable", "[io][fast]") {
  CHECK(parsed("27 mm").dimension != dimensions::angle);
  CHECK(parsed("7.6 MPa").dimension != dimensions::stiffness_per_area);
  CHECK(parsed("40 GPa/m").dimension != dimensions::pressure);
}

TEST_CASE("dimension_name and si_unit describe dimensions", "[io][fast]") {
  using gbm::io::dimension_name;
  using gbm::io::si_unit;
  CHECK(dimension_name(dimensions::length) == "length (m)");
  CHECK(dimension_name(dimensions::pressure) == "pressure (Pa)");
  CHECK(dimension_name(dimensions::stiffness_per_area) == "stiffness per area (Pa/m)");
  CHECK(dimension_name(dimensions::density) == "density (kg/m3)");
  CHECK(dimension_name(dimensions::angle) == "angle (rad, deg)");
  CHECK(dimension_name(dimensions::time) == "time (s)");
  CHECK(dimension_name(dimensions::dimensionless) == "dimensionless");
  CHECK(dimension_name(Dimension{-1, 1, -1, 0}) == "kg*m^-1*s^-1");

  // Every SI unit written by si_unit reads back as one unit of its dimension.
  for (const Dimension d :
       {dimensions::length, dimensions::mass, dimensions::time, dimensions::angle,
        dimensions::pressure, dimensions::stiffness_per_area, dimensions::density,
        dimensions::force, dimensions::rate, Dimension{-1, 1, -1, 0}, Dimension{1, 0, 0, -2}}) {
    INFO("unit: " << si_unit(d));
    const ParsedQuantity q = parse_unit(si_unit(d));
    REQUIRE(q.ok());
    CHECK(q.value == Approx(1.0));
    CHECK(q.dimension == d);
  }
  CHECK(si_unit(dimensions::dimensionless).empty());
}

TEST_CASE("parse_quantity bounds its nesting, its powers and its size", "[io][fast]") {
  // 1e5 nested parentheses once overflowed the stack; 16 levels are read, 17 are refused.
  const std::string deep = "5 " + std::string(100000, '(') + "mm" + std::string(100000, ')');
  ParsedQuantity q = parse_quantity(deep);
  REQUIRE_FALSE(q.ok());
  CHECK_THAT(q.error, Catch::Contains("nested deeper than 16"));
  const std::string sixteen = "5 " + std::string(16, '(') + "mm" + std::string(16, ')');
  CHECK(parse_quantity(sixteen).ok());
  CHECK(parse_quantity(sixteen).value == Approx(5e-3));
  CHECK_FALSE(parse_quantity("5 " + std::string(17, '(') + "mm" + std::string(17, ')')).ok());
  // Powers of powers once wrapped around an int until a length came out.
  std::string wrap = "50 " + std::string(9, '(') + "m";
  for (int k = 0; k < 9; ++k) wrap += ")^12";
  q = parse_quantity(wrap);
  REQUIRE_FALSE(q.ok());
  CHECK_THAT(q.error, Catch::Contains("powers are out of range"));
  CHECK_FALSE(parse_quantity("1 (m^12)^3").ok());  // m^36
  CHECK(parse_quantity("1 (m^12)^2").ok());        // m^24, the largest accepted
  CHECK(parse_quantity("1 (m^12)^2").dimension == (Dimension{24, 0, 0, 0}));
  // A unit whose size leaves the doubles.
  q = parse_quantity("1 ((TPa^12)^12)");
  REQUIRE_FALSE(q.ok());
  CHECK_THAT(q.error, Catch::Contains("out of range"));
}

TEST_CASE("a unit that cancels is dimensionless, not the key's dimension", "[io][fast]") {
  for (const char* text : {"0.01 1", "10 mm/m", "0.01 m^0", "13 GPa/Pa", "0.47 m/m"}) {
    INFO(text);
    const ParsedQuantity q = parse_quantity(text);
    REQUIRE(q.ok());
    CHECK(q.has_unit);
    CHECK(q.dimension == dimensions::dimensionless);
  }
}
