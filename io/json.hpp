#pragma once
/// @file json.hpp
/// JSON output of the command line's summaries (summary.json, `gbm tessellate`, `gbm calibrate`),
/// written with nlohmann/json so that every string is escaped (quotes, backslashes, control
/// characters, NUL) and no number is written as `inf` or `nan`.

#include <string>

#include <nlohmann/json.hpp>

namespace gbm::io {

/// A JSON object that keeps its keys in insertion order.
using Json = nlohmann::ordered_json;

/// A double for a summary: rounded to 6 significant digits; null when not finite.
Json json_number(double value);

/// The text of `j`: indented by two spaces, invalid UTF-8 replaced (U+FFFD), ending in a newline.
std::string json_text(const Json& j);

}  // namespace gbm::io
