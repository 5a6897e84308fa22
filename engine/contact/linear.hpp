#pragma once
// The linear contact model (thesis eqs. 2.3.1-2.3.4, PFC "linear" with dashpots).
#include <algorithm>
#include <cmath>

#include "engine/contact/frame.hpp"

namespace scree {

/// Force on body i from the linear model; updates the shear-force history.
[[gnu::always_inline]] inline ContactResult linear_force(const ContactFrame& f, const PairParams& p, ContactHistory& h) {
  ContactResult r;
  // normal: total spring force from the overlap plus the dashpot
  const double cn = p.zeta_n > 0 ? 2.0 * p.zeta_n * std::sqrt(f.m_eff * p.kn) : 0.0;
  const double fn_spring = p.kn * f.overlap;
  // termination "force": the dashpot may not pull, the balls part with the overlap still open
  const double fn = p.clip_normal ? std::max(0.0, fn_spring - cn * f.vn) : fn_spring - cn * f.vn;
  // shear: rotate the stored force into the current contact plane, keeping its magnitude
  Vec3 fs = rotate_into_plane(h.shear, f.n);
  const Vec3 fs_old = fs;
  const Vec3 ds = f.vt * f.dt;  // relative shear displacement increment of i against j
  fs -= p.ks * ds;
  const double cs = p.zeta_s > 0 ? 2.0 * p.zeta_s * std::sqrt(f.m_eff * p.ks) : 0.0;
  const Vec3 fd = -cs * f.vt;
  // Coulomb: spring and dashpot together stay within mu |Fn| (a dashpot alone must not exceed it
  // either, e.g. at the first touch of a sliding contact)
  const double limit = p.mu * std::abs(fn);
  const Vec3 trial = fs + fd;
  const double mag = trial.norm();
  Vec3 ft_total;
  if (mag > limit) {
    // slip: the spring takes the capped force, the dashpot is off
    fs = mag > 0 ? Vec3(trial * (limit / mag)) : Vec3::Zero();
    // slip part of the displacement = total minus the elastic part
    const Vec3 ds_elastic = -(fs - fs_old) / p.ks;
    r.friction_work = -0.5 * (fs_old + fs).dot(ds - ds_elastic);
    ft_total = fs;
  } else {
    ft_total = trial;
    r.damping_work = -fd.dot(f.vt) * f.dt;
  }
  h.shear = fs;
  r.damping_work += (fn_spring - fn) * f.vn * f.dt;  // the dashpot's share of Fn times the closing rate
  r.force = fn * f.n + ft_total;
  r.ft = ft_total;
  r.normal = std::abs(fn);
  r.strain = 0.5 * fn_spring * f.overlap + (p.ks > 0 ? 0.5 * fs.squaredNorm() / p.ks : 0.0);
  return r;
}

}  // namespace scree
