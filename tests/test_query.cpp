// Questions asked of a World through its public API (engine/query): selections by filter and
// the bulk figures of w:summary.
#include <catch2/catch.hpp>

#include <cmath>

#include "engine/core/error.hpp"
#include "engine/query/select.hpp"
#include "engine/query/summary.hpp"
#include "helpers.hpp"

using namespace scree;

namespace {
// a row of five free balls along x at z = 0.1 (material 1), and one clump of two (material 2)
struct Scene {
  World w = test::make_world(1e-5);
  std::vector<Handle> free;
  std::size_t clump = 0;
  Scene() {
    w.add_material(test::make_material("rock", 2650, 1e6, 1e6, 0.5));
    w.add_material(test::make_material("ore", 5000, 1e6, 1e6, 0.5));
    BallSpec s;
    s.radius = 0.01;
    s.material = 1;
    for (int k = 0; k < 5; ++k) {
      s.pos = Vec3(0.1 * k, 0, 0.1);
      s.vel = Vec3(k, 0, 0);
      free.push_back(w.add_ball(s));
    }
    ClumpTemplate t;
    t.name = "pair";
    t.spheres = {{{0, 0, 0, 0.01}}, {{0.012, 0, 0, 0.01}}};
    ClumpSpec cs;
    cs.tmpl = static_cast<std::int32_t>(w.add_clump_template(t));
    cs.material = 2;
    cs.pos = Vec3(0.2, 0.5, 0.3);
    cs.scale = 2;
    clump = w.add_clump(cs);
  }
};

// the ids of the balls selected (free balls 1-5, clump members 6 and 7)
std::vector<std::int64_t> ids(const World& w, const std::vector<Handle>& hs) {
  std::vector<std::int64_t> out;
  for (const Handle& h : hs) out.push_back(w.balls().id[w.row(h)]);
  return out;
}
using Ids = std::vector<std::int64_t>;
}  // namespace

TEST_CASE("select_balls: region, sphere, material, clumped and template filters combine", "[core]") {
  Scene sc;
  const World& w = sc.w;
  REQUIRE(select_balls(w, {}).size() == 7);
  BallFilter f;
  f.region = Region{Vec3(0.05, -1, 0), Vec3(0.35, 1, 1)};
  REQUIRE(ids(w, select_balls(w, f)) == Ids{2, 3, 4, 6, 7});
  f.clumped = false;
  REQUIRE(ids(w, select_balls(w, f)) == Ids{2, 3, 4});
  f = {};
  f.centre = Vec3(0.2, 0, 0.1);
  f.radius = 0.15;
  REQUIRE(ids(w, select_balls(w, f)) == Ids{2, 3, 4});
  f = {};
  f.material = 2;
  REQUIRE(ids(w, select_balls(w, f)) == Ids{6, 7});
  f.material = 1;
  f.clumped = true;
  REQUIRE(select_balls(w, f).empty());
  f = {};
  f.tmpl = 0;
  REQUIRE(ids(w, select_balls(w, f)) == Ids{6, 7});
  f.tmpl = 1;
  REQUIRE(select_balls(w, f).empty());
}

TEST_CASE("select_clumps skips deleted clumps and filters by centroid and template", "[core]") {
  Scene sc;
  ClumpFilter f;
  REQUIRE(select_clumps(sc.w, f) == std::vector<std::size_t>{sc.clump});
  f.region = Region{Vec3::Zero(), Vec3(1, 1, 0.2)};
  REQUIRE(select_clumps(sc.w, f).empty());
  f.region = std::nullopt;
  f.tmpl = 0;
  REQUIRE(select_clumps(sc.w, f).size() == 1);
  REQUIRE(clump_scale(sc.w, sc.clump) == 2);
  REQUIRE(clump_material(sc.w, sc.clump) == 2);
  sc.w.delete_clump(sc.clump);
  sc.w.step();
  REQUIRE(select_clumps(sc.w, {}).empty());
  REQUIRE_THROWS_WITH(clump_scale(sc.w, sc.clump), "clump 1 was deleted");
  REQUIRE_THROWS_AS(clump_material(sc.w, sc.clump), Error);
}

TEST_CASE("summary: kinetic energies, centre of mass, highest centre, mass and coordination", "[core]") {
  World empty = test::make_world(1e-5);
  const Summary e = summary(empty);
  REQUIRE((e.mass == 0 && e.max_z == 0 && e.coordination == 0 && e.com == Vec3::Zero()));

  Scene sc;
  World& w = sc.w;
  BallSpec s;
  s.radius = 0.01;
  s.material = 1;
  s.pos = Vec3(0, 0, 0.5);
  s.spin = Vec3(0, 0, 10);
  const Handle top = w.add_ball(s);
  const Summary m = summary(w);
  double mass = 0, kt = 0;
  Vec3 mx = Vec3::Zero();
  for (std::size_t i = 0; i < w.balls().size(); ++i) {
    mass += w.balls().mass[i];
    kt += 0.5 * w.balls().mass[i] * w.balls().vel[i].squaredNorm();
    mx += w.balls().mass[i] * w.balls().pos[i];
  }
  CHECK(m.mass == Approx(mass).epsilon(1e-14));
  CHECK(m.kinetic_translation == Approx(kt).epsilon(1e-14));
  const double i_top = 0.4 * w.balls().mass[w.row(top)] * 0.01 * 0.01;
  CHECK(m.kinetic_rotation == Approx(0.5 * i_top * 100).epsilon(1e-12));
  CHECK((m.com - mx / mass).norm() < 1e-14);
  CHECK(m.max_z == 0.5);
  CHECK(m.coordination == 0);  // nothing touches: the members of one clump are no contact

  // two touching balls add one contact, counted for both
  s.spin = Vec3::Zero();
  s.pos = Vec3(2, 0, 0);
  w.add_ball(s);
  s.pos = Vec3(2.019, 0, 0);
  w.add_ball(s);
  w.step();
  CHECK(summary(w).coordination == Approx(2.0 / 10));
}

TEST_CASE("energy_total and yaw_pitch_roll", "[core]") {
  Energy e;
  e.kinetic = 1;
  e.gravity = 2;
  e.strain = 4;
  e.friction = 8;
  e.damping = 16;
  e.boundary = 32;
  REQUIRE(energy_total(e) == -1);
  const double yaw = 0.3, pitch = -0.2, roll = 0.1;
  const Quat q =
      Quat(Eigen::AngleAxisd(yaw, Vec3::UnitZ())) * Quat(Eigen::AngleAxisd(pitch, Vec3::UnitY())) * Quat(Eigen::AngleAxisd(roll, Vec3::UnitX()));
  const Vec3 ypr = yaw_pitch_roll(q);
  CHECK(ypr.x() == Approx(yaw).epsilon(1e-12));
  CHECK(ypr.y() == Approx(pitch).epsilon(1e-12));
  CHECK(ypr.z() == Approx(roll).epsilon(1e-12));
}
