/// @file energy.cpp
/// The model's kinetic and strain energies (the energy balance of the verification tests).

#include "engine/solver/solver_impl.hpp"

#include <cmath>
#include "kernels/tetrahedron.hpp"

namespace gbm::solver {

using namespace detail;

double Solver::kinetic_energy() const {
  const auto& p = impl_->m.points;
  double e = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i)
    e += 0.5 * p.mass[i] * (p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i] + p.vz[i] * p.vz[i]);
  return e;
}

double Solver::strain_energy() const {
  const auto& m = impl_->m;
  double e = 0.0;
  const auto& z = m.zones;
  const auto& p = m.points;
  for (std::size_t i = 0; i < z.size(); ++i) {
    std::array<Eigen::Vector3d, 4> q;
    const std::uint32_t n[4] = {z.n0[i], z.n1[i], z.n2[i], z.n3[i]};
    for (int k = 0; k < 4; ++k) q[k] = Eigen::Vector3d(p.x[n[k]], p.y[n[k]], p.z[n[k]]);
    const model::GrainMaterial& g = m.grain_material(z.grain[i]);
    const double young = g.young, nu = g.poisson;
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
  const bool own = !c.kn.empty();  // a mineral specimen's springs
  for (std::size_t i = 0; i < c.size(); ++i) {
    const double kn_i = own ? c.kn[i] : kn, ks_i = own ? c.ks[i] : ks;
    e += c.area[i] * (c.sn[i] * c.sn[i] / (2.0 * kn_i) +
                      (c.tx[i] * c.tx[i] + c.ty[i] * c.ty[i] + c.tz[i] * c.tz[i]) / (2.0 * ks_i));
  }
  return e;
}

}  // namespace gbm::solver
