// Forces are gathered per ball in a fixed order, so 1 and 2 threads give the same bits.
#include <catch2/catch.hpp>
#include <omp.h>

#include "engine/generate/generate.hpp"
#include "helpers.hpp"

using namespace scree;

namespace {
std::uint64_t run_bed(int threads) {
  omp_set_num_threads(threads);
  WorldOptions o;
  o.gravity = Vec3(0, 0, -9.81);
  o.safety = 0.5;
  o.seed = 11;
  World w(o);
  const auto m = w.add_material(test::make_material("rock", 2650, 1e5, 5e4, 0.5, 0.05));
  ContactSpec cs;
  cs.a = cs.b = m;
  cs.damping_normal = 0.2;
  cs.damping_shear = 0.1;
  w.set_contact(cs);
  test::add_open_box(w, 0.25, 0.25);
  GenerateSpec g;
  g.lo = Vec3(0, 0, 0);
  g.hi = Vec3(0.25, 0.25, 0.1);
  g.material = m;
  g.rmin = 0.003;
  g.rmax = 0.005;
  g.count = 5000;  // above the size where loops go parallel
  g.vel = Vec3(0, 0, -2.0);
  const auto balls = generate_balls(w, g).balls;
  for (int i = 0; i < 1000; ++i) {
    w.step();
    if (i == 150)  // deletions reorder rows mid-run
      for (std::size_t k = 0; k < balls.size(); k += 7) w.delete_ball(balls[k]);
  }
  REQUIRE(w.contact_count() > 1000);
  REQUIRE(w.neighbor_builds() > 2);
  return w.state_hash();
}
}  // namespace

TEST_CASE("one and two threads give bit-identical states", "[determinism]") {
  const int saved = omp_get_max_threads();
  const std::uint64_t h1 = run_bed(1);
  const std::uint64_t h2 = run_bed(2);
  const std::uint64_t h1b = run_bed(1);
  omp_set_num_threads(saved);
  REQUIRE(h1 == h1b);
  REQUIRE(h1 == h2);
}
