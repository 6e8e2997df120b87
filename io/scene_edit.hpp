#pragma once
/// @file scene_edit.hpp
/// Setting one key of a scene's text: what `gbm study` does to make each run of a sweep.
///
/// The key is dotted (`protocol.max_strain_rate`, `grains.count`, `material.contact.friction`);
/// missing tables on its path are created. The value is TOML (`4e-7`, `5300`, `true`,
/// `"50 mm"`); a value that is not TOML on its own is taken as a string, so `50 mm` and `fan` work
/// unquoted. The result is the whole scene re-written as TOML (comments are lost). Whether the key
/// and value make a valid scene is left to io::parse_scene, which the caller runs next.

#include <string>
#include <string_view>

namespace gbm::io {

/// The scene text with `key` set to `value`.
/// @param source names the text in diagnostics
/// @throws InputError when the text is not TOML, the key is empty or malformed, or a part of its
///   path is a value rather than a table.
std::string set_scene_key(std::string_view text, const std::string& key, const std::string& value,
                          const std::string& source);

/// The scene text without the dotted `key` (unchanged in meaning when the scene does not give
/// it): what a command that sets a key does to a key that would contradict it (`gbm calibrate
/// creep` sets `protocol.stress_fraction`, so it removes `protocol.stress`).
/// @throws InputError when the text is not TOML.
std::string remove_scene_key(std::string_view text, const std::string& key,
                             const std::string& source);

/// The scene text with a relative `grains.tess_file` made absolute against `base_dir`, so that
/// the text can be written to another folder and still find its file. Text without one is
/// returned re-written but unchanged in meaning.
/// @throws InputError when the text is not TOML.
std::string absolute_tess_file(std::string_view text, const std::string& base_dir,
                               const std::string& source);

}  // namespace gbm::io
