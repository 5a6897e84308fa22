// Hertz-Mindlin against the closed-form elastic impact and Chung & Ooi (2011) tests 1-3
// (VALIDATION.md §0 and §1).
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

struct Measured {
  double delta_max = 0, f_max = 0, t_c = 0, e = 0;
};

// one impact; wall = sphere onto a rigid plane, else two identical spheres head-on at +-v/2
Measured impact(const Material& mat, double r, double v, bool wall, double restitution, double steps_per_contact, bool clip = false) {
  const double m = test::sphere_mass(r, mat.density);
  const double m_eff = wall ? m : m / 2, r_eff = wall ? r : r / 2;
  const double e_star = wall ? mat.young / (1 - mat.poisson * mat.poisson) : mat.young / (2 * (1 - mat.poisson * mat.poisson));
  const Elastic th = hertz_theory(m_eff, r_eff, e_star, v);
  World w = test::make_world(th.t_c / steps_per_contact);
  const auto id = w.add_material(mat);
  ContactSpec cs;
  cs.a = id;
  cs.b = wall ? 0 : id;
  cs.model = "hertz_mindlin";
  cs.restitution = restitution;
  cs.end_at_zero_force = clip;
  w.set_contact(cs);
  BallSpec s;
  s.material = id;
  s.radius = r;
  Handle a, b;
  if (wall) {
    w.add_plane(Vec3::Zero(), Vec3::UnitZ(), 0);
    s.pos = Vec3(0, 0, r + 1e-9);
    s.vel = Vec3(0, 0, -v);
    a = w.add_ball(s);
  } else {
    s.pos = Vec3(0, 0, r + 1e-9);
    s.vel = Vec3(0, 0, -v / 2);
    a = w.add_ball(s);
    s.pos = Vec3(0, 0, -r - 1e-9);
    s.vel = Vec3(0, 0, v / 2);
    b = w.add_ball(s);
  }
  Measured out;
  double t0 = -1;
  for (int i = 0; i < 10000000; ++i) {
    w.step();
    const Balls& bs = w.balls();
    const std::size_t ia = w.row(a);
    const double gap = wall ? bs.pos[ia].z() - r : (bs.pos[ia].z() - bs.pos[w.row(b)].z()) - 2 * r;
    if (gap < 0) {
      if (t0 < 0) t0 = w.time() - w.dt() * (gap / (gap - v * w.dt()));  // interpolated touch time
      out.delta_max = std::max(out.delta_max, -gap);
      out.f_max = std::max(out.f_max, std::abs(bs.force[ia].z()));
    } else if (t0 >= 0) {
      out.t_c = w.time() - t0;
      const double va = bs.vel[ia].z(), vb = wall ? 0.0 : bs.vel[w.row(b)].z();
      out.e = (va - vb) / v;
      break;
    }
  }
  return out;
}

}  // namespace

TEST_CASE("Chung & Ooi T1: elastic impact of two glass spheres", "[physics]") {
  const Material glass = elastic("glass", 4.8e10, 0.2, 2800);
  // the closed form reproduces the published numbers (m* = 5.8643e-3 kg, R* = 5e-3 m, E* = 2.5e10 Pa)
  const Elastic th = hertz_theory(test::sphere_mass(0.01, 2800) / 2, 0.005, 2.5e10, 20.0);
  REQUIRE(th.delta_max == Approx(274.1e-6).epsilon(1e-3));
  REQUIRE(th.f_max == Approx(10.697e3).epsilon(1e-3));
  REQUIRE(th.t_c == Approx(40.34e-6).epsilon(1e-3));
  const Measured m = impact(glass, 0.01, 20.0, false, 1.0, 400);
  const std::string name = "T1 glass";
  test::check_rel(name, "delta_max (m)", m.delta_max, th.delta_max, 5e-3);
  test::check_rel(name, "F_max (N)", m.f_max, th.f_max, 5e-3);
  test::check_rel(name, "t_c (s)", m.t_c, th.t_c, 5e-3);
  test::check_abs(name, "e", m.e, 1.0, 1e-3);
}

TEST_CASE("Chung & Ooi T2: elastic impact of a sphere on a rigid plane", "[physics]") {
  struct Case {
    Material mat;
    double dmax, fmax, tc;
  };
  const Case cases[] = {{elastic("al_alloy", 7.0e10, 0.30, 2699), 49.72e-6, 11.37e3, 731.7e-6},
                        {elastic("mg_alloy", 4.0e10, 0.35, 1800), 52.12e-6, 7.233e3, 767.1e-6}};
  for (const Case& c : cases) {
    CAPTURE(c.mat.name);
    const Measured m = impact(c.mat, 0.1, 0.2, true, 1.0, 400);
    const std::string name = "T2 " + c.mat.name;
    test::check_rel(name, "delta_max (m)", m.delta_max, c.dmax, 5e-3);
    test::check_rel(name, "F_max (N)", m.f_max, c.fmax, 5e-3);
    test::check_rel(name, "t_c (s)", m.t_c, c.tc, 5e-3);
  }
}

TEST_CASE("Chung & Ooi T3: the restitution is reproduced at any set value", "[physics]") {
  const Material mats[] = {elastic("al_oxide", 3.8e11, 0.23, 4000), elastic("cast_iron", 1.0e11, 0.25, 7000)};
  for (const Material& mat : mats) {
    for (double e : {0.2, 0.4, 0.6, 0.8, 1.0}) {
      CAPTURE(mat.name, e);
      const Measured m = impact(mat, 0.0025, 3.9, true, e, 400);
      REQUIRE(m.e == Approx(e).margin(5e-3));
    }
  }
}

namespace {
// e_out of a contact whose normal force is clipped at zero (termination "force"), with the
// dashpot set for e_in by beta = ln e / sqrt(ln^2 e + pi^2): Schwager & Poeschel (2007) for the
// linear model (VALIDATION §0 quotes 0.2527, 0.3971, 0.5503, 0.7182, 0.9020 at 0.1 ... 0.9); the
// same numbers hold for Hertz with the nonlinear dashpot (the clipped impact is self-similar).
// From an RK4 solution of the clipped impact (tests/data, table clipped_e).
const double kSweep[] = {0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 0.98};
}  // namespace

TEST_CASE("Chung & Ooi T3 restitution sweep under both termination rules", "[physics]") {
  const Material mats[] = {elastic("al_oxide", 3.8e11, 0.23, 4000), elastic("cast_iron", 1.0e11, 0.25, 7000)};
  for (const Material& mat : mats) {
    for (std::size_t i = 0; i < std::size(kSweep); ++i) {
      const double e = kSweep[i];
      const std::string name = "T3 " + mat.name + " e=" + test::num(e);
      // "overlap": the mapping is exact (Antypov & Elliott 2011); "force": e comes out higher
      test::check_abs(name + " overlap", "e_out", impact(mat, 0.0025, 3.9, true, e, 400).e, e, 5e-3);
      test::check_abs(name + " force", "e_out", impact(mat, 0.0025, 3.9, true, e, 400, true).e, test::reference("clipped_e", e), 5e-3);
    }
  }
}

TEST_CASE("hertz_mindlin restitution does not depend on the impact speed", "[physics]") {
  const Material mat = elastic("al_oxide", 3.8e11, 0.23, 4000);
  for (double v : {0.1, 1.0, 10.0}) {
    CAPTURE(v);
    test::check_abs("hertz_mindlin e=0.5 v=" + test::num(v), "e_out", impact(mat, 0.0025, v, true, 0.5, 400).e, 0.5, 5e-3);
  }
}

TEST_CASE("hertz_mindlin: missing properties are named; the step is the Rayleigh time", "[physics]") {
  World w = test::make_world(1e-7);
  Material glass = elastic("glass", 4.8e10, 0.2, 2800);
  glass.young = NAN;
  const auto id = w.add_material(glass);
  ContactSpec cs;
  cs.a = cs.b = id;
  cs.model = "hertz_mindlin";
  w.set_contact(cs);
  BallSpec s;
  s.material = id;
  s.radius = 0.01;
  w.add_ball(s);
  s.pos = Vec3(0.1, 0, 0);
  w.add_ball(s);
  REQUIRE_THROWS_WITH(w.critical_step(), Catch::Contains("needs young of material 'glass'"));
  w.materials().mutable_material(id).young = 4.8e10;
  // Rayleigh time pi R sqrt(rho/G)/(0.1631 nu + 0.8766); VALIDATION §0 gives 1.293e-5 s for T1 glass
  test::check_rel("Rayleigh time T1 glass", "dt (s)", w.critical_step().dt, 1.293e-5, 2e-3);
}

TEST_CASE("a material with a Hertz pair and a linear pair: the step is the shorter of the Rayleigh time and the spring step", "[physics]") {
  // rock against rock is linear and stiff (kn = 1e7 N/m each, 5e6 in series); rock against a
  // steel wall is Hertz-Mindlin, whose Rayleigh time for soft rock (E = 1e8 Pa) is ten times
  // longer. The Rayleigh rule covers the Hertz pairs only: the linear pairs keep their step.
  World w = test::make_world(1e-7);
  Material rock = elastic("rock", 1e8, 0.3, 1523);
  rock.kn = rock.ks = 1e7;
  Material steel = elastic("steel", 2e11, 0.3, 7800);
  const auto r = w.add_material(rock), s = w.add_material(steel);
  BallSpec b;
  b.material = r;
  b.radius = 0.01;
  w.add_ball(b);
  b.pos = Vec3(0.03, 0, 0);
  w.add_ball(b);
  const double m = test::sphere_mass(0.01, 1523);
  const double spring = std::sqrt(0.4 * m / 5e6);  // the rotational mode of the linear pair limits
  REQUIRE(w.critical_step().dt == Approx(spring));
  ContactSpec cs;
  cs.a = r;
  cs.b = s;
  cs.model = "hertz_mindlin";
  w.set_contact(cs);
  w.add_plane(Vec3(0, 0, -0.01), Vec3::UnitZ(), s);
  // the Rayleigh time pi R sqrt(rho/G)/(0.1631 nu + 0.8766), G = E / (2 (1 + nu))
  const double rayleigh = kPi * 0.01 * std::sqrt(1523 / (1e8 / 2.6)) / (0.1631 * 0.3 + 0.8766);
  REQUIRE(rayleigh > 5 * spring);
  const CriticalStep c = w.critical_step();
  REQUIRE(c.dt == Approx(spring));
  REQUIRE(c.rotational);
}
