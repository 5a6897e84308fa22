// Body-wall contacts (w:body_contact): a box body's vertices on a plane and on a fixed mesh,
// against the closed forms of a mass on springs: the resting depth m g / (n k), a bounce that
// lasts half a period pi sqrt(m / (n k)) and returns the impact speed, Coulomb friction on a
// slope (sticking below tan(theta), sliding at g (sin - mu cos) above), the energy budget, the
// time step bound, restore bit for bit, and refused arguments.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include "checks.hpp"
#include "engine/core/error.hpp"
#include "engine/geometry/mesh.hpp"
#include "helpers.hpp"

using namespace scree;
using scree::test::check_abs;
using scree::test::check_below;
using scree::test::check_rel;
using scree::test::make_world;

namespace {

// a box 0.2 x 0.2 x 0.1 m of 1000 kg/m^3 (4 kg), its underside at height z0 (8 vertices, 4 below)
constexpr double kMass = 4.0;
std::size_t add_box(World& w, double z0, const Vec3& vel = Vec3::Zero()) {
  MeshSpec ms;
  ms.mesh = std::make_shared<const TriMesh>(make_mesh(box_soup(Vec3(-0.1, -0.1, 0), Vec3(0.1, 0.1, 0.1))));
  ms.pos = Vec3(0, 0, z0);
  const std::size_t mi = w.add_mesh(ms);
  BodySpec bs;
  bs.walls = {static_cast<std::int32_t>(mi)};
  bs.density = 1000;
  bs.vel = vel;
  return w.add_body(bs);
}

// a fixed square floor [-1, 1]^2 at z = 0 of two triangles, facing +z
std::size_t add_floor_mesh(World& w) {
  MeshSpec ms;
  ms.mesh = std::make_shared<const TriMesh>(
      make_mesh(TriangleSoup{{Vec3(-1, -1, 0), Vec3(1, -1, 0), Vec3(1, 1, 0)}, {Vec3(-1, -1, 0), Vec3(1, 1, 0), Vec3(-1, 1, 0)}}));
  return w.add_mesh(ms);
}

BodyWallSpec contact(std::size_t body, double kn, double zeta, double mu) {
  BodyWallSpec s;
  s.body = static_cast<std::int32_t>(body);
  s.kn = kn;
  s.damping = zeta;
  s.friction = mu;
  return s;
}

}  // namespace

TEST_CASE("a box resting on a floor by its vertices sinks m g / (4 k) and carries its weight, on a plane and on a mesh", "[bodies]") {
  const double g = 9.81, kn = 1e5;
  for (const bool mesh : {false, true}) {
    World w = make_world(1e-4, Vec3(0, 0, -g));
    BodyWallSpec s = contact(0, kn, 0.5, 0.3);  // 4 vertices at 0.5 each: critical damping of the box
    if (mesh)
      s.mesh = static_cast<std::int32_t>(add_floor_mesh(w));
    else
      s.plane = static_cast<std::int32_t>(w.add_plane(Vec3::Zero(), Vec3::UnitZ(), 0));
    const std::size_t bi = add_box(w, 0.002);
    w.add_body_wall(s);
    w.run_time(1.0);
    const std::string c = mesh ? "box on a mesh floor" : "box on a plane floor";
    const Body& b = w.bodies()[bi];
    const double depth = kMass * g / (4 * kn);
    REQUIRE(w.body_walls()[0].touching == 4);
    // at rest the springs carry the weight exactly; the depth follows from it
    check_rel(c, "vertical contact force / m g", w.body_walls()[0].force.z() / (kMass * g), 1.0, 1e-6);
    check_rel(c, "sinking of the underside, m", -(b.rb.pos().z() - 0.05), depth, 1e-4);
    check_below(c, "speed at rest, m/s", b.rb.vel().norm(), 1e-9);
    check_below(c, "tilt at rest, rad", (b.rb.orientation().toRotationMatrix() - Mat3::Identity()).norm(), 1e-9);
    const Vec3 reaction = mesh ? w.meshes()[static_cast<std::size_t>(s.mesh)].force : w.planes()[static_cast<std::size_t>(s.plane)].force;
    check_rel(c, "load on the floor / -m g", reaction.z() / (-kMass * g), 1.0, 1e-6);
  }
}

TEST_CASE("a box that lands flat bounces back at its impact speed after half a period pi sqrt(m / 4k)", "[bodies]") {
  const double kn = 1e5, v0 = 0.5, dt = 1e-5;
  World w = make_world(dt);
  w.enable_energy();
  BodyWallSpec s = contact(0, kn, 0, 0.3);
  s.plane = static_cast<std::int32_t>(w.add_plane(Vec3::Zero(), Vec3::UnitZ(), 0));
  const std::size_t bi = add_box(w, 1e-3, Vec3(0, 0, -v0));
  w.add_body_wall(s);
  std::int64_t touching = 0;
  double strain_max = 0;
  while (w.time() < 0.03) {
    w.step();
    if (w.body_walls()[0].touching > 0) ++touching;
    strain_max = std::max(strain_max, w.energy().strain);
  }
  const std::string c = "box bounce";
  const double half_period = kPi * std::sqrt(kMass / (4 * kn));
  check_abs(c, "contact duration, s", static_cast<double>(touching) * dt, half_period, 3 * dt);
  check_rel(c, "rebound speed, m/s", w.bodies()[bi].rb.vel().z(), v0, 1e-4);
  // at the deepest point the kinetic energy is all in the four springs
  check_rel(c, "peak spring energy / impact kinetic energy", strain_max, 0.5 * kMass * v0 * v0, 1e-3);
  check_below(c, "spin after a flat landing, rad/s", w.bodies()[bi].rb.spin().norm(), 1e-9);
}

TEST_CASE("a damped landing: the dashpots take what the box loses, the budget closes", "[bodies]") {
  const double kn = 1e5, v0 = 0.5, g = 9.81;
  World w = make_world(1e-5, Vec3(0, 0, -g));
  w.enable_energy();
  BodyWallSpec s = contact(0, kn, 0.1, 0.3);
  s.plane = static_cast<std::int32_t>(w.add_plane(Vec3::Zero(), Vec3::UnitZ(), 0));
  add_box(w, 1e-3, Vec3(0.2, 0, -v0));  // sliding as it lands: friction takes some too
  w.add_body_wall(s);
  const Energy e0 = w.energy();
  const double total0 = e0.kinetic + e0.gravity;
  w.run_time(0.2);
  const Energy e = w.energy();
  const double total = e.kinetic + e.gravity + e.strain + e.damping + e.friction - e.boundary;
  const std::string c = "box damped landing";
  REQUIRE(e.damping > 0.01 * total0);
  REQUIRE(e.friction > 0.01 * total0);
  check_below(c, "energy budget error / initial energy", std::abs(total - total0) / std::abs(total0), 1e-3);
}

TEST_CASE("a box on a slope sticks while tan(theta) < mu and slides at g (sin theta - mu cos theta) above", "[bodies]") {
  const double g = 9.81, kn = 1e6, theta = 20.0 * kPi / 180;
  for (const double mu : {0.5, 0.2}) {
    // the slope as gravity turned about y: the floor stays z = 0, gravity points down and along +x
    World w = make_world(2e-5, Vec3(g * std::sin(theta), 0, -g * std::cos(theta)));
    BodyWallSpec s = contact(0, kn, 0.5, mu);
    s.plane = static_cast<std::int32_t>(w.add_plane(Vec3::Zero(), Vec3::UnitZ(), 0));
    const double depth = kMass * g * std::cos(theta) / (4 * kn);
    const std::size_t bi = add_box(w, -depth);  // in place at its resting depth
    w.add_body_wall(s);
    w.run_time(0.1);
    const double x1 = w.bodies()[bi].rb.pos().x(), v1 = w.bodies()[bi].rb.vel().x(), t1 = w.time();
    w.run_time(0.2);
    const double x2 = w.bodies()[bi].rb.pos().x(), v2 = w.bodies()[bi].rb.vel().x(), t2 = w.time();
    const std::string c = mu > std::tan(theta) ? "box sticking on a 20 deg slope" : "box sliding on a 20 deg slope";
    if (mu > std::tan(theta)) {
      // held by the shear springs: they stretch by m g sin / (4 ks), and no further
      check_below(c, "creep from 0.1 to 0.3 s, m", std::abs(x2 - x1), 1e-9);
      check_below(c, "shift from the start, m", std::abs(x2), 2 * kMass * g * std::sin(theta) / (4 * kn));
    } else {
      const double a = g * (std::sin(theta) - mu * std::cos(theta));
      check_rel(c, "acceleration from the speeds, m/s^2", (v2 - v1) / (t2 - t1), a, 1e-3);
      check_rel(c, "acceleration from the distance, m/s^2", 2 * (x2 - x1 - v1 * (t2 - t1)) / ((t2 - t1) * (t2 - t1)), a, 2e-3);
    }
  }
}

TEST_CASE("body-wall contacts: the time step bound, a checkpoint continued bit for bit, and refused walls", "[bodies]") {
  WorldOptions o;
  o.gravity = Vec3(0.5, 0, -9.81);
  World w(o);
  const std::size_t plane = w.add_plane(Vec3::Zero(), Vec3::UnitZ(), 0);
  const std::size_t bi = add_box(w, -1e-5);
  BodyWallSpec s = contact(bi, 1e7, 0.2, 0.1);
  s.plane = static_cast<std::int32_t>(plane);
  w.add_body_wall(s);
  // the box's mass on all 8 vertices' springs, with the dashpots of all of them: the smaller of
  // sqrt(m / k) and sqrt(I_min / (k L^2)), L the farthest vertex from the cg
  const CriticalStep cs = w.critical_step();
  REQUIRE(cs.wall_contact);
  const double k = 8 * 1e7, zeta = 0.2 * std::sqrt(8.0), f = std::sqrt(1 + zeta * zeta) - zeta;
  const double i_min = kMass * (0.2 * 0.2 + 0.1 * 0.1) / 12, reach = std::sqrt(0.1 * 0.1 + 0.1 * 0.1 + 0.05 * 0.05);
  const double expected = std::min(std::sqrt(kMass / k), std::sqrt(i_min / (k * reach * reach))) * f;
  check_rel("body-wall time step", "critical step, s", cs.dt, expected, 1e-12);
  w.run_steps(300);
  REQUIRE(w.body_walls()[0].touching == 4);
  const std::string path = "body_walls_checkpoint.h5";
  w.checkpoint(path);
  std::unique_ptr<World> copy = World::restore(path);
  std::remove(path.c_str());
  REQUIRE(copy->body_walls().size() == 1);
  for (int i = 0; i < 500; ++i) {
    w.step();
    copy->step();
  }
  CHECK(w.state_hash() == copy->state_hash());
  CHECK(w.bodies()[bi].rb.pos() == copy->bodies()[bi].rb.pos());

  // refused: a body's own mesh, a virtual mesh, a body with no contact mesh, a bad stiffness
  BodyWallSpec own = contact(bi, 1e5, 0, 0);
  own.mesh = w.bodies()[bi].walls[0];
  CHECK_THROWS_WITH(w.add_body_wall(own), Catch::Contains("moves with body 1"));
  MeshSpec virt;
  virt.mesh = std::make_shared<const TriMesh>(make_mesh(box_soup(Vec3(2, 2, 2), Vec3(3, 3, 3))));
  virt.contact = false;
  BodyWallSpec on_virtual = contact(bi, 1e5, 0, 0);
  on_virtual.mesh = static_cast<std::int32_t>(w.add_mesh(virt));
  CHECK_THROWS_WITH(w.add_body_wall(on_virtual), Catch::Contains("virtual"));
  BodyWallSpec soft = contact(bi, 0, 0, 0);
  soft.plane = static_cast<std::int32_t>(plane);
  CHECK_THROWS_WITH(w.add_body_wall(soft), Catch::Contains("stiffness must be > 0 (got 0)"));
  BodyWallSpec both = contact(bi, 1e5, 0, 0);
  both.plane = static_cast<std::int32_t>(plane);
  both.mesh = 0;
  CHECK_THROWS_WITH(w.add_body_wall(both), Catch::Contains("one wall"));
}
