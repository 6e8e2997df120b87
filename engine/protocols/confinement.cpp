/// @file confinement.cpp
/// The confining membrane and the hydrostatic load-up.

#include "engine/protocols/confinement.hpp"

#include <algorithm>
#include <cmath>

#include "engine/solver/solver.hpp"

namespace gbm::protocols {

namespace {

std::uint8_t bit(geometry::Boundary b) {
  return static_cast<std::uint8_t>(1u << static_cast<unsigned>(b));
}

/// Cycles of one step of the ramp: the pressure changes every ramp_step cycles, and the last of
/// them measures (as solve() measures every tenth).
constexpr long ramp_step = 10;

/// The hydrostatic state's global check: the bottom platen's stress within this share of p,
/// looked at every settle_chunk cycles of the relaxation.
constexpr double platen_tolerance = 2e-3;
constexpr long settle_chunk = 200;

}  // namespace

void check_confinement(std::vector<Diagnostic>& d, const ConfiningSpec& s) {
  check(d, bounds::confining_pressure, s.pressure);
  check(d, bounds::confining_rate, s.rate);
  check(d, bounds::confining_ratio, s.ratio);
  check(d, bounds::confining_cycles, static_cast<double>(s.cycles));
}

std::vector<std::array<std::uint32_t, 3>> membrane_triangles(const geometry::Mesh& mesh) {
  using geometry::Boundary;
  return geometry::surface_triangles(
      mesh, static_cast<std::uint8_t>(bit(Boundary::lateral) | bit(Boundary::x_min) |
                                      bit(Boundary::x_max) | bit(Boundary::y_min) |
                                      bit(Boundary::y_max)));
}

std::vector<std::array<std::uint32_t, 3>> top_triangles(const geometry::Mesh& mesh) {
  return geometry::surface_triangles(mesh, bit(geometry::Boundary::top));
}

HydrostaticState load_hydrostatic(const model::Model& m, const geometry::Mesh& mesh,
                                  solver::Solver& solver, const monitor::Gauges& gauges,
                                  const ConfiningSpec& spec) {
  using geometry::Boundary;
  const auto membrane = membrane_triangles(mesh);
  auto all = membrane;
  const auto top = top_triangles(mesh);
  all.insert(all.end(), top.begin(), top.end());
  // The top platen's z released: the top face carries the pressure; the bottom stands still.
  const std::uint8_t top_bit = bit(Boundary::top);
  std::vector<std::uint32_t> top_points;
  for (std::uint32_t i = 0; i < m.points.size(); ++i)
    if (m.points.boundary[i] & top_bit) top_points.push_back(i);
  for (const std::uint32_t i : top_points) solver.set_point_drive(i, 2, solver::Drive::free);
  solver.set_velocity(Boundary::bottom, 2, 0.0);
  solver.set_pressure(all, 0.0);

  HydrostaticState h;
  const long start = solver.cycles();
  const double step = spec.rate * solver.time_step() * static_cast<double>(ramp_step);
  const long steps = std::max(1L, static_cast<long>(std::ceil(spec.pressure / step)));
  for (long k = 1; k <= steps; ++k) {
    solver.set_pressure_value(std::min(spec.pressure, static_cast<double>(k) * step));
    solver.cycle(ramp_step);
  }
  // Relaxed until the ratio is below its target and the specimen carries the pressure as a
  // whole: the bottom platen's stress within platen_tolerance of p. On the default specimen
  // (50 grains across) the ratio reaches 1e-3 while the column still rings in its lowest mode,
  // the platen 4 % off p.
  const long cap = solver.cycles() + spec.cycles;
  bool converged = false;
  while (!converged && solver.cycles() < cap) {
    const solver::SolveResult r =
        solver.solve(spec.ratio, std::min(settle_chunk, cap - solver.cycles()));
    const double platen = solver.boundary_force(Boundary::bottom).z() / gauges.cross_section;
    converged = r.converged && std::abs(platen - spec.pressure) <= platen_tolerance * spec.pressure;
  }
  h.cycles = solver.cycles() - start;
  h.converged = converged;
  h.ratio = solver.max_ratio();
  const monitor::GaugeReading g = monitor::read_gauges(m, gauges);
  h.axial_strain = g.axial_strain;
  h.lateral_strain = g.lateral_strain;
  h.volumetric_strain = g.volumetric_strain;
  h.axial_stress = g.axial_stress;
  h.lateral_stress = g.lateral_stress;
  h.platen_stress = solver.boundary_force(Boundary::bottom).z() / gauges.cross_section;
  h.cracks = static_cast<long>(solver.failures().size());

  // The top platen back on its drive (at rest), the pressure on the membrane alone.
  for (const std::uint32_t i : top_points)
    solver.set_point_drive(i, 2, solver::Drive::velocity, 0.0);
  solver.set_pressure(membrane, spec.pressure);
  return h;
}

}  // namespace gbm::protocols
