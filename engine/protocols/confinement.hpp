#pragma once
/// @file confinement.hpp
/// The confining pressure of a triaxial test (compression or creep): a membrane on the specimen's
/// lateral surface, which follows the deformed surface (Solver::set_pressure), not a rigid wall.
///
/// - The membrane is the surface's triangles tagged lateral (a cylinder's curved surface, every
///   other free face of explicit polyhedra) or x_min ... y_max (a box's sides).
/// - Hydrostatic load-up (load_hydrostatic): the bottom platen stands still in z, the top
///   platen's z is released and the top face carries the pressure too, so the specimen is loaded
///   on every face; the pressure rises at `rate` to p in steps of ramp_step cycles and the model
///   is then relaxed to `ratio` and until the bottom platen carries p to 0.2 % (at most `cycles`
///   cycles). The state then (strains, the region's
///   axial and lateral stresses, the bottom platen's stress) is the closed-form check: the
///   lateral and axial stresses are p and the volumetric strain is p / K.
/// - Then the top face's pressure is taken off, its z drive restored (at rest), and the membrane
///   keeps p on the lateral surface while the protocol loads axially.
/// Units: SI (Pa; the rate per unit time, per cycle in quasi-static mode).

#include <array>
#include <cstdint>
#include <vector>

#include "engine/core/bound.hpp"
#include "engine/geometry/zoning.hpp"
#include "engine/model/model.hpp"
#include "engine/monitor/gauges.hpp"
#include "engine/protocols/confining_spec.hpp"

namespace gbm::solver {
class Solver;
}

namespace gbm::protocols {

/// Adds a Diagnostic for every confinement value out of range.
void check_confinement(std::vector<Diagnostic>& d, const ConfiningSpec& s);

/// The state at the end of the hydrostatic load-up (compression positive).
struct HydrostaticState {
  long cycles = 0;         ///< the load-up's and relaxation's
  bool converged = false;  ///< the relaxation reached the ratio
  double ratio = 0.0;      ///< the unbalanced-force ratio it reached
  double axial_strain = 0.0, lateral_strain = 0.0, volumetric_strain = 0.0;
  double axial_stress = 0.0;    ///< the region's (Pa)
  double lateral_stress = 0.0;  ///< the region's mean horizontal stress (Pa)
  double platen_stress = 0.0;   ///< the bottom platen's force over the cross-section (Pa)
  long cracks = 0;              ///< sub-contacts broken by then

  template <class Self, class V>
  static void fields(Self& s, V&& v) {
    v("hydrostatic_cycles", s.cycles);
    v("hydrostatic_converged", s.converged);
    v("hydrostatic_ratio", s.ratio);
    v("hydrostatic_axial_strain", s.axial_strain);
    v("hydrostatic_lateral_strain", s.lateral_strain);
    v("hydrostatic_volumetric_strain", s.volumetric_strain);
    v("hydrostatic_axial_stress", s.axial_stress);
    v("hydrostatic_lateral_stress", s.lateral_stress);
    v("hydrostatic_platen_stress", s.platen_stress);
    v("hydrostatic_cracks", s.cracks);
  }
};

/// The membrane's triangles (the lateral surface) and the top face's.
std::vector<std::array<std::uint32_t, 3>> membrane_triangles(const geometry::Mesh& mesh);
std::vector<std::array<std::uint32_t, 3>> top_triangles(const geometry::Mesh& mesh);

/// Runs the hydrostatic load-up on `solver`, whose top and bottom platens are driven in z, and
/// leaves the membrane's pressure on with both platens at rest (their drives as before, at zero
/// velocity). @throws solver::SolverError when cycling fails.
HydrostaticState load_hydrostatic(const model::Model& m, const geometry::Mesh& mesh,
                                  solver::Solver& solver, const monitor::Gauges& gauges,
                                  const ConfiningSpec& spec);

}  // namespace gbm::protocols
