// Tests of the Neper .tess reader and writer (io/neper_tess) on a hand-written two-cube file, with
// the Tessellation that geometry::build_tessellation makes of the cells read; and of the scene
// loader reading grains.tess_file.

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "engine/core/diagnostics.hpp"
#include "engine/geometry/imported_cells.hpp"
#include "engine/geometry/tessellation.hpp"
#include "io/neper_tess.hpp"
#include "io/scene.hpp"

namespace {

using gbm::geometry::Boundary;
using gbm::geometry::Tessellation;
namespace fs = std::filesystem;

const std::string two_cubes = std::string(GBM_TEST_DATA) + "/two_cubes.tess";

/// A fresh directory under the system temporary directory, removed at the end of the test.
struct TempDir {
  fs::path path;
  TempDir() {
    std::random_device rd;
    path = fs::temp_directory_path() / ("gbm_neper_" + std::to_string(rd()) + std::to_string(rd()));
    fs::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void write_text(const fs::path& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
}

/// Replaces the only occurrence of `from` in `text` by `to`.
std::string replace_once(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  REQUIRE(at != std::string::npos);
  REQUIRE(text.find(from, at + 1) == std::string::npos);
  return text.replace(at, from.size(), to);
}

/// 1-based line of the first occurrence of `needle` in `text`.
int line_of(const std::string& text, const std::string& needle) {
  const auto at = text.find(needle);
  REQUIRE(at != std::string::npos);
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<long>(at), '\n'));
}

Eigen::Vector3d newell_normal(const Tessellation& t, std::size_t f) {
  Eigen::Vector3d n = Eigen::Vector3d::Zero();
  const auto loop = t.face(f);
  for (std::size_t k = 0; k < loop.size(); ++k) {
    n += t.vertices[loop[k]].cross(t.vertices[loop[(k + 1) % loop.size()]]);
  }
  return n;
}

Eigen::Vector3d face_centre(const Tessellation& t, std::size_t f) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (auto v : t.face(f)) c += t.vertices[v];
  return c / static_cast<double>(t.face(f).size());
}

Eigen::Vector3d grain_centre(const Tessellation& t, std::size_t g) {
  std::set<std::uint32_t> ids;
  for (auto f : t.grain(g)) {
    for (auto v : t.face(f)) ids.insert(v);
  }
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (auto v : ids) c += t.vertices[v];
  return c / static_cast<double>(ids.size());
}

/// Grain volume by the divergence theorem over fan-triangulated faces.
double grain_volume(const Tessellation& t, std::size_t g) {
  double v = 0.0;
  for (auto f : t.grain(g)) {
    const auto loop = t.face(f);
    const double sign = t.outward(f, g) ? 1.0 : -1.0;
    for (std::size_t k = 1; k + 1 < loop.size(); ++k) {
      v += sign * t.vertices[loop[0]].dot(t.vertices[loop[k]].cross(t.vertices[loop[k + 1]])) / 6.0;
    }
  }
  return v;
}

/// Every face loop is CCW seen from outside its front grain (and inside its back grain).
void require_outward_loops(const Tessellation& t) {
  for (std::size_t f = 0; f < t.face_count(); ++f) {
    const Eigen::Vector3d n = newell_normal(t, f);
    REQUIRE(n.norm() > 0.0);
    CHECK(n.dot(face_centre(t, f) - grain_centre(t, t.face_front[f])) > 0.0);
    if (t.shared(f)) CHECK(n.dot(face_centre(t, f) - grain_centre(t, t.face_back[f])) < 0.0);
  }
}

/// The Tessellation of a .tess file: the io reader, then the geometry builder.
Tessellation read_tessellation(const std::string& path, double length_scale = 1.0) {
  return gbm::geometry::build_tessellation(gbm::io::read_neper_tess(path, length_scale));
}

gbm::Diagnostic diagnostic_of(const std::string& path) {
  try {
    read_tessellation(path);
  } catch (const gbm::InputError& e) {
    REQUIRE(e.diagnostics().size() == 1);
    return e.diagnostics().front();
  }
  FAIL("read_neper_tess did not throw InputError for " << path);
  return {};
}

}  // namespace

TEST_CASE("read_neper_tess reads two unit cubes with faces, tags and seeds",
          "[io][geometry][fast]") {
  const Tessellation t = read_tessellation(two_cubes);

  REQUIRE(t.vertices.size() == 12);
  REQUIRE(t.grain_count() == 2);
  REQUIRE(t.face_count() == 11);
  REQUIRE(t.face_offsets.size() == 12);
  CHECK(t.vertices[2].isApprox(Eigen::Vector3d(2, 0, 0)));
  CHECK(t.vertices[10].isApprox(Eigen::Vector3d(1, 1, 1)));

  // One shared face (Neper face 2, the plane x = 1), front = grain 0, back = grain 1.
  std::vector<std::size_t> shared;
  for (std::size_t f = 0; f < t.face_count(); ++f) {
    if (t.shared(f)) shared.push_back(f);
  }
  REQUIRE(shared == std::vector<std::size_t>{1});
  CHECK(t.face_front[1] == 0);
  CHECK(t.face_back[1] == 1);
  CHECK(t.face_boundary[1] == Boundary::interior);
  CHECK(newell_normal(t, 1).normalized().isApprox(Eigen::Vector3d(1, 0, 0)));

  // Ten boundary faces with their box tags.
  const std::vector<Boundary> tags{Boundary::x_min,  Boundary::interior, Boundary::y_min,
                                   Boundary::y_max,  Boundary::bottom,   Boundary::top,
                                   Boundary::x_max,  Boundary::y_min,    Boundary::y_max,
                                   Boundary::bottom, Boundary::top};
  for (std::size_t f = 0; f < t.face_count(); ++f) {
    INFO("face " << f);
    CHECK(t.face_boundary[f] == tags[f]);
    if (f != 1) {
      CHECK(t.face_back[f] == -1);
      CHECK(t.face_front[f] == (f < 6 ? 0 : 1));
    }
  }

  // Grain face lists, ascending.
  CHECK(std::vector<std::uint32_t>(t.grain(0).begin(), t.grain(0).end()) ==
        std::vector<std::uint32_t>{0, 1, 2, 3, 4, 5});
  CHECK(std::vector<std::uint32_t>(t.grain(1).begin(), t.grain(1).end()) ==
        std::vector<std::uint32_t>{1, 6, 7, 8, 9, 10});

  require_outward_loops(t);
  CHECK(grain_volume(t, 0) == Approx(1.0).epsilon(1e-12));
  CHECK(grain_volume(t, 1) == Approx(1.0).epsilon(1e-12));
  CHECK(t.domain_volume == Approx(2.0).epsilon(1e-12));
  CHECK(gbm::geometry::check_tessellation(t).empty());
  const auto measured = gbm::geometry::measure_grains(t);
  CHECK(measured.volume[0] == Approx(1.0).epsilon(1e-12));
  CHECK(measured.volume[1] == Approx(1.0).epsilon(1e-12));

  // Seeds and weights from **cell *seed.
  REQUIRE(t.seeds.size() == 2);
  CHECK(t.seeds[0].isApprox(Eigen::Vector3d(0.5, 0.5, 0.5)));
  CHECK(t.seeds[1].isApprox(Eigen::Vector3d(1.5, 0.5, 0.5)));
  REQUIRE(t.weights.size() == 2);
  CHECK(t.weights[0] == Approx(0.25));
  CHECK(t.weights[1] == Approx(0.5));

  // Box domain from the bounding box.
  CHECK(t.domain.kind == gbm::geometry::DomainKind::box);
  CHECK(t.domain.box_size.isApprox(Eigen::Vector3d(2, 1, 1)));
  CHECK(t.domain_planes.size() == 6);
}

TEST_CASE("read_neper_tess scales coordinates by length_scale", "[io][geometry][fast]") {
  const Tessellation t = read_tessellation(two_cubes, 1e-3);
  REQUIRE(t.vertices.size() == 12);
  CHECK(t.vertices[2].isApprox(Eigen::Vector3d(2e-3, 0, 0)));
  CHECK(t.vertices[11].isApprox(Eigen::Vector3d(2e-3, 1e-3, 1e-3)));
  CHECK(grain_volume(t, 0) == Approx(1e-9).epsilon(1e-12));
  CHECK(grain_volume(t, 1) == Approx(1e-9).epsilon(1e-12));
  CHECK(t.domain_volume == Approx(2e-9).epsilon(1e-12));
  CHECK(t.domain.box_size.isApprox(Eigen::Vector3d(2e-3, 1e-3, 1e-3)));
  CHECK(t.seeds[1].isApprox(Eigen::Vector3d(1.5e-3, 0.5e-3, 0.5e-3)));
  CHECK(t.weights[1] == Approx(0.5e-3));
  CHECK(t.face_boundary[6] == Boundary::x_max);
  require_outward_loops(t);
}

TEST_CASE("read_neper_tess fixes loops whose orientation disagrees with their sign",
          "[io][geometry][fast]") {
  // Face 1 (x = 0) written clockwise seen from outside its polyhedron.
  TempDir dir;
  const fs::path path = dir.path / "reversed.tess";
  write_text(path, replace_once(read_text(two_cubes), "   1 4 1 7 10 4\n", "   1 4 1 4 10 7\n"));
  const Tessellation t = read_tessellation(path.string());
  require_outward_loops(t);
  CHECK(newell_normal(t, 0).normalized().isApprox(Eigen::Vector3d(-1, 0, 0)));
  CHECK(t.face_boundary[0] == Boundary::x_min);
  CHECK(grain_volume(t, 0) == Approx(1.0).epsilon(1e-12));
}

TEST_CASE("read_neper_tess without *seed uses grain centroids and zero weights",
          "[io][geometry][fast]") {
  TempDir dir;
  const fs::path path = dir.path / "no_seed.tess";
  write_text(path,
             replace_once(read_text(two_cubes),
                          "  *seed\n"
                          "   1 0.500000000000 0.500000000000 0.500000000000 0.250000000000\n"
                          "   2 1.500000000000 0.500000000000 0.500000000000 0.500000000000\n",
                          ""));
  const Tessellation t = read_tessellation(path.string());
  REQUIRE(t.seeds.size() == 2);
  CHECK(t.seeds[0].isApprox(Eigen::Vector3d(0.5, 0.5, 0.5)));
  CHECK(t.seeds[1].isApprox(Eigen::Vector3d(1.5, 0.5, 0.5)));
  CHECK(t.weights == std::vector<double>{0.0, 0.0});
}

TEST_CASE("read_neper_tess tags a non-box domain with lateral faces", "[io][geometry][fast]") {
  // Move the top edge of the x = 2 side to x = 1.5: that side leans, so the domain is no box.
  TempDir dir;
  const fs::path path = dir.path / "leaning.tess";
  std::string text = read_text(two_cubes);
  text = replace_once(text, "   9  2.000000000000 0.000000000000 1.000000000000",
                      "   9  1.500000000000 0.000000000000 1.000000000000");
  text = replace_once(text, "  12  2.000000000000 1.000000000000 1.000000000000",
                      "  12  1.500000000000 1.000000000000 1.000000000000");
  text = replace_once(text, "  *general\n   cube\n", "  *general\n   poly\n");
  write_text(path, text);
  const Tessellation t = read_tessellation(path.string());

  const std::vector<Boundary> tags{Boundary::lateral, Boundary::interior, Boundary::lateral,
                                   Boundary::lateral, Boundary::bottom,   Boundary::top,
                                   Boundary::lateral, Boundary::lateral,  Boundary::lateral,
                                   Boundary::bottom,  Boundary::top};
  for (std::size_t f = 0; f < t.face_count(); ++f) {
    INFO("face " << f);
    CHECK(t.face_boundary[f] == tags[f]);
  }
  require_outward_loops(t);
  CHECK(grain_volume(t, 0) == Approx(1.0).epsilon(1e-12));
  CHECK(grain_volume(t, 1) == Approx(0.75).epsilon(1e-12));
  CHECK(t.domain_volume == Approx(1.75).epsilon(1e-12));
  CHECK(gbm::geometry::check_tessellation(t).empty());
  CHECK(t.domain.kind == gbm::geometry::DomainKind::cylinder);
  CHECK(t.domain.diameter == Approx(2.0));
  CHECK(t.domain.height == Approx(1.0));
  CHECK(t.domain.facets == 4);

  // The same file with the domain type "cube" is still tagged by position where it can be.
  const fs::path cube_path = dir.path / "leaning_cube.tess";
  write_text(cube_path, replace_once(text, "  *general\n   poly\n", "  *general\n   cube\n"));
  const Tessellation c = read_tessellation(cube_path.string());
  CHECK(c.domain.kind == gbm::geometry::DomainKind::box);
  CHECK(c.face_boundary[0] == Boundary::x_min);
  CHECK(c.face_boundary[6] == Boundary::lateral);
}

TEST_CASE("write_neper_tess round-trips through read_neper_tess", "[io][geometry][fast]") {
  const double scale = GENERATE(1.0, 1e-3);
  INFO("length_scale " << scale);
  const Tessellation a = read_tessellation(two_cubes, scale);
  TempDir dir;
  const fs::path path = dir.path / "copy.tess";
  gbm::io::write_neper_tess(a, path.string(), scale);
  const Tessellation b = read_tessellation(path.string(), scale);

  REQUIRE(b.vertices.size() == a.vertices.size());
  for (std::size_t v = 0; v < a.vertices.size(); ++v) {
    CHECK((b.vertices[v] - a.vertices[v]).norm() <=
          1e-15 * std::max(1.0, a.vertices[v].norm()) * scale);
  }
  CHECK(b.face_offsets == a.face_offsets);
  CHECK(b.face_vertices == a.face_vertices);
  CHECK(b.face_front == a.face_front);
  CHECK(b.face_back == a.face_back);
  CHECK(b.face_boundary == a.face_boundary);
  CHECK(b.grain_face_offsets == a.grain_face_offsets);
  CHECK(b.grain_faces == a.grain_faces);
  REQUIRE(b.seeds.size() == a.seeds.size());
  for (std::size_t g = 0; g < a.seeds.size(); ++g) {
    CHECK(b.seeds[g].isApprox(a.seeds[g], 1e-15));
    CHECK(b.weights[g] == Approx(a.weights[g]).epsilon(1e-15));
  }
  CHECK(b.domain.kind == a.domain.kind);
  CHECK(gbm::geometry::check_tessellation(b).empty());
  CHECK(b.domain_volume == Approx(a.domain_volume).epsilon(1e-14));

  // The written domain section lists the six box sides.
  const std::string text = read_text(path.string());
  CHECK(text.rfind("***tess\n **format\n   3.4\n", 0) == 0);
  for (const char* label : {"x0\n", "x1\n", "y0\n", "y1\n", "z0\n", "z1\n", "x0y0z0\n"}) {
    CHECK(text.find(label) != std::string::npos);
  }
}

TEST_CASE("read_neper_tess reports bad files with file and line", "[io][geometry][fast]") {
  SECTION("truncated file") {
    const std::string path = std::string(GBM_TEST_DATA) + "/bad_truncated.tess";
    const gbm::Diagnostic d = diagnostic_of(path);
    CHECK(d.file == path);
    CHECK(d.line > 0);
    CHECK(d.message.find("file ends inside **face") != std::string::npos);
  }
  SECTION("a declared count the file cannot hold is refused before it is allocated") {
    // 1e9 vertices or 4e9 faces in a file of a few hundred tokens: refused at the count's line,
    // instead of an out-of-memory (exit 1) while the records were allocated.
    const std::string text = read_text(std::string(GBM_TEST_DATA) + "/two_cubes.tess");
    TempDir dir;
    for (const auto& [from, to] :
         {std::pair<std::string, std::string>{" **vertex\n 12\n", " **vertex\n 1000000000\n"},
          {" **face\n 11\n", " **face\n 4000000000\n"}}) {
      const fs::path path = dir.path / "huge.tess";
      write_text(path, replace_once(text, from, to));
      const gbm::Diagnostic d = diagnostic_of(path.string());
      INFO(d.format());
      CHECK(d.line == line_of(replace_once(text, from, to), to.substr(to.rfind(' ') + 1)));
      CHECK(d.message.find("more records than the") != std::string::npos);
    }
  }
  SECTION("missing file") {
    const std::string path = std::string(GBM_TEST_DATA) + "/no_such_file.tess";
    const gbm::Diagnostic d = diagnostic_of(path);
    CHECK(d.file == path);
    CHECK(d.message.find("cannot open file") != std::string::npos);
  }
  SECTION("out-of-range vertex id") {
    TempDir dir;
    const fs::path path = dir.path / "bad_vertex.tess";
    // The vertex line of face 6 refers to vertex 13 of 12.
    const std::string text =
        replace_once(read_text(two_cubes), "   6 4 7 8 11 10\n", "   6 4 7 8 13 10\n");
    write_text(path, text);
    const gbm::Diagnostic d = diagnostic_of(path.string());
    CHECK(d.file == path.string());
    CHECK(d.line == line_of(text, "   6 4 7 8 13 10\n"));
    CHECK(d.value == "13");
    CHECK(d.message == "expected a vertex id between 1 and 12");
  }
  SECTION("bad real number") {
    TempDir dir;
    const fs::path path = dir.path / "bad_number.tess";
    const std::string text =
        replace_once(read_text(two_cubes), "   3  2.000000000000 0.000000000000",
                     "   3  2.0x0000000000 0.000000000000");
    write_text(path, text);
    const gbm::Diagnostic d = diagnostic_of(path.string());
    CHECK(d.line == line_of(text, "2.0x"));
    CHECK(d.value == "2.0x0000000000");
    CHECK(d.message.find("expected a real number") != std::string::npos);
  }
  SECTION("face listed with the same sign twice") {
    TempDir dir;
    const fs::path path = dir.path / "bad_sign.tess";
    write_text(path, replace_once(read_text(two_cubes), "   2 6 -2 7 8 9 10 11\n",
                                  "   2 6 2 7 8 9 10 11\n"));
    const gbm::Diagnostic d = diagnostic_of(path.string());
    CHECK(d.line > 0);
    CHECK(d.value == "2");
    CHECK(d.message.find("opposite sign") != std::string::npos);
  }
  SECTION("missing ***end") {
    TempDir dir;
    const fs::path path = dir.path / "no_end.tess";
    write_text(path, replace_once(read_text(two_cubes), "***end\n", ""));
    const gbm::Diagnostic d = diagnostic_of(path.string());
    CHECK(d.line > 0);
    CHECK(d.message.find("***end") != std::string::npos);
  }
}

TEST_CASE("read_neper_tess gives plain cells in m with the lines of their ids", "[io][fast]") {
  const gbm::geometry::ImportedCells c = gbm::io::read_neper_tess(two_cubes, 1e-3);
  const std::string text = read_text(two_cubes);

  REQUIRE(c.vertices.size() == 12);
  CHECK(c.vertices[2].isApprox(Eigen::Vector3d(2e-3, 0, 0)));
  REQUIRE(c.face_count() == 11);
  // Loops as written, 0-based.
  CHECK(std::vector<std::uint32_t>(c.face(0).begin(), c.face(0).end()) ==
        std::vector<std::uint32_t>{0, 6, 9, 3});
  REQUIRE(c.polyhedron_count() == 2);
  REQUIRE(c.polyhedron(1).size() == 6);
  CHECK(c.polyhedron(1)[0].face == 1);
  CHECK_FALSE(c.polyhedron(1)[0].front);
  CHECK(c.polyhedron(1)[1].face == 6);
  CHECK(c.polyhedron(1)[1].front);
  REQUIRE(c.seeds.size() == 2);
  CHECK(c.seeds[1].isApprox(Eigen::Vector3d(1.5e-3, 0.5e-3, 0.5e-3)));
  CHECK(c.weights == std::vector<double>{0.25e-3, 0.5e-3});
  CHECK(c.domain_type == "cube");

  CHECK(c.origin.file == two_cubes);
  REQUIRE(c.origin.face_lines.size() == 11);
  CHECK(c.origin.face_lines[0] == line_of(text, "   1 4 1 7 10 4\n"));
  CHECK(c.origin.face_lines[10] == line_of(text, "  11 4 8 9 12 11\n"));
  REQUIRE(c.origin.polyhedron_lines.size() == 2);
  CHECK(c.origin.polyhedron_lines[1] == line_of(text, "   2 6 -2 7 8 9 10 11\n"));
  REQUIRE(c.origin.polyhedron_face_lines.size() == 12);
  CHECK(c.origin.polyhedron_face_lines[6] == line_of(text, "   2 6 -2 7 8 9 10 11\n"));
}

TEST_CASE("build_tessellation reports inconsistent cells at the lines of the file",
          "[io][geometry][fast]") {
  TempDir dir;
  const fs::path path = dir.path / "cells.tess";
  const auto check = [&](const std::string& text, const std::string& line_text,
                         const std::string& value, const std::string& message) {
    write_text(path, text);
    // The io reader accepts the file: these are problems of the cells, found by the builder.
    const gbm::geometry::ImportedCells cells = gbm::io::read_neper_tess(path.string());
    try {
      gbm::geometry::build_tessellation(cells);
      FAIL("build_tessellation did not throw InputError");
    } catch (const gbm::InputError& e) {
      REQUIRE(e.diagnostics().size() == 1);
      const gbm::Diagnostic& d = e.diagnostics().front();
      CHECK(d.file == path.string());
      CHECK(d.line == line_of(text, line_text));
      CHECK(d.value == value);
      CHECK(d.message == message);
    }
  };
  const std::string cubes = read_text(two_cubes);
  SECTION("a face listed with the same sign twice") {
    const std::string line = "   2 6 2 7 8 9 10 11\n";
    check(replace_once(cubes, "   2 6 -2 7 8 9 10 11\n", line), line, "2",
          "expected face 2 with the opposite sign: polyhedron 1 already lists it with this sign");
  }
  SECTION("a face listed twice by one polyhedron") {
    const std::string line = "   1 6 1 2 3 4 5 5\n";
    check(replace_once(cubes, "   1 6 1 2 3 4 5 6\n", line), line, "5",
          "expected each face once per polyhedron: polyhedron 1 lists face 5 twice");
  }
  SECTION("a face no polyhedron lists") {
    check(replace_once(cubes, "   2 6 -2 7 8 9 10 11\n", "   2 5 -2 7 8 9 10\n"),
          "  11 4 8 9 12 11\n", "11", "expected face 11 to belong to a polyhedron");
  }
  SECTION("a polyhedron without volume") {
    // The x = 2 side moved onto x = 1 flattens grain 2.
    std::string text = cubes;
    for (const char* vertex : {"   3  2.000000000000 0.000000000000 0.000000000000     0\n",
                               "   6  2.000000000000 1.000000000000 0.000000000000     0\n",
                               "   9  2.000000000000 0.000000000000 1.000000000000     0\n",
                               "  12  2.000000000000 1.000000000000 1.000000000000     0\n"}) {
      std::string moved = vertex;
      moved.replace(moved.find("2.0"), 3, "1.0");
      text = replace_once(text, vertex, moved);
    }
    check(text, "   2 6 -2 7 8 9 10 11\n", "2",
          "expected polyhedron 2 to enclose a positive volume");
  }
}

TEST_CASE("build_tessellation refuses cells whose ids do not fit together", "[geometry][fast]") {
  gbm::geometry::ImportedCells c = gbm::io::read_neper_tess(two_cubes);
  c.face_vertices[3] = 12;  // vertex 13 of 12
  CHECK_THROWS_AS(gbm::geometry::build_tessellation(c), std::invalid_argument);
  c = gbm::io::read_neper_tess(two_cubes);
  c.seeds.pop_back();
  CHECK_THROWS_AS(gbm::geometry::build_tessellation(c), std::invalid_argument);
}

TEST_CASE("the scene loader reads grains.tess_file, and tessellate builds its cells",
          "[io][fast]") {
  TempDir dir;
  const fs::path scene = dir.path / "scene.toml";
  write_text(scene,
             "[grains]\ntess_file = '" + two_cubes + "'\ntess_unit = \"mm\"\nregularisation = 0\n");
  const gbm::io::Scene s = gbm::io::load_scene(scene.string());
  const gbm::geometry::GrainSpec& grains = s.specimen.grains;
  REQUIRE(grains.imported_cells != nullptr);
  CHECK(grains.imported_cells->polyhedron_count() == 2);
  CHECK(grains.imported_cells->vertices[11].isApprox(Eigen::Vector3d(2e-3, 1e-3, 1e-3)));
  CHECK(grains.imported_cells->origin.file == grains.tess_file);

  // The same Tessellation as the io reader and the geometry builder make of the file.
  gbm::geometry::TessellationReport report;
  const Tessellation t = gbm::geometry::tessellate(s.specimen, &report);
  const Tessellation direct = read_tessellation(two_cubes, 1e-3);
  CHECK(report.seeds == 2);
  CHECK(t.vertices == direct.vertices);
  CHECK(t.face_vertices == direct.face_vertices);
  CHECK(t.face_front == direct.face_front);
  CHECK(t.face_back == direct.face_back);
  CHECK(t.face_boundary == direct.face_boundary);
  CHECK(t.grain_faces == direct.grain_faces);
  CHECK(t.seeds == direct.seeds);
  CHECK(t.weights == direct.weights);
  CHECK(t.domain_volume == direct.domain_volume);

  // A spec naming a .tess file whose cells were not read is refused, not generated.
  gbm::geometry::SpecimenSpec spec = s.specimen;
  spec.grains.imported_cells = nullptr;
  try {
    gbm::geometry::tessellate(spec);
    FAIL("expected an InputError");
  } catch (const gbm::InputError& e) {
    REQUIRE(e.diagnostics().size() == 1);
    CHECK(e.diagnostics()[0].key == "grains.tess_file");
    CHECK(e.diagnostics()[0].file == grains.tess_file);
  }
}

TEST_CASE("a malformed .tess file is an input error of the scene, at the file's line",
          "[io][fast]") {
  TempDir dir;
  const fs::path tess = dir.path / "cells.tess";
  const std::string text = replace_once(read_text(two_cubes), "   3  2.000000000000 0.000000000000",
                                        "   3  2.0x0000000000 0.000000000000");
  write_text(tess, text);
  // A problem of the scene itself after the tess_file key: the scene's problems come first.
  const fs::path scene = dir.path / "scene.toml";
  write_text(scene, "[grains]\ntess_file = \"cells.tess\"\n[solver]\nbogus = 1\n");
  try {
    gbm::io::load_scene(scene.string());
    FAIL("expected an InputError");
  } catch (const gbm::InputError& e) {
    REQUIRE(e.diagnostics().size() == 2);
    const gbm::Diagnostic& own = e.diagnostics()[0];
    CHECK(own.file == scene.string());
    CHECK(own.key == "solver.bogus");
    CHECK(own.line == 4);
    const gbm::Diagnostic& d = e.diagnostics()[1];
    CHECK(fs::equivalent(d.file, tess));
    CHECK(d.line == line_of(text, "2.0x"));
    CHECK(d.value == "2.0x0000000000");
    CHECK(d.message == "expected a real number: a vertex coordinate");
    CHECK_THAT(e.what(), Catch::Contains("cells.tess:" + std::to_string(d.line) + ": "));
  }

  // A truncated file, alone.
  write_text(scene,
             "[grains]\ntess_file = '" + std::string(GBM_TEST_DATA) + "/bad_truncated.tess'\n");
  try {
    gbm::io::parse_scene(read_text(scene.string()), scene.string());
    FAIL("expected an InputError");
  } catch (const gbm::InputError& e) {
    REQUIRE(e.diagnostics().size() == 1);
    const gbm::Diagnostic& d = e.diagnostics()[0];
    CHECK(fs::equivalent(d.file, std::string(GBM_TEST_DATA) + "/bad_truncated.tess"));
    CHECK(d.line > 0);
    CHECK_THAT(d.message, Catch::Contains("file ends inside **face"));
  }
}
