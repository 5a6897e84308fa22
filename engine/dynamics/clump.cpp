#include "engine/dynamics/clump.hpp"

#include <algorithm>
#include <cmath>

#include "engine/core/error.hpp"
#include "engine/core/log.hpp"
#include "engine/geometry/mesh.hpp"

namespace scree {

namespace {

// moments of a solid sphere of radius r at c (unit density), about the origin
void add_sphere(const std::array<double, 4>& s, double& vol, Vec3& first, Mat3& second) {
  const Vec3 c(s[0], s[1], s[2]);
  const double r = s[3];
  const double v = 4.0 / 3.0 * kPi * r * r * r;
  vol += v;
  first += v * c;
  // second moment tensor S = int x x^T: sphere about its centre r^2/5 v I, plus v c c^T
  second += v * (r * r / 5.0) * Mat3::Identity() + v * c * c.transpose();
}

struct Moments {
  double vol = 0;
  Vec3 first = Vec3::Zero();
  Mat3 second = Mat3::Zero();  // int x x^T
};

Moments column_moments(const std::vector<std::array<double, 4>>& sp, int n, const Vec3& lo, const Vec3& hi) {
  Moments m;
  const double hy = (hi.y() - lo.y()) / n, hz = (hi.z() - lo.z()) / n;
  std::vector<std::pair<double, double>> iv;
  for (int j = 0; j < n; ++j) {
    const double y = lo.y() + (j + 0.5) * hy;
    for (int k = 0; k < n; ++k) {
      const double z = lo.z() + (k + 0.5) * hz;
      iv.clear();
      for (const auto& s : sp) {
        const double d2 = s[3] * s[3] - (y - s[1]) * (y - s[1]) - (z - s[2]) * (z - s[2]);
        if (d2 > 0) {
          const double h = std::sqrt(d2);
          iv.emplace_back(s[0] - h, s[0] + h);
        }
      }
      if (iv.empty()) continue;
      std::sort(iv.begin(), iv.end());
      // merge overlapping intervals, integrate 1, x, x^2 exactly over each
      double a = iv[0].first, b = iv[0].second;
      auto emit = [&](double a0, double b0) {
        const double l = b0 - a0, sx = 0.5 * (b0 * b0 - a0 * a0), sxx = (b0 * b0 * b0 - a0 * a0 * a0) / 3.0;
        const double w = hy * hz;
        m.vol += w * l;
        m.first += w * Vec3(sx, y * l, z * l);
        Mat3 s;
        s << sxx, y * sx, z * sx, y * sx, y * y * l, y * z * l, z * sx, y * z * l, z * z * l;
        m.second += w * s;
      };
      for (std::size_t q = 1; q < iv.size(); ++q) {
        if (iv[q].first <= b) {
          b = std::max(b, iv[q].second);
        } else {
          emit(a, b);
          a = iv[q].first;
          b = iv[q].second;
        }
      }
      emit(a, b);
    }
  }
  return m;
}

}  // namespace

namespace {

// an empty list, a radius <= 0 or a non-finite centre is an error naming the sphere
void check_spheres(const std::vector<std::array<double, 4>>& sp) {
  if (sp.empty()) throw Error("clump template: it has no spheres");
  for (std::size_t i = 0; i < sp.size(); ++i) {
    if (!(sp[i][3] > 0) || !std::isfinite(sp[i][3])) throw Error(strf("clump template: sphere %zu has radius %g (must be > 0)", i + 1, sp[i][3]));
    for (int c = 0; c < 3; ++c)
      if (!std::isfinite(sp[i][static_cast<std::size_t>(c)])) throw Error(strf("clump template: sphere %zu has a non-finite centre", i + 1));
  }
}

// volume, centroid and inertia about the centroid from the moments (unit density)
void finish(UnionProperties& u, const Moments& m) {
  u.volume = m.vol;
  u.centroid = m.first / m.vol;
  // about the centroid: S_c = S - V c c^T; I = tr(S_c) 1 - S_c
  const Mat3 sc = m.second - m.vol * u.centroid * u.centroid.transpose();
  u.inertia = sc.trace() * Mat3::Identity() - sc;
}

}  // namespace

UnionProperties union_properties(const std::vector<std::array<double, 4>>& sp, int columns) {
  check_spheres(sp);
  bool overlap = false;
  for (std::size_t i = 0; i < sp.size() && !overlap; ++i)
    for (std::size_t j = i + 1; j < sp.size(); ++j) {
      const Vec3 d(sp[i][0] - sp[j][0], sp[i][1] - sp[j][1], sp[i][2] - sp[j][2]);
      if (d.norm() < sp[i][3] + sp[j][3]) {
        overlap = true;
        break;
      }
    }
  UnionProperties u;
  Moments m;
  if (!overlap) {
    for (const auto& s : sp) add_sphere(s, m.vol, m.first, m.second);
    u.method = sp.size() == 1 ? "sphere" : "disjoint";
  } else {
    Vec3 lo = Vec3::Constant(kInf), hi = Vec3::Constant(-kInf);
    for (const auto& s : sp) {
      lo = lo.cwiseMin(Vec3(s[0] - s[3], s[1] - s[3], s[2] - s[3]));
      hi = hi.cwiseMax(Vec3(s[0] + s[3], s[1] + s[3], s[2] + s[3]));
    }
    m = column_moments(sp, columns, lo, hi);
    const Moments coarse = column_moments(sp, columns / 2, lo, hi);
    u.error = std::abs(m.vol - coarse.vol) / m.vol;
    u.method = strf("columns %d", columns);
  }
  finish(u, m);
  return u;
}

UnionProperties sum_properties(const std::vector<std::array<double, 4>>& sp) {
  check_spheres(sp);
  // every sphere whole, overlaps or not (PFC3D 3.0's clump: the members' masses and moments summed)
  Moments m;
  for (const auto& s : sp) add_sphere(s, m.vol, m.first, m.second);
  UnionProperties u;
  u.method = "sum";
  finish(u, m);
  return u;
}

UnionProperties template_properties(const std::vector<std::array<double, 4>>& sp, MassConvention mass) {
  return mass == MassConvention::sum ? sum_properties(sp) : union_properties(sp);
}

std::vector<std::array<double, 4>> fill_mesh(const TriMesh& m, int max_spheres, double coverage, int resolution) {
  if (max_spheres < 1) throw Error(strf("clump template: spheres must be >= 1 (got %d)", max_spheres));
  if (!(coverage > 0 && coverage <= 1)) throw Error(strf("clump template: coverage must be in (0, 1] (got %g)", coverage));
  const InsideTest in(m);  // throws for an open mesh
  struct Cand {
    Vec3 p;
    double d;
    bool covered;
  };
  std::vector<Cand> cand;
  const Vec3 ext = m.hi - m.lo;
  const int n = std::max(4, resolution);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) {
        const Vec3 p = m.lo + Vec3((i + 0.5) / n * ext.x(), (j + 0.5) / n * ext.y(), (k + 0.5) / n * ext.z());
        if (!in.inside(p)) continue;
        double d2 = kInf;
        for (std::size_t t = 0; t < m.tris.size(); ++t) d2 = std::min(d2, closest_on_triangle(m, static_cast<std::int32_t>(t), p).dist2);
        cand.push_back({p, std::sqrt(d2), false});
      }
  if (cand.empty()) throw Error("clump template: no point of the grid lies inside the mesh (is it too thin?)");
  std::vector<std::array<double, 4>> out;
  std::size_t covered = 0;
  while (static_cast<int>(out.size()) < max_spheres && static_cast<double>(covered) < coverage * static_cast<double>(cand.size())) {
    std::size_t best = cand.size();
    for (std::size_t q = 0; q < cand.size(); ++q)
      if (!cand[q].covered && (best == cand.size() || cand[q].d > cand[best].d)) best = q;
    if (best == cand.size()) break;
    const Cand c = cand[best];
    if (!(c.d > 1e-9 * ext.norm())) {  // on the surface: nothing to place
      cand[best].covered = true;
      ++covered;
      continue;
    }
    out.push_back({c.p.x(), c.p.y(), c.p.z(), c.d});
    for (Cand& q : cand)
      if (!q.covered && (q.p - c.p).norm() <= c.d) {
        q.covered = true;
        ++covered;
      }
    if (!cand[best].covered) {  // a candidate on the surface (d = 0) covers itself
      cand[best].covered = true;
      ++covered;
    }
  }
  return out;
}

}  // namespace scree
