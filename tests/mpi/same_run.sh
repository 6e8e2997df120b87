# Sourced by the tests of one model across ranks (ranks.sh, slurm_ranks.sh). `need_mpi GBM` exits
# 77 (skipped, in ctest's words) where the build GBM has no MPI or mpirun is missing. `same A B WHAT`
# passes when run folders A and B hold the same results, bit for bit: series.csv byte for byte,
# every dataset of results.h5 by h5diff, and the summary but for what differs between runs of
# the same scene (timings, memory, threads and the rank count). Needs $work, a scratch folder.

need_mpi() {
  if ! command -v mpirun > /dev/null || ! "$1" info | grep -q "^mpi: on"; then
    echo "skipped: this build has no MPI, or mpirun is missing (bash scripts/setup.sh --with-mpi)"
    exit 77
  fi
}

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
