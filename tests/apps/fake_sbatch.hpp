#pragma once
// A stand-in for Slurm's sbatch, for the tests of the job arrays without a cluster: it records
// its arguments and runs the script at once, every task of --array in turn.

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "tests/apps/cli_helpers.hpp"

namespace gbm::test {

/// A stand-in for sbatch: records its arguments in $SBATCH_LOG and runs the script at once, every
/// task of --array in turn (with the variables Slurm sets), its output where the script's
/// `#SBATCH --output` says, then prints a job id as --parsable does.
inline const char* fake_sbatch = R"sh(#!/bin/bash
echo "$*" >> "$SBATCH_LOG"
array=""
script=""
for a in "$@"; do
  case "$a" in
    --array=*) array="${a#--array=}" ;;
    --*) ;;
    *) script="$a" ;;
  esac
done
# Slurm's log, as the script's --output names it (%a: the task).
output="$(sed -n 's/^#SBATCH --output=//p' "$script")"
if [ -n "$array" ]; then
  IFS=, read -ra ids <<< "$array"
  for i in "${ids[@]}"; do
    SLURM_ARRAY_TASK_ID=$i SLURM_CPUS_PER_TASK=1 bash "$script" > "${output//%a/$i}" 2>&1 || exit 1
  done
else
  bash "$script" > "${output:-/dev/null}" 2>&1 || exit 1
fi
echo 7
)sh";

/// DIR/bin, holding the stand-in sbatch; the PATH assignment that puts it first, for a shell
/// command (its log is DIR/sbatch.log).
inline std::string fake_sbatch_env(const TempDir& dir) {
  const fs::path bin = dir.path / "bin";
  fs::create_directories(bin);
  write_file(bin / "sbatch", fake_sbatch);
  fs::permissions(bin / "sbatch", fs::perms::owner_all);
  return "PATH=" + quoted(bin) + ":\"$PATH\" SBATCH_LOG=" + quoted(dir.path / "sbatch.log") + " ";
}

/// Runs `bash SCRIPT ARGS` with the stand-in sbatch first on PATH; returns the exit code.
inline int submit(const fs::path& script, const TempDir& dir, const std::string& args = "") {
  const std::string command = fake_sbatch_env(dir) + "bash " + quoted(script) + " " + args + " > " +
                              quoted(dir.path / "submit.out") + " 2>&1";
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace gbm::test
