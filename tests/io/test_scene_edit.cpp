// Tests of io/scene_edit: one key of a scene set, as gbm study does for each run.

#include <filesystem>
#include <string>

#include <catch2/catch.hpp>

#include "engine/core/diagnostics.hpp"
#include "io/scene.hpp"
#include "io/scene_edit.hpp"

using namespace gbm;

TEST_CASE("set_scene_key sets numbers, quantities and new tables, and the scene stays valid",
          "[io][fast]") {
  const std::string base(io::default_scene_text());
  SECTION("an integer") {
    const auto s = io::parse_scene(io::set_scene_key(base, "grains.count", "1000", "t"), "t");
    CHECK(s.specimen.grains.count == 1000);
    CHECK(s.name == "yunnan-sandstone");  // the rest is kept
  }
  SECTION("a quantity with its unit, quoted or not") {
    for (const char* v : {"40 mm", "\"40 mm\"", "0.04"}) {
      const auto s = io::parse_scene(io::set_scene_key(base, "specimen.diameter", v, "t"), "t");
      CHECK(s.specimen.domain.diameter == Approx(0.04).epsilon(1e-15));
    }
  }
  SECTION("a key of a table the scene does not have") {
    const std::string small = "[scene]\nname = \"x\"\n";
    const auto s = io::parse_scene(
        io::set_scene_key(small, "material.contact.strength_scatter", "0.3", "t"), "t");
    CHECK(s.material.contact.strength_scatter == 0.3);
  }
  SECTION("a value of another type is left to the scene reader to refuse") {
    const std::string text = io::set_scene_key(base, "grains.count", "many", "t");
    CHECK_THROWS_AS(io::parse_scene(text, "t"), InputError);
  }
}

TEST_CASE("set_scene_key refuses malformed keys", "[io][fast]") {
  const std::string base(io::default_scene_text());
  for (const char* key : {"", "grains..count", ".grains", "grains.", "grains.count.x",
                          "grains count", "a.b.c.d.e.f.g.h.i"}) {
    INFO(key);
    CHECK_THROWS_AS(io::set_scene_key(base, key, "1", "t"), InputError);
  }
  CHECK_THROWS_AS(io::set_scene_key("not = = toml", "grains.count", "1", "t"), InputError);
}

TEST_CASE("absolute_tess_file anchors a relative .tess path at the scene's folder", "[io][fast]") {
  const std::string text = "[grains]\ntess_file = \"data/cells.tess\"\n";
  const std::string out = io::absolute_tess_file(text, "/some/folder", "t");
  CHECK(out.find("'/some/folder/data/cells.tess'") != std::string::npos);
  const std::string absolute = "[grains]\ntess_file = \"/abs/cells.tess\"\n";
  CHECK(io::absolute_tess_file(absolute, "/some/folder", "t").find("'/abs/cells.tess'") !=
        std::string::npos);
}

TEST_CASE("remove_scene_key removes a key, and leaves a scene without it as it was", "[io][fast]") {
  const std::string creep =
      "[scene]\nname = \"c\"\n[protocol]\nkind = \"creep\"\n"
      "stress = \"40 MPa\"\nmax_time = \"10 h\"\n";
  const std::string without = io::remove_scene_key(creep, "protocol.stress", "t");
  CHECK(without.find("stress") == std::string::npos);
  CHECK(without.find("max_time") != std::string::npos);
  // With the held stress removed, the stress fraction no longer contradicts it.
  const std::string text =
      io::set_scene_key(io::set_scene_key(without, "protocol.stress_fraction", "0.8", "t"),
                        "protocol.ucs", "\"50 MPa\"", "t");
  const auto s = io::parse_scene(text, "t");
  CHECK(s.creep.stress_fraction == 0.8);
  CHECK(s.creep.stress == 0);
  // A key, or a table on its path, that the scene does not have: the same scene.
  for (const char* key : {"protocol.snapshot_times", "corrosion.b1", "a.b.c"}) {
    INFO(key);
    CHECK(io::remove_scene_key(without, key, "t") ==
          io::set_scene_key(without, "scene.name", "\"c\"", "t"));
  }
  CHECK_THROWS_AS(io::remove_scene_key("[scene", "scene.name", "t"), InputError);
}
