/// @file json.cpp
/// Numbers and text of the summaries' JSON.

#include "io/json.hpp"

#include <cmath>
#include <cstdlib>

#include <fmt/format.h>

namespace gbm::io {

Json json_number(double value) {
  if (!std::isfinite(value)) return nullptr;
  // The nearest double to the 6-digit decimal: nlohmann then writes its shortest form.
  return std::strtod(fmt::format("{:.6g}", value).c_str(), nullptr);
}

std::string json_text(const Json& j) {
  return j.dump(2, ' ', false, Json::error_handler_t::replace) + "\n";
}

}  // namespace gbm::io
