// Tests of apps/ranks.hpp: what a scene may not ask across ranks, the partition every rank
// takes, the threads of a rank and the folder it writes to.

#include <cstdlib>
#include <set>
#include <string>
#include <thread>

#include <catch2/catch.hpp>

#include "apps/ranks.hpp"
#include "engine/core/diagnostics.hpp"
#include "tests/support/shapes.hpp"

using namespace gbm;

namespace {

apps::JobRanks ranks_of(int size, int rank = 0) {
  apps::JobRanks r;
  r.communicator = std::make_shared<solver::SingleProcess>();  // stands in for the job's
  r.size = size;
  r.rank = rank;
  return r;
}

}  // namespace

TEST_CASE("Across ranks a scene with contact search is refused by its key, with one rank never",
          "[apps][fast]") {
  // The paper's two-block tension test runs the coupled integrator: it runs across ranks.
  io::Scene scene = io::load_scene(GBM_SCENES "/two-block-tension.toml");
  REQUIRE(scene.creep.integrator.integrator == solver::CreepIntegrator::coupled);
  CHECK_NOTHROW(apps::refuse_across_ranks(scene, ranks_of(2)));
  scene.solver.contact_search = true;
  CHECK_NOTHROW(apps::refuse_across_ranks(scene, ranks_of(1)));
  try {
    apps::refuse_across_ranks(scene, ranks_of(3));
    FAIL("contact search across ranks was not refused");
  } catch (const InputError& e) {
    const std::string what = e.what();
    CHECK(what.find("solver.contact_search") != std::string::npos);
    CHECK(what.find("false with ranks") != std::string::npos);
  }
}

TEST_CASE("Every rank takes the same partition of the grains, none with one rank", "[apps][fast]") {
  const model::Model m = test::small_box(60);
  CHECK(apps::distribution_of(m, ranks_of(1)) == nullptr);
  const apps::JobRanks job = ranks_of(3);
  const auto d = apps::distribution_of(m, job);
  REQUIRE(d != nullptr);
  CHECK(d->communicator == job.communicator);
  REQUIRE(d->grain_rank.size() == m.grains.size());
  const std::set<std::uint32_t> used(d->grain_rank.begin(), d->grain_rank.end());
  CHECK(used == std::set<std::uint32_t>{0, 1, 2});
  // Another rank computes the same partition.
  CHECK(apps::distribution_of(m, ranks_of(3, 2))->grain_rank == d->grain_rank);
  // More ranks than grains: refused, naming the rank count and the grains.
  const model::Model two = test::small_box(2);
  try {
    apps::distribution_of(two, ranks_of(3));
    FAIL("3 ranks for 2 grains were not refused");
  } catch (const InputError& e) {
    const std::string what = e.what();
    CHECK(what.find("mpirun -np = 3") != std::string::npos);
    CHECK(what.find("grains (2)") != std::string::npos);
  }
}

TEST_CASE("A rank's threads share the node's cores among the node's ranks", "[apps][fast]") {
  const int cores = static_cast<int>(std::thread::hardware_concurrency());
  const char* names[] = {"OMPI_COMM_WORLD_LOCAL_SIZE", "SLURM_CPUS_PER_TASK", "SLURM_CPUS_ON_NODE",
                         "SLURM_STEP_TASKS_PER_NODE"};
  auto clear = [&] {
    for (const char* n : names) ::unsetenv(n);
  };
  clear();
  CHECK(apps::threads_per_rank(3, ranks_of(4)) == 3);  // asked for: kept
  CHECK(apps::threads_per_rank(0, ranks_of(1)) == 0);  // one process: all cores, as ever
  CHECK(apps::threads_per_rank(0, ranks_of(2)) == std::max(1, cores / 2));  // all on this node
  // mpirun: Open MPI's ranks on this node.
  ::setenv("OMPI_COMM_WORLD_LOCAL_SIZE", "2", 1);
  CHECK(apps::threads_per_rank(0, ranks_of(4)) == std::max(1, cores / 2));
  ::setenv("OMPI_COMM_WORLD_LOCAL_SIZE", "100000", 1);
  CHECK(apps::threads_per_rank(0, ranks_of(4)) == 1);  // never below one
  clear();
  // srun: the step's tasks on this node of the node's cores ("4(x2)": two nodes of four).
  ::setenv("SLURM_CPUS_ON_NODE", "16", 1);
  ::setenv("SLURM_STEP_TASKS_PER_NODE", "4(x2)", 1);
  CHECK(apps::threads_per_rank(0, ranks_of(8)) == 4);
  // --cpus-per-task: what the job asked for.
  ::setenv("SLURM_CPUS_PER_TASK", "3", 1);
  CHECK(apps::threads_per_rank(0, ranks_of(8)) == 3);
  CHECK(apps::threads_per_rank(2, ranks_of(8)) == 2);  // --threads still wins
  clear();
}

TEST_CASE("Rank 0 writes the run folder, every other rank a scratch folder of its own",
          "[apps][fast]") {
  CHECK(apps::rank_folder("out/run", ranks_of(3, 0)) == "out/run");
  const std::string one = apps::rank_folder("out/run", ranks_of(3, 1));
  const std::string two = apps::rank_folder("out/run", ranks_of(3, 2));
  CHECK(one != "out/run");
  CHECK(one != two);
  CHECK(one.find("gbm-rank-") != std::string::npos);
}
