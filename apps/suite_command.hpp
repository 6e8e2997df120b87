#pragma once
/// @file suite_command.hpp
/// `gbm suite`: the paper's programme on the default material, from specimens to a report.
///
/// The tests (each a folder of DIR):
///
///   ucs/          the uniaxial compression test (paper Figs. 5-6, Table 1)
///   brazilian/    the Brazilian test (Table 1's tensile strength)
///   tension/      the two-block creep test in tension with its pre-crack (Figs. 7 and 9)
///   shear/        the two-block creep test in shear
///   sweeps/       time to failure of the tension blocks against B1 and B2 at three loads
///                 (Fig. 8): six `gbm study` folders, b1-<load>/ and b2-<load>/
///   ladder/       the creep ladder, 70 to 95 % of the UCS, 100 h at most (Figs. 10-13,
///                 Table 3): a `gbm study` folder of protocol.stress_fraction
///
/// --quick runs the small specimens (150-grain cylinder, 100-grain disc); --full the 5,300-grain
/// cylinder and the 1,325-grain disc of apps/scenes/ucs.toml, brazilian.toml and creep-80.toml.
/// The scenes are built into the executable, so the suite runs from any folder. Every run is a
/// `gbm run` child process (its folder is the one `gbm run` writes, with scene.toml and run.log
/// beside it); the runs go longest first, as many at a time as the threads allow, one thread
/// each (or more when there are fewer runs than threads).
///
/// A run whose folder already holds the same scene and a summary.json is kept: a suite that was
/// interrupted resumes the runs it had not finished. At the end it writes DIR/suite.json (every
/// run's status, wall time and cycles) and, with apps/report.py and Debian's Python,
/// DIR/report.html.
///
/// With --slurm nothing runs: the planned runs become a job array, and its gathering step is
/// `gbm suite --gather` with the same tests, which runs nothing and writes suite.json and the
/// report from the runs' folders (apps/slurm.hpp, docs/slurm.md).

#include <string>
#include <vector>

#include "apps/slurm.hpp"

namespace gbm::apps {

struct SuiteOptions {
  bool full = false;  ///< the full specimens (--full); the small ones otherwise
  std::string out_dir = "out/suite";
  int threads = 0;                ///< threads in all; 0 = the machine's
  std::vector<std::string> only;  ///< test names; all when empty
  bool quiet = false;             ///< no progress lines
  bool report = true;             ///< write report.html at the end
  SlurmOptions slurm;             ///< --slurm: write a job array instead of running
  bool gather = false;            ///< run nothing: suite.json and the report from the folders
};

/// The names of the suite's tests, in the report's order.
const std::vector<std::string>& suite_tests();
/// The optional ones among them: they run only when --only names them (triaxial: the envelope
/// and the triaxial creep ladder; temperature; minerals: three seeds of the mineral and the
/// one-mineral specimen and their 80 % creep; intragranular: three seeds with and without
/// sub-grains, docs/suite.md).
bool optional_suite_test(const std::string& name);

/// The built-in scene `name` (apps/scenes/<name>.toml at build time).
/// @throws InputError for an unknown name.
std::string builtin_scene(const std::string& name);

/// Runs the suite (see the header); returns a short text of what ran and where the report is.
/// @param exe path of this gbm executable (the runs are its `run` subcommand)
/// @throws InputError for a bad option (before anything runs); std::runtime_error when a run
///   failed (after the report of the others is written) or writing fails.
std::string run_suite(const SuiteOptions& o, const std::string& build, const std::string& exe);

}  // namespace gbm::apps
