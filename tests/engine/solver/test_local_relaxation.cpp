// Tests of engine/solver/solver.hpp's local relaxation (Solver::set_local): it reaches the
// equilibrium of a whole-model relaxation with less work, leaves a model in balance exactly as it
// is, is bit-identical at any thread count, and refuses settings out of range.

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "engine/core/diagnostics.hpp"
#include "engine/core/state.hpp"
#include "engine/geometry/tessellation.hpp"
#include "engine/geometry/zoning.hpp"
#include "engine/model/model.hpp"
#include "engine/solver/solver.hpp"
#include "tests/support/bits.hpp"

using namespace gbm;

namespace {

/// A bonded Laguerre box of 300 grains (about 10,000 zones), fan-zoned.
const model::Model& box() {
  static const model::Model m = [] {
    geometry::SpecimenSpec spec;
    spec.domain.kind = geometry::DomainKind::box;
    spec.domain.box_size = Eigen::Vector3d(0.005, 0.005, 0.01);
    spec.grains.count = 300;
    spec.grains.morphology.iterations = 4;
    return model::build_model(geometry::zone_tessellation(geometry::tessellate(spec), spec.zoning),
                              model::Material{});
  }();
  return m;
}

std::vector<solver::BoundaryCondition> platens() {
  using geometry::Boundary;
  using solver::Drive;
  return {{Boundary::bottom, 0, Drive::fixed, 0}, {Boundary::bottom, 1, Drive::fixed, 0},
          {Boundary::bottom, 2, Drive::fixed, 0}, {Boundary::top, 0, Drive::fixed, 0},
          {Boundary::top, 1, Drive::fixed, 0},    {Boundary::top, 2, Drive::velocity, -5e-9}};
}

using gbm::test::same_bits;

/// The bonded sub-contacts of the face nearest the centre of the box with the largest normal
/// stress: the breakage that disturbs the model.
std::vector<std::uint32_t> central_face(const model::Model& m) {
  const auto& cf = m.contact_faces;
  std::size_t best = 0;
  double nearest = HUGE_VAL;
  for (std::size_t f = 0; f < cf.size(); ++f) {
    if (cf.contact_offsets[f + 1] == cf.contact_offsets[f]) continue;
    const std::uint32_t a = m.contacts.a[cf.contact_offsets[f]];
    const double d =
        std::hypot(m.points.x[a] - 0.0025, m.points.y[a] - 0.0025, m.points.z[a] - 0.005);
    if (d < nearest) {
      nearest = d;
      best = f;
    }
  }
  std::vector<std::uint32_t> ids;
  for (std::uint32_t i = cf.contact_offsets[best]; i < cf.contact_offsets[best + 1]; ++i)
    if (m.contacts.state[i] == model::ContactState::intact) ids.push_back(i);
  return ids;
}

struct Relaxed {
  model::Model m;
  solver::SolveResult r;
  solver::LocalStats stats;
  long cycles = 0;
  double top = 0;
};

/// Loads the box, lets it settle, breaks the central face and relaxes it to `ratio`, locally
/// with `wake` > 0, over the whole model with 0.
Relaxed relax(double wake, double ratio, bool serial = false, int threads = 2) {
  Relaxed out{box(), {}, {}, 0, 0};
  solver::Settings settings;
  settings.serial = serial;
  settings.threads = threads;
  solver::Solver s(out.m, settings, platens());
  s.cycle(1000);  // to an axial strain of 5e-4
  s.set_velocity(geometry::Boundary::top, 2, 0.0);
  REQUIRE(s.solve(1e-5, 100'000).converged);
  for (const std::uint32_t i : central_face(out.m))
    s.break_sub_contact(i, model::ContactState::broken_tension);
  const solver::LocalStats before = s.local_stats();
  const long c0 = s.cycles();
  s.set_local({wake, 1, 0.5});
  s.cycle(1);
  out.r = s.solve(ratio, 200'000);
  out.stats = s.local_stats();
  out.stats.zone_cycles -= before.zone_cycles;
  out.stats.local_cycles -= before.local_cycles;
  out.stats.whole_cycles -= before.whole_cycles;
  out.cycles = s.cycles() - c0;
  s.set_local({});
  out.top = s.boundary_force(geometry::Boundary::top).z();
  return out;
}

/// Largest difference of the zones' axial stress, over the largest axial stress of `ref`.
double stress_error(const model::Model& a, const model::Model& ref) {
  double diff = 0, scale = 0;
  for (std::size_t z = 0; z < ref.zones.size(); ++z) {
    diff = std::max(diff, std::abs(a.zones.szz[z] - ref.zones.szz[z]));
    scale = std::max(scale, std::abs(ref.zones.szz[z]));
  }
  return diff / scale;
}

}  // namespace

TEST_CASE("A local relaxation reaches the whole model's equilibrium with less work",
          "[solver][local]") {
  const double ratio = 1e-4;
  const Relaxed whole = relax(0.0, ratio);
  const Relaxed local = relax(ratio, ratio);
  const Relaxed exact = relax(0.0, 1e-7);  // the equilibrium both approach
  REQUIRE(whole.r.converged);
  REQUIRE(local.r.converged);
  REQUIRE(exact.r.converged);
  const double nz = static_cast<double>(box().zones.size());
  const double work_whole = whole.stats.zone_cycles / nz, work_local = local.stats.zone_cycles / nz;
  const double e_whole = stress_error(whole.m, exact.m), e_local = stress_error(local.m, exact.m);
  INFO("whole: " << whole.cycles << " cycles, work " << work_whole << ", error " << e_whole);
  INFO("local: " << local.cycles << " cycles (" << local.stats.local_cycles << " local), work "
                 << work_local << ", largest set " << local.stats.largest_active_zones
                 << " zones, error " << e_local);
  INFO("top force: whole " << whole.top << ", local " << local.top << ", exact " << exact.top);
  // Both stop within the ratio target of the whole model (measured over every grid point), so
  // both are as far from the equilibrium as that target allows.
  CHECK(whole.r.max_ratio < ratio);
  CHECK(local.r.max_ratio < ratio);
  CHECK(e_local < 3 * e_whole + 1e-4);
  CHECK(local.top == Approx(exact.top).epsilon(1e-3));
  // With less work: the breakage is central and the platens stand still.
  CHECK(local.stats.local_cycles > 0);
  CHECK(local.stats.largest_active_zones < box().zones.size() / 2);
  CHECK(work_local < 0.5 * work_whole);
}

TEST_CASE("A local relaxation is bit-identical for the serial executor, 1, 2 and 3 threads",
          "[solver][local]") {
  const Relaxed serial = relax(1e-4, 1e-4, true, 1);
  REQUIRE(serial.stats.local_cycles > 0);
  for (const int threads : {1, 2, 3}) {
    INFO(threads << " threads");
    const Relaxed other = relax(1e-4, 1e-4, false, threads);
    CHECK(other.cycles == serial.cycles);
    CHECK(other.stats.zone_cycles == serial.stats.zone_cycles);
    CHECK(other.r.max_ratio == serial.r.max_ratio);
    CHECK(same_bits(serial.m.points.x, other.m.points.x));
    CHECK(same_bits(serial.m.points.vz, other.m.points.vz));
    CHECK(same_bits(serial.m.zones.szz, other.m.zones.szz));
    CHECK(same_bits(serial.m.contacts.sn, other.m.contacts.sn));
    CHECK(same_bits(serial.m.contacts.tx, other.m.contacts.tx));
    CHECK(other.top == serial.top);
  }
}

TEST_CASE("A model in balance cycled locally does not move at all", "[solver][local]") {
  model::Model m = box();
  solver::Solver s(m, solver::Settings{}, platens());
  s.cycle(1000);
  s.set_velocity(geometry::Boundary::top, 2, 0.0);
  REQUIRE(s.solve(1e-5, 100'000).converged);
  s.set_local({1e-4, 1, 0.5});
  s.cycle(1);  // the whole model: nothing is above the wake ratio, so every grain comes to rest
  CHECK(s.local_stats().last_active_zones == 0);
  const double ratio = s.max_ratio();
  const model::Model at_rest = m;
  const double work = s.local_stats().zone_cycles;
  s.cycle(100);
  // The grains at rest keep their stresses bit for bit, the measured ratio is the same, and the
  // cycles cost no zone updates. The ratio's sums run over the resting grains' runs instead of
  // the whole model's blocks, so they are grouped differently and may differ in the last bits
  // (they do in the portable build).
  CHECK(same_bits(m.points.x, at_rest.points.x));
  CHECK(same_bits(m.zones.szz, at_rest.zones.szz));
  CHECK(same_bits(m.contacts.sn, at_rest.contacts.sn));
  CHECK(same_bits(m.contacts.tx, at_rest.contacts.tx));
  CHECK(s.max_ratio() == Approx(ratio).epsilon(1e-12));
  CHECK(s.local_stats().zone_cycles == work);
  // Moving a platen wakes its grains at once.
  s.set_velocity(geometry::Boundary::top, 2, -5e-9);
  s.cycle(10);
  CHECK(s.local_stats().last_active_zones > 0);
  CHECK_FALSE(same_bits(m.points.z, at_rest.points.z));
}

TEST_CASE("Local relaxation settings out of range are refused by key", "[solver][local]") {
  model::Model m = box();
  solver::Solver s(m, solver::Settings{}, platens());
  const auto refused = [&](solver::LocalRelaxation l, const std::string& key) {
    try {
      s.set_local(l);
    } catch (const InputError& e) {
      CHECK(std::string(e.what()).find(key) != std::string::npos);
      return;
    }
    FAIL("accepted " << key);
  };
  refused({-1e-4, 1, 0.5}, "local.wake_ratio");
  refused({1.5, 1, 0.5}, "local.wake_ratio");
  refused({1e-4, -1, 0.5}, "local.ring");
  refused({1e-4, 1, 0.0}, "local.full_fraction");
  refused({1e-4, 1, 1.5}, "local.full_fraction");
  CHECK_NOTHROW(s.set_local({1e-4, 2, 1.0}));
  CHECK_NOTHROW(s.set_local({}));
}

TEST_CASE("A solver loaded from a saved state continues bit for bit, at 1 and 2 threads",
          "[solver][checkpoint]") {
  for (const int threads : {1, 2}) {
    INFO("threads " << threads);
    solver::Settings s;
    s.threads = threads;
    solver::LocalRelaxation local;
    local.wake_ratio = 1e-3;
    // The uninterrupted run: load, break the central face, relax locally.
    model::Model a = box();
    solver::Solver sa(a, s, platens());
    sa.set_local(local);
    sa.cycle(400);
    for (const std::uint32_t i : central_face(a))
      sa.break_sub_contact(i, model::ContactState::broken_tension);
    sa.cycle(137);  // stops after a measuring cycle, mid-relaxation
    StateBag saved;
    model::save_state(a, saved);
    sa.save_state(saved);
    sa.cycle(300);
    // The resumed one: a fresh model and solver of the same scene, loaded, then the same cycles.
    model::Model b = box();
    solver::Solver sb(b, s, platens());
    sb.set_local(local);
    model::load_state(b, saved);
    sb.load_state(saved);
    sb.cycle(300);
    CHECK(sb.cycles() == sa.cycles());
    CHECK(sb.time() == sa.time());
    CHECK(sb.max_ratio() == sa.max_ratio());
    CHECK(sb.failures().size() == sa.failures().size());
    CHECK(sb.local_stats().local_cycles == sa.local_stats().local_cycles);
    CHECK(same_bits(a.points.x, b.points.x));
    CHECK(same_bits(a.points.vz, b.points.vz));
    CHECK(same_bits(a.zones.szz, b.zones.szz));
    CHECK(same_bits(a.contacts.sn, b.contacts.sn));
    CHECK(same_bits(a.contacts.tensile_strength, b.contacts.tensile_strength));
    CHECK(a.contacts.state == b.contacts.state);
  }
}

TEST_CASE("A saved state of another model is refused by name", "[solver][checkpoint]") {
  model::Model a = box();
  solver::Solver sa(a, solver::Settings{}, platens());
  StateBag saved;
  model::save_state(a, saved);
  sa.save_state(saved);
  saved.f64["model.points.x"].pop_back();
  model::Model b = box();
  CHECK_THROWS_WITH(model::load_state(b, saved), Catch::Contains("model.points.x"));
  saved.u8.erase("solver.grain_active");
  solver::Solver sb(b, solver::Settings{}, platens());
  CHECK_THROWS_WITH(sb.load_state(saved), Catch::Contains("solver.grain_active"));
}
