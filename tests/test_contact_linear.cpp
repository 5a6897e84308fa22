// The linear contact model, its dashpot, local damping and rolling resistance against closed-form answers
// (VALIDATION.md §0, §2; thesis eqs. 2.3.1-2.3.4, 2.4.1).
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
