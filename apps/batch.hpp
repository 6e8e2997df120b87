#pragma once
/// @file batch.hpp
/// One batch of `gbm run`s that a command waits for before its next step: the evaluations of
/// `gbm calibrate creep` (every level of one B2). Here, as child processes (jobs.hpp); with
/// --slurm, as the tasks of a Slurm job array (slurm.hpp) that the command submits with
/// `sbatch --wait`. Either way a run that has ended (run_ended: its summary.json, not an
/// interrupted one's) is not run again, so a command that was interrupted, run again, goes
/// through its finished runs at once.

#include <filesystem>
#include <string>
#include <vector>

#include "apps/slurm.hpp"

namespace gbm::apps {

struct Batch {
  std::filesystem::path dir;  ///< the command's folder (DIR/slurm holds the array)
  std::string job_name;       ///< the array's --job-name
  std::string comment;        ///< the array script's first comment line
  int threads = 1;            ///< threads in all, here
  SlurmOptions slurm;         ///< --slurm: the runs go to Slurm
};

/// Runs every folder of `runs` (each with its scene.toml) whose run has not ended, resuming one
/// with a checkpoint.h5, and returns when all have ended. Here, the runs go as many at a time as
/// keep `threads` busy, `threads / runs` each; on Slurm, `runs` are the array's tasks (all the
/// command's runs so far: the array's task numbers stay the same from batch to batch) and only
/// the unfinished ones are submitted.
/// @returns the folders whose runs still have not ended (runs that failed).
/// @throws std::runtime_error when writing the scripts or starting a run fails.
std::vector<std::filesystem::path> run_batch(const Batch& b,
                                             const std::vector<std::filesystem::path>& runs,
                                             const std::string& exe);

}  // namespace gbm::apps
