#pragma once
/// @file ranks.hpp
/// The ranks of a `gbm run` started by mpirun (docs/scaling.md, "One model across processes"):
/// every rank builds the same specimen from the same scene and runs the same protocol, the
/// solver spreads each cycle over the ranks (Solver::distribute), and rank 0 writes the run
/// folder; the others write theirs to a scratch folder that is removed at the end.

#include <memory>
#include <string>

#include "engine/model/model.hpp"
#include "engine/solver/communicator.hpp"
#include "engine/solver/settings.hpp"
#include "io/scene.hpp"

namespace gbm::apps {

struct JobRanks {
  std::shared_ptr<solver::Communicator> communicator;  ///< null: one process
  int rank = 0;
  int size = 1;
  bool many() const { return size > 1; }
};

/// This process's ranks: one process until main sets them.
JobRanks& job_ranks();

/// @throws InputError, naming the key, for what a scene asks that does not run across ranks yet
/// (contact search); nothing with one rank.
void refuse_across_ranks(const io::Scene& scene, const JobRanks& ranks);

/// The solver's distribution of `m` over the job's ranks: METIS's partition of its grain graph
/// (engine/partition), the same on every rank. Null with one rank. @throws InputError for more
/// ranks than grains (every rank owns whole grains).
std::shared_ptr<const solver::Distribution> distribution_of(const model::Model& m,
                                                            const JobRanks& ranks);

/// The threads of one rank: `requested` when it is above 0; for 0 (all cores) with several
/// ranks, Slurm's cores per task where the job gave them (SLURM_CPUS_PER_TASK), else the node's
/// cores (SLURM_CPUS_ON_NODE in a Slurm job) shared among the node's ranks (Open MPI's
/// OMPI_COMM_WORLD_LOCAL_SIZE under mpirun, SLURM_STEP_TASKS_PER_NODE under srun), at least 1,
/// so that ranks do not oversubscribe the cores.
int threads_per_rank(int requested, const JobRanks& ranks);

/// The folder a rank writes to: `out_dir` on rank 0, a scratch folder of its own elsewhere.
std::string rank_folder(const std::string& out_dir, const JobRanks& ranks);

}  // namespace gbm::apps
