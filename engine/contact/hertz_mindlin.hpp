#pragma once
// Hertz-Mindlin (thesis eqs. 2.3.5-2.3.7 with the effective quantities of VALIDATION.md §0):
// Hertz normal force (4/3) E* sqrt(R*) d^(3/2), Mindlin no-slip tangential stiffness
// 8 G* sqrt(R* d) acting on the accumulated tangential displacement, Coulomb slip, and the
// nonlinear dashpot c = 2 sqrt(5/6) |beta| sqrt(S m*) (the EDEM/LIGGGHTS form), which gives the
// set restitution at every impact speed when the contact ends at zero overlap.
#include <algorithm>
#include <cmath>

#include "engine/contact/frame.hpp"

namespace scree {

/// Force on body i from the Hertz-Mindlin model. The history holds the tangential displacement.
[[gnu::always_inline]] inline ContactResult hertz_mindlin_force(const ContactFrame& f, const PairParams& p, ContactHistory& h) {
  ContactResult r;
  const double a = std::sqrt(f.r_eff * f.overlap);  // contact radius
  const double sn = 2.0 * p.e_star * a;             // normal tangent stiffness dF/dd
  const double kt = 8.0 * p.g_star * a;             // Mindlin no-slip tangential stiffness
  const double fn_spring = 2.0 / 3.0 * sn * f.overlap;
  const double damp = -2.0 * std::sqrt(5.0 / 6.0) * p.beta;  // >= 0
  const double gn = damp * std::sqrt(sn * f.m_eff);
  const double gt = damp * std::sqrt(kt * f.m_eff);
  // termination "overlap" (default): the contact ends at zero overlap and the dashpot may pull,
  // which makes e exact; "force": Fn is clipped at zero, the contact ends when the force does
  const double fn = p.clip_normal ? std::max(0.0, fn_spring - gn * f.vn) : fn_spring - gn * f.vn;
  // tangential displacement, kept in the contact plane with its length
  Vec3 xi = rotate_into_plane(h.shear, f.n);
  const Vec3 xi_old = xi;
  xi += f.vt * f.dt;
  const Vec3 trial = -kt * xi - gt * f.vt;
  // Coulomb needs compression: while the dashpot pulls (fn < 0, at the end of a damped impact)
  // the contact carries no tangential force, so the friction impulse stays mu times the normal one
  const double limit = p.mu * std::max(fn, 0.0);
  const double mag = trial.norm();
  Vec3 ft;
  if (mag > limit) {
    // slip: the spring carries the capped force, no tangential dashpot
    ft = mag > 0 ? Vec3(trial * (limit / mag)) : Vec3::Zero();
    const Vec3 xi_new = kt > 0 ? Vec3(-ft / kt) : Vec3::Zero();
    // slip displacement = imposed minus elastic increment
    const Vec3 slip = f.vt * f.dt - (xi_new - xi_old);
    r.friction_work = -0.5 * (-kt * xi_old + ft).dot(slip);
    xi = xi_new;
  } else {
    ft = trial;
    r.damping_work = gt * f.vt.squaredNorm() * f.dt;
  }
  h.shear = xi;
  r.damping_work += (fn_spring - fn) * f.vn * f.dt;  // the dashpot's share of Fn times the closing rate
  r.force = fn * f.n + ft;
  r.ft = ft;
  r.normal = std::abs(fn);
  // Hertz: the spring energy is (2/5) F d; tangential (1/2) kt |xi|^2
  r.strain = 0.4 * fn_spring * f.overlap + 0.5 * kt * xi.squaredNorm();
  return r;
}

/// The critical step of a Hertzian ball of radius r made of m: the Rayleigh time
/// pi R sqrt(rho/G) / (0.1631 nu + 0.8766).
inline double hertz_mindlin_rayleigh_time(const Material& m, double r) {
  const double g = m.young / (2 * (1 + m.poisson));
  return kPi * r * std::sqrt(m.density / g) / (0.1631 * m.poisson + 0.8766);
}

}  // namespace scree
