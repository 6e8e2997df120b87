// Tests of the run-folder writer (results.h5, series.csv, snapshot XDMF, summary.json), read back
// with the HDF5 C API.

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <hdf5.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <numbers>
#include <random>
#include <span>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "io/results.hpp"

#include "tests/io/h5_test_helpers.hpp"

namespace {

namespace fs = std::filesystem;
using gbm::test::parse_dims;
using gbm::test::read_string_attribute;
using gbm::test::read_text;
using gbm::test::xml_attribute;

/// A fresh temporary folder for this file's tests.
struct TempDir : gbm::test::TempDir {
  TempDir() : gbm::test::TempDir("gbm_results_") {}
};
using gbm::io::CrackRows;
using gbm::io::ResultsWriter;
using gbm::io::SeriesColumn;
using gbm::io::SnapshotView;
using gbm::io::SummaryValue;

std::vector<std::string> split(const std::string& text, char sep) {
  std::vector<std::string> out;
  std::string item;
  std::istringstream in(text);
  while (std::getline(in, item, sep)) out.push_back(item);
  return out;
}

template <typename T>
T read_scalar_attribute(hid_t object, const char* name, hid_t memory_type) {
  INFO("attribute " << name);
  const hid_t attr = H5Aopen(object, name, H5P_DEFAULT);
  REQUIRE(attr >= 0);
  T value{};
  REQUIRE(H5Aread(attr, memory_type, &value) >= 0);
  H5Aclose(attr);
  return value;
}

/// A dataset read back as doubles (exact for float64 and for integers below 2^53).
struct Read {
  std::vector<hsize_t> dims;
  std::vector<hsize_t> max_dims;
  std::vector<double> values;
  H5T_class_t type_class = H5T_NO_CLASS;
  std::size_t type_size = 0;
  bool is_signed = false;
  bool chunked = false;
  std::string unit;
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
  r.max_dims.resize(static_cast<std::size_t>(rank));
  H5Sget_simple_extent_dims(space, r.dims.data(), r.max_dims.data());
  hsize_t count = 1;
  for (auto d : r.dims) count *= d;
  const hid_t type = H5Dget_type(set);
  r.type_class = H5Tget_class(type);
  r.type_size = H5Tget_size(type);
  r.is_signed = r.type_class == H5T_INTEGER && H5Tget_sign(type) == H5T_SGN_2;
  const hid_t plist = H5Dget_create_plist(set);
  r.chunked = H5Pget_layout(plist) == H5D_CHUNKED;
  r.values.resize(count);
  if (count > 0)
    REQUIRE(H5Dread(set, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, r.values.data()) >= 0);
  r.unit = read_string_attribute(set, "unit");
  H5Pclose(plist);
  H5Tclose(type);
  H5Sclose(space);
  H5Dclose(set);
  return r;
}

std::vector<std::int64_t> read_int64(hid_t file, const std::string& path) {
  INFO("dataset " << path);
  const hid_t set = H5Dopen2(file, path.c_str(), H5P_DEFAULT);
  REQUIRE(set >= 0);
  const hid_t space = H5Dget_space(set);
  std::vector<std::int64_t> out(static_cast<std::size_t>(H5Sget_simple_extent_npoints(space)));
  if (!out.empty())
    REQUIRE(H5Dread(set, H5T_NATIVE_INT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) >= 0);
  H5Sclose(space);
  H5Dclose(set);
  return out;
}

/// Opens `path` read-only (fails the test when it cannot).
hid_t open_read_only(const fs::path& path) {
  const hid_t file = H5Fopen(path.string().c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  REQUIRE(file >= 0);
  return file;
}

/// Bitwise equality of two doubles (NaN equals NaN of the same bits, 0 differs from -0).
bool same_bits(double a, double b) {
  return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
}

/// The data lines of series.csv parsed as doubles (the header is checked by the caller).
std::vector<std::vector<double>> read_csv_values(const fs::path& csv, std::string& header) {
  const auto lines = split(read_text(csv), '\n');
  REQUIRE(!lines.empty());
  header = lines[0];
  std::vector<std::vector<double>> rows;
  for (std::size_t i = 1; i < lines.size(); ++i) {
    std::vector<double> row;
    for (const auto& field : split(lines[i], ',')) {
      char* end = nullptr;
      row.push_back(std::strtod(field.c_str(), &end));
      CHECK(*end == '\0');
    }
    rows.push_back(row);
  }
  return rows;
}

const std::vector<SeriesColumn> kColumns{{"time", "s"}, {"axial_stress", "Pa"}, {"strain", ""}};

std::vector<std::vector<double>> sample_records() {
  return {{0.0, 0.1, 1.0 / 3.0},
          {1e-9, -2.5e-300, std::nextafter(1.0, 2.0)},
          {2e-9, 1.2345678901234567e300, -0.0},
          {3e-9, std::numbers::pi, std::numeric_limits<double>::denorm_min()},
          {4e-9, -7.0, std::numeric_limits<double>::quiet_NaN()}};
}

// ------------------------------------------------------------------------------------------------

TEST_CASE("results: the series is written to results.h5 and series.csv exactly",
          "[io][results][fast]") {
  TempDir tmp;
  const fs::path dir = tmp.path / "run";  // created by the writer
  const auto records = sample_records();
  {
    ResultsWriter w(dir.string(), kColumns, "scene = 1\n", "build 42", "ucs");
    CHECK(w.dir() == dir.string());
    for (const auto& r : records) w.append(r);
    CHECK(w.records() == records.size());
    const std::vector<double> short_row{1.0, 2.0};
    CHECK_THROWS_AS(w.append(short_row), std::invalid_argument);
    CHECK(w.records() == records.size());
    w.close();
  }

  const hid_t file = open_read_only(dir / "results.h5");
  CHECK(read_string_attribute(file, "format") == "gbm-results-1");
  CHECK(read_string_attribute(file, "scene") == "scene = 1\n");
  CHECK(read_string_attribute(file, "build") == "build 42");
  CHECK(read_string_attribute(file, "protocol") == "ucs");
  {
    const hid_t series = H5Gopen2(file, "/series", H5P_DEFAULT);
    REQUIRE(series >= 0);
    CHECK(read_string_attribute(series, "order") == "time,axial_stress,strain");
    H5Gclose(series);
  }
  std::vector<std::vector<double>> h5_columns;
  for (std::size_t c = 0; c < kColumns.size(); ++c) {
    INFO("column " << kColumns[c].name);
    const Read r = read_dataset(file, "/series/" + kColumns[c].name);
    CHECK(r.unit == kColumns[c].unit);
    CHECK(r.type_class == H5T_FLOAT);
    CHECK(r.type_size == 8);
    CHECK(r.chunked);
    REQUIRE(r.dims.size() == 1);
    CHECK(r.max_dims[0] == H5S_UNLIMITED);
    REQUIRE(r.dims[0] == records.size());
    for (std::size_t i = 0; i < records.size(); ++i) {
      INFO("record " << i);
      CHECK(same_bits(r.values[i], records[i][c]));
    }
    h5_columns.push_back(r.values);
  }
  H5Fclose(file);

  std::string header;
  const auto csv = read_csv_values(dir / "series.csv", header);
  CHECK(header == "time,axial_stress,strain");
  REQUIRE(csv.size() == records.size());
  for (std::size_t i = 0; i < csv.size(); ++i) {
    REQUIRE(csv[i].size() == kColumns.size());
    for (std::size_t c = 0; c < kColumns.size(); ++c) {
      INFO("record " << i << " column " << c);
      // NaN reads back as the default quiet NaN, which is what was written.
      CHECK(same_bits(csv[i][c], h5_columns[c][i]));
    }
  }
}

TEST_CASE("results: bad column names and folders are refused", "[io][results][fast]") {
  TempDir tmp;
  CHECK_THROWS_AS((ResultsWriter(tmp.path.string(), {{"a", ""}, {"a", ""}}, "", "", "ucs")),
                  std::invalid_argument);
  CHECK_THROWS_AS((ResultsWriter(tmp.path.string(), {{"a,b", ""}}, "", "", "ucs")),
                  std::invalid_argument);
  CHECK_THROWS_AS((ResultsWriter(tmp.path.string(), {{"", ""}}, "", "", "ucs")),
                  std::invalid_argument);
  const fs::path not_a_folder = tmp.path / "file";
  std::ofstream(not_a_folder) << "x";
  try {
    ResultsWriter w(not_a_folder.string(), kColumns, "", "", "ucs");
    FAIL("a file was accepted as the folder");
  } catch (const std::runtime_error& e) {
    CHECK_THAT(e.what(), Catch::Contains(not_a_folder.string()));
  }
}

TEST_CASE("results: records survive a process that ends without closing", "[io][results][fast]") {
  TempDir tmp;
  const fs::path dir = tmp.path / "killed";
  const pid_t child = fork();
  REQUIRE(child >= 0);
  if (child == 0) {
    // No Catch2 macros here: report through the exit status only.
    int status = 0;
    try {
      auto* w = new ResultsWriter(dir.string(), kColumns, "scene", "build", "ucs");  // leaked
      // The cracks first, so that the records are covered only by the flushes of append().
      CrackRows c;
      c.sub_contact = {7};
      c.cycle = {99};
      c.time = {1.5};
      c.real_time = {0.0};
      c.mode = {2};
      c.x = c.y = c.z = {0.25};
      c.nx = c.ny = {0.0};
      c.nz = {1.0};
      c.area = {1e-6};
      c.axial_strain = {1e-3};
      w->append_cracks(c);
      for (int i = 0; i < 3; ++i) {
        const std::vector<double> row{i * 1.0, i * 10.0 + 0.5, -i / 7.0};
        w->append(row);
      }
    } catch (...) {
      status = 3;
    }
    _exit(status);  // no destructors, no atexit handlers, no HDF5 shutdown
  }
  int status = -1;
  REQUIRE(waitpid(child, &status, 0) == child);
  REQUIRE(WIFEXITED(status));
  REQUIRE(WEXITSTATUS(status) == 0);

  const hid_t file = open_read_only(dir / "results.h5");
  for (std::size_t c = 0; c < kColumns.size(); ++c) {
    const Read r = read_dataset(file, "/series/" + kColumns[c].name);
    REQUIRE(r.dims[0] == 3);
    for (int i = 0; i < 3; ++i) {
      const std::vector<double> row{i * 1.0, i * 10.0 + 0.5, -i / 7.0};
      CHECK(same_bits(r.values[static_cast<std::size_t>(i)], row[c]));
    }
  }
  CHECK(read_int64(file, "/cracks/cycle") == std::vector<std::int64_t>{99});
  CHECK(read_dataset(file, "/cracks/nz").values == std::vector<double>{1.0});
  H5Fclose(file);

  std::string header;
  const auto csv = read_csv_values(dir / "series.csv", header);
  CHECK(header == "time,axial_stress,strain");
  REQUIRE(csv.size() == 3);
  CHECK(csv[2] == std::vector<double>{2.0, 20.5, -2.0 / 7.0});
}

/// `n` cracks numbered from `first`; every column differs so that a mix-up is seen.
CrackRows cracks(std::size_t first, std::size_t n) {
  CrackRows r;
  for (std::size_t k = first; k < first + n; ++k) {
    const double d = static_cast<double>(k);
    r.sub_contact.push_back(static_cast<std::uint32_t>(4000000000u + k));
    r.cycle.push_back((std::int64_t{1} << 40) + static_cast<std::int64_t>(k));
    r.time.push_back(0.001 * d);
    r.real_time.push_back(1e4 + d);
    r.mode.push_back(static_cast<std::uint8_t>(1 + k % 2));
    r.x.push_back(1 + d);
    r.y.push_back(2 + d);
    r.z.push_back(3 + d);
    r.nx.push_back(0.1 * d);
    r.ny.push_back(0.2 * d);
    r.nz.push_back(0.3 * d);
    r.area.push_back(1e-6 * (1 + d));
    r.axial_strain.push_back(-1e-4 * d);
  }
  return r;
}

TEST_CASE("results: crack batches are appended in order", "[io][results][fast]") {
  TempDir tmp;
  {
    ResultsWriter w(tmp.path.string(), kColumns, "", "", "brazilian");
    w.append_cracks(cracks(0, 2));
    w.append_cracks(CrackRows{});  // nothing to add
    w.append_cracks(cracks(2, 3));
    CrackRows bad = cracks(5, 2);
    bad.area.pop_back();
    CHECK_THROWS_AS(w.append_cracks(bad), std::invalid_argument);
  }  // closed by the destructor

  const CrackRows expected = cracks(0, 5);
  const hid_t file = open_read_only(tmp.path / "results.h5");
  struct Column {
    const char* name;
    std::vector<double> values;
    const char* unit;
    H5T_class_t type_class;
    std::size_t size;
    bool is_signed;
  };
  const auto as_doubles = [](const auto& v) { return std::vector<double>(v.begin(), v.end()); };
  const std::vector<Column> columns{
      {"sub_contact", as_doubles(expected.sub_contact), "", H5T_INTEGER, 4, false},
      {"cycle", as_doubles(expected.cycle), "", H5T_INTEGER, 8, true},
      {"time", expected.time, "s", H5T_FLOAT, 8, false},
      {"real_time", expected.real_time, "s", H5T_FLOAT, 8, false},
      {"mode", as_doubles(expected.mode), "", H5T_INTEGER, 1, false},
      {"x", expected.x, "m", H5T_FLOAT, 8, false},
      {"y", expected.y, "m", H5T_FLOAT, 8, false},
      {"z", expected.z, "m", H5T_FLOAT, 8, false},
      {"nx", expected.nx, "", H5T_FLOAT, 8, false},
      {"ny", expected.ny, "", H5T_FLOAT, 8, false},
      {"nz", expected.nz, "", H5T_FLOAT, 8, false},
      {"area", expected.area, "m2", H5T_FLOAT, 8, false},
      {"axial_strain", expected.axial_strain, "", H5T_FLOAT, 8, false}};
  for (const Column& c : columns) {
    INFO("column " << c.name);
    const Read r = read_dataset(file, std::string("/cracks/") + c.name);
    CHECK(r.unit == c.unit);
    CHECK(r.type_class == c.type_class);
    CHECK(r.type_size == c.size);
    if (c.type_class == H5T_INTEGER) CHECK(r.is_signed == c.is_signed);
    CHECK(r.max_dims[0] == H5S_UNLIMITED);
    CHECK(r.values == c.values);
  }
  CHECK(read_int64(file, "/cracks/cycle") == expected.cycle);
  H5Fclose(file);
}

std::vector<hsize_t> dataset_dims(hid_t file, const std::string& path) {
  INFO("XDMF reference " << path);
  const hid_t set = H5Dopen2(file, path.c_str(), H5P_DEFAULT);
  REQUIRE(set >= 0);
  const hid_t space = H5Dget_space(set);
  std::vector<hsize_t> dims(static_cast<std::size_t>(H5Sget_simple_extent_ndims(space)));
  H5Sget_simple_extent_dims(space, dims.data(), nullptr);
  H5Sclose(space);
  H5Dclose(set);
  return dims;
}

/// What check_xdmf found.
struct XdmfSummary {
  std::vector<std::string> grids;
  std::map<std::string, std::string> topology_elements;  ///< grid -> NumberOfElements
  int references = 0;
  int hyperslabs = 0;
};

/// Minimal XDMF check: tags balance, the root is Xdmf, every `results.h5:/path` reference names a
/// dataset of `file` whose shape matches the DataItem's Dimensions, every hyperslab selects a
/// column inside its source, and each topology's NumberOfElements equals the first dimension of
/// its connectivity.
XdmfSummary check_xdmf(const fs::path& xdmf, hid_t file) {
  const std::string text = read_text(xdmf);
  REQUIRE(text.rfind("<?xml", 0) == 0);
  CHECK(text.find("<Xdmf Version=\"3.0\">") != std::string::npos);
  XdmfSummary out;
  std::vector<std::string> stack;
  std::string grid;
  std::string topology_elements;   // NumberOfElements of the open Topology
  std::vector<hsize_t> slab_dims;  // Dimensions of the open HyperSlab
  std::vector<hsize_t> slab_spec;  // start, stride, count of the open HyperSlab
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
    if (name == "Grid") {
      grid = xml_attribute(tag, "Name");
      out.grids.push_back(grid);
    }
    if (name == "Topology") {
      topology_elements = xml_attribute(tag, "NumberOfElements");
      out.topology_elements[grid] = topology_elements;
    }
    if (name != "DataItem") continue;
    const auto dims = parse_dims(xml_attribute(tag, "Dimensions"));
    REQUIRE(!dims.empty());
    if (xml_attribute(tag, "ItemType") == "HyperSlab") {
      slab_dims = dims;
      slab_spec.clear();
      ++out.hyperslabs;
      continue;
    }
    const auto end = text.find('<', gt);
    std::string body = text.substr(gt + 1, end - gt - 1);
    body.erase(0, body.find_first_not_of(" \n"));
    body.erase(body.find_last_not_of(" \n") + 1);
    if (xml_attribute(tag, "Format") == "XML") {
      // The selection of the enclosing hyperslab: 3 x rank numbers.
      REQUIRE(stack.size() >= 2);
      REQUIRE(stack[stack.size() - 2] == "DataItem");
      slab_spec = parse_dims(body);
      CHECK(dims == std::vector<hsize_t>{3, 2});
      REQUIRE(slab_spec.size() == 6);
      CHECK(std::vector<hsize_t>{slab_spec[4], slab_spec[5]} == slab_dims);
      continue;
    }
    CHECK(xml_attribute(tag, "Format") == "HDF");
    const std::string prefix = "results.h5:";
    REQUIRE(body.rfind(prefix, 0) == 0);
    const std::string path = body.substr(prefix.size());
    INFO("XDMF reference " << path);
    REQUIRE(H5Lexists(file, path.c_str(), H5P_DEFAULT) > 0);
    const auto actual = dataset_dims(file, path);
    CHECK(actual == dims);
    ++out.references;
    if (stack.size() >= 2 && stack[stack.size() - 2] == "DataItem") {
      // The source of a hyperslab: the selection must lie inside it.
      REQUIRE(slab_spec.size() == 6);
      REQUIRE(actual.size() == 2);
      for (std::size_t k = 0; k < 2; ++k) {
        const hsize_t start = slab_spec[k], stride = slab_spec[2 + k], count = slab_spec[4 + k];
        CHECK(start + stride * (count - 1) < actual[k]);
      }
    }
    if (stack.size() >= 2 && stack[stack.size() - 2] == "Topology") {
      CHECK(topology_elements == std::to_string(dims[0]));
    }
  }
  CHECK(stack.empty());
  return out;
}

/// The data of a tiny snapshot: 5 points, 2 tetrahedra, 1 crack triangle.
struct TinyMesh {
  std::vector<double> x{0, 1, 0, 0, 1}, y{0, 0, 1, 0, 1}, z{0, 0, 0, 1, 1};
  std::vector<double> ux{1e-6, 2e-6, 3e-6, 4e-6, 5e-6}, uy{0, 0, 0, 0, -1e-6}, uz{0, 0, 0, 0, 2e-6};
  std::vector<std::uint32_t> n0{0, 1}, n1{1, 2}, n2{2, 3}, n3{3, 4};
  std::vector<std::uint32_t> grain{7, 8};
  std::vector<double> sxx{11, 21}, syy{12, 22}, szz{13, 23}, sxy{14, 24}, syz{15, 25}, szx{16, 26};
  std::vector<double> crack_vertices{0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9};
  std::vector<std::uint8_t> crack_mode{2};
  std::vector<double> crack_time{0.125};

  SnapshotView view(const std::string& name) const {
    SnapshotView s;
    s.name = name;
    s.label = "50 % of peak, \"pre-peak\" <&>";
    s.cycle = 123456789012;
    s.time = 0.0625;
    s.x = x, s.y = y, s.z = z;
    s.ux = ux, s.uy = uy, s.uz = uz;
    s.n0 = n0, s.n1 = n1, s.n2 = n2, s.n3 = n3;
    s.zone_grain = grain;
    s.sxx = sxx, s.syy = syy, s.szz = szz, s.sxy = sxy, s.syz = syz, s.szx = szx;
    s.crack_vertices = crack_vertices;
    s.crack_mode = crack_mode;
    s.crack_time = crack_time;
    return s;
  }
};

TEST_CASE("results: a snapshot is written to results.h5 with an XDMF file", "[io][results][fast]") {
  TempDir tmp;
  const TinyMesh mesh;
  {
    ResultsWriter w(tmp.path.string(), kColumns, "", "", "ucs");
    w.write_snapshot(mesh.view("peak_050"));

    SECTION("a repeated name is refused") {
      CHECK_THROWS_AS(w.write_snapshot(mesh.view("peak_050")), std::invalid_argument);
    }
    SECTION("inconsistent spans and bad names are refused") {
      const std::vector<double> four{0, 0, 0, 0};
      const std::vector<std::uint32_t> one{0};
      const std::vector<std::uint32_t> far_away{0, 9};
      const std::vector<double> eight(8, 0.0);
      SnapshotView s = mesh.view("bad");
      s.uy = four;
      CHECK_THROWS_AS(w.write_snapshot(s), std::invalid_argument);
      s = mesh.view("bad");
      s.zone_grain = one;
      CHECK_THROWS_AS(w.write_snapshot(s), std::invalid_argument);
      s = mesh.view("bad");
      s.szx = std::span<const double>(mesh.szx).first(1);
      CHECK_THROWS_AS(w.write_snapshot(s), std::invalid_argument);
      s = mesh.view("bad");
      s.crack_vertices = eight;
      CHECK_THROWS_AS(w.write_snapshot(s), std::invalid_argument);
      s = mesh.view("bad");
      s.crack_time = {};
      CHECK_THROWS_AS(w.write_snapshot(s), std::invalid_argument);
      s = mesh.view("bad");
      s.n3 = far_away;
      CHECK_THROWS_AS(w.write_snapshot(s), std::invalid_argument);
      for (const char* name : {"", "a/b", "..", "x y", "a:b"}) {
        INFO("name '" << name << "'");
        CHECK_THROWS_AS(w.write_snapshot(mesh.view(name)), std::invalid_argument);
      }
    }
    SECTION("a snapshot without cracks has no cracks grid") {
      SnapshotView s = mesh.view("no_cracks");
      s.crack_vertices = {};
      s.crack_mode = {};
      s.crack_time = {};
      w.write_snapshot(s);
      w.close();
      const hid_t file = open_read_only(tmp.path / "results.h5");
      const XdmfSummary x = check_xdmf(tmp.path / "snapshot_no_cracks.xdmf", file);
      CHECK(x.grids == std::vector<std::string>{"zones"});
      const Read v = read_dataset(file, "/snapshots/no_cracks/crack_vertices");
      CHECK(v.dims == std::vector<hsize_t>{0, 3});
      H5Fclose(file);
    }
  }
  CHECK(!fs::exists(tmp.path / "snapshot_bad.xdmf"));

  const hid_t file = open_read_only(tmp.path / "results.h5");
  CHECK(H5Lexists(file, "/snapshots/bad", H5P_DEFAULT) == 0);
  const hid_t group = H5Gopen2(file, "/snapshots/peak_050", H5P_DEFAULT);
  REQUIRE(group >= 0);
  CHECK(read_scalar_attribute<std::int64_t>(group, "cycle", H5T_NATIVE_INT64) == 123456789012);
  CHECK(read_scalar_attribute<double>(group, "time", H5T_NATIVE_DOUBLE) == 0.0625);
  CHECK(read_string_attribute(group, "label") == "50 % of peak, \"pre-peak\" <&>");
  H5Gclose(group);

  struct Expected {
    const char* name;
    std::vector<hsize_t> dims;
    std::vector<double> values;
    const char* unit;
    H5T_class_t type_class;
    std::size_t size;
  };
  const std::vector<Expected> expected{
      {"points", {5, 3}, {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 1, 1, 1}, "m", H5T_FLOAT, 8},
      {"displacement",
       {5, 3},
       {1e-6, 0, 0, 2e-6, 0, 0, 3e-6, 0, 0, 4e-6, 0, 0, 5e-6, -1e-6, 2e-6},
       "m",
       H5T_FLOAT,
       8},
      {"zones", {2, 4}, {0, 1, 2, 3, 1, 2, 3, 4}, "", H5T_INTEGER, 4},
      {"zone_grain", {2}, {7, 8}, "", H5T_INTEGER, 4},
      {"zone_stress", {2, 6}, {11, 12, 13, 14, 15, 16, 21, 22, 23, 24, 25, 26}, "Pa", H5T_FLOAT, 8},
      {"crack_vertices", {3, 3}, mesh.crack_vertices, "m", H5T_FLOAT, 8},
      {"crack_mode", {1}, {2}, "", H5T_INTEGER, 1},
      {"crack_time", {1}, {0.125}, "s", H5T_FLOAT, 8},
      {"crack_triangles", {1, 3}, {0, 1, 2}, "", H5T_INTEGER, 4}};
  for (const Expected& e : expected) {
    INFO("dataset " << e.name);
    const Read r = read_dataset(file, std::string("/snapshots/peak_050/") + e.name);
    CHECK(r.dims == e.dims);
    CHECK(r.values == e.values);
    CHECK(r.unit == e.unit);
    CHECK(r.type_class == e.type_class);
    CHECK(r.type_size == e.size);
  }

  const XdmfSummary x = check_xdmf(tmp.path / "snapshot_peak_050.xdmf", file);
  CHECK(x.grids == std::vector<std::string>{"zones", "cracks"});
  CHECK(x.topology_elements.at("zones") == "2");
  CHECK(x.topology_elements.at("cracks") == "1");
  CHECK(x.hyperslabs == 6);
  CHECK(x.references == 4 + 6 + 4);  // zones grid: 4 + 6 stress columns; cracks grid: 4
  const std::string text = read_text(tmp.path / "snapshot_peak_050.xdmf");
  CHECK(text.find("TopologyType=\"Tetrahedron\"") != std::string::npos);
  CHECK(text.find("TopologyType=\"Triangle\"") != std::string::npos);
  CHECK(text.find("<Time Value=\"0.0625\"/>") != std::string::npos);
  CHECK(text.find("&quot;pre-peak&quot; &lt;&amp;&gt;") != std::string::npos);
  for (const char* column : {"0 0 1 1 2 1", "0 5 1 1 2 1"}) CHECK(text.find(column) != text.npos);
  H5Fclose(file);
}

TEST_CASE("results: summary.json lists the entries in order", "[io][results][fast]") {
  TempDir tmp;
  const fs::path dir = tmp.path / "new" / "folder";
  const std::vector<std::pair<std::string, SummaryValue>> entries{
      {"peak_stress", 1.23456789e8},
      {"small", -0.000123456789},
      {"cycles", std::int64_t{123456789012}},
      {"note", std::string("say \"hi\"\\ \n\tx\x01")},
      {"modulus", std::numeric_limits<double>::quiet_NaN()},
      {"ratio", std::numeric_limits<double>::infinity()},
      {"key \"q\"", true},
      {"broken", false}};
  gbm::io::write_summary(dir.string(), {{"old", 1.0}});
  gbm::io::write_summary(dir.string(), entries);  // replaces the first one
  CHECK(read_text(dir / "summary.json") ==
        "{\n"
        "  \"peak_stress\": 123457000.0,\n"
        "  \"small\": -0.000123457,\n"
        "  \"cycles\": 123456789012,\n"
        "  \"note\": \"say \\\"hi\\\"\\\\ \\n\\tx\\u0001\",\n"
        "  \"modulus\": null,\n"
        "  \"ratio\": null,\n"
        "  \"key \\\"q\\\"\": true,\n"
        "  \"broken\": false\n"
        "}\n");
  CHECK(!fs::exists(dir / "summary.json.tmp"));
  std::size_t files = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++files;
  CHECK(files == 1);

  gbm::io::write_summary(dir.string(), {});
  CHECK(read_text(dir / "summary.json") == "{}\n");

  // A NUL and invalid UTF-8 (a scene name is free text): escaped and replaced, still JSON.
  gbm::io::write_summary(dir.string(),
                         {{"scene", std::string("a\0b\xff", 4)}, {"tiny", 1e-308 * 1e-10}});
  const std::string text = read_text(dir / "summary.json");
  CHECK(text.find("\"a\\u0000b\xEF\xBF\xBD\"") != std::string::npos);

  const auto j = nlohmann::json::parse(text);
  CHECK(j.at("scene").get<std::string>() == std::string("a\0b\xEF\xBF\xBD", 6));
  CHECK(j.at("tiny").is_number());
}

TEST_CASE("results: a closed writer refuses further calls", "[io][results][fast]") {
  TempDir tmp;
  ResultsWriter w(tmp.path.string(), kColumns, "", "", "ucs");
  const std::vector<double> row{1, 2, 3};
  w.append(row);
  w.close();
  CHECK_THROWS_AS(w.append(row), std::logic_error);
  CHECK_THROWS_AS(w.append_cracks(cracks(0, 1)), std::logic_error);
  const TinyMesh mesh;
  CHECK_THROWS_AS(w.write_snapshot(mesh.view("late")), std::logic_error);
  CHECK_NOTHROW(w.close());
  CHECK(w.records() == 1);

  const hid_t file = open_read_only(tmp.path / "results.h5");
  CHECK(read_dataset(file, "/series/strain").values == std::vector<double>{3});
  CHECK(read_dataset(file, "/cracks/time").values.empty());
  H5Fclose(file);
  CHECK(!fs::exists(tmp.path / "snapshot_late.xdmf"));
  std::string header;
  CHECK(read_csv_values(tmp.path / "series.csv", header).size() == 1);
}

}  // namespace

TEST_CASE("results: a snapshot of minerals and sub-grains carries zone_mineral and crack_kind",
          "[io][results][fast]") {
  TempDir tmp;
  const TinyMesh mesh;
  const std::vector<std::uint8_t> minerals{3, 1}, kinds{2}, wrong{1, 1};
  {
    ResultsWriter w(tmp.path.string(), kColumns, "", "", "ucs");
    SnapshotView s = mesh.view("minerals");
    s.zone_mineral = minerals;
    s.crack_kind = kinds;
    w.write_snapshot(s);
    s = mesh.view("bad");
    s.zone_mineral = kinds;  // one for two zones
    CHECK_THROWS_AS(w.write_snapshot(s), std::invalid_argument);
    s = mesh.view("bad");
    s.crack_kind = wrong;  // two for one crack
    CHECK_THROWS_AS(w.write_snapshot(s), std::invalid_argument);
    w.write_snapshot(mesh.view("plain"));
  }
  const hid_t file = open_read_only(tmp.path / "results.h5");
  const Read m = read_dataset(file, "/snapshots/minerals/zone_mineral");
  CHECK(m.dims == std::vector<hsize_t>{2});
  CHECK(m.values == std::vector<double>{3, 1});
  const Read k = read_dataset(file, "/snapshots/minerals/crack_kind");
  CHECK(k.values == std::vector<double>{2});
  CHECK(H5Lexists(file, "/snapshots/plain/zone_mineral", H5P_DEFAULT) == 0);
  const XdmfSummary x = check_xdmf(tmp.path / "snapshot_minerals.xdmf", file);
  CHECK(x.references == 4 + 6 + 4 + 2);  // the mineral and crack_kind attributes
  const std::string text = read_text(tmp.path / "snapshot_minerals.xdmf");
  CHECK(text.find("Attribute Name=\"mineral\"") != std::string::npos);
  CHECK(text.find("Attribute Name=\"crack_kind\"") != std::string::npos);
  CHECK(read_text(tmp.path / "snapshot_plain.xdmf").find("mineral") == std::string::npos);
  H5Fclose(file);
}
