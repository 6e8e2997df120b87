/// @file scene_edit.cpp
/// Setting a key of a scene's text with toml++.

#include "io/scene_edit.hpp"

#include <filesystem>
#include <sstream>
#include <vector>

#include <toml++/toml.h>

#include "engine/core/diagnostics.hpp"

namespace gbm::io {

namespace {

[[noreturn]] void refuse(const std::string& source, const std::string& key,
                         const std::string& value, const std::string& message) {
  throw InputError({Diagnostic{source, 0, 0, key, value, "", "a dotted key of tables", message}});
}

toml::table parse_text(std::string_view text, const std::string& source) {
  try {
    return toml::parse(text, std::string_view(source));
  } catch (const toml::parse_error& e) {
    const auto& where = e.source().begin;
    throw InputError(
        {Diagnostic{source, static_cast<int>(where.line), static_cast<int>(where.column), "", "",
                    "", "", std::string(e.description())}});
  }
}

std::string write(const toml::table& root) {
  std::ostringstream out;
  out << toml::toml_formatter(root) << "\n";
  return out.str();
}

}  // namespace

std::string set_scene_key(std::string_view text, const std::string& key, const std::string& value,
                          const std::string& source) {
  toml::table root = parse_text(text, source);
  // The key's parts: bare-key characters only, none empty.
  std::vector<std::string> parts;
  std::string part;
  for (const char ch : key) {
    if (ch == '.') {
      parts.push_back(part);
      part.clear();
      continue;
    }
    const bool bare = (ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') ||
                      (ch >= '0' && ch <= '9') || ch == '_' || ch == '-';
    if (!bare)
      refuse(source, key, value, "a key has only letters, digits, '_' and '-' between dots");
    part += ch;
  }
  parts.push_back(part);
  for (const auto& p : parts) {
    if (p.empty()) refuse(source, key, value, "empty part in the dotted key");
  }
  if (parts.size() > 8) refuse(source, key, value, "a scene key has at most 8 parts");

  // The value: TOML if it is TOML on its own, otherwise a string.
  toml::table holder;
  try {
    holder = toml::parse("v = " + value);
  } catch (const toml::parse_error&) {
    holder.insert("v", value);
  }
  toml::node* parsed = holder.get("v");

  toml::table* table = &root;
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    toml::node* next = table->get(parts[i]);
    if (next == nullptr) {
      table->insert(parts[i], toml::table{});
      next = table->get(parts[i]);
    }
    if (!next->is_table()) {
      refuse(source, key, value, "'" + parts[i] + "' is a value, not a table, in this scene");
    }
    table = next->as_table();
  }
  table->insert_or_assign(parts.back(), *parsed);
  return write(root);
}

std::string remove_scene_key(std::string_view text, const std::string& key,
                             const std::string& source) {
  toml::table root = parse_text(text, source);
  toml::table* table = &root;
  std::string rest = key;
  for (auto dot = rest.find('.'); dot != std::string::npos && table; dot = rest.find('.')) {
    table = table->get_as<toml::table>(rest.substr(0, dot));
    rest = rest.substr(dot + 1);
  }
  if (table) table->erase(rest);
  return write(root);
}

std::string absolute_tess_file(std::string_view text, const std::string& base_dir,
                               const std::string& source) {
  toml::table root = parse_text(text, source);
  if (auto* grains = root.get_as<toml::table>("grains")) {
    if (auto* file = grains->get_as<std::string>("tess_file")) {
      std::filesystem::path p(file->get());
      if (!p.empty() && p.is_relative()) {
        std::error_code ec;
        std::filesystem::path absolute = std::filesystem::absolute(base_dir / p, ec);
        if (!ec) *file = absolute.lexically_normal().string();
      }
    }
  }
  return write(root);
}

}  // namespace gbm::io
