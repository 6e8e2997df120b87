#pragma once
/// @file calibrate_creep_command.hpp
/// `gbm calibrate creep`: fits the corrosion constants B1 and B2 (both modes) of a creep scene to
/// a laboratory's times to failure (engine/protocols/creep_calibration.hpp), with the event
/// integrator, whose times scale exactly as 1/B1. Each evaluation (a value of B2) runs every level
/// as a `gbm run` of the scene with the constants set, in DIR/runs/eNN-LL/: here, as child
/// processes at once (apps/batch.hpp), or with --slurm as the tasks of a Slurm job array that it
/// submits and waits for (docs/slurm.md). A level whose folder holds the same scene and its
/// summary.json is not run again, so an interrupted calibration, run again, resumes. Logs every
/// run to DIR/calibration-creep.csv as it goes and writes the fitted constants as a scene
/// fragment, DIR/corrosion.toml. Returns a JSON summary (also DIR/summary.json).

#include <string>

#include "apps/slurm.hpp"
#include "engine/protocols/creep_calibration.hpp"
#include "io/scene.hpp"

namespace gbm::apps {

struct CreepCalibrationJob {
  io::Scene scene;         ///< the creep scene, parsed
  std::string scene_text;  ///< its text, which each level's scene edits
  std::string out_dir = "out/calibration-creep";
  int threads = 0;     ///< threads in all here (0: the machine's)
  SlurmOptions slurm;  ///< --slurm: the levels go to Slurm
  std::string exe;     ///< this gbm executable: the levels are its `run` subcommand
};

/// @throws InputError (a scene that is not a creep test, or that cannot take the constants;
/// impossible targets), std::runtime_error (writing, a run that failed).
std::string run_calibrate_creep(const CreepCalibrationJob& job,
                                const protocols::CreepCalibrationSpec& spec);

}  // namespace gbm::apps
