// Tests of io/json: the numbers and text of the JSON summaries.

#include <catch2/catch.hpp>

#include <limits>
#include <string>

#include "io/json.hpp"

using gbm::io::Json;
using gbm::io::json_number;
using gbm::io::json_text;

TEST_CASE("json_number rounds to 6 significant digits and never writes inf or nan", "[io][fast]") {
  CHECK(json_number(51.28829876).get<double>() == 51.2883);
  CHECK(json_number(-0.000123456789).get<double>() == -0.000123457);
  CHECK(json_number(std::numeric_limits<double>::infinity()).is_null());
  CHECK(json_number(-std::numeric_limits<double>::infinity()).is_null());
  CHECK(json_number(std::numeric_limits<double>::quiet_NaN()).is_null());
  CHECK(json_text(json_number(51.28829876)) == "51.2883\n");
}

TEST_CASE("json_text keeps the keys in order and writes valid JSON for any string", "[io][fast]") {
  Json j = Json::object();
  j["z"] = 1;
  j["a"] = std::string("q\"b\\s\nn\tt\0z\xff", 12);
  j["list"] =
      Json::array({json_number(1.5), json_number(std::numeric_limits<double>::quiet_NaN())});
  const std::string text = json_text(j);
  CHECK(text ==
        "{\n  \"z\": 1,\n  \"a\": \"q\\\"b\\\\s\\nn\\tt\\u0000z\xEF\xBF\xBD\",\n"
        "  \"list\": [\n    1.5,\n    null\n  ]\n}\n");
  CHECK(Json::parse(text).at("a").get<std::string>().size() == 14);
}
