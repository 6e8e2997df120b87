#pragma once
/// @file cracks.hpp
/// The crack catalogue: every broken sub-contact with its cycle, time, mode, position, normal and
/// area, in the order of failure; counts of tensile and shear cracks; the damage of the paper's
/// Eq. 3, D = cracks so far / cracks at the end.
///
/// A crack's position is the mid-point of its sub-contact's two sides (A's grid point and B's
/// weighted point) when the catalogue picks it up, at the first update after the failure. Units:
/// SI.

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "engine/model/model.hpp"

namespace gbm {
struct StateBag;
}

namespace gbm::monitor {

struct Crack {
  std::uint32_t sub_contact = 0;
  std::int64_t cycle = 0;
  double time = 0;       ///< mechanical time (s)
  double real_time = 0;  ///< real (corrosion) time (s); 0 in a test without a creep clock
  model::ContactState mode = model::ContactState::broken_tension;
  std::array<double, 3> position{};  ///< (m)
  std::array<double, 3> normal{};    ///< unit normal, A to B
  double area = 0;                   ///< (m2)
  double axial_strain = 0;           ///< the test's strain when it was catalogued
};

class CrackCatalogue {
 public:
  /// Adds the sub-contacts that failed since the last update, ordered by failure cycle, then id.
  /// @return the number added.
  std::size_t update(const model::Model& m, double axial_strain);
  const std::vector<Crack>& cracks() const { return cracks_; }
  std::size_t tensile() const { return tensile_; }
  std::size_t shear() const { return shear_; }
  std::size_t size() const { return cracks_.size(); }
  /// The catalogue for a checkpoint, under `prefix`.
  void save_state(StateBag& b, const std::string& prefix) const;
  void load_state(const StateBag& b, const std::string& prefix);

 private:
  std::vector<Crack> cracks_;
  std::vector<std::uint8_t> seen_;
  std::size_t tensile_ = 0;
  std::size_t shear_ = 0;
};

/// The cracks of one kind of interface: how many of its sub-contacts there are and how many
/// broke in tension and in shear.
struct InterfaceCracks {
  std::size_t sub_contacts = 0;
  std::size_t tensile = 0;
  std::size_t shear = 0;
};

/// The model's cracks by interface (model::interface_index of the two grains' minerals), over its
/// bonded sub-contacts (search-made ones, which start unbonded, are left out). One entry in a
/// specimen without minerals.
std::vector<InterfaceCracks> cracks_by_interface(const model::Model& m);

/// Where a crack lies in a specimen of sub-grains.
enum class CrackKind : std::uint8_t {
  intergranular = 0,  ///< on a grain boundary (every crack of a specimen without sub-grains)
  intragranular = 1,  ///< between two sub-grains of one grain, in a grain still whole
  transgranular = 2,  ///< between sub-grains of a grain that the cracks have cut through
};

/// The cracks by kind, and how many grains the cracks cut through. The intragranular counts
/// include the transgranular cracks (a subset of them).
struct CrackKinds {
  std::size_t intergranular_tensile = 0, intergranular_shear = 0;
  std::size_t intragranular_tensile = 0, intragranular_shear = 0;
  std::size_t transgranular = 0;  ///< intragranular cracks of the grains cut through
  std::size_t grains_cut = 0;     ///< grains whose sub-grains the cracks part into pieces
  std::size_t intragranular_sub_contacts = 0;  ///< bonded intragranular sub-contacts in all
  /// Each sub-contact's kind (CrackKind as a number) where it is broken, 255 where intact or
  /// made by contact search.
  std::vector<std::uint8_t> kind;
};

/// The kinds of the model's cracks. A grain is cut through when its sub-grains, joined by their
/// intact intragranular sub-contacts, fall into more than one piece; its broken intragranular
/// sub-contacts between two pieces are then transgranular (a crack path that crosses the grain
/// from boundary to boundary), the rest intragranular. Search-made sub-contacts (never bonded)
/// are left out.
CrackKinds crack_kinds(const model::Model& m);
/// The same with only `cracks` broken (a catalogue's first cracks: the state of a snapshot).
CrackKinds crack_kinds(const model::Model& m, std::span<const Crack> cracks);

/// Mid-point (m) of sub-contact i's two sides: A's grid point and B's weighted point.
std::array<double, 3> contact_midpoint(const model::Model& m, std::size_t i);

/// Damage D (Eq. 3) after each of `counts` (cumulative crack counts), relative to the last one:
/// D_i = counts_i / counts_last; all zero when no crack formed.
std::vector<double> damage(std::span<const double> counts);

/// Three vertices (m) of an equilateral triangle of the crack's area in its plane, centred on its
/// position: how a crack is drawn.
std::array<double, 9> crack_triangle(const Crack& c);

}  // namespace gbm::monitor
