/// @file polyhedron.cpp
/// Half-space clipping of a convex polyhedron with labelled faces.

#include "engine/geometry/polyhedron.hpp"

#include <algorithm>

#include <Eigen/Geometry>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/convex_hull_3.h>

namespace gbm::geometry {

ConvexCell ConvexCell::box(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
                           const std::int64_t labels[6]) {
  ConvexCell c;
  for (int k = 0; k < 8; ++k) {
    c.vertices.emplace_back((k & 1) ? hi.x() : lo.x(), (k & 2) ? hi.y() : lo.y(),
                            (k & 4) ? hi.z() : lo.z());
  }
  // CCW seen from outside.
  const std::uint32_t loops[6][4] = {
      {0, 4, 6, 2},  // -x
      {1, 3, 7, 5},  // +x
      {0, 1, 5, 4},  // -y
      {2, 6, 7, 3},  // +y
      {0, 2, 3, 1},  // -z
      {4, 5, 7, 6},  // +z
  };
  c.face_offsets.clear();
  c.face_offsets.push_back(0);
  for (int f = 0; f < 6; ++f) {
    for (int k = 0; k < 4; ++k) c.face_vertices.push_back(loops[f][k]);
    c.face_offsets.push_back(static_cast<std::uint32_t>(c.face_vertices.size()));
    c.face_label.push_back(labels[f]);
  }
  return c;
}

bool ConvexCell::clip(const Eigen::Vector3d& normal, double offset, std::int64_t label,
                      double tolerance) {
  const std::size_t nv = vertices.size();
  thread_local std::vector<double> side;
  side.resize(nv);
  bool any_out = false;
  bool any_in = false;
  for (std::size_t i = 0; i < nv; ++i) {
    side[i] = normal.dot(vertices[i]) - offset;
    if (side[i] > tolerance) {
      any_out = true;
    } else {
      any_in = true;
    }
  }
  if (!any_out) return false;
  if (!any_in) {
    vertices.clear();
    face_offsets.assign(1, 0);
    face_vertices.clear();
    face_label.clear();
    return true;
  }
  // New vertex ids: kept vertices are renumbered, cut edges get one new vertex each, shared by
  // the two faces of the edge (found through a small edge map).
  thread_local std::vector<std::int64_t> renumber;
  renumber.assign(nv, -1);
  std::vector<Eigen::Vector3d> new_vertices;
  new_vertices.reserve(nv + 8);
  for (std::size_t i = 0; i < nv; ++i) {
    if (side[i] <= tolerance) {
      renumber[i] = static_cast<std::int64_t>(new_vertices.size());
      new_vertices.push_back(vertices[i]);
    }
  }
  thread_local std::vector<std::pair<std::uint64_t, std::uint32_t>> cut_edges;
  cut_edges.clear();
  auto cut_vertex = [&](std::uint32_t a, std::uint32_t b) -> std::uint32_t {
    const std::uint64_t key = (static_cast<std::uint64_t>(std::min(a, b)) << 32) | std::max(a, b);
    for (const auto& [k, id] : cut_edges) {
      if (k == key) return id;
    }
    // Interpolate from the inside vertex so both faces get the same point.
    const std::uint32_t in = side[a] <= tolerance ? a : b;
    const std::uint32_t out = in == a ? b : a;
    const double t = side[in] / (side[in] - side[out]);
    const Eigen::Vector3d p = vertices[in] + t * (vertices[out] - vertices[in]);
    const auto id = static_cast<std::uint32_t>(new_vertices.size());
    new_vertices.push_back(p);
    cut_edges.emplace_back(key, id);
    return id;
  };
  std::vector<std::uint32_t> new_offsets{0};
  std::vector<std::uint32_t> new_loops;
  std::vector<std::int64_t> new_labels;
  new_loops.reserve(face_vertices.size() + 16);
  // cap_next[entry] = exit: the cap edge goes from the point where a face loop re-enters the inside
  // to the point where it left, which is the cap's CCW order seen from outside.
  thread_local std::vector<std::pair<std::uint32_t, std::uint32_t>> cap_edges;
  cap_edges.clear();
  for (std::size_t f = 0; f < face_label.size(); ++f) {
    const std::uint32_t begin = face_offsets[f];
    const std::uint32_t end = face_offsets[f + 1];
    const std::size_t n = end - begin;
    const std::size_t start_size = new_loops.size();
    std::int64_t exit_point = -1;
    std::int64_t entry_point = -1;
    for (std::size_t k = 0; k < n; ++k) {
      const std::uint32_t a = face_vertices[begin + k];
      const std::uint32_t b = face_vertices[begin + (k + 1) % n];
      const bool a_in = side[a] <= tolerance;
      const bool b_in = side[b] <= tolerance;
      if (a_in) new_loops.push_back(static_cast<std::uint32_t>(renumber[a]));
      if (a_in != b_in) {
        const std::uint32_t p = cut_vertex(a, b);
        new_loops.push_back(p);
        if (a_in) {
          exit_point = p;
        } else {
          entry_point = p;
        }
      }
    }
    if (new_loops.size() - start_size >= 3) {
      new_offsets.push_back(static_cast<std::uint32_t>(new_loops.size()));
      new_labels.push_back(face_label[f]);
      if (exit_point >= 0 && entry_point >= 0) {
        cap_edges.emplace_back(static_cast<std::uint32_t>(entry_point),
                               static_cast<std::uint32_t>(exit_point));
      }
    } else {
      new_loops.resize(start_size);
      // A face reduced to an edge on the plane still bounds the cap.
      if (exit_point >= 0 && entry_point >= 0 && exit_point != entry_point) {
        cap_edges.emplace_back(static_cast<std::uint32_t>(entry_point),
                               static_cast<std::uint32_t>(exit_point));
      }
    }
  }
  // Chain the cap edges into one loop.
  if (cap_edges.size() >= 3) {
    const std::size_t start_size = new_loops.size();
    std::uint32_t current = cap_edges.front().first;
    const std::uint32_t first = current;
    for (std::size_t guard = 0; guard <= cap_edges.size(); ++guard) {
      new_loops.push_back(current);
      std::int64_t next = -1;
      for (const auto& [from, to] : cap_edges) {
        if (from == current) {
          next = to;
          break;
        }
      }
      if (next < 0 || static_cast<std::uint32_t>(next) == first) break;
      current = static_cast<std::uint32_t>(next);
    }
    if (new_loops.size() - start_size >= 3) {
      new_offsets.push_back(static_cast<std::uint32_t>(new_loops.size()));
      new_labels.push_back(label);
    } else {
      new_loops.resize(start_size);
    }
  }
  vertices = std::move(new_vertices);
  face_offsets = std::move(new_offsets);
  face_vertices = std::move(new_loops);
  face_label = std::move(new_labels);
  return true;
}

void ConvexCell::measure(double& volume, double& surface, Eigen::Vector3d& centroid) const {
  volume = 0.0;
  surface = 0.0;
  Eigen::Vector3d moment = Eigen::Vector3d::Zero();
  if (vertices.empty()) {
    centroid.setZero();
    return;
  }
  const Eigen::Vector3d ref = vertices[0];
  for (std::size_t f = 0; f < face_label.size(); ++f) {
    const std::uint32_t begin = face_offsets[f];
    const std::uint32_t end = face_offsets[f + 1];
    const Eigen::Vector3d a = vertices[face_vertices[begin]] - ref;
    for (std::uint32_t k = begin + 1; k + 1 < end; ++k) {
      const Eigen::Vector3d b = vertices[face_vertices[k]] - ref;
      const Eigen::Vector3d c = vertices[face_vertices[k + 1]] - ref;
      const Eigen::Vector3d cross = (b - a).cross(c - a);
      surface += 0.5 * cross.norm();
      const double v = a.dot(b.cross(c)) / 6.0;
      volume += v;
      moment += v * (a + b + c) / 4.0;
    }
  }
  centroid = volume > 0 ? Eigen::Vector3d(ref + moment / volume) : ref;
}

ConvexCell polyhedron_hull(const std::vector<Eigen::Vector3d>& points, double tolerance) {
  using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
  using Point = Kernel::Point_3;
  if (points.size() < 4) return ConvexCell{};
  std::vector<Point> input;
  Eigen::Vector3d lo = points.front();
  Eigen::Vector3d hi = points.front();
  for (const auto& p : points) {
    input.emplace_back(p.x(), p.y(), p.z());
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  CGAL::Surface_mesh<Point> hull;
  CGAL::convex_hull_3(input.begin(), input.end(), hull);
  if (hull.number_of_faces() < 4) return ConvexCell{};
  const Eigen::Vector3d pad = 0.1 * (hi - lo) + Eigen::Vector3d::Constant(tolerance);
  const std::int64_t labels[6] = {-1, -1, -1, -1, -1, -1};
  ConvexCell cell = ConvexCell::box(lo - pad, hi + pad, labels);
  std::int64_t label = 0;
  for (auto f : hull.faces()) {
    std::vector<Eigen::Vector3d> corner;
    for (auto v : CGAL::vertices_around_face(hull.halfedge(f), hull)) {
      const Point& p = hull.point(v);
      corner.emplace_back(p.x(), p.y(), p.z());
    }
    const Eigen::Vector3d normal = (corner[1] - corner[0]).cross(corner[2] - corner[0]);
    if (normal.norm() <= 0) continue;
    const Eigen::Vector3d unit = normal.normalized();
    cell.clip(unit, unit.dot(corner[0]), label++, tolerance);
    if (cell.empty()) return ConvexCell{};
  }
  for (auto l : cell.face_label) {
    if (l < 0) return ConvexCell{};
  }
  double volume, surface;
  Eigen::Vector3d centroid;
  cell.measure(volume, surface, centroid);
  if (!(volume > 0)) return ConvexCell{};
  return cell;
}

}  // namespace gbm::geometry
