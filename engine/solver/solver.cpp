/// @file solver.cpp
/// The mechanical cycle: stages over the kernels' passes, executors, mass scaling, ratios and
/// run-time checks.

#include "engine/solver/solver.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "engine/core/diagnostics.hpp"
#include "engine/core/state.hpp"
#include "engine/solver/contact_search.hpp"
#include "engine/solver/step_graph.hpp"
#include "kernels/contact_law.hpp"
#include "kernels/contact_pass.hpp"
#include "kernels/grid_point.hpp"
#include "kernels/point_pass.hpp"
#include "kernels/tetrahedron.hpp"
#include "kernels/zone_pass.hpp"

namespace gbm::solver {

namespace {

static_assert(geometry::boundary_count <= kernels::boundary_tags,
              "every boundary tag needs a bit of the grid points' boundary byte");
static_assert(model::invalid_id == kernels::no_point, "unused grid points share one marker");

/// Items per block: parallel loops and reductions work on fixed blocks of about this many items,
/// so results do not depend on the number of threads.
constexpr std::size_t block_size = 2048;

/// Measured mass bound: Lanczos steps, and the margin on the eigenvalue they find.
constexpr int lanczos_steps = 30;
constexpr double measured_margin = 1.1;

std::size_t block_count(std::size_t n) {
  return (n + block_size - 1) / block_size;
}

std::string number(double v) {
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

/// Block boundaries over items 0..n of a CSR list: consecutive groups (grains, faces) are taken
/// until a block holds at least block_size of the counted items (zones, sub-contacts), so a block
/// never splits a group. Returns the first group of every block and n at the end.
std::vector<std::uint32_t> group_blocks(const std::vector<std::uint32_t>& offsets) {
  std::vector<std::uint32_t> blocks{0};
  const std::size_t groups = offsets.empty() ? 0 : offsets.size() - 1;
  for (std::size_t g = 0; g < groups; ++g) {
    if (offsets[g + 1] - offsets[blocks.back()] >= block_size)
      blocks.push_back(static_cast<std::uint32_t>(g + 1));
  }
  if (blocks.back() != groups) blocks.push_back(static_cast<std::uint32_t>(groups));
  return blocks;
}

/// Runs of consecutive ids from a sorted list, grouped in chunks of about block_size counted
/// items (offsets: a CSR list of the items of each id); a run never crosses a chunk. The local
/// relaxation's passes work chunk by chunk, each over its runs.
struct Runs {
  std::vector<std::uint32_t> first, last;  ///< [first, last) of each run
  std::vector<std::uint32_t> chunks{0};    ///< first run of every chunk, then the run count
  std::size_t count = 0;                   ///< the items counted
  std::size_t chunk_count() const { return chunks.size() - 1; }
};

Runs make_runs(const std::vector<std::uint32_t>& ids, const std::vector<std::uint32_t>& offsets) {
  Runs r;
  std::size_t weight = 0;
  for (const std::uint32_t id : ids) {
    if (!r.first.empty() && r.last.back() == id && weight < block_size) {
      r.last.back() = id + 1;
    } else {
      if (weight >= block_size) {
        r.chunks.push_back(static_cast<std::uint32_t>(r.first.size()));
        weight = 0;
      }
      r.first.push_back(id);
      r.last.push_back(id + 1);
    }
    const std::size_t n = offsets[id + 1] - offsets[id];
    weight += n;
    r.count += n;
  }
  if (r.chunks.back() != r.first.size())
    r.chunks.push_back(static_cast<std::uint32_t>(r.first.size()));
  return r;
}

}  // namespace

struct Solver::Impl {
  model::Model& m;
  Settings settings;
  std::vector<BoundaryCondition> conditions;
  double dt = 1.0;
  double time = 0.0;
  double real_time = 0.0;  // the creep clock (set_real_time)
  long cycle = 0;
  CycleHook hook;  // run before every cycle (set_cycle_hook)
  double max_ratio = 0.0;
  double mean_ratio = 0.0;
  double runaway_step = 0.0;
  double bulk = 0.0, shear = 0.0;
  kernels::ContactLawParams contact_params{};
  /// True on the cycle that measures: ratios, unbalanced forces, reactions (the last cycle of each
  /// cycle(n) call).
  bool measure = true;

  // Zone stage
  std::vector<double> grain_bulk, grain_shear;
  std::vector<std::uint32_t> zone_blocks;  // first grain of every block, then the grain count
  std::vector<double> zone_fx, zone_fy, zone_fz, zone_applied;  // per grid point
  std::vector<std::uint8_t> zone_status;
  std::vector<std::uint8_t> zone_block_bad;

  // Sub-contact stage
  std::size_t twin_contacts = 0;           // sub-contacts of the faces: [0, twin_contacts)
  std::vector<std::uint32_t> face_blocks;  // first face of every block, then the face count
  std::vector<double> contact_fx, contact_fy, contact_fz;
  std::vector<double> contact_magnitude;  // |force| of each sub-contact, for the applied force
  std::vector<std::uint8_t> contact_event;
  std::vector<std::uint8_t> contact_block_event;  // face blocks, then blocks of general ones
  std::vector<double> point_contact_weight;       // signed weight of each gather entry

  // Grid-point stage
  std::vector<double> dux, duy, duz;
  std::vector<double> inverse_mass, real_mass;
  std::vector<double> nodal_stiffness;  // k_i of mass scaling (N/m)
  double largest_eigenvalue = 4.0;      // the bound on lambda_max(diag(k)^-1 K) the masses use
  std::vector<std::uint8_t> drive_x, drive_y, drive_z;
  std::vector<double> drive_vx, drive_vy, drive_vz;
  std::vector<double> reaction_x, reaction_y, reaction_z;  // -force on driven components, else 0
  std::vector<kernels::PointSummary> point_blocks;
  std::vector<double> load_x, load_y, load_z;  // external loads (N); empty until set_point_load
  std::array<Eigen::Vector3d, geometry::boundary_count> reaction;

  std::vector<Failure> failures;
  std::unique_ptr<ContactSearch> search;
  long searches = 0;
  /// Upper bound on how far any grid point has moved since the last search (m): the sum of the
  /// largest step of every cycle, reset by an exact measurement when it passes skin / 2.
  double moved_bound = 0.0;
  std::unique_ptr<tbb::task_arena> arena;
  std::unique_ptr<StepGraph> graph;

  // Local relaxation (set_local)
  LocalRelaxation local;
  bool local_enabled = false;              // wake_ratio > 0 and no contact search
  bool local_now = false;                  // this cycle runs over the active set
  double mean_applied = 0.0;               // of the last measuring cycle (N)
  std::vector<std::uint8_t> grain_active;  // 1: cycled (all 1 while whole-model cycles run)
  std::vector<std::uint32_t> face_grain_a, face_grain_b;
  std::vector<std::uint32_t> neighbour_offsets, neighbours;  // grains sharing a face
  Runs active_grains, idle_grains, active_faces;
  std::vector<std::uint8_t> local_zone_bad, local_face_event;  // per chunk
  LocalStats local_stats;

  Impl(model::Model& model, const Settings& s, std::vector<BoundaryCondition> c)
      : m(model), settings(s), conditions(std::move(c)) {
    reaction.fill(Eigen::Vector3d::Zero());
  }

  /// Runs body(b) for b in [0, blocks), in parallel unless serial.
  template <class Body>
  void for_each_block(std::size_t blocks, const Body& body) const {
    if (settings.serial) {
      for (std::size_t b = 0; b < blocks; ++b) body(b);
      return;
    }
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, blocks, 1),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                        for (std::size_t b = r.begin(); b < r.end(); ++b) body(b);
                      });
  }
  /// Runs body(b, begin, end) over fixed blocks of [first, n).
  template <class Body>
  void for_blocks(std::size_t first, std::size_t n, const Body& body) const {
    const std::size_t count = n > first ? n - first : 0;
    for_each_block(block_count(count), [&](std::size_t b) {
      body(b, first + b * block_size, first + std::min(count, (b + 1) * block_size));
    });
  }

  void validate() const;
  void setup();
  void size_contact_arrays();
  /// The drive and prescribed-velocity columns of one component (0 = x, 1 = y, 2 = z).
  std::vector<std::uint8_t>& drive_of(int component) {
    return component == 0 ? drive_x : component == 1 ? drive_y : drive_z;
  }
  std::vector<double>& velocity_of(int component) {
    return component == 0 ? drive_vx : component == 1 ? drive_vy : drive_vz;
  }
  bool broad_phase_due();
  void broad_phase_stage();
  void set_masses();
  /// Largest eigenvalue of diag(stiffness)^-1 K, K the elastic stiffness of the bonded model at
  /// the current configuration, by `steps` Lanczos steps (a lower bound that converges from below).
  double scaled_eigenvalue(const std::vector<double>& stiffness, int steps);
  /// The columns the zone and sub-contact passes read and write: the model's and the solver's
  /// (state()), or the scratch copies of the eigenvalue measurement.
  struct PassColumns {
    std::span<const double> x, y, z, dux, duy, duz;
    std::array<std::span<double>, 6> stress;  // xx, yy, zz, xy, yz, zx
    std::span<std::uint8_t> zone_status;
    std::span<double> zone_fx, zone_fy, zone_fz, zone_applied;
    std::span<double> face_nx, face_ny, face_nz;
    std::span<double> sn, tx, ty, tz, gap, tensile_strength, cohesion, tan_friction;
    std::span<const double> tan_residual;
    std::span<model::ContactState> state;
    std::span<double> fx, fy, fz, magnitude;
    std::span<std::uint8_t> event;
  };
  PassColumns state();
  kernels::ZonePassView zone_view(const PassColumns& s);
  kernels::ContactColumns contact_columns(const PassColumns& s, std::size_t begin, std::size_t end);
  kernels::FaceContactView face_view(const PassColumns& s);
  kernels::PointContactView general_view(const PassColumns& s);
  kernels::PointPassView point_view();
  void setup_local();
  /// After a measuring cycle with the local relaxation on: the new active set (LocalRelaxation).
  void update_active();
  void rebuild_runs();  // the active set's runs from grain_active
  void set_whole();
  void zone_stage();
  void contact_stage();
  void point_stage();
  void check_stage();
  void ratio_stage();
};

// ---------------------------------------------------------------------------------------------
// Set-up
// ---------------------------------------------------------------------------------------------

void Solver::Impl::validate() const {
  std::vector<Diagnostic> d;
  auto check = [&d](bool ok, const std::string& key, double value, const std::string& unit,
                    const std::string& range, const std::string& message) {
    if (!ok) d.push_back(Diagnostic{"", 0, 0, key, number(value), unit, range, message});
  };
  const auto& g = m.material.grain;
  const auto& c = m.material.contact;
  const double deg = 180.0 / std::numbers::pi;
  check(g.young > 0 && std::isfinite(g.young), "material.grain.young", g.young, "pressure (Pa)",
        "> 0", "the grain Young's modulus must be positive");
  check(g.poisson > -1.0 && g.poisson < 0.5, "material.grain.poisson", g.poisson, "dimensionless",
        "> -1 and < 0.5", "Poisson's ratio must lie in (-1, 0.5)");
  check(g.density > 0 && std::isfinite(g.density), "material.grain.density", g.density,
        "density (kg/m3)", "> 0", "the grain density must be positive");
  check(c.normal_stiffness > 0 && std::isfinite(c.normal_stiffness),
        "material.contact.normal_stiffness", c.normal_stiffness, "stiffness per area (Pa/m)", "> 0",
        "the normal stiffness must be positive");
  check(c.shear_stiffness > 0 && std::isfinite(c.shear_stiffness),
        "material.contact.shear_stiffness", c.shear_stiffness, "stiffness per area (Pa/m)", "> 0",
        "the shear stiffness must be positive");
  check(c.tensile_strength >= 0, "material.contact.tensile_strength", c.tensile_strength,
        "pressure (Pa)", ">= 0", "the tensile strength must not be negative");
  check(c.cohesion >= 0, "material.contact.cohesion", c.cohesion, "pressure (Pa)", ">= 0",
        "the cohesion must not be negative");
  check(c.friction >= 0 && c.friction < std::numbers::pi / 2, "material.contact.friction",
        c.friction * deg, "deg", ">= 0 and < 90 deg", "the friction angle must lie in [0, 90) deg");
  check(c.residual_friction >= 0 && c.residual_friction < std::numbers::pi / 2,
        "material.contact.residual_friction", c.residual_friction * deg, "deg", ">= 0 and < 90 deg",
        "the residual friction angle must lie in [0, 90) deg");
  check(settings.damping >= 0 && settings.damping < 1, "solver.damping", settings.damping,
        "dimensionless", ">= 0 and < 1", "local damping must lie in [0, 1)");
  // Undamped, a quasi-static model never settles (docs/limits.md: at 0 the ratio stays at 0.02;
  // at 0.02 it falls below 1e-3 within 3,000 cycles).
  check(settings.mode != Mode::quasi_static || settings.damping >= min_quasi_static_damping,
        "solver.damping", settings.damping, "dimensionless", ">= 0.01 and < 1 in quasi-static mode",
        "without damping a quasi-static model never settles; use mode = \"dynamic\" for an "
        "undamped model");
  check(settings.safety > 0 && settings.safety <= 1, "solver.safety", settings.safety,
        "dimensionless", "> 0 and <= 1", "the time-step safety factor must lie in (0, 1]");
  // Quasi-static masses give omega_max dt = 4 safety at most; central differences need <= 2
  // (docs/limits.md: the default specimen runs away at 0.8 by cycle 15, the small one at 0.6).
  check(settings.mode != Mode::quasi_static || settings.safety <= max_quasi_static_safety,
        "solver.safety", settings.safety, "dimensionless", "> 0 and <= 0.5 in quasi-static mode",
        "above 0.5 the scaled masses allow omega dt > 2 and the cycle runs away");
  check(settings.runaway_fraction > 0 && std::isfinite(settings.runaway_fraction),
        "solver.runaway_fraction", settings.runaway_fraction, "dimensionless", "> 0",
        "the runaway limit must be a positive fraction of the shortest zone edge");
  check(settings.gravity.allFinite(), "solver.gravity", settings.gravity.norm(),
        "acceleration (m/s2)", "finite", "gravity must be finite");
  check(settings.threads >= 0, "solver.threads", settings.threads, "", ">= 0",
        "the thread count must not be negative");
  if (settings.contact_search) {
    check(settings.skin > 0 && std::isfinite(settings.skin), "solver.skin", settings.skin,
          "length (m)", "> 0", "contact search needs a positive skin distance");
    check(settings.contact_gap >= 0 && settings.contact_gap <= 2 * settings.skin,
          "solver.contact_gap", settings.contact_gap, "length (m)", ">= 0 and <= 2 skin",
          "the detection gap must lie in [0, 2 skin]");
  }
  for (const auto& bc : conditions) {
    check(bc.component >= 0 && bc.component <= 2, "boundary.component", bc.component, "",
          "0, 1 or 2", "a boundary condition acts on x (0), y (1) or z (2)");
    check(std::isfinite(bc.velocity), "boundary.velocity", bc.velocity, "velocity (m/s)", "finite",
          "a prescribed velocity must be finite");
  }
  if (!m.consistent()) {
    d.push_back(Diagnostic{"", 0, 0, "model", "", "", "", "the model's stores are inconsistent"});
  }
  if (!d.empty()) throw InputError(std::move(d));
}

void Solver::Impl::setup() {
  const std::size_t np = m.points.size();
  const std::size_t nz = m.zones.size();
  const std::size_t ng = m.grains.size();
  bulk = kernels::bulk_modulus(m.material.grain.young, m.material.grain.poisson);
  shear = kernels::shear_modulus(m.material.grain.young, m.material.grain.poisson);
  contact_params = {m.material.contact.normal_stiffness, m.material.contact.shear_stiffness};
  grain_bulk.assign(ng, bulk);
  grain_shear.assign(ng, shear);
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

  // Runaway: no grid point may move more than a fraction of the shortest zone edge in one step.
  double shortest = std::numeric_limits<double>::infinity();
  for (std::size_t z = 0; z < nz; ++z) {
    const std::uint32_t n[4] = {m.zones.n0[z], m.zones.n1[z], m.zones.n2[z], m.zones.n3[z]};
    for (int i = 0; i < 4; ++i) {
      for (int j = i + 1; j < 4; ++j) {
        const double l =
            std::hypot(m.points.x[n[i]] - m.points.x[n[j]], m.points.y[n[i]] - m.points.y[n[j]],
                       m.points.z[n[i]] - m.points.z[n[j]]);
        shortest = std::min(shortest, l);
      }
    }
  }
  runaway_step = settings.runaway_fraction * (std::isfinite(shortest) ? shortest : 1.0);

  set_masses();

  const int threads =
      settings.threads > 0 ? settings.threads : tbb::this_task_arena::max_concurrency();
  arena = std::make_unique<tbb::task_arena>(threads);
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
  stages.push_back(
      {"grid_points",
       [this] { point_stage(); },
       {"zone_force", "contact_force", "contact_topology", "mass", "time_step"},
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

void Solver::Impl::set_masses() {
  const std::size_t np = m.points.size();
  nodal_stiffness.assign(np, 0.0);
  std::vector<double>& stiffness = nodal_stiffness;
  real_mass.assign(np, 0.0);
  const double modulus = bulk + 4.0 * shear / 3.0;
  for (std::size_t z = 0; z < m.zones.size(); ++z) {
    const std::uint32_t n[4] = {m.zones.n0[z], m.zones.n1[z], m.zones.n2[z], m.zones.n3[z]};
    std::array<Eigen::Vector3d, 4> p;
    for (int k = 0; k < 4; ++k)
      p[k] = Eigen::Vector3d(m.points.x[n[k]], m.points.y[n[k]], m.points.z[n[k]]);
    kernels::TetGradients t;
    if (!kernels::tet_gradients(p, t)) {
      throw SolverError("zone " + std::to_string(z) +
                        " is inverted or degenerate before cycling (volume " + number(t.volume) +
                        " m3)");
    }
    for (int k = 0; k < 4; ++k) {
      // FLAC-style nodal stiffness (K + 4G/3) V |grad N|^2 = (K + 4G/3) S^2 / (9 V).
      stiffness[n[k]] += modulus * t.volume * t.g.row(k).squaredNorm();
      real_mass[n[k]] += 0.25 * m.material.grain.density * t.volume;
    }
  }
  const double kc = std::max(contact_params.kn, contact_params.ks);
  const auto& c = m.contacts;
  for (std::size_t i = 0; i < c.size(); ++i) {
    const double k = kc * c.area[i];
    stiffness[c.a[i]] += k;
    stiffness[c.b0[i]] += k * c.w0[i];
    if (c.b1[i] != model::invalid_id) stiffness[c.b1[i]] += k * c.w1[i];
    if (c.b2[i] != model::invalid_id) stiffness[c.b2[i]] += k * c.w2[i];
  }
  auto& mass = m.points.mass;
  mass.assign(np, 0.0);
  inverse_mass.assign(np, 0.0);
  if (settings.mode == Mode::quasi_static) {
    // dt = 1 and kernels::stable_mass (m = 2 k dt^2, stable for any assembly of zones and springs,
    // see grid_point.hpp), scaled by (0.5 / safety)^2 so the default safety 0.5 is that rule: it
    // keeps lambda_max(M^-1 K) <= 4 max(k / m) = 8 safety^2 (2 at the default).
    dt = 1.0;
    double scale = std::pow(0.5 / settings.safety, 2);
    largest_eigenvalue = 4.0;
    if (settings.mass_bound == MassBound::measured) {
      // The same limit 8 safety^2 on lambda_max(M^-1 K), from the measured largest eigenvalue of
      // diag(k)^-1 K (Lanczos, converging from below) with a margin of 10 % for the steps not
      // taken and for the stiffening of zones as they deform; never above the worst case.
      largest_eigenvalue =
          std::min(4.0, measured_margin * scaled_eigenvalue(stiffness, lanczos_steps));
      scale *= largest_eigenvalue / 4.0;
    }
    for (std::size_t p = 0; p < np; ++p) mass[p] = scale * kernels::stable_mass(stiffness[p], dt);
  } else {
    // Real masses; dt = safety x the smallest critical step sqrt(m / k) of grid_point.hpp (which
    // already allows for the coupling of a grid point to its neighbours).
    double critical = std::numeric_limits<double>::infinity();
    for (std::size_t p = 0; p < np; ++p) {
      mass[p] = real_mass[p];
      if (stiffness[p] > 0 && mass[p] > 0)
        critical = std::min(critical, kernels::critical_time_step(mass[p], stiffness[p]));
    }
    dt = settings.safety * (std::isfinite(critical) ? critical : 1.0);
  }
  for (std::size_t p = 0; p < np; ++p) inverse_mass[p] = mass[p] > 0 ? 1.0 / mass[p] : 0.0;
}

double Solver::Impl::scaled_eigenvalue(const std::vector<double>& stiffness, int steps) {
  const std::size_t np = m.points.size();
  const std::size_t nz = m.zones.size();
  const std::size_t nc = m.contacts.size();
  auto& p = m.points;
  auto& cf = m.contact_faces;
  auto& c = m.contacts;
  // Scratch state: K v = -(force of the displacement eps v from the stress-free current
  // configuration), every sub-contact taken as bonded (the stiffest it can be). The passes are
  // the cycle's kernels on scratch columns, so the bound is that of the operator the cycle runs.
  std::vector<double> px(np), py(np), pz(np), ux(np), uy(np), uz(np);
  std::vector<double> fx(np), fy(np), fz(np), applied(np);
  std::array<std::vector<double>, 6> stress;
  std::vector<std::uint8_t> status(nz);
  std::vector<double> nx, ny, nz_, sn(nc), tx(nc), ty(nc), tz(nc), gap(nc), strong(nc, 1e300);
  std::vector<double> tan_friction = c.tan_friction, tan_residual = c.tan_residual;
  std::vector<model::ContactState> bonded(nc, model::ContactState::intact);
  std::vector<double> cfx(nc), cfy(nc), cfz(nc), magnitude(nc);
  std::vector<std::uint8_t> event(nc);
  const double eps_scale = 1e-9 * std::max(runaway_step, 1e-12);  // m, far below any zone
  auto apply = [&](const std::vector<double>& v, std::vector<double>& out) {
    for (std::size_t i = 0; i < np; ++i) {
      ux[i] = eps_scale * v[i];
      uy[i] = eps_scale * v[np + i];
      uz[i] = eps_scale * v[2 * np + i];
      px[i] = p.x[i] + ux[i];
      py[i] = p.y[i] + uy[i];
      pz[i] = p.z[i] + uz[i];
    }
    for (auto& column : stress) column.assign(nz, 0.0);
    std::fill(sn.begin(), sn.end(), 0.0);
    std::fill(tx.begin(), tx.end(), 0.0);
    std::fill(ty.begin(), ty.end(), 0.0);
    std::fill(tz.begin(), tz.end(), 0.0);
    std::fill(gap.begin(), gap.end(), 0.0);
    nx = cf.nx;
    ny = cf.ny;
    nz_ = cf.nz;
    const PassColumns scratch{px,
                              py,
                              pz,
                              ux,
                              uy,
                              uz,
                              {stress[0], stress[1], stress[2], stress[3], stress[4], stress[5]},
                              status,
                              fx,
                              fy,
                              fz,
                              applied,
                              nx,
                              ny,
                              nz_,
                              sn,
                              tx,
                              ty,
                              tz,
                              gap,
                              strong,
                              strong,
                              tan_friction,
                              tan_residual,
                              bonded,
                              cfx,
                              cfy,
                              cfz,
                              magnitude,
                              event};
    const kernels::ZonePassView zv = zone_view(scratch);
    for_each_block(zone_blocks.size() - 1, [&](std::size_t b) {
      kernels::zone_pass<false>(zv, zone_blocks[b], zone_blocks[b + 1]);
    });
    if (twin_contacts > 0) {
      const kernels::FaceContactView fv = face_view(scratch);
      for_each_block(face_blocks.size() - 1, [&](std::size_t b) {
        kernels::face_contact_pass<false>(fv, face_blocks[b], face_blocks[b + 1]);
      });
    }
    if (nc > twin_contacts) {
      kernels::point_contact_pass<false>(general_view(scratch), 0, nc - twin_contacts);
    }
    for (std::size_t i = 0; i < np; ++i) {
      double f[3] = {fx[i], fy[i], fz[i]};
      for (std::uint32_t k = m.point_contact_offsets[i]; k < m.point_contact_offsets[i + 1]; ++k) {
        const std::uint32_t contact = m.point_contacts[k] / 4;
        const double w = point_contact_weight[k];
        f[0] += w * cfx[contact];
        f[1] += w * cfy[contact];
        f[2] += w * cfz[contact];
      }
      out[i] = -f[0] / eps_scale;
      out[np + i] = -f[1] / eps_scale;
      out[2 * np + i] = -f[2] / eps_scale;
    }
  };
  // Lanczos on A = D^-1/2 K D^-1/2 (D = diag of the nodal stiffness, the same for a point's three
  // components), from a fixed pseudo-random start, so the result is deterministic.
  const std::size_t n = 3 * np;
  std::vector<double> root(n, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    const double k = stiffness[i % np];
    root[i] = k > 0 ? 1.0 / std::sqrt(k) : 0.0;
  }
  std::vector<double> q(n), q_old(n, 0.0), w(n), v(n), kv(n);
  std::uint64_t state_bits = 0x9e3779b97f4a7c15ull;
  double norm = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    state_bits = state_bits * 6364136223846793005ull + 1442695040888963407ull;
    q[i] = root[i] > 0 ? static_cast<double>(state_bits >> 11) / 9007199254740992.0 - 0.5 : 0.0;
    norm += q[i] * q[i];
  }
  if (!(norm > 0)) return 0.0;
  for (double& x : q) x /= std::sqrt(norm);
  std::vector<double> alpha, beta;
  double beta_old = 0.0;
  for (int j = 0; j < steps; ++j) {
    for (std::size_t i = 0; i < n; ++i) v[i] = root[i] * q[i];
    apply(v, kv);
    double a = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      w[i] = root[i] * kv[i] - beta_old * q_old[i];
      a += w[i] * q[i];
    }
    double b = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      w[i] -= a * q[i];
      b += w[i] * w[i];
    }
    b = std::sqrt(b);
    alpha.push_back(a);
    if (!(b > 0) || j + 1 == steps) break;
    beta.push_back(b);
    for (std::size_t i = 0; i < n; ++i) {
      q_old[i] = q[i];
      q[i] = w[i] / b;
    }
    beta_old = b;
  }
  // Largest eigenvalue of the tridiagonal matrix (alpha, beta), by bisection on its Sturm count.
  const std::size_t k = alpha.size();
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (std::size_t i = 0; i < k; ++i) {
    const double r = (i > 0 ? std::abs(beta[i - 1]) : 0.0) + (i + 1 < k ? std::abs(beta[i]) : 0.0);
    lo = std::min(lo, alpha[i] - r);
    hi = std::max(hi, alpha[i] + r);
  }
  auto above = [&](double x) {  // eigenvalues greater than x
    std::size_t count = 0;
    double d = 1.0;
    for (std::size_t i = 0; i < k; ++i) {
      const double off = i > 0 ? beta[i - 1] * beta[i - 1] : 0.0;
      d = alpha[i] - x - (i > 0 ? off / d : 0.0);
      if (d == 0.0) d = 1e-300;
      if (d > 0) ++count;
    }
    return count;
  };
  for (int it = 0; it < 200; ++it) {
    const double mid = 0.5 * (lo + hi);
    if (above(mid) > 0) {
      lo = mid;
    } else {
      hi = mid;
    }
  }
  return hi;
}

// ---------------------------------------------------------------------------------------------
// Stages: each wires a kernel pass over its blocks
// ---------------------------------------------------------------------------------------------

Solver::Impl::PassColumns Solver::Impl::state() {
  auto& p = m.points;
  auto& z = m.zones;
  auto& c = m.contacts;
  auto& cf = m.contact_faces;
  return {p.x,
          p.y,
          p.z,
          dux,
          duy,
          duz,
          {z.sxx, z.syy, z.szz, z.sxy, z.syz, z.szx},
          zone_status,
          zone_fx,
          zone_fy,
          zone_fz,
          zone_applied,
          cf.nx,
          cf.ny,
          cf.nz,
          c.sn,
          c.tx,
          c.ty,
          c.tz,
          c.gap,
          c.tensile_strength,
          c.cohesion,
          c.tan_friction,
          c.tan_residual,
          c.state,
          contact_fx,
          contact_fy,
          contact_fz,
          contact_magnitude,
          contact_event};
}

kernels::ZonePassView Solver::Impl::zone_view(const PassColumns& s) {
  auto& z = m.zones;
  return {s.x,
          s.y,
          s.z,
          s.dux,
          s.duy,
          s.duz,
          z.n0,
          z.n1,
          z.n2,
          z.n3,
          z.grain,
          s.stress[0],
          s.stress[1],
          s.stress[2],
          s.stress[3],
          s.stress[4],
          s.stress[5],
          s.zone_status,
          m.grains.zone_offsets,
          m.grains.point_offsets,
          grain_bulk,
          grain_shear,
          s.zone_fx,
          s.zone_fy,
          s.zone_fz,
          s.zone_applied};
}

kernels::ContactColumns Solver::Impl::contact_columns(const PassColumns& s, std::size_t begin,
                                                      std::size_t end) {
  const std::size_t n = end - begin;
  auto part = [&](auto column) { return column.subspan(begin, n); };
  return {part(std::span<const double>(m.contacts.area)),
          part(s.sn),
          part(s.tx),
          part(s.ty),
          part(s.tz),
          part(s.gap),
          part(s.tensile_strength),
          part(s.cohesion),
          part(s.tan_friction),
          part(s.tan_residual),
          part(s.state),
          part(s.fx),
          part(s.fy),
          part(s.fz),
          part(s.magnitude),
          part(s.event)};
}

kernels::FaceContactView Solver::Impl::face_view(const PassColumns& s) {
  auto& c = m.contacts;
  auto& cf = m.contact_faces;
  return {s.x,
          s.y,
          s.z,
          s.dux,
          s.duy,
          s.duz,
          cf.contact_offsets,
          cf.triangle_offsets,
          cf.a0,
          cf.a1,
          cf.a2,
          cf.b0,
          cf.b1,
          cf.b2,
          s.face_nx,
          s.face_ny,
          s.face_nz,
          std::span(c.a).first(twin_contacts),
          std::span(c.b0).first(twin_contacts),
          contact_columns(s, 0, twin_contacts),
          contact_params};
}

kernels::PointContactView Solver::Impl::general_view(const PassColumns& s) {
  auto& c = m.contacts;
  const std::size_t n = c.size() - twin_contacts;
  auto part = [&](auto& column) { return std::span(column).subspan(twin_contacts, n); };
  return {s.dux,         s.duy,
          s.duz,         part(c.a),
          part(c.b0),    part(c.b1),
          part(c.b2),    part(c.w0),
          part(c.w1),    part(c.w2),
          part(c.nx),    part(c.ny),
          part(c.nz),    contact_columns(s, twin_contacts, c.size()),
          contact_params};
}

kernels::PointPassView Solver::Impl::point_view() {
  auto& p = m.points;
  kernels::PointPassView v;
  v.x = p.x;
  v.y = p.y;
  v.z = p.z;
  v.vx = p.vx;
  v.vy = p.vy;
  v.vz = p.vz;
  v.dux = dux;
  v.duy = duy;
  v.duz = duz;
  v.fx = p.fx;
  v.fy = p.fy;
  v.fz = p.fz;
  v.zone_fx = zone_fx;
  v.zone_fy = zone_fy;
  v.zone_fz = zone_fz;
  v.zone_applied = zone_applied;
  v.contact_offsets = m.point_contact_offsets;
  v.contact_entries = m.point_contacts;
  v.entry_weight = point_contact_weight;
  v.twin_contacts = twin_contacts;
  v.contact_fx = contact_fx;
  v.contact_fy = contact_fy;
  v.contact_fz = contact_fz;
  v.contact_magnitude = contact_magnitude;
  v.inverse_mass = inverse_mass;
  v.real_mass = real_mass;
  v.drive_x = drive_x;
  v.drive_y = drive_y;
  v.drive_z = drive_z;
  v.drive_vx = drive_vx;
  v.drive_vy = drive_vy;
  v.drive_vz = drive_vz;
  v.reaction_x = reaction_x;
  v.reaction_y = reaction_y;
  v.reaction_z = reaction_z;
  v.boundary = p.boundary;
  v.load_x = load_x;
  v.load_y = load_y;
  v.load_z = load_z;
  v.gravity_x = settings.gravity.x();
  v.gravity_y = settings.gravity.y();
  v.gravity_z = settings.gravity.z();
  v.dt = dt;
  v.alpha = settings.damping;
  v.runaway_step = runaway_step;
  return v;
}

void Solver::Impl::zone_stage() {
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

void Solver::Impl::point_stage() {
  const kernels::PointPassView view = point_view();
  const bool sums = measure;
  if (local_now) {
    // The active grains step; on a measuring cycle the grains at rest are measured too.
    const Runs& a = active_grains;
    const Runs& idle = idle_grains;
    const std::size_t na = a.chunk_count();
    const auto& offsets = m.grains.point_offsets;
    for_each_block(na + (sums ? idle.chunk_count() : 0), [&](std::size_t b) {
      kernels::PointSummary out;
      const Runs& r = b < na ? a : idle;
      const std::size_t chunk = b < na ? b : b - na;
      for (std::uint32_t k = r.chunks[chunk]; k < r.chunks[chunk + 1]; ++k) {
        const std::size_t begin = offsets[r.first[k]], end = offsets[r.last[k]];
        kernels::merge(out, b >= na ? kernels::point_balance(view, begin, end)
                            : sums  ? kernels::point_pass<true>(view, begin, end)
                                    : kernels::point_pass<false>(view, begin, end));
      }
      point_blocks[b] = out;
    });
    return;
  }
  for_blocks(0, m.points.size(), [&](std::size_t b, std::size_t begin, std::size_t end) {
    point_blocks[b] = sums ? kernels::point_pass<true>(view, begin, end)
                           : kernels::point_pass<false>(view, begin, end);
  });
}

void Solver::Impl::check_stage() {
  ++cycle;
  time += dt;
  double largest_step = 0.0;
  for (const auto& block : point_blocks) {
    if (block.bad_point != model::invalid_id) {
      const std::uint32_t i = block.bad_point;
      const auto& p = m.points;
      throw SolverError("cycle " + std::to_string(cycle) + ": grid point " + std::to_string(i) +
                        " (grain " + std::to_string(p.grain[i]) + ") has force (" +
                        number(block.bad_force[0]) + ", " + number(block.bad_force[1]) + ", " +
                        number(block.bad_force[2]) + ") N and step (" + number(dux[i]) + ", " +
                        number(duy[i]) + ", " + number(duz[i]) +
                        ") m: a NaN or a runaway (step limit " + number(runaway_step) + " m)");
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
      if (!contact_event[i]) continue;
      const auto mode =
          contact_event[i] == static_cast<std::uint8_t>(kernels::ContactEvent::broke_tension)
              ? model::ContactState::broken_tension
              : model::ContactState::broken_shear;
      failures.push_back({static_cast<std::uint32_t>(i), cycle, time, real_time, mode});
      m.contacts.failure_cycle[i] = cycle;
      m.contacts.failure_time[i] = time;
      m.contacts.failure_real_time[i] = real_time;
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
// Local relaxation
// ---------------------------------------------------------------------------------------------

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
  // The first search, in the solver's arena so that it uses the solver's threads.
  if (impl_->search) impl_->arena->execute([this] { impl_->broad_phase_stage(); });
}

Solver::~Solver() = default;

void Solver::cycle(long n) {
  auto& im = *impl_;
  for (long k = 0; k < n; ++k) {
    if (im.hook) im.hook();
    im.measure = k == n - 1;
    if (im.settings.serial) {
      im.graph->run_serial();
    } else {
      im.arena->execute([this] { impl_->graph->run_graph(); });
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
    cycle(n);
    r.cycles += n;
    if (impl_->max_ratio < ratio_target) {
      r.converged = true;
      break;
    }
  }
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
  c.state[i] = mode;
  c.tensile_strength[i] = 0.0;
  c.cohesion[i] = 0.0;
  c.tan_friction[i] = c.tan_residual[i];
  if (mode == model::ContactState::broken_tension || c.sn[i] < 0) {
    c.sn[i] = 0.0;
    c.tx[i] = c.ty[i] = c.tz[i] = 0.0;
  } else {
    const double t = std::sqrt(c.tx[i] * c.tx[i] + c.ty[i] * c.ty[i] + c.tz[i] * c.tz[i]);
    const double limit = c.sn[i] * c.tan_friction[i];
    if (t > limit) {
      const double f = limit / t;
      c.tx[i] *= f;
      c.ty[i] *= f;
      c.tz[i] *= f;
    }
  }
  impl_->failures.push_back({i, impl_->cycle, impl_->time, impl_->real_time, mode});
  c.failure_cycle[i] = impl_->cycle;
  c.failure_time[i] = impl_->time;
  c.failure_real_time[i] = impl_->real_time;
}
std::string Solver::graph_dot() const {
  return impl_->graph->dot();
}
Eigen::Vector3d Solver::reaction(std::span<const std::uint32_t> points) const {
  const auto& im = *impl_;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const std::uint32_t i : points) {
    if (i >= im.m.points.size()) {
      throw InputError(Diagnostic{"", 0, 0, "point", std::to_string(i), "",
                                  "< " + std::to_string(im.m.points.size()), "no such grid point"});
    }
    sum += Eigen::Vector3d(im.reaction_x[i], im.reaction_y[i], im.reaction_z[i]);
  }
  return sum;
}

std::vector<StageTime> Solver::stage_times() const {
  const StepGraph& g = *impl_->graph;
  std::vector<StageTime> out;
  for (std::size_t i = 0; i < g.stages().size(); ++i)
    out.push_back({g.stages()[i].name, g.stage_seconds()[i], g.stage_runs()[i]});
  return out;
}
Eigen::Vector3d Solver::boundary_force(geometry::Boundary tag) const {
  return impl_->reaction[static_cast<std::size_t>(tag)];
}

void Solver::set_velocity(geometry::Boundary tag, int component, double velocity) {
  auto& im = *impl_;
  const std::uint8_t bit = static_cast<std::uint8_t>(1u << static_cast<unsigned>(tag));
  auto& drive = im.drive_of(component);
  auto& prescribed = im.velocity_of(component);
  bool wakes = false;  // a grain at rest set moving
  for (std::size_t p = 0; p < im.m.points.size(); ++p) {
    if ((im.m.points.boundary[p] & bit) && drive[p] == static_cast<std::uint8_t>(Drive::velocity)) {
      prescribed[p] = velocity;
      wakes = wakes || (velocity != 0.0 && !im.grain_active[im.m.points.grain[p]]);
    }
  }
  // The local relaxation's lists hold only the grains that were moving: whole-model cycles until
  // the next measuring cycle rebuilds them with this one.
  if (wakes && im.local_now) im.set_whole();
}

std::size_t Solver::bytes_per_cycle(bool measured) const {
  auto& im = *impl_;
  kernels::Traffic t;
  const Impl::PassColumns s = im.state();
  kernels::count_traffic(im.zone_view(s), measured, t);
  kernels::count_traffic(im.face_view(s), measured, t);
  kernels::count_traffic(im.general_view(s), measured, t);
  kernels::count_traffic(im.point_view(), measured, t);
  return t.bytes;
}

void Solver::set_point_drive(std::uint32_t point, int component, Drive drive, double velocity) {
  auto& im = *impl_;
  std::vector<Diagnostic> d;
  if (point >= im.m.points.size()) {
    d.push_back(Diagnostic{"", 0, 0, "point", std::to_string(point), "",
                           "< " + std::to_string(im.m.points.size()), "no such grid point"});
  }
  if (component < 0 || component > 2) {
    d.push_back(Diagnostic{"", 0, 0, "component", std::to_string(component), "", "0, 1 or 2",
                           "a drive acts on x (0), y (1) or z (2)"});
  }
  if (!std::isfinite(velocity)) {
    d.push_back(Diagnostic{"", 0, 0, "velocity", number(velocity), "velocity (m/s)", "finite",
                           "a prescribed velocity must be finite"});
  }
  if (!d.empty()) throw InputError(std::move(d));
  auto& drives = im.drive_of(component);
  auto& prescribed = im.velocity_of(component);
  drives[point] = static_cast<std::uint8_t>(drive);
  prescribed[point] = drive == Drive::velocity ? velocity : 0.0;
  if (im.local_now && !im.grain_active[im.m.points.grain[point]]) im.set_whole();
  if (drive == Drive::free) {
    auto& held = component == 0 ? im.reaction_x : component == 1 ? im.reaction_y : im.reaction_z;
    held[point] = 0.0;
  }
}

void Solver::set_point_load(std::uint32_t point, const Eigen::Vector3d& force) {
  auto& im = *impl_;
  if (point >= im.m.points.size() || !force.allFinite()) {
    throw InputError(
        Diagnostic{"", 0, 0, "point_load", std::to_string(point), "force (N)",
                   "a grid point < " + std::to_string(im.m.points.size()) + " and a finite force",
                   "no such grid point, or a force that is not finite"});
  }
  if (im.load_x.empty()) {
    const std::size_t np = im.m.points.size();
    im.load_x.assign(np, 0.0);
    im.load_y.assign(np, 0.0);
    im.load_z.assign(np, 0.0);
  }
  im.load_x[point] = force.x();
  im.load_y[point] = force.y();
  im.load_z[point] = force.z();
  // A load on a grain at rest: whole-model cycles until the next measuring cycle wakes it.
  if (im.local_now && !im.grain_active[im.m.points.grain[point]]) im.set_whole();
}

Eigen::Vector3d Solver::point_load(std::uint32_t point) const {
  const auto& im = *impl_;
  if (im.load_x.empty() || point >= im.load_x.size()) return Eigen::Vector3d::Zero();
  return {im.load_x[point], im.load_y[point], im.load_z[point]};
}

double Solver::kinetic_energy() const {
  const auto& p = impl_->m.points;
  double e = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i)
    e += 0.5 * p.mass[i] * (p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i] + p.vz[i] * p.vz[i]);
  return e;
}

double Solver::strain_energy() const {
  const auto& m = impl_->m;
  const double young = m.material.grain.young;
  const double nu = m.material.grain.poisson;
  double e = 0.0;
  const auto& z = m.zones;
  const auto& p = m.points;
  for (std::size_t i = 0; i < z.size(); ++i) {
    std::array<Eigen::Vector3d, 4> q;
    const std::uint32_t n[4] = {z.n0[i], z.n1[i], z.n2[i], z.n3[i]};
    for (int k = 0; k < 4; ++k) q[k] = Eigen::Vector3d(p.x[n[k]], p.y[n[k]], p.z[n[k]]);
    const double volume = kernels::tet_volume(q);
    const double trace = z.sxx[i] + z.syy[i] + z.szz[i];
    const double contraction =
        z.sxx[i] * z.sxx[i] + z.syy[i] * z.syy[i] + z.szz[i] * z.szz[i] +
        2.0 * (z.sxy[i] * z.sxy[i] + z.syz[i] * z.syz[i] + z.szx[i] * z.szx[i]);
    // U = V / 2 sigma : C^-1 : sigma, C^-1 sigma = (1 + nu) / E sigma - nu / E tr(sigma) I.
    e += 0.5 * volume * ((1.0 + nu) / young * contraction - nu / young * trace * trace);
  }
  const auto& c = m.contacts;
  const double kn = impl_->contact_params.kn;
  const double ks = impl_->contact_params.ks;
  for (std::size_t i = 0; i < c.size(); ++i) {
    e += c.area[i] * (c.sn[i] * c.sn[i] / (2.0 * kn) +
                      (c.tx[i] * c.tx[i] + c.ty[i] * c.ty[i] + c.tz[i] * c.tz[i]) / (2.0 * ks));
  }
  return e;
}

// ---------------------------------------------------------------------------------------------
// Checkpoints
// ---------------------------------------------------------------------------------------------

void Solver::save_state(StateBag& b) const {
  const auto& im = *impl_;
  if (im.search) throw std::runtime_error("checkpoint: a solver with contact search is not saved");
  b.put("solver.clock", std::vector<double>{im.time, im.real_time, im.max_ratio, im.mean_ratio,
                                            im.mean_applied, im.moved_bound, im.dt});
  b.put("solver.cycle", std::vector<std::int64_t>{im.cycle, im.measure ? 1 : 0,
                                                  im.local_enabled ? 1 : 0, im.local_now ? 1 : 0});
  std::vector<double> reaction;
  for (const auto& r : im.reaction) reaction.insert(reaction.end(), {r[0], r[1], r[2]});
  b.put("solver.reaction", reaction);
  b.put("solver.drive_x", im.drive_x);
  b.put("solver.drive_y", im.drive_y);
  b.put("solver.drive_z", im.drive_z);
  b.put("solver.drive_vx", im.drive_vx);
  b.put("solver.drive_vy", im.drive_vy);
  b.put("solver.drive_vz", im.drive_vz);
  b.put("solver.reaction_x", im.reaction_x);
  b.put("solver.reaction_y", im.reaction_y);
  b.put("solver.reaction_z", im.reaction_z);
  b.put("solver.load_x", im.load_x);
  b.put("solver.load_y", im.load_y);
  b.put("solver.load_z", im.load_z);
  b.put("solver.dux", im.dux);
  b.put("solver.duy", im.duy);
  b.put("solver.duz", im.duz);
  b.put("solver.inverse_mass", im.inverse_mass);
  b.put("solver.grain_active", im.grain_active);
  if (im.local_now) {
    // The grains at rest keep the forces their zones and sub-contacts last gave their grid
    // points; the next cycles gather them without computing them again.
    b.put("solver.zone_fx", im.zone_fx);
    b.put("solver.zone_fy", im.zone_fy);
    b.put("solver.zone_fz", im.zone_fz);
    b.put("solver.zone_applied", im.zone_applied);
    b.put("solver.contact_fx", im.contact_fx);
    b.put("solver.contact_fy", im.contact_fy);
    b.put("solver.contact_fz", im.contact_fz);
    b.put("solver.contact_magnitude", im.contact_magnitude);
  }
  const LocalStats& st = im.local_stats;
  b.put("solver.local_stats",
        std::vector<double>{static_cast<double>(st.local_cycles),
                            static_cast<double>(st.whole_cycles), st.zone_cycles,
                            static_cast<double>(st.largest_active_zones),
                            static_cast<double>(st.last_active_zones)});
  std::vector<std::uint32_t> fid;
  std::vector<std::int64_t> fcycle;
  std::vector<double> ftime, freal;
  std::vector<std::uint8_t> fmode;
  for (const Failure& f : im.failures) {
    fid.push_back(f.sub_contact);
    fcycle.push_back(f.cycle);
    ftime.push_back(f.time);
    freal.push_back(f.real_time);
    fmode.push_back(static_cast<std::uint8_t>(f.mode));
  }
  b.put("solver.failures.sub_contact", fid);
  b.put("solver.failures.cycle", fcycle);
  b.put("solver.failures.time", ftime);
  b.put("solver.failures.real_time", freal);
  b.put("solver.failures.mode", fmode);
}

void Solver::load_state(const StateBag& b) {
  auto& im = *impl_;
  std::vector<double> clock;
  b.get("solver.clock", clock, 7);
  im.time = clock[0];
  im.real_time = clock[1];
  im.max_ratio = clock[2];
  im.mean_ratio = clock[3];
  im.mean_applied = clock[4];
  im.moved_bound = clock[5];
  im.dt = clock[6];
  std::vector<std::int64_t> flags;
  b.get("solver.cycle", flags, 4);
  im.cycle = flags[0];
  im.measure = flags[1] != 0;
  if ((flags[2] != 0) != im.local_enabled)
    throw std::runtime_error("checkpoint: the local relaxation was set differently");
  std::vector<double> reaction;
  b.get("solver.reaction", reaction, 3 * im.reaction.size());
  for (std::size_t t = 0; t < im.reaction.size(); ++t)
    im.reaction[t] = Eigen::Vector3d(reaction[3 * t], reaction[3 * t + 1], reaction[3 * t + 2]);
  const std::size_t np = im.m.points.size();
  b.get("solver.drive_x", im.drive_x, np);
  b.get("solver.drive_y", im.drive_y, np);
  b.get("solver.drive_z", im.drive_z, np);
  b.get("solver.drive_vx", im.drive_vx, np);
  b.get("solver.drive_vy", im.drive_vy, np);
  b.get("solver.drive_vz", im.drive_vz, np);
  b.get("solver.reaction_x", im.reaction_x, im.reaction_x.size());
  b.get("solver.reaction_y", im.reaction_y, im.reaction_y.size());
  b.get("solver.reaction_z", im.reaction_z, im.reaction_z.size());
  b.get("solver.load_x", im.load_x);
  b.get("solver.load_y", im.load_y);
  b.get("solver.load_z", im.load_z);
  b.get("solver.dux", im.dux, im.dux.size());
  b.get("solver.duy", im.duy, im.duy.size());
  b.get("solver.duz", im.duz, im.duz.size());
  b.get("solver.inverse_mass", im.inverse_mass, im.inverse_mass.size());
  b.get("solver.grain_active", im.grain_active, im.m.grains.size());
  std::vector<double> st;
  b.get("solver.local_stats", st, 5);
  im.local_stats.local_cycles = static_cast<long>(st[0]);
  im.local_stats.whole_cycles = static_cast<long>(st[1]);
  im.local_stats.zone_cycles = st[2];
  im.local_stats.largest_active_zones = static_cast<std::size_t>(st[3]);
  im.local_stats.last_active_zones = static_cast<std::size_t>(st[4]);
  std::vector<std::uint32_t> fid;
  std::vector<std::int64_t> fcycle;
  std::vector<double> ftime, freal;
  std::vector<std::uint8_t> fmode;
  b.get("solver.failures.sub_contact", fid);
  b.get("solver.failures.cycle", fcycle, fid.size());
  b.get("solver.failures.time", ftime, fid.size());
  b.get("solver.failures.real_time", freal, fid.size());
  b.get("solver.failures.mode", fmode, fid.size());
  im.failures.clear();
  for (std::size_t i = 0; i < fid.size(); ++i)
    im.failures.push_back({fid[i], static_cast<long>(fcycle[i]), ftime[i], freal[i],
                           static_cast<model::ContactState>(fmode[i])});
  // The active set's runs, as the last measuring cycle left them.
  if (flags[3] != 0) {
    b.get("solver.zone_fx", im.zone_fx, im.zone_fx.size());
    b.get("solver.zone_fy", im.zone_fy, im.zone_fy.size());
    b.get("solver.zone_fz", im.zone_fz, im.zone_fz.size());
    b.get("solver.zone_applied", im.zone_applied, im.zone_applied.size());
    b.get("solver.contact_fx", im.contact_fx, im.contact_fx.size());
    b.get("solver.contact_fy", im.contact_fy, im.contact_fy.size());
    b.get("solver.contact_fz", im.contact_fz, im.contact_fz.size());
    b.get("solver.contact_magnitude", im.contact_magnitude, im.contact_magnitude.size());
    im.rebuild_runs();
  } else {
    im.local_now = false;
    im.point_blocks.assign(block_count(im.m.points.size()), kernels::PointSummary{});
  }
}

}  // namespace gbm::solver
