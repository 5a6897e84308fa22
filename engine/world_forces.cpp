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

inline double sgn(double v) { return v > 0 ? 1.0 : (v < 0 ? -1.0 : 0.0); }

}  // namespace

// Ball-ball contacts. The rows are split at pc_.split into two halves of about equal pair
// counts (fixed by the list, not by the thread count). A half scatters the pairs that stay inside
// it; a pair from the lower half to the upper one (a cross pair) is stored and added afterwards.
// Every ball sums, in this order: gravity, its in-half pairs as the partner j (ascending i), its
// pairs as i (ascending j, as one row sum), its cross pairs as j (ascending i); its walls follow
// in wall_forces. The halves write disjoint balls, so they run on two threads at once and the
// bits never depend on the thread count.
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
  // one ball-ball contact: pair k of row i; false when apart
  auto pair_contact = [&](std::size_t i, std::size_t k, Vec3& F, Vec3& ti, Vec3& tj, double& fn, double& row_max) -> bool {
    const auto j = static_cast<std::size_t>(pc_.list.other[k]);
    const Vec3 d = pos[i] - pos[j];
    const double rsum = rad[i] + rad[j];
    const double d2 = d.squaredNorm();
    if (d2 >= rsum * rsum) {
      // apart: forget the history; the gather skips pairs that do not touch
      if (pc_.touch[k]) {
        pc_.touch[k] = 0;
        pc_.hist[k] = ContactHistory{};
        if (need_aux_) pc_.aux[k] = ContactAux{};
        if (track) pc_.e_strain[k] = 0;
      }
      return false;
    }
    const double dist = std::sqrt(d2);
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
    return true;
  };
  const Vec3 g = opt_.gravity;
  const std::size_t m = std::min(pc_.split, n);
  pc_.row_fn.resize(n);
  const std::int32_t cross_end = pc_.list.start.empty() ? 0 : pc_.list.start[m];  // pairs of the lower half
  auto half = [&](std::size_t lo, std::size_t hi) {
    double row_max = 0;
    for (std::size_t i = lo; i < hi; ++i) {
      balls_.force[i] = mass[i] * g;
      balls_.torque[i].setZero();
    }
    Vec3 F, ti, tj;
    for (std::size_t i = lo; i < hi; ++i) {
      Vec3 fo = Vec3::Zero(), to = Vec3::Zero();
      double fn = 0;
      for (std::int32_t kk = pc_.list.start[i]; kk < pc_.list.start[i + 1]; ++kk) {
        const auto k = static_cast<std::size_t>(kk);
        if (!pair_contact(i, k, F, ti, tj, fn, row_max)) continue;
        const auto j = static_cast<std::size_t>(pc_.list.other[k]);
        fo += F;
        to += ti;
        if (j < hi) {
          balls_.force[j] -= F;
          balls_.torque[j] += tj;
        } else {
          // a cross pair: added to j after both halves
          pc_.pf[k] = F;
          pc_.ptj[k] = tj;
        }
      }
      // every in-half contribution to row i came from an earlier row, so it is complete here
      balls_.force[i] += fo;
      balls_.torque[i] += to;
      pc_.row_fn[i] = fn;
    }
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
  // the upper half's cross pairs (a prefix of each reverse row: they come from the lowest rows)
  par_for(n - m, [&](std::size_t q) {
    const std::size_t i = m + q;
    for (std::int32_t r = pc_.list.rstart[i]; r < pc_.list.rstart[i + 1]; ++r) {
      const std::int32_t k = pc_.list.rpair[static_cast<std::size_t>(r)];
      if (k >= cross_end) break;
      if (!pc_.touch[static_cast<std::size_t>(k)]) continue;
      balls_.force[i] -= pc_.pf[static_cast<std::size_t>(k)];
      balls_.torque[i] += pc_.ptj[static_cast<std::size_t>(k)];
    }
  });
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

void World::body_and_clump_loads(double dt_hist) {
  if (!bo_.bodies.empty()) body_loads(dt_hist);
  if (!cl_.clumps.empty()) clump_loads();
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
      // a clump member's damping acts on its clump's resultant (clump_damping): its row's is zero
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
    if (!cl_.clumps.empty()) clump_damping(dt_hist);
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
