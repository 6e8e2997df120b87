#pragma once
/// @file regularise.hpp
/// Removal of short edges from a tessellation (Neper-style regularisation). Internal to
/// engine/geometry.

#include <cstddef>
#include <vector>

#include "engine/geometry/tessellation.hpp"

namespace gbm::geometry {

struct RegularisationResult {
  std::size_t collapsed = 0;  ///< vertices merged away (one per collapsed edge)
  std::size_t rejected = 0;   ///< distinct edges still shorter than the length (no valid collapse)
};

/// Collapses edges shorter than `length`, shortest first. The merged vertex minimises the squared
/// distances to the planes of the faces around it, and stays exactly on every domain plane either
/// end lay on (`planes`; empty for explicit polyhedra, whose vertices then stay fixed when on the
/// boundary). A collapse is kept only when every affected grain stays a closed convex polyhedron
/// (each face within a flatness tolerance of its plane, every vertex on the inner side of every
/// face plane) with positive volume; otherwise it is undone. Faces reduced to fewer than three
/// vertices disappear; shared faces stay shared because each is stored once.
RegularisationResult regularise(Tessellation& t, double length, const std::vector<Plane>& planes);

}  // namespace gbm::geometry
