#pragma once
/// @file localisation.hpp
/// How localised a set of cracks is: the densest planar band of a given width that they fill,
/// against the same for an even spread over the specimen.
///
/// DEFINITIONS
/// - A band of unit normal n, offset o and width w holds the points p with |p . n - o| <= w / 2.
/// - densest_band: the band of width w holding the most points, over all orientations: 1,500
///   normals spread evenly over a hemisphere (a Fibonacci lattice, about 3.7 degrees apart), then
///   a finer search of +-4 degrees in 0.5-degree steps about the best one. For each normal the
///   projections are counted in bins of w / 8 and the band is the best run of 8 bins, so its
///   offset is found to w / 8 and its share can fall short of the exact optimum by up to one bin.
/// - localisation: the share of the cracks in their densest band, divided by the share of the
///   crack sites (every sub-contact: where a crack can form) in that same band, the share an
///   even spread of cracks would give there. An even spread scores near 1 (a little above for
///   few cracks, whose densest band is partly chance). A fracture zone holding every crack scores
///   1 / (the band's share of the specimen): on a 50 x 100 mm cylinder with 8 mm bands, about 6
///   for a plane at 30 degrees to the axis (the band holds 2 w / h = 16 % of the volume), 12.5
///   across the axis, 5 along it.
/// - planarity: the band's share of the cracks, divided by the mean share that the cracks turned
///   about the specimen's axis (the vertical line through the sites' centroid) by 0, 10, ...,
///   350 degrees leave in that same band. A cloud that is axisymmetric, such as cracks gathered in
///   the core of the specimen, fills the band of any orientation about the axis alike and scores
///   1 however high its index; a planar fracture zone scores above 1, since turned copies of it
///   leave the band. The index says how concentrated the cracks are, the planarity whether they
///   form a plane.
/// - The width used by the UCS protocol is two equivalent grain diameters,
///   d = (6 V / (pi grains))^(1/3), V the specimen's volume.
///
/// UNITS: lengths in m, angles in degrees, shares dimensionless. Deterministic: the result
/// depends only on the points and their order-independent counts.

#include <array>
#include <cstddef>
#include <span>

#include "engine/model/model.hpp"

namespace gbm::monitor {

using Point = std::array<double, 3>;

/// The densest band of a set of points (see DEFINITIONS).
struct Band {
  std::array<double, 3> normal{0.0, 0.0, 1.0};  ///< unit normal, z >= 0
  double offset = 0;                            ///< centre of the band along the normal (m)
  double width = 0;                             ///< (m)
  std::size_t inside = 0;                       ///< points inside
  double share = 0;                             ///< inside / points (0 for no points)
};

/// Localisation of a set of cracks relative to the crack sites.
struct Localisation {
  std::size_t cracks = 0;    ///< cracks measured
  Band band;                 ///< their densest band
  double even_share = 0;     ///< share of the sites in the cracks' densest band
  double index = 0;          ///< band.share / even_share (0 when invalid)
  double angle_to_axis = 0;  ///< angle between the band's plane and the z axis (degrees)
  double rotated_share = 0;  ///< mean share of the turned cracks in the band (DEFINITIONS)
  double planarity = 0;      ///< band.share / rotated_share (0 when invalid)
  bool valid = false;        ///< false for fewer than 20 cracks or no sites
};

/// The densest band of width `width` (m) over all orientations.
/// @pre width > 0
Band densest_band(std::span<const Point> points, double width);

/// The share of `points` inside the band of unit normal `normal`, width `width`, centred at
/// `offset` (exact, no bins).
double band_share(std::span<const Point> points, const std::array<double, 3>& normal, double offset,
                  double width);

/// Localisation of `cracks` against `sites` for bands of width `width` (m).
Localisation localisation(std::span<const Point> cracks, std::span<const Point> sites,
                          double width);

/// Centres of every sub-contact of the model (mid-point of A's grid point and B's weighted point):
/// the sites where cracks can form.
std::vector<Point> crack_sites(const model::Model& m);

/// Equivalent grain diameter (m): the diameter of a sphere of the mean grain volume, from the
/// zones' initial volumes.
double equivalent_grain_diameter(const model::Model& m);

}  // namespace gbm::monitor
