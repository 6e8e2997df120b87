#pragma once
/// @file run_progress.hpp
/// Progress of a running laboratory test on standard error (`gbm run`): the test, the cycle and
/// cycles per second, the wall time so far and an estimate of the time left, the stress, the
/// strain or the creep time, and the crack count.
///
/// On a terminal the line is redrawn in place (carriage return, erase to the end of the line) at
/// most 4 times a second, and left on screen at the end; otherwise one plain line every 5 s, for
/// logs. The estimate extrapolates linearly the progress made towards the criterion that will
/// stop the run soonest (the strain or lateral limit, the fall below the peak, the creep test's
/// target stress in the load-up and its time limit in the hold). Where the run may stop before
/// that criterion (a creep specimen fails before the time limit, a UCS passes its peak before the
/// strain limit) the estimate is an upper bound, shown as "left <= ...".

#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <string>

#include <fmt/format.h>
#include <unistd.h>

namespace gbm::apps {

/// What a progress line shows at one moment.
struct ProgressReading {
  double cycle = 0;
  double elapsed_s = 0;    ///< wall time since the cycling started
  double stress = NAN;     ///< Pa
  double strain = NAN;     ///< axial strain (UCS, creep) or NaN
  double real_time = NAN;  ///< creep time (s), NaN for the short-term tests
  double cracks = 0;
  double done = NAN;          ///< progress in [0, 1] towards the soonest stop; NaN: unknown
  double done_elapsed_s = 0;  ///< wall time over which `done` was made (its phase's)
  bool bound = false;         ///< the run may stop before `done` reaches 1
  std::string phase;          ///< "load-up", "hold", "post-peak", ... or empty
};

/// "45 s", "3 min 05 s", "2 h 07 min".
inline std::string duration_text(double s) {
  if (!std::isfinite(s) || s < 0) return "?";
  if (s < 1) return "< 1 s";
  if (s < 60) return fmt::format("{:.0f} s", s);
  const long t = std::lround(s);
  if (t < 3600) return fmt::format("{} min {:02d} s", t / 60, t % 60);
  return fmt::format("{} h {:02d} min", t / 3600, (t % 3600) / 60);
}

/// The estimated wall time left (s), or NaN when it cannot be estimated yet.
inline double time_left(const ProgressReading& r) {
  if (!std::isfinite(r.done) || r.done <= 1e-3 || r.done_elapsed_s <= 0) return NAN;
  const double done = std::min(r.done, 1.0);
  return r.done_elapsed_s * (1.0 - done) / done;
}

/// One progress line (no newline).
inline std::string progress_line(const std::string& test, const ProgressReading& r,
                                 double cycles_per_s) {
  std::string line = fmt::format("gbm run {}{}: cycle {:.0f}", test,
                                 r.phase.empty() ? "" : " (" + r.phase + ")", r.cycle);
  if (std::isfinite(cycles_per_s) && cycles_per_s > 0)
    line += fmt::format(" ({:.0f}/s)", cycles_per_s);
  line += ", " + duration_text(r.elapsed_s);
  const double left = time_left(r);
  if (std::isfinite(left))
    line += fmt::format(", {} {}{}", r.phase == "load-up" ? "load-up left" : "left",
                        r.bound ? "<= " : "~", duration_text(left));
  if (std::isfinite(r.real_time))
    line += fmt::format(" | creep time {:.4g} s ({:.3g} h)", r.real_time, r.real_time / 3600);
  line += " |";
  if (std::isfinite(r.stress)) line += fmt::format(" stress {:.2f} MPa,", r.stress * 1e-6);
  if (std::isfinite(r.strain)) line += fmt::format(" strain {:.4g},", r.strain);
  line += fmt::format(" cracks {:.0f}", r.cracks);
  return line;
}

/// Prints progress lines on standard error (see the header).
class RunProgress {
 public:
  /// @param on false: print nothing
  /// @param terminal redraw in place (by default: when standard error is a terminal)
  RunProgress(bool on, std::string test, bool terminal = isatty(2) != 0)
      : on_(on), terminal_(terminal), test_(std::move(test)) {}
  RunProgress(const RunProgress&) = delete;
  RunProgress& operator=(const RunProgress&) = delete;
  ~RunProgress() { finish(); }

  /// Seconds since the cycling started.
  double elapsed() const { return seconds(clock::now() - start_); }

  /// A new reading: printed when its interval has passed since the last line.
  void update(const ProgressReading& r) {
    if (!on_) return;
    const auto now = clock::now();
    const double since = seconds(now - last_);
    if (since < (terminal_ ? 0.25 : 5.0)) return;
    const double rate = since > 0 ? (r.cycle - last_cycle_) / since : NAN;
    last_ = now;
    last_cycle_ = r.cycle;
    const std::string line = progress_line(test_, r, rate);
    if (terminal_)
      std::cerr << "\r\x1b[K" << line << std::flush;
    else
      std::cerr << line << "\n" << std::flush;
    drawn_ = true;
  }

  /// Ends the in-place line (once).
  void finish() {
    if (on_ && terminal_ && drawn_) std::cerr << "\n" << std::flush;
    drawn_ = false;
  }

 private:
  using clock = std::chrono::steady_clock;
  static double seconds(clock::duration d) { return std::chrono::duration<double>(d).count(); }
  bool on_;
  bool terminal_;
  std::string test_;
  clock::time_point start_ = clock::now();
  clock::time_point last_ = start_;
  double last_cycle_ = 0;
  bool drawn_ = false;
};

}  // namespace gbm::apps
