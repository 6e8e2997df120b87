/// @file cracks.cpp
/// The crack catalogue and damage.

#include "engine/monitor/cracks.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

namespace gbm::monitor {

std::size_t CrackCatalogue::update(const model::Model& m, double axial_strain) {
  const auto& c = m.contacts;
  if (seen_.size() < c.size()) seen_.resize(c.size(), 0);
  std::vector<Crack> fresh;
  for (std::size_t i = 0; i < c.size(); ++i) {
    if (seen_[i] || c.failure_cycle[i] < 0) continue;
    if (c.state[i] != model::ContactState::broken_tension &&
        c.state[i] != model::ContactState::broken_shear) {
      continue;
    }
    seen_[i] = 1;
    Crack k;
    k.sub_contact = static_cast<std::uint32_t>(i);
    k.cycle = c.failure_cycle[i];
    k.time = c.failure_time[i];
    k.real_time = c.failure_real_time[i];
    k.mode = c.state[i];
    k.position = contact_midpoint(m, i);
    k.normal = m.contact_normal(i);
    k.area = c.area[i];
    k.axial_strain = axial_strain;
    fresh.push_back(k);
  }
  std::stable_sort(fresh.begin(), fresh.end(),
                   [](const Crack& a, const Crack& b) { return a.cycle < b.cycle; });
  for (const Crack& k : fresh) {
    (k.mode == model::ContactState::broken_tension ? tensile_ : shear_) += 1;
    cracks_.push_back(k);
  }
  return fresh.size();
}

std::array<double, 3> contact_midpoint(const model::Model& m, std::size_t i) {
  const auto& c = m.contacts;
  const auto& p = m.points;
  Eigen::Vector3d b = c.w0[i] * Eigen::Vector3d(p.x[c.b0[i]], p.y[c.b0[i]], p.z[c.b0[i]]);
  if (c.b1[i] != model::invalid_id)
    b += c.w1[i] * Eigen::Vector3d(p.x[c.b1[i]], p.y[c.b1[i]], p.z[c.b1[i]]);
  if (c.b2[i] != model::invalid_id)
    b += c.w2[i] * Eigen::Vector3d(p.x[c.b2[i]], p.y[c.b2[i]], p.z[c.b2[i]]);
  const Eigen::Vector3d mid = 0.5 * (b + Eigen::Vector3d(p.x[c.a[i]], p.y[c.a[i]], p.z[c.a[i]]));
  return {mid.x(), mid.y(), mid.z()};
}

std::vector<double> damage(std::span<const double> counts) {
  std::vector<double> d(counts.size(), 0.0);
  if (counts.empty() || !(counts.back() > 0)) return d;
  for (std::size_t i = 0; i < counts.size(); ++i) d[i] = counts[i] / counts.back();
  return d;
}

std::array<double, 9> crack_triangle(const Crack& c) {
  const Eigen::Vector3d n = Eigen::Vector3d(c.normal[0], c.normal[1], c.normal[2]).normalized();
  // Two unit vectors in the plane.
  const Eigen::Vector3d helper =
      std::abs(n.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  const Eigen::Vector3d t1 = n.cross(helper).normalized();
  const Eigen::Vector3d t2 = n.cross(t1);
  // Equilateral triangle of area A: side s = sqrt(4 A / sqrt 3), circumradius s / sqrt 3.
  const double side = std::sqrt(4.0 * c.area / std::sqrt(3.0));
  const double r = side / std::sqrt(3.0);
  const Eigen::Vector3d centre(c.position[0], c.position[1], c.position[2]);
  std::array<double, 9> v{};
  for (int k = 0; k < 3; ++k) {
    const double angle = 2.0 * 3.14159265358979323846 * k / 3.0;
    const Eigen::Vector3d q = centre + r * (std::cos(angle) * t1 + std::sin(angle) * t2);
    v[3 * k] = q.x();
    v[3 * k + 1] = q.y();
    v[3 * k + 2] = q.z();
  }
  return v;
}

}  // namespace gbm::monitor
