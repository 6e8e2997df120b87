// Tests of engine/model: building the structure-of-arrays stores from a zoned mesh.

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "engine/geometry/tessellation.hpp"
#include "engine/geometry/zoning.hpp"
#include "engine/model/model.hpp"

using namespace gbm;

namespace {

geometry::Mesh small_mesh() {
  geometry::SpecimenSpec spec;
  spec.domain.kind = geometry::DomainKind::box;
  spec.domain.box_size = Eigen::Vector3d(0.004, 0.004, 0.004);
  spec.grains.count = 30;
  spec.grains.morphology.iterations = 4;
  return geometry::zone_tessellation(geometry::tessellate(spec), spec.zoning);
}

}  // namespace

TEST_CASE("A model built from a mesh has one bonded sub-contact per interface pair",
          "[model][fast]") {
  const geometry::Mesh mesh = small_mesh();
  model::Material material;
  material.contact.strength_scatter = 0;  // every sub-contact has T and c (scatter: below)
  const model::Model m = model::build_model(mesh, material);
  REQUIRE(m.consistent());
  CHECK(m.points.size() == mesh.points.size());
  CHECK(m.zones.size() == mesh.zones.size());
  CHECK(m.grains.size() == mesh.grain_count());
  REQUIRE(m.contacts.size() == mesh.pair_front.size());

  // Zones keep their positive volume; the volumes add up to the mesh volume.
  const double total = std::accumulate(m.zones.volume0.begin(), m.zones.volume0.end(), 0.0);
  CHECK(total == Approx(geometry::zone_quality(mesh).total_volume).epsilon(1e-12));
  for (double v : m.zones.volume0) CHECK(v > 0);

  // Sub-contacts: twins at the same place on different grains, unit normals, areas summing to the
  // shared face areas, strengths from the material.
  const double shared_area =
      std::accumulate(mesh.shared_face_area.begin(), mesh.shared_face_area.end(), 0.0);
  double area = 0.0;
  const auto& c = m.contacts;
  for (std::size_t i = 0; i < c.size(); ++i) {
    area += c.area[i];
    CHECK(m.points.grain[c.a[i]] != m.points.grain[c.b0[i]]);
    CHECK(m.points.x[c.a[i]] == m.points.x[c.b0[i]]);
    CHECK(m.points.y[c.a[i]] == m.points.y[c.b0[i]]);
    CHECK(m.points.z[c.a[i]] == m.points.z[c.b0[i]]);
    CHECK(std::hypot(c.nx[i], c.ny[i], c.nz[i]) == Approx(1.0).epsilon(1e-12));
    CHECK(c.w0[i] == 1.0);
    CHECK(c.b1[i] == model::invalid_id);
    CHECK(c.state[i] == model::ContactState::intact);
    CHECK(c.tensile_strength[i] == material.contact.tensile_strength);
    CHECK(c.cohesion0[i] == material.contact.cohesion);
    CHECK(c.tan_friction[i] == Approx(std::tan(material.contact.friction)));
    CHECK(c.failure_cycle[i] == -1);
  }
  CHECK(area == Approx(shared_area).epsilon(1e-12));
}

TEST_CASE("The gather lists reach every sub-contact slot once, in ascending order",
          "[model][fast]") {
  const model::Model m = model::build_model(small_mesh(), model::Material{});
  std::vector<int> seen(4 * m.contacts.size(), 0);
  for (std::size_t p = 0; p < m.points.size(); ++p) {
    for (std::uint32_t k = m.point_contact_offsets[p]; k < m.point_contact_offsets[p + 1]; ++k) {
      const std::uint32_t entry = m.point_contacts[k];
      const std::uint32_t contact = entry / 4;
      const std::uint32_t slot = entry % 4;
      const std::uint32_t point = slot == 0 ? m.contacts.a[contact] : m.contacts.b0[contact];
      CHECK(point == p);
      ++seen[entry];
      if (k > m.point_contact_offsets[p]) CHECK(m.point_contacts[k - 1] < entry);
    }
  }
  for (std::size_t i = 0; i < m.contacts.size(); ++i) {
    CHECK(seen[4 * i] == 1);
    CHECK(seen[4 * i + 1] == 1);
    CHECK(seen[4 * i + 2] == 0);
    CHECK(seen[4 * i + 3] == 0);
  }
  CHECK(m.bytes() > m.points.size() * 13 * sizeof(double));
}

TEST_CASE("consistent() notices a column of the wrong length", "[model][fast]") {
  model::Model m = model::build_model(small_mesh(), model::Material{});
  REQUIRE(m.consistent());
  m.contacts.sn.pop_back();
  CHECK_FALSE(m.consistent());
}

TEST_CASE("Strength scatter: one normal factor per grain boundary, cut at 3 standard deviations",
          "[model][fast]") {
  const std::vector<double> f = model::strength_factors(100000, 0.2, 7);
  double sum = 0, sum2 = 0, lo = 1e9, hi = -1e9;
  for (const double v : f) {
    sum += v;
    sum2 += v * v;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  const double mean = sum / f.size();
  const double sd = std::sqrt(sum2 / f.size() - mean * mean);
  CHECK(mean == Approx(1.0).margin(0.003));
  CHECK(sd == Approx(0.2).epsilon(0.02));
  CHECK(lo >= 1.0 - 0.6 - 1e-12);
  CHECK(hi <= 1.0 + 0.6 + 1e-12);
  CHECK(lo < 0.5);  // the tails are there
  // Deterministic, and the seed matters; never below zero for a wide scatter.
  CHECK(model::strength_factors(1000, 0.2, 7) == std::vector<double>(f.begin(), f.begin() + 1000));
  CHECK(model::strength_factors(1000, 0.2, 8) != model::strength_factors(1000, 0.2, 7));
  for (const double v : model::strength_factors(10000, 0.8, 3)) CHECK(v >= 0.0);

  // In a model: every sub-contact of a face has its face's factor, T and c alike.
  model::Material material;
  material.contact.strength_scatter = 0.3;
  material.contact.strength_seed = 11;
  const geometry::Mesh mesh = small_mesh();
  const model::Model m = model::build_model(mesh, material);
  const std::vector<double> factors = model::strength_factors(mesh.shared_faces.size(), 0.3, 11);
  const auto& c = m.contacts;
  for (std::size_t s = 0; s < mesh.shared_faces.size(); ++s) {
    for (std::uint32_t k = mesh.pair_offsets[s]; k < mesh.pair_offsets[s + 1]; ++k) {
      CHECK(c.tensile_strength[k] == material.contact.tensile_strength * factors[s]);
      CHECK(c.cohesion[k] == material.contact.cohesion * factors[s]);
      CHECK(c.tensile_strength0[k] == c.tensile_strength[k]);
    }
  }
}

namespace {

/// Two minerals, "soft" (1/3 of the volume) and "stiff", with interfaces of their own.
model::Material two_minerals() {
  model::Material m;
  model::Minerals& x = m.minerals;
  x.seed = 5;
  model::Mineral soft{"soft", 1.0 / 3.0, m.grain};
  soft.grain.young = 5e9;
  model::Mineral stiff{"stiff", 2.0 / 3.0, m.grain};
  stiff.grain.young = 30e9;
  x.list = {soft, stiff};
  x.interfaces.assign(3, model::interface_of(m.contact));
  for (std::size_t k = 0; k < 3; ++k) {
    x.interfaces[k].normal_stiffness = (k + 1) * 10e12;
    x.interfaces[k].shear_stiffness = (k + 1) * 5e12;
    x.interfaces[k].tensile_strength = (k + 1) * 1e6;
    x.interfaces[k].cohesion = (k + 1) * 7e6;
    x.interfaces[k].friction = 0.1 * static_cast<double>(k + 3);
    x.interfaces[k].residual_friction = 0.05 * static_cast<double>(k + 1);
  }
  return m;
}

}  // namespace

TEST_CASE("Minerals are assigned by volume fraction, reproducibly from their seed",
          "[model][fast]") {
  const geometry::Mesh mesh = small_mesh();
  const model::Material material = two_minerals();
  const std::vector<std::uint8_t> k = model::assign_minerals(mesh, material.minerals);
  REQUIRE(k.size() == mesh.grain_count());
  std::vector<double> volume(mesh.grain_count(), 0.0);
  for (std::size_t z = 0; z < mesh.zones.size(); ++z) {
    const auto& t = mesh.zones[z];
    volume[mesh.zone_grain[z]] += geometry::tetrahedron_volume(
        mesh.points[t[0]], mesh.points[t[1]], mesh.points[t[2]], mesh.points[t[3]]);
  }
  const double total = std::accumulate(volume.begin(), volume.end(), 0.0);
  const double largest = *std::max_element(volume.begin(), volume.end());
  double soft = 0.0;
  for (std::size_t g = 0; g < k.size(); ++g) {
    CHECK(k[g] < 2);
    if (k[g] == 0) soft += volume[g];
  }
  // Within one grain of its fraction (the boundary grain goes to the mineral holding its middle).
  CHECK(std::abs(soft / total - 1.0 / 3.0) <= 0.5 * largest / total + 1e-12);
  CHECK(model::assign_minerals(mesh, material.minerals) == k);
  model::Minerals other = material.minerals;
  other.seed = 6;
  CHECK(model::assign_minerals(mesh, other) != k);
  CHECK(model::assign_minerals(mesh, model::Minerals{}).empty());
}

TEST_CASE("A mineral specimen's sub-contacts take their interface's springs and strengths",
          "[model][fast]") {
  const geometry::Mesh mesh = small_mesh();
  model::Material material = two_minerals();
  material.contact.strength_scatter = 0.3;
  const model::Model m = model::build_model(mesh, material);
  REQUIRE(m.has_minerals());
  REQUIRE(m.consistent());
  const std::vector<double> factors =
      model::strength_factors(mesh.shared_faces.size(), 0.3, material.contact.strength_seed);
  const auto& c = m.contacts;
  std::vector<int> seen(3, 0);
  for (std::size_t s = 0; s < mesh.shared_faces.size(); ++s) {
    for (std::uint32_t i = mesh.pair_offsets[s]; i < mesh.pair_offsets[s + 1]; ++i) {
      const std::size_t a = m.grains.mineral[m.points.grain[c.a[i]]];
      const std::size_t b = m.grains.mineral[m.points.grain[c.b0[i]]];
      const std::size_t k = model::interface_index(a, b);
      CHECK(m.contact_interface(i) == k);
      const model::Interface& f = material.minerals.interfaces[k];
      ++seen[k];
      CHECK(c.kn[i] == f.normal_stiffness);
      CHECK(c.ks[i] == f.shear_stiffness);
      CHECK(c.tensile_strength[i] == f.tensile_strength * factors[s]);
      CHECK(c.cohesion[i] == f.cohesion * factors[s]);
      CHECK(c.tan_friction[i] == std::tan(f.friction));
      CHECK(c.tan_residual[i] == std::tan(f.residual_friction));
    }
  }
  for (const int n : seen) CHECK(n > 0);  // every kind of interface occurs
  for (std::size_t g = 0; g < m.grains.size(); ++g)
    CHECK(m.grain_material(g).young == material.minerals.list[m.grains.mineral[g]].grain.young);
  // The interface table is symmetric and packed.
  CHECK(model::interface_index(0, 1) == model::interface_index(1, 0));
  CHECK(model::interface_index(0, 0) == 0);
  CHECK(model::interface_index(1, 1) == 2);
  // Without minerals there are no per-contact columns.
  const model::Model plain = model::build_model(mesh, model::Material{});
  CHECK_FALSE(plain.has_minerals());
  CHECK(plain.contacts.kn.empty());
  CHECK(plain.consistent());
  // Calibration scales the minerals with the rest.
  const model::Material stiffer = model::scaled_stiffness(material, 2.0);
  CHECK(stiffer.minerals.list[1].grain.young == 60e9);
  CHECK(stiffer.minerals.interfaces[2].normal_stiffness == 60e12);
  const model::Material stronger = model::scaled_strength(material, 2.0, false);
  CHECK(stronger.minerals.interfaces[1].tensile_strength == 4e6);
  CHECK(stronger.minerals.interfaces[1].cohesion == 14e6);
}

namespace {

geometry::Mesh subgrain_mesh() {
  geometry::SpecimenSpec spec;
  spec.domain.kind = geometry::DomainKind::box;
  spec.domain.box_size = Eigen::Vector3d(0.004, 0.004, 0.004);
  spec.grains.count = 12;
  spec.grains.subgrains = 4;
  spec.grains.morphology.iterations = 4;
  return geometry::zone_tessellation(geometry::tessellate(spec), spec.zoning);
}

}  // namespace

TEST_CASE(
    "Sub-grains: intragranular sub-contacts take [material.intragranular], boundaries "
    "[material.contact]",
    "[model][fast]") {
  const geometry::Mesh mesh = subgrain_mesh();
  REQUIRE(mesh.grain_parent.size() == mesh.grain_count());
  model::Material material;
  material.contact.strength_scatter = 0.0;
  model::Interface intra = model::interface_of(material.contact);
  intra.normal_stiffness = 4 * material.contact.normal_stiffness;
  intra.tensile_strength = 2 * material.contact.tensile_strength;
  intra.cohesion = 3 * material.contact.cohesion;
  material.intragranular = intra;
  const model::Model m = model::build_model(mesh, material);
  REQUIRE(m.has_subgrains());
  REQUIRE(m.consistent());
  std::size_t inside = 0, across = 0;
  for (std::size_t i = 0; i < m.contacts.size(); ++i) {
    const bool same = mesh.grain_parent[m.points.grain[m.contacts.a[i]]] ==
                      mesh.grain_parent[m.points.grain[m.contacts.b0[i]]];
    CHECK(m.intragranular(i) == same);
    const model::Interface& f = same ? intra : model::interface_of(material.contact);
    CHECK(m.contacts.kn[i] == f.normal_stiffness);
    CHECK(m.contacts.tensile_strength[i] == f.tensile_strength);
    CHECK(m.contacts.cohesion[i] == f.cohesion);
    (same ? inside : across) += 1;
  }
  CHECK(inside > 0);
  CHECK(across > 0);
  // Without [material.intragranular], every sub-contact is [material.contact]'s.
  const model::Model plain = model::build_model(mesh, model::Material{});
  for (std::size_t i = 0; i < plain.contacts.size(); ++i)
    CHECK(plain.contacts.kn[i] == model::Material{}.contact.normal_stiffness);
  // Minerals go by grain: every sub-grain of a grain has its grain's.
  model::Material mixed = material;
  mixed.minerals.list = {{"a", 0.5, mixed.grain}, {"b", 0.5, mixed.grain}};
  mixed.minerals.interfaces.assign(3, model::interface_of(mixed.contact));
  const model::Model mm = model::build_model(mesh, mixed);
  for (std::size_t b = 0; b < mm.grains.size(); ++b) {
    for (std::size_t c = 0; c < mm.grains.size(); ++c) {
      if (mesh.grain_parent[b] == mesh.grain_parent[c])
        CHECK(mm.grains.mineral[b] == mm.grains.mineral[c]);
    }
  }
}
