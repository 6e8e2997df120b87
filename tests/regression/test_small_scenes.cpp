// Regression: the small example scenes against their stored results
// (tests/regression/small_scenes.json; regenerate with tests/regression/regenerate.sh and explain
// the change in the commit). A change of behaviour beyond the tolerances below fails here.
//
// Tolerances: one build is deterministic to the last bit at any thread count, but builds for
// different instruction sets (GBM_NATIVE) differ in the last bits of the tessellation, and a
// brittle peak moves with them. A native (AVX-512) and a portable build measured: UCS +2.2 %,
// strain at peak +1.7 %, E 0.0 %, Poisson -0.08 %, tensile cracks before the peak -2.2 %, at
// the end -3.0 % (shear +1.7 %); BTS 0.0 %, closure -0.1 %, tensile cracks -2.8 %. Each tolerance
// is about twice that (docs/protocols.md, "Regression references"); the shear cracks before the
// UCS peak (73 against 58) are too few to check.

#include <catch2/catch.hpp>

#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "engine/geometry/tessellation.hpp"
#include "engine/geometry/zoning.hpp"
#include "engine/model/model.hpp"
#include "engine/protocols/brazilian.hpp"
#include "engine/protocols/ucs.hpp"
#include "io/scene.hpp"

using namespace gbm;

namespace {

/// The specimen of an example scene, built as `gbm run` builds it.
struct Specimen {
  io::Scene scene;
  geometry::Mesh mesh;
  model::Model model;
  explicit Specimen(const std::string& name)
      : scene(io::load_scene(std::string(GBM_SCENES "/") + name)),
        mesh(geometry::zone_tessellation(geometry::tessellate(scene.specimen),
                                         scene.specimen.zoning)),
        model(model::build_model(mesh, scene.material)) {}
};

nlohmann::json references() {
  std::ifstream in(GBM_SOURCE_DIR "/tests/regression/small_scenes.json");
  REQUIRE(in);
  return nlohmann::json::parse(in);
}

}  // namespace

TEST_CASE("Regression: the small UCS scene gives its stored results", "[regression][slow]") {
  const auto ref = references().at("ucs-small");
  Specimen s("ucs-small.toml");
  protocols::Observer none;
  const protocols::UcsResult r =
      protocols::run_ucs(s.model, &s.mesh, s.scene.solver, s.scene.ucs, none);
  const auto& p = r.properties;
  INFO("UCS " << p.peak * 1e-6 << " MPa, E " << p.young_secant * 1e-9 << " GPa, nu " << p.poisson
              << ", strain " << p.strain_at_peak << ", cracks " << r.cracks_tensile_pre_peak
              << " / " << r.cracks_shear_pre_peak << " before, " << r.cracks_tensile << " / "
              << r.cracks_shear << " at the end");
  CHECK(p.peak * 1e-6 == Approx(ref.at("ucs_MPa").get<double>()).epsilon(0.04));
  CHECK(p.young_secant * 1e-9 == Approx(ref.at("E_GPa").get<double>()).epsilon(0.005));
  CHECK(p.poisson == Approx(ref.at("poisson").get<double>()).epsilon(0.01));
  CHECK(p.strain_at_peak == Approx(ref.at("strain_at_peak").get<double>()).epsilon(0.04));
  CHECK(double(r.cracks_tensile_pre_peak) ==
        Approx(ref.at("cracks_tensile_pre_peak").get<double>()).epsilon(0.05));
  CHECK(double(r.cracks_tensile) == Approx(ref.at("cracks_tensile").get<double>()).epsilon(0.1));
  CHECK(double(r.cracks_shear) == Approx(ref.at("cracks_shear").get<double>()).epsilon(0.1));
}

TEST_CASE("Regression: the small Brazilian scene gives its stored results", "[regression][slow]") {
  const auto ref = references().at("brazilian-small");
  Specimen s("brazilian-small.toml");
  protocols::Observer none;
  const protocols::BrazilianResult r =
      protocols::run_brazilian(s.model, &s.mesh, s.scene.solver, s.scene.brazilian, none);
  INFO("BTS " << r.tensile_strength * 1e-6 << " MPa, closure " << r.closure_at_peak * 1e3
              << " mm, cracks " << r.cracks_tensile << " / " << r.cracks_shear);
  CHECK(r.tensile_strength * 1e-6 == Approx(ref.at("bts_MPa").get<double>()).epsilon(0.03));
  CHECK(r.closure_at_peak * 1e3 ==
        Approx(ref.at("closure_at_peak_mm").get<double>()).epsilon(0.03));
  CHECK(double(r.cracks_tensile) == Approx(ref.at("cracks_tensile").get<double>()).epsilon(0.1));
}
