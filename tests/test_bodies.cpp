// Rigid bodies: the torque-free checks of VALIDATION.md §6 (Landau & Lifshitz §37), the order of
// the integrator, principal axes and bad inertia tensors.
#include <catch2/catch.hpp>
#include <cmath>
#include <random>
#include <vector>

#include "checks.hpp"
#include "engine/core/error.hpp"
#include "engine/dynamics/rigid_body.hpp"

using namespace scree;
using scree::test::check_abs;
using scree::test::check_below;

namespace {

// Euler's torque-free equations, integrated by classical RK4 at a step small enough (1e-4 s,
// error ~1e-14) to stand in for the Jacobi-elliptic solution at the checkpoints
Vec3 euler_rhs(const Vec3& w, const Vec3& I) {
  return Vec3((I[1] - I[2]) * w[1] * w[2] / I[0], (I[2] - I[0]) * w[2] * w[0] / I[1], (I[0] - I[1]) * w[0] * w[1] / I[2]);
}
Vec3 reference_spin(Vec3 w, const Vec3& I, double t) {
  const double h = 1e-4;
  const auto n = static_cast<long>(std::llround(t / h));
  for (long i = 0; i < n; ++i) {
    const Vec3 k1 = euler_rhs(w, I), k2 = euler_rhs(w + 0.5 * h * k1, I), k3 = euler_rhs(w + 0.5 * h * k2, I), k4 = euler_rhs(w + h * k3, I);
    w += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
  }
  return w;
}

struct Run {
  std::vector<double> t;
  std::vector<Vec3> w;  // principal frame
  double max_energy_error = 0;
  double final_L_drift = 0;
};

Run spin_free(const Vec3& I, const Vec3& w0, double dt, double t_end, const Quat& frame = Quat::Identity()) {
  RigidBody b(1.0, Mat3(I.asDiagonal()), Vec3::Zero(), frame);
  b.set_spin(frame * w0);
  const double e0 = b.kinetic_energy();
  const Vec3 l0 = b.angular_momentum();
  Run r;
  const auto n = static_cast<long>(std::llround(t_end / dt));
  for (long i = 1; i <= n; ++i) {
    b.clear_loads();
    b.first_half(dt, Vec3::Zero());
    b.second_half(dt, Vec3::Zero());
    r.t.push_back(static_cast<double>(i) * dt);
    r.w.push_back(b.spin_principal());
    r.max_energy_error = std::max(r.max_energy_error, std::abs(b.kinetic_energy() - e0));
  }
  r.final_L_drift = (b.angular_momentum() - l0).norm();
  return r;
}

Vec3 at(const Run& r, double t) {
  std::size_t best = 0;
  for (std::size_t i = 0; i < r.t.size(); ++i)
    if (std::abs(r.t[i] - t) < std::abs(r.t[best] - t)) best = i;
  return r.w[best];
}

}  // namespace

TEST_CASE("torque-free body, case A (intermediate axis): the torque-free gates", "[bodies]") {
  const Vec3 I(1, 2, 3), w0(0.01, 1.0, 0.01);
  const double dt = 1e-3;
  const Run r = spin_free(I, w0, dt, 52);
  // omega at 10/25/50 s within 1e-5/1e-5/2e-5 of the exact solution
  const std::string c = "body §6 case A";
  check_below(c, "|w - w_exact| at 10 s, dt 1e-3", (at(r, 10) - reference_spin(w0, I, 10)).norm(), 1e-5);
  check_below(c, "|w - w_exact| at 25 s", (at(r, 25) - reference_spin(w0, I, 25)).norm(), 1e-5);
  check_below(c, "|w - w_exact| at 50 s", (at(r, 50) - reference_spin(w0, I, 50)).norm(), 2e-5);
  check_below(c, "max |E - E0|, J", r.max_energy_error, 1e-6);
  // the flip: omega_2 changes sign at t = 10.916 s, then every T/2 = 19.5529 s (T = 39.105734 s)
  std::vector<double> flips;
  for (std::size_t i = 1; i < r.w.size(); ++i)
    if ((r.w[i - 1][1] > 0) != (r.w[i][1] > 0)) flips.push_back(r.t[i] - dt * r.w[i][1] / (r.w[i][1] - r.w[i - 1][1]));
  REQUIRE(flips.size() >= 3);
  check_abs(c, "first sign change of w2, s", flips[0], 10.916, 2e-3);
  check_abs(c, "second minus first, s (T/2)", flips[1] - flips[0], 39.105734 / 2, 2e-3);
  check_abs(c, "third minus second, s (T/2)", flips[2] - flips[1], 39.105734 / 2, 2e-3);
  double m1 = 0, m3 = 0;
  for (const Vec3& w : r.w) {
    m1 = std::max(m1, std::abs(w[0]));
    m3 = std::max(m3, std::abs(w[2]));
  }
  check_abs(c, "max |w1|, rad/s", m1, 1.00005, 1e-4);
  check_abs(c, "max |w3|, rad/s", m3, 0.57744, 1e-4);
}

TEST_CASE("torque-free body, cases B and C", "[bodies]") {
  SECTION("B: period 14.940779 s, max |w2| = sqrt(3)/2") {
    const Run r = spin_free(Vec3(1, 2, 3), Vec3(1, 0, 0.5), 1e-3, 40);
    std::vector<double> ups;  // upward zero crossings of omega_2
    double m2 = 0;
    for (std::size_t i = 1; i < r.w.size(); ++i) {
      m2 = std::max(m2, std::abs(r.w[i][1]));
      if (r.w[i - 1][1] <= 0 && r.w[i][1] > 0) ups.push_back(r.t[i]);
    }
    REQUIRE(ups.size() >= 2);
    check_abs("body §6 case B", "period of w, s", ups[1] - ups[0], 14.940779, 3e-3);
    check_abs("body §6 case B", "max |w2|, rad/s", m2, std::sqrt(3.0) / 2, 1e-5);
  }
  SECTION("C: near the axis of the largest moment, stable") {
    const Run r = spin_free(Vec3(1, 2, 3), Vec3(0.01, 0.01, 1), 1e-3, 50);
    for (const Vec3& w : r.w) {
      REQUIRE(std::abs(w[0]) <= 0.014142 + 1e-6);
      REQUIRE(std::abs(w[1]) <= 0.014142 + 1e-6);
      REQUIRE(w[2] >= 0.999983 - 1e-6);
    }
  }
}

TEST_CASE("symmetric top: omega_perp turns at (I3 - I1) w3 / I1 in the body frame", "[bodies]") {
  // I = (1, 1, 2), w0 = (1, 0, 2): Omega = 2 rad/s, so w1 = cos(2 t), w2 = sin(2 t), w3 = 2
  const Run r = spin_free(Vec3(1, 1, 2), Vec3(1, 0, 2), 1e-3, 5);
  double worst = 0;
  for (std::size_t i = 0; i < r.t.size(); ++i) {
    const double t = r.t[i];
    worst = std::max(worst, (r.w[i] - Vec3(std::cos(2 * t), std::sin(2 * t), 2)).norm());
  }
  // second-order phase error: about Omega^3 dt^2 t / 12-ish, well under 1e-5 here
  check_below("body §6 symmetric top", "max |w - (cos 2t, sin 2t, 2)| over 5 s", worst, 1e-5);
}

TEST_CASE("the rotation integrator is second order", "[bodies]") {
  const Vec3 I(1, 2, 3), w0(1, 0, 0.5);
  const Vec3 ref = reference_spin(w0, I, 10);
  double err[3], drift[3];
  const double dts[3] = {4e-3, 2e-3, 1e-3};
  for (int k = 0; k < 3; ++k) {
    const Run r = spin_free(I, w0, dts[k], 10);
    err[k] = (r.w.back() - ref).norm();
    drift[k] = r.final_L_drift;
  }
  const double p1 = std::log2(err[0] / err[1]), p2 = std::log2(err[1] / err[2]);
  check_abs("body §6 order", "log2 error ratio, dt 4e-3 -> 2e-3", p1, 2, 0.15);
  check_abs("body §6 order", "log2 error ratio, dt 2e-3 -> 1e-3", p2, 2, 0.15);
  // a body-frame scheme: the world angular momentum drifts, and the drift shrinks like dt^2
  check_abs("body §6 order", "log2 |L_world| drift ratio, 4e-3 -> 2e-3", std::log2(drift[0] / drift[1]), 2, 0.2);
  check_abs("body §6 order", "log2 |L_world| drift ratio, 2e-3 -> 1e-3", std::log2(drift[1] / drift[2]), 2, 0.2);
}

TEST_CASE("principal axes rotated 45 degrees: spin about one of them stays constant", "[bodies]") {
  // the body's reference frame is the world frame; its inertia tensor has principal axes turned
  // 45 degrees about z. Spinning about one principal axis (a non-principal world axis direction
  // of the reference frame) must not nutate: a wrong world<->body transform would.
  const double c = std::sqrt(0.5);
  Mat3 rot;
  rot << c, -c, 0, c, c, 0, 0, 0, 1;
  const Mat3 inertia = rot * Vec3(1, 2, 3).asDiagonal() * rot.transpose();
  RigidBody b(2.0, inertia, Vec3::Zero(), Quat::Identity());
  CHECK(b.moments().isApprox(Vec3(1, 2, 3), 1e-12));
  CHECK((b.inertia_world() - inertia).norm() < 1e-12);
  const Vec3 axis = rot.col(1);  // the middle principal axis, unstable but exactly balanced
  b.set_spin(0.7 * axis);
  for (int i = 0; i < 2000; ++i) {
    b.first_half(1e-3, Vec3::Zero());
    b.second_half(1e-3, Vec3::Zero());
  }
  CHECK((b.spin() - 0.7 * axis).norm() < 1e-9);
  // and a tensor given in a rotated reference frame: the world tensor is R I R^T
  const Quat frame(Eigen::AngleAxisd(0.3, Vec3(1, 2, 3).normalized()));
  RigidBody b2(2.0, inertia, Vec3::Zero(), frame);
  const Mat3 r2 = frame.toRotationMatrix();
  CHECK((b2.inertia_world() - r2 * inertia * r2.transpose()).norm() < 1e-12);
  CHECK(b2.orientation().angularDistance(frame) < 1e-12);
}

TEST_CASE("a steady spin about a principal axis turns the body by w t, with small and large turns per step", "[bodies]") {
  // about a principal axis the spin is constant and the attitude after n steps is a turn of
  // w n dt about it: exact for the integrator but for rounding. A turn per step under 0.01 rad
  // takes the series for sin and cos, a larger one the library's; the quaternion's norm stays 1
  // by its cheap renormalisation, to rounding, over many steps
  const Vec3 axis(0, 0, 1);
  for (const double w : {3.0, 40.0}) {  // dt/2 w = 1.5e-3 and 0.02 rad
    const double dt = 1e-3;
    const int n = 20000;
    RigidBody b(1.0, Mat3(Vec3(1, 2, 3).asDiagonal()), Vec3::Zero(), Quat::Identity());
    b.set_spin(w * axis);
    double worst_norm = 0;
    for (int i = 0; i < n; ++i) {
      b.clear_loads();
      b.first_half(dt, Vec3::Zero());
      b.second_half(dt, Vec3::Zero());
      worst_norm = std::max(worst_norm, std::abs(b.principal_orientation().norm() - 1));
    }
    const double turn = w * n * dt;
    const Quat expect(Eigen::AngleAxisd(std::remainder(turn, 2 * kPi), axis));
    INFO("w = " << w << " rad/s, turn " << turn << " rad");
    // rounding of n steps of a turn of size w dt: ~n * 1e-16 relative to the whole turn
    check_below("steady principal spin", "attitude error, rad", b.orientation().angularDistance(expect), 1e-13 * n);
    check_below("steady principal spin", "| |q| - 1 |", worst_norm, 1e-14);
    CHECK((b.spin() - w * axis).norm() < 1e-12 * w);
  }
}

TEST_CASE("four bodies at once: the single-body first half, lane by lane, whatever the neighbours", "[bodies]") {
  // the clumps' first half runs four bodies in lanes; each lane must give what first_half
  // gives (to rounding: the compiler may fuse a lane's operations differently) and, bit for
  // bit, the same whichever bodies share its group and whichever lane it has, so that grouping
  // cannot make results depend on anything but the body
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  auto make = [&](int k) {
    const Vec3 I(0.5 + 0.1 * k, 1.0 + 0.05 * k, 1.7 - 0.03 * k);
    RigidBody b(1.0 + 0.2 * k, Mat3(I.asDiagonal()), Vec3(u(rng), u(rng), u(rng)), random_orientation(rng));
    b.set_vel(Vec3(u(rng), u(rng), u(rng)));
    b.set_spin(Vec3(u(rng), u(rng), u(rng)) * (k == 3 ? 2000.0 : 30.0));  // body 3 turns > 0.01 rad per step
    b.add_force(Vec3(u(rng), u(rng), u(rng)));
    b.add_torque(Vec3(u(rng), u(rng), u(rng)) * 0.1);
    return b;
  };
  std::vector<RigidBody> ref, grouped, other;
  for (int k = 0; k < 6; ++k) ref.push_back(make(k));
  grouped = ref;
  other = ref;
  const double dt = 2e-5;
  const Vec3 g(0, 0, -9.81);
  for (RigidBody& b : ref) b.first_half(dt, g);
  RigidBody* lanes[4] = {&grouped[0], &grouped[1], &grouped[2], &grouped[3]};
  RigidBody::first_half_4(lanes, 4, dt, g);
  RigidBody* lanes2[2] = {&grouped[4], &grouped[5]};
  RigidBody::first_half_4(lanes2, 2, dt, g);
  // body 1 in another lane, with other neighbours, and alone
  RigidBody* mixed[3] = {&other[5], &other[1], &other[4]};
  RigidBody::first_half_4(mixed, 3, dt, g);
  RigidBody* one[1] = {&other[0]};
  RigidBody::first_half_4(one, 1, dt, g);
  for (std::size_t k = 0; k < ref.size(); ++k) {
    INFO("body " << k);
    CHECK((grouped[k].pos() - ref[k].pos()).norm() <= 1e-15 * (1 + ref[k].pos().norm()));
    CHECK((grouped[k].vel() - ref[k].vel()).norm() <= 1e-15 * (1 + ref[k].vel().norm()));
    CHECK((grouped[k].spin_principal() - ref[k].spin_principal()).norm() <= 1e-14 * ref[k].spin_principal().norm());
    CHECK(grouped[k].principal_orientation().angularDistance(ref[k].principal_orientation()) < 1e-14);
  }
  for (std::size_t k : {std::size_t{0}, std::size_t{1}, std::size_t{4}, std::size_t{5}}) {
    INFO("body " << k << " in another group");
    CHECK(other[k].pos() == grouped[k].pos());
    CHECK(other[k].spin_principal() == grouped[k].spin_principal());
    CHECK(other[k].principal_orientation().coeffs() == grouped[k].principal_orientation().coeffs());
  }
}

TEST_CASE("a body under gravity and a constant torque", "[bodies]") {
  // free fall is exact with velocity Verlet; a constant world torque about a principal axis
  // spins the body up at M / I
  RigidBody b(3.0, Mat3(Vec3(0.5, 0.5, 0.5).asDiagonal()), Vec3(0, 0, 1), Quat::Identity());
  const Vec3 g(0, 0, -9.81);
  const double dt = 1e-3;
  for (int i = 0; i < 1000; ++i) {
    b.clear_loads();
    b.add_torque(Vec3(0, 0, 0.2));
    b.first_half(dt, g);
    b.clear_loads();
    b.add_torque(Vec3(0, 0, 0.2));
    b.second_half(dt, g);
  }
  CHECK(b.pos().z() == Approx(1 - 0.5 * 9.81).epsilon(1e-12));
  CHECK(b.vel().z() == Approx(-9.81).epsilon(1e-12));
  CHECK(b.spin().z() == Approx(0.4).epsilon(1e-12));
  // the turned angle 0.5 (M/I) t^2 = 0.2 rad
  const double angle = 2 * std::atan2(b.orientation().z(), b.orientation().w());
  CHECK(angle == Approx(0.2).epsilon(1e-6));
}

TEST_CASE("locks keep a body in its plane", "[bodies]") {
  RigidBody b(1.0, Mat3(Vec3(1, 2, 3).asDiagonal()), Vec3::Zero(), Quat::Identity());
  Locks l;
  l.move[1] = true;
  l.turn[0] = true;
  l.turn[2] = true;
  b.set_locks(l);
  b.set_vel(Vec3(1, 1, 1));
  b.set_spin(Vec3(1, 1, 1));
  CHECK(b.vel().isApprox(Vec3(1, 0, 1)));
  CHECK(b.spin().isApprox(Vec3(0, 1, 0)));
  for (int i = 0; i < 100; ++i) {
    b.clear_loads();
    b.add_force_at(Vec3(0, 5, 0), Vec3(1, 0, 0));  // pushes along y, would yaw it
    b.first_half(1e-3, Vec3::Zero());
    b.second_half(1e-3, Vec3::Zero());
  }
  CHECK(b.pos().y() == 0);
  CHECK(std::abs(b.spin().x()) < 1e-15);
  CHECK(std::abs(b.spin().z()) < 1e-15);
}

TEST_CASE("bad mass and inertia are named", "[bodies]") {
  const Mat3 good = Vec3(1, 2, 3).asDiagonal();
  CHECK_THROWS_WITH(RigidBody(0.0, good, Vec3::Zero(), Quat::Identity()), Catch::Contains("mass must be > 0"));
  Mat3 asym = good;
  asym(0, 1) = 0.5;
  CHECK_THROWS_WITH(RigidBody(1.0, asym, Vec3::Zero(), Quat::Identity()), Catch::Contains("not symmetric") && Catch::Contains("(1,2)"));
  Mat3 indefinite = good;
  indefinite(0, 0) = -1;
  CHECK_THROWS_WITH(RigidBody(1.0, indefinite, Vec3::Zero(), Quat::Identity()), Catch::Contains("not positive definite"));
}
