/// @file localisation.cpp
/// The densest band of a point set and the localisation index of cracks.

#include "engine/monitor/localisation.hpp"

#include "engine/monitor/cracks.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include <Eigen/Geometry>

namespace gbm::monitor {

namespace {

constexpr int hemisphere_normals = 1500;
constexpr int bins_per_band = 8;
constexpr double refine_half_range_deg = 4.0;
constexpr double refine_step_deg = 0.5;

/// Best run of bins_per_band bins along `n`: the count and the band's centre.
struct Run {
  std::size_t inside = 0;
  double offset = 0;
};

Run best_run(std::span<const Point> points, const Eigen::Vector3d& n, double width,
             std::vector<std::size_t>& counts) {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -lo;
  for (const Point& p : points) {
    const double s = (p[0] * n.x() + p[1] * n.y()) + p[2] * n.z();
    lo = std::min(lo, s);
    hi = std::max(hi, s);
  }
  const double h = width / bins_per_band;
  const auto bins = static_cast<std::size_t>(std::floor((hi - lo) / h)) + 1;
  counts.assign(bins + bins_per_band, 0);
  for (const Point& p : points) {
    const double s = (p[0] * n.x() + p[1] * n.y()) + p[2] * n.z();
    const auto k = std::min(bins - 1, static_cast<std::size_t>((s - lo) / h));
    ++counts[k];
  }
  Run best;
  std::size_t window = 0;
  for (int k = 0; k < bins_per_band; ++k) window += counts[k];
  best.inside = window;
  best.offset = lo + 0.5 * width;
  for (std::size_t k = 1; k < bins; ++k) {
    window += counts[k + bins_per_band - 1];
    window -= counts[k - 1];
    if (window > best.inside) {
      best.inside = window;
      best.offset = lo + (static_cast<double>(k) + 0.5 * bins_per_band) * h;
    }
  }
  return best;
}

Eigen::Vector3d upper(const Eigen::Vector3d& n) {
  return n.z() < 0.0 ? Eigen::Vector3d(-n) : n;
}

}  // namespace

Band densest_band(std::span<const Point> points, double width) {
  Band band;
  band.width = width;
  if (points.empty() || !(width > 0.0)) return band;
  std::vector<std::size_t> counts;
  Eigen::Vector3d best_n = Eigen::Vector3d::UnitZ();
  Run best;
  bool first = true;
  auto consider = [&](const Eigen::Vector3d& n) {
    const Run r = best_run(points, n, width, counts);
    if (first || r.inside > best.inside) {
      best = r;
      best_n = n;
      first = false;
    }
  };
  // A Fibonacci lattice over the upper hemisphere.
  const double golden = std::numbers::pi * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < hemisphere_normals; ++i) {
    const double z = (i + 0.5) / hemisphere_normals;
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    const double phi = golden * i;
    consider(Eigen::Vector3d(r * std::cos(phi), r * std::sin(phi), z));
  }
  // A finer grid about the best normal.
  const Eigen::Vector3d centre = best_n;
  const Eigen::Vector3d t1 = centre.unitOrthogonal();
  const Eigen::Vector3d t2 = centre.cross(t1);
  const int steps = static_cast<int>(std::lround(refine_half_range_deg / refine_step_deg));
  for (int a = -steps; a <= steps; ++a) {
    for (int b = -steps; b <= steps; ++b) {
      if (a == 0 && b == 0) continue;
      const double ta = std::tan(a * refine_step_deg * std::numbers::pi / 180.0);
      const double tb = std::tan(b * refine_step_deg * std::numbers::pi / 180.0);
      const Eigen::Vector3d n = (centre + ta * t1 + tb * t2).normalized();
      // Bands of n and -n are the same set: keep the upper one, its offset's sign with it.
      consider(upper(n));
    }
  }
  band.normal = {best_n.x(), best_n.y(), best_n.z()};
  band.offset = best.offset;
  band.inside = best.inside;
  band.share = static_cast<double>(best.inside) / static_cast<double>(points.size());
  return band;
}

double band_share(std::span<const Point> points, const std::array<double, 3>& normal, double offset,
                  double width) {
  if (points.empty()) return 0.0;
  std::size_t inside = 0;
  for (const Point& p : points) {
    const double s = (p[0] * normal[0] + p[1] * normal[1]) + p[2] * normal[2];
    if (std::abs(s - offset) <= 0.5 * width) ++inside;
  }
  return static_cast<double>(inside) / static_cast<double>(points.size());
}

Localisation localisation(std::span<const Point> cracks, std::span<const Point> sites,
                          double width) {
  Localisation l;
  l.cracks = cracks.size();
  l.band = densest_band(cracks, width);
  const double nz = std::clamp(std::abs(l.band.normal[2]), 0.0, 1.0);
  l.angle_to_axis = std::asin(nz) * 180.0 / std::numbers::pi;
  if (cracks.size() < 20 || sites.empty() || !(width > 0.0)) return l;
  l.even_share = band_share(sites, l.band.normal, l.band.offset, width);
  if (!(l.even_share > 0.0)) return l;
  l.index = l.band.share / l.even_share;
  // The cracks turned about the vertical line through the sites' centroid.
  double cx = 0.0, cy = 0.0;
  for (const Point& p : sites) {
    cx += p[0];
    cy += p[1];
  }
  cx /= static_cast<double>(sites.size());
  cy /= static_cast<double>(sites.size());
  constexpr int turns = 36;
  std::vector<Point> turned(cracks.size());
  double sum = 0.0;
  for (int k = 0; k < turns; ++k) {
    const double a = 2.0 * std::numbers::pi * k / turns;
    const double c = std::cos(a), s = std::sin(a);
    for (std::size_t i = 0; i < cracks.size(); ++i) {
      const double x = cracks[i][0] - cx, y = cracks[i][1] - cy;
      turned[i] = {cx + c * x - s * y, cy + s * x + c * y, cracks[i][2]};
    }
    sum += band_share(turned, l.band.normal, l.band.offset, width);
  }
  l.rotated_share = sum / turns;
  l.planarity = l.rotated_share > 0.0 ? l.band.share / l.rotated_share : 0.0;
  l.valid = true;
  return l;
}

std::vector<Point> crack_sites(const model::Model& m) {
  std::vector<Point> sites(m.contacts.size());
  for (std::size_t i = 0; i < sites.size(); ++i) sites[i] = contact_midpoint(m, i);
  return sites;
}

double equivalent_grain_diameter(const model::Model& m) {
  const std::size_t grains = m.grains.size();
  if (grains == 0) return 0.0;
  double volume = 0.0;
  for (const double v : m.zones.volume0) volume += v;
  return std::cbrt(6.0 * volume / (std::numbers::pi * static_cast<double>(grains)));
}

}  // namespace gbm::monitor
