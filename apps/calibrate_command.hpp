#pragma once
/// @file calibrate_command.hpp
/// `gbm calibrate`: searches the grain modulus, contact stiffnesses and contact strengths so that
/// a UCS scene and a Brazilian scene reach target E, UCS and Brazilian strength
/// (engine/protocols/calibration.hpp). Logs every run to DIR/calibration.csv as it goes and writes
/// the calibrated material as a scene fragment, DIR/material.toml. Returns a JSON summary.

#include <string>

#include "engine/protocols/calibration.hpp"
#include "io/scene.hpp"

namespace gbm::apps {

/// The material, specimens and protocol settings come from the two scenes (the UCS scene's
/// material is the starting point; the Brazilian scene's material is ignored).
/// @throws InputError, GeometryError, solver::SolverError, std::runtime_error (writing).
std::string run_calibrate(const io::Scene& ucs_scene, const io::Scene& brazilian_scene,
                          const protocols::CalibrationTargets& targets, int rounds,
                          const std::string& out_dir, int threads);

/// The [material.grain] and [material.contact] sections of a scene for `m`, in units.
std::string material_fragment(const model::Material& m, const std::string& comment);

}  // namespace gbm::apps
