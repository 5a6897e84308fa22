#pragma once
// A free rigid body: Newton for the centre of mass, Euler's equations in principal axes for the
// rotation (thesis §3.1). Shared by walled bodies (the bucket) and, later, clumps; it knows
// nothing of walls or contacts: callers add forces and torques, then integrate.
//
// The step is second order as a whole and splits like the balls' velocity Verlet:
//   first_half:  v += h/2 F/m;  x += h v;
//                w_half = w + h/2 I^-1 (M - w_half x I w_half)     (implicit: backward Euler)
//                q <- q (x) exp(h/2 w_half)                         (thesis eq. 3.1.9, Els 2003)
//   (forces and torques at the new pose)
//   second_half: v += h/2 F/m;
//                w = w_half + h/2 I^-1 (M - w_half x I w_half)     (explicit: forward Euler)
// The two half steps of the angular velocity compose to the implicit midpoint rule, which keeps
// the kinetic energy and |L| of a torque-free body exactly (both are quadratic invariants), and
// the quaternion turns with the mid-step angular velocity, which makes the attitude second order.
// The thesis's explicit Euler update (eq. 3.1.6) is first order.
#include <array>
#include <cstdint>
#include <random>
#include <string>

#include "engine/core/types.hpp"

namespace scree {

/// Degrees of freedom that can be locked, in the world frame.
struct Locks {
  std::array<bool, 3> move{false, false, false};  ///< no translation along world x, y, z
  std::array<bool, 3> turn{false, false, false};  ///< no rotation about world x (roll), y (pitch), z (yaw)
  bool any() const { return move[0] || move[1] || move[2] || turn[0] || turn[1] || turn[2]; }
};

/// The result of diagonalising an inertia tensor.
struct PrincipalAxes {
  Vec3 moments = Vec3::Zero();   ///< principal moments, ascending, kg m^2
  Quat axes = Quat::Identity();  ///< principal frame -> the frame the tensor was given in
};

/// An orientation drawn uniformly over all rotations (Shoemake's method), from `rng`.
Quat random_orientation(std::mt19937_64& rng);

/// Principal moments and axes of a symmetric positive-definite tensor. Throws scree::Error
/// (prefixed by `what`) when it is not symmetric or not positive definite.
PrincipalAxes principal_axes(const Mat3& inertia, const char* what);

class RigidBody {
 public:
  RigidBody() = default;
  /// `inertia` is about the centre of mass, in the body's reference frame, whose orientation in
  /// the world is `frame` (reference -> world). Throws scree::Error for bad mass or inertia.
  RigidBody(double mass, const Mat3& inertia, const Vec3& pos, const Quat& frame);

  void first_half(double dt, const Vec3& gravity);
  /// first_half of `n` (1 to 4) bodies at once, one lane each: the same arithmetic as
  /// first_half, lane by lane, so that the independent chains of four bodies overlap (the
  /// scalar step is bound by its chain's latency). A lane's result depends only on its body.
  /// The bodies must have no locks.
  static void first_half_4(RigidBody* const* bodies, int n, double dt, const Vec3& gravity);
  void second_half(double dt, const Vec3& gravity);
  /// The same, given the rotation matrix of principal_orientation() (saves turning it again).
  void second_half(double dt, const Vec3& gravity, const Mat3& rotation);

  double mass() const { return mass_; }
  const Vec3& moments() const { return moments_; }
  /// Inertia tensor about the centre of mass in the world frame.
  Mat3 inertia_world() const;
  const Vec3& pos() const { return pos_; }
  const Vec3& vel() const { return vel_; }
  /// Angular velocity, world frame.
  Vec3 spin() const { return q_ * omega_; }
  /// Angular velocity in principal axes.
  const Vec3& spin_principal() const { return omega_; }
  /// Angular momentum, world frame.
  Vec3 angular_momentum() const { return q_ * Vec3(moments_.cwiseProduct(omega_)); }
  /// Orientation of the principal frame (principal -> world).
  const Quat& principal_orientation() const { return q_; }
  /// Orientation of the reference frame (reference -> world).
  Quat orientation() const { return q_ * axes_.conjugate(); }
  /// The principal axes in the reference frame (principal -> reference).
  const Quat& axes() const { return axes_; }
  double kinetic_energy() const { return 0.5 * mass_ * vel_.squaredNorm() + 0.5 * omega_.dot(moments_.cwiseProduct(omega_)); }

  void set_pos(const Vec3& p) { pos_ = p; }
  void set_vel(const Vec3& v);
  void set_spin(const Vec3& w_world);
  void set_orientation(const Quat& frame);
  void set_locks(const Locks& l);
  const Locks& locks() const { return locks_; }
  /// What is wrong with a body read back byte for byte (a lock byte other than 0 or 1, a mass or
  /// moment not finite and > 0, a non-unit orientation, a non-finite state) as "FIELD = VALUE is
  /// out of range: RULE", or empty.
  std::string check() const;

  /// Forces and torques (world frame, torque about the centre of mass) for the current pose.
  void clear_loads() {
    force_.setZero();
    torque_.setZero();
  }
  void add_force(const Vec3& f) { force_ += f; }
  void add_force_at(const Vec3& f, const Vec3& point) {
    force_ += f;
    torque_ += (point - pos_).cross(f);
  }
  void add_torque(const Vec3& t) { torque_ += t; }
  const Vec3& force() const { return force_; }
  const Vec3& torque() const { return torque_; }

 private:
  Vec3 euler_rhs(const Vec3& w, const Vec3& m_body) const;
  void lock_velocities();

  double mass_ = 1;
  Vec3 moments_ = Vec3::Ones();
  Quat axes_ = Quat::Identity();  // principal -> reference
  Vec3 pos_ = Vec3::Zero(), vel_ = Vec3::Zero();
  Quat q_ = Quat::Identity();  // principal -> world
  Vec3 omega_ = Vec3::Zero();  // principal frame
  Vec3 force_ = Vec3::Zero(), torque_ = Vec3::Zero();
  Locks locks_;
  std::uint8_t unused_[2] = {};  // explicit padding: checkpoints and the state hash read every byte
};

}  // namespace scree
