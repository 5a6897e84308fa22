// Chung & Ooi (2011) tests 4-8 with hertz_mindlin (VALIDATION.md §1): the oblique and spinning
// impacts. Where the contact slides throughout, rigid-body impulse theory is exact (the
// friction impulse is mu times the normal one), so the sliding branches are checked against
// it; test 7 is the zero-slip identity; test 8 (case B) must reproduce test 6.
#include <catch2/catch.hpp>

#include <cmath>
#include <sstream>
#include <string>

#include "checks.hpp"
#include "hertz_helpers.hpp"
#include "reference.hpp"

using namespace scree;
using test::check_abs;
using test::check_below;
using test::check_rel;
using test::elastic;
using test::hertz_theory;

namespace {

constexpr double kDeg = kPi / 180.0;
constexpr double kSteps = 400;  // steps per elastic contact time (VALIDATION §0: dt <= t_c/100)

// the materials of VALIDATION §1 (the Al alloy of T4-T8: nu 0.33, rho 2700, not T2's)
const Material kAlOxide = elastic("al_oxide", 3.8e11, 0.23, 4000);
const Material kAlAlloy = elastic("al_alloy", 7.0e10, 0.33, 2700);
const Material kSteel = elastic("steel", 2.08e11, 0.30, 7850);
const Material kPolyethylene = elastic("polyethylene", 1.0e9, 0.40, 1400);
const Material kCopper = elastic("copper", 1.2e11, 0.35, 8900);
const Material kNylon = elastic("nylon", 2.5e9, 0.40, 1000);

struct Body {
  Vec3 v = Vec3::Zero(), w = Vec3::Zero();
  Vec3 x = Vec3::Zero();  ///< position (after the contact; the start is set by shot())
};

struct Shot {
  Body a, b;             ///< after the contact: ball a, and ball b (or nothing, for the wall)
  double delta_max = 0;  ///< largest overlap, m
  double f_max = 0;      ///< largest normal force on a, N
  double t_c = 0;        ///< contact time, s
};

// Ball a (radius ra, material ma) above its partner along z: either the rigid plane z = 0
// (wall) or ball b (radius rb, material mb) centred at the origin. Hertz-Mindlin with
// restitution e and friction mu, dt = t_c/kSteps of the elastic normal impact.
Shot shot(const Material& ma, double ra, Body a0, bool wall, const Material& mb, double rb, Body b0, double e, double mu) {
  const double m1 = test::sphere_mass(ra, ma.density);
  const double m2 = wall ? 0.0 : test::sphere_mass(rb, mb.density);
  const double m_eff = wall ? m1 : m1 * m2 / (m1 + m2);
  const double r_eff = wall ? ra : ra * rb / (ra + rb);
  const double e_star = wall ? test::e_star_wall(ma) : 1.0 / (1 / test::e_star_wall(ma) + 1 / test::e_star_wall(mb));
  const double vn = wall ? -a0.v.z() : b0.v.z() - a0.v.z();
  const double t_c = hertz_theory(m_eff, r_eff, e_star, vn).t_c;
  World w = test::make_world(t_c / kSteps);
  const auto ia = w.add_material(ma);
  const auto ib = wall ? 0 : (mb.name == ma.name && mb.density == ma.density ? ia : w.add_material(mb));
  ContactSpec cs;
  cs.a = ia;
  cs.b = ib;
  cs.model = "hertz_mindlin";
  cs.restitution = e;
  cs.friction = mu;
  w.set_contact(cs);
  BallSpec s;
  s.material = ia;
  s.radius = ra;
  s.pos = Vec3(0, 0, ra + (wall ? 0.0 : rb) + 1e-9 * ra);
  s.vel = a0.v;
  s.spin = a0.w;
  const Handle ha = w.add_ball(s);
  Handle hb;
  if (wall) {
    w.add_plane(Vec3::Zero(), Vec3::UnitZ(), 0);
  } else {
    s.material = ib;
    s.radius = rb;
    s.pos = Vec3::Zero();
    s.vel = b0.v;
    s.spin = b0.w;
    hb = w.add_ball(s);
  }
  Shot out;
  double t0 = -1;
  for (int i = 0; i < 100 * static_cast<int>(kSteps); ++i) {
    w.step();
    const Balls& bs = w.balls();
    const std::size_t ra_row = w.row(ha);
    const double gap = bs.pos[ra_row].z() - ra - (wall ? 0.0 : bs.pos[w.row(hb)].z() + rb);
    if (w.contact_count() > 0) {
      if (t0 < 0) t0 = w.time() - w.dt();
      out.delta_max = std::max(out.delta_max, -gap);
      out.f_max = std::max(out.f_max, std::abs(bs.force[ra_row].z()));
    } else if (t0 >= 0) {
      out.t_c = w.time() - w.dt() - t0;
      out.a = {bs.vel[ra_row], bs.spin[ra_row], bs.pos[ra_row]};
      if (!wall) out.b = {bs.vel[w.row(hb)], bs.spin[w.row(hb)], bs.pos[w.row(hb)]};
      return out;
    }
  }
  FAIL("the contact did not end");
  return out;
}

Shot wall_shot(const Material& m, double r, Vec3 v, Vec3 spin, double e, double mu) { return shot(m, r, {v, spin}, true, m, 0, {}, e, mu); }

// Rigid-body impulse theory needs the normal impulse that presses: with the contact ending at
// zero overlap the dashpot pulls at the end, and Coulomb friction (mu max(Fn, 0)) acts only on
// the compressive part J+ = J (1 + tau), J = m (1 + e) v_n. tau = |tensile impulse| / J of the
// Hertz + nonlinear dashpot impact is a pure function of e (the impact is self-similar in
// speed and stiffness), from an RK4 solution of m x'' = -K x^1.5 - c(x) x' (tests/data, table
// hertz_tau: 0.0335 at e = 0.5, 4.1e-5 at 0.98)
double compressive(double e) { return 1 + test::reference("hertz_tau", e); }

// The torque's lever arm is the centre-to-contact distance R - delta (ball on a plane; R -
// delta/2 between balls), not R: the spin a friction impulse gives is smaller by the
// force-weighted mean overlap, <delta>_F+ = c(e) delta_max (delta_max of the elastic impact at
// the same speed; c from the same RK4 solution). `short_by` = delta_max / R (or delta_max / 2R).
double lever(double e, double short_by) { return 1 - test::reference("hertz_lever", e) * short_by; }

double wall_dmax(const Material& m, double r, double vn) {
  return hertz_theory(test::sphere_mass(r, m.density), r, test::e_star_wall(m), vn).delta_max;
}

std::string name_of(const char* test, const Material& m, const char* var, double value) {
  std::ostringstream s;
  s << test << " " << m.name << " " << var << "=" << value;
  return s.str();
}

}  // namespace

TEST_CASE("Chung & Ooi T4: oblique impact at constant speed, rigid-body limit of gross sliding", "[physics]") {
  const double v = 3.9, r = 0.0025, e = 0.98, mu = 0.092;
  for (const Material& mat : {kAlOxide, kAlAlloy}) {
    for (int deg = 5; deg <= 85; deg += 5) {
      const double th = deg * kDeg;
      const Shot s = wall_shot(mat, r, Vec3(v * std::sin(th), 0, -v * std::cos(th)), Vec3::Zero(), e, mu);
      const double et = s.a.v.x() / (v * std::sin(th));                // tangential restitution
      const double spin = r * s.a.w.y() / v;                           // rebound spin, R w'/v (rolling sense > 0)
      const double tan_out = (s.a.v.x() - r * s.a.w.y()) / s.a.v.z();  // rebound angle of the contact point
      const std::string name = name_of("T4", mat, "theta", deg);
      CAPTURE(name, et, spin, tan_out);
      if (std::tan(th) > 3.5 * mu * (1 + e) * 1.1) {
        // gross sliding throughout (rigid threshold 32.5 deg, with a 10 % margin): VALIDATION's
        // 1 % gate on what friction does - the drop of e_t, the spin, and the turn of the angle
        const double j = mu * (1 + e) * compressive(e);  // friction impulse / (m v_n)
        const double arm = lever(e, wall_dmax(mat, r, v * std::cos(th)) / r);
        check_rel(name, "1 - e_t", 1 - et, j / std::tan(th), 1e-2);
        check_rel(name, "R w'/v", spin, 2.5 * j * arm * std::cos(th), 1e-2);
        check_rel(name, "tan(theta) - e tan(theta')", std::tan(th) - e * tan_out, (1 + 2.5 * arm) * j, 1e-2);
      } else if (deg >= 10 && deg <= 25) {
        // below the threshold the elastic (Mindlin) spring reverses the contact point's
        // tangential velocity: a negative rebound angle (VALIDATION §1, T4 pitfalls; rigid
        // theory would give rolling, theta' = 0)
        check_below(name, "tan(theta') (reversal)", tan_out, 0.0);
      }
    }
  }
}

TEST_CASE("Chung & Ooi T5: oblique impact at constant normal speed, gross-sliding plateau", "[physics]") {
  const double vn = 5.0, r = 1e-5, mu = 0.3;
  const double vts[] = {0.1, 0.3, 0.45, 0.6, 0.9, 1.2, 1.5, 1.8, 2.25, 2.7, 3.0, 3.75, 4.5, 5.25, 6, 7.5, 9, 12, 15, 18, 21};
  for (const Material& mat : {kSteel, kPolyethylene}) {
    for (double vt : vts) {
      const Shot s = wall_shot(mat, r, Vec3(vt, 0, -vn), Vec3::Zero(), 1.0, mu);
      const double psi = vt / (mu * vn);
      const double recoil = (s.a.v.x() - r * s.a.w.y()) / (mu * s.a.v.z());  // V'_st / (mu V'_cn)
      const double spin = r * s.a.w.y() / (mu * vn);
      const std::string name = name_of("T5", mat, "psi", psi);
      CAPTURE(name, recoil, spin);
      // Maw et al.: gross slip throughout for psi >= 5.79 (nu 0.3), 5.67 (nu 0.4); there the
      // rigid limits hold: spin 2.5 (1 + e) = 5, recoil psi - 7 (VALIDATION: plateau within 1 %)
      if (psi >= 6) {
        const double arm = lever(1.0, wall_dmax(mat, r, vn) / r);  // delta_max/R: 0.65 % steel, 2.5 % PE
        check_rel(name, "R w'/(mu v_n)", spin, 5.0 * arm, 1e-2);
        check_rel(name, "psi - recoil", psi - recoil, 2 + 5 * arm, 1e-2);
      }
      // below psi ~ 2 the contact sticks and Mindlin's spring completes about one tangential
      // oscillation within the contact (recoil ~ +0.94 psi for steel): no closed form to check
      // against here (VALIDATION compares that branch with the paper's digitised curves)
    }
  }
}

namespace {
// T6 and T8: the sphere (R 0.1 m, v_n 0.2 m/s) spinning at w0 about y; beta = -u'/u0 of the
// contact point's relative tangential velocity (VALIDATION §1, T6)
struct SpinShot {
  double beta, vt, dw;  ///< beta; rebound tangential speed, m/s; spin lost w0 - w', rad/s
};
SpinShot spin_shot(const Material& mat, double w0, bool big_partner) {
  const double r = 0.1, vn = 0.2, e = 0.5, mu = 0.4;
  const Body a0{Vec3(0, 0, -vn), Vec3(0, w0, 0)};
  Shot s;
  double rb = 0;
  if (big_partner) {
    // T8 case B: a sphere of 5 R and 1000 times the density, at rest, same E and nu
    Material big = mat;
    big.name = mat.name + "_big";
    big.density = 1000 * mat.density;
    rb = 5 * r;
    s = shot(mat, r, a0, false, big, rb, {}, e, mu);
  } else {
    s = wall_shot(mat, r, a0.v, a0.w, e, mu);
  }
  // contact point of a (its bottom) against that of the partner (its top), along x
  const double u0 = -r * w0;
  const double u1 = (s.a.v.x() - r * s.a.w.y()) - (s.b.v.x() + rb * s.b.w.y());
  return {-u1 / u0, s.a.v.x() - s.b.v.x(), w0 - s.a.w.y()};
}
const double kSpins[] = {0.175, 0.30, 0.42, 0.60, 0.80, 1.0, 1.2, 1.5, 2.0, 2.4, 2.8, 3.0, 3.5, 4.0, 6, 8, 10, 12, 14, 21};
}  // namespace

TEST_CASE("Chung & Ooi T6: spinning sphere on a rigid plane, rigid-body limit of gross sliding", "[physics]") {
  const double r = 0.1, vn = 0.2, e = 0.5, mu = 0.4;
  for (const Material& mat : {kAlAlloy, kNylon}) {
    for (double w0 : kSpins) {
      const SpinShot s = spin_shot(mat, w0, false);
      const double x = 3.5 * mu * (1 + e) * vn / (r * w0);
      const std::string name = name_of("T6", mat, "w0", w0);
      CAPTURE(name, x, s.beta, s.vt, s.dw);
      // sliding throughout for x < 1 (w0 > 4.2 rad/s); the start and end of the contact stay
      // sliding with the Mindlin spring's unloading speed (mu/6 (E*/G*) v_n, ~0.07 m/s here) well
      // below the contact point's 0.18 m/s or more at w0 >= 6
      if (w0 >= 6) {
        const double c = compressive(e), arm = lever(e, wall_dmax(mat, r, vn) / r);
        check_abs(name, "beta", s.beta, x * c * (1 + 2.5 * arm) / 3.5 - 1, 0.01);  // VALIDATION's gate for x < 1
        check_rel(name, "v_t' (m/s)", s.vt, mu * (1 + e) * c * vn, 1e-2);
        check_rel(name, "w0 - w' (rad/s)", s.dw, 2.5 * mu * (1 + e) * c * arm * vn / r, 1e-2);
      }
    }
  }
}

TEST_CASE("Chung & Ooi T6/T7: elastic normal references", "[physics]") {
  struct Case {
    const char* name;
    Material mat;
    bool wall;
    double dmax, fmax, tc;  // published (VALIDATION §1)
  };
  // VALIDATION §1: T6 (sphere on the plane at 0.2 m/s), T7 (two spheres approaching at 0.4 m/s)
  const Case cases[] = {{"T6", kAlAlloy, true, 49.31e-6, 11.47e3, 725.6e-6},
                        {"T6", kNylon, true, 122.7e-6, 1.706e3, 1.806e-3},
                        {"T7", kAlAlloy, false, 98.62e-6, 11.47e3, 725.6e-6},
                        {"T7", kCopper, false, 127.3e-6, 29.28e3, 936.8e-6}};
  for (const Case& c : cases) {
    const double r = 0.1;
    const std::string key = std::string(c.name) + "_" + c.mat.name;
    const test::Elastic th{test::reference("hertz_elastic_dmax", key), test::reference("hertz_elastic_fmax", key),
                           test::reference("hertz_elastic_tc", key)};
    const std::string name = std::string(c.name) + " " + c.mat.name + " elastic";
    // the closed form first reproduces the published numbers (to their 4 digits)
    check_rel(name, "closed-form delta_max (m)", th.delta_max, c.dmax, 1e-3);
    check_rel(name, "closed-form F_max (N)", th.f_max, c.fmax, 1e-3);
    check_rel(name, "closed-form t_c (s)", th.t_c, c.tc, 1e-3);
    const Shot s = c.wall ? wall_shot(c.mat, r, Vec3(0, 0, -0.2), Vec3::Zero(), 1.0, 0.0)
                          : shot(c.mat, r, {Vec3(0, 0, -0.2), Vec3::Zero()}, false, c.mat, r, {Vec3(0, 0, 0.2), Vec3::Zero()}, 1.0, 0.0);
    // the T1 gate: 0.5 % at dt = t_c/400 (contact start and end are found to one step)
    check_rel(name, "delta_max (m)", s.delta_max, th.delta_max, 5e-3);
    check_rel(name, "F_max (N)", s.f_max, th.f_max, 5e-3);
    check_rel(name, "t_c (s)", s.t_c, th.t_c, 5e-3);
  }
}

TEST_CASE("Chung & Ooi T7: opposite spins give zero slip; same spins keep momentum", "[physics]") {
  const double r = 0.1, v = 0.2, e = 0.5, mu = 0.4;
  for (const Material& mat : {kAlAlloy, kCopper}) {
    for (double w0 : {0.175, 1.0, 5.0, 21.0}) {
      // upper sphere +w0 about x, lower -w0: both contact points move at w0 R in +y
      const Shot s = shot(mat, r, {Vec3(0, 0, -v), Vec3(w0, 0, 0)}, false, mat, r, {Vec3(0, 0, v), Vec3(-w0, 0, 0)}, e, mu);
      const std::string name = name_of("T7", mat, "w0", w0);
      check_abs(name, "|v_t'| upper (m/s)", std::hypot(s.a.v.x(), s.a.v.y()), 0.0, 1e-9);
      check_abs(name, "|v_t'| lower (m/s)", std::hypot(s.b.v.x(), s.b.v.y()), 0.0, 1e-9);
      check_abs(name, "w'/w0 upper", s.a.w.x() / w0, 1.0, 1e-9);
      check_abs(name, "w'/w0 lower", -s.b.w.x() / w0, 1.0, 1e-9);
      check_abs(name, "e", (s.a.v.z() - s.b.v.z()) / (2 * v), e, 5e-3);  // the T3 gate
      // the converse: same spins, slip 2 w0 R; momentum and angular momentum about the origin
      // are kept to round-off (the lever arms r - delta/2 add up to the centre distance)
      const Shot c = shot(mat, r, {Vec3(0, 0, -v), Vec3(w0, 0, 0)}, false, mat, r, {Vec3(0, 0, v), Vec3(w0, 0, 0)}, e, mu);
      const double m = test::sphere_mass(r, mat.density), inertia = 0.4 * m * r * r;
      const Vec3 p = m * (c.a.v + c.b.v);
      check_abs(name + " same spins", "|sum m v| / (m v)", p.norm() / (m * v), 0.0, 1e-12);
      const Vec3 l0 = inertia * Vec3(2 * w0, 0, 0);  // the centres start on z, moving along z
      const Vec3 l = inertia * (c.a.w + c.b.w) + m * (c.a.x.cross(c.a.v) + c.b.x.cross(c.b.v));
      check_abs(name + " same spins", "|L - L0| / |L0|", (l - l0).norm() / l0.norm(), 0.0, 1e-11);
      check_below(name + " same spins", "spin kept w'/w0 (friction acted)", c.a.w.x() / w0, 1.0);
    }
  }
}

TEST_CASE("Chung & Ooi T8: a much bigger, denser partner reproduces T6", "[physics]") {
  const double r = 0.1, vn = 0.2, e = 0.5, mu = 0.4;
  for (const Material& mat : {kAlAlloy, kNylon}) {
    for (double w0 : kSpins) {
      // case B (same E, nu; VALIDATION §1): the normalised impact depends on nu, e, mu and the
      // mass ratio only (k_t/S_n = 2(1-nu)/(2-nu) for either partner), so with m2/m1 = 1.25e5
      // beta equals T6's at every spin, not only in the sliding limit
      const SpinShot t6 = spin_shot(mat, w0, false);
      const SpinShot t8 = spin_shot(mat, w0, true);
      const double x = 3.5 * mu * (1 + e) * vn / (r * w0);
      const std::string name = name_of("T8", mat, "w0", w0);
      CAPTURE(name, x, t6.beta, t8.beta);
      check_abs(name, "beta (T6's as expected)", t8.beta, t6.beta, x < 1 ? 0.01 : 0.03);  // VALIDATION's T6 gate
      if (w0 >= 6) {
        // R* = 5R/6, E* half the wall's, lever arm R - delta/2
        const double m1 = test::sphere_mass(r, mat.density), m2 = 1.25e5 * m1;
        const double dmax = hertz_theory(m1 * m2 / (m1 + m2), 5 * r / 6, test::e_star_wall(mat) / 2, vn).delta_max;
        const double c = compressive(e), arm = lever(e, dmax / (2 * r));
        check_abs(name, "beta", t8.beta, x * c * (1 + 2.5 * arm) / 3.5 - 1, 0.01);
        check_rel(name, "w0 - w' (rad/s)", t8.dw, 2.5 * mu * (1 + e) * c * arm * vn / r, 1e-2);
      }
    }
  }
}
