/// @file gbm_perf.cpp
/// Benchmarks that print JSON. `gbm-perf tessellate`: Laguerre tessellation, regularisation and fan
/// zoning of the default 5,300-grain cylinder; wall time (median of --repeat runs), peak memory,
/// counts, throughput, and the machine's memory bandwidth from a triad loop for reference.
/// `gbm-perf cycle`: mechanical cycles of the bonded default cylinder between platens, at 1 thread
/// and at --threads N; cycles per second, ns per zone and per sub-contact, bytes moved per cycle
/// and the fraction of the triad bandwidth roofline reached; and each pass (zones, sub-contacts,
/// grid points) placed against both of its limits: its time, bytes and operations per item beside
/// the times per item that the triad and the measured vector peak allow (the operations and
/// instructions per item from perf/pass_counts.py, which counts them under callgrind). `gbm-perf
/// creep`: a creep scene to failure (or a step cap) with either integrator and relaxation: load-up
/// and hold times, creep steps, cycles, the hold's work and active-set sizes, peak memory.

#include <sys/resource.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <memory>
#include <span>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <fmt/format.h>
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "engine/geometry/tessellation.hpp"
#include "engine/geometry/zoning.hpp"
#include "engine/model/model.hpp"
#include "engine/partition/partition.hpp"
#include "engine/protocols/creep.hpp"
#include "engine/solver/communicator.hpp"
#include "engine/solver/solver.hpp"
#include "io/scene.hpp"
#ifdef GBM_WITH_MPI
#include "engine/mpi/mpi_communicator.hpp"
#endif

namespace {

double peak_rss_mib() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) / 1024.0;  // ru_maxrss is in KiB on Linux
}

/// Runs work(k) for k = 0 .. threads-1, each on a thread of its own (std::thread), all released
/// at once; returns the wall time from that common start to the last thread's end (s).
template <class Work>
double run_together(int threads, Work&& work) {
  std::atomic<int> ready{0};
  std::atomic<bool> go{false};
  std::vector<std::thread> pool;
  std::vector<double> end(threads, 0.0);
  const auto origin = std::chrono::steady_clock::now();
  for (int k = 0; k < threads; ++k) {
    pool.emplace_back([&, k] {
      ready.fetch_add(1);
      while (!go.load(std::memory_order_acquire)) {
      }
      work(k);
      end[k] = std::chrono::duration<double>(std::chrono::steady_clock::now() - origin).count();
    });
  }
  while (ready.load() < threads) {
  }
  const double start =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - origin).count();
  go.store(true, std::memory_order_release);
  for (auto& th : pool) th.join();
  return *std::max_element(end.begin(), end.end()) - start;
}

/// STREAM triad a[i] = b[i] + s c[i] with `threads` threads (std::thread, one static slice each),
/// over arrays of 2^log2_elements doubles, far larger than the caches. Each thread first touches
/// the pages of its own slice, as STREAM does, so they sit near the core that uses them. 24 bytes
/// per element count as moved (no write-allocate, STREAM's convention); the best of `repeat` timed
/// passes is kept, each timed from a common start to the last thread's end.
/// @return sustained bandwidth (GB/s)
double triad_bandwidth(int threads, int log2_elements = 26, int repeat = 10) {
  const std::size_t n = std::size_t{1} << log2_elements;
  const int t = std::max(threads, 1);
  std::unique_ptr<double[]> a(new double[n]), b(new double[n]), c(new double[n]);
  auto slice = [&](int k) {
    return std::pair<std::size_t, std::size_t>(n * k / t, n * (k + 1) / t);
  };
  run_together(t, [&](int k) {
    const auto [begin, end] = slice(k);
    for (std::size_t i = begin; i < end; ++i) {
      a[i] = 0.0;
      b[i] = 1.0;
      c[i] = 2.0;
    }
  });
  double best = 0.0;
  for (int rep = 0; rep < repeat; ++rep) {
    const double seconds = run_together(t, [&](int k) {
      const auto [begin, end] = slice(k);
      double* __restrict pa = a.get();
      const double* __restrict pb = b.get();
      const double* __restrict pc = c.get();
      for (std::size_t i = begin; i < end; ++i) pa[i] = pb[i] + 3.0 * pc[i];
    });
    best = std::max(best, 3.0 * 8.0 * static_cast<double>(n) / seconds / 1e9);
  }
  if (a[n / 2] != 7.0) std::fprintf(stderr, "triad check failed\n");
  return best;
}

/// The cores' arithmetic peak for the engine's kind of arithmetic (GFLOP/s): multiplies and adds of
/// doubles kept apart (the build contracts nothing into fused multiply-adds, -ffp-contract=off),
/// in the widest vectors the build has. Each thread runs x = x * m + c on 192 independent lanes
/// that stay in registers (24 zmm: enough chains to cover a multiply's and an add's latency on all
/// four vector pipes; 64 lanes gave 74 GFLOP/s a core here, 128 gave 112 and 192 gives 116), 2
/// operations a lane a step, from a common start; the best of `repeat` runs is kept.
double vector_peak_gflops(int threads, int repeat = 5) {
  constexpr int lanes = 192;
  constexpr long steps = 4'000'000;
  const int t = std::max(threads, 1);
  std::vector<double> sink(static_cast<std::size_t>(t) * lanes, 0.0);
  double best = 0.0;
  for (int rep = 0; rep < repeat; ++rep) {
    const double seconds = run_together(t, [&](int k) {
      alignas(64) double x[lanes];
      for (int i = 0; i < lanes; ++i) x[i] = 1.0 + 1e-3 * i;
      const double m = 0.999999, c = 1e-7;  // x tends to 0.1: no overflow, no subnormals
      for (long step = 0; step < steps; ++step) {
#pragma GCC unroll 192
        for (int i = 0; i < lanes; ++i) x[i] = x[i] * m + c;
      }
      std::copy(x, x + lanes, sink.begin() + static_cast<std::ptrdiff_t>(k) * lanes);
    });
    best = std::max(best, 2.0 * lanes * static_cast<double>(steps) * t / seconds / 1e9);
  }
  if (!(sink[0] > 0.0)) std::fprintf(stderr, "vector peak check failed\n");
  return best;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

}  // namespace

int tessellate_benchmark(int grains, int repeat, std::uint64_t seed) {
  gbm::io::Scene scene = gbm::io::default_scene();
  scene.specimen.grains.count = grains;
  scene.specimen.grains.seed = seed;
  std::vector<double> tess_s, zone_s, total_s;
  gbm::geometry::Tessellation t;
  gbm::geometry::Mesh mesh;
  gbm::geometry::TessellationReport report;
  for (int r = 0; r < std::max(repeat, 1); ++r) {
    const auto start = std::chrono::steady_clock::now();
    t = gbm::geometry::tessellate(scene.specimen, &report);
    const auto mid = std::chrono::steady_clock::now();
    mesh = gbm::geometry::zone_tessellation(t, scene.specimen.zoning);
    const auto end = std::chrono::steady_clock::now();
    tess_s.push_back(std::chrono::duration<double>(mid - start).count());
    zone_s.push_back(std::chrono::duration<double>(end - mid).count());
    total_s.push_back(std::chrono::duration<double>(end - start).count());
  }
  const double wall = median(total_s);
  const double bandwidth = triad_bandwidth(1);
  const std::size_t mesh_bytes = mesh.points.size() * (sizeof(Eigen::Vector3d) + 5) +
                                 mesh.zones.size() * 20 + mesh.pair_front.size() * 16 +
                                 mesh.front_triangles.size() * 24;
  std::cout << "{\n"
            << fmt::format(
                   "  \"benchmark\": \"tessellate\",\n  \"grains\": {},\n  \"faces\": {},\n",
                   t.grain_count(), t.face_count())
            << fmt::format("  \"zones\": {},\n  \"grid_points\": {},\n  \"interface_pairs\": {},\n",
                           mesh.zones.size(), mesh.points.size(), mesh.pair_front.size())
            << fmt::format(
                   "  \"repeat\": {},\n  \"wall_s\": {:.4f},\n  \"tessellate_s\": {:.4f},\n  "
                   "\"zoning_s\": {:.4f},\n",
                   total_s.size(), wall, median(tess_s), median(zone_s))
            << fmt::format("  \"wall_s_min\": {:.4f},\n  \"wall_s_max\": {:.4f},\n",
                           *std::min_element(total_s.begin(), total_s.end()),
                           *std::max_element(total_s.begin(), total_s.end()))
            << fmt::format("  \"geometry_threads\": {},\n", gbm::geometry::geometry_threads())
            << fmt::format("  \"grains_per_s\": {:.1f},\n  \"zones_per_s\": {:.1f},\n",
                           static_cast<double>(t.grain_count()) / wall,
                           static_cast<double>(mesh.zones.size()) / wall)
            << fmt::format(
                   "  \"optimisation_iterations\": {},\n  \"ks_diameq\": {:.4f},\n  "
                   "\"ks_roundness\": {:.4f},\n",
                   report.iterations, report.morphology.ks_diameq, report.morphology.ks_roundness)
            << fmt::format("  \"mesh_bytes\": {},\n  \"bandwidth_GBps\": {:.2f},\n", mesh_bytes,
                           bandwidth)
            << fmt::format("  \"mesh_bytes_per_s_over_bandwidth\": {:.3g},\n",
                           static_cast<double>(mesh_bytes) / wall / (bandwidth * 1e9))
            << fmt::format("  \"peak_rss_MiB\": {:.1f},\n", peak_rss_mib())
            << "  \"targets\": {\"wall_s_max\": 10, \"peak_rss_MiB_max\": 1024}\n"
            << "}\n";
  return 0;
}

/// A bonded specimen compressed between platens, cycling at a given thread count.
struct CycleCase {
  gbm::model::Model model;
  std::unique_ptr<gbm::solver::Solver> solver;
  double seconds = 0;  // timed so far
  long cycles = 0;
  std::vector<gbm::solver::StageTime> warm;  // stage times at the end of the warm-up

  CycleCase(const gbm::geometry::Mesh& mesh, const gbm::model::Material& material, int threads,
            bool contact_search, double confining)
      : model(gbm::model::build_model(mesh, material)) {
    using gbm::geometry::Boundary;
    using gbm::solver::Drive;
    gbm::solver::Settings settings;
    settings.threads = threads;
    settings.contact_search = contact_search;
    solver = std::make_unique<gbm::solver::Solver>(
        model, settings,
        std::vector<gbm::solver::BoundaryCondition>{{Boundary::bottom, 2, Drive::fixed, 0.0},
                                                    {Boundary::top, 2, Drive::velocity, -1e-9}},
        &mesh);
    if (confining > 0) {
      // A triaxial test's membrane on the lateral surface (the pressure stage).
      const auto bit = [](Boundary b) {
        return static_cast<std::uint8_t>(1u << static_cast<unsigned>(b));
      };
      solver->set_pressure(gbm::geometry::surface_triangles(mesh, bit(Boundary::lateral)),
                           confining);
    }
    solver->cycle(20);  // warm-up
    warm = solver->stage_times();
  }
  void run(int n) {
    const auto start = std::chrono::steady_clock::now();
    solver->cycle(n);
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    cycles += n;
  }
  double rate() const { return static_cast<double>(cycles) / seconds; }
  /// Median-free: wall time per timed cycle of each stage (ms).
  std::vector<double> stage_ms() const {
    std::vector<double> ms;
    const auto now = solver->stage_times();
    for (std::size_t i = 0; i < now.size(); ++i)
      ms.push_back(1e3 * (now[i].seconds - warm[i].seconds) / static_cast<double>(cycles));
    return ms;
  }
};

/// Instructions and floating-point operations per item of each pass, as perf/pass_counts.py counted
/// them under callgrind: {pass: {"instructions_per_item", "flops_per_item"}}; empty when `path`
/// is empty or cannot be read.
nlohmann::json read_pass_counts(const std::string& path) {
  if (path.empty()) return nlohmann::json::object();
  std::ifstream in(path);
  if (!in) return nlohmann::json::object();
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception&) {
    std::fprintf(stderr, "gbm-perf: %s is not JSON; pass counts left out\n", path.c_str());
    return nlohmann::json::object();
  }
}

/// One pass placed against both of its limits: its time per item at 1 and N threads, its bytes
/// and operations per item, and the time per item that the triad and the vector peak allow.
nlohmann::json place_pass(double items, double ms_1, double ms_n, double bytes_per_cycle,
                          const nlohmann::json& counts, double triad_1, double triad_n,
                          double peak_1, double peak_n) {
  nlohmann::json j;
  const double bytes = bytes_per_cycle / items;
  j["items_per_cycle"] = items;
  j["ns_per_item_1"] = 1e6 * ms_1 / items;
  j["ns_per_item"] = 1e6 * ms_n / items;
  j["bytes_per_item"] = bytes;
  j["memory_bound_ns_1"] = bytes / triad_1;  // GB/s = bytes per ns
  j["memory_bound_ns"] = bytes / triad_n;
  if (counts.contains("flops_per_item")) {
    const double flops = counts["flops_per_item"].get<double>();
    j["flops_per_item"] = flops;
    j["instructions_per_item"] = counts["instructions_per_item"];
    j["arithmetic_instructions_per_item"] = counts.value("arithmetic_instructions_per_item", 0.0);
    j["arithmetic_bound_ns_1"] = flops / peak_1;  // GFLOP/s = operations per ns
    j["arithmetic_bound_ns"] = flops / peak_n;
    const double bound_1 = std::max(bytes / triad_1, flops / peak_1);
    j["bound_1"] = bytes / triad_1 >= flops / peak_1 ? "memory" : "arithmetic";
    j["fraction_of_bound_1"] = bound_1 / j["ns_per_item_1"].get<double>();
  }
  return j;
}

int cycle_benchmark(int grains, int threads, int cycles, int repeat, bool contact_search,
                    double confining, int chunk, const std::string& counts_path,
                    const std::string& material_scene, int subgrains) {
  gbm::io::Scene scene = gbm::io::default_scene();
  scene.specimen.grains.count = grains;
  scene.specimen.grains.subgrains = subgrains;
  // Another scene's material (a mineral specimen's, say) on the default cylinder.
  if (!material_scene.empty()) scene.material = gbm::io::load_scene(material_scene).material;
  const gbm::geometry::Tessellation t = gbm::geometry::tessellate(scene.specimen);
  const gbm::geometry::Mesh mesh = gbm::geometry::zone_tessellation(t, scene.specimen.zoning);
  // Two solvers live side by side, one at 1 thread and one at N; each run times them in
  // alternating chunks of `chunk` cycles, so both see the same machine noise (these machines are
  // noisy) and the speed-up is a ratio measured within one run. The last cycle of every chunk
  // measures (ratios, reactions), as a protocol's record does.
  std::vector<double> ones, manys;
  std::vector<std::vector<double>> stage_ms, stage_ms_1;
  std::vector<std::string> stage_names;
  std::vector<long> stage_runs;
  std::size_t bytes_plain = 0, bytes_measured = 0;
  gbm::solver::PassBytes pass_plain, pass_measured;
  double model_rss = 0;
  std::size_t model_contacts = 0;  // sub-contacts in the model at the end (with search-made ones)
  for (int r = 0; r < std::max(repeat, 1); ++r) {
    CycleCase one(mesh, scene.material, 1, contact_search, confining);
    bytes_plain = one.solver->bytes_per_cycle(false);
    bytes_measured = one.solver->bytes_per_cycle(true);
    pass_plain = one.solver->bytes_per_pass(false);
    pass_measured = one.solver->bytes_per_pass(true);
    model_rss = std::max(model_rss, peak_rss_mib());  // mesh + one model, before the second
    CycleCase many(mesh, scene.material, std::max(threads, 1), contact_search, confining);
    for (int done = 0; done < cycles; done += chunk) {
      const int n = std::min(chunk, cycles - done);
      one.run(n);
      many.run(n);
    }
    model_contacts = many.model.contacts.size();
    ones.push_back(one.rate());
    manys.push_back(many.rate());
    const auto times = many.solver->stage_times();
    const auto ms = many.stage_ms();
    const auto ms1 = one.stage_ms();
    stage_ms.resize(ms.size());
    stage_ms_1.resize(ms.size());
    stage_names.clear();
    stage_runs.clear();
    for (std::size_t i = 0; i < ms.size(); ++i) {
      stage_names.push_back(times[i].name);
      stage_runs.push_back(times[i].runs - many.warm[i].runs);
      stage_ms[i].push_back(ms[i]);
      stage_ms_1[i].push_back(ms1[i]);
    }
  }
  const double one = median(ones);
  const double many = median(manys);
  std::vector<double> speedups;
  for (std::size_t i = 0; i < ones.size(); ++i) speedups.push_back(manys[i] / ones[i]);
  auto stage_json = [&](const std::vector<std::vector<double>>& values) {
    std::string out = "{";
    for (std::size_t i = 0; i < stage_names.size(); ++i)
      out += fmt::format("{}\"{}\": {:.4f}", i ? ", " : "", stage_names[i], median(values[i]));
    return out + "}";
  };
  auto stage_value = [&](const std::vector<std::vector<double>>& values, const std::string& name) {
    for (std::size_t i = 0; i < stage_names.size(); ++i)
      if (stage_names[i] == name) return median(values[i]);
    return 0.0;
  };
  std::string runs = "{";
  for (std::size_t i = 0; i < stage_names.size(); ++i)
    runs += fmt::format("{}\"{}\": {}", i ? ", " : "", stage_names[i], stage_runs[i]);
  runs += "}";
  // Traffic of the average cycle of a chunk: one that measures, the rest plain.
  const double bytes =
      (static_cast<double>(bytes_plain) * (chunk - 1) + static_cast<double>(bytes_measured)) /
      chunk;
  const int n_threads = std::max(threads, 1);
  const double bandwidth_1 = triad_bandwidth(1);
  const double bandwidth_n = n_threads == 1 ? bandwidth_1 : triad_bandwidth(n_threads);
  const double achieved_1 = bytes * one / 1e9;
  const double achieved_n = bytes * many / 1e9;
  const double zones = static_cast<double>(mesh.zones.size());
  const double contacts = static_cast<double>(std::max<std::size_t>(mesh.pair_front.size(), 1));
  const double points = static_cast<double>(mesh.points.size());
  const double peak_1 = vector_peak_gflops(1);
  const double peak_n = n_threads == 1 ? peak_1 : vector_peak_gflops(n_threads);
  const nlohmann::json counts = read_pass_counts(counts_path);
  auto average = [&](std::size_t plain, std::size_t measured) {
    return (static_cast<double>(plain) * (chunk - 1) + static_cast<double>(measured)) / chunk;
  };
  auto counted = [&](const char* pass) {
    return counts.contains("passes") && counts["passes"].contains(pass) ? counts["passes"][pass]
                                                                        : nlohmann::json::object();
  };
  nlohmann::json passes;
  const struct {
    const char* name;
    double items;
    std::size_t plain, measured;
  } pass_rows[] = {{"zones", zones, pass_plain.zones, pass_measured.zones},
                   {"sub_contacts", contacts, pass_plain.sub_contacts, pass_measured.sub_contacts},
                   {"grid_points", points, pass_plain.grid_points, pass_measured.grid_points}};
  for (const auto& row : pass_rows) {
    passes[row.name] = place_pass(row.items, stage_value(stage_ms_1, row.name),
                                  stage_value(stage_ms, row.name), average(row.plain, row.measured),
                                  counted(row.name), bandwidth_1, bandwidth_n, peak_1, peak_n);
  }
  std::cout
      << "{\n"
      << "  \"benchmark\": \"cycle\",\n"
      << fmt::format(
             "  \"grains\": {},\n  \"zones\": {},\n  \"sub_contacts\": {},\n  \"grid_points\": "
             "{},\n",
             t.grain_count(), mesh.zones.size(), mesh.pair_front.size(), mesh.points.size())
      << fmt::format(
             "  \"contact_search\": {},\n  \"confining_pressure_MPa\": {},\n"
             "  \"sub_contacts_in_model\": {},\n  \"material_scene\": \"{}\",\n"
             "  \"minerals\": {},\n  \"subgrains\": {},\n",
             contact_search, confining * 1e-6, model_contacts, material_scene,
             scene.material.minerals.list.size(), subgrains)
      << fmt::format("  \"threads\": {},\n  \"cycles\": {},\n  \"chunk\": {},\n  \"repeat\": {},\n",
                     n_threads, cycles, chunk, repeat)
      << fmt::format(
             "  \"cycles_per_s_1\": {:.2f},\n  \"cycles_per_s\": {:.2f},\n  \"speedup\": {:.3f},\n",
             one, many, median(speedups))
      << fmt::format("  \"speedup_min\": {:.3f},\n  \"speedup_max\": {:.3f},\n",
                     *std::min_element(speedups.begin(), speedups.end()),
                     *std::max_element(speedups.begin(), speedups.end()))
      << fmt::format("  \"ns_per_zone_1\": {:.2f},\n  \"ns_per_zone\": {:.2f},\n",
                     1e9 / (one * zones), 1e9 / (many * zones))
      << fmt::format("  \"ns_per_sub_contact_1\": {:.2f},\n  \"ns_per_sub_contact\": {:.2f},\n",
                     1e9 / (one * contacts), 1e9 / (many * contacts))
      << fmt::format(
             "  \"zones_per_s\": {:.4g},\n  \"sub_contacts_per_s\": {:.4g},\n  "
             "\"grid_points_per_s\": {:.4g},\n",
             many * zones, many * contacts, many * points)
      << fmt::format("  \"stage_ms_per_cycle\": {},\n", stage_json(stage_ms))
      << fmt::format("  \"stage_ms_per_cycle_1\": {},\n", stage_json(stage_ms_1))
      << fmt::format("  \"stage_runs\": {},\n", runs)
      << fmt::format(
             "  \"stage_ns_per_item_1\": {{\"zones\": {:.2f}, \"sub_contacts\": {:.2f}, "
             "\"grid_points\": {:.2f}}},\n",
             1e6 * stage_value(stage_ms_1, "zones") / zones,
             1e6 * stage_value(stage_ms_1, "sub_contacts") / contacts,
             1e6 * stage_value(stage_ms_1, "grid_points") / points)
      << fmt::format(
             "  \"bytes_per_cycle\": {:.0f},\n  \"bytes_per_plain_cycle\": {},\n  "
             "\"bytes_per_measured_cycle\": {},\n",
             bytes, bytes_plain, bytes_measured)
      << fmt::format("  \"achieved_GBps_1\": {:.3f},\n  \"achieved_GBps\": {:.3f},\n", achieved_1,
                     achieved_n)
      << fmt::format("  \"triad_GBps_1\": {:.2f},\n  \"triad_GBps\": {:.2f},\n", bandwidth_1,
                     bandwidth_n)
      << fmt::format("  \"roofline_fraction_1\": {:.4f},\n  \"roofline_fraction\": {:.4f},\n",
                     achieved_1 / bandwidth_1, achieved_n / bandwidth_n)
      << fmt::format("  \"vector_peak_GFLOPs_1\": {:.2f},\n  \"vector_peak_GFLOPs\": {:.2f},\n",
                     peak_1, peak_n)
      << fmt::format("  \"pass_counts\": {},\n",
                     counts.contains("passes")
                         ? nlohmann::json{{"file", counts_path},
                                          {"build", counts.value("build", "")},
                                          {"grains", counts.value("grains", 0)}}
                               .dump()
                         : "null")
      << fmt::format("  \"passes\": {},\n", passes.dump())
      << fmt::format("  \"peak_rss_MiB\": {:.1f},\n", model_rss)
      << fmt::format("  \"peak_rss_two_models_MiB\": {:.1f},\n", peak_rss_mib())
      << "  \"targets\": {\"speedup_2_threads_min\": 1.9, \"roofline_fraction_min\": 0.5, "
         "\"peak_rss_MiB_max\": 2048}\n"
      << "}\n";
  return 0;
}

int triad_benchmark(int threads, int log2_elements, int repeat) {
  std::cout << "{\n  \"benchmark\": \"triad\",\n"
            << fmt::format("  \"elements\": {},\n  \"array_MiB\": {},\n",
                           std::size_t{1} << log2_elements,
                           (std::size_t{8} << log2_elements) >> 20);
  for (int t = 1; t <= threads; ++t) {
    std::cout << fmt::format("  \"triad_GBps_{}\": {:.2f}{}\n", t,
                             triad_bandwidth(t, log2_elements, repeat), t < threads ? "," : "");
  }
  std::cout << "}\n";
  return 0;
}

/// Quasi-static convergence: the bonded default cylinder is loaded between platens at `rate`
/// (strain per cycle) for `load` cycles, then the platens stop and it relaxes; prints the cycles
/// the unbalanced-force ratio (Eq. 9) takes to fall below 1e-2, 1e-3 and 1e-4, for the given
/// damping, safety factor and mass bound. Fewer cycles to the same equilibrium is better.
int relax_benchmark(int grains, const gbm::solver::Settings& settings, double rate, long load) {
  using gbm::geometry::Boundary;
  using gbm::solver::Drive;
  gbm::io::Scene scene = gbm::io::default_scene();
  scene.specimen.grains.count = grains;
  const gbm::geometry::Mesh mesh = gbm::geometry::zone_tessellation(
      gbm::geometry::tessellate(scene.specimen), scene.specimen.zoning);
  gbm::model::Model m = gbm::model::build_model(mesh, scene.material);
  const double height = scene.specimen.domain.height;
  const double v = 0.5 * rate * height;
  const auto start = std::chrono::steady_clock::now();
  gbm::solver::Solver s(
      m, settings,
      {{Boundary::top, 2, Drive::velocity, -v}, {Boundary::bottom, 2, Drive::velocity, v}}, &mesh);
  const double setup_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  s.cycle(load);
  const double loaded_ratio = s.max_ratio();
  s.set_velocity(Boundary::top, 2, 0.0);
  s.set_velocity(Boundary::bottom, 2, 0.0);
  std::string reached;
  long total = 0;
  for (const double target : {1e-2, 1e-3, 1e-4}) {
    const auto r = s.solve(target, 200000 - total);
    total += r.cycles;
    reached += fmt::format("{}\"{:g}\": {}", reached.empty() ? "" : ", ", target,
                           r.converged ? total : -1);
  }
  const double stress =
      -0.5 * (s.boundary_force(Boundary::bottom).z() - s.boundary_force(Boundary::top).z()) /
      (3.14159265358979 * 0.25 * scene.specimen.domain.diameter * scene.specimen.domain.diameter);
  std::cout << "{\n  \"benchmark\": \"relax\",\n"
            << fmt::format("  \"damping\": {},\n  \"safety\": {},\n  \"mass_bound\": \"{}\",\n",
                           settings.damping, settings.safety,
                           settings.mass_bound == gbm::solver::MassBound::measured ? "measured"
                                                                                   : "worst-case")
            << fmt::format("  \"eigenvalue_bound\": {:.4f},\n  \"setup_s\": {:.2f},\n",
                           s.eigenvalue_bound(), setup_s)
            << fmt::format("  \"rate\": {:g},\n  \"load_cycles\": {},\n", rate, load)
            << fmt::format("  \"ratio_after_loading\": {:.4g},\n", loaded_ratio)
            << fmt::format("  \"platen_stress_MPa\": {:.4f},\n", -stress / 1e6)
            << fmt::format("  \"cycles_to_ratio\": {{{}}}\n", reached) << "}\n";
  return 0;
}

/// Creep of a scene (apps/scenes/creep-80.toml by default: the default specimen at 80 %) to
/// failure or to `max_steps` creep steps, with the chosen integrator and relaxation. Times the
/// set-up, the load-up and the hold apart; the hold's work in whole-model cycles (zones cycled /
/// all zones) and its active-set sizes show what the local relaxation saves.
int creep_benchmark(const std::string& path, int threads, const std::string& integrator,
                    const std::string& relaxation, long max_steps, double fraction) {
  using clock = std::chrono::steady_clock;
  const auto start = clock::now();
  auto since = [](clock::time_point t) {
    return std::chrono::duration<double>(clock::now() - t).count();
  };
  gbm::io::Scene scene = gbm::io::load_scene(path);
  auto& spec = scene.creep;
  for (const auto i : {gbm::solver::CreepIntegrator::adaptive, gbm::solver::CreepIntegrator::event,
                       gbm::solver::CreepIntegrator::coupled})
    if (integrator == gbm::solver::integrator_name(i)) spec.integrator.integrator = i;
  if (relaxation == "local") spec.integrator.local = true;
  if (relaxation == "whole") spec.integrator.local = false;
  if (max_steps > 0) spec.max_steps = max_steps;
  if (fraction > 0) spec.stress_fraction = fraction;
  const gbm::geometry::Mesh mesh = gbm::geometry::zone_tessellation(
      gbm::geometry::tessellate(scene.specimen), scene.specimen.zoning);
  gbm::model::Model m = gbm::model::build_model(mesh, scene.material);
  gbm::solver::Settings settings = scene.solver;
  settings.threads = threads;
  std::size_t bytes = 0;
  {
    gbm::model::Model copy = m;
    gbm::solver::Solver s(copy, settings, {});
    bytes = s.bytes_per_cycle(false);
  }
  const double setup_s = since(start);
  struct Clock : gbm::protocols::Observer {
    clock::time_point loaded{};
    bool seen = false;
    void snapshot(const gbm::protocols::Snapshot& s,
                  std::span<const gbm::monitor::Crack>) override {
      if (s.name == "load_up" && !seen) {
        loaded = clock::now();
        seen = true;
      }
    }
  } observer;
  const auto run_start = clock::now();
  const gbm::protocols::CreepResult r =
      gbm::protocols::run_creep(m, &mesh, settings, spec, observer);
  const double run_s = since(run_start);
  const double load_s =
      observer.seen ? std::chrono::duration<double>(observer.loaded - run_start).count() : run_s;
  const double hold_s = run_s - load_s;
  const double zones = static_cast<double>(m.zones.size());
  const double peak = peak_rss_mib();  // before the triad's own arrays
  const double bandwidth = triad_bandwidth(threads);
  const double hold_bytes_per_s =
      hold_s > 0 ? static_cast<double>(bytes) * r.hold_work / hold_s : 0;
  std::cout << "{\n"
            << fmt::format("  \"benchmark\": \"creep\",\n  \"scene\": \"{}\",\n", path)
            << fmt::format("  \"grains\": {},\n  \"zones\": {},\n  \"sub_contacts\": {},\n",
                           m.grains.size(), m.zones.size(), m.contacts.size())
            << fmt::format("  \"threads\": {},\n  \"stress_fraction\": {},\n", threads,
                           spec.stress_fraction)
            << fmt::format("  \"integrator\": \"{}\",\n  \"relaxation\": \"{}\",\n",
                           gbm::solver::integrator_name(spec.integrator.integrator),
                           spec.integrator.local ? "local" : "whole")
            << fmt::format("  \"failed\": {},\n  \"time_to_failure_s\": {:.6g},\n",
                           r.failed ? "true" : "false", r.time_to_failure)
            << fmt::format("  \"real_time_s\": {:.6g},\n  \"stop_reason\": \"{}\",\n", r.real_time,
                           r.stop_reason)
            << fmt::format(
                   "  \"creep_steps\": {},\n  \"load_cycles\": {},\n  \"hold_cycles\": {},\n",
                   r.creep_steps, r.load_cycles, r.hold_cycles)
            << fmt::format("  \"hold_work_whole_cycles\": {:.1f},\n", r.hold_work)
            << fmt::format(
                   "  \"mean_active_fraction\": {:.4f},\n  \"largest_active_fraction\": {:.4f},\n",
                   r.hold_cycles > 0 ? r.hold_work / static_cast<double>(r.hold_cycles) : 0.0,
                   r.largest_active_fraction)
            << fmt::format(
                   "  \"setup_s\": {:.2f},\n  \"load_up_s\": {:.2f},\n  \"hold_s\": {:.2f},\n",
                   setup_s, load_s, hold_s)
            << fmt::format("  \"wall_s\": {:.2f},\n", since(start))
            << fmt::format("  \"load_up_cycles_per_s\": {:.1f},\n",
                           load_s > 0 ? static_cast<double>(r.load_cycles) / load_s : 0.0)
            << fmt::format("  \"hold_cycles_per_s\": {:.1f},\n",
                           hold_s > 0 ? static_cast<double>(r.hold_cycles) / hold_s : 0.0)
            << fmt::format("  \"hold_zones_per_s\": {:.4g},\n",
                           hold_s > 0 ? r.hold_work * zones / hold_s : 0.0)
            << fmt::format("  \"bytes_per_cycle\": {},\n", bytes)
            << fmt::format("  \"hold_bytes_per_s\": {:.4g},\n", hold_bytes_per_s)
            << fmt::format("  \"triad_GBps\": {:.2f},\n", bandwidth)
            << fmt::format("  \"hold_bandwidth_ratio\": {:.3f},\n",
                           bandwidth > 0 ? hold_bytes_per_s / (bandwidth * 1e9) : 0.0)
            << fmt::format("  \"peak_rss_MiB\": {:.1f}\n", peak) << "}\n";
  return 0;
}

nlohmann::ordered_json decomposition_rows(const gbm::model::Model& m,
                                          const gbm::partition::GrainGraph& g,
                                          const std::vector<int>& ranks);

/// The default cylinder decomposed over each number of ranks (engine/partition): what a rank
/// owns, its ghosts, and the halo bytes of one distributed cycle (docs/scaling.md).
int partition_benchmark(int grains, const std::vector<int>& ranks, std::uint64_t seed) {
  gbm::io::Scene scene = gbm::io::default_scene();
  scene.specimen.grains.count = grains;
  scene.specimen.grains.seed = seed;
  const auto t0 = std::chrono::steady_clock::now();
  const gbm::geometry::Mesh mesh = gbm::geometry::zone_tessellation(
      gbm::geometry::tessellate(scene.specimen), scene.specimen.zoning);
  const gbm::model::Model m = gbm::model::build_model(mesh, scene.material);
  const double build_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const gbm::partition::GrainGraph g = gbm::partition::grain_graph(m);
  nlohmann::ordered_json j;
  j["benchmark"] = "partition";
  j["grains"] = g.grains();
  j["zones"] = m.zones.size();
  j["grid_points"] = m.points.size();
  j["sub_contacts"] = m.contacts.size();
  j["grain_graph_edges"] = g.neighbours.size() / 2;
  j["model_bytes"] = m.bytes();
  j["build_s"] = build_s;
  j["peak_rss_MiB"] = peak_rss_mib();
  j["forward_bytes_per_ghost_point"] = gbm::partition::forward_bytes_per_point;
  j["reverse_bytes_per_cut_sub_contact"] = gbm::partition::reverse_bytes_per_contact;
  j["decompositions"] = decomposition_rows(m, g, ranks);
  std::cout << j.dump(2) << "\n";
  return 0;
}

/// Each rank count's decomposition of `m` (docs/scaling.md's tables).
nlohmann::ordered_json decomposition_rows(const gbm::model::Model& m,
                                          const gbm::partition::GrainGraph& g,
                                          const std::vector<int>& ranks) {
  nlohmann::ordered_json rows = nlohmann::ordered_json::array();
  for (const int n : ranks) {
    if (n < 1 || static_cast<std::size_t>(n) > g.grains()) continue;
    const auto start = std::chrono::steady_clock::now();
    const auto part = gbm::partition::partition_grains(g, n);
    const double partition_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const gbm::partition::Decomposition d = gbm::partition::decompose(m, part, n);
    std::size_t ghosts = 0, max_ghosts = 0, max_received = 0, max_bytes = 0, max_points = 0,
                min_points = m.points.size();
    for (const auto& r : d.ranks) {
      ghosts += r.ghost_points;
      max_ghosts = std::max(max_ghosts, r.ghost_points);
      max_received = std::max(max_received, r.bytes_received);
      max_bytes = std::max(max_bytes, r.model_bytes);
      max_points = std::max(max_points, r.grid_points);
      min_points = std::min(min_points, r.grid_points);
    }
    nlohmann::ordered_json row;
    row["ranks"] = n;
    row["partition_s"] = partition_s;
    row["zone_imbalance"] = d.zone_imbalance;
    row["cut_sub_contacts"] = d.cut_sub_contacts;
    row["cut_fraction"] = static_cast<double>(d.cut_sub_contacts) / m.contacts.size();
    row["ghost_points"] = ghosts;
    row["ghost_per_owned_point"] = static_cast<double>(ghosts) / m.points.size();
    row["max_rank_ghost_points"] = max_ghosts;
    row["max_rank_grid_points"] = max_points;
    row["min_rank_grid_points"] = min_points;
    row["halo_bytes_per_cycle"] = d.halo_bytes;
    row["max_rank_bytes_received_per_cycle"] = max_received;
    row["max_neighbours"] = d.max_neighbours;
    row["max_rank_model_bytes"] = max_bytes;
    rows.push_back(row);
  }
  return rows;
}

/// One model over the ranks of mpirun (or one process without it; docs/scaling.md): the default
/// cylinder built on every rank, partitioned, loaded elastically between platens and cycled in
/// calls of `chunk` cycles (each ends in the state's gathering, as a protocol's records do).
/// Per rank: what it owns and receives, the halo bytes per cycle, where its communication time
/// goes, its peak memory; for the job: cycles/s, the compulsory traffic against the triad
/// bandwidth of every rank's threads run at once, and a checksum of the positions that a run at
/// any rank count must repeat.
int ranks_benchmark(std::shared_ptr<gbm::solver::Communicator> comm, int grains, int threads,
                    long cycles, long chunk, std::uint64_t seed,
                    const std::vector<int>& decompose) {
  using clock = std::chrono::steady_clock;
  auto since = [](clock::time_point t) {
    return std::chrono::duration<double>(clock::now() - t).count();
  };
  const int rank = comm->rank(), ranks = comm->size();
  gbm::io::Scene scene = gbm::io::default_scene();
  scene.specimen.grains.count = grains;
  scene.specimen.grains.seed = seed;
  gbm::geometry::set_geometry_threads(threads);
  const auto t0 = clock::now();
  const gbm::geometry::Mesh mesh = gbm::geometry::zone_tessellation(
      gbm::geometry::tessellate(scene.specimen), scene.specimen.zoning);
  gbm::model::Model m = gbm::model::build_model(mesh, scene.material);
  const double build_s = since(t0);
  const double model_rss = peak_rss_mib();
  gbm::solver::Settings settings;
  settings.threads = threads;
  // The bonded cylinder squeezed at 1e-7 of its height per cycle: elastic, nothing breaks.
  double zmin = m.points.z[0], zmax = zmin;
  for (double z : m.points.z) zmin = std::min(zmin, z), zmax = std::max(zmax, z);
  using gbm::geometry::Boundary;
  using gbm::solver::Drive;
  const double v = -1e-7 * (zmax - zmin);
  gbm::solver::Solver s(m, settings,
                        {{Boundary::bottom, 0, Drive::fixed, 0},
                         {Boundary::bottom, 1, Drive::fixed, 0},
                         {Boundary::bottom, 2, Drive::fixed, 0},
                         {Boundary::top, 0, Drive::fixed, 0},
                         {Boundary::top, 1, Drive::fixed, 0},
                         {Boundary::top, 2, Drive::velocity, v}});
  double partition_s = 0;
  if (ranks > 1) {
    const auto t1 = clock::now();
    auto part = gbm::partition::partition_grains(gbm::partition::grain_graph(m), ranks);
    partition_s = since(t1);
    s.distribute(comm, std::move(part));
  }
  s.cycle(chunk);  // warm
  const gbm::solver::DistributedStats before = s.distributed_stats();
  std::vector<double> all;
  std::vector<int> counts;
  comm->allgather(std::vector<double>{0.0}, all, counts);  // start together
  const auto t2 = clock::now();
  for (long done = 0; done < cycles; done += chunk) s.cycle(std::min(chunk, cycles - done));
  const double cycle_s = since(t2);
  const gbm::solver::DistributedStats after = s.distributed_stats();
  const double cycled_rss = peak_rss_mib();  // before the triad's arrays
  // Every rank's triad at once, on its threads: the bandwidth the job's cores share.
  comm->allgather(std::vector<double>{0.0}, all, counts);
  const double triad = triad_bandwidth(threads);
  std::uint64_t checksum = 0;
  for (const auto* column : {&m.points.x, &m.points.y, &m.points.z}) {
    for (const double x : *column) {
      std::uint64_t bits;
      std::memcpy(&bits, &x, sizeof bits);
      checksum = checksum * 1099511628211ull ^ bits;
    }
  }
  const double per_cycle = 1.0 / static_cast<double>(cycles);
  // This rank's row, by name: gathered as doubles in this order, printed under these names.
  const std::vector<std::pair<const char*, double>> fields{
      {"grains", static_cast<double>(after.grains)},
      {"zones", static_cast<double>(after.zones)},
      {"grid_points", static_cast<double>(after.grid_points)},
      {"sub_contacts", static_cast<double>(after.sub_contacts)},
      {"ghost_points", static_cast<double>(after.ghost_points)},
      {"remote_sub_contacts", static_cast<double>(after.remote_sub_contacts)},
      {"neighbours", static_cast<double>(after.neighbours)},
      {"halo_bytes_sent_per_cycle", (after.halo_bytes - before.halo_bytes) * per_cycle},
      {"halo_s", after.halo_seconds - before.halo_seconds},
      {"agree_s", after.agree_seconds - before.agree_seconds},
      {"measure_gather_s", after.measure_seconds - before.measure_seconds},
      {"state_gather_s", after.sync_seconds - before.sync_seconds},
      {"cycle_s", cycle_s},
      {"peak_rss_MiB", cycled_rss},  // after the cycles, before the triad
      {"model_rss_MiB", model_rss},  // after the build, before the solver
      {"triad_GBps", triad},
      {"build_s", build_s}};
  std::vector<double> mine;
  for (const auto& f : fields) mine.push_back(f.second);
  comm->allgather(mine, all, counts);
  if (rank != 0) return 0;
  nlohmann::ordered_json j;
  j["benchmark"] = "ranks";
  j["grains"] = m.grains.size();
  j["zones"] = m.zones.size();
  j["grid_points"] = m.points.size();
  j["sub_contacts"] = m.contacts.size();
  j["ranks"] = ranks;
  j["threads_per_rank"] = threads;
  j["cycles"] = cycles;
  j["cycles_per_call"] = chunk;
  j["build_s"] = build_s;
  j["partition_s"] = partition_s;
  double slowest = 0, triad_sum = 0;
  nlohmann::ordered_json rows = nlohmann::ordered_json::array();
  for (int r = 0; r < ranks; ++r) {
    nlohmann::ordered_json row;
    row["rank"] = r;
    for (std::size_t k = 0; k < fields.size(); ++k)
      row[fields[k].first] = all[fields.size() * static_cast<std::size_t>(r) + k];
    const double cycle = row["cycle_s"];
    const double comm_s = row["halo_s"].get<double>() + row["agree_s"].get<double>() +
                          row["measure_gather_s"].get<double>() +
                          row["state_gather_s"].get<double>();
    row["comm_share"] = cycle > 0 ? comm_s / cycle : 0.0;
    slowest = std::max(slowest, cycle);
    triad_sum += row["triad_GBps"].get<double>();
    rows.push_back(row);
  }
  const double rate = slowest > 0 ? static_cast<double>(cycles) / slowest : 0.0;
  const double bytes = static_cast<double>(s.bytes_per_cycle(false));
  j["cycles_per_s"] = rate;
  j["bytes_per_cycle"] = bytes;
  j["triad_GBps_all_ranks"] = triad_sum;
  j["bandwidth_ratio"] = triad_sum > 0 ? bytes * rate / (triad_sum * 1e9) : 0.0;
  j["position_checksum"] = fmt::format("{:016x}", checksum);
  j["per_rank"] = rows;
  if (!decompose.empty()) {
    // The model is built: its decompositions too, as `gbm-perf partition` gives them.
    j["model_bytes"] = m.bytes();
    j["forward_bytes_per_ghost_point"] = gbm::partition::forward_bytes_per_point;
    j["reverse_bytes_per_cut_sub_contact"] = gbm::partition::reverse_bytes_per_contact;
    j["decompositions"] = decomposition_rows(m, gbm::partition::grain_graph(m), decompose);
  }
  std::cout << j.dump(2) << "\n";
  return 0;
}

int main(int argc, char** argv) {
  CLI::App app{"gbm-perf: benchmarks printing JSON"};
  app.require_subcommand(1);
  int grains = 5300;
  int repeat = 3;
  std::uint64_t seed = 1;
  auto* tess = app.add_subcommand(
      "tessellate", "tessellation + regularisation + fan zoning of the default cylinder");
  tess->add_option("--grains", grains, "number of grains")->capture_default_str();
  tess->add_option("--repeat", repeat, "runs; the median is reported")->capture_default_str();
  tess->add_option("--seed", seed, "tessellation seed")->capture_default_str();
  int threads = 2;
  int cycles = 200;
  auto* cyc = app.add_subcommand("cycle", "mechanical cycles of the bonded default cylinder");
  cyc->add_option("--grains", grains, "number of grains")->capture_default_str();
  cyc->add_option("--threads", threads, "threads of the second measurement (the first uses 1)")
      ->capture_default_str();
  cyc->add_option("--cycles", cycles, "timed cycles per run")->capture_default_str();
  cyc->add_option("--repeat", repeat, "runs; the median is reported")->capture_default_str();
  bool contact_search = false;
  double confining_mpa = 0.0;
  std::string counts_path = GBM_PASS_COUNTS;
  cyc->add_option("--confining", confining_mpa,
                  "a confining pressure on the lateral surface (MPa): the pressure stage")
      ->capture_default_str();
  std::string material_scene;
  int subgrains = 1;
  cyc->add_option("--subgrains", subgrains,
                  "sub-grains per grain (grains.subgrains): cells of a two-scale tessellation")
      ->capture_default_str()
      ->check(CLI::Range(1, 64));
  cyc->add_option("--material", material_scene,
                  "the material of this scene (its [material] and [minerals]) instead of the "
                  "default's");
  cyc->add_flag("--contact-search", contact_search,
                "with contact search between grains that were not neighbours");
  int chunk = 10;
  cyc->add_option("--counts", counts_path,
                  "instructions and operations per item of each pass (perf/pass_counts.py); "
                  "empty: none")
      ->capture_default_str();
  cyc->add_option("--chunk", chunk, "cycles per timed chunk; the last of each measures")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  auto* triad = app.add_subcommand("triad", "STREAM triad bandwidth at 1..N threads");
  int log2_elements = 26;
  triad->add_option("--threads", threads, "largest thread count")->capture_default_str();
  triad->add_option("--log2-elements", log2_elements, "array length 2^k doubles")
      ->capture_default_str();
  int triad_repeat = 10;
  triad->add_option("--repeat", triad_repeat, "timed passes; the best is kept")
      ->capture_default_str();
  auto* rel = app.add_subcommand("relax", "cycles to equilibrium after elastic loading");
  gbm::solver::Settings relax_settings;
  relax_settings.threads = 2;
  double relax_rate = 2e-7;
  long relax_load = 2000;
  bool measured = false;
  rel->add_option("--grains", grains, "number of grains")->capture_default_str();
  rel->add_option("--damping", relax_settings.damping, "local damping")->capture_default_str();
  rel->add_option("--safety", relax_settings.safety, "mass margin")->capture_default_str();
  rel->add_flag("--measured", measured, "measured mass bound (Lanczos)");
  rel->add_option("--rate", relax_rate, "platen strain per cycle")->capture_default_str();
  rel->add_option("--load", relax_load, "loading cycles")->capture_default_str();
  rel->add_option("--threads", relax_settings.threads, "threads")->capture_default_str();
  auto* creep = app.add_subcommand("creep", "creep of a scene to failure: load-up, hold, work");
  std::string creep_scene = "apps/scenes/creep-80.toml", creep_integrator, creep_relaxation;
  long creep_steps = 0;
  double creep_fraction = 0;
  creep->add_option("--scene", creep_scene, "creep scene")->capture_default_str();
  creep->add_option("--threads", threads, "threads")->capture_default_str();
  creep
      ->add_option("--integrator", creep_integrator,
                   "event, adaptive or coupled (default: the scene's)")
      ->check(CLI::IsMember({"event", "adaptive", "coupled"}));
  creep->add_option("--relaxation", creep_relaxation, "local or whole (default: the scene's)")
      ->check(CLI::IsMember({"local", "whole"}));
  creep->add_option("--max-steps", creep_steps, "stop after this many creep steps (0: the scene's)")
      ->check(CLI::NonNegativeNumber);
  creep
      ->add_option("--stress-fraction", creep_fraction, "held fraction of the UCS (0: the scene's)")
      ->check(CLI::Range(0.0, 1.0));
  std::vector<int> partition_ranks{2, 4, 8, 16, 32, 64, 128, 256, 512, 1024};
  auto* part = app.add_subcommand(
      "partition", "the default cylinder decomposed over N ranks: owned, ghosts, halo bytes");
  part->add_option("--grains", grains, "number of grains")->capture_default_str();
  part->add_option("--ranks", partition_ranks, "rank counts, comma-separated")
      ->delimiter(',')
      ->capture_default_str();
  part->add_option("--seed", seed, "tessellation seed")->capture_default_str();
  long rank_cycles = 1000, rank_chunk = 100;
  auto* rk = app.add_subcommand(
      "ranks", "cycles of the default cylinder over mpirun's ranks (or one process)");
  rk->add_option("--grains", grains, "number of grains")->capture_default_str();
  rk->add_option("--threads", threads, "threads per rank")->capture_default_str();
  rk->add_option("--cycles", rank_cycles, "timed cycles")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  rk->add_option("--chunk", rank_chunk, "cycles per cycle() call (each ends in a gathering)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  rk->add_option("--seed", seed, "tessellation seed")->capture_default_str();
  std::vector<int> rank_decompose;
  rk->add_option("--decompose", rank_decompose,
                 "rank 0 also prints the decompositions over these rank counts")
      ->delimiter(',');
  auto* eig = app.add_subcommand("eigen", "largest eigenvalue of diag(k)^-1 K by Lanczos steps");
  eig->add_option("--grains", grains, "number of grains")->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  if (*rk) {
    std::shared_ptr<gbm::solver::Communicator> comm =
        std::make_shared<gbm::solver::SingleProcess>();
#ifdef GBM_WITH_MPI
    std::unique_ptr<gbm::mpi::Session> session;
    if (gbm::mpi::launched_by_mpirun()) {
      session = std::make_unique<gbm::mpi::Session>(&argc, &argv);
      comm = gbm::mpi::world();
    }
    const int code =
        ranks_benchmark(comm, grains, threads, rank_cycles, rank_chunk, seed, rank_decompose);
    comm.reset();  // before MPI_Finalize
    return code;
#else
    return ranks_benchmark(comm, grains, threads, rank_cycles, rank_chunk, seed, rank_decompose);
#endif
  }
  if (*rel) {
    if (measured) relax_settings.mass_bound = gbm::solver::MassBound::measured;
    return relax_benchmark(grains, relax_settings, relax_rate, relax_load);
  }
  if (*creep)
    return creep_benchmark(creep_scene, threads, creep_integrator, creep_relaxation, creep_steps,
                           creep_fraction);
  if (*eig) {
    gbm::io::Scene scene = gbm::io::default_scene();
    scene.specimen.grains.count = grains;
    const gbm::geometry::Mesh mesh = gbm::geometry::zone_tessellation(
        gbm::geometry::tessellate(scene.specimen), scene.specimen.zoning);
    gbm::model::Model m = gbm::model::build_model(mesh, scene.material);
    gbm::solver::Solver s(m, gbm::solver::Settings{}, {});
    for (int steps : {5, 10, 20, 40, 80, 160}) {
      const auto start = std::chrono::steady_clock::now();
      const double l = s.scaled_eigenvalue(steps);
      std::cout << fmt::format(
          "{{\"steps\": {}, \"lambda\": {:.6f}, \"s\": {:.2f}}}\n", steps, l,
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    }
    return 0;
  }
  if (*tess) return tessellate_benchmark(grains, repeat, seed);
  if (*part) return partition_benchmark(grains, partition_ranks, seed);
  if (*triad) return triad_benchmark(threads, log2_elements, triad_repeat);
  return cycle_benchmark(grains, threads, cycles, repeat, contact_search, confining_mpa * 1e6,
                         chunk, counts_path, material_scene, subgrains);
}
