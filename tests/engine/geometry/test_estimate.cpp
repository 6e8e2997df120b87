// Tests of engine/geometry/estimate: zones and memory before building, and the refusals.

#include <string>

#include <catch2/catch.hpp>

#include "engine/core/diagnostics.hpp"
#include "engine/geometry/estimate.hpp"
#include "engine/geometry/tessellation.hpp"
#include "engine/geometry/zoning.hpp"

using namespace gbm::geometry;

namespace {

SpecimenSpec small_cylinder(int grains) {
  SpecimenSpec s;
  s.domain.diameter = 0.01;
  s.domain.height = 0.02;
  s.domain.facets = 24;
  s.grains.count = grains;
  s.grains.morphology.iterations = 4;
  return s;
}

}  // namespace

TEST_CASE("estimate_size: zones of fan and refined zonings against built meshes",
          "[geometry][fast]") {
  SpecimenSpec s = small_cylinder(150);
  const Tessellation t = tessellate(s);
  const double fan = static_cast<double>(zone_tessellation(t, s.zoning).zones.size());
  CHECK(estimate_size(s).zones == Approx(fan).epsilon(0.15));
  s.zoning.mode = ZoningMode::refined;
  s.zoning.max_edge = 0.0007;
  const double refined = static_cast<double>(zone_tessellation(t, s.zoning).zones.size());
  INFO("fan " << fan << ", refined " << refined << ", estimated " << estimate_size(s).zones);
  CHECK(refined > 2.0 * fan);
  CHECK(estimate_size(s).zones == Approx(refined).epsilon(0.3));
  CHECK(estimate_size(s).aspect == Approx(2.0));
  CHECK(estimate_size(s).bytes > 2e3 * refined);
  // Sub-grains: the cells of a two-scale tessellation, each about a grain's zones.
  SpecimenSpec sub = small_cylinder(150);
  sub.grains.subgrains = 4;
  const double cells =
      static_cast<double>(zone_tessellation(tessellate(sub), sub.zoning).zones.size());
  INFO("sub-grains: " << cells << " zones, estimated " << estimate_size(sub).zones);
  CHECK(estimate_size(sub).zones == Approx(cells).epsilon(0.2));
}

TEST_CASE("check_size refuses needles, 2^32 zones and what does not fit in memory",
          "[geometry][fast]") {
  SpecimenSpec s = small_cylinder(5300);
  CHECK_NOTHROW(check_size(s, 24e9, "t"));
  auto message = [&](const SpecimenSpec& spec, double memory) {
    try {
      check_size(spec, memory, "t");
    } catch (const gbm::InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  SpecimenSpec needle = s;
  needle.domain.diameter = 1e-9;
  needle.domain.height = 10.0;
  CHECK(message(needle, 24e9).find("specimen.height") != std::string::npos);
  CHECK(message(needle, 24e9).find("<= 1000 x the smallest") != std::string::npos);
  SpecimenSpec fine = s;
  fine.zoning.mode = ZoningMode::refined;
  fine.zoning.max_edge = 5e-7;
  CHECK(message(fine, 24e9).find("zoning.max_edge") != std::string::npos);
  CHECK(message(fine, 24e9).find("fewer than 2^32 zones") != std::string::npos);
  // 5,300 grains need about 0.45 GB: refused on a machine of 100 MB, naming grains.count and
  // how much it would need.
  const std::string small_machine = message(s, 100e6);
  CHECK(small_machine.find("grains.count = 5300") != std::string::npos);
  CHECK(small_machine.find("GiB for about 1.8e+05 zones") != std::string::npos);
  CHECK(message(s, 0.0).empty());  // 0: memory unknown, not checked
  CHECK(physical_memory() > 0.0);
}
