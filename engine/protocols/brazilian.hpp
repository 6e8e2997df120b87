#pragma once
/// @file brazilian.hpp
/// Brazilian (indirect tensile) test of a disc whose axis is z: the disc (a cylinder with
/// height = thickness t, diameter D) is loaded diametrically along x between two flat platens.
/// - Each platen holds the surface grid points within a contact arc of half-angle
///   `contact_half_angle` about the x axis (the points with x0 >= R cos(alpha) on its side). This
///   is a loading strip of width 2 R sin(alpha) across the whole thickness.
/// - The two strips move towards each other at rate x D / 2 each. With platen friction (the
///   default, as steel jaws grip the disc) their y and z are held; without it only x is
///   prescribed.
/// - Load P: the mean of the two strips' x reactions. Tensile strength 2 P / (pi D t) at the peak
///   load.
/// - Every `record_interval` cycles the protocol records the cycle, time, platen displacement
///   (closure), load, tensile stress 2 P / (pi D t), crack counts, equilibrium ratio (of the last
///   cycle, and the mean of the adaptive rate's samples) and the closure rate over D.
/// - It stops when the load has fallen below `stop_fraction` of its peak, at the closure limit
///   (`strain_limit` x D), or at `max_cycles`.
/// - Snapshots: peak and end.
/// Units: SI; in quasi-static mode a rate is per cycle.

#include <string>
#include <vector>

#include "engine/geometry/zoning.hpp"
#include "engine/model/model.hpp"
#include "engine/protocols/brazilian_spec.hpp"
#include "engine/protocols/protocol.hpp"
#include "engine/solver/settings.hpp"

namespace gbm::protocols {

struct BrazilianResult {
  double peak_load = 0;          ///< N
  double tensile_strength = 0;   ///< 2 P / (pi D t) at the peak (Pa)
  double closure_at_peak = 0;    ///< m
  double diameter = 0;           ///< from the points' extent (m)
  double thickness = 0;          ///< (m)
  std::size_t strip_points = 0;  ///< grid points held by each platen (the smaller of the two)
  long cycles = 0;
  double time = 0;
  std::size_t cracks_tensile = 0;
  std::size_t cracks_shear = 0;
  std::string stop_reason;
  /// Columns: cycle, time, platen_displacement, load, tensile_stress, cracks_tensile,
  /// cracks_shear, max_ratio, mean_sampled_ratio, strain_rate.
  std::vector<std::vector<double>> series;
};

std::vector<std::pair<std::string, std::string>> brazilian_columns();

/// @throws InputError for impossible spec values or a disc without grid points in a strip.
/// Checkpoints: after every record the observer is asked whether one is due, and given the whole
/// state if so; with `resume` the test continues from that record (see run_creep).
BrazilianResult run_brazilian(model::Model& m, const geometry::Mesh* mesh,
                              const solver::Settings& settings, const BrazilianSpec& spec,
                              Observer& observer, const StateBag* resume = nullptr);

}  // namespace gbm::protocols
