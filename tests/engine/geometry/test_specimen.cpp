// The specimen spec's check (engine/geometry/specimen.cpp): a spec built in code is held to the
// same bounds as a scene's keys, and tessellate() refuses one outside them before any work.

#include <catch2/catch.hpp>

#include <limits>
#include <string>
#include <vector>

#include "engine/core/diagnostics.hpp"
#include "engine/geometry/specimen.hpp"
#include "engine/geometry/tessellation.hpp"

using namespace gbm;
using namespace gbm::geometry;

namespace {

/// The keys validate() names for `spec`, one per problem.
std::vector<std::string> refused_keys(const SpecimenSpec& spec) {
  try {
    validate(spec);
  } catch (const InputError& e) {
    std::vector<std::string> keys;
    for (const auto& d : e.diagnostics()) keys.push_back(d.key);
    return keys;
  }
  return {};
}

}  // namespace

TEST_CASE("The specimen check holds a spec built in code to its keys' bounds", "[geometry][fast]") {
  SpecimenSpec spec;
  CHECK(refused_keys(spec).empty());  // the defaults are in range

  SECTION("each key outside its bound is named, with its range and unit") {
    spec.domain.facets = max_facets + 1;
    spec.domain.height = 0.0;
    spec.grains.count = 0;
    spec.grains.regularisation = 0.6;
    spec.grains.morphology.roundness_mean = 1.0;
    try {
      validate(spec);
      FAIL("expected an InputError");
    } catch (const InputError& e) {
      const auto& d = e.diagnostics();
      REQUIRE(d.size() == 5);
      CHECK(d[0].key == "specimen.height");
      CHECK(d[0].unit == "length (m)");
      CHECK(d[0].range == "> 0 and <= 10 m");
      CHECK(d[1].key == "specimen.facets");
      CHECK(d[1].value == "257");
      CHECK(d[1].range == ">= 3 and <= 256");
      CHECK(d[2].key == "grains.count");
      CHECK(d[3].key == "grains.morphology.roundness_mean");
      CHECK(d[4].key == "grains.regularisation");
    }
  }

  SECTION("the box's edges and the polyhedra's coordinates, by the specimen's shape") {
    spec.domain.kind = DomainKind::box;
    spec.domain.box_size = {0.01, 20.0, 0.01};
    spec.domain.facets = 0;  // a cylinder's key: not read for a box
    CHECK(refused_keys(spec) == std::vector<std::string>{"specimen.size"});
    spec.domain.kind = DomainKind::polyhedra;
    spec.domain.polyhedra = {{{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 11}}}};
    spec.grains.count = 0;  // the polyhedra are the grains
    CHECK(refused_keys(spec) == std::vector<std::string>{"specimen.polyhedron.vertices"});
  }

  SECTION("sub-grains: in range, within the cells' bound, for generated grains only") {
    spec.grains.subgrains = 0;
    CHECK(refused_keys(spec) == std::vector<std::string>{"grains.subgrains"});
    spec.grains.subgrains = 4;
    spec.grains.count = 1'000'000;  // 4 million cells
    CHECK(refused_keys(spec) == std::vector<std::string>{"grains.subgrains"});
    spec.grains.count = 100;
    CHECK(refused_keys(spec).empty());
    spec.domain.kind = DomainKind::polyhedra;
    spec.domain.polyhedra = {{{{0, 0, 0}, {0.001, 0, 0}, {0, 0.001, 0}, {0, 0, 0.001}}}};
    CHECK(refused_keys(spec) == std::vector<std::string>{"grains.subgrains"});
  }

  SECTION("tessellate() refuses the spec before it seeds a grain") {
    spec.grains.count = 3'000'000;
    CHECK_THROWS_AS(tessellate(spec), InputError);
  }

  SECTION("NaN is in no bound") {
    spec.domain.diameter = std::numeric_limits<double>::quiet_NaN();
    CHECK(refused_keys(spec) == std::vector<std::string>{"specimen.diameter"});
  }
}
