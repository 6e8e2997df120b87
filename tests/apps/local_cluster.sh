# Sourced by the tests that need a real Slurm (apps/slurm_cluster.sh, mpi/slurm_ranks.sh):
# `local_cluster SOURCE_DIR NAME` uses the one-node cluster of scripts/slurm-local.sh when it
# answers, or starts it (exit 77, skipped in ctest's words, where it cannot start), points
# Slurm's commands at it (SLURM_CONF), makes the scratch folder $work (/tmp/NAME_XXXXXX), and on
# exit removes $work and stops the cluster if it started it.
local_cluster() {
  cluster="$1/scripts/slurm-local.sh"
  started=0
  if ! bash "$cluster" status > /dev/null 2>&1; then
    if ! bash "$cluster" start; then
      echo "skipped: a local Slurm cluster cannot start here (see above)"
      exit 77
    fi
    started=1
  fi
  eval "$(bash "$cluster" env)"
  work="$(mktemp -d "/tmp/$2_XXXXXX")"
  trap 'rm -rf "$work"; if [ "$started" -eq 1 ]; then bash "$cluster" stop > /dev/null; fi' EXIT
}
