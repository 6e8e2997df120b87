#pragma once
/// @file protocol_table.hpp
/// What `gbm run` needs of each laboratory protocol, one row per protocol: its name, its record
/// columns, the criteria that stop it (for the progress line), and its run with the summary it
/// writes. A new protocol adds a row (protocol_table.cpp); run_command.cpp only dispatches.

#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "engine/core/state.hpp"
#include "engine/geometry/zoning.hpp"
#include "engine/model/model.hpp"
#include "engine/protocols/protocol.hpp"
#include "engine/solver/settings.hpp"
#include "io/results.hpp"
#include "io/scene.hpp"

namespace gbm::apps {

/// A summary's entries, in the order written to summary.json.
using Summary = std::vector<std::pair<std::string, io::SummaryValue>>;

/// What the progress line needs of a protocol: the criteria that stop it.
struct ProgressLimits {
  std::string test;            ///< "ucs", "brazilian", "creep"
  double strain_limit = NAN;   ///< UCS: platen strain
  double lateral_limit = NAN;  ///< UCS under the lateral servo: lateral expansion
  double stop_fraction = NAN;  ///< UCS, Brazilian: of the peak, after it
  double target = NAN;         ///< creep: the held stress (Pa)
  double max_time = NAN;       ///< creep: real time (s)
};

/// One protocol's row.
struct ProtocolRow {
  io::Scene::Protocol kind;
  const char* name;  ///< as in summary.json's "protocol"
  /// A compression test: a run stopped by the solver reports the UCS and moduli of its records.
  bool compression;
  /// The record columns of the scene's test.
  std::vector<std::pair<std::string, std::string>> (*columns)(const io::Scene& scene);
  ProgressLimits (*limits)(const io::Scene& scene);
  /// Runs the test (from `resume` when not null), appends its summary entries and returns its
  /// cycles. @throws InputError, solver::SolverError as the protocol does
  long (*run)(const io::Scene& scene, model::Model& m, const geometry::Mesh& mesh,
              const solver::Settings& settings, protocols::Observer& observer,
              const StateBag* resume, Summary& summary);
};

/// The row of `kind`.
const ProtocolRow& protocol_row(io::Scene::Protocol kind);

}  // namespace gbm::apps
