#pragma once
/// @file calibrate_command.hpp
/// `gbm calibrate`: searches the grain modulus, contact stiffnesses and contact strengths so that
/// a UCS scene and a Brazilian scene reach target E, UCS and Brazilian strength
/// (engine/protocols/calibration.hpp), on small specimens first and on the full ones last. Logs
/// every run to DIR/calibration.csv as it goes and writes the calibrated material as a scene
/// fragment, DIR/material.toml. Returns a JSON summary.

#include <string>
#include <vector>

#include "engine/protocols/calibration.hpp"
#include "io/scene.hpp"

namespace gbm::apps {

/// One stage of the calibration: a UCS scene and a Brazilian scene (their specimens and protocol
/// settings; their materials are ignored except the first stage's UCS scene's, the start).
struct CalibrationStage {
  std::string name;  ///< "small", "full": the `stage` column of calibration.csv
  io::Scene ucs;
  io::Scene brazilian;
};

/// Runs the stages in order, each from the material the previous one reached (the first from its
/// UCS scene's material): small specimens first, the full ones last. Logs every run to
/// DIR/calibration.csv as it goes, writes DIR/material-<stage>.toml after each stage and
/// DIR/material.toml (the last stage's) at the end. Returns the JSON summary.
/// @throws InputError (a scene of the wrong kind, no stage), GeometryError, solver::SolverError,
/// std::runtime_error (writing).
std::string run_calibrate(const std::vector<CalibrationStage>& stages,
                          const protocols::CalibrationTargets& targets, int rounds,
                          const std::string& out_dir, int threads);

/// The [material.grain] and [material.contact] sections of a scene for `m`, in units, and its
/// [minerals] with every mineral and interface in a mineral specimen.
std::string material_fragment(const model::Material& m, const std::string& comment);

}  // namespace gbm::apps
