/// @file gauges.cpp
/// Placing and reading the virtual extensometers and the stress region.

#include "engine/monitor/gauges.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

#include <Eigen/Core>

namespace gbm::monitor {

namespace {

/// The grid point nearest `target` among `candidates` (initial positions).
std::uint32_t nearest(const model::Model& m, const std::vector<std::uint32_t>& candidates,
                      const Eigen::Vector3d& target) {
  std::uint32_t best = candidates.front();
  double best_d2 = std::numeric_limits<double>::infinity();
  for (const std::uint32_t i : candidates) {
    const double d2 =
        (Eigen::Vector3d(m.points.x0[i], m.points.y0[i], m.points.z0[i]) - target).squaredNorm();
    if (d2 < best_d2) {
      best_d2 = d2;
      best = i;
    }
  }
  return best;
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
  g.cross_section = std::numbers::pi * g.radius * g.radius;

  // Candidates: the lateral surface when tagged, else every point.
  std::vector<std::uint32_t> surface;
  const std::uint8_t lateral_bit = 1u << static_cast<unsigned>(geometry::Boundary::lateral);
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.boundary[i] & lateral_bit) surface.push_back(static_cast<std::uint32_t>(i));
  }
  if (surface.empty()) {
    for (std::size_t i = 0; i < p.size(); ++i) surface.push_back(static_cast<std::uint32_t>(i));
  }

  const double offset = std::min(spec.end_offset, 0.25 * g.height);
  for (int k = 0; k < spec.axial_pairs; ++k) {
    const double angle = 2.0 * std::numbers::pi * k / spec.axial_pairs;
    const Eigen::Vector3d radial(g.radius * std::cos(angle), g.radius * std::sin(angle), 0.0);
    const Eigen::Vector3d low =
        centre + radial + Eigen::Vector3d(0, 0, lo.z() + offset - centre.z());
    const Eigen::Vector3d high =
        centre + radial + Eigen::Vector3d(0, 0, hi.z() - offset - centre.z());
    GaugePair pair{nearest(m, surface, low), nearest(m, surface, high), 0.0};
    pair.length0 = p.z0[pair.b] - p.z0[pair.a];
    if (pair.a == pair.b || !(pair.length0 > 0)) {
      throw std::invalid_argument("place_gauges: an axial pair has no length (too few points)");
    }
    g.axial.push_back(pair);
  }
  for (int k = 0; k < spec.lateral_pairs; ++k) {
    const double angle = std::numbers::pi * k / spec.lateral_pairs;
    const Eigen::Vector3d radial(g.radius * std::cos(angle), g.radius * std::sin(angle), 0.0);
    GaugePair pair{nearest(m, surface, centre + radial), nearest(m, surface, centre - radial), 0.0};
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

GaugeReading read_gauges(const model::Model& m, const Gauges& g) {
  const auto& p = m.points;
  GaugeReading r;
  for (const auto& pair : g.axial) {
    const double dz = p.z[pair.b] - p.z[pair.a];
    r.axial_strain += -(dz - pair.length0) / pair.length0;
  }
  r.axial_strain /= static_cast<double>(std::max<std::size_t>(g.axial.size(), 1));
  for (const auto& pair : g.lateral) {
    const double d = std::hypot(p.x[pair.b] - p.x[pair.a], p.y[pair.b] - p.y[pair.a]);
    r.lateral_strain += -(d - pair.length0) / pair.length0;
  }
  r.lateral_strain /= static_cast<double>(std::max<std::size_t>(g.lateral.size(), 1));
  r.volumetric_strain = r.axial_strain + 2.0 * r.lateral_strain;
  double sum = 0.0;
  for (const std::uint32_t k : g.region_zones) sum += m.zones.volume0[k] * m.zones.szz[k];
  r.axial_stress = g.region_volume > 0 ? -sum / g.region_volume : 0.0;
  return r;
}

}  // namespace gbm::monitor
