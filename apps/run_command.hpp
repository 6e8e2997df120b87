#pragma once
/// @file run_command.hpp
/// `gbm run`: tessellates a scene's specimen, builds the model, runs the scene's laboratory test
/// ([protocol] kind: "ucs" or "brazilian") and writes the run folder as it goes (io/results.hpp):
/// results.h5, series.csv, snapshot_<name>.xdmf and, at the end, summary.json. Returns the
/// summary's JSON text.

#include <string>

#include "apps/files.hpp"
#include "engine/core/state.hpp"
#include "io/scene.hpp"

namespace gbm::apps {

/// Checkpoints of a run (creep tests: after a creep step; the short-term tests write none).
struct RunCheckpoints {
  /// Wall seconds between checkpoints (DIR/checkpoint.h5, written atomically); 0: none.
  double interval_s = 600;
  /// The state to continue from (io::read_checkpoint of DIR/checkpoint.h5), or null.
  const StateBag* resume = nullptr;
};

/// @param threads overrides [solver] threads when >= 0
/// @param progress when true, shows the progress line on stderr (apps/run_progress.hpp)
/// A run that ends removes its checkpoint. SIGTERM (a scheduler's time limit) or SIGINT ends the
/// run at its next place to continue from (a record, a creep step): a checkpoint is written there
/// (unless checkpoints are off), then summary.json with what was measured so far and the stop
/// reason "interrupted by SIGTERM: ...", and protocols::Interrupted is thrown; across ranks every
/// rank stops at the same place. A second signal ends the process at once.
/// @throws InputError, GeometryError, solver::SolverError, protocols::Interrupted,
///   std::runtime_error (writing).
std::string run_scene(const io::Scene& scene, const std::string& out_dir, const std::string& build,
                      int threads, bool progress, const RunCheckpoints& checkpoints = {});

/// `gbm run --resume DIR`: the scene, thread count and state of DIR/checkpoint.h5, continued.
/// @param threads the checkpoint's thread count when < 0
/// @throws InputError when DIR holds no readable checkpoint; as run_scene.
std::string resume_run(const std::string& dir, const std::string& build, int threads, bool progress,
                       double interval_s);

/// The signal that interrupted the last run (SIGTERM or SIGINT), 0 if none.
int stop_signal();

}  // namespace gbm::apps
