/// @file ranks.cpp
/// The ranks of a `gbm run` started by mpirun.

#include "apps/ranks.hpp"

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <thread>

#include <unistd.h>

#include "engine/core/diagnostics.hpp"
#include "engine/partition/partition.hpp"

namespace gbm::apps {

JobRanks& job_ranks() {
  static JobRanks ranks;
  return ranks;
}

void refuse_across_ranks(const io::Scene& scene, const JobRanks& ranks) {
  if (!ranks.many()) return;
  std::vector<Diagnostic> d;
  const std::string across = "does not run across ranks yet (docs/scaling.md); run it with one";
  const std::string source = scene.source;
  if (scene.solver.contact_search) {
    d.push_back(Diagnostic{source, 0, 0, "solver.contact_search", "true", "", "false with ranks",
                           "contact search " + across});
  }
  if (!d.empty()) throw InputError(std::move(d));
}

std::shared_ptr<const solver::Distribution> distribution_of(const model::Model& m,
                                                            const JobRanks& ranks) {
  if (!ranks.many()) return nullptr;
  if (static_cast<std::size_t>(ranks.size) > m.grains.size()) {
    throw InputError(
        Diagnostic{"", 0, 0, "mpirun -np", std::to_string(ranks.size), "",
                   "<= the specimen's grains (" + std::to_string(m.grains.size()) + ")",
                   "every rank owns whole grains, at least one: run this specimen "
                   "on fewer ranks"});
  }
  auto d = std::make_shared<solver::Distribution>();
  d->communicator = ranks.communicator;
  d->grain_rank = partition::partition_grains(partition::grain_graph(m), ranks.size);
  return d;
}

namespace {

/// A positive count from the environment variable `name` (its leading integer: Slurm writes
/// "2(x3)" for three nodes of two tasks), 0 when unset or not positive.
int env_count(const char* name) {
  const char* v = std::getenv(name);
  return v ? std::max(0, std::atoi(v)) : 0;
}

}  // namespace

int threads_per_rank(int requested, const JobRanks& ranks) {
  if (requested > 0 || !ranks.many()) return requested;
  // Slurm's cores per task, where the job asked for them (--cpus-per-task).
  if (const int per_task = env_count("SLURM_CPUS_PER_TASK")) return per_task;
  // Otherwise the node's cores among the node's ranks: Open MPI's count under mpirun, Slurm's
  // under srun.
  int local = env_count("OMPI_COMM_WORLD_LOCAL_SIZE");
  if (local == 0) local = env_count("SLURM_STEP_TASKS_PER_NODE");
  if (local == 0) local = ranks.size;
  int cores = env_count("SLURM_CPUS_ON_NODE");
  if (cores == 0) cores = static_cast<int>(std::thread::hardware_concurrency());
  return std::max(1, cores / local);
}

std::string rank_folder(const std::string& out_dir, const JobRanks& ranks) {
  if (ranks.rank == 0) return out_dir;
  return (std::filesystem::temp_directory_path() /
          ("gbm-rank-" + std::to_string(::getpid()) + "-" + std::to_string(ranks.rank)))
      .string();
}

}  // namespace gbm::apps
