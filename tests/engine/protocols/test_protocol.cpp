// Tests of engine/protocols/protocol: the adaptive loading rate and the snapshot ladder.

#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include "engine/core/diagnostics.hpp"
#include "engine/protocols/protocol.hpp"

using namespace gbm;

namespace {

protocols::AdaptiveRate adaptive() {
  protocols::AdaptiveRate a;
  a.on = true;
  a.max_strain_rate = 8e-7;
  a.min_strain_rate = 5e-8;
  a.ratio_target = 0.02;
  a.crack_target = 1e-5;
  a.sample_interval = 10;
  return a;
}

/// One record of 100 cycles with ten ratio samples of `ratio` and `cracks` new cracks.
void record(protocols::RateController& r, double ratio, std::size_t cracks) {
  for (int k = 0; k < 10; ++k) r.sample(ratio);
  r.update(cracks, 100);
}

}  // namespace

TEST_CASE("A fixed rate stays at strain_rate and samples once per record", "[protocols][fast]") {
  protocols::AdaptiveRate fixed;
  fixed.on = false;
  protocols::RateController r(fixed, 1e-7, 1000);
  CHECK(r.rate() == 1e-7);
  CHECK(r.rate_within(30, 100) == 1e-7);
  CHECK(r.sample_cycles(100) == 100);
  record(r, 0.5, 900);
  CHECK(r.rate() == 1e-7);
  CHECK(r.mean_ratio() == Approx(0.5));
}

TEST_CASE("The adaptive rate climbs near equilibrium, falls where the ratio or cracks rise",
          "[protocols][fast]") {
  protocols::RateController r(adaptive(), 1e-7, 100000);  // the fixed rate is not used
  CHECK(r.sample_cycles(100) == 10);
  CHECK(r.sample_cycles(5) == 5);
  // It starts at the floor and climbs by at most 1.25 per record while the specimen is calm.
  CHECK(r.rate() == 5e-8);
  CHECK(r.rate_within(50, 100) == 5e-8);
  record(r, 0.0, 0);
  CHECK(r.rate() == Approx(6.25e-8));
  // Within the next record the platens get there in equal steps.
  CHECK(r.rate_within(0, 100) == Approx(5e-8));
  CHECK(r.rate_within(50, 100) == Approx(5.625e-8));
  CHECK(r.rate_within(100, 100) == Approx(6.25e-8));
  for (int k = 0; k < 30; ++k) record(r, 0.001, 0);
  CHECK(r.rate() == 8e-7);  // capped at max_strain_rate
  // Cracking faster than the target slows it even when the ratio is low: 4e-5 of the
  // sub-contacts per cycle (400 in 100 cycles of 100,000) is four times the target.
  record(r, 0.001, 400);
  CHECK(r.rate() == Approx(4e-7));
  // No more than half per record, however fast the cracks.
  record(r, 0.001, 100000);
  CHECK(r.rate() == Approx(2e-7));
  // At the crack target it holds.
  record(r, 0.001, 100);
  CHECK(r.rate() == Approx(2e-7));
  // A mean ratio below its target but near it slows the climb: sqrt(0.02 / 0.016).
  record(r, 0.016, 0);
  CHECK(r.rate() == Approx(2e-7 * std::sqrt(0.02 / 0.016)));
  // The brake: once the mean of a record's samples so far (two at least) passes the ratio
  // target, the rate drops to the floor at once, within the record, not at its end.
  const double before = r.rate();
  r.sample(0.05);  // one sample alone does not brake
  CHECK(r.rate() == Approx(before));
  CHECK(r.rate_within(100, 100) == Approx(before));
  r.sample(0.001);  // mean 0.0255 > 0.02
  CHECK(r.rate() == 5e-8);
  CHECK(r.rate_within(30, 100) == 5e-8);
  r.update(0, 100);
  CHECK(r.rate() == 5e-8);
  CHECK(r.mean_ratio() == Approx(0.0255));
  // It never goes below the floor, and climbs again by 1.25 per calm record.
  for (int k = 0; k < 10; ++k) record(r, 1.0, 100000);
  CHECK(r.rate() == 5e-8);
  record(r, 0.001, 0);
  CHECK(r.rate() == Approx(6.25e-8));
  r.sample(0.001);
  r.sample(0.001);
  r.update(0, 20);
  CHECK(r.rate() == Approx(7.8125e-8));
  // A record without samples changes nothing.
  r.update(0, 100);
  CHECK(r.rate() == Approx(7.8125e-8));
}

TEST_CASE("Impossible adaptive settings are reported with key, value and range",
          "[protocols][fast]") {
  auto problems = [](const protocols::AdaptiveRate& a, double displacement) {
    std::vector<Diagnostic> d;
    protocols::check_adaptive(d, a, displacement, 100);
    return d;
  };
  CHECK(problems(adaptive(), 0).empty());
  protocols::AdaptiveRate off;
  off.on = false;
  off.min_strain_rate = -1;  // ignored while off
  CHECK(problems(off, 0).empty());
  auto a = adaptive();
  a.min_strain_rate = 9e-7;
  auto d = problems(a, 0);
  REQUIRE(d.size() == 1);
  CHECK(d[0].key == "protocol.min_strain_rate");
  CHECK(d[0].range.find("max_strain_rate") != std::string::npos);
  a = adaptive();
  a.max_strain_rate = 0.5;
  a.min_strain_rate = 1e-8;
  a.ratio_target = 0;
  a.crack_target = 2;
  a.sample_interval = 200;
  d = problems(a, 0);
  REQUIRE(d.size() == 4);
  CHECK(d[0].key == "protocol.max_strain_rate");
  CHECK(d[1].key == "protocol.ratio_target");
  CHECK(d[2].key == "protocol.crack_target");
  CHECK(d[3].key == "protocol.ratio_interval");
  d = problems(adaptive(), 1e-9);
  REQUIRE(d.size() == 1);
  CHECK(d[0].key == "protocol.rate_control");
}
