#pragma once
/// @file neper_tess.hpp
/// The Neper `.tess` file format (3.x: **cell, **vertex, **edge, **face, **polyhedron, **domain
/// sections), so users can bring grains made by Neper, and write ours for Neper.
///
/// Reading gives plain cells (engine/geometry/imported_cells.hpp); geometry::build_tessellation
/// turns them into a Tessellation (face matching, orientation, volumes, boundary tags). The scene
/// loader reads `grains.tess_file` this way, so a malformed file is an input error of the scene.
/// Neper stores coordinates in its own length unit; `length_scale` converts them to m (the scene's
/// `grains.tess_unit`).

#include <string>

#include "engine/geometry/imported_cells.hpp"
#include "engine/geometry/tessellation.hpp"

namespace gbm::io {

/// Reads `path`: vertices (times `length_scale`, so in m), faces as vertex loops, polyhedra as
/// signed face lists, seeds and weights from the `**cell` section's `*seed` when present, the
/// domain type, and the line of every face, polyhedron and signed face id (`origin`).
/// @throws InputError naming the file, the line and what was expected, for a missing or unreadable
/// file, a truncated section, a bad number or an inconsistent id (out of range, given twice, a
/// cell count that is not the polyhedron count).
geometry::ImportedCells read_neper_tess(const std::string& path, double length_scale = 1.0);

/// Writes `t` as a Neper `.tess` file (format 3.4) that read_neper_tess reads back: coordinates
/// divided by `length_scale`, 17 significant digits.
/// @throws std::runtime_error when the file cannot be written or the scale is not positive.
void write_neper_tess(const geometry::Tessellation& t, const std::string& path,
                      double length_scale = 1.0);

}  // namespace gbm::io
