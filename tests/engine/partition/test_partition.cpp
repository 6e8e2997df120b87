// Tests of engine/partition: the grain graph, METIS's partition of it, and the loads and halo of
// a decomposition under the ownership rule (a sub-contact belongs to its side A's rank).

#include <catch2/catch.hpp>

#include <algorithm>
#include <map>
#include <numeric>
#include <set>
#include <thread>

#include "engine/core/diagnostics.hpp"
#include "engine/geometry/tessellation.hpp"
#include "engine/geometry/zoning.hpp"
#include "engine/model/model.hpp"
#include "engine/partition/partition.hpp"

using namespace gbm;

namespace {

const model::Model& cube() {
  static const model::Model m = [] {
    geometry::SpecimenSpec spec;
    spec.domain.kind = geometry::DomainKind::box;
    spec.domain.box_size = Eigen::Vector3d(0.006, 0.006, 0.006);
    spec.grains.count = 120;
    spec.grains.morphology.iterations = 4;
    const geometry::Mesh mesh =
        geometry::zone_tessellation(geometry::tessellate(spec), spec.zoning);
    return model::build_model(mesh, model::Material{});
  }();
  return m;
}

std::size_t grains_of(const model::Model& m) {
  return m.grains.zone_offsets.size() - 1;
}

}  // namespace

TEST_CASE(
    "The grain graph has a vertex per grain weighted by its zones and an edge per touching "
    "pair weighted by its sub-contacts",
    "[partition][fast]") {
  const model::Model& m = cube();
  const partition::GrainGraph g = partition::grain_graph(m);
  REQUIRE(g.grains() == grains_of(m));
  CHECK(std::accumulate(g.vertex_weights.begin(), g.vertex_weights.end(), std::size_t{0}) ==
        m.zones.grain.size());
  // Symmetric, with the same weight both ways, and no grain its own neighbour.
  std::map<std::pair<int, int>, int> w;
  for (std::size_t k = 0; k < g.grains(); ++k) {
    for (int e = g.offsets[k]; e < g.offsets[k + 1]; ++e) {
      CHECK(g.neighbours[e] != static_cast<int>(k));
      w[{static_cast<int>(k), g.neighbours[e]}] = g.edge_weights[e];
    }
  }
  for (const auto& [pair, weight] : w) CHECK(w.at({pair.second, pair.first}) == weight);
  // Every sub-contact between two grains is counted on both sides.
  std::size_t between = 0;
  for (std::size_t i = 0; i < m.contacts.a.size(); ++i)
    between += m.points.grain[m.contacts.a[i]] != m.points.grain[m.contacts.b0[i]] ? 1 : 0;
  CHECK(std::accumulate(g.edge_weights.begin(), g.edge_weights.end(), std::size_t{0}) ==
        2 * between);
}

TEST_CASE(
    "METIS's partition balances the zones, is reproducible, and cuts fewer sub-contacts "
    "than a plane",
    "[partition][fast]") {
  const model::Model& m = cube();
  const partition::GrainGraph g = partition::grain_graph(m);
  CHECK(partition::partition_grains(g, 1) == std::vector<std::uint32_t>(g.grains(), 0));
  for (const int parts : {2, 3, 4}) {
    INFO(parts);
    const auto part = partition::partition_grains(g, parts);
    CHECK(part == partition::partition_grains(g, parts));  // the same seed, the same parts
    const partition::Decomposition d = partition::decompose(m, part, parts);
    for (const auto& r : d.ranks) CHECK(r.grains > 0);
    // 120 grains of unequal zones cannot always be split within METIS's 3 %.
    CHECK(d.zone_imbalance < 0.10);
  }
  // Against the grains cut in halves by a plane normal to x (at the median of their centres):
  // METIS, minimising the cut sub-contacts, cuts fewer.
  std::vector<double> centre(g.grains());
  for (std::size_t k = 0; k < g.grains(); ++k) {
    const auto p0 = m.grains.point_offsets[k], p1 = m.grains.point_offsets[k + 1];
    for (auto p = p0; p < p1; ++p) centre[k] += m.points.x[p] / (p1 - p0);
  }
  std::vector<double> sorted = centre;
  std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
  const double median = sorted[sorted.size() / 2];
  std::vector<std::uint32_t> plane(g.grains());
  for (std::size_t k = 0; k < g.grains(); ++k) plane[k] = centre[k] >= median ? 1 : 0;
  const auto by_plane = partition::decompose(m, plane, 2);
  const auto by_metis = partition::decompose(m, partition::partition_grains(g, 2), 2);
  REQUIRE(by_plane.cut_sub_contacts > 0);
  CHECK(by_metis.cut_sub_contacts <= by_plane.cut_sub_contacts);
  CHECK(by_metis.halo_bytes <= by_plane.halo_bytes);
}

TEST_CASE("A decomposition owns every item once and counts its halo both ways",
          "[partition][fast]") {
  const model::Model& m = cube();
  const partition::GrainGraph g = partition::grain_graph(m);
  const partition::Decomposition one =
      partition::decompose(m, partition::partition_grains(g, 1), 1);
  CHECK(one.halo_bytes == 0);
  CHECK(one.cut_sub_contacts == 0);
  CHECK(one.ranks[0].ghost_points == 0);
  CHECK(one.ranks[0].model_bytes == m.bytes());
  for (const int parts : {2, 4}) {
    INFO(parts);
    const auto part = partition::partition_grains(g, parts);
    const partition::Decomposition d = partition::decompose(m, part, parts);
    std::size_t grains = 0, zones = 0, points = 0, contacts = 0, ghosts = 0, shared = 0,
                received = 0, sent = 0, remote = 0;
    for (const auto& r : d.ranks) {
      grains += r.grains;
      zones += r.zones;
      points += r.grid_points;
      contacts += r.sub_contacts;
      ghosts += r.ghost_points;
      shared += r.shared_points;
      received += r.bytes_received;
      sent += r.bytes_sent;
      remote += r.remote_sub_contacts;
      CHECK(r.neighbours >= 1);
      CHECK(r.neighbours <= static_cast<std::size_t>(parts - 1));
    }
    CHECK(grains == grains_of(m));
    CHECK(zones == m.zones.grain.size());
    CHECK(points == m.points.size());
    CHECK(contacts == m.contacts.a.size());
    CHECK(ghosts == shared);
    CHECK(received == sent);
    CHECK(remote == d.cut_sub_contacts);
    CHECK(d.halo_bytes == ghosts * partition::forward_bytes_per_point +
                              remote * partition::reverse_bytes_per_contact);
    CHECK(received == d.halo_bytes);
    // The ghosts, counted here directly: side-B points of sub-contacts and of face triangles on
    // another rank than side A's, once per reading rank.
    std::set<std::pair<std::uint32_t, std::uint32_t>> direct;
    const auto& c = m.contacts;
    for (std::size_t i = 0; i < c.a.size(); ++i) {
      const std::uint32_t owner = part[m.points.grain[c.a[i]]];
      for (const std::uint32_t b : {c.b0[i], c.b1[i], c.b2[i]}) {
        if (b != model::invalid_id && part[m.points.grain[b]] != owner) direct.insert({owner, b});
      }
    }
    const auto& cf = m.contact_faces;
    for (std::size_t f = 0; f < cf.size(); ++f) {
      for (std::uint32_t k = cf.triangle_offsets[f]; k < cf.triangle_offsets[f + 1]; ++k) {
        const std::uint32_t owner = part[m.points.grain[cf.a0[k]]];
        for (const std::uint32_t b : {cf.b0[k], cf.b1[k], cf.b2[k]})
          if (part[m.points.grain[b]] != owner) direct.insert({owner, b});
      }
    }
    CHECK(ghosts == direct.size());
    CHECK(d.cut_sub_contacts > 0);
  }
}

TEST_CASE("Impossible partitions are refused", "[partition][fast]") {
  const model::Model& m = cube();
  const partition::GrainGraph g = partition::grain_graph(m);
  CHECK_THROWS_AS(partition::partition_grains(g, 0), InputError);
  CHECK_THROWS_AS(partition::partition_grains(g, static_cast<int>(g.grains()) + 1), InputError);
  CHECK_THROWS_AS(partition::decompose(m, std::vector<std::uint32_t>(3, 0), 1), InputError);
  CHECK_THROWS_AS(partition::decompose(m, std::vector<std::uint32_t>(g.grains(), 2), 2),
                  InputError);
}

TEST_CASE("Partitions made by threads at once are the seed's", "[partition][fast]") {
  // METIS's random state is global: calls at once (the thread-ranks tests, a program that
  // partitions in threads) must still give the seed's partition.
  const model::Model& m = cube();
  const partition::GrainGraph g = partition::grain_graph(m);
  const auto alone = partition::partition_grains(g, 3);
  std::vector<std::vector<std::uint32_t>> parts(4);
  std::vector<std::thread> threads;
  for (std::size_t t = 0; t < parts.size(); ++t) {
    threads.emplace_back([&, t] {
      for (int k = 0; k < 20; ++k) parts[t] = partition::partition_grains(g, 3);
    });
  }
  for (auto& t : threads) t.join();
  for (const auto& p : parts) CHECK(p == alone);
}
