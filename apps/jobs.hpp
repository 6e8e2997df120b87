#pragma once
/// @file jobs.hpp
/// Child processes of gbm: `gbm study` and `gbm suite` run each `gbm run` in a process of its own
/// (a run that crashes or is killed takes nothing else with it, and its folder stays readable),
/// several at a time when threads allow.

#include <sys/types.h>

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace gbm::apps {

/// Starts `exe args...` with standard output and error into `log` (truncated, or appended to).
/// @throws std::runtime_error when the process cannot be started.
pid_t spawn(const std::string& exe, const std::vector<std::string>& args,
            const std::filesystem::path& log, bool append = false);

/// Waits for `pid`; returns its exit status as `waitpid` gives it.
int wait_for(pid_t pid);

/// "exit N" or "signal N" for a `waitpid` status.
std::string status_text(int status);

/// True when a `waitpid` status is a normal exit with code 0.
bool succeeded(int status);

/// One `gbm run` of a scene written in its folder: `exe run FOLDER/scene.toml --out FOLDER
/// --threads T` (or `exe run --resume FOLDER --threads T`) with its output in FOLDER/run.log
/// (appended to when resuming).
struct RunJob {
  std::filesystem::path folder;
  int threads = 1;
  std::vector<std::string> extra;  ///< more arguments of `gbm run`
  /// Continue the run from FOLDER/checkpoint.h5 (`gbm run --resume FOLDER`) instead.
  bool resume = false;
};

/// Runs the jobs in their order, as many at a time as keep at most `threads` threads busy (at
/// least one at a time), and calls `done(index, status, seconds)` as each ends, in the order they
/// end. Returns when all have ended.
void run_jobs(const std::string& exe, const std::vector<RunJob>& jobs, int threads,
              const std::function<void(std::size_t, int, double)>& done);

}  // namespace gbm::apps
