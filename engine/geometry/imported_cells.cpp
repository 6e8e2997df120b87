/// @file imported_cells.cpp
/// build_tessellation: a Tessellation from imported cells (imported_cells.hpp).
///
/// The cells come with their topology as the file wrote it; here the two listings of each face are
/// matched (front: the polyhedron listing it with a + sign; back: the one listing it with a -
/// sign), loops are oriented counter-clockwise seen from outside the front grain, volumes, seeds
/// and weights are set, and the boundary faces are tagged from their position (top, bottom,
/// lateral, box sides). Every inconsistency is an InputError at the line of the file that `origin`
/// names.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <optional>
#include <set>
#include <span>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Geometry>

#include "engine/core/diagnostics.hpp"
#include "engine/geometry/imported_cells.hpp"
#include "engine/geometry/tessellation.hpp"

namespace gbm::geometry {
namespace {

// ---------------------------------------------------------------------------------------------
// Diagnostics

/// The line of item i of `lines`, or 0 when unknown.
int line_of(const std::vector<int>& lines, std::size_t i) {
  return i < lines.size() ? lines[i] : 0;
}

[[noreturn]] void fail(const ImportedCells& cells, int line, std::string value,
                       std::string message) {
  Diagnostic d;
  d.file = cells.origin.file;
  d.line = line;
  d.value = std::move(value);
  d.message = std::move(message);
  throw InputError(std::move(d));
}

/// Checks the sizes and ids the builder relies on (io/neper_tess checks them in a file, with its
/// lines); cells that fail here were put together wrongly by their caller.
/// @throws std::invalid_argument
void check_layout(const ImportedCells& c) {
  const auto bad = [](const std::string& message) { throw std::invalid_argument(message); };
  const auto csr_ok = [](const std::vector<std::uint32_t>& offsets, std::size_t entries) {
    if (offsets.empty()) return entries == 0;
    if (offsets.front() != 0 || offsets.back() != entries) return false;
    return std::is_sorted(offsets.begin(), offsets.end());
  };
  if (!csr_ok(c.face_offsets, c.face_vertices.size())) bad("imported cells: bad face offsets");
  if (!csr_ok(c.polyhedron_offsets, c.polyhedron_faces.size())) {
    bad("imported cells: bad polyhedron offsets");
  }
  for (std::size_t f = 0; f < c.face_count(); ++f) {
    if (c.face(f).size() < 3)
      bad("imported cells: face " + std::to_string(f + 1) + " has < 3 vertices");
  }
  for (const std::uint32_t v : c.face_vertices) {
    if (v >= c.vertices.size())
      bad("imported cells: a face names vertex " + std::to_string(v + 1) + " of " +
          std::to_string(c.vertices.size()));
  }
  for (const SignedFace& s : c.polyhedron_faces) {
    if (s.face >= c.face_count())
      bad("imported cells: a polyhedron names face " + std::to_string(s.face + 1) + " of " +
          std::to_string(c.face_count()));
  }
  if (!c.seeds.empty() &&
      (c.seeds.size() != c.polyhedron_count() || c.weights.size() != c.seeds.size())) {
    bad("imported cells: expected one seed and one weight per polyhedron");
  }
}

// ---------------------------------------------------------------------------------------------
// Geometry helpers

/// Mean of the distinct vertices of grain g: inside the grain when it is convex.
Eigen::Vector3d grain_vertex_mean(const Tessellation& t, std::size_t g) {
  std::set<std::uint32_t> ids;
  for (std::uint32_t f : t.grain(g)) {
    for (std::uint32_t v : t.face(f)) ids.insert(v);
  }
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (std::uint32_t v : ids) c += t.vertices[v];
  return ids.empty() ? c : Eigen::Vector3d(c / static_cast<double>(ids.size()));
}

/// Volume and volume centroid of grain g from its faces, fanned from each face's first vertex.
std::pair<double, Eigen::Vector3d> grain_volume(const Tessellation& t, std::size_t g) {
  const Eigen::Vector3d r = grain_vertex_mean(t, g);
  double volume = 0.0;
  Eigen::Vector3d moment = Eigen::Vector3d::Zero();
  for (std::uint32_t f : t.grain(g)) {
    const auto loop = t.face(f);
    const double sign = t.outward(f, g) ? 1.0 : -1.0;
    const Eigen::Vector3d a = t.vertices[loop[0]] - r;
    for (std::size_t k = 1; k + 1 < loop.size(); ++k) {
      const Eigen::Vector3d b = t.vertices[loop[k]] - r;
      const Eigen::Vector3d c = t.vertices[loop[k + 1]] - r;
      const double v = sign * a.dot(b.cross(c)) / 6.0;
      volume += v;
      moment += v * (a + b + c) / 4.0;
    }
  }
  const Eigen::Vector3d centroid = volume != 0.0 ? Eigen::Vector3d(r + moment / volume) : r;
  return {volume, centroid};
}

/// Cosine above which a face normal counts as aligned with an axis.
constexpr double axis_cosine = 1.0 - 1e-6;

/// True when face f has outward normal along `sign` * axis and all its vertices at `level`.
bool on_side(const Tessellation& t, std::size_t f, const Eigen::Vector3d& n, int axis, double sign,
             double level, double tol) {
  if (sign * n[axis] < axis_cosine) return false;
  for (std::uint32_t v : t.face(f)) {
    if (std::abs(t.vertices[v][axis] - level) > tol) return false;
  }
  return true;
}

/// Tags the boundary faces and fills domain, domain_planes and domain_volume.
void tag_boundary(Tessellation& t, const std::string& domain_type) {
  const BoundingBox box = bounding_box(t.vertices);
  const Eigen::Vector3d extent = box.hi - box.lo;
  const double tol = 1e-9 * std::max(extent.maxCoeff(), std::numeric_limits<double>::min());

  struct Side {
    int axis;
    double sign;
    Boundary tag;
  };
  const Side sides[] = {{0, -1.0, Boundary::x_min},
                        {0, 1.0, Boundary::x_max},
                        {1, -1.0, Boundary::y_min},
                        {1, 1.0, Boundary::y_max}};
  auto side_of = [&](std::size_t f, const Eigen::Vector3d& n) -> std::optional<Boundary> {
    for (const Side& s : sides) {
      const double level = s.sign < 0 ? box.lo[s.axis] : box.hi[s.axis];
      if (on_side(t, f, n, s.axis, s.sign, level, tol)) return s.tag;
    }
    return std::nullopt;
  };

  std::vector<Eigen::Vector3d> normals(t.face_count(), Eigen::Vector3d::Zero());
  bool all_sides_axis_aligned = true;
  for (std::size_t f = 0; f < t.face_count(); ++f) {
    t.face_boundary[f] = Boundary::interior;
    if (t.shared(f)) continue;
    const Eigen::Vector3d n = loop_normal(t.vertices, t.face(f));
    normals[f] = n.norm() > 0.0 ? Eigen::Vector3d(n.normalized()) : n;
    if (on_side(t, f, normals[f], 2, -1.0, box.lo.z(), tol)) {
      t.face_boundary[f] = Boundary::bottom;
    } else if (on_side(t, f, normals[f], 2, 1.0, box.hi.z(), tol)) {
      t.face_boundary[f] = Boundary::top;
    } else {
      t.face_boundary[f] = Boundary::lateral;
      if (!side_of(f, normals[f])) all_sides_axis_aligned = false;
    }
  }
  const bool is_box = domain_type == "cube" || domain_type == "box" || all_sides_axis_aligned;
  if (is_box) {
    for (std::size_t f = 0; f < t.face_count(); ++f) {
      if (t.face_boundary[f] != Boundary::lateral) continue;
      if (auto tag = side_of(f, normals[f])) t.face_boundary[f] = *tag;
    }
  }

  // Distinct planes of the boundary faces.
  t.domain_planes.clear();
  for (std::size_t f = 0; f < t.face_count(); ++f) {
    if (t.shared(f) || normals[f].norm() == 0.0) continue;
    const double offset = normals[f].dot(loop_centre(t.vertices, t.face(f)));
    bool merged = false;
    for (const Plane& p : t.domain_planes) {
      if ((p.normal - normals[f]).norm() < 1e-6 && std::abs(p.offset - offset) < 1e3 * tol &&
          p.tag == t.face_boundary[f]) {
        merged = true;
        break;
      }
    }
    if (!merged) t.domain_planes.push_back({normals[f], offset, t.face_boundary[f]});
  }

  if (is_box) {
    t.domain.kind = DomainKind::box;
    t.domain.box_size = extent;
  } else {
    t.domain.kind = DomainKind::cylinder;
    t.domain.diameter = std::max(extent.x(), extent.y());
    t.domain.height = extent.z();
    t.domain.facets =
        static_cast<int>(std::count_if(t.domain_planes.begin(), t.domain_planes.end(),
                                       [](const Plane& p) { return p.tag == Boundary::lateral; }));
  }
}

}  // namespace

Tessellation build_tessellation(const ImportedCells& cells) {
  check_layout(cells);
  const ImportedCells::Origin& origin = cells.origin;
  Tessellation t;
  t.vertices = cells.vertices;

  const std::size_t nf = cells.face_count();
  const std::size_t ng = cells.polyhedron_count();
  t.face_offsets = cells.face_offsets;
  if (t.face_offsets.empty()) t.face_offsets.assign(1, 0);
  t.face_vertices = cells.face_vertices;

  // Front: the polyhedron listing the face with a positive sign; back: the one listing it negative.
  t.face_front.assign(nf, -1);
  t.face_back.assign(nf, -1);
  t.face_boundary.assign(nf, Boundary::interior);
  std::vector<std::vector<std::uint32_t>> grain_faces(ng);
  for (std::size_t g = 0; g < ng; ++g) {
    const std::span<const SignedFace> listed = cells.polyhedron(g);
    for (std::size_t k = 0; k < listed.size(); ++k) {
      const SignedFace& r = listed[k];
      const std::size_t f = r.face;
      const int line = line_of(origin.polyhedron_face_lines, cells.polyhedron_offsets[g] + k);
      const long long id = static_cast<long long>(f) + 1;
      const std::string written = std::to_string(r.front ? id : -id);  // the signed id
      std::int32_t& slot = r.front ? t.face_front[f] : t.face_back[f];
      const std::int32_t other = r.front ? t.face_back[f] : t.face_front[f];
      if (other == static_cast<std::int32_t>(g) || slot == static_cast<std::int32_t>(g)) {
        fail(cells, line, written,
             "expected each face once per polyhedron: polyhedron " + std::to_string(g + 1) +
                 " lists face " + std::to_string(f + 1) + " twice");
      }
      if (slot >= 0) {
        fail(cells, line, written,
             "expected face " + std::to_string(f + 1) + " with the opposite sign: polyhedron " +
                 std::to_string(slot + 1) + " already lists it with this sign");
      }
      slot = static_cast<std::int32_t>(g);
      grain_faces[g].push_back(static_cast<std::uint32_t>(f));
    }
  }
  for (std::size_t f = 0; f < nf; ++f) {
    if (t.face_front[f] < 0 && t.face_back[f] < 0) {
      fail(cells, line_of(origin.face_lines, f), std::to_string(f + 1),
           "expected face " + std::to_string(f + 1) + " to belong to a polyhedron");
    }
    if (t.face_front[f] < 0) std::swap(t.face_front[f], t.face_back[f]);
  }
  t.grain_face_offsets.assign(1, 0);
  for (auto& faces : grain_faces) {
    std::sort(faces.begin(), faces.end());
    t.grain_faces.insert(t.grain_faces.end(), faces.begin(), faces.end());
    t.grain_face_offsets.push_back(static_cast<std::uint32_t>(t.grain_faces.size()));
  }

  // Orientation: CCW seen from outside the front grain, checked against its vertex mean.
  std::vector<Eigen::Vector3d> centres(ng);
  for (std::size_t g = 0; g < ng; ++g) centres[g] = grain_vertex_mean(t, g);
  for (std::size_t f = 0; f < nf; ++f) {
    const auto loop = t.face(f);
    const Eigen::Vector3d n = loop_normal(t.vertices, loop);
    const Eigen::Vector3d out = loop_centre(t.vertices, loop) - centres[t.face_front[f]];
    if (n.dot(out) < 0.0) {
      std::reverse(t.face_vertices.begin() + t.face_offsets[f] + 1,
                   t.face_vertices.begin() + t.face_offsets[f + 1]);
    }
  }

  // Volumes, seeds and weights.
  t.seeds.resize(ng);
  t.weights.assign(ng, 0.0);
  t.domain_volume = 0.0;
  for (std::size_t g = 0; g < ng; ++g) {
    const auto [volume, centroid] = grain_volume(t, g);
    if (!(volume > 0.0)) {
      fail(cells, line_of(origin.polyhedron_lines, g), std::to_string(g + 1),
           "expected polyhedron " + std::to_string(g + 1) + " to enclose a positive volume");
    }
    t.domain_volume += volume;
    t.seeds[g] = centroid;
  }
  if (!cells.seeds.empty()) {
    t.seeds = cells.seeds;
    t.weights = cells.weights;
  }

  tag_boundary(t, cells.domain_type);
  return t;
}

/// Newell normal of a vertex loop, not normalised (its length is twice the area).
Eigen::Vector3d loop_normal(const std::vector<Eigen::Vector3d>& x,
                            std::span<const std::uint32_t> loop) {
  Eigen::Vector3d n = Eigen::Vector3d::Zero();
  for (std::size_t k = 0; k < loop.size(); ++k) {
    n += x[loop[k]].cross(x[loop[(k + 1) % loop.size()]]);
  }
  return n;
}

Eigen::Vector3d loop_centre(const std::vector<Eigen::Vector3d>& x,
                            std::span<const std::uint32_t> loop) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (std::uint32_t v : loop) c += x[v];
  return c / static_cast<double>(loop.size());
}

}  // namespace gbm::geometry
