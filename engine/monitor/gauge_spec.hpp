#pragma once
/// @file gauge_spec.hpp
/// Where a specimen's gauges sit (gauges.hpp): a plain spec struct that io fills from a scene.

namespace gbm::monitor {

/// The axial gauges' end offset is at most this fraction of the specimen's height: a longer one
/// is cut to it (the default on a short specimen), or refused when a scene writes it.
inline constexpr double max_end_offset_fraction = 0.25;

/// Where the gauges sit, as fractions of the specimen.
struct GaugeSpec {
  /// Axial pairs sit this far from the top and bottom ends (m); the paper's 10 mm. Clamped to a
  /// quarter of the height for short specimens.
  double end_offset = 0.010;
  int axial_pairs = 2;    ///< on the surface, at equally spaced angles from 0
  int lateral_pairs = 3;  ///< diametrically opposite, at mid-height, equally spaced over 180 deg
  /// The stress region: grains whose centroid lies within this fraction of the radius from the
  /// axis and this fraction of the half-height from mid-height.
  double region_radius_fraction = 0.5;
  double region_height_fraction = 0.5;
};

}  // namespace gbm::monitor
