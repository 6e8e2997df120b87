/// @file solver.cpp
/// The mechanical cycle: stages, executors, mass scaling, ratios and run-time checks.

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
#include "engine/solver/contact_search.hpp"
#include "engine/solver/step_graph.hpp"
#include "kernels/contact_law.hpp"
#include "kernels/grid_point.hpp"
#include "kernels/tetrahedron.hpp"

namespace gbm::solver {

namespace {

/// Items per block: parallel loops and reductions work on these fixed blocks, so results do not
/// depend on the number of threads.
constexpr std::size_t block_size = 2048;

std::size_t block_count(std::size_t n) {
  return (n + block_size - 1) / block_size;
}

std::string number(double v) {
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

/// Per-block results of the grid-point stage.
struct PointBlock {
  double max_unbalanced = 0;
  double sum_unbalanced = 0;
  double sum_applied = 0;
  std::uint32_t bad_point = model::invalid_id;  ///< first grid point with a NaN or a runaway
  std::array<Eigen::Vector3d, geometry::boundary_count> reaction;
  PointBlock() { reaction.fill(Eigen::Vector3d::Zero()); }
};

}  // namespace

struct Solver::Impl {
  model::Model& m;
  Settings settings;
  std::vector<BoundaryCondition> conditions;
  double dt = 1.0;
  double time = 0.0;
  long cycle = 0;
  double max_ratio = 0.0;
  double mean_ratio = 0.0;
  double runaway_step = 0.0;
  double bulk = 0.0, shear = 0.0;
  kernels::ContactLawParams contact_params{};

  // Zone stage
  std::vector<double> zone_bulk, zone_shear;
  std::vector<double> corner_fx, corner_fy, corner_fz;
  std::vector<std::uint8_t> zone_status;
  std::vector<std::uint8_t> zone_block_bad;
  std::vector<std::uint32_t> point_corner_offsets, point_corners;

  // Sub-contact stage
  std::vector<double> face_nx, face_ny, face_nz;
  std::vector<std::uint32_t> contact_face;
  std::vector<double> contact_fx, contact_fy, contact_fz;
  std::vector<double> contact_magnitude;  // |force| of each sub-contact, for the applied force
  std::vector<std::uint8_t> contact_event;
  std::vector<std::uint8_t> contact_block_event;
  std::vector<double> point_contact_weight;  // signed weight of each gather entry of the model

  // Grid-point stage
  std::vector<double> dux, duy, duz;
  std::vector<double> inverse_mass, real_mass;
  std::vector<std::uint8_t> drive_x, drive_y, drive_z;
  std::vector<double> drive_vx, drive_vy, drive_vz;
  std::vector<double> reaction_x, reaction_y, reaction_z;  // -force on driven components, else 0
  std::vector<PointBlock> point_blocks;
  std::array<Eigen::Vector3d, geometry::boundary_count> reaction;

  std::vector<Failure> failures;
  std::unique_ptr<ContactSearch> search;
  long searches = 0;
  std::unique_ptr<tbb::task_arena> arena;
  std::unique_ptr<StepGraph> graph;

  Impl(model::Model& model, const Settings& s, std::vector<BoundaryCondition> c)
      : m(model), settings(s), conditions(std::move(c)) {
    reaction.fill(Eigen::Vector3d::Zero());
  }

  /// Runs body(begin, end) over fixed blocks of [0, n), in parallel unless serial.
  template <class Body>
  void for_blocks(std::size_t n, const Body& body) const {
    const std::size_t blocks = block_count(n);
    if (settings.serial) {
      for (std::size_t b = 0; b < blocks; ++b)
        body(b, b * block_size, std::min(n, (b + 1) * block_size));
      return;
    }
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, blocks, 1),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                        for (std::size_t b = r.begin(); b < r.end(); ++b) {
                          body(b, b * block_size, std::min(n, (b + 1) * block_size));
                        }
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
  void broad_phase_stage();
  void set_masses();
  void zone_stage();
  void contact_stage();
  void point_stage();
  void monitor_stage();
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
  check(settings.safety > 0 && settings.safety <= 1, "solver.safety", settings.safety,
        "dimensionless", "> 0 and <= 1", "the time-step safety factor must lie in (0, 1]");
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
  bulk = kernels::bulk_modulus(m.material.grain.young, m.material.grain.poisson);
  shear = kernels::shear_modulus(m.material.grain.young, m.material.grain.poisson);
  contact_params = {m.material.contact.normal_stiffness, m.material.contact.shear_stiffness};
  zone_bulk.assign(nz, bulk);
  zone_shear.assign(nz, shear);
  corner_fx.assign(4 * nz, 0.0);
  corner_fy.assign(4 * nz, 0.0);
  corner_fz.assign(4 * nz, 0.0);
  zone_status.assign(nz, 0);
  zone_block_bad.assign(block_count(nz), 0);

  // Grid point -> zone corners, ascending (the fixed gather order).
  point_corner_offsets.assign(np + 1, 0);
  const std::uint32_t* nodes[4] = {m.zones.n0.data(), m.zones.n1.data(), m.zones.n2.data(),
                                   m.zones.n3.data()};
  for (std::size_t z = 0; z < nz; ++z) {
    for (int k = 0; k < 4; ++k) ++point_corner_offsets[nodes[k][z] + 1];
  }
  for (std::size_t p = 0; p < np; ++p) point_corner_offsets[p + 1] += point_corner_offsets[p];
  point_corners.assign(point_corner_offsets.back(), 0);
  std::vector<std::uint32_t> fill(point_corner_offsets.begin(), point_corner_offsets.end() - 1);
  for (std::size_t z = 0; z < nz; ++z) {
    for (int k = 0; k < 4; ++k)
      point_corners[fill[nodes[k][z]]++] = static_cast<std::uint32_t>(4 * z + k);
  }

  size_contact_arrays();

  dux.assign(np, 0.0);
  duy.assign(np, 0.0);
  duz.assign(np, 0.0);
  drive_x.assign(np, 0);
  drive_y.assign(np, 0);
  drive_z.assign(np, 0);
  drive_vx.assign(np, 0.0);
  reaction_x.assign(np, 0.0);
  reaction_y.assign(np, 0.0);
  reaction_z.assign(np, 0.0);
  drive_vy.assign(np, 0.0);
  drive_vz.assign(np, 0.0);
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
  point_blocks.assign(block_count(np), PointBlock{});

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
  std::vector<Stage> stages;
  stages.push_back({"broad_phase",
                    [this] { broad_phase_stage(); },
                    {"position"},
                    {"contact_topology", "mass", "time_step"},
                    [this] { return search && search->needed(m); }});
  stages.push_back({"zones",
                    [this] { zone_stage(); },
                    {"position", "displacement_increment"},
                    {"zone_stress", "corner_force", "zone_status"},
                    {}});
  stages.push_back({"sub_contacts",
                    [this] { contact_stage(); },
                    {"position", "displacement_increment", "contact_topology"},
                    {"contact_stress", "contact_force", "contact_event", "face_normal"},
                    {}});
  stages.push_back({"grid_points",
                    [this] { point_stage(); },
                    {"corner_force", "contact_force", "contact_topology", "mass", "time_step"},
                    {"position", "velocity", "displacement_increment", "unbalanced_force"},
                    {}});
  stages.push_back({"monitors",
                    [this] { monitor_stage(); },
                    {"unbalanced_force", "zone_status", "contact_event", "time_step"},
                    {"ratios", "failures"},
                    {}});
  // A flow graph runs its tasks in the arena it was built in: build it inside ours.
  arena->execute([&] { graph = std::make_unique<StepGraph>(std::move(stages)); });
}

void Solver::Impl::size_contact_arrays() {
  const std::size_t nc = m.contacts.size();
  const std::size_t nf = m.contact_faces.size();
  face_nx.assign(nf, 0.0);
  face_ny.assign(nf, 0.0);
  face_nz.assign(nf, 0.0);
  contact_face.assign(nc, model::invalid_id);
  for (std::size_t f = 0; f < nf; ++f) {
    for (std::uint32_t k = m.contact_faces.contact_offsets[f];
         k < m.contact_faces.contact_offsets[f + 1]; ++k) {
      contact_face[k] = static_cast<std::uint32_t>(f);
    }
  }
  contact_fx.assign(nc, 0.0);
  contact_fy.assign(nc, 0.0);
  contact_fz.assign(nc, 0.0);
  contact_event.assign(nc, 0);
  contact_block_event.assign(block_count(nc), 0);
  contact_magnitude.assign(nc, 0.0);
  // The signed weight of every gather entry: -1 on side A, w0..w2 on side B.
  const auto& c = m.contacts;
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

void Solver::Impl::broad_phase_stage() {
  const SearchResult r = search->search(m);
  ++searches;
  if (r.created > 0 || r.retired > 0) {
    size_contact_arrays();
    set_masses();
  }
}

void Solver::Impl::set_masses() {
  const std::size_t np = m.points.size();
  std::vector<double> stiffness(np, 0.0);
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
    // see grid_point.hpp), scaled by (0.5 / safety)^2 so the default safety 0.5 is that rule.
    dt = 1.0;
    const double scale = std::pow(0.5 / settings.safety, 2);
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

// ---------------------------------------------------------------------------------------------
// Stages
// ---------------------------------------------------------------------------------------------

void Solver::Impl::zone_stage() {
  auto& z = m.zones;
  auto& p = m.points;
  const kernels::ZoneView view{p.x,       p.y,       p.z,       dux,        duy,       duz,
                               z.n0,      z.n1,      z.n2,      z.n3,       zone_bulk, zone_shear,
                               z.sxx,     z.syy,     z.szz,     z.sxy,      z.syz,     z.szx,
                               corner_fx, corner_fy, corner_fz, zone_status};
  for_blocks(z.size(), [&](std::size_t b, std::size_t begin, std::size_t end) {
    kernels::zone_pass(view, begin, end);
    std::uint8_t bad = 0;
    for (std::size_t i = begin; i < end; ++i) bad |= zone_status[i];
    zone_block_bad[b] = bad;
  });
}

void Solver::Impl::contact_stage() {
  auto& p = m.points;
  auto& c = m.contacts;
  const auto& cf = m.contact_faces;
  if (search) search->update_normals(m);
  // Current normal of every face from the mid-surface of its two sides.
  for_blocks(cf.size(), [&](std::size_t, std::size_t begin, std::size_t end) {
    for (std::size_t f = begin; f < end; ++f) {
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      for (std::uint32_t k = cf.triangle_offsets[f]; k < cf.triangle_offsets[f + 1]; ++k) {
        auto mid = [&](std::uint32_t a, std::uint32_t b) {
          return Eigen::Vector3d(0.5 * (p.x[a] + p.x[b]), 0.5 * (p.y[a] + p.y[b]),
                                 0.5 * (p.z[a] + p.z[b]));
        };
        const Eigen::Vector3d q0 = mid(cf.a0[k], cf.b0[k]);
        const Eigen::Vector3d q1 = mid(cf.a1[k], cf.b1[k]);
        const Eigen::Vector3d q2 = mid(cf.a2[k], cf.b2[k]);
        sum += (q1 - q0).cross(q2 - q0);
      }
      const double norm = sum.norm();
      if (norm > 0) sum /= norm;
      face_nx[f] = sum.x();
      face_ny[f] = sum.y();
      face_nz[f] = sum.z();
    }
  });
  for_blocks(c.size(), [&](std::size_t b, std::size_t begin, std::size_t end) {
    std::uint8_t any = 0;
    for (std::size_t i = begin; i < end; ++i) {
      const Eigen::Vector3d normal_old(c.nx[i], c.ny[i], c.nz[i]);
      const std::uint32_t f = contact_face[i];
      const Eigen::Vector3d normal =
          f != model::invalid_id ? Eigen::Vector3d(face_nx[f], face_ny[f], face_nz[f]) : normal_old;
      Eigen::Vector3d du = c.w0[i] * Eigen::Vector3d(dux[c.b0[i]], duy[c.b0[i]], duz[c.b0[i]]);
      if (c.b1[i] != model::invalid_id)
        du += c.w1[i] * Eigen::Vector3d(dux[c.b1[i]], duy[c.b1[i]], duz[c.b1[i]]);
      if (c.b2[i] != model::invalid_id)
        du += c.w2[i] * Eigen::Vector3d(dux[c.b2[i]], duy[c.b2[i]], duz[c.b2[i]]);
      du -= Eigen::Vector3d(dux[c.a[i]], duy[c.a[i]], duz[c.a[i]]);
      kernels::ContactStress s;
      s.sn = c.sn[i];
      s.ts = Eigen::Vector3d(c.tx[i], c.ty[i], c.tz[i]);
      s.tensile_strength = c.tensile_strength[i];
      s.cohesion = c.cohesion[i];
      s.tan_friction = c.tan_friction[i];
      s.tan_residual_friction = c.tan_residual[i];
      s.state = c.state[i];
      const kernels::ContactEvent event =
          kernels::contact_update(contact_params, normal_old, normal, du, s);
      c.sn[i] = s.sn;
      c.tx[i] = s.ts.x();
      c.ty[i] = s.ts.y();
      c.tz[i] = s.ts.z();
      if (event != kernels::ContactEvent::none) {  // strengths change only when a bond breaks
        c.tensile_strength[i] = s.tensile_strength;
        c.cohesion[i] = s.cohesion;
        c.tan_friction[i] = s.tan_friction;
        c.state[i] = s.state;
      }
      c.nx[i] = normal.x();
      c.ny[i] = normal.y();
      c.nz[i] = normal.z();
      const Eigen::Vector3d force = kernels::contact_traction(s, normal) * c.area[i];
      contact_fx[i] = force.x();
      contact_fy[i] = force.y();
      contact_fz[i] = force.z();
      contact_magnitude[i] = force.norm();
      contact_event[i] = static_cast<std::uint8_t>(event);
      any |= contact_event[i];
    }
    contact_block_event[b] = any;
  });
}

void Solver::Impl::point_stage() {
  auto& p = m.points;
  const double alpha = settings.damping;
  const Eigen::Vector3d gravity = settings.gravity;
  for_blocks(p.size(), [&](std::size_t b, std::size_t begin, std::size_t end) {
    PointBlock block;
    for (std::size_t i = begin; i < end; ++i) {
      Eigen::Vector3d force = gravity * real_mass[i];
      double applied = force.norm();
      for (std::uint32_t k = point_corner_offsets[i]; k < point_corner_offsets[i + 1]; ++k) {
        const std::uint32_t corner = point_corners[k];
        const Eigen::Vector3d f(corner_fx[corner], corner_fy[corner], corner_fz[corner]);
        force += f;
        applied += f.norm();
      }
      for (std::uint32_t k = m.point_contact_offsets[i]; k < m.point_contact_offsets[i + 1]; ++k) {
        const std::uint32_t contact = m.point_contacts[k] / 4;
        const double weight = point_contact_weight[k];
        const Eigen::Vector3d f =
            weight * Eigen::Vector3d(contact_fx[contact], contact_fy[contact], contact_fz[contact]);
        force += f;
        applied += std::abs(weight) * contact_magnitude[contact];
      }
      const std::uint8_t drives[3] = {drive_x[i], drive_y[i], drive_z[i]};
      const double prescribed[3] = {drive_vx[i], drive_vy[i], drive_vz[i]};
      double* x[3] = {&p.x[i], &p.y[i], &p.z[i]};
      double* v[3] = {&p.vx[i], &p.vy[i], &p.vz[i]};
      double* du[3] = {&dux[i], &duy[i], &duz[i]};
      double* unbalanced[3] = {&p.fx[i], &p.fy[i], &p.fz[i]};
      double* held[3] = {&reaction_x[i], &reaction_y[i], &reaction_z[i]};
      for (int d = 0; d < 3; ++d) {
        const double f = force[d];
        if (drives[d] == static_cast<std::uint8_t>(Drive::free)) {
          *unbalanced[d] = f;
          *v[d] += (f - alpha * std::abs(f) * ((*v[d] > 0) - (*v[d] < 0))) * dt * inverse_mass[i];
        } else {
          // The boundary holds the grid point: it supplies -f (the reaction).
          *unbalanced[d] = 0.0;
          *held[d] = -f;
          *v[d] = prescribed[d];
          for (int tag = 1; tag < geometry::boundary_count; ++tag) {
            if (p.boundary[i] & (1u << tag)) block.reaction[tag][d] -= f;
          }
        }
        *du[d] = *v[d] * dt;
        *x[d] += *du[d];
      }
      const double magnitude = std::sqrt(p.fx[i] * p.fx[i] + p.fy[i] * p.fy[i] + p.fz[i] * p.fz[i]);
      block.max_unbalanced = std::max(block.max_unbalanced, magnitude);
      block.sum_unbalanced += magnitude;
      block.sum_applied += applied;
      const double step = std::sqrt(dux[i] * dux[i] + duy[i] * duy[i] + duz[i] * duz[i]);
      if (block.bad_point == model::invalid_id &&
          (!std::isfinite(magnitude) || !std::isfinite(step) || step > runaway_step)) {
        block.bad_point = static_cast<std::uint32_t>(i);
      }
    }
    point_blocks[b] = block;
  });
}

void Solver::Impl::monitor_stage() {
  ++cycle;
  time += dt;
  double max_unbalanced = 0.0;
  double sum_unbalanced = 0.0;
  double sum_applied = 0.0;
  reaction.fill(Eigen::Vector3d::Zero());
  for (const auto& block : point_blocks) {
    if (block.bad_point != model::invalid_id) {
      const std::uint32_t i = block.bad_point;
      const auto& p = m.points;
      throw SolverError("cycle " + std::to_string(cycle) + ": grid point " + std::to_string(i) +
                        " (grain " + std::to_string(p.grain[i]) + ") has force (" +
                        number(p.fx[i]) + ", " + number(p.fy[i]) + ", " + number(p.fz[i]) +
                        ") N and step (" + number(dux[i]) + ", " + number(duy[i]) + ", " +
                        number(duz[i]) + ") m: a NaN or a runaway (step limit " +
                        number(runaway_step) + " m)");
    }
    max_unbalanced = std::max(max_unbalanced, block.max_unbalanced);
    sum_unbalanced += block.sum_unbalanced;
    sum_applied += block.sum_applied;
    for (int t = 0; t < geometry::boundary_count; ++t) reaction[t] += block.reaction[t];
  }
  for (std::size_t b = 0; b < zone_block_bad.size(); ++b) {
    if (!zone_block_bad[b]) continue;
    for (std::size_t z = b * block_size; z < std::min(m.zones.size(), (b + 1) * block_size); ++z) {
      if (zone_status[z]) {
        throw SolverError("cycle " + std::to_string(cycle) + ": zone " + std::to_string(z) +
                          " of grain " + std::to_string(m.zones.grain[z]) +
                          " is inverted or degenerate");
      }
    }
  }
  for (std::size_t b = 0; b < contact_block_event.size(); ++b) {
    if (!contact_block_event[b]) continue;
    for (std::size_t i = b * block_size; i < std::min(m.contacts.size(), (b + 1) * block_size);
         ++i) {
      if (!contact_event[i]) continue;
      const auto mode =
          contact_event[i] == static_cast<std::uint8_t>(kernels::ContactEvent::broke_tension)
              ? model::ContactState::broken_tension
              : model::ContactState::broken_shear;
      failures.push_back({static_cast<std::uint32_t>(i), cycle, time, mode});
      m.contacts.failure_cycle[i] = cycle;
      m.contacts.failure_time[i] = time;
    }
  }
  const std::size_t n = std::max<std::size_t>(m.points.size(), 1);
  const double mean_applied = sum_applied / static_cast<double>(n);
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
  if (impl_->search) impl_->broad_phase_stage();
}

Solver::~Solver() = default;

void Solver::cycle(long n) {
  for (long k = 0; k < n; ++k) {
    if (impl_->settings.serial) {
      impl_->graph->run_serial();
    } else {
      impl_->arena->execute([this] { impl_->graph->run_graph(); });
    }
  }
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

double Solver::time_step() const {
  return impl_->dt;
}
double Solver::time() const {
  return impl_->time;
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
  for (std::size_t p = 0; p < im.m.points.size(); ++p) {
    if ((im.m.points.boundary[p] & bit) && drive[p] == static_cast<std::uint8_t>(Drive::velocity))
      prescribed[p] = velocity;
  }
}

std::size_t Solver::bytes_per_cycle() const {
  const auto& im = *impl_;
  const std::size_t np = im.m.points.size();
  const std::size_t nz = im.m.zones.size();
  const std::size_t nc = im.m.contacts.size();
  const std::size_t nt = im.m.contact_faces.a0.size();
  const std::size_t d = sizeof(double);
  const std::size_t u = sizeof(std::uint32_t);
  std::size_t bytes = 0;
  // zones: positions and increments (6 per point), node ids, moduli, stress in and out, corner
  // forces
  bytes += np * 6 * d + nz * (4 * u + 2 * d + 12 * d + 12 * d + 1);
  // face normals: both sides' triangle corners and the positions they read
  bytes += nt * 6 * u + im.m.contact_faces.size() * 3 * d;
  // sub-contacts: ids, weights, area, normal (in and out), stress (in and out) and strengths (in;
  // written only when a bond breaks), force and its magnitude, state and event
  bytes += nc * (4 * u + 3 * d + d + 6 * d + (8 + 4) * d + 4 * d + 1 + 1);
  // grid points: gather lists, forces read back, position/velocity/increment (in and out), masses,
  // drives, unbalanced force
  bytes += (np + 1) * u + im.point_corners.size() * u + 12 * nz * d;
  bytes += (np + 1) * u + im.m.point_contacts.size() * (u + d) + 4 * nc * d;
  bytes += np * (3 * 2 * d + 3 * 2 * d + 3 * d + 2 * d + 3 + 3 * d + 3 * d + 1);
  return bytes;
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
  if (drive == Drive::free) {
    auto& held = component == 0 ? im.reaction_x : component == 1 ? im.reaction_y : im.reaction_z;
    held[point] = 0.0;
  }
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

}  // namespace gbm::solver
