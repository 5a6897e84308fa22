#include "engine/dynamics/rigid_body.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>
#include <utility>

#include "engine/core/error.hpp"
#include "engine/core/log.hpp"

namespace scree {

Quat random_orientation(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0, 1);
  const double u1 = u(rng), u2 = u(rng), u3 = u(rng);
  return Quat(std::sqrt(u1) * std::cos(2 * kPi * u3), std::sqrt(1 - u1) * std::sin(2 * kPi * u2), std::sqrt(1 - u1) * std::cos(2 * kPi * u2),
              std::sqrt(u1) * std::sin(2 * kPi * u3));
}

PrincipalAxes principal_axes(const Mat3& inertia, const char* what) {
  if (!inertia.allFinite()) throw Error(strf("%s: the inertia tensor has a non-finite entry", what));
  const double scale = inertia.cwiseAbs().maxCoeff();
  if (!(scale > 0)) throw Error(strf("%s: the inertia tensor is zero", what));
  const double asym = (inertia - inertia.transpose()).cwiseAbs().maxCoeff();
  if (asym > 1e-9 * scale) {
    int r = 0, c = 1;
    (inertia - inertia.transpose()).cwiseAbs().maxCoeff(&r, &c);
    if (r > c) std::swap(r, c);  // name the upper entry first
    throw Error(strf("%s: the inertia tensor is not symmetric: entry (%d,%d) = %g but (%d,%d) = %g", what, r + 1, c + 1, inertia(r, c), c + 1, r + 1,
                     inertia(c, r)));
  }
  Eigen::SelfAdjointEigenSolver<Mat3> es(0.5 * (inertia + inertia.transpose()));
  const Vec3 ev = es.eigenvalues();
  if (!(ev[0] > 1e-12 * scale))
    throw Error(strf("%s: the inertia tensor is not positive definite: its principal moments are %g, %g, %g kg m^2", what, ev[0], ev[1], ev[2]));
  Mat3 v = es.eigenvectors();
  if (v.determinant() < 0) v.col(2) = -v.col(2);  // a proper rotation
  PrincipalAxes p;
  p.moments = ev;
  p.axes = Quat(v).normalized();
  return p;
}

RigidBody::RigidBody(double mass, const Mat3& inertia, const Vec3& pos, const Quat& frame) : mass_(mass), pos_(pos) {
  if (!(mass > 0) || !std::isfinite(mass)) throw Error(strf("body: mass must be > 0 (got %g)", mass));
  const PrincipalAxes p = principal_axes(inertia, "body");
  moments_ = p.moments;
  axes_ = p.axes;
  set_orientation(frame);
}

Mat3 RigidBody::inertia_world() const {
  const Mat3 r = q_.toRotationMatrix();
  return r * moments_.asDiagonal() * r.transpose();
}

void RigidBody::set_vel(const Vec3& v) {
  vel_ = v;
  lock_velocities();
}

void RigidBody::set_spin(const Vec3& w_world) {
  omega_ = q_.conjugate() * w_world;
  lock_velocities();
}

void RigidBody::set_orientation(const Quat& frame) { q_ = (frame.normalized() * axes_).normalized(); }

void RigidBody::set_locks(const Locks& l) {
  locks_ = l;
  lock_velocities();
}

void RigidBody::lock_velocities() {
  if (!locks_.any()) return;
  for (int c = 0; c < 3; ++c)
    if (locks_.move[static_cast<std::size_t>(c)]) vel_[c] = 0;
  if (locks_.turn[0] || locks_.turn[1] || locks_.turn[2]) {
    Vec3 w = q_ * omega_;
    for (int c = 0; c < 3; ++c)
      if (locks_.turn[static_cast<std::size_t>(c)]) w[c] = 0;
    omega_ = q_.conjugate() * w;
  }
}

// Euler's equations in principal axes (thesis eq. 3.1.4): I dw/dt = M - w x (I w)
Vec3 RigidBody::euler_rhs(const Vec3& w, const Vec3& m_body) const { return (m_body - w.cross(moments_.cwiseProduct(w))).cwiseQuotient(moments_); }

namespace {

// the quaternion update with the mid-step angular velocity w (principal frame) over the step
// 2h (thesis eq. 3.1.9): q <- q (x) (cos a, sin a w/|w|), a = |w| h
void turn(Quat& q, const Vec3& w, double h) {
  const double a2 = w.squaredNorm() * h * h;
  if (!(a2 > 0)) return;
  double c, s;  // cos a and sin(a) / |w| = h sin(a) / a
  if (a2 < 1e-4) {
    // a < 0.01 (every step of a stable run: the time step keeps a far smaller): the series to
    // a^8, whose first term left out (a^10 / 10!) is below 1e-26, far under rounding
    c = 1 + a2 * (-1.0 / 2 + a2 * (1.0 / 24 + a2 * (-1.0 / 720 + a2 * (1.0 / 40320))));
    s = h * (1 + a2 * (-1.0 / 6 + a2 * (1.0 / 120 + a2 * (-1.0 / 5040 + a2 * (1.0 / 362880)))));
  } else {
    const double a = std::sqrt(a2);
    c = std::cos(a);
    s = std::sin(a) / w.norm();
  }
  const Quat t = q * Quat(c, s * w.x(), s * w.y(), s * w.z());
  // |t| differs from 1 by rounding only (both factors are unit): one Newton step for 1/|t|,
  // (3 - |t|^2) / 2, leaves an error of the order of that difference squared
  q.coeffs() = t.coeffs() * (1.5 - 0.5 * t.squaredNorm());
}

}  // namespace

void RigidBody::first_half(double dt, const Vec3& gravity) {
  const double h = 0.5 * dt;
  vel_ += h * (force_ / mass_ + gravity);
  lock_velocities();
  pos_ += dt * vel_;
  // backward Euler half step of the angular velocity, by fixed-point iteration (contracts while
  // h |w| is small against 1, which the time step guarantees by far)
  const Vec3 m_body = q_.conjugate() * torque_;
  // in plain doubles: the loop is a chain of dependent operations, and Eigen's 3-vectors would
  // go through memory between the passes
  const double I0 = moments_.x(), I1 = moments_.y(), I2 = moments_.z();
  const double i0 = 1 / I0, i1 = 1 / I1, i2 = 1 / I2;
  const double m0 = m_body.x(), m1 = m_body.y(), m2 = m_body.z();
  const double a0 = omega_.x(), a1 = omega_.y(), a2w = omega_.z();  // w0, the spin at the start
  // w0 + h I^-1 (M - v x I v)
  auto pass = [&](double v0, double v1, double v2, double& o0, double& o1, double& o2) {
    const double l0 = I0 * v0, l1 = I1 * v1, l2 = I2 * v2;
    o0 = a0 + h * ((m0 - (v1 * l2 - v2 * l1)) * i0);
    o1 = a1 + h * ((m1 - (v2 * l0 - v0 * l2)) * i1);
    o2 = a2w + h * ((m2 - (v0 * l1 - v1 * l0)) * i2);
  };
  double w0, w1, w2;
  pass(a0, a1, a2w, w0, w1, w2);
  // the map is a contraction of constant c <= 2 h |w| I_max / I_min (the derivative of w x Iw
  // is at most 2 |w| I_max, I^-1 at most 1 / I_min; |w| with a margin for the iterates), so the
  // error of an iterate is at most c / (1 - c) times its change: stop once that is within a
  // few ulps of w. Each pass shrinks the error by c, so a few passes reach rounding; stop there,
  // not at a bound rounding may never meet
  const double spread = 2.2 * h * std::max({I0, I1, I2}) / std::min({I0, I1, I2});
  for (int it = 0; it < 50; ++it) {
    double n0, n1, n2;
    pass(w0, w1, w2, n0, n1, n2);
    const double d0 = n0 - w0, d1 = n1 - w1, d2 = n2 - w2;
    const double change = d0 * d0 + d1 * d1 + d2 * d2;
    w0 = n0;
    w1 = n1;
    w2 = n2;
    const double ww = w0 * w0 + w1 * w1 + w2 * w2, c2 = spread * spread * ww;
    // c < 1/2: error <= 2 c change; otherwise the change itself must reach rounding
    const double gain = c2 < 0.25 ? 4 * c2 : 1.0;
    if (change * gain <= 1e-30 * ww) break;
  }
  const Vec3 w(w0, w1, w2);
  omega_ = w;
  lock_velocities();
  turn(q_, omega_, h);
}

void RigidBody::first_half_4(RigidBody* const* bodies, int n, double dt, const Vec3& gravity) {
  constexpr int L = 4;
  const double h = 0.5 * dt;
  // the lanes past n repeat the first body and are never written back
  RigidBody* b[L];
  for (int l = 0; l < L; ++l) b[l] = bodies[l < n ? l : 0];
  // the translation, as first_half's
  for (int l = 0; l < L && l < n; ++l) {
    RigidBody& r = *b[l];
    r.vel_ += h * (r.force_ / r.mass_ + gravity);
    r.pos_ += dt * r.vel_;
  }
  double I0[L], I1[L], I2[L], i0[L], i1[L], i2[L], m0[L], m1[L], m2[L], a0[L], a1[L], a2[L], spread[L];
  for (int l = 0; l < L; ++l) {
    const RigidBody& r = *b[l];
    const Vec3 m_body = r.q_.conjugate() * r.torque_;
    I0[l] = r.moments_.x();
    I1[l] = r.moments_.y();
    I2[l] = r.moments_.z();
    m0[l] = m_body.x();
    m1[l] = m_body.y();
    m2[l] = m_body.z();
    a0[l] = r.omega_.x();
    a1[l] = r.omega_.y();
    a2[l] = r.omega_.z();
  }
  for (int l = 0; l < L; ++l) {
    i0[l] = 1 / I0[l];
    i1[l] = 1 / I1[l];
    i2[l] = 1 / I2[l];
    spread[l] = 2.2 * h * std::max({I0[l], I1[l], I2[l]}) / std::min({I0[l], I1[l], I2[l]});
  }
  // the passes of first_half's fixed-point iteration, lane by lane; a lane that has met its
  // stopping rule keeps its value while the others go on
  double w0[L], w1[L], w2[L], n0[L], n1[L], n2[L];
  auto pass = [&](const double* v0, const double* v1, const double* v2) {
    for (int l = 0; l < L; ++l) {
      const double l0 = I0[l] * v0[l], l1 = I1[l] * v1[l], l2 = I2[l] * v2[l];
      n0[l] = a0[l] + h * ((m0[l] - (v1[l] * l2 - v2[l] * l1)) * i0[l]);
      n1[l] = a1[l] + h * ((m1[l] - (v2[l] * l0 - v0[l] * l2)) * i1[l]);
      n2[l] = a2[l] + h * ((m2[l] - (v0[l] * l1 - v1[l] * l0)) * i2[l]);
    }
  };
  pass(a0, a1, a2);
  bool done[L];
  for (int l = 0; l < L; ++l) {
    w0[l] = n0[l];
    w1[l] = n1[l];
    w2[l] = n2[l];
    done[l] = l >= n;
  }
  for (int it = 0; it < 50; ++it) {
    pass(w0, w1, w2);
    bool all = true;
    for (int l = 0; l < L; ++l) {
      if (done[l]) continue;
      const double d0 = n0[l] - w0[l], d1 = n1[l] - w1[l], d2 = n2[l] - w2[l];
      const double change = d0 * d0 + d1 * d1 + d2 * d2;
      w0[l] = n0[l];
      w1[l] = n1[l];
      w2[l] = n2[l];
      const double ww = w0[l] * w0[l] + w1[l] * w1[l] + w2[l] * w2[l], c2 = spread[l] * spread[l] * ww;
      const double gain = c2 < 0.25 ? 4 * c2 : 1.0;
      done[l] = change * gain <= 1e-30 * ww;
      all = all && done[l];
    }
    if (all) break;
  }
  // the quaternion's turn, as first_half's
  for (int l = 0; l < L && l < n; ++l) {
    RigidBody& r = *b[l];
    r.omega_ = Vec3(w0[l], w1[l], w2[l]);
    turn(r.q_, r.omega_, h);
  }
}

void RigidBody::second_half(double dt, const Vec3& gravity) { second_half(dt, gravity, q_.toRotationMatrix()); }

void RigidBody::second_half(double dt, const Vec3& gravity, const Mat3& rotation) {
  const double h = 0.5 * dt;
  vel_ += h * (force_ / mass_ + gravity);
  const Vec3 m_body = rotation.transpose() * torque_;
  omega_ += h * euler_rhs(omega_, m_body);
  lock_velocities();
}

}  // namespace scree

namespace scree {

std::string RigidBody::check() const {
  // the lock flags are bools read byte for byte: anything but 0 or 1 is not a bool
  unsigned char flags[sizeof(Locks)];
  std::memcpy(flags, &locks_, sizeof flags);
  for (std::size_t k = 0; k < sizeof flags; ++k)
    if (flags[k] > 1) return strf("locks byte %zu = %u is out of range: a flag is 0 or 1", k, flags[k]);
  if (!(mass_ > 0) || !std::isfinite(mass_)) return strf("mass = %g is out of range: it must be finite and > 0", mass_);
  if (!(moments_.minCoeff() > 0) || !moments_.allFinite())
    return strf("moments = (%g, %g, %g) is out of range: each must be finite and > 0", moments_.x(), moments_.y(), moments_.z());
  if (!(std::abs(q_.norm() - 1) < 1e-3) || !(std::abs(axes_.norm() - 1) < 1e-3))
    return strf("orientation |q| = %g, axes |q| = %g is out of range: both must be unit quaternions", q_.norm(), axes_.norm());
  for (const auto& [name, v] : {std::pair{"pos", &pos_}, {"vel", &vel_}, {"spin", &omega_}, {"force", &force_}, {"torque", &torque_}})
    if (!v->allFinite()) return strf("%s = (%g, %g, %g) is out of range: every component must be finite", name, v->x(), v->y(), v->z());
  return "";
}

}  // namespace scree
