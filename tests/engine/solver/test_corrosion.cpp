// Tests of engine/solver/corrosion: the degradation law over a model's sub-contacts.

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "engine/core/diagnostics.hpp"
#include "engine/geometry/tessellation.hpp"
#include "engine/geometry/zoning.hpp"
#include "engine/model/model.hpp"
#include "engine/solver/corrosion.hpp"

using namespace gbm;

namespace {

/// 30 grains in a 4 mm box with the default (scattered) material, and a random stress state on
/// every sub-contact: tension and compression, shear up to near the strengths; a few broken.
model::Model stressed_model(const model::Material& material = {}) {
  geometry::SpecimenSpec spec;
  spec.domain.kind = geometry::DomainKind::box;
  spec.domain.box_size = Eigen::Vector3d(0.004, 0.004, 0.004);
  spec.grains.count = 30;
  spec.grains.morphology.iterations = 4;
  const geometry::Mesh mesh = geometry::zone_tessellation(geometry::tessellate(spec), spec.zoning);
  model::Model m = model::build_model(mesh, material);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  auto& c = m.contacts;
  for (std::size_t i = 0; i < c.size(); ++i) {
    // From 0.95 T in tension to 2.7 T in compression (sn is compression-positive).
    c.sn[i] = std::max(2.7 * c.tensile_strength[i] * u(rng), -0.95 * c.tensile_strength[i]);
    c.tx[i] = 0.5 * c.cohesion[i] * u(rng);
    c.ty[i] = 0.5 * c.cohesion[i] * u(rng);
    c.tz[i] = 0.0;
    if (i % 17 == 0) c.state[i] = model::ContactState::broken_tension;
  }
  return m;
}

const kernels::CorrosionLaw law{1.8e3, 3.5e-8, 1.8e3, 3.5e-8};  // the paper's UCS values

}  // namespace

TEST_CASE(
    "Corrosion over a model: each intact sub-contact's rate is the kernel's, broken ones "
    "have none, and the thresholds are 0.4 of the initial strengths or absolute",
    "[solver][corrosion][fast]") {
  const model::Model m = stressed_model();
  const solver::Corrosion corrosion(m, {law});
  std::vector<double> rate(m.contacts.size());
  corrosion.rates(m, rate);
  const auto& c = m.contacts;
  std::size_t active = 0;
  for (std::uint32_t i = 0; i < c.size(); ++i) {
    CHECK(corrosion.threshold_tension(i) == 0.4 * c.tensile_strength0[i]);
    CHECK(corrosion.threshold_shear(i) == 0.4 * c.cohesion0[i]);
    if (c.state[i] != model::ContactState::intact) {
      CHECK(rate[i] == 0.0);
      continue;
    }
    const double shear = std::sqrt(c.tx[i] * c.tx[i] + c.ty[i] * c.ty[i]);
    const kernels::ReactionStress s = kernels::reaction_stress(c.sn[i], shear, c.tan_friction[i]);
    CHECK(rate[i] ==
          kernels::degradation_rate(law, s, 0.4 * c.tensile_strength0[i], 0.4 * c.cohesion0[i]));
    active += rate[i] > 0;
  }
  // The random stresses put some sub-contacts above a threshold and some below.
  CHECK(active > 0);
  CHECK(active < c.size());
  // Absolute thresholds replace the fraction.
  const solver::Corrosion absolute(m, {law, 0.4, 1.4e6, 2.3e6});
  CHECK(absolute.threshold_tension(0) == 1.4e6);
  CHECK(absolute.threshold_shear(c.size() - 1) == 2.3e6);
}

TEST_CASE(
    "Corrosion over a model: lowering the strengths for the next failure time makes that "
    "sub-contact meet its stress first, twice B1 halves the time exactly",
    "[solver][corrosion][fast]") {
  model::Model m = stressed_model();
  const solver::Corrosion corrosion(m, {law});
  std::vector<double> rate(m.contacts.size());
  corrosion.rates(m, rate);
  const solver::NextFailure next = corrosion.next_failure(m, rate);
  REQUIRE(next.sub_contact != model::invalid_id);
  REQUIRE(std::isfinite(next.time));
  REQUIRE(next.time > 0);

  solver::CorrosionSpec twice{law};
  twice.law.b1_tension *= 2;
  twice.law.b1_shear *= 2;
  const solver::Corrosion fast(m, twice);
  std::vector<double> rate2(m.contacts.size());
  fast.rates(m, rate2);
  const solver::NextFailure next2 = fast.next_failure(m, rate2);
  CHECK(next2.sub_contact == next.sub_contact);
  CHECK(next2.time == 0.5 * next.time);

  const std::vector<double> before = m.contacts.tensile_strength;
  solver::Corrosion::apply(m, rate, next.time);
  const auto& c = m.contacts;
  for (std::uint32_t i = 0; i < c.size(); ++i)
    CHECK(c.tensile_strength[i] == std::max(before[i] - rate[i] * next.time, 0.0));
  // The sub-contact found meets its stress now; no other intact one has passed its own.
  const std::uint32_t k = next.sub_contact;
  const double shear_k = std::sqrt(c.tx[k] * c.tx[k] + c.ty[k] * c.ty[k]);
  const kernels::ReactionStress sk = kernels::reaction_stress(c.sn[k], shear_k, c.tan_friction[k]);
  const double margin = std::min(sk.tension > 0 ? c.tensile_strength[k] - sk.tension : 1e300,
                                 sk.shear > 0 ? c.cohesion[k] - sk.shear : 1e300);
  CHECK(std::abs(margin) < 1e-6 * c.cohesion0[k]);
  for (std::uint32_t i = 0; i < c.size(); ++i) {
    if (i == k || c.state[i] != model::ContactState::intact) continue;
    const double shear = std::sqrt(c.tx[i] * c.tx[i] + c.ty[i] * c.ty[i]);
    const kernels::ReactionStress s = kernels::reaction_stress(c.sn[i], shear, c.tan_friction[i]);
    if (s.tension > 0) CHECK(c.tensile_strength[i] >= s.tension - 1e-6 * c.tensile_strength0[i]);
    if (s.shear > 0) CHECK(c.cohesion[i] >= s.shear - 1e-6 * c.cohesion0[i]);
  }
}

TEST_CASE("Corrosion over a model: B1 = 0 corrodes nothing, bad constants are refused by key",
          "[solver][corrosion][fast]") {
  const model::Model m = stressed_model();
  const solver::Corrosion off(m, {});
  std::vector<double> rate(m.contacts.size(), 1.0);
  off.rates(m, rate);
  for (const double r : rate) CHECK(r == 0.0);
  CHECK(off.next_failure(m, rate).sub_contact == model::invalid_id);
  auto refused = [&](const solver::CorrosionSpec& s, const std::string& key) {
    try {
      solver::Corrosion c(m, s);
      FAIL("not refused");
    } catch (const InputError& e) {
      CHECK(std::string(e.what()).find(key) != std::string::npos);
    }
  };
  refused({{-1.0, 0.0, 0.0, 0.0}}, "corrosion.b1_tension");
  refused({{0.0, 0.0, -1.0, 0.0}}, "corrosion.b1_shear");
  refused({{0.0, NAN, 0.0, 0.0}}, "corrosion.b2_tension");
  refused({law, 1.5}, "corrosion.threshold_fraction");
  refused({law, 0.4, -1.0}, "corrosion.threshold_tension");
  refused({law, 0.4, 0.0, -1.0}, "corrosion.threshold_shear");
}

TEST_CASE("A mineral specimen's interfaces corrode by their own constants at one environment",
          "[solver][corrosion][fast]") {
  model::Material material;
  model::Minerals& x = material.minerals;
  x.list = {{"a", 0.5, material.grain}, {"b", 0.5, material.grain}};
  x.interfaces.assign(3, model::interface_of(material.contact));
  const std::size_t ab = model::interface_index(0, 1), bb = model::interface_index(1, 1);
  x.interfaces[ab].b1_tension = 10 * law.b1_tension;  // a-b: ten times faster in tension
  x.interfaces[bb].b2_shear = 2 * law.b2_shear;       // b-b: steeper in shear
  const model::Model m = stressed_model(material);
  REQUIRE(m.has_minerals());
  solver::CorrosionSpec spec{law};
  spec.environment.temperature = 333.15;  // 60 degC: every law moves to it
  spec.environment.activation_energy = 60e3;
  const solver::Corrosion corrosion(m, spec);
  std::vector<double> rate(m.contacts.size());
  corrosion.rates(m, rate);
  std::vector<int> seen(3, 0);
  for (std::uint32_t i = 0; i < m.contacts.size(); ++i) {
    const std::size_t k = m.contact_interface(i);
    kernels::CorrosionLaw ref = law;
    if (k == ab) ref.b1_tension *= 10;
    if (k == bb) ref.b2_shear *= 2;
    const kernels::CorrosionLaw at = kernels::law_at(ref, spec.environment);
    const kernels::CorrosionLaw& used = corrosion.law_of(i);
    CHECK(used.b1_tension == at.b1_tension);
    CHECK(used.b2_shear == at.b2_shear);
    const double expected = m.contacts.state[i] == model::ContactState::intact
                                ? kernels::degradation_rate(at, solver::Corrosion::reaction(m, i),
                                                            corrosion.threshold_tension(i),
                                                            corrosion.threshold_shear(i))
                                : 0.0;
    CHECK(rate[i] == expected);
    seen[k] += rate[i] > 0;
  }
  for (const int n : seen) CHECK(n > 0);
  // The activation form gives no constants at a reference: an interface's own are refused.
  spec.environment.activation = true;
  spec.environment.prefactor_tension = 1e6;
  try {
    const solver::Corrosion refused(m, spec);
    FAIL("an interface's constants in the activation form were accepted");
  } catch (const InputError& e) {
    CHECK(e.diagnostics().front().key == "minerals.interface");
  }
}
