/// @file distributed.cpp
/// The cycle spread over ranks (Solver::distribute; docs/scaling.md, "One model across
/// processes"). Every rank holds the whole model under global ids and cycles its own share:
/// the zones and grid points of its grains and the sub-contacts of the faces whose side-A grain
/// it owns. The halo goes through the Communicator: forward, the positions and increments of the
/// grid points that other ranks' sub-contacts read; reverse, the forces of the sub-contacts whose
/// side-B grid points another rank owns, which that rank gathers in its fixed order. Every item
/// is computed by one rank from the inputs a single process would give it, and the sums of a
/// measuring cycle are taken again from the gathered per-point columns in the single process's
/// order (kernels::measure_summary), so the results are the same bits.

#include "engine/solver/solver_impl.hpp"

#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>

namespace gbm::solver {

using namespace detail;

namespace {

/// Wall time into `total` while in scope.
struct Clock {
  double& total;
  std::chrono::steady_clock::time_point t0 = std::chrono::steady_clock::now();
  explicit Clock(double& t) : total(t) {}
  ~Clock() {
    total += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
};

void refuse(bool ok, const std::string& key, const std::string& value, const std::string& range,
            const std::string& message) {
  if (!ok) throw InputError(Diagnostic{"", 0, 0, key, value, "", range, message});
}

/// Items of every rank, ascending within a rank: ids[owner[i] = r] concatenated in rank order.
void owned_lists(const std::vector<int>& owner, int ranks, std::vector<std::uint32_t>& ids,
                 std::vector<int>& counts) {
  counts.assign(static_cast<std::size_t>(ranks), 0);
  for (const int r : owner) ++counts[static_cast<std::size_t>(r)];
  std::vector<int> next(static_cast<std::size_t>(ranks), 0);
  for (int r = 1; r < ranks; ++r) next[r] = next[r - 1] + counts[r - 1];
  ids.assign(owner.size(), 0);
  for (std::size_t i = 0; i < owner.size(); ++i)
    ids[static_cast<std::size_t>(next[owner[i]]++)] = static_cast<std::uint32_t>(i);
}

}  // namespace

void Solver::Impl::distribute(std::shared_ptr<Communicator> comm,
                              std::vector<std::uint32_t> grain_rank) {
  const int ranks = comm->size();
  const std::size_t ng = m.grains.size();
  refuse(grain_rank.size() == ng, "grain_rank", std::to_string(grain_rank.size()),
         std::to_string(ng) + " (a rank per grain)", "every grain needs a rank");
  for (std::size_t g = 0; g < ng; ++g) {
    refuse(grain_rank[g] < static_cast<std::uint32_t>(ranks), "grain_rank",
           std::to_string(grain_rank[g]), "0 to " + std::to_string(ranks - 1),
           "grain " + std::to_string(g) + " has a rank beyond the job's");
  }
  refuse(!search, "solver.contact_search", "true", "false with ranks",
         "contact search does not run across ranks yet");
  refuse(m.contacts.size() == twin_contacts, "model.contacts",
         std::to_string(m.contacts.size() - twin_contacts), "0 search-made sub-contacts",
         "search-made sub-contacts do not run across ranks yet");

  auto d = std::make_unique<Distributed>();
  d->comm = std::move(comm);
  d->rank = d->comm->rank();
  d->size = ranks;
  d->grain_rank = std::move(grain_rank);
  const auto& cf = m.contact_faces;
  const auto& c = m.contacts;
  const std::size_t nf = cf.size();
  const std::uint32_t me = static_cast<std::uint32_t>(d->rank);
  auto point_rank = [&](std::uint32_t p) { return d->grain_rank[m.points.grain[p]]; };
  // A face belongs to its side-A grain's rank (partition.hpp); a face with neither sub-contacts
  // nor triangles to rank 0 (nothing reads it).
  std::vector<int> face_owner(nf, 0);
  for (std::size_t f = 0; f < nf; ++f) {
    if (cf.contact_offsets[f + 1] > cf.contact_offsets[f])
      face_owner[f] = static_cast<int>(point_rank(c.a[cf.contact_offsets[f]]));
    else if (cf.triangle_offsets[f + 1] > cf.triangle_offsets[f])
      face_owner[f] = static_cast<int>(point_rank(cf.a0[cf.triangle_offsets[f]]));
  }
  // This rank's grains and faces.
  for (std::uint32_t g = 0; g < ng; ++g)
    if (d->grain_rank[g] == me) d->own_grains.push_back(g);
  for (std::uint32_t f = 0; f < nf; ++f)
    if (face_owner[f] == d->rank) d->own_faces.push_back(f);

  // The halo, from the faces: the side-B grid points (sub-contacts and triangles) of a face on
  // rank r that another rank s owns go forward from s to r; the forces of the face's
  // sub-contacts whose side-B point is on s go back from r to s.
  std::vector<std::vector<std::uint32_t>> fwd_send(ranks), fwd_recv(ranks), rev_send(ranks),
      rev_recv(ranks);
  for (std::size_t f = 0; f < nf; ++f) {
    const std::uint32_t r = static_cast<std::uint32_t>(face_owner[f]);
    auto ghost = [&](std::uint32_t p) {
      const std::uint32_t s = point_rank(p);
      if (s == r) return;
      if (r == me) fwd_recv[s].push_back(p);
      if (s == me) fwd_send[r].push_back(p);
    };
    for (std::uint32_t k = cf.triangle_offsets[f]; k < cf.triangle_offsets[f + 1]; ++k) {
      ghost(cf.b0[k]);
      ghost(cf.b1[k]);
      ghost(cf.b2[k]);
    }
    for (std::uint32_t i = cf.contact_offsets[f]; i < cf.contact_offsets[f + 1]; ++i) {
      ghost(c.b0[i]);
      const std::uint32_t s = point_rank(c.b0[i]);
      if (s == r) continue;
      if (r == me) rev_send[s].push_back(i);
      if (s == me) rev_recv[r].push_back(i);
    }
  }
  for (int r = 0; r < ranks; ++r) {
    for (auto* list : {&fwd_send[r], &fwd_recv[r]}) {
      std::sort(list->begin(), list->end());
      list->erase(std::unique(list->begin(), list->end()), list->end());
    }
    const bool neighbour = !fwd_send[r].empty() || !fwd_recv[r].empty() || !rev_send[r].empty() ||
                           !rev_recv[r].empty();
    if (r == d->rank || !neighbour) continue;
    d->neighbours.push_back(r);
    auto append = [](std::vector<std::uint32_t>& to, std::vector<int>& n,
                     const std::vector<std::uint32_t>& from) {
      to.insert(to.end(), from.begin(), from.end());
      n.push_back(static_cast<int>(from.size()));
    };
    append(d->forward_send, d->forward_send_n, fwd_send[r]);
    append(d->forward_recv, d->forward_recv_n, fwd_recv[r]);
    append(d->reverse_send, d->reverse_send_n, rev_send[r]);
    append(d->reverse_recv, d->reverse_recv_n, rev_recv[r]);
  }
  auto doubles = [](const std::vector<int>& items, int per) {
    std::vector<int> n(items);
    for (int& v : n) v *= per;
    return n;
  };
  d->forward_send_d = doubles(d->forward_send_n, 6);
  d->forward_recv_d = doubles(d->forward_recv_n, 6);
  for (const int measuring : {0, 1}) {
    d->reverse_send_d[measuring] = doubles(d->reverse_send_n, 3 + measuring);
    d->reverse_recv_d[measuring] = doubles(d->reverse_recv_n, 3 + measuring);
  }
  // Every rank's owned items, for the measuring cycles' and the state's gathering.
  std::vector<int> point_owner(m.points.size()), zone_owner(m.zones.size()),
      contact_owner(twin_contacts);
  for (std::size_t g = 0; g < ng; ++g) {
    const int r = static_cast<int>(d->grain_rank[g]);
    for (std::uint32_t p = m.grains.point_offsets[g]; p < m.grains.point_offsets[g + 1]; ++p)
      point_owner[p] = r;
    for (std::uint32_t z = m.grains.zone_offsets[g]; z < m.grains.zone_offsets[g + 1]; ++z)
      zone_owner[z] = r;
  }
  for (std::size_t f = 0; f < nf; ++f)
    for (std::uint32_t i = cf.contact_offsets[f]; i < cf.contact_offsets[f + 1]; ++i)
      contact_owner[i] = face_owner[f];
  owned_lists(point_owner, ranks, d->points, d->point_n);
  owned_lists(zone_owner, ranks, d->zones, d->zone_n);
  owned_lists(contact_owner, ranks, d->contacts, d->contact_n);
  owned_lists(face_owner, ranks, d->faces_owned, d->face_n);
  for (int r = 0; r < d->rank; ++r) d->first_contact += static_cast<std::size_t>(d->contact_n[r]);
  d->magnitude.assign(m.points.size(), 0.0);
  d->applied.assign(m.points.size(), 0.0);
  d->comm->set_neighbours(d->neighbours);
  dist = std::move(d);
  distributed_runs();
  own_pressure_points();
}

void Solver::Impl::distributed_runs() {
  Distributed& d = *dist;
  std::vector<std::uint32_t> grains, idle, faces;
  if (!local_now) {
    grains = d.own_grains;
    faces = d.own_faces;
  } else {
    // The active set is every rank's (update_active runs alike on all of them): its part here.
    for (const std::uint32_t g : d.own_grains) (grain_active[g] ? grains : idle).push_back(g);
    for (const std::uint32_t f : d.own_faces) {
      const std::uint32_t a = face_grain_a[f], b = face_grain_b[f];
      if ((a != model::invalid_id && grain_active[a]) ||
          (b != model::invalid_id && grain_active[b]))
        faces.push_back(f);
    }
  }
  d.grains = make_runs(grains, m.grains.zone_offsets);
  d.idle = make_runs(idle, m.grains.point_offsets);
  d.faces = make_runs(faces, m.contact_faces.contact_offsets);
  d.zone_bad.assign(d.grains.chunk_count(), 0);
  d.face_event.assign(d.faces.chunk_count(), 0);
  d.point_chunks.assign(d.grains.chunk_count() + d.idle.chunk_count(), kernels::PointSummary{});
}

// ---------------------------------------------------------------------------------------------
// The stages of a distributed cycle
// ---------------------------------------------------------------------------------------------

void Solver::Impl::distributed_zone_stage() {
  const kernels::ZonePassView view = zone_view(state());
  const Runs& r = dist->grains;
  const bool with_norms = measure;
  for_each_block(r.chunk_count(), [&](std::size_t b) {
    bool bad = false;
    for (std::uint32_t k = r.chunks[b]; k < r.chunks[b + 1]; ++k) {
      bad |= with_norms ? kernels::zone_pass<true>(view, r.first[k], r.last[k])
                        : kernels::zone_pass<false>(view, r.first[k], r.last[k]);
    }
    dist->zone_bad[b] = bad;
  });
}

void Solver::Impl::distributed_contact_stage() {
  const kernels::FaceContactView view = face_view(state());
  const Runs& r = dist->faces;
  const bool with_norms = measure;
  for_each_block(r.chunk_count(), [&](std::size_t b) {
    std::uint8_t any = 0;
    for (std::uint32_t k = r.chunks[b]; k < r.chunks[b + 1]; ++k) {
      any |= with_norms ? kernels::face_contact_pass<true>(view, r.first[k], r.last[k])
                        : kernels::face_contact_pass<false>(view, r.first[k], r.last[k]);
    }
    dist->face_event[b] = any;
  });
  reverse_exchange();
}

void Solver::Impl::reverse_exchange() {
  Distributed& d = *dist;
  if (d.neighbours.empty()) return;
  Clock clock(d.halo_seconds);
  // Force on side B, and on measuring cycles its magnitude (the applied force of Eq. 9).
  const int per = measure ? 4 : 3;
  d.send.resize(static_cast<std::size_t>(per) * d.reverse_send.size());
  d.recv.resize(static_cast<std::size_t>(per) * d.reverse_recv.size());
  std::size_t j = 0;
  for (const std::uint32_t i : d.reverse_send) {
    d.send[j++] = contact_fx[i];
    d.send[j++] = contact_fy[i];
    d.send[j++] = contact_fz[i];
    if (measure) d.send[j++] = contact_magnitude[i];
  }
  d.comm->exchange(d.send, d.reverse_send_d[measure], d.recv, d.reverse_recv_d[measure]);
  j = 0;
  for (const std::uint32_t i : d.reverse_recv) {
    contact_fx[i] = d.recv[j++];
    contact_fy[i] = d.recv[j++];
    contact_fz[i] = d.recv[j++];
    if (measure) contact_magnitude[i] = d.recv[j++];
  }
  ++d.exchanges;
  d.halo_doubles += static_cast<double>(d.send.size());
}

void Solver::Impl::forward_exchange() {
  Distributed& d = *dist;
  if (d.neighbours.empty()) return;
  Clock clock(d.halo_seconds);
  auto& p = m.points;
  d.send.resize(6 * d.forward_send.size());
  d.recv.resize(6 * d.forward_recv.size());
  std::size_t j = 0;
  for (const std::uint32_t i : d.forward_send) {
    for (const double v : {p.x[i], p.y[i], p.z[i], dux[i], duy[i], duz[i]}) d.send[j++] = v;
  }
  d.comm->exchange(d.send, d.forward_send_d, d.recv, d.forward_recv_d);
  j = 0;
  for (const std::uint32_t i : d.forward_recv) {
    for (double* v : {&p.x[i], &p.y[i], &p.z[i], &dux[i], &duy[i], &duz[i]}) *v = d.recv[j++];
  }
  ++d.exchanges;
  d.halo_doubles += static_cast<double>(d.send.size());
}

void Solver::Impl::distributed_point_stage() {
  kernels::PointPassView view = point_view();
  view.magnitude = dist->magnitude;
  view.applied = dist->applied;
  const std::size_t na = dist->grains.chunk_count();
  const bool sums = measure;
  step_runs(view, dist->grains, dist->idle, dist->point_chunks);
  if (!sums) {
    for (std::size_t b = na; b < dist->point_chunks.size(); ++b) dist->point_chunks[b] = {};
  }
  forward_exchange();
  if (sums) distributed_summaries(view);
}

void Solver::Impl::distributed_summaries(const kernels::PointPassView& view) {
  // Every grid point's measures to every rank (and the unbalanced forces, which the active set
  // is grown from), then the single process's sums.
  Distributed& d = *dist;
  auto& p = m.points;
  {
    Clock clock(d.measure_seconds);
    std::vector<std::vector<double>*> columns{&d.magnitude, &d.applied, &reaction_x, &reaction_y,
                                              &reaction_z};
    if (local_enabled) columns.insert(columns.end(), {&p.fx, &p.fy, &p.fz});
    const std::size_t nc = columns.size();
    const std::uint32_t* mine = d.points.data();
    for (int r = 0; r < d.rank; ++r) mine += d.point_n[r];
    const std::size_t n = static_cast<std::size_t>(d.point_n[d.rank]);
    d.mine.resize(nc * n);
    for (std::size_t k = 0; k < n; ++k)
      for (std::size_t c = 0; c < nc; ++c) d.mine[nc * k + c] = (*columns[c])[mine[k]];
    std::vector<int> counts(d.point_n);
    for (int& c : counts) c *= static_cast<int>(nc);
    d.all.resize(nc * d.points.size());
    d.comm->allgather_known(d.mine, d.all, counts);
    for (std::size_t k = 0; k < d.points.size(); ++k)
      for (std::size_t c = 0; c < nc; ++c) (*columns[c])[d.points[k]] = d.all[nc * k + c];
  }
  if (!local_now) {
    for_blocks(0, m.points.size(), [&](std::size_t b, std::size_t begin, std::size_t end) {
      point_blocks[b] = kernels::measure_summary(view, begin, end);
    });
    return;
  }
  // The local relaxation's chunks: the active set's, then the grains at rest, run by run.
  const auto& offsets = m.grains.point_offsets;
  const std::size_t na = active_grains.chunk_count();
  for_each_block(na + idle_grains.chunk_count(), [&](std::size_t b) {
    kernels::PointSummary out;
    const Runs& runs = b < na ? active_grains : idle_grains;
    const std::size_t chunk = b < na ? b : b - na;
    for (std::uint32_t k = runs.chunks[chunk]; k < runs.chunks[chunk + 1]; ++k)
      kernels::merge(out,
                     kernels::measure_summary(view, offsets[runs.first[k]], offsets[runs.last[k]]));
    point_blocks[b] = out;
  });
}

void Solver::Impl::distributed_check_stage() {
  ++cycle;
  time += dt;
  Distributed& d = *dist;
  // This rank's verdict: its first bad grid point (with force and step), largest step, first bad
  // zone and its failures by sub-contact id; then every rank's.
  constexpr double none = -1.0;
  double head[10] = {none, 0, 0, 0, 0, 0, 0, 0, none, 0};
  for (const auto& chunk : d.point_chunks) {
    if (chunk.bad_point != model::invalid_id && head[0] == none) {
      const std::uint32_t i = chunk.bad_point;
      head[0] = i;
      head[1] = chunk.bad_force[0];
      head[2] = chunk.bad_force[1];
      head[3] = chunk.bad_force[2];
      head[4] = dux[i];
      head[5] = duy[i];
      head[6] = duz[i];
    }
    head[7] = std::max(head[7], chunk.max_step);
  }
  const auto& zone_offsets = m.grains.zone_offsets;
  const Runs& g = d.grains;
  for (std::size_t b = 0; b < d.zone_bad.size() && head[8] == none; ++b) {
    if (!d.zone_bad[b]) continue;
    for (std::uint32_t k = g.chunks[b]; k < g.chunks[b + 1] && head[8] == none; ++k) {
      for (std::uint32_t z = zone_offsets[g.first[k]]; z < zone_offsets[g.last[k]]; ++z) {
        if (zone_status[z]) {
          head[8] = z;
          break;
        }
      }
    }
  }
  std::vector<double> mine(std::begin(head), std::end(head));
  const auto& contact_offsets = m.contact_faces.contact_offsets;
  const Runs& f = d.faces;
  for (std::size_t b = 0; b < d.face_event.size(); ++b) {
    if (!d.face_event[b]) continue;
    for (std::uint32_t k = f.chunks[b]; k < f.chunks[b + 1]; ++k) {
      for (std::uint32_t i = contact_offsets[f.first[k]]; i < contact_offsets[f.last[k]]; ++i) {
        if (!contact_event[i]) continue;
        mine.push_back(i);
        mine.push_back(contact_event[i]);
      }
    }
  }
  mine[9] = static_cast<double>((mine.size() - 10) / 2);
  std::vector<int> counts;
  {
    Clock clock(d.agree_seconds);
    d.comm->allgather(mine, d.all, counts);
  }
  // The single process's order: the first bad grid point, then the first bad zone, then the
  // failures by sub-contact id.
  double largest_step = 0.0, bad_point = none, bad_zone = none;
  double force[3] = {0, 0, 0}, step[3] = {0, 0, 0};
  std::vector<std::pair<std::uint32_t, std::uint8_t>> broke;
  for (std::size_t r = 0, at = 0; r < counts.size(); at += static_cast<std::size_t>(counts[r++])) {
    const double* h = d.all.data() + at;
    if (h[0] != none && (bad_point == none || h[0] < bad_point)) {
      bad_point = h[0];
      for (int k = 0; k < 3; ++k) {
        force[k] = h[1 + k];
        step[k] = h[4 + k];
      }
    }
    largest_step = std::max(largest_step, h[7]);
    if (h[8] != none && (bad_zone == none || h[8] < bad_zone)) bad_zone = h[8];
    for (std::size_t k = 0; k < static_cast<std::size_t>(h[9]); ++k)
      broke.emplace_back(static_cast<std::uint32_t>(h[10 + 2 * k]),
                         static_cast<std::uint8_t>(h[11 + 2 * k]));
  }
  if (bad_point != none) throw_bad_point(static_cast<std::uint32_t>(bad_point), force, step);
  moved_bound += largest_step;
  if (bad_zone != none) {
    const std::uint32_t z = static_cast<std::uint32_t>(bad_zone);
    throw SolverError("cycle " + std::to_string(cycle) + ": zone " + std::to_string(z) +
                      " of grain " + std::to_string(m.zones.grain[z]) +
                      " is inverted or degenerate");
  }
  std::sort(broke.begin(), broke.end());
  for (const auto& [i, event] : broke) record_failure(i, event);
}

// ---------------------------------------------------------------------------------------------
// Gathering the state
// ---------------------------------------------------------------------------------------------

namespace {

/// Gathers columns of one kind of item: every rank packs its owned items' values column by
/// column, and every rank unpacks every other rank's into its copy.
template <class Column>
void gather_columns(Communicator& comm, const std::vector<std::uint32_t>& ids,
                    const std::vector<int>& n, std::vector<Column*> columns,
                    std::vector<double>& mine, std::vector<double>& all) {
  const int rank = comm.rank();
  const std::size_t nc = columns.size();
  std::size_t first = 0;
  for (int r = 0; r < rank; ++r) first += static_cast<std::size_t>(n[r]);
  const std::size_t count = static_cast<std::size_t>(n[rank]);
  mine.resize(nc * count);
  for (std::size_t c = 0; c < nc; ++c) {
    const Column& col = *columns[c];
    for (std::size_t k = 0; k < count; ++k)
      mine[c * count + k] = static_cast<double>(col[ids[first + k]]);
  }
  std::vector<int> counts(n);
  for (int& v : counts) v *= static_cast<int>(nc);
  all.resize(nc * ids.size());
  comm.allgather_known(mine, all, counts);
  std::size_t at = 0, item = 0;
  for (std::size_t r = 0; r < n.size(); ++r) {
    const std::size_t m = static_cast<std::size_t>(n[r]);
    if (static_cast<int>(r) != rank) {
      for (std::size_t c = 0; c < nc; ++c) {
        Column& col = *columns[c];
        using T = typename Column::value_type;
        for (std::size_t k = 0; k < m; ++k)
          col[ids[item + k]] = static_cast<T>(all[at + c * m + k]);
      }
    }
    at += nc * m;
    item += m;
  }
}

}  // namespace

void Solver::Impl::synchronise() {
  Distributed& d = *dist;
  Clock clock(d.sync_seconds);
  auto& p = m.points;
  auto& z = m.zones;
  auto& c = m.contacts;
  auto& cf = m.contact_faces;
  using Doubles = std::vector<double>;
  gather_columns<Doubles>(
      *d.comm, d.points, d.point_n,
      {&p.x, &p.y, &p.z, &p.vx, &p.vy, &p.vz, &p.fx, &p.fy, &p.fz, &dux, &duy, &duz, &reaction_x,
       &reaction_y, &reaction_z, &zone_fx, &zone_fy, &zone_fz, &zone_applied},
      d.mine, d.all);
  if (!load_x.empty())  // point loads and a pressure's share of them
    gather_columns<Doubles>(*d.comm, d.points, d.point_n, {&load_x, &load_y, &load_z}, d.mine,
                            d.all);
  gather_columns<Doubles>(*d.comm, d.zones, d.zone_n,
                          {&z.sxx, &z.syy, &z.szz, &z.sxy, &z.syz, &z.szx}, d.mine, d.all);
  gather_columns<Doubles>(
      *d.comm, d.contacts, d.contact_n,
      {&c.sn, &c.tx, &c.ty, &c.tz, &c.gap, &c.tensile_strength, &c.cohesion, &c.tan_friction,
       &contact_fx, &contact_fy, &contact_fz, &contact_magnitude},
      d.mine, d.all);
  gather_columns<std::vector<model::ContactState>>(*d.comm, d.contacts, d.contact_n, {&c.state},
                                                   d.mine, d.all);
  gather_columns<Doubles>(*d.comm, d.faces_owned, d.face_n, {&cf.nx, &cf.ny, &cf.nz}, d.mine,
                          d.all);
  ++d.synchronisations;
}

// ---------------------------------------------------------------------------------------------
// Public interface
// ---------------------------------------------------------------------------------------------

void Solver::distribute(std::shared_ptr<Communicator> comm, std::vector<std::uint32_t> grain_rank) {
  impl_->distribute(std::move(comm), std::move(grain_rank));
}

bool Solver::distributed() const {
  return static_cast<bool>(impl_->dist);
}

std::vector<std::uint32_t> Solver::own_sub_contacts() const {
  const auto& im = *impl_;
  if (!im.dist) {
    std::vector<std::uint32_t> all(im.m.contacts.size());
    std::iota(all.begin(), all.end(), 0u);
    return all;
  }
  const Distributed& d = *im.dist;
  const auto first = d.contacts.begin() + static_cast<std::ptrdiff_t>(d.first_contact);
  return {first, first + d.contact_n[static_cast<std::size_t>(d.rank)]};
}

std::size_t Solver::break_sub_contacts(
    std::vector<std::pair<std::uint32_t, model::ContactState>> breaking) {
  if (impl_->dist) {
    // Every rank's, as (id, mode) pairs of doubles (ids below 2^53 are exact).
    Distributed& d = *impl_->dist;
    std::vector<double> mine;
    mine.reserve(2 * breaking.size());
    for (const auto& [i, mode] : breaking) {
      mine.push_back(i);
      mine.push_back(static_cast<double>(mode));
    }
    std::vector<int> counts;
    {
      Clock clock(d.agree_seconds);
      d.comm->allgather(mine, d.all, counts);
    }
    breaking.clear();
    for (std::size_t k = 0; k + 1 < d.all.size(); k += 2)
      breaking.emplace_back(
          static_cast<std::uint32_t>(d.all[k]),
          static_cast<model::ContactState>(static_cast<std::uint8_t>(d.all[k + 1])));
  }
  std::sort(breaking.begin(), breaking.end());
  for (const auto& [i, mode] : breaking) break_sub_contact(i, mode);
  return breaking.size();
}

void Solver::share_sub_contact_columns(const std::vector<std::vector<double>*>& columns) {
  if (!impl_->dist || columns.empty()) return;
  Distributed& d = *impl_->dist;
  Clock clock(d.sync_seconds);
  gather_columns<std::vector<double>>(*d.comm, d.contacts, d.contact_n, columns, d.mine, d.all);
}

DistributedStats Solver::distributed_stats() const {
  const auto& im = *impl_;
  DistributedStats s;
  if (!im.dist) {
    s.grains = im.m.grains.size();
    s.zones = im.m.zones.size();
    s.grid_points = im.m.points.size();
    s.sub_contacts = im.m.contacts.size();
    return s;
  }
  const Distributed& d = *im.dist;
  s.rank = d.rank;
  s.ranks = d.size;
  for (std::size_t k = 0; k < d.grains.first.size(); ++k) {
    s.grains += d.grains.last[k] - d.grains.first[k];
    s.zones +=
        im.m.grains.zone_offsets[d.grains.last[k]] - im.m.grains.zone_offsets[d.grains.first[k]];
    s.grid_points +=
        im.m.grains.point_offsets[d.grains.last[k]] - im.m.grains.point_offsets[d.grains.first[k]];
  }
  s.sub_contacts = d.faces.count;
  s.ghost_points = d.forward_recv.size();
  s.remote_sub_contacts = d.reverse_recv.size();
  s.neighbours = d.neighbours.size();
  s.exchanges = d.exchanges;
  s.halo_bytes = 8.0 * d.halo_doubles;
  s.halo_seconds = d.halo_seconds;
  s.agree_seconds = d.agree_seconds;
  s.measure_seconds = d.measure_seconds;
  s.sync_seconds = d.sync_seconds;
  s.synchronisations = d.synchronisations;
  return s;
}

}  // namespace gbm::solver
