/// @file results.cpp
/// The run folder of a laboratory test (layout "gbm-results-1", see results.hpp).
///
/// Every HDF5 call is checked; HDF5's own error printing is switched off during each public call
/// and the first failure is turned into a std::runtime_error naming the file. The series and
/// crack datasets stay open between calls and are extended in place; every append ends with
/// H5Fflush(H5F_SCOPE_GLOBAL), which writes the metadata cache and the raw data chunks, so the file
/// is consistent on disk between calls. The default (earliest) file format is used on purpose:
/// its superblock carries no "open for writing" flag, so a file whose writer was killed after a
/// flush opens without h5clear.

#include "io/results.hpp"

#include "io/json.hpp"

#include "io/hdf5_writer.hpp"

#include <hdf5.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include <fmt/format.h>

namespace gbm::io {
namespace {

using detail::H5Writer;
using detail::Handle;
using detail::QuietHdf5;
using detail::remove_quietly;
using detail::rename_or_throw;

namespace fs = std::filesystem;

constexpr const char* kFormat = "gbm-results-1";

/// One column of /cracks: name, file and memory types, unit.
struct CrackColumn {
  const char* name;
  hid_t file_type;
  hid_t memory_type;
  const char* unit;
};

/// The /cracks columns in the order of the layout (the H5T_* ids are only valid once HDF5 is open,
/// so this is a function).
std::vector<CrackColumn> crack_columns() {
  return {{"sub_contact", H5T_STD_U32LE, H5T_NATIVE_UINT32, ""},
          {"cycle", H5T_STD_I64LE, H5T_NATIVE_INT64, ""},
          {"time", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, "s"},
          {"real_time", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, "s"},
          {"mode", H5T_STD_U8LE, H5T_NATIVE_UINT8, ""},
          {"x", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, "m"},
          {"y", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, "m"},
          {"z", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, "m"},
          {"nx", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, ""},
          {"ny", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, ""},
          {"nz", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, ""},
          {"area", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, "m2"},
          {"axial_strain", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, ""}};
}

/// The data and length of each CrackRows column, in crack_columns() order.
std::vector<std::pair<const void*, std::size_t>> crack_data(const CrackRows& r) {
  return {{r.sub_contact.data(), r.sub_contact.size()},
          {r.cycle.data(), r.cycle.size()},
          {r.time.data(), r.time.size()},
          {r.real_time.data(), r.real_time.size()},
          {r.mode.data(), r.mode.size()},
          {r.x.data(), r.x.size()},
          {r.y.data(), r.y.size()},
          {r.z.data(), r.z.size()},
          {r.nx.data(), r.nx.size()},
          {r.ny.data(), r.ny.size()},
          {r.nz.data(), r.nz.size()},
          {r.area.data(), r.area.size()},
          {r.axial_strain.data(), r.axial_strain.size()}};
}

/// Whether `name` is usable as an HDF5 link, a CSV header field and (for snapshots) a file stem:
/// non-empty, letters, digits and `_ - . +` only, not starting with '.'.
bool safe_name(const std::string& name) {
  if (name.empty() || name[0] == '.') return false;
  for (const char c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '-' || c == '.' || c == '+';
    if (!ok) return false;
  }
  return true;
}

/// `text` with the five XML special characters replaced by entities.
std::string xml_escape(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&apos;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

void create_folder(const fs::path& folder) {
  std::error_code ec;
  fs::create_directories(folder, ec);
  if (ec || !fs::is_directory(folder)) {
    throw std::runtime_error(fmt::format("cannot create output directory {}: {}", folder.string(),
                                         ec ? ec.message() : "not a directory"));
  }
}

/// Writes `text` to `path` via `path`.tmp and a rename.
void write_text_file(const fs::path& path, const std::string& text) {
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out)
      throw std::runtime_error(fmt::format("cannot write {}: cannot create it", tmp.string()));
    out << text;
    out.close();
    if (!out) {
      remove_quietly(tmp);
      throw std::runtime_error(fmt::format("cannot write {}: write failed", tmp.string()));
    }
  }
  rename_or_throw(tmp, path);
}

/// One HDF dataset reference of a snapshot's XDMF file.
std::string data_item(const std::string& dims, const char* number_type, int precision,
                      const std::string& dataset) {
  return fmt::format(
      "<DataItem Dimensions=\"{}\" NumberType=\"{}\" Precision=\"{}\" "
      "Format=\"HDF\">results.h5:{}</DataItem>",
      dims, number_type, precision, dataset);
}

/// A cell attribute of the zones grid holding column `column` of the z x 6 zone_stress dataset.
std::string stress_attribute(const std::string& group, std::size_t nz, int column,
                             const char* name) {
  return fmt::format(
      "      <Attribute Name=\"{0}\" AttributeType=\"Scalar\" Center=\"Cell\">\n"
      "        <DataItem ItemType=\"HyperSlab\" Dimensions=\"{1} 1\" Type=\"HyperSlab\">\n"
      "          <DataItem Dimensions=\"3 2\" NumberType=\"UInt\" Precision=\"4\" "
      "Format=\"XML\">0 {2} 1 1 {1} 1</DataItem>\n"
      "          {3}\n"
      "        </DataItem>\n"
      "      </Attribute>\n",
      name, nz, column, data_item(fmt::format("{} 6", nz), "Float", 8, group + "/zone_stress"));
}

/// The XDMF file of snapshot `s` (np points, nz zones, nc cracks): grids "zones" and "cracks" in
/// one Domain, each with the snapshot's time; empty grids are left out (readers reject them).
std::string snapshot_xdmf(const SnapshotView& s, std::size_t np, std::size_t nz, std::size_t nc) {
  const std::string g = "/snapshots/" + s.name;
  std::ostringstream x;
  x << "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n"
    << "<Xdmf Version=\"3.0\">\n"
    << "  <Domain>\n"
    << "    <Information Name=\"snapshot\" Value=\"" << xml_escape(s.name) << "\"/>\n"
    << "    <Information Name=\"cycle\" Value=\"" << s.cycle << "\"/>\n"
    << "    <Information Name=\"label\" Value=\"" << xml_escape(s.label) << "\"/>\n";
  const std::string time = fmt::format("      <Time Value=\"{}\"/>\n", s.time);
  if (nz > 0) {
    x << "    <Grid Name=\"zones\" GridType=\"Uniform\">\n"
      << time << "      <Topology TopologyType=\"Tetrahedron\" NumberOfElements=\"" << nz
      << "\" NodesPerElement=\"4\">\n"
      << "        " << data_item(fmt::format("{} 4", nz), "UInt", 4, g + "/zones") << "\n"
      << "      </Topology>\n"
      << "      <Geometry GeometryType=\"XYZ\">\n"
      << "        " << data_item(fmt::format("{} 3", np), "Float", 8, g + "/points") << "\n"
      << "      </Geometry>\n"
      << "      <Attribute Name=\"displacement\" AttributeType=\"Vector\" Center=\"Node\">\n"
      << "        " << data_item(fmt::format("{} 3", np), "Float", 8, g + "/displacement") << "\n"
      << "      </Attribute>\n"
      << "      <Attribute Name=\"grain\" AttributeType=\"Scalar\" Center=\"Cell\">\n"
      << "        " << data_item(fmt::format("{}", nz), "UInt", 4, g + "/zone_grain") << "\n"
      << "      </Attribute>\n";
    if (!s.zone_mineral.empty()) {
      x << "      <Attribute Name=\"mineral\" AttributeType=\"Scalar\" Center=\"Cell\">\n"
        << "        " << data_item(fmt::format("{}", nz), "UChar", 1, g + "/zone_mineral") << "\n"
        << "      </Attribute>\n";
    }
    static constexpr std::array<const char*, 6> kStress{"stress_xx", "stress_yy", "stress_zz",
                                                        "stress_xy", "stress_yz", "stress_zx"};
    for (int k = 0; k < 6; ++k) x << stress_attribute(g, nz, k, kStress[k]);
    x << "    </Grid>\n";
  }
  if (nc > 0) {
    x << "    <Grid Name=\"cracks\" GridType=\"Uniform\">\n"
      << time << "      <Topology TopologyType=\"Triangle\" NumberOfElements=\"" << nc
      << "\" NodesPerElement=\"3\">\n"
      << "        " << data_item(fmt::format("{} 3", nc), "UInt", 4, g + "/crack_triangles") << "\n"
      << "      </Topology>\n"
      << "      <Geometry GeometryType=\"XYZ\">\n"
      << "        " << data_item(fmt::format("{} 3", 3 * nc), "Float", 8, g + "/crack_vertices")
      << "\n"
      << "      </Geometry>\n"
      << "      <Attribute Name=\"crack_mode\" AttributeType=\"Scalar\" Center=\"Cell\">\n"
      << "        " << data_item(fmt::format("{}", nc), "UChar", 1, g + "/crack_mode") << "\n"
      << "      </Attribute>\n"
      << "      <Attribute Name=\"crack_time\" AttributeType=\"Scalar\" Center=\"Cell\">\n"
      << "        " << data_item(fmt::format("{}", nc), "Float", 8, g + "/crack_time") << "\n"
      << "      </Attribute>\n";
    if (!s.crack_kind.empty()) {
      x << "      <Attribute Name=\"crack_kind\" AttributeType=\"Scalar\" Center=\"Cell\">\n"
        << "        " << data_item(fmt::format("{}", nc), "UChar", 1, g + "/crack_kind") << "\n"
        << "      </Attribute>\n";
    }
    x << "    </Grid>\n";
  }
  x << "  </Domain>\n"
    << "</Xdmf>\n";
  return x.str();
}

}  // namespace

struct ResultsWriter::Impl {
  explicit Impl(const std::string& folder)
      : dir(folder),
        h5_path((fs::path(folder) / "results.h5").string()),
        csv_path((fs::path(folder) / "series.csv").string()),
        w(h5_path) {}

  std::string dir;
  std::string h5_path;
  std::string csv_path;
  H5Writer w;
  std::vector<SeriesColumn> columns;
  // The file is declared before the datasets so that the datasets are closed first.
  Handle file{-1, H5Fclose};
  std::vector<Handle> series;  ///< one per column
  std::vector<Handle> cracks;  ///< in crack_columns() order
  std::ofstream csv;
  std::size_t records = 0;
  std::size_t crack_count = 0;
  std::set<std::string> snapshots;
  bool closed = false;

  void require_open(const char* call) const {
    if (closed) {
      throw std::logic_error(
          fmt::format("ResultsWriter::{}: the writer of {} is closed", call, dir));
    }
  }

  void flush() { w.check_status(H5Fflush(file.get(), H5F_SCOPE_GLOBAL), "flushing the file"); }

  void csv_line(const std::string& line) {
    csv << line << '\n';
    csv.flush();
    if (!csv) throw std::runtime_error(fmt::format("cannot write {}: write failed", csv_path));
  }
};

ResultsWriter::ResultsWriter(const std::string& dir, std::vector<SeriesColumn> columns,
                             const std::string& scene_text, const std::string& build,
                             const std::string& protocol) {
  std::set<std::string> names;
  for (const auto& c : columns) {
    if (!safe_name(c.name) || !names.insert(c.name).second) {
      throw std::invalid_argument(
          fmt::format("ResultsWriter: series column name '{}' is empty, repeated or contains "
                      "characters other than letters, digits and _ - . +",
                      c.name));
    }
  }
  create_folder(dir);

  auto impl = std::make_unique<Impl>(dir);
  impl->columns = std::move(columns);
  const H5Writer& w = impl->w;
  {
    QuietHdf5 quiet;
    impl->file =
        Handle(w.check(H5Fcreate(impl->h5_path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT),
                       "cannot create the file"),
               H5Fclose);
    const hid_t root = impl->file.get();
    w.string_attribute(root, "scene", scene_text);
    w.string_attribute(root, "build", build);
    w.string_attribute(root, "protocol", protocol);
    w.string_attribute(root, "format", kFormat);

    std::string order;
    for (const auto& c : impl->columns) order += (order.empty() ? "" : ",") + c.name;
    {
      Handle g = w.group(root, "series");
      w.string_attribute(g.get(), "order", order);
      for (const auto& c : impl->columns) {
        impl->series.push_back(w.extendible(g.get(), c.name, H5T_IEEE_F64LE, c.unit));
      }
      if (!g.reset()) w.fail("closing group series");
    }
    {
      Handle g = w.group(root, "cracks");
      for (const auto& c : crack_columns()) {
        impl->cracks.push_back(w.extendible(g.get(), c.name, c.file_type, c.unit));
      }
      if (!g.reset()) w.fail("closing group cracks");
    }
    {
      Handle g = w.group(root, "snapshots");
      if (!g.reset()) w.fail("closing group snapshots");
    }
    impl->flush();

    impl->csv.open(impl->csv_path, std::ios::binary | std::ios::trunc);
    if (!impl->csv) {
      throw std::runtime_error(fmt::format("cannot write {}: cannot create it", impl->csv_path));
    }
    impl->csv_line(order);
  }
  impl_ = std::move(impl);
}

ResultsWriter::~ResultsWriter() {
  try {
    close();
  } catch (...) {
    // A destructor must not throw; close() has released everything it could.
  }
}

void ResultsWriter::append(std::span<const double> row) {
  Impl& m = *impl_;
  m.require_open("append");
  if (row.size() != m.columns.size()) {
    throw std::invalid_argument(fmt::format("ResultsWriter::append: {} values for {} columns",
                                            row.size(), m.columns.size()));
  }
  {
    QuietHdf5 quiet;
    for (std::size_t k = 0; k < row.size(); ++k) {
      m.w.extend(m.series[k].get(), "/series/" + m.columns[k].name, m.records, 1, H5T_NATIVE_DOUBLE,
                 &row[k]);
    }
    m.flush();
  }
  std::string line;
  for (std::size_t k = 0; k < row.size(); ++k) {
    if (k > 0) line += ',';
    line += fmt::format("{}", row[k]);  // shortest text that reads back to the same double
  }
  m.csv_line(line);
  ++m.records;
}

void ResultsWriter::append_cracks(const CrackRows& rows) {
  Impl& m = *impl_;
  m.require_open("append_cracks");
  const auto data = crack_data(rows);
  const auto columns = crack_columns();
  const std::size_t n = rows.size();
  for (std::size_t k = 0; k < data.size(); ++k) {
    if (data[k].second != n) {
      throw std::invalid_argument(
          fmt::format("ResultsWriter::append_cracks: column {} has {} rows, sub_contact has {}",
                      columns[k].name, data[k].second, n));
    }
  }
  QuietHdf5 quiet;
  for (std::size_t k = 0; k < data.size(); ++k) {
    m.w.extend(m.cracks[k].get(), std::string("/cracks/") + columns[k].name, m.crack_count, n,
               columns[k].memory_type, data[k].first);
  }
  m.flush();
  m.crack_count += n;
}

void ResultsWriter::write_snapshot(const SnapshotView& s) {
  Impl& m = *impl_;
  m.require_open("write_snapshot");
  const auto invalid = [&](const std::string& why) {
    throw std::invalid_argument(
        fmt::format("ResultsWriter::write_snapshot: snapshot '{}': {}", s.name, why));
  };
  if (!safe_name(s.name)) {
    invalid("the name is empty or contains characters other than letters, digits and _ - . +");
  }
  if (m.snapshots.count(s.name) > 0) invalid("a snapshot of this name was already written");

  const std::size_t np = s.x.size();
  for (const auto& v : {s.y, s.z, s.ux, s.uy, s.uz}) {
    if (v.size() != np) invalid("x, y, z, ux, uy and uz differ in length");
  }
  const std::size_t nz = s.n0.size();
  for (const auto& v : {s.n1, s.n2, s.n3, s.zone_grain}) {
    if (v.size() != nz) invalid("n0, n1, n2, n3 and zone_grain differ in length");
  }
  if (!s.zone_mineral.empty() && s.zone_mineral.size() != nz)
    invalid("zone_mineral is neither empty nor one per zone");
  if (!s.crack_kind.empty() && s.crack_kind.size() != s.crack_mode.size())
    invalid("crack_kind is neither empty nor one per crack");
  for (const auto& v : {s.sxx, s.syy, s.szz, s.sxy, s.syz, s.szx}) {
    if (v.size() != nz) invalid("the zone stresses and n0 differ in length");
  }
  const std::size_t nc = s.crack_mode.size();
  if (s.crack_time.size() != nc || s.crack_vertices.size() != 9 * nc) {
    invalid("crack_vertices is not 9 x crack_mode long or crack_time differs from crack_mode");
  }

  std::vector<double> points, displacement;
  points.reserve(3 * np);
  displacement.reserve(3 * np);
  for (std::size_t i = 0; i < np; ++i) {
    points.insert(points.end(), {s.x[i], s.y[i], s.z[i]});
    displacement.insert(displacement.end(), {s.ux[i], s.uy[i], s.uz[i]});
  }
  std::vector<std::uint32_t> zones;
  std::vector<double> stress;
  zones.reserve(4 * nz);
  stress.reserve(6 * nz);
  for (std::size_t i = 0; i < nz; ++i) {
    for (const std::uint32_t p : {s.n0[i], s.n1[i], s.n2[i], s.n3[i]}) {
      if (p >= np) invalid(fmt::format("zone {} refers to grid point {} of {}", i, p, np));
      zones.push_back(p);
    }
    stress.insert(stress.end(), {s.sxx[i], s.syy[i], s.szz[i], s.sxy[i], s.syz[i], s.szx[i]});
  }
  std::vector<std::uint32_t> triangles(3 * nc);
  for (std::size_t i = 0; i < triangles.size(); ++i) triangles[i] = static_cast<std::uint32_t>(i);

  {
    QuietHdf5 quiet;
    const H5Writer& w = m.w;
    const std::string path = "/snapshots/" + s.name;
    const htri_t exists = H5Lexists(m.file.get(), path.c_str(), H5P_DEFAULT);
    if (exists < 0) w.fail("looking up group " + path);
    if (exists > 0) invalid("the group already exists in results.h5");
    try {
      Handle g = w.group(m.file.get(), path);
      const hid_t id = g.get();
      w.scalar_attribute(id, "cycle", H5T_NATIVE_INT64, H5T_STD_I64LE, &s.cycle);
      w.scalar_attribute(id, "time", H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, &s.time);
      w.string_attribute(id, "label", s.label);
      w.dataset(id, "points", points.data(), np, 3, H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, "m");
      w.dataset(id, "displacement", displacement.data(), np, 3, H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE,
                "m");
      w.dataset(id, "zones", zones.data(), nz, 4, H5T_NATIVE_UINT32, H5T_STD_U32LE, "");
      w.dataset(id, "zone_grain", s.zone_grain.data(), nz, 0, H5T_NATIVE_UINT32, H5T_STD_U32LE, "");
      if (!s.zone_mineral.empty())
        w.dataset(id, "zone_mineral", s.zone_mineral.data(), nz, 0, H5T_NATIVE_UINT8, H5T_STD_U8LE,
                  "");
      w.dataset(id, "zone_stress", stress.data(), nz, 6, H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, "Pa");
      w.dataset(id, "crack_vertices", s.crack_vertices.data(), 3 * nc, 3, H5T_NATIVE_DOUBLE,
                H5T_IEEE_F64LE, "m");
      w.dataset(id, "crack_mode", s.crack_mode.data(), nc, 0, H5T_NATIVE_UINT8, H5T_STD_U8LE, "");
      if (!s.crack_kind.empty())
        w.dataset(id, "crack_kind", s.crack_kind.data(), nc, 0, H5T_NATIVE_UINT8, H5T_STD_U8LE, "");
      w.dataset(id, "crack_time", s.crack_time.data(), nc, 0, H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE,
                "s");
      w.dataset(id, "crack_triangles", triangles.data(), nc, 3, H5T_NATIVE_UINT32, H5T_STD_U32LE,
                "");
      if (!g.reset()) w.fail("closing group " + path);
      m.flush();
    } catch (...) {
      // Leave no half-written group behind, so that the name can be written again.
      H5Ldelete(m.file.get(), path.c_str(), H5P_DEFAULT);
      H5Fflush(m.file.get(), H5F_SCOPE_GLOBAL);
      throw;
    }
  }
  m.snapshots.insert(s.name);
  write_text_file(fs::path(m.dir) / fmt::format("snapshot_{}.xdmf", s.name),
                  snapshot_xdmf(s, np, nz, nc));
}

void ResultsWriter::close() {
  if (!impl_ || impl_->closed) return;
  Impl& m = *impl_;
  m.closed = true;
  bool ok = true;
  {
    QuietHdf5 quiet;
    for (auto& h : m.series) ok = h.reset() && ok;
    for (auto& h : m.cracks) ok = h.reset() && ok;
    ok = m.file.reset() && ok;
  }
  m.csv.close();
  if (!ok) m.w.fail("closing the file");
  if (!m.csv) throw std::runtime_error(fmt::format("cannot write {}: close failed", m.csv_path));
}

const std::string& ResultsWriter::dir() const {
  return impl_->dir;
}

std::size_t ResultsWriter::records() const {
  return impl_->records;
}

void write_summary(const std::string& dir,
                   const std::vector<std::pair<std::string, SummaryValue>>& entries) {
  const fs::path folder(dir);
  create_folder(folder);
  Json j = Json::object();
  for (const auto& [key, value] : entries) {
    if (const auto* d = std::get_if<double>(&value)) {
      j[key] = json_number(*d);
    } else if (const auto* i = std::get_if<std::int64_t>(&value)) {
      j[key] = *i;
    } else if (const auto* s = std::get_if<std::string>(&value)) {
      j[key] = *s;
    } else {
      j[key] = std::get<bool>(value);
    }
  }
  write_text_file(folder / "summary.json", json_text(j));
}

}  // namespace gbm::io
