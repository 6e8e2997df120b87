// Tests of the geometry.h5 / geometry.xdmf writer, read back with the HDF5 C API.

#include <catch2/catch.hpp>

#include <hdf5.h>

#include <array>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "engine/geometry/tessellation.hpp"
#include "engine/geometry/zoning.hpp"
#include "io/geometry_writer.hpp"
#include "io/neper_tess.hpp"

#include "tests/io/h5_test_helpers.hpp"

namespace {

namespace fs = std::filesystem;
using gbm::test::parse_dims;
using gbm::test::read_string_attribute;
using gbm::test::read_text;
using gbm::test::xml_attribute;

/// A fresh temporary folder for this file's tests.
struct TempDir : gbm::test::TempDir {
  TempDir() : gbm::test::TempDir("gbm_writer_") {}
};
using gbm::geometry::Boundary;
using gbm::geometry::Mesh;
using gbm::geometry::Tessellation;

/// A fan zoning written for this test: per grain, one point at the vertex mean plus one point per
/// tessellation vertex of the grain; one zone per triangle of the fan of each face from its first
/// vertex. Interface pairs and tributary areas follow the zoning.hpp layout.
Mesh fan_zoning(const Tessellation& t) {
  Mesh m;
  const std::size_t ng = t.grain_count();
  std::vector<std::map<std::uint32_t, std::uint32_t>> point_of(ng);  // vertex -> grid point
  m.grain_point_offsets.push_back(0);
  m.grain_zone_offsets.push_back(0);
  for (std::size_t g = 0; g < ng; ++g) {
    std::vector<std::uint32_t> vertices;
    for (auto f : t.grain(g)) {
      for (auto v : t.face(f)) {
        if (!point_of[g].count(v)) {
          point_of[g][v] = 0;
          vertices.push_back(v);
        }
      }
    }
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    for (auto v : vertices) centre += t.vertices[v];
    centre /= static_cast<double>(vertices.size());
    const auto centre_id = static_cast<std::uint32_t>(m.points.size());
    m.points.push_back(centre);
    m.point_grain.push_back(static_cast<std::uint32_t>(g));
    m.point_boundary.push_back(0);
    for (auto v : vertices) {
      point_of[g][v] = static_cast<std::uint32_t>(m.points.size());
      m.points.push_back(t.vertices[v]);
      m.point_grain.push_back(static_cast<std::uint32_t>(g));
      std::uint8_t bits = 0;
      for (auto f : t.grain(g)) {
        if (t.shared(f)) continue;
        for (auto w : t.face(f)) {
          if (w == v) bits |= static_cast<std::uint8_t>(1u << static_cast<int>(t.face_boundary[f]));
        }
      }
      m.point_boundary.push_back(bits);
    }
    for (auto f : t.grain(g)) {
      const auto loop = t.face(f);
      for (std::size_t k = 1; k + 1 < loop.size(); ++k) {
        const std::uint32_t a = point_of[g][loop[0]];
        const std::uint32_t b = point_of[g][loop[k]];
        const std::uint32_t c = point_of[g][loop[k + 1]];
        // Seen from the front grain the triangle points outwards: swap to orient the zone.
        if (t.outward(f, g)) {
          m.zones.push_back({a, c, b, centre_id});
        } else {
          m.zones.push_back({a, b, c, centre_id});
        }
        m.zone_grain.push_back(static_cast<std::uint32_t>(g));
      }
    }
    m.grain_point_offsets.push_back(static_cast<std::uint32_t>(m.points.size()));
    m.grain_zone_offsets.push_back(static_cast<std::uint32_t>(m.zones.size()));
  }
  m.face_triangle_offsets.push_back(0);
  m.pair_offsets.push_back(0);
  for (std::size_t f = 0; f < t.face_count(); ++f) {
    const auto loop = t.face(f);
    const auto front = static_cast<std::size_t>(t.face_front[f]);
    std::map<std::uint32_t, double> tributary;
    Eigen::Vector3d normal = Eigen::Vector3d::Zero();
    for (std::size_t k = 1; k + 1 < loop.size(); ++k) {
      const std::array<std::uint32_t, 3> tri{loop[0], loop[k], loop[k + 1]};
      std::array<std::uint32_t, 3> ft{}, bt{};
      for (int i = 0; i < 3; ++i) {
        ft[i] = point_of[front][tri[i]];
        bt[i] = t.shared(f) ? point_of[t.face_back[f]][tri[i]] : gbm::geometry::invalid_point;
      }
      m.front_triangles.push_back(ft);
      m.back_triangles.push_back(bt);
      const Eigen::Vector3d n =
          (t.vertices[tri[1]] - t.vertices[tri[0]]).cross(t.vertices[tri[2]] - t.vertices[tri[0]]);
      normal += n;
      for (auto v : tri) tributary[v] += n.norm() / 6.0;
    }
    m.face_triangle_offsets.push_back(static_cast<std::uint32_t>(m.front_triangles.size()));
    if (!t.shared(f)) continue;
    m.shared_faces.push_back(static_cast<std::uint32_t>(f));
    m.shared_face_normal.push_back(normal.normalized());
    m.shared_face_area.push_back(normal.norm() / 2.0);
    for (auto v : loop) {
      m.pair_front.push_back(point_of[front][v]);
      m.pair_back.push_back(point_of[t.face_back[f]][v]);
      m.pair_area.push_back(tributary[v]);
    }
    m.pair_offsets.push_back(static_cast<std::uint32_t>(m.pair_front.size()));
  }
  return m;
}

/// A dataset read back: its shape and its values converted to double.
struct Read {
  std::vector<hsize_t> dims;
  std::vector<double> values;
  std::string unit;
  H5T_class_t type_class = H5T_NO_CLASS;
  std::size_t type_size = 0;
  bool is_signed = false;
};

Read read_dataset(hid_t file, const std::string& path) {
  INFO("dataset " << path);
  Read r;
  REQUIRE(H5Lexists(file, path.c_str(), H5P_DEFAULT) > 0);
  const hid_t set = H5Dopen2(file, path.c_str(), H5P_DEFAULT);
  REQUIRE(set >= 0);
  const hid_t space = H5Dget_space(set);
  const int rank = H5Sget_simple_extent_ndims(space);
  REQUIRE(rank >= 1);
  r.dims.resize(static_cast<std::size_t>(rank));
  H5Sget_simple_extent_dims(space, r.dims.data(), nullptr);
  hsize_t count = 1;
  for (auto d : r.dims) count *= d;
  const hid_t type = H5Dget_type(set);
  r.type_class = H5Tget_class(type);
  r.type_size = H5Tget_size(type);
  r.is_signed = r.type_class == H5T_INTEGER && H5Tget_sign(type) == H5T_SGN_2;
  r.values.resize(count);
  if (count > 0)
    REQUIRE(H5Dread(set, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, r.values.data()) >= 0);
  r.unit = read_string_attribute(set, "unit");
  H5Tclose(type);
  H5Sclose(space);
  H5Dclose(set);
  return r;
}

std::vector<double> as_doubles(const std::vector<Eigen::Vector3d>& v) {
  std::vector<double> out;
  for (const auto& x : v) out.insert(out.end(), {x.x(), x.y(), x.z()});
  return out;
}

template <typename T>
std::vector<double> as_doubles(const std::vector<T>& v) {
  return std::vector<double>(v.begin(), v.end());
}

template <std::size_t N>
std::vector<double> as_doubles(const std::vector<std::array<std::uint32_t, N>>& v) {
  std::vector<double> out;
  for (const auto& a : v) out.insert(out.end(), a.begin(), a.end());
  return out;
}

struct Expected {
  const char* path;
  const char* unit;
  H5T_class_t type_class;
  std::size_t type_size;
  std::size_t columns;  // 0: one-dimensional
};

/// Every dataset of the "gbm-geometry-1" layout.
const std::vector<Expected> layout{
    {"/points", "m", H5T_FLOAT, 8, 3},
    {"/point_grain", "1", H5T_INTEGER, 4, 0},
    {"/point_boundary", "1", H5T_INTEGER, 1, 0},
    {"/zones", "1", H5T_INTEGER, 4, 4},
    {"/zone_grain", "1", H5T_INTEGER, 4, 0},
    {"/zone_volume", "m3", H5T_FLOAT, 8, 0},
    {"/grains/face_offsets", "1", H5T_INTEGER, 4, 0},
    {"/grains/faces", "1", H5T_INTEGER, 4, 0},
    {"/grains/seed", "m", H5T_FLOAT, 8, 3},
    {"/grains/weight", "m", H5T_FLOAT, 8, 0},
    {"/faces/offsets", "1", H5T_INTEGER, 4, 0},
    {"/faces/vertices", "1", H5T_INTEGER, 4, 0},
    {"/faces/front", "1", H5T_INTEGER, 4, 0},
    {"/faces/back", "1", H5T_INTEGER, 4, 0},
    {"/faces/boundary", "1", H5T_INTEGER, 1, 0},
    {"/faces/area", "m2", H5T_FLOAT, 8, 0},
    {"/tessellation_vertices", "m", H5T_FLOAT, 8, 3},
    {"/surface/front_triangles", "1", H5T_INTEGER, 4, 3},
    {"/surface/back_triangles", "1", H5T_INTEGER, 4, 3},
    {"/surface/face_offsets", "1", H5T_INTEGER, 4, 0},
    {"/surface/triangle_boundary", "1", H5T_INTEGER, 1, 0},
    {"/surface/triangle_face", "1", H5T_INTEGER, 4, 0},
    {"/surface/boundary_triangles", "1", H5T_INTEGER, 4, 3},
    {"/surface/boundary_tag", "1", H5T_INTEGER, 1, 0},
    {"/interfaces/shared_faces", "1", H5T_INTEGER, 4, 0},
    {"/interfaces/normal", "1", H5T_FLOAT, 8, 3},
    {"/interfaces/area", "m2", H5T_FLOAT, 8, 0},
    {"/interfaces/pair_offsets", "1", H5T_INTEGER, 4, 0},
    {"/interfaces/pair_front", "1", H5T_INTEGER, 4, 0},
    {"/interfaces/pair_back", "1", H5T_INTEGER, 4, 0},
    {"/interfaces/pair_area", "m2", H5T_FLOAT, 8, 0},
};

/// Reads every dataset of the layout and checks type, rank and unit.
std::map<std::string, Read> read_layout(const fs::path& h5) {
  const hid_t file = H5Fopen(h5.string().c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  REQUIRE(file >= 0);
  std::map<std::string, Read> out;
  for (const Expected& e : layout) {
    INFO("dataset " << e.path);
    Read r = read_dataset(file, e.path);
    CHECK(r.unit == e.unit);
    CHECK(r.type_class == e.type_class);
    CHECK(r.type_size == e.type_size);
    REQUIRE(r.dims.size() == (e.columns == 0 ? 1u : 2u));
    if (e.columns > 0) CHECK(r.dims[1] == e.columns);
    out[e.path] = std::move(r);
  }
  CHECK(read_string_attribute(file, "format") == "gbm-geometry-1");
  out["@scene"].unit = read_string_attribute(file, "scene");
  out["@build"].unit = read_string_attribute(file, "build");
  H5Fclose(file);
  return out;
}

/// Minimal XDMF check: tags balance, the root is Xdmf, and every `geometry.h5:/path` reference
/// names a dataset of `data` whose shape matches the DataItem's Dimensions; each topology's
/// NumberOfElements equals the first dimension of its connectivity.
void check_xdmf(const fs::path& xdmf, const std::map<std::string, Read>& data) {
  const std::string text = read_text(xdmf);
  REQUIRE(text.rfind("<?xml", 0) == 0);
  std::vector<std::string> stack;
  std::string topology_elements;  // NumberOfElements of the open Topology
  int references = 0;
  int topologies = 0;
  for (auto lt = text.find('<'); lt != std::string::npos; lt = text.find('<', lt + 1)) {
    const auto gt = text.find('>', lt);
    REQUIRE(gt != std::string::npos);
    const std::string tag = text.substr(lt + 1, gt - lt - 1);
    if (tag.empty() || tag[0] == '?') continue;
    if (tag[0] == '/') {
      REQUIRE(!stack.empty());
      CHECK(stack.back() == tag.substr(1));
      stack.pop_back();
      continue;
    }
    const std::string name = tag.substr(0, tag.find_first_of(" />"));
    if (stack.empty()) CHECK(name == "Xdmf");
    if (tag.back() != '/') stack.push_back(name);
    if (name == "Topology") {
      topology_elements = xml_attribute(tag, "NumberOfElements");
      CHECK(!topology_elements.empty());
    }
    if (name != "DataItem") continue;
    CHECK(xml_attribute(tag, "Format") == "HDF");
    const auto dims = parse_dims(xml_attribute(tag, "Dimensions"));
    REQUIRE(!dims.empty());
    const auto end = text.find('<', gt);
    std::string body = text.substr(gt + 1, end - gt - 1);
    body.erase(0, body.find_first_not_of(" \n"));
    body.erase(body.find_last_not_of(" \n") + 1);
    const std::string prefix = "geometry.h5:";
    REQUIRE(body.rfind(prefix, 0) == 0);
    const std::string path = body.substr(prefix.size());
    INFO("XDMF reference " << path);
    REQUIRE(data.count(path) == 1);
    CHECK(dims == data.at(path).dims);
    ++references;
    if (stack.size() >= 2 && stack[stack.size() - 2] == "Topology") {
      CHECK(std::to_string(dims.front()) == topology_elements);
      ++topologies;
    }
  }
  CHECK(stack.empty());
  CHECK(references == 7);
  CHECK(topologies == 2);
  CHECK(text.find("<Xdmf Version=\"3.0\">") != std::string::npos);
  CHECK(text.find("<Grid Name=\"zones\"") != std::string::npos);
  CHECK(text.find("<Grid Name=\"boundary\"") != std::string::npos);
  CHECK(text.find("TopologyType=\"Tetrahedron\"") != std::string::npos);
  CHECK(text.find("TopologyType=\"Triangle\"") != std::string::npos);
  CHECK(text.find("GeometryType=\"XYZ\"") != std::string::npos);
  CHECK(text.find("Center=\"Cell\"") != std::string::npos);
}

}  // namespace

TEST_CASE("write_geometry writes the zoned two cubes to HDF5 and XDMF", "[io][fast]") {
  const Tessellation t = gbm::geometry::build_tessellation(
      gbm::io::read_neper_tess(std::string(GBM_TEST_DATA) + "/two_cubes.tess", 1e-3));
  const Mesh m = fan_zoning(t);
  REQUIRE(m.zones.size() == 24);
  REQUIRE(m.pair_front.size() == 4);

  TempDir dir;
  const fs::path out = dir.path / "run" / "out";  // created by the writer
  const std::string scene = "[specimen]\nshape = \"box\"\n";
  gbm::io::write_geometry(out.string(), t, m, scene, "gbm test build");

  REQUIRE(fs::is_regular_file(out / "geometry.h5"));
  REQUIRE(fs::is_regular_file(out / "geometry.xdmf"));
  CHECK_FALSE(fs::exists(out / "geometry.h5.tmp"));
  CHECK_FALSE(fs::exists(out / "geometry.xdmf.tmp"));

  const auto data = read_layout(out / "geometry.h5");
  CHECK(data.at("@scene").unit == scene);
  CHECK(data.at("@build").unit == "gbm test build");

  const auto& points = data.at("/points");
  CHECK(points.dims == std::vector<hsize_t>{m.points.size(), 3});
  CHECK(points.values == as_doubles(m.points));
  CHECK(data.at("/point_grain").values == as_doubles(m.point_grain));
  CHECK(data.at("/point_boundary").values == as_doubles(m.point_boundary));
  CHECK(data.at("/zones").dims == std::vector<hsize_t>{24, 4});
  CHECK(data.at("/zones").values == as_doubles(m.zones));
  CHECK(data.at("/zone_grain").values == as_doubles(m.zone_grain));
  double total = 0.0;
  for (double v : data.at("/zone_volume").values) {
    CHECK(v > 0.0);
    total += v;
  }
  CHECK(total == Approx(2e-9).epsilon(1e-12));

  CHECK(data.at("/grains/face_offsets").values == as_doubles(t.grain_face_offsets));
  CHECK(data.at("/grains/faces").values == as_doubles(t.grain_faces));
  CHECK(data.at("/grains/seed").values == as_doubles(t.seeds));
  CHECK(data.at("/grains/weight").values == t.weights);
  CHECK(data.at("/faces/offsets").values == as_doubles(t.face_offsets));
  CHECK(data.at("/faces/vertices").values == as_doubles(t.face_vertices));
  CHECK(data.at("/faces/front").values == as_doubles(t.face_front));
  CHECK(data.at("/faces/back").values == as_doubles(t.face_back));
  CHECK(data.at("/faces/back").values[1] == 1.0);
  CHECK(data.at("/faces/back").values[0] == -1.0);
  CHECK(data.at("/faces/front").is_signed);
  std::vector<double> tags;
  for (auto b : t.face_boundary) tags.push_back(static_cast<double>(b));
  CHECK(data.at("/faces/boundary").values == tags);
  for (double a : data.at("/faces/area").values) CHECK(a == Approx(1e-6).epsilon(1e-12));
  CHECK(data.at("/tessellation_vertices").values == as_doubles(t.vertices));

  CHECK(data.at("/surface/front_triangles").values == as_doubles(m.front_triangles));
  CHECK(data.at("/surface/back_triangles").values == as_doubles(m.back_triangles));
  CHECK(data.at("/surface/face_offsets").values == as_doubles(m.face_triangle_offsets));
  const auto& triangle_face = data.at("/surface/triangle_face").values;
  const auto& triangle_boundary = data.at("/surface/triangle_boundary").values;
  REQUIRE(triangle_face.size() == 22);
  for (std::size_t k = 0; k < triangle_face.size(); ++k) {
    const auto f = static_cast<std::size_t>(triangle_face[k]);
    CHECK(m.face_triangle_offsets[f] <= k);
    CHECK(k < m.face_triangle_offsets[f + 1]);
    CHECK(triangle_boundary[k] == static_cast<double>(t.face_boundary[f]));
  }
  // Boundary triangles: the front triangles of the 10 boundary faces, 2 each.
  CHECK(data.at("/surface/boundary_triangles").dims == std::vector<hsize_t>{20, 3});
  const auto& boundary_tag = data.at("/surface/boundary_tag").values;
  REQUIRE(boundary_tag.size() == 20);
  for (double b : boundary_tag) CHECK(b != static_cast<double>(Boundary::interior));

  CHECK(data.at("/interfaces/shared_faces").values == std::vector<double>{1.0});
  CHECK(data.at("/interfaces/normal").values == as_doubles(m.shared_face_normal));
  CHECK(data.at("/interfaces/area").values == m.shared_face_area);
  CHECK(data.at("/interfaces/pair_offsets").values == std::vector<double>{0.0, 4.0});
  CHECK(data.at("/interfaces/pair_front").values == as_doubles(m.pair_front));
  CHECK(data.at("/interfaces/pair_back").values == as_doubles(m.pair_back));
  CHECK(data.at("/interfaces/pair_area").values == m.pair_area);
  double pair_total = 0.0;
  for (double a : m.pair_area) pair_total += a;
  CHECK(pair_total == Approx(1e-6).epsilon(1e-12));

  check_xdmf(out / "geometry.xdmf", data);

  // Writing again over an existing output replaces it.
  gbm::io::write_geometry(out.string(), t, m, "second", "b2");
  CHECK(read_layout(out / "geometry.h5").at("@scene").unit == "second");
}

TEST_CASE("write_geometry writes empty arrays as zero-length datasets", "[io][fast]") {
  TempDir dir;
  gbm::io::write_geometry(dir.path.string(), Tessellation{}, Mesh{}, "", "");
  const auto data = read_layout(dir.path / "geometry.h5");
  for (const Expected& e : layout) {
    INFO("dataset " << e.path);
    CHECK(data.at(e.path).dims.front() == 0);
  }
  CHECK(data.at("@scene").unit.empty());
  check_xdmf(dir.path / "geometry.xdmf", data);
}

TEST_CASE("write_geometry throws naming the path when it cannot write", "[io][fast]") {
  const Tessellation t = gbm::geometry::build_tessellation(
      gbm::io::read_neper_tess(std::string(GBM_TEST_DATA) + "/two_cubes.tess"));
  const Mesh m = fan_zoning(t);
  TempDir dir;
  const fs::path blocker = dir.path / "regular_file";
  std::ofstream(blocker) << "not a directory";
  const fs::path out = blocker / "out";

  try {
    gbm::io::write_geometry(out.string(), t, m, "scene", "build");
    FAIL("write_geometry did not throw");
  } catch (const std::runtime_error& e) {
    CHECK(std::string(e.what()).find(out.string()) != std::string::npos);
  }
  CHECK_FALSE(fs::exists(out / "geometry.h5"));
  CHECK_FALSE(fs::exists(dir.path / "geometry.h5"));

  SECTION("inconsistent mesh arrays") {
    Mesh bad = m;
    bad.zone_grain.pop_back();
    CHECK_THROWS_AS(gbm::io::write_geometry(dir.path.string(), t, bad, "", ""), std::runtime_error);
    CHECK_FALSE(fs::exists(dir.path / "geometry.h5"));
  }
}
