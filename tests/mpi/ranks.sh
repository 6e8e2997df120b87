#!/usr/bin/env bash
# One model across processes (docs/scaling.md): `mpirun -np N gbm run SCENE` at 1, 2 and 3 ranks
# writes the single process's run folder, bit for bit (series.csv byte for byte, every dataset of
# results.h5 by h5diff, the summary but for its timings and "ranks"), for a UCS, a Brazilian test,
# an event-integrator creep test with the local relaxation, the same under the coupled integrator
# (the paper's time scheme, which corrodes between the cycles), a triaxial test, a triaxial creep
# test (the membrane's pressure) and the paper's two-block tension test (two grains: at 3 ranks
# refused, since every rank owns whole grains); a creep run killed on 2 ranks resumes on 1 and on
# 3, and one stopped by SIGTERM on 2 ranks resumes on 3, to the same bits.
# Exits 77 (skipped, in ctest's words) where the build has
# no MPI or mpirun is missing (bash scripts/setup.sh --with-mpi, then rebuild).
#
# usage: ranks.sh GBM SCENES_DIR
set -euo pipefail
gbm="$1"
scenes="$2"
# shellcheck source=tests/mpi/same_run.sh
source "$(dirname "$0")/same_run.sh"
need_mpi "$gbm"
# Open MPI refuses root without these, and 3 ranks on 2 cores need --oversubscribe.
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1
mpi() { mpirun --oversubscribe -np "$@"; }
work="$(mktemp -d /tmp/gbm_mpi_test_XXXXXX)"
trap 'rm -rf "$work"' EXIT

# creep-small.toml with the paper's constants under the coupled integrator (about 50 steps).
sed -e 's|^b1 = .*|b1 = "1.8e-3 MPa/s"|' -e 's|^b2 = .*|b2 = "3.5e-8 1/Pa"|' \
  -e 's|^integrator = .*|integrator = "coupled"|' "$scenes/creep-small.toml" > "$work/creep-coupled-small.toml"
grep -q '^integrator = "coupled"' "$work/creep-coupled-small.toml" ||
  { echo "FAIL: creep-small.toml has no integrator line to set"; exit 1; }
scene_file() { if [ -e "$work/$1.toml" ]; then echo "$work/$1.toml"; else echo "$scenes/$1.toml"; fi; }

for scene in ucs-small brazilian-small creep-small creep-coupled-small triaxial-small \
  creep-triaxial-small two-block-tension; do
  file="$(scene_file "$scene")"
  "$gbm" run "$file" --out "$work/$scene-1p" --quiet --threads 1 > /dev/null
  for n in 1 2 3; do
    if [ "$scene" = two-block-tension ] && [ "$n" -eq 3 ]; then
      # Two grains on three ranks: refused before the run, naming the rank count.
      code=0
      mpi "$n" "$gbm" run "$file" --out "$work/$scene-$n" --quiet --threads 1 > "$work/refused.log" 2>&1 || code=$?
      [ "$code" -eq 2 ] && grep -q "mpirun -np = 3" "$work/refused.log" ||
        { echo "FAIL: two blocks on 3 ranks: exit $code"; head -5 "$work/refused.log"; exit 1; }
      echo "refused: two blocks on 3 ranks"
      continue
    fi
    mpi "$n" "$gbm" run "$file" --out "$work/$scene-$n" --quiet --threads 1 > /dev/null
    grep -q "\"ranks\": $n" "$work/$scene-$n/summary.json" || [ "$n" -eq 1 ] ||
      { echo "FAIL: $scene at $n ranks: no ranks in the summary"; exit 1; }
    same "$work/$scene-1p" "$work/$scene-$n" "$scene, 1 process against $n ranks"
  done
done

# Starts creep-small on 2 ranks into folder $1, a checkpoint every 0.02 s, and returns once it
# has written its first checkpoint or ended; mpirun's pid is in $pid.
start_creep() {
  mpirun --oversubscribe -np 2 "$gbm" run "$scenes/creep-small.toml" --out "$1" --quiet \
    --threads 1 --checkpoint 0.02 > /dev/null 2>&1 &
  pid=$!
  while [ ! -e "$1/checkpoint.h5" ] && [ ! -e "$1/summary.json" ] && kill -0 "$pid" 2> /dev/null; do
    sleep 0.01
  done
}

# Killed on 2 ranks after its first checkpoint, resumed on 1 and on 3: the same bits. The
# checkpoint holds the whole state (every rank's, gathered), so any rank count resumes it.
resumed=0
for attempt in 1 2 3 4 5 6; do
  [ "$resumed" -ge 2 ] && break
  out="$work/killed$attempt"
  start_creep "$out"
  sleep "0.$((RANDOM % 3))"
  # SIGKILL to the ranks themselves (a node lost), then mpirun ends.
  pkill -KILL -f -- "--out $out " 2> /dev/null || true
  wait "$pid" 2> /dev/null || true
  if [ -e "$out/summary.json" ] || [ ! -e "$out/checkpoint.h5" ]; then continue; fi
  if [ "$resumed" -eq 0 ]; then
    "$gbm" run --resume "$out" --quiet > /dev/null
    ranks=1
  else
    mpi 3 "$gbm" run --resume "$out" --quiet > /dev/null
    ranks=3
  fi
  same "$work/creep-small-1p" "$out" "creep-small killed on 2 ranks, resumed on $ranks"
  resumed=$((resumed + 1))
done
[ "$resumed" -ge 2 ] || { echo "FAIL: no run was killed after its checkpoint in 6 attempts"; exit 1; }

# SIGTERM to every process of the job, as Slurm's time limit sends it (mpirun and the ranks, a
# moment apart): every rank stops at the same record, rank 0 leaves a checkpoint and a summary
# that says so; resumed on 3 ranks, the same bits.
stopped=0
for attempt in 1 2 3 4 5 6; do
  out="$work/stopped$attempt"
  start_creep "$out"
  pkill -TERM -f -- "--out $out " 2> /dev/null || true
  wait "$pid" 2> /dev/null || true
  grep -q '"stop_reason": "interrupted by SIGTERM' "$out/summary.json" 2> /dev/null || continue
  [ -e "$out/checkpoint.h5" ] || { echo "FAIL: a run stopped by SIGTERM left no checkpoint"; exit 1; }
  mpi 3 "$gbm" run --resume "$out" --quiet > /dev/null
  same "$work/creep-small-1p" "$out" "creep-small stopped by SIGTERM on 2 ranks, resumed on 3"
  stopped=1
  break
done
[ "$stopped" -eq 1 ] || { echo "FAIL: no run was stopped by SIGTERM in 6 attempts"; exit 1; }
echo "ranks: passed"
