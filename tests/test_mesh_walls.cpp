// Mesh walls, bodies, cables and measures inside a World: contacts with faces, edges and
// vertices (one per patch), a cable against the closed-form spring-mass motion, a body resting
// on a bed, the measure against exact counts, and the energy budget with bodies and cables.
#include <catch2/catch.hpp>
#include <cmath>
#include <memory>
#include <vector>

#include "engine/core/error.hpp"
#include "engine/geometry/mesh.hpp"
#include "helpers.hpp"

using namespace scree;
using scree::test::make_material;
using scree::test::make_world;
using scree::test::sphere_mass;

namespace {

std::shared_ptr<const TriMesh> mesh_of(const TriangleSoup& s) { return std::make_shared<const TriMesh>(make_mesh(s)); }

// a flat square [-a, a]^2 at z = 0 split into n x n cells of two triangles each, facing +z
TriangleSoup flat_grid(double a, int n) {
  TriangleSoup s;
  const double h = 2 * a / n;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const Vec3 p00(-a + i * h, -a + j * h, 0), p10(-a + (i + 1) * h, -a + j * h, 0), p01(-a + i * h, -a + (j + 1) * h, 0),
          p11(-a + (i + 1) * h, -a + (j + 1) * h, 0);
      s.push_back({p00, p10, p11});
      s.push_back({p00, p11, p01});
    }
  return s;
}

// six triangles around an apex at the origin, in the plane z = 0
TriangleSoup fan(double r) {
  TriangleSoup s;
  for (int k = 0; k < 6; ++k) {
    const double a0 = k * kPi / 3, a1 = (k + 1) * kPi / 3;
    s.push_back({Vec3::Zero(), Vec3(r * std::cos(a0), r * std::sin(a0), 0), Vec3(r * std::cos(a1), r * std::sin(a1), 0)});
  }
  return s;
}

constexpr double kK = 1e6;  // ball material stiffness; against a rigid wall the contact has kn = kK

World contact_world(double dt = 1e-9) {
  World w = make_world(dt);
  w.add_material(make_material("grain", 2500, kK, kK, 0.0));
  return w;
}

// the force on a ball at rest at p after one tiny step
Vec3 static_force(World& w, const Vec3& p, double r) {
  BallSpec b;
  b.pos = p;
  b.radius = r;
  b.material = 1;
  const Handle h = w.add_ball(b);
  w.step();
  return w.balls().force[w.row(h)];
}

}  // namespace

TEST_CASE("ball on a mesh: one contact at a face, a shared edge, a fan apex, a convex edge and corner", "[bodies]") {
  const double r = 0.01, ov = 1e-4;
  SECTION("face and the shared diagonal of a flat square") {
    for (const Vec3& xy : {Vec3(0.013, -0.021, 0), Vec3(0.02, 0.02, 0), Vec3(0, 0, 0), Vec3(0.05, 0.0, 0)}) {
      World w = contact_world();
      MeshSpec m;
      m.mesh = mesh_of(flat_grid(0.1, 2));  // cell corners and diagonals at 0, +-0.05, +-0.1
      w.add_mesh(m);
      const Vec3 f = static_force(w, xy + Vec3(0, 0, r - ov), r);
      CHECK(f.z() == Approx(kK * ov).epsilon(1e-6));
      CHECK(std::abs(f.x()) + std::abs(f.y()) < 1e-9 * kK * ov);
      CHECK(w.mesh_contact_count() == 1);
    }
  }
  SECTION("the apex of a fan of six triangles") {
    World w = contact_world();
    MeshSpec m;
    m.mesh = mesh_of(fan(0.1));
    w.add_mesh(m);
    const Vec3 f = static_force(w, Vec3(0, 0, r - ov), r);
    CHECK(f.z() == Approx(kK * ov).epsilon(1e-6));
    CHECK(w.mesh_contact_count() == 1);
  }
  SECTION("a convex edge and a corner of a box, approached diagonally") {
    const Vec3 edge_dir = Vec3(1, 0, 1).normalized();  // the edge y-axis-parallel at x = 1, z = 1
    const Vec3 corner_dir = Vec3(1, 1, 1).normalized();
    for (const auto& [point, dir] : {std::pair{Vec3(1, 0.5, 1), edge_dir}, std::pair{Vec3(1, 1, 1), corner_dir}}) {
      World w = contact_world();
      MeshSpec m;
      m.mesh = mesh_of(box_soup(Vec3::Zero(), Vec3::Ones()));
      w.add_mesh(m);
      const Vec3 f = static_force(w, point + (r - ov) * dir, r);
      CHECK(f.norm() == Approx(kK * ov).epsilon(1e-6));
      CHECK(f.normalized().dot(dir) == Approx(1).epsilon(1e-9));
      CHECK(w.mesh_contact_count() == 1);
    }
  }
  SECTION("an inside corner of a box keeps its three faces") {
    World w = contact_world();
    MeshSpec m;
    m.mesh = mesh_of(box_soup(Vec3::Zero(), Vec3::Ones()));
    w.add_mesh(m);
    const Vec3 f = static_force(w, Vec3::Constant(r - ov), r);
    CHECK(w.mesh_contact_count() == 3);
    CHECK((f - Vec3::Constant(kK * ov)).norm() < 1e-6 * kK * ov);
  }
}

TEST_CASE("a ball sliding over many shared edges feels no double force", "[bodies]") {
  // frictionless ball resting on a finely triangulated floor, sliding diagonally across 40
  // cells: its height must stay at the equilibrium overlap (a double force would kick it up)
  const double r = 0.005, g = 9.81;
  World w = make_world(2e-6, Vec3(0, 0, -g));
  w.add_material(make_material("grain", 2500, kK, kK, 0.0));
  MeshSpec m;
  m.mesh = mesh_of(flat_grid(0.1, 40));
  w.add_mesh(m);
  const double mass = sphere_mass(r, 2500);
  const double ov_eq = mass * g / kK;
  BallSpec b;
  b.pos = Vec3(-0.08, -0.07, r - ov_eq);
  b.radius = r;
  b.material = 1;
  b.vel = Vec3(1.0, 0.9, 0);
  const Handle h = w.add_ball(b);
  double worst = 0;
  for (int s = 0; s < 75000; ++s) {
    w.step();
    worst = std::max(worst, std::abs(w.balls().pos[w.row(h)].z() - (r - ov_eq)));
  }
  CHECK(w.balls().pos[w.row(h)].x() > 0.06);  // it crossed the floor
  CHECK(worst < 1e-3 * ov_eq);
  CHECK(w.balls().vel[w.row(h)].x() == Approx(1.0).epsilon(1e-9));
}

TEST_CASE("a mesh coming down on resting balls: no contact starts late", "[bodies]") {
  // 25 balls at rest, no gravity; a plate comes down at 0.5 m/s, 5 skins before it touches: the
  // lists are remade as it moves, and each ball's first contact starts within one step's travel
  // of the plate reaching it
  const double r = 0.01, v = 0.5, dt = 1e-5, skin = 0.002;
  WorldOptions o;
  o.gravity = Vec3::Zero();
  o.dt_auto = false;
  o.dt = dt;
  o.skin = skin;
  World w(o);
  w.add_material(make_material("grain", 2500, 1e6, 1e6, 0.5));
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 5; ++j) {
      BallSpec b;
      b.pos = Vec3(-0.1 + 0.05 * i, -0.1 + 0.05 * j, r);
      b.radius = r;
      b.material = 1;
      w.add_ball(b);
    }
  MeshSpec ms;
  ms.mesh = mesh_of(flat_grid(0.2, 4));
  ms.pos = Vec3(0, 0, 0.03);
  ms.vel = Vec3(0, 0, -v);
  w.add_mesh(ms);
  std::vector<double> first(25, -1);
  std::int64_t builds = -1;  // at the first touch
  while (w.time() < 0.025) {
    w.step();
    const double plate = 0.03 - v * w.time();
    for (std::size_t k = 0; k < 25; ++k)
      if (first[k] < 0 && w.balls().force[k].norm() > 0) {
        first[k] = r - (plate - w.balls().pos[k].z());
        if (builds < 0) builds = w.neighbor_builds();
      }
  }
  // before the touch the plate came 0.01 m, at most skin / 2 between two rebuilds
  CHECK(builds >= 10);
  for (std::size_t k = 0; k < 25; ++k) {
    INFO("ball " << k);
    REQUIRE(first[k] > 0);
    CHECK(first[k] <= v * dt * 1.000001);
  }
}

TEST_CASE("a body pulled by a cable follows the closed-form spring-mass motion", "[bodies]") {
  // m x'' = k (s t - x) while the cable is stretched: x = s t - (s/w) sin(w t), w = sqrt(k/m);
  // at w t = pi it goes slack with the body at 2 s, then the body coasts
  const double m = 2.0, k = 800.0, s = 0.3, dt = 1e-4;
  const double om = std::sqrt(k / m);
  World w = make_world(dt);
  w.enable_energy();
  BodySpec bs;
  bs.mass = m;
  bs.inertia = Mat3(Vec3(0.1, 0.1, 0.1).asDiagonal());
  bs.cg = Vec3(0, 0, 0);
  const std::size_t bi = w.add_body(bs);
  CableSpec cs;
  cs.body = static_cast<std::int32_t>(bi);
  cs.hitch = Vec3::Zero();
  cs.anchor = Vec3(5, 0, 0);
  cs.stiffness = k;
  cs.speed = s;
  w.add_cable(cs);
  const double t_slack = kPi / om;
  double worst = 0;
  while (w.time() < 1.5 * t_slack) {
    w.step();
    const double t = w.time();
    const double x = w.bodies()[bi].rb.pos().x();
    const double exact = t <= t_slack ? s * t - s / om * std::sin(om * t) : 2 * s * (t - t_slack) + s * t_slack;
    worst = std::max(worst, std::abs(x - exact));
    const Cable& c = w.cables()[0];
    if (t < 0.99 * t_slack) {
      REQUIRE(c.tension > 0);
      REQUIRE(c.tension == Approx(k * (s * t - x)).epsilon(1e-9));
    }
    if (t > 1.01 * t_slack) REQUIRE(c.tension == 0);
  }
  // second order: the error is a small multiple of (w dt)^2 x amplitude
  CHECK(worst < 10 * (om * dt) * (om * dt) * s / om);
  CHECK(w.bodies()[bi].rb.vel().x() == Approx(2 * s).epsilon(1e-5));
  // all the cable's work went into kinetic energy once slack; the reel's work balances the budget
  const Cable& c = w.cables()[0];
  CHECK(c.work == Approx(0.5 * m * 4 * s * s).epsilon(1e-4));
  const Energy e = w.energy();
  CHECK(e.kinetic + e.strain - e.boundary == Approx(0).margin(1e-4 * e.kinetic));
}

TEST_CASE("a box body comes to rest on a layer of balls", "[bodies]") {
  const double r = 0.01, g = 9.81;
  World w = make_world(2e-5, Vec3(0, 0, -g));
  w.add_material(make_material("grain", 2500, kK, kK, 0.5, 0.7));
  w.add_plane(Vec3::Zero(), Vec3::UnitZ(), 0);
  for (int i = 0; i < 10; ++i)
    for (int j = 0; j < 10; ++j) {
      BallSpec b;
      b.pos = Vec3(-0.09 + 0.02 * i, -0.09 + 0.02 * j, r);
      b.radius = r;
      b.material = 1;
      w.add_ball(b);
    }
  MeshSpec ms;
  ms.mesh = mesh_of(box_soup(Vec3(-0.08, -0.08, 0), Vec3(0.08, 0.08, 0.02)));
  ms.pos = Vec3(0, 0, 2 * r + 0.002);
  const std::size_t mi = w.add_mesh(ms);
  BodySpec bs;
  bs.walls = {static_cast<std::int32_t>(mi)};
  bs.density = 1000;
  const std::size_t bi = w.add_body(bs);
  const double mass = 1000 * 0.16 * 0.16 * 0.02;
  CHECK(w.bodies()[bi].rb.mass() == Approx(mass).epsilon(1e-12));
  // the cg of a box is its centre, the inertia m (b^2 + c^2) / 12
  CHECK(w.bodies()[bi].rb.pos().z() == Approx(2 * r + 0.002 + 0.01).epsilon(1e-12));
  CHECK(w.bodies()[bi].rb.moments()[0] == Approx(mass * (0.16 * 0.16 + 0.02 * 0.02) / 12).epsilon(1e-9));
  for (int s = 0; s < 25000; ++s) w.step();
  const Body& b = w.bodies()[bi];
  CHECK(b.rb.vel().norm() < 1e-3);
  // the balls carry its weight
  CHECK(b.contact_force.z() == Approx(mass * g).epsilon(0.01));
  // it rests on the layer: its underside a little below the ball tops
  const double bottom = b.rb.pos().z() - 0.01;
  CHECK(bottom < 2 * r);
  CHECK(bottom > 2 * r - 0.05 * r);
  CHECK(std::abs(b.rb.spin().norm()) < 1e-2);
}

TEST_CASE("a measure counts the balls inside a closed mesh, moving with its body", "[bodies]") {
  World w = make_world(1e-6);
  w.add_material(make_material("grain", 2500, kK, kK, 0.5));
  // balls on a grid of spacing 0.01 over [-0.1, 0.1]^3 (centres off the box faces)
  std::size_t expected_box = 0;
  for (int i = 0; i < 20; ++i)
    for (int j = 0; j < 20; ++j)
      for (int k = 0; k < 20; ++k) {
        const Vec3 p(-0.095 + 0.01 * i, -0.095 + 0.01 * j, -0.095 + 0.01 * k);
        BallSpec b;
        b.pos = p;
        b.radius = 0.001;
        b.material = 1;
        w.add_ball(b);
        if (p.x() > -0.05 && p.x() < 0.03 && std::abs(p.y()) < 0.02 && p.z() > 0 && p.z() < 0.06) ++expected_box;
      }
  MeshSpec ms;
  ms.mesh = mesh_of(box_soup(Vec3(-0.05, -0.02, 0), Vec3(0.03, 0.02, 0.06)));
  ms.contact = false;
  const std::size_t mi = w.add_mesh(ms);
  const std::size_t q = w.add_measure(static_cast<std::int32_t>(mi));
  CHECK(w.measure(q).count == expected_box);
  CHECK(w.measure(q).volume == Approx(0.08 * 0.04 * 0.06).epsilon(1e-12));
  CHECK(w.measure(q).mass == Approx(static_cast<double>(expected_box) * sphere_mass(0.001, 2500)).epsilon(1e-12));
  // a body turns the box a quarter turn about z through its cg: x and y swap roles
  BodySpec bs;
  bs.walls = {static_cast<std::int32_t>(mi)};
  bs.mass = 1;
  bs.inertia = Mat3::Identity();
  bs.cg = Vec3(-0.01, 0, 0.03);
  const std::size_t bi = w.add_body(bs);
  w.bodies()[bi].rb.set_orientation(Quat(Eigen::AngleAxisd(kPi / 2, Vec3::UnitZ())));
  w.touch_bodies();
  w.step();
  std::size_t expected_turned = 0;
  for (std::size_t i = 0; i < w.balls().size(); ++i) {
    const Vec3 p = w.balls().pos[i] - Vec3(-0.01, 0, 0.03);  // about the cg
    // turned box: half-widths 0.04 along y and 0.02 along x
    if (std::abs(p.y()) < 0.04 && std::abs(p.x()) < 0.02 && std::abs(p.z()) < 0.03) ++expected_turned;
  }
  CHECK(expected_turned > 0);
  CHECK(w.measure(q).count == expected_turned);
  // a sphere: the count approaches the sphere's volume over the cell volume
  World w2 = make_world(1e-6);
  w2.add_material(make_material("grain", 2500, kK, kK, 0.5));
  std::size_t in_sphere = 0;
  for (int i = 0; i < 40; ++i)
    for (int j = 0; j < 40; ++j)
      for (int k = 0; k < 40; ++k) {
        const Vec3 p(-0.0975 + 0.005 * i, -0.0975 + 0.005 * j, -0.0975 + 0.005 * k);
        BallSpec b;
        b.pos = p;
        b.radius = 0.0005;
        b.material = 1;
        w2.add_ball(b);
        if (p.norm() < 0.08) ++in_sphere;
      }
  MeshSpec sph;
  sph.mesh = mesh_of(icosphere_soup(0.08, 5));
  sph.contact = false;
  const std::size_t q2 = w2.add_measure(static_cast<std::int32_t>(w2.add_mesh(sph)));
  // the polyhedron is inside the sphere: it may miss a thin shell of points only
  const std::size_t n2 = w2.measure(q2).count;
  CHECK(n2 <= in_sphere);
  CHECK(static_cast<double>(n2) > 0.99 * static_cast<double>(in_sphere));
}

TEST_CASE("bad bodies, cables and measures are named", "[bodies]") {
  World w = make_world(1e-5);
  w.add_material(make_material("grain", 2500, kK, kK, 0.5));
  BodySpec bs;
  bs.mass = -1;
  bs.inertia = Mat3::Identity();
  CHECK_THROWS_WITH(w.add_body(bs), Catch::Contains("mass must be > 0"));
  bs.mass = 1;
  bs.inertia = Mat3(Vec3(1, -2, 1).asDiagonal());
  CHECK_THROWS_WITH(w.add_body(bs), Catch::Contains("not positive definite"));
  TriangleSoup open = box_soup(Vec3::Zero(), Vec3::Ones());
  open.pop_back();
  open.pop_back();
  MeshSpec ms;
  ms.mesh = mesh_of(open);
  const std::size_t mi = w.add_mesh(ms);
  CHECK_THROWS_WITH(w.add_measure(static_cast<std::int32_t>(mi)), Catch::Contains("open") && Catch::Contains("4"));
  BodySpec dense;
  dense.walls = {static_cast<std::int32_t>(mi)};
  dense.density = 1000;
  CHECK_THROWS_WITH(w.add_body(dense), Catch::Contains("open"));
}

TEST_CASE("a ball on a moving mesh belt picks up 2/7 of the belt speed", "[bodies]") {
  // friction accelerates the ball and spins it until its contact point moves with the belt:
  // v + w r = V with v = mu g t and w r = 5/2 mu g t, so t = 2V/(7 mu g) and v = 2V/7
  const double r = 0.01, g = 9.81, mu = 0.3, V = 0.5;
  World w = make_world(1e-5, Vec3(0, 0, -g));
  w.add_material(make_material("grain", 2500, kK, kK, mu));
  ContactSpec cs;
  cs.a = 1;
  cs.b = 0;
  cs.damping_normal = 0.7;  // no bounce from the initial overlap
  w.set_contact(cs);
  MeshSpec m;
  m.mesh = mesh_of(flat_grid(1.0, 4));
  m.vel = Vec3(V, 0, 0);
  const std::size_t mi = w.add_mesh(m);
  const double mass = sphere_mass(r, 2500);
  BallSpec b;
  b.pos = Vec3(0, 0, r - mass * g / kK);
  b.radius = r;
  b.material = 1;
  const Handle h = w.add_ball(b);
  double t_stick = -1;
  while (w.time() < 0.1) {
    w.step();
    const std::size_t i = w.row(h);
    const double slip = V - (w.balls().vel[i].x() - w.balls().spin[i].y() * r);
    if (t_stick < 0 && slip < 1e-3 * V) t_stick = w.time();
  }
  const std::size_t i = w.row(h);
  CHECK(t_stick == Approx(2 * V / (7 * mu * g)).epsilon(0.01));
  CHECK(w.balls().vel[i].x() == Approx(2 * V / 7).epsilon(0.005));
  // the mesh moved with its prescribed velocity
  CHECK(w.meshes()[mi].to_world(Vec3::Zero()).x() == Approx(V * w.time()).epsilon(1e-9));
}

TEST_CASE("a spinning mesh turns about its centre", "[bodies]") {
  World w = make_world(1e-3);
  w.add_material(make_material("grain", 2500, kK, kK, 0.3));
  MeshSpec m;
  m.mesh = mesh_of(box_soup(Vec3(-1, -1, -1), Vec3(1, 1, 1)));
  m.pos = Vec3(2, 0, 0);
  m.spin = Vec3(0, 0, kPi / 2);  // a quarter turn per second about z through the box centre (2, 0, 0)
  const std::size_t mi = w.add_mesh(m);
  for (int s = 0; s < 1000; ++s) w.step();
  const MeshWall& mw = w.meshes()[mi];
  // the local corner (1, 0, 0) started at (3, 0, 0) and is now at (2, 1, 0)
  CHECK((mw.to_world(Vec3(1, 0, 0)) - Vec3(2, 1, 0)).norm() < 1e-9);
  CHECK((mw.velocity_at(Vec3(2, 1, 0)) - Vec3(-kPi / 2, 0, 0)).norm() < 1e-12);
}

TEST_CASE("a body and a ball collide elastically: momentum, angular momentum and energy kept", "[bodies]") {
  const double r = 0.01;
  World w = make_world(2e-6);
  w.add_material(make_material("grain", 2500, kK, kK, 0.4));
  w.enable_energy();
  MeshSpec ms;
  ms.mesh = mesh_of(box_soup(Vec3(-0.05, -0.05, -0.05), Vec3(0.05, 0.05, 0.05)));
  ms.material = 1;
  const std::size_t mi = w.add_mesh(ms);
  BodySpec bs;
  bs.walls = {static_cast<std::int32_t>(mi)};
  bs.density = 50;  // 0.05 kg, a few times the ball
  bs.vel = Vec3(1.0, 0, 0);
  const std::size_t bi = w.add_body(bs);
  BallSpec b;
  b.pos = Vec3(0.05 + r + 0.002, 0.03, 0.01);  // off centre: the body must spin
  b.radius = r;
  b.material = 1;
  b.vel = Vec3(-0.5, 0.2, 0);
  const Handle h = w.add_ball(b);
  auto totals = [&](Vec3& p, Vec3& l) {
    const RigidBody& rb = w.bodies()[bi].rb;
    const std::size_t i = w.row(h);
    const double mb = w.balls().mass[i];
    p = rb.mass() * rb.vel() + mb * w.balls().vel[i];
    l = rb.angular_momentum() + rb.pos().cross(rb.mass() * rb.vel()) + w.balls().spin[i] / w.balls().inv_inertia[i] +
        w.balls().pos[i].cross(mb * w.balls().vel[i]);
  };
  Vec3 p0, l0, p1, l1;
  totals(p0, l0);
  const double e0 = w.energy().kinetic;
  for (int s = 0; s < 20000; ++s) w.step();
  totals(p1, l1);
  const Energy e = w.energy();
  CHECK(w.mesh_contact_count() == 0);             // the impact is over
  CHECK(w.bodies()[bi].rb.spin().norm() > 1e-3);  // it spun the body
  CHECK((p1 - p0).norm() < 1e-12 * p0.norm());
  CHECK((l1 - l0).norm() < 1e-9 * (l0.norm() + p0.norm() * 0.1));
  // friction acts (an oblique impact), so kinetic energy falls by what friction took
  CHECK(e.kinetic + e.friction == Approx(e0).epsilon(1e-3));
}

TEST_CASE("a damped cable: the stretch follows the damped oscillator, the budget closes", "[bodies]") {
  // u = s t - x obeys u'' + 2 zeta w u' + w^2 u = 0 while stretched: u = (s/w_d) e^{-zeta w t} sin(w_d t)
  const double m = 2.0, k = 800.0, s = 0.3, zeta = 0.3;
  const double om = std::sqrt(k / m), wd = om * std::sqrt(1 - zeta * zeta);
  auto run = [&](double dt, Energy* budget) {
    World w = make_world(dt);
    w.enable_energy();
    BodySpec bs;
    bs.mass = m;
    bs.inertia = Mat3(Vec3(0.1, 0.1, 0.1).asDiagonal());
    const std::size_t bi = w.add_body(bs);
    CableSpec cs;
    cs.body = static_cast<std::int32_t>(bi);
    cs.anchor = Vec3(5, 0, 0);
    cs.stiffness = k;
    cs.speed = s;
    cs.damping = zeta;
    w.add_cable(cs);
    double worst = 0;
    // compare while the closed-form force k u + c u' stays a pull (a cable cannot push: after
    // that the tension is clipped at zero and the motion leaves the linear oscillator)
    for (;;) {
      w.step();
      const double t = w.time();
      const double ex = std::exp(-zeta * om * t);
      const double u_exact = s / wd * ex * std::sin(wd * t);
      const double du_exact = s * ex * (std::cos(wd * t) - zeta * om / wd * std::sin(wd * t));
      if (k * u_exact + 2 * zeta * std::sqrt(k * m) * du_exact <= 0) break;
      const double u = s * t - w.bodies()[bi].rb.pos().x();
      worst = std::max(worst, std::abs(u - u_exact));
      REQUIRE(w.cables()[0].tension >= 0);
    }
    if (budget) {
      for (int i = 0; i < 20000; ++i) w.step();  // through the slack phase
      *budget = w.energy();
    }
    return worst;
  };
  Energy e;
  const double dt = 1e-4;
  const double e1 = run(dt, &e), e2 = run(dt / 2, nullptr);
  // the dashpot reads the velocity after the first half kick, so the error is first order in
  // zeta w dt: within a few times pi zeta w dt of the amplitude, and halving dt halves it
  CHECK(e1 < 10 * kPi * zeta * om * dt * s / om);
  CHECK(e1 / e2 == Approx(2).margin(0.3));
  CHECK(e.damping > 0);
  CHECK(e.kinetic + e.strain + e.damping - e.boundary == Approx(0).margin(1e-3 * e.boundary));
}
