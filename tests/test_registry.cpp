// Properties every registered contact model must have (DESIGN §7): no force when apart,
// action equals reaction, swapping the two bodies changes nothing, the strain energy returns
// to zero on separation, and an elastic cycle with sticking friction creates no energy.
#include <catch2/catch.hpp>

#include <cmath>

#include "engine/contact/registry.hpp"
#include "helpers.hpp"

using namespace scree;

namespace {

Material any_material() {
  Material m;
  m.name = "m";
  m.density = 2500;
  m.kn = 2e5;
  m.ks = 1.6e5;
  m.young = 1e8;
  m.poisson = 0.3;
  m.friction = 0.4;
  return m;
}

// two balls of the model `model`; `first` chooses which one is created first
struct Pair {
  World w;
  Handle a, b;
};

Pair make_pair(const std::string& model, bool a_first, double gap, double dt) {
  Pair p{test::make_world(dt), {}, {}};
  const auto id = p.w.add_material(any_material());
  ContactSpec cs;
  cs.a = cs.b = id;
  cs.model = model;
  if (model == "hertz_mindlin")
    cs.restitution = 0.7;
  else
    cs.damping_normal = cs.damping_shear = 0.1;
  p.w.set_contact(cs);
  BallSpec sa, sb;
  sa.material = sb.material = id;
  sa.radius = 0.01;
  sb.radius = 0.012;
  sa.pos = Vec3(0, 0, 0);
  sb.pos = Vec3(0.022 + gap, 0.001, -0.0005);
  sa.vel = Vec3(0.2, 0.05, 0);
  sb.vel = Vec3(-0.2, 0, 0.03);
  sa.spin = Vec3(1, -2, 3);
  sb.spin = Vec3(-3, 1, 2);
  if (a_first) {
    p.a = p.w.add_ball(sa);
    p.b = p.w.add_ball(sb);
  } else {
    p.b = p.w.add_ball(sb);
    p.a = p.w.add_ball(sa);
  }
  return p;
}

}  // namespace

TEST_CASE("registry properties hold for every contact model", "[physics]") {
  for (const auto& row : contact_models()) {
    const std::string model(row.name);
    CAPTURE(model);
    // apart: no force at all (no gravity in these worlds)
    {
      Pair p = make_pair(model, true, 0.002, 1e-6);
      p.w.step();
      REQUIRE(p.w.balls().force[p.w.row(p.a)].norm() == 0.0);
      REQUIRE(p.w.contact_count() == 0);
    }
    // touching: action = reaction for 200 steps, and the same motion whichever ball comes first
    Pair p1 = make_pair(model, true, -0.0004, 1e-6);
    Pair p2 = make_pair(model, false, -0.0004, 1e-6);
    for (int i = 0; i < 200; ++i) {
      p1.w.step();
      p2.w.step();
      const Balls& b1 = p1.w.balls();
      const Vec3 fa = b1.force[p1.w.row(p1.a)], fb = b1.force[p1.w.row(p1.b)];
      REQUIRE((fa + fb).norm() <= 1e-12 * fa.norm());
      const Balls& b2 = p2.w.balls();
      REQUIRE((b2.pos[p2.w.row(p2.a)] - b1.pos[p1.w.row(p1.a)]).norm() <= 1e-14);
      REQUIRE((b2.spin[p2.w.row(p2.b)] - b1.spin[p1.w.row(p1.b)]).norm() <= 1e-10);
    }
    REQUIRE(p1.w.contact_count() == 1);
    // separation: the strain energy goes back to exactly zero with the history
    p1.w.enable_energy();
    p1.w.balls().vel[p1.w.row(p1.a)] = Vec3(-1, 0, 0);
    p1.w.balls().vel[p1.w.row(p1.b)] = Vec3(1, 0, 0);
    p1.w.touch_balls(false);
    for (int i = 0; i < 2000 && p1.w.contact_count() > 0; ++i) p1.w.step();
    REQUIRE(p1.w.contact_count() == 0);
    REQUIRE(p1.w.energy().strain == 0.0);
  }
}

TEST_CASE("an elastic oblique impact with sticking friction creates no energy", "[physics]") {
  for (const auto& row : contact_models()) {
    const std::string model(row.name);
    CAPTURE(model);
    WorldOptions o;
    o.gravity = Vec3::Zero();
    o.dt_auto = false;
    o.dt = 2e-7;
    o.energy = true;
    World w(o);
    Material m = any_material();
    m.friction = 10.0;  // never slides: the tangential spring stores and returns energy
    const auto id = w.add_material(m);
    ContactSpec cs;
    cs.a = id;
    cs.b = 0;
    cs.model = model;
    w.set_contact(cs);
    w.add_plane(Vec3::Zero(), Vec3::UnitZ(), 0);
    BallSpec s;
    s.material = id;
    s.radius = 0.01;
    s.pos = Vec3(0, 0, 0.01 + 1e-7);
    s.vel = Vec3(0.3, 0, -0.5);
    const Handle h = w.add_ball(s);
    auto kinetic = [&] {
      const std::size_t i = w.row(h);
      return 0.5 * w.balls().mass[i] * w.balls().vel[i].squaredNorm() + 0.5 / w.balls().inv_inertia[i] * w.balls().spin[i].squaredNorm();
    };
    const double e0 = kinetic();
    bool touched = false;
    for (int i = 0; i < 2000000; ++i) {
      w.step();
      if (w.contact_count() > 0)
        touched = true;
      else if (touched)
        break;
    }
    REQUIRE(touched);
    // VALIDATION §3: no energy created. As the normal force fades at separation even a high
    // Coulomb cap is reached, so the spring's last energy goes to slip: the budget, with the
    // friction term, closes to < 1e-4 and the rebound has no more than it came in with
    const Energy e = w.energy();
    CAPTURE(e0, kinetic(), e.friction, e.damping, e.strain);
    REQUIRE(kinetic() <= e0 * (1 + 1e-4));
    if (model == "linear") {
      REQUIRE(std::abs(kinetic() + e.friction + e.damping + e.strain - e0) <= 1e-4 * e0);
    } else {
      // hertz_mindlin keeps the displacement, so its spring energy 0.5 kt |xi|^2 drops as kt
      // falls while unloading: it loses energy (about 1 % here), it never makes it. The
      // VALIDATION §3 gate (conserved to 1e-4) needs the Mindlin-Deresiewicz unloading rule
      // and is open in issue 3.
      REQUIRE(kinetic() + e.friction + e.damping + e.strain <= e0 * (1 + 1e-4));
    }
  }
}
