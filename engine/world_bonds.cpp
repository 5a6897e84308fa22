// The World's bonds: creation, the bond pass of the step, removal with deleted balls, their
// share of the critical step and of the strain energy. The bond law is in contact/bond.hpp.
#include <algorithm>
#include <cmath>

#include "engine/core/error.hpp"
#include "engine/core/log.hpp"
#include "engine/world.hpp"

namespace scree {

namespace {

constexpr std::size_t kBondParMin = 2048;

// balls "touch within the gap" up to this relative slack of the radius sum (lattices built in
// floating point sit a rounding error apart)
constexpr double kTouchSlack = 1e-9;

std::uint64_t slot_key(std::int32_t a, std::int32_t b) {
  if (a > b) std::swap(a, b);
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(a)) << 32) | static_cast<std::uint32_t>(b);
}

}  // namespace

std::int64_t World::add_bond(Handle ha, Handle hb, const BondSpec& spec) {
  const std::size_t ia = row(ha), ib = row(hb);  // validate
  if (ia == ib) throw Error(strf("bond: ball %lld cannot be bonded to itself", static_cast<long long>(balls_.id[ia])));
  if (!(spec.gap >= 0)) throw Error(strf("bond: gap must be >= 0 (got %g)", spec.gap));
  const double ra = balls_.radius[ia], rb = balls_.radius[ib];
  const double d = (balls_.pos[ia] - balls_.pos[ib]).norm();
  if (d > (ra + rb) * (1 + kTouchSlack) + spec.gap)
    throw Error(
        strf("bond: balls %lld and %lld do not touch: their surfaces are %.4g m apart (gap %g m); bonds join touching balls, "
             "or give a larger gap",
             static_cast<long long>(balls_.id[ia]), static_cast<long long>(balls_.id[ib]), d - ra - rb, spec.gap));
  const std::uint64_t key = slot_key(ha.slot, hb.slot);
  for (const Bond& b : bd_.bonds)
    if (slot_key(b.slot_a, b.slot_b) == key)
      throw Error(strf("bond: balls %lld and %lld are already bonded (bond %lld)", static_cast<long long>(balls_.id[ia]),
                       static_cast<long long>(balls_.id[ib]), static_cast<long long>(b.id)));
  Bond b;
  init_bond(b, spec, ra, rb);
  b.id = bd_.next_id++;
  b.slot_a = ha.slot;
  b.slot_b = hb.slot;
  b.gen_a = ha.gen;
  b.gen_b = hb.gen;
  bd_.bonds.push_back(b);
  dt_dirty_ = true;
  forces_valid_ = false;
  return b.id;
}

std::size_t World::bond_all(const BondSpec& spec, const std::vector<Handle>* group) {
  if (!(spec.gap >= 0)) throw Error(strf("bond_all: gap must be >= 0 (got %g)", spec.gap));
  {
    Bond probe;  // validates the spec before anything is added
    init_bond(probe, spec, 1, 1);
  }
  const std::size_t n = balls_.size();
  if (n < 2) return 0;
  std::vector<std::uint8_t> in(n, group ? 0 : 1);
  if (group)
    for (const Handle& h : *group) in[row(h)] = 1;
  std::vector<std::uint64_t> have;
  have.reserve(bd_.bonds.size());
  for (const Bond& b : bd_.bonds) have.push_back(slot_key(b.slot_a, b.slot_b));
  std::sort(have.begin(), have.end());
  double rmax = 0;
  for (double r : balls_.radius) rmax = std::max(rmax, r);
  const double slack = 2 * rmax * kTouchSlack + spec.gap;
  CellGrid grid;
  grid.build(balls_.pos, 2 * rmax + slack);
  PairList pl;
  build_pair_list(balls_, grid, slack * (1 + 1e-12) + 1e-300, pl, !cl_.clumps.empty());
  std::size_t added = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!in[i]) continue;
    for (std::int32_t k = pl.start[i]; k < pl.start[i + 1]; ++k) {
      const auto j = static_cast<std::size_t>(pl.other[static_cast<std::size_t>(k)]);
      if (!in[j]) continue;
      const double rs = balls_.radius[i] + balls_.radius[j];
      if ((balls_.pos[i] - balls_.pos[j]).norm() > rs * (1 + kTouchSlack) + spec.gap) continue;
      const Handle a = handle_of_row(i), b = handle_of_row(j);
      if (std::binary_search(have.begin(), have.end(), slot_key(a.slot, b.slot))) continue;
      Bond bd;
      init_bond(bd, spec, balls_.radius[i], balls_.radius[j]);
      bd.id = bd_.next_id++;
      bd.slot_a = a.slot;
      bd.slot_b = b.slot;
      bd.gen_a = a.gen;
      bd.gen_b = b.gen;
      bd_.bonds.push_back(bd);
      ++added;
    }
  }
  if (added) {
    dt_dirty_ = true;
    forces_valid_ = false;
  }
  return added;
}

const Bond* World::find_bond(std::int64_t id) const {
  auto it = std::lower_bound(bd_.bonds.begin(), bd_.bonds.end(), id, [](const Bond& b, std::int64_t v) { return b.id < v; });
  return it != bd_.bonds.end() && it->id == id ? &*it : nullptr;
}

// after deletions: a bond whose ball is gone goes with it (no break event: nothing broke)
void World::remove_dead_bonds() {
  auto dead = [&](const Bond& b) { return balls_.gen_of_slot(b.slot_a) != b.gen_a || balls_.gen_of_slot(b.slot_b) != b.gen_b; };
  bd_.bonds.erase(std::remove_if(bd_.bonds.begin(), bd_.bonds.end(), dead), bd_.bonds.end());
}

// Each bond's force and moments from the increment of this step (contact/bond.hpp), evaluated in
// parallel into per-bond loads and then added to the balls serially in bond order, so the sums
// never depend on the thread count. A bond that breaks applies nothing this step: it is logged,
// its strain energy goes into the damping term, and it is removed.
void World::bond_forces(double dt_hist) {
  const std::size_t nb = bd_.bonds.size();
  bd_.load.resize(nb);
  const auto& pos = balls_.pos;
  const auto& vel = balls_.vel;
  const auto& spin = balls_.spin;
  const auto& rad = balls_.radius;
  auto eval = [&](std::size_t k) {
    Bond& b = bd_.bonds[k];
    const auto ia = static_cast<std::size_t>(balls_.row_of_slot(b.slot_a));
    const auto ib = static_cast<std::size_t>(balls_.row_of_slot(b.slot_b));
    const Vec3 d = pos[ia] - pos[ib];
    const double dist = d.norm();
    BondFrame f;
    f.n = dist > 0 ? Vec3(d / dist) : Vec3::UnitZ();
    const double overlap = rad[ia] + rad[ib] - dist;
    f.ca = rad[ia] - 0.5 * overlap;
    f.cb = rad[ib] - 0.5 * overlap;
    f.vrel = vel[ia] - vel[ib];
    f.wa = spin[ia];
    f.wb = spin[ib];
    f.dt = dt_hist;
    BondStore::Load& L = bd_.load[k];
    L.broke = update_bond(b, f);
    if (L.broke) return;
    const Vec3 nxf = f.n.cross(b.fs);
    const Vec3 m = b.mt * f.n + b.mb;
    L.f = b.fn * f.n + b.fs;
    L.ta = -f.ca * nxf + m;
    L.tb = -f.cb * nxf - m;
  };
  if (nb > kBondParMin) {
#pragma omp parallel for schedule(static)
    for (std::size_t k = 0; k < nb; ++k) eval(k);
  } else {
    for (std::size_t k = 0; k < nb; ++k) eval(k);
  }
  bool any_broke = false;
  for (std::size_t k = 0; k < nb; ++k) {
    const BondStore::Load& L = bd_.load[k];
    const Bond& b = bd_.bonds[k];
    const auto ia = static_cast<std::size_t>(balls_.row_of_slot(b.slot_a));
    const auto ib = static_cast<std::size_t>(balls_.row_of_slot(b.slot_b));
    if (L.broke) {
      any_broke = true;
      BondBreak e;
      e.step = step_ + 1;  // the step being computed (step_ counts completed steps)
      e.time = time_ + dt_hist;
      e.bond = b.id;
      e.id_a = balls_.id[ia];
      e.id_b = balls_.id[ib];
      e.tension = b.sigma / b.sn >= b.tau / b.ss;
      e.sigma = b.sigma;
      e.tau = b.tau;
      e.energy = b.strain();
      if (ledger_.acc.tracking) {
        ledger_.acc.damping += e.energy;
        bd_.released += e.energy;
      }
      bd_.breaks.push_back(e);
      continue;
    }
    balls_.force[ia] += L.f;
    balls_.force[ib] -= L.f;
    balls_.torque[ia] += L.ta;
    balls_.torque[ib] += L.tb;
  }
  if (any_broke) {
    std::size_t w = 0;
    for (std::size_t k = 0; k < nb; ++k)
      if (!bd_.load[k].broke) bd_.bonds[w++] = bd_.bonds[k];
    bd_.bonds.resize(w);
    dt_dirty_ = true;
  }
}

// The critical step of each bonded ball: the bond's stiffness added to the stiffest contact the
// ball's material can make (per pair, as the contact limit of critical_step), for translation
// sqrt(m / (k + K)) and rotation sqrt(I / ((k_s + K_s) r^2 + k_n I_b + k_s J_b)).
void World::bond_critical_step(CriticalStep& best, const std::vector<double>& kn_max, const std::vector<double>& ks_max,
                               const std::vector<double>& damp_n, const std::vector<double>& damp_s) const {
  for (const Bond& b : bd_.bonds) {
    for (const std::int32_t slot : {b.slot_a, b.slot_b}) {
      const auto i = static_cast<std::size_t>(balls_.row_of_slot(slot));
      const auto a = static_cast<std::size_t>(balls_.material[i]);
      const double m = balls_.mass[i], r = balls_.radius[i];
      const double kt = std::max(kn_max[a] + b.Kn, ks_max[a] + b.Ks);
      const double tt = std::sqrt(m / kt) * std::min(damp_n[a], damp_s[a]);
      if (tt < best.dt) {
        best = CriticalStep{tt, balls_.id[i], static_cast<std::int32_t>(a), static_cast<std::int32_t>(a), false, kt};
        best.bond = b.id;
      }
      const double kr = (ks_max[a] + b.Ks) * r * r + b.Kb + b.Kt;
      const double tr = std::sqrt(0.4 * m * r * r / kr) * damp_s[a];
      if (tr < best.dt) {
        best = CriticalStep{tr, balls_.id[i], static_cast<std::int32_t>(a), static_cast<std::int32_t>(a), true, kr};
        best.bond = b.id;
      }
    }
  }
}

double World::bond_strain() const {
  double e = 0;
  for (const Bond& b : bd_.bonds) e += b.strain();
  return e;
}

}  // namespace scree
