// Tests of apps/run_progress.hpp: the progress line and its estimate of the time left.

#include <cmath>
#include <string>

#include <catch2/catch.hpp>

#include "apps/run_progress.hpp"

using gbm::apps::duration_text;
using gbm::apps::progress_line;
using gbm::apps::ProgressReading;
using gbm::apps::time_left;

TEST_CASE("Durations read as seconds, minutes or hours", "[apps][fast]") {
  CHECK(duration_text(0.4) == "< 1 s");
  CHECK(duration_text(45.2) == "45 s");
  CHECK(duration_text(185) == "3 min 05 s");
  CHECK(duration_text(7620) == "2 h 07 min");
  CHECK(duration_text(NAN) == "?");
  CHECK(duration_text(-1) == "?");
}

TEST_CASE("The time left extrapolates the progress of the run's phase", "[apps][fast]") {
  ProgressReading r;
  r.done = 0.25;
  r.done_elapsed_s = 30;
  CHECK(time_left(r) == Approx(90));  // a quarter in 30 s: 90 s to go
  r.done = 1.0;
  CHECK(time_left(r) == 0);
  r.done = 2.0;  // past its limit: nothing left, not a negative time
  CHECK(time_left(r) == 0);
  r.done = NAN;
  CHECK(std::isnan(time_left(r)));
  r.done = 1e-6;  // too little progress to extrapolate from
  CHECK(std::isnan(time_left(r)));
}

TEST_CASE("A progress line shows the test, rate, times, stress, strain or creep time and cracks",
          "[apps][fast]") {
  ProgressReading r;
  r.cycle = 12340;
  r.elapsed_s = 65;
  r.stress = 45.123e6;
  r.strain = 3.21e-3;
  r.cracks = 1234;
  r.done = 0.5;
  r.done_elapsed_s = 65;
  r.bound = true;
  r.phase = "loading";
  const std::string ucs = progress_line("ucs", r, 1850);
  CHECK(ucs ==
        "gbm run ucs (loading): cycle 12340 (1850/s), 1 min 05 s, left <= 1 min 05 s | stress "
        "45.12 MPa, strain 0.00321, cracks 1234");
  r.phase = "hold";
  r.real_time = 1.2345e5;
  r.strain = NAN;
  const std::string creep = progress_line("creep", r, NAN);
  CHECK(creep.find("creep time 1.234e+05 s (34.3 h)") != std::string::npos);
  CHECK(creep.find("strain") == std::string::npos);
  CHECK(creep.find("/s)") == std::string::npos);  // no rate yet
  r.phase = "load-up";
  r.bound = false;
  CHECK(progress_line("creep", r, 100).find("load-up left ~1 min 05 s") != std::string::npos);
}
