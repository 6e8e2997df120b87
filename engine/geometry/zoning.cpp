/// @file zoning.cpp
/// Fan zoning of every grain (centroid + face triangles) and its refinement by global
/// longest-edge bisection, with conforming surface triangles on both sides of every shared face.

#include "engine/geometry/zoning.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>
#include <sstream>
#include <string>
#include <utility>

#include <Eigen/Geometry>

#include "engine/core/diagnostics.hpp"

namespace gbm::geometry {
namespace {

using Triangle = std::array<std::uint32_t, 3>;
using Zone = std::array<std::uint32_t, 4>;

constexpr Triangle invalid_triangle{invalid_point, invalid_point, invalid_point};

std::uint8_t boundary_bit(Boundary b) {
  return static_cast<std::uint8_t>(1u << static_cast<unsigned>(b));
}

/// The fan mesh, plus what refinement needs to continue from it.
struct FanMesh {
  Mesh mesh;
  /// Triangles of every face as tessellation vertex ids, grouped by mesh.face_triangle_offsets.
  std::vector<Triangle> vertex_triangles;
  /// Tessellation vertex of every grid point; invalid_point for the centroids.
  std::vector<std::uint32_t> point_vertex;
  /// Boundary bits of every tessellation vertex.
  std::vector<std::uint8_t> vertex_boundary;
};

[[noreturn]] void throw_bad_zone(std::size_t grain, std::size_t face, double volume) {
  std::ostringstream s;
  s << "zoning: grain " << grain << ", face " << face << ": a fan zone has a non-positive volume ("
    << volume << " m3); the grain centroid is not strictly inside the face";
  throw GeometryError(s.str());
}

// Fan mode -----------------------------------------------------------------------------------

FanMesh build_fan(const Tessellation& t) {
  const std::size_t face_count = t.face_count();
  const std::size_t grain_count = t.grain_count();
  const std::size_t vertex_count = t.vertices.size();

  FanMesh fan;
  Mesh& m = fan.mesh;

  // Face triangulations, shared by both grains of a face.
  m.face_triangle_offsets.resize(face_count + 1);
  m.face_triangle_offsets[0] = 0;
  fan.vertex_triangles.reserve(t.face_vertices.size());
  for (std::size_t f = 0; f < face_count; ++f) {
    for (const Triangle& tri : face_triangles(t, f)) {
      for (std::uint32_t v : tri) {
        if (v >= vertex_count) {
          throw GeometryError("zoning: face " + std::to_string(f) +
                              " has a triangle with an invalid vertex id");
        }
      }
      fan.vertex_triangles.push_back(tri);
    }
    m.face_triangle_offsets[f + 1] = static_cast<std::uint32_t>(fan.vertex_triangles.size());
  }
  const std::size_t triangle_count = fan.vertex_triangles.size();
  m.front_triangles.assign(triangle_count, invalid_triangle);
  m.back_triangles.assign(triangle_count, invalid_triangle);

  // Boundary bits of the vertices: every boundary face marks its vertices.
  fan.vertex_boundary.assign(vertex_count, 0);
  for (std::size_t f = 0; f < face_count; ++f) {
    if (t.shared(f)) continue;
    const std::uint8_t bit = boundary_bit(t.face_boundary[f]);
    for (std::uint32_t k = m.face_triangle_offsets[f]; k < m.face_triangle_offsets[f + 1]; ++k) {
      for (std::uint32_t v : fan.vertex_triangles[k]) fan.vertex_boundary[v] |= bit;
    }
    for (std::uint32_t v : t.face(f)) {
      if (v < vertex_count) fan.vertex_boundary[v] |= bit;
    }
  }

  const GrainGeometry geometry = measure_grains(t);

  const std::size_t point_estimate = grain_count + t.face_vertices.size();
  m.points.reserve(point_estimate);
  m.point_grain.reserve(point_estimate);
  m.point_boundary.reserve(point_estimate);
  fan.point_vertex.reserve(point_estimate);
  m.zones.reserve(2 * triangle_count);
  m.zone_grain.reserve(2 * triangle_count);
  m.grain_point_offsets.resize(grain_count + 1);
  m.grain_zone_offsets.resize(grain_count + 1);

  std::vector<std::uint32_t> local(vertex_count, invalid_point);
  std::vector<std::uint32_t> grain_vertices;
  for (std::size_t g = 0; g < grain_count; ++g) {
    const auto base = static_cast<std::uint32_t>(m.points.size());
    m.grain_point_offsets[g] = base;
    m.grain_zone_offsets[g] = static_cast<std::uint32_t>(m.zones.size());

    // The distinct vertices of the grain's face triangles, ascending.
    grain_vertices.clear();
    for (std::uint32_t f : t.grain(g)) {
      for (std::uint32_t k = m.face_triangle_offsets[f]; k < m.face_triangle_offsets[f + 1]; ++k) {
        const Triangle& tri = fan.vertex_triangles[k];
        grain_vertices.insert(grain_vertices.end(), tri.begin(), tri.end());
      }
    }
    std::sort(grain_vertices.begin(), grain_vertices.end());
    grain_vertices.erase(std::unique(grain_vertices.begin(), grain_vertices.end()),
                         grain_vertices.end());
    if (grain_vertices.empty()) continue;  // an empty cell gets neither points nor zones

    const auto g32 = static_cast<std::uint32_t>(g);
    m.points.push_back(geometry.centroid[g]);
    m.point_grain.push_back(g32);
    m.point_boundary.push_back(0);
    fan.point_vertex.push_back(invalid_point);
    for (std::size_t i = 0; i < grain_vertices.size(); ++i) {
      const std::uint32_t v = grain_vertices[i];
      local[v] = base + 1 + static_cast<std::uint32_t>(i);
      m.points.push_back(t.vertices[v]);
      m.point_grain.push_back(g32);
      m.point_boundary.push_back(fan.vertex_boundary[v]);
      fan.point_vertex.push_back(v);
    }

    // One zone per face triangle, the triangle turned CCW seen from outside the grain.
    const Eigen::Vector3d& centroid = m.points[base];
    for (std::uint32_t f : t.grain(g)) {
      const bool front = t.face_front[f] == static_cast<std::int32_t>(g);
      if (!front && t.face_back[f] != static_cast<std::int32_t>(g)) {
        throw GeometryError("zoning: grain " + std::to_string(g) + " lists face " +
                            std::to_string(f) + ", which is neither its front nor its back");
      }
      for (std::uint32_t k = m.face_triangle_offsets[f]; k < m.face_triangle_offsets[f + 1]; ++k) {
        const Triangle& tri = fan.vertex_triangles[k];
        const Triangle ids{local[tri[0]], local[tri[1]], local[tri[2]]};
        Zone zone;
        if (front) {
          m.front_triangles[k] = ids;
          zone = {base, ids[0], ids[1], ids[2]};
        } else {
          m.back_triangles[k] = ids;
          zone = {base, ids[0], ids[2], ids[1]};
        }
        const double volume =
            tetrahedron_volume(centroid, m.points[zone[1]], m.points[zone[2]], m.points[zone[3]]);
        if (!(volume > 0.0)) throw_bad_zone(g, f, volume);
        m.zones.push_back(zone);
        m.zone_grain.push_back(g32);
      }
    }
    for (std::uint32_t v : grain_vertices) local[v] = invalid_point;
  }
  m.grain_point_offsets[grain_count] = static_cast<std::uint32_t>(m.points.size());
  m.grain_zone_offsets[grain_count] = static_cast<std::uint32_t>(m.zones.size());

  // Every face must have been zoned by its front grain, and a shared face by its back grain.
  for (std::size_t f = 0; f < face_count; ++f) {
    for (std::uint32_t k = m.face_triangle_offsets[f]; k < m.face_triangle_offsets[f + 1]; ++k) {
      if (m.front_triangles[k][0] == invalid_point ||
          (t.shared(f) && m.back_triangles[k][0] == invalid_point)) {
        throw GeometryError("zoning: face " + std::to_string(f) +
                            " is not listed by its front and back grains");
      }
    }
  }
  return fan;
}

// Interface pairs ----------------------------------------------------------------------------

void build_interface_pairs(const Tessellation& t, Mesh& m) {
  const std::size_t face_count = t.face_count();
  m.shared_faces.clear();
  m.shared_face_normal.clear();
  m.shared_face_area.clear();
  m.pair_offsets.assign(1, 0);
  m.pair_front.clear();
  m.pair_back.clear();
  m.pair_area.clear();

  std::vector<std::uint32_t> slot(m.points.size(), invalid_point);
  for (std::size_t f = 0; f < face_count; ++f) {
    if (!t.shared(f)) continue;
    const std::size_t begin = m.pair_front.size();
    double area = 0.0;
    Eigen::Vector3d normal = Eigen::Vector3d::Zero();
    for (std::uint32_t k = m.face_triangle_offsets[f]; k < m.face_triangle_offsets[f + 1]; ++k) {
      const Triangle& front = m.front_triangles[k];
      const Triangle& back = m.back_triangles[k];
      const Eigen::Vector3d& p0 = m.points[front[0]];
      const Eigen::Vector3d cross = (m.points[front[1]] - p0).cross(m.points[front[2]] - p0);
      const double triangle_area = 0.5 * cross.norm();
      area += triangle_area;
      normal += cross;
      for (int i = 0; i < 3; ++i) {
        const std::uint32_t p = front[i];
        if (slot[p] == invalid_point) {
          slot[p] = static_cast<std::uint32_t>(m.pair_front.size());
          m.pair_front.push_back(p);
          m.pair_back.push_back(back[i]);
          m.pair_area.push_back(0.0);
        }
        m.pair_area[slot[p]] += triangle_area / 3.0;
      }
    }
    for (std::size_t i = begin; i < m.pair_front.size(); ++i) slot[m.pair_front[i]] = invalid_point;
    const double length = normal.norm();
    m.shared_faces.push_back(static_cast<std::uint32_t>(f));
    m.shared_face_normal.push_back(length > 0.0 ? Eigen::Vector3d(normal / length)
                                                : Eigen::Vector3d::Zero());
    m.shared_face_area.push_back(area);
    m.pair_offsets.push_back(static_cast<std::uint32_t>(m.pair_front.size()));
  }
}

// Refined mode -------------------------------------------------------------------------------

/// The zones of one grain while it is being refined (grain-local point ids).
struct GrainWork {
  std::vector<Eigen::Vector3d> points;
  std::vector<std::uint32_t> surface_id;  ///< global surface point id, invalid_point inside
  std::vector<Zone> zones;
  std::vector<std::vector<std::uint32_t>> point_zones;  ///< zones around each point
};

/// The surface triangles of all faces while they are being refined.
struct SurfaceWork {
  std::vector<Eigen::Vector3d> points;  ///< by global surface point id
  std::vector<std::uint8_t> boundary;   ///< boundary bits by global surface point id
  std::vector<std::vector<std::uint32_t>> point_triangles;  ///< triangles around each point
  std::vector<Triangle> ids;    ///< global surface point ids, CCW seen from outside the front
  std::vector<Triangle> front;  ///< the same corners as front-grain local ids
  std::vector<Triangle> back;   ///< the same corners as back-grain local ids (invalid on boundary)
  std::vector<std::uint32_t> face;  ///< tessellation face of each triangle
};

/// An edge longer than h. Surface edges have grain == invalid_point and global surface ids;
/// interior edges have their grain and grain-local ids. a < b.
struct EdgeEntry {
  double length;
  std::uint32_t grain;
  std::uint32_t a;
  std::uint32_t b;
};

/// Orders the heap: longest first, then the smallest (grain, a, b).
struct EdgeBefore {
  bool operator()(const EdgeEntry& x, const EdgeEntry& y) const {
    if (x.length != y.length) return x.length < y.length;
    if (x.grain != y.grain) return x.grain > y.grain;
    if (x.a != y.a) return x.a > y.a;
    return x.b > y.b;
  }
};

/// One grain touched by the bisection of a surface edge.
struct Side {
  std::uint32_t grain;
  std::uint32_t u;  ///< local id of the first endpoint
  std::uint32_t v;  ///< local id of the second endpoint
  std::uint32_t m;  ///< local id of the midpoint
};

bool contains(const Zone& z, std::uint32_t p) {
  return z[0] == p || z[1] == p || z[2] == p || z[3] == p;
}

bool contains(const Triangle& t, std::uint32_t p) {
  return t[0] == p || t[1] == p || t[2] == p;
}

int position(const Triangle& t, std::uint32_t p) {
  return t[0] == p ? 0 : (t[1] == p ? 1 : 2);
}

void replace(std::vector<std::uint32_t>& list, std::uint32_t from, std::uint32_t to) {
  *std::find(list.begin(), list.end(), from) = to;
}

class Refiner {
 public:
  Refiner(const Tessellation& t, const FanMesh& fan, double max_edge) : t_(t), max_edge_(max_edge) {
    const Mesh& m = fan.mesh;
    const std::size_t grain_count = m.grain_count();

    // Grains.
    grains_.resize(grain_count);
    for (std::size_t g = 0; g < grain_count; ++g) {
      GrainWork& w = grains_[g];
      const std::uint32_t p0 = m.grain_point_offsets[g];
      const std::uint32_t p1 = m.grain_point_offsets[g + 1];
      w.points.assign(m.points.begin() + p0, m.points.begin() + p1);
      w.surface_id.assign(fan.point_vertex.begin() + p0, fan.point_vertex.begin() + p1);
      w.point_zones.resize(p1 - p0);
      for (std::uint32_t z = m.grain_zone_offsets[g]; z < m.grain_zone_offsets[g + 1]; ++z) {
        Zone zone = m.zones[z];
        for (std::uint32_t& p : zone) p -= p0;
        for (std::uint32_t p : zone)
          w.point_zones[p].push_back(static_cast<std::uint32_t>(w.zones.size()));
        w.zones.push_back(zone);
      }
    }

    // Surface.
    s_.points = t.vertices;
    s_.boundary = fan.vertex_boundary;
    s_.point_triangles.resize(t.vertices.size());
    s_.ids = fan.vertex_triangles;
    const std::size_t triangle_count = s_.ids.size();
    s_.front.resize(triangle_count);
    s_.back.resize(triangle_count);
    s_.face.resize(triangle_count);
    for (std::size_t f = 0; f < t.face_count(); ++f) {
      const std::uint32_t front_base = m.grain_point_offsets[t.face_front[f]];
      const std::uint32_t back_base = t.shared(f) ? m.grain_point_offsets[t.face_back[f]] : 0;
      for (std::uint32_t k = m.face_triangle_offsets[f]; k < m.face_triangle_offsets[f + 1]; ++k) {
        s_.face[k] = static_cast<std::uint32_t>(f);
        for (int i = 0; i < 3; ++i) {
          s_.front[k][i] = m.front_triangles[k][i] - front_base;
          s_.back[k][i] = t.shared(f) ? m.back_triangles[k][i] - back_base : invalid_point;
        }
        for (std::uint32_t p : s_.ids[k]) s_.point_triangles[p].push_back(k);
      }
    }

    // Edges longer than h: centroid to vertex in every grain, and the face-triangle edges.
    for (std::size_t g = 0; g < grain_count; ++g) {
      for (std::uint32_t p = 1; p < grains_[g].points.size(); ++p) {
        push_interior(static_cast<std::uint32_t>(g), 0, p);
      }
    }
    std::vector<std::uint64_t> keys;
    keys.reserve(3 * triangle_count);
    for (const Triangle& tri : s_.ids) {
      for (int i = 0; i < 3; ++i) {
        const std::uint32_t a = std::min(tri[i], tri[(i + 1) % 3]);
        const std::uint32_t b = std::max(tri[i], tri[(i + 1) % 3]);
        keys.push_back((static_cast<std::uint64_t>(a) << 32) | b);
      }
    }
    std::sort(keys.begin(), keys.end());
    keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
    for (std::uint64_t key : keys) {
      push_surface(static_cast<std::uint32_t>(key >> 32), static_cast<std::uint32_t>(key));
    }
  }

  void run() {
    while (!heap_.empty()) {
      const EdgeEntry e = heap_.top();
      heap_.pop();
      if (e.grain == invalid_point) {
        bisect_surface(e.a, e.b);
      } else {
        bisect_interior(e.grain, e.a, e.b);
      }
    }
  }

  Mesh assemble() const {
    Mesh m;
    const std::size_t grain_count = grains_.size();
    m.grain_point_offsets.resize(grain_count + 1);
    m.grain_zone_offsets.resize(grain_count + 1);
    std::size_t point_count = 0;
    std::size_t zone_count = 0;
    for (std::size_t g = 0; g < grain_count; ++g) {
      m.grain_point_offsets[g] = static_cast<std::uint32_t>(point_count);
      m.grain_zone_offsets[g] = static_cast<std::uint32_t>(zone_count);
      point_count += grains_[g].points.size();
      zone_count += grains_[g].zones.size();
    }
    m.grain_point_offsets[grain_count] = static_cast<std::uint32_t>(point_count);
    m.grain_zone_offsets[grain_count] = static_cast<std::uint32_t>(zone_count);

    m.points.reserve(point_count);
    m.point_grain.reserve(point_count);
    m.point_boundary.reserve(point_count);
    m.zones.reserve(zone_count);
    m.zone_grain.reserve(zone_count);
    for (std::size_t g = 0; g < grain_count; ++g) {
      const GrainWork& w = grains_[g];
      const std::uint32_t base = m.grain_point_offsets[g];
      const auto g32 = static_cast<std::uint32_t>(g);
      for (std::size_t p = 0; p < w.points.size(); ++p) {
        m.points.push_back(w.points[p]);
        m.point_grain.push_back(g32);
        m.point_boundary.push_back(w.surface_id[p] == invalid_point ? 0
                                                                    : s_.boundary[w.surface_id[p]]);
      }
      for (std::size_t z = 0; z < w.zones.size(); ++z) {
        const Zone& local = w.zones[z];
        const double volume = tetrahedron_volume(w.points[local[0]], w.points[local[1]],
                                                 w.points[local[2]], w.points[local[3]]);
        if (!(volume > 0.0)) {
          std::ostringstream s;
          s << "zoning: grain " << g << ": refined zone " << z << " has a non-positive volume ("
            << volume << " m3)";
          throw GeometryError(s.str());
        }
        m.zones.push_back({base + local[0], base + local[1], base + local[2], base + local[3]});
        m.zone_grain.push_back(g32);
      }
    }

    // Surface triangles grouped by face, in creation order within a face.
    const std::size_t face_count = t_.face_count();
    const std::size_t triangle_count = s_.ids.size();
    m.face_triangle_offsets.assign(face_count + 1, 0);
    for (std::uint32_t f : s_.face) ++m.face_triangle_offsets[f + 1];
    for (std::size_t f = 0; f < face_count; ++f) {
      m.face_triangle_offsets[f + 1] += m.face_triangle_offsets[f];
    }
    std::vector<std::uint32_t> cursor(m.face_triangle_offsets.begin(),
                                      m.face_triangle_offsets.end() - 1);
    m.front_triangles.resize(triangle_count);
    m.back_triangles.resize(triangle_count);
    for (std::size_t k = 0; k < triangle_count; ++k) {
      const std::uint32_t f = s_.face[k];
      const std::uint32_t slot = cursor[f]++;
      const std::uint32_t front_base = m.grain_point_offsets[t_.face_front[f]];
      for (int i = 0; i < 3; ++i) m.front_triangles[slot][i] = front_base + s_.front[k][i];
      if (t_.shared(f)) {
        const std::uint32_t back_base = m.grain_point_offsets[t_.face_back[f]];
        for (int i = 0; i < 3; ++i) m.back_triangles[slot][i] = back_base + s_.back[k][i];
      } else {
        m.back_triangles[slot] = invalid_triangle;
      }
    }
    return m;
  }

 private:
  void push_interior(std::uint32_t g, std::uint32_t a, std::uint32_t b) {
    const GrainWork& w = grains_[g];
    const double length = (w.points[b] - w.points[a]).norm();
    if (length > max_edge_) heap_.push({length, g, std::min(a, b), std::max(a, b)});
  }

  void push_surface(std::uint32_t a, std::uint32_t b) {
    if (a > b) std::swap(a, b);
    const double length = (s_.points[b] - s_.points[a]).norm();
    if (length > max_edge_) heap_.push({length, invalid_point, a, b});
  }

  /// Zones of w containing both u and v, ascending.
  void zones_with_edge(const GrainWork& w, std::uint32_t u, std::uint32_t v) {
    edge_zones_.clear();
    for (std::uint32_t z : w.point_zones[u]) {
      if (contains(w.zones[z], v)) edge_zones_.push_back(z);
    }
    std::sort(edge_zones_.begin(), edge_zones_.end());
  }

  /// Splits every zone in edge_zones_ at the new point m of edge (u, v); the opposite points of
  /// the split zones go to opposite_ (sorted, distinct).
  void split_zones(GrainWork& w, std::uint32_t u, std::uint32_t v, std::uint32_t m) {
    opposite_.clear();
    for (std::uint32_t z : edge_zones_) {
      const auto second_id = static_cast<std::uint32_t>(w.zones.size());
      const Zone old = w.zones[z];
      Zone first = old;
      Zone second = old;
      for (int i = 0; i < 4; ++i) {
        if (old[i] == v) {
          first[i] = m;
        } else if (old[i] == u) {
          second[i] = m;
        } else {
          opposite_.push_back(old[i]);
          w.point_zones[old[i]].push_back(second_id);
        }
      }
      w.zones[z] = first;
      w.zones.push_back(second);
      replace(w.point_zones[v], z, second_id);
      w.point_zones[m].push_back(z);
      w.point_zones[m].push_back(second_id);
    }
    std::sort(opposite_.begin(), opposite_.end());
    opposite_.erase(std::unique(opposite_.begin(), opposite_.end()), opposite_.end());
  }

  std::uint32_t add_point(GrainWork& w, const Eigen::Vector3d& x, std::uint32_t surface_id) {
    const auto id = static_cast<std::uint32_t>(w.points.size());
    w.points.push_back(x);
    w.surface_id.push_back(surface_id);
    w.point_zones.emplace_back();
    return id;
  }

  void bisect_interior(std::uint32_t g, std::uint32_t u, std::uint32_t v) {
    GrainWork& w = grains_[g];
    zones_with_edge(w, u, v);
    if (edge_zones_.empty()) return;
    const Eigen::Vector3d x = 0.5 * (w.points[u] + w.points[v]);
    const std::uint32_t m = add_point(w, x, invalid_point);
    split_zones(w, u, v, m);
    push_interior(g, u, m);
    push_interior(g, m, v);
    for (std::uint32_t o : opposite_) push_interior(g, m, o);
  }

  void add_side(std::uint32_t grain, std::uint32_t u, std::uint32_t v) {
    for (const Side& s : sides_) {
      if (s.grain != grain) continue;
      if (s.u != u || s.v != v) {
        throw GeometryError("zoning: grain " + std::to_string(grain) +
                            " has two grid points for one surface point");
      }
      return;
    }
    sides_.push_back({grain, u, v, invalid_point});
  }

  const Side& side_of(std::int32_t grain) const {
    for (const Side& s : sides_) {
      if (s.grain == static_cast<std::uint32_t>(grain)) return s;
    }
    return sides_.front();
  }

  void bisect_surface(std::uint32_t a, std::uint32_t b) {
    // Surface triangles holding the edge, and the grains around it.
    edge_triangles_.clear();
    for (std::uint32_t k : s_.point_triangles[a]) {
      if (contains(s_.ids[k], b)) edge_triangles_.push_back(k);
    }
    if (edge_triangles_.empty()) return;
    std::sort(edge_triangles_.begin(), edge_triangles_.end());

    sides_.clear();
    std::uint8_t boundary = 0;
    for (std::uint32_t k : edge_triangles_) {
      const std::uint32_t f = s_.face[k];
      const int ia = position(s_.ids[k], a);
      const int ib = position(s_.ids[k], b);
      add_side(static_cast<std::uint32_t>(t_.face_front[f]), s_.front[k][ia], s_.front[k][ib]);
      if (t_.shared(f)) {
        add_side(static_cast<std::uint32_t>(t_.face_back[f]), s_.back[k][ia], s_.back[k][ib]);
      } else {
        boundary |= boundary_bit(t_.face_boundary[f]);
      }
    }
    std::sort(sides_.begin(), sides_.end(),
              [](const Side& x, const Side& y) { return x.grain < y.grain; });

    // The midpoint, once globally, then copied into every grain.
    const Eigen::Vector3d x = 0.5 * (s_.points[a] + s_.points[b]);
    const auto mid = static_cast<std::uint32_t>(s_.points.size());
    s_.points.push_back(x);
    s_.boundary.push_back(boundary);
    s_.point_triangles.emplace_back();
    for (Side& side : sides_) side.m = add_point(grains_[side.grain], x, mid);

    // Split the surface triangles: the kept one loses b, the new one loses a.
    surface_opposite_.clear();
    for (std::uint32_t k : edge_triangles_) {
      const auto second_id = static_cast<std::uint32_t>(s_.ids.size());
      const std::uint32_t f = s_.face[k];
      const int ia = position(s_.ids[k], a);
      const int ib = position(s_.ids[k], b);
      const int ic = 3 - ia - ib;
      const std::uint32_t c = s_.ids[k][ic];
      surface_opposite_.push_back(c);

      Triangle ids = s_.ids[k];
      Triangle front = s_.front[k];
      Triangle back = s_.back[k];
      const std::uint32_t front_mid = side_of(t_.face_front[f]).m;
      const std::uint32_t back_mid = t_.shared(f) ? side_of(t_.face_back[f]).m : invalid_point;
      s_.ids[k][ib] = mid;
      s_.front[k][ib] = front_mid;
      if (t_.shared(f)) s_.back[k][ib] = back_mid;
      ids[ia] = mid;
      front[ia] = front_mid;
      if (t_.shared(f)) back[ia] = back_mid;
      s_.ids.push_back(ids);
      s_.front.push_back(front);
      s_.back.push_back(back);
      s_.face.push_back(f);

      replace(s_.point_triangles[b], k, second_id);
      s_.point_triangles[c].push_back(second_id);
      s_.point_triangles[mid].push_back(k);
      s_.point_triangles[mid].push_back(second_id);
    }
    std::sort(surface_opposite_.begin(), surface_opposite_.end());

    // Split the zones of every grain around the edge.
    for (const Side& side : sides_) {
      GrainWork& w = grains_[side.grain];
      zones_with_edge(w, side.u, side.v);
      if (edge_zones_.empty()) {
        throw GeometryError("zoning: grain " + std::to_string(side.grain) +
                            " has a surface edge that no zone of it contains");
      }
      split_zones(w, side.u, side.v, side.m);
      for (std::uint32_t o : opposite_) {
        const std::uint32_t sid = w.surface_id[o];
        if (sid != invalid_point &&
            std::binary_search(surface_opposite_.begin(), surface_opposite_.end(), sid)) {
          continue;  // a surface edge, pushed once below
        }
        push_interior(side.grain, side.m, o);
      }
    }
    push_surface(a, mid);
    push_surface(mid, b);
    for (std::uint32_t c : surface_opposite_) push_surface(mid, c);
  }

  const Tessellation& t_;
  double max_edge_;
  std::vector<GrainWork> grains_;
  SurfaceWork s_;
  std::priority_queue<EdgeEntry, std::vector<EdgeEntry>, EdgeBefore> heap_;
  // Scratch space reused by every bisection.
  std::vector<std::uint32_t> edge_zones_;
  std::vector<std::uint32_t> opposite_;
  std::vector<std::uint32_t> edge_triangles_;
  std::vector<std::uint32_t> surface_opposite_;
  std::vector<Side> sides_;
};

[[noreturn]] void throw_max_edge(double max_edge, const std::string& message) {
  Diagnostic d;
  d.key = "zoning.max_edge";
  std::ostringstream value;
  value << max_edge;
  d.value = value.str();
  d.unit = "m (length)";
  d.range = "> 0";
  d.message = message;
  throw InputError(d);
}

}  // namespace

double tetrahedron_volume(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                          const Eigen::Vector3d& c, const Eigen::Vector3d& d) {
  return (b - a).dot((c - a).cross(d - a)) / 6.0;
}

Mesh zone_tessellation(const Tessellation& t, const ZoningSpec& spec) {
  const bool refined = spec.mode == ZoningMode::refined;
  if (refined && !(spec.max_edge > 0.0)) {
    throw_max_edge(spec.max_edge, "refined zoning needs a positive longest zone edge");
  }
  FanMesh fan = build_fan(t);
  if (!refined) {
    build_interface_pairs(t, fan.mesh);
    fan.mesh.face_boundary = t.face_boundary;
    fan.mesh.grain_parent = t.parent;
    return std::move(fan.mesh);
  }

  // Every zone with edges <= h has a volume <= h^3 / (6 sqrt 2): a lower bound of the zone count.
  double volume = 0.0;
  for (const Zone& z : fan.mesh.zones) {
    volume += tetrahedron_volume(fan.mesh.points[z[0]], fan.mesh.points[z[1]],
                                 fan.mesh.points[z[2]], fan.mesh.points[z[3]]);
  }
  const double h = spec.max_edge;
  const double largest_zone = h * h * h / (6.0 * std::sqrt(2.0));
  if (volume / largest_zone > static_cast<double>(std::numeric_limits<std::uint32_t>::max())) {
    throw_max_edge(h, "is too small for this specimen: it needs more than 2^32 zones");
  }

  Refiner refiner(t, fan, h);
  refiner.run();
  Mesh m = refiner.assemble();
  build_interface_pairs(t, m);
  m.face_boundary = t.face_boundary;
  m.grain_parent = t.parent;
  return m;
}

std::vector<std::array<std::uint32_t, 3>> surface_triangles(const Mesh& m, std::uint8_t tags) {
  std::vector<std::array<std::uint32_t, 3>> out;
  const std::size_t faces =
      m.face_triangle_offsets.empty() ? 0 : m.face_triangle_offsets.size() - 1;
  if (m.face_boundary.size() != faces) {
    throw GeometryError("surface_triangles: the mesh has " +
                        std::to_string(m.face_boundary.size()) + " face tags for " +
                        std::to_string(faces) + " faces");
  }
  for (std::size_t f = 0; f < faces; ++f) {
    const Boundary b = m.face_boundary[f];
    if (b == Boundary::interior || !(tags & boundary_bit(b))) continue;
    for (std::uint32_t k = m.face_triangle_offsets[f]; k < m.face_triangle_offsets[f + 1]; ++k)
      out.push_back(m.front_triangles[k]);
  }
  return out;
}

ZoneQuality zone_quality(const Mesh& m) {
  ZoneQuality q;
  if (m.zones.empty()) return q;
  q.shortest_edge = std::numeric_limits<double>::infinity();
  q.smallest_volume = std::numeric_limits<double>::infinity();
  double aspect_sum = 0.0;
  static constexpr int edge_ends[6][2] = {{0, 1}, {0, 2}, {0, 3}, {1, 2}, {1, 3}, {2, 3}};
  static constexpr int face_corners[4][3] = {{1, 2, 3}, {0, 2, 3}, {0, 1, 3}, {0, 1, 2}};
  const double regular = std::sqrt(2.0 / 3.0);
  for (const Zone& z : m.zones) {
    const Eigen::Vector3d* p[4] = {&m.points[z[0]], &m.points[z[1]], &m.points[z[2]],
                                   &m.points[z[3]]};
    double longest = 0.0;
    for (const auto& e : edge_ends) {
      const double length = (*p[e[1]] - *p[e[0]]).norm();
      longest = std::max(longest, length);
      q.shortest_edge = std::min(q.shortest_edge, length);
    }
    q.longest_edge = std::max(q.longest_edge, longest);
    double largest_face = 0.0;
    for (const auto& c : face_corners) {
      const double area = 0.5 * (*p[c[1]] - *p[c[0]]).cross(*p[c[2]] - *p[c[0]]).norm();
      largest_face = std::max(largest_face, area);
    }
    const double volume = tetrahedron_volume(*p[0], *p[1], *p[2], *p[3]);
    q.smallest_volume = std::min(q.smallest_volume, volume);
    q.total_volume += volume;
    // Smallest height = 3 V / largest face area.
    const double min_height = 3.0 * volume / largest_face;
    const double aspect =
        min_height > 0.0 ? longest / min_height * regular : std::numeric_limits<double>::infinity();
    q.worst_aspect = std::max(q.worst_aspect, aspect);
    aspect_sum += aspect;
  }
  q.mean_aspect = aspect_sum / static_cast<double>(m.zones.size());
  return q;
}

}  // namespace gbm::geometry
