// The force phases of a step: ball-ball pairs, ball-plane contacts, the body and clump loads
// and local damping (the mesh narrow phase is in world_bodies.cpp, bonds in world_bonds.cpp).
#include <omp.h>

#include <algorithm>
#include <cmath>

#include "engine/contact/models.hpp"
#include "engine/core/parallel.hpp"
#include "engine/world.hpp"

namespace scree {

namespace {

// without a branch: the signs follow the motion and would mispredict half the time
inline double sgn(double v) { return static_cast<double>((v > 0) - (v < 0)); }

/// Up to four touching ball-ball pairs of one model, waiting to be evaluated together.
struct LaneBatch {
  int n = 0;
  std::int32_t model = 0;
  std::int32_t i[kLanes], j[kLanes], k[kLanes];
  const PairParams* p[kLanes];
};

inline Vec3 lane(const V3<Lanes>& v, int l) { return {v.x[l], v.y[l], v.z[l]}; }

}  // namespace

// Ball-ball contacts. The rows are split at pc_.split into two halves of about equal pair
// counts (fixed by the list, not by the thread count). A half visits its rows in order; a touching
// pair of a model with a lane form (linear, Hertz-Mindlin; no rolling resistance) waits in a batch
// and is evaluated with three others at once (lanes.hpp), any other is evaluated at once. Results
// are added in that order of evaluation: to i, and to j when j is in the same half; a pair from
// the lower half to the upper one (a cross pair) stores its force and torque on j, which are added
// to j after both halves, in ascending i. Every ball starts from gravity; its walls follow in
// wall_forces. The order depends only on the list and the pairs' models, and the halves write
// disjoint balls, so they run on two threads at once and the bits never depend on the thread count.
void World::pair_forces(double dt_hist) {
  if (mats_.changed()) mats_.resolve();
  const std::size_t n = balls_.size();
  const bool track = ledger_.acc.tracking;
  auto& pos = balls_.pos;
  auto& vel = balls_.vel;
  auto& spin = balls_.spin;
  auto& rad = balls_.radius;
  auto& mat = balls_.material;
  const auto& mass = balls_.mass;
  // pair k came apart: forget its history
  auto forget_pair = [&](std::size_t k, bool tracking) {
    if (!pc_.touch[k]) return;
    pc_.touch[k] = 0;
    pc_.hist[k] = ContactHistory{};
    if (need_aux_) pc_.aux[k] = ContactAux{};
    if (tracking) pc_.e_strain[k] = 0;
  };
  // the touching pairs of a batch, four lanes at once (lanes past b.n repeat lane 0 and are
  // dropped); each contact's results go to apply(i, j, k, F, ti, tj, |Fn|) in batch order.
  // Returns the largest overlap relative to the smaller radius.
  auto pair_lanes = [&](const LaneBatch& b, double dt, bool tracking, auto&& apply) {
    // lanes past b.n repeat lane 0; each input is built from four scalars in registers (a
    // vector load after four scalar stores would stall on store forwarding)
    std::size_t I[kLanes], J[kLanes], K[kLanes];
    const PairParams* P[kLanes];
    for (int l = 0; l < kLanes; ++l) {
      const int q = l < b.n ? l : 0;
      I[l] = static_cast<std::size_t>(b.i[q]), J[l] = static_cast<std::size_t>(b.j[q]), K[l] = static_cast<std::size_t>(b.k[q]);
      P[l] = b.p[q];
    }
    auto gather = [&](auto&& get) { return Lanes{get(0), get(1), get(2), get(3)}; };
    const Lanes dx = gather([&](int l) { return pos[I[l]].x() - pos[J[l]].x(); });
    const Lanes dy = gather([&](int l) { return pos[I[l]].y() - pos[J[l]].y(); });
    const Lanes dz = gather([&](int l) { return pos[I[l]].z() - pos[J[l]].z(); });
    const Lanes vx = gather([&](int l) { return vel[I[l]].x() - vel[J[l]].x(); });
    const Lanes vy = gather([&](int l) { return vel[I[l]].y() - vel[J[l]].y(); });
    const Lanes vz = gather([&](int l) { return vel[I[l]].z() - vel[J[l]].z(); });
    const Lanes wix = gather([&](int l) { return spin[I[l]].x(); }), wiy = gather([&](int l) { return spin[I[l]].y(); });
    const Lanes wiz = gather([&](int l) { return spin[I[l]].z(); }), wjx = gather([&](int l) { return spin[J[l]].x(); });
    const Lanes wjy = gather([&](int l) { return spin[J[l]].y(); }), wjz = gather([&](int l) { return spin[J[l]].z(); });
    const Lanes ri = gather([&](int l) { return rad[I[l]]; }), rj = gather([&](int l) { return rad[J[l]]; });
    const Lanes mi = gather([&](int l) { return mass[I[l]]; }), mj = gather([&](int l) { return mass[J[l]]; });
    const Lanes hx = gather([&](int l) { return pc_.hist[K[l]].shear.x(); });
    const Lanes hy = gather([&](int l) { return pc_.hist[K[l]].shear.y(); });
    const Lanes hz = gather([&](int l) { return pc_.hist[K[l]].shear.z(); });
    ParamsOf<Lanes> p;
    p.kn = gather([&](int l) { return P[l]->kn; }), p.ks = gather([&](int l) { return P[l]->ks; });
    p.mu = gather([&](int l) { return P[l]->mu; }), p.zeta_n = gather([&](int l) { return P[l]->zeta_n; });
    p.zeta_s = gather([&](int l) { return P[l]->zeta_s; }), p.e_star = gather([&](int l) { return P[l]->e_star; });
    p.g_star = gather([&](int l) { return P[l]->g_star; }), p.beta = gather([&](int l) { return P[l]->beta; });
    p.clip = gather([&](int l) { return P[l]->clip_normal ? 1.0 : 0.0; });
    // the contact frame, as pair_contact below builds it for one contact
    const Lanes zero = splat<Lanes>(0), one = splat<Lanes>(1), half_ = splat<Lanes>(0.5);
    const Lanes rsum = ri + rj;
    const Lanes dist = vsqrt(dx * dx + dy * dy + dz * dz);
    const LaneMask spaced = dist > zero;  // centres apart (coincident ones take n = z, as pair_contact does)
    const Lanes dd = sel(spaced, dist, one);
    FrameOf<Lanes> f;
    f.n = {sel(spaced, dx / dd, zero), sel(spaced, dy / dd, zero), sel(spaced, dz / dd, one)};
    f.overlap = rsum - dist;
    const Lanes ci = ri - half_ * f.overlap, cj = rj - half_ * f.overlap;
    const V3<Lanes> vrel{vx, vy, vz};
    f.vn = dot(vrel, f.n);
    const V3<Lanes> w = ci * V3<Lanes>{wix, wiy, wiz} + cj * V3<Lanes>{wjx, wjy, wjz};
    f.vt = vrel - f.vn * f.n - cross(w, f.n);
    f.r_eff = ri * rj / rsum;
    f.m_eff = mi * mj / (mi + mj);
    f.dt = splat<Lanes>(dt);
    V3<Lanes> shear{hx, hy, hz};
    ResultOf<Lanes> r;
    contact_force_lanes(b.model, f, p, shear, r);
    const V3<Lanes> nxt = cross(f.n, r.ft);
    const V3<Lanes> ti = -ci * nxt, tj = -cj * nxt;
    const Lanes rel = f.overlap / sel(rj < ri, rj, ri);
    double row_max = 0;
    for (int l = 0; l < b.n; ++l) {
      const std::size_t i = I[l], j = J[l], k = K[l];
      pc_.touch[k] = 1;
      pc_.hist[k].shear = lane(shear, l);
      apply(i, j, k, lane(r.force, l), lane(ti, l), lane(tj, l), r.normal[l]);
      if (tracking) {
        pc_.e_strain[k] = r.strain[l];
        pc_.e_damp[k] += r.damping_work[l];
        pc_.e_fric[k] += r.friction_work[l];
      }
      row_max = std::max(row_max, rel[l]);
    }
    return row_max;
  };
  // one touching ball-ball contact, pair k of row i (the row loop has tested the overlap)
  auto pair_contact = [&](std::size_t i, std::size_t k, Vec3& F, Vec3& ti, Vec3& tj, double& fn, double& row_max) {
    const auto j = static_cast<std::size_t>(pc_.list.other[k]);
    const Vec3 d = pos[i] - pos[j];
    const double rsum = rad[i] + rad[j];
    const double dist = std::sqrt(d.squaredNorm());
    ContactFrame f;
    f.n = dist > 0 ? Vec3(d / dist) : Vec3::UnitZ();
    f.overlap = rsum - dist;
    const double ci = rad[i] - 0.5 * f.overlap, cj = rad[j] - 0.5 * f.overlap;
    const Vec3 vrel = vel[i] - vel[j];
    f.vn = vrel.dot(f.n);
    f.vt = vrel - f.vn * f.n - (ci * spin[i] + cj * spin[j]).cross(f.n);
    f.r_eff = rad[i] * rad[j] / rsum;
    f.m_eff = mass[i] * mass[j] / (mass[i] + mass[j]);
    f.dt = dt_hist;
    pc_.touch[k] = 1;
    const PairParams& p = mats_.pair(mat[i], mat[j]);
    ContactResult r = contact_force(f, p, pc_.hist[k], need_aux_ ? &pc_.aux[k] : nullptr);
    F = r.force;
    fn += r.normal;
    const Vec3 nxt = f.n.cross(r.ft);
    ti = -ci * nxt;
    tj = -cj * nxt;
    if (p.mu_roll > 0) {
      const Vec3 mr = rolling_moment(f, p, spin[i] - spin[j], r);
      ti += mr;
      tj -= mr;
    }
    if (track) {
      pc_.e_strain[k] = r.strain;
      pc_.e_damp[k] += r.damping_work;
      pc_.e_fric[k] += r.friction_work;
    }
    row_max = std::max(row_max, f.overlap / std::min(rad[i], rad[j]));
  };
  const Vec3 g = opt_.gravity;
  const std::size_t m = std::min(pc_.split, n);
  pc_.row_fn.resize(n);
  // the cross pairs go to a vector on a cache line of its own (its buffer reused): the lower
  // half grows it while the upper half reads the members of pc_ next to pc_.cross
  struct alignas(64) CrossBuffer {
    std::vector<PairContacts::CrossLoad> v;
  } cross_buf;
  std::vector<PairContacts::CrossLoad>& cross = cross_buf.v;
  cross.swap(pc_.cross);
  cross.clear();
  auto half = [&](std::size_t lo, std::size_t hi) {
    double row_max = 0;
    for (std::size_t i = lo; i < hi; ++i) {
      balls_.force[i] = mass[i] * g;
      balls_.torque[i].setZero();
      pc_.row_fn[i] = 0;
    }
    // one contact's results into the sums: i's now, j's now when j is in this half, else later
    auto apply = [&](std::size_t i, std::size_t j, std::size_t k, const Vec3& F, const Vec3& ti, const Vec3& tj, double normal) {
      balls_.force[i] += F;
      balls_.torque[i] += ti;
      pc_.row_fn[i] += normal;
      if (j < hi) {
        balls_.force[j] -= F;
        balls_.torque[j] += tj;
      } else {
        // a cross pair (only the lower half has them, on one thread): added to j after both halves
        cross.push_back({static_cast<std::int32_t>(k), static_cast<std::int32_t>(j), F, tj});
      }
    };
    // touching pairs of a model with a lane form wait here, four at a time (same model)
    LaneBatch b;
    auto flush = [&] {
      if (b.n > 0) row_max = std::max(row_max, pair_lanes(b, dt_hist, track, apply));
      b.n = 0;
    };
    Vec3 F, ti, tj;
    for (std::size_t i = lo; i < hi; ++i) {
      for (std::int32_t kk = pc_.list.start[i]; kk < pc_.list.start[i + 1]; ++kk) {
        const auto k = static_cast<std::size_t>(kk);
        const auto j = static_cast<std::size_t>(pc_.list.other[k]);
        const double rsum = rad[i] + rad[j];
        if ((pos[i] - pos[j]).squaredNorm() >= rsum * rsum) {
          forget_pair(k, track);
          continue;
        }
        const PairParams& p = mats_.pair(mat[i], mat[j]);
        if (p.mu_roll == 0 && model_has_lanes(p.model)) {
          if (b.n > 0 && b.model != p.model) flush();
          b.model = p.model;
          b.i[b.n] = static_cast<std::int32_t>(i);
          b.j[b.n] = static_cast<std::int32_t>(j);
          b.k[b.n] = kk;
          b.p[b.n] = &p;
          if (++b.n == kLanes) flush();
          continue;
        }
        double fn = 0;
        pair_contact(i, k, F, ti, tj, fn, row_max);
        apply(i, j, k, F, ti, tj, fn);
      }
    }
    flush();
    return row_max;
  };
  double rel[2] = {0, 0};
  if (n > kParMin && omp_get_max_threads() > 1) {
#pragma omp parallel for schedule(static, 1) num_threads(2)
    for (int h = 0; h < 2; ++h) rel[h] = h == 0 ? half(0, m) : half(m, n);
  } else {
    rel[0] = half(0, m);
    rel[1] = half(m, n);
  }
  max_rel_overlap_ = std::max(rel[0], rel[1]);
  // the cross pairs into their upper-half balls, in ascending pair order (the four-contact
  // batches apply out of order): each ball's sum is the same whatever the thread count
  auto by_pair = [](const PairContacts::CrossLoad& a, const PairContacts::CrossLoad& b) { return a.k < b.k; };
  if (!std::is_sorted(cross.begin(), cross.end(), by_pair)) std::sort(cross.begin(), cross.end(), by_pair);
  for (const PairContacts::CrossLoad& c : cross) {
    balls_.force[static_cast<std::size_t>(c.j)] -= c.f;
    balls_.torque[static_cast<std::size_t>(c.j)] += c.tj;
  }
  cross.swap(pc_.cross);
}

// Ball-plane contacts, after every pair contribution to a ball's sums; then each plane's
// reaction (minus the sum of its contact forces).
void World::wall_forces(double dt_hist) {
  if (pw_.planes.empty()) return;
  const bool track = ledger_.acc.tracking;
  auto& pos = balls_.pos;
  auto& vel = balls_.vel;
  auto& spin = balls_.spin;
  auto& rad = balls_.radius;
  auto& mat = balls_.material;
  const auto& mass = balls_.mass;
  // the wall contacts of ball i, added to its sums
  auto wall_contacts = [&](std::size_t i, Vec3& fsum, Vec3& tsum, double& fn, double& row_max) {
    for (std::int32_t kk = pw_.start[i]; kk < pw_.start[i + 1]; ++kk) {
      const auto k = static_cast<std::size_t>(kk);
      const Plane& pl = pw_.planes[static_cast<std::size_t>(pw_.plane[k])];
      const double dd = (pos[i] - pl.point).dot(pl.normal);
      const double overlap = rad[i] - std::abs(dd);
      if (overlap <= 0) {
        if (pw_.touch[k]) {
          pw_.touch[k] = 0;
          pw_.hist[k] = ContactHistory{};
          if (need_aux_) pw_.aux[k] = ContactAux{};
          if (track) pw_.e_strain[k] = 0;
        }
        pw_.f[k].setZero();
        continue;
      }
      ContactFrame f;
      f.n = dd >= 0 ? pl.normal : Vec3(-pl.normal);
      f.overlap = overlap;
      const double ci = std::abs(dd);
      const Vec3 vrel = vel[i] - pl.vel;
      f.vn = vrel.dot(f.n);
      f.vt = vrel - f.vn * f.n - (ci * spin[i]).cross(f.n);
      f.r_eff = rad[i];
      f.m_eff = mass[i];
      f.dt = dt_hist;
      pw_.touch[k] = 1;
      const PairParams& p = mats_.pair(mat[i], pl.material);
      ContactResult r = contact_force(f, p, pw_.hist[k], need_aux_ ? &pw_.aux[k] : nullptr);
      fsum += r.force;
      tsum += -ci * f.n.cross(r.ft);
      if (p.mu_roll > 0) tsum += rolling_moment(f, p, spin[i], r);
      fn += r.normal;
      pw_.f[k] = r.force;
      if (track) {
        pw_.e_strain[k] = r.strain;
        pw_.e_damp[k] += r.damping_work;
        pw_.e_fric[k] += r.friction_work;
        // work done on the ball by the moving wall
        pw_.e_bound[k] += r.force.dot(pl.vel) * dt_hist;
      }
      row_max = std::max(row_max, overlap / rad[i]);
    }
  };
  // only the rows with plane candidates (each ball's planes after all of its pairs)
  const double max_rel = par_max(pw_.rows.size(), [&](std::size_t q) {
    const auto i = static_cast<std::size_t>(pw_.rows[q]);
    double row_max = 0;
    wall_contacts(i, balls_.force[i], balls_.torque[i], pc_.row_fn[i], row_max);
    return row_max;
  });
  max_rel_overlap_ = std::max(max_rel_overlap_, max_rel);
  // wall reactions (sequential, cheap: only the wall contacts)
  for (Plane& p : pw_.planes) p.force.setZero();
  for (std::size_t k = 0; k < pw_.f.size(); ++k)
    if (pw_.touch[k]) pw_.planes[static_cast<std::size_t>(pw_.plane[k])].force -= pw_.f[k];
}

void World::body_and_clump_loads(double dt_hist, double dt_kick) {
  if (!bo_.bodies.empty()) body_loads(dt_hist);
  if (!cl_.clumps.empty()) clump_loads(dt_hist, dt_kick);
}

// Local damping (thesis eq. 2.4.1 per component): opposes each velocity component with a
// fraction of that component of the unbalanced force; a clump's acts on its resultant.
void World::local_damping(double dt_hist) {
  const std::size_t n = balls_.size();
  const bool track = ledger_.acc.tracking;
  const auto& vel = balls_.vel;
  const auto& spin = balls_.spin;
  const auto& mat = balls_.material;
  any_local_damping_ = false;
  for (std::int32_t mi = 1; mi < mats_.size(); ++mi)
    if (mats_[mi].local_damping > 0) any_local_damping_ = true;
  if (any_local_damping_) {
    fdamp_.resize(n);
    tdamp_.resize(n);
    double work = 0;
    const bool clumped = !cl_.clumps.empty();
    par_for(n, [&](std::size_t i) {
      // a clump member's damping acts on its clump's resultant (clump_loads): its row's is zero
      if (clumped && balls_.owner[i] >= 0) {
        fdamp_[i].setZero();
        tdamp_[i].setZero();
        return;
      }
      const double a = mats_[mat[i]].local_damping;
      Vec3 fd, td;
      for (int c = 0; c < 3; ++c) {
        fd[c] = -a * std::abs(balls_.force[i][c]) * sgn(vel[i][c]);
        td[c] = -a * std::abs(balls_.torque[i][c]) * sgn(spin[i][c]);
      }
      fdamp_[i] = fd;
      tdamp_[i] = td;
    });
    // (a clump's own damping acts on its resultant, in clump_loads)
    if (track) {
      work = det_sum(n, [&](std::size_t i) {
        if (!cl_.clumps.empty() && balls_.owner[i] >= 0) return 0.0;
        return -(fdamp_[i].dot(vel[i]) + tdamp_[i].dot(spin[i])) * dt_hist;
      });
      ledger_.acc.damping += work;
    }
  }
}

}  // namespace scree
