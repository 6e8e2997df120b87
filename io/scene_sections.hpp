#pragma once
/// @file scene_sections.hpp
/// The schema of each scene section (internal to gbm_io): one reader per section, each filling its
/// part of the Scene through a SceneReader, which collects the problems. `parse_scene`
/// (scene.cpp) calls them in the order of this file, then checks keys of different sections
/// against each other.
///
/// A section reader is called only when its section is present and is a table; it checks its own
/// keys and values and never throws. A new section gets a reader here, in a file of its group
/// (scene_<group>.cpp), a call in scene.cpp and its name in the accepted top-level sections there.

#include <toml++/toml.h>

#include "io/scene.hpp"
#include "io/scene_reader.hpp"

namespace gbm::io::detail {

/// The dimensions of the corrosion constants B1 (Pa/s) and B2 (1/Pa).
inline constexpr Dimension stress_rate = dimensions::pressure / dimensions::time;
inline constexpr Dimension inverse_stress = dimensions::dimensionless / dimensions::pressure;

/// What section readers tell the checks across sections: which values they read validly.
struct ReadFacts {
  bool max_edge_ok = false;    ///< zoning.max_edge was given and valid
  bool friction_valid = true;  ///< material.contact.friction is absent or valid
  bool residual_valid = true;  ///< material.contact.residual_friction is absent or valid
};

// scene_specimen.cpp

/// [specimen], with its size array and [[specimen.polyhedron]] tables.
void read_specimen(SceneReader& reader, const toml::table& t, Scene& scene);
/// [grains], with [grains.morphology] and grains.tess_file, whose cells it reads (a problem of the
/// .tess file is reported with that file's name and line, after the scene's own problems).
void read_grains(SceneReader& reader, const toml::table& t, Scene& scene);
/// [zoning].
void read_zoning(SceneReader& reader, const toml::table& t, Scene& scene, ReadFacts& facts);

// scene_material.cpp

/// [material], with [material.grain] and [material.contact].
void read_material(SceneReader& reader, const toml::table& t, Scene& scene, ReadFacts& facts);

// scene_minerals.cpp

/// [minerals]: the minerals ([[minerals.mineral]]) and their interfaces
/// ([[minerals.interface]]); read after [material], whose grain and contact values are the
/// defaults of every key a mineral or interface leaves out, and after [protocol].
void read_minerals(SceneReader& reader, const toml::table& t, Scene& scene);
/// [material.intragranular]: the sub-contacts between sub-grains of one grain (grains.subgrains >
/// 1), [material.contact]'s where left out; read after [protocol], as [minerals].
void read_intragranular(SceneReader& reader, const toml::table& t, Scene& scene);

// scene_solver.cpp

/// [solver].
void read_solver(SceneReader& reader, const toml::table& t, Scene& scene);

// scene_protocol.cpp

/// [protocol]: the keys of the kind it names (UCS, Brazilian or creep).
void read_protocol(SceneReader& reader, const toml::table& t, Scene& scene);
/// The gauge keys of [protocol] (UCS and creep): gauge_end_offset, gauge_axial_pairs,
/// gauge_lateral_pairs.
/// The confinement keys of a triaxial test (confining_pressure, _rate, _ratio, _cycles).
void read_confinement(SceneReader& reader, const toml::table& t, std::string_view path,
                      protocols::ConfiningSpec& c);
void read_gauges(SceneReader& reader, const toml::table& t, std::string_view path,
                 monitor::GaugeSpec& gauges);

// scene_corrosion.cpp

/// [protocol] of kind "creep".
void read_creep_protocol(SceneReader& reader, const toml::table& t, Scene& scene);
/// [corrosion]: the degradation law, its thresholds and the time integrator (creep only; the
/// caller reports the section in a scene of another kind).
void read_corrosion(SceneReader& reader, const toml::table& t, Scene& scene);

}  // namespace gbm::io::detail
