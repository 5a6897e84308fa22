// Edits made through the World's public API (engine/edit): a ball's radius and a box of planes.
#include <catch2/catch.hpp>

#include <string>

#include "engine/core/error.hpp"
#include "engine/edit/edit.hpp"
#include "helpers.hpp"

using namespace scree;

TEST_CASE("set_ball_radius: the mass and inertia follow from the density, clump members are refused", "[core]") {
  World w = test::make_world(1e-5);
  const auto m = w.add_material(test::make_material("rock", 2650, 1e6, 1e6, 0.5));
  BallSpec s;
  s.radius = 0.01;
  s.material = m;
  const Handle a = w.add_ball(s);
  s.radius = 0.02;
  s.pos = Vec3(1, 0, 0);
  const Handle b = w.add_ball(s);  // made at the new radius
  set_ball_radius(w, a, 0.02);
  const Balls& bs = w.balls();
  const std::size_t ia = w.row(a), ib = w.row(b);
  REQUIRE(bs.radius[ia] == 0.02);
  REQUIRE(bs.mass[ia] == bs.mass[ib]);  // bit for bit what w:ball gives
  REQUIRE(bs.inv_mass[ia] == bs.inv_mass[ib]);
  REQUIRE(bs.inv_inertia[ia] == bs.inv_inertia[ib]);
  REQUIRE(bs.mass[ia] == Approx(test::sphere_mass(0.02, 2650)).epsilon(1e-15));
  REQUIRE(1 / bs.inv_inertia[ia] == Approx(0.4 * bs.mass[ia] * 0.02 * 0.02).epsilon(1e-15));
  REQUIRE_THROWS_WITH(set_ball_radius(w, a, 0), "ball radius must be > 0 (got 0)");
  REQUIRE(bs.radius[ia] == 0.02);

  ClumpTemplate t;
  t.name = "pair";
  t.spheres = {{{0, 0, 0, 0.01}}, {{0.012, 0, 0, 0.01}}};
  ClumpSpec cs;
  cs.tmpl = static_cast<std::int32_t>(w.add_clump_template(t));
  cs.material = m;
  cs.pos = Vec3(0, 1, 0);
  const Clump& c = w.clumps()[w.add_clump(cs)];
  const Handle member = w.handle_of_slot(c.slots.front());
  const std::string id = std::to_string(bs.id[w.row(member)]);
  REQUIRE_THROWS_WITH(set_ball_radius(w, member, 0.02),
                      "ball " + id + " is a member of clump 1: set the clump's pos, vel, spin or orientation instead");
  REQUIRE_THROWS_AS(check_free_ball(w, member), Error);
  REQUIRE_NOTHROW(check_free_ball(w, a));
  REQUIRE(bs.radius[w.row(member)] == 0.01);
}

TEST_CASE("add_box: six inward planes less the open faces", "[core]") {
  World w = test::make_world(1e-5);
  const auto m = w.add_material(test::make_material("steel", 7800, 1e7, 1e7, 0.3));
  BoxSpec s;
  s.lo = Vec3(-1, -2, 0);
  s.hi = Vec3(1, 2, 3);
  s.material = m;
  s.open[5] = true;  // z+: the top
  const std::vector<std::size_t> idx = add_box(w, s);
  REQUIRE(idx.size() == 5);
  REQUIRE(w.planes().size() == 5);
  const Vec3 normals[5] = {Vec3::UnitX(), -Vec3::UnitX(), Vec3::UnitY(), -Vec3::UnitY(), Vec3::UnitZ()};
  const Vec3 centre = 0.5 * (s.lo + s.hi);
  for (std::size_t k = 0; k < idx.size(); ++k) {
    const Plane& p = w.planes()[idx[k]];
    CHECK(p.normal == normals[k]);
    CHECK(p.normal.dot(centre - p.point) > 0);  // the box is on the normal's side
    CHECK(p.material == m);
    CHECK(p.vel == Vec3::Zero());
  }
  CHECK(w.planes()[idx[0]].point == s.lo);
  CHECK(w.planes()[idx[1]].point == s.hi);
  CHECK(std::string(kBoxFaces[4]) == "z-");

  BoxSpec flat;
  flat.hi = Vec3(1, 1, 0);
  REQUIRE_THROWS_WITH(add_box(w, flat), "box: max must exceed min on every axis");
  REQUIRE(w.planes().size() == 5);
}
