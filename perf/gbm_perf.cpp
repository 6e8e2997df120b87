/// @file gbm_perf.cpp
/// Benchmarks that print JSON. `gbm-perf tessellate`: Laguerre tessellation, regularisation and fan
/// zoning of the default 5,300-grain cylinder; wall time (median of --repeat runs), peak memory,
/// counts, throughput, and the machine's memory bandwidth from a triad loop for reference.
/// `gbm-perf cycle`: mechanical cycles of the bonded default cylinder between platens, at 1 thread
/// and at --threads N; cycles per second, ns per zone and per sub-contact, bytes moved per cycle
/// and the fraction of the triad bandwidth roofline reached.

#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include "engine/geometry/tessellation.hpp"
#include "engine/geometry/zoning.hpp"
#include "engine/model/model.hpp"
#include "engine/solver/solver.hpp"
#include "io/scene.hpp"

namespace {

double peak_rss_mib() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) / 1024.0;  // ru_maxrss is in KiB on Linux
}

/// Sustained memory bandwidth (GB/s) of a[i] = b[i] + s c[i] over arrays much larger than caches;
/// counts 3 x 8 bytes per element (no write-allocate), best of 5.
double triad_bandwidth() {
  const std::size_t n = 1u << 24;  // 3 x 128 MiB
  std::vector<double> a(n, 0.0), b(n, 1.0), c(n, 2.0);
  double best = 0.0;
  for (int rep = 0; rep < 5; ++rep) {
    const auto start = std::chrono::steady_clock::now();
    for (std::size_t i = 0; i < n; ++i) a[i] = b[i] + 3.0 * c[i];
    const double s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    best = std::max(best, 3.0 * 8.0 * static_cast<double>(n) / s / 1e9);
  }
  if (a[n / 2] != 7.0) std::fprintf(stderr, "triad check failed\n");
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
  const double bandwidth = triad_bandwidth();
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
            bool contact_search)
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

int cycle_benchmark(int grains, int threads, int cycles, int repeat, bool contact_search) {
  gbm::io::Scene scene = gbm::io::default_scene();
  scene.specimen.grains.count = grains;
  const gbm::geometry::Tessellation t = gbm::geometry::tessellate(scene.specimen);
  const gbm::geometry::Mesh mesh = gbm::geometry::zone_tessellation(t, scene.specimen.zoning);
  // Two solvers live side by side, one at 1 thread and one at N; each run times them in
  // alternating chunks of 10 cycles, so both see the same machine noise (these machines are
  // noisy) and the speed-up is a ratio measured within one run.
  constexpr int chunk = 10;
  std::vector<double> ones, manys;
  std::vector<std::vector<double>> stage_ms;
  std::vector<std::string> stage_names;
  std::size_t bytes = 0;
  double model_rss = 0;
  std::size_t model_contacts = 0;  // sub-contacts in the model at the end (with search-made ones)
  for (int r = 0; r < std::max(repeat, 1); ++r) {
    CycleCase one(mesh, scene.material, 1, contact_search);
    bytes = one.solver->bytes_per_cycle();
    model_rss = std::max(model_rss, peak_rss_mib());  // mesh + one model, before the second
    CycleCase many(mesh, scene.material, std::max(threads, 1), contact_search);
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
    stage_ms.resize(ms.size());
    stage_names.clear();
    for (std::size_t i = 0; i < ms.size(); ++i) {
      stage_names.push_back(times[i].name);
      stage_ms[i].push_back(ms[i]);
    }
  }
  const double one = median(ones);
  const double many = median(manys);
  std::vector<double> speedups;
  for (std::size_t i = 0; i < ones.size(); ++i) speedups.push_back(manys[i] / ones[i]);
  std::string stages = "{";
  for (std::size_t i = 0; i < stage_names.size(); ++i) {
    stages += fmt::format("{}\"{}\": {:.3f}", i ? ", " : "", stage_names[i], median(stage_ms[i]));
  }
  stages += "}";
  const double bandwidth = triad_bandwidth();
  const double best = std::max(one, many);
  const double achieved = static_cast<double>(bytes) * best / 1e9;
  std::cout
      << "{\n"
      << "  \"benchmark\": \"cycle\",\n"
      << fmt::format(
             "  \"grains\": {},\n  \"zones\": {},\n  \"sub_contacts\": {},\n  \"grid_points\": "
             "{},\n",
             t.grain_count(), mesh.zones.size(), mesh.pair_front.size(), mesh.points.size())
      << fmt::format("  \"contact_search\": {},\n  \"sub_contacts_in_model\": {},\n",
                     contact_search, model_contacts)
      << fmt::format("  \"threads\": {},\n  \"cycles\": {},\n  \"repeat\": {},\n", threads, cycles,
                     repeat)
      << fmt::format(
             "  \"cycles_per_s_1\": {:.2f},\n  \"cycles_per_s\": {:.2f},\n  \"speedup\": {:.3f},\n",
             one, many, median(speedups))
      << fmt::format("  \"speedup_min\": {:.3f},\n  \"speedup_max\": {:.3f},\n",
                     *std::min_element(speedups.begin(), speedups.end()),
                     *std::max_element(speedups.begin(), speedups.end()))
      << fmt::format(
             "  \"ns_per_zone\": {:.2f},\n  \"ns_per_sub_contact\": {:.2f},\n",
             1e9 / (best * static_cast<double>(mesh.zones.size())),
             1e9 / (best * static_cast<double>(std::max<std::size_t>(mesh.pair_front.size(), 1))))
      << fmt::format("  \"zones_per_s\": {:.4g},\n  \"sub_contacts_per_s\": {:.4g},\n",
                     best * static_cast<double>(mesh.zones.size()),
                     best * static_cast<double>(mesh.pair_front.size()))
      << fmt::format("  \"stage_ms_per_cycle\": {},\n", stages)
      << fmt::format("  \"bytes_per_cycle\": {},\n  \"achieved_GBps\": {:.3f},\n", bytes, achieved)
      << fmt::format("  \"bandwidth_GBps\": {:.2f},\n  \"roofline_fraction\": {:.4f},\n", bandwidth,
                     achieved / bandwidth)
      << fmt::format("  \"peak_rss_MiB\": {:.1f},\n", model_rss)
      << fmt::format("  \"peak_rss_two_models_MiB\": {:.1f},\n", peak_rss_mib())
      << "  \"targets\": {\"speedup_2_threads_min\": 1.8, \"roofline_fraction_min\": 0.3, "
         "\"peak_rss_MiB_max\": 2048}\n"
      << "}\n";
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
  cyc->add_flag("--contact-search", contact_search,
                "with contact search between grains that were not neighbours");
  CLI11_PARSE(app, argc, argv);
  if (*tess) return tessellate_benchmark(grains, repeat, seed);
  return cycle_benchmark(grains, threads, cycles, repeat, contact_search);
}
