#pragma once
/// @file laguerre.hpp
/// Laguerre (power) cells of weighted seeds clipped to a convex domain, and the seed optimisation
/// that drives their morphology towards the targets. Internal to engine/geometry.

#include <cstdint>
#include <functional>
#include <vector>

#include <Eigen/Core>

#include "engine/geometry/polyhedron.hpp"
#include "engine/geometry/specimen.hpp"
#include "engine/geometry/tessellation.hpp"

namespace gbm::geometry {

/// Weighted seeds: a point belongs to the cell of the seed minimising |x - p|^2 - radius^2.
struct SeedSet {
  std::vector<Eigen::Vector3d> position;
  std::vector<double> radius;
};

/// A convex domain as the intersection of half-spaces, with a bounding box.
struct ConvexDomain {
  std::vector<Plane> planes;
  Eigen::Vector3d lo, hi;  ///< bounding box of the domain
  double volume = 0.0;
  double length = 0.0;  ///< a length scale (bounding-box diagonal), for tolerances
};

/// Label of domain plane k in ConvexCell::face_label (neighbour seeds have labels >= 0).
inline std::int64_t domain_label(std::size_t k) {
  return -static_cast<std::int64_t>(k) - 1;
}
/// Label of the faces of the starting box that the domain planes must cut away.
inline constexpr std::int64_t bounding_label = -1000000;

ConvexDomain make_convex_domain(const DomainSpec& spec);

/// Runs body(begin, end) over [0, n) split into contiguous slices, one per worker thread
/// (geometry_threads(), at least 64 items a slice), on a parallel::ThreadExecutor
/// (engine/core/parallel.hpp). Each item must be independent, so results do not depend on the
/// count.
void for_blocks(std::size_t n, const std::function<void(std::size_t, std::size_t)>& body);

/// Power cells of `seeds` clipped to `domain`. Cells of hidden seeds (not vertices of the regular
/// triangulation) are empty. Deterministic for a given input.
std::vector<ConvexCell> laguerre_cells(const SeedSet& seeds, const ConvexDomain& domain,
                                       std::size_t* hidden = nullptr);

/// Renumbers the seeds along a Morton (Z-order) curve through the domain's bounding box, so that
/// neighbouring grains get nearby ids and their grid points, zones and sub-contacts sit near each
/// other in memory (DESIGN section 5). The geometry is unchanged; ties keep the input order.
void order_along_curve(SeedSet& seeds, const ConvexDomain& domain);

/// Seeds for spec.grains: Poisson (uniform random, zero weights) or Laguerre optimised towards the
/// morphology targets. Fills report->iterations and report->hidden_seeds.
SeedSet generate_seeds(const GrainSpec& spec, const ConvexDomain& domain,
                       TessellationReport* report);

}  // namespace gbm::geometry
