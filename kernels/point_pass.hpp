#pragma once
/// @file point_pass.hpp
/// The grid-point pass of the mechanical cycle: per grid point, the zone forces (summed by the
/// zone pass), the sub-contact forces (gathered through a fixed-order list), body force, then per
/// component either local damping and central differences (free) or the prescribed velocity
/// (driven), and the checks and sums that the unbalanced-force ratio and the boundary reactions
/// need (grid_point.hpp has the equations of damping and integration; these are its functions).
///
/// EQUATIONS, per grid point i and component d
/// - f = zone force + sum over the gather entries of (signed weight) x (sub-contact force)
///   + external load + m g, the sub-contact sum in entry order. A twin pair's entries have weight
///   -1 (side A) and +1 (side B); other sub-contacts' entries carry -1 on side A and w_k on side B.
/// - Free: f_d = f - alpha |f| sign(v) (damped_force), v += f_d dt / m, du = v dt, x += du.
/// - Driven (fixed or prescribed velocity): v = prescribed, du = v dt, x += du; the boundary
/// supplies
///   -f (the reaction) and the unbalanced force is 0.
/// - Checks: a step |du| above the runaway limit, or not finite, marks the grid point bad (the
///   first of the range is reported with its force).
/// - Measure cycles only: the unbalanced force is stored; the range's largest and summed
///   unbalanced-force magnitudes, the summed "applied" force (zone part + sum |weight| |F| of its
///   sub-contacts + |m g|), the reactions per driven point and per boundary tag.
///
/// UNITS: m, m/s, s, kg, N.
///
/// DATA LAYOUT ASSUMPTIONS
/// - contact_offsets (size points + 1) and contact_entries: entry = 4 x sub-contact + slot (0 =
///   side A, 1..3 = b0..b2), ascending sub-contact id per grid point; entry_weight holds the
///   signed weight of every entry (-1 and +1 for a twin pair). Reading it for every entry makes
///   the pass 19 % faster at one thread than telling a twin pair's sign from its slot
///   (docs/solver.md, "What each pass's time is made of").
/// - Drives: one byte per grid point and component, 0 = free (solver::Drive::free), otherwise
///   driven at drive_v; boundary holds one bit per boundary tag (tags 1..boundary_tags - 1).
///
/// READS the zone force and applied columns, the gather lists, sub-contact forces (and magnitudes
/// when Measure), masses, drives, boundary bits; READS AND WRITES x, y, z, vx, vy, vz; WRITES
/// dux, duy, duz, and (Measure) fx, fy, fz and the reactions of driven components, for grid
/// points in [begin, end) only. No allocation, no I/O, no exceptions, no globals.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>

#include "kernels/grid_point.hpp"
#include "kernels/traffic.hpp"

namespace gbm::kernels {

/// Boundary tags a grid point can carry (bits of its boundary byte).
inline constexpr int boundary_tags = 8;

struct PointPassView {
  // Grid points: state
  std::span<double> x, y, z;        ///< positions (m)
  std::span<double> vx, vy, vz;     ///< velocities at half steps (m/s)
  std::span<double> dux, duy, duz;  ///< out: this step's increments (m)
  std::span<double> fx, fy, fz;     ///< out on Measure cycles: unbalanced force (N)
  // Forces in
  std::span<const double> zone_fx, zone_fy, zone_fz;  ///< sum of zone corner forces (N)
  std::span<const double> zone_applied;               ///< sum of their magnitudes (N)
  std::span<const std::uint32_t> contact_offsets, contact_entries;
  std::span<const double> entry_weight;                        ///< signed weight of every entry
  std::span<const double> contact_fx, contact_fy, contact_fz;  ///< force on side B (N)
  std::span<const double> contact_magnitude;                   ///< |force| (N), Measure
  // Masses, drives, boundary
  std::span<const double> inverse_mass;  ///< 1 / inertial mass (1/kg)
  std::span<const double> real_mass;     ///< real mass, for gravity (kg)
  std::span<const std::uint8_t> drive_x, drive_y, drive_z;
  std::span<const double> drive_vx, drive_vy, drive_vz;  ///< prescribed velocities (m/s)
  std::span<double> reaction_x, reaction_y, reaction_z;  ///< out on Measure cycles (N)
  /// Out on Measure cycles when not empty: each grid point's |unbalanced force| and the applied
  /// force the ratio normalises by (N), from which measure_summary sums a range again (a
  /// distributed run sums the ranks' grid points in the one order of a single process).
  std::span<double> magnitude, applied;
  std::span<const std::uint8_t> boundary;
  /// External loads on the grid points (N), a traction boundary's share per point; empty: none.
  std::span<const double> load_x, load_y, load_z;
  // Parameters
  double gravity_x = 0, gravity_y = 0, gravity_z = 0;  ///< (m/s2)
  double dt = 1;
  double alpha = 0.8;       ///< local damping factor
  double runaway_step = 0;  ///< largest allowed |du| (m)
};

/// What a range of grid points reports to the monitors.
struct PointSummary {
  std::uint32_t bad_point = std::numeric_limits<std::uint32_t>::max();  ///< first bad one
  std::array<double, 3> bad_force{};                                    ///< its force (N)
  double max_step = 0;                                                  ///< largest |du| (m)
  // Measure cycles only
  double max_unbalanced = 0;  ///< largest |unbalanced force| (N)
  double sum_unbalanced = 0;
  double sum_applied = 0;
  std::array<std::array<double, 3>, boundary_tags> reaction{};  ///< per tag: force of the boundary
};

/// Adds grid point i's measures to a range's: the summary's rules, kept in one place so that
/// point_pass, point_balance and measure_summary sum the same terms in the same order.
inline void add_measures(PointSummary& out, double magnitude, double applied) noexcept {
  out.max_unbalanced = std::max(out.max_unbalanced, magnitude);
  out.sum_unbalanced += magnitude;
  out.sum_applied += applied;
}
/// Adds the reaction -f of a driven component d of a grid point with boundary `bits` to every
/// tag it carries.
inline void add_reaction(PointSummary& out, std::uint8_t bits, int d, double f) noexcept {
  for (int tag = 1; tag < boundary_tags; ++tag) {
    if (bits & (1u << tag)) out.reaction[tag][d] -= f;
  }
}

/// The force on grid point i: its zone force, its sub-contacts' forces in entry order, gravity;
/// with Measure, `applied` gets the magnitudes the ratio normalises by.
template <bool Measure>
inline void gather_force(const PointPassView& v, std::size_t i, bool gravity, double (&force)[3],
                         double& applied) noexcept {
  force[0] = v.zone_fx[i];
  force[1] = v.zone_fy[i];
  force[2] = v.zone_fz[i];
  applied = 0.0;
  if constexpr (Measure) applied = v.zone_applied[i];
  for (std::uint32_t k = v.contact_offsets[i]; k < v.contact_offsets[i + 1]; ++k) {
    const std::uint32_t entry = v.contact_entries[k];
    const std::uint32_t contact = entry / 4;
    const double fcx = v.contact_fx[contact], fcy = v.contact_fy[contact],
                 fcz = v.contact_fz[contact];
    const double w = v.entry_weight[k];
    force[0] += w * fcx;
    force[1] += w * fcy;
    force[2] += w * fcz;
    if constexpr (Measure) applied += std::abs(w) * v.contact_magnitude[contact];
  }
  if (!v.load_x.empty()) {
    const double lx = v.load_x[i], ly = v.load_y[i], lz = v.load_z[i];
    force[0] += lx;
    force[1] += ly;
    force[2] += lz;
    if constexpr (Measure) applied += std::sqrt(lx * lx + ly * ly + lz * lz);
  }
  if (gravity) {
    const double m = v.real_mass[i];
    force[0] += v.gravity_x * m;
    force[1] += v.gravity_y * m;
    force[2] += v.gravity_z * m;
    if constexpr (Measure)
      applied += m * std::sqrt(v.gravity_x * v.gravity_x + v.gravity_y * v.gravity_y +
                               v.gravity_z * v.gravity_z);
  }
}

/// Grid points [begin, end), one step.
template <bool Measure>
inline PointSummary point_pass(const PointPassView& v, std::size_t begin,
                               std::size_t end) noexcept {
  PointSummary out;
  const bool gravity = v.gravity_x != 0.0 || v.gravity_y != 0.0 || v.gravity_z != 0.0;
  double max_step2 = 0.0;
  for (std::size_t i = begin; i < end; ++i) {
    double force[3];
    double applied;
    gather_force<Measure>(v, i, gravity, force, applied);
    const std::uint8_t drives[3] = {v.drive_x[i], v.drive_y[i], v.drive_z[i]};
    double* x[3] = {&v.x[i], &v.y[i], &v.z[i]};
    double* vel[3] = {&v.vx[i], &v.vy[i], &v.vz[i]};
    double* du[3] = {&v.dux[i], &v.duy[i], &v.duz[i]};
    double unbalanced[3] = {force[0], force[1], force[2]};
    const double inverse_mass = v.inverse_mass[i];
    if ((drives[0] | drives[1] | drives[2]) == 0) {
      // A free grid point (almost all of them): the three components straight through.
      integrate_component(v.x[i], v.vx[i], v.dux[i], force[0], inverse_mass, v.dt, v.alpha);
      integrate_component(v.y[i], v.vy[i], v.duy[i], force[1], inverse_mass, v.dt, v.alpha);
      integrate_component(v.z[i], v.vz[i], v.duz[i], force[2], inverse_mass, v.dt, v.alpha);
    } else {
      for (int d = 0; d < 3; ++d) {
        const double f = force[d];
        if (drives[d] == 0) {
          integrate_component(*x[d], *vel[d], *du[d], f, inverse_mass, v.dt, v.alpha);
          continue;
        }
        unbalanced[d] = 0.0;
        const double prescribed = d == 0 ? v.drive_vx[i] : d == 1 ? v.drive_vy[i] : v.drive_vz[i];
        *vel[d] = prescribed;
        *du[d] = prescribed * v.dt;
        *x[d] += *du[d];
        if constexpr (Measure) {
          // The boundary holds the grid point: it supplies -f (the reaction).
          (d == 0 ? v.reaction_x : d == 1 ? v.reaction_y : v.reaction_z)[i] = -f;
          add_reaction(out, v.boundary[i], d, f);
        }
      }
    }
    const double step2 = *du[0] * *du[0] + *du[1] * *du[1] + *du[2] * *du[2];
    max_step2 = step2 > max_step2 ? step2 : max_step2;
    bool bad = !(step2 <= v.runaway_step * v.runaway_step);
    if constexpr (Measure) {
      v.fx[i] = unbalanced[0];
      v.fy[i] = unbalanced[1];
      v.fz[i] = unbalanced[2];
      const double magnitude =
          std::sqrt(unbalanced[0] * unbalanced[0] + unbalanced[1] * unbalanced[1] +
                    unbalanced[2] * unbalanced[2]);
      add_measures(out, magnitude, applied);
      if (!v.magnitude.empty()) {
        v.magnitude[i] = magnitude;
        v.applied[i] = applied;
      }
      bad = bad || !std::isfinite(magnitude);
    }
    if (bad && out.bad_point == std::numeric_limits<std::uint32_t>::max()) {
      out.bad_point = static_cast<std::uint32_t>(i);
      out.bad_force = {force[0], force[1], force[2]};
    }
  }
  out.max_step = std::sqrt(max_step2);
  return out;
}

/// Grid points [begin, end) measured without a step: the unbalanced force, the sums and the
/// reactions of point_pass<true>, with positions, velocities and increments left as they are (the
/// solver's local relaxation measures the grid points at rest outside its active set with it).
inline PointSummary point_balance(const PointPassView& v, std::size_t begin,
                                  std::size_t end) noexcept {
  PointSummary out;
  const bool gravity = v.gravity_x != 0.0 || v.gravity_y != 0.0 || v.gravity_z != 0.0;
  for (std::size_t i = begin; i < end; ++i) {
    double force[3];
    double applied;
    gather_force<true>(v, i, gravity, force, applied);
    const std::uint8_t drives[3] = {v.drive_x[i], v.drive_y[i], v.drive_z[i]};
    for (int d = 0; d < 3; ++d) {
      if (drives[d] == 0) continue;
      const double f = force[d];
      force[d] = 0.0;
      (d == 0 ? v.reaction_x : d == 1 ? v.reaction_y : v.reaction_z)[i] = -f;
      add_reaction(out, v.boundary[i], d, f);
    }
    v.fx[i] = force[0];
    v.fy[i] = force[1];
    v.fz[i] = force[2];
    const double magnitude =
        std::sqrt(force[0] * force[0] + force[1] * force[1] + force[2] * force[2]);
    add_measures(out, magnitude, applied);
    if (!v.magnitude.empty()) {
      v.magnitude[i] = magnitude;
      v.applied[i] = applied;
    }
    if (!std::isfinite(magnitude) && out.bad_point == std::numeric_limits<std::uint32_t>::max()) {
      out.bad_point = static_cast<std::uint32_t>(i);
      out.bad_force = {force[0], force[1], force[2]};
    }
  }
  return out;
}

/// The measures of a point_pass<true> (or point_balance) over [begin, end) summed again from the
/// columns it wrote (magnitude, applied, the reactions of the driven components): the same
/// maxima, sums and reactions, bit for bit, wherever those grid points were stepped. bad_point
/// and max_step are not part of it.
inline PointSummary measure_summary(const PointPassView& v, std::size_t begin,
                                    std::size_t end) noexcept {
  PointSummary out;
  for (std::size_t i = begin; i < end; ++i) {
    const std::uint8_t drives[3] = {v.drive_x[i], v.drive_y[i], v.drive_z[i]};
    for (int d = 0; d < 3; ++d) {
      if (drives[d] == 0) continue;
      const double r = (d == 0 ? v.reaction_x : d == 1 ? v.reaction_y : v.reaction_z)[i];
      add_reaction(out, v.boundary[i], d, -r);
    }
    add_measures(out, v.magnitude[i], v.applied[i]);
  }
  return out;
}

/// Adds the summary of a later range to `into`: the first bad point stays, maxima and sums
/// combine (in call order, so a fixed order of ranges gives fixed sums).
inline void merge(PointSummary& into, const PointSummary& s) noexcept {
  if (into.bad_point == std::numeric_limits<std::uint32_t>::max()) {
    into.bad_point = s.bad_point;
    into.bad_force = s.bad_force;
  }
  into.max_step = std::max(into.max_step, s.max_step);
  into.max_unbalanced = std::max(into.max_unbalanced, s.max_unbalanced);
  into.sum_unbalanced += s.sum_unbalanced;
  into.sum_applied += s.sum_applied;
  for (int tag = 0; tag < boundary_tags; ++tag)
    for (int d = 0; d < 3; ++d) into.reaction[tag][d] += s.reaction[tag][d];
}

/// The columns point_pass moves over all grid points. The prescribed velocities and reactions
/// are touched at driven grid points only (the platens), a small share left out of the count.
inline void count_traffic(const PointPassView& v, bool measure, Traffic& t) {
  for (const auto& c : {v.x, v.y, v.z, v.vx, v.vy, v.vz}) t.update(c);
  for (const auto& c : {v.dux, v.duy, v.duz}) t.write(c);
  if (measure) {
    for (const auto& c : {v.fx, v.fy, v.fz}) t.write(c);
    t.read(v.zone_applied);
    t.read(v.contact_magnitude);
  }
  for (const auto& c : {v.zone_fx, v.zone_fy, v.zone_fz}) t.read(c);
  t.read(v.contact_offsets);
  t.read(v.contact_entries);
  t.read(v.entry_weight);
  for (const auto& c : {v.contact_fx, v.contact_fy, v.contact_fz}) t.read(c);
  t.read(v.inverse_mass);
  if (v.gravity_x != 0.0 || v.gravity_y != 0.0 || v.gravity_z != 0.0) t.read(v.real_mass);
  for (const auto& c : {v.drive_x, v.drive_y, v.drive_z}) t.read(c);
  if (measure) t.read(v.boundary);
  for (const auto& c : {v.load_x, v.load_y, v.load_z}) t.read(c);
}

}  // namespace gbm::kernels
