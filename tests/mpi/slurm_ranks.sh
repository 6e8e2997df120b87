#!/usr/bin/env bash
# One model across ranks, launched by Slurm (docs/scaling.md): on a one-node cluster on this
# machine (scripts/slurm-local.sh), `srun --mpi=pmix -n 2 gbm run SCENE`, and a batch job of two
# tasks that runs `srun --mpi=pmix gbm run` and `mpirun gbm run` (Open MPI launching through
# Slurm), write the single process's run folder bit for bit, for a UCS and an event-integrator
# creep test; without --threads each rank takes the one core Slurm gave its task. Exits 77
# (skipped, in ctest's words) where the build has no MPI, mpirun is missing, or the cluster or
# Slurm's PMIx plugin is not there (bash scripts/setup.sh --with-slurm --with-mpi).
#
# usage: slurm_ranks.sh GBM SOURCE_DIR
set -euo pipefail
gbm="$1"
src="$2"
# shellcheck source=tests/mpi/same_run.sh
source "$(dirname "$0")/same_run.sh"
need_mpi "$gbm"
# shellcheck source=tests/apps/local_cluster.sh
source "$(dirname "$0")/../apps/local_cluster.sh"
local_cluster "$src" gbm_slurm_ranks
if ! srun --mpi=list 2>&1 | grep -q pmix; then
  echo "skipped: Slurm has no PMIx plugin (srun --mpi=list)"
  exit 77
fi
# Open MPI refuses root without these; the batch job inherits them.
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1

for scene in ucs-small creep-small; do
  file="$src/apps/scenes/$scene.toml"
  "$gbm" run "$file" --out "$work/$scene-1p" --quiet --threads 1 > /dev/null
  # A job step of two tasks from the command line.
  timeout 600 srun --mpi=pmix -n 2 --time=10 "$gbm" run "$file" --out "$work/$scene-srun" --quiet \
    --threads 1 > /dev/null
  grep -q '"ranks": 2' "$work/$scene-srun/summary.json" ||
    { echo "FAIL: $scene by srun: not 2 ranks"; exit 1; }
  same "$work/$scene-1p" "$work/$scene-srun" "$scene, 1 process against srun -n 2"
  # A batch job of two tasks, one core each: srun and mpirun inside it, threads left to the ranks.
  cat > "$work/job.sh" << JOB
#!/usr/bin/env bash
set -e
srun --mpi=pmix "$gbm" run "$file" --out "$work/$scene-batch-srun" --quiet > /dev/null
mpirun "$gbm" run "$file" --out "$work/$scene-batch-mpirun" --quiet > /dev/null
JOB
  timeout 600 sbatch --wait --ntasks=2 --cpus-per-task=1 --time=10 --output="$work/job.log" \
    "$work/job.sh" > /dev/null || { echo "FAIL: $scene: the batch job failed"; cat "$work/job.log"; exit 1; }
  for launch in srun mpirun; do
    out="$work/$scene-batch-$launch"
    grep -q '"ranks": 2' "$out/summary.json" || { echo "FAIL: $scene, $launch in a job: not 2 ranks"; exit 1; }
    grep -q '"threads": 1,' "$out/summary.json" ||
      { echo "FAIL: $scene, $launch in a job: a rank did not take its task's one core"; exit 1; }
    same "$work/$scene-1p" "$out" "$scene, 1 process against $launch in a batch job of 2 tasks"
  done
done
echo "slurm ranks: passed"
