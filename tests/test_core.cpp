// Core data structures: the cell list against brute force, handles, the field table.
#include <catch2/catch.hpp>

#include <algorithm>
#include <random>
#include <set>

#include "engine/collision/neighbors.hpp"
#include "engine/core/error.hpp"
#include "helpers.hpp"

using namespace scree;

namespace {
std::set<std::pair<std::int64_t, std::int64_t>> pair_set(const Balls& b, const PairList& p) {
  std::set<std::pair<std::int64_t, std::int64_t>> s;
  for (std::size_t i = 0; i + 1 < p.start.size(); ++i)
    for (std::int32_t k = p.start[i]; k < p.start[i + 1]; ++k) {
      const auto a = b.id[i], c = b.id[static_cast<std::size_t>(p.other[static_cast<std::size_t>(k)])];
      s.insert({std::min(a, c), std::max(a, c)});
    }
  return s;
}

// the cell-grid list of `b` on `g` is the brute-force one, row for row (each row ascending)
void require_brute_force_list(const Balls& b, const CellGrid& g, double skin) {
  PairList fast, brute;
  build_pair_list(b, g, skin, fast);
  build_pair_list_brute(b, skin, brute);
  REQUIRE(fast.start == brute.start);
  REQUIRE(fast.other == brute.other);
}
}  // namespace

TEST_CASE("cell list finds exactly the brute-force pairs", "[core]") {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0, 1);
  Balls b;
  // polydisperse, size ratio 5, clustered so cells are uneven
  for (int i = 0; i < 3000; ++i) {
    const std::size_t r = b.push_back_default();
    b.pos[r] = Vec3(u(rng), u(rng), 0.3 * u(rng) * u(rng));
    b.radius[r] = 0.004 + 0.016 * u(rng) * u(rng);
    b.id[r] = i + 1;
  }
  const double skin = 0.003;
  double rmax = 0;
  for (double r : b.radius) rmax = std::max(rmax, r);
  CellGrid g;
  g.build(b.pos, 2 * rmax + skin);
  PairList fast, brute;
  build_pair_list(b, g, skin, fast);
  build_pair_list_brute(b, skin, brute);
  REQUIRE(fast.size() == brute.size());
  REQUIRE(pair_set(b, fast) == pair_set(b, brute));
}

TEST_CASE("two-level search: a few large balls among small ones give the brute-force list", "[core]") {
  Balls b;
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  // 4000 grains of 1-1.5 mm in a 0.1 m box, and three balls of 20-50 mm among them (ratio up to 50)
  for (int i = 0; i < 4000; ++i) {
    const std::size_t r = b.push_back_default();
    b.pos[r] = Vec3(0.1 * u(rng), 0.1 * u(rng), 0.05 * u(rng));
    b.radius[r] = 0.001 + 0.0005 * u(rng);
    b.id[r] = i + 1;
  }
  for (double big : {0.05, 0.02, 0.035}) {
    const std::size_t r = b.push_back_default();
    b.pos[r] = Vec3(0.1 * u(rng), 0.1 * u(rng), 0.05 * u(rng));
    b.radius[r] = big;
    b.id[r] = static_cast<std::int64_t>(r) + 1;
  }
  const double skin = 0.0002;
  const double rcell = grid_radius(b.radius, b.pos, skin);
  REQUIRE(rcell <= 0.0015);  // the grid is sized by the grains, not by the 50 mm ball
  CellGrid g;
  g.build(b.pos, 2 * rcell + skin);
  require_brute_force_list(b, g, skin);
  // equal radii keep the largest
  std::vector<double> same(b.radius.size(), 0.001);
  REQUIRE(grid_radius(same, b.pos, skin) == 0.001);
  // the renumbering's cells: the largest radius up to 3x the median
  REQUIRE(renumber_radius({0.001, 0.002, 0.0029}) == 0.0029);
  REQUIRE(renumber_radius(b.radius) <= 0.0015);
}

TEST_CASE("a wide spread of radii sizes the cells below the largest, and the list is unchanged", "[core]") {
  // a dense box of radii from 4 to 25 mm, skewed to the small end (as a bed of rock clumps'
  // members): a grid sized by the largest would scan several times the balls per row
  Balls b;
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int i = 0; i < 6000; ++i) {
    const std::size_t r = b.push_back_default();
    b.pos[r] = Vec3(0.6 * u(rng), 0.3 * u(rng), 0.15 * u(rng));
    const double x = u(rng);
    b.radius[r] = 0.004 + 0.021 * x * x * x;
    b.id[r] = i + 1;
  }
  const double skin = 0.0015;
  double rmax = 0;
  for (double r : b.radius) rmax = std::max(rmax, r);
  const double rcell = grid_radius(b.radius, b.pos, skin);
  INFO("grid radius " << rcell << " of the largest " << rmax);
  REQUIRE(rcell < 0.8 * rmax);
  CellGrid g;
  g.build(b.pos, 2 * rcell + skin);
  require_brute_force_list(b, g, skin);
}

TEST_CASE("cell grid caps its cell count when one ball is far away", "[core]") {
  std::vector<Vec3> pos = {Vec3(0, 0, 0), Vec3(0.01, 0, 0), Vec3(1e4, 1e4, 1e4)};
  CellGrid g;
  g.build(pos, 0.02);
  REQUIRE(g.cells() <= 128);
  REQUIRE(g.hashed);
  REQUIRE(g.h == 0.02);  // the cells keep their edge: they are hashed, not grown
}

TEST_CASE("a ball flung far from the bed neither grows the cells nor changes the list", "[core]") {
  Balls b;
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  // 3000 grains in a 0.1 m box, three large balls among them, and two strays 10 km away
  for (int i = 0; i < 3000; ++i) {
    const std::size_t r = b.push_back_default();
    b.pos[r] = Vec3(0.1 * u(rng), 0.1 * u(rng), 0.05 * u(rng));
    b.radius[r] = 0.001 + 0.0005 * u(rng);
    b.id[r] = i + 1;
  }
  for (const Vec3& p : {Vec3(0.05, 0.05, 0.02), Vec3(1e4, -3e3, 2e4), Vec3(0.02, 0.08, 0.03), Vec3(1e4, -3e3, 2e4 + 0.002)}) {
    const std::size_t r = b.push_back_default();
    b.pos[r] = p;
    b.radius[r] = p.x() > 1 ? 0.0012 : 0.01;
    b.id[r] = static_cast<std::int64_t>(r) + 1;
  }
  const double skin = 0.0002;
  CellGrid g;
  g.build(b.pos, 2 * grid_radius(b.radius, b.pos, skin) + skin);
  REQUIRE(g.hashed);
  REQUIRE(g.cells() <= 8192);
  // the busiest bucket holds a few cells' worth of grains, not the bed
  std::int32_t most = 0;
  for (std::size_t c = 0; c < g.cells(); ++c) most = std::max(most, g.start[c + 1] - g.start[c]);
  REQUIRE(most < 60);
  require_brute_force_list(b, g, skin);
}

TEST_CASE("the rows are renumbered in space order whether the cells are dense or hashed", "[core]") {
  // 3000 grains in a 0.1 m box; with one stray 10 km away the cells are hashed, and the hash's
  // bucket order is not a space order: renumbering by it would scatter neighbours over the rows
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Vec3> bed;
  for (int i = 0; i < 3000; ++i) bed.emplace_back(0.1 * u(rng), 0.1 * u(rng), 0.05 * u(rng));
  std::vector<Vec3> with_stray = bed;
  with_stray.emplace_back(1e4, -3e3, 2e4);
  const double h = 0.005;  // 20 x 20 x 10 cells: dense for the bed alone (under 2 per ball)
  // the mean row distance between the members of touching-distance pairs after renumbering
  auto mean_gap = [&](const std::vector<Vec3>& pos, bool& hashed) {
    CellGrid g;
    g.build(pos, h);
    hashed = g.hashed;
    const std::vector<std::int32_t> ord = g.spatial_order(pos);
    std::vector<std::int32_t> sorted = ord;
    std::sort(sorted.begin(), sorted.end());
    for (std::size_t i = 0; i < sorted.size(); ++i) REQUIRE(sorted[i] == static_cast<std::int32_t>(i));  // a permutation
    std::vector<std::int32_t> rank(pos.size());
    for (std::size_t k = 0; k < ord.size(); ++k) rank[static_cast<std::size_t>(ord[k])] = static_cast<std::int32_t>(k);
    double sum = 0;
    int pairs = 0;
    for (std::size_t i = 0; i < bed.size(); ++i)
      for (std::size_t j = i + 1; j < bed.size(); ++j)
        if ((pos[i] - pos[j]).norm() < h) {
          sum += std::abs(rank[i] - rank[j]);
          ++pairs;
        }
    REQUIRE(pairs > 1000);
    return sum / pairs;
  };
  bool dense_hashed = true, stray_hashed = false;
  const double dense = mean_gap(bed, dense_hashed), stray = mean_gap(with_stray, stray_hashed);
  REQUIRE_FALSE(dense_hashed);
  REQUIRE(stray_hashed);
  // the dense order: x fastest, so a pair is at most about a plane of cells apart (400 cells of
  // ~0.75 balls, 114 rows measured); the buckets' order put them 790 rows apart on average
  REQUIRE(dense < 400);
  REQUIRE(stray < 1.2 * dense);
  {
    CellGrid g;
    g.build(bed, h);
    REQUIRE(g.spatial_order(bed) == g.order);  // dense cells are already in that order
  }
}

TEST_CASE("handles: stale handles name the deleted ball and the step", "[core]") {
  World w = test::make_world(1e-5);
  const auto m = w.add_material(test::make_material("rock", 2650, 1e6, 1e6, 0.5));
  BallSpec s;
  s.radius = 0.01;
  s.material = m;
  s.pos = Vec3(0, 0, 0);
  const Handle a = w.add_ball(s);
  s.pos = Vec3(1, 0, 0);
  const Handle b = w.add_ball(s);
  const std::int64_t id_a = w.balls().id[w.row(a)];
  w.delete_ball(a);
  REQUIRE(w.alive(a));  // deferred to the next step
  w.step();
  REQUIRE_FALSE(w.alive(a));
  REQUIRE(w.alive(b));
  REQUIRE(w.balls().pos[w.row(b)].x() == Approx(1.0));
  try {
    (void)w.row(a);
    FAIL("expected an error");
  } catch (const Error& e) {
    REQUIRE(std::string(e.what()) == "ball " + std::to_string(id_a) + " was deleted at step 0");
  }
  // a new ball reusing the slot does not revive the old handle
  s.pos = Vec3(2, 0, 0);
  const Handle c = w.add_ball(s);
  REQUIRE(c.slot == a.slot);
  REQUIRE_FALSE(w.alive(a));
  REQUIRE(w.alive(c));
}

TEST_CASE("field table lists every per-ball array once", "[core]") {
  const auto& f = ball_fields();
  std::set<std::string_view> names;
  for (const auto& x : f) names.insert(x.name);
  REQUIRE(names.size() == f.size());
  for (const char* need : {"pos", "vel", "spin", "force", "radius", "material", "id"}) REQUIRE(names.count(need) == 1);
  Balls b;
  b.push_back_default();
  b.push_back_default();
  b.id[0] = 5;
  b.id[1] = 9;
  b.swap_remove(0);
  REQUIRE(b.size() == 1);
  REQUIRE(b.id[0] == 9);
  REQUIRE(b.radius.size() == 1);
}

TEST_CASE("a material's defaults are those of w:material: friction 0.5, no local damping, ks = kn", "[core]") {
  Material m;
  m.name = "rock";
  m.density = 2650;
  m.kn = 1e6;
  REQUIRE(m.friction == kDefaultFriction);
  REQUIRE(kDefaultFriction == 0.5);
  REQUIRE(m.local_damping == kDefaultLocalDamping);
  REQUIRE(kDefaultLocalDamping == 0);
  REQUIRE(std::isnan(m.young));
  REQUIRE(std::isnan(m.poisson));
  MaterialTable t;
  const std::int32_t i = t.add(m);
  REQUIRE(t[i].ks == 1e6);  // not given: the normal stiffness
  m.name = "sand";
  m.ks = 4e5;
  REQUIRE(t[t.add(m)].ks == 4e5);
  m.name = "glass";
  m.kn = 0;
  m.ks = NAN;
  REQUIRE(t[t.add(m)].ks == 0);  // a Hertzian material without kn
}
