/// @file regularise.cpp
/// Short-edge collapse on the shared-face structure of a tessellation.

#include "engine/geometry/regularise.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <queue>
#include <tuple>

#include <Eigen/Dense>

namespace gbm::geometry {

namespace {

using Loop = std::vector<std::uint32_t>;

struct Work {
  std::vector<Eigen::Vector3d>& vertices;
  std::vector<Loop> loops;                           ///< face loops; empty when the face is gone
  std::vector<std::vector<std::uint32_t>> faces_of;  ///< vertex -> faces that use it
  std::vector<std::vector<std::uint32_t>> grain_faces;
  const std::vector<std::int32_t>& front;
  const std::vector<std::int32_t>& back;
};

/// Plane through the vertex centroid of a loop with its Newell normal.
void loop_plane(const std::vector<Eigen::Vector3d>& x, const Loop& loop, Eigen::Vector3d& normal,
                Eigen::Vector3d& centre) {
  normal.setZero();
  centre.setZero();
  for (std::size_t k = 0; k < loop.size(); ++k) {
    const Eigen::Vector3d& p = x[loop[k]];
    const Eigen::Vector3d& q = x[loop[(k + 1) % loop.size()]];
    normal += p.cross(q);
    centre += p;
  }
  centre /= static_cast<double>(loop.size());
  const double n = normal.norm();
  if (n > 0) normal /= n;
}

/// True when grain g is a closed, convex polyhedron (within `tolerance`) with positive volume.
bool grain_valid(const Work& w, std::size_t g, double tolerance) {
  std::vector<std::pair<std::uint32_t, std::uint32_t>> directed;
  std::vector<std::uint32_t> vertices;
  std::size_t faces = 0;
  for (auto f : w.grain_faces[g]) {
    const Loop& loop = w.loops[f];
    if (loop.empty()) continue;
    ++faces;
    // A vertex may appear once per loop.
    Loop sorted = loop;
    std::sort(sorted.begin(), sorted.end());
    if (std::adjacent_find(sorted.begin(), sorted.end()) != sorted.end()) return false;
    const bool outward = w.front[f] == static_cast<std::int32_t>(g);
    for (std::size_t k = 0; k < loop.size(); ++k) {
      std::uint32_t a = loop[k];
      std::uint32_t b = loop[(k + 1) % loop.size()];
      if (!outward) std::swap(a, b);
      directed.emplace_back(a, b);
      vertices.push_back(a);
    }
  }
  if (faces < 4) return false;
  std::sort(directed.begin(), directed.end());
  if (std::adjacent_find(directed.begin(), directed.end()) != directed.end()) return false;
  for (const auto& [a, b] : directed) {
    if (!std::binary_search(directed.begin(), directed.end(), std::make_pair(b, a))) return false;
  }
  std::sort(vertices.begin(), vertices.end());
  vertices.erase(std::unique(vertices.begin(), vertices.end()), vertices.end());
  const long euler = static_cast<long>(vertices.size()) - static_cast<long>(directed.size() / 2) +
                     static_cast<long>(faces);
  if (euler != 2) return false;
  // Flat faces, convex grain, and positive fan zones about the volume centroid (the apex the fan
  // zoning uses), with a small margin so rounding cannot flip a zone.
  Eigen::Vector3d ref = Eigen::Vector3d::Zero();
  for (auto v : vertices) ref += w.vertices[v];
  ref /= static_cast<double>(vertices.size());
  double volume = 0.0;
  Eigen::Vector3d moment = Eigen::Vector3d::Zero();
  for (auto f : w.grain_faces[g]) {
    const Loop& loop = w.loops[f];
    if (loop.empty()) continue;
    const double sign = w.front[f] == static_cast<std::int32_t>(g) ? 1.0 : -1.0;
    for (const auto& tri : triangulate_loop(w.vertices, loop)) {
      const Eigen::Vector3d a = w.vertices[tri[0]] - ref;
      const Eigen::Vector3d b = w.vertices[tri[1]] - ref;
      const Eigen::Vector3d c = w.vertices[tri[2]] - ref;
      const double v = sign * a.dot(b.cross(c)) / 6.0;
      volume += v;
      moment += v * (a + b + c) / 4.0;
    }
  }
  if (!(volume > 0)) return false;
  const Eigen::Vector3d centre = ref + moment / volume;
  for (auto f : w.grain_faces[g]) {
    const Loop& loop = w.loops[f];
    if (loop.empty()) continue;
    Eigen::Vector3d normal, point;
    loop_plane(w.vertices, loop, normal, point);
    const double sign = w.front[f] == static_cast<std::int32_t>(g) ? 1.0 : -1.0;
    normal *= sign;
    for (auto v : loop) {
      if (std::abs(normal.dot(w.vertices[v] - point)) > tolerance) return false;
    }
    for (auto v : vertices) {
      if (normal.dot(w.vertices[v] - point) > tolerance) return false;
    }
    if (normal.dot(point - centre) <= tolerance) return false;
    for (const auto& tri : triangulate_loop(w.vertices, loop)) {
      const Eigen::Vector3d a = w.vertices[tri[0]] - centre;
      const Eigen::Vector3d b = w.vertices[tri[1]] - centre;
      const Eigen::Vector3d c = w.vertices[tri[2]] - centre;
      const double zone = sign * a.dot(b.cross(c)) / 6.0;
      if (!(zone > 1e-9 * volume)) return false;
      // Also positive about the vertex centroid: a second apex guards against faces bent so far
      // that the fan is only just valid for one apex.
      const Eigen::Vector3d shift = centre - ref;
      if (!(sign * (a + shift).dot((b + shift).cross(c + shift)) > 0)) return false;
    }
  }
  return true;
}

/// Position of the merged vertex of a cluster: least squares on the planes of the faces around
/// the cluster, with a small pull to the cluster's mean, subject to staying on every domain plane
/// that a vertex of the cluster lies on.
bool merged_position(const Work& w, const std::vector<std::uint32_t>& cluster,
                     const std::vector<Plane>& planes, double on_plane, Eigen::Vector3d& p) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (auto v : cluster) mean += w.vertices[v];
  mean /= static_cast<double>(cluster.size());
  Eigen::Matrix3d m = Eigen::Matrix3d::Identity() * 1e-2;
  Eigen::Vector3d rhs = 1e-2 * mean;
  std::vector<std::uint32_t> faces;
  for (auto v : cluster) faces.insert(faces.end(), w.faces_of[v].begin(), w.faces_of[v].end());
  std::sort(faces.begin(), faces.end());
  faces.erase(std::unique(faces.begin(), faces.end()), faces.end());
  for (auto f : faces) {
    const Loop& loop = w.loops[f];
    if (loop.size() < 3) continue;
    Eigen::Vector3d normal, point;
    loop_plane(w.vertices, loop, normal, point);
    m += normal * normal.transpose();
    rhs += normal * normal.dot(point);
  }
  std::vector<const Plane*> constraints;
  for (const auto& plane : planes) {
    bool on = false;
    for (auto v : cluster)
      on = on || std::abs(plane.normal.dot(w.vertices[v]) - plane.offset) <= on_plane;
    if (on) constraints.push_back(&plane);
  }
  if (constraints.empty()) {
    p = m.ldlt().solve(rhs);
    return p.allFinite();
  }
  Eigen::MatrixXd c(constraints.size(), 3);
  Eigen::VectorXd d(constraints.size());
  for (std::size_t k = 0; k < constraints.size(); ++k) {
    c.row(static_cast<Eigen::Index>(k)) = constraints[k]->normal.transpose();
    d[static_cast<Eigen::Index>(k)] = constraints[k]->offset;
  }
  Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> cod(c);
  cod.setThreshold(1e-9);
  const Eigen::Vector3d particular = cod.solve(d);
  if ((c * particular - d).cwiseAbs().maxCoeff() > on_plane) return false;  // incompatible planes
  const Eigen::Index rank = cod.rank();
  if (rank >= 3) {
    p = particular;
    return true;
  }
  // Null space of the constraint normals.
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(c, Eigen::ComputeFullV);
  const Eigen::MatrixXd null = svd.matrixV().rightCols(3 - rank);
  const Eigen::MatrixXd reduced = null.transpose() * m * null;
  const Eigen::VectorXd y = reduced.ldlt().solve(null.transpose() * (rhs - m * particular));
  p = particular + null * y;
  // Project exactly onto the constraint planes (one or two of them).
  for (int pass = 0; pass < 3; ++pass) {
    for (const Plane* plane : constraints)
      p -= (plane->normal.dot(p) - plane->offset) * plane->normal;
  }
  return p.allFinite();
}

bool edge_exists(const Work& w, std::uint32_t a, std::uint32_t b) {
  for (auto f : w.faces_of[a]) {
    const Loop& loop = w.loops[f];
    for (std::size_t k = 0; k < loop.size(); ++k) {
      const std::uint32_t p = loop[k];
      const std::uint32_t q = loop[(k + 1) % loop.size()];
      if ((p == a && q == b) || (p == b && q == a)) return true;
    }
  }
  return false;
}

}  // namespace

RegularisationResult regularise(Tessellation& t, double length, const std::vector<Plane>& planes) {
  RegularisationResult result;
  if (!(length > 0) || t.face_count() == 0) return result;
  const std::size_t faces = t.face_count();
  Work w{t.vertices, {}, {}, {}, t.face_front, t.face_back};
  w.loops.resize(faces);
  w.faces_of.resize(t.vertices.size());
  for (std::size_t f = 0; f < faces; ++f) {
    const auto loop = t.face(f);
    w.loops[f].assign(loop.begin(), loop.end());
    for (auto v : loop) w.faces_of[v].push_back(static_cast<std::uint32_t>(f));
  }
  w.grain_faces.resize(t.grain_count());
  for (std::size_t g = 0; g < t.grain_count(); ++g) {
    const auto list = t.grain(g);
    w.grain_faces[g].assign(list.begin(), list.end());
  }
  // Vertices of explicit polyhedra on the specimen surface stay where they are.
  std::vector<std::uint8_t> fixed(t.vertices.size(), 0);
  if (planes.empty()) {
    for (std::size_t f = 0; f < faces; ++f) {
      if (t.face_back[f] < 0) {
        for (auto v : t.face(f)) fixed[v] = 1;
      }
    }
  }
  // Tolerances relative to the specimen and to the collapse length.
  Eigen::Vector3d lo = t.vertices.front();
  Eigen::Vector3d hi = t.vertices.front();
  for (const auto& v : t.vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  const double on_plane = 1e-10 * (hi - lo).norm();
  const double shape_tolerance = 0.25 * length;

  // Candidate edges in a min-heap, shortest first; edges at a merged vertex are queued again.
  using Candidate = std::tuple<double, std::uint32_t, std::uint32_t>;
  std::vector<Candidate> candidates;
  for (std::size_t f = 0; f < faces; ++f) {
    const Loop& loop = w.loops[f];
    for (std::size_t k = 0; k < loop.size(); ++k) {
      std::uint32_t a = loop[k];
      std::uint32_t b = loop[(k + 1) % loop.size()];
      if (a > b) std::swap(a, b);
      const double l = (t.vertices[a] - t.vertices[b]).norm();
      if (l < length) candidates.emplace_back(l, a, b);
    }
  }
  std::priority_queue<Candidate, std::vector<Candidate>, std::greater<>> queue(
      std::greater<>{}, std::move(candidates));

  std::vector<std::uint8_t> dead(t.vertices.size(), 0);
  std::vector<std::pair<std::uint32_t, Loop>> saved;
  std::vector<std::size_t> grains;
  std::vector<std::uint32_t> touched;

  // Merges every vertex of `cluster` into cluster[0]; keeps the merge only when every grain around
  // it stays valid at one of the candidate positions.
  auto try_merge = [&](std::vector<std::uint32_t> cluster) {
    std::size_t fixed_count = 0;
    for (auto v : cluster) fixed_count += fixed[v];
    if (fixed_count > 1) return false;
    for (std::size_t k = 0; k < cluster.size(); ++k) {
      if (fixed[cluster[k]]) std::swap(cluster[0], cluster[k]);  // the fixed one survives
    }
    const std::uint32_t a = cluster[0];
    // Candidate positions, tried in order: the constrained least-squares point, then (when they
    // keep the same domain constraints) the cluster's mean and each of its vertices.
    std::vector<Eigen::Vector3d> positions;
    if (fixed[a]) {
      positions.push_back(t.vertices[a]);
    } else {
      Eigen::Vector3d p;
      if (merged_position(w, cluster, planes, on_plane, p)) positions.push_back(p);
      Eigen::Vector3d mean = Eigen::Vector3d::Zero();
      for (auto v : cluster) mean += t.vertices[v];
      mean /= static_cast<double>(cluster.size());
      std::vector<Eigen::Vector3d> others{mean};
      for (auto v : cluster) others.push_back(t.vertices[v]);
      for (const Eigen::Vector3d& q : others) {
        bool on_all = true;
        for (const auto& plane : planes) {
          bool needed = false;
          for (auto v : cluster)
            needed = needed || std::abs(plane.normal.dot(t.vertices[v]) - plane.offset) <= on_plane;
          if (needed && std::abs(plane.normal.dot(q) - plane.offset) > on_plane) on_all = false;
        }
        if (on_all) positions.push_back(q);
      }
    }
    if (positions.empty()) return false;
    saved.clear();
    grains.clear();
    touched.clear();
    for (auto v : cluster)
      touched.insert(touched.end(), w.faces_of[v].begin(), w.faces_of[v].end());
    std::sort(touched.begin(), touched.end());
    touched.erase(std::unique(touched.begin(), touched.end()), touched.end());
    for (auto f : touched) {
      saved.emplace_back(f, w.loops[f]);
      Loop& loop = w.loops[f];
      for (auto& v : loop) {
        if (std::find(cluster.begin() + 1, cluster.end(), v) != cluster.end()) v = a;
      }
      loop.erase(std::unique(loop.begin(), loop.end()), loop.end());
      while (loop.size() > 1 && loop.front() == loop.back()) loop.pop_back();
      if (loop.size() < 3) loop.clear();
      grains.push_back(static_cast<std::size_t>(w.front[f]));
      if (w.back[f] >= 0) grains.push_back(static_cast<std::size_t>(w.back[f]));
    }
    std::sort(grains.begin(), grains.end());
    grains.erase(std::unique(grains.begin(), grains.end()), grains.end());
    const Eigen::Vector3d old_a = t.vertices[a];
    bool ok = false;
    for (const auto& candidate : positions) {
      t.vertices[a] = candidate;
      ok = true;
      for (auto g : grains) {
        if (!grain_valid(w, g, shape_tolerance)) {
          ok = false;
          break;
        }
      }
      if (ok) break;
    }
    if (!ok) {
      t.vertices[a] = old_a;
      for (auto& [f, loop] : saved) w.loops[f] = std::move(loop);
      return false;
    }
    std::vector<std::uint32_t> merged;
    for (auto f : touched) {
      if (!w.loops[f].empty()) merged.push_back(f);
    }
    for (std::size_t k = 1; k < cluster.size(); ++k) {
      dead[cluster[k]] = 1;
      w.faces_of[cluster[k]].clear();
    }
    w.faces_of[a] = std::move(merged);
    result.collapsed += cluster.size() - 1;
    // Edges at the merged vertex changed length: queue the short ones again.
    for (auto f : w.faces_of[a]) {
      const Loop& loop = w.loops[f];
      for (std::size_t k = 0; k < loop.size(); ++k) {
        std::uint32_t p = loop[k];
        std::uint32_t q = loop[(k + 1) % loop.size()];
        if (p != a && q != a) continue;
        if (p > q) std::swap(p, q);
        const double l = (t.vertices[p] - t.vertices[q]).norm();
        if (l < length) queue.emplace(l, p, q);
      }
    }
    return true;
  };

  // Grows a cluster of vertices joined by short edges: the next vertex is the one joined to the
  // cluster by the shortest edge shorter than the length; empty when there is none.
  auto grow = [&](std::vector<std::uint32_t>& cluster) {
    double best = length;
    std::uint32_t next = 0xffffffffu;
    for (const std::uint32_t v : cluster) {
      for (auto f : w.faces_of[v]) {
        const Loop& loop = w.loops[f];
        for (std::size_t i = 0; i < loop.size(); ++i) {
          if (loop[i] != v) continue;
          for (const std::uint32_t u :
               {loop[(i + 1) % loop.size()], loop[(i + loop.size() - 1) % loop.size()]}) {
            if (std::find(cluster.begin(), cluster.end(), u) != cluster.end()) continue;
            const double l = (t.vertices[u] - t.vertices[v]).norm();
            if (l < best || (l == best && u < next)) {
              best = l;
              next = u;
            }
          }
        }
      }
    }
    if (next == 0xffffffffu) return false;
    cluster.push_back(next);
    return true;
  };

  while (!queue.empty()) {
    const auto [queued_length, a, b] = queue.top();
    queue.pop();
    (void)queued_length;  // the length may be stale: it is measured again below
    if (dead[a] || dead[b]) continue;
    if ((t.vertices[a] - t.vertices[b]).norm() >= length) continue;
    if (!edge_exists(w, a, b)) continue;
    if (try_merge({a, b})) continue;
    // A pair that cannot merge alone often sits in a cluster of short edges (a tiny face): grow the
    // cluster one vertex at a time, nearest first, and merge it whole (at most 8 vertices).
    std::vector<std::uint32_t> cluster{a, b};
    while (cluster.size() < 8 && grow(cluster)) {
      if (try_merge(cluster)) break;
    }
  }
  // Short edges that are left.
  {
    std::vector<std::pair<std::uint32_t, std::uint32_t>> left;
    for (std::size_t f = 0; f < faces; ++f) {
      const Loop& loop = w.loops[f];
      for (std::size_t k = 0; k < loop.size(); ++k) {
        std::uint32_t p = loop[k];
        std::uint32_t q = loop[(k + 1) % loop.size()];
        if (p > q) std::swap(p, q);
        if ((t.vertices[p] - t.vertices[q]).norm() < length) left.emplace_back(p, q);
      }
    }
    std::sort(left.begin(), left.end());
    result.rejected =
        static_cast<std::size_t>(std::unique(left.begin(), left.end()) - left.begin());
  }
  if (result.collapsed == 0) return result;

  // Compact faces and vertices, keeping their order.
  std::vector<std::uint32_t> face_id(faces, 0xffffffffu);
  Tessellation out;
  out.domain = t.domain;
  out.domain_planes = t.domain_planes;
  out.domain_volume = t.domain_volume;
  out.seeds = t.seeds;
  out.weights = t.weights;
  std::vector<std::uint32_t> vertex_id(t.vertices.size(), 0xffffffffu);
  out.face_offsets.push_back(0);
  for (std::size_t f = 0; f < faces; ++f) {
    if (w.loops[f].empty()) continue;
    face_id[f] = static_cast<std::uint32_t>(out.face_front.size());
    for (auto v : w.loops[f]) {
      if (vertex_id[v] == 0xffffffffu) {
        vertex_id[v] = static_cast<std::uint32_t>(out.vertices.size());
        out.vertices.push_back(t.vertices[v]);
      }
      out.face_vertices.push_back(vertex_id[v]);
    }
    out.face_offsets.push_back(static_cast<std::uint32_t>(out.face_vertices.size()));
    out.face_front.push_back(t.face_front[f]);
    out.face_back.push_back(t.face_back[f]);
    out.face_boundary.push_back(t.face_boundary[f]);
  }
  out.grain_face_offsets.push_back(0);
  for (std::size_t g = 0; g < t.grain_count(); ++g) {
    for (auto f : w.grain_faces[g]) {
      if (face_id[f] != 0xffffffffu) out.grain_faces.push_back(face_id[f]);
    }
    out.grain_face_offsets.push_back(static_cast<std::uint32_t>(out.grain_faces.size()));
  }
  t = std::move(out);
  return result;
}

}  // namespace gbm::geometry
