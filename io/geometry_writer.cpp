/// @file geometry_writer.cpp
/// HDF5 + XDMF output of a zoned tessellation (layout "gbm-geometry-1", see docs/output.md).
///
/// Every HDF5 call is checked; HDF5's own error printing is switched off while writing and the
/// first failure is turned into a std::runtime_error naming the file. Both files are written
/// under a temporary name and renamed once complete.

#include "io/geometry_writer.hpp"

#include "io/hdf5_writer.hpp"

#include <hdf5.h>

#include <array>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include <fmt/format.h>
#include <Eigen/Geometry>

namespace gbm::io {
namespace {

using detail::H5Writer;
using detail::Handle;
using detail::QuietHdf5;
using detail::remove_quietly;
using detail::rename_or_throw;

namespace fs = std::filesystem;

std::vector<double> flatten(const std::vector<Eigen::Vector3d>& v) {
  std::vector<double> out;
  out.reserve(3 * v.size());
  for (const auto& x : v) out.insert(out.end(), {x.x(), x.y(), x.z()});
  return out;
}

template <std::size_t N>
std::vector<std::uint32_t> flatten(const std::vector<std::array<std::uint32_t, N>>& v) {
  std::vector<std::uint32_t> out;
  out.reserve(N * v.size());
  for (const auto& a : v) out.insert(out.end(), a.begin(), a.end());
  return out;
}

/// Everything derived from the inputs before writing (so a failure leaves nothing behind).
struct Derived {
  std::vector<double> zone_volume;
  std::vector<std::uint8_t> face_boundary;
  std::vector<double> face_area;
  std::vector<std::uint8_t> triangle_boundary;
  std::vector<std::uint32_t> triangle_face;
  std::vector<std::uint32_t> boundary_triangles;  ///< b x 3, flat
  std::vector<std::uint8_t> boundary_tag;
};

/// Checks that the arrays of `t` and `m` fit together and derives the extra datasets.
Derived derive(const std::string& path, const geometry::Tessellation& t, const geometry::Mesh& m) {
  auto require = [&](bool ok, const std::string& what) {
    if (!ok) {
      throw std::runtime_error(
          fmt::format("cannot write {}: inconsistent geometry ({})", path, what));
    }
  };
  const std::size_t nf = t.face_count();
  require(t.face_back.size() == nf && t.face_boundary.size() == nf,
          "face_front, face_back and face_boundary differ in size");
  require(nf == 0 ? t.face_offsets.size() <= 1 : t.face_offsets.size() == nf + 1,
          "face_offsets is not faces + 1 long");
  require(m.point_grain.size() == m.points.size() && m.point_boundary.size() == m.points.size(),
          "points, point_grain and point_boundary differ in size");
  require(m.zone_grain.size() == m.zones.size(), "zones and zone_grain differ in size");
  require(m.back_triangles.size() == m.front_triangles.size(),
          "front_triangles and back_triangles differ in size");
  require(m.face_triangle_offsets.empty() || m.face_triangle_offsets.size() == nf + 1,
          "face_triangle_offsets is not faces + 1 long");
  require(m.shared_face_normal.size() == m.shared_faces.size() &&
              m.shared_face_area.size() == m.shared_faces.size(),
          "shared_faces, shared_face_normal and shared_face_area differ in size");
  require(m.pair_back.size() == m.pair_front.size() && m.pair_area.size() == m.pair_front.size(),
          "pair_front, pair_back and pair_area differ in size");

  Derived d;
  const std::size_t np = m.points.size();
  d.zone_volume.reserve(m.zones.size());
  for (const auto& z : m.zones) {
    for (std::uint32_t p : z) require(p < np, "a zone refers to a missing grid point");
    const Eigen::Vector3d& a = m.points[z[0]];
    d.zone_volume.push_back(
        (m.points[z[1]] - a).dot((m.points[z[2]] - a).cross(m.points[z[3]] - a)) / 6.0);
  }
  d.face_boundary.reserve(nf);
  d.face_area.reserve(nf);
  for (std::size_t f = 0; f < nf; ++f) {
    d.face_boundary.push_back(static_cast<std::uint8_t>(t.face_boundary[f]));
    d.face_area.push_back(geometry::face_area(t, f));
  }
  const std::size_t nk = m.front_triangles.size();
  d.triangle_boundary.assign(nk, 0);
  d.triangle_face.assign(nk, 0);
  if (!m.face_triangle_offsets.empty()) {
    require(m.face_triangle_offsets.back() == nk,
            "face_triangle_offsets does not end at triangles");
    for (std::size_t f = 0; f < nf; ++f) {
      const std::uint32_t first = m.face_triangle_offsets[f];
      const std::uint32_t last = m.face_triangle_offsets[f + 1];
      require(first <= last && last <= nk, "face_triangle_offsets is not ascending");
      for (std::uint32_t k = first; k < last; ++k) {
        d.triangle_boundary[k] = d.face_boundary[f];
        d.triangle_face[k] = static_cast<std::uint32_t>(f);
        if (t.face_back[f] < 0) {
          for (std::uint32_t p : m.front_triangles[k]) {
            require(p < np, "a boundary triangle refers to a missing grid point");
            d.boundary_triangles.push_back(p);
          }
          d.boundary_tag.push_back(d.face_boundary[f]);
        }
      }
    }
  } else {
    require(nk == 0, "triangles are given without face_triangle_offsets");
  }
  return d;
}

void write_h5(const std::string& path, const geometry::Tessellation& t, const geometry::Mesh& m,
              const Derived& d, const std::string& scene_text, const std::string& build) {
  H5Writer w(path);
  Handle file(w.check(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT),
                      "cannot create the file"),
              H5Fclose);
  const hid_t root = file.get();
  w.string_attribute(root, "scene", scene_text);
  w.string_attribute(root, "build", build);
  w.string_attribute(root, "format", "gbm-geometry-1");

  // Grid points and zones
  w.f64(root, "points", flatten(m.points), 3, "m");
  w.u32(root, "point_grain", m.point_grain);
  w.u8(root, "point_boundary", m.point_boundary);
  w.u32(root, "zones", flatten(m.zones), 4);
  w.u32(root, "zone_grain", m.zone_grain);
  w.f64(root, "zone_volume", d.zone_volume, 0, "m3");

  // Grains
  {
    Handle g = w.group(root, "grains");
    w.u32(g.get(), "face_offsets", t.grain_face_offsets);
    w.u32(g.get(), "faces", t.grain_faces);
    w.f64(g.get(), "seed", flatten(t.seeds), 3, "m");
    w.f64(g.get(), "weight", t.weights, 0, "m");
    if (!g.reset()) w.fail("closing group grains");
  }

  // Tessellation faces
  {
    Handle g = w.group(root, "faces");
    w.u32(g.get(), "offsets", t.face_offsets);
    w.u32(g.get(), "vertices", t.face_vertices);
    w.i32(g.get(), "front", t.face_front);
    w.i32(g.get(), "back", t.face_back);
    w.u8(g.get(), "boundary", d.face_boundary);
    w.f64(g.get(), "area", d.face_area, 0, "m2");
    if (!g.reset()) w.fail("closing group faces");
  }
  w.f64(root, "tessellation_vertices", flatten(t.vertices), 3, "m");

  // Surface triangles
  {
    Handle g = w.group(root, "surface");
    w.u32(g.get(), "front_triangles", flatten(m.front_triangles), 3);
    w.u32(g.get(), "back_triangles", flatten(m.back_triangles), 3);
    w.u32(g.get(), "face_offsets", m.face_triangle_offsets);
    w.u8(g.get(), "triangle_boundary", d.triangle_boundary);
    w.u32(g.get(), "triangle_face", d.triangle_face);
    w.u32(g.get(), "boundary_triangles", d.boundary_triangles, 3);
    w.u8(g.get(), "boundary_tag", d.boundary_tag);
    if (!g.reset()) w.fail("closing group surface");
  }

  // Interfaces
  {
    Handle g = w.group(root, "interfaces");
    w.u32(g.get(), "shared_faces", m.shared_faces);
    w.f64(g.get(), "normal", flatten(m.shared_face_normal), 3, "1");
    w.f64(g.get(), "area", m.shared_face_area, 0, "m2");
    w.u32(g.get(), "pair_offsets", m.pair_offsets);
    w.u32(g.get(), "pair_front", m.pair_front);
    w.u32(g.get(), "pair_back", m.pair_back);
    w.f64(g.get(), "pair_area", m.pair_area, 0, "m2");
    if (!g.reset()) w.fail("closing group interfaces");
  }

  w.check_status(H5Fflush(root, H5F_SCOPE_GLOBAL), "flushing the file");
  if (!file.reset()) w.fail("closing the file");
}

/// One HDF dataset reference of the XDMF file.
std::string data_item(const std::string& dims, const char* number_type, int precision,
                      const std::string& dataset) {
  return fmt::format(
      "<DataItem Dimensions=\"{}\" NumberType=\"{}\" Precision=\"{}\" "
      "Format=\"HDF\">geometry.h5:{}</DataItem>",
      dims, number_type, precision, dataset);
}

std::string xdmf_text(const geometry::Mesh& m, const Derived& d) {
  const std::size_t np = m.points.size();
  const std::size_t nz = m.zones.size();
  const std::size_t nb = d.boundary_tag.size();
  std::ostringstream x;
  x << "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n"
    << "<Xdmf Version=\"3.0\">\n"
    << "  <Domain>\n"
    << "    <Grid Name=\"zones\" GridType=\"Uniform\">\n"
    << "      <Topology TopologyType=\"Tetrahedron\" NumberOfElements=\"" << nz
    << "\" NodesPerElement=\"4\">\n"
    << "        " << data_item(fmt::format("{} 4", nz), "UInt", 4, "/zones") << "\n"
    << "      </Topology>\n"
    << "      <Geometry GeometryType=\"XYZ\">\n"
    << "        " << data_item(fmt::format("{} 3", np), "Float", 8, "/points") << "\n"
    << "      </Geometry>\n"
    << "      <Attribute Name=\"grain\" AttributeType=\"Scalar\" Center=\"Cell\">\n"
    << "        " << data_item(fmt::format("{}", nz), "UInt", 4, "/zone_grain") << "\n"
    << "      </Attribute>\n"
    << "      <Attribute Name=\"volume\" AttributeType=\"Scalar\" Center=\"Cell\">\n"
    << "        " << data_item(fmt::format("{}", nz), "Float", 8, "/zone_volume") << "\n"
    << "      </Attribute>\n"
    << "    </Grid>\n"
    << "    <Grid Name=\"boundary\" GridType=\"Uniform\">\n"
    << "      <Topology TopologyType=\"Triangle\" NumberOfElements=\"" << nb
    << "\" NodesPerElement=\"3\">\n"
    << "        " << data_item(fmt::format("{} 3", nb), "UInt", 4, "/surface/boundary_triangles")
    << "\n"
    << "      </Topology>\n"
    << "      <Geometry GeometryType=\"XYZ\">\n"
    << "        " << data_item(fmt::format("{} 3", np), "Float", 8, "/points") << "\n"
    << "      </Geometry>\n"
    << "      <Attribute Name=\"boundary_tag\" AttributeType=\"Scalar\" Center=\"Cell\">\n"
    << "        " << data_item(fmt::format("{}", nb), "UChar", 1, "/surface/boundary_tag") << "\n"
    << "      </Attribute>\n"
    << "    </Grid>\n"
    << "  </Domain>\n"
    << "</Xdmf>\n";
  return x.str();
}

}  // namespace

void write_geometry(const std::string& dir, const geometry::Tessellation& t,
                    const geometry::Mesh& m, const std::string& scene_text,
                    const std::string& build) {
  const fs::path folder(dir);
  const fs::path h5 = folder / "geometry.h5";
  const fs::path h5_tmp = folder / "geometry.h5.tmp";
  const fs::path xdmf = folder / "geometry.xdmf";
  const fs::path xdmf_tmp = folder / "geometry.xdmf.tmp";

  const Derived d = derive(h5.string(), t, m);

  std::error_code ec;
  fs::create_directories(folder, ec);
  if (ec || !fs::is_directory(folder)) {
    throw std::runtime_error(fmt::format("cannot create output directory {}: {}", dir,
                                         ec ? ec.message() : "not a directory"));
  }

  {
    QuietHdf5 quiet;
    remove_quietly(h5_tmp);
    try {
      write_h5(h5_tmp.string(), t, m, d, scene_text, build);
    } catch (...) {
      remove_quietly(h5_tmp);
      throw;
    }
  }
  rename_or_throw(h5_tmp, h5);

  {
    std::ofstream out(xdmf_tmp, std::ios::binary | std::ios::trunc);
    if (!out)
      throw std::runtime_error(fmt::format("cannot write {}: cannot create it", xdmf_tmp.string()));
    out << xdmf_text(m, d);
    out.close();
    if (!out) {
      remove_quietly(xdmf_tmp);
      throw std::runtime_error(fmt::format("cannot write {}: write failed", xdmf_tmp.string()));
    }
  }
  rename_or_throw(xdmf_tmp, xdmf);
}

}  // namespace gbm::io
