#!/usr/bin/env bash
# gbm's job arrays against a real Slurm: a one-node cluster on this machine
# (scripts/slurm-local.sh). Submits the quick suite's creep ladder and a two-value `gbm study` as
# arrays, waits for their gathering steps, and checks that the gathered tables equal a local run's
# to the digit (all but the wall time and memory columns); then loses one run and resubmits, and
# checks that only it ran again; then fits the creep constants with `gbm calibrate creep --slurm`
# and checks them against the local fit. Exits 77 (skipped, in ctest's words) where the cluster cannot
# start: no slurm-wlm or munge (bash scripts/setup.sh --with-slurm), not root.
#
# usage: slurm_cluster.sh GBM SOURCE_DIR
set -euo pipefail
gbm="$1"
src="$2"
# shellcheck source=tests/apps/local_cluster.sh
source "$(dirname "$0")/local_cluster.sh"
local_cluster "$src" gbm_slurm_test

# The table of a study folder without the columns that differ between runs (wall time, memory).
results() {
  /usr/bin/python3 - "$1" << 'EOF'
import csv, sys
rows = list(csv.reader(open(sys.argv[1])))
keep = [k for k, h in enumerate(rows[0]) if h not in ("wall_s", "peak_rss_MiB")]
for r in rows:
    print(",".join(r[k] for k in keep))
EOF
}

same() {
  if ! diff <(results "$1") <(results "$2"); then
    echo "FAILED: $1 differs from $2" >&2
    exit 1
  fi
  echo "ok: $(basename "$(dirname "$1")") gathered on Slurm equals the local run's table"
}

scene="$src/apps/scenes/ucs-small.toml"
# Local runs, then the same as arrays (each task one thread: the results do not depend on it).
"$gbm" suite --quick --only ladder --no-report --quiet --threads 2 --out "$work/local/suite"
"$gbm" study "$scene" --knob grains.seed --values 1,2 --threads 2 --jobs 2 \
  --out "$work/local/study" > /dev/null
"$gbm" suite --quick --only ladder --no-report --slurm --slurm-cpus 1 --slurm-time 20 \
  --out "$work/slurm/suite"
"$gbm" study "$scene" --knob grains.seed --values 1,2 --slurm --slurm-cpus 1 --slurm-time 20 \
  --out "$work/slurm/study"
timeout 900 bash "$work/slurm/suite/slurm/submit.sh" --wait
timeout 900 bash "$work/slurm/study/slurm/submit.sh" --wait

same "$work/slurm/suite/ladder/study.csv" "$work/local/suite/ladder/study.csv"
same "$work/slurm/study/study.csv" "$work/local/study/study.csv"
grep -q '"status": "gathered"' "$work/slurm/suite/suite.json" || {
  echo "FAILED: suite.json of the gathering step" >&2
  exit 1
}

# A lost run: resubmitted, only it runs again, and the table is the same.
kept="$(cat "$work/slurm/study/runs/00/summary.json")"
rm "$work/slurm/study/runs/01/summary.json"
out="$(timeout 900 bash "$work/slurm/study/slurm/submit.sh" --wait)"
echo "$out"
echo "$out" | grep -q "tasks 1$" || {
  echo "FAILED: the resubmission ran more than the lost run" >&2
  exit 1
}
[ "$(cat "$work/slurm/study/runs/00/summary.json")" = "$kept" ] || {
  echo "FAILED: a finished run was run again" >&2
  exit 1
}
same "$work/slurm/study/study.csv" "$work/local/study/study.csv"
# gbm calibrate creep: each evaluation's levels an array that it submits and waits for; the fit
# equals the local one's.
creep="$src/apps/scenes/creep-small.toml"
"$gbm" calibrate creep --scene "$creep" --rounds 1 --threads 2 --out "$work/local/creep" > /dev/null
"$gbm" calibrate creep --scene "$creep" --rounds 1 --slurm --slurm-cpus 1 --slurm-time 20 \
  --out "$work/slurm/creep" > /dev/null
if ! diff "$work/slurm/creep/corrosion.toml" "$work/local/creep/corrosion.toml"; then
  echo "FAILED: gbm calibrate creep on Slurm fitted other constants" >&2
  exit 1
fi
echo "ok: gbm calibrate creep on Slurm fits the local constants"
echo "slurm: every check passed"
