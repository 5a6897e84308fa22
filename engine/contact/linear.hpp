#pragma once
// The linear contact model (thesis eqs. 2.3.1-2.3.4, PFC "linear" with dashpots), written once for
// one contact (double) or four at a time (Lanes, lanes.hpp).
#include "engine/contact/frame.hpp"
#include "engine/contact/lanes.hpp"

namespace scree {

/// Force on body i from the linear model; updates the shear-force history `shear`.
template <class R>
[[gnu::always_inline]] inline void linear_lanes(const FrameOf<R>& f, const ParamsOf<R>& p, V3<R>& shear, ResultOf<R>& r) {
  const R zero = splat<R>(0);
  // normal: total spring force from the overlap plus the dashpot
  const R cn = sel(p.zeta_n > zero, splat<R>(2.0) * p.zeta_n * vsqrt(f.m_eff * p.kn), zero);
  const R fn_spring = p.kn * f.overlap;
  // termination "force": the dashpot may not pull, the balls part with the overlap still open
  const R fn_free = fn_spring - cn * f.vn;
  const R fn = sel(p.clip > zero, vmax(zero, fn_free), fn_free);
  // shear: rotate the stored force into the current contact plane, keeping its magnitude
  const V3<R> fs_old = rotate_into_plane_of(shear, f.n);
  const V3<R> ds = f.dt * f.vt;  // relative shear displacement increment of i against j
  const V3<R> fs_el = fs_old - p.ks * ds;
  const R cs = sel(p.zeta_s > zero, splat<R>(2.0) * p.zeta_s * vsqrt(f.m_eff * p.ks), zero);
  const V3<R> fd = -cs * f.vt;
  // Coulomb: spring and dashpot together stay within mu |Fn| (a dashpot alone must not exceed it
  // either, e.g. at the first touch of a sliding contact)
  const R limit = p.mu * vabs(fn);
  const V3<R> trial = fs_el + fd;
  const R mag = vsqrt(dot(trial, trial));
  const auto slip = mag > limit;
  // slip: the spring takes the capped force, the dashpot is off
  const R cap = sel(mag > zero, limit / sel(mag > zero, mag, splat<R>(1)), zero);
  const V3<R> fs_slip = cap * trial;
  // slip part of the displacement = total minus the elastic part
  const V3<R> ds_elastic = -(fs_slip - fs_old) / p.ks;
  const R friction = splat<R>(-0.5) * dot(fs_old + fs_slip, ds - ds_elastic);
  const V3<R> fs = sel(slip, fs_slip, fs_el);
  const V3<R> ft = sel(slip, fs_slip, trial);
  r.friction_work = sel(slip, friction, zero);
  r.damping_work = sel(slip, zero, -dot(fd, f.vt) * f.dt);
  shear = fs;
  r.damping_work = r.damping_work + (fn_spring - fn) * f.vn * f.dt;  // the dashpot's share of Fn times the closing rate
  r.force = fn * f.n + ft;
  r.ft = ft;
  r.normal = vabs(fn);
  r.strain = splat<R>(0.5) * fn_spring * f.overlap + sel(p.ks > zero, splat<R>(0.5) * dot(fs, fs) / sel(p.ks > zero, p.ks, splat<R>(1)), zero);
}

/// The linear model for one contact in the table's form.
[[gnu::always_inline]] inline ContactResult linear_force(const ContactFrame& f, const PairParams& p, ContactHistory& h) {
  ResultOf<double> r;
  V3<double> shear = to_v3(h.shear);
  linear_lanes<double>(frame_of(f), params_of(p), shear, r);
  h.shear = from_v3(shear);
  return result_from(r);
}

}  // namespace scree
