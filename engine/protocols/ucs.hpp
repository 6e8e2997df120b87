#pragma once
/// @file ucs.hpp
/// Uniaxial compression between two platens (DESIGN section 10). The specimen's axis is z.
/// - The platens are the grid points tagged top and bottom. They move towards each other at a
///   constant rate, each at half of it: v = rate x height / 2. Without platen friction (the
///   default) only their z velocity is prescribed. With friction their x and y are held too.
/// - Every `record_interval` cycles the protocol records:
///   - the cycle and time;
///   - the platen displacement (the closure of the platens) and the platen strain (closure /
///     height);
///   - the gauge strains (axial, lateral, volumetric) and the stress of the central region;
///   - the platen stress (the mean of the two platen forces over the initial cross-section);
///   - the crack counts and the equilibrium ratio (of the record's last cycle, and the mean of the
///     samples the adaptive rate took over the record), and the platen strain rate.
///   Everything is compression-positive.
/// - It stops when the region stress has fallen below `stop_fraction` of its peak, at the strain
///   limit (platen strain), or at `max_cycles`.
/// - Snapshots are taken at the pre-peak records nearest each fraction of the peak (default 0.5
///   and 1), through a SnapshotLadder, and at the end.
/// Units: SI; in quasi-static mode time is in cycles (dt = 1), so a rate is per cycle.

#include <span>
#include <string>
#include <vector>

#include "engine/geometry/zoning.hpp"
#include "engine/model/model.hpp"
#include "engine/monitor/derived.hpp"
#include "engine/monitor/gauges.hpp"
#include "engine/monitor/localisation.hpp"
#include "engine/protocols/confinement.hpp"
#include "engine/protocols/protocol.hpp"
#include "engine/protocols/ucs_spec.hpp"
#include "engine/solver/settings.hpp"

namespace gbm::protocols {

/// Why the lateral servo took over: the stress lateral_from reached, or (automatic) dilatancy or
/// a dip below the peak.
enum class ServoTrigger { none, stress, dilatancy, dip };

/// The automatic take-over rule, on the records so far (the last one included): dilatancy when
/// over the last `dilatancy_records` records the lateral expansion grew by more than half the
/// axial shortening; a dip when the last stress is below 99 % of `peak`, the largest so far.
/// Nothing before the first crack (`cracked` false): a blip of an intact specimen is elastic.
ServoTrigger lateral_trigger(std::span<const double> axial_strain,
                             std::span<const double> lateral_strain, double stress, double peak,
                             bool cracked);

/// When the lateral servo drives (PostPeak::lateral), decided after every record. With
/// `lateral_from` > 0 it takes over at the first record at or above that stress; with 0 at
/// lateral_trigger's dilatancy or dip. A take-over at a dip is handed back when the stress then
/// climbs past the peak it had when it took over: the dip was a burst of cracks on the way up.
/// Any other take-over holds to the end.
class LateralSwitch {
 public:
  explicit LateralSwitch(double lateral_from) : from_(lateral_from) {}
  /// The records so far (the last one included), the last stress, the peak so far (the last
  /// stress included) and whether anything has cracked. @return whether the servo drives now
  bool update(std::span<const double> axial_strain, std::span<const double> lateral_strain,
              double stress, double peak, bool cracked);
  bool on() const { return on_; }
  ServoTrigger trigger() const { return trigger_; }
  long handbacks() const { return handbacks_; }
  /// The switch's state for a checkpoint.
  void save_state(StateBag& b) const;
  void load_state(const StateBag& b);

 private:
  double from_;
  bool on_ = false;
  ServoTrigger trigger_ = ServoTrigger::none;
  double peak_at_switch_ = 0.0;
  long handbacks_ = 0;
};

struct UcsResult {
  /// From the region stress and gauge strains; in a triaxial test from the deviatoric stress
  /// (axial - p) and the strains since the hydrostatic state, its peak the deviatoric strength.
  monitor::CompressionProperties properties;
  double confining_pressure = 0;  ///< (Pa); 0 for the uniaxial test
  double peak_axial_stress = 0;   ///< the strength: the largest region axial stress (Pa)
  HydrostaticState hydrostatic;   ///< the hydrostatic load-up's end (triaxial only)
  /// The onset of dilatancy (of the deviatoric loading in a triaxial test: its volumetric strain
  /// counted from the hydrostatic state).
  monitor::DilatancyOnset dilatancy;
  /// The (deviatoric) stress of the last record over the peak: near 0 for a brittle collapse,
  /// near 1 for a ductile flow.
  double residual_fraction = 0;
  monitor::CompressionProperties platen;  ///< from the platen stress and platen strain
  long cycles = 0;
  double time = 0;
  std::size_t cracks_tensile = 0;
  std::size_t cracks_shear = 0;
  std::size_t cracks_tensile_pre_peak = 0;
  std::size_t cracks_shear_pre_peak = 0;
  /// How localised the cracks after the peak are (monitor/localisation.hpp), in bands two
  /// equivalent grain diameters wide; and the same for the cracks up to the peak.
  monitor::Localisation localisation;
  monitor::Localisation localisation_pre_peak;
  long relaxation_cycles = 0;  ///< cycles spent relaxing with the platens stopped (relax)
  long servo_cycle = -1;       ///< the cycle at which the lateral servo took over (-1: never)
  long servo_handbacks = 0;    ///< servo take-overs at a dip that the stress then climbed past
  std::string stop_reason;     ///< "post-peak", "strain limit", "lateral limit" or "cycle limit"
  /// Columns recorded, in order: cycle, time, platen_displacement, platen_strain, axial_strain,
  /// lateral_strain, volumetric_strain, axial_stress, platen_stress, cracks_tensile,
  /// cracks_shear, max_ratio, mean_sampled_ratio, strain_rate; a triaxial test adds
  /// lateral_stress (the region's mean horizontal stress) and deviatoric_stress (axial - p). The
  /// strains are the gauges' since the specimen was built (the hydrostatic part included).
  std::vector<std::vector<double>> series;
};

/// Column names and units of the UCS records (`confined`: a triaxial test's).
std::vector<std::pair<std::string, std::string>> ucs_columns(bool confined = false);

/// Runs the test on `m` (its zoned mesh is needed when settings.contact_search is on).
/// @throws InputError for impossible spec values (non-positive rate, stop fraction outside (0, 1),
///   ...), before any cycling; solver::SolverError when cycling fails.
///
/// Checkpoints: after every record the observer is asked whether one is due, and given the whole
/// state if so; with `resume` the test continues from that record (see run_creep).
UcsResult run_ucs(model::Model& m, const geometry::Mesh* mesh, const solver::Settings& settings,
                  const UcsSpec& spec, Observer& observer, const StateBag* resume = nullptr);

}  // namespace gbm::protocols
