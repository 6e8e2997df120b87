#pragma once
/// @file corrosion.hpp
/// Stress corrosion over a model's sub-contacts (docs/corrosion.md): the degradation law of
/// kernels/corrosion.hpp applied to every intact sub-contact from the stresses the model holds.
/// The time integrators (adaptive and event) are built on these three operations: the rates from
/// the last equilibrium's stresses, the strengths lowered over a step of real time, and the
/// earliest time at which a falling strength meets its stress.
///
/// Only intact (bonded) sub-contacts corrode; broken and unbonded ones have no strength to lose
/// and get rate 0. The thresholds are fixed per sub-contact when the Corrosion is made: a
/// fraction of its initial strength in each mode (T0 for tension, c0 for shear), or absolute
/// stresses.

#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "engine/core/diagnostics.hpp"

#include "engine/model/model.hpp"
#include "engine/solver/corrosion_spec.hpp"
#include "kernels/corrosion.hpp"

namespace gbm::solver {

/// Adds a Diagnostic for a setting `key` (value printed as written by <<) unless `ok`: the check
/// of the corrosion and creep settings.
void check_setting(std::vector<Diagnostic>& d, bool ok, const std::string& key, double value,
                   const std::string& unit, const std::string& range, const std::string& message);

/// The earliest failure by corrosion: which sub-contact, and after how long (s).
struct NextFailure {
  std::uint32_t sub_contact = model::invalid_id;  ///< invalid_id: none is corroding
  double time = std::numeric_limits<double>::infinity();
};

class Corrosion {
 public:
  /// Fixes the thresholds from the model's initial strengths. @throws InputError for a negative
  /// B1, a non-finite B2 or threshold, or a fraction outside [0, 1], naming the key.
  Corrosion(const model::Model& m, const CorrosionSpec& spec);

  /// v_D (Pa/s) of every sub-contact from the model's current stresses; 0 where not intact.
  /// `rate` has one entry per sub-contact.
  void rates(const model::Model& m, std::span<double> rate) const;
  /// Lowers T and c of every sub-contact by rate x dt (never below 0).
  static void apply(model::Model& m, std::span<const double> rate, double dt);
  /// The time (s) after which each sub-contact's falling strengths meet its stresses at these
  /// rates (kernels::time_to_failure); infinite where it is not intact or does not corrode.
  void failure_times(const model::Model& m, std::span<const double> rate,
                     std::span<double> time) const;
  /// The same two at the sub-contacts `ids` only (the others' entries are left as they are):
  /// across ranks, those a rank keeps current while it cycles (Solver::own_sub_contacts).
  void rates(const model::Model& m, std::span<const std::uint32_t> ids,
             std::span<double> rate) const;
  void failure_times(const model::Model& m, std::span<const std::uint32_t> ids,
                     std::span<const double> rate, std::span<double> time) const;
  /// The intact sub-contact whose falling strength meets its stress first, at these rates; ties
  /// go to the lowest id.
  NextFailure next_failure(const model::Model& m, std::span<const double> rate) const;

  /// The reaction-site stresses of sub-contact i from the model's held stresses.
  static kernels::ReactionStress reaction(const model::Model& m, std::size_t i);

  double threshold_tension(std::uint32_t i) const { return s0_tension_[i]; }
  double threshold_shear(std::uint32_t i) const { return s0_shear_[i]; }
  const CorrosionSpec& spec() const { return spec_; }
  /// The law sub-contact i corrodes by: its kind's (a mineral pair's interface, or the
  /// intragranular sub-contacts of a specimen of sub-grains) where some kind gives constants of
  /// its own, the spec's (at its environment) otherwise.
  const kernels::CorrosionLaw& law_of(std::size_t i) const {
    return i < law_index_.size() ? laws_[law_index_[i]] : spec_.law;
  }

 private:
  /// v_D of sub-contact i, and the time its strengths meet its stresses at `rate`: the rules of
  /// both forms of rates and failure_times.
  double rate_of(const model::Model& m, std::uint32_t i) const;
  static double failure_time_of(const model::Model& m, double rate, std::uint32_t i);

  CorrosionSpec spec_;
  std::vector<double> s0_tension_, s0_shear_;
  /// A mineral specimen's laws, one per interface, and each sub-contact's (empty when every
  /// sub-contact corrodes by spec_.law).
  std::vector<kernels::CorrosionLaw> laws_;
  std::vector<std::uint8_t> law_index_;
};

}  // namespace gbm::solver
