#pragma once
// Numbers that are one value (double) or four contacts at once (Lanes, a GCC/Clang vector of four
// doubles), so that a contact model is written once and runs on either. The ball-ball force loop
// evaluates the models that have a lane form four contacts at a time (engine/world_forces.cpp);
// planes, meshes and the unit tests call the same code with double.
//
// Every operation is lane by lane and IEEE (no reassociation), so a contact's result never depends
// on which lane or batch it was computed in: that keeps the bits independent of the thread count.
#include <cmath>
#include <cstdint>

#if defined(__AVX__)
#include <immintrin.h>
#endif

namespace scree {

/// Four doubles, one per contact (GCC vector extension: the arithmetic operators act lane by lane).
using Lanes = double __attribute__((vector_size(32)));
/// A lane mask: all bits set where a comparison of Lanes holds.
using LaneMask = std::int64_t __attribute__((vector_size(32)));
inline constexpr int kLanes = 4;

// ---- the operations a model needs, for double and for Lanes

inline double sel(bool m, double a, double b) { return m ? a : b; }
inline Lanes sel(LaneMask m, Lanes a, Lanes b) { return m ? a : b; }

inline double vsqrt(double a) { return std::sqrt(a); }
inline Lanes vsqrt(Lanes a) {
#if defined(__AVX__)
  return reinterpret_cast<Lanes>(_mm256_sqrt_pd(reinterpret_cast<__m256d>(a)));
#else
  return Lanes{std::sqrt(a[0]), std::sqrt(a[1]), std::sqrt(a[2]), std::sqrt(a[3])};
#endif
}

/// |a| as a > 0 ? a : -a would keep -0 for -0; both forms give the same magnitude.
inline double vabs(double a) { return std::abs(a); }
inline Lanes vabs(Lanes a) { return a < 0 ? -a : a; }

/// std::max(a, b) lane by lane (b when a < b, else a).
inline double vmax(double a, double b) { return a < b ? b : a; }
inline Lanes vmax(Lanes a, Lanes b) { return a < b ? b : a; }

/// A number of the same kind as R with every lane v.
template <class R>
inline R splat(double v) {
  if constexpr (sizeof(R) == sizeof(double))
    return v;
  else
    return R{v, v, v, v};
}

/// A 3-vector of R (x, y, z).
template <class R>
struct V3 {
  R x, y, z;
};
template <class R>
inline V3<R> operator+(const V3<R>& a, const V3<R>& b) {
  return {a.x + b.x, a.y + b.y, a.z + b.z};
}
template <class R>
inline V3<R> operator-(const V3<R>& a, const V3<R>& b) {
  return {a.x - b.x, a.y - b.y, a.z - b.z};
}
template <class R>
inline V3<R> operator-(const V3<R>& a) {
  return {-a.x, -a.y, -a.z};
}
template <class R>
inline V3<R> operator*(R s, const V3<R>& a) {
  return {s * a.x, s * a.y, s * a.z};
}
template <class R>
inline V3<R> operator/(const V3<R>& a, R s) {
  return {a.x / s, a.y / s, a.z / s};
}
template <class R>
inline R dot(const V3<R>& a, const V3<R>& b) {
  return a.x * b.x + a.y * b.y + a.z * b.z;
}
template <class R>
inline V3<R> cross(const V3<R>& a, const V3<R>& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
template <class R, class M>
inline V3<R> sel(M m, const V3<R>& a, const V3<R>& b) {
  return {sel(m, a.x, b.x), sel(m, a.y, b.y), sel(m, a.z, b.z)};
}

/// The contact frame of ContactFrame (frame.hpp) in R.
template <class R>
struct FrameOf {
  V3<R> n;
  R overlap, vn;
  V3<R> vt;
  R r_eff, m_eff, dt;
};

/// The parameters a lane model reads from PairParams, in R (clip: 1 where the normal force is clipped).
template <class R>
struct ParamsOf {
  R kn, ks, mu, zeta_n, zeta_s, e_star, g_star, beta, clip;
};

/// ContactResult (frame.hpp) in R.
template <class R>
struct ResultOf {
  V3<R> force, ft;
  R normal, strain, damping_work, friction_work;
};

/// rotate_into_plane (frame.hpp) in R: v turned into the plane of normal n, keeping its length.
template <class R>
inline V3<R> rotate_into_plane_of(const V3<R>& v, const V3<R>& n) {
  const R old2 = dot(v, v);
  const V3<R> w = v - dot(v, n) * n;
  const R new2 = dot(w, w);
  const R zero = splat<R>(0);
  // where new2 = 0 the quotient is not used
  const R scale = sel(new2 > zero, vsqrt(old2 / sel(new2 > zero, new2, splat<R>(1))), splat<R>(1));
  return sel(old2 > zero, scale * w, v);
}

}  // namespace scree
