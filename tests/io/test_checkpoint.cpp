// Tests of io/checkpoint.hpp: a StateBag written and read back exactly, atomically, and refused
// when missing or of another format.

#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>

#include <hdf5.h>

#include "engine/core/state.hpp"
#include "io/checkpoint.hpp"
#include "tests/apps/cli_helpers.hpp"

using namespace gbm;
using gbm::test::TempDir;

TEST_CASE("A checkpoint reads back every column bit for bit", "[io][fast]") {
  TempDir dir;
  StateBag b;
  b.put("model.points.x", std::vector<double>{1.0, -0.0, std::numeric_limits<double>::denorm_min(),
                                              std::nextafter(1.0, 2.0), NAN});
  b.put("empty", std::vector<double>{});
  b.put("solver.cycle", std::vector<std::int64_t>{-1, 1LL << 60});
  b.put("ids", std::vector<std::uint32_t>{0, 4294967295u});
  b.put("state", std::vector<std::uint8_t>{0, 1, 2, 255});
  static const char scene[] = "[grains]\ncount = 3\n# \xc3\xa9 and a NUL \0 inside";
  b.put_text("run.scene", std::string(scene, sizeof scene - 1));
  const std::string path = (dir.path / "checkpoint.h5").string();
  io::write_checkpoint(path, b);
  CHECK_FALSE(std::filesystem::exists(path + ".tmp"));
  const StateBag r = io::read_checkpoint(path);
  REQUIRE(r.f64.size() == 2);
  const auto& x = r.f64.at("model.points.x");
  REQUIRE(x.size() == 5);
  CHECK(std::memcmp(x.data(), b.f64.at("model.points.x").data(), 4 * sizeof(double)) == 0);
  CHECK(std::isnan(x[4]));
  CHECK(r.f64.at("empty").empty());
  CHECK(r.i64 == b.i64);
  CHECK(r.u32 == b.u32);
  CHECK(r.u8 == b.u8);
  CHECK(r.string("run.scene") == b.string("run.scene"));
  CHECK(r.string("run.scene").size() == sizeof scene - 1);
  CHECK_THROWS_WITH(r.integer("solver.cycle"), Catch::Contains("solver.cycle"));  // 2 values
}

TEST_CASE("A checkpoint replaces the last one whole, and a bad one is refused", "[io][fast]") {
  TempDir dir;
  const std::string path = (dir.path / "checkpoint.h5").string();
  StateBag one, two;
  one.put_scalar("solver.time", 1.0);
  two.put_scalar("solver.time", 2.0);
  io::write_checkpoint(path, one);
  io::write_checkpoint(path, two);
  CHECK(io::read_checkpoint(path).scalar("solver.time") == 2.0);
  CHECK_THROWS_WITH(io::read_checkpoint((dir.path / "none.h5").string()),
                    Catch::Contains("no such file"));
  std::ofstream((dir.path / "text.h5").string()) << "not HDF5\n";
  CHECK_THROWS_WITH(io::read_checkpoint((dir.path / "text.h5").string()),
                    Catch::Contains("not an HDF5 file"));
  CHECK_THROWS_WITH(io::read_checkpoint(path).scalar("solver.dt"),
                    Catch::Contains("no column solver.dt"));
}

TEST_CASE("A checkpoint of an earlier format is refused, naming both formats", "[io][fast]") {
  TempDir dir;
  const std::string path = (dir.path / "checkpoint.h5").string();
  StateBag b;
  b.put_scalar("solver.time", 1.0);
  io::write_checkpoint(path, b);
  // Format 1 kept the protocols' state as unnamed vectors: rewrite the file's format as that.
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  REQUIRE(f >= 0);
  const hid_t g = H5Gopen2(f, "text", H5P_DEFAULT);
  REQUIRE(H5Ldelete(g, "format", H5P_DEFAULT) >= 0);
  const std::string old = "gbm-checkpoint-1";
  const hsize_t n = old.size();
  const hid_t space = H5Screate_simple(1, &n, nullptr);
  const hid_t d =
      H5Dcreate2(g, "format", H5T_NATIVE_UINT8, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  REQUIRE(H5Dwrite(d, H5T_NATIVE_UINT8, H5S_ALL, H5S_ALL, H5P_DEFAULT, old.data()) >= 0);
  H5Dclose(d);
  H5Sclose(space);
  H5Gclose(g);
  H5Fclose(f);
  CHECK_THROWS_WITH(io::read_checkpoint(path),
                    Catch::Contains("written in format gbm-checkpoint-1") &&
                        Catch::Contains("reads gbm-checkpoint-2"));
}
