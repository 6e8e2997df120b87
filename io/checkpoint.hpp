#pragma once
/// @file checkpoint.hpp
/// A run's checkpoint on disk: DIR/checkpoint.h5, every column of a StateBag as a dataset of its
/// type (format "gbm-checkpoint-2"), written to a temporary file and renamed over the last one,
/// so that a run killed at any moment leaves either the previous checkpoint or the new one, whole.

#include <string>

#include "engine/core/state.hpp"

namespace gbm::io {

/// Writes `state`, and the columns of `extra` beside them, to `path` atomically (path.tmp, then
/// a rename). @throws std::runtime_error naming the path when writing fails.
void write_checkpoint(const std::string& path, const StateBag& state,
                      const StateBag* extra = nullptr);

/// Reads a checkpoint written by write_checkpoint.
/// @throws std::runtime_error naming the path when it is missing, unreadable or of another
///   format.
StateBag read_checkpoint(const std::string& path);

}  // namespace gbm::io
