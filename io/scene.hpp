#pragma once
/// @file scene.hpp
/// Scene files: TOML parsed with toml++ into plain structs in SI units, then validated.
///
/// Quantities accept SI numbers or strings with units ("50 mm", "40 GPa/mm", "27 deg", "1e4 s").
/// Every problem (unknown key, wrong type, wrong dimension, out-of-range value) becomes a
/// Diagnostic naming the file, line, key, value, unit and accepted range; all are collected and
/// thrown together as one InputError. The format is documented in docs/scenes.md.

#include <string>
#include <string_view>

#include "engine/geometry/specimen.hpp"
#include "engine/model/material.hpp"
#include "engine/protocols/brazilian_spec.hpp"
#include "engine/protocols/creep_spec.hpp"
#include "engine/protocols/ucs_spec.hpp"
#include "engine/solver/settings.hpp"

namespace gbm::io {

struct Scene {
  std::string name = "default";      ///< [scene] name
  std::string source = "<default>";  ///< file the scene was read from
  std::string text;                  ///< the scene text as read (recorded in output files)
  geometry::SpecimenSpec specimen;
  model::Material material;
  solver::Settings solver;  ///< [solver]
  /// [protocol] kind: the laboratory test `gbm run` performs.
  enum class Protocol { ucs, brazilian, creep } protocol = Protocol::ucs;
  protocols::UcsSpec ucs;              ///< [protocol] keys when kind = "ucs"
  protocols::BrazilianSpec brazilian;  ///< [protocol] keys when kind = "brazilian"
  /// [protocol] keys when kind = "creep", with the [corrosion] section (accepted only then).
  protocols::CreepSpec creep;
};

/// The built-in default scene: Yunnan sandstone (paper Table 2), 50 mm x 100 mm cylinder,
/// 5,300 Laguerre grains, fan zoning.
std::string_view default_scene_text();

/// Parses and validates scene text. `source` names it in diagnostics.
/// @throws InputError listing every problem.
Scene parse_scene(std::string_view text, const std::string& source);

/// Reads, parses and validates a scene file. Relative paths inside it (grains.tess_file) are
/// resolved against the file's folder.
/// @throws InputError when the file cannot be read or has problems.
Scene load_scene(const std::string& path);

/// The default scene, parsed.
Scene default_scene();

}  // namespace gbm::io
