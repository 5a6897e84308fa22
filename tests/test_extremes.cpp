// Stability at the extremes: stiffnesses from 1e3 to 1e12 N/m, fixed steps from 0.5 to 5 times
// the critical one, size ratios to 1:100 both ways, 100 m/s impacts on planes and meshes,
// densities from 10 to 20000 kg/m^3, clumps of 1 and 200 spheres, friction 0 and 10, a bed of
// one ball and a body much lighter than the grains under it. Each case either stays within a
// tolerance stated from the physics, or stops with a report that names the step, the ball (or
// wall, or body), the cause and a fix; never a NaN carried on, never a crash. Where each limit
// lies, measured: docs/tradeoffs.md, "Stability at the extremes".
#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "engine/core/error.hpp"
#include "engine/core/log.hpp"
#include "engine/dynamics/rigid_body.hpp"
#include "engine/geometry/mesh.hpp"
#include "engine/query/summary.hpp"
#include "helpers.hpp"

using namespace scree;

namespace {

constexpr double kRho = 2650, kR = 0.01;

// A step loop whose scree::Error is the run's report (the outcome every case must reach if it
// does not stay within its tolerance).
struct Outcome {
  bool stopped = false;
  std::string report;
  std::int64_t steps = 0;
};

template <class F>
Outcome run(World& w, std::int64_t steps, F&& each) {
  Outcome o;
  try {
    for (std::int64_t s = 0; s < steps; ++s) {
      w.step();
      ++o.steps;
      if (!each()) break;
    }
  } catch (const Error& e) {
    o.stopped = true;
    o.report = e.what();
  }
  return o;
}
Outcome run(World& w, std::int64_t steps) {
  return run(w, steps, [] { return true; });
}

// a report that says where (the step, a ball, wall or body), why and what to do
void check_report(const Outcome& o) {
  INFO(o.report);
  CHECK(o.stopped);
  CHECK_THAT(o.report, Catch::Contains("step ") || Catch::Contains("fixed dt"));
  CHECK_THAT(o.report, Catch::Contains("ball") || Catch::Contains("wall") || Catch::Contains("body"));
  CHECK_THAT(o.report, Catch::Contains("Likely fix"));
}

World auto_world(Vec3 g = Vec3(0, 0, -9.81), double safety = 0.8) {
  WorldOptions o;
  o.gravity = g;
  o.safety = safety;
  o.energy = true;
  return World(o);
}

// kinetic + gravity + strain: what a conservative scene keeps and a dissipative one loses
double mechanical(World& w) {
  const Energy e = w.energy();
  return e.kinetic + e.gravity + e.strain;
}

// One ball that touches a plane at `speed` (downward), no gravity, until it leaves it again;
// returns the rebound speed over the impact speed (an undamped linear contact gives 1).
struct Bounce {
  Outcome o;
  double e = 0;         // rebound / impact speed
  double z_min = kInf;  // lowest centre height / radius: above 1 - max_overlap while the run goes
};
Bounce bounce(double kn, double density, double speed, bool mesh) {
  World w = auto_world(Vec3::Zero());
  const auto m = w.add_material(test::make_material("m", density, kn, kn, 0.5));
  if (mesh) {
    MeshSpec ms;
    ms.mesh = std::make_shared<const TriMesh>(make_mesh(box_soup(Vec3(-1, -1, -1), Vec3(1, 1, 0))));
    w.add_mesh(ms);
  } else {
    w.add_plane(Vec3::Zero(), Vec3::UnitZ(), 0);
  }
  BallSpec s;
  s.material = m;
  s.radius = kR;
  s.pos = Vec3(0, 0, kR);
  s.vel = Vec3(0, 0, -speed);
  const Handle h = w.add_ball(s);
  Bounce b;
  b.o = run(w, 100000, [&] {
    const double z = w.balls().pos[w.row(h)].z();
    b.z_min = std::min(b.z_min, z / kR);
    return !(z > kR && w.balls().vel[w.row(h)].z() > 0);  // off the wall and going up: done
  });
  if (!b.o.stopped) b.e = w.balls().vel[w.row(h)].z() / speed;
  return b;
}

}  // namespace

// The rebound of an undamped linear contact integrated by velocity Verlet: e = 1 up to the
// integrator's error over a contact of about pi / (0.8 sqrt(0.4)) = 6 steps; measured 0.96 to
// 1.04 whatever the stiffness or density (the step follows both). The tolerance: 10 %.
TEST_CASE("stiffness from 1e3 to 1e12 N/m with dt auto: a bounce keeps its speed within 10 %", "[extremes]") {
  for (const double kn : {1e3, 1e5, 1e7, 1e9, 1e12}) {
    INFO("kn " << kn);
    const Bounce b = bounce(kn, kRho, 0.1, false);
    REQUIRE_FALSE(b.o.stopped);
    CHECK(b.e == Approx(1).margin(0.1));
    CHECK(b.e <= 1.1);         // no energy made
    CHECK(b.z_min > 1 - 0.5);  // never past the overlap limit, never through the plane
  }
}

TEST_CASE("densities from 10 to 20000 kg/m^3 with dt auto: a bounce keeps its speed within 10 %; a light-heavy collision keeps momentum",
          "[extremes]") {
  for (const double rho : {10.0, 100.0, 2650.0, 20000.0}) {
    INFO("density " << rho);
    const Bounce b = bounce(1e5, rho, 0.1, false);
    REQUIRE_FALSE(b.o.stopped);
    CHECK(b.e == Approx(1).margin(0.1));
  }
  // two balls of 10 and 20000 kg/m^3 head on: the light one's own step limits dt
  World w = auto_world(Vec3::Zero());
  const auto light = w.add_material(test::make_material("light", 10, 1e5, 1e5, 0.5));
  const auto heavy = w.add_material(test::make_material("heavy", 20000, 1e5, 1e5, 0.5));
  BallSpec s;
  s.radius = kR;
  s.material = light;
  s.vel = Vec3(1, 0, 0);
  const Handle a = w.add_ball(s);
  s.material = heavy;
  s.pos = Vec3(2 * kR + 1e-4, 0, 0);
  s.vel = Vec3::Zero();
  const Handle b = w.add_ball(s);
  const double p0 = w.balls().mass[w.row(a)] * 1.0, e0 = mechanical(w);
  const Outcome o = run(w, 20000);
  REQUIRE_FALSE(o.stopped);
  const double p1 = w.balls().mass[w.row(a)] * w.balls().vel[w.row(a)].x() + w.balls().mass[w.row(b)] * w.balls().vel[w.row(b)].x();
  CHECK(p1 == Approx(p0).epsilon(1e-9));
  CHECK(mechanical(w) <= e0 * 1.1);
  CHECK(w.balls().vel[w.row(a)].x() < 0);  // bounced back off the heavy one
}

// A fixed step: up to the critical one a bed keeps its energy; above 2 x it is refused before the
// first step (velocity Verlet needs w dt < 2 for the stiffest contact); between, the run is
// warned ("the run may diverge") and either stops with a report or runs on: a lone contact is
// stable there, a ball held by several is not (measured: +7 % at 1.5 x, +37 % at 1.9 x).
TEST_CASE("fixed dt from 0.5 to 5 x the critical step: stable, warned, or stopped with a report before the first step", "[extremes]") {
  for (const double f : {0.5, 0.9, 1.0, 1.5, 1.9, 2.1, 3.0, 5.0}) {
    INFO("dt = " << f << " x critical");
    std::vector<std::string> warned;
    auto old = set_log_sink([&](LogLevel lv, const std::string& t) {
      if (lv == LogLevel::warn) warned.push_back(t);
    });
    WorldOptions opt;
    opt.energy = true;
    World w(opt);
    const auto m = w.add_material(test::make_material("rock", kRho, 1e5, 1e5, 0.5));
    test::add_open_box(w, 0.08, 0.08);
    // 27 balls in a loose cubic stack (gaps of 2 mm), falling onto the floor and each other
    for (int i = 0; i < 27; ++i) {
      BallSpec s;
      s.material = m;
      s.radius = kR * (0.9 + 0.01 * i);
      s.pos = Vec3(0.014 + 0.025 * (i % 3), 0.014 + 0.025 * ((i / 3) % 3), 0.0125 + 0.025 * (i / 9));
      w.add_ball(s);
    }
    const double critical = w.critical_step().dt;
    w.set_dt(f * critical);
    const double e0 = mechanical(w);
    const Outcome o = run(w, 4000);
    set_log_sink(old);
    if (f > kStableStepMultiple) {
      check_report(o);
      CHECK(o.steps == 0);
      CHECK_THAT(o.report, Catch::Contains("above the stability limit"));
    } else if (f > 1) {
      REQUIRE(warned.size() == 1);
      CHECK_THAT(warned[0], Catch::Contains("the run may diverge"));
      if (o.stopped) check_report(o);
    } else {
      // falling balls lose height into strain and kinetic energy; nothing adds any (+5 %: the
      // integrator's error on the contacts of the moment)
      CHECK(!o.stopped);
      CHECK(mechanical(w) <= e0 + 0.05 * std::abs(e0));
    }
  }
}

// A large ball on fine grains and a fine ball on a large one, R/r = 10, 50, 100: the grid's two
// size classes, the skin of the mean diameter and the small balls' step all meet here.
TEST_CASE("size ratios 1:10, 1:50, 1:100 both ways: the large ball rests on the grains, the fine one on the large", "[extremes]") {
  for (const double ratio : {10.0, 50.0, 100.0}) {
    INFO("ratio " << ratio);
    const double r = 1e-3, big = ratio * r;
    // the load of the large ball on one grain, m g / k, kept to 2 % of the grain's radius
    const double big_mass = test::sphere_mass(big, kRho);
    const double kn = std::max(1e5, 2 * big_mass * 9.81 / (0.02 * r));
    {
      World w = auto_world();
      const auto m = w.add_material(test::make_material("rock", kRho, kn, kn, 0.5, 0.3));
      w.add_plane(Vec3::Zero(), Vec3::UnitZ(), 0);
      // a 5 x 5 patch of touching grains, the large ball on its middle grain
      for (int i = 0; i < 25; ++i) {
        BallSpec s;
        s.material = m;
        s.radius = r;
        s.pos = Vec3(2 * r * (i % 5 - 2), 2 * r * (i / 5 - 2), r);
        w.add_ball(s);
      }
      BallSpec s;
      s.material = m;
      s.radius = big;
      s.pos = Vec3(0, 0, 2 * r + big);
      const Handle h = w.add_ball(s);
      const Outcome o = run(w, 3000);
      if (o.stopped) {
        check_report(o);
      } else {
        // on the grains: its bottom above the floor by about a grain (less the overlaps)
        const double bottom = w.balls().pos[w.row(h)].z() - big;
        CHECK(bottom > r);
        CHECK(bottom < 2.5 * r);
      }
    }
    {
      World w = auto_world();
      const auto m = w.add_material(test::make_material("rock", kRho, 1e5, 1e5, 0.5, 0.3));
      w.add_plane(Vec3::Zero(), Vec3::UnitZ(), 0);
      BallSpec s;
      s.material = m;
      s.radius = big;
      s.pos = Vec3(0, 0, big);
      w.add_ball(s);
      s.radius = r;
      s.pos = Vec3(0, 0, 2 * big + r);
      const Handle h = w.add_ball(s);
      const Outcome o = run(w, 3000);
      REQUIRE_FALSE(o.stopped);
      // the fine ball stays on top, never through the large one
      const double gap = (w.balls().pos[w.row(h)] - w.balls().pos[0]).norm() - big - r;
      CHECK(gap > -0.5 * r);
      CHECK(gap < 0.5 * r);
    }
  }
}

// 100 m/s: with a stiffness that takes the impact (peak overlap v sqrt(m/k) = 0.1 r) the ball
// bounces back no faster than it came; with a soft one (peak overlap 30 radii) the first step
// says so instead of passing through.
TEST_CASE("impacts at 100 m/s on planes and meshes: a rebound below the impact speed, or a report", "[extremes]") {
  const double m = test::sphere_mass(kR, kRho), v = 100;
  const double k_ok = m * std::pow(v / (0.1 * kR), 2);  // peak overlap 0.1 r
  for (const bool mesh : {false, true}) {
    INFO((mesh ? "mesh" : "plane"));
    const Bounce stiff = bounce(k_ok, kRho, v, mesh);
    REQUIRE_FALSE(stiff.o.stopped);
    CHECK(stiff.e <= 1.1);
    CHECK(stiff.e > 0.5);
    CHECK(stiff.z_min > 0.5);
    const Bounce soft = bounce(1e6, kRho, v, mesh);
    check_report(soft.o);
    CHECK(soft.o.steps <= 1);
    CHECK_THAT(soft.o.report, Catch::Contains("step 1:"));
  }
}

TEST_CASE("a clump of one sphere and one of 200 spheres fall on a plane and settle, energy not increasing", "[extremes]") {
  for (const int spheres : {1, 200}) {
    INFO(spheres << " spheres");
    World w = auto_world();
    const auto m = w.add_material(test::make_material("rock", kRho, 1e5, 1e5, 0.5, 0.3));
    w.add_plane(Vec3::Zero(), Vec3::UnitZ(), 0);
    ClumpTemplate t;
    t.name = "lump";
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> u(-1, 1);
    for (int k = 0; k < spheres; ++k) {
      const double x = k == 0 ? 0 : 0.02 * u(rng), y = k == 0 ? 0 : 0.02 * u(rng), z = k == 0 ? 0 : 0.01 * u(rng);
      t.spheres.push_back({x, y, z, 0.004 + 0.002 * std::abs(u(rng))});
    }
    ClumpSpec cs;
    cs.tmpl = static_cast<std::int32_t>(w.add_clump_template(t));
    cs.material = m;
    cs.pos = Vec3(0, 0, 0.05);
    cs.vel = Vec3(0.1, 0, -0.5);
    w.add_clump(cs);
    const double e0 = mechanical(w);
    double lowest = kInf;
    const Outcome o = run(w, 6000, [&] {
      for (std::size_t i = 0; i < w.balls().size(); ++i) lowest = std::min(lowest, (w.balls().pos[i].z()) / w.balls().radius[i]);
      return true;
    });
    REQUIRE_FALSE(o.stopped);
    CHECK(mechanical(w) <= e0 + 1e-9);
    CHECK(lowest > 0.5);  // no member through the plane
    CHECK(w.clumps()[0].rb.pos().z() < 0.05);
  }
}

// Coulomb friction 0: a sliding ball keeps its speed and never spins. Friction 10: it goes to
// rolling, v = 5/7 v0 for a solid sphere, and loses energy doing so.
TEST_CASE("friction 0 and 10: sliding for ever, or rolling at 5/7 of the speed", "[extremes]") {
  for (const double mu : {0.0, 10.0}) {
    INFO("friction " << mu);
    World w = auto_world();
    const auto m = w.add_material(test::make_material("rock", kRho, 1e5, 1e5, mu));
    w.add_plane(Vec3::Zero(), Vec3::UnitZ(), 0);
    BallSpec s;
    s.material = m;
    s.radius = kR;
    s.pos = Vec3(0, 0, kR - test::sphere_mass(kR, kRho) * 9.81 / 1e5);
    s.vel = Vec3(1, 0, 0);
    const Handle h = w.add_ball(s);
    const Outcome o = run(w, 20000);
    REQUIRE_FALSE(o.stopped);
    const Vec3 v = w.balls().vel[w.row(h)], spin = w.balls().spin[w.row(h)];
    if (mu == 0) {
      CHECK(v.x() == Approx(1).epsilon(1e-9));
      CHECK(spin.norm() < 1e-9);
    } else {
      CHECK(v.x() == Approx(5.0 / 7.0).epsilon(0.02));
      // rolling without slip, but for the undamped vibration of the shear spring (5 %)
      CHECK(spin.y() * kR == Approx(v.x()).epsilon(0.05));
    }
  }
}

// One ball on a plane from z = r at rest: it oscillates about z = r - m g / k with amplitude
// m g / k (undamped) and never leaves the band.
TEST_CASE("a bed of one ball stays on its spring: within the band r - 2 m g / k to r", "[extremes]") {
  World w = auto_world();
  const auto m = w.add_material(test::make_material("rock", kRho, 1e5, 1e5, 0.5));
  w.add_plane(Vec3::Zero(), Vec3::UnitZ(), 0);
  BallSpec s;
  s.material = m;
  s.radius = kR;
  s.pos = Vec3(0, 0, kR);
  const Handle h = w.add_ball(s);
  const double sag = test::sphere_mass(kR, kRho) * 9.81 / 1e5;
  double lo = kInf, hi = -kInf;
  const Outcome o = run(w, 20000, [&] {
    const double z = w.balls().pos[w.row(h)].z();
    lo = std::min(lo, z);
    hi = std::max(hi, z);
    return true;
  });
  REQUIRE_FALSE(o.stopped);
  CHECK(lo > kR - 2 * sag * 1.05);
  CHECK(hi < kR + 0.05 * sag);
}

// A light paddle (a mesh body 1/1000 of a grain's mass) resting on grains: the grains' step
// would throw it off; its own critical step, sqrt(M/k), sets dt and it stays put.
TEST_CASE("a body much lighter than the grains under it: its own critical step limits dt and it rests", "[extremes]") {
  World w = auto_world();
  const auto m = w.add_material(test::make_material("rock", kRho, 1e5, 1e5, 0.5, 0.3));
  w.add_plane(Vec3::Zero(), Vec3::UnitZ(), 0);
  for (int i = 0; i < 9; ++i) {
    BallSpec s;
    s.material = m;
    s.radius = kR;
    s.pos = Vec3(2 * kR * (i % 3 - 1), 2 * kR * (i / 3 - 1), kR);
    w.add_ball(s);
  }
  MeshSpec ms;
  ms.mesh = std::make_shared<const TriMesh>(make_mesh(box_soup(Vec3(-0.03, -0.03, 0), Vec3(0.03, 0.03, 0.002))));
  ms.pos = Vec3(0, 0, 2 * kR);
  ms.material = m;
  BodySpec bs;
  bs.walls = {static_cast<std::int32_t>(w.add_mesh(ms))};
  bs.mass = test::sphere_mass(kR, kRho) / 1000;
  bs.cg = Vec3(0, 0, 0.001);
  bs.inertia = Mat3::Identity() * bs.mass * 1e-4;
  w.add_body(bs);
  const CriticalStep c = w.critical_step();
  CHECK(c.body == 0);
  CHECK(c.body_contact);
  // the grains' own step would be 10 x too long for the body: refused, naming it
  w.set_dt(10 * c.dt);
  const Outcome refused = run(w, 10);
  check_report(refused);
  CHECK_THAT(refused.report, Catch::Contains("body 1 against its stiffest ball contact"));
  w.set_dt_auto(0.8);
  const Outcome o = run(w, 20000);
  REQUIRE_FALSE(o.stopped);
  const double z = w.bodies()[0].rb.pos().z();
  CHECK(z > 2 * kR - 0.5 * kR);
  CHECK(z < 2 * kR + 0.01);
}

// A clump's members move with it, so the automatic step takes the clump's mass and principal
// moments on a member's stiffest contact (World::critical_step), not the member's own mass: a
// longer step than a member-by-member rule. This bed of undamped, frictional clumps of three
// shapes (a rod of three spheres, a big sphere with a small one on its side, a pair) falling into
// a box and onto each other must keep its energy at 1 x that step, as a ball bed does (the test
// above), with its larger members no help: the small members are what a member rule would see.
TEST_CASE("a clump bed at 1 x the clumps' critical step keeps its energy; the step is longer than the members' own", "[extremes]") {
  WorldOptions opt;
  opt.energy = true;
  opt.gravity = Vec3(0, 0, -9.81);
  World w(opt);
  const auto m = w.add_material(test::make_material("rock", kRho, 1e5, 1e5, 0.5));
  test::add_open_box(w, 0.12, 0.12);
  std::vector<std::size_t> shapes;
  for (const auto& spheres :
       std::vector<std::vector<std::array<double, 4>>>{{{{-0.008, 0, 0, 0.004}}, {{0, 0, 0, 0.004}}, {{0.008, 0, 0, 0.004}}},  // a rod
                                                       {{{0, 0, 0, 0.006}}, {{0.0065, 0, 0, 0.002}}},     // a big sphere with a small one
                                                       {{{0, 0, 0, 0.004}}, {{0.005, 0, 0, 0.0035}}}}) {  // a pair
    ClumpTemplate t;
    t.name = "shape" + std::to_string(shapes.size());
    t.spheres = spheres;
    shapes.push_back(w.add_clump_template(t));
  }
  std::mt19937_64 rng(11);
  for (int i = 0; i < 48; ++i) {
    ClumpSpec cs;
    cs.tmpl = static_cast<std::int32_t>(shapes[static_cast<std::size_t>(i) % shapes.size()]);
    cs.material = m;
    cs.pos = Vec3(0.015 + 0.03 * (i % 4), 0.015 + 0.03 * ((i / 4) % 4), 0.012 + 0.025 * (i / 16));
    cs.orientation = random_orientation(rng);
    w.add_clump(cs);
  }
  const CriticalStep c = w.critical_step();
  // the member-by-member rule: each member's own mass on that contact, sqrt(m / kn) and, for its
  // spin, sqrt(0.4 m / ks)
  double members = kInf;
  for (std::size_t i = 0; i < w.balls().size(); ++i) members = std::min(members, std::sqrt(0.4 * w.balls().mass[i] / 1e5));
  INFO("clump rule " << c.dt << " s, member rule " << members << " s");
  CHECK(c.clump > 0);
  CHECK(c.dt > 1.3 * members);
  w.set_dt(c.dt);
  const double e0 = mechanical(w);
  double worst = e0;
  const Outcome o = run(w, 6000, [&] {
    worst = std::max(worst, mechanical(w));
    return true;
  });
  REQUIRE_FALSE(o.stopped);
  // falling clumps turn height into strain, kinetic energy and friction; nothing may add any
  // (+5 %, as for the ball bed: the integrator's error on the contacts of the moment)
  CHECK(worst <= e0 + 0.05 * std::abs(e0));
  CHECK(summary(w).max_z < 0.1);  // landed, nobody thrown out
}
