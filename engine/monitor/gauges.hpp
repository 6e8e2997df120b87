#pragma once
/// @file gauges.hpp
/// The paper's measurement system (section 3.1; DESIGN section 9) on a specimen whose axis is z:
/// virtual extensometers made of grid-point pairs, and the mean stress of a central region.
///
/// CONVENTIONS (rock mechanics): strains and stresses are compression-positive here.
/// - Axial strain of a pair: -(dz - dz0) / dz0 with dz the z-distance of its two points; the
///   specimen value is the mean over the axial pairs.
/// - Lateral strain of a pair: -(d - d0) / d0 with d the horizontal distance of its two points
///   (lateral expansion is negative); the specimen value is the mean over the lateral pairs.
/// - Volumetric strain: axial + 2 lateral (compaction positive).
/// - Axial stress of the region: -(sum V szz) / (sum V) over the zones of its grains (initial
///   volumes V; szz tension-positive in the model); its lateral stress the same of (sxx + syy) / 2.
/// Units: SI (m, Pa). Reads the model only; never writes it.

#include <cstdint>
#include <vector>

#include "engine/model/model.hpp"
#include "engine/monitor/gauge_spec.hpp"

namespace gbm::monitor {

/// Two grid points whose distance is measured, with their initial distance.
struct GaugePair {
  std::uint32_t a = 0;
  std::uint32_t b = 0;
  double length0 = 0;  ///< initial z-distance (axial) or horizontal distance (lateral) (m)
};

/// Gauges and stress region of one specimen.
struct Gauges {
  std::vector<GaugePair> axial;
  std::vector<GaugePair> lateral;
  std::vector<std::uint32_t> region_zones;  ///< zones of the central grains
  double region_volume = 0;                 ///< their initial volume (m3)
  double radius = 0;  ///< half the mean horizontal extent of the points (m): the region's scale
  double height = 0;  ///< z extent (m)
  double z_min = 0;   ///< lowest z (m)
  /// The loaded area: the mean of the top and bottom faces' areas projected on the xy plane (m2),
  /// e.g. the inscribed polygon's area for a faceted cylinder, width x depth for a box.
  double cross_section = 0;
};

/// Places gauges on the model's initial positions, following the specimen's shape (cylinder, box,
/// polyhedra, `.tess`): each gauge's target is where a horizontal ray from the axis (the centre of
/// the bounding box) at the gauge's height leaves the specimen through its tagged sides (lateral,
/// or the box's x_min ... y_max), and the gauge point is the side grid point nearest it. A model
/// without tagged sides uses the bounding radius and every point. The loaded area is the mean of
/// the top and bottom faces' areas projected on the xy plane (pi r^2 without tagged ends).
/// @throws std::invalid_argument when the model has no points, a pair would use one point twice,
///   or the region holds no zone.
Gauges place_gauges(const model::Model& m, const GaugeSpec& spec = {});

/// Strains and stress now (compression-positive; see the header).
struct GaugeReading {
  double axial_strain = 0;
  double lateral_strain = 0;
  double volumetric_strain = 0;
  double axial_stress = 0;  ///< Pa
  /// The region's mean horizontal stress, -(sum V (sxx + syy) / 2) / (sum V) (Pa): a triaxial
  /// test's confining stress as the specimen carries it.
  double lateral_stress = 0;
};

GaugeReading read_gauges(const model::Model& m, const Gauges& g);

/// The lateral strain alone (compression positive), as read_gauges gives it: cheap enough for a
/// servo to read every few cycles.
double lateral_strain(const model::Model& m, const Gauges& g);

}  // namespace gbm::monitor
