#pragma once
// Walton-Braun hysteretic normal force (thesis eqs. 2.3.8-2.3.12, fig. 2.6): loading along
// k1 d, unloading along k2 (d - d0) with d0 = dmax (1 - k1/k2), reloading back along the
// unloading line until it meets the loading line. Mode 1: k2 = k1/e^2 (e = sqrt(k1/k2) at any
// speed); mode 2: k2 = k1 + S Fmax (eq. 2.3.10, e falls with the impact speed, eq. 2.3.11).
// Tangential: the Walton-Braun stiffness law (eq. 2.3.13, Walton & Braun 1986), an incremental
// spring (eq. 2.3.14) whose stiffness falls from ks0 to zero as the force approaches mu Fn:
//   ks = ks0 (1 - (F - F')/(mu Fn - F'))^gamma   while the force grows,
//   ks = ks0 (1 - (F' - F)/(mu Fn + F'))^gamma   after it turned back at F',
// with F' = 0 at first and the force at the last reversal afterwards. The thesis prints the
// second branch as 1 - (F - F')/(mu Fn + F'), which would stiffen the spring on unloading;
// Walton & Braun's (F' - F) is used. In 3-D the force and F' are measured along the stored
// force, and the whole increment is scaled (F' changes sign when the force passes through 0).
#include <cmath>
#include <cstdio>
#include <string>
#include <string_view>

#include "engine/contact/frame.hpp"

namespace scree {

/// Unloading stiffness of a Walton-Braun pair after a largest overlap dmax.
inline double walton_braun_k2(const PairParams& p, double dmax) { return p.wb_growth > 0 ? p.kn + p.wb_growth * p.kn * dmax : p.kn * p.wb_ratio; }

/// The Walton-Braun tangential spring: the stored force `fs` (in the contact plane) after the
/// displacement increment `ds`, with Coulomb limit `limit`; `turn` is F' (signed along fs).
/// Returns the energy the step dissipated (slip and micro-slip).
inline double walton_braun_tangential(Vec3& fs, const Vec3& ds, double ks0, double gamma, double limit, double& turn) {
  const Vec3 fs_old = fs;
  const Vec3 inc = -ks0 * ds;  // the increment at the initial stiffness
  double ratio = 1;            // ks / ks0
  const double t = fs.norm();
  if (gamma > 0) {
    const double along = t > 0 ? inc.dot(fs) / t : inc.norm();
    const double sigma = along >= 0 ? 1.0 : -1.0;                   // +1: the force grows
    const double was = t > turn ? 1.0 : (t < turn ? -1.0 : sigma);  // the branch it was on
    if (was != sigma) turn = t;                                     // a reversal: F' = the force now
    const double room = limit - sigma * turn;                       // mu Fn - F' (growing) or mu Fn + F' (after a reversal)
    const double frac = room > 0 ? sigma * (t - turn) / room : 1.0;
    // (1 - frac)^gamma; cbrt for the default gamma = 1/3 costs a third of pow
    if (frac >= 1)
      ratio = 0;
    else if (frac > 0)
      ratio = gamma == 1.0 / 3.0 ? std::cbrt(1 - frac) : std::pow(1 - frac, gamma);
  }
  fs += ratio * inc;
  const double mag = fs.norm();
  if (mag > limit) fs *= mag > 0 ? limit / mag : 0.0;
  if (fs.dot(fs_old) < 0) turn = -turn;  // passed through zero: F' keeps its place on the line
  // work done on the spring less what it stores (0.5 |F|^2 / ks0): slip and micro-slip
  const double work = -0.5 * (fs_old + fs).dot(ds);
  return ks0 > 0 ? work - 0.5 * (fs.squaredNorm() - fs_old.squaredNorm()) / ks0 : 0.0;
}

/// Force on body i; `aux` holds the largest overlap of this contact so far and the tangential F'.
[[gnu::always_inline]] inline ContactResult walton_braun_force(const ContactFrame& f, const PairParams& p, ContactHistory& h, ContactAux& aux) {
  double& dmax = aux.dmax;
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
  // tangential: the Walton-Braun spring, rotated with the contact plane
  Vec3 fs = rotate_into_plane(h.shear, f.n);
  r.friction_work = walton_braun_tangential(fs, f.vt * f.dt, p.ks, p.wb_gamma, p.mu * fn, aux.turn);
  h.shear = fs;
  r.force = fn * f.n + fs;
  r.ft = fs;
  r.normal = fn;
  r.strain = 0.5 * fn * fn / k2 + (p.ks > 0 ? 0.5 * fs.squaredNorm() / p.ks : 0.0);
  return r;
}

/// How much stiffer than k1 the normal spring gets, for the critical step: mode 1 unloads along
/// k2 = k1/e^2, sqrt(k2/k1) = 1/e; mode 2's k2 grows with the load without bound, and the step
/// uses k1 (wb_ratio stays 1).
inline double walton_braun_stiffening(const PairParams& p) { return std::sqrt(p.wb_ratio); }

/// The two modes exclude each other, and mode 1's k2 = k1/e^2 must stay finite.
inline std::string walton_braun_conflict(const ContactSpec& s) {
  if (s.unload_growth && s.restitution) return "give restitution (mode 1) or unload_growth (mode 2), not both";
  if (s.restitution && !std::isfinite(1.0 / (*s.restitution * *s.restitution))) {
    char b[200];
    std::snprintf(b, sizeof b, "restitution = %.6g is too small: the unloading stiffness k2 = k1/e^2 overflows (e must be at least 1e-154)",
                  *s.restitution);
    return b;
  }
  return "";
}

}  // namespace scree
