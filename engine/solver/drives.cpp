/// @file drives.cpp
/// Boundary conditions at run time: velocities, point drives and loads, and the reactions they
/// produce.

#include "engine/solver/solver_impl.hpp"

#include "engine/core/diagnostics.hpp"

namespace gbm::solver {

using namespace detail;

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
  if (im.pressure_on) {
    // Beside a pressure: the constant part, which the pressure stage adds its share to.
    im.base_x[point] = force.x();
    im.base_y[point] = force.y();
    im.base_z[point] = force.z();
  }
  // A load on a grain at rest: whole-model cycles until the next measuring cycle wakes it.
  if (im.local_now && !im.grain_active[im.m.points.grain[point]]) im.set_whole();
}

Eigen::Vector3d Solver::point_load(std::uint32_t point) const {
  const auto& im = *impl_;
  if (im.load_x.empty() || point >= im.load_x.size()) return Eigen::Vector3d::Zero();
  if (im.pressure_on) return {im.base_x[point], im.base_y[point], im.base_z[point]};
  return {im.load_x[point], im.load_y[point], im.load_z[point]};
}

}  // namespace gbm::solver
