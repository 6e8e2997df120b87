/// @file active_set.cpp
/// The local relaxation's active set: which grains cycle, grown and shrunk after each measuring
/// cycle (Solver::set_local; docs/corrosion.md, "Local relaxation").

#include "engine/solver/solver_impl.hpp"

#include <cmath>

namespace gbm::solver {

using namespace detail;

void Solver::Impl::setup_local() {
  const std::size_t ng = m.grains.size();
  const auto& cf = m.contact_faces;
  const std::size_t nf = cf.size();
  face_grain_a.assign(nf, model::invalid_id);
  face_grain_b.assign(nf, model::invalid_id);
  std::vector<std::vector<std::uint32_t>> adjacent(ng);
  for (std::size_t f = 0; f < nf; ++f) {
    std::uint32_t a = model::invalid_id, b = model::invalid_id;
    if (cf.contact_offsets[f + 1] > cf.contact_offsets[f]) {
      const std::uint32_t i = cf.contact_offsets[f];
      a = m.points.grain[m.contacts.a[i]];
      b = m.points.grain[m.contacts.b0[i]];
    } else if (cf.triangle_offsets[f + 1] > cf.triangle_offsets[f]) {
      const std::uint32_t t = cf.triangle_offsets[f];
      a = m.points.grain[cf.a0[t]];
      b = m.points.grain[cf.b0[t]];
    }
    face_grain_a[f] = a;
    face_grain_b[f] = b;
    if (a != model::invalid_id && b != model::invalid_id && a != b) {
      adjacent[a].push_back(b);
      adjacent[b].push_back(a);
    }
  }
  neighbour_offsets.assign(1, 0);
  neighbours.clear();
  for (auto& list : adjacent) {
    std::sort(list.begin(), list.end());
    list.erase(std::unique(list.begin(), list.end()), list.end());
    neighbours.insert(neighbours.end(), list.begin(), list.end());
    neighbour_offsets.push_back(static_cast<std::uint32_t>(neighbours.size()));
  }
}

void Solver::Impl::set_whole() {
  local_now = false;
  grain_active.assign(m.grains.size(), 1);
  point_blocks.assign(block_count(m.points.size()), kernels::PointSummary{});
  if (dist) distributed_runs();
}

void Solver::Impl::update_active() {
  const std::size_t ng = m.grains.size();
  const auto& p = m.points;
  const auto& po = m.grains.point_offsets;
  const auto& zo = m.grains.zone_offsets;
  // Out of balance: a grid point whose unbalanced force (stored by this measuring cycle for
  // every grid point) is above wake_ratio x the mean applied force.
  const double threshold = local.wake_ratio * mean_applied;
  const double threshold2 = threshold * threshold;
  std::vector<std::uint8_t> next(ng, 0);
  std::vector<std::uint32_t> frontier, grown;
  for (std::size_t g = 0; g < ng; ++g) {
    for (std::uint32_t i = po[g]; i < po[g + 1]; ++i) {
      if (p.fx[i] * p.fx[i] + p.fy[i] * p.fy[i] + p.fz[i] * p.fz[i] > threshold2) {
        next[g] = 1;
        frontier.push_back(static_cast<std::uint32_t>(g));
        break;
      }
    }
  }
  for (int layer = 0; layer < local.ring; ++layer) {
    grown.clear();
    for (const std::uint32_t g : frontier) {
      for (std::uint32_t k = neighbour_offsets[g]; k < neighbour_offsets[g + 1]; ++k) {
        const std::uint32_t n = neighbours[k];
        if (!next[n]) {
          next[n] = 1;
          grown.push_back(n);
        }
      }
    }
    frontier.swap(grown);
  }
  // A grid point driven at a nonzero velocity (a moving platen) keeps its grain cycling.
  const std::uint8_t by_velocity = static_cast<std::uint8_t>(Drive::velocity);
  for (std::size_t i = 0; i < p.size(); ++i) {
    if ((drive_x[i] == by_velocity && drive_vx[i] != 0.0) ||
        (drive_y[i] == by_velocity && drive_vy[i] != 0.0) ||
        (drive_z[i] == by_velocity && drive_vz[i] != 0.0))
      next[p.grain[i]] = 1;
  }
  std::size_t zones = 0;
  for (std::size_t g = 0; g < ng; ++g)
    if (next[g]) zones += zo[g + 1] - zo[g];
  local_stats.last_active_zones = zones;
  local_stats.largest_active_zones = std::max(local_stats.largest_active_zones, zones);
  if (static_cast<double>(zones) >= local.full_fraction * static_cast<double>(m.zones.size())) {
    // Too much of the model is moving for the lists to pay: whole-model cycles (the grains at
    // rest join with increments of 0).
    set_whole();
    return;
  }
  // A grain that leaves the set comes to rest at the state its zones and sub-contacts were last
  // computed from: this cycle's step undone.
  for (std::size_t g = 0; g < ng; ++g) {
    if (!grain_active[g] || next[g]) continue;
    for (std::uint32_t i = po[g]; i < po[g + 1]; ++i) {
      m.points.x[i] -= dux[i];
      m.points.y[i] -= duy[i];
      m.points.z[i] -= duz[i];
      dux[i] = duy[i] = duz[i] = 0.0;
      m.points.vx[i] = m.points.vy[i] = m.points.vz[i] = 0.0;
    }
  }
  grain_active.swap(next);
  rebuild_runs();
}

void Solver::Impl::rebuild_runs() {
  const std::size_t ng = m.grains.size();
  const auto& po = m.grains.point_offsets;
  const auto& zo = m.grains.zone_offsets;
  std::vector<std::uint32_t> active, idle, faces;
  for (std::size_t g = 0; g < ng; ++g)
    (grain_active[g] ? active : idle).push_back(static_cast<std::uint32_t>(g));
  for (std::size_t f = 0; f < face_grain_a.size(); ++f) {
    const std::uint32_t a = face_grain_a[f], b = face_grain_b[f];
    if ((a != model::invalid_id && grain_active[a]) || (b != model::invalid_id && grain_active[b]))
      faces.push_back(static_cast<std::uint32_t>(f));
  }
  active_grains = make_runs(active, zo);
  idle_grains = make_runs(idle, po);
  active_faces = make_runs(faces, m.contact_faces.contact_offsets);
  local_zone_bad.assign(active_grains.chunk_count(), 0);
  local_face_event.assign(active_faces.chunk_count(), 0);
  point_blocks.assign(active_grains.chunk_count() + idle_grains.chunk_count(),
                      kernels::PointSummary{});
  local_now = true;
  if (dist) distributed_runs();
}

}  // namespace gbm::solver
