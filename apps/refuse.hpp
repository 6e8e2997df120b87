#pragma once
/// @file refuse.hpp
/// The one way the commands refuse an option: an InputError naming the command, the option, its
/// value and the accepted range (exit code 2, before anything runs).

#include <string>

#include "engine/core/diagnostics.hpp"

namespace gbm::apps {

[[noreturn]] inline void refuse_option(const std::string& command, const std::string& key,
                                       const std::string& value, const std::string& range,
                                       const std::string& message) {
  throw InputError(Diagnostic{command, 0, 0, key, value, "", range, message});
}

}  // namespace gbm::apps
