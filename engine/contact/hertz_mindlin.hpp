#pragma once
// Hertz-Mindlin (thesis eqs. 2.3.5-2.3.7 with the effective quantities of VALIDATION.md §0):
// Hertz normal force (4/3) E* sqrt(R*) d^(3/2), Mindlin no-slip tangential stiffness
// 8 G* sqrt(R* d) acting on the accumulated tangential displacement, Coulomb slip, and the
// nonlinear dashpot c = 2 sqrt(5/6) |beta| sqrt(S m*) (the EDEM/LIGGGHTS form), which gives the
// set restitution at every impact speed when the contact ends at zero overlap.
#include <cmath>

#include "engine/contact/frame.hpp"

namespace scree {

/// Force on body i from the Hertz-Mindlin model, for one contact (double) or four (Lanes). The
/// history `shear` holds the tangential displacement.
template <class R>
[[gnu::always_inline]] inline void hertz_mindlin_lanes(const FrameOf<R>& f, const ParamsOf<R>& p, V3<R>& shear, ResultOf<R>& r) {
  const R zero = splat<R>(0);
  const R a = vsqrt(f.r_eff * f.overlap);     // contact radius
  const R sn = splat<R>(2.0) * p.e_star * a;  // normal tangent stiffness dF/dd
  const R kt = splat<R>(8.0) * p.g_star * a;  // Mindlin no-slip tangential stiffness
  const R fn_spring = splat<R>(2.0 / 3.0) * sn * f.overlap;
  const R damp = splat<R>(-2.0 * std::sqrt(5.0 / 6.0)) * p.beta;  // >= 0
  const R gn = damp * vsqrt(sn * f.m_eff);
  const R gt = damp * vsqrt(kt * f.m_eff);
  // termination "overlap" (default): the contact ends at zero overlap and the dashpot may pull,
  // which makes e exact; "force": Fn is clipped at zero, the contact ends when the force does
  const R fn_free = fn_spring - gn * f.vn;
  const R fn = sel(p.clip > zero, vmax(zero, fn_free), fn_free);
  // tangential displacement, kept in the contact plane with its length
  const V3<R> xi_old = rotate_into_plane_of(shear, f.n);
  const V3<R> xi_el = xi_old + f.dt * f.vt;
  const V3<R> trial = -kt * xi_el - gt * f.vt;
  // Coulomb needs compression: while the dashpot pulls (fn < 0, at the end of a damped impact)
  // the contact carries no tangential force, so the friction impulse stays mu times the normal one
  const R limit = p.mu * vmax(fn, zero);
  const R mag = vsqrt(dot(trial, trial));
  const auto slip = mag > limit;
  // slip: the spring carries the capped force, no tangential dashpot
  const V3<R> ft_slip = sel(mag > zero, limit / sel(mag > zero, mag, splat<R>(1)), zero) * trial;
  const auto stiff = kt > zero;
  const V3<R> xi_slip = sel(stiff, -ft_slip / sel(stiff, kt, splat<R>(1)), V3<R>{zero, zero, zero});
  // slip displacement = imposed minus elastic increment
  const V3<R> slipped = f.dt * f.vt - (xi_slip - xi_old);
  const R friction = splat<R>(-0.5) * dot(-kt * xi_old + ft_slip, slipped);
  const V3<R> ft = sel(slip, ft_slip, trial);
  const V3<R> xi = sel(slip, xi_slip, xi_el);
  r.friction_work = sel(slip, friction, zero);
  r.damping_work = sel(slip, zero, gt * dot(f.vt, f.vt) * f.dt);
  shear = xi;
  r.damping_work = r.damping_work + (fn_spring - fn) * f.vn * f.dt;  // the dashpot's share of Fn times the closing rate
  r.force = fn * f.n + ft;
  r.ft = ft;
  r.normal = vabs(fn);
  // Hertz: the spring energy is (2/5) F d; tangential (1/2) kt |xi|^2
  r.strain = splat<R>(0.4) * fn_spring * f.overlap + splat<R>(0.5) * kt * dot(xi, xi);
}

/// The Hertz-Mindlin model for one contact in the table's form.
[[gnu::always_inline]] inline ContactResult hertz_mindlin_force(const ContactFrame& f, const PairParams& p, ContactHistory& h) {
  ResultOf<double> r;
  V3<double> shear = to_v3(h.shear);
  hertz_mindlin_lanes<double>(frame_of(f), params_of(p), shear, r);
  h.shear = from_v3(shear);
  return result_from(r);
}

/// The critical step of a Hertzian ball of radius r made of m: the Rayleigh time
/// pi R sqrt(rho/G) / (0.1631 nu + 0.8766).
inline double hertz_mindlin_rayleigh_time(const Material& m, double r) {
  const double g = m.young / (2 * (1 + m.poisson));
  return kPi * r * std::sqrt(m.density / g) / (0.1631 * m.poisson + 0.8766);
}

}  // namespace scree
