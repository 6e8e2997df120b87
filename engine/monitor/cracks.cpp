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

std::vector<InterfaceCracks> cracks_by_interface(const model::Model& m) {
  const std::size_t n = m.material.minerals.list.size();
  std::vector<InterfaceCracks> out(m.has_minerals() ? n * (n + 1) / 2 : 1);
  const auto& c = m.contacts;
  for (std::size_t i = 0; i < c.size(); ++i) {
    if (c.face[i] == model::invalid_id) continue;  // made by contact search, never bonded
    InterfaceCracks& k = out[m.contact_interface(i)];
    ++k.sub_contacts;
    if (c.state[i] == model::ContactState::broken_tension) ++k.tensile;
    if (c.state[i] == model::ContactState::broken_shear) ++k.shear;
  }
  return out;
}

namespace {

/// crack_kinds over `mode`: each sub-contact's ContactState, as the model holds them or as a
/// catalogue's cracks give them.
CrackKinds kinds_of(const model::Model& m, const std::vector<model::ContactState>& mode) {
  CrackKinds k;
  const auto& c = m.contacts;
  k.kind.assign(c.size(), 255);
  const std::size_t blocks = m.grains.size();
  // Union-find over the blocks, joined through intact intragranular sub-contacts.
  std::vector<std::uint32_t> root(blocks);
  for (std::size_t b = 0; b < blocks; ++b) root[b] = static_cast<std::uint32_t>(b);
  auto find = [&](std::uint32_t x) {
    while (root[x] != x) x = root[x] = root[root[x]];
    return x;
  };
  auto block = [&](std::size_t i, bool a) { return m.points.grain[a ? c.a[i] : c.b0[i]]; };
  for (std::size_t i = 0; i < c.size(); ++i) {
    if (c.face[i] == model::invalid_id || !m.intragranular(i)) continue;
    ++k.intragranular_sub_contacts;
    if (mode[i] != model::ContactState::intact) continue;
    const std::uint32_t x = find(block(i, true)), y = find(block(i, false));
    if (x != y) root[std::max(x, y)] = std::min(x, y);
  }
  // Pieces per grain: a grain is cut when its blocks have more than one root.
  std::vector<std::uint32_t> pieces;
  if (m.has_subgrains()) {
    const std::size_t grains =
        *std::max_element(m.grains.parent.begin(), m.grains.parent.end()) + 1;
    pieces.assign(grains, 0);
    for (std::size_t b = 0; b < blocks; ++b) {
      const std::uint32_t g = m.grains.parent[b], r = find(static_cast<std::uint32_t>(b));
      if (r == b) ++pieces[g];  // each piece has one root, itself a block of the grain
    }
    for (const std::uint32_t p : pieces) k.grains_cut += p > 1;
  }
  for (std::size_t i = 0; i < c.size(); ++i) {
    if (c.face[i] == model::invalid_id) continue;
    const bool tensile = mode[i] == model::ContactState::broken_tension;
    const bool shear = mode[i] == model::ContactState::broken_shear;
    if (!tensile && !shear) continue;
    if (!m.intragranular(i)) {
      k.kind[i] = static_cast<std::uint8_t>(CrackKind::intergranular);
      (tensile ? k.intergranular_tensile : k.intergranular_shear) += 1;
      continue;
    }
    (tensile ? k.intragranular_tensile : k.intragranular_shear) += 1;
    const bool across = find(block(i, true)) != find(block(i, false));
    k.kind[i] =
        static_cast<std::uint8_t>(across ? CrackKind::transgranular : CrackKind::intragranular);
    k.transgranular += across;
  }
  return k;
}

}  // namespace

CrackKinds crack_kinds(const model::Model& m) {
  return kinds_of(m, m.contacts.state);
}

CrackKinds crack_kinds(const model::Model& m, std::span<const Crack> cracks) {
  std::vector<model::ContactState> mode(m.contacts.size(), model::ContactState::intact);
  for (const Crack& x : cracks)
    if (x.sub_contact < mode.size()) mode[x.sub_contact] = x.mode;
  return kinds_of(m, mode);
}

}  // namespace gbm::monitor
