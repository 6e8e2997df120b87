/// @file gauges.cpp
/// Placing and reading the virtual extensometers and the stress region.

#include "engine/monitor/gauges.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace gbm::monitor {

namespace {

constexpr std::uint8_t bit(geometry::Boundary b) {
  return static_cast<std::uint8_t>(1u << static_cast<unsigned>(b));
}
/// The tags of a specimen's sides: the cylinder's curved surface, the free faces of polyhedra and
/// the four sides of a box.
constexpr std::uint8_t side_bits = bit(geometry::Boundary::lateral) |
                                   bit(geometry::Boundary::x_min) | bit(geometry::Boundary::x_max) |
                                   bit(geometry::Boundary::y_min) | bit(geometry::Boundary::y_max);

Eigen::Vector3d initial(const model::Model& m, std::uint32_t i) {
  return {m.points.x0[i], m.points.y0[i], m.points.z0[i]};
}

/// The grid point nearest `target` among `candidates` (initial positions).
std::uint32_t nearest(const model::Model& m, const std::vector<std::uint32_t>& candidates,
                      const Eigen::Vector3d& target) {
  std::uint32_t best = candidates.front();
  double best_d2 = std::numeric_limits<double>::infinity();
  for (const std::uint32_t i : candidates) {
    const double d2 = (initial(m, i) - target).squaredNorm();
    if (d2 < best_d2) {
      best_d2 = d2;
      best = i;
    }
  }
  return best;
}

struct Triangle {
  Eigen::Vector3d a, b, c;
};

/// The faces of zones whose three grid points all carry a bit of `mask`: on a tessellated
/// specimen, the triangles of its surface (and a few that join surface points from inside, which
/// the farthest hit below passes over).
std::vector<Triangle> tagged_faces(const model::Model& m, std::uint8_t mask) {
  std::vector<Triangle> out;
  const auto& z = m.zones;
  const auto tagged = [&](std::uint32_t i) { return (m.points.boundary[i] & mask) != 0; };
  for (std::size_t k = 0; k < z.size(); ++k) {
    const std::uint32_t n[4] = {z.n0[k], z.n1[k], z.n2[k], z.n3[k]};
    for (int skip = 0; skip < 4; ++skip) {
      std::uint32_t f[3];
      int j = 0;
      for (int q = 0; q < 4; ++q) {
        if (q != skip) f[j++] = n[q];
      }
      if (tagged(f[0]) && tagged(f[1]) && tagged(f[2])) {
        out.push_back({initial(m, f[0]), initial(m, f[1]), initial(m, f[2])});
      }
    }
  }
  return out;
}

/// The distance t > 0 along origin + t u to the farthest of `faces` that the ray crosses
/// (Moller-Trumbore), or a negative number when it crosses none.
double farthest_hit(const std::vector<Triangle>& faces, const Eigen::Vector3d& origin,
                    const Eigen::Vector3d& u) {
  double best = -1.0;
  for (const Triangle& f : faces) {
    const Eigen::Vector3d e1 = f.b - f.a, e2 = f.c - f.a;
    const Eigen::Vector3d pv = u.cross(e2);
    const double det = e1.dot(pv);
    if (std::abs(det) <= 1e-14 * e1.norm() * e2.norm()) continue;  // parallel to the ray
    const Eigen::Vector3d tv = origin - f.a;
    const double bu = tv.dot(pv) / det;
    if (bu < -1e-9 || bu > 1 + 1e-9) continue;
    const Eigen::Vector3d qv = tv.cross(e1);
    const double bv = u.dot(qv) / det;
    if (bv < -1e-9 || bu + bv > 1 + 1e-9) continue;
    const double t = e2.dot(qv) / det;
    if (t > 0 && t > best) best = t;
  }
  return best;
}

/// The area of `faces` projected on the xy plane (m2).
double projected_area(const std::vector<Triangle>& faces) {
  double area = 0.0;
  for (const Triangle& f : faces) area += 0.5 * std::abs((f.b - f.a).cross(f.c - f.a).z());
  return area;
}

}  // namespace

Gauges place_gauges(const model::Model& m, const GaugeSpec& spec) {
  const auto& p = m.points;
  if (p.size() == 0) throw std::invalid_argument("place_gauges: the model has no grid points");
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -lo;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Eigen::Vector3d q(p.x0[i], p.y0[i], p.z0[i]);
    lo = lo.cwiseMin(q);
    hi = hi.cwiseMax(q);
  }
  Gauges g;
  const Eigen::Vector3d centre = 0.5 * (lo + hi);
  g.radius = 0.25 * ((hi.x() - lo.x()) + (hi.y() - lo.y()));
  g.height = hi.z() - lo.z();
  g.z_min = lo.z();

  // The loaded area: the end faces as the tessellation made them, projected on the platens.
  const double top = projected_area(tagged_faces(m, bit(geometry::Boundary::top)));
  const double bottom = projected_area(tagged_faces(m, bit(geometry::Boundary::bottom)));
  g.cross_section =
      top > 0 && bottom > 0 ? 0.5 * (top + bottom) : std::numbers::pi * g.radius * g.radius;

  // Gauge points: on the sides when they are tagged, else any point.
  std::vector<std::uint32_t> surface;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.boundary[i] & side_bits) surface.push_back(static_cast<std::uint32_t>(i));
  }
  const bool sides = !surface.empty();
  if (!sides) {
    for (std::size_t i = 0; i < p.size(); ++i) surface.push_back(static_cast<std::uint32_t>(i));
  }
  const std::vector<Triangle> side_faces =
      sides ? tagged_faces(m, side_bits) : std::vector<Triangle>{};
  // Where a horizontal ray from the axis at height z leaves the specimen in direction `angle`:
  // the farthest side face it crosses, or the bounding radius when none is tagged.
  const auto on_surface = [&](double angle, double z) {
    const Eigen::Vector3d u(std::cos(angle), std::sin(angle), 0.0);
    const Eigen::Vector3d origin(centre.x(), centre.y(), z);
    const double t = farthest_hit(side_faces, origin, u);
    return Eigen::Vector3d(origin + (t > 0 ? t : g.radius) * u);
  };

  const double offset = std::min(spec.end_offset, max_end_offset_fraction * g.height);
  for (int k = 0; k < spec.axial_pairs; ++k) {
    const double angle = 2.0 * std::numbers::pi * k / spec.axial_pairs;
    const Eigen::Vector3d low = on_surface(angle, lo.z() + offset);
    const Eigen::Vector3d high = on_surface(angle, hi.z() - offset);
    GaugePair pair{nearest(m, surface, low), nearest(m, surface, high), 0.0};
    pair.length0 = p.z0[pair.b] - p.z0[pair.a];
    if (pair.a == pair.b || !(pair.length0 > 0)) {
      throw std::invalid_argument("place_gauges: an axial pair has no length (too few points)");
    }
    g.axial.push_back(pair);
  }
  for (int k = 0; k < spec.lateral_pairs; ++k) {
    const double angle = std::numbers::pi * k / spec.lateral_pairs;
    GaugePair pair{nearest(m, surface, on_surface(angle, centre.z())),
                   nearest(m, surface, on_surface(angle + std::numbers::pi, centre.z())), 0.0};
    pair.length0 = std::hypot(p.x0[pair.b] - p.x0[pair.a], p.y0[pair.b] - p.y0[pair.a]);
    if (pair.a == pair.b || !(pair.length0 > 0)) {
      throw std::invalid_argument("place_gauges: a lateral pair has no length (too few points)");
    }
    g.lateral.push_back(pair);
  }

  // Central region: grains by their zone-volume centroid.
  const auto& z = m.zones;
  const std::size_t grains = m.grains.zone_offsets.empty() ? 0 : m.grains.zone_offsets.size() - 1;
  for (std::size_t grain = 0; grain < grains; ++grain) {
    Eigen::Vector3d moment = Eigen::Vector3d::Zero();
    double volume = 0.0;
    for (std::uint32_t k = m.grains.zone_offsets[grain]; k < m.grains.zone_offsets[grain + 1];
         ++k) {
      const std::uint32_t n[4] = {z.n0[k], z.n1[k], z.n2[k], z.n3[k]};
      Eigen::Vector3d c = Eigen::Vector3d::Zero();
      for (const std::uint32_t q : n) c += Eigen::Vector3d(p.x0[q], p.y0[q], p.z0[q]);
      moment += z.volume0[k] * 0.25 * c;
      volume += z.volume0[k];
    }
    if (!(volume > 0)) continue;
    const Eigen::Vector3d c = moment / volume - centre;
    if (std::hypot(c.x(), c.y()) <= spec.region_radius_fraction * g.radius &&
        std::abs(c.z()) <= spec.region_height_fraction * 0.5 * g.height) {
      for (std::uint32_t k = m.grains.zone_offsets[grain]; k < m.grains.zone_offsets[grain + 1];
           ++k) {
        g.region_zones.push_back(k);
        g.region_volume += z.volume0[k];
      }
    }
  }
  if (g.region_zones.empty()) {
    throw std::invalid_argument("place_gauges: no grain centroid lies in the central region");
  }
  return g;
}

double lateral_strain(const model::Model& m, const Gauges& g) {
  const auto& p = m.points;
  double sum = 0.0;
  for (const auto& pair : g.lateral) {
    const double d = std::hypot(p.x[pair.b] - p.x[pair.a], p.y[pair.b] - p.y[pair.a]);
    sum += -(d - pair.length0) / pair.length0;
  }
  return sum / static_cast<double>(std::max<std::size_t>(g.lateral.size(), 1));
}

GaugeReading read_gauges(const model::Model& m, const Gauges& g) {
  const auto& p = m.points;
  GaugeReading r;
  for (const auto& pair : g.axial) {
    const double dz = p.z[pair.b] - p.z[pair.a];
    r.axial_strain += -(dz - pair.length0) / pair.length0;
  }
  r.axial_strain /= static_cast<double>(std::max<std::size_t>(g.axial.size(), 1));
  r.lateral_strain = lateral_strain(m, g);
  r.volumetric_strain = r.axial_strain + 2.0 * r.lateral_strain;
  double sum = 0.0, sides = 0.0;
  for (const std::uint32_t k : g.region_zones) {
    sum += m.zones.volume0[k] * m.zones.szz[k];
    sides += m.zones.volume0[k] * (m.zones.sxx[k] + m.zones.syy[k]);
  }
  r.axial_stress = g.region_volume > 0 ? -sum / g.region_volume : 0.0;
  r.lateral_stress = g.region_volume > 0 ? -0.5 * sides / g.region_volume : 0.0;
  return r;
}

}  // namespace gbm::monitor
