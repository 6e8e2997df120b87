/// @file model.cpp
/// Building the structure-of-arrays model from a zoned mesh.

#include "engine/model/model.hpp"
#include "engine/core/state.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace gbm::model {

namespace {

template <class... Columns>
bool same_length(std::size_t n, const Columns&... columns) {
  return ((columns.size() == n) && ...);
}

template <class T>
std::size_t bytes_of(const std::vector<T>& v) {
  return v.size() * sizeof(T);
}

/// splitmix64: uniform numbers in (0, 1), the same on every platform and library.
struct SplitMix {
  std::uint64_t state;
  double next() {
    std::uint64_t z = (state += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    z ^= z >> 31;
    return (static_cast<double>(z >> 11) + 0.5) * 0x1.0p-53;
  }
};

}  // namespace

bool Model::consistent() const {
  const auto& p = points;
  const std::size_t np = p.size();
  if (!same_length(np, p.x, p.y, p.z, p.x0, p.y0, p.z0, p.vx, p.vy, p.vz, p.fx, p.fy, p.fz, p.mass,
                   p.grain, p.boundary)) {
    return false;
  }
  const auto& z = zones;
  if (!same_length(z.size(), z.n0, z.n1, z.n2, z.n3, z.sxx, z.syy, z.szz, z.sxy, z.syz, z.szx,
                   z.volume0, z.grain)) {
    return false;
  }
  const auto& c = contacts;
  if (!same_length(c.size(), c.a, c.b0, c.b1, c.b2, c.w0, c.w1, c.w2, c.area, c.nx, c.ny, c.nz,
                   c.sn, c.tx, c.ty, c.tz, c.gap, c.tensile_strength, c.cohesion, c.tan_friction,
                   c.tan_residual, c.tensile_strength0, c.cohesion0, c.state, c.failure_cycle,
                   c.failure_time, c.failure_real_time, c.face)) {
    return false;
  }
  // The mineral and sub-grain columns: filled with either, empty without both.
  const bool minerals = !grains.mineral.empty(), subgrains = !grains.parent.empty();
  if (minerals && grains.mineral.size() != grains.size()) return false;
  if (subgrains && grains.parent.size() != grains.size()) return false;
  if ((minerals || subgrains) && !same_length(c.size(), c.kn, c.ks)) return false;
  if (!minerals && !subgrains && !(c.kn.empty() && c.ks.empty())) return false;
  for (const std::uint8_t k : grains.mineral)
    if (k >= material.minerals.list.size()) return false;
  const auto& cf = contact_faces;
  if (!same_length(cf.size(), cf.nx, cf.ny, cf.nz)) return false;
  if (grains.zone_offsets.size() != grains.point_offsets.size()) return false;
  if (point_contact_offsets.size() != np + 1 ||
      point_contact_offsets.back() != point_contacts.size())
    return false;
  for (std::size_t i = 0; i < z.size(); ++i) {
    if (z.n0[i] >= np || z.n1[i] >= np || z.n2[i] >= np || z.n3[i] >= np) return false;
  }
  for (std::size_t i = 0; i < c.size(); ++i) {
    if (c.a[i] >= np || c.b0[i] >= np) return false;
    if ((c.b1[i] != invalid_id && c.b1[i] >= np) || (c.b2[i] != invalid_id && c.b2[i] >= np))
      return false;
  }
  return true;
}

void Model::rebuild_gather() {
  const std::size_t np = points.size();
  const auto& c = contacts;
  point_contact_offsets.assign(np + 1, 0);
  auto each_slot = [&](auto&& visit) {
    for (std::size_t i = 0; i < c.size(); ++i) {
      visit(c.a[i], 4 * i + 0);
      visit(c.b0[i], 4 * i + 1);
      if (c.b1[i] != invalid_id) visit(c.b1[i], 4 * i + 2);
      if (c.b2[i] != invalid_id) visit(c.b2[i], 4 * i + 3);
    }
  };
  each_slot([&](std::uint32_t p, std::size_t) { ++point_contact_offsets[p + 1]; });
  for (std::size_t p = 0; p < np; ++p) point_contact_offsets[p + 1] += point_contact_offsets[p];
  point_contacts.assign(point_contact_offsets.back(), 0);
  std::vector<std::uint32_t> fill(point_contact_offsets.begin(), point_contact_offsets.end() - 1);
  each_slot([&](std::uint32_t p, std::size_t entry) {
    point_contacts[fill[p]++] = static_cast<std::uint32_t>(entry);
  });
}

std::array<double, 3> Model::contact_normal(std::size_t i) const {
  const auto& offsets = contact_faces.contact_offsets;
  if (contacts.face[i] != invalid_id && !offsets.empty() && i < offsets.back()) {
    // The face whose range holds i: the last offset <= i.
    const auto f = static_cast<std::size_t>(
        std::upper_bound(offsets.begin(), offsets.end(), static_cast<std::uint32_t>(i)) -
        offsets.begin() - 1);
    return {contact_faces.nx[f], contact_faces.ny[f], contact_faces.nz[f]};
  }
  return {contacts.nx[i], contacts.ny[i], contacts.nz[i]};
}

std::size_t Model::bytes() const {
  std::size_t b = 0;
  const auto& p = points;
  for (const auto* v :
       {&p.x, &p.y, &p.z, &p.x0, &p.y0, &p.z0, &p.vx, &p.vy, &p.vz, &p.fx, &p.fy, &p.fz, &p.mass}) {
    b += bytes_of(*v);
  }
  b += bytes_of(p.grain) + bytes_of(p.boundary);
  const auto& z = zones;
  for (const auto* v : {&z.sxx, &z.syy, &z.szz, &z.sxy, &z.syz, &z.szx, &z.volume0})
    b += bytes_of(*v);
  for (const auto* v : {&z.n0, &z.n1, &z.n2, &z.n3, &z.grain}) b += bytes_of(*v);
  const auto& c = contacts;
  for (const auto* v : {&c.w0,
                        &c.w1,
                        &c.w2,
                        &c.area,
                        &c.nx,
                        &c.ny,
                        &c.nz,
                        &c.sn,
                        &c.tx,
                        &c.ty,
                        &c.tz,
                        &c.gap,
                        &c.tensile_strength,
                        &c.cohesion,
                        &c.tan_friction,
                        &c.tan_residual,
                        &c.tensile_strength0,
                        &c.cohesion0,
                        &c.failure_time,
                        &c.failure_real_time,
                        &c.kn,
                        &c.ks}) {
    b += bytes_of(*v);
  }
  for (const auto* v : {&c.a, &c.b0, &c.b1, &c.b2, &c.face}) b += bytes_of(*v);
  b += bytes_of(c.state) + bytes_of(c.failure_cycle) + bytes_of(grains.mineral) +
       bytes_of(grains.parent);
  b += bytes_of(point_contact_offsets) + bytes_of(point_contacts);
  const auto& cf = contact_faces;
  for (const auto* v :
       {&cf.contact_offsets, &cf.triangle_offsets, &cf.a0, &cf.a1, &cf.a2, &cf.b0, &cf.b1, &cf.b2})
    b += bytes_of(*v);
  for (const auto* v : {&cf.nx, &cf.ny, &cf.nz}) b += bytes_of(*v);
  return b;
}

std::size_t Model::contact_interface(std::size_t i) const {
  if (!has_minerals()) return 0;
  const auto& k = grains.mineral;
  return interface_index(k[points.grain[contacts.a[i]]], k[points.grain[contacts.b0[i]]]);
}

Interface Model::pair_material(std::size_t a, std::size_t b) const {
  if (has_subgrains() && grains.parent[a] == grains.parent[b])
    return material.intragranular.value_or(interface_of(material.contact));
  if (has_minerals())
    return material.minerals.interfaces[interface_index(grains.mineral[a], grains.mineral[b])];
  return interface_of(material.contact);
}

Interface Model::contact_kind_material(std::size_t i) const {
  return pair_material(points.grain[contacts.a[i]], points.grain[contacts.b0[i]]);
}

std::vector<std::uint8_t> assign_minerals(const geometry::Mesh& mesh, const Minerals& minerals) {
  if (minerals.empty()) return {};
  // The grains to assign: the cells, or with sub-grains their parents.
  const bool sub = !mesh.grain_parent.empty();
  std::size_t ng = mesh.grain_count();
  if (sub) ng = *std::max_element(mesh.grain_parent.begin(), mesh.grain_parent.end()) + 1;
  auto grain_of = [&](std::uint32_t cell) { return sub ? mesh.grain_parent[cell] : cell; };
  std::vector<double> volume(ng, 0.0);
  for (std::size_t z = 0; z < mesh.zones.size(); ++z) {
    const auto& t = mesh.zones[z];
    volume[grain_of(mesh.zone_grain[z])] += geometry::tetrahedron_volume(
        mesh.points[t[0]], mesh.points[t[1]], mesh.points[t[2]], mesh.points[t[3]]);
  }
  // Fisher-Yates with splitmix64 (the same order everywhere).
  std::vector<std::uint32_t> order(ng);
  for (std::size_t g = 0; g < ng; ++g) order[g] = static_cast<std::uint32_t>(g);
  SplitMix random{minerals.seed};
  for (std::size_t i = ng; i > 1; --i) {
    const auto j =
        std::min(static_cast<std::size_t>(random.next() * static_cast<double>(i)), i - 1);
    std::swap(order[i - 1], order[j]);
  }
  double total = 0.0;
  for (const double v : volume) total += v;
  double fractions = 0.0;
  for (const Mineral& x : minerals.list) fractions += x.fraction;
  std::vector<std::uint8_t> out(ng, 0);
  double below = 0.0;  // the volume of the grains before this one, in shuffled order
  std::size_t k = 0;
  double upper = minerals.list[0].fraction / fractions;  // the cumulative share mineral k ends at
  for (const std::uint32_t g : order) {
    const double middle = (below + 0.5 * volume[g]) / total;
    while (middle >= upper && k + 1 < minerals.list.size()) {
      ++k;
      upper += minerals.list[k].fraction / fractions;
    }
    out[g] = static_cast<std::uint8_t>(k);
    below += volume[g];
  }
  if (!sub) return out;
  std::vector<std::uint8_t> cells(mesh.grain_count());
  for (std::size_t c = 0; c < cells.size(); ++c) cells[c] = out[mesh.grain_parent[c]];
  return cells;
}

std::vector<double> strength_factors(std::size_t faces, double scatter, std::uint64_t seed) {
  // splitmix64 for uniform numbers, Box-Muller for the normal ones; factors outside
  // [max(0, 1 - 3 sd), 1 + 3 sd] are cut to it.
  SplitMix random{seed};
  auto next = [&random] { return random.next(); };
  const double lo = std::max(0.0, 1.0 - 3.0 * scatter), hi = 1.0 + 3.0 * scatter;
  std::vector<double> out(faces);
  for (std::size_t i = 0; i < faces; ++i) {
    const double u1 = next(), u2 = next();
    const double normal = std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
    out[i] = std::clamp(1.0 + scatter * normal, lo, hi);
  }
  return out;
}

Model build_model(const geometry::Mesh& mesh, const Material& material) {
  Model m;
  m.material = material;
  const std::size_t np = mesh.points.size();
  auto& p = m.points;
  p.x.resize(np);
  p.y.resize(np);
  p.z.resize(np);
  for (std::size_t i = 0; i < np; ++i) {
    p.x[i] = mesh.points[i].x();
    p.y[i] = mesh.points[i].y();
    p.z[i] = mesh.points[i].z();
  }
  p.x0 = p.x;
  p.y0 = p.y;
  p.z0 = p.z;
  for (auto* v : {&p.vx, &p.vy, &p.vz, &p.fx, &p.fy, &p.fz, &p.mass}) v->assign(np, 0.0);
  p.grain = mesh.point_grain;
  p.boundary = mesh.point_boundary;

  const std::size_t nz = mesh.zones.size();
  auto& z = m.zones;
  for (auto* v : {&z.n0, &z.n1, &z.n2, &z.n3}) v->resize(nz);
  for (auto* v : {&z.sxx, &z.syy, &z.szz, &z.sxy, &z.syz, &z.szx}) v->assign(nz, 0.0);
  z.volume0.resize(nz);
  z.grain = mesh.zone_grain;
  for (std::size_t i = 0; i < nz; ++i) {
    const auto& t = mesh.zones[i];
    z.n0[i] = t[0];
    z.n1[i] = t[1];
    z.n2[i] = t[2];
    z.n3[i] = t[3];
    z.volume0[i] = geometry::tetrahedron_volume(mesh.points[t[0]], mesh.points[t[1]],
                                                mesh.points[t[2]], mesh.points[t[3]]);
  }

  m.grains.point_offsets = mesh.grain_point_offsets;
  m.grains.zone_offsets = mesh.grain_zone_offsets;

  auto& c = m.contacts;
  const auto& cm = material.contact;
  const std::size_t nc = mesh.pair_front.size();
  c.a = mesh.pair_front;
  c.b0 = mesh.pair_back;
  c.b1.assign(nc, invalid_id);
  c.b2.assign(nc, invalid_id);
  c.w0.assign(nc, 1.0);
  c.w1.assign(nc, 0.0);
  c.w2.assign(nc, 0.0);
  c.area = mesh.pair_area;
  c.nx.resize(nc);
  c.ny.resize(nc);
  c.nz.resize(nc);
  c.face.resize(nc);
  for (std::size_t s = 0; s < mesh.shared_faces.size(); ++s) {
    const Eigen::Vector3d& n = mesh.shared_face_normal[s];
    for (std::uint32_t k = mesh.pair_offsets[s]; k < mesh.pair_offsets[s + 1]; ++k) {
      c.nx[k] = n.x();
      c.ny[k] = n.y();
      c.nz[k] = n.z();
      c.face[k] = mesh.shared_faces[s];
    }
  }
  for (auto* v : {&c.sn, &c.tx, &c.ty, &c.tz, &c.gap}) v->assign(nc, 0.0);
  // The springs, strengths and friction of each sub-contact: [material.intragranular]'s between
  // sub-grains of one grain, its minerals' interface's in a mineral specimen, [material.contact]'s
  // otherwise (contact_kind_material); the strengths times its face's scatter factor.
  m.grains.mineral = assign_minerals(mesh, material.minerals);
  m.grains.parent = mesh.grain_parent;
  c.tensile_strength.assign(nc, cm.tensile_strength);
  c.cohesion.assign(nc, cm.cohesion);
  c.tan_friction.assign(nc, std::tan(cm.friction));
  c.tan_residual.assign(nc, std::tan(cm.residual_friction));
  if (m.has_minerals() || m.has_subgrains()) {
    c.kn.resize(nc);
    c.ks.resize(nc);
    for (std::size_t i = 0; i < nc; ++i) {
      const Interface f = m.contact_kind_material(i);
      c.kn[i] = f.normal_stiffness;
      c.ks[i] = f.shear_stiffness;
      c.tensile_strength[i] = f.tensile_strength;
      c.cohesion[i] = f.cohesion;
      c.tan_friction[i] = std::tan(f.friction);
      c.tan_residual[i] = std::tan(f.residual_friction);
    }
  }
  if (cm.strength_scatter > 0.0) {
    // One factor per shared face, in face order (strength_factors), for all its sub-contacts.
    const std::vector<double> factors =
        strength_factors(mesh.shared_faces.size(), cm.strength_scatter, cm.strength_seed);
    for (std::size_t s = 0; s < mesh.shared_faces.size(); ++s) {
      for (std::uint32_t k = mesh.pair_offsets[s]; k < mesh.pair_offsets[s + 1]; ++k) {
        c.tensile_strength[k] *= factors[s];
        c.cohesion[k] *= factors[s];
      }
    }
  }
  c.tensile_strength0 = c.tensile_strength;
  c.cohesion0 = c.cohesion;
  c.state.assign(nc, ContactState::intact);
  c.failure_cycle.assign(nc, -1);
  c.failure_time.assign(nc, std::nan(""));
  c.failure_real_time.assign(nc, std::nan(""));
  auto& cf = m.contact_faces;
  cf.contact_offsets = mesh.pair_offsets;
  cf.triangle_offsets.push_back(0);
  for (const std::uint32_t f : mesh.shared_faces) {
    for (std::uint32_t k = mesh.face_triangle_offsets[f]; k < mesh.face_triangle_offsets[f + 1];
         ++k) {
      cf.a0.push_back(mesh.front_triangles[k][0]);
      cf.a1.push_back(mesh.front_triangles[k][1]);
      cf.a2.push_back(mesh.front_triangles[k][2]);
      cf.b0.push_back(mesh.back_triangles[k][0]);
      cf.b1.push_back(mesh.back_triangles[k][1]);
      cf.b2.push_back(mesh.back_triangles[k][2]);
    }
    cf.triangle_offsets.push_back(static_cast<std::uint32_t>(cf.a0.size()));
  }
  cf.nx.resize(cf.size());
  cf.ny.resize(cf.size());
  cf.nz.resize(cf.size());
  for (std::size_t s = 0; s < mesh.shared_faces.size(); ++s) {
    const Eigen::Vector3d& n = mesh.shared_face_normal[s];
    cf.nx[s] = n.x();
    cf.ny[s] = n.y();
    cf.nz[s] = n.z();
  }
  m.rebuild_gather();
  return m;
}

}  // namespace gbm::model

namespace gbm::model {

namespace {

template <class T>
void io_column(StateBag& b, const std::string& k, const std::vector<T>& v) {
  b.put(k, v);
}
template <class T>
void io_column(const StateBag& b, const std::string& k, std::vector<T>& v) {
  b.get(k, v, v.size());
}

/// Every changing column of the model, saved into or loaded from the bag.
template <class Bag, class M>
void visit(Bag& b, M& m) {
  auto& p = m.points;
  for (auto [name, col] : {std::pair{"x", &p.x},
                           {"y", &p.y},
                           {"z", &p.z},
                           {"vx", &p.vx},
                           {"vy", &p.vy},
                           {"vz", &p.vz},
                           {"fx", &p.fx},
                           {"fy", &p.fy},
                           {"fz", &p.fz},
                           {"mass", &p.mass}})
    io_column(b, std::string("model.points.") + name, *col);
  auto& z = m.zones;
  for (auto [name, col] : {std::pair{"sxx", &z.sxx},
                           {"syy", &z.syy},
                           {"szz", &z.szz},
                           {"sxy", &z.sxy},
                           {"syz", &z.syz},
                           {"szx", &z.szx}})
    io_column(b, std::string("model.zones.") + name, *col);
  auto& c = m.contacts;
  for (auto [name, col] : {std::pair{"nx", &c.nx},
                           {"ny", &c.ny},
                           {"nz", &c.nz},
                           {"sn", &c.sn},
                           {"tx", &c.tx},
                           {"ty", &c.ty},
                           {"tz", &c.tz},
                           {"gap", &c.gap},
                           {"tensile_strength", &c.tensile_strength},
                           {"cohesion", &c.cohesion},
                           {"tan_friction", &c.tan_friction},
                           {"failure_time", &c.failure_time},
                           {"failure_real_time", &c.failure_real_time}})
    io_column(b, std::string("model.contacts.") + name, *col);
  io_column(b, "model.contacts.failure_cycle", c.failure_cycle);
  auto& f = m.contact_faces;
  for (auto [name, col] : {std::pair{"nx", &f.nx}, {"ny", &f.ny}, {"nz", &f.nz}})
    io_column(b, std::string("model.faces.") + name, *col);
}

}  // namespace

void save_state(const Model& m, StateBag& b) {
  visit(b, m);
  std::vector<std::uint8_t> state(m.contacts.state.size());
  for (std::size_t i = 0; i < state.size(); ++i)
    state[i] = static_cast<std::uint8_t>(m.contacts.state[i]);
  b.put("model.contacts.state", state);
}

void load_state(Model& m, const StateBag& b) {
  visit(b, m);
  std::vector<std::uint8_t> state;
  b.get("model.contacts.state", state, m.contacts.state.size());
  for (std::size_t i = 0; i < state.size(); ++i)
    m.contacts.state[i] = static_cast<ContactState>(state[i]);
}

}  // namespace gbm::model
