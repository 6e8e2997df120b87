/// @file tessellation.cpp
/// Face triangulation, per-grain measures, invariant checks and the tessellate() dispatcher.

#include "engine/geometry/tessellation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <unordered_map>

#include <Eigen/Geometry>

#include "engine/core/diagnostics.hpp"
#include "engine/geometry/laguerre.hpp"
#include "engine/geometry/polyhedron.hpp"
#include "engine/geometry/regularise.hpp"

namespace gbm::geometry {

const char* boundary_name(Boundary b) {
  switch (b) {
    case Boundary::interior:
      return "interior";
    case Boundary::top:
      return "top";
    case Boundary::bottom:
      return "bottom";
    case Boundary::lateral:
      return "lateral";
    case Boundary::x_min:
      return "x_min";
    case Boundary::x_max:
      return "x_max";
    case Boundary::y_min:
      return "y_min";
    case Boundary::y_max:
      return "y_max";
  }
  return "unknown";
}

namespace {

/// Shape quality of triangle (a, b, c): 4 sqrt(3) area / (sum of squared edges); 1 for the
/// equilateral triangle, 0 for a degenerate one.
double triangle_quality(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                        const Eigen::Vector3d& c) {
  const Eigen::Vector3d u = b - a;
  const Eigen::Vector3d v = c - a;
  const double squares = u.squaredNorm() + v.squaredNorm() + (c - b).squaredNorm();
  return squares > 0 ? 2.0 * std::sqrt(3.0) * u.cross(v).norm() / squares : 0.0;
}

}  // namespace

std::vector<std::array<std::uint32_t, 3>> face_triangles(const Tessellation& t, std::size_t f) {
  return triangulate_loop(t.vertices, t.face(f));
}

std::vector<std::array<std::uint32_t, 3>> triangulate_loop(
    const std::vector<Eigen::Vector3d>& vertices, std::span<const std::uint32_t> loop) {
  const std::size_t n = loop.size();
  std::vector<std::array<std::uint32_t, 3>> triangles;
  if (n < 3) return triangles;
  triangles.reserve(n - 2);
  // Choose the fan apex whose worst triangle is best. Fans with a triangle turned against the face
  // normal (possible at a reflex vertex of a face bent by regularisation) come last; ties go to the
  // lowest position, so the choice depends on the stored loop only.
  std::size_t best_apex = 0;
  if (n > 3) {
    Eigen::Vector3d normal = Eigen::Vector3d::Zero();
    for (std::size_t k = 0; k < n; ++k)
      normal += vertices[loop[k]].cross(vertices[loop[(k + 1) % n]]);
    double best = -std::numeric_limits<double>::infinity();
    for (std::size_t apex = 0; apex < n; ++apex) {
      double worst = std::numeric_limits<double>::infinity();
      bool turned = false;
      for (std::size_t k = 1; k + 1 < n; ++k) {
        const auto& a = vertices[loop[apex]];
        const auto& b = vertices[loop[(apex + k) % n]];
        const auto& c = vertices[loop[(apex + k + 1) % n]];
        worst = std::min(worst, triangle_quality(a, b, c));
        if ((b - a).cross(c - a).dot(normal) <= 0) turned = true;
      }
      const double score = turned ? worst - 2.0 : worst;
      if (score > best) {
        best = score;
        best_apex = apex;
      }
    }
  }
  for (std::size_t k = 1; k + 1 < n; ++k) {
    triangles.push_back(
        {loop[best_apex], loop[(best_apex + k) % n], loop[(best_apex + k + 1) % n]});
  }
  return triangles;
}

Eigen::Vector3d face_normal(const Tessellation& t, std::size_t f) {
  const auto loop = t.face(f);
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  const Eigen::Vector3d& origin = t.vertices[loop[0]];
  for (std::size_t k = 1; k + 1 < loop.size(); ++k) {
    sum += (t.vertices[loop[k]] - origin).cross(t.vertices[loop[k + 1]] - origin);
  }
  const double norm = sum.norm();
  return norm > 0 ? Eigen::Vector3d(sum / norm) : Eigen::Vector3d::Zero();
}

double face_area(const Tessellation& t, std::size_t f) {
  double area = 0.0;
  for (const auto& tri : face_triangles(t, f)) {
    area += 0.5 * (t.vertices[tri[1]] - t.vertices[tri[0]])
                      .cross(t.vertices[tri[2]] - t.vertices[tri[0]])
                      .norm();
  }
  return area;
}

GrainGeometry measure_grains(const Tessellation& t) {
  const std::size_t grains = t.grain_count();
  GrainGeometry g;
  g.volume.assign(grains, 0.0);
  g.surface.assign(grains, 0.0);
  g.centroid.assign(grains, Eigen::Vector3d::Zero());
  g.diameq.assign(grains, 0.0);
  g.sphericity.assign(grains, 0.0);
  // A reference point per grain (its seed) keeps the signed tetrahedra small.
  std::vector<Eigen::Vector3d> moment(grains, Eigen::Vector3d::Zero());
  for (std::size_t f = 0; f < t.face_count(); ++f) {
    const auto triangles = face_triangles(t, f);
    for (int side = 0; side < 2; ++side) {
      const std::int32_t grain = side == 0 ? t.face_front[f] : t.face_back[f];
      if (grain < 0) continue;
      const double sign = side == 0 ? 1.0 : -1.0;
      const Eigen::Vector3d& ref = t.seeds[grain];
      for (const auto& tri : triangles) {
        const Eigen::Vector3d a = t.vertices[tri[0]] - ref;
        const Eigen::Vector3d b = t.vertices[tri[1]] - ref;
        const Eigen::Vector3d c = t.vertices[tri[2]] - ref;
        const double v = sign * a.dot(b.cross(c)) / 6.0;
        g.volume[grain] += v;
        moment[grain] += v * (a + b + c) / 4.0;
        g.surface[grain] += 0.5 * (b - a).cross(c - a).norm();
      }
    }
  }
  for (std::size_t i = 0; i < grains; ++i) {
    const double v = g.volume[i];
    g.centroid[i] = v > 0 ? Eigen::Vector3d(t.seeds[i] + moment[i] / v) : t.seeds[i];
    g.diameq[i] = std::cbrt(6.0 * std::max(v, 0.0) / std::numbers::pi);
    const double sphere_area = std::numbers::pi * g.diameq[i] * g.diameq[i];
    g.sphericity[i] = g.surface[i] > 0 ? sphere_area / g.surface[i] : 0.0;
  }
  return g;
}

EdgeFaceStats edge_face_stats(const Tessellation& t) {
  EdgeFaceStats s;
  s.shortest_edge = std::numeric_limits<double>::infinity();
  s.smallest_face = std::numeric_limits<double>::infinity();
  std::vector<std::pair<std::uint32_t, std::uint32_t>> edges;
  for (std::size_t f = 0; f < t.face_count(); ++f) {
    const auto loop = t.face(f);
    for (std::size_t k = 0; k < loop.size(); ++k) {
      std::uint32_t a = loop[k];
      std::uint32_t b = loop[(k + 1) % loop.size()];
      if (a > b) std::swap(a, b);
      edges.emplace_back(a, b);
      s.shortest_edge = std::min(s.shortest_edge, (t.vertices[a] - t.vertices[b]).norm());
    }
    s.smallest_face = std::min(s.smallest_face, face_area(t, f));
  }
  std::sort(edges.begin(), edges.end());
  s.edges = static_cast<std::size_t>(std::unique(edges.begin(), edges.end()) - edges.begin());
  if (t.face_count() == 0) s.shortest_edge = s.smallest_face = 0.0;
  return s;
}

std::vector<std::string> check_tessellation(const Tessellation& t) {
  std::vector<std::string> problems;
  auto report = [&problems](std::string text) {
    if (problems.size() < 50) problems.push_back(std::move(text));
  };
  const std::size_t grains = t.grain_count();
  const std::size_t faces = t.face_count();
  if (t.face_offsets.size() != faces + 1 || t.face_back.size() != faces ||
      t.face_boundary.size() != faces) {
    report("face arrays have inconsistent sizes");
    return problems;
  }
  if (t.seeds.size() != grains || t.weights.size() != grains)
    report("seed arrays have inconsistent sizes");
  for (std::size_t f = 0; f < faces; ++f) {
    if (t.face(f).size() < 3) report("face " + std::to_string(f) + " has fewer than 3 vertices");
    for (auto v : t.face(f)) {
      if (v >= t.vertices.size()) report("face " + std::to_string(f) + " names a missing vertex");
    }
    if (t.face_front[f] < 0 || static_cast<std::size_t>(t.face_front[f]) >= grains) {
      report("face " + std::to_string(f) + " has no valid front grain");
    }
    if (t.face_back[f] >= static_cast<std::int32_t>(grains))
      report("face " + std::to_string(f) + " has a bad back grain");
    if ((t.face_back[f] >= 0) != (t.face_boundary[f] == Boundary::interior)) {
      report("face " + std::to_string(f) +
             ": shared faces must be interior and boundary faces tagged");
    }
  }
  if (!problems.empty()) return problems;
  // Each face is listed by its front grain and, when shared, by its back grain, and by no other.
  std::vector<int> listed(faces, 0);
  for (std::size_t g = 0; g < grains; ++g) {
    for (auto f : t.grain(g)) {
      if (f >= faces) {
        report("grain " + std::to_string(g) + " lists a missing face");
        continue;
      }
      if (t.face_front[f] != static_cast<std::int32_t>(g) &&
          t.face_back[f] != static_cast<std::int32_t>(g)) {
        report("grain " + std::to_string(g) + " lists face " + std::to_string(f) +
               " of other grains");
      }
      ++listed[f];
    }
  }
  for (std::size_t f = 0; f < faces; ++f) {
    const int expected = t.face_back[f] >= 0 ? 2 : 1;
    if (listed[f] != expected)
      report("face " + std::to_string(f) + " is listed by " + std::to_string(listed[f]) +
             " grains");
  }
  // Closed surfaces: every directed edge of a grain's (outward-oriented) faces has its reverse.
  const GrainGeometry geometry = measure_grains(t);
  for (std::size_t g = 0; g < grains; ++g) {
    std::map<std::pair<std::uint32_t, std::uint32_t>, int> directed;
    std::vector<std::uint32_t> vertices;
    std::size_t face_count = 0;
    for (auto f : t.grain(g)) {
      ++face_count;
      auto loop = t.face(f);
      std::vector<std::uint32_t> l(loop.begin(), loop.end());
      if (!t.outward(f, g)) std::reverse(l.begin(), l.end());
      for (std::size_t k = 0; k < l.size(); ++k) {
        ++directed[{l[k], l[(k + 1) % l.size()]}];
        vertices.push_back(l[k]);
      }
    }
    std::sort(vertices.begin(), vertices.end());
    vertices.erase(std::unique(vertices.begin(), vertices.end()), vertices.end());
    std::size_t edges = 0;
    bool closed = true;
    for (const auto& [edge, count] : directed) {
      const auto reverse = directed.find({edge.second, edge.first});
      if (count != 1 || reverse == directed.end() || reverse->second != 1) closed = false;
      if (edge.first < edge.second) ++edges;
    }
    if (!closed)
      report("grain " + std::to_string(g) + " is not a closed, consistently oriented surface");
    const long euler = static_cast<long>(vertices.size()) - static_cast<long>(edges) +
                       static_cast<long>(face_count);
    if (euler != 2)
      report("grain " + std::to_string(g) + " has V - E + F = " + std::to_string(euler));
    if (!(geometry.volume[g] > 0))
      report("grain " + std::to_string(g) + " has non-positive volume");
  }
  return problems;
}

}  // namespace gbm::geometry

// ---------------------------------------------------------------------------------------------
// Building tessellations
// ---------------------------------------------------------------------------------------------

namespace gbm::geometry {

namespace {

/// Orders vertex keys: a vertex is identified by the sorted set of sites whose planes meet there
/// (seed ids >= 0, domain planes < 0), which both grains of a face compute the same way.
struct KeyHash {
  std::size_t operator()(const std::vector<std::int64_t>& key) const {
    std::uint64_t h = 1469598103934665603ull;
    for (auto v : key) h = (h ^ static_cast<std::uint64_t>(v)) * 1099511628211ull;
    return static_cast<std::size_t>(h);
  }
};

/// Plane of a pair of sites or a domain plane, as n . x = d (n not normalised).
struct RawPlane {
  Eigen::Vector3d normal;
  double offset;
};

RawPlane site_plane(const SeedSet& seeds, const ConvexDomain& domain, std::int64_t a,
                    std::int64_t b) {
  if (b < 0) {
    const auto& p = domain.planes[static_cast<std::size_t>(-b - 1)];
    return {p.normal, p.offset};
  }
  const Eigen::Vector3d& xa = seeds.position[static_cast<std::size_t>(a)];
  const Eigen::Vector3d& xb = seeds.position[static_cast<std::size_t>(b)];
  const double wa =
      seeds.radius[static_cast<std::size_t>(a)] * seeds.radius[static_cast<std::size_t>(a)];
  const double wb =
      seeds.radius[static_cast<std::size_t>(b)] * seeds.radius[static_cast<std::size_t>(b)];
  const Eigen::Vector3d delta = xb - xa;
  return {delta, 0.5 * (delta.squaredNorm() + (wa - wb)) + delta.dot(xa)};
}

/// Coordinates of the vertex with this key: intersection of three of its planes, chosen from the
/// key alone. Returns false when the planes are nearly dependent.
bool key_position(const std::vector<std::int64_t>& key, const SeedSet& seeds,
                  const ConvexDomain& domain, Eigen::Vector3d& position) {
  std::vector<RawPlane> planes;
  std::int64_t first_seed = -1;
  for (auto s : key) {
    if (s >= 0 && first_seed < 0) first_seed = s;
  }
  for (auto s : key) {
    if (s < 0) planes.push_back(site_plane(seeds, domain, 0, s));
  }
  for (auto s : key) {
    if (s >= 0 && s != first_seed) planes.push_back(site_plane(seeds, domain, first_seed, s));
  }
  if (planes.size() < 3) return false;
  Eigen::Matrix3d a;
  Eigen::Vector3d b;
  for (int r = 0; r < 3; ++r) {
    const double norm = planes[r].normal.norm();
    a.row(r) = planes[r].normal.transpose() / norm;
    b[r] = planes[r].offset / norm;
  }
  const double det = a.determinant();
  if (std::abs(det) < 1e-6) return false;
  position = a.partialPivLu().solve(b);
  return true;
}

/// Stores each grain's face list (sorted ascending) as the tessellation's grain CSR.
void set_grain_faces(Tessellation& t, std::vector<std::vector<std::uint32_t>>& grain_faces) {
  t.grain_face_offsets.assign(1, 0);
  t.grain_faces.clear();
  for (auto& list : grain_faces) {
    std::sort(list.begin(), list.end());
    t.grain_faces.insert(t.grain_faces.end(), list.begin(), list.end());
    t.grain_face_offsets.push_back(static_cast<std::uint32_t>(t.grain_faces.size()));
  }
}

/// Turns clipped cells into a tessellation with shared vertices and faces.
Tessellation assemble(const std::vector<ConvexCell>& cells, const SeedSet& seeds,
                      const ConvexDomain& domain) {
  Tessellation t;
  const std::size_t n = cells.size();
  std::vector<std::int32_t> grain_of(n, -1);
  for (std::size_t i = 0; i < n; ++i) {
    if (!cells[i].empty()) {
      grain_of[i] = static_cast<std::int32_t>(t.seeds.size());
      t.seeds.push_back(seeds.position[i]);
      t.weights.push_back(seeds.radius[i]);
    }
  }
  std::unordered_map<std::vector<std::int64_t>, std::uint32_t, KeyHash> vertex_of;
  vertex_of.reserve(n * 24);
  std::unordered_map<std::uint64_t, std::uint32_t> shared_face;  // (low seed, high seed) -> face
  shared_face.reserve(n * 8);
  std::vector<std::vector<std::uint32_t>> grain_faces(t.seeds.size());
  t.face_offsets.push_back(0);

  std::vector<std::vector<std::int64_t>> incident;
  std::vector<std::uint32_t> global;
  std::vector<std::uint32_t> loop;
  for (std::size_t i = 0; i < n; ++i) {
    const ConvexCell& cell = cells[i];
    if (cell.empty()) continue;
    // Sites around each vertex of the cell.
    incident.assign(cell.vertices.size(), {static_cast<std::int64_t>(i)});
    for (std::size_t f = 0; f < cell.face_count(); ++f) {
      if (cell.face_label[f] == bounding_label) {
        throw GeometryError("a grain reaches outside the specimen domain (seed " +
                            std::to_string(i) + ")");
      }
      for (std::uint32_t k = cell.face_offsets[f]; k < cell.face_offsets[f + 1]; ++k) {
        incident[cell.face_vertices[k]].push_back(cell.face_label[f]);
      }
    }
    global.assign(cell.vertices.size(), 0xffffffffu);
    for (std::size_t v = 0; v < cell.vertices.size(); ++v) {
      auto& key = incident[v];
      if (key.size() < 2) continue;  // not on any face
      std::sort(key.begin(), key.end());
      key.erase(std::unique(key.begin(), key.end()), key.end());
      const auto [it, inserted] =
          vertex_of.try_emplace(key, static_cast<std::uint32_t>(t.vertices.size()));
      if (inserted) {
        Eigen::Vector3d p;
        if (key.size() != 4 || !key_position(key, seeds, domain, p)) p = cell.vertices[v];
        t.vertices.push_back(p);
      }
      global[v] = it->second;
    }
    const std::int32_t g = grain_of[i];
    for (std::size_t f = 0; f < cell.face_count(); ++f) {
      loop.clear();
      for (std::uint32_t k = cell.face_offsets[f]; k < cell.face_offsets[f + 1]; ++k) {
        const std::uint32_t id = global[cell.face_vertices[k]];
        if (loop.empty() || loop.back() != id) loop.push_back(id);
      }
      while (loop.size() > 1 && loop.front() == loop.back()) loop.pop_back();
      const std::int64_t label = cell.face_label[f];
      if (label >= 0 && static_cast<std::size_t>(label) < i) {
        // The face was made by the neighbour; it must list the same vertices.
        const std::uint64_t key = (static_cast<std::uint64_t>(label) << 32) | i;
        const auto it = shared_face.find(key);
        if (it == shared_face.end()) {
          if (loop.size() >= 3) {
            throw GeometryError(
                "grains of seeds " + std::to_string(label) + " and " + std::to_string(i) +
                " disagree on their shared face (a degenerate configuration; try another seed)");
          }
          continue;
        }
        auto stored = t.face(it->second);
        std::vector<std::uint32_t> a(stored.begin(), stored.end());
        std::vector<std::uint32_t> b = loop;
        std::sort(a.begin(), a.end());
        std::sort(b.begin(), b.end());
        if (a != b) {
          throw GeometryError(
              "grains of seeds " + std::to_string(label) + " and " + std::to_string(i) +
              " disagree on their shared face (a degenerate configuration; try another seed)");
        }
        grain_faces[g].push_back(it->second);
        continue;
      }
      if (loop.size() < 3) continue;
      const auto face = static_cast<std::uint32_t>(t.face_front.size());
      t.face_vertices.insert(t.face_vertices.end(), loop.begin(), loop.end());
      t.face_offsets.push_back(static_cast<std::uint32_t>(t.face_vertices.size()));
      t.face_front.push_back(g);
      if (label >= 0) {
        if (grain_of[label] < 0)
          throw GeometryError("a grain has a face with an empty neighbour cell");
        t.face_back.push_back(grain_of[label]);
        t.face_boundary.push_back(Boundary::interior);
        shared_face.emplace(
            (static_cast<std::uint64_t>(i) << 32) | static_cast<std::uint64_t>(label), face);
      } else {
        t.face_back.push_back(-1);
        t.face_boundary.push_back(domain.planes[static_cast<std::size_t>(-label - 1)].tag);
      }
      grain_faces[g].push_back(face);
    }
  }
  set_grain_faces(t, grain_faces);
  return t;
}

/// Explicit convex polyhedra: each is one grain, the convex hull of its vertices. Faces of two
/// polyhedra that coincide (same vertices) become one shared face.
Tessellation explicit_polyhedra(const DomainSpec& spec) {
  Tessellation t;
  t.domain = spec;
  std::vector<ConvexCell> cells;
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -lo;
  for (const auto& poly : spec.polyhedra) {
    for (const auto& v : poly.vertices) {
      lo = lo.cwiseMin(v);
      hi = hi.cwiseMax(v);
    }
  }
  const double length = (hi - lo).norm();
  const double tolerance = 1e-9 * length;
  for (std::size_t p = 0; p < spec.polyhedra.size(); ++p) {
    const auto& points = spec.polyhedra[p].vertices;
    ConvexCell cell = polyhedron_hull(points, tolerance);
    if (cell.empty()) {
      throw InputError(Diagnostic{
          "", 0, 0, "specimen.polyhedron[" + std::to_string(p) + "].vertices", "", "m",
          "at least 4 points not in one plane", "the convex hull of the vertices has no volume"});
    }
    cells.push_back(std::move(cell));
  }
  // Weld vertices of all polyhedra that coincide within the tolerance.
  std::map<std::array<std::int64_t, 3>, std::uint32_t> welded;
  auto weld = [&](const Eigen::Vector3d& x) {
    const std::array<std::int64_t, 3> key{std::llround(x.x() / tolerance / 8),
                                          std::llround(x.y() / tolerance / 8),
                                          std::llround(x.z() / tolerance / 8)};
    const auto [it, inserted] =
        welded.try_emplace(key, static_cast<std::uint32_t>(t.vertices.size()));
    if (inserted) t.vertices.push_back(x);
    return it->second;
  };
  std::map<std::vector<std::uint32_t>, std::uint32_t> face_by_vertices;
  std::vector<std::vector<std::uint32_t>> grain_faces(cells.size());
  t.face_offsets.push_back(0);
  for (std::size_t p = 0; p < cells.size(); ++p) {
    const auto& cell = cells[p];
    double volume, surface;
    Eigen::Vector3d centroid;
    cell.measure(volume, surface, centroid);
    t.seeds.push_back(centroid);
    t.weights.push_back(0.0);
    t.domain_volume += volume;
    for (std::size_t f = 0; f < cell.face_count(); ++f) {
      std::vector<std::uint32_t> loop;
      for (std::uint32_t k = cell.face_offsets[f]; k < cell.face_offsets[f + 1]; ++k) {
        const std::uint32_t id = weld(cell.vertices[cell.face_vertices[k]]);
        if (loop.empty() || loop.back() != id) loop.push_back(id);
      }
      while (loop.size() > 1 && loop.front() == loop.back()) loop.pop_back();
      if (loop.size() < 3) continue;
      std::vector<std::uint32_t> sorted = loop;
      std::sort(sorted.begin(), sorted.end());
      const auto it = face_by_vertices.find(sorted);
      if (it != face_by_vertices.end() && t.face_back[it->second] < 0 &&
          t.face_front[it->second] != static_cast<std::int32_t>(p)) {
        t.face_back[it->second] = static_cast<std::int32_t>(p);
        t.face_boundary[it->second] = Boundary::interior;
        grain_faces[p].push_back(it->second);
        continue;
      }
      const auto face = static_cast<std::uint32_t>(t.face_front.size());
      face_by_vertices.emplace(sorted, face);
      t.face_vertices.insert(t.face_vertices.end(), loop.begin(), loop.end());
      t.face_offsets.push_back(static_cast<std::uint32_t>(t.face_vertices.size()));
      t.face_front.push_back(static_cast<std::int32_t>(p));
      t.face_back.push_back(-1);
      t.face_boundary.push_back(Boundary::lateral);
      grain_faces[p].push_back(face);
    }
  }
  // Tag free faces: top and bottom are the faces facing +z / -z at the highest / lowest level.
  for (std::size_t f = 0; f < t.face_count(); ++f) {
    if (t.face_back[f] >= 0) continue;
    const Eigen::Vector3d normal = face_normal(t, f);
    bool at_top = true;
    bool at_bottom = true;
    for (auto v : t.face(f)) {
      at_top = at_top && std::abs(t.vertices[v].z() - hi.z()) <= tolerance;
      at_bottom = at_bottom && std::abs(t.vertices[v].z() - lo.z()) <= tolerance;
    }
    if (normal.z() > 1.0 - 1e-9 && at_top) t.face_boundary[f] = Boundary::top;
    if (normal.z() < -1.0 + 1e-9 && at_bottom) t.face_boundary[f] = Boundary::bottom;
  }
  set_grain_faces(t, grain_faces);
  return t;
}

double mean_equivalent_diameter(const Tessellation& t) {
  const double grains = static_cast<double>(std::max<std::size_t>(t.grain_count(), 1));
  return std::cbrt(6.0 * t.domain_volume / (std::numbers::pi * grains));
}

}  // namespace

Tessellation tessellate(const SpecimenSpec& spec, TessellationReport* report) {
  TessellationReport local;
  TessellationReport& r = report ? *report : local;
  auto progress = std::move(r.progress);
  r = TessellationReport{};
  r.progress = progress;
  auto stage = [&](const std::string& what) {
    if (r.progress) r.progress(what);
  };
  validate(spec);
  Tessellation t;
  std::vector<Plane> planes;
  SeedSet coarse;  // the grains' seeds when the cells are sub-grains
  const bool imported = spec.grains.imported_cells != nullptr;
  if (imported) {
    t = build_tessellation(*spec.grains.imported_cells);
  } else if (!spec.grains.tess_file.empty()) {
    throw InputError(Diagnostic{spec.grains.tess_file, 0, 0, "grains.tess_file", "", "", "",
                                "the .tess file has not been read: the scene loader "
                                "(io::load_scene) reads it into grains.imported_cells"});
  } else if (spec.domain.kind == DomainKind::polyhedra) {
    t = explicit_polyhedra(spec.domain);
  } else {
    const ConvexDomain domain = make_convex_domain(spec.domain);
    SeedSet seeds = generate_seeds(spec.grains, domain, &r);
    order_along_curve(seeds, domain);
    if (spec.grains.subgrains > 1) {
      // Two scales: the grains' seeds (above) define the grains as their Laguerre cells; the
      // cells of the model are a Voronoi tessellation of the grains' seeds and (subgrains - 1)
      // x count random ones, each cell given to the grain whose power distance to its seed is
      // least (below), so that every grain keeps at least the cell of its own seed.
      coarse = seeds;
      GrainSpec fine = spec.grains;
      fine.count = spec.grains.count * (spec.grains.subgrains - 1);
      fine.method = SeedMethod::poisson;
      fine.seed = spec.grains.seed ^ 0x5ab6a1d5u;  // another stream than the grains'
      SeedSet extra = generate_seeds(fine, domain, nullptr);
      seeds.position.insert(seeds.position.end(), extra.position.begin(), extra.position.end());
      seeds.radius.assign(seeds.position.size(), 0.0);
      order_along_curve(seeds, domain);
    }
    stage("cells");
    t = assemble(laguerre_cells(seeds, domain), seeds, domain);
    r.hidden_seeds = seeds.position.size() - t.grain_count();  // seeds with no cell in the domain
    t.domain = spec.domain;
    t.domain_planes = domain.planes;
    t.domain_volume = domain.volume;
    planes = domain.planes;
  }
  // With sub-grains, the cells' seeds: the grains' and the extra ones.
  r.seeds = spec.domain.kind == DomainKind::polyhedra && !imported
                ? spec.domain.polyhedra.size()
                : static_cast<std::size_t>(spec.grains.count) *
                      static_cast<std::size_t>(spec.grains.subgrains);
  if (imported) r.seeds = t.grain_count();
  r.before_regularisation = edge_face_stats(t);
  r.regularisation_length = spec.grains.regularisation * mean_equivalent_diameter(t);
  if (r.regularisation_length > 0) {
    stage("regularisation");
    const RegularisationResult reg = regularise(t, r.regularisation_length, planes);
    r.collapsed_edges = reg.collapsed;
    r.rejected_collapses = reg.rejected;
  }
  r.after_regularisation = edge_face_stats(t);
  const auto problems = check_tessellation(t);
  if (!problems.empty()) {
    std::string text = "the tessellation is inconsistent:";
    for (const auto& p : problems) text += "\n  " + p;
    throw GeometryError(text);
  }
  const GrainGeometry cells = measure_grains(t);
  if (!coarse.position.empty()) t.parent = parent_grains(t.seeds, coarse);
  r.morphology = morphology_stats(cells, spec.grains.morphology);
  return t;
}

std::vector<std::uint32_t> parent_grains(const std::vector<Eigen::Vector3d>& points,
                                         const SeedSet& grains) {
  // A grid of the grains' seeds, cell edge about two mean spacings; a point's grain is searched
  // in growing shells of grid cells until no farther cell can hold a nearer power distance.
  const std::size_t n = grains.position.size();
  Eigen::Vector3d lo = grains.position.front(), hi = lo;
  double max_w2 = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    lo = lo.cwiseMin(grains.position[i]);
    hi = hi.cwiseMax(grains.position[i]);
    max_w2 = std::max(max_w2, grains.radius[i] * grains.radius[i]);
  }
  const Eigen::Vector3d extent = (hi - lo).cwiseMax(1e-12);
  const double edge = 2.0 * std::cbrt(extent.prod() / static_cast<double>(n));
  const Eigen::Array3i cells =
      ((extent / edge).array().floor().cast<int>() + 1).cwiseMax(1).cwiseMin(256);
  auto cell_of = [&](const Eigen::Vector3d& x) {
    Eigen::Array3i c = ((x - lo) / edge).array().floor().cast<int>();
    return c.cwiseMax(0).cwiseMin(cells - 1);
  };
  std::vector<std::vector<std::uint32_t>> grid(static_cast<std::size_t>(cells.prod()));
  auto slot = [&](const Eigen::Array3i& c) {
    return static_cast<std::size_t>((c.z() * cells.y() + c.y()) * cells.x() + c.x());
  };
  for (std::size_t i = 0; i < n; ++i)
    grid[slot(cell_of(grains.position[i]))].push_back(static_cast<std::uint32_t>(i));
  std::vector<std::uint32_t> parent(points.size());
  for (std::size_t k = 0; k < points.size(); ++k) {
    const Eigen::Vector3d& x = points[k];
    const Eigen::Array3i c = cell_of(x);
    double best = std::numeric_limits<double>::infinity();
    std::uint32_t which = 0;
    for (int ring = 0;; ++ring) {
      // Every seed outside the rings searched lies at least (ring - 1) edges away (less the
      // point's offset in its cell): stop once that bound, less the largest weight, passes best.
      const double reach = std::max(0.0, (ring - 1) * edge);
      if (ring > 0 && reach * reach - max_w2 > best) break;
      bool any_cell = false;
      for (int dz = -ring; dz <= ring; ++dz) {
        for (int dy = -ring; dy <= ring; ++dy) {
          for (int dx = -ring; dx <= ring; ++dx) {
            if (std::max({std::abs(dx), std::abs(dy), std::abs(dz)}) != ring) continue;
            const Eigen::Array3i q = c + Eigen::Array3i(dx, dy, dz);
            if ((q < 0).any() || (q >= cells).any()) continue;
            any_cell = true;
            for (const std::uint32_t i : grid[slot(q)]) {
              const double w = grains.radius[i];
              const double power = (x - grains.position[i]).squaredNorm() - w * w;
              if (power < best || (power == best && i < which)) {
                best = power;
                which = i;
              }
            }
          }
        }
      }
      if (!any_cell && ring > cells.maxCoeff()) break;
    }
    parent[k] = which;
  }
  // Number the grains that received a cell 0 .. grains - 1, in order of their seeds.
  std::vector<std::uint32_t> number(n, std::numeric_limits<std::uint32_t>::max());
  for (const std::uint32_t p : parent) number[p] = 0;
  std::uint32_t next = 0;
  for (auto& v : number)
    if (v == 0) v = next++;
  for (auto& p : parent) p = number[p];
  return parent;
}

BoundingBox bounding_box(const std::vector<Eigen::Vector3d>& points) {
  BoundingBox b{Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()),
                Eigen::Vector3d::Constant(-std::numeric_limits<double>::infinity())};
  for (const auto& p : points) {
    b.lo = b.lo.cwiseMin(p);
    b.hi = b.hi.cwiseMax(p);
  }
  if (points.empty()) b.lo = b.hi = Eigen::Vector3d::Zero();
  return b;
}

}  // namespace gbm::geometry
