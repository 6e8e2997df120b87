/// @file study_command.cpp
/// `gbm study`: one knob swept, runs in child processes, the table of cost against error.

#include "apps/study_command.hpp"
#include "apps/files.hpp"
#include "apps/jobs.hpp"
#include "apps/refuse.hpp"
#include "apps/slurm.hpp"

#include <sys/wait.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <thread>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "engine/core/diagnostics.hpp"
#include "engine/geometry/estimate.hpp"
#include "engine/monitor/derived.hpp"
#include "io/json.hpp"
#include "io/scene.hpp"
#include "io/scene_edit.hpp"

namespace gbm::apps {

namespace fs = std::filesystem;

namespace {

/// A figure of the table: its summary.json key and its heading.
struct Figure {
  const char* key;
  const char* heading;
};

/// Cost, then results, by protocol.
const std::vector<Figure> cost_figures{
    {"cycles", "cycles"}, {"wall_s", "wall (s)"}, {"peak_rss_MiB", "memory (MiB)"}};
const std::vector<Figure> ucs_figures{{"ucs_MPa", "UCS (MPa)"},
                                      {"E_GPa", "E (GPa)"},
                                      {"poisson", "Poisson"},
                                      {"strain_at_peak", "strain at peak"},
                                      {"cracks_tensile_pre_peak", "tensile cracks to peak"},
                                      {"cracks_shear_pre_peak", "shear cracks to peak"},
                                      {"localisation_index", "localisation"}};
/// A sweep of the confining pressure: the envelope's figures (docs/protocols.md, "Triaxial").
const std::vector<Figure> triaxial_figures{
    {"peak_axial_stress_MPa", "sigma1 at peak (MPa)"},
    {"peak_deviatoric_stress_MPa", "q at peak (MPa)"},
    {"E_GPa", "E (GPa)"},
    {"poisson", "Poisson"},
    {"strain_at_peak", "strain at peak"},
    {"residual_fraction", "residual / peak"},
    {"dilatancy_onset_fraction_of_peak", "dilatancy onset / peak"},
    {"dilatancy_onset_volumetric_strain", "volumetric strain at onset"},
    {"localisation_band_angle_to_axis_deg", "band to axis (deg)"},
    {"localisation_index", "localisation"},
    {"hydrostatic_bulk_modulus_GPa", "K (GPa)"},
    {"hydrostatic_lateral_stress_MPa", "lateral stress at p (MPa)"}};
/// The knob whose sweep is a strength envelope.
constexpr const char* confining_knob = "protocol.confining_pressure";
const std::vector<Figure> creep_figures{{"time_to_failure_s", "time to failure (s)"},
                                        {"min_axial_strain_rate_per_s", "min axial rate (1/s)"},
                                        {"min_lateral_strain_rate_per_s", "min lateral rate (1/s)"},
                                        {"mean_axial_strain_rate_per_s", "mean axial rate (1/s)"},
                                        {"strain_at_load_up", "strain at load-up"},
                                        {"cracks_tensile", "tensile cracks"},
                                        {"cracks_shear", "shear cracks"},
                                        {"creep_steps", "creep steps"}};
const std::vector<Figure> brazilian_figures{{"bts_MPa", "BTS (MPa)"},
                                            {"closure_at_peak_mm", "closure at peak (mm)"},
                                            {"cracks_tensile", "tensile cracks"},
                                            {"cracks_shear", "shear cracks"}};

[[noreturn]] void refuse(const std::string& key, const std::string& value, const std::string& range,
                         const std::string& message) {
  refuse_option("gbm study", key, value, range, message);
}

std::string read_file(const fs::path& p) {
  std::error_code ec;
  if (!fs::exists(p, ec)) throw std::runtime_error("cannot read " + p.string());
  return read_text(p);
}

void write_file(const fs::path& p, const std::string& text) {
  write_text(p, text);
}

std::string run_name(std::size_t i) {
  return fmt::format("{:02d}", i);
}

/// One row of the table.
struct Row {
  std::string value;
  std::string status;  ///< "ok", or why there are no results
  std::map<std::string, double> figures;
  double confining = NAN;  ///< confining_pressure_MPa, 0 where the summary has none (a UCS)
};

std::string number_text(double v) {
  if (!std::isfinite(v)) return "";
  return fmt::format("{:.6g}", v);
}

/// For the Markdown table: whole numbers in full, others to 4 significant digits.
std::string short_text(double v) {
  if (!std::isfinite(v)) return "";
  if (v == std::round(v) && std::abs(v) < 1e15) return fmt::format("{:.0f}", v);
  return fmt::format("{:.4g}", v);
}

/// The strength envelope of a sweep of the confining pressure: the Mohr-Coulomb and Hoek-Brown
/// fits of the peaks (engine/monitor/derived.hpp), written to DIR/envelope.json and returned as
/// the study.md section. The UCS run (0 MPa) carries no confining_pressure_MPa: 0.
std::string envelope_text(const fs::path& dir, const std::vector<Row>& rows) {
  std::vector<double> sigma3, sigma1;
  std::vector<std::string> no_peak;  // runs whose largest stress is their last record
  for (const Row& r : rows) {
    if (r.status != "ok") continue;
    const double s1 = r.figures.at("peak_axial_stress_MPa");
    const double s3 = r.confining;
    // A specimen still hardening when the test stopped has no peak: its largest stress is a
    // lower bound on the strength, not a point of the envelope.
    if (r.figures.at("residual_fraction") >= 0.999) {
      no_peak.push_back(r.value);
      continue;
    }
    if (std::isfinite(s1) && std::isfinite(s3)) {
      sigma3.push_back(s3 * 1e6);
      sigma1.push_back(s1 * 1e6);
    }
  }
  const monitor::MohrCoulombFit mc = monitor::mohr_coulomb_fit(sigma3, sigma1);
  const monitor::HoekBrownFit hb = monitor::hoek_brown_fit(sigma3, sigma1);
  constexpr double degrees = 180.0 / 3.14159265358979323846;
  nlohmann::ordered_json j;
  j["sigma3_MPa"] = std::vector<double>(sigma3.size());
  j["sigma1_MPa"] = std::vector<double>(sigma1.size());
  for (std::size_t i = 0; i < sigma3.size(); ++i) {
    j["sigma3_MPa"][i] = sigma3[i] * 1e-6;
    j["sigma1_MPa"][i] = sigma1[i] * 1e-6;
  }
  auto or_null = [](bool valid, double v) {
    return valid ? nlohmann::ordered_json(v) : nlohmann::ordered_json(nullptr);
  };
  j["mohr_coulomb"] = {{"valid", mc.valid},
                       {"ucs_MPa", or_null(mc.valid, mc.ucs * 1e-6)},
                       {"slope", or_null(mc.valid, mc.slope)},
                       {"friction_angle_deg", or_null(mc.valid, mc.friction_angle * degrees)},
                       {"cohesion_MPa", or_null(mc.valid, mc.cohesion * 1e-6)},
                       {"r2", or_null(mc.valid, mc.r2)}};
  j["hoek_brown"] = {{"valid", hb.valid},
                     {"ucs_MPa", or_null(hb.valid, hb.ucs * 1e-6)},
                     {"m_i", or_null(hb.valid, hb.m_i)},
                     {"r2", or_null(hb.valid, hb.r2)}};
  j["no_peak"] = no_peak;
  write_file(dir / "envelope.json", j.dump(2) + "\n");
  std::ostringstream md;
  md << fmt::format("\nStrength envelope of {} peaks (envelope.json):\n\n", sigma3.size());
  for (const std::string& v : no_peak)
    md << fmt::format("- {}: no peak before the test stopped (still hardening), left out.\n", v);
  if (mc.valid) {
    md << fmt::format(
        "- Mohr-Coulomb, sigma1 = {:.2f} MPa + {:.3f} sigma3 (r2 {:.4f}): friction angle {:.1f} "
        "deg, cohesion {:.2f} MPa.\n",
        mc.ucs * 1e-6, mc.slope, mc.r2, mc.friction_angle * degrees, mc.cohesion * 1e-6);
  } else {
    md << "- Mohr-Coulomb: no fit (it needs two pressures and sigma1 rising faster than sigma3).\n";
  }
  if (hb.valid) {
    md << fmt::format(
        "- Hoek-Brown (intact, s = 1, a = 0.5): sigma_ci {:.2f} MPa, m_i {:.2f} "
        "(r2 {:.4f}).\n",
        hb.ucs * 1e-6, hb.m_i, hb.r2);
  } else {
    md << "- Hoek-Brown: no fit (it needs two pressures and a rising envelope).\n";
  }
  return md.str();
}

/// The table of a study folder, from study.json and every run's summary.json.
std::string gather(const fs::path& dir, const std::string& exe_note) {
  const nlohmann::json study = nlohmann::json::parse(read_file(dir / "study.json"));
  const std::string knob = study.at("knob");
  const std::string reference = study.at("reference");
  const std::string protocol = study.at("protocol");
  const bool envelope = knob == confining_knob && protocol == "ucs";
  const auto& results = protocol == "brazilian" ? brazilian_figures
                        : protocol == "creep"   ? creep_figures
                        : envelope              ? triaxial_figures
                                                : ucs_figures;
  std::vector<Row> rows;
  std::size_t ref = 0;
  const auto& values = study.at("values");
  for (std::size_t i = 0; i < values.size(); ++i) {
    Row r;
    r.value = values[i].get<std::string>();
    if (r.value == reference) ref = i;
    const fs::path summary = dir / "runs" / run_name(i) / "summary.json";
    std::error_code ec;
    if (!fs::exists(summary, ec)) {
      r.status = "no summary.json (see runs/" + run_name(i) + "/run.log)";
    } else if (!run_ended(summary.parent_path())) {
      r.status = "interrupted (run the study again: it resumes)";
    } else {
      try {
        const nlohmann::json s = nlohmann::json::parse(read_file(summary));
        r.status = "ok";
        const auto pc = s.find("confining_pressure_MPa");
        r.confining = pc != s.end() && pc->is_number() ? pc->get<double>() : 0.0;
        for (const auto* list : {&cost_figures, &results}) {
          for (const Figure& f : *list) {
            const auto it = s.find(f.key);
            r.figures[f.key] = it != s.end() && it->is_number() ? it->get<double>() : NAN;
          }
        }
      } catch (const std::exception& e) {
        r.status = std::string("unreadable summary.json: ") + e.what();
      }
    }
    rows.push_back(std::move(r));
  }
  auto error = [&](const Row& r, const char* key) -> double {
    const Row& base = rows[ref];
    if (r.status != "ok" || base.status != "ok") return NAN;
    const double a = r.figures.at(key), b = base.figures.at(key);
    if (!std::isfinite(a) || !std::isfinite(b) || b == 0.0) return NAN;
    return 100.0 * (a - b) / std::abs(b);
  };

  // CSV: value, status, cost, each result and its error.
  std::ostringstream csv;
  csv << "value,status";
  for (const Figure& f : cost_figures) csv << "," << f.key;
  for (const Figure& f : results) csv << "," << f.key << "," << f.key << "_error_percent";
  csv << ",reference\n";
  auto csv_text = [](const std::string& s) {
    std::string out = "\"";
    for (const char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
    return out + "\"";
  };
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const Row& r = rows[i];
    csv << csv_text(r.value) << "," << csv_text(r.status);
    for (const Figure& f : cost_figures)
      csv << "," << (r.status == "ok" ? number_text(r.figures.at(f.key)) : "");
    for (const Figure& f : results) {
      csv << "," << (r.status == "ok" ? number_text(r.figures.at(f.key)) : "");
      csv << "," << number_text(error(r, f.key));
    }
    csv << "," << (i == ref ? 1 : 0) << "\n";
  }
  write_file(dir / "study.csv", csv.str());

  // Markdown: result (error %) per cell.
  std::ostringstream md;
  md << fmt::format("Sweep of `{}` ({} runs); errors relative to {} = {} (marked *).\n\n", knob,
                    rows.size(), knob, reference);
  md << "| " << knob;
  for (const Figure& f : cost_figures) md << " | " << f.heading;
  for (const Figure& f : results) md << " | " << f.heading;
  md << " |\n|---";
  for (std::size_t k = 0; k < cost_figures.size() + results.size(); ++k) md << "|---";
  md << "|\n";
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const Row& r = rows[i];
    md << "| " << r.value << (i == ref ? " *" : "");
    if (r.status != "ok") {
      md << " | " << r.status;
      for (std::size_t k = 1; k < cost_figures.size() + results.size(); ++k) md << " |";
      md << " |\n";
      continue;
    }
    for (const Figure& f : cost_figures) md << " | " << short_text(r.figures.at(f.key));
    for (const Figure& f : results) {
      md << " | " << short_text(r.figures.at(f.key));
      const double e = error(r, f.key);
      if (i != ref && std::isfinite(e)) md << fmt::format(" ({:+.2f} %)", e);
    }
    md << " |\n";
  }
  if (envelope) md << envelope_text(dir, rows);
  if (!exe_note.empty()) md << "\n" << exe_note << "\n";
  write_file(dir / "study.md", md.str());
  return md.str();
}

/// Draws DIR/study.png with apps/plot_study.py, when the script and Debian's Python are there.
std::string plot(const fs::path& dir) {
#ifdef GBM_PLOT_STUDY
  const std::string script = GBM_PLOT_STUDY;
#else
  const std::string script;
#endif
  const std::string python = "/usr/bin/python3";
  std::error_code ec;
  if (script.empty() || !fs::exists(script, ec) || !fs::exists(python, ec))
    return "No plot: apps/plot_study.py or /usr/bin/python3 not found.";
  if (succeeded(wait_for(spawn(python, {script, dir.string()}, dir / "plot.log")))) return "";
  return "No plot: plot_study.py failed (see plot.log).";
}

}  // namespace

StudyPlan prepare_study(const StudyOptions& o, const std::string& build) {
  const fs::path dir = o.out_dir;
  // Options, before anything is built.
  if (o.knob.empty()) refuse("--knob", "", "a dotted scene key", "name the key to sweep");
  if (o.values.empty())
    refuse("--values", "", "a comma-separated list", "give at least one value to sweep");
  for (std::size_t i = 0; i < o.values.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j) {
      if (o.values[i] == o.values[j])
        refuse("--values", o.values[i], "distinct values", "a value is listed twice");
    }
  }
  const std::string reference = o.reference.empty() ? o.values.back() : o.reference;
  if (std::find(o.values.begin(), o.values.end(), reference) == o.values.end())
    refuse("--reference", reference, "one of --values", "the reference must be a swept value");
  const int hardware = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  if (o.threads < 0) refuse("--threads", std::to_string(o.threads), ">= 0", "negative threads");
  if (o.jobs < 0) refuse("--jobs", std::to_string(o.jobs), ">= 0", "negative jobs");
  const int threads = o.threads > 0 ? o.threads : hardware;
  const int values = static_cast<int>(o.values.size());
  const int jobs = std::min(values, o.jobs > 0 ? o.jobs : std::max(1, threads / 2));
  const int per_run = std::max(1, threads / jobs);
  if (o.slurm.enabled) check_slurm_options(o.slurm);

  // The scenes, every one validated before the first run.
  std::string base;
  std::string source = "<default>";
  if (!o.scene_text.empty()) {
    source = o.scene_label.empty() ? std::string("<scene text>") : o.scene_label;
    io::parse_scene(o.scene_text, source);  // the base must be valid on its own
    base = o.scene_text;
  } else if (o.scene_path.empty()) {
    base = std::string(io::default_scene_text());
  } else {
    io::load_scene(o.scene_path);  // the base must be valid on its own
    base = read_file(o.scene_path);
    source = o.scene_path;
    const fs::path folder = fs::absolute(fs::path(o.scene_path)).parent_path();
    base = io::absolute_tess_file(base, folder.string(), source);
  }
  for (const std::string& set : o.sets) {
    const auto eq = set.find('=');
    if (eq == std::string::npos || eq == 0)
      refuse("--set", set, "KEY=VALUE", "a fixed setting is a key, '=' and a value");
    base = io::set_scene_key(base, set.substr(0, eq), set.substr(eq + 1), source);
  }
  std::vector<std::string> scenes;
  std::string protocol;
  for (std::size_t i = 0; i < o.values.size(); ++i) {
    const std::string label = fmt::format("{} with {} = {}", source, o.knob, o.values[i]);
    std::string text = io::set_scene_key(base, o.knob, o.values[i], label);
    const io::Scene s = io::parse_scene(text, label);
    geometry::check_size(s.specimen, geometry::physical_memory(), label);
    const std::string p = s.protocol == io::Scene::Protocol::brazilian ? "brazilian"
                          : s.protocol == io::Scene::Protocol::creep   ? "creep"
                                                                       : "ucs";
    if (!protocol.empty() && p != protocol)
      refuse(o.knob, o.values[i], "one protocol per study", "the sweep changes the protocol");
    protocol = p;
    scenes.push_back(std::move(text));
  }

  // The folder.
  fs::create_directories(dir / "runs");
  nlohmann::ordered_json study;
  study["knob"] = o.knob;
  study["values"] = o.values;
  study["reference"] = reference;
  study["protocol"] = protocol;
  study["sets"] = o.sets;
  study["scene"] = source;
  study["build"] = build;
  write_file(dir / "study.json", study.dump(2) + "\n");
  // A run folder that already holds this scene and its summary.json is kept, not run again: an
  // interrupted study resumes, and (every run being deterministic) a run of the same scene can be
  // shared between studies by copying its folder.
  std::vector<bool> finished(scenes.size(), false);
  for (std::size_t i = 0; i < scenes.size(); ++i) {
    const fs::path run = dir / "runs" / run_name(i);
    fs::create_directories(run);
    const std::string text = fmt::format("# gbm study: {} = {}\n", o.knob, o.values[i]) + scenes[i];
    std::error_code ec;
    // The scene after the first line (which names the study's knob) must match.
    auto body = [](const std::string& t) { return t.substr(std::min(t.size(), t.find('\n') + 1)); };
    if (run_ended(run) && fs::exists(run / "scene.toml", ec) &&
        body(read_file(run / "scene.toml")) == body(text)) {
      finished[i] = true;
      continue;
    }
    fs::remove(run / "summary.json", ec);
    if (!fs::exists(run / "scene.toml", ec) || read_file(run / "scene.toml") != text) {
      // Another scene: an interrupted run's checkpoint of the old one does not apply.
      fs::remove(run / "checkpoint.h5", ec);
      write_file(run / "scene.toml", text);
    }
  }
  StudyPlan plan;
  plan.protocol = protocol;
  plan.values = o.values;
  plan.finished = finished;
  plan.threads = threads;
  plan.jobs = jobs;
  plan.per_run = per_run;
  for (std::size_t i = 0; i < scenes.size(); ++i) plan.runs.push_back(dir / "runs" / run_name(i));
  return plan;
}

std::string gather_study(const std::string& dir) {
  return gather(dir, "");
}

std::string run_study(const StudyOptions& o, const std::string& build, const std::string& exe) {
  const fs::path dir = o.out_dir;
  if (o.gather) {
    std::string md = gather(dir, "");
    const std::string note = plot(dir);
    return note.empty() ? md : md + "\n" + note + "\n";
  }

  const StudyPlan plan = prepare_study(o, build);
  const std::vector<bool>& finished = plan.finished;
  const std::size_t runs_count = plan.runs.size();
  const int jobs = plan.jobs, per_run = plan.per_run;
  const fs::path absolute = fs::absolute(dir).lexically_normal();

  if (o.slurm.enabled) {
    return write_slurm_array({"gbm-study",
                              fmt::format("gbm study of {}", o.knob),
                              dir,
                              plan.runs,
                              {"study", "--gather", "--out", absolute.string()}},
                             o.slurm, exe);
  }

  // The runs, `jobs` at a time, in the order of the values.
  std::cerr << fmt::format("gbm study: {} runs of {}, {} at a time, {} threads each\n", runs_count,
                           o.knob, jobs, per_run);
  std::size_t done = 0;
  std::vector<RunJob> queue;
  std::vector<std::size_t> index;
  for (std::size_t i = 0; i < runs_count; ++i) {
    if (finished[i]) {
      ++done;
      std::cerr << fmt::format("gbm study: {}/{} {} = {}: kept from an earlier run\n", done,
                               runs_count, o.knob, o.values[i]);
      continue;
    }
    queue.push_back({plan.runs[i], per_run, {"--quiet"}});
    index.push_back(i);
  }
  run_jobs(exe, queue, jobs * per_run, [&](std::size_t k, int status, double seconds) {
    ++done;
    std::cerr << fmt::format("gbm study: {}/{} {} = {}: {} after {:.0f} s\n", done, runs_count,
                             o.knob, o.values[index[k]], status_text(status), seconds);
  });
  std::string md = gather(dir, "");
  const std::string note = plot(dir);
  return note.empty() ? md : md + "\n" + note + "\n";
}

}  // namespace gbm::apps
