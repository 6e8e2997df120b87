// Tests of engine/protocols/brazilian: the small disc of apps/scenes/brazilian-small.toml.

#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>

#include "engine/core/diagnostics.hpp"
#include "engine/geometry/tessellation.hpp"
#include "engine/geometry/zoning.hpp"
#include "engine/model/model.hpp"
#include "engine/protocols/brazilian.hpp"
#include "io/scene.hpp"

using namespace gbm;

TEST_CASE("A small Brazilian disc splits in tension at a load consistent with 2P / (pi D t)",
          "[protocols][slow]") {
  const io::Scene scene = io::load_scene(GBM_SCENES "/brazilian-small.toml");
  const geometry::Tessellation t = geometry::tessellate(scene.specimen);
  const geometry::Mesh mesh = geometry::zone_tessellation(t, scene.specimen.zoning);
  model::Model m = model::build_model(mesh, scene.material);
  protocols::Observer none;
  const protocols::BrazilianResult r =
      protocols::run_brazilian(m, &mesh, scene.solver, scene.brazilian, none);
  INFO("BTS " << r.tensile_strength * 1e-6 << " MPa, peak " << r.peak_load << " N, cycles "
              << r.cycles << ", cracks " << r.cracks_tensile << " / " << r.cracks_shear);
  CHECK(r.diameter == Approx(0.012).epsilon(0.01));
  CHECK(r.thickness == Approx(0.006).epsilon(1e-9));
  CHECK(r.strip_points >= 4);
  CHECK(r.stop_reason == "post-peak");
  CHECK(r.tensile_strength ==
        Approx(2.0 * r.peak_load / (std::numbers::pi * r.diameter * r.thickness)));
  // The disc fails by tension: more tensile than shear cracks, and a strength of the order of the
  // contacts' tensile strength (a splitting disc of few grains: between 0.2 T and 2 T).
  CHECK(r.cracks_tensile > r.cracks_shear);
  const double T = scene.material.contact.tensile_strength;
  CHECK(r.tensile_strength > 0.2 * T);
  CHECK(r.tensile_strength < 2.0 * T);
  // The load rises linearly before the peak: at 25 % and 50 % of the peak load the closure
  // doubles (within 10 %).
  const auto& closure = r.series[2];
  const auto& load = r.series[3];
  auto at = [&](double level) {
    for (std::size_t i = 1; i < load.size(); ++i)
      if (load[i] >= level && load[i - 1] < level)
        return closure[i - 1] +
               (level - load[i - 1]) / (load[i] - load[i - 1]) * (closure[i] - closure[i - 1]);
    return closure.back();
  };
  CHECK(at(0.5 * r.peak_load) == Approx(2.0 * at(0.25 * r.peak_load)).epsilon(0.10));
}
