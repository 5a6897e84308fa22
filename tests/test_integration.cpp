// Integration and the time step against closed-form answers: free fall, the ball-drop energy error,
// the critical step (thesis eq. 2.2.1, table 4.1), the stops on runaway states, the energy balance.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "checks.hpp"
#include "engine/core/error.hpp"
#include "engine/core/log.hpp"
#include "helpers.hpp"
#include "reference.hpp"

using namespace scree;
using test::make_material;
using test::make_world;

TEST_CASE("free fall is exact with velocity Verlet", "[physics]") {
  WorldOptions o;
  o.gravity = Vec3(0, 0, -9.81);
  o.dt_auto = false;
  o.dt = 1e-3;
  o.max_move = 100;  // 10 m of free fall, at last 1.4 radii per step, with nothing to meet
  World w(o);
  // soft enough that dt = 1e-3 s is within the stability limit (2 x the critical 9.4e-4 s)
  const auto m = w.add_material(make_material("a", 2650, 1e4, 1e4, 0.5));
  BallSpec s;
  s.material = m;
  s.radius = 0.01;
  s.pos = Vec3(0.1, 0.2, 10.0);
  s.vel = Vec3(0.5, 0, 1.0);
  const Handle h = w.add_ball(s);
  for (int i = 0; i < 1000; ++i) w.step();
  const double t = w.time();
  const Vec3 p = w.balls().pos[w.row(h)];
  const Vec3 v = w.balls().vel[w.row(h)];
  REQUIRE(p.z() == Approx(10.0 + 1.0 * t - 0.5 * 9.81 * t * t).margin(1e-11));
  REQUIRE(p.x() == Approx(0.1 + 0.5 * t).margin(1e-12));
  REQUIRE(v.z() == Approx(1.0 - 9.81 * t).margin(1e-11));
}

TEST_CASE("local damping damps free flight: a ball from rest falls at g (1 - alpha)", "[physics]") {
  const double alpha = 0.3;
  World w = make_world(1e-4, Vec3(0, 0, -9.81));
  const auto m = w.add_material(make_material("a", 2650, 1e6, 1e6, 0.5, alpha));
  BallSpec s;
  s.material = m;
  s.radius = 0.01;
  s.pos = Vec3(0, 0, 10.0);
  const Handle h = w.add_ball(s);
  for (int i = 0; i < 1000; ++i) w.step();
  test::check_rel(test::current_test(), "v_z (m/s)", w.balls().vel[w.row(h)].z(), -9.81 * (1 - alpha) * w.time(), 1e-3);
}

namespace {
// VALIDATION §5, linear row: R = 5 mm, rho = 2500, t_c = 0.8298 ms, dropped from 0.1 m onto a
// rigid plane with e = 1; relative energy error after `bounces` bounces at N = t_c/dt steps per contact
double drop_energy_error(double steps_per_contact, int bounces) {
  const double r = 0.005, rho = 2500, g = 9.81, tc = 0.8298e-3;
  const double m = test::sphere_mass(r, rho);
  const double k = m * kPi * kPi / (tc * tc);
  World w = make_world(tc / steps_per_contact, Vec3(0, 0, -g));
  const auto mat = w.add_material(make_material("a", rho, k, k, 0.0));
  w.add_plane(Vec3::Zero(), Vec3::UnitZ(), 0);
  BallSpec s;
  s.material = mat;
  s.radius = r;
  s.pos = Vec3(0, 0, 0.1);
  const Handle h = w.add_ball(s);
  const double e0 = m * g * 0.1;
  int count = 0;
  bool touching = false;
  for (;;) {
    w.step();
    const bool now = w.contact_count() > 0;
    if (touching && !now && ++count == bounces) break;
    touching = now;
  }
  const std::size_t i = w.row(h);
  const double e = 0.5 * m * w.balls().vel[i].squaredNorm() + m * g * w.balls().pos[i].z();
  return (e - e0) / e0;
}
}  // namespace

TEST_CASE("ball-drop energy error falls with steps per contact (energy-error gates)", "[physics]") {
  const double e20 = drop_energy_error(20, 100);
  const double e50 = drop_energy_error(50, 100);
  const double e100 = drop_energy_error(100, 100);
  CAPTURE(e20, e50, e100);
  test::check_below(test::current_test(), "|dE/E| at N = 20", std::abs(e20), 1e-2);
  test::check_below(test::current_test(), "|dE/E| at N = 50", std::abs(e50), 1e-3);
  test::check_below(test::current_test(), "|dE/E| at N = 100", std::abs(e100), 1e-5);
}

TEST_CASE("thesis table 4.1: dt = sqrt(m/kn) for a unit mass, overlap = 300 N / kn", "[physics]") {
  const double table_kn[] = {5e5, 1e6, 5e6, 8e6, 1e7, 1.25e7, 1.5e7, 1.75e7};
  const double table_dt[] = {1.41e-3, 1.0e-3, 4.47e-4, 3.54e-4, 3.16e-4, 2.83e-4, 2.58e-4, 2.39e-4};
  const double table_dn[] = {6e-4, 3e-4, 6e-5, 3.75e-5, 3e-5, 2.4e-5, 2e-5, 1.71e-5};
  for (int c = 0; c < 8; ++c) {
    World w = make_world(1e-6);
    const double r = 0.05;
    const double rho = 1.0 / (4.0 / 3.0 * kPi * r * r * r);  // unit mass
    // ks small enough that the translational mode limits, as in the table
    const auto m = w.add_material(make_material("rock", rho, table_kn[c], 0.1 * table_kn[c], 0.5));
    w.add_plane(Vec3::Zero(), Vec3::UnitZ(), 0);  // rigid: the contact stiffness is the ball's kn
    BallSpec s;
    s.material = m;
    s.radius = r;
    s.pos = Vec3(0, 0, 1);
    w.add_ball(s);
    const CriticalStep cs = w.critical_step();
    CAPTURE(table_kn[c]);
    REQUIRE_FALSE(cs.rotational);
    const std::string label = test::current_test() + " kn=" + test::num(table_kn[c]);
    test::check_rel(label, "critical dt (s)", cs.dt, table_dt[c], 5e-3);  // the table has three digits
    test::check_rel(label, "overlap at 300 N (m)", 300.0 / cs.stiffness, table_dn[c], 5e-3);
  }
}

TEST_CASE("critical step: series stiffness, stiffest partner, rotational mode, dashpot reduction", "[physics]") {
  World w = make_world(1e-6);
  const auto soft = w.add_material(make_material("soft", 2650, 1e6, 1e6, 0.5));
  const auto hard = w.add_material(make_material("hard", 7800, 1e8, 1e8, 0.5));
  BallSpec s;
  s.material = soft;
  s.radius = 0.01;
  w.add_ball(s);
  // a soft ball alone: pair kn = 5e5, ks = 5e5; rotation sqrt(0.4 m / ks) limits
  const double m = test::sphere_mass(0.01, 2650);
  REQUIRE(w.critical_step().dt == Approx(std::sqrt(0.4 * m / 5e5)));
  REQUIRE(w.critical_step().rotational);
  // a hard wall: the soft ball's stiffest contact is now soft-hard in series
  w.add_plane(Vec3::Zero(), Vec3::UnitZ(), hard);
  const double k = 1e6 * 1e8 / (1e6 + 1e8);
  REQUIRE(w.critical_step().dt == Approx(std::sqrt(0.4 * m / k)));
  REQUIRE(w.critical_step().other == hard);
  // a dashpot of ratio zeta shortens the stable step by sqrt(1 + zeta^2) - zeta
  ContactSpec cs;
  cs.a = soft;
  cs.b = hard;
  cs.damping_normal = 0.5;
  cs.damping_shear = 0.5;
  w.set_contact(cs);
  REQUIRE(w.critical_step().dt == Approx(std::sqrt(0.4 * m / k) * (std::sqrt(1.25) - 0.5)));
}

TEST_CASE("a fixed dt above the critical step warns with the ratio; above the stability limit it is refused", "[physics]") {
  std::vector<std::string> lines;
  auto old = set_log_sink([&](LogLevel lv, const std::string& t) {
    if (lv == LogLevel::warn) lines.push_back(t);
  });
  // critical step sqrt(0.4 m / ks) = 9.42e-5 s: 1.5e-4 s is 1.6 x (warned), 1e-3 s is 10.6 x (refused)
  World w = make_world(1.5e-4);
  const auto m = w.add_material(make_material("a", 2650, 1e6, 1e6, 0.5));
  BallSpec s;
  s.material = m;
  s.radius = 0.01;
  w.add_ball(s);
  w.step();
  w.set_dt(1e-3);
  CHECK_THROWS_WITH(w.step(), Catch::Contains("fixed dt = 0.001 s is 10.6 x the critical step 9.424e-05 s (ball 1, a against a), above the "
                                              "stability limit of 2 x: the run would diverge"));
  CHECK(w.step_count() == 1);
  set_log_sink(old);
  REQUIRE(lines.size() == 1);
  REQUIRE_THAT(lines[0], Catch::Contains("is 1.59 x the critical step"));
}

TEST_CASE("runaway overlap stops the run naming the step, the balls and a fix", "[physics]") {
  World w = make_world(1e-3);
  const auto m = w.add_material(make_material("a", 2650, 1e3, 1e3, 0.5));
  BallSpec s;
  s.material = m;
  s.radius = 0.01;
  s.vel = Vec3(4, 0, 0);  // 0.4 radii per step: within max_move, a peak overlap of 2.6 radii
  w.add_ball(s);
  s.pos = Vec3(0.03, 0, 0);
  s.vel = Vec3(-4, 0, 0);
  w.add_ball(s);
  try {
    for (int i = 0; i < 100; ++i) w.step();
    FAIL("expected a runaway report");
  } catch (const Error& e) {
    const std::string msg = e.what();
    REQUIRE_THAT(msg, Catch::Contains("runaway overlap between balls 1 and 2"));
    REQUIRE_THAT(msg, Catch::Contains("step "));
    REQUIRE_THAT(msg, Catch::Contains("Likely fix"));
  }
}

TEST_CASE("a non-finite state stops the run naming the ball", "[physics]") {
  World w = make_world(1e-4, Vec3(0, 0, -9.81));
  const auto m = w.add_material(make_material("a", 2650, 1e6, 1e6, 0.5));
  BallSpec s;
  s.material = m;
  s.radius = 0.01;
  const Handle h = w.add_ball(s);
  w.step();
  w.balls().vel[w.row(h)] = Vec3(NAN, 0, 0);
  REQUIRE_THROWS_WITH(w.step(), Catch::Contains("ball 1 has a non-finite"));
}

TEST_CASE("energy balance closes in a damped, frictional bed", "[physics]") {
  WorldOptions o;
  o.gravity = Vec3(0, 0, -9.81);
  o.safety = 0.2;
  o.energy = true;
  World w(o);
  const auto m = w.add_material(make_material("a", 2650, 1e5, 5e4, 0.5, 0.05));
  ContactSpec cs;
  cs.a = cs.b = m;
  cs.damping_normal = 0.2;
  cs.damping_shear = 0.1;
  w.set_contact(cs);
  ContactSpec cw = cs;
  cw.b = 0;
  w.set_contact(cw);
  test::add_open_box(w, 0.1, 0.1);
  // a moving lid does work on the bed: the boundary term
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0, 1);
  BallSpec s;
  s.material = m;
  for (int k = 0; k < 300; ++k) {
    s.radius = 0.004 + 0.002 * u(rng);
    s.pos = Vec3(0.01 + 0.08 * u(rng), 0.01 + 0.08 * u(rng), 0.01 + 0.09 * u(rng));
    bool ok = true;
    for (std::size_t j = 0; j < w.balls().size(); ++j)
      if ((w.balls().pos[j] - s.pos).norm() < s.radius + w.balls().radius[j]) ok = false;
    if (ok) w.add_ball(s);
  }
  const std::size_t lid = w.add_plane(Vec3(0, 0, 0.115), Vec3(0, 0, -1), 0, Vec3(0, 0, -0.5));
  const Energy e0 = w.energy();
  const double total0 = e0.kinetic + e0.gravity + e0.strain;
  double peak_kin = 0;
  for (int i = 0; i < 20000; ++i) {
    w.step();
    if (i % 500 == 0) peak_kin = std::max(peak_kin, w.energy().kinetic);
    if (w.planes()[lid].point.z() < 0.045) w.planes()[lid].vel.setZero();
  }
  const Energy e = w.energy();
  const double total = e.kinetic + e.gravity + e.strain + e.friction + e.damping - e.boundary;
  CAPTURE(e.kinetic, e.gravity, e.strain, e.friction, e.damping, e.boundary, total0, total);
  REQUIRE(e.friction > 0);
  REQUIRE(e.damping > 0);
  REQUIRE(e.boundary != 0);
  // the budget closes to a small fraction of the energy that flowed through the system
  const double flowed = e.friction + e.damping + std::abs(e.boundary);
  test::check_abs(test::current_test(), "energy drift / energy that flowed", (total - total0) / flowed, 0.0, 0.01);
}

TEST_CASE("a dense packing at rest stays bounded for 1e5 undamped steps at the automatic step", "[physics]") {
  // VALIDATION §5: higher coordination lowers the stable step; the safety factor must cover it
  WorldOptions o;
  o.gravity = Vec3(0, 0, -9.81);
  o.safety = 0.8;
  o.seed = 5;
  World w(o);
  const auto m = w.add_material(make_material("a", 2650, 1e5, 1e5, 0.5, 0.3));
  ContactSpec cs;
  cs.a = m;
  cs.b = m;
  cs.damping_normal = 0.3;
  w.set_contact(cs);
  cs.b = 0;
  w.set_contact(cs);
  test::add_open_box(w, 0.06, 0.06);
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(0, 1);
  BallSpec s;
  s.material = m;
  for (int k = 0; k < 3000 && w.balls().size() < 400; ++k) {
    s.radius = 0.0025 + 0.001 * u(rng);
    s.pos = Vec3(s.radius + (0.06 - 2 * s.radius) * u(rng), s.radius + (0.06 - 2 * s.radius) * u(rng), 0.005 + 0.1 * u(rng));
    bool ok = true;
    for (std::size_t j = 0; j < w.balls().size(); ++j)
      if ((w.balls().pos[j] - s.pos).norm() < s.radius + w.balls().radius[j]) ok = false;
    if (ok) w.add_ball(s);
  }
  w.solve(1e-4, 200000);  // settle with damping
  // then no damping at all, and a small kick to every ball
  w.materials().mutable_material(m).local_damping = 0;
  cs.damping_normal = 0;
  cs.b = m;
  w.set_contact(cs);
  cs.b = 0;
  w.set_contact(cs);
  for (std::size_t i = 0; i < w.balls().size(); ++i) w.balls().vel[i] += Vec3(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5) * 1e-3;
  w.touch_balls(false);
  w.enable_energy();
  const Energy e0 = w.energy();
  const double total0 = e0.kinetic + e0.gravity + e0.strain;
  REQUIRE(w.contact_count() > w.balls().size());  // dense: more than one contact per ball
  double worst = 0, kmax = 0;
  for (int i = 0; i < 100000; ++i) {
    w.step();
    if (i % 1000 == 0) {
      const Energy e = w.energy();
      worst = std::max(worst, e.kinetic + e.gravity + e.strain + e.friction - total0);
      kmax = std::max(kmax, e.kinetic);
    }
  }
  CAPTURE(e0.kinetic, e0.strain, kmax, worst, w.dt());
  // an unstable step makes energy grow without bound; a stable one keeps the budget (the grains
  // may still creep and turn some gravity into motion, which the budget accounts for)
  test::check_below(test::current_test(), "worst energy error / strain energy", worst / e0.strain, 0.01);
}
