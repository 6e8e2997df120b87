/// @file batch.cpp
/// A batch of runs, here or on Slurm (batch.hpp).

#include "apps/batch.hpp"

#include <algorithm>

#include "apps/files.hpp"
#include "apps/jobs.hpp"

namespace gbm::apps {

namespace fs = std::filesystem;

std::vector<fs::path> run_batch(const Batch& b, const std::vector<fs::path>& runs,
                                const std::string& exe) {
  std::vector<std::size_t> todo;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    if (!run_ended(runs[i])) todo.push_back(i);
  }
  if (!todo.empty() && b.slurm.enabled) {
    write_slurm_tasks({b.job_name, b.comment, b.dir, runs, {}}, b.slurm, exe);
    submit_slurm_tasks(b.dir, todo);  // a failed task shows as a run not ended below
  } else if (!todo.empty()) {
    const int threads = std::max(1, b.threads);
    const int at_once = std::min<int>(threads, static_cast<int>(todo.size()));
    const int per_run = std::max(1, threads / at_once);
    std::vector<RunJob> jobs;
    for (const std::size_t i : todo) {
      std::error_code ec;
      jobs.push_back({runs[i], per_run, {"--quiet"}, fs::exists(runs[i] / "checkpoint.h5", ec)});
    }
    run_jobs(exe, jobs, at_once * per_run, [](std::size_t, int, double) {});
  }
  std::vector<fs::path> failed;
  for (const std::size_t i : todo) {
    if (!run_ended(runs[i])) failed.push_back(runs[i]);
  }
  return failed;
}

}  // namespace gbm::apps
