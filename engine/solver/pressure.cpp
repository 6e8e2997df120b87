/// @file pressure.cpp
/// The follower pressure on surface triangles (a triaxial test's membrane): its lists, its stage
/// and the loads it adds (kernels/pressure.hpp).

#include "engine/solver/solver_impl.hpp"

#include <cmath>

#include "engine/core/diagnostics.hpp"

namespace gbm::solver {

using namespace detail;

kernels::PressureView Solver::Impl::pressure_view() {
  kernels::PressureView v;
  v.x = m.points.x;
  v.y = m.points.y;
  v.z = m.points.z;
  v.t0 = pressure_t0;
  v.t1 = pressure_t1;
  v.t2 = pressure_t2;
  v.points = pressure_points;
  v.offsets = pressure_offsets;
  v.entries = pressure_entries;
  v.base_x = base_x;
  v.base_y = base_y;
  v.base_z = base_z;
  v.load_x = load_x;
  v.load_y = load_y;
  v.load_z = load_z;
  v.pressure = pressure;
  return v;
}

void Solver::Impl::pressure_stage() {
  const kernels::PressureView view = pressure_view();
  if (dist) {
    // A rank loads its own grid points: a surface triangle is a zone's face, so its corners are
    // one grain's, and each point's load is the single process's.
    const std::vector<std::uint32_t>& own = dist->pressure_points;
    for_blocks(0, own.size(), [&](std::size_t, std::size_t begin, std::size_t end) {
      for (std::size_t k = begin; k < end; ++k) kernels::pressure_pass(view, own[k], own[k] + 1);
    });
    return;
  }
  for_blocks(0, pressure_points.size(), [&](std::size_t, std::size_t begin, std::size_t end) {
    kernels::pressure_pass(view, begin, end);
  });
}

void Solver::Impl::own_pressure_points() {
  if (!dist) return;
  dist->pressure_points.clear();
  const std::uint32_t me = static_cast<std::uint32_t>(dist->rank);
  for (std::size_t k = 0; k < pressure_points.size(); ++k) {
    if (dist->grain_rank[m.points.grain[pressure_points[k]]] == me)
      dist->pressure_points.push_back(static_cast<std::uint32_t>(k));
  }
}

void Solver::Impl::install_pressure(std::vector<std::uint32_t> flat, double p) {
  const std::size_t np = m.points.size();
  // The points the old triangles loaded carry their constant loads alone again.
  for (const std::uint32_t i : pressure_points) {
    load_x[i] = base_x[i];
    load_y[i] = base_y[i];
    load_z[i] = base_z[i];
  }
  if (flat.empty()) {
    // Off: the point loads are set_point_load's alone, held in load_* as without a pressure.
    pressure_on = false;
    pressure = 0.0;
    for (auto* c : {&pressure_t0, &pressure_t1, &pressure_t2, &pressure_points, &pressure_offsets,
                    &pressure_entries})
      c->clear();
    base_x.clear();
    base_y.clear();
    base_z.clear();
    return;
  }
  if (!pressure_on) {
    if (load_x.empty()) {
      load_x.assign(np, 0.0);
      load_y.assign(np, 0.0);
      load_z.assign(np, 0.0);
    }
    base_x = load_x;
    base_y = load_y;
    base_z = load_z;
  }
  const std::size_t nt = flat.size() / 3;
  pressure_t0.resize(nt);
  pressure_t1.resize(nt);
  pressure_t2.resize(nt);
  for (std::size_t t = 0; t < nt; ++t) {
    pressure_t0[t] = flat[3 * t];
    pressure_t1[t] = flat[3 * t + 1];
    pressure_t2[t] = flat[3 * t + 2];
  }
  // Each loaded point's triangles, in triangle order (a counting sort over the corners).
  std::vector<std::uint32_t> count(np + 1, 0);
  for (const std::uint32_t i : flat) ++count[i + 1];
  std::vector<std::uint32_t> slot(np, 0);
  pressure_points.clear();
  pressure_offsets.assign(1, 0);
  for (std::size_t i = 0; i < np; ++i) {
    if (count[i + 1] == 0) continue;
    slot[i] = pressure_offsets.back();
    pressure_points.push_back(static_cast<std::uint32_t>(i));
    pressure_offsets.push_back(pressure_offsets.back() + count[i + 1]);
  }
  pressure_entries.assign(flat.size(), 0);
  for (std::size_t t = 0; t < nt; ++t) {
    for (int c = 0; c < 3; ++c)
      pressure_entries[slot[flat[3 * t + c]]++] = static_cast<std::uint32_t>(t);
  }
  pressure = p;
  pressure_on = true;
  own_pressure_points();
  // The loads now, so that point_load and a checkpoint see them before the first cycle.
  kernels::pressure_pass(pressure_view(), 0, pressure_points.size());
  if (!pressure_staged) {
    pressure_staged = true;
    arena->execute([&] { build_graph(); });
  }
  if (local_now) set_whole();
}

void Solver::set_pressure(std::span<const std::array<std::uint32_t, 3>> triangles,
                          double pressure) {
  auto& im = *impl_;
  const std::size_t np = im.m.points.size();
  std::vector<Diagnostic> d;
  if (!std::isfinite(pressure)) {
    d.push_back(Diagnostic{"", 0, 0, "pressure", number(pressure), "pressure (Pa)", "finite",
                           "a confining pressure must be finite"});
  }

  std::vector<std::uint32_t> flat;
  flat.reserve(3 * triangles.size());
  for (std::size_t t = 0; t < triangles.size(); ++t) {
    const auto& tri = triangles[t];
    const bool inside = tri[0] < np && tri[1] < np && tri[2] < np;
    if (!inside || tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2]) {
      d.push_back(Diagnostic{"", 0, 0, "pressure triangle", std::to_string(t), "",
                             "three distinct grid points < " + std::to_string(np),
                             "a pressure triangle needs three distinct grid points of the model"});
      break;
    }
    flat.insert(flat.end(), tri.begin(), tri.end());
  }
  if (!d.empty()) throw InputError(std::move(d));
  im.install_pressure(std::move(flat), pressure);
}

void Solver::set_pressure_value(double pressure) {
  auto& im = *impl_;
  if (!im.pressure_on || !std::isfinite(pressure)) {
    throw InputError(Diagnostic{"", 0, 0, "pressure", number(pressure), "pressure (Pa)",
                                "finite, on triangles set by set_pressure",
                                "set_pressure_value changes a pressure set by set_pressure"});
  }
  im.pressure = pressure;
  if (im.local_now) im.set_whole();
}

double Solver::pressure() const {
  return impl_->pressure;
}

Eigen::Vector3d Solver::pressure_force() const {
  auto& im = *impl_;
  if (!im.pressure_on) return Eigen::Vector3d::Zero();
  const kernels::PressureView v = im.pressure_view();
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (std::size_t t = 0; t < im.pressure_t0.size(); ++t) {
    double n[3];
    kernels::doubled_area_vector(v, static_cast<std::uint32_t>(t), n);
    sum += Eigen::Vector3d(n[0], n[1], n[2]);
  }
  return -0.5 * im.pressure * sum;
}

}  // namespace gbm::solver
