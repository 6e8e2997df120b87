#pragma once
/// @file specimen.hpp
/// What a specimen is made of, as plain structs in SI units (m, rad). `io/scene` fills these from a
/// scene file and validates them; `engine/geometry` turns them into grains and zones.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "engine/core/bound.hpp"
#include "engine/geometry/imported_cells.hpp"

namespace gbm::geometry {

/// Shape of the specimen.
enum class DomainKind {
  cylinder,   ///< axis z, base at z = 0, top at z = height, centred on x = y = 0
  box,        ///< [-Lx/2, Lx/2] x [-Ly/2, Ly/2] x [0, Lz]
  polyhedra,  ///< explicit convex polyhedra, each one grain (no tessellation)
};

/// One explicit convex polyhedron: the convex hull of its vertices (m).
struct ConvexPolyhedronSpec {
  std::vector<Eigen::Vector3d> vertices;
};

/// The most facets a cylinder may have: clipping the cells costs about the square of the facets
/// (150 grains: 1.2 s at 256, 16 s at 1,024, 249 s at 4,096), and 256 facets already hold the
/// circle's area to 1e-4.
inline constexpr int max_facets = 256;

struct DomainSpec {
  DomainKind kind = DomainKind::cylinder;
  double diameter = 0.05;  ///< cylinder diameter (m)
  double height = 0.1;     ///< cylinder height (m)
  /// Number of flat facets that replace the curved surface of the cylinder. The facets are the
  /// sides of a regular polygon inscribed in the circle of `diameter`; every boundary grain is cut
  /// by the same planes, so neighbouring boundary faces match.
  int facets = 64;                              ///< 3 to max_facets
  Eigen::Vector3d box_size{0.01, 0.01, 0.01};   ///< box edge lengths along x, y, z (m)
  std::vector<ConvexPolyhedronSpec> polyhedra;  ///< explicit grains, for kind == polyhedra
};

/// How seeds are placed.
enum class SeedMethod {
  laguerre,  ///< Laguerre cells optimised towards the morphology targets (Neper's grain-growth
             ///< default)
  poisson,   ///< plain Poisson-Voronoi: uniform random seeds, equal weights, no optimisation
};

/// Morphology targets of Laguerre seeds. Each is a log-normal distribution given by the arithmetic
/// mean and standard deviation of the variable itself (Neper's convention).
struct MorphologySpec {
  double diameq_mean = 1.0;       ///< equivalent diameter, relative to its mean (so 1)
  double diameq_sd = 0.35;        ///< standard deviation of diameq relative to its mean
  double roundness_mean = 0.145;  ///< mean of 1 - sphericity
  double roundness_sd = 0.03;     ///< standard deviation of 1 - sphericity
  int iterations = 40;            ///< optimisation iterations (tessellations) at most
};

struct GrainSpec {
  int count = 5300;        ///< number of grains (seeds)
  std::uint64_t seed = 1;  ///< random seed: the same seed gives byte-identical geometry
  SeedMethod method = SeedMethod::laguerre;
  MorphologySpec morphology;
  /// Edges shorter than this fraction of the mean equivalent grain diameter are collapsed
  /// (0 switches regularisation off).
  double regularisation = 0.1;
  /// When not empty, grains are taken from this Neper `.tess` file instead of being generated.
  /// The scene loader reads it into `imported_cells`; the path stays here for records.
  std::string tess_file;
  /// Length of one `.tess` coordinate unit (m): 1e-3 when the file is in mm.
  double tess_length_scale = 1.0;
  /// The cells of `tess_file`, coordinates in m (io::read_neper_tess, called by the scene loader).
  /// When set, tessellate() builds the grains from them.
  std::shared_ptr<const ImportedCells> imported_cells;
  /// Sub-grains per grain (1: none). Above 1, each grain is cut into about this many sub-grains
  /// (tessellate: a two-scale tessellation), bonded by intragranular sub-contacts.
  int subgrains = 1;
};

enum class ZoningMode {
  fan,      ///< grain centroid + one triangulation of each face: one tetrahedron per face triangle
  refined,  ///< longest-edge bisection of the fan until every zone edge is <= max_edge
};

struct ZoningSpec {
  ZoningMode mode = ZoningMode::fan;
  double max_edge = 0.0;  ///< refined mode: longest zone edge h (m)
};

struct SpecimenSpec {
  DomainSpec domain;
  GrainSpec grains;
  ZoningSpec zoning;
};

/// The ranges of the specimen's, the grains' and the zoning's keys (engine/core/bound.hpp): io
/// reads the scene with them and `validate` below checks a spec built in code with them.
namespace bounds {
/// The largest specimen dimension (m).
inline constexpr double max_length = 10.0;
inline constexpr Interval length = Interval::open_closed(0.0, max_length);
inline constexpr Bound diameter{"specimen.diameter", length, "> 0 and <= 10 m", "length (m)",
                                "the cylinder's diameter"};
inline constexpr Bound height{"specimen.height", length, "> 0 and <= 10 m", "length (m)",
                              "the cylinder's height"};
inline constexpr Bound box_edge{"specimen.size", length, "> 0 and <= 10 m", "length (m)",
                                "an edge of the box"};
inline constexpr Bound vertex_coordinate{
    "specimen.polyhedron.vertices", Interval::closed(-max_length, max_length),
    ">= -10 m and <= 10 m", "length (m)", "a polyhedron vertex's coordinate"};
inline constexpr Bound facets{"specimen.facets", Interval::closed(3.0, double{max_facets}),
                              ">= 3 and <= 256", "", "the cylinder's facet count"};
inline constexpr Bound count{"grains.count", Interval::closed(1.0, 2e6), ">= 1 and <= 2000000", "",
                             "the grain count"};
/// A whole number a scene can write (TOML's integers are 64-bit signed).
inline constexpr Bound seed{"grains.seed", Interval::closed(0.0, 9.2e18), ">= 0 and <= 9.2e18", "",
                            "the random seed"};
inline constexpr Bound regularisation{"grains.regularisation", Interval::closed(0.0, 0.5),
                                      ">= 0 and <= 0.5", "dimensionless",
                                      "the shortest edge kept, as a fraction of the mean grain "
                                      "diameter"};
inline constexpr Bound diameq_sd{"grains.morphology.diameq_sd", Interval::closed(0.0, 2.0),
                                 ">= 0 and <= 2", "dimensionless",
                                 "the relative spread of the equivalent diameters"};
inline constexpr Bound roundness_mean{"grains.morphology.roundness_mean", intervals::open_fraction,
                                      "> 0 and < 1", "dimensionless", "the mean of 1 - sphericity"};
inline constexpr Bound roundness_sd{"grains.morphology.roundness_sd", Interval::closed(0.0, 0.5),
                                    ">= 0 and <= 0.5", "dimensionless",
                                    "the spread of 1 - sphericity"};
inline constexpr Bound iterations{"grains.morphology.iterations", Interval::closed(0.0, 1e4),
                                  ">= 0 and <= 10000", "", "the seed optimisation's iterations"};
inline constexpr Bound subgrains{"grains.subgrains", Interval::closed(1.0, 64.0), ">= 1 and <= 64",
                                 "", "the sub-grains per grain"};
inline constexpr Bound max_edge{"zoning.max_edge", intervals::positive,
                                "> 0 and <= the mean equivalent grain diameter", "length (m)",
                                "the refined zoning's longest zone edge"};
}  // namespace bounds

/// Throws InputError naming each key of `spec` outside its bound (the scene reader has checked a
/// scene's keys with the same bounds, with their file and line). The refined zoning's max_edge is
/// checked against the grains once they are built (zone_specimen).
void validate(const SpecimenSpec& spec);

}  // namespace gbm::geometry
