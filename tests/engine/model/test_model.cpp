// Tests of engine/model: building the structure-of-arrays stores from a zoned mesh.

#include <catch2/catch.hpp>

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
