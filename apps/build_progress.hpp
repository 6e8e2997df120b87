#pragma once
/// @file build_progress.hpp
/// Progress of a long specimen build on standard error: one line per stage, from the first stage
/// that starts 2 s or more after the build began, at most one line every 2 s. A build that takes
/// less prints nothing.

#include <chrono>
#include <iostream>
#include <string>

#include <fmt/format.h>

namespace gbm::apps {

class BuildProgress {
 public:
  /// @param on false: print nothing
  /// @param what the specimen, e.g. "5300 grains"
  BuildProgress(bool on, std::string what) : on_(on), what_(std::move(what)) {}

  /// A stage starts ("morphology iteration 3/40", "cells", "regularisation", "zoning").
  void operator()(const std::string& stage) {
    if (!on_) return;
    const auto now = clock::now();
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    const double since = std::chrono::duration<double>(now - last_).count();
    if (elapsed < 2.0 || (printed_ && since < 2.0)) return;
    std::cerr << fmt::format("gbm: building the specimen ({}): {}, {:.0f} s\n", what_, stage,
                             elapsed)
              << std::flush;
    last_ = now;
    printed_ = true;
  }

 private:
  using clock = std::chrono::steady_clock;
  bool on_;
  std::string what_;
  clock::time_point start_ = clock::now();
  clock::time_point last_ = start_;
  bool printed_ = false;
};

}  // namespace gbm::apps
