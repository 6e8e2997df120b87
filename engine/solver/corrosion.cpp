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
  // Kinds of interface with corrosion constants of their own (a mineral specimen's interfaces,
  // the intragranular sub-contacts of a specimen of sub-grains): each corrodes by its own law, at
  // the same temperature and humidity (the reference form only: the activation form gives the
  // quantities themselves, not constants at a reference). Kind k < interfaces is a mineral pair
  // (one kind, [material.contact], without minerals); the last, with sub-grains, intragranular.
  const model::Minerals& minerals = m.material.minerals;
  std::vector<model::Interface> kinds =
      m.has_minerals() ? minerals.interfaces
                       : std::vector<model::Interface>{model::interface_of(m.material.contact)};
  const std::size_t intra_kind = kinds.size();
  if (m.has_subgrains())
    kinds.push_back(m.material.intragranular.value_or(model::interface_of(m.material.contact)));
  bool own = false;
  for (const model::Interface& f : kinds) own = own || f.own_corrosion();
  const std::string kind_key = m.material.intragranular && m.material.intragranular->own_corrosion()
                                   ? "material.intragranular"
                                   : "minerals.interface";
  check_setting(d, !(own && e.activation), kind_key, 1.0, "",
                "corrosion constants per interface in the reference form only",
                "an interface's own B1 and B2 are constants at the reference temperature and "
                "humidity; the activation form gives none");
  if (!d.empty()) throw InputError(std::move(d));
  if (own) {
    for (std::size_t k = 0; k < kinds.size(); ++k) {
      const model::Interface& f = kinds[k];
      kernels::CorrosionLaw ref = spec.law;
      ref.b1_tension = f.b1_tension.value_or(ref.b1_tension);
      ref.b2_tension = f.b2_tension.value_or(ref.b2_tension);
      ref.b1_shear = f.b1_shear.value_or(ref.b1_shear);
      ref.b2_shear = f.b2_shear.value_or(ref.b2_shear);
      const kernels::CorrosionLaw at = kernels::law_at(ref, e);
      const std::string key = k == intra_kind ? std::string("material.intragranular.")
                                              : "minerals.interface[" + std::to_string(k) + "].";
      check(d, b::b1_tension, at.b1_tension, key + "b1_tension");
      check(d, b::b1_shear, at.b1_shear, key + "b1_shear");
      check(d, b::b2_tension, at.b2_tension, key + "b2_tension");
      check(d, b::b2_shear, at.b2_shear, key + "b2_shear");
      laws_.push_back(at);
    }
    if (!d.empty()) throw InputError(std::move(d));
    law_index_.resize(m.contacts.size());
    for (std::size_t i = 0; i < m.contacts.size(); ++i)
      law_index_[i] =
          static_cast<std::uint8_t>(m.intragranular(i) ? intra_kind : m.contact_interface(i));
  }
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
    const kernels::CorrosionLaw& li = law_of(i);
    can_corrode = can_corrode || (li.b1_tension > 0 && s0_tension_[i] < c.tensile_strength0[i]) ||
                  (li.b1_shear > 0 && s0_shear_[i] < c.cohesion0[i]);
  }
  bool rates = l.b1_tension > 0 || l.b1_shear > 0;
  for (const kernels::CorrosionLaw& li : laws_)
    rates = rates || li.b1_tension > 0 || li.b1_shear > 0;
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

double Corrosion::rate_of(const model::Model& m, std::uint32_t i) const {
  return intact(m, i)
             ? kernels::degradation_rate(law_of(i), reaction(m, i), s0_tension_[i], s0_shear_[i])
             : 0.0;
}

double Corrosion::failure_time_of(const model::Model& m, double rate, std::uint32_t i) {
  const auto& c = m.contacts;
  return intact(m, i) && rate > 0.0
             ? kernels::time_to_failure(reaction(m, i), c.tensile_strength[i], c.cohesion[i], rate)
             : std::numeric_limits<double>::infinity();
}

void Corrosion::rates(const model::Model& m, std::span<double> rate) const {
  const auto n = static_cast<std::uint32_t>(m.contacts.size());
  for (std::uint32_t i = 0; i < n; ++i) rate[i] = rate_of(m, i);
}

void Corrosion::rates(const model::Model& m, std::span<const std::uint32_t> ids,
                      std::span<double> rate) const {
  for (const std::uint32_t i : ids) rate[i] = rate_of(m, i);
}

void Corrosion::apply(model::Model& m, std::span<const double> rate, double dt) {
  kernels::corrode(m.contacts.tensile_strength, m.contacts.cohesion, rate, dt);
}

void Corrosion::failure_times(const model::Model& m, std::span<const double> rate,
                              std::span<double> time) const {
  const auto n = static_cast<std::uint32_t>(m.contacts.size());
  for (std::uint32_t i = 0; i < n; ++i) time[i] = failure_time_of(m, rate[i], i);
}

void Corrosion::failure_times(const model::Model& m, std::span<const std::uint32_t> ids,
                              std::span<const double> rate, std::span<double> time) const {
  for (const std::uint32_t i : ids) time[i] = failure_time_of(m, rate[i], i);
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
