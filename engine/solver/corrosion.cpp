/// @file corrosion.cpp
/// Stress corrosion over a model's sub-contacts: thresholds, rates, strength loss and the next
/// failure (corrosion.hpp).

#include "engine/solver/corrosion.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

#include "engine/core/diagnostics.hpp"

namespace gbm::solver {

void check_setting(std::vector<Diagnostic>& d, bool ok, const std::string& key, double value,
                   const std::string& unit, const std::string& range, const std::string& message) {
  if (ok) return;
  std::ostringstream v;
  v << value;
  d.push_back(Diagnostic{"", 0, 0, key, v.str(), unit, range, message});
}

namespace {

bool intact(const model::Model& m, std::uint32_t i) {
  return m.contacts.state[i] == model::ContactState::intact;
}

}  // namespace

Corrosion::Corrosion(const model::Model& m, const CorrosionSpec& spec) : spec_(spec) {
  std::vector<Diagnostic> d;
  namespace b = corrosion_bounds;
  const kernels::CorrosionEnvironment& e = spec.environment;
  check(d, b::temperature, e.temperature);
  check(d, b::reference_temperature, e.reference_temperature);
  check(d, b::activation_energy, e.activation_energy);
  check(d, b::surface_term, e.surface_term);
  check(d, b::humidity, e.humidity);
  check(d, b::reference_humidity, e.reference_humidity);
  check(d, b::humidity_order, e.humidity_order);
  check(d, b::prefactor, e.prefactor_tension);
  check(d, b::prefactor, e.prefactor_shear);
  check(d, b::activation_volume, e.activation_volume_tension);
  check(d, b::activation_volume, e.activation_volume_shear);
  if (!d.empty()) throw InputError(std::move(d));
  // The law the sub-contacts corrode by: at the scene's temperature and humidity.
  spec_.law = kernels::law_at(spec.law, e);
  const kernels::CorrosionLaw& l = spec_.law;
  check(d, b::b1_tension, l.b1_tension);
  check(d, b::b1_shear, l.b1_shear);
  check(d, b::b2_tension, l.b2_tension);
  check(d, b::b2_shear, l.b2_shear);
  check(d, b::threshold_fraction, spec.threshold_fraction);
  check(d, b::threshold_tension, spec.threshold_tension);
  check(d, b::threshold_shear, spec.threshold_shear);
  const bool of_peak = spec.threshold_of == ThresholdOf::peak;
  check_setting(d, !of_peak || (spec.peak_strength > 0 && std::isfinite(spec.peak_strength)),
                "corrosion.threshold_of", spec.peak_strength, "pressure (Pa)",
                "a peak strength > 0 (protocol.ucs)",
                "a threshold of the peak strength needs the specimen's UCS");
  if (!d.empty()) throw InputError(std::move(d));
  const double peak = spec.threshold_fraction * spec.peak_strength;
  const std::size_t n = m.contacts.size();
  s0_tension_.resize(n);
  s0_shear_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    s0_tension_[i] = spec.threshold_tension > 0 ? spec.threshold_tension
                     : of_peak                  ? peak
                               : spec.threshold_fraction * m.contacts.tensile_strength0[i];
    s0_shear_[i] = spec.threshold_shear > 0 ? spec.threshold_shear
                   : of_peak                ? peak
                                            : spec.threshold_fraction * m.contacts.cohesion0[i];
  }
  // A threshold at or above every strength keeps its mode idle (0.4 of the peak strength leaves
  // the tensile mode idle, for one); a spec with rates in which no mode can ever corrode is
  // refused.
  const auto& c = m.contacts;
  bool can_corrode = false;
  double t_max = 0, c_max = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (c.state[i] != model::ContactState::intact) continue;
    t_max = std::max(t_max, c.tensile_strength0[i]);
    c_max = std::max(c_max, c.cohesion0[i]);
    can_corrode = can_corrode || (l.b1_tension > 0 && s0_tension_[i] < c.tensile_strength0[i]) ||
                  (l.b1_shear > 0 && s0_shear_[i] < c.cohesion0[i]);
  }
  const bool rates = l.b1_tension > 0 || l.b1_shear > 0;
  check_setting(d, !rates || n == 0 || can_corrode,
                spec.threshold_tension > 0 ? "corrosion.threshold_tension"
                : spec.threshold_shear > 0 ? "corrosion.threshold_shear"
                : of_peak                  ? "corrosion.threshold_of"
                                           : "corrosion.threshold_fraction",
                spec.threshold_tension > 0 ? spec.threshold_tension
                : spec.threshold_shear > 0 ? spec.threshold_shear
                : of_peak                  ? peak
                                           : spec.threshold_fraction,
                spec.threshold_tension > 0 || spec.threshold_shear > 0 || of_peak ? "pressure (Pa)"
                                                                                  : "dimensionless",
                "below the largest tensile strength (" + std::to_string(t_max) +
                    " Pa) or cohesion (" + std::to_string(c_max) + " Pa)",
                "a threshold above every strength in both modes: nothing can corrode");
  if (!d.empty()) throw InputError(std::move(d));
}

kernels::ReactionStress Corrosion::reaction(const model::Model& m, std::size_t i) {
  const auto& c = m.contacts;
  const double shear = std::sqrt(c.tx[i] * c.tx[i] + c.ty[i] * c.ty[i] + c.tz[i] * c.tz[i]);
  return kernels::reaction_stress(c.sn[i], shear, c.tan_friction[i]);
}

void Corrosion::rates(const model::Model& m, std::span<double> rate) const {
  const auto n = static_cast<std::uint32_t>(m.contacts.size());
  for (std::uint32_t i = 0; i < n; ++i) {
    rate[i] = intact(m, i) ? kernels::degradation_rate(spec_.law, reaction(m, i), s0_tension_[i],
                                                       s0_shear_[i])
                           : 0.0;
  }
}

void Corrosion::apply(model::Model& m, std::span<const double> rate, double dt) {
  kernels::corrode(m.contacts.tensile_strength, m.contacts.cohesion, rate, dt);
}

void Corrosion::failure_times(const model::Model& m, std::span<const double> rate,
                              std::span<double> time) const {
  const auto& c = m.contacts;
  for (std::size_t i = 0; i < c.size(); ++i) {
    time[i] = intact(m, static_cast<std::uint32_t>(i)) && rate[i] > 0.0
                  ? kernels::time_to_failure(reaction(m, i), c.tensile_strength[i], c.cohesion[i],
                                             rate[i])
                  : std::numeric_limits<double>::infinity();
  }
}

NextFailure Corrosion::next_failure(const model::Model& m, std::span<const double> rate) const {
  std::vector<double> time(m.contacts.size());
  failure_times(m, rate, time);
  NextFailure next;
  for (std::size_t i = 0; i < time.size(); ++i)
    if (time[i] < next.time) next = {static_cast<std::uint32_t>(i), time[i]};
  return next;
}

}  // namespace gbm::solver
