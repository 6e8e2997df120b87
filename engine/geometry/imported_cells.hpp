#pragma once
/// @file imported_cells.hpp
/// Grains read from a tessellation file, as plain data in SI units: what `io/neper_tess` reads
/// from a Neper `.tess` file and `build_tessellation` (tessellation.hpp) turns into a
/// Tessellation.
///
/// DATA LAYOUT
/// - One global list of vertices (m). Ids are 0-based.
/// - A face is a loop of vertex ids (CSR: face_offsets, face_vertices), in the file's order; its
///   orientation is not trusted (the builder orients it from the geometry).
/// - A polyhedron (one grain) lists its faces (CSR: polyhedron_offsets, polyhedron_faces), each
///   with the sign the file gives it: `front` when the polyhedron lists the face with a + sign,
///   which makes it the face's front grain. A shared face is listed by two polyhedra, once with
///   each sign.
/// - Seeds and weights (m), one per polyhedron, when the file has them; else both are empty.
/// Nothing here has been checked against the geometry yet: the builder matches the two listings
/// of each face, orients the loops, computes volumes and tags the boundary, and names the lines of
/// `origin` in its diagnostics.

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace gbm::geometry {

/// A face as a polyhedron lists it.
struct SignedFace {
  std::uint32_t face = 0;  ///< 0-based face id
  bool front = true;       ///< listed with a + sign: the polyhedron is the face's front grain
};

struct ImportedCells {
  std::vector<Eigen::Vector3d> vertices;  ///< (m)

  std::vector<std::uint32_t> face_offsets;   ///< CSR into face_vertices, size faces + 1
  std::vector<std::uint32_t> face_vertices;  ///< vertex loops, as in the file

  std::vector<std::uint32_t> polyhedron_offsets;  ///< CSR into polyhedron_faces, size cells + 1
  std::vector<SignedFace> polyhedron_faces;       ///< signed faces of each polyhedron

  std::vector<Eigen::Vector3d> seeds;  ///< one per polyhedron (m), or empty
  std::vector<double> weights;         ///< Laguerre weight of each seed (m), with the seeds

  std::string domain_type;  ///< the file's domain type ("cube", "cylinder", ...), may be empty

  /// Where the items were written, for diagnostics; empty when the cells come from no file.
  struct Origin {
    std::string file;                        ///< the file read
    std::vector<int> face_lines;             ///< 1-based line of each face's id
    std::vector<int> polyhedron_lines;       ///< 1-based line of each polyhedron's id
    std::vector<int> polyhedron_face_lines;  ///< 1-based line of each entry of polyhedron_faces
  } origin;

  std::size_t face_count() const { return face_offsets.empty() ? 0 : face_offsets.size() - 1; }
  std::size_t polyhedron_count() const {
    return polyhedron_offsets.empty() ? 0 : polyhedron_offsets.size() - 1;
  }
  std::span<const std::uint32_t> face(std::size_t f) const {
    return {face_vertices.data() + face_offsets[f], face_offsets[f + 1] - face_offsets[f]};
  }
  std::span<const SignedFace> polyhedron(std::size_t p) const {
    return {polyhedron_faces.data() + polyhedron_offsets[p],
            polyhedron_offsets[p + 1] - polyhedron_offsets[p]};
  }
};

/// Newell normal of the vertex loop `loop` of points `x`, not normalised (its length is twice the
/// loop's area).
Eigen::Vector3d loop_normal(const std::vector<Eigen::Vector3d>& x,
                            std::span<const std::uint32_t> loop);
/// Mean of the loop's vertices.
Eigen::Vector3d loop_centre(const std::vector<Eigen::Vector3d>& x,
                            std::span<const std::uint32_t> loop);

}  // namespace gbm::geometry
