#pragma once
/// @file settings.hpp
/// Settings of the mechanical cycle, as a plain struct (SI units). Filled from a scene's [solver]
/// section by io/scene, or directly by code; validated by the Solver before any cycling.

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <vector>

#include "engine/core/bound.hpp"

namespace gbm::solver {

enum class Mode { quasi_static, dynamic };

/// The least local damping a quasi-static model accepts: undamped it never settles
/// (docs/limits.md).
inline constexpr double min_quasi_static_damping = 0.01;
/// Whether a quasi-static model damped by `alpha` settles (false for NaN).
inline constexpr bool damping_settles(double alpha) {
  return alpha >= min_quasi_static_damping;
}
inline constexpr const char* quasi_static_damping_range = ">= 0.01 and < 1 in quasi-static mode";
inline constexpr const char* quasi_static_damping_message =
    "without damping a quasi-static model never settles; use mode = \"dynamic\" for an undamped "
    "model";

/// The largest safety factor a quasi-static model accepts: its masses give omega_max dt = 4 safety
/// at most, and central differences are stable up to 2 (docs/limits.md).
inline constexpr double max_quasi_static_safety = 0.5;

/// The [solver] keys' accepted ranges (engine/core/bound.hpp): the scene reader and the solver's
/// check use these, and no other. The quasi-static limits above and contact_gap <= 2 skin are
/// rules between keys, checked where both are known.
namespace bounds {
inline constexpr Bound damping{"solver.damping", Interval::closed_open(0.0, 1.0), ">= 0 and < 1",
                               "dimensionless", "local damping"};
inline constexpr Bound safety{"solver.safety", Interval::open_closed(0.0, 1.0), "> 0 and <= 1",
                              "dimensionless", "the time-step safety factor"};
inline constexpr Bound runaway_fraction{"solver.runaway_fraction", Interval::open_closed(0.0, 10.0),
                                        "> 0 and <= 10", "dimensionless",
                                        "the runaway limit's fraction of the median zone edge"};
inline constexpr Bound threads{"solver.threads", Interval::closed(0.0, 1024.0),
                               ">= 0 and <= 1024 (0 = all cores)", "", "the thread count"};
inline constexpr Bound skin{"solver.skin", Interval::open_closed(0.0, 1.0), "> 0 and <= 1 m",
                            "length (m)", "the contact search's skin distance"};
inline constexpr Bound contact_gap{"solver.contact_gap", Interval::closed(0.0, 2.0),
                                   ">= 0 and <= 2 skin", "length (m)",
                                   "the contact search's detection gap"};
}  // namespace bounds

/// How quasi-static mass scaling bounds the largest eigenvalue of M^-1 K (grid_point.hpp).
enum class MassBound {
  worst_case,  ///< 4 max(k / m), the bound that holds for any assembly (masses m = 2 k)
  measured,    ///< Lanczos steps on diag(k)^-1 K at set-up, with a 10 % margin
};

class Communicator;

/// A run spread over ranks (Solver::distribute): the ranks' communicator and each grain's rank.
struct Distribution {
  std::shared_ptr<Communicator> communicator;
  std::vector<std::uint32_t> grain_rank;
};

struct Settings {
  Mode mode = Mode::quasi_static;
  /// Local damping factor alpha, in [0, 1) (>= min_quasi_static_damping when quasi-static): 0.7
  /// (PFC's default; 3DEC's is 0.8) relaxes the default specimen to equilibrium in fewer cycles
  /// (docs/solver.md, "Mass scaling and damping").
  double damping = 0.7;
  double safety = 0.5;  ///< dynamic: fraction of the critical step; quasi-static: mass margin
  /// Quasi-static: the eigenvalue bound the masses are scaled to; either way omega_max dt is at
  /// most 4 safety (sqrt(2) at the default 0.5).
  MassBound mass_bound = MassBound::measured;
  int threads = 0;      ///< worker threads; 0 = all hardware threads
  bool serial = false;  ///< run the stage table on the calling thread (no flow graph)
  Eigen::Vector3d gravity = Eigen::Vector3d::Zero();  ///< body acceleration (m/s2), real masses
  /// A cycle stops with an error when a grid point moves more than this fraction of the median
  /// zone edge in one step (a runaway).
  double runaway_fraction = 0.25;
  /// Contact search between grains that were not neighbours (needs the mesh): a broad-phase stage
  /// runs before the sub-contact stage whenever a grid point has moved more than skin / 2 since the
  /// last search, creating unbonded sub-contacts within `contact_gap` and retiring search-made ones
  /// that opened by more than 2 skin. Masses (and the dynamic time step) are recomputed after a
  /// search that changed the sub-contacts.
  bool contact_search = false;
  double skin = 1.0e-4;         ///< (m), > 0 when contact_search is on; 0.1 mm
  double contact_gap = 5.0e-5;  ///< (m), in [0, 2 skin]; 0.05 mm
  /// Set by an application that runs across ranks (apps/ranks.hpp): the Solver distributes
  /// itself at construction. Null: one process.
  std::shared_ptr<const Distribution> distribution;
};

}  // namespace gbm::solver
