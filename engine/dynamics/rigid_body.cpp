#include "engine/dynamics/rigid_body.hpp"

#include <Eigen/Eigenvalues>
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

void RigidBody::first_half(double dt, const Vec3& gravity) {
  const double h = 0.5 * dt;
  vel_ += h * (force_ / mass_ + gravity);
  lock_velocities();
  pos_ += dt * vel_;
  // backward Euler half step of the angular velocity, by fixed-point iteration (contracts while
  // h |w| is small against 1, which the time step guarantees by far)
  const Vec3 m_body = q_.conjugate() * torque_;
  const Vec3 w0 = omega_;
  const Vec3 inv = moments_.cwiseInverse();
  auto rhs = [&](const Vec3& v) { return Vec3((m_body - v.cross(moments_.cwiseProduct(v))).cwiseProduct(inv)); };
  Vec3 w = w0 + h * rhs(w0);
  // each pass shrinks the error by about h |w| (I_max / I_min): a few passes reach rounding;
  // stop there (a change within a few ulps of w), not at a bound rounding may never meet
  for (int it = 0; it < 50; ++it) {
    const Vec3 next = w0 + h * rhs(w);
    const double change = (next - w).squaredNorm();
    w = next;
    if (change <= 1e-30 * w.squaredNorm()) break;
  }
  omega_ = w;
  lock_velocities();
  // quaternion update with the mid-step angular velocity (thesis eq. 3.1.9): q <- q (x) (cos a, sin a w/|w|), a = |w| dt/2
  const double a2 = omega_.squaredNorm() * h * h;
  if (a2 > 0) {
    double c, s;  // cos a and sin(a) / |w| = h sin(a) / a
    if (a2 < 1e-4) {
      // a < 0.01 (every step of a stable run: the time step keeps a far smaller): the series to
      // a^8, whose first term left out (a^10 / 10!) is below 1e-26, far under rounding
      c = 1 + a2 * (-1.0 / 2 + a2 * (1.0 / 24 + a2 * (-1.0 / 720 + a2 * (1.0 / 40320))));
      s = h * (1 + a2 * (-1.0 / 6 + a2 * (1.0 / 120 + a2 * (-1.0 / 5040 + a2 * (1.0 / 362880)))));
    } else {
      const double a = std::sqrt(a2);
      c = std::cos(a);
      s = std::sin(a) / omega_.norm();
    }
    const Quat t = q_ * Quat(c, s * omega_.x(), s * omega_.y(), s * omega_.z());
    // |t| differs from 1 by rounding only (both factors are unit): one Newton step for 1/|t|,
    // (3 - |t|^2) / 2, leaves an error of the order of that difference squared
    const double n2 = t.squaredNorm();
    q_.coeffs() = t.coeffs() * (1.5 - 0.5 * n2);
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
