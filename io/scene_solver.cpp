/// @file scene_solver.cpp
/// Scene section [solver].

#include "io/scene_sections.hpp"

#include <array>
#include <cstdint>
#include <string>
#include <string_view>

#include <fmt/format.h>

namespace gbm::io::detail {

void read_solver(SceneReader& reader, const toml::table& t, Scene& scene) {
  constexpr std::string_view path = "solver";
  reader.check_keys(t, path,
                    {"mode", "damping", "safety", "mass_bound", "threads", "serial", "gravity",
                     "runaway_fraction", "contact_search", "skin", "contact_gap"});
  solver::Settings& s = scene.solver;
  if (const auto mode = reader.read_choice(t, path, "mode", {"quasi-static", "dynamic"})) {
    constexpr std::array modes{solver::Mode::quasi_static, solver::Mode::dynamic};
    s.mode = modes[*mode];
  }
  namespace b = solver::bounds;
  reader.read_quantity(t, path, "damping", rule_of(b::damping, dimensions::dimensionless),
                       s.damping);
  reader.read_quantity(t, path, "safety", rule_of(b::safety, dimensions::dimensionless), s.safety);
  if (const auto bound = reader.read_choice(t, path, "mass_bound", {"worst-case", "measured"})) {
    constexpr std::array bounds{solver::MassBound::worst_case, solver::MassBound::measured};
    s.mass_bound = bounds[*bound];
  }
  std::int64_t threads = 0;
  if (reader.read_integer(t, path, "threads", integer_rule_of(b::threads), threads)) {
    s.threads = static_cast<int>(threads);
  }
  reader.read_boolean(t, path, "serial", s.serial);
  if (const toml::node* node = t.get("gravity")) {
    const std::string full = child_path(path, "gravity");
    const toml::array* array = node->as_array();
    if (array == nullptr || array->size() != 3) {
      reader.report({&node->source(), full, reader.written(*node), "acceleration (m/s2)",
                     "an array of 3 accelerations",
                     "expected [gx, gy, gz], for example [0, 0, \"-9.81 m/s2\"]"});
    } else {
      const QuantityRule rule{dimensions::acceleration, Interval::closed(-1e6, 1e6),
                              ">= -1e6 and <= 1e6 m/s2 per component"};
      for (std::size_t i = 0; i < 3; ++i) {
        double value = 0.0;
        if (reader.to_quantity(*array->get(i), element_path(full, i), rule, value))
          s.gravity[static_cast<Eigen::Index>(i)] = value;
      }
    }
  }
  reader.read_quantity(t, path, "runaway_fraction",
                       rule_of(b::runaway_fraction, dimensions::dimensionless), s.runaway_fraction);
  reader.read_boolean(t, path, "contact_search", s.contact_search);
  const bool skin_ok =
      reader.read_quantity(t, path, "skin", rule_of(b::skin, dimensions::length), s.skin);
  const bool gap_ok = reader.read_quantity(
      t, path, "contact_gap", rule_of(b::contact_gap, dimensions::length), s.contact_gap);
  const bool skin_valid = skin_ok || !t.contains("skin");
  const bool gap_valid = gap_ok || !t.contains("contact_gap");
  if (skin_valid && gap_valid) {
    reader.check_pair(
        t, path, s.contact_gap <= 2.0 * s.skin,
        {"contact_gap", "length (m)",
         fmt::format(">= 0 and <= 2 skin = {}", display(2.0 * s.skin, dimensions::length))},
        {"skin", "length (m)",
         fmt::format(">= contact_gap / 2 = {} and <= 1 m",
                     display(0.5 * s.contact_gap, dimensions::length))},
        "the detection gap must not exceed twice the skin distance");
  }
}

}  // namespace gbm::io::detail
