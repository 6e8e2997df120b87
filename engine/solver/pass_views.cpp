/// @file pass_views.cpp
/// The views each kernel pass reads and writes: spans over the model's and the solver's columns.

#include "engine/solver/solver_impl.hpp"

namespace gbm::solver {

using namespace detail;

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
  // A mineral specimen's own stiffnesses (empty spans otherwise: the law's).
  auto own = [&](const std::vector<double>& column) {
    return column.empty() ? std::span<const double>{} : part(std::span<const double>(column));
  };
  kernels::ContactColumns columns{part(std::span<const double>(m.contacts.area)),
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
  columns.kn = own(m.contacts.kn);
  columns.ks = own(m.contacts.ks);
  return columns;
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

}  // namespace gbm::solver
