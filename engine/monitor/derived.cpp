/// @file derived.cpp
/// Peak, moduli and Poisson's ratio from a compression series.

#include "engine/monitor/derived.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <vector>

namespace gbm::monitor {

namespace {

/// Linear interpolation of `y` at the first record (before `end`) where stress reaches `level`.
std::optional<double> at_level(std::span<const double> stress, std::span<const double> y,
                               double level, std::size_t end) {
  for (std::size_t i = 1; i <= end && i < stress.size(); ++i) {
    if (stress[i] >= level && stress[i - 1] < level) {
      const double t = (level - stress[i - 1]) / (stress[i] - stress[i - 1]);
      return y[i - 1] + t * (y[i] - y[i - 1]);
    }
  }
  if (!stress.empty() && stress[0] >= level) return y[0];
  return std::nullopt;
}

}  // namespace

CompressionProperties compression_properties(std::span<const double> stress,
                                             std::span<const double> axial,
                                             std::span<const double> lateral) {
  CompressionProperties r;
  const std::size_t n = std::min({stress.size(), axial.size(), lateral.size()});
  if (n < 2) return r;
  stress = stress.first(n);
  axial = axial.first(n);
  lateral = lateral.first(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (std::isfinite(stress[i]) && stress[i] > r.peak) {
      r.peak = stress[i];
      r.peak_index = i;
    }
  }
  r.strain_at_peak = axial[r.peak_index];
  if (!(r.peak > 0)) return r;
  const auto a20 = at_level(stress, axial, 0.2 * r.peak, r.peak_index);
  const auto a50 = at_level(stress, axial, 0.5 * r.peak, r.peak_index);
  const auto l20 = at_level(stress, lateral, 0.2 * r.peak, r.peak_index);
  const auto l50 = at_level(stress, lateral, 0.5 * r.peak, r.peak_index);
  if (!a20 || !a50 || !(*a50 > *a20)) return r;
  r.young_secant = 0.3 * r.peak / (*a50 - *a20);
  r.poisson = -(*l50 - *l20) / (*a50 - *a20);
  // Tangent: least squares over [0.4, 0.6] peak before the peak.
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  std::size_t count = 0;
  for (std::size_t i = 0; i <= r.peak_index; ++i) {
    if (stress[i] >= 0.4 * r.peak && stress[i] <= 0.6 * r.peak) {
      sx += axial[i];
      sy += stress[i];
      sxx += axial[i] * axial[i];
      sxy += axial[i] * stress[i];
      ++count;
    }
  }
  const double c = static_cast<double>(count);
  const double denominator = c * sxx - sx * sx;
  if (count >= 3 && denominator > 0) {
    r.young_tangent = (c * sxy - sx * sy) / denominator;
  } else {
    const auto a40 = at_level(stress, axial, 0.4 * r.peak, r.peak_index);
    const auto a60 = at_level(stress, axial, 0.6 * r.peak, r.peak_index);
    if (a40 && a60 && *a60 > *a40) r.young_tangent = 0.2 * r.peak / (*a60 - *a40);
  }
  r.valid = true;
  return r;
}

bool past_peak(std::span<const double> stress, double fraction) {
  if (stress.empty()) return false;
  double peak = 0;
  for (const double s : stress) peak = std::max(peak, s);
  return peak > 0 && stress.back() < fraction * peak;
}

double value_at(std::span<const double> time, std::span<const double> values, double x) {
  const std::size_t n = std::min(time.size(), values.size());
  if (n == 0) return 0.0;
  const std::size_t j = static_cast<std::size_t>(
      std::upper_bound(time.begin(), time.begin() + static_cast<std::ptrdiff_t>(n), x) -
      time.begin());
  if (j == 0) return values[0];
  if (j >= n) return values[n - 1];
  const double t0 = time[j - 1], t1 = time[j];
  return t1 > t0 ? values[j - 1] + (values[j] - values[j - 1]) * (x - t0) / (t1 - t0) : values[j];
}

CrackFront crack_front(std::span<const double> break_times, std::size_t intact,
                       double time_to_failure) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> t(break_times.begin(), break_times.end());
  std::sort(t.begin(), t.end());
  // The k-th breakage, k = ceil(tenths x intact / 10) in integers.
  const auto at = [&](std::size_t tenths) {
    const std::size_t k = (tenths * intact + 9) / 10;
    return k >= 1 && k <= t.size() ? t[k - 1] : nan;
  };
  CrackFront f;
  f.t10 = at(1);
  f.t90 = at(9);
  if (time_to_failure > 0 && std::isfinite(f.t10) && std::isfinite(f.t90))
    f.spread = (f.t90 - f.t10) / time_to_failure;
  return f;
}

CreepCurve creep_curve(std::span<const double> time, std::span<const double> strain, double end,
                       std::size_t windows, double band) {
  CreepCurve c;
  const std::size_t n = std::min(time.size(), strain.size());
  if (n < 2 || !(end > 0) || windows == 0) return c;
  const auto strain_at = [&](double x) { return value_at(time, strain, x); };
  // The mean rate over the middle 80 % of the curve, and the creep before the runaway.
  c.mean_rate = (strain_at(0.9 * end) - strain_at(0.1 * end)) / (0.8 * end);
  c.creep_strain = strain_at(runaway_fraction * end) - strain[0];
  const double length = end / static_cast<double>(windows);
  const double last = time[n - 1];
  std::vector<double> x, y;
  for (std::size_t k = 0; k < windows; ++k) {
    const double a = static_cast<double>(k) * length, b = a + length;
    if (b > last * (1 + 1e-12)) break;
    x.assign({a});
    y.assign({strain_at(a)});
    for (std::size_t i = 0; i < n; ++i) {
      if (time[i] > a && time[i] < b) {
        x.push_back(time[i]);
        y.push_back(strain[i]);
      }
    }
    x.push_back(b);
    y.push_back(strain_at(b));
    // Least squares about the means (times and strains relative to the window's start, for
    // accuracy: a constant strain has a slope of exactly 0).
    const double m = static_cast<double>(x.size());
    const double y0 = y[0];
    for (double& v : y) v -= y0;
    double sx = 0, sy = 0;
    for (std::size_t i = 0; i < x.size(); ++i) {
      sx += x[i] - a;
      sy += y[i];
    }
    const double mx = sx / m, my = sy / m;
    double sxx = 0, sxy = 0;
    for (std::size_t i = 0; i < x.size(); ++i) {
      sxx += (x[i] - a - mx) * (x[i] - a - mx);
      sxy += (x[i] - a - mx) * (y[i] - my);
    }
    const double slope = sxy / sxx;
    double error = 0;
    if (x.size() > 2) {
      double ssr = 0;
      for (std::size_t i = 0; i < x.size(); ++i) {
        const double r = y[i] - my - slope * (x[i] - a - mx);
        ssr += r * r;
      }
      error = std::sqrt(ssr / (m - 2) / sxx);
    }
    c.window_start.push_back(a);
    c.window_rate.push_back(slope);
    c.window_error.push_back(error);
  }
  const std::vector<double>& w = c.window_rate;
  c.windows = w.size();
  // The minimum over the windows whose rate stands clear of its error (rate > 2 errors); over
  // every positive one when none does.
  const auto smallest = [&](bool significant) {
    std::size_t at = w.size();
    for (std::size_t k = 0; k < w.size(); ++k) {
      if (!(w[k] > 0) || (significant && !(w[k] > 2 * c.window_error[k]))) continue;
      if (at == w.size() || w[k] < w[at]) at = k;
    }
    return at;
  };
  std::size_t at = smallest(true);
  if (at == w.size()) at = smallest(false);
  if (at == w.size()) return c;
  c.valid = true;
  c.min_rate = w[at];
  c.min_rate_error = c.window_error[at];
  c.min_rate_time = c.window_start[at];
  c.initial_rate = w[0];
  const double limit = band * c.min_rate;
  std::size_t first = at;
  for (std::size_t k = 0; k <= at; ++k) {
    if (w[k] <= limit) {
      first = k;
      break;
    }
  }
  std::size_t final = at;
  for (std::size_t k = at; k < w.size(); ++k)
    if (w[k] <= limit) final = k;
  c.primary_end = c.window_start[first];
  c.tertiary_start = final + 1 < w.size() ? c.window_start[final + 1] : end;
  return c;
}

DilatancyOnset dilatancy_onset(std::span<const double> stress, std::span<const double> volumetric,
                               std::size_t peak_index) {
  DilatancyOnset d;
  const std::size_t n = std::min({stress.size(), volumetric.size(), peak_index + 1});
  for (std::size_t i = 0; i < n; ++i) {
    if (!d.valid || volumetric[i] > d.volumetric_strain) {
      d.valid = true;
      d.index = i;
      d.volumetric_strain = volumetric[i];
      d.stress = stress[i];
    }
  }
  return d;
}

namespace {

/// Least squares y = a + b x: a, b and r^2; false for fewer than two distinct x.
bool line_fit(std::span<const double> x, std::span<const double> y, double& a, double& b,
              double& r2) {
  const std::size_t n = std::min(x.size(), y.size());
  if (n < 2) return false;
  double mx = 0, my = 0;
  for (std::size_t i = 0; i < n; ++i) mx += x[i], my += y[i];
  mx /= static_cast<double>(n);
  my /= static_cast<double>(n);
  double sxx = 0, sxy = 0, syy = 0;
  for (std::size_t i = 0; i < n; ++i) {
    sxx += (x[i] - mx) * (x[i] - mx);
    sxy += (x[i] - mx) * (y[i] - my);
    syy += (y[i] - my) * (y[i] - my);
  }
  if (!(sxx > 0)) return false;
  b = sxy / sxx;
  a = my - b * mx;
  r2 = syy > 0 ? sxy * sxy / (sxx * syy) : 1.0;
  return true;
}

}  // namespace

MohrCoulombFit mohr_coulomb_fit(std::span<const double> sigma3, std::span<const double> sigma1) {
  MohrCoulombFit f;
  if (!line_fit(sigma3, sigma1, f.ucs, f.slope, f.r2) || !(f.slope > 1.0)) return f;
  f.friction_angle = std::asin((f.slope - 1.0) / (f.slope + 1.0));
  f.cohesion = f.ucs / (2.0 * std::sqrt(f.slope));
  f.valid = true;
  return f;
}

HoekBrownFit hoek_brown_fit(std::span<const double> sigma3, std::span<const double> sigma1) {
  HoekBrownFit f;
  const std::size_t n = std::min(sigma3.size(), sigma1.size());
  std::vector<double> y(n);
  for (std::size_t i = 0; i < n; ++i) y[i] = (sigma1[i] - sigma3[i]) * (sigma1[i] - sigma3[i]);
  double a = 0, b = 0;
  if (!line_fit(sigma3.first(n), y, a, b, f.r2) || !(a > 0) || !(b > 0)) return f;
  f.ucs = std::sqrt(a);
  f.m_i = b / f.ucs;
  f.valid = true;
  return f;
}

}  // namespace gbm::monitor
