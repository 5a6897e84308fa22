// Bonds (thesis §2.5.2, VALIDATION §8): the axial, torsional and bending oscillation of a bonded
// pair against the closed forms, a bonded-sphere cantilever against the exact discrete chain and
// Euler-Bernoulli, breakage at the set strength, bond state across neighbour rebuilds, reordering
// and deletion, a bonded cube falling at g and resting on a plane, the energy budget through a
// break, no bond pass without bonds, and the Lua calls with their bad input.
#include <catch2/catch.hpp>

#include <sys/wait.h>
#include <unistd.h>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "checks.hpp"
#include "engine/core/error.hpp"
#include "helpers.hpp"
#include "host.hpp"

using namespace scree;
using scree::test::check_abs;
using scree::test::check_below;
using scree::test::check_rel;
using scree::test::make_material;
using scree::test::make_world;
using scree::test::sphere_mass;

namespace {

World auto_world(double safety, Vec3 g = Vec3::Zero()) {
  WorldOptions o;
  o.gravity = g;
  o.safety = safety;
  return World(o);
}

// The period of a signal from its upward zero crossings (linear interpolation), and its extremes.
struct Oscillation {
  double period = 0, max = -1e300, min = 1e300;
  int crossings = 0;
};

template <class F>
Oscillation measure(World& w, F&& signal, std::int64_t steps) {
  Oscillation o;
  double prev = signal(), t_first = -1, t_last = -1;
  for (std::int64_t s = 0; s < steps; ++s) {
    const double t0 = w.time();
    w.step();
    const double v = signal();
    o.max = std::max(o.max, v);
    o.min = std::min(o.min, v);
    if (prev < 0 && v >= 0) {
      const double tc = t0 + (w.time() - t0) * (-prev) / (v - prev);
      if (t_first < 0)
        t_first = tc;
      else
        ++o.crossings;
      t_last = tc;
    }
    prev = v;
  }
  o.period = o.crossings > 0 ? (t_last - t_first) / o.crossings : 0;
  return o;
}

// two equal balls on the x axis, their surfaces `gap` apart, bonded
struct Pair {
  World w;
  Handle a, b;
  double m = 0, r = 0.01;
  std::int64_t bond = 0;
};

Pair make_pair(BondSpec spec, double gap, double safety = 0.1) {
  Pair p{auto_world(safety), {}, {}, 0, 0.01, 0};
  const std::int32_t mat = p.w.add_material(make_material("glass", 2500, 1e5, 1e5, 0.5));
  BallSpec s;
  s.radius = p.r;
  s.material = mat;
  s.pos = Vec3(-(p.r + gap / 2), 0, 0);
  p.a = p.w.add_ball(s);
  s.pos = Vec3(p.r + gap / 2, 0, 0);
  p.b = p.w.add_ball(s);
  p.m = sphere_mass(p.r, 2500);
  spec.gap = gap;
  p.bond = p.w.add_bond(p.a, p.b, spec);
  return p;
}

double separation(const Pair& p) { return p.w.balls().pos[p.w.row(p.b)].x() - p.w.balls().pos[p.w.row(p.a)].x(); }

// the discrete period of velocity Verlet for a harmonic oscillator of frequency omega
double verlet_period(double omega, double dt) { return 2 * kPi / (2 / dt * std::asin(omega * dt / 2)); }

void axial_oscillation(BondKind kind, double kn, double k_expected, const std::string& name) {
  BondSpec spec;
  spec.kind = kind;
  spec.kn = kn;
  spec.ks = kn;
  const double gap = 2e-4;
  Pair p = make_pair(spec, gap);
  // the bond is incremental: it is loaded through velocities (a teleport would not stretch it).
  // Thrown apart at +-v0 from its rest length, the pair stretches by x0 = 2 v0 / omega (< gap: the
  // balls never touch)
  const double d0 = separation(p);
  const double omega = std::sqrt(2 * k_expected / p.m);
  const double x0 = 2e-5, v0 = 0.5 * x0 * omega;
  p.w.balls().vel[p.w.row(p.a)].x() = -v0;
  p.w.balls().vel[p.w.row(p.b)].x() = v0;
  p.w.touch_balls(false);
  p.w.enable_energy();
  const double e0 = p.w.energy().kinetic;
  const double dt = p.w.dt();
  const double wdt = omega * dt;
  const auto steps = static_cast<std::int64_t>(20 * 2 * kPi / omega / dt);
  double emax = 0;
  Oscillation o = measure(
      p.w,
      [&] {
        const Energy e = p.w.energy();
        emax = std::max(emax, std::abs(e.kinetic + e.strain + e.damping - e0));
        return separation(p) - d0;
      },
      steps);
  REQUIRE(o.crossings >= 15);
  INFO("omega dt = " << wdt);
  // closed form, with the step's period error (omega dt)^2 / 24 as the tolerance (and a margin)
  check_rel(name, "period 2 pi / sqrt(2 k / m), s", o.period, 2 * kPi / omega, 1.5 * wdt * wdt / 24 + 1e-4);
  check_rel(name, "period vs velocity Verlet's discrete period, s", o.period, verlet_period(omega, dt), 1e-4);
  // velocity Verlet's amplitude is x0 / sqrt(1 - (omega dt)^2 / 4); the samples miss the peak by
  // <= (omega dt)^2 / 8
  check_rel(name, "stretch amplitude 2 v0 / omega, m", o.max, x0, wdt * wdt / 4 + 1e-9);
  check_rel(name, "compression amplitude, m", -o.min, x0, wdt * wdt / 4 + 1e-9);
  check_below(name, "energy error / kinetic energy at the start", emax / e0, wdt * wdt);
  CHECK(p.w.ball_contact_count() == 0);
  CHECK(p.w.bonds().size() == 1);
}

}  // namespace

TEST_CASE("bond law: a parallel bond's disk, stiffnesses and stresses", "[bonds]") {
  BondSpec s;
  s.kn = 1e9;
  s.ks = 5e8;
  s.radius = 0.5;
  Bond b;
  init_bond(b, s, 0.02, 0.01);
  const double R = 0.005;
  CHECK(b.R == Approx(R));
  CHECK(b.A == Approx(kPi * R * R));
  CHECK(b.I == Approx(kPi * R * R * R * R / 4));
  CHECK(b.J == Approx(kPi * R * R * R * R / 2));
  CHECK(b.Kn == Approx(1e9 * b.A));
  CHECK(b.Ks == Approx(5e8 * b.A));
  CHECK(b.Kb == Approx(1e9 * b.I));
  CHECK(b.Kt == Approx(5e8 * b.J));
  // pulled apart by 1e-6 m: tension, sigma = kn 1e-6 = 1000 Pa
  BondFrame f{Vec3::UnitX(), 0.02, 0.01, Vec3(1e-3, 0, 0), Vec3::Zero(), Vec3::Zero(), 1e-3};
  update_bond(b, f);
  CHECK(b.fn == Approx(-1e9 * b.A * 1e-6));
  CHECK(b.sigma == Approx(1000));
  CHECK(b.tau == Approx(0).margin(1e-12));
  CHECK(b.strain() == Approx(0.5 * b.Kn * 1e-12));
  s.kn = -1;
  CHECK_THROWS_WITH(init_bond(b, s, 0.01, 0.01), Catch::Contains("kn must be > 0"));
}

TEST_CASE("a parallel-bonded pair oscillates axially at sqrt(2 kn A / m)", "[bonds]") {
  const double kn = 1e10, A = kPi * 0.01 * 0.01;
  axial_oscillation(BondKind::parallel, kn, kn * A, "bond §8 axial, parallel");
}

TEST_CASE("a contact-bonded pair oscillates axially at sqrt(2 kn / m)", "[bonds]") {
  axial_oscillation(BondKind::contact, 1e6, 1e6, "bond §8 axial, contact");
}

TEST_CASE("a parallel-bonded pair in torsion and in bending: sqrt(2 ks J / I) and sqrt(2 kn I / I_ball)", "[bonds]") {
  for (int mode = 0; mode < 2; ++mode) {
    BondSpec spec;
    spec.kn = 1e10;
    spec.ks = 4e9;
    Pair p = make_pair(spec, 2e-4);
    const double R = p.r, w0 = 0.5;
    const double k = mode == 0 ? spec.ks * kPi * R * R * R * R / 2 : spec.kn * kPi * R * R * R * R / 4;
    const double inertia = 0.4 * p.m * p.r * p.r;
    const Vec3 axis = mode == 0 ? Vec3::UnitX() : Vec3::UnitY();
    // opposite spins: the contact points do not slide, only the moment spring works
    p.w.balls().spin[p.w.row(p.a)] = w0 * axis;
    p.w.balls().spin[p.w.row(p.b)] = -w0 * axis;
    p.w.touch_balls(false);
    const double omega = std::sqrt(2 * k / inertia), dt = p.w.dt(), wdt = omega * dt;
    const auto steps = static_cast<std::int64_t>(20 * 2 * kPi / omega / dt);
    // the spin of a is w0 cos(omega t): its zero crossings are a quarter period apart from the start
    Oscillation o = measure(
        p.w, [&] { return -p.w.balls().spin[p.w.row(p.a)].dot(axis); }, steps);
    const std::string name = mode == 0 ? "bond §8 torsion, parallel" : "bond §8 bending, parallel";
    REQUIRE(o.crossings >= 15);
    check_rel(name, mode == 0 ? "period 2 pi / sqrt(2 ks J / I_ball), s" : "period 2 pi / sqrt(2 kn I / I_ball), s", o.period, 2 * kPi / omega,
              1.5 * wdt * wdt / 24 + 1e-4);
    check_rel(name, "spin amplitude, rad/s", o.max, w0, wdt * wdt / 4 + 1e-6);
    // no translation: the pair stays put
    CHECK(std::abs(separation(p) - 2 * p.r - 2e-4) < 1e-12);
  }
}

namespace {

// A cantilever of N bonded spheres along x, the root ball (row 0) clamped, under gravity with a
// heavier tip ball; returns {measured, exact discrete chain, Euler-Bernoulli} tip deflections.
struct Deflection {
  double measured, chain, beam;
};

Deflection cantilever(int N) {
  const double r = 0.01, gap = 1e-5, s = 2 * r + gap, g = 9.81, rho = 1000, rho_tip = 10000;
  World w = auto_world(0.8, Vec3(0, 0, -g));
  const std::int32_t chain = w.add_material(make_material("chain", rho, 1e4, 1e4, 0.5, 0.7));
  const std::int32_t tip = w.add_material(make_material("tip", rho_tip, 1e4, 1e4, 0.5, 0.7));
  const std::int32_t root = w.add_material(make_material("root", 1e15, 1e4, 1e4, 0.5, 0.7));
  std::vector<Handle> h;
  for (int k = 0; k <= N; ++k) {
    BallSpec b;
    b.radius = r;
    b.pos = Vec3(k * s, 0, 0);
    b.material = k == 0 ? root : (k == N ? tip : chain);
    h.push_back(w.add_ball(b));
  }
  BondSpec spec;
  spec.kn = 1e11;
  spec.ks = 1e11;
  spec.gap = 2 * gap;
  REQUIRE(w.bond_all(spec) == static_cast<std::size_t>(N));
  const Bond& b0 = w.bonds()[0];
  const double Kb = b0.Kb, Ks = b0.Ks;
  // loads: the weight of balls 1..N at x_i = i s; shear V_k and moment M_k at joint k (x = (k - 1/2) s)
  std::vector<double> W(static_cast<std::size_t>(N + 1));
  for (int i = 1; i <= N; ++i) W[static_cast<std::size_t>(i)] = sphere_mass(r, i == N ? rho_tip : rho) * g;
  double chain_d = 0, beam_d = 0;
  const double L = N * s, EI = Kb * s;  // E_b = kn s: the bond is a beam element of length s
  for (int k = 1; k <= N; ++k) {
    double V = 0, M = 0;
    for (int i = k; i <= N; ++i) {
      V += W[static_cast<std::size_t>(i)];
      M += W[static_cast<std::size_t>(i)] * (i - k + 0.5) * s;
    }
    chain_d += V / Ks + (N - k + 0.5) * s * M / Kb;
    const double a = k * s;  // the load of ball k on a continuous beam: Q a^2 (3L - a) / (6 EI)
    beam_d += W[static_cast<std::size_t>(k)] * a * a * (3 * L - a) / (6 * EI);
  }
  // settle with local damping, the root held in place (reset after every step)
  const Vec3 p0 = w.balls().pos[w.row(h[0])];
  double last = 0;
  for (int chunk = 0; chunk < 400; ++chunk) {
    for (int s2 = 0; s2 < 1000; ++s2) {
      // hold the root: a velocity that the first half kick cancels (its weight would otherwise
      // move it by g dt^2 / 2 each step, which the incremental bond would see)
      const std::size_t r0 = w.row(h[0]);
      const double hdt = 0.5 * w.dt();
      w.balls().pos[r0] = p0;
      w.balls().vel[r0] = -hdt * w.balls().inv_mass[r0] * w.balls().force[r0];
      w.balls().spin[r0] = -hdt * w.balls().inv_inertia[r0] * w.balls().torque[r0];
      w.step();
    }
    const double d = -w.balls().pos[w.row(h[static_cast<std::size_t>(N)])].z();
    if (chunk > 5 && std::abs(d - last) < 1e-7 * std::abs(d)) break;
    last = d;
  }
  REQUIRE(w.bonds().size() == static_cast<std::size_t>(N));
  return {-w.balls().pos[w.row(h[static_cast<std::size_t>(N)])].z(), chain_d, beam_d};
}

}  // namespace

TEST_CASE("a bonded-sphere cantilever: the exact discrete chain, converging to Euler-Bernoulli as O(1/N^2)", "[bonds]") {
  std::vector<double> err;
  for (int N : {4, 8, 16}) {
    const Deflection d = cantilever(N);
    const std::string name = "bond §8 cantilever N=" + std::to_string(N);
    check_rel(name, "tip deflection vs the exact discrete chain, m", d.measured, d.chain, 2e-3);
    err.push_back(std::abs(d.measured - d.beam) / d.beam);
    check_rel(name, "tip deflection vs Euler-Bernoulli sum Q a^2 (3L - a) / (6 E I), m", d.measured, d.beam, 1.0 / (N * N));
  }
  // O(1/N^2): doubling N cuts the beam-theory error about four times
  check_rel("bond §8 cantilever", "error ratio N=8 / N=16 (O(1/N^2): 4)", err[1] / err[2], 4.0, 0.25);
}

namespace {

// a heavy pair (so the prescribed motion is exact) pulled apart or sheared at v each
std::pair<BondBreak, double> load_to_break(BondKind kind, bool shear, double strength, double k) {
  World w = auto_world(0.5);
  const std::int32_t mat = w.add_material(make_material("heavy", 1e12, 1e5, 1e5, 0.5));
  BallSpec s;
  s.radius = 0.01;
  s.material = mat;
  s.pos = Vec3(-0.01, 0, 0);
  const Handle a = w.add_ball(s);
  s.pos = Vec3(0.01, 0, 0);
  const Handle b = w.add_ball(s);
  BondSpec spec;
  spec.kind = kind;
  spec.kn = spec.ks = k;
  if (shear)
    spec.shear_strength = strength;
  else
    spec.normal_strength = strength;
  w.add_bond(a, b, spec);
  w.enable_energy();
  // about a thousand steps to the strength: one step adds k 2 v dt (stress or force); the
  // strength is no whole number of steps
  const double v = 1e-3 / 1.2345 * strength / (2 * k * w.dt());
  const Vec3 dir = shear ? Vec3::UnitY() : Vec3::UnitX();
  std::int64_t s2 = 0;
  INFO("dt " << w.dt() << " v " << v);
  const double hdt = 0.5 * w.dt(), per_step = k * 2 * v * w.dt();
  auto& B = w.balls();
  while (w.bond_breaks().empty() && s2 < 100000) {
    // prescribed velocities: what the first half kick will add is taken off beforehand
    for (const auto& [h, sign] : {std::pair{a, -1.0}, std::pair{b, 1.0}}) {
      const std::size_t i = w.row(h);
      B.vel[i] = sign * v * dir - hdt * B.inv_mass[i] * B.force[i];
      B.spin[i] = -hdt * B.inv_inertia[i] * B.torque[i];
    }
    w.step();
    ++s2;
  }
  REQUIRE(w.bond_breaks().size() == 1);
  REQUIRE(w.bonds().empty());
  return {w.bond_breaks()[0], per_step};
}

}  // namespace

TEST_CASE("a bond breaks within a step of its strength, in tension and in shear", "[bonds]") {
  struct Case {
    BondKind kind;
    bool shear;
    double strength, k;
    const char* name;
  };
  for (const Case& c : {Case{BondKind::parallel, false, 2e6, 1e12, "bond break, parallel, tension"},
                        Case{BondKind::parallel, true, 1e6, 1e12, "bond break, parallel, shear"},
                        Case{BondKind::contact, false, 50.0, 1e7, "bond break, contact, tension"},
                        Case{BondKind::contact, true, 20.0, 1e7, "bond break, contact, shear"}}) {
    const auto [e, per_step] = load_to_break(c.kind, c.shear, c.strength, c.k);
    const double at = c.shear ? e.tau : e.sigma;
    INFO(c.name << ": one step adds " << per_step);
    CHECK(e.tension == !c.shear);
    REQUIRE(per_step < 0.01 * c.strength);
    // it broke at the first step past the strength: above it, by less than one step's increment
    check_abs(c.name, c.kind == BondKind::parallel ? "stress at breakage - strength, Pa" : "force at breakage - strength, N", at - c.strength,
              0.5 * per_step, 0.5 * per_step * 1.01);
  }
}

TEST_CASE("a break releases the bond's strain energy into damping: the budget still closes", "[bonds]") {
  Pair p = make_pair(BondSpec{BondKind::parallel, 1e10, 1e10, 1e4, 1e300, 1, 0}, 2e-4, 0.1);
  // thrown apart: the bond stops them, and breaks at 1e4 Pa (a stretch of 1e-6 m)
  p.w.balls().vel[p.w.row(p.a)] = Vec3(-0.05, 0, 0);
  p.w.balls().vel[p.w.row(p.b)] = Vec3(0.05, 0, 0);
  p.w.touch_balls(false);
  p.w.enable_energy();
  const Energy e0 = p.w.energy();
  const double total0 = e0.kinetic + e0.strain + e0.damping;
  const double h = 0.5 * p.w.dt();
  p.w.run_steps(2000);
  REQUIRE(p.w.bond_breaks().size() == 1);
  const Energy e1 = p.w.energy();
  CHECK(e1.strain == 0);
  check_rel("bond break energy", "released strain energy, J (in damping)", e1.damping, p.w.bond_breaks()[0].energy, 1e-12);
  // velocity Verlet: the bond's last half kick is not given (it broke), which leaves the budget off
  // by about h F v_rel (F at breakage, v_rel = 0.1 m/s), besides the O((omega dt)^2) oscillation
  const double f_break = p.w.bond_breaks()[0].sigma * kPi * 1e-4;
  check_abs("bond break energy", "kinetic + strain + damping after the break, J", e1.kinetic + e1.strain + e1.damping, total0,
            1.2 * h * f_break * 0.1 + 2e-3 * total0);
  // after the break the balls fly apart freely: the pair is an ordinary one again
  CHECK(p.w.balls().vel[p.w.row(p.b)].x() > 0);
}

TEST_CASE("bonds survive neighbour rebuilds and reordering; deleting a ball removes its bonds", "[bonds]") {
  // a block of 11 x 10 x 10 bonded balls (> 1000: rows are reordered every 16th build) thrown at a floor
  World w = auto_world(0.8, Vec3(0, 0, -9.81));
  const std::int32_t mat = w.add_material(make_material("rock", 2500, 1e6, 1e6, 0.5));
  w.add_plane(Vec3::Zero(), Vec3::UnitZ(), 0);
  const double r = 0.005;
  std::vector<Handle> hs;
  for (int i = 0; i < 11; ++i)
    for (int j = 0; j < 10; ++j)
      for (int k = 0; k < 10; ++k) {
        BallSpec b;
        b.radius = r;
        b.material = mat;
        b.pos = Vec3(2 * r * i, 2 * r * j, 0.02 + r + 2 * r * k);
        b.vel = Vec3(0, 0, -2);
        hs.push_back(w.add_ball(b));
      }
  BondSpec spec;
  spec.kn = spec.ks = 1e9;
  const std::size_t nb = w.bond_all(spec);
  REQUIRE(nb == 10 * 10 * 10 + 11 * 9 * 10 + 11 * 10 * 9);
  // each bond's balls by id
  std::map<std::int64_t, std::pair<std::int64_t, std::int64_t>> ids;
  for (const Bond& b : w.bonds()) ids[b.id] = {w.balls().id[w.row(Handle{b.slot_a, b.gen_a})], w.balls().id[w.row(Handle{b.slot_b, b.gen_b})]};
  const std::size_t row_before = w.row(hs[500]);  // insertion order: the first build reorders
  w.run_steps(1200);
  CHECK(w.neighbor_builds() >= 18);  // builds 1 and 17 reorder
  CHECK(w.row(hs[500]) != row_before);
  REQUIRE(w.bonds().size() == nb);
  CHECK(w.bond_breaks().empty());
  double max_strain = 0;
  for (const Bond& b : w.bonds()) {
    const std::size_t ia = w.row(Handle{b.slot_a, b.gen_a}), ib = w.row(Handle{b.slot_b, b.gen_b});
    CHECK(ids[b.id] == std::make_pair(w.balls().id[ia], w.balls().id[ib]));
    max_strain = std::max(max_strain, std::abs((w.balls().pos[ia] - w.balls().pos[ib]).norm() - 2 * r) / (2 * r));
  }
  check_below("bonds across rebuilds", "largest bond strain after the impact", max_strain, 0.05);
  // an interior ball has 6 bonds
  const Handle inner = hs[static_cast<std::size_t>((5 * 10 + 5) * 10 + 5)];
  w.delete_ball(inner);
  w.step();
  CHECK(w.bonds().size() == nb - 6);
  CHECK(w.bond_breaks().empty());
}

namespace {
std::vector<Handle> bonded_cube(World& w, std::int32_t mat, double r) {
  std::vector<Handle> hs;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k) {
        BallSpec b;
        b.radius = r;
        b.material = mat;
        b.pos = Vec3(2 * r * i, 2 * r * j, 0.1 + 2 * r * k);
        hs.push_back(w.add_ball(b));
      }
  BondSpec spec;
  spec.kn = spec.ks = 1e10;
  REQUIRE(w.bond_all(spec) == 54);
  return hs;
}
}  // namespace

TEST_CASE("a bonded cube of 27 balls falls at g and holds together on a plane", "[bonds]") {
  const double g = 9.81, r = 0.01;
  {
    // free fall (no local damping: PFC's local damping would damp the fall itself)
    World w = auto_world(0.8, Vec3(0, 0, -g));
    const std::vector<Handle> hs = bonded_cube(w, w.add_material(make_material("rock", 2500, 1e6, 1e6, 0.5)), r);
    auto mean = [&](bool velocity) {
      double z = 0;
      for (const Handle& h : hs) z += velocity ? w.balls().vel[w.row(h)].z() : w.balls().pos[w.row(h)].z();
      return z / 27;
    };
    const double z0 = mean(false);
    w.run_time(0.05);
    const double t = w.time();
    check_rel("bonded cube", "fall of the centroid, m (g t^2 / 2)", z0 - mean(false), 0.5 * g * t * t, 1e-9);
    check_rel("bonded cube", "velocity of the centroid, m/s (g t)", -mean(true), g * t, 1e-9);
  }
  // with local damping, onto a plane: it comes to rest in one piece on its bottom layer
  World w = auto_world(0.8, Vec3(0, 0, -g));
  const std::vector<Handle> hs = bonded_cube(w, w.add_material(make_material("rock", 2500, 1e6, 1e6, 0.5, 0.7)), r);
  w.add_plane(Vec3::Zero(), Vec3::UnitZ(), 0);
  w.run_time(1.0);
  REQUIRE(w.bonds().size() == 54);
  CHECK(w.bond_breaks().empty());
  double vmax = 0, z = 0;
  for (const Handle& h : hs) {
    vmax = std::max(vmax, w.balls().vel[w.row(h)].norm());
    z += w.balls().pos[w.row(h)].z() / 27;
  }
  check_below("bonded cube", "largest speed at rest on the plane, m/s", vmax, 1e-3);
  const double mass = 27 * sphere_mass(r, 2500);
  check_rel("bonded cube", "plane reaction / weight", -w.planes()[0].force.z(), mass * g, 1e-3);
  // the bottom layer sits in the floor by its weight / (9 kn); bonds shorten by a little more
  check_abs("bonded cube", "centroid height at rest, m (3 r)", z, 3 * r, 0.01 * r);
}

TEST_CASE("the bond pass does not run in a scene without bonds", "[bonds]") {
  World w = auto_world(0.8, Vec3(0, 0, -9.81));
  const std::int32_t mat = w.add_material(make_material("rock", 2500, 1e6, 1e6, 0.5));
  w.add_plane(Vec3::Zero(), Vec3::UnitZ(), 0);
  for (int i = 0; i < 20; ++i) {
    BallSpec b;
    b.radius = 0.01;
    b.material = mat;
    b.pos = Vec3(0.021 * i, 0, 0.01);
    w.add_ball(b);
  }
  w.run_steps(200);
  CHECK(w.phase_times().ticks[static_cast<std::size_t>(Phase::bonds)] == 0);
  CHECK(w.critical_step().bond == -1);
  // with one bond it does, and the bond enters the critical step
  BondSpec spec;
  spec.kn = spec.ks = 1e12;
  BallSpec b;
  b.radius = 0.01;
  b.material = mat;
  b.pos = Vec3(0, 0, 0.5);
  const Handle a = w.add_ball(b);
  b.pos = Vec3(0.02, 0, 0.5);
  const Handle c = w.add_ball(b);
  const double before = w.critical_step().dt;
  const std::int64_t id = w.add_bond(a, c, spec);
  const CriticalStep cs = w.critical_step();
  CHECK(cs.bond == id);
  CHECK(cs.dt < before);
  w.run_steps(10);
  CHECK(w.phase_times().ticks[static_cast<std::size_t>(Phase::bonds)] > 0);
}

TEST_CASE("bad bonds are named", "[bonds]") {
  World w = auto_world(0.8);
  const std::int32_t mat = w.add_material(make_material("rock", 2500, 1e6, 1e6, 0.5));
  BallSpec b;
  b.radius = 0.01;
  b.material = mat;
  const Handle a = w.add_ball(b);
  b.pos = Vec3(0.0205, 0, 0);
  const Handle c = w.add_ball(b);
  BondSpec spec;
  spec.kn = spec.ks = 1e9;
  CHECK_THROWS_WITH(w.add_bond(a, a, spec), Catch::Contains("ball 1 cannot be bonded to itself"));
  CHECK_THROWS_WITH(w.add_bond(a, c, spec), Catch::Contains("balls 1 and 2 do not touch: their surfaces are 0.0005 m apart"));
  spec.gap = 1e-3;
  w.add_bond(a, c, spec);
  CHECK_THROWS_WITH(w.add_bond(c, a, spec), Catch::Contains("already bonded (bond 1)"));
  spec.ks = 0;
  CHECK_THROWS_WITH(w.bond_all(spec), Catch::Contains("ks must be > 0"));
}

namespace {

using Result = scree::test::CmdResult;
Result run_lua(const std::string& text) { return scree::test::run_script_in("bonds", text); }

const char* kLuaHead =
    "local w = scree.world{ gravity = {0, 0, 0} }\n"                                               // 1
    "local m = w:material{ name = 'rock', density = 2500, kn = 1e6, ks = 1e6, friction = 0.5 }\n"  // 2
    "local a = w:ball{ pos = {0, 0, 0}, radius = 0.01, material = m }\n"                           // 3
    "local b = w:ball{ pos = {0.02, 0, 0}, radius = 0.01, material = m }\n"                        // 4
    "local c = w:ball{ pos = {0.05, 0, 0}, radius = 0.01, material = m }\n";                       // 5

}  // namespace

TEST_CASE("bonds from Lua: w:bond, w:bond_all, fields, breaks and bad input", "[bonds]") {
  Result r =
      run_lua(std::string(kLuaHead) +
              "local bd = w:bond{ a = a, b = b, kind = 'parallel', kn = 1e10, ks = 1e10, strength = { normal = 1e5, shear = 1e5 }, radius = 1 }\n"
              "assert(w.bonds == 1 and w.broken_bonds == 0)\n"
              "assert(bd.kind == 'parallel' and bd.intact and bd.a == a and bd.b == b)\n"
              "assert(math.abs(bd.radius - 0.01) < 1e-15)\n"
              "assert(w:bond_all{ gap = 0.011, kn = 1e6, ks = 1e6, kind = 'contact', strength = { normal = 0.1 } } == 1)\n"
              "assert(w.bonds == 2)\n"
              "local n = 0 for _ in pairs(w:bond_breaks()) do n = n + 1 end assert(n == 0)\n"
              "c.vel = {0.1, 0, 0}\n"
              "w:run{ steps = 2000 }\n"
              "assert(w.bonds == 1 and w.broken_bonds == 1, 'bonds ' .. w.bonds)\n"
              "local e = w:bond_breaks()[1]\n"
              "assert(e.cause == 'tension' and e.a == b.id and e.b == c.id and e.sigma > 1, e.cause)\n"
              "assert(e.step > 0 and e.energy > 0)\n"
              "local e2 = w:energy()\n"
              "print('ok', bd.normal_force, bd.sigma)\n");
  INFO(r.out);
  CHECK(r.code == 0);
  CHECK_THAT(r.out, Catch::Contains("ok"));
  r = run_lua(std::string(kLuaHead) + "w:bond{ a = a, b = a, kn = 1e9, ks = 1e9 }\n");
  CHECK_THAT(r.out, Catch::Contains("script.lua:6: bond: ball 1 cannot be bonded to itself"));
  r = run_lua(std::string(kLuaHead) + "w:bond{ a = a, b = c, kn = 1e9, ks = 1e9 }\n");
  CHECK_THAT(r.out, Catch::Contains("script.lua:6: bond: balls 1 and 3 do not touch"));
  r = run_lua(std::string(kLuaHead) + "w:bond{ a = a, b = b, kn = -1, ks = 1e9 }\n");
  CHECK_THAT(r.out, Catch::Contains("script.lua:6: bond: kn must be > 0 (got -1)"));
  r = run_lua(std::string(kLuaHead) + "w:bond{ a = a, b = b, kn = 1e9, ks = 1e9, kind = 'glue' }\n");
  CHECK_THAT(r.out, Catch::Contains("script.lua:6: bond: kind must be \"parallel\" or \"contact\" (got \"glue\")"));
  r = run_lua(std::string(kLuaHead) +
              "w:bond_all{ kn = 1e9, ks = 1e9, balls = { a, c } }\nassert(w.bonds == 0)\n"
              "assert(w:bond_all{ kn = 1e9, ks = 1e9, balls = w:balls() } == 1)\nprint('ok')\n");
  CHECK_THAT(r.out, Catch::Contains("ok"));
}
