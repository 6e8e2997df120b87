// Tests of the `gbm` command line, run as a separate process on scenes written to a temporary
// folder.

#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "tests/apps/cli_helpers.hpp"

namespace {

using namespace gbm::test;

const char* small_scene = R"toml(
[scene]
name = "small-cylinder"

[specimen]
shape = "cylinder"
diameter = "10 mm"
height = "20 mm"

[grains]
count = 150
seed = 3

[grains.morphology]
iterations = 5
)toml";

}  // namespace

TEST_CASE("gbm tessellate builds a small cylinder and writes its geometry", "[apps][fast]") {
  TempDir dir;
  const fs::path scene = dir.path / "small.toml";
  const fs::path out = dir.path / "out";
  write_file(scene, small_scene);
  const Run r = run_cli("tessellate " + quoted(scene) + " --out " + quoted(out), dir);
  INFO("stdout:\n" << r.out << "stderr:\n" << r.err);
  REQUIRE(r.code == 0);
  for (const char* key :
       {"grains", "faces", "shared_faces", "zones", "grid_points", "interface_pairs",
        "volume_error", "diameq_mean", "diameq_sd", "sphericity_mean", "sphericity_sd", "wall_s"}) {
    INFO("key " << key);
    CHECK(r.out.find(json_key(key)) != std::string::npos);
    CHECK(std::isfinite(json_number(r.out, key)));
  }
  CHECK(r.out.find("\"scene\": \"small-cylinder\"") != std::string::npos);
  const double grains = json_number(r.out, "grains");
  const double hidden = json_number(r.out, "hidden_seeds");
  CHECK(json_number(r.out, "seeds") == 150);
  CHECK(grains == 150 - hidden);
  CHECK(grains > 100);
  // Each shared face is counted once; zones are one per face triangle per grain, so there are
  // more zones than faces and more grid points than grains.
  const double faces = json_number(r.out, "faces");
  const double shared = json_number(r.out, "shared_faces");
  CHECK(shared > 0);
  CHECK(shared < faces);
  CHECK(json_number(r.out, "boundary_faces") == faces - shared);
  CHECK(json_number(r.out, "zones") > faces);
  CHECK(json_number(r.out, "grid_points") > grains);
  CHECK(json_number(r.out, "interface_pairs") >= 3 * shared);
  // The zones fill the domain, printed to 6 significant digits.
  CHECK(std::abs(json_number(r.out, "volume_error")) < 1e-9);
  // The prism on the inscribed 64-gon: 32 r^2 sin(2 pi / 64) h = 1568.78 mm3.
  CHECK(json_number(r.out, "domain_volume_mm3") ==
        Approx(32.0 * 25.0 * std::sin(2.0 * std::numbers::pi / 64.0) * 20.0).epsilon(1e-5));
  // diameq_mean is in mm: about (6 V / (pi N))^(1/3) = 2.7 mm for 150 grains of 1569 mm3.
  CHECK(json_number(r.out, "diameq_mean") == Approx(2.7).epsilon(0.15));
  CHECK(json_number(r.out, "diameq_sd") > 0);
  CHECK(json_number(r.out, "diameq_sd") < 1);
  CHECK(json_number(r.out, "sphericity_mean") > 0.6);
  CHECK(json_number(r.out, "sphericity_mean") < 0.9);
  CHECK(json_number(r.out, "sphericity_sd") > 0);
  CHECK(json_number(r.out, "wall_s") >= 0);
  CHECK(json_number(r.out, "collapsed_edges") > 0);
  CHECK(fs::is_regular_file(out / "geometry.h5"));
  CHECK(fs::is_regular_file(out / "geometry.xdmf"));
  CHECK(fs::file_size(out / "geometry.h5") > 0);
  CHECK(read_file(out / "geometry.xdmf").find("geometry.h5") != std::string::npos);
  CHECK(r.err.empty());

  // --no-write prints the same counts and writes nothing.
  const fs::path other = dir.path / "other";
  const Run again =
      run_cli("tessellate " + quoted(scene) + " --out " + quoted(other) + " --no-write", dir);
  REQUIRE(again.code == 0);
  CHECK(json_number(again.out, "grains") == grains);
  CHECK(json_number(again.out, "faces") == faces);
  CHECK(json_number(again.out, "zones") == json_number(r.out, "zones"));
  CHECK_FALSE(fs::exists(other / "geometry.h5"));
}

TEST_CASE("gbm scene --default prints the default scene", "[apps][fast]") {
  TempDir dir;
  const Run r = run_cli("scene --default", dir);
  REQUIRE(r.code == 0);
  CHECK(r.out.find("[specimen]") != std::string::npos);
  CHECK(r.out.find("[grains]") != std::string::npos);
  CHECK(r.out.find("count = 5300") != std::string::npos);

  // The printed scene is itself a valid scene file.
  write_file(dir.path / "default.toml", r.out);
  const Run check = run_cli("scene " + quoted(dir.path / "default.toml"), dir);
  CHECK(check.code == 0);
  CHECK(check.out.find("valid scene \"yunnan-sandstone\"") != std::string::npos);
}

TEST_CASE("gbm reports invalid scenes with exit code 2", "[apps][fast]") {
  TempDir dir;
  SECTION("a negative diameter names the key, the unit and the accepted range") {
    const fs::path scene = dir.path / "negative.toml";
    write_file(scene, "[specimen]\nshape = \"cylinder\"\ndiameter = \"-5 mm\"\n");
    const Run r = run_cli("tessellate " + quoted(scene) + " --no-write", dir);
    INFO("stderr:\n" << r.err);
    CHECK(r.code == 2);
    CHECK(r.out.empty());
    CHECK(r.err.find("specimen.diameter") != std::string::npos);
    CHECK(r.err.find("negative.toml:3") != std::string::npos);
    CHECK(r.err.find("length (m)") != std::string::npos);
    CHECK(r.err.find("> 0 and <= 10 m") != std::string::npos);
    // `gbm scene FILE` validates the same way.
    const Run check = run_cli("scene " + quoted(scene), dir);
    INFO("stderr:\n" << check.err);
    CHECK(check.code == 2);
    CHECK(check.err.find("specimen.diameter") != std::string::npos);
  }
  SECTION("an unknown key is named") {
    const fs::path scene = dir.path / "unknown.toml";
    write_file(scene, "[specimen]\ncolour = \"red\"\n");
    const Run r = run_cli("tessellate " + quoted(scene) + " --no-write", dir);
    INFO("stderr:\n" << r.err);
    CHECK(r.code == 2);
    CHECK(r.err.find("colour") != std::string::npos);
    CHECK(r.err.find("specimen.colour") != std::string::npos);
  }
  SECTION("a missing scene file") {
    const fs::path scene = dir.path / "does-not-exist.toml";
    const Run r = run_cli("tessellate " + quoted(scene) + " --no-write", dir);
    INFO("stderr:\n" << r.err);
    CHECK(r.code == 2);
    CHECK(r.err.find("does-not-exist.toml") != std::string::npos);
  }
}

TEST_CASE("gbm tessellate prints valid JSON whatever the scene's name", "[apps][fast]") {
  TempDir dir;
  const fs::path scene = dir.path / "named.toml";
  std::string text = small_scene;
  // A quote, a backslash, a newline, a tab and a NUL, as TOML escapes.
  const std::string name_line = "name = \"small-cylinder\"";
  text.replace(text.find(name_line), name_line.size(), "name = \"q\\\"b\\\\s\\nn\\tt\\u0000z\"");
  write_file(scene, text);
  const Run r = run_cli("tessellate " + quoted(scene) + " --no-write", dir);
  INFO("stdout:\n" << r.out << "stderr:\n" << r.err);
  REQUIRE(r.code == 0);
  const auto json = nlohmann::json::parse(r.out);
  CHECK(json.at("scene").get<std::string>() == std::string("q\"b\\s\nn\tt\0z", 11));
  CHECK(json.at("grains").get<int>() > 100);
}
