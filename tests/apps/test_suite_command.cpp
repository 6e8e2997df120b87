// Tests of `gbm suite`: the quick suite end to end (every test, suite.json, the report rendered
// by a headless browser), its resume, and its refusals.

#include <signal.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <regex>
#include <string>
#include <thread>

#include <catch2/catch.hpp>

#include "apps/jobs.hpp"
#include "tests/apps/cli_helpers.hpp"

namespace {

using namespace gbm::test;

std::size_t count_of(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

/// The integer value of `attr="N"` in the text; -1 when absent.
long attribute(const std::string& text, const std::string& attr) {
  std::smatch m;
  if (!std::regex_search(text, m, std::regex(attr + "=\"([0-9]+)\""))) return -1;
  return std::stol(m[1]);
}

}  // namespace

TEST_CASE("gbm suite --quick runs every test and writes a report a browser renders",
          "[apps][suite]") {
  TempDir dir;
  const fs::path out = dir.path / "suite";
  const Run r = run_cli("suite --quick --threads 2 --out " + quoted(out), dir);
  INFO(r.err);
  REQUIRE(r.code == 0);
  // One progress line per test, and where the report is.
  for (const char* test : {"ucs", "brazilian", "tension", "shear", "sweeps", "ladder"})
    CHECK(r.err.find(std::string("gbm suite: ") + test + ": done in") != std::string::npos);
  CHECK(r.out.find("report: ") != std::string::npos);

  // suite.json: 33 runs, every one finished.
  const std::string suite = read_file(out / "suite.json");
  CHECK(count_of(suite, "\"folder\": ") == 33);
  CHECK(count_of(suite, "\"status\": \"ok\"") == 33);
  // The optional triaxial, temperature, mineral and intragranular tests run only when named.
  CHECK_FALSE(fs::exists(out / "triaxial"));
  CHECK_FALSE(fs::exists(out / "temperature"));
  CHECK_FALSE(fs::exists(out / "minerals"));
  CHECK_FALSE(fs::exists(out / "intragranular"));

  // The numbers are finite and physical on the small specimens.
  const std::string ucs = read_file(out / "ucs" / "summary.json");
  CHECK(json_number(ucs, "ucs_MPa") > 30);
  CHECK(json_number(ucs, "ucs_MPa") < 150);
  CHECK(json_number(ucs, "E_GPa") > 8);
  CHECK(json_number(ucs, "E_GPa") < 16);
  CHECK(json_number(ucs, "poisson") > 0.1);
  CHECK(json_number(ucs, "poisson") < 0.45);
  const std::string bz = read_file(out / "brazilian" / "summary.json");
  CHECK(json_number(bz, "bts_MPa") > 1);
  CHECK(json_number(bz, "bts_MPa") < 15);
  for (const char* t : {"tension", "shear"}) {
    const std::string s = read_file(out / t / "summary.json");
    INFO(t);
    CHECK(s.find(json_key("failed") + "true") != std::string::npos);
    CHECK(json_number(s, "time_to_failure_s") > 0);
    CHECK(std::isfinite(json_number(s, "time_to_failure_s")));
  }
  // The tension blocks run the paper's scheme, whose clock spreads the face's cascade over real
  // time (docs/corrosion.md): the front's 90 % point comes after its 10 % point, by the failure.
  const std::string tension = read_file(out / "tension" / "summary.json");
  CHECK(json_number(tension, "front_spread") > 0.1);
  CHECK(json_number(tension, "front_90_percent_s") <= json_number(tension, "time_to_failure_s"));
  // The ladder: times to failure fall with the stress among the levels that failed; 70 % holds
  // the 100 h or fails later than 80 %.
  double previous = INFINITY;
  for (const char* run : {"01", "02", "03", "04"}) {
    const std::string s = read_file(out / "ladder" / "runs" / run / "summary.json");
    INFO(run);
    const double t = json_number(s, "time_to_failure_s");
    REQUIRE(std::isfinite(t));
    CHECK(t < previous);
    previous = t;
  }
  const std::string l70 = read_file(out / "ladder" / "runs" / "00" / "summary.json");
  CHECK(json_number(l70, "real_time_s") >= 3.6e5 * 0.999);
  // Fig. 8's sweeps: every run broke, and the times fall as B1 rises.
  for (const char* load : {"1.8MPa", "2.2MPa", "2.6MPa"}) {
    const std::string a =
        read_file(out / "sweeps" / (std::string("b1-") + load) / "runs" / "00" / "summary.json");
    const std::string b =
        read_file(out / "sweeps" / (std::string("b1-") + load) / "runs" / "03" / "summary.json");
    CHECK(json_number(a, "time_to_failure_s") > json_number(b, "time_to_failure_s"));
  }

  // The report: every section and figure, nothing left undrawn.
  REQUIRE(fs::exists(out / "report.html"));
  const std::string html = read_file(out / "report.html");
  for (const char* id : {"tables", "fig5", "fig6", "brazilian", "fig9", "shear", "fig8", "fig10",
                         "fig12", "runs", "settings"})
    CHECK((html.find(std::string("id='") + id + "'") != std::string::npos ||
           html.find(std::string("id=\"") + id + "\"") != std::string::npos));
  CHECK(html.find("Not drawn") == std::string::npos);
  CHECK(html.find("Table 1") != std::string::npos);
  CHECK(html.find("Table 3") != std::string::npos);
  CHECK(html.find("Two-block creep (Fig. 9)") != std::string::npos);
  // Table 3 sets the creep before the runaway against the paper's 7e-5 at 80 %, from the runs'
  // summaries: the damage rises from the load-up to then.
  CHECK(html.find("axial creep strain before the runaway") != std::string::npos);
  for (const char* run : {"01", "02", "03", "04"}) {
    const std::string l = read_file(out / "ladder" / "runs" / run / "summary.json");
    CHECK(json_number(l, "broken_fraction_before_runaway") >=
          json_number(l, "broken_fraction_at_load_up"));
    CHECK(json_number(l, "broken_fraction_at_load_up") > 0);
  }
  CHECK(count_of(html, "src='data:image/png;base64,") >= 12);
  // No number that is not one, outside the embedded figures.
  // (std::regex recurses per character: the figures are cut out by hand first.)
  std::string text;
  for (std::size_t at = 0; at < html.size();) {
    const std::size_t data = html.find("base64,", at);
    text += html.substr(at, data == std::string::npos ? std::string::npos : data - at);
    if (data == std::string::npos) break;
    at = html.find('\'', data);
    if (at == std::string::npos) break;
  }
  CHECK(text.size() < 200000);
  CHECK_FALSE(std::regex_search(text, std::regex("\\b(nan|NaN|inf)\\b")));

  // In a real browser: every figure decodes, no script error, and it renders to a PNG.
  if (!fs::exists("/usr/bin/chromium")) {
    GBM_SKIP(
        "chromium is not installed (scripts/setup.sh installs it): the report was not rendered");
    return;
  }
  const std::string browser =
      "timeout 120 /usr/bin/chromium --headless --no-sandbox "
      "--disable-gpu --hide-scrollbars --window-size=1366,900 ";
  const std::string url = quoted(fs::path("file://" + fs::absolute(out / "report.html").string()));
  const fs::path dom = dir.path / "dom.html";
  CHECK(std::system(
            (browser + "--dump-dom " + url + " > " + quoted(dom) + " 2> /dev/null").c_str()) == 0);
  const std::string rendered = read_file(dom);
  INFO(rendered.substr(0, 400));
  const long figures = attribute(rendered, "data-figures");
  CHECK(figures >= 12);
  CHECK(attribute(rendered, "data-figures-loaded") == figures);
  CHECK(attribute(rendered, "data-script-errors") == 0);
  const fs::path png = dir.path / "report.png";
  CHECK(std::system(
            (browser + "--screenshot=" + quoted(png) + " " + url + " > /dev/null 2>&1").c_str()) ==
        0);
  REQUIRE(fs::exists(png));
  CHECK(fs::file_size(png) > 20000);

  // Resumed: the same suite again keeps every run and does not run one.
  const Run again = run_cli("suite --quick --threads 2 --no-report --out " + quoted(out), dir);
  INFO(again.err);
  CHECK(again.code == 0);
  CHECK(again.err.find("33 kept from an earlier suite") != std::string::npos);
  CHECK(read_file(out / "ucs" / "summary.json") == ucs);
  // One build's runs: no warning. A run kept from another build is named in the report.
  CHECK(html.find("Runs from another build") == std::string::npos);
  if (fs::exists("/usr/bin/python3")) {
    std::string old = ucs;
    const std::string key = json_key("build");
    const std::size_t at = old.find(key);
    REQUIRE(at != std::string::npos);
    old.replace(at + key.size(), old.find(',', at) - at - key.size(), "\"0.0.0-older\"");
    write_file(out / "ucs" / "summary.json", old);
    const std::string report = "/usr/bin/python3 " + quoted(fs::path(GBM_APPS) / "report.py") +
                               " " + quoted(out) + " > " + quoted(dir.path / "report.txt") +
                               " 2>&1";
    CHECK(std::system(report.c_str()) == 0);
    const std::string warned = read_file(out / "report.html");
    CHECK(warned.find("Runs from another build") != std::string::npos);
    CHECK(warned.find("0.0.0-older") != std::string::npos);
  }
}

TEST_CASE(
    "gbm suite --only triaxial runs the envelope and the triaxial creep ladder, and the "
    "report tabulates them",
    "[apps][suite][slow]") {
  TempDir dir;
  const fs::path out = dir.path / "suite";
  const Run r = run_cli("suite --only triaxial --threads 2 --out " + quoted(out), dir);
  INFO(r.err);
  REQUIRE(r.code == 0);
  CHECK(r.err.find("gbm suite: triaxial: done in") != std::string::npos);
  const std::string suite = read_file(out / "suite.json");
  CHECK(count_of(suite, "\"status\": \"ok\"") == 8);  // five pressures, three creep levels
  const std::string envelope = read_file(out / "triaxial" / "envelope" / "envelope.json");
  CHECK(json_number(envelope, "friction_angle_deg") > 20.0);
  CHECK(json_number(envelope, "friction_angle_deg") < 60.0);
  const std::string creep = read_file(out / "triaxial" / "creep" / "runs" / "02" / "summary.json");
  CHECK(json_number(creep, "confining_pressure_MPa") == 10.0);
  CHECK(creep.find(json_key("failed") + "true") != std::string::npos);
  const std::string report = read_file(out / "report.html");
  CHECK(report.find("Triaxial compression: the strength envelope") != std::string::npos);
  CHECK(report.find("Triaxial creep at 10 MPa") != std::string::npos);
  CHECK(report.find("Not drawn") == std::string::npos);
}

TEST_CASE(
    "gbm suite --only temperature runs the 80 % creep test at three temperatures and two "
    "humidities",
    "[apps][suite]") {
  TempDir dir;
  const fs::path out = dir.path / "suite";
  const Run r = run_cli("suite --only temperature --threads 2 --out " + quoted(out), dir);
  INFO(r.err);
  REQUIRE(r.code == 0);
  const auto tf = [&](const char* sub, const char* run) {
    return json_number(read_file(out / "temperature" / sub / "runs" / run / "summary.json"),
                       "time_to_failure_s");
  };
  // Hotter is faster; half the humidity at order 1 doubles the time exactly (the event
  // integrator's 1 / B1; the summary keeps six digits).
  CHECK(tf("humidity-1", "01") < tf("humidity-1", "00") / 5.0);
  CHECK(tf("humidity-1", "02") < tf("humidity-1", "01") / 3.0);
  CHECK(tf("humidity-0.5", "02") == Approx(2.0 * tf("humidity-1", "02")).epsilon(1e-5));
  const std::string report = read_file(out / "report.html");
  CHECK(report.find("Creep at 80 % against temperature and humidity") != std::string::npos);
  CHECK(report.find("apparent activation energy") != std::string::npos);
  CHECK(report.find("Not drawn") == std::string::npos);
}

TEST_CASE("gbm suite --only runs the tests named, and refuses bad options before running",
          "[apps][fast]") {
  TempDir dir;
  const fs::path out = dir.path / "suite";
  const Run r =
      run_cli("suite --only brazilian --threads 1 --quiet --no-report --out " + quoted(out), dir);
  INFO(r.err);
  REQUIRE(r.code == 0);
  CHECK(r.err.empty());  // --quiet
  CHECK(fs::exists(out / "brazilian" / "summary.json"));
  CHECK_FALSE(fs::exists(out / "ucs"));
  CHECK_FALSE(fs::exists(out / "report.html"));
  const std::string suite = read_file(out / "suite.json");
  CHECK(count_of(suite, "\"folder\": ") == 1);

  struct Case {
    const char* args;
    const char* expect;
    int code;
  };
  for (const Case& c : {Case{"--only brazilian,granite", "granite", 2},
                        Case{"--threads -2", "--threads", 2}, Case{"--quick --full", "", 0}}) {
    INFO(c.args);
    const fs::path bad = dir.path / "bad";
    const Run b = run_cli(std::string("suite ") + c.args + " --out " + quoted(bad), dir);
    CHECK(b.code != 0);
    if (c.code) CHECK(b.code == c.code);
    CHECK(b.err.find(c.expect) != std::string::npos);
    CHECK_FALSE(fs::exists(bad / "suite.json"));
  }
  const Run only = run_cli("suite --only granite --out " + quoted(dir.path / "bad"), dir);
  CHECK(only.err.find("ucs, brazilian, tension, shear, sweeps, ladder") != std::string::npos);
}

TEST_CASE("gbm suite continues an interrupted creep run from its checkpoint", "[apps][creep]") {
  TempDir dir;
  const fs::path out = dir.path / "suite";
  const Run first = run_cli(
      "suite --quick --only ladder --threads 2 --no-report --quiet --out " + quoted(out), dir);
  REQUIRE(first.code == 0);
  const fs::path run = out / "ladder" / "runs" / "01";
  const std::string summary = read_file(run / "summary.json");
  // The 80 % run interrupted: killed after its first checkpoint. A run that ends before the
  // kill is tried again, killed sooner; one that always ends first fails the test.
  bool killed = false;
  for (const int delay_ms : {100, 20, 0}) {
    fs::remove(run / "summary.json");
    const pid_t pid = gbm::apps::spawn(GBM_CLI,
                                       {"run", (run / "scene.toml").string(), "--out", run.string(),
                                        "--threads", "1", "--quiet", "--checkpoint", "0.01"},
                                       dir.path / "killed.log");
    while (!fs::exists(run / "checkpoint.h5") && !fs::exists(run / "summary.json"))
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms));
    kill(pid, SIGKILL);
    gbm::apps::wait_for(pid);
    killed = !fs::exists(run / "summary.json");
    if (killed) break;
  }
  INFO("the run ended before every kill: nothing to resume");
  REQUIRE(killed);
  const Run again =
      run_cli("suite --quick --only ladder --threads 2 --no-report --out " + quoted(out), dir);
  INFO(again.err);
  REQUIRE(again.code == 0);
  CHECK(again.err.find("4 kept from an earlier suite") != std::string::npos);
  CHECK(again.err.find("1 resumed from their checkpoints") != std::string::npos);
  CHECK(read_file(out / "suite.json").find("\"status\": \"resumed\"") != std::string::npos);
  // The resumed run ends as the uninterrupted one did.
  const std::string resumed = read_file(run / "summary.json");
  for (const char* key : {"time_to_failure_s", "cycles", "creep_steps", "cracks_tensile",
                          "cracks_shear", "min_axial_strain_rate_per_s"}) {
    INFO(key);
    CHECK(json_number(resumed, key) == json_number(summary, key));
  }
}

TEST_CASE(
    "gbm suite --only minerals runs three seeds of the mineral and the one-mineral specimen and "
    "their 80 % creep, and the report tabulates them",
    "[apps][suite][slow]") {
  TempDir dir;
  const fs::path out = dir.path / "suite";
  const Run r = run_cli("suite --only minerals --threads 2 --out " + quoted(out), dir);
  INFO(r.err);
  REQUIRE(r.code == 0);
  const std::string suite = read_file(out / "suite.json");
  CHECK(count_of(suite, "\"status\": \"ok\"") == 8);
  const auto ucs = [&](const char* sub, const char* run) {
    return json_number(read_file(out / "minerals" / sub / "runs" / run / "summary.json"),
                       "ucs_MPa");
  };
  // Every seed a specimen of its own, each with a peak in the sandstone's range (150 grains
  // scatter by 10-15 %: docs/minerals.md).
  for (const char* sub : {"ucs-minerals", "ucs"}) {
    for (const char* run : {"00", "01", "02"}) {
      CHECK(ucs(sub, run) > 30.0);
      CHECK(ucs(sub, run) < 100.0);
    }
    CHECK(ucs(sub, "00") != ucs(sub, "01"));
  }
  const std::string creep =
      read_file(out / "minerals" / "creep-minerals" / "runs" / "00" / "summary.json");
  CHECK(creep.find(json_key("failed") + "true") != std::string::npos);
  CHECK(json_number(creep, "sub_contacts_quartz_quartz") > 0);
  const std::string report = read_file(out / "report.html");
  CHECK(report.find("Mineral grains against one mineral") != std::string::npos);
  CHECK(report.find("Mineral grains: cracks by interface") != std::string::npos);
  CHECK(report.find("quartz-cement") != std::string::npos);
  CHECK(report.find("Not drawn") == std::string::npos);
}

TEST_CASE(
    "gbm suite --only intragranular runs three seeds with and without sub-grains, and the report "
    "counts the cracks by kind",
    "[apps][suite][slow]") {
  TempDir dir;
  const fs::path out = dir.path / "suite";
  const Run r = run_cli("suite --only intragranular --threads 2 --out " + quoted(out), dir);
  INFO(r.err);
  REQUIRE(r.code == 0);
  CHECK(count_of(read_file(out / "suite.json"), "\"status\": \"ok\"") == 6);
  const std::string s =
      read_file(out / "intragranular" / "subgrains" / "runs" / "00" / "summary.json");
  CHECK(json_number(s, "parent_grains") == 150);
  CHECK(json_number(s, "subgrains") > 3 * 150);
  CHECK(json_number(s, "cracks_intragranular_tensile") > 0);
  CHECK(json_number(s, "cracks_transgranular") <= json_number(s, "cracks_intragranular_tensile") +
                                                      json_number(s, "cracks_intragranular_shear"));
  const std::string report = read_file(out / "report.html");
  CHECK(report.find("Breakable grains against whole grains") != std::string::npos);
  CHECK(report.find("Breakable grains: cracks by kind") != std::string::npos);
  CHECK(report.find("Not drawn") == std::string::npos);
}
