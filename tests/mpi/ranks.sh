#!/usr/bin/env bash
# One model across processes (docs/scaling.md): `mpirun -np N gbm run SCENE` at 1, 2 and 3 ranks
# writes the single process's run folder, bit for bit (series.csv byte for byte, every dataset of
# results.h5 by h5diff, the summary but for its timings and "ranks"), for a UCS, a Brazilian test,
# an event-integrator creep test with the local relaxation, a triaxial test and a triaxial creep
# test (the membrane's pressure); and a creep run killed on 2 ranks resumes on 1 and on 3 to the
# same bits. Exits 77 (skipped, in ctest's words) where the build has
# no MPI or mpirun is missing (bash scripts/setup.sh --with-mpi, then rebuild).
#
# usage: ranks.sh GBM SCENES_DIR
set -euo pipefail
gbm="$1"
scenes="$2"
if ! command -v mpirun > /dev/null || ! "$gbm" info | grep -q "^mpi: on"; then
  echo "skipped: this build has no MPI, or mpirun is missing (bash scripts/setup.sh --with-mpi)"
  exit 77
fi
# Open MPI refuses root without these, and 3 ranks on 2 cores need --oversubscribe.
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1
mpi() { mpirun --oversubscribe -np "$@"; }
work="$(mktemp -d /tmp/gbm_mpi_test_XXXXXX)"
trap 'rm -rf "$work"' EXIT

# The summary without what differs between runs: timings, memory, threads and the rank count.
summary() {
  grep -v -E '"(build_s|output_s|cycle_s|cycles_per_s|wall_s|peak_rss_MiB|threads|ranks)"' "$1/summary.json"
}
same() {
  local a="$1" b="$2" what="$3"
  cmp "$a/series.csv" "$b/series.csv" || { echo "FAIL: $what: series.csv differs"; exit 1; }
  h5diff "$a/results.h5" "$b/results.h5" > "$work/h5diff.log" ||
    { echo "FAIL: $what: results.h5 differs"; head -20 "$work/h5diff.log"; exit 1; }
  diff <(summary "$a") <(summary "$b") || { echo "FAIL: $what: summary.json differs"; exit 1; }
  echo "same bits: $what"
}

for scene in ucs-small brazilian-small creep-small triaxial-small creep-triaxial-small; do
  "$gbm" run "$scenes/$scene.toml" --out "$work/$scene-1p" --quiet --threads 1 > /dev/null
  for n in 1 2 3; do
    mpi "$n" "$gbm" run "$scenes/$scene.toml" --out "$work/$scene-$n" --quiet --threads 1 > /dev/null
    grep -q "\"ranks\": $n" "$work/$scene-$n/summary.json" || [ "$n" -eq 1 ] ||
      { echo "FAIL: $scene at $n ranks: no ranks in the summary"; exit 1; }
    same "$work/$scene-1p" "$work/$scene-$n" "$scene, 1 process against $n ranks"
  done
done

# Killed on 2 ranks after its first checkpoint, resumed on 1 and on 3: the same bits. The
# checkpoint holds the whole state (every rank's, gathered), so any rank count resumes it.
resumed=0
for attempt in 1 2 3 4 5 6; do
  [ "$resumed" -ge 2 ] && break
  out="$work/killed$attempt"
  mpirun --oversubscribe -np 2 "$gbm" run "$scenes/creep-small.toml" --out "$out" --quiet \
    --threads 1 --checkpoint 0.02 > /dev/null 2>&1 &
  pid=$!
  while [ ! -e "$out/checkpoint.h5" ] && [ ! -e "$out/summary.json" ] && kill -0 "$pid" 2> /dev/null; do
    sleep 0.01
  done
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
echo "ranks: passed"
