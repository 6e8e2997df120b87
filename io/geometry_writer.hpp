#pragma once
/// @file geometry_writer.hpp
/// Writes a zoned tessellation as HDF5 (`geometry.h5`) with an XDMF file beside it
/// (`geometry.xdmf`) that ParaView opens: zones as tetrahedra coloured by grain id, boundary
/// triangles with their tag, and the interface pairs. Datasets carry a `unit` attribute.

#include <string>

#include "engine/geometry/tessellation.hpp"
#include "engine/geometry/zoning.hpp"

namespace gbm::io {

/// Writes DIR/geometry.h5 and DIR/geometry.xdmf (DIR is created if missing). `scene_text` and
/// `build` are stored as root attributes. The file is written to a temporary name and renamed, so
/// an interrupted run never leaves a half-written geometry.h5.
/// @throws std::runtime_error naming the path when writing fails.
void write_geometry(const std::string& dir, const geometry::Tessellation& t,
                    const geometry::Mesh& m, const std::string& scene_text,
                    const std::string& build);

}  // namespace gbm::io
