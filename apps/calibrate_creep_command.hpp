#pragma once
/// @file calibrate_creep_command.hpp
/// `gbm calibrate creep`: fits the corrosion constants B1 and B2 (both modes) of a creep scene to
/// a laboratory's times to failure (engine/protocols/creep_calibration.hpp), with the event
/// integrator, whose times scale exactly as 1/B1. Logs every run to DIR/calibration-creep.csv as
/// it goes and writes the fitted constants as a scene fragment, DIR/corrosion.toml. Returns a
/// JSON summary.

#include <string>

#include "engine/protocols/creep_calibration.hpp"
#include "io/scene.hpp"

namespace gbm::apps {

/// @throws InputError (a scene that is not a creep test, impossible targets), GeometryError,
/// solver::SolverError, std::runtime_error (writing).
std::string run_calibrate_creep(const io::Scene& scene, const protocols::CreepCalibrationSpec& spec,
                                const std::string& out_dir, int threads);

}  // namespace gbm::apps
