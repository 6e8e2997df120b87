/// @file contact_search.cpp
/// Broad phase over grain boxes, vertex-to-triangle narrow phase, retirement of far-open
/// sub-contacts (see contact_search.hpp).

#include "engine/solver/contact_search.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>
#include <utility>

#include "engine/core/diagnostics.hpp"
#include "engine/solver/tbb_executor.hpp"
#include "kernels/proximity.hpp"

namespace gbm::solver {

namespace {

/// The search's parallel loops run on TBB (in the solver's arena when the solver calls them).
const detail::TbbExecutor executor;

std::string number(double value) {
  std::ostringstream s;
  s << value;
  return s.str();
}

/// Key of a (grid point, grain) coupling.
std::uint64_t coupling_key(std::uint32_t point, std::uint32_t grain) {
  return (static_cast<std::uint64_t>(point) << 32) | grain;
}

/// Key of a grain pair g < h.
std::uint64_t pair_key(std::uint32_t g, std::uint32_t h) {
  return (static_cast<std::uint64_t>(g) << 32) | h;
}

Eigen::Vector3d position(const model::GridPointStore& p, std::uint32_t i) {
  return {p.x[i], p.y[i], p.z[i]};
}

/// Applies `visit` to every column of the sub-contact store.
template <class Visit>
void for_each_column(model::SubContactStore& c, Visit&& visit) {
  visit(c.a);
  visit(c.b0);
  visit(c.b1);
  visit(c.b2);
  visit(c.w0);
  visit(c.w1);
  visit(c.w2);
  visit(c.area);
  visit(c.nx);
  visit(c.ny);
  visit(c.nz);
  visit(c.sn);
  visit(c.tx);
  visit(c.ty);
  visit(c.tz);
  visit(c.gap);
  visit(c.tensile_strength);
  visit(c.cohesion);
  visit(c.tan_friction);
  visit(c.tan_residual);
  visit(c.tensile_strength0);
  visit(c.cohesion0);
  visit(c.state);
  visit(c.failure_cycle);
  visit(c.failure_time);
  visit(c.failure_real_time);
  visit(c.face);
  if (!c.kn.empty()) {  // the springs of a specimen of minerals or sub-grains
    visit(c.kn);
    visit(c.ks);
  }
}

}  // namespace

// ------------------------------------------------------------------------------------------------
// Construction

ContactSearch::ContactSearch(const model::Model& m, const geometry::Mesh& mesh, double skin,
                             double gap, Retirement retirement)
    : skin_(skin), gap_(gap), retirement_(retirement), point_count_(m.points.size()) {
  std::vector<Diagnostic> d;
  if (!(skin > 0.0) || !std::isfinite(skin)) {
    d.push_back(Diagnostic{"", 0, 0, "contact_search.skin", number(skin), "m (length)",
                           "> 0 and finite", "the skin distance must be positive"});
  }
  if (!(gap >= 0.0) || !std::isfinite(gap) || (skin > 0.0 && gap > 2.0 * skin)) {
    d.push_back(Diagnostic{"", 0, 0, "contact_search.gap", number(gap), "m (length)",
                           ">= 0 and <= 2 x skin",
                           "the detection gap must not exceed the retirement gap 2 x skin"});
  }
  const std::size_t ng = m.grains.size();
  if (mesh.points.size() != m.points.size() || mesh.grain_count() != ng ||
      mesh.point_grain != m.points.grain) {
    d.push_back(Diagnostic{"", 0, 0, "mesh", "", "", "",
                           "the mesh's grid points and grains are not the model's"});
  }
  if (!d.empty()) throw InputError(std::move(d));

  // Surface triangles per grain, CCW seen from outside their grain, in face order.
  struct Owned {
    std::uint32_t grain;
    std::array<std::uint32_t, 3> corners;
  };
  std::vector<Owned> owned;
  owned.reserve(2 * mesh.front_triangles.size());
  for (std::size_t k = 0; k < mesh.front_triangles.size(); ++k) {
    const auto& front = mesh.front_triangles[k];
    owned.push_back({mesh.point_grain[front[0]], front});
    const auto& back = mesh.back_triangles[k];
    if (back[0] != geometry::invalid_point)
      owned.push_back({mesh.point_grain[back[0]], {back[0], back[2], back[1]}});
  }
  std::stable_sort(owned.begin(), owned.end(),
                   [](const Owned& l, const Owned& r) { return l.grain < r.grain; });
  triangle_offsets_.assign(ng + 1, 0);
  for (const Owned& t : owned) {
    ++triangle_offsets_[t.grain + 1];
    triangle_a_.push_back(t.corners[0]);
    triangle_b_.push_back(t.corners[1]);
    triangle_c_.push_back(t.corners[2]);
  }
  for (std::size_t g = 0; g < ng; ++g) triangle_offsets_[g + 1] += triangle_offsets_[g];

  // Surface grid points and their tributary areas.
  tributary_area_.assign(m.points.size(), 0.0);
  surface_offsets_.assign(ng + 1, 0);
  std::vector<std::uint32_t> corners;
  for (std::size_t g = 0; g < ng; ++g) {
    corners.clear();
    for (std::uint32_t t = triangle_offsets_[g]; t < triangle_offsets_[g + 1]; ++t) {
      const std::array<std::uint32_t, 3> tri{triangle_a_[t], triangle_b_[t], triangle_c_[t]};
      const double area = 0.5 * (mesh.points[tri[1]] - mesh.points[tri[0]])
                                    .cross(mesh.points[tri[2]] - mesh.points[tri[0]])
                                    .norm();
      for (const std::uint32_t corner : tri) {
        tributary_area_[corner] += area / 3.0;
        corners.push_back(corner);
      }
    }
    std::sort(corners.begin(), corners.end());
    corners.erase(std::unique(corners.begin(), corners.end()), corners.end());
    surface_points_.insert(surface_points_.end(), corners.begin(), corners.end());
    surface_offsets_[g + 1] = static_cast<std::uint32_t>(surface_points_.size());
  }

  // Surface triangles around every grid point, ascending.
  point_triangle_offsets_.assign(m.points.size() + 1, 0);
  for (const auto* column : {&triangle_a_, &triangle_b_, &triangle_c_}) {
    for (const std::uint32_t p : *column) ++point_triangle_offsets_[p + 1];
  }
  for (std::size_t p = 0; p < m.points.size(); ++p)
    point_triangle_offsets_[p + 1] += point_triangle_offsets_[p];
  point_triangles_.assign(point_triangle_offsets_.back(), 0);
  std::vector<std::uint32_t> fill(point_triangle_offsets_.begin(),
                                  point_triangle_offsets_.end() - 1);
  for (std::uint32_t t = 0; t < triangle_a_.size(); ++t) {
    for (const std::uint32_t p : {triangle_a_[t], triangle_b_[t], triangle_c_[t]})
      point_triangles_[fill[p]++] = t;
  }

  last_x_ = m.points.x;
  last_y_ = m.points.y;
  last_z_ = m.points.z;
}

double ContactSearch::facing_area(const model::Model& m, std::uint32_t p,
                                  const Eigen::Vector3d& n) const {
  double sum = 0.0;
  for (std::uint32_t k = point_triangle_offsets_[p]; k < point_triangle_offsets_[p + 1]; ++k) {
    const std::uint32_t t = point_triangles_[k];
    const Eigen::Vector3d a = position(m.points, triangle_a_[t]);
    const double projected = 0.5 * (position(m.points, triangle_b_[t]) - a)
                                       .cross(position(m.points, triangle_c_[t]) - a)
                                       .dot(n);
    if (projected > 0.0) sum += projected;
  }
  return sum / 3.0;
}

std::span<const std::uint32_t> ContactSearch::surface_points(std::size_t g) const {
  return {surface_points_.data() + surface_offsets_[g],
          surface_offsets_[g + 1] - surface_offsets_[g]};
}

std::size_t ContactSearch::surface_triangle_count(std::size_t g) const {
  return triangle_offsets_[g + 1] - triangle_offsets_[g];
}

// ------------------------------------------------------------------------------------------------
// Trigger

bool ContactSearch::needed(const model::Model& m) const {
  const auto& p = m.points;
  if (p.size() != last_x_.size()) return true;
  const double limit2 = 0.25 * skin_ * skin_;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double dx = p.x[i] - last_x_[i];
    const double dy = p.y[i] - last_y_[i];
    const double dz = p.z[i] - last_z_[i];
    if (dx * dx + dy * dy + dz * dz > limit2) return true;
  }
  return false;
}

double ContactSearch::largest_displacement(const model::Model& m) const {
  const auto& p = m.points;
  double largest2 = 0.0;
  for (std::size_t i = 0; i < std::min(p.size(), last_x_.size()); ++i) {
    const double dx = p.x[i] - last_x_[i];
    const double dy = p.y[i] - last_y_[i];
    const double dz = p.z[i] - last_z_[i];
    largest2 = std::max(largest2, dx * dx + dy * dy + dz * dz);
  }
  return std::sqrt(largest2);
}

// ------------------------------------------------------------------------------------------------
// Search

SearchResult ContactSearch::search(model::Model& m) {
  if (m.points.size() != point_count_ || m.grains.size() + 1 != triangle_offsets_.size()) {
    throw InputError(Diagnostic{"", 0, 0, "model", std::to_string(m.points.size()), "", "",
                                "the model's grid points are not those of the searched mesh"});
  }
  SearchResult result;
  retire(m, result);
  make_boxes(m);

  // Couplings that already exist, per grid point (CSR): side A to B's grain, side-B points with a
  // positive weight to A's grain.
  const auto& existing = m.contacts;
  const auto& grain = m.points.grain;
  auto each_coupling = [&](auto&& visit) {
    const auto& c = existing;
    for (std::size_t i = 0; i < c.size(); ++i) {
      const std::uint32_t grain_a = grain[c.a[i]];
      visit(c.a[i], grain[c.b0[i]]);
      if (c.w0[i] > 0.0) visit(c.b0[i], grain_a);
      if (c.b1[i] != model::invalid_id && c.w1[i] > 0.0) visit(c.b1[i], grain_a);
      if (c.b2[i] != model::invalid_id && c.w2[i] > 0.0) visit(c.b2[i], grain_a);
    }
  };
  coupled_offsets_.assign(point_count_ + 1, 0);
  each_coupling([&](std::uint32_t point, std::uint32_t) { ++coupled_offsets_[point + 1]; });
  for (std::size_t i = 0; i < point_count_; ++i) coupled_offsets_[i + 1] += coupled_offsets_[i];
  coupled_grains_.resize(coupled_offsets_.back());
  coupled_fill_.assign(coupled_offsets_.begin(), coupled_offsets_.end() - 1);
  each_coupling([&](std::uint32_t point, std::uint32_t other) {
    coupled_grains_[coupled_fill_[point]++] = other;
  });

  // Narrow phase over the pairs whose inflated boxes overlap. A pair (g, h) only makes couplings
  // of g's points to h and of h's points to g, so pairs are independent: they run in parallel,
  // in fixed chunks, each chunk collecting its new sub-contacts, and the chunks are appended in
  // pair order. The result is the serial one at any thread count.
  const std::vector<std::uint64_t> pairs = overlapping_pairs();
  result.pairs_tested = pairs.size();
  constexpr std::size_t pairs_per_chunk = 64;
  const std::size_t chunks = (pairs.size() + pairs_per_chunk - 1) / pairs_per_chunk;
  std::vector<std::vector<NewContact>> made(chunks);
  parallel::for_blocks(executor, 0, pairs.size(), pairs_per_chunk,
                       [&](std::size_t chunk, std::size_t first, std::size_t last) {
                         std::vector<std::uint64_t> added;
                         std::vector<NearTriangle> near;
                         for (std::size_t k = first; k < last; ++k) {
                           const auto g = static_cast<std::uint32_t>(pairs[k] >> 32);
                           const auto h = static_cast<std::uint32_t>(pairs[k] & 0xffffffffu);
                           added.clear();
                           narrow_phase(m, g, h, added, near, made[chunk]);
                           narrow_phase(m, h, g, added, near, made[chunk]);
                         }
                       });
  auto& c = m.contacts;
  const double tan_residual = std::tan(m.material.contact.residual_friction);
  for (const auto& chunk : made) {
    for (const NewContact& n : chunk) {
      c.a.push_back(n.a);
      c.b0.push_back(n.b[0]);
      c.b1.push_back(n.b[1]);
      c.b2.push_back(n.b[2]);
      c.w0.push_back(n.w[0]);
      c.w1.push_back(n.w[1]);
      c.w2.push_back(n.w[2]);
      c.area.push_back(n.area);
      c.nx.push_back(n.normal[0]);
      c.ny.push_back(n.normal[1]);
      c.nz.push_back(n.normal[2]);
      c.sn.push_back(0.0);
      c.tx.push_back(0.0);
      c.ty.push_back(0.0);
      c.tz.push_back(0.0);
      c.gap.push_back(n.gap);
      c.tensile_strength.push_back(0.0);
      c.cohesion.push_back(0.0);
      if (!c.kn.empty()) {
        // A specimen of minerals or sub-grains: the springs and residual friction of the kind of
        // interface the two blocks make.
        const model::Interface f = m.pair_material(m.points.grain[n.a], m.points.grain[n.b[0]]);
        c.kn.push_back(f.normal_stiffness);
        c.ks.push_back(f.shear_stiffness);
        c.tan_friction.push_back(std::tan(f.residual_friction));
        c.tan_residual.push_back(std::tan(f.residual_friction));
      } else {
        c.tan_friction.push_back(tan_residual);
        c.tan_residual.push_back(tan_residual);
      }
      c.tensile_strength0.push_back(0.0);
      c.cohesion0.push_back(0.0);
      c.state.push_back(model::ContactState::unbonded);
      c.failure_cycle.push_back(-1);
      c.failure_time.push_back(std::nan(""));
      c.failure_real_time.push_back(std::nan(""));
      c.face.push_back(model::invalid_id);
      ++result.created;
    }
  }

  if (result.created > 0 || result.retired > 0) m.rebuild_gather();
  last_x_ = m.points.x;
  last_y_ = m.points.y;
  last_z_ = m.points.z;
  return result;
}

void ContactSearch::retire(model::Model& m, SearchResult& result) {
  auto& c = m.contacts;
  const auto& p = m.points;
  const std::size_t nc = c.size();
  const double limit = 2.0 * skin_;
  std::vector<std::uint8_t> keep(nc, 1);
  std::size_t removed = 0;
  for (std::size_t i = 0; i < nc; ++i) {
    if (c.state[i] == model::ContactState::intact) continue;
    if (retirement_ == Retirement::search_made && c.face[i] != model::invalid_id) continue;
    if (c.sn[i] != 0.0) continue;
    Eigen::Vector3d target = c.w0[i] * position(p, c.b0[i]);
    if (c.b1[i] != model::invalid_id) target += c.w1[i] * position(p, c.b1[i]);
    if (c.b2[i] != model::invalid_id) target += c.w2[i] * position(p, c.b2[i]);
    const std::array<double, 3> n = m.contact_normal(i);
    const Eigen::Vector3d normal(n[0], n[1], n[2]);
    if ((target - position(p, c.a[i])).dot(normal) > limit) {
      keep[i] = 0;
      ++removed;
    }
  }

  // Old id -> new id, and the number kept before every old id (for the face ranges).
  contact_map_.assign(nc, model::invalid_id);
  std::vector<std::uint32_t> kept_before(nc + 1, 0);
  for (std::size_t i = 0; i < nc; ++i) {
    kept_before[i + 1] = kept_before[i] + keep[i];
    if (keep[i]) contact_map_[i] = kept_before[i];
  }
  result.retired = removed;
  if (removed == 0) return;

  for_each_column(c, [&](auto& column) {
    std::size_t j = 0;
    for (std::size_t i = 0; i < nc; ++i) {
      if (keep[i]) column[j++] = column[i];
    }
    column.resize(j);
  });
  for (auto& offset : m.contact_faces.contact_offsets) offset = kept_before[offset];
}

void ContactSearch::make_boxes(const model::Model& m) {
  const std::size_t ng = m.grains.size();
  box_lo_.assign(ng, Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()));
  box_hi_.assign(ng, Eigen::Vector3d::Constant(-std::numeric_limits<double>::infinity()));
  surface_positions_.resize(surface_points_.size());
  parallel::for_blocks(executor, 0, ng, 256, [&](std::size_t, std::size_t first, std::size_t last) {
    for (std::size_t g = first; g < last; ++g) {
      for (std::uint32_t k = surface_offsets_[g]; k < surface_offsets_[g + 1]; ++k) {
        const Eigen::Vector3d x = position(m.points, surface_points_[k]);
        surface_positions_[k] = x;
        box_lo_[g] = box_lo_[g].cwiseMin(x);
        box_hi_[g] = box_hi_[g].cwiseMax(x);
      }
    }
  });
}

std::vector<std::uint64_t> ContactSearch::overlapping_pairs() const {
  // Inflated boxes; a grid of cell edge = the largest inflated extent, anchored at the lowest
  // inflated corner.
  const std::size_t ng = box_lo_.size();
  const Eigen::Vector3d inflate = Eigen::Vector3d::Constant(skin_);
  std::vector<Eigen::Vector3d> lo(ng), hi(ng);
  Eigen::Vector3d origin = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  double cell = 0.0;
  for (std::size_t g = 0; g < ng; ++g) {
    lo[g] = box_lo_[g] - inflate;
    hi[g] = box_hi_[g] + inflate;
    if (surface_offsets_[g] == surface_offsets_[g + 1]) continue;
    origin = origin.cwiseMin(lo[g]);
    cell = std::max(cell, (hi[g] - lo[g]).maxCoeff());
  }

  // Every cell a box touches, sorted by hash then grain.
  struct Entry {
    std::uint64_t hash;
    std::uint32_t grain;
    std::array<std::int64_t, 3> key;
  };
  std::vector<Entry> entries;
  entries.reserve(8 * ng);
  for (std::size_t g = 0; g < ng; ++g) {
    if (surface_offsets_[g] == surface_offsets_[g + 1]) continue;
    const auto first = kernels::cell_key(lo[g], origin, cell);
    const auto last = kernels::cell_key(hi[g], origin, cell);
    for (std::int64_t i = first[0]; i <= last[0]; ++i) {
      for (std::int64_t j = first[1]; j <= last[1]; ++j) {
        for (std::int64_t k = first[2]; k <= last[2]; ++k) {
          const std::array<std::int64_t, 3> key{i, j, k};
          entries.push_back({kernels::cell_hash(key), static_cast<std::uint32_t>(g), key});
        }
      }
    }
  }
  std::sort(entries.begin(), entries.end(), [](const Entry& l, const Entry& r) {
    return l.hash != r.hash ? l.hash < r.hash : l.grain < r.grain;
  });

  // Two grains of one cell whose boxes overlap make a pair, reported only by the cell that holds
  // the larger of their low corners (both boxes touch it), so each pair comes once.
  std::vector<std::uint64_t> pairs;
  for (std::size_t begin = 0; begin < entries.size();) {
    std::size_t end = begin + 1;
    while (end < entries.size() && entries[end].hash == entries[begin].hash) ++end;
    for (std::size_t i = begin; i < end; ++i) {
      for (std::size_t j = i + 1; j < end; ++j) {
        const Entry& a = entries[i];
        const Entry& b = entries[j];
        if (a.key != b.key || a.grain == b.grain) continue;  // a hash collision, or one grain
        if (!kernels::boxes_overlap(lo[a.grain], hi[a.grain], lo[b.grain], hi[b.grain], 0.0))
          continue;
        if (kernels::cell_key(lo[a.grain].cwiseMax(lo[b.grain]), origin, cell) != a.key) continue;
        pairs.push_back(pair_key(a.grain, b.grain));
      }
    }
    begin = end;
  }
  std::sort(pairs.begin(), pairs.end());
  return pairs;
}

void ContactSearch::narrow_phase(const model::Model& m, std::uint32_t g, std::uint32_t h,
                                 std::vector<std::uint64_t>& added, std::vector<NearTriangle>& near,
                                 std::vector<NewContact>& made) const {
  const auto& p = m.points;
  const Eigen::Vector3d reach = Eigen::Vector3d::Constant(gap_);
  const Eigen::Vector3d lo = box_lo_[h] - reach;
  const Eigen::Vector3d hi = box_hi_[h] + reach;
  const double deepest = -(skin_ + gap_);

  // Triangles of h whose box, grown by skin + gap, reaches g's box: the only ones a point of g
  // can qualify for (|d| <= skin + gap and a projection inside). Listed when first needed.
  const Eigen::Vector3d slack = Eigen::Vector3d::Constant(skin_ + gap_);
  bool listed = false;
  auto list_triangles = [&] {
    near.clear();
    for (std::uint32_t t = triangle_offsets_[h]; t < triangle_offsets_[h + 1]; ++t) {
      const Eigen::Vector3d corner_a = position(p, triangle_a_[t]);
      const Eigen::Vector3d corner_b = position(p, triangle_b_[t]);
      const Eigen::Vector3d corner_c = position(p, triangle_c_[t]);
      const Eigen::Vector3d tri_lo = corner_a.cwiseMin(corner_b).cwiseMin(corner_c) - slack;
      const Eigen::Vector3d tri_hi = corner_a.cwiseMax(corner_b).cwiseMax(corner_c) + slack;
      if (kernels::boxes_overlap(tri_lo, tri_hi, box_lo_[g], box_hi_[g], 0.0))
        near.push_back({t, tri_lo, tri_hi});
    }
    listed = true;
  };

  for (std::uint32_t k = surface_offsets_[g]; k < surface_offsets_[g + 1]; ++k) {
    const Eigen::Vector3d& x = surface_positions_[k];
    if (!kernels::boxes_overlap(x, x, lo, hi, 0.0)) continue;
    const std::uint32_t point = surface_points_[k];
    const std::uint64_t key = coupling_key(point, h);
    const auto first = coupled_grains_.begin() + coupled_offsets_[point];
    const auto last = coupled_grains_.begin() + coupled_offsets_[point + 1];
    if (std::find(first, last, h) != last ||
        std::find(added.begin(), added.end(), key) != added.end()) {
      continue;
    }
    if (!listed) list_triangles();

    // The qualifying triangle of h with the largest signed distance that some of p's surface
    // faces, the first on ties.
    std::uint32_t best = model::invalid_id;
    double best_distance = -std::numeric_limits<double>::infinity();
    double area = 0.0;
    Eigen::Vector3d best_weights = Eigen::Vector3d::Zero();
    Eigen::Vector3d normal = Eigen::Vector3d::Zero();
    for (const NearTriangle& candidate : near) {
      if (!kernels::boxes_overlap(x, x, candidate.lo, candidate.hi, 0.0)) continue;
      const std::uint32_t t = candidate.triangle;
      const Eigen::Vector3d corner_a = position(p, triangle_a_[t]);
      const Eigen::Vector3d corner_b = position(p, triangle_b_[t]);
      const Eigen::Vector3d corner_c = position(p, triangle_c_[t]);
      Eigen::Vector3d weights;
      double distance = 0.0;
      if (!kernels::project_point_triangle(x, corner_a, corner_b, corner_c, weights, distance))
        continue;
      if (distance > gap_ || distance < deepest || !(distance > best_distance)) continue;
      const Eigen::Vector3d n = -(corner_b - corner_a).cross(corner_c - corner_a).normalized();
      const double facing = facing_area(m, point, n);
      if (!(facing > 0.0)) continue;
      best = t;
      best_distance = distance;
      best_weights = weights;
      normal = n;
      area = facing;
    }
    if (best == model::invalid_id) continue;
    const std::array<std::uint32_t, 3> corners{triangle_a_[best], triangle_b_[best],
                                               triangle_c_[best]};

    // Clean weights: tiny and slightly negative ones to 0, the rest summing to 1.
    for (int j = 0; j < 3; ++j) {
      if (best_weights[j] < kernels::projection_tolerance) best_weights[j] = 0.0;
    }
    best_weights /= best_weights.sum();

    made.push_back({point,
                    corners,
                    {best_weights[0], best_weights[1], best_weights[2]},
                    area,
                    {normal.x(), normal.y(), normal.z()},
                    std::max(best_distance, 0.0)});

    added.push_back(key);
    for (int j = 0; j < 3; ++j) {
      if (best_weights[j] > 0.0) added.push_back(coupling_key(corners[j], g));
    }
  }
}

// ------------------------------------------------------------------------------------------------
// Normals of search-made sub-contacts

void ContactSearch::update_normals(model::Model& m, std::size_t first) const {
  const auto& p = m.points;
  auto& c = m.contacts;
  for (std::size_t i = first; i < c.size(); ++i) {
    if (c.face[i] != model::invalid_id || c.b1[i] == model::invalid_id ||
        c.b2[i] == model::invalid_id) {
      continue;
    }
    const Eigen::Vector3d a = position(p, c.b0[i]);
    const Eigen::Vector3d cross = (position(p, c.b1[i]) - a).cross(position(p, c.b2[i]) - a);
    const double norm = cross.norm();
    if (!(norm > 0.0)) continue;
    c.nx[i] = -cross.x() / norm;
    c.ny[i] = -cross.y() / norm;
    c.nz[i] = -cross.z() / norm;
  }
}

}  // namespace gbm::solver
