#pragma once
// Walton-Braun hysteretic normal force (thesis eqs. 2.3.8-2.3.12, fig. 2.6): loading along
// k1 d, unloading along k2 (d - d0) with d0 = dmax (1 - k1/k2), reloading back along the
// unloading line until it meets the loading line. Mode 1: k2 = k1/e^2 (e = sqrt(k1/k2) at any
// speed); mode 2: k2 = k1 + S Fmax (eq. 2.3.10, e falls with the impact speed, eq. 2.3.11).
// The tangential force is the linear model's Coulomb-limited incremental spring (the
// Walton-Braun tangential law, eq. 2.3.13, is not in yet).
#include <cmath>

#include "engine/contact/frame.hpp"

namespace scree {

/// Unloading stiffness of a Walton-Braun pair after a largest overlap dmax.
inline double walton_braun_k2(const PairParams& p, double dmax) {
  return p.wb_growth > 0 ? p.kn + p.wb_growth * p.kn * dmax : p.kn * p.wb_ratio;
}

/// Force on body i; `dmax` is the largest overlap of this contact so far (its extra history).
[[gnu::always_inline]] inline ContactResult walton_braun_force(const ContactFrame& f, const PairParams& p, ContactHistory& h, double& dmax) {
  ContactResult r;
  const double k1 = p.kn;
  // energy lost in the loop so far: loading work 1/2 k1 dmax^2 less what unloading returns
  auto loss = [&](double dm) {
    const double k2 = walton_braun_k2(p, dm);
    return 0.5 * k1 * dm * dm * (1 - k1 / k2);
  };
  if (f.overlap > dmax) {
    r.damping_work = loss(f.overlap) - loss(dmax);
    dmax = f.overlap;
  }
  const double k2 = walton_braun_k2(p, dmax);
  const double d0 = dmax * (1 - k1 / k2);
  const double fn = std::max(0.0, k2 * (f.overlap - d0));  // equals k1 d on the loading line
  // tangential: incremental spring rotated with the contact plane, Coulomb slip
  Vec3 fs = rotate_into_plane(h.ft, f.n);
  const Vec3 fs_old = fs;
  const Vec3 ds = f.vt * f.dt;
  fs -= p.ks * ds;
  const double limit = p.mu * fn;
  const double mag = fs.norm();
  if (mag > limit) {
    fs *= mag > 0 ? limit / mag : 0.0;
    const Vec3 ds_elastic = -(fs - fs_old) / p.ks;
    r.friction_work = -0.5 * (fs_old + fs).dot(ds - ds_elastic);
  }
  h.ft = fs;
  r.force = fn * f.n + fs;
  r.ft = fs;
  r.normal = fn;
  r.strain = 0.5 * fn * fn / k2 + (p.ks > 0 ? 0.5 * fs.squaredNorm() / p.ks : 0.0);
  return r;
}

}  // namespace scree
