#pragma once
/// @file shapes.hpp
/// Explicit polyhedra for tests: a box, and the paper's two bonded cubes.

#include <Eigen/Core>

#include "engine/geometry/specimen.hpp"
#include "engine/geometry/tessellation.hpp"
#include "engine/geometry/zoning.hpp"
#include "engine/model/model.hpp"

namespace gbm::test {

/// The paper's two-block cube edge (m).
inline constexpr double cube_edge = 0.0025;

/// The eight corners of the box [lo, hi] as an explicit polyhedron.
inline geometry::ConvexPolyhedronSpec box(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  geometry::ConvexPolyhedronSpec p;
  for (int k = 0; k < 8; ++k) {
    p.vertices.emplace_back(k & 1 ? hi.x() : lo.x(), k & 2 ? hi.y() : lo.y(),
                            k & 4 ? hi.z() : lo.z());
  }
  return p;
}

/// Two cubes of edge cube_edge stacked in z (grain 0 below, grain 1 above), bonded on their
/// shared face, zoned as `zoning` says.
inline model::Model two_cubes(const model::Material& material,
                              const geometry::ZoningSpec& zoning = {}) {
  constexpr double e = cube_edge;
  geometry::SpecimenSpec spec;
  spec.domain.kind = geometry::DomainKind::polyhedra;
  spec.domain.polyhedra = {box({-e / 2, -e / 2, 0.0}, {e / 2, e / 2, e}),
                           box({-e / 2, -e / 2, e}, {e / 2, e / 2, 2 * e})};
  spec.grains.regularisation = 0.0;
  spec.zoning = zoning;
  return model::build_model(geometry::zone_tessellation(geometry::tessellate(spec), spec.zoning),
                            material);
}

}  // namespace gbm::test
