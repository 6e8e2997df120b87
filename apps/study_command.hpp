#pragma once
/// @file study_command.hpp
/// `gbm study`: the speed-accuracy trade of one knob. Sweeps any key of a scene over a list of
/// values, runs `gbm run` once per value (several at a time when threads allow, each in a process
/// of its own), and writes a table of cost (cycles, wall time, peak memory) against the results
/// and their errors relative to the reference value (the most accurate one of the sweep):
///
///   DIR/study.json             what was swept, for --gather
///   DIR/runs/NN/scene.toml     the scene of value NN; DIR/runs/NN/ is its `gbm run` folder
///   DIR/runs/NN/run.log        its standard output and error
///   DIR/study.csv, study.md    the table (CSV: one column per figure; Markdown: value (error))
///   DIR/study.png              cost against error, drawn by apps/plot_study.py when Python is
///                              found
///
/// A run folder that already holds the same scene.toml and a summary.json is kept rather than run
/// again, so an interrupted study resumes where it stopped.
///
/// With --slurm nothing runs: it writes the job array of the runs, its gathering step
/// (`gbm study --gather --out DIR`) and DIR/slurm/submit.sh, which submits both (apps/slurm.hpp).

#include <filesystem>
#include <string>
#include <vector>

#include "apps/slurm.hpp"

namespace gbm::apps {

struct StudyOptions {
  std::string scene_path;           ///< scene file; the built-in default when empty
  std::string scene_text;           ///< the base scene's text instead of a file, when not empty
  std::string scene_label;          ///< names scene_text in diagnostics and study.json
  std::string knob;                 ///< dotted scene key swept
  std::vector<std::string> values;  ///< its values (TOML, or strings with units)
  std::vector<std::string> sets;    ///< "KEY=VALUE" set in every run
  std::string reference;            ///< value the errors are relative to; the last when empty
  std::string out_dir = "out/study";
  int threads = 0;      ///< threads in all; 0 = the machine's
  int jobs = 0;         ///< runs at a time; 0 = threads / 2 (at least 1, at most the values)
  SlurmOptions slurm;   ///< --slurm: write a job array instead of running
  bool gather = false;  ///< only rebuild the table of an existing DIR
};

/// A study's folder, written and ready to run.
struct StudyPlan {
  std::string protocol;                     ///< "ucs", "brazilian" or "creep"
  std::vector<std::string> values;          ///< the knob's values, in order
  std::vector<std::filesystem::path> runs;  ///< DIR/runs/NN, one per value
  std::vector<bool> finished;               ///< kept from an earlier run (same scene, summary)
  int threads = 1, jobs = 1, per_run = 1;   ///< threads in all, runs at a time, threads each
};

/// Validates the options and every scene of the sweep, and writes DIR/study.json and
/// DIR/runs/NN/scene.toml (a run whose folder holds the same scene and a summary.json is kept).
/// Nothing runs. @throws as run_study.
StudyPlan prepare_study(const StudyOptions& o, const std::string& build);

/// Rebuilds DIR/study.csv and DIR/study.md from DIR/study.json and the runs' summaries; returns
/// the Markdown table. @throws std::runtime_error when study.json is missing or unreadable.
std::string gather_study(const std::string& dir);

/// The study (see the header). Every scene of the sweep is built and validated before any run
/// starts. Returns the Markdown table (or, with --slurm, what to submit).
/// @param exe path of this gbm executable (the runs are its `run` subcommand)
/// @throws InputError for a bad knob, value, option or scene; std::runtime_error when writing
///   or starting a run fails.
std::string run_study(const StudyOptions& o, const std::string& build, const std::string& exe);

}  // namespace gbm::apps
