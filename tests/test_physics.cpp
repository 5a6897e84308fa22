// The linear contact model, damping and integration against closed-form answers
// (VALIDATION.md §0, §2, §5; thesis eqs. 2.2.1, 2.3.1-2.3.4, 2.4.1, table 4.1).
#include <catch2/catch.hpp>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "engine/core/error.hpp"
#include "engine/core/log.hpp"
#include "checks.hpp"
#include "helpers.hpp"
#include "reference.hpp"

using namespace scree;
using test::make_material;
using test::make_world;

namespace {

// restitution of the linear spring-dashpot when the contact ends at zero overlap (§0)
double e_of_zeta(double z) { return std::exp(-kPi * z / std::sqrt(1 - z * z)); }

struct Impact {
  double e;
  double contact_time;
};

// two equal balls approaching head-on at +-v, or one ball against a rigid plane
Impact head_on(bool wall, double zeta, double alpha, double dt_fraction, bool clip = false) {
  const double r = 0.01, rho = 2500, k = 1e5, v = 0.5;
  const double m = test::sphere_mass(r, rho);
  const double m_eff = wall ? m : m / 2;
  // the contact stiffness is k in both cases: the plane is rigid, two balls of 2k in series give k
  const double kmat = wall ? k : 2 * k;
  const double tc = kPi / std::sqrt(k / m_eff);
  World w = make_world(tc * dt_fraction);
  const auto mat = w.add_material(make_material("a", rho, kmat, kmat, 0.0, alpha));
  ContactSpec cs;
  cs.a = mat;
  cs.b = wall ? 0 : mat;
  cs.damping_normal = zeta;
  cs.end_at_zero_force = clip;
  w.set_contact(cs);
  BallSpec s;
  s.radius = r;
  s.material = mat;
  Handle a, b;
  if (wall) {
    w.add_plane(Vec3(0, 0, 0), Vec3(0, 0, 1), 0);
    s.pos = Vec3(0, 0, r + 1e-6);
    s.vel = Vec3(0, 0, -v);
    a = w.add_ball(s);
  } else {
    s.pos = Vec3(0, 0, r + 1e-6);
    s.vel = Vec3(0, 0, -v);
    a = w.add_ball(s);
    s.pos = Vec3(0, 0, -r - 1e-6);
    s.vel = Vec3(0, 0, v);
    b = w.add_ball(s);
  }
  double t_start = -1, t_end = -1;
  for (int i = 0; i < 1000000; ++i) {
    w.step();
    // with the force clipped, the contact ends when the force reaches zero (the overlap is still open)
    const bool touching = w.contact_count() > 0 && (!clip || w.balls().force[w.row(a)].norm() > 0);
    if (touching && t_start < 0) t_start = w.time() - w.dt();
    if (!touching && t_start >= 0) {
      t_end = w.time() - w.dt();
      break;
    }
  }
  REQUIRE(t_end > 0);
  const double va = w.balls().vel[w.row(a)].z();
  const double vb = wall ? 0.0 : w.balls().vel[w.row(b)].z();
  return {(va - vb) / (2 * v * (wall ? 0.5 : 1.0)), t_end - t_start};
}

}  // namespace

TEST_CASE("linear contact: action equals reaction, angular momentum kept", "[physics]") {
  World w = make_world(1e-6);
  const auto m = w.add_material(make_material("a", 2650, 1e6, 5e5, 0.4));
  ContactSpec cs;
  cs.a = cs.b = m;
  cs.damping_normal = 0.3;
  cs.damping_shear = 0.2;
  w.set_contact(cs);
  BallSpec s;
  s.material = m;
  s.radius = 0.01;
  s.pos = Vec3(0, 0, 0);
  s.vel = Vec3(0.3, -0.2, 0.1);
  s.spin = Vec3(5, -3, 2);
  w.add_ball(s);
  s.radius = 0.015;
  s.pos = Vec3(0.0242, 0.0011, -0.0007);
  s.vel = Vec3(-0.4, 0.1, 0.2);
  s.spin = Vec3(-2, 7, 1);
  w.add_ball(s);
  for (int i = 0; i < 20; ++i) {
    w.step();
    const Balls& b = w.balls();
    REQUIRE(w.contact_count() == 1);
    const Vec3 fsum = b.force[0] + b.force[1];
    const double scale = b.force[0].norm();
    REQUIRE(scale > 0);
    REQUIRE(fsum.norm() <= 1e-12 * scale);
    // total moment about the origin is zero: internal forces create no angular momentum
    const Vec3 msum = b.torque[0] + b.torque[1] + b.pos[0].cross(b.force[0]) + b.pos[1].cross(b.force[1]);
    REQUIRE(msum.norm() <= 1e-12 * scale * 0.025);
  }
}

TEST_CASE("linear dashpot restitution: e = exp(-pi zeta / sqrt(1 - zeta^2)) when the contact ends at zero overlap", "[physics]") {
  // discretisation error of velocity Verlet is O(omega dt) = pi/2000 here
  for (bool wall : {false, true}) {
    for (double zeta : {0.0, 0.05, 0.2154537, 0.5, 0.8}) {
      const Impact im = head_on(wall, zeta, 0.0, 1.0 / 2000);
      CAPTURE(wall, zeta);
      const std::string label = test::current_test() + (wall ? " wall" : " pair") + " zeta=" + test::num(zeta);
      test::check_abs(label, "e", im.e, e_of_zeta(zeta), 2e-3);
      // contact time pi / sqrt(k/m* - (c/2m*)^2) = pi / (omega0 sqrt(1 - zeta^2))
      const double r = 0.01, rho = 2500, k = 1e5;
      const double m_eff = wall ? test::sphere_mass(r, rho) : test::sphere_mass(r, rho) / 2;
      const double tc = kPi / (std::sqrt(k / m_eff) * std::sqrt(1 - zeta * zeta));
      test::check_rel(label, "t_c (s)", im.contact_time, tc, 2e-3);
    }
  }
}

TEST_CASE("linear dashpot with the force clipped at zero: Schwager & Poeschel's e and t_c", "[physics]") {
  // VALIDATION §0: the dashpot set for e_in by zeta = -ln e / sqrt(pi^2 + ln^2 e), the contact
  // ending when the force reaches zero: e = 0.2527 ... 0.9020, t_c = 2.327 ... 3.076 sqrt(m*/k)
  // (the values from tests/data, an RK4 solution; they reproduce the published 4 digits)
  const double e_in[] = {0.1, 0.3, 0.5, 0.7, 0.9};
  const double published[] = {0.2527, 0.3971, 0.5503, 0.7182, 0.9020};
  for (bool wall : {false, true}) {
    for (std::size_t i = 0; i < 5; ++i) {
      const double le = std::log(e_in[i]), zeta = -le / std::sqrt(kPi * kPi + le * le);
      const Impact im = head_on(wall, zeta, 0.0, 1.0 / 2000, true);
      const std::string name = std::string("linear force-end ") + (wall ? "wall" : "pair") + " e=" + test::num(e_in[i]);
      // 2e-3: the O(omega dt) = pi/2000 discretisation, as above, plus the table's 4 digits
      const double e_ref = test::reference("clipped_e_linear", e_in[i]);
      REQUIRE(e_ref == Approx(published[i]).margin(5e-5));
      test::check_abs(name, "e_out", im.e, e_ref, 2e-3);
      const double m_eff = test::sphere_mass(0.01, 2500) / (wall ? 1.0 : 2.0);
      test::check_rel(name, "t_c (s)", im.contact_time, test::reference("clipped_tc_linear", e_in[i]) * std::sqrt(m_eff / 1e5), 2e-3);
    }
  }
}

TEST_CASE("local damping restitution: e = sqrt((1 - alpha)/(1 + alpha))", "[physics]") {
  for (double alpha : {0.1, 0.3, 0.7}) {
    const Impact im = head_on(true, 0.0, alpha, 1.0 / 2000);
    CAPTURE(alpha);
    const std::string label = test::current_test() + " alpha=" + test::num(alpha);
    test::check_abs(label, "e", im.e, std::sqrt((1 - alpha) / (1 + alpha)), 2e-3);
    const double m = test::sphere_mass(0.01, 2500), k = 1e5;
    const double tc = 0.5 * kPi * (std::sqrt(m / (k * (1 + alpha))) + std::sqrt(m / (k * (1 - alpha))));
    test::check_rel(label, "t_c (s)", im.contact_time, tc, 2e-3);
  }
}

TEST_CASE("free fall is exact with velocity Verlet", "[physics]") {
  World w = make_world(1e-3, Vec3(0, 0, -9.81));
  const auto m = w.add_material(make_material("a", 2650, 1e6, 1e6, 0.5));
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

TEST_CASE("slide to roll: v_f = 5/7 v0 after t_s = 2 v0/(7 mu g), slip 12 v0^2/(49 mu g)", "[physics]") {
  const double r = 0.01, rho = 2650, kn = 1e6, mu = 0.3, v0 = 1.0, g = 9.81;
  World w = make_world(2e-6, Vec3(0, 0, -g));
  const auto m = w.add_material(make_material("a", rho, kn, kn, mu));
  ContactSpec cs;
  cs.a = m;
  cs.b = 0;
  cs.damping_normal = 0.7;  // kills the bounce of the initial overlap
  cs.damping_shear = 0.5;   // only acts while sticking
  w.set_contact(cs);
  w.add_plane(Vec3::Zero(), Vec3::UnitZ(), 0);
  const double mass = test::sphere_mass(r, rho);
  BallSpec s;
  s.material = m;
  s.radius = r;
  s.pos = Vec3(0, 0, r - mass * g / kn);  // at rest on the plane
  s.vel = Vec3(v0, 0, 0);
  const Handle h = w.add_ball(s);
  double t_slip = -1, x_slip = 0;
  while (w.time() < 0.3) {
    w.step();
    const Balls& b = w.balls();
    const std::size_t i = w.row(h);
    const double slip = b.vel[i].x() - r * b.spin[i].y();
    if (t_slip < 0 && slip < 1e-3 * v0) {
      t_slip = w.time();
      x_slip = b.pos[i].x();
    }
  }
  const double ts = 2 * v0 / (7 * mu * g);
  test::check_rel(test::current_test(), "t_s (s)", t_slip, ts, 5e-3);
  test::check_rel(test::current_test(), "slip distance (m)", x_slip, 12 * v0 * v0 / (49 * mu * g), 5e-3);
  const std::size_t i = w.row(h);
  test::check_rel(test::current_test(), "v_f (m/s)", w.balls().vel[i].x(), 5.0 / 7.0 * v0, 5e-3);
  test::check_rel(test::current_test(), "w_f R (m/s)", w.balls().spin[i].y() * r, 5.0 / 7.0 * v0, 5e-3);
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

TEST_CASE("ball-drop energy error falls with steps per contact (VALIDATION §5 gates)", "[physics]") {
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

TEST_CASE("a fixed dt above the critical step warns with the ratio", "[physics]") {
  std::vector<std::string> lines;
  auto old = set_log_sink([&](LogLevel lv, const std::string& t) {
    if (lv == LogLevel::warn) lines.push_back(t);
  });
  World w = make_world(1e-3);
  const auto m = w.add_material(make_material("a", 2650, 1e6, 1e6, 0.5));
  BallSpec s;
  s.material = m;
  s.radius = 0.01;
  w.add_ball(s);
  w.step();
  set_log_sink(old);
  REQUIRE(lines.size() == 1);
  REQUIRE_THAT(lines[0], Catch::Contains("x the critical step"));
}

TEST_CASE("runaway overlap stops the run naming the step, the balls and a fix", "[physics]") {
  World w = make_world(1e-3);
  const auto m = w.add_material(make_material("a", 2650, 1e3, 1e3, 0.5));
  BallSpec s;
  s.material = m;
  s.radius = 0.01;
  s.vel = Vec3(5, 0, 0);
  w.add_ball(s);
  s.pos = Vec3(0.03, 0, 0);
  s.vel = Vec3(-5, 0, 0);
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

namespace {
// a ball resting on a rigid plane with rolling resistance mu_r (VALIDATION §2)
struct RollWorld {
  World w;
  Handle h;
};
RollWorld rolling_ball(double mu, double mu_r, const Vec3& vel, const Vec3& spin) {
  const double r = 0.01, rho = 2650, kn = 1e6, g = 9.81;
  RollWorld rw{make_world(2e-6, Vec3(0, 0, -g)), {}};
  const auto m = rw.w.add_material(make_material("a", rho, kn, kn, mu));
  ContactSpec cs;
  cs.a = m;
  cs.b = 0;
  cs.damping_normal = 0.7;
  cs.damping_shear = 0.5;
  cs.rolling = mu_r;
  rw.w.set_contact(cs);
  rw.w.add_plane(Vec3::Zero(), Vec3::UnitZ(), 0);
  BallSpec s;
  s.material = m;
  s.radius = r;
  s.pos = Vec3(0, 0, r - test::sphere_mass(r, rho) * g / kn);
  s.vel = vel;
  s.spin = spin;
  rw.h = rw.w.add_ball(s);
  return rw;
}
}  // namespace

TEST_CASE("rolling resistance: a rolling ball decelerates at (5/7) mu_r g and stops after 7 v0^2/(10 mu_r g)", "[physics]") {
  const double r = 0.01, mu_r = 0.05, g = 9.81, v0 = 0.5;
  RollWorld rw = rolling_ball(0.5, mu_r, Vec3(v0, 0, 0), Vec3(0, v0 / r, 0));
  World& w = rw.w;
  while (w.time() < 0.5) w.step();
  const double a = (5.0 / 7.0) * mu_r * g;
  test::check_rel(test::current_test(), "v (m/s)", w.balls().vel[w.row(rw.h)].x(), v0 - a * w.time(), 5e-3);
  const double t_stop = v0 / a;
  while (w.time() < t_stop * 1.1) w.step();
  const std::size_t i = w.row(rw.h);
  test::check_rel(test::current_test(), "stop distance (m)", w.balls().pos[i].x(), 7 * v0 * v0 / (10 * mu_r * g), 1e-2);
  REQUIRE(std::abs(w.balls().vel[i].x()) < 0.01 * v0);  // stopped (within the constant torque's chatter)
}

TEST_CASE("rolling resistance: a ball spinning in place on a frictionless plane slows at (5/2) mu_r g / R", "[physics]") {
  const double r = 0.01, mu_r = 0.02, g = 9.81, w0 = 10.0;
  RollWorld rw = rolling_ball(0.0, mu_r, Vec3::Zero(), Vec3(w0, 0, 0));
  World& w = rw.w;
  while (w.time() < 0.2) w.step();
  test::check_rel(test::current_test(), "spin (rad/s)", w.balls().spin[w.row(rw.h)].x(), w0 - 2.5 * mu_r * g / r * w.time(), 2e-3);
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
