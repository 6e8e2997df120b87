/// @file run_command.cpp
/// `gbm run`: a laboratory test from a scene, written as it runs.

#include "apps/run_command.hpp"
#include "apps/build_progress.hpp"
#include "apps/protocol_table.hpp"
#include "apps/ranks.hpp"
#include "apps/run_progress.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <memory>
#include <span>
#include <sstream>
#include <thread>

#include <fmt/format.h>
#include <signal.h>
#include <sys/resource.h>

#include "engine/core/diagnostics.hpp"
#include "engine/geometry/tessellation.hpp"
#include "engine/geometry/zoning.hpp"
#include "engine/model/model.hpp"
#include "engine/protocols/brazilian.hpp"
#include "engine/protocols/creep.hpp"
#include "engine/protocols/ucs.hpp"
#include "io/checkpoint.hpp"
#include "io/results.hpp"

namespace gbm::apps {

namespace {

/// The signal that asked the run to stop (SIGTERM or SIGINT), 0 while none has.
volatile std::sig_atomic_t stop_signal_ = 0;

extern "C" void on_stop_signal(int signal) {
  stop_signal_ = signal;
}

/// SIGTERM and SIGINT end the run at its next place to continue from while in scope; the
/// handler is reset by the first, so a second ends the process at once.
class StopSignals {
 public:
  StopSignals() {
    stop_signal_ = 0;
    struct sigaction a {};
    a.sa_handler = on_stop_signal;
    sigemptyset(&a.sa_mask);
    a.sa_flags = SA_RESETHAND;
    sigaction(SIGTERM, &a, &term_);
    sigaction(SIGINT, &a, &interrupt_);
  }
  ~StopSignals() {
    sigaction(SIGTERM, &term_, nullptr);
    sigaction(SIGINT, &interrupt_, nullptr);
  }
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;

 private:
  struct sigaction term_ {
  }, interrupt_{};
};

double peak_rss_mib() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;
}

/// Adds the time of its scope to a total (seconds).
class ScopeTimer {
 public:
  explicit ScopeTimer(double& total) : total_(total), start_(std::chrono::steady_clock::now()) {}
  ~ScopeTimer() {
    total_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }
  ScopeTimer(const ScopeTimer&) = delete;
  ScopeTimer& operator=(const ScopeTimer&) = delete;

 private:
  double& total_;
  std::chrono::steady_clock::time_point start_;
};

/// Streams a protocol's output into the run folder, and times it.
class FolderObserver : public protocols::Observer {
 public:
  /// @param columns the protocol's record columns: the progress line shows the cycle, the real
  ///   time (a creep test's), the stress, the strain and the crack count
  FolderObserver(io::ResultsWriter& w, const model::Model& m, bool progress,
                 const std::vector<std::pair<std::string, std::string>>& columns,
                 ProgressLimits limits, double checkpoint_s, StateBag identity,
                 std::shared_ptr<solver::Communicator> ranks, std::string job_dir)
      : w_(w),
        m_(m),
        progress_(progress, limits.test),
        limits_(std::move(limits)),
        checkpoint_s_(checkpoint_s),
        identity_(std::move(identity)),
        ranks_(std::move(ranks)),
        job_dir_(std::move(job_dir)) {
    for (std::size_t i = 0; i < columns.size(); ++i) {
      const std::string& name = columns[i].first;
      if (name == "cycle") cycle_column_ = i;
      if (name == "real_time") real_time_column_ = i;
      if (name == "phase") phase_column_ = i;
      if (name == "axial_stress" || name == "tensile_stress") stress_column_ = i;
      if (name == "axial_strain") strain_column_ = i;
      if (name == "platen_strain") platen_strain_column_ = i;
      if (name == "lateral_strain") lateral_column_ = i;
      if (name == "cracks_tensile") tensile_column_ = i;
      if (name == "cracks_shear") shear_column_ = i;
    }
  }

  /// Ends the progress line.
  void finish() { progress_.finish(); }

  bool checkpoint_due() override {
    return checkpoint_s_ > 0 && progress_.elapsed() - last_checkpoint_ >= checkpoint_s_;
  }

  /// A stop signal on this process or, across ranks, on any rank (so that every rank stops at
  /// the same record): the stop reason, naming what continues the run.
  std::string stop_requested() override {
    double signal = stop_signal_;
    if (ranks_) {
      std::vector<double> all;
      std::vector<int> counts;
      ranks_->allgather(std::span<const double>(&signal, 1), all, counts);
      signal = *std::max_element(all.begin(), all.end());
    }
    if (signal == 0) return {};
    stop_signal_ = static_cast<int>(signal);  // the code every rank exits with
    return fmt::format("{} by {}: {}", interrupted_reason, signal == SIGINT ? "SIGINT" : "SIGTERM",
                       checkpoint_s_ > 0
                           ? "resume with gbm run --resume " + job_dir_
                           : std::string("checkpoints were off (--checkpoint 0 or contact "
                                         "search): run it again"));
  }

  /// Writes DIR/checkpoint.h5 with the run's identity (scene, thread count) beside the state;
  /// nothing when checkpoints are off (a stop asks for one all the same).
  void checkpoint(const StateBag& state) override {
    if (checkpoint_s_ <= 0) return;
    const ScopeTimer timer(output_s_);
    io::write_checkpoint((std::filesystem::path(w_.dir()) / "checkpoint.h5").string(), state,
                         &identity_);
    last_checkpoint_ = progress_.elapsed();
    ++checkpoints_;
  }
  long checkpoints() const { return checkpoints_; }

  /// Seconds spent writing records, cracks and snapshots.
  double output_seconds() const { return output_s_; }

  void record(std::span<const double> row) override {
    const ScopeTimer timer(output_s_);
    w_.append(row);
    show(row);
    last_.assign(row.begin(), row.end());
    const auto keep = [&](std::vector<double>& column, std::size_t i) {
      if (i < row.size()) column.push_back(row[i]);
    };
    keep(stress_, stress_column_);
    keep(strain_, strain_column_);
    keep(lateral_, lateral_column_);
  }

  /// What the records measured up to a stop that ended the run early (a SolverError): the
  /// cycles, crack counts and real time of the last record, the largest stress recorded, and for
  /// a compression test the peak, modulus and Poisson's ratio of the records so far.
  /// @return the cycles of the last record
  long measured_so_far(Summary& summary, bool compression) const {
    const auto value = [&](std::size_t i) { return i < last_.size() ? last_[i] : 0.0; };
    summary.emplace_back("records", static_cast<std::int64_t>(stress_.size()));
    summary.emplace_back("cycles", static_cast<std::int64_t>(value(cycle_column_)));
    summary.emplace_back("cracks_tensile", static_cast<std::int64_t>(value(tensile_column_)));
    summary.emplace_back("cracks_shear", static_cast<std::int64_t>(value(shear_column_)));
    if (real_time_column_ < last_.size())
      summary.emplace_back("real_time_s", value(real_time_column_));
    double peak = 0;
    for (const double v : stress_) peak = std::max(peak, v);
    summary.emplace_back("largest_stress_MPa", peak * 1e-6);
    if (compression && stress_.size() == strain_.size() && strain_.size() == lateral_.size() &&
        !stress_.empty()) {
      // The peak is the UCS only once the records have passed it (the stress since fallen by
      // 1 %); a run stopped on the rise reports its moduli and its largest stress, not a UCS.
      const bool past_peak = stress_.back() < 0.99 * peak;
      const monitor::CompressionProperties p =
          monitor::compression_properties(stress_, strain_, lateral_);
      summary.emplace_back("peak_passed", past_peak);
      constexpr double null = std::numeric_limits<double>::quiet_NaN();  // written as null
      summary.emplace_back("ucs_MPa", past_peak ? p.peak * 1e-6 : null);
      summary.emplace_back("strain_at_peak", past_peak ? p.strain_at_peak : null);
      summary.emplace_back("E_GPa", p.young_secant * 1e-9);
      summary.emplace_back("poisson", p.poisson);
      summary.emplace_back("properties_valid", p.valid);
    }
    return static_cast<long>(value(cycle_column_));
  }

  void cracks(std::span<const monitor::Crack> fresh) override {
    const ScopeTimer timer(output_s_);
    io::CrackRows rows;
    for (const auto& c : fresh) {
      rows.sub_contact.push_back(c.sub_contact);
      rows.cycle.push_back(c.cycle);
      rows.time.push_back(c.time);
      rows.real_time.push_back(c.real_time);
      rows.mode.push_back(static_cast<std::uint8_t>(c.mode));
      rows.x.push_back(c.position[0]);
      rows.y.push_back(c.position[1]);
      rows.z.push_back(c.position[2]);
      rows.nx.push_back(c.normal[0]);
      rows.ny.push_back(c.normal[1]);
      rows.nz.push_back(c.normal[2]);
      rows.area.push_back(c.area);
      rows.axial_strain.push_back(c.axial_strain);
    }
    w_.append_cracks(rows);
  }

  void snapshot(const protocols::Snapshot& s, std::span<const monitor::Crack> catalogue) override {
    const ScopeTimer timer(output_s_);
    std::vector<double> vertices;
    std::vector<std::uint8_t> modes;
    std::vector<double> times;
    for (std::size_t i = 0; i < s.cracks && i < catalogue.size(); ++i) {
      const auto v = monitor::crack_triangle(catalogue[i]);
      vertices.insert(vertices.end(), v.begin(), v.end());
      modes.push_back(static_cast<std::uint8_t>(catalogue[i].mode));
      times.push_back(catalogue[i].time);
    }
    // With sub-grains, each crack's kind as the snapshot's cracks leave the grains.
    std::vector<std::uint8_t> kinds;
    if (m_.has_subgrains()) {
      const std::size_t n = std::min<std::size_t>(s.cracks, catalogue.size());
      const monitor::CrackKinds k = monitor::crack_kinds(m_, catalogue.first(n));
      for (std::size_t i = 0; i < n; ++i) kinds.push_back(k.kind[catalogue[i].sub_contact]);
    }
    io::SnapshotView view;
    view.name = s.name;
    view.label = s.label;
    view.cycle = s.cycle;
    view.time = s.time;
    view.x = s.x;
    view.y = s.y;
    view.z = s.z;
    view.ux = s.ux;
    view.uy = s.uy;
    view.uz = s.uz;
    view.n0 = m_.zones.n0;
    view.n1 = m_.zones.n1;
    view.n2 = m_.zones.n2;
    view.n3 = m_.zones.n3;
    view.zone_grain = m_.zones.grain;
    if (m_.has_minerals() && zone_mineral_.empty()) {
      zone_mineral_.resize(m_.zones.size());
      for (std::size_t z = 0; z < zone_mineral_.size(); ++z)
        zone_mineral_[z] = m_.grains.mineral[m_.zones.grain[z]];
    }
    view.zone_mineral = zone_mineral_;
    view.sxx = s.sxx;
    view.syy = s.syy;
    view.szz = s.szz;
    view.sxy = s.sxy;
    view.syz = s.syz;
    view.szx = s.szx;
    view.crack_vertices = vertices;
    view.crack_mode = modes;
    view.crack_time = times;
    view.crack_kind = kinds;
    w_.write_snapshot(view);
  }

 private:
  /// The progress line of a record: how far the run is towards the criterion that stops it
  /// soonest (run_progress.hpp).
  void show(std::span<const double> row) {
    const auto at = [&](std::size_t c) { return c < row.size() ? row[c] : NAN; };
    ProgressReading r;
    r.cycle = at(cycle_column_);
    r.elapsed_s = progress_.elapsed();
    r.stress = at(stress_column_);
    r.strain = at(strain_column_);
    r.real_time = at(real_time_column_);
    r.cracks = at(tensile_column_) + at(shear_column_);
    const double s = std::abs(r.stress);
    if (std::isfinite(s)) peak_ = std::max(peak_, s);
    r.done_elapsed_s = r.elapsed_s;
    if (limits_.test == "creep") {
      const bool hold = at(phase_column_) >= 1;
      if (hold && hold_start_ < 0) hold_start_ = r.elapsed_s;
      r.phase = hold ? "hold" : "load-up";
      if (hold) {
        r.done = r.real_time / limits_.max_time;
        r.done_elapsed_s = r.elapsed_s - hold_start_;
        r.bound = true;  // it fails before the time limit, or holds to it
      } else {
        r.done = s / limits_.target;
        r.real_time = NAN;
      }
    } else {
      // The nearest of the limits, and the fall below the peak once past it.
      double done = NAN;
      const auto nearer = [&](double d) {
        if (std::isfinite(d)) done = std::isfinite(done) ? std::max(done, d) : d;
      };
      nearer(std::abs(at(platen_strain_column_)) / limits_.strain_limit);
      nearer(-at(lateral_column_) / limits_.lateral_limit);
      if (std::isfinite(s) && s < 0.98 * peak_ && std::isfinite(limits_.stop_fraction)) {
        post_peak_ = true;
        nearer((peak_ - s) / (peak_ * (1.0 - limits_.stop_fraction)));
      }
      r.phase = post_peak_ ? "post-peak" : "loading";
      r.done = std::isfinite(done) ? std::clamp(done, 0.0, 1.0) : NAN;
      r.bound = true;  // another criterion may stop it first
    }
    progress_.update(r);
  }

  io::ResultsWriter& w_;
  const model::Model& m_;
  RunProgress progress_;
  ProgressLimits limits_;
  std::size_t cycle_column_ = 0, real_time_column_ = SIZE_MAX, stress_column_ = 0,
              tensile_column_ = 0, shear_column_ = 0, phase_column_ = SIZE_MAX,
              strain_column_ = SIZE_MAX, platen_strain_column_ = SIZE_MAX,
              lateral_column_ = SIZE_MAX;
  double peak_ = 0;
  bool post_peak_ = false;
  double hold_start_ = -1;
  double output_s_ = 0;
  double checkpoint_s_ = 0;
  StateBag identity_;
  std::shared_ptr<solver::Communicator> ranks_;  ///< null: one process
  std::string job_dir_;                          ///< the run folder (rank 0's)
  double last_checkpoint_ = 0;
  long checkpoints_ = 0;
  std::vector<double> last_;                       ///< the last record
  std::vector<double> stress_, strain_, lateral_;  ///< their columns over every record
  std::vector<std::uint8_t> zone_mineral_;  ///< a mineral specimen's zone minerals, once made
};

std::vector<io::SeriesColumn> columns_of(
    const std::vector<std::pair<std::string, std::string>>& c) {
  std::vector<io::SeriesColumn> out;
  for (const auto& [name, unit] : c) out.push_back({name, unit});
  return out;
}

}  // namespace

std::string run_scene(const io::Scene& scene, const std::string& job_dir, const std::string& build,
                      int threads, bool progress_wanted, const RunCheckpoints& checkpoints) {
  const StopSignals signals;
  using clock = std::chrono::steady_clock;
  const auto start = clock::now();
  // Across ranks every rank runs the protocol; rank 0 writes the run folder and the progress.
  const JobRanks& ranks = job_ranks();
  refuse_across_ranks(scene, ranks);
  const std::string out_dir = rank_folder(job_dir, ranks);
  const bool progress = progress_wanted && ranks.rank == 0;
  struct Scratch {
    std::string dir;
    ~Scratch() {
      std::error_code ec;
      if (!dir.empty()) std::filesystem::remove_all(dir, ec);
    }
  } scratch{out_dir == job_dir ? std::string() : out_dir};
  // The specimen is built on as many threads as it will be cycled on (the same at any count).
  // Across ranks, "all cores" (0) is this node's cores shared among its ranks.
  const int wanted = threads_per_rank(threads >= 0 ? threads : scene.solver.threads, ranks);
  geometry::set_geometry_threads(wanted);
  BuildProgress building(progress, fmt::format("{} grains", scene.specimen.grains.count));
  geometry::TessellationReport tess_report;
  tess_report.progress = [&building](const std::string& stage) { building(stage); };
  const geometry::Tessellation t = geometry::tessellate(scene.specimen, &tess_report);
  building("zoning");
  const geometry::Mesh mesh = geometry::zone_tessellation(t, scene.specimen.zoning);
  building("model");
  model::Model m = model::build_model(mesh, scene.material);
  solver::Settings settings = scene.solver;
  settings.threads = wanted;
  settings.distribution = distribution_of(m, ranks);
  const auto built = clock::now();

  const ProtocolRow& row = protocol_row(scene.protocol);
  const auto columns = row.columns(scene);
  const std::string protocol = row.name;
  io::ResultsWriter writer(out_dir, columns_of(columns), scene.text, build, protocol);
  const ProgressLimits limits = row.limits(scene);
  StateBag identity;
  identity.put_text("run.scene", scene.text);
  identity.put_text("run.build", build);
  identity.put_int("run.threads", settings.threads);
  FolderObserver observer(
      writer, m, progress, columns, limits, settings.contact_search ? 0.0 : checkpoints.interval_s,
      std::move(identity), ranks.many() ? ranks.communicator : nullptr, job_dir);
  Summary summary;
  summary.emplace_back("scene", scene.name);
  summary.emplace_back("protocol", protocol);
  summary.emplace_back("build", build);
  summary.emplace_back("grains", static_cast<std::int64_t>(t.grain_count()));
  summary.emplace_back("zones", static_cast<std::int64_t>(m.zones.size()));
  summary.emplace_back("grid_points", static_cast<std::int64_t>(m.points.size()));
  summary.emplace_back("sub_contacts", static_cast<std::int64_t>(m.contacts.size()));
  if (ranks.many()) summary.emplace_back("ranks", static_cast<std::int64_t>(ranks.size));
  long cycles = 0;
  // Timings and resources, at the end of every run that writes a summary.
  const auto add_timings = [&] {
    const auto end = clock::now();
    // Where the time goes: building the specimen, writing the output, and the rest (cycling, the
    // measurement and the protocol's own bookkeeping).
    const double build_s = std::chrono::duration<double>(built - start).count();
    const double wall_s = std::chrono::duration<double>(end - start).count();
    const double cycle_s = std::max(0.0, wall_s - build_s - observer.output_seconds());
    summary.emplace_back("build_s", build_s);
    summary.emplace_back("output_s", observer.output_seconds());
    summary.emplace_back("cycle_s", cycle_s);
    summary.emplace_back("cycles_per_s", cycle_s > 0 ? static_cast<double>(cycles) / cycle_s : 0.0);
    summary.emplace_back(
        "threads",
        static_cast<std::int64_t>(settings.threads > 0 ? settings.threads
                                                       : std::thread::hardware_concurrency()));
    summary.emplace_back("wall_s", wall_s);
    summary.emplace_back("peak_rss_MiB", peak_rss_mib());
  };
  try {
    cycles = row.run(scene, m, mesh, settings, observer, checkpoints.resume, summary);
  } catch (const solver::SolverError& e) {
    // The run stopped itself (a NaN or a runaway): its summary keeps what the records measured
    // up to the stop, with the reason, and the error still ends the command (exit 4).
    observer.finish();
    writer.close();
    summary.emplace_back("stop_reason", std::string("stopped: ") + e.what());
    cycles = observer.measured_so_far(summary, row.compression);
    add_timings();
    io::write_summary(out_dir, summary);
    throw;
  } catch (const protocols::Interrupted& e) {
    // Asked to stop (a signal): the same, with the checkpoint kept for the resume (exit 128 +
    // the signal's number, as a shell reports a process the signal ended).
    observer.finish();
    writer.close();
    summary.emplace_back("stop_reason", std::string(e.what()));
    cycles = observer.measured_so_far(summary, row.compression);
    add_timings();
    io::write_summary(out_dir, summary);
    throw;
  }
  observer.finish();
  writer.close();
  add_timings();
  io::write_summary(out_dir, summary);
  // The run has ended: its checkpoint is no longer needed.
  std::error_code ec;
  std::filesystem::remove(std::filesystem::path(out_dir) / "checkpoint.h5", ec);
  std::filesystem::remove(std::filesystem::path(out_dir) / "checkpoint.h5.tmp", ec);  // a kill's
  std::ifstream in(std::filesystem::path(out_dir) / "summary.json");
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

int stop_signal() {
  return stop_signal_;
}

std::string resume_run(const std::string& dir, const std::string& build, int threads, bool progress,
                       double interval_s) {
  const std::string path = (std::filesystem::path(dir) / "checkpoint.h5").string();
  StateBag state;
  try {
    state = io::read_checkpoint(path);
  } catch (const std::runtime_error& e) {
    throw InputError(
        Diagnostic{path, 0, 0, "--resume", dir, "", "a run folder with a checkpoint", e.what()});
  }
  const io::Scene scene = io::parse_scene(state.string("run.scene"), path + " (its scene)");
  const int t = threads >= 0 ? threads : static_cast<int>(state.integer("run.threads"));
  RunCheckpoints c;
  c.interval_s = interval_s;
  c.resume = &state;
  return run_scene(scene, dir, build, t, progress, c);
}

}  // namespace gbm::apps
