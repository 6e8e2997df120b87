#pragma once
/// @file shapes.hpp
/// Test specimens: explicit polyhedra (a box, the paper's two bonded cubes), a small bonded
/// Laguerre box, and the platens that squeeze it.

#include <Eigen/Core>

#include "engine/geometry/specimen.hpp"
#include "engine/geometry/tessellation.hpp"
#include "engine/geometry/zoning.hpp"
#include "engine/model/model.hpp"
#include "engine/solver/solver.hpp"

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

/// A small bonded Laguerre box (5 x 5 x 10 mm, `grains` grains, four morphology iterations),
/// fan-zoned, of the default material.
inline model::Model small_box(int grains = 40) {
  geometry::SpecimenSpec spec;
  spec.domain.kind = geometry::DomainKind::box;
  spec.domain.box_size = Eigen::Vector3d(0.005, 0.005, 0.01);
  spec.grains.count = grains;
  spec.grains.morphology.iterations = 4;
  return model::build_model(geometry::zone_tessellation(geometry::tessellate(spec), spec.zoning),
                            model::Material{});
}

/// The bottom held, the top held sideways and moving in z at `velocity`.
inline std::vector<solver::BoundaryCondition> platens(double velocity) {
  using geometry::Boundary;
  using solver::Drive;
  return {{Boundary::bottom, 0, Drive::fixed, 0}, {Boundary::bottom, 1, Drive::fixed, 0},
          {Boundary::bottom, 2, Drive::fixed, 0}, {Boundary::top, 0, Drive::fixed, 0},
          {Boundary::top, 1, Drive::fixed, 0},    {Boundary::top, 2, Drive::velocity, velocity}};
}

}  // namespace gbm::test
