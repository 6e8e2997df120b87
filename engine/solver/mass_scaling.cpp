/// @file mass_scaling.cpp
/// Mass scaling: each grid point's mass from its nodal stiffness, and the bound on the largest
/// eigenvalue of diag(k)^-1 K that makes the unit time step stable (docs/solver.md).

#include "engine/solver/solver_impl.hpp"

#include <cmath>
#include <limits>
#include <numbers>
#include "engine/core/diagnostics.hpp"
#include "kernels/tetrahedron.hpp"

namespace gbm::solver {

using namespace detail;

void Solver::Impl::set_masses() {
  const std::size_t np = m.points.size();
  nodal_stiffness.assign(np, 0.0);
  std::vector<double>& stiffness = nodal_stiffness;
  real_mass.assign(np, 0.0);
  for (std::size_t z = 0; z < m.zones.size(); ++z) {
    const std::uint32_t g = m.zones.grain[z];
    const double modulus = grain_bulk[g] + 4.0 * grain_shear[g] / 3.0;
    const double density = m.grain_material(g).density;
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
      real_mass[n[k]] += 0.25 * density * t.volume;
    }
  }
  const double kc = std::max(contact_params.kn, contact_params.ks);
  const auto& c = m.contacts;
  const bool own = !c.kn.empty();  // a mineral specimen's springs
  for (std::size_t i = 0; i < c.size(); ++i) {
    const double k = (own ? std::max(c.kn[i], c.ks[i]) : kc) * c.area[i];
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
  const double eps_scale =
      1e-9 * std::max(settings.runaway_fraction * shortest_edge, 1e-12);  // m, far below any zone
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

}  // namespace gbm::solver
