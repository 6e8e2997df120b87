// Tests of engine/solver/distributed.cpp: the cycle spread over ranks gives the single process's
// bits at 1, 2 and 3 ranks (ranks as threads here; under MPI in tests/mpi), agrees on failures and
// runaways, and refuses what does not run across ranks yet.

#include <catch2/catch.hpp>

#include <cstring>

#include "engine/core/diagnostics.hpp"
#include "engine/core/state.hpp"
#include "engine/geometry/tessellation.hpp"
#include "engine/geometry/zoning.hpp"
#include "engine/model/model.hpp"
#include "engine/partition/partition.hpp"
#include "engine/solver/corrosion.hpp"
#include "engine/solver/creep.hpp"
#include "engine/solver/solver.hpp"
#include "tests/engine/solver/thread_ranks.hpp"
#include "tests/support/bits.hpp"
#include "tests/support/shapes.hpp"

using namespace gbm;

namespace {

model::Model small_model(int grains = 40) {
  return test::small_box(grains);
}
using test::platens;

using gbm::test::same_bits;

struct Run {
  model::Model m;
  std::vector<solver::Failure> failures;
  double ratio = 0, mean_ratio = 0, time = 0;
  Eigen::Vector3d top = Eigen::Vector3d::Zero();
  solver::DistributedStats stats;
  solver::LocalStats local;
  StateBag checkpoint;  ///< the model's and the solver's state at the end
  Eigen::Vector3d force = Eigen::Vector3d::Zero();  ///< a pressure's resultant
};

/// What a run ended with.
void collect(solver::Solver& s, Run& r) {
  r.failures = s.failures();
  r.ratio = s.max_ratio();
  r.mean_ratio = s.mean_ratio();
  r.time = s.time();
  r.top = s.boundary_force(geometry::Boundary::top);
  r.stats = s.distributed_stats();
  r.local = s.local_stats();
  r.checkpoint = {};
  model::save_state(r.m, r.checkpoint);
  s.save_state(r.checkpoint);
}

/// 300 grains loaded fast enough to break bonds: cycle(50) eight times and one solve.
void load(solver::Solver& s, Run& r) {
  for (int k = 0; k < 8; ++k) s.cycle(50);
  s.solve(1e-12, 30);
  collect(s, r);
}

/// After load: a bond broken by hand and the local relaxation's cycles around it, as a creep
/// step relaxes.
void relax_locally(solver::Solver& s, Run& r) {
  std::uint32_t intact = 0;
  while (r.m.contacts.state[intact] != model::ContactState::intact) ++intact;
  // full_fraction 1: the set stays local to the end, so the checkpoint holds its runs' forces.
  s.set_local({0.05, 1, 1.0});
  s.break_sub_contact(intact, model::ContactState::broken_tension);
  for (int k = 0; k < 4; ++k) s.cycle(40);
  s.solve(1e-12, 60);
  collect(s, r);
}

/// After load: steps of the coupled creep integrator (the paper's time scheme), which corrode
/// and break sub-contacts between the cycles of a solve, with the local relaxation on.
void creep_coupled(solver::Solver& s, Run& r) {
  solver::CorrosionSpec spec;
  spec.law = {1.8e3, 3.5e-8, 1.8e3, 3.5e-8};  // B1 (Pa/s) and B2 (1/Pa), tension and shear
  const solver::Corrosion corrosion(r.m, spec);
  solver::CreepSettings cs;
  cs.integrator = solver::CreepIntegrator::coupled;
  cs.first_step = 10;
  cs.max_step = 100;
  cs.step_cycles = 50;
  solver::Creep creep(s, r.m, corrosion, cs);
  for (int k = 0; k < 6; ++k) creep.step();
  collect(s, r);
  creep.save_state(r.checkpoint);
}

/// What runs after the load.
enum class Then { nothing, relax_locally, creep_coupled };

/// Every rank's run of the same scene, spread over `ranks` thread ranks.
std::vector<Run> distributed(int ranks, int threads, Then then = Then::nothing) {
  std::vector<Run> runs(static_cast<std::size_t>(ranks));
  testing::ThreadRanks world(ranks);
  world.run([&](solver::Communicator& comm) {
    Run& r = runs[static_cast<std::size_t>(comm.rank())];
    r.m = small_model(300);
    solver::Settings settings;
    settings.serial = threads == 0;
    settings.threads = threads;
    solver::Solver s(r.m, settings, platens(-4e-8));
    const auto part = partition::partition_grains(partition::grain_graph(r.m), ranks);
    s.distribute(std::shared_ptr<solver::Communicator>(&comm, [](solver::Communicator*) {}), part);
    load(s, r);
    if (then == Then::relax_locally) relax_locally(s, r);
    if (then == Then::creep_coupled) creep_coupled(s, r);
  });
  return runs;
}

void check_same(const Run& a, const Run& b) {
  CHECK(same_bits(a.m.points.x, b.m.points.x));
  CHECK(same_bits(a.m.points.y, b.m.points.y));
  CHECK(same_bits(a.m.points.z, b.m.points.z));
  CHECK(same_bits(a.m.points.vx, b.m.points.vx));
  CHECK(same_bits(a.m.points.vz, b.m.points.vz));
  CHECK(same_bits(a.m.points.fx, b.m.points.fx));
  CHECK(same_bits(a.m.points.fz, b.m.points.fz));
  CHECK(same_bits(a.m.zones.sxx, b.m.zones.sxx));
  CHECK(same_bits(a.m.zones.szz, b.m.zones.szz));
  CHECK(same_bits(a.m.zones.szx, b.m.zones.szx));
  CHECK(same_bits(a.m.contacts.sn, b.m.contacts.sn));
  CHECK(same_bits(a.m.contacts.tx, b.m.contacts.tx));
  CHECK(same_bits(a.m.contacts.tensile_strength, b.m.contacts.tensile_strength));
  CHECK(same_bits(a.m.contacts.state, b.m.contacts.state));
  CHECK(same_bits(a.m.contacts.failure_cycle, b.m.contacts.failure_cycle));
  CHECK(same_bits(a.m.contact_faces.nz, b.m.contact_faces.nz));
  CHECK(a.ratio == b.ratio);
  CHECK(a.mean_ratio == b.mean_ratio);
  CHECK(a.time == b.time);
  CHECK(a.top == b.top);
  CHECK(a.local.local_cycles == b.local.local_cycles);
  CHECK(a.local.zone_cycles == b.local.zone_cycles);
  CHECK(a.local.last_active_zones == b.local.last_active_zones);
  REQUIRE(a.failures.size() == b.failures.size());
  for (std::size_t i = 0; i < a.failures.size(); ++i) {
    CHECK(a.failures[i].sub_contact == b.failures[i].sub_contact);
    CHECK(a.failures[i].cycle == b.failures[i].cycle);
    CHECK(a.failures[i].mode == b.failures[i].mode);
  }
}

/// The same scene in one process, serial: the reference.
Run single_process(Then then) {
  Run r{small_model(300), {}, 0, 0, 0, Eigen::Vector3d::Zero(), {}, {}, {}};
  solver::Settings settings;
  settings.serial = true;
  solver::Solver s(r.m, settings, platens(-4e-8));
  load(s, r);
  if (then == Then::relax_locally) relax_locally(s, r);
  if (then == Then::creep_coupled) creep_coupled(s, r);
  return r;
}

}  // namespace

TEST_CASE("A cycle spread over 1, 2 and 3 ranks gives the single process's bits",
          "[solver][distributed][fast]") {
  const Run serial = single_process(Then::nothing);
  REQUIRE(serial.failures.size() > 20);  // bonds broke: failures are agreed on too
  for (const auto& [ranks, threads] : {std::pair{1, 0}, {2, 0}, {3, 0}, {2, 2}}) {
    INFO(ranks << " ranks, " << threads << " threads (0: serial)");
    const std::vector<Run> runs = distributed(ranks, threads);
    std::size_t owned_points = 0, owned_contacts = 0, ghosts = 0, remote = 0;
    for (const Run& r : runs) {
      INFO("rank " << r.stats.rank);
      check_same(serial, r);
      owned_points += r.stats.grid_points;
      owned_contacts += r.stats.sub_contacts;
      ghosts += r.stats.ghost_points;
      remote += r.stats.remote_sub_contacts;
      CHECK(r.stats.ranks == ranks);
      CHECK(r.stats.synchronisations == 9);  // 8 cycle() calls and one solve()
    }
    // Every grid point and sub-contact is owned once; with more than one rank there is a halo.
    CHECK(owned_points == serial.m.points.size());
    CHECK(owned_contacts == serial.m.contacts.size());
    if (ranks == 1) {
      CHECK(ghosts == 0);
      CHECK(runs[0].stats.exchanges == 0);
    } else {
      CHECK(ghosts > 0);
      CHECK(remote > 0);
      for (const Run& r : runs) {
        CHECK(r.stats.exchanges == 2 * 430);  // forward and reverse, every cycle
        CHECK(r.stats.halo_bytes > 0);
      }
    }
  }
}

TEST_CASE("A runaway on one rank stops every rank with the single process's message",
          "[solver][distributed][fast]") {
  std::string expected;
  {
    model::Model m = small_model(10);
    solver::Solver s(m, solver::Settings{}, platens(-1.0));
    try {
      s.cycle(5);
    } catch (const solver::SolverError& e) {
      expected = e.what();
    }
  }
  REQUIRE(expected.find("grid point") != std::string::npos);
  std::vector<std::string> messages(2);
  testing::ThreadRanks world(2);
  world.run([&](solver::Communicator& comm) {
    model::Model m = small_model(10);
    solver::Solver s(m, solver::Settings{}, platens(-1.0));
    s.distribute(std::shared_ptr<solver::Communicator>(&comm, [](solver::Communicator*) {}),
                 partition::partition_grains(partition::grain_graph(m), 2));
    try {
      s.cycle(5);
    } catch (const solver::SolverError& e) {
      messages[static_cast<std::size_t>(comm.rank())] = e.what();
    }
  });
  CHECK(messages[0] == expected);
  CHECK(messages[1] == expected);
}

TEST_CASE("What does not run across ranks yet is refused by name", "[solver][distributed][fast]") {
  geometry::SpecimenSpec spec;
  spec.domain.kind = geometry::DomainKind::box;
  spec.domain.box_size = Eigen::Vector3d(0.005, 0.005, 0.01);
  spec.grains.count = 10;
  const geometry::Mesh mesh = geometry::zone_tessellation(geometry::tessellate(spec), spec.zoning);
  model::Model m = model::build_model(mesh, model::Material{});
  const std::size_t ng = m.grains.size();
  auto one = std::make_shared<solver::SingleProcess>();
  auto refused = [](const std::function<void()>& f, const std::string& key) {
    try {
      f();
      FAIL("not refused: " << key);
    } catch (const InputError& e) {
      CHECK(std::string(e.what()).find(key) != std::string::npos);
    }
  };
  {
    solver::Solver s(m, solver::Settings{}, platens(-1e-8));
    refused([&] { s.distribute(one, std::vector<std::uint32_t>(ng + 1, 0)); }, "grain_rank");
    refused([&] { s.distribute(one, std::vector<std::uint32_t>(ng, 1)); }, "grain_rank");
  }
  {
    solver::Solver s(m, solver::Settings{}, platens(-1e-8));
    s.distribute(one, std::vector<std::uint32_t>(ng, 0));
    CHECK(s.distributed());
  }
  {
    solver::Settings settings;
    settings.contact_search = true;
    // Last: the search adds sub-contacts to the model.
    solver::Solver s(m, settings, platens(-1e-8), &mesh);
    refused([&] { s.distribute(one, std::vector<std::uint32_t>(ng, 0)); }, "solver.contact_search");
  }
}

TEST_CASE("The local relaxation spread over 2 and 3 ranks gives the single process's bits",
          "[solver][distributed][fast]") {
  const Run serial = single_process(Then::relax_locally);
  // The set stayed local: fewer zones than the model were cycled on some cycles.
  REQUIRE(serial.local.local_cycles > 0);
  REQUIRE(serial.local.last_active_zones < serial.m.zones.size());
  REQUIRE(serial.checkpoint.f64.size() > 20);
  REQUIRE(serial.checkpoint.f64.count("solver.zone_fx") == 1);  // ended in the local set
  for (const auto& [ranks, threads] : {std::pair{2, 0}, {3, 0}, {2, 2}}) {
    INFO(ranks << " ranks, " << threads << " threads (0: serial)");
    for (const Run& r : distributed(ranks, threads, Then::relax_locally)) {
      INFO("rank " << r.stats.rank);
      check_same(serial, r);
      // Every rank's checkpoint is the single process's, column by column: a run resumes from it
      // at any rank count.
      CHECK(r.checkpoint.f64.size() == serial.checkpoint.f64.size());
      for (const auto& [name, column] : serial.checkpoint.f64) {
        INFO(name);
        CHECK(r.checkpoint.f64.count(name) == 1);
        if (r.checkpoint.f64.count(name)) CHECK(same_bits(column, r.checkpoint.f64.at(name)));
      }
      CHECK(r.checkpoint.i64 == serial.checkpoint.i64);
      CHECK(r.checkpoint.u32 == serial.checkpoint.u32);
      CHECK(r.checkpoint.u8 == serial.checkpoint.u8);
    }
  }
}

TEST_CASE("The halo a distributed solver exchanges is the one partition::decompose counts",
          "[solver][distributed][partition][fast]") {
  // The scaling model (docs/scaling.md) is fed by decompose: its ghosts, cut sub-contacts,
  // neighbours and bytes must be the built exchange's.
  for (const int ranks : {2, 3}) {
    INFO(ranks << " ranks");
    const model::Model probe = small_model(300);
    const auto part = partition::partition_grains(partition::grain_graph(probe), ranks);
    const partition::Decomposition d = partition::decompose(probe, part, ranks);
    std::vector<solver::DistributedStats> stats(static_cast<std::size_t>(ranks));
    testing::ThreadRanks world(ranks);
    world.run([&](solver::Communicator& comm) {
      model::Model m = small_model(300);
      solver::Solver s(m, solver::Settings{}, platens(-1e-9));
      s.distribute(std::shared_ptr<solver::Communicator>(&comm, [](solver::Communicator*) {}),
                   part);
      s.cycle(2);  // one plain cycle and one that measures
      stats[static_cast<std::size_t>(comm.rank())] = s.distributed_stats();
    });
    for (int r = 0; r < ranks; ++r) {
      const auto& load = d.ranks[static_cast<std::size_t>(r)];
      const auto& st = stats[static_cast<std::size_t>(r)];
      CHECK(st.grains == load.grains);
      CHECK(st.zones == load.zones);
      CHECK(st.grid_points == load.grid_points);
      CHECK(st.sub_contacts == load.sub_contacts);
      CHECK(st.ghost_points == load.ghost_points);
      CHECK(st.neighbours == load.neighbours);
      // Sent over the two cycles: forward twice, reverse twice, and the measuring cycle's
      // magnitudes.
      const double forward = static_cast<double>(load.shared_points * 48);
      const double cut = static_cast<double>(load.remote_sub_contacts);
      CHECK(st.halo_bytes == 2 * forward + 2 * 24.0 * cut + 8.0 * cut);
    }
  }
}

TEST_CASE("A follower pressure spread over 2 and 3 ranks gives the single process's bits",
          "[solver][distributed][fast]") {
  // A triaxial test's membrane on the four sides, ramped while the platens close: each rank
  // loads its own surface points, and the loads are gathered with the state.
  using geometry::Boundary;
  geometry::SpecimenSpec spec;
  spec.domain.kind = geometry::DomainKind::box;
  spec.domain.box_size = Eigen::Vector3d(0.005, 0.005, 0.01);
  spec.grains.count = 120;
  spec.grains.morphology.iterations = 4;
  const geometry::Mesh mesh = geometry::zone_tessellation(geometry::tessellate(spec), spec.zoning);
  std::uint8_t sides = 0;
  for (const Boundary b : {Boundary::x_min, Boundary::x_max, Boundary::y_min, Boundary::y_max})
    sides |= static_cast<std::uint8_t>(1u << static_cast<unsigned>(b));
  const auto triangles = geometry::surface_triangles(mesh, sides);
  REQUIRE(triangles.size() > 50);
  auto run = [&](solver::Solver& s, Run& r) {
    s.set_pressure(triangles, 0.0);
    for (int k = 1; k <= 20; ++k) {
      s.set_pressure_value(2e6 * k / 20.0);
      s.cycle(5);
    }
    s.solve(1e-12, 40);
    r.force = s.pressure_force();
    collect(s, r);
  };
  Run serial{model::build_model(mesh, model::Material{}),
             {},
             0,
             0,
             0,
             Eigen::Vector3d::Zero(),
             {},
             {},
             {}};
  {
    solver::Settings settings;
    settings.serial = true;
    solver::Solver s(serial.m, settings, platens(-2e-8));
    run(s, serial);
  }
  REQUIRE(serial.checkpoint.f64.count("solver.load_x") == 1);
  for (const int ranks : {2, 3}) {
    INFO(ranks << " ranks");
    std::vector<Run> runs(static_cast<std::size_t>(ranks));
    const auto part =
        partition::partition_grains(partition::grain_graph(serial.m), ranks);  // same graph
    testing::ThreadRanks world(ranks);
    world.run([&](solver::Communicator& comm) {
      Run& r = runs[static_cast<std::size_t>(comm.rank())];
      r.m = model::build_model(mesh, model::Material{});
      solver::Solver s(r.m, solver::Settings{}, platens(-2e-8));
      s.distribute(std::shared_ptr<solver::Communicator>(&comm, [](solver::Communicator*) {}),
                   part);
      run(s, r);
    });
    for (const Run& r : runs) {
      INFO("rank " << r.stats.rank);
      check_same(serial, r);
      CHECK(r.force == serial.force);
      CHECK(same_bits(r.checkpoint.f64.at("solver.load_x"),
                      serial.checkpoint.f64.at("solver.load_x")));
      CHECK(same_bits(r.checkpoint.f64.at("solver.load_z"),
                      serial.checkpoint.f64.at("solver.load_z")));
    }
  }
}

TEST_CASE(
    "The coupled creep integrator spread over 2 and 3 ranks gives the single process's bits, "
    "its checkpoint included",
    "[solver][distributed][creep][fast]") {
  const Run loaded = single_process(Then::nothing);
  const Run serial = single_process(Then::creep_coupled);
  // Sub-contacts corroded and broke between the cycles, and the clock ran.
  REQUIRE(serial.failures.size() > loaded.failures.size());
  REQUIRE(serial.failures.back().real_time > 0);
  REQUIRE(serial.checkpoint.f64.count("creep.rate") == 1);
  for (const auto& [ranks, threads] : {std::pair{2, 0}, {3, 0}, {2, 2}}) {
    INFO(ranks << " ranks, " << threads << " threads (0: serial)");
    for (const Run& r : distributed(ranks, threads, Then::creep_coupled)) {
      INFO("rank " << r.stats.rank);
      check_same(serial, r);
      for (std::size_t i = 0; i < serial.failures.size() && i < r.failures.size(); ++i)
        CHECK(serial.failures[i].real_time == r.failures[i].real_time);
      for (const auto& [name, column] : serial.checkpoint.f64) {
        INFO(name);
        CHECK(r.checkpoint.f64.count(name) == 1);
        if (r.checkpoint.f64.count(name)) CHECK(same_bits(column, r.checkpoint.f64.at(name)));
      }
    }
  }
}
