// Walton-Braun against its closed-form restitution in modes 1 and 2 and the load paths of
// thesis fig. 2.6 and eq. 2.3.13.
#include <catch2/catch.hpp>

#include <cmath>
#include <iterator>
#include <optional>
#include <string>

#include "checks.hpp"
#include "engine/contact/walton_braun.hpp"
#include "engine/core/error.hpp"
#include "hertz_helpers.hpp"
#include "reference.hpp"

using namespace scree;
using test::Elastic;
using test::elastic;
using test::hertz_theory;

namespace {
// one head-on Walton-Braun impact of two equal balls at approach speed v; returns e
double wb_impact(double v, std::optional<double> e, std::optional<double> growth) {
  const double r = 0.01, rho = 2500, k1 = 1e5;
  World w = test::make_world(1e-7);
  Material m;
  m.name = "rock";
  m.density = rho;
  m.kn = 2 * k1;  // two in series: contact k1
  m.ks = 2 * k1;
  m.friction = 0.5;
  const auto id = w.add_material(m);
  ContactSpec cs;
  cs.a = cs.b = id;
  cs.model = "walton_braun";
  cs.restitution = e;
  cs.unload_growth = growth;
  w.set_contact(cs);
  BallSpec s;
  s.material = id;
  s.radius = r;
  s.pos = Vec3(0, 0, r + 1e-9);
  s.vel = Vec3(0, 0, -v / 2);
  const Handle a = w.add_ball(s);
  s.pos = Vec3(0, 0, -r - 1e-9);
  s.vel = Vec3(0, 0, v / 2);
  const Handle b = w.add_ball(s);
  bool touched = false;
  for (int i = 0; i < 10000000; ++i) {
    w.step();
    const double gap = w.balls().pos[w.row(a)].z() - w.balls().pos[w.row(b)].z() - 2 * r;
    if (gap < 0)
      touched = true;
    else if (touched)
      break;
  }
  return (w.balls().vel[w.row(a)].z() - w.balls().vel[w.row(b)].z()) / v;
}
}  // namespace

TEST_CASE("walton_braun mode 1: e = sqrt(k1/k2) at every impact speed", "[physics]") {
  for (double v : {0.05, 0.5, 2.0}) {
    CAPTURE(v);
    test::check_abs("WB mode 1 v=" + test::num(v), "e = sqrt(k1/k2)", wb_impact(v, 0.6, std::nullopt), 0.6, 2e-3);
  }
}

TEST_CASE("walton_braun mode 2: e = sqrt(w0/(S v0 + w0)), w0 = sqrt(2 k1/m) (thesis eqs. 2.3.10-2.3.12)", "[physics]") {
  const double k1 = 1e5, m = test::sphere_mass(0.01, 2500), S = 500.0;
  const double w0 = std::sqrt(2 * k1 / m);
  for (double v : {0.1, 1.0}) {
    CAPTURE(v);
    test::check_abs("WB mode 2 v=" + test::num(v), "e = sqrt(w0/(S v0 + w0))", wb_impact(v, std::nullopt, S), std::sqrt(w0 / (S * v + w0)), 2e-3);
  }
}

TEST_CASE("walton_braun follows the load-unload-reload path of thesis fig. 2.6", "[physics]") {
  PairParams p;
  p.model = 2;
  p.kn = 1e5;  // k1
  p.ks = 1e5;
  p.mu = 0.5;
  p.wb_ratio = 4.0;  // k2 = 4 k1 (e = 0.5)
  const double k1 = p.kn, k2 = 4 * k1;
  p.wb_gamma = 0;  // the normal path only
  ContactHistory h;
  ContactAux aux;
  auto force_at = [&](double d) {
    ContactFrame f;
    f.n = Vec3::UnitZ();
    f.overlap = d;
    f.vn = 0;
    f.vt = Vec3::Zero();
    f.r_eff = 0.005;
    f.m_eff = 1e-3;
    f.dt = 1e-6;
    return walton_braun_force(f, p, h, aux).force.z();
  };
  // a -> b: loading along k1
  for (double d = 0; d <= 1e-3 + 1e-12; d += 1e-4) REQUIRE(force_at(d) == Approx(k1 * d).margin(1e-9));
  // b -> c: unloading along k2 towards the residual overlap d0 = dmax (1 - k1/k2) = 0.75e-3
  const double d0 = 1e-3 * (1 - k1 / k2);
  REQUIRE(force_at(0.9e-3) == Approx(k2 * (0.9e-3 - d0)));
  REQUIRE(force_at(0.8e-3) == Approx(k2 * (0.8e-3 - d0)));
  REQUIRE(force_at(0.7e-3) == 0.0);  // below d0: no tension
  // c -> b: reloading retraces the unloading line up to the loading line
  REQUIRE(force_at(0.8e-3) == Approx(k2 * (0.8e-3 - d0)));
  REQUIRE(force_at(1e-3) == Approx(k1 * 1e-3));
  // b -> d: loading again along k1, then d -> e: unloading from the new maximum
  REQUIRE(force_at(1.2e-3) == Approx(k1 * 1.2e-3));
  const double d0_new = 1.2e-3 * (1 - k1 / k2);
  REQUIRE(force_at(1.0e-3) == Approx(k2 * (1.0e-3 - d0_new)));
}

namespace {
// Walton-Braun tangential law at a constant normal load, from F = F' along a straight path
// (thesis eq. 2.3.13): dF/ds = ks0 (1 - (F - F')/room)^gamma with room = mu Fn - F' integrates to
//   F(s) = F' + room [1 - (1 - (1 - gamma) ks0 s / room)^(1/(1 - gamma))],
// which reaches F' + room (= mu Fn) at s* = room / ((1 - gamma) ks0); gamma = 1/3 is Mindlin's
// monotonic loading curve. After a reversal at F', room = mu Fn + F' and F falls to -mu Fn.
// In units of room and s* the curve is one table per gamma (tests/data, wb_curve_g<gamma>).
double wb_curve(double gamma, int k) { return test::reference(gamma == 0.5 ? "wb_curve_g0.5" : "wb_curve_g0.333", k / 20.0); }
}  // namespace

TEST_CASE("walton_braun tangential law: loading and reversal follow thesis eq. 2.3.13 to mu Fn", "[physics]") {
  for (double gamma : {1.0 / 3.0, 0.5}) {
    PairParams p;
    p.model = 2;
    p.kn = 1e5;
    p.ks = 8e4;  // ks0
    p.mu = 0.4;
    p.wb_gamma = gamma;
    const double overlap = 1e-3, fn = p.kn * overlap, cap = p.mu * fn;  // 40 N
    const double s_star = cap / ((1 - gamma) * p.ks);
    const int n = 2000;  // steps to s*
    const double ds = s_star / n;
    // explicit steps on a concave curve whose slope falls monotonically from ks0 to 0: the
    // error never exceeds ks0 ds / 2 (the sum of the local errors, h/2 times the slope's fall)
    const double tol = 0.5 * p.ks * ds + 1e-12 * cap;
    ContactHistory h;
    ContactAux aux;
    ContactFrame f;
    f.n = Vec3::UnitZ();
    f.overlap = overlap;
    f.vn = 0;
    f.r_eff = 0.005;
    f.m_eff = 1e-3;
    f.dt = 1e-6;
    double work = 0;  // friction_work summed
    auto step = [&](double dir) {
      f.vt = Vec3(dir * ds / f.dt, 0, 0);
      const ContactResult r = walton_braun_force(f, p, h, aux);
      REQUIRE(r.normal == Approx(fn));
      work += r.friction_work;
      return -r.force.x();  // the force opposes the displacement of i
    };
    const std::string name = "WB tangential gamma=" + test::num(gamma);
    double t = 0;
    double worst = 0;
    for (int i = 1; i <= n; ++i) {
      t = step(1);
      if (i % (n / 20) == 0) worst = std::max(worst, std::abs(t - cap * wb_curve(gamma, i / (n / 20))));
    }
    test::check_abs(name + " loading", "max |F - F(s)| (N)", worst, 0.0, tol);
    test::check_abs(name + " loading", "F at s* / (mu Fn)", t / cap, 1.0, 1e-12);
    // the stiffness has fallen to zero: more displacement slides at mu Fn
    for (int i = 0; i < 10; ++i) t = step(1);
    test::check_abs(name + " sliding", "F / (mu Fn)", t / cap, 1.0, 1e-12);
    // reverse from F' = mu Fn: the unloading branch, through zero, down to -mu Fn
    const double turn = t;
    const double room = cap + turn;
    const int m = 2 * n;  // room = 2 mu Fn: twice the way
    worst = 0;
    for (int i = 1; i <= m; ++i) {
      t = step(-1);
      if (i % (m / 20) == 0) worst = std::max(worst, std::abs(t - (turn - room * wb_curve(gamma, i / (m / 20)))));
    }
    test::check_abs(name + " reversal", "max |F - F(s)| (N)", worst, 0.0, tol);
    test::check_abs(name + " reversal", "F at the end / (mu Fn)", t / cap, -1.0, 1e-12);
    // a partial reversal from F' = 0.5 mu Fn (on the way back up) starts at ks0 again
    for (int i = 0; i < m && t < -0.5 * cap; ++i) t = step(1);  // up from -mu Fn
    const double turn2 = t;
    const double f1 = step(-1);
    test::check_rel(name + " second reversal", "initial stiffness / ks0", (turn2 - f1) / ds / p.ks, 1.0, 1e-9);
    // a closed path dissipates: slip plus micro-slip is positive
    REQUIRE(work > 0);
  }
}

TEST_CASE("walton_braun tangential law: gamma = 0 is the linear Coulomb spring", "[physics]") {
  PairParams p;
  p.model = 2;
  p.kn = 1e5;
  p.ks = 8e4;
  p.mu = 0.4;
  p.wb_gamma = 0;
  ContactHistory h;
  ContactAux aux;
  ContactFrame f;
  f.n = Vec3::UnitZ();
  f.overlap = 1e-3;
  f.vn = 0;
  f.r_eff = 0.005;
  f.m_eff = 1e-3;
  f.dt = 1e-6;
  f.vt = Vec3(1e-7 / f.dt, 0, 0);
  for (int i = 1; i <= 100; ++i) {
    const double t = -walton_braun_force(f, p, h, aux).force.x();
    REQUIRE(t == Approx(std::min(p.ks * i * 1e-7, 40.0)).margin(1e-9));
  }
}
