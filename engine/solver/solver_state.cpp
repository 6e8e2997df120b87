/// @file solver_state.cpp
/// The solver's state in a checkpoint: what save_state writes and load_state reads back, by name.

#include "engine/solver/solver_impl.hpp"

#include <stdexcept>
#include "engine/core/diagnostics.hpp"
#include "engine/core/state.hpp"

namespace gbm::solver {

using namespace detail;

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
  if (im.pressure_on) {
    // The follower pressure: its triangles, value and the constant loads beside it.
    std::vector<std::uint32_t> flat;
    for (std::size_t t = 0; t < im.pressure_t0.size(); ++t)
      flat.insert(flat.end(), {im.pressure_t0[t], im.pressure_t1[t], im.pressure_t2[t]});
    b.put("solver.pressure_triangles", flat);
    b.put_scalar("solver.pressure", im.pressure);
    b.put("solver.base_x", im.base_x);
    b.put("solver.base_y", im.base_y);
    b.put("solver.base_z", im.base_z);
  }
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
  // A pressure is in the checkpoint when one acted (and none is left on otherwise).
  std::vector<std::uint32_t> flat;
  double pressure = 0.0;
  if (b.f64.count("solver.pressure")) {
    b.get("solver.pressure_triangles", flat);
    pressure = b.scalar("solver.pressure");
  }
  const std::vector<double> lx = im.load_x, ly = im.load_y, lz = im.load_z;
  im.pressure_on = false;
  im.pressure_points.clear();
  const bool local_now = im.local_now;  // the active set is read below
  im.local_now = false;
  im.install_pressure(flat, pressure);
  im.local_now = local_now;
  if (!flat.empty()) {
    b.get("solver.base_x", im.base_x, np);
    b.get("solver.base_y", im.base_y, np);
    b.get("solver.base_z", im.base_z, np);
  }
  im.load_x = lx;
  im.load_y = ly;
  im.load_z = lz;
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
