#pragma once
// Contact bonds and parallel bonds (PFC style, thesis §2.5.2, eqs. 2.5.4-2.5.6).
//
// A bond joins two balls a and b. Its frame is that of a ball-ball contact seen from a: the unit
// normal n points from b to a, and the contact point sits at c_a = r_a - overlap/2 from a's centre
// towards b (overlap = r_a + r_b - distance; it is negative for a bond across a gap). The bond
// stores, incrementally from zero at its creation (so Δb_n0, Δb_s0, Δθ_n0, Δθ_s0 are the state at
// creation):
//   fn  normal force on a along n, N; > 0 compression (pushes a away from b), < 0 tension
//   fs  shear force on a, in the contact plane, N
//   mt  twisting moment on a about n, N m (parallel bonds only)
//   mb  bending moment on a, in the contact plane, N m (parallel bonds only)
// Each step, with the relative velocity v = v_a - v_b, v_n = v.n, the contact point's tangential
// velocity v_t = v - v_n n - (c_a ω_a + c_b ω_b) x n and ω = ω_a - ω_b:
//   fn -= K_n v_n dt,  fs -= K_s v_t dt,  mt -= k_s J (ω.n) dt,  mb -= k_n I (ω - (ω.n) n) dt
// where a contact bond has K_n = k_n, K_s = k_s (N/m) and no moments, and a parallel bond has a
// cement disk of radius R = λ min(r_a, r_b), A = π R², I = π R⁴ / 4, J = π R⁴ / 2, K_n = k_n A,
// K_s = k_s A with k_n, k_s in Pa/m (eqs. 2.5.5, 2.5.6). fs and mb are turned into the current
// contact plane first, keeping their length. Ball b receives -fn n - fs and -mt n - mb; the shear
// force acts at the contact point, which gives each ball the moment arm term of eq. 2.5.6.
//
// Breakage (PFC's parallel-bond rule): the largest tensile and shear stresses on the disk,
//   σ = -fn / A + |mb| R / I,   τ = |fs| / A + |mt| R / J,
// break the bond when σ > σ_c (normal strength) or τ > τ_c (shear strength). For a contact bond
// "stress" is force: σ = -fn, τ = |fs|, against force strengths.
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>

#include "engine/contact/frame.hpp"
#include "engine/core/types.hpp"

namespace scree {

enum class BondKind : std::uint8_t { contact, parallel };

/// What w:bond / World::add_bond are given.
struct BondSpec {
  BondKind kind = BondKind::parallel;
  double kn = 0;                                                     ///< contact bond: N/m; parallel bond: Pa/m (stress per unit normal displacement)
  double ks = 0;                                                     ///< as kn, for shear
  double normal_strength = std::numeric_limits<double>::infinity();  ///< contact: N; parallel: Pa (tensile)
  double shear_strength = std::numeric_limits<double>::infinity();   ///< contact: N; parallel: Pa
  double radius = 1;                                                 ///< parallel bond: disk radius = radius x the smaller ball radius
  double gap = 0;  ///< the balls must be within this gap of touching, m (0: touching or overlapping)
};

/// One intact bond. Balls are named by handle slot (stable across neighbour rebuilds and
/// reordering) with the generation that makes the handle; a deleted ball takes its bonds with it.
struct Bond {
  std::int64_t id = 0;
  std::int32_t slot_a = -1, slot_b = -1;
  std::uint32_t gen_a = 0, gen_b = 0;
  BondKind kind = BondKind::parallel;
  std::uint8_t unused[7] = {};  ///< explicit padding: checkpoints and the state hash read every byte
  double kn = 0, ks = 0;        ///< as given
  double sn = 0, ss = 0;        ///< strengths, as given
  double R = 0;                 ///< disk radius, m (parallel)
  double Kn = 0, Ks = 0;        ///< force stiffnesses, N/m: contact kn, ks; parallel kn A, ks A
  double Kt = 0, Kb = 0;        ///< moment stiffnesses, N m/rad: ks J, kn I (parallel; 0 for contact)
  double A = 1, I = 0, J = 0;   ///< disk area and moments (contact bond: A = 1, so stress = force)
  double fn = 0;                ///< normal force on a along n, N (> 0 compression)
  Vec3 fs = Vec3::Zero();       ///< shear force on a, N
  double mt = 0;                ///< twisting moment on a about n, N m
  Vec3 mb = Vec3::Zero();       ///< bending moment on a, N m
  double sigma = 0, tau = 0;    ///< stresses of the last evaluation (contact bond: forces)

  /// Elastic energy stored in the bond, J.
  double strain() const {
    double e = 0.5 * fn * fn / Kn + 0.5 * fs.squaredNorm() / Ks;
    if (Kt > 0) e += 0.5 * mt * mt / Kt;
    if (Kb > 0) e += 0.5 * mb.squaredNorm() / Kb;
    return e;
  }
};

/// A broken bond, for the break log.
struct BondBreak {
  std::int64_t step = 0;
  double time = 0;
  std::int64_t bond = 0, id_a = 0, id_b = 0;  ///< bond id and ball ids
  bool tension = true;                        ///< cause: tension (σ) or shear (τ); the larger σ/σ_c vs τ/τ_c
  std::uint8_t unused[7] = {};                ///< explicit padding: checkpoints and the state hash read every byte
  double sigma = 0, tau = 0;                  ///< stresses at breakage (contact bond: forces)
  double energy = 0;                          ///< strain energy released, J
};

/// Set the disk geometry and stiffnesses of a bond between balls of radii ra, rb.
void init_bond(Bond& b, const BondSpec& s, double ra, double rb);

/// Geometry and kinematics of a bonded pair, from a's side.
struct BondFrame {
  Vec3 n;         ///< unit normal, b -> a
  double ca, cb;  ///< distances from the centres to the contact point, m
  Vec3 vrel;      ///< v_a - v_b
  Vec3 wa, wb;    ///< spins
  double dt;      ///< increment time step (0: re-evaluate without advancing)
};

/// Advance the bond's forces by one increment and evaluate its stresses. Returns true when the
/// bond breaks (its forces are then not to be applied).
inline bool update_bond(Bond& b, const BondFrame& f) {
  const Vec3& n = f.n;
  // turn the stored in-plane vectors into the current contact plane
  b.fs = rotate_into_plane(b.fs, n);
  if (b.kind == BondKind::parallel) b.mb = rotate_into_plane(b.mb, n);
  if (f.dt > 0) {
    const double vn = f.vrel.dot(n);
    const Vec3 vt = f.vrel - vn * n - (f.ca * f.wa + f.cb * f.wb).cross(n);
    b.fn -= b.Kn * vn * f.dt;
    b.fs -= b.Ks * f.dt * vt;
    if (b.kind == BondKind::parallel) {
      const Vec3 w = f.wa - f.wb;
      const double wn = w.dot(n);
      b.mt -= b.Kt * wn * f.dt;
      b.mb -= b.Kb * f.dt * (w - wn * n);
    }
  }
  if (b.kind == BondKind::parallel) {
    b.sigma = -b.fn / b.A + b.mb.norm() * b.R / b.I;
    b.tau = b.fs.norm() / b.A + std::abs(b.mt) * b.R / b.J;
  } else {
    b.sigma = -b.fn;
    b.tau = b.fs.norm();
  }
  return b.sigma > b.sn || b.tau > b.ss;
}

}  // namespace scree
