#pragma once
/// @file slurm.hpp
/// Runs on a Slurm cluster instead of this machine (docs/slurm.md). `gbm study --slurm` and
/// `gbm suite --slurm` plan their runs as they would here (every scene validated, each run's
/// folder with its scene.toml), then, instead of running them, write through this one piece of
/// code:
///
///   DIR/slurm/array.sbatch    a job array, one `gbm run` per task; a task whose run already has
///                             its summary.json does nothing, one with a checkpoint.h5 resumes it
///   DIR/slurm/gather.sbatch   the gathering step (the command's --gather: the tables, the report)
///   DIR/slurm/submit.sh       submits the array's unfinished runs and the gathering step after
///                             them (`--dependency=afterany`); `submit.sh --wait` returns when the
///                             gathering step has ended, with its exit status
///   DIR/slurm/runs.txt        the array's run folders, one per line, relative to DIR (task i runs
///                             line i + 1)
///
/// Resubmitting is running submit.sh again: a run that finished is skipped, an interrupted one
/// (a node lost, the time limit) resumes from its checkpoint.

#include <filesystem>
#include <string>
#include <vector>

namespace gbm::apps {

/// The options every command with --slurm shares.
struct SlurmOptions {
  bool enabled = false;           ///< --slurm: write the array instead of running
  int cpus = 4;                   ///< --slurm-cpus: --cpus-per-task of each array task
  std::string time = "12:00:00";  ///< --slurm-time: --time of each array task
  std::string partition;          ///< --slurm-partition: none when empty
};

/// Refuses (InputError, naming the option, its value and the accepted range) cores outside 1 to
/// 1,024, a time that is not one of Slurm's forms (minutes, MM:SS, HH:MM:SS, D-HH, D-HH:MM,
/// D-HH:MM:SS) and a partition name with characters other than letters, digits, '-', '_' and '.'.
void check_slurm_options(const SlurmOptions& o);

/// What one array runs.
struct SlurmArray {
  std::string job_name;                     ///< e.g. "gbm-study"; the gathering step adds "-gather"
  std::string comment;                      ///< the scripts' first comment line
  std::filesystem::path dir;                ///< the command's folder; the scripts go to DIR/slurm
  std::vector<std::filesystem::path> runs;  ///< run folders (each holds its scene.toml)
  std::vector<std::string> gather;          ///< gbm's arguments of the gathering step
};

/// Writes DIR/slurm/runs.txt and DIR/slurm/array.sbatch only: the tasks, without a gathering
/// step, for a command that submits them itself (submit_slurm_tasks).
/// @throws as write_slurm_array.
void write_slurm_tasks(const SlurmArray& a, const SlurmOptions& o, const std::string& exe);

/// Submits tasks `tasks` (indices into DIR/slurm/runs.txt) of DIR/slurm/array.sbatch with
/// `sbatch --wait` and returns when they have ended, with sbatch's exit status as `waitpid`
/// gives it (not 0 when a task failed or sbatch could not submit). sbatch's own output goes to
/// DIR/slurm/submit.log.
int submit_slurm_tasks(const std::filesystem::path& dir, const std::vector<std::size_t>& tasks);

/// Writes the scripts (see the header) and returns what to type to submit them.
/// @param exe the gbm executable the tasks run (made absolute)
/// @throws std::runtime_error when writing fails; InputError when there is no run.
std::string write_slurm_array(const SlurmArray& a, const SlurmOptions& o, const std::string& exe);

/// One command that runs whole on one node: a sequential search (`gbm calibrate`, whose every run
/// waits on the one before) has no independent runs to spread over an array.
struct SlurmJob {
  std::string job_name;           ///< e.g. "gbm-calibrate"
  std::string comment;            ///< the script's first comment line
  std::filesystem::path dir;      ///< the command's folder; the scripts go to DIR/slurm
  std::vector<std::string> args;  ///< gbm's arguments; the job adds --threads
};

/// Writes DIR/slurm/job.sbatch (`gbm ARGS --threads $SLURM_CPUS_PER_TASK`, its output in
/// DIR/slurm/job.log) and DIR/slurm/submit.sh (`submit.sh --wait` returns when the job has ended,
/// with its status); returns what to type to submit them.
/// @throws std::runtime_error when writing fails.
std::string write_slurm_job(const SlurmJob& j, const SlurmOptions& o, const std::string& exe);

/// A shell word in single quotes.
std::string shell_quoted(const std::string& s);

}  // namespace gbm::apps
