#pragma once
/// @file run_command.hpp
/// `gbm run`: tessellates a scene's specimen, builds the model, runs the scene's laboratory test
/// ([protocol] kind: "ucs" or "brazilian") and writes the run folder as it goes (io/results.hpp):
/// results.h5, series.csv, snapshot_<name>.xdmf and, at the end, summary.json. Returns the
/// summary's JSON text.

#include <string>

#include "io/scene.hpp"

namespace gbm::apps {

/// @param threads overrides [solver] threads when >= 0
/// @param progress when true, prints one line per 20 records to stderr
/// @throws InputError, GeometryError, solver::SolverError, std::runtime_error (writing).
std::string run_scene(const io::Scene& scene, const std::string& out_dir, const std::string& build,
                      int threads, bool progress);

}  // namespace gbm::apps
