/// @file morphology.cpp
/// Morphology statistics of grains and their distance to Neper-style log-normal targets.

#include <algorithm>
#include <cmath>
#include <numeric>

#include "engine/geometry/tessellation.hpp"

namespace gbm::geometry {

namespace {

/// CDF of a log-normal variable given by the arithmetic mean and standard deviation of the variable
/// itself: sigma^2 = ln(1 + s^2 / m^2), mu = ln m - sigma^2 / 2.
double lognormal_cdf(double x, double mean, double sd) {
  if (x <= 0) return 0.0;
  if (sd <= 0) return x < mean ? 0.0 : 1.0;
  const double sigma2 = std::log1p(sd * sd / (mean * mean));
  const double mu = std::log(mean) - 0.5 * sigma2;
  return 0.5 * std::erfc(-(std::log(x) - mu) / std::sqrt(2.0 * sigma2));
}

/// Kolmogorov-Smirnov distance between the sample and the log-normal CDF.
double ks_distance(std::vector<double> sample, double mean, double sd) {
  if (sample.empty()) return 1.0;
  std::sort(sample.begin(), sample.end());
  const double n = static_cast<double>(sample.size());
  double d = 0.0;
  for (std::size_t i = 0; i < sample.size(); ++i) {
    const double f = lognormal_cdf(sample[i], mean, sd);
    d = std::max({d, f - static_cast<double>(i) / n, static_cast<double>(i + 1) / n - f});
  }
  return d;
}

void mean_sd(const std::vector<double>& x, double& mean, double& sd) {
  mean = 0.0;
  sd = 0.0;
  if (x.empty()) return;
  mean = std::accumulate(x.begin(), x.end(), 0.0) / static_cast<double>(x.size());
  double sum = 0.0;
  for (double v : x) sum += (v - mean) * (v - mean);
  sd = x.size() > 1 ? std::sqrt(sum / static_cast<double>(x.size() - 1)) : 0.0;
}

}  // namespace

MorphologyStats morphology_stats(const GrainGeometry& g, const MorphologySpec& target) {
  MorphologyStats s;
  std::vector<double> diameq;
  std::vector<double> sphericity;
  for (std::size_t i = 0; i < g.diameq.size(); ++i) {
    if (g.volume.empty() || g.volume[i] > 0) {
      diameq.push_back(g.diameq[i]);
      sphericity.push_back(g.sphericity[i]);
    }
  }
  double dmean = 0;
  double dsd = 0;
  mean_sd(diameq, dmean, dsd);
  s.diameq_mean = dmean;
  s.diameq_sd = dmean > 0 ? dsd / dmean : 0.0;
  mean_sd(sphericity, s.sphericity_mean, s.sphericity_sd);
  std::vector<double> relative(diameq.size());
  for (std::size_t i = 0; i < diameq.size(); ++i) relative[i] = dmean > 0 ? diameq[i] / dmean : 0.0;
  std::vector<double> roundness(sphericity.size());
  for (std::size_t i = 0; i < sphericity.size(); ++i) roundness[i] = 1.0 - sphericity[i];
  s.ks_diameq = ks_distance(relative, target.diameq_mean, target.diameq_sd);
  s.ks_roundness = ks_distance(roundness, target.roundness_mean, target.roundness_sd);
  return s;
}

}  // namespace gbm::geometry
