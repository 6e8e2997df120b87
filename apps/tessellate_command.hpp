#pragma once
/// @file tessellate_command.hpp
/// `gbm tessellate`: builds the grains and zones of a scene's specimen, writes geometry.h5 and
/// geometry.xdmf, and returns a JSON summary.

#include <string>

#include "io/scene.hpp"

namespace gbm::apps {

/// Tessellates, regularises and zones the scene's specimen. Writes DIR/geometry.h5 (+ .xdmf)
/// unless `out_dir` is empty. Returns the JSON summary (one object, keys documented in README.md).
/// @throws InputError, GeometryError, std::runtime_error (writing).
std::string run_tessellate(const io::Scene& scene, const std::string& out_dir,
                           const std::string& build);

}  // namespace gbm::apps
