/// @file cracks.cpp
/// The crack catalogue and damage.

#include "engine/monitor/cracks.hpp"
#include "engine/core/state.hpp"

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

void CrackCatalogue::save_state(StateBag& b, const std::string& prefix) const {
  std::vector<std::uint32_t> id;
  std::vector<std::int64_t> cycle;
  std::vector<std::uint8_t> mode;
  std::vector<double> d;  // time, real_time, position, normal, area, axial_strain
  for (const Crack& c : cracks_) {
    id.push_back(c.sub_contact);
    cycle.push_back(c.cycle);
    mode.push_back(static_cast<std::uint8_t>(c.mode));
    d.insert(d.end(), {c.time, c.real_time, c.position[0], c.position[1], c.position[2],
                       c.normal[0], c.normal[1], c.normal[2], c.area, c.axial_strain});
  }
  b.put(prefix + ".sub_contact", id);
  b.put(prefix + ".cycle", cycle);
  b.put(prefix + ".mode", mode);
  b.put(prefix + ".values", d);
  b.put(prefix + ".seen", seen_);
  b.put(prefix + ".counts", std::vector<std::int64_t>{static_cast<std::int64_t>(tensile_),
                                                      static_cast<std::int64_t>(shear_)});
}

void CrackCatalogue::load_state(const StateBag& b, const std::string& prefix) {
  std::vector<std::uint32_t> id;
  std::vector<std::int64_t> cycle, counts;
  std::vector<std::uint8_t> mode;
  std::vector<double> d;
  b.get(prefix + ".sub_contact", id);
  b.get(prefix + ".cycle", cycle, id.size());
  b.get(prefix + ".mode", mode, id.size());
  b.get(prefix + ".values", d, 10 * id.size());
  b.get(prefix + ".seen", seen_);
  b.get(prefix + ".counts", counts, 2);
  cracks_.clear();
  for (std::size_t i = 0; i < id.size(); ++i) {
    Crack c;
    c.sub_contact = id[i];
    c.cycle = cycle[i];
    c.mode = static_cast<model::ContactState>(mode[i]);
    const double* v = &d[10 * i];
    c.time = v[0];
    c.real_time = v[1];
    c.position = {v[2], v[3], v[4]};
    c.normal = {v[5], v[6], v[7]};
    c.area = v[8];
    c.axial_strain = v[9];
    cracks_.push_back(c);
  }
  tensile_ = static_cast<std::size_t>(counts[0]);
  shear_ = static_cast<std::size_t>(counts[1]);
}

}  // namespace gbm::monitor
