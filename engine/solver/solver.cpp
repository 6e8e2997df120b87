/// @file solver.cpp
/// The mechanical cycle: the stage table (setup), the stages that wire each kernel pass over its
/// blocks, and the public interface that runs cycles. The rest of the solver is in files of its
/// own: validate.cpp, mass_scaling.cpp, pass_views.cpp, active_set.cpp, drives.cpp, energy.cpp and
/// solver_state.cpp, all over Solver::Impl (solver_impl.hpp).

#include "engine/solver/solver_impl.hpp"

#include <cmath>
#include <limits>

#include "engine/core/diagnostics.hpp"

namespace gbm::solver {

using namespace detail;

static_assert(geometry::boundary_count <= kernels::boundary_tags,
              "every boundary tag needs a bit of the grid points' boundary byte");
static_assert(model::invalid_id == kernels::no_point, "unused grid points share one marker");

// ---------------------------------------------------------------------------------------------
// Set-up: the stage table
// ---------------------------------------------------------------------------------------------

void Solver::Impl::setup() {
  const std::size_t np = m.points.size();
  const std::size_t nz = m.zones.size();
  const std::size_t ng = m.grains.size();
  bulk = kernels::bulk_modulus(m.material.grain.young, m.material.grain.poisson);
  shear = kernels::shear_modulus(m.material.grain.young, m.material.grain.poisson);
  contact_params = {m.material.contact.normal_stiffness, m.material.contact.shear_stiffness};
  grain_bulk.assign(ng, bulk);
  grain_shear.assign(ng, shear);
  for (std::size_t g = 0; m.has_minerals() && g < ng; ++g) {
    const model::GrainMaterial& x = m.grain_material(g);
    grain_bulk[g] = kernels::bulk_modulus(x.young, x.poisson);
    grain_shear[g] = kernels::shear_modulus(x.young, x.poisson);
  }
  zone_fx.assign(np, 0.0);
  zone_fy.assign(np, 0.0);
  zone_fz.assign(np, 0.0);
  zone_applied.assign(np, 0.0);
  zone_status.assign(nz, 0);
  // The zone pass sums corner forces into the grid points of its own grains: blocks are whole
  // grains, and a zone's grid points must be its grain's.
  for (std::size_t g = 0; g < ng; ++g) {
    for (std::uint32_t z = m.grains.zone_offsets[g]; z < m.grains.zone_offsets[g + 1]; ++z) {
      for (const std::uint32_t p : {m.zones.n0[z], m.zones.n1[z], m.zones.n2[z], m.zones.n3[z]}) {
        if (p < m.grains.point_offsets[g] || p >= m.grains.point_offsets[g + 1]) {
          throw InputError(Diagnostic{
              "", 0, 0, "model.zones", std::to_string(z), "", "grid points of the zone's grain",
              "zone " + std::to_string(z) + " of grain " + std::to_string(g) + " uses grid point " +
                  std::to_string(p) + " of another grain"});
        }
      }
    }
  }
  if (ng == 0 || m.grains.zone_offsets.back() != nz || m.grains.point_offsets.back() != np) {
    throw InputError(Diagnostic{"", 0, 0, "model.grains", std::to_string(ng), "",
                                "offsets covering every zone and grid point",
                                "the grains' zone and grid-point ranges must cover the model"});
  }
  zone_blocks = group_blocks(m.grains.zone_offsets);
  zone_block_bad.assign(zone_blocks.size() - 1, 0);

  size_contact_arrays();

  dux.assign(np, 0.0);
  duy.assign(np, 0.0);
  duz.assign(np, 0.0);
  drive_x.assign(np, 0);
  drive_y.assign(np, 0);
  drive_z.assign(np, 0);
  drive_vx.assign(np, 0.0);
  drive_vy.assign(np, 0.0);
  drive_vz.assign(np, 0.0);
  reaction_x.assign(np, 0.0);
  reaction_y.assign(np, 0.0);
  reaction_z.assign(np, 0.0);
  for (const auto& bc : conditions) {
    const std::uint8_t bit = static_cast<std::uint8_t>(1u << static_cast<unsigned>(bc.tag));
    auto& drive = drive_of(bc.component);
    auto& velocity = velocity_of(bc.component);
    for (std::size_t p = 0; p < np; ++p) {
      if (m.points.boundary[p] & bit) {
        drive[p] = static_cast<std::uint8_t>(bc.drive);
        velocity[p] = bc.drive == Drive::velocity ? bc.velocity : 0.0;
      }
    }
  }
  point_blocks.assign(block_count(np), kernels::PointSummary{});
  grain_active.assign(ng, 1);  // whole-model cycles until set_local

  // Runaway: no grid point may move more than a fraction of the median zone edge in one step.
  // A blow-up grows by a factor every cycle and passes any such limit within a few; the median,
  // not the shortest edge, so that a sliver zone of an unregularised specimen (edges of microns)
  // does not stop a sound run at the peak's cascade. Inverted zones are caught on their own.
  std::vector<double> edges;
  edges.reserve(6 * nz);
  for (std::size_t z = 0; z < nz; ++z) {
    const std::uint32_t n[4] = {m.zones.n0[z], m.zones.n1[z], m.zones.n2[z], m.zones.n3[z]};
    for (int i = 0; i < 4; ++i) {
      for (int j = i + 1; j < 4; ++j) {
        edges.push_back(std::hypot(m.points.x[n[i]] - m.points.x[n[j]],
                                   m.points.y[n[i]] - m.points.y[n[j]],
                                   m.points.z[n[i]] - m.points.z[n[j]]));
      }
    }
  }
  shortest_edge = edges.empty() ? 1.0 : *std::min_element(edges.begin(), edges.end());
  double median = 1.0;
  if (!edges.empty()) {
    auto mid = edges.begin() + static_cast<std::ptrdiff_t>(edges.size() / 2);
    std::nth_element(edges.begin(), mid, edges.end());
    median = *mid;
  }
  runaway_step = settings.runaway_fraction * median;

  set_masses();

  const int threads =
      settings.threads > 0 ? settings.threads : tbb::this_task_arena::max_concurrency();
  arena = std::make_unique<tbb::task_arena>(threads);
  build_graph();
}

void Solver::Impl::build_graph() {
  // Only the stages the scene needs: no broad phase without contact search; the ratios only on
  // the cycles that measure.
  std::vector<Stage> stages;
  if (search) {
    stages.push_back({"broad_phase",
                      [this] { broad_phase_stage(); },
                      {"position"},
                      {"contact_topology", "mass", "time_step"},
                      [this] { return broad_phase_due(); }});
  }
  stages.push_back({"zones",
                    [this] { zone_stage(); },
                    {"position", "displacement_increment"},
                    {"zone_stress", "zone_force", "zone_status"},
                    {}});
  stages.push_back({"sub_contacts",
                    [this] { contact_stage(); },
                    {"position", "displacement_increment", "contact_topology"},
                    {"contact_stress", "contact_force", "contact_event", "face_normal"},
                    {}});
  // The follower pressure only once a scene has set one (Solver::set_pressure).
  std::vector<std::string> point_reads{"zone_force", "contact_force", "contact_topology", "mass",
                                       "time_step"};
  if (pressure_staged) {
    stages.push_back({"pressure",
                      [this] { pressure_stage(); },
                      {"position"},
                      {"pressure_load"},
                      [this] { return pressure_on; }});
    point_reads.push_back("pressure_load");
  }
  stages.push_back(
      {"grid_points",
       [this] { point_stage(); },
       std::move(point_reads),
       {"position", "velocity", "displacement_increment", "unbalanced_force", "point_summary"},
       {}});
  stages.push_back({"checks",
                    [this] { check_stage(); },
                    {"point_summary", "zone_status", "contact_event", "time_step"},
                    {"failures", "clock"},
                    {}});
  stages.push_back({"ratios",
                    [this] { ratio_stage(); },
                    {"point_summary"},
                    {"ratios", "reactions"},
                    [this] { return measure; }});
  // A flow graph runs its tasks in the arena it was built in: build it inside ours.
  arena->execute([&] { graph = std::make_unique<StepGraph>(std::move(stages)); });
}

void Solver::Impl::size_contact_arrays() {
  const auto& c = m.contacts;
  const auto& cf = m.contact_faces;
  const std::size_t nc = c.size();
  // The faces' sub-contacts come first and are twin pairs; search-made ones follow.
  twin_contacts = cf.contact_offsets.empty() ? 0 : cf.contact_offsets.back();
  bool twins = twin_contacts <= nc && cf.nx.size() == cf.size();
  for (std::size_t i = 0; twins && i < nc; ++i) {
    const bool face = c.face[i] != model::invalid_id;
    twins = i < twin_contacts ? face && c.w0[i] == 1.0 && c.b1[i] == model::invalid_id &&
                                    c.b2[i] == model::invalid_id
                              : !face;
  }
  if (!twins) {
    throw InputError(Diagnostic{"", 0, 0, "model.contacts", std::to_string(nc), "",
                                "the faces' twin pairs first, then search-made sub-contacts",
                                "the sub-contact store does not have the layout of build_model"});
  }
  face_blocks = group_blocks(cf.contact_offsets);
  contact_fx.assign(nc, 0.0);
  contact_fy.assign(nc, 0.0);
  contact_fz.assign(nc, 0.0);
  contact_event.assign(nc, 0);
  contact_block_event.assign(face_blocks.size() - 1 + block_count(nc - twin_contacts), 0);
  contact_magnitude.assign(nc, 0.0);
  // The signed weight of every gather entry: -1 on side A, w0..w2 on side B.
  point_contact_weight.resize(m.point_contacts.size());
  for (std::size_t k = 0; k < m.point_contacts.size(); ++k) {
    const std::uint32_t contact = m.point_contacts[k] / 4;
    const std::uint32_t slot = m.point_contacts[k] % 4;
    point_contact_weight[k] = slot == 0   ? -1.0
                              : slot == 1 ? c.w0[contact]
                              : slot == 2 ? c.w1[contact]
                                          : c.w2[contact];
  }
}

bool Solver::Impl::broad_phase_due() {
  if (!search) return false;
  const double half_skin = 0.5 * search->skin();
  if (moved_bound <= half_skin) return false;
  // The bound passed skin / 2: measure exactly; search only if some point really moved that far.
  if (search->needed(m)) return true;
  moved_bound = search->largest_displacement(m);
  return false;
}

void Solver::Impl::broad_phase_stage() {
  const SearchResult r = search->search(m);
  ++searches;
  moved_bound = 0.0;
  if (r.created > 0 || r.retired > 0) {
    size_contact_arrays();
    set_masses();
  }
}

// ---------------------------------------------------------------------------------------------
// Stages: each wires a kernel pass over its blocks
// ---------------------------------------------------------------------------------------------

void Solver::Impl::zone_stage() {
  if (dist) return distributed_zone_stage();
  const kernels::ZonePassView view = zone_view(state());
  const bool with_norms = measure;
  if (local_now) {
    const Runs& r = active_grains;
    for_each_block(r.chunk_count(), [&](std::size_t b) {
      bool bad = false;
      for (std::uint32_t k = r.chunks[b]; k < r.chunks[b + 1]; ++k) {
        bad |= with_norms ? kernels::zone_pass<true>(view, r.first[k], r.last[k])
                          : kernels::zone_pass<false>(view, r.first[k], r.last[k]);
      }
      local_zone_bad[b] = bad;
    });
    return;
  }
  for_each_block(zone_blocks.size() - 1, [&](std::size_t b) {
    zone_block_bad[b] = with_norms
                            ? kernels::zone_pass<true>(view, zone_blocks[b], zone_blocks[b + 1])
                            : kernels::zone_pass<false>(view, zone_blocks[b], zone_blocks[b + 1]);
  });
}

void Solver::Impl::contact_stage() {
  if (dist) return distributed_contact_stage();
  const std::size_t face_block_count = face_blocks.size() - 1;
  const bool with_norms = measure;
  if (local_now) {
    // The faces with a grain in the active set; there are no search-made sub-contacts (the
    // local relaxation is off with contact search).
    const kernels::FaceContactView view = face_view(state());
    const Runs& r = active_faces;
    for_each_block(r.chunk_count(), [&](std::size_t b) {
      std::uint8_t any = 0;
      for (std::uint32_t k = r.chunks[b]; k < r.chunks[b + 1]; ++k) {
        any |= with_norms ? kernels::face_contact_pass<true>(view, r.first[k], r.last[k])
                          : kernels::face_contact_pass<false>(view, r.first[k], r.last[k]);
      }
      local_face_event[b] = any;
    });
    return;
  }
  if (twin_contacts > 0) {
    const kernels::FaceContactView view = face_view(state());
    for_each_block(face_block_count, [&](std::size_t b) {
      contact_block_event[b] =
          with_norms ? kernels::face_contact_pass<true>(view, face_blocks[b], face_blocks[b + 1])
                     : kernels::face_contact_pass<false>(view, face_blocks[b], face_blocks[b + 1]);
    });
  }
  if (m.contacts.size() > twin_contacts) {
    if (search) search->update_normals(m, twin_contacts);
    const kernels::PointContactView view = general_view(state());
    // Ranges of the general view are relative to its first sub-contact.
    for_blocks(0, m.contacts.size() - twin_contacts,
               [&](std::size_t b, std::size_t begin, std::size_t end) {
                 contact_block_event[face_block_count + b] =
                     with_norms ? kernels::point_contact_pass<true>(view, begin, end)
                                : kernels::point_contact_pass<false>(view, begin, end);
               });
  }
}

void Solver::Impl::step_runs(const kernels::PointPassView& view, const Runs& cycled,
                             const Runs& idle, std::vector<kernels::PointSummary>& out) {
  // The cycled grains step; on a measuring cycle the grains at rest are measured too.
  const std::size_t na = cycled.chunk_count();
  const auto& offsets = m.grains.point_offsets;
  const bool sums = measure;
  for_each_block(na + (sums ? idle.chunk_count() : 0), [&](std::size_t b) {
    kernels::PointSummary summary;
    const Runs& r = b < na ? cycled : idle;
    const std::size_t chunk = b < na ? b : b - na;
    for (std::uint32_t k = r.chunks[chunk]; k < r.chunks[chunk + 1]; ++k) {
      const std::size_t begin = offsets[r.first[k]], end = offsets[r.last[k]];
      kernels::merge(summary, b >= na ? kernels::point_balance(view, begin, end)
                              : sums  ? kernels::point_pass<true>(view, begin, end)
                                      : kernels::point_pass<false>(view, begin, end));
    }
    out[b] = summary;
  });
}

void Solver::Impl::point_stage() {
  if (dist) return distributed_point_stage();
  const kernels::PointPassView view = point_view();
  const bool sums = measure;
  if (local_now) {
    step_runs(view, active_grains, idle_grains, point_blocks);
    return;
  }
  for_blocks(0, m.points.size(), [&](std::size_t b, std::size_t begin, std::size_t end) {
    point_blocks[b] = sums ? kernels::point_pass<true>(view, begin, end)
                           : kernels::point_pass<false>(view, begin, end);
  });
}

void Solver::Impl::throw_bad_point(std::uint32_t i, const double (&force)[3],
                                   const double (&step)[3]) const {
  throw SolverError("cycle " + std::to_string(cycle) + ": grid point " + std::to_string(i) +
                    " (grain " + std::to_string(m.points.grain[i]) + ") has force (" +
                    number(force[0]) + ", " + number(force[1]) + ", " + number(force[2]) +
                    ") N and step (" + number(step[0]) + ", " + number(step[1]) + ", " +
                    number(step[2]) + ") m: a NaN or a runaway (step limit " +
                    number(runaway_step) + " m)");
}

void Solver::Impl::record_failure(std::uint32_t i, std::uint8_t event) {
  const auto mode = event == static_cast<std::uint8_t>(kernels::ContactEvent::broke_tension)
                        ? model::ContactState::broken_tension
                        : model::ContactState::broken_shear;
  failures.push_back({i, cycle, time, real_time, mode});
  m.contacts.failure_cycle[i] = cycle;
  m.contacts.failure_time[i] = time;
  m.contacts.failure_real_time[i] = real_time;
}

void Solver::Impl::check_stage() {
  if (dist) return distributed_check_stage();
  ++cycle;
  time += dt;
  double largest_step = 0.0;
  for (const auto& block : point_blocks) {
    if (block.bad_point != model::invalid_id) {
      const std::uint32_t i = block.bad_point;
      const double force[3] = {block.bad_force[0], block.bad_force[1], block.bad_force[2]};
      const double step[3] = {dux[i], duy[i], duz[i]};
      throw_bad_point(i, force, step);
    }
    largest_step = std::max(largest_step, block.max_step);
  }
  moved_bound += largest_step;
  auto check_zones = [&](std::size_t first, std::size_t last) {
    for (std::size_t z = first; z < last; ++z) {
      if (zone_status[z]) {
        throw SolverError("cycle " + std::to_string(cycle) + ": zone " + std::to_string(z) +
                          " of grain " + std::to_string(m.zones.grain[z]) +
                          " is inverted or degenerate");
      }
    }
  };
  auto record_failures = [&](std::size_t first, std::size_t last) {
    for (std::size_t i = first; i < last; ++i) {
      if (contact_event[i]) record_failure(static_cast<std::uint32_t>(i), contact_event[i]);
    }
  };
  const auto& zone_offsets = m.grains.zone_offsets;
  const auto& contact_offsets = m.contact_faces.contact_offsets;
  if (local_now) {
    // Chunks in order, runs in order: failures by sub-contact id within a cycle, as below.
    const Runs& g = active_grains;
    for (std::size_t b = 0; b < local_zone_bad.size(); ++b) {
      if (!local_zone_bad[b]) continue;
      for (std::uint32_t k = g.chunks[b]; k < g.chunks[b + 1]; ++k)
        check_zones(zone_offsets[g.first[k]], zone_offsets[g.last[k]]);
    }
    const Runs& f = active_faces;
    for (std::size_t b = 0; b < local_face_event.size(); ++b) {
      if (!local_face_event[b]) continue;
      for (std::uint32_t k = f.chunks[b]; k < f.chunks[b + 1]; ++k)
        record_failures(contact_offsets[f.first[k]], contact_offsets[f.last[k]]);
    }
    return;
  }
  for (std::size_t b = 0; b < zone_block_bad.size(); ++b) {
    if (zone_block_bad[b])
      check_zones(zone_offsets[zone_blocks[b]], zone_offsets[zone_blocks[b + 1]]);
  }
  const std::size_t face_block_count = face_blocks.size() - 1;
  for (std::size_t b = 0; b < contact_block_event.size(); ++b) {
    if (!contact_block_event[b]) continue;
    if (b < face_block_count) {
      record_failures(contact_offsets[face_blocks[b]], contact_offsets[face_blocks[b + 1]]);
    } else {
      const std::size_t first = twin_contacts + (b - face_block_count) * block_size;
      record_failures(first, std::min(m.contacts.size(), first + block_size));
    }
  }
}

void Solver::Impl::ratio_stage() {
  double max_unbalanced = 0.0;
  double sum_unbalanced = 0.0;
  double sum_applied = 0.0;
  reaction.fill(Eigen::Vector3d::Zero());
  for (const auto& block : point_blocks) {
    max_unbalanced = std::max(max_unbalanced, block.max_unbalanced);
    sum_unbalanced += block.sum_unbalanced;
    sum_applied += block.sum_applied;
    for (int t = 0; t < geometry::boundary_count; ++t) {
      reaction[t] +=
          Eigen::Vector3d(block.reaction[t][0], block.reaction[t][1], block.reaction[t][2]);
    }
  }
  const std::size_t n = std::max<std::size_t>(m.points.size(), 1);
  mean_applied = sum_applied / static_cast<double>(n);
  max_ratio = mean_applied > 0 ? max_unbalanced / mean_applied : 0.0;
  mean_ratio = mean_applied > 0 ? sum_unbalanced / static_cast<double>(n) / mean_applied : 0.0;
}

// ---------------------------------------------------------------------------------------------
// Public interface
// ---------------------------------------------------------------------------------------------

Solver::Solver(model::Model& model, const Settings& settings,
               std::vector<BoundaryCondition> conditions, const geometry::Mesh* mesh)
    : impl_(std::make_unique<Impl>(model, settings, std::move(conditions))) {
  impl_->validate();
  if (settings.contact_search) {
    if (!mesh) {
      throw InputError(Diagnostic{"", 0, 0, "solver.contact_search", "true", "", "needs the mesh",
                                  "contact search needs the zoned mesh of the model"});
    }
    impl_->search = std::make_unique<ContactSearch>(model, *mesh, settings.skin,
                                                    settings.contact_gap, Retirement::search_made);
  }
  impl_->setup();
  if (settings.distribution) {
    impl_->distribute(settings.distribution->communicator, settings.distribution->grain_rank);
  }
  // The first search, in the solver's arena so that it uses the solver's threads.
  if (impl_->search) impl_->arena->execute([this] { impl_->broad_phase_stage(); });
}

Solver::~Solver() = default;

void Solver::cycle(long n) {
  impl_->run_cycles(n);
  if (impl_->dist) impl_->synchronise();
}

void Solver::Impl::run_cycles(long n) {
  auto& im = *this;
  for (long k = 0; k < n; ++k) {
    if (im.hook) im.hook();
    im.measure = k == n - 1;
    if (im.settings.serial) {
      im.graph->run_serial();
    } else {
      im.arena->execute([this] { graph->run_graph(); });
    }
    LocalStats& st = im.local_stats;
    if (im.local_now) {
      ++st.local_cycles;
      st.zone_cycles += static_cast<double>(im.active_grains.count);
    } else {
      ++st.whole_cycles;
      st.zone_cycles += static_cast<double>(im.m.zones.size());
      if (!im.local_enabled) st.largest_active_zones = st.last_active_zones = im.m.zones.size();
    }
    if (im.local_enabled && im.measure) im.update_active();
  }
}

void Solver::set_cycle_hook(CycleHook hook) {
  impl_->hook = std::move(hook);
}

void Solver::set_damping(double alpha) {
  Settings s = impl_->settings;
  s.damping = alpha;
  std::vector<Diagnostic> d;
  check_damping(d, s);
  if (!d.empty()) throw InputError(std::move(d));
  impl_->settings.damping = alpha;
}

double Solver::damping() const {
  return impl_->settings.damping;
}

void Solver::set_local(const LocalRelaxation& settings) {
  std::vector<Diagnostic> d;
  auto check = [&d](bool ok, const std::string& key, double value, const std::string& range,
                    const std::string& message) {
    if (!ok) d.push_back(Diagnostic{"", 0, 0, key, number(value), "dimensionless", range, message});
  };
  check(settings.wake_ratio >= 0 && settings.wake_ratio < 1, "local.wake_ratio",
        settings.wake_ratio, ">= 0 and < 1", "the wake ratio is a fraction of the mean force");
  check(settings.ring >= 0 && settings.ring <= 64, "local.ring", settings.ring, "0 to 64",
        "the ring is a number of face-neighbour layers");
  check(settings.full_fraction > 0 && settings.full_fraction <= 1, "local.full_fraction",
        settings.full_fraction, "> 0 and <= 1", "the share of the zones is a fraction");
  if (!d.empty()) throw InputError(std::move(d));
  auto& im = *impl_;
  im.local = settings;
  im.set_whole();
  im.local_stats.largest_active_zones = 0;
  im.local_stats.last_active_zones = 0;
  im.local_enabled =
      settings.wake_ratio > 0 && !im.search && im.m.contacts.size() == im.twin_contacts;
  if (im.local_enabled && im.neighbour_offsets.empty()) im.setup_local();
}

const LocalStats& Solver::local_stats() const {
  return impl_->local_stats;
}

std::size_t Solver::zone_count() const {
  return impl_->m.zones.size();
}

SolveResult Solver::solve(double ratio_target, long max_cycles) {
  SolveResult r;
  while (r.cycles < max_cycles) {
    const long n = std::min<long>(10, max_cycles - r.cycles);
    impl_->run_cycles(n);  // the ratio is every rank's: the state is gathered once, below
    r.cycles += n;
    if (impl_->max_ratio < ratio_target) {
      r.converged = true;
      break;
    }
  }
  if (impl_->dist && r.cycles > 0) impl_->synchronise();
  r.max_ratio = impl_->max_ratio;
  r.mean_ratio = impl_->mean_ratio;
  return r;
}

double Solver::eigenvalue_bound() const {
  return impl_->largest_eigenvalue;
}

double Solver::scaled_eigenvalue(int steps) const {
  return impl_->scaled_eigenvalue(impl_->nodal_stiffness, steps);
}

double Solver::time_step() const {
  return impl_->dt;
}
double Solver::time() const {
  return impl_->time;
}
double Solver::real_time() const {
  return impl_->real_time;
}
void Solver::set_real_time(double t) {
  if (!std::isfinite(t) || t < impl_->real_time) {
    std::ostringstream v, now;
    v << t;
    now << impl_->real_time;
    throw InputError(Diagnostic{"", 0, 0, "real_time", v.str(), "time (s)", ">= " + now.str(),
                                "the real-time clock does not run back"});
  }
  impl_->real_time = t;
}
long Solver::cycles() const {
  return impl_->cycle;
}
long Solver::contact_searches() const {
  return impl_->searches;
}
double Solver::max_ratio() const {
  return impl_->max_ratio;
}
double Solver::mean_ratio() const {
  return impl_->mean_ratio;
}
const std::vector<Failure>& Solver::failures() const {
  return impl_->failures;
}
void Solver::break_sub_contact(std::uint32_t i, model::ContactState mode) {
  auto& c = impl_->m.contacts;
  if (i >= c.size() || c.state[i] != model::ContactState::intact ||
      (mode != model::ContactState::broken_tension && mode != model::ContactState::broken_shear)) {
    throw InputError(Diagnostic{"", 0, 0, "sub_contact", std::to_string(i), "",
                                "an intact sub-contact, broken in tension or shear",
                                "only an intact sub-contact can be broken"});
  }
  // As the contact law breaks one (kernels/contact_law.hpp).
  kernels::ContactStress s;
  s.sn = c.sn[i];
  s.ts = Eigen::Vector3d(c.tx[i], c.ty[i], c.tz[i]);
  s.tensile_strength = c.tensile_strength[i];
  s.cohesion = c.cohesion[i];
  s.tan_friction = c.tan_friction[i];
  s.tan_residual_friction = c.tan_residual[i];
  s.gap = c.gap[i];
  s.state = c.state[i];
  kernels::break_bond(s, mode);
  c.state[i] = s.state;
  c.tensile_strength[i] = s.tensile_strength;
  c.cohesion[i] = s.cohesion;
  c.tan_friction[i] = s.tan_friction;
  c.sn[i] = s.sn;
  c.tx[i] = s.ts.x();
  c.ty[i] = s.ts.y();
  c.tz[i] = s.ts.z();
  impl_->failures.push_back({i, impl_->cycle, impl_->time, impl_->real_time, mode});
  c.failure_cycle[i] = impl_->cycle;
  c.failure_time[i] = impl_->time;
  c.failure_real_time[i] = impl_->real_time;
}
std::string Solver::graph_dot() const {
  return impl_->graph->dot();
}
std::vector<StageTime> Solver::stage_times() const {
  const StepGraph& g = *impl_->graph;
  std::vector<StageTime> out;
  for (std::size_t i = 0; i < g.stages().size(); ++i)
    out.push_back({g.stages()[i].name, g.stage_seconds()[i], g.stage_runs()[i]});
  return out;
}
std::size_t Solver::bytes_per_cycle(bool measured) const {
  const PassBytes b = bytes_per_pass(measured);
  return b.zones + b.sub_contacts + b.grid_points;
}
PassBytes Solver::bytes_per_pass(bool measured) const {
  auto& im = *impl_;
  const Impl::PassColumns s = im.state();
  kernels::Traffic zones, contacts, points;
  kernels::count_traffic(im.zone_view(s), measured, zones);
  kernels::count_traffic(im.face_view(s), measured, contacts);
  kernels::count_traffic(im.general_view(s), measured, contacts);
  kernels::count_traffic(im.point_view(), measured, points);
  return {zones.bytes, contacts.bytes, points.bytes};
}

}  // namespace gbm::solver
