#pragma once
/// @file model.hpp
/// The mechanical model in structure-of-arrays layout: grid points, zones, sub-contacts, grains.
///
/// DATA LAYOUT
/// - Every per-item quantity is its own contiguous std::vector, indexed by a 32-bit id; all columns
///   of a store have the same length (`consistent()` checks it).
/// - Grid points of a grain are contiguous, and so are its zones (GrainStore offsets), so a pass
/// over
///   grains writes only its own grid points.
/// - A sub-contact couples one grid point `a` on side A to up to three grid points b0..b2 on side B
///   with weights w0..w2 (summing to 1; a bonded node-to-node pair has b0 = twin, w0 = 1 and
///   b1 = b2 = invalid_id, w1 = w2 = 0). Its unit normal points from A to B.
/// - Gather lists (CSR, fixed order) take sub-contact forces to grid points without atomics:
///   point_contact_offsets[p] .. [p + 1] index point_contacts, each entry a sub-contact id times 4
///   plus the slot (0 = side A, 1..3 = b0..b2).
/// Units: SI (m, kg, s, Pa, N). Continuum stress tension-positive; contact normal stress sn
/// compression-positive.

#include <array>
#include <cstdint>
#include <limits>
#include <vector>

#include "engine/geometry/zoning.hpp"
#include "engine/model/material.hpp"
#include "kernels/contact_law.hpp"

namespace gbm::model {

inline constexpr std::uint32_t invalid_id = std::numeric_limits<std::uint32_t>::max();

/// State of a sub-contact (intact, broken_tension, broken_shear, unbonded): the contact law's.
using ContactState = kernels::ContactState;

struct GridPointStore {
  std::vector<double> x, y, z;         ///< current position (m)
  std::vector<double> x0, y0, z0;      ///< initial position (m)
  std::vector<double> vx, vy, vz;      ///< velocity at t - dt/2 (m/s)
  std::vector<double> fx, fy, fz;      ///< unbalanced force of the last cycle (N)
  std::vector<double> mass;            ///< inertial mass (kg): real or scaled
  std::vector<std::uint32_t> grain;    ///< owning grain
  std::vector<std::uint8_t> boundary;  ///< bit (1 << geometry::Boundary) per boundary tag
  std::size_t size() const { return x.size(); }
};

struct ZoneStore {
  std::vector<std::uint32_t> n0, n1, n2, n3;         ///< grid points, positively oriented
  std::vector<double> sxx, syy, szz, sxy, syz, szx;  ///< stress (Pa), tension positive
  std::vector<double> volume0;                       ///< initial volume (m3)
  std::vector<std::uint32_t> grain;
  std::size_t size() const { return n0.size(); }
};

struct SubContactStore {
  std::vector<std::uint32_t> a;           ///< grid point on side A
  std::vector<std::uint32_t> b0, b1, b2;  ///< grid points on side B (invalid_id when unused)
  std::vector<double> w0, w1, w2;         ///< weights on side B, summing to 1
  std::vector<double> area;               ///< (m2)
  /// Unit normal from A to B: for a sub-contact of a shared face (face != invalid_id) the face's
  /// normal when the model was built (the current one is ContactFaceStore::nx..nz, see
  /// Model::contact_normal); for a search-made one the current normal.
  std::vector<double> nx, ny, nz;
  std::vector<double> sn;          ///< normal stress (Pa), compression positive
  std::vector<double> tx, ty, tz;  ///< shear stress vector in the contact plane (Pa)
  /// Normal gap (m), opening positive: the normal relative displacement since the sub-contact was
  /// stress-free (0 for a twin pair at build, the separation found for a search-made one). A crack
  /// is open while gap > 0 and carries compression only once it has closed (contact_law.hpp).
  std::vector<double> gap;
  std::vector<double> tensile_strength;   ///< current T (Pa)
  std::vector<double> cohesion;           ///< current c (Pa)
  std::vector<double> tan_friction;       ///< tan(phi), residual once broken
  std::vector<double> tan_residual;       ///< tan(phi_r)
  std::vector<double> tensile_strength0;  ///< initial T (Pa): the strength history starts here
  std::vector<double> cohesion0;          ///< initial c (Pa)
  std::vector<ContactState> state;
  std::vector<std::int64_t> failure_cycle;  ///< cycle of failure, -1 while intact
  std::vector<double> failure_time;         ///< model time of failure (s), NaN while intact
  /// Real (corrosion) time of failure (s), the clock of a creep test apart from the mechanical
  /// time of the relaxations (Solver::set_real_time); 0 in a test without one; NaN while intact.
  std::vector<double> failure_real_time;
  std::vector<std::uint32_t> face;  ///< tessellation face, invalid_id for search-made ones
  /// Spring stiffnesses of each sub-contact (Pa/m), its interface's, in a specimen of minerals or
  /// sub-grains only; empty otherwise, when every sub-contact has [material.contact]'s (the
  /// solver's kernels::ContactLawParams).
  std::vector<double> kn, ks;
  std::size_t size() const { return a.size(); }
};

/// The shared faces that carry bonded sub-contacts: their sub-contacts (contiguous; the faces'
/// sub-contacts are the first contact_offsets.back() of the store, each a twin pair: b0 = the
/// twin, w0 = 1, no b1, b2) and their triangles on both sides, from which the solver takes each
/// face's current normal.
struct ContactFaceStore {
  std::vector<std::uint32_t> contact_offsets;   ///< size faces + 1, into the sub-contacts
  std::vector<std::uint32_t> triangle_offsets;  ///< size faces + 1, into the triangle columns
  std::vector<std::uint32_t> a0, a1, a2;        ///< triangle corners on side A (CCW seen from A)
  std::vector<std::uint32_t> b0, b1, b2;        ///< the same corners on side B
  /// Current unit normal of each face, from A to B (the mid-surface of its two sides), set by the
  /// solver every cycle; the build normal before the first cycle.
  std::vector<double> nx, ny, nz;
  std::size_t size() const { return contact_offsets.empty() ? 0 : contact_offsets.size() - 1; }
};

struct GrainStore {
  std::vector<std::uint32_t> point_offsets;  ///< size grains + 1
  std::vector<std::uint32_t> zone_offsets;   ///< size grains + 1
  /// Each grain's mineral, an index into Material::minerals.list; empty without minerals. With
  /// sub-grains, every sub-grain has its grain's.
  std::vector<std::uint8_t> mineral;
  /// With sub-grains (the blocks here are sub-grains): the grain each is part of
  /// (Mesh::grain_parent); empty when every block is a grain.
  std::vector<std::uint32_t> parent;
  std::size_t size() const { return point_offsets.empty() ? 0 : point_offsets.size() - 1; }
};

struct Model {
  GridPointStore points;
  ZoneStore zones;
  SubContactStore contacts;
  ContactFaceStore contact_faces;
  GrainStore grains;
  Material material;
  std::vector<std::uint32_t> point_contact_offsets;  ///< size points + 1
  std::vector<std::uint32_t> point_contacts;         ///< 4 * sub-contact + slot

  /// True when every column of every store has its store's length and the CSR lists are valid.
  bool consistent() const;
  /// Rebuilds point_contact_offsets / point_contacts from the sub-contacts (ascending sub-contact
  /// id per grid point, so the gather order is fixed).
  void rebuild_gather();
  /// Bytes held by the stores (for bandwidth estimates).
  std::size_t bytes() const;
  /// Current unit normal of sub-contact i: its face's for a face's sub-contact, its own otherwise.
  std::array<double, 3> contact_normal(std::size_t i) const;
  /// True for a mineral specimen (grains.mineral and the sub-contacts' kn, ks are filled).
  bool has_minerals() const { return !grains.mineral.empty(); }
  /// True for a specimen of sub-grains (grains.parent and the sub-contacts' kn, ks are filled).
  bool has_subgrains() const { return !grains.parent.empty(); }
  /// True when sub-contact i joins two sub-grains of one grain; false in a specimen without
  /// sub-grains.
  bool intragranular(std::size_t i) const {
    return has_subgrains() && grains.parent[points.grain[contacts.a[i]]] ==
                                  grains.parent[points.grain[contacts.b0[i]]];
  }
  /// The springs, strengths and friction that sub-contact i was built with (before the face's
  /// scatter factor): [material.intragranular]'s for an intragranular one, its minerals'
  /// interface's in a mineral specimen, [material.contact]'s otherwise.
  Interface contact_kind_material(std::size_t i) const;
  /// The same for a sub-contact between blocks (grains or sub-grains) a and b.
  Interface pair_material(std::size_t a, std::size_t b) const;
  /// The interface (model::interface_index of its two grains' minerals) of sub-contact i; 0 in a
  /// specimen without minerals.
  std::size_t contact_interface(std::size_t i) const;
  /// The grain material of grain g: its mineral's, or [material.grain]'s.
  const GrainMaterial& grain_material(std::size_t g) const {
    return has_minerals() ? material.minerals.list[grains.mineral[g]].grain : material.grain;
  }
};

/// Builds the model of a zoned specimen: grid points and zones from the mesh, one bonded
/// sub-contact per interface pair (side A = front grain, area = tributary area, normal = the face
/// normal), strengths and friction from `material` (T and c of each shared face scaled by its
/// strength_factors entry when material.contact.strength_scatter > 0); in a mineral specimen
/// (material.minerals) each grain's mineral from assign_minerals and each sub-contact's springs,
/// strengths and friction from its interface. Velocities, forces and
/// stresses start at zero; masses at zero (the solver sets them).
Model build_model(const geometry::Mesh& mesh, const Material& material);

/// The mineral of each grain of `mesh` (indices into minerals.list), by volume fraction: the
/// grains in an order shuffled from minerals.seed, each given the mineral whose share of the
/// cumulative volume holds the middle of the grain's volume. So every mineral's volume is its
/// fraction of the specimen's to within one grain, and the same seed gives the same minerals on
/// every platform. Empty for no minerals.
/// With sub-grains (mesh.grain_parent) the grains are the parents: every sub-grain takes its
/// grain's mineral.
std::vector<std::uint8_t> assign_minerals(const geometry::Mesh& mesh, const Minerals& minerals);

/// The strength factor of each of `faces` grain boundaries: normal with mean 1 and standard
/// deviation `scatter`, cut to [max(0, 1 - 3 scatter), 1 + 3 scatter], from `seed` (splitmix64
/// and Box-Muller: the same numbers on every platform).
std::vector<double> strength_factors(std::size_t faces, double scatter, std::uint64_t seed);

}  // namespace gbm::model

namespace gbm {
struct StateBag;
}

namespace gbm::model {

/// Writes what cycling changes in `m` (positions, velocities, forces, masses, zone stresses,
/// every sub-contact's stresses, gap, strengths, friction, state and failure stamps, the faces'
/// current normals) into `b` under "model.".
void save_state(const Model& m, StateBag& b);

/// Reads what save_state wrote into a model built from the same scene.
/// @throws std::runtime_error for a missing column or one of another length.
void load_state(Model& m, const StateBag& b);

}  // namespace gbm::model
