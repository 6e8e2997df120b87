#pragma once
/// @file neper_tess.hpp
/// Import of Neper `.tess` tessellation files (format 3.x: **cell, **vertex, **edge, **face,
/// **polyhedron, **domain sections), so users can bring grains made by Neper.
///
/// Neper stores coordinates in its own length unit; `length_scale` converts them to m (the scene's
/// `grains.tess_unit`). Faces are matched between the two polyhedra that list them; domain faces
/// become boundary faces tagged from their position (top, bottom, lateral, box sides).

#include <string>

#include "engine/geometry/tessellation.hpp"

namespace gbm::geometry {

/// Reads `path` into a Tessellation (vertices, faces with front/back grains and boundary tags,
/// grains, seeds from the `**cell` section when present, else grain centroids).
/// @throws InputError naming the file, the line and what was expected, for a missing or unreadable
/// file, a truncated section, a bad number or an inconsistent id.
Tessellation read_neper_tess(const std::string& path, double length_scale = 1.0);

/// Writes `t` as a Neper `.tess` file (format 3.4) that read_neper_tess reads back.
void write_neper_tess(const Tessellation& t, const std::string& path, double length_scale = 1.0);

}  // namespace gbm::geometry
