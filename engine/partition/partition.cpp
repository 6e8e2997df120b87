/// @file partition.cpp
/// The grain graph, METIS's partition of it, and the loads of a decomposition (partition.hpp).

#include "engine/partition/partition.hpp"

#include <metis.h>

#include <algorithm>
#include <map>
#include <mutex>
#include <set>
#include <stdexcept>
#include <string>

#include "engine/core/diagnostics.hpp"

namespace gbm::partition {

namespace {

[[noreturn]] void refuse(const std::string& key, const std::string& value, const std::string& range,
                         const std::string& message) {
  throw InputError({Diagnostic{"partition", 0, 0, key, value, "", range, message}});
}

std::size_t grain_count(const model::Model& m) {
  return m.grains.zone_offsets.empty() ? 0 : m.grains.zone_offsets.size() - 1;
}

}  // namespace

GrainGraph grain_graph(const model::Model& m) {
  const std::size_t n = grain_count(m);
  // Sub-contacts per unordered pair of grains; a sub-contact joins its side A's grain to its side
  // B's (b0, b1 and b2 lie on one grain).
  std::vector<std::map<std::uint32_t, std::int32_t>> pairs(n);
  const auto& c = m.contacts;
  for (std::size_t i = 0; i < c.a.size(); ++i) {
    const std::uint32_t ga = m.points.grain[c.a[i]];
    const std::uint32_t gb = m.points.grain[c.b0[i]];
    if (ga == gb) continue;
    ++pairs[ga][gb];
    ++pairs[gb][ga];
  }
  GrainGraph g;
  g.offsets.reserve(n + 1);
  g.offsets.push_back(0);
  for (std::size_t k = 0; k < n; ++k) {
    for (const auto& [other, count] : pairs[k]) {
      g.neighbours.push_back(static_cast<std::int32_t>(other));
      g.edge_weights.push_back(count);
    }
    g.offsets.push_back(static_cast<std::int32_t>(g.neighbours.size()));
    g.vertex_weights.push_back(
        static_cast<std::int32_t>(m.grains.zone_offsets[k + 1] - m.grains.zone_offsets[k]));
  }
  return g;
}

std::vector<std::uint32_t> partition_grains(const GrainGraph& g, int parts, int seed) {
  const std::size_t n = g.grains();
  if (parts < 1 || static_cast<std::size_t>(parts) > std::max<std::size_t>(n, 1))
    refuse("parts", std::to_string(parts), ">= 1 and <= the grains (" + std::to_string(n) + ")",
           "a rank owns whole grains, at least one");
  std::vector<std::uint32_t> part(n, 0);
  if (parts == 1 || n == 0) return part;
  idx_t vertices = static_cast<idx_t>(n);
  idx_t constraints = 1;
  idx_t nparts = parts;
  idx_t cut = 0;
  std::vector<idx_t> xadj(g.offsets.begin(), g.offsets.end());
  std::vector<idx_t> adjncy(g.neighbours.begin(), g.neighbours.end());
  std::vector<idx_t> vwgt(g.vertex_weights.begin(), g.vertex_weights.end());
  std::vector<idx_t> adjwgt(g.edge_weights.begin(), g.edge_weights.end());
  std::vector<idx_t> result(n, 0);
  idx_t options[METIS_NOPTIONS];
  METIS_SetDefaultOptions(options);
  options[METIS_OPTION_SEED] = seed;
  options[METIS_OPTION_UFACTOR] = 30;  // 3 % imbalance of the zones at most
  options[METIS_OPTION_CONTIG] = 0;
  // METIS keeps its random state in globals (GKlib's generator, seeded from the options): two
  // partitions at once in one process would draw from each other's sequence and differ from the
  // seed's. One at a time.
  static std::mutex metis;
  const std::lock_guard<std::mutex> lock(metis);
  // k-way needs an edge; a graph with none (grains that touch nothing) is cut by recursion.
  const int rc = adjncy.empty()
                     ? METIS_PartGraphRecursive(&vertices, &constraints, xadj.data(), adjncy.data(),
                                                vwgt.data(), nullptr, nullptr, &nparts, nullptr,
                                                nullptr, options, &cut, result.data())
                     : METIS_PartGraphKway(&vertices, &constraints, xadj.data(), adjncy.data(),
                                           vwgt.data(), nullptr, adjwgt.data(), &nparts, nullptr,
                                           nullptr, options, &cut, result.data());
  if (rc != METIS_OK)
    throw std::runtime_error("METIS could not partition the grain graph (code " +
                             std::to_string(rc) + ")");
  for (std::size_t k = 0; k < n; ++k) part[k] = static_cast<std::uint32_t>(result[k]);
  return part;
}

Decomposition decompose(const model::Model& m, const std::vector<std::uint32_t>& part, int parts) {
  const std::size_t n = grain_count(m);
  if (part.size() != n)
    refuse("part", std::to_string(part.size()), std::to_string(n) + " (one per grain)",
           "a part for every grain");
  if (parts < 1) refuse("parts", std::to_string(parts), ">= 1", "at least one rank");
  for (const std::uint32_t p : part) {
    if (p >= static_cast<std::uint32_t>(parts))
      refuse("part", std::to_string(p), "< " + std::to_string(parts), "a rank that exists");
  }
  Decomposition d;
  d.ranks.resize(static_cast<std::size_t>(parts));
  auto rank_of_point = [&](std::uint32_t p) { return part[m.points.grain[p]]; };
  for (std::size_t k = 0; k < n; ++k) {
    RankLoad& r = d.ranks[part[k]];
    ++r.grains;
    r.zones += m.grains.zone_offsets[k + 1] - m.grains.zone_offsets[k];
    r.grid_points += m.grains.point_offsets[k + 1] - m.grains.point_offsets[k];
  }
  // Ghosts by (rank, owner of the ghost): the set of points each rank reads from each other one,
  // and the sub-contacts whose forces it sends back to each (Solver::distribute's halo).
  std::vector<std::map<std::uint32_t, std::set<std::uint32_t>>> ghosts(d.ranks.size());
  std::vector<std::map<std::uint32_t, std::size_t>> reverse(d.ranks.size());
  const auto& c = m.contacts;
  for (std::size_t i = 0; i < c.a.size(); ++i) {
    const std::uint32_t owner = rank_of_point(c.a[i]);
    ++d.ranks[owner].sub_contacts;
    bool cut = false;
    for (const std::uint32_t b : {c.b0[i], c.b1[i], c.b2[i]}) {
      if (b == model::invalid_id) continue;
      const std::uint32_t other = rank_of_point(b);
      if (other == owner) continue;
      ghosts[owner][other].insert(b);
      if (!cut) ++reverse[owner][other];
      cut = true;
    }
    d.cut_sub_contacts += cut ? 1 : 0;
  }
  // A face's normal reads the side-B corners of its triangles too (its owner: its side A's).
  const auto& cf = m.contact_faces;
  for (std::size_t f = 0; f < cf.size(); ++f) {
    if (cf.triangle_offsets[f + 1] == cf.triangle_offsets[f]) continue;
    const std::uint32_t first = cf.triangle_offsets[f];
    const std::uint32_t owner = cf.contact_offsets[f + 1] > cf.contact_offsets[f]
                                    ? rank_of_point(c.a[cf.contact_offsets[f]])
                                    : rank_of_point(cf.a0[first]);
    for (std::uint32_t k = first; k < cf.triangle_offsets[f + 1]; ++k) {
      for (const std::uint32_t b : {cf.b0[k], cf.b1[k], cf.b2[k]}) {
        const std::uint32_t other = rank_of_point(b);
        if (other != owner) ghosts[owner][other].insert(b);
      }
    }
  }
  const double total_zones = static_cast<double>(m.zones.grain.size());
  const double model_bytes = static_cast<double>(m.bytes());
  std::vector<std::set<std::uint32_t>> partners(d.ranks.size());
  for (std::size_t r = 0; r < d.ranks.size(); ++r) {
    for (const auto& [other, points] : ghosts[r]) {
      d.ranks[r].ghost_points += points.size();
      d.ranks[other].shared_points += points.size();
      // Forward: r receives the ghosts' state from `other`.
      d.ranks[r].bytes_received += points.size() * forward_bytes_per_point;
      d.ranks[other].bytes_sent += points.size() * forward_bytes_per_point;
      d.halo_bytes += points.size() * forward_bytes_per_point;
      partners[r].insert(other);
      partners[other].insert(static_cast<std::uint32_t>(r));
    }
    for (const auto& [other, count] : reverse[r]) {
      // Reverse: r sends the forces of its sub-contacts cut by `other`'s grid points.
      d.ranks[r].remote_sub_contacts += count;
      d.ranks[r].bytes_sent += count * reverse_bytes_per_contact;
      d.ranks[other].bytes_received += count * reverse_bytes_per_contact;
      d.halo_bytes += count * reverse_bytes_per_contact;
    }
  }
  std::size_t most_zones = 0;
  for (std::size_t r = 0; r < d.ranks.size(); ++r) {
    RankLoad& x = d.ranks[r];
    x.neighbours = partners[r].size();
    d.max_neighbours = std::max(d.max_neighbours, x.neighbours);
    most_zones = std::max(most_zones, x.zones);
    x.model_bytes = static_cast<std::size_t>(
        total_zones > 0 ? model_bytes * static_cast<double>(x.zones) / total_zones : 0.0);
    x.model_bytes += x.ghost_points * forward_bytes_per_point;
  }
  const double mean_zones = total_zones / static_cast<double>(parts);
  d.zone_imbalance = mean_zones > 0 ? static_cast<double>(most_zones) / mean_zones - 1 : 0.0;
  return d;
}

}  // namespace gbm::partition
