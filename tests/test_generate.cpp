// Generation from sieve data (thesis §5.3): the produced size distribution within sampling error
// of its target, by number and by mass; bad sieve data is named.
#include <catch2/catch.hpp>
#include <cmath>

#include "engine/core/error.hpp"
#include "engine/generate/generate.hpp"
#include "helpers.hpp"

using namespace scree;
using scree::test::make_material;
using scree::test::make_world;

namespace {
GenerateResult sample(World& w, bool by_mass, std::int64_t n) {
  GenerateSpec s;
  s.lo = Vec3::Zero();
  s.hi = Vec3(2, 2, 2);  // sparse: placement never jams
  s.material = 1;
  s.count = n;
  s.psd.emplace(std::vector<std::pair<double, double>>{{0.004, 0.0}, {0.008, 0.2}, {0.012, 0.7}, {0.02, 1.0}}, by_mass);
  return generate_balls(w, s);
}
}  // namespace

TEST_CASE("a generated sample follows its sieve curve by number within sampling error", "[physics]") {
  World w = make_world(1e-5);
  w.add_material(make_material("rock", 2650, 1e6, 1e6, 0.5));
  const std::int64_t n = 20000;
  const GenerateResult r = sample(w, false, n);
  REQUIRE(r.balls.size() == static_cast<std::size_t>(n));
  // Kolmogorov-Smirnov: max |F_n - F| < 1.95 / sqrt(n) at the 0.1 % level, at the sieve sizes
  CHECK(r.psd_worst < 1.95 / std::sqrt(static_cast<double>(n)));
  // and between them (the interpolation is linear): the median diameter d50 = 0.008 + 0.3/0.5 x 0.004
  std::vector<double> d;
  for (const Handle& h : r.balls) d.push_back(2 * w.balls().radius[w.row(h)]);
  std::sort(d.begin(), d.end());
  CHECK(d[d.size() / 2] == Approx(0.0104).epsilon(0.01));
  CHECK(d.front() >= 0.004);
  CHECK(d.back() <= 0.02);
}

TEST_CASE("a sieve curve by mass is met by mass", "[physics]") {
  World w = make_world(1e-5);
  w.add_material(make_material("rock", 2650, 1e6, 1e6, 0.5));
  const GenerateResult r = sample(w, true, 20000);
  // by mass the effective sample is smaller (big grains dominate): allow 3x the number bound
  CHECK(r.psd_worst < 3 * 1.95 / std::sqrt(20000.0));
  // 20 % of the mass is below 8 mm, so by number far more than that: over 35 %
  std::size_t small = 0;
  for (const Handle& h : r.balls) small += 2 * w.balls().radius[w.row(h)] <= 0.008;
  CHECK(static_cast<double>(small) / 20000 > 0.35);
}

TEST_CASE("bad sieve data is named", "[physics]") {
  using P = std::vector<std::pair<double, double>>;
  CHECK_THROWS_WITH(SieveDistribution(P{{0.01, 0.5}, {0.008, 1.0}}, false), Catch::Contains("sizes must increase: point 2 (0.008) follows 0.01"));
  CHECK_THROWS_WITH(SieveDistribution(P{{0.004, 0.6}, {0.008, 0.5}, {0.01, 1}}, false),
                    Catch::Contains("passing fractions must not decrease: point 2 (0.5) follows 0.6"));
  CHECK_THROWS_WITH(SieveDistribution(P{{0.004, 0.0}, {0.008, 0.9}}, false), Catch::Contains("fraction 1, got 0.9"));
  CHECK_THROWS_WITH(SieveDistribution(P{{0.004, 0.0}}, false), Catch::Contains("at least two points"));
  CHECK_THROWS_WITH(SieveDistribution(P{{-1, 0.0}, {0.01, 1}}, false), Catch::Contains("point 1 has size -1"));
}

TEST_CASE("mass passing the smallest sieve is drawn at that size, on either basis", "[physics]") {
  for (bool by_mass : {false, true}) {
    World w = make_world(1e-5);
    w.add_material(make_material("rock", 2650, 1e6, 1e6, 0.5));
    GenerateSpec s;
    s.lo = Vec3::Zero();
    s.hi = Vec3(2, 2, 2);
    s.material = 1;
    s.count = 20000;
    s.psd.emplace(std::vector<std::pair<double, double>>{{0.01, 0.5}, {0.02, 1.0}}, by_mass);
    const GenerateResult r = generate_balls(w, s);
    INFO((by_mass ? "by mass" : "by number"));
    CHECK(r.psd_table[0][2] == Approx(0.5).margin((by_mass ? 3 : 1) * 1.95 / std::sqrt(20000.0)));
  }
}
