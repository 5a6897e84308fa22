#pragma once
// The contact frame a model sees, the history it keeps, and what it returns.
#include <cmath>

#include "engine/contact/lanes.hpp"
#include "engine/core/types.hpp"
#include "engine/state/materials.hpp"

namespace scree {

/// Geometry and kinematics of one contact, from body i's side (n points from j to i).
struct ContactFrame {
  Vec3 n;          ///< unit normal, from j towards i
  double overlap;  ///< > 0 in contact, m
  double vn;       ///< normal relative velocity (vi - vj).n, < 0 approaching, m/s
  Vec3 vt;         ///< tangential relative velocity of the contact point, m/s
  double r_eff;    ///< effective radius, m
  double m_eff;    ///< effective mass, kg
  double dt;       ///< time step, s
};

/// Per-contact history, kept between steps and reset on separation.
struct ContactHistory {
  /// The tangential spring's state on i, world frame, as the model keeps it: its force in N
  /// (linear, walton_braun) or its displacement xi in m (hertz_mindlin, F = -kt xi).
  Vec3 shear = Vec3::Zero();
};

/// Extra per-contact history of walton_braun, kept only while some pair uses it.
struct ContactAux {
  double dmax = 0;  ///< largest overlap so far, m
  double turn = 0;  ///< tangential force at the last reversal (F's of thesis eq. 2.3.13), N, signed along the force
};

/// What a model returns for one contact.
struct ContactResult {
  Vec3 force = Vec3::Zero();  ///< total force on i, N
  Vec3 ft = Vec3::Zero();     ///< its tangential part (for the torque), N
  double normal = 0;          ///< magnitude of the normal force, N (for the unbalanced-force ratio)
  double strain = 0;          ///< stored elastic energy, J
  double damping_work = 0;    ///< energy the dashpots dissipated this step, J
  double friction_work = 0;   ///< energy slip dissipated this step, J
};

/// A tangential history vector turned into the current contact plane (normal n), keeping its
/// length: the contact frame rotates between steps, the stored spring must follow it.
inline Vec3 rotate_into_plane(const Vec3& v, const Vec3& n) {
  const double old2 = v.squaredNorm();
  if (!(old2 > 0)) return v;
  Vec3 w = v - v.dot(n) * n;
  const double new2 = w.squaredNorm();
  if (new2 > 0) w *= std::sqrt(old2 / new2);
  return w;
}

// ---- between the one-contact types above and the lane-generic ones of lanes.hpp

inline V3<double> to_v3(const Vec3& v) { return {v.x(), v.y(), v.z()}; }
inline Vec3 from_v3(const V3<double>& v) { return {v.x, v.y, v.z}; }
inline FrameOf<double> frame_of(const ContactFrame& f) { return {to_v3(f.n), f.overlap, f.vn, to_v3(f.vt), f.r_eff, f.m_eff, f.dt}; }
inline ParamsOf<double> params_of(const PairParams& p) {
  return {p.kn, p.ks, p.mu, p.zeta_n, p.zeta_s, p.e_star, p.g_star, p.beta, p.clip_normal ? 1.0 : 0.0};
}
inline ContactResult result_from(const ResultOf<double>& r) {
  ContactResult c;
  c.force = from_v3(r.force);
  c.ft = from_v3(r.ft);
  c.normal = r.normal;
  c.strain = r.strain;
  c.damping_work = r.damping_work;
  c.friction_work = r.friction_work;
  return c;
}

}  // namespace scree
