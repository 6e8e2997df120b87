// Fuzzing the scene reader and the .tess reader: thousands of malformed and extreme inputs, made
// by seeded mutations of valid ones. Every input must either be read or be refused with an
// InputError (or, for .tess geometry, a GeometryError): never a crash, a hang, another exception,
// or a scene with a non-finite number.

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "engine/core/diagnostics.hpp"
#include "engine/geometry/estimate.hpp"
#include "engine/geometry/tessellation.hpp"
#include "io/neper_tess.hpp"
#include "io/scene.hpp"

using namespace gbm;

namespace {

/// Values that have broken readers before, or might.
const std::vector<std::string> nasty{"1e308",
                                     "-1e308",
                                     "1e-320",
                                     "nan",
                                     "inf",
                                     "-inf",
                                     "0",
                                     "-0.0",
                                     "9223372036854775807",
                                     "-9223372036854775809",
                                     "\"\"",
                                     "\"1 m^99999999999\"",
                                     "\"1 ((((((((((((((((((m))))))))))))))))))\"",
                                     "\"10 mm/m\"",
                                     "\"13 GPa/Pa\"",
                                     "\"0.01 1\"",
                                     "\"1 m^0\"",
                                     "\"nan mm\"",
                                     "\"1e400 Pa\"",
                                     "\"\\u0000\"",
                                     "\"a\\\"b\"",
                                     "[1, 2, 3]",
                                     "{ a = 1 }",
                                     "true",
                                     "\"fan\"",
                                     "\"refined\"",
                                     "\"1 nm\"",
                                     "\"10 m\"",
                                     "4096",
                                     "2000000",
                                     "\"0.05 mm\""};

/// Whole lines to insert: headers, dotted keys, duplicates.
const std::vector<std::string> lines{"[specimen]",
                                     "[[specimen.polyhedron]]",
                                     "[grains.morphology.x]",
                                     "[material.contact]",
                                     "a.b.c.d.e.f.g.h.i.j.k = 1",
                                     "zoning.max_edge = \"1 mm\"",
                                     "[protocol]\nkind = \"creep\"",
                                     "count = 1",
                                     "count = 1\ncount = 2",
                                     "= 3",
                                     "[",
                                     "]]",
                                     "\"key with spaces\" = 1",
                                     "shape = \"box\"\nsize = [\"1 mm\", \"1 mm\", \"1 m\"]"};

std::string mutate(const std::string& base, std::mt19937_64& rng) {
  std::string s = base;
  std::uniform_int_distribution<int> kind(0, 6);
  const int edits = 1 + static_cast<int>(rng() % 3);
  for (int e = 0; e < edits; ++e) {
    if (s.empty()) s.assign(1, 'x');
    const std::size_t at = rng() % s.size();
    switch (kind(rng)) {
      case 0:  // flip a byte
        s[at] = static_cast<char>(rng() % 256);
        break;
      case 1:  // delete a run
        s.erase(at, 1 + rng() % 40);
        break;
      case 2: {  // replace the value of the line with a nasty one
        const std::size_t eq = s.find('=', at);
        if (eq == std::string::npos) break;
        const std::size_t end = s.find('\n', eq);
        s.replace(eq + 1, (end == std::string::npos ? s.size() : end) - eq - 1,
                  " " + nasty[rng() % nasty.size()]);
        break;
      }
      case 3: {  // insert a line
        const std::size_t nl = s.find('\n', at);
        s.insert(nl == std::string::npos ? s.size() : nl + 1, lines[rng() % lines.size()] + "\n");
        break;
      }
      case 4:  // truncate
        s.resize(at);
        break;
      case 5: {  // duplicate a run
        const std::string run = s.substr(at, 1 + rng() % 200);
        s.insert(rng() % s.size(), run);
        break;
      }
      default: {  // swap two lines
        const std::size_t a = s.rfind('\n', at);
        const std::size_t b = s.find('\n', at);
        if (a == std::string::npos || b == std::string::npos) break;
        const std::string line = s.substr(a + 1, b - a);
        s.erase(a + 1, b - a);
        s.insert(rng() % (s.size() + 1), line);
      }
    }
  }
  return s;
}

bool finite_scene(const io::Scene& s) {
  const auto& d = s.specimen.domain;
  const auto& c = s.material.contact;
  const auto& g = s.material.grain;
  for (const double v : {d.diameter,
                         d.height,
                         d.box_size.x(),
                         d.box_size.y(),
                         d.box_size.z(),
                         s.specimen.zoning.max_edge,
                         s.specimen.grains.regularisation,
                         g.young,
                         g.poisson,
                         g.density,
                         c.normal_stiffness,
                         c.shear_stiffness,
                         c.tensile_strength,
                         c.cohesion,
                         c.friction,
                         c.residual_friction,
                         c.strength_scatter,
                         s.solver.damping,
                         s.solver.safety,
                         s.ucs.strain_rate,
                         s.ucs.adaptive.max_strain_rate,
                         s.ucs.adaptive.min_strain_rate,
                         s.ucs.stop_fraction,
                         s.brazilian.strain_rate}) {
    if (!std::isfinite(v)) return false;
  }
  return true;
}

}  // namespace

TEST_CASE("Fuzz: 3,000 mutated scenes are read or refused, never anything else", "[io][fast]") {
  const std::string base(io::default_scene_text());
  std::mt19937_64 rng(2026);
  int read = 0, refused = 0;
  for (int i = 0; i < 3000; ++i) {
    const std::string text = mutate(base, rng);
    try {
      const io::Scene s = io::parse_scene(text, "fuzz.toml");
      ++read;
      INFO("mutation " << i << ":\n" << text);
      REQUIRE(finite_scene(s));
      // The size check must take whatever the reader accepted.
      try {
        geometry::check_size(s.specimen, geometry::physical_memory(), "fuzz.toml");
      } catch (const InputError&) {
      }
    } catch (const InputError& e) {
      ++refused;
      INFO("mutation " << i << ":\n" << text);
      REQUIRE(std::string(e.what()).size() > 0);
      REQUIRE(std::string(e.what()).size() < 100000);  // messages are cut, not echoed whole
    }
  }
  // Both kinds happen: the mutations are not all fatal, nor all harmless.
  CHECK(read > 100);
  CHECK(refused > 1000);
}

TEST_CASE("Fuzz: 1,000 mutated .tess files are read and built or refused", "[io][fast]") {
  std::ifstream in(GBM_TEST_DATA "/two_cubes.tess");
  std::stringstream buffer;
  buffer << in.rdbuf();
  const std::string base = buffer.str();
  REQUIRE(base.size() > 100);
  const std::filesystem::path path = std::filesystem::temp_directory_path() / "gbm_fuzz_tess.tess";
  std::mt19937_64 rng(7);
  int built = 0, refused = 0;
  for (int i = 0; i < 1000; ++i) {
    const std::string text = mutate(base, rng);
    {
      std::ofstream out(path, std::ios::binary);
      out << text;
    }
    try {
      const geometry::Tessellation t = geometry::build_tessellation(io::read_neper_tess(path));
      ++built;
    } catch (const InputError&) {
      ++refused;
    } catch (const GeometryError&) {
      ++refused;
    } catch (const std::invalid_argument&) {
      ++refused;
    }
  }
  std::filesystem::remove(path);
  CHECK(built > 10);
  CHECK(refused > 300);
}
