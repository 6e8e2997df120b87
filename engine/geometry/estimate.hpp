#pragma once
/// @file estimate.hpp
/// What a specimen will cost before it is built: zones, grid points and memory from its spec
/// alone, and the refusal of specimens that cannot be built on this machine or at all.
///
/// EQUATIONS (fitted to measured meshes of the default cylinder, docs/limits.md)
/// - fan zoning: 34 zones per grain (33.9 for 5,300 grains, 33.5 for 20,000);
/// - refined zoning: the larger of the fan's count and 63.6 V / h^3 (V the domain volume, h =
///   max_edge; 447,100 zones measured at h = 3 mm against 462,000 estimated, 1,580,717 at 2 mm
///   against 1,560,000);
/// - memory of a run: 2.4 kB per zone (the default run peaks at 411 MB for 179,836 zones) plus
///   the tessellation's 6.2 kB per grain (124 MB for 20,000 grains).
/// - with a Neper .tess import the grain count is the file's, unknown here: the estimate uses
///   spec.grains.count.
///
/// UNITS: lengths in m, bytes.

#include <cstddef>
#include <string>

#include "engine/geometry/specimen.hpp"

namespace gbm::geometry {

struct SizeEstimate {
  double volume = 0;  ///< domain volume (m3)
  double zones = 0;
  double bytes = 0;   ///< memory of a run
  double aspect = 0;  ///< the domain's largest extent over its smallest
};

SizeEstimate estimate_size(const SpecimenSpec& spec);

/// The largest extent over the smallest that a domain may have.
inline constexpr double max_domain_aspect = 1000.0;

/// Refuses (InputError naming the key, the value and what it needs) a specimen
/// - whose domain is more than max_domain_aspect times longer than it is wide (no tessellation
///   can zone a needle or a sheet with grains of any sensible shape);
/// - that needs more than 2^32 - 1 zones (the ids are 32-bit);
/// - whose estimated memory exceeds `available_bytes` (0: no memory check).
/// @param source the scene's name for the diagnostics
void check_size(const SpecimenSpec& spec, double available_bytes, const std::string& source);

/// Physical memory of this machine (bytes), 0 when unknown.
double physical_memory();

}  // namespace gbm::geometry
