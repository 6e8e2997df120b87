/// @file slurm.cpp
/// The job array, its gathering step and its submission script (slurm.hpp).

#include "apps/slurm.hpp"
#include "apps/files.hpp"
#include "apps/jobs.hpp"
#include "apps/refuse.hpp"

#include <regex>
#include <sstream>

#include <fmt/format.h>

#include "engine/core/diagnostics.hpp"

namespace gbm::apps {

namespace fs = std::filesystem;

namespace {

[[noreturn]] void refuse(const std::string& key, const std::string& value, const std::string& range,
                         const std::string& message) {
  refuse_option("gbm --slurm", key, value, range, message);
}

void write_script(const fs::path& p, const std::string& text) {
  write_text(p, text);
  fs::permissions(p, fs::perms::owner_exec | fs::perms::group_exec, fs::perm_options::add);
}

}  // namespace

std::string shell_quoted(const std::string& s) {
  std::string out = "'";
  for (const char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

namespace {

/// run_ended's rule (files.hpp) as a bash function of the scripts: `ended FOLDER` is true when
/// FOLDER/summary.json is there and does not say that the run was interrupted.
std::string ended_function() {
  return "ended() { [ -f \"$1/summary.json\" ] && ! grep -qF " + shell_quoted(interrupted_line()) +
         " \"$1/summary.json\"; }\n";
}

}  // namespace

void check_slurm_options(const SlurmOptions& o) {
  if (o.cpus < 1 || o.cpus > 1024)
    refuse("--slurm-cpus", std::to_string(o.cpus), ">= 1 and <= 1024", "cores per array task");
  // sbatch's --time forms: minutes, minutes:seconds, hours:minutes:seconds, days-hours,
  // days-hours:minutes, days-hours:minutes:seconds.
  static const std::regex time_form(
      R"(\d+|\d+:\d{1,2}|\d+:\d{1,2}:\d{1,2}|\d+-\d+(:\d{1,2}){0,2})");
  if (!std::regex_match(o.time, time_form))
    refuse("--slurm-time", o.time,
           "minutes, MM:SS, HH:MM:SS, D-HH, D-HH:MM or D-HH:MM:SS (sbatch --time)",
           "not a time limit Slurm reads");
  static const std::regex partition_form(R"([A-Za-z0-9_.-]*)");
  if (!std::regex_match(o.partition, partition_form))
    refuse("--slurm-partition", o.partition, "letters, digits, '-', '_' and '.'",
           "not a partition name");
}

void write_slurm_tasks(const SlurmArray& a, const SlurmOptions& o, const std::string& exe) {
  if (a.runs.empty()) refuse("--slurm", "", ">= 1 run", "there is nothing to run");
  const fs::path dir = fs::absolute(a.dir).lexically_normal();
  const fs::path slurm = dir / "slurm";
  fs::create_directories(slurm);
  const std::string gbm = shell_quoted(fs::absolute(exe).lexically_normal().string());
  const std::string root = shell_quoted(dir.string());
  const std::string partition =
      o.partition.empty() ? "" : "#SBATCH --partition=" + o.partition + "\n";

  // The run folders, relative to DIR: the array's tasks and submit.sh read the same list.
  std::ostringstream list;
  for (const fs::path& r : a.runs) {
    const fs::path rel = fs::absolute(r).lexically_normal().lexically_relative(dir);
    if (rel.empty() || *rel.begin() == "..")
      throw std::runtime_error("run folder " + r.string() + " lies outside " + dir.string());
    list << rel.string() << "\n";
  }
  write_text(slurm / "runs.txt", list.str());

  const std::string array = fmt::format(
      "#!/bin/bash\n"
      "# {}: one gbm run per task, as a Slurm job array (submit it with submit.sh, which\n"
      "# passes --array with the runs not yet finished).\n"
      "#SBATCH --job-name={}\n"
      "#SBATCH --array=0-{}\n"
      "#SBATCH --cpus-per-task={}\n"
      "#SBATCH --time={}\n"
      "{}"
      "#SBATCH --output={}/slurm/task-%a.log\n"
      "set -euo pipefail\n"
      "root={}\n"
      "mapfile -t runs < \"$root/slurm/runs.txt\"\n"
      "run=\"$root/${{runs[$SLURM_ARRAY_TASK_ID]}}\"\n"
      "threads=\"${{SLURM_CPUS_PER_TASK:-1}}\"\n"
      "{}"
      "# A run that has ended is kept. One that was interrupted (the time limit's SIGTERM, a\n"
      "# lost node) resumes from its checkpoint.\n"
      "if ended \"$run\"; then\n"
      "  echo \"gbm: $run has ended: kept\"\n"
      "  exit 0\n"
      "fi\n"
      "if [ -f \"$run/checkpoint.h5\" ]; then\n"
      "  exec {} run --resume \"$run\" --threads \"$threads\" --quiet >> \"$run/run.log\" 2>&1\n"
      "fi\n"
      "exec {} run \"$run/scene.toml\" --out \"$run\" --threads \"$threads\" --quiet "
      "> \"$run/run.log\" 2>&1\n",
      a.comment, a.job_name, a.runs.size() - 1, o.cpus, o.time, partition, dir.string(), root,
      ended_function(), gbm, gbm);

  write_script(slurm / "array.sbatch", array);
}

int submit_slurm_tasks(const fs::path& dir_in, const std::vector<std::size_t>& tasks) {
  if (tasks.empty()) return 0;
  const fs::path dir = fs::absolute(dir_in).lexically_normal();
  std::string list;
  for (const std::size_t t : tasks) {
    if (!list.empty()) list += ',';
    list += std::to_string(t);
  }
  // Through bash, which finds sbatch on PATH.
  const std::string command = "exec sbatch --wait --parsable --array=" + list + " " +
                              shell_quoted((dir / "slurm" / "array.sbatch").string());
  return wait_for(spawn("/bin/bash", {"-c", command}, dir / "slurm" / "submit.log", true));
}

std::string write_slurm_job(const SlurmJob& j, const SlurmOptions& o, const std::string& exe) {
  const fs::path dir = fs::absolute(j.dir).lexically_normal();
  const fs::path slurm = dir / "slurm";
  fs::create_directories(slurm);
  std::string args;
  for (const std::string& a : j.args) {
    args += ' ';
    args += shell_quoted(a);
  }
  const std::string partition =
      o.partition.empty() ? "" : "#SBATCH --partition=" + o.partition + "\n";
  const std::string job = fmt::format(
      "#!/bin/bash\n"
      "# {}: the whole command as one Slurm job on one node.\n"
      "#SBATCH --job-name={}\n"
      "#SBATCH --cpus-per-task={}\n"
      "#SBATCH --time={}\n"
      "{}"
      "#SBATCH --output={}/slurm/job.log\n"
      "set -euo pipefail\n"
      "exec {}{} --threads \"${{SLURM_CPUS_PER_TASK:-1}}\"\n",
      j.comment, j.job_name, o.cpus, o.time, partition, dir.string(),
      shell_quoted(fs::absolute(exe).lexically_normal().string()), args);
  const std::string submit = fmt::format(
      "#!/bin/bash\n"
      "# {}: submits the job. Run it again after an interruption: the runs that had ended are\n"
      "# replayed, not run. With --wait it returns when the job has ended, with its status.\n"
      "set -euo pipefail\n"
      "cd {}\n"
      "wait=()\n"
      "if [ \"${{1:-}}\" = \"--wait\" ]; then wait=(--wait); fi\n"
      "sbatch \"${{wait[@]}}\" --parsable slurm/job.sbatch\n",
      j.comment, shell_quoted(dir.string()));
  write_script(slurm / "job.sbatch", job);
  write_script(slurm / "submit.sh", submit);
  return fmt::format(
      "Wrote a Slurm job ({} cores) in {}/slurm.\n"
      "Submit it with: bash {}/slurm/submit.sh\n"
      "(again after an interruption: the runs that had ended are replayed, not run).\n",
      o.cpus, dir.string(), dir.string());
}

std::string write_slurm_array(const SlurmArray& a, const SlurmOptions& o, const std::string& exe) {
  write_slurm_tasks(a, o, exe);
  const fs::path dir = fs::absolute(a.dir).lexically_normal();
  const fs::path slurm = dir / "slurm";
  const std::string gbm = shell_quoted(fs::absolute(exe).lexically_normal().string());
  const std::string root = shell_quoted(dir.string());
  const std::string partition =
      o.partition.empty() ? "" : "#SBATCH --partition=" + o.partition + "\n";

  std::string gather_args;
  for (const std::string& g : a.gather) {
    gather_args += ' ';
    gather_args += shell_quoted(g);
  }
  const std::string gather = fmt::format(
      "#!/bin/bash\n"
      "# {}: the gathering step, once every task of the array has ended.\n"
      "#SBATCH --job-name={}-gather\n"
      "#SBATCH --cpus-per-task=1\n"
      "#SBATCH --time=01:00:00\n"
      "{}"
      "#SBATCH --output={}/slurm/gather.log\n"
      "set -euo pipefail\n"
      "exec {}{}\n",
      a.comment, a.job_name, partition, dir.string(), gbm, gather_args);

  const std::string submit = fmt::format(
      "#!/bin/bash\n"
      "# {}: submits the runs that have not ended as a job array, and the gathering step after\n"
      "# them. Run it again after an interruption: finished runs are skipped, interrupted ones\n"
      "# resume. With --wait it returns when the gathering step has ended, with its status.\n"
      "set -euo pipefail\n"
      "cd {}\n"
      "wait=()\n"
      "if [ \"${{1:-}}\" = \"--wait\" ]; then wait=(--wait); fi\n"
      "mapfile -t runs < slurm/runs.txt\n"
      "{}"
      "todo=\"\"\n"
      "for i in \"${{!runs[@]}}\"; do\n"
      "  ended \"${{runs[$i]}}\" || todo=\"${{todo:+$todo,}}$i\"\n"
      "done\n"
      "if [ -n \"$todo\" ]; then\n"
      "  array=$(sbatch --parsable --array=\"$todo\" slurm/array.sbatch)\n"
      "  echo \"submitted the array ${{array%%;*}}: tasks $todo\"\n"
      "  sbatch \"${{wait[@]}}\" --parsable --dependency=\"afterany:${{array%%;*}}\" "
      "slurm/gather.sbatch\n"
      "else\n"
      "  echo \"every run has ended: only the gathering step\"\n"
      "  sbatch \"${{wait[@]}}\" --parsable slurm/gather.sbatch\n"
      "fi\n",
      a.comment, root, ended_function());

  write_script(slurm / "gather.sbatch", gather);
  write_script(slurm / "submit.sh", submit);
  return fmt::format(
      "Wrote a Slurm job array of {} runs ({} cores each) in {}/slurm.\n"
      "Submit it with: bash {}/slurm/submit.sh\n"
      "(again after an interruption: finished runs are skipped; --wait returns when the gathering\n"
      "step has ended). The gathering step writes the tables into {}.\n",
      a.runs.size(), o.cpus, dir.string(), dir.string(), dir.string());
}

}  // namespace gbm::apps
