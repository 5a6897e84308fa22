#include "engine/world.hpp"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <optional>

#include "engine/contact/models.hpp"
#include "engine/contact/registry.hpp"
#include "engine/core/error.hpp"
#include "engine/core/log.hpp"
#include "engine/core/parallel.hpp"

namespace scree {

namespace {

std::uint64_t key_of(std::int64_t a, std::int64_t b) {
  return (static_cast<std::uint64_t>(a) << 32) ^ static_cast<std::uint64_t>(b);
}

inline double sgn(double v) { return v > 0 ? 1.0 : (v < 0 ? -1.0 : 0.0); }

}  // namespace

World::World(const WorldOptions& opt) : opt_(opt), rng_(opt.seed) {
  if (!opt_.dt_auto && !(opt_.dt > 0)) throw Error(strf("dt must be > 0 (got %g)", opt_.dt));
  if (!(opt_.safety > 0)) throw Error(strf("safety must be > 0 (got %g)", opt_.safety));
  acc_.tracking = opt_.energy;
}

std::int32_t World::add_material(const Material& m) {
  dt_dirty_ = true;
  return mats_.add(m);
}

void World::set_contact(const ContactSpec& spec) {
  mats_.set_contact(spec);
  list_valid_ = false;  // a model with extra history needs its arrays at the next build
  dt_dirty_ = true;
  forces_valid_ = false;
}

Handle World::add_ball(const BallSpec& s) {
  if (!(s.radius > 0)) throw Error(strf("ball: radius must be > 0 (got %g)", s.radius));
  if (s.material <= 0 || s.material >= mats_.size()) throw Error("ball: a ball needs a material (not 'rigid')");
  const Material& m = mats_[s.material];
  const std::size_t i = balls_.push_back_default();
  balls_.pos[i] = s.pos;
  balls_.vel[i] = s.vel;
  balls_.spin[i] = s.spin;
  balls_.pos0[i] = s.pos;
  balls_.radius[i] = s.radius;
  const double mass = 4.0 / 3.0 * kPi * s.radius * s.radius * s.radius * m.density;
  balls_.mass[i] = mass;
  balls_.inv_mass[i] = 1.0 / mass;
  balls_.inv_inertia[i] = 1.0 / (0.4 * mass * s.radius * s.radius);
  balls_.material[i] = s.material;
  balls_.owner[i] = -1;
  balls_.id[i] = next_id_++;
  std::int32_t slot;
  if (!free_slots_.empty()) {
    slot = free_slots_.back();
    free_slots_.pop_back();
  } else {
    slot = static_cast<std::int32_t>(row_of_slot_.size());
    row_of_slot_.push_back(-1);
    gen_of_slot_.push_back(0);
    deleted_id_.push_back(-1);
    deleted_step_.push_back(-1);
  }
  row_of_slot_[static_cast<std::size_t>(slot)] = static_cast<std::int32_t>(i);
  balls_.slot[i] = slot;
  list_valid_ = false;
  forces_valid_ = false;
  dt_dirty_ = true;
  return Handle{slot, gen_of_slot_[static_cast<std::size_t>(slot)]};
}

bool World::alive(Handle h) const {
  return h.slot >= 0 && static_cast<std::size_t>(h.slot) < row_of_slot_.size() &&
         gen_of_slot_[static_cast<std::size_t>(h.slot)] == h.gen && row_of_slot_[static_cast<std::size_t>(h.slot)] >= 0;
}

std::size_t World::row(Handle h) const {
  if (!alive(h)) {
    if (h.slot >= 0 && static_cast<std::size_t>(h.slot) < row_of_slot_.size()) {
      // the slot may have been reused; the handle still names the ball it was made for only if gen matches
      if (gen_of_slot_[static_cast<std::size_t>(h.slot)] == h.gen + 1 || row_of_slot_[static_cast<std::size_t>(h.slot)] < 0)
        throw Error(strf("ball %lld was deleted at step %lld", static_cast<long long>(deleted_id_[static_cast<std::size_t>(h.slot)]),
                         static_cast<long long>(deleted_step_[static_cast<std::size_t>(h.slot)])));
    }
    throw Error("stale ball handle (the ball was deleted)");
  }
  return static_cast<std::size_t>(row_of_slot_[static_cast<std::size_t>(h.slot)]);
}

Handle World::handle_of_row(std::size_t r) const {
  const std::int32_t slot = balls_.slot[r];
  return Handle{slot, gen_of_slot_[static_cast<std::size_t>(slot)]};
}

void World::set_ball_material(Handle h, std::int32_t material) {
  const std::size_t i = row(h);
  if (material <= 0 || material >= mats_.size()) throw Error("set_material: a ball needs a material (not 'rigid')");
  if (balls_.owner[i] >= 0) throw Error(strf("ball %lld is a member of clump %d: its material is the clump's", static_cast<long long>(balls_.id[i]), balls_.owner[i] + 1));
  const double r = balls_.radius[i];
  const double mass = 4.0 / 3.0 * kPi * r * r * r * mats_[material].density;
  if (!(mass > 0)) throw Error("set_material: material '" + mats_[material].name + "' needs a density > 0");
  balls_.material[i] = material;
  balls_.mass[i] = mass;
  balls_.inv_mass[i] = 1.0 / mass;
  balls_.inv_inertia[i] = 1.0 / (0.4 * mass * r * r);
  touch_balls(true);  // the pair's model may need other per-contact arrays: rebuild the list
}

void World::delete_ball(Handle h) {
  const std::size_t r = row(h);  // validates
  if (balls_.owner[r] >= 0)
    throw Error(strf("ball %lld is a member of clump %d: delete the clump instead", static_cast<long long>(balls_.id[r]), balls_.owner[r] + 1));
  if (std::find(pending_delete_.begin(), pending_delete_.end(), h.slot) == pending_delete_.end()) pending_delete_.push_back(h.slot);
}

std::size_t World::add_plane(const Vec3& point, const Vec3& normal, std::int32_t material, const Vec3& vel) {
  const double len = normal.norm();
  if (!(len > 0) || !std::isfinite(len)) throw Error("plane: normal must be a non-zero vector");
  if (material < 0 || material >= mats_.size()) throw Error("plane: unknown material");
  Plane p;
  p.point = point;
  p.normal = normal / len;
  p.vel = vel;
  p.material = material;
  p.id = next_wall_id_++;
  planes_.push_back(p);
  list_valid_ = false;
  forces_valid_ = false;
  dt_dirty_ = true;
  return planes_.size() - 1;
}

// ---------------------------------------------------------------- time step

double World::dt() {
  if (dt_dirty_) recompute_dt();
  return dt_;
}

void World::set_dt(double dt) {
  if (!(dt > 0) || !std::isfinite(dt)) throw Error(strf("dt must be > 0 (got %g)", dt));
  opt_.dt_auto = false;
  opt_.dt = dt;
  dt_dirty_ = true;
}

void World::set_dt_auto(double safety) {
  if (!(safety > 0)) throw Error(strf("safety must be > 0 (got %g)", safety));
  opt_.dt_auto = true;
  opt_.safety = safety;
  dt_dirty_ = true;
}

CriticalStep World::critical_step() {
  if (mats_.changed()) mats_.resolve();
  // the materials present: every ball material and every wall material
  const std::int32_t nm = mats_.size();
  std::vector<std::uint8_t> present(static_cast<std::size_t>(nm), 0);
  std::vector<std::size_t> count(static_cast<std::size_t>(nm), 0);
  for (std::int32_t m : balls_.material) {
    present[static_cast<std::size_t>(m)] = 1;
    ++count[static_cast<std::size_t>(m)];
  }
  for (const Plane& p : planes_) present[static_cast<std::size_t>(p.material)] = 1;
  for (const MeshWall& m : meshes_)
    if (m.contact) present[static_cast<std::size_t>(m.material)] = 1;
  // a pair can occur between two present materials, and within one only if two objects have it
  auto can_meet = [&](std::int32_t a, std::int32_t b) {
    return present[static_cast<std::size_t>(a)] && present[static_cast<std::size_t>(b)] &&
           (a != b || count[static_cast<std::size_t>(a)] >= 2 || std::any_of(planes_.begin(), planes_.end(), [&](const Plane& p) { return p.material == a; }) ||
            std::any_of(meshes_.begin(), meshes_.end(), [&](const MeshWall& m) { return m.contact && m.material == a; }));
  };
  // stiffest contact each material can make, with the dashpot's reduction of the stable step
  std::vector<double> kn_max(static_cast<std::size_t>(nm), 0), ks_max(static_cast<std::size_t>(nm), 0);
  std::vector<std::int32_t> kn_arg(static_cast<std::size_t>(nm), -1), ks_arg(static_cast<std::size_t>(nm), -1);
  std::vector<double> damp_n(static_cast<std::size_t>(nm), 1), damp_s(static_cast<std::size_t>(nm), 1);
  for (std::int32_t a = 1; a < nm; ++a) {
    if (!present[static_cast<std::size_t>(a)]) continue;
    for (std::int32_t b = 0; b < nm; ++b) {
      // conservative: a lone ball's own material counts, it may meet a ball added later
      if (!present[static_cast<std::size_t>(b)]) continue;
      const PairParams& p = mats_.pair(a, b);
      // a dashpot of ratio zeta shortens the stable step by sqrt(1 + zeta^2) - zeta
      const double fn = (std::sqrt(1 + p.zeta_n * p.zeta_n) - p.zeta_n) / normal_stiffening(p);  // unloading may be stiffer
      const double fs = std::sqrt(1 + p.zeta_s * p.zeta_s) - p.zeta_s;
      if (p.kn / (fn * fn) > kn_max[static_cast<std::size_t>(a)] / (damp_n[static_cast<std::size_t>(a)] * damp_n[static_cast<std::size_t>(a)])) {
        kn_max[static_cast<std::size_t>(a)] = p.kn;
        kn_arg[static_cast<std::size_t>(a)] = b;
        damp_n[static_cast<std::size_t>(a)] = fn;
      }
      if (p.ks / (fs * fs) > ks_max[static_cast<std::size_t>(a)] / (damp_s[static_cast<std::size_t>(a)] * damp_s[static_cast<std::size_t>(a)])) {
        ks_max[static_cast<std::size_t>(a)] = p.ks;
        ks_arg[static_cast<std::size_t>(a)] = b;
        damp_s[static_cast<std::size_t>(a)] = fs;
      }
    }
  }
  // every pair that can occur must have what its model reads
  // (and a model's own rule for the balls, e.g. a Rayleigh time, replaces the spring rule)
  std::vector<std::uint32_t> ball_rules(static_cast<std::size_t>(nm), 0);
  for (std::int32_t a = 1; a < nm; ++a) {
    for (std::int32_t b = 0; b < nm; ++b) {
      if (!can_meet(a, b)) continue;
      const PairParams& p = mats_.pair(a, b);
      check_model_inputs(p, mats_[a], mats_[b]);
      ball_rules[static_cast<std::size_t>(a)] |= ball_rule(p);
    }
  }
  CriticalStep best;
  for (std::size_t i = 0; i < balls_.size(); ++i) {
    if (const std::uint32_t rules = ball_rules[static_cast<std::size_t>(balls_.material[i])]) {
      const double t = ball_rule_step(rules, mats_[balls_.material[i]], balls_.radius[i]);
      if (t < best.dt) best = CriticalStep{t, balls_.id[i], balls_.material[i], balls_.material[i], false, 0.0};
    }
  }
  for (std::size_t i = 0; i < balls_.size(); ++i) {
    if (ball_rules[static_cast<std::size_t>(balls_.material[i])]) continue;
    const auto a = static_cast<std::size_t>(balls_.material[i]);
    const double m = balls_.mass[i];
    const double r = balls_.radius[i];
    // translation: sqrt(m/kn) (thesis eq. 2.2.1)
    if (kn_max[a] > 0) {
      const double t = std::sqrt(m / kn_max[a]) * damp_n[a];
      if (t < best.dt) best = CriticalStep{t, balls_.id[i], static_cast<std::int32_t>(a), kn_arg[a], false, kn_max[a]};
    }
    // rotation: sqrt(I/(ks r^2)); eq. 2.2.1 writes sqrt(I/ks), whose units only work with the lever arm
    if (ks_max[a] > 0) {
      const double inertia = 0.4 * m * r * r;
      const double t = std::sqrt(inertia / (ks_max[a] * r * r)) * damp_s[a];
      if (t < best.dt) best = CriticalStep{t, balls_.id[i], static_cast<std::int32_t>(a), ks_arg[a], true, ks_max[a]};
    }
  }
  // a cable on a body: the spring-mass step of the body's translation and rotation
  for (std::size_t bi = 0; bi < bodies_.size(); ++bi) {
    double k = 0, kr2 = 0, c_sum = 0;
    for (const Cable& c : cables_) {
      if (c.body != static_cast<std::int32_t>(bi)) continue;
      k += c.stiffness;
      c_sum += c.damping;
      kr2 += c.stiffness * (c.hitch_local - bodies_[bi].cg_local).squaredNorm();
    }
    if (!(k > 0)) continue;
    const RigidBody& rb = bodies_[bi].rb;
    // a dashpot of ratio zeta shortens the stable step by sqrt(1 + zeta^2) - zeta
    const double zeta = c_sum / (2 * std::sqrt(k * rb.mass()));
    double t = std::sqrt(rb.mass() / k) * (std::sqrt(1 + zeta * zeta) - zeta);
    if (kr2 > 0) t = std::min(t, std::sqrt(rb.moments().minCoeff() / kr2) * (std::sqrt(1 + zeta * zeta) - zeta));
    if (t < best.dt) {
      best = CriticalStep{t, -1, -1, -1, false, k};
      best.body = static_cast<std::int32_t>(bi);
    }
  }
  if (!bonds_.empty()) bond_critical_step(best, kn_max, ks_max, damp_n, damp_s);
  return best;
}

void World::recompute_dt() {
  dt_dirty_ = false;
  const CriticalStep c = critical_step();
  if (opt_.dt_auto) {
    if (!std::isfinite(c.dt)) {
      dt_ = 1e-4;  // nothing to limit it yet (no balls); any value will be recomputed
      return;
    }
    const double nd = opt_.safety * c.dt;
    if (nd != dt_ && c.body >= 0)
      log_line(LogLevel::info, strf("dt = %.4g s (safety %.3g x critical %.4g s): limited by the cables of body %d (%.4g N/m in all)", nd,
                                    opt_.safety, c.dt, c.body + 1, c.stiffness));
    else if (nd != dt_ && c.bond >= 0)
      log_line(LogLevel::info, strf("dt = %.4g s (safety %.3g x critical %.4g s): limited by ball %lld (%s) and its bond %lld, %s stiffness %.4g %s",
                                    nd, opt_.safety, c.dt, static_cast<long long>(c.ball_id), mats_[c.material].name.c_str(),
                                    static_cast<long long>(c.bond), c.rotational ? "rotational" : "translational", c.stiffness,
                                    c.rotational ? "N m/rad" : "N/m"));
    else if (nd != dt_ && c.stiffness == 0)
      log_line(LogLevel::info, strf("dt = %.4g s (safety %.3g x critical %.4g s): the Rayleigh time of ball %lld (%s)", nd, opt_.safety, c.dt,
                                    static_cast<long long>(c.ball_id), mats_[c.material].name.c_str()));
    else if (nd != dt_)
      log_line(LogLevel::info,
               strf("dt = %.4g s (safety %.3g x critical %.4g s): limited by ball %lld (%s) against %s, %s stiffness %.4g N/m",
                    nd, opt_.safety, c.dt, static_cast<long long>(c.ball_id), mats_[c.material].name.c_str(),
                    mats_[c.other].name.c_str(), c.rotational ? "shear" : "normal", c.stiffness));
    dt_ = nd;
  } else {
    dt_ = opt_.dt;
    if (std::isfinite(c.dt) && dt_ > c.dt && c.body >= 0)
      log_line(LogLevel::warn, strf("fixed dt = %.4g s is %.3g x the critical step %.4g s of the cables of body %d: the run may diverge", dt_,
                                    dt_ / c.dt, c.dt, c.body + 1));
    else if (std::isfinite(c.dt) && dt_ > c.dt)
      log_line(LogLevel::warn, strf("fixed dt = %.4g s is %.3g x the critical step %.4g s (ball %lld, %s against %s): the run may diverge",
                                    dt_, dt_ / c.dt, c.dt, static_cast<long long>(c.ball_id), mats_[c.material].name.c_str(),
                                    mats_[c.other].name.c_str()));
  }
}

void World::apply_edits() {
  if (pending_delete_.empty()) return;
  std::sort(pending_delete_.begin(), pending_delete_.end());
  for (std::int32_t slot : pending_delete_) {
    const auto s = static_cast<std::size_t>(slot);
    const std::int32_t r = row_of_slot_[s];
    if (r < 0) continue;
    deleted_id_[s] = balls_.id[static_cast<std::size_t>(r)];
    deleted_step_[s] = step_;
    const std::size_t last = balls_.size() - 1;
    const std::int32_t moved_slot = balls_.slot[last];
    balls_.swap_remove(static_cast<std::size_t>(r));
    if (static_cast<std::size_t>(r) != last) row_of_slot_[static_cast<std::size_t>(moved_slot)] = r;
    row_of_slot_[s] = -1;
    ++gen_of_slot_[s];
    free_slots_.push_back(slot);
  }
  pending_delete_.clear();
  if (!bonds_.empty()) remove_dead_bonds();
  list_valid_ = false;
  forces_valid_ = false;
  dt_dirty_ = true;
}

void World::update_neighbors(bool force_rebuild) {
  const std::size_t n = balls_.size();
  if (skin_ < 0) {
    if (opt_.skin >= 0) {
      skin_ = opt_.skin;
    } else if (n > 0) {
      double sum = 0;
      for (double r : balls_.radius) sum += r;
      skin_ = 0.1 * 2.0 * sum / static_cast<double>(n);  // 0.1 mean diameters
    }
  }
  if (!force_rebuild && list_valid_) {
    // rebuild only when some ball has moved more than half the skin
    const double max_d2 = max_disp2_;  // measured during the drift
    double max_wall = 0;
    for (const Plane& p : planes_) max_wall = std::max(max_wall, (p.point - p.point0).norm());
    max_wall = std::max(max_wall, mesh_displacement());
    if (std::sqrt(max_d2) + max_wall <= 0.5 * skin_) return;
  }
  ++builds_;
  if (acc_.tracking) {
    // fold the per-contact dissipation into the totals before the per-contact arrays are rebuilt
    for (double v : pe_damp_) acc_.damping += v;
    for (double v : pe_fric_) acc_.friction += v;
    for (double v : we_damp_) acc_.damping += v;
    for (double v : we_fric_) acc_.friction += v;
    for (double v : we_bound_) acc_.boundary += v;
  }
  // every 16th build, reorder the balls along the cells so that neighbours sit close in memory
  const bool permute = builds_ % 16 == 1 && n > 1000;
  // when no row moved since the last build, histories carry over by merging each row's old and
  // new (sorted) partner lists; otherwise through keys of stable ids
  const bool rows_same = !permute && old_ids_.size() == n && old_ids_ == balls_.id;
  std::vector<KeyedHistory>& old = keyed_;
  std::vector<KeyedHistory>& old_wall = keyed_wall_;
  old.clear();
  old_wall.clear();
  if (!rows_same && (list_valid_ || !hist_.empty())) {
    for (std::size_t i = 0; i + 1 < pairs_.start.size() && i < old_ids_.size(); ++i) {
      for (std::int32_t k = pairs_.start[i]; k < pairs_.start[i + 1]; ++k) {
        if (!touch_[static_cast<std::size_t>(k)]) continue;
        std::int64_t a = old_ids_[i], b = old_ids_[static_cast<std::size_t>(pairs_.other[static_cast<std::size_t>(k)])];
        ContactHistory h = hist_[static_cast<std::size_t>(k)];
        if (a > b) {  // store the force on the lower id
          std::swap(a, b);
          h.ft = -h.ft;
        }
        old.push_back({key_of(a, b), h, aux_.empty() ? ContactAux{} : aux_[static_cast<std::size_t>(k)]});
      }
    }
    for (std::size_t i = 0; i + 1 < wstart_.size() && i < old_ids_.size(); ++i)
      for (std::int32_t k = wstart_[i]; k < wstart_[i + 1]; ++k)
        if (wtouch_[static_cast<std::size_t>(k)])
          old_wall.push_back({key_of(old_ids_[i], planes_[static_cast<std::size_t>(wplane_[static_cast<std::size_t>(k)])].id),
                              whist_[static_cast<std::size_t>(k)], waux_.empty() ? ContactAux{} : waux_[static_cast<std::size_t>(k)]});
    auto by_key = [](const KeyedHistory& x, const KeyedHistory& y) { return x.key < y.key; };
    std::sort(old.begin(), old.end(), by_key);
    std::sort(old_wall.begin(), old_wall.end(), by_key);
  }
  if (rows_same) {
    std::swap(old_pairs_, pairs_);
    std::swap(old_hist_, hist_);
    std::swap(old_touch_, touch_);
    std::swap(old_wstart_, wstart_);
    std::swap(old_wplane_, wplane_);
    std::swap(old_whist_, whist_);
    std::swap(old_aux_, aux_);
    std::swap(old_waux_, waux_);
    std::swap(old_wtouch_, wtouch_);
  }
  double rmax = 0;
  for (double r : balls_.radius) rmax = std::max(rmax, r);
  grid_.build(balls_.pos, 2 * rmax + skin_);
  if (permute) {
    std::vector<std::int32_t> perm(grid_.order.begin(), grid_.order.end());
    balls_.permute(perm);
    for (std::size_t r = 0; r < n; ++r) row_of_slot_[static_cast<std::size_t>(balls_.slot[r])] = static_cast<std::int32_t>(r);
    grid_.build(balls_.pos, 2 * rmax + skin_);
  }
  build_pair_list(balls_, grid_, skin_, pairs_, !clumps_.empty());
  const std::size_t np = pairs_.size();
  // the row that halves the work of compute_forces: a touching pair costs about four apart ones
  // (the weights are fixed numbers, so the split never depends on timing or threads)
  split_ = 0;
  if (n > 0) {
    std::vector<std::uint32_t>& cost = row_cost_;
    cost.assign(n + 1, 0);
    for (std::size_t i = 0; i < n; ++i) {
      std::uint32_t c = 0;
      for (std::int32_t k = pairs_.start[i]; k < pairs_.start[i + 1]; ++k) {
        const auto j = static_cast<std::size_t>(pairs_.other[static_cast<std::size_t>(k)]);
        const double rs = balls_.radius[i] + balls_.radius[j];
        c += (balls_.pos[i] - balls_.pos[j]).squaredNorm() < rs * rs ? 4u : 1u;
      }
      cost[i + 1] = cost[i] + c;
    }
    split_ = static_cast<std::size_t>(std::lower_bound(cost.begin(), cost.end(), cost[n] / 2) - cost.begin());
    split_ = std::min(split_, n);
  }
  hist_.assign(np, ContactHistory{});
  touch_.assign(np, 0);
  need_aux_ = false;
  for (const ContactSpec& cs : mats_.contacts()) need_aux_ = need_aux_ || model_needs_aux(cs.model);
  if (need_aux_) aux_.assign(np, ContactAux{});
  else aux_.clear();
  // only cross pairs write these: untouched pages of a default-initialised buffer stay unmapped
  if (pf_.size() < np) {
    pf_ = std::vector<Vec3, NoInitAllocator<Vec3>>(np);
    ptj_ = std::vector<Vec3, NoInitAllocator<Vec3>>(np);
  }
  if (acc_.tracking) {
    pe_strain_.assign(np, 0);
    pe_damp_.assign(np, 0);
    pe_fric_.assign(np, 0);
  }
  // ball-wall candidates
  wstart_.assign(n + 1, 0);
  wplane_.clear();
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t w = 0; w < planes_.size(); ++w) {
      const double d = (balls_.pos[i] - planes_[w].point).dot(planes_[w].normal);
      if (std::abs(d) < balls_.radius[i] + skin_) wplane_.push_back(static_cast<std::int32_t>(w));
    }
    wstart_[i + 1] = static_cast<std::int32_t>(wplane_.size());
  }
  const std::size_t nw = wplane_.size();
  whist_.assign(nw, ContactHistory{});
  wtouch_.assign(nw, 0);
  if (need_aux_) waux_.assign(nw, ContactAux{});
  else waux_.clear();
  wf_.assign(nw, Vec3::Zero());
  if (acc_.tracking) {
    we_strain_.assign(nw, 0);
    we_damp_.assign(nw, 0);
    we_fric_.assign(nw, 0);
    we_bound_.assign(nw, 0);
  }
  // carry the histories over
  auto find = [](const std::vector<KeyedHistory>& v, std::uint64_t key) -> const KeyedHistory* {
    auto it = std::lower_bound(v.begin(), v.end(), key, [](const KeyedHistory& x, std::uint64_t k) { return x.key < k; });
    return (it != v.end() && it->key == key) ? &*it : nullptr;
  };
  if (!old.empty()) {
    par_for(n, [&](std::size_t i) {
      for (std::int32_t k = pairs_.start[i]; k < pairs_.start[i + 1]; ++k) {
        std::int64_t a = balls_.id[i], b = balls_.id[static_cast<std::size_t>(pairs_.other[static_cast<std::size_t>(k)])];
        const bool swapped = a > b;
        if (swapped) std::swap(a, b);
        if (const KeyedHistory* e = find(old, key_of(a, b))) {
          ContactHistory h = e->h;
          if (swapped) h.ft = -h.ft;
          hist_[static_cast<std::size_t>(k)] = h;
          touch_[static_cast<std::size_t>(k)] = 1;
          if (need_aux_) aux_[static_cast<std::size_t>(k)] = e->aux;
        }
      }
    });
  }
  if (!old_wall.empty()) {
    for (std::size_t i = 0; i < n; ++i)
      for (std::int32_t k = wstart_[i]; k < wstart_[i + 1]; ++k)
        if (const KeyedHistory* e = find(old_wall, key_of(balls_.id[i], planes_[static_cast<std::size_t>(wplane_[static_cast<std::size_t>(k)])].id))) {
          whist_[static_cast<std::size_t>(k)] = e->h;
          wtouch_[static_cast<std::size_t>(k)] = 1;
          if (need_aux_) waux_[static_cast<std::size_t>(k)] = e->aux;
        }
  }
  if (rows_same) {
    // merge each row's sorted old and new partner lists
    par_for(n, [&](std::size_t i) {
      std::int32_t a = old_pairs_.start[i];
      const std::int32_t a_end = old_pairs_.start[i + 1];
      for (std::int32_t k = pairs_.start[i]; k < pairs_.start[i + 1] && a < a_end; ++k) {
        const std::int32_t j = pairs_.other[static_cast<std::size_t>(k)];
        while (a < a_end && old_pairs_.other[static_cast<std::size_t>(a)] < j) ++a;
        if (a < a_end && old_pairs_.other[static_cast<std::size_t>(a)] == j && old_touch_[static_cast<std::size_t>(a)]) {
          hist_[static_cast<std::size_t>(k)] = old_hist_[static_cast<std::size_t>(a)];
          touch_[static_cast<std::size_t>(k)] = 1;
          if (need_aux_ && !old_aux_.empty()) aux_[static_cast<std::size_t>(k)] = old_aux_[static_cast<std::size_t>(a)];
        }
      }
      std::int32_t b = old_wstart_[i];
      const std::int32_t b_end = old_wstart_[i + 1];
      for (std::int32_t k = wstart_[i]; k < wstart_[i + 1] && b < b_end; ++k) {
        const std::int32_t w = wplane_[static_cast<std::size_t>(k)];
        while (b < b_end && old_wplane_[static_cast<std::size_t>(b)] < w) ++b;
        if (b < b_end && old_wplane_[static_cast<std::size_t>(b)] == w && old_wtouch_[static_cast<std::size_t>(b)]) {
          whist_[static_cast<std::size_t>(k)] = old_whist_[static_cast<std::size_t>(b)];
          wtouch_[static_cast<std::size_t>(k)] = 1;
          if (need_aux_ && !old_waux_.empty()) waux_[static_cast<std::size_t>(k)] = old_waux_[static_cast<std::size_t>(b)];
        }
      }
    });
  }
  old_ids_ = balls_.id;
  par_for(n, [&](std::size_t i) { balls_.pos0[i] = balls_.pos[i]; });
  for (Plane& p : planes_) p.point0 = p.point;
  build_mesh_candidates();
  list_valid_ = true;
}

void World::compute_forces(double dt_hist) {
  if (mats_.changed()) mats_.resolve();
  const std::size_t n = balls_.size();
  const bool track = acc_.tracking;
  auto& pos = balls_.pos;
  auto& vel = balls_.vel;
  auto& spin = balls_.spin;
  auto& rad = balls_.radius;
  auto& mat = balls_.material;
  const auto& mass = balls_.mass;
  std::optional<ScopedPhase> phase(std::in_place, times_, Phase::contact_forces);
  // one ball-ball contact: pair k of row i; false when apart
  auto pair_contact = [&](std::size_t i, std::size_t k, Vec3& F, Vec3& ti, Vec3& tj, double& fn, double& row_max) -> bool {
    const auto j = static_cast<std::size_t>(pairs_.other[k]);
    const Vec3 d = pos[i] - pos[j];
    const double rsum = rad[i] + rad[j];
    const double d2 = d.squaredNorm();
    if (d2 >= rsum * rsum) {
      // apart: forget the history; the gather skips pairs that do not touch
      if (touch_[k]) {
        touch_[k] = 0;
        hist_[k] = ContactHistory{};
        if (need_aux_) aux_[k] = ContactAux{};
        if (track) pe_strain_[k] = 0;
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
    touch_[k] = 1;
    const PairParams& p = mats_.pair(mat[i], mat[j]);
    ContactResult r = contact_force(f, p, hist_[k], need_aux_ ? &aux_[k] : nullptr);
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
      pe_strain_[k] = r.strain;
      pe_damp_[k] += r.damping_work;
      pe_fric_[k] += r.friction_work;
    }
    row_max = std::max(row_max, f.overlap / std::min(rad[i], rad[j]));
    return true;
  };
  // the wall contacts of ball i, added to its sums
  auto wall_contacts = [&](std::size_t i, Vec3& fsum, Vec3& tsum, double& fn, double& row_max) {
    for (std::int32_t kk = wstart_[i]; kk < wstart_[i + 1]; ++kk) {
      const auto k = static_cast<std::size_t>(kk);
      const Plane& pl = planes_[static_cast<std::size_t>(wplane_[k])];
      const double dd = (pos[i] - pl.point).dot(pl.normal);
      const double overlap = rad[i] - std::abs(dd);
      if (overlap <= 0) {
        if (wtouch_[k]) {
          wtouch_[k] = 0;
          whist_[k] = ContactHistory{};
          if (need_aux_) waux_[k] = ContactAux{};
          if (track) we_strain_[k] = 0;
        }
        wf_[k].setZero();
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
      wtouch_[k] = 1;
      const PairParams& p = mats_.pair(mat[i], pl.material);
      ContactResult r = contact_force(f, p, whist_[k], need_aux_ ? &waux_[k] : nullptr);
      fsum += r.force;
      tsum += -ci * f.n.cross(r.ft);
      if (p.mu_roll > 0) tsum += rolling_moment(f, p, spin[i], r);
      fn += r.normal;
      wf_[k] = r.force;
      if (track) {
        we_strain_[k] = r.strain;
        we_damp_[k] += r.damping_work;
        we_fric_[k] += r.friction_work;
        // work done on the ball by the moving wall
        we_bound_[k] += r.force.dot(pl.vel) * dt_hist;
      }
      row_max = std::max(row_max, overlap / rad[i]);
    }
  };
  const Vec3 g = opt_.gravity;
  // The rows are split at split_ into two halves of about equal pair counts (fixed by the list,
  // not by the thread count). A half scatters the pairs that stay inside it; a pair from the
  // lower half to the upper one (a cross pair) is stored and added afterwards. Every ball sums,
  // in this order: gravity, its in-half pairs as the partner j (ascending i), its pairs as i
  // (ascending j, as one row sum), its cross pairs as j (ascending i), its walls. The halves
  // write disjoint balls, so they run on two threads at once and the bits never depend on the
  // thread count.
  const std::size_t m = std::min(split_, n);
  row_fn_.resize(n);
  const std::int32_t cross_end = pairs_.start.empty() ? 0 : pairs_.start[m];  // pairs of the lower half
  auto half = [&](std::size_t lo, std::size_t hi, bool upper) {
    double row_max = 0;
    for (std::size_t i = lo; i < hi; ++i) {
      balls_.force[i] = mass[i] * g;
      balls_.torque[i].setZero();
    }
    Vec3 F, ti, tj;
    for (std::size_t i = lo; i < hi; ++i) {
      Vec3 fo = Vec3::Zero(), to = Vec3::Zero();
      double fn = 0;
      for (std::int32_t kk = pairs_.start[i]; kk < pairs_.start[i + 1]; ++kk) {
        const auto k = static_cast<std::size_t>(kk);
        if (!pair_contact(i, k, F, ti, tj, fn, row_max)) continue;
        const auto j = static_cast<std::size_t>(pairs_.other[k]);
        fo += F;
        to += ti;
        if (j < hi) {
          balls_.force[j] -= F;
          balls_.torque[j] += tj;
        } else {
          // a cross pair: added to j after both halves
          pf_[k] = F;
          ptj_[k] = tj;
        }
      }
      // every in-half contribution to row i came from an earlier row, so it is complete here
      balls_.force[i] += fo;
      balls_.torque[i] += to;
      if (!upper) wall_contacts(i, balls_.force[i], balls_.torque[i], fn, row_max);
      row_fn_[i] = fn;
    }
    return row_max;
  };
  double rel[2] = {0, 0};
  if (n > kParMin && omp_get_max_threads() > 1) {
#pragma omp parallel for schedule(static, 1) num_threads(2)
    for (int h = 0; h < 2; ++h) rel[h] = h == 0 ? half(0, m, false) : half(m, n, true);
  } else {
    rel[0] = half(0, m, false);
    rel[1] = half(m, n, true);
  }
  double max_rel = std::max(rel[0], rel[1]);
  // the upper half's cross pairs (a prefix of each reverse row: they come from the lowest rows)
  // and walls
  phase.emplace(times_, Phase::gather);
  max_rel = std::max(max_rel, par_max(n - m, [&](std::size_t q) {
    const std::size_t i = m + q;
    double row_max = 0;
    for (std::int32_t r = pairs_.rstart[i]; r < pairs_.rstart[i + 1]; ++r) {
      const std::int32_t k = pairs_.rpair[static_cast<std::size_t>(r)];
      if (k >= cross_end) break;
      if (!touch_[static_cast<std::size_t>(k)]) continue;
      balls_.force[i] -= pf_[static_cast<std::size_t>(k)];
      balls_.torque[i] += ptj_[static_cast<std::size_t>(k)];
    }
    wall_contacts(i, balls_.force[i], balls_.torque[i], row_fn_[i], row_max);
    return row_max;
  }));
  // wall reactions (sequential, cheap: only the wall contacts)
  for (Plane& p : planes_) p.force.setZero();
  for (std::size_t k = 0; k < wf_.size(); ++k)
    if (wtouch_[k]) planes_[static_cast<std::size_t>(wplane_[k])].force -= wf_[k];
  max_rel_overlap_ = max_rel;
  if (!meshes_.empty()) {
    phase.emplace(times_, Phase::mesh_contacts);
    mesh_forces(dt_hist);
    phase.emplace(times_, Phase::gather);
  }
  if (!bonds_.empty()) {
    phase.emplace(times_, Phase::bonds);
    bond_forces(dt_hist);
    phase.emplace(times_, Phase::gather);
  }
  if (!bodies_.empty()) body_loads(dt_hist);
  if (!clumps_.empty()) clump_loads();
  // local damping (thesis eq. 2.4.1 per component): opposes each velocity component with a
  // fraction of that component of the unbalanced force
  any_local_damping_ = false;
  for (std::int32_t mi = 1; mi < mats_.size(); ++mi)
    if (mats_[mi].local_damping > 0) any_local_damping_ = true;
  if (any_local_damping_) {
    fdamp_.resize(n);
    tdamp_.resize(n);
    double work = 0;
    const bool clumped = !clumps_.empty();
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
    if (!clumps_.empty()) clump_damping(dt_hist);
    if (track) {
      work = det_sum(n, [&](std::size_t i) {
        if (!clumps_.empty() && balls_.owner[i] >= 0) return 0.0;
        return -(fdamp_[i].dot(vel[i]) + tdamp_[i].dot(spin[i])) * dt_hist;
      });
      acc_.damping += work;
    }
  }
}

void World::integrate_first_half(double dt) {
  const std::size_t n = balls_.size();
  const double h = 0.5 * dt;
  const bool damp = any_local_damping_ && fdamp_.size() == n;
  const bool clumps = !clumps_.empty();
  const double max_d2 = par_max(n, [&](std::size_t i) {
    if (clumps && balls_.owner[i] >= 0) return 0.0;  // moved with its clump below
    Vec3 f = balls_.force[i], t = balls_.torque[i];
    if (damp) {
      f += fdamp_[i];
      t += tdamp_[i];
    }
    balls_.vel[i] += h * balls_.inv_mass[i] * f;
    balls_.spin[i] += h * balls_.inv_inertia[i] * t;
    balls_.pos[i] += dt * balls_.vel[i];
    return (balls_.pos[i] - balls_.pos0[i]).squaredNorm();
  });
  max_disp2_ = max_d2;
  if (clumps) max_disp2_ = std::max(max_disp2_, move_clumps(dt, true));
  for (Plane& p : planes_) p.point += dt * p.vel;
  move_meshes_and_bodies(dt);
}

void World::integrate_second_half(double dt) {
  const std::size_t n = balls_.size();
  const double h = 0.5 * dt;
  const bool damp = any_local_damping_ && fdamp_.size() == n;
  // the first row with a non-finite state (as a max of -row, to reuse the reduction)
  const bool clumps = !clumps_.empty();
  if (clumps) move_clumps(dt, false);
  const double neg_bad = par_max(n, [&](std::size_t i) -> double {
    Vec3 f = balls_.force[i], t = balls_.torque[i];
    if (clumps && balls_.owner[i] >= 0) {
      // its velocity was set by its clump: check it, change nothing
      if (!std::isfinite(balls_.vel[i].squaredNorm() + balls_.spin[i].squaredNorm() + balls_.pos[i].squaredNorm()))
        return static_cast<double>(n - i);
      return 0.0;
    }
    if (damp) {
      f += fdamp_[i];
      t += tdamp_[i];
    }
    balls_.vel[i] += h * balls_.inv_mass[i] * f;
    balls_.spin[i] += h * balls_.inv_inertia[i] * t;
    // NaN/inf anywhere in the state shows up in the velocity or the force
    if (!std::isfinite(balls_.vel[i].squaredNorm() + balls_.spin[i].squaredNorm() + balls_.pos[i].squaredNorm()))
      return static_cast<double>(n - i);
    return 0.0;
  });
  first_bad_ = neg_bad > 0 ? n - static_cast<std::size_t>(neg_bad) : n;
  if (!bodies_.empty()) finish_bodies(dt);
}

void World::check_state() {
  const std::size_t n = balls_.size();
  const std::size_t bad = first_bad_;
  if (bad < n) {
    throw Error(strf("step %lld: ball %lld has a non-finite position or velocity (pos %g %g %g, vel %g %g %g). "
                     "Likely fix: a smaller time step (safety), or check the stiffness, density and radius of material '%s'",
                     static_cast<long long>(step_), static_cast<long long>(balls_.id[bad]), balls_.pos[bad].x(), balls_.pos[bad].y(),
                     balls_.pos[bad].z(), balls_.vel[bad].x(), balls_.vel[bad].y(), balls_.vel[bad].z(),
                     mats_[balls_.material[bad]].name.c_str()));
  }
  if (max_rel_overlap_ > opt_.max_overlap) {
    // find the offending contact (rare path: sequential)
    for (std::size_t i = 0; i < n; ++i) {
      for (std::int32_t k = pairs_.start[i]; k < pairs_.start[i + 1]; ++k) {
        const auto j = static_cast<std::size_t>(pairs_.other[static_cast<std::size_t>(k)]);
        const double ov = balls_.radius[i] + balls_.radius[j] - (balls_.pos[i] - balls_.pos[j]).norm();
        if (ov / std::min(balls_.radius[i], balls_.radius[j]) > opt_.max_overlap)
          throw Error(strf("step %lld: runaway overlap between balls %lld and %lld: %.3g m, %.0f%% of the smaller radius (limit %.0f%%). "
                           "Likely fix: stiffer contacts, a smaller time step (safety), or slower impacts",
                           static_cast<long long>(step_), static_cast<long long>(balls_.id[i]), static_cast<long long>(balls_.id[j]), ov,
                           100 * ov / std::min(balls_.radius[i], balls_.radius[j]), 100 * opt_.max_overlap));
      }
      for (std::int32_t k = wstart_[i]; k < wstart_[i + 1]; ++k) {
        const Plane& pl = planes_[static_cast<std::size_t>(wplane_[static_cast<std::size_t>(k)])];
        const double ov = balls_.radius[i] - std::abs((balls_.pos[i] - pl.point).dot(pl.normal));
        if (ov / balls_.radius[i] > opt_.max_overlap)
          throw Error(strf("step %lld: runaway overlap between ball %lld and wall %lld: %.3g m, %.0f%% of its radius (limit %.0f%%). "
                           "Likely fix: stiffer contacts, a smaller time step (safety), or slower impacts",
                           static_cast<long long>(step_), static_cast<long long>(balls_.id[i]), static_cast<long long>(pl.id), ov,
                           100 * ov / balls_.radius[i], 100 * opt_.max_overlap));
      }
    }
    for (const MeshContact& c : mesh_contacts_) {
      const auto i = static_cast<std::size_t>(c.row);
      const MeshWall& m = meshes_[static_cast<std::size_t>(c.mesh)];
      const Vec3 p = m.to_local(balls_.pos[i]);
      double d2 = kInf;
      for (std::int32_t k = mcstart_[i]; k < mcstart_[i + 1]; ++k)
        if (mcand_[static_cast<std::size_t>(k)].mesh == c.mesh) d2 = std::min(d2, closest_on_triangle(*m.mesh, mcand_[static_cast<std::size_t>(k)].tri, p).dist2);
      const double ov = balls_.radius[i] - std::sqrt(d2);
      if (ov / balls_.radius[i] > opt_.max_overlap)
        throw Error(strf("step %lld: runaway overlap between ball %lld and mesh wall %lld (%s): %.3g m, %.0f%% of its radius (limit %.0f%%). "
                         "Likely fix: stiffer contacts, a smaller time step (safety), or slower impacts",
                         static_cast<long long>(step_), static_cast<long long>(balls_.id[i]), static_cast<long long>(m.id), m.name.c_str(), ov,
                         100 * ov / balls_.radius[i], 100 * opt_.max_overlap));
    }
  }
}

void World::step() {
  {
    ScopedPhase t(times_, Phase::edits);
    apply_edits();
    if (dt_dirty_) recompute_dt();
    if (!forces_valid_) {
      // forces of the current state without advancing any history (nothing has moved yet)
      update_neighbors(!list_valid_);
      compute_forces(0.0);
      forces_valid_ = true;
    }
  }
  const double dt = dt_;
  {
    ScopedPhase t(times_, Phase::integrate_positions);
    integrate_first_half(dt);
  }
  {
    ScopedPhase t(times_, Phase::neighbors);
    update_neighbors(false);
  }
  compute_forces(dt);
  {
    ScopedPhase t(times_, Phase::integrate_velocities);
    integrate_second_half(dt);
  }
  time_ += dt;
  ++step_;
  {
    ScopedPhase t(times_, Phase::checks);
    check_state();
  }
}

int World::every(const Schedule& s, std::function<void()> fn) {
  if (s.steps <= 0 && !(s.time > 0)) throw Error("every: give a positive step count or { time = seconds }");
  Callback c;
  c.when = s;
  c.fn = std::move(fn);
  c.next_step = step_ + s.steps;
  c.next_time = time_ + s.time;
  callbacks_.push_back(std::move(c));
  return static_cast<int>(callbacks_.size() - 1);
}

void World::run_callbacks() {
  ScopedPhase t(times_, Phase::callbacks);
  // callbacks may register new callbacks: iterate by index over the ones that existed
  const std::size_t count = callbacks_.size();
  for (std::size_t c = 0; c < count; ++c) {
    bool due = false;
    if (callbacks_[c].when.steps > 0) {
      if (step_ >= callbacks_[c].next_step) {
        due = true;
        callbacks_[c].next_step = step_ + callbacks_[c].when.steps;
      }
    } else if (time_ >= callbacks_[c].next_time - 1e-9 * dt_) {
      due = true;
      while (callbacks_[c].next_time <= time_ + 1e-9 * dt_) callbacks_[c].next_time += callbacks_[c].when.time;
    }
    if (due) {
      auto fn = callbacks_[c].fn;  // the callback may add callbacks (reallocating the vector)
      fn();
    }
  }
}

void World::run_steps(std::int64_t nsteps) {
  if (nsteps < 0) throw Error(strf("run: steps must be >= 0 (got %lld)", static_cast<long long>(nsteps)));
  auto last = std::chrono::steady_clock::now();
  for (std::int64_t s = 0; s < nsteps; ++s) {
    step();
    if (!callbacks_.empty()) run_callbacks();
    if (progress && (s & 63) == 0) {
      const auto now = std::chrono::steady_clock::now();
      if (std::chrono::duration<double>(now - last).count() > 1.0) {
        last = now;
        progress(s + 1, nsteps);
      }
    }
  }
  if (progress) progress(nsteps, nsteps);
}

void World::run_time(double duration) {
  if (!(duration >= 0) || !std::isfinite(duration)) throw Error(strf("run: time must be >= 0 (got %g)", duration));
  const double t_end = time_ + duration;
  auto last = std::chrono::steady_clock::now();
  std::int64_t s = 0;
  while (time_ < t_end - 1e-9 * dt()) {
    step();
    ++s;
    if (!callbacks_.empty()) run_callbacks();
    if (progress && (s & 63) == 0) {
      const auto now = std::chrono::steady_clock::now();
      if (std::chrono::duration<double>(now - last).count() > 1.0) {
        last = now;
        const double frac = duration > 0 ? 1.0 - (t_end - time_) / duration : 1.0;
        progress(s, frac > 0 ? static_cast<std::int64_t>(static_cast<double>(s) / frac) : s);
      }
    }
  }
  if (progress) progress(s, s);
}

std::int64_t World::solve(double ratio, std::int64_t max_steps) {
  if (!(ratio > 0)) throw Error(strf("solve: ratio must be > 0 (got %g)", ratio));
  std::int64_t s = 0;
  auto last = std::chrono::steady_clock::now();
  while (s < max_steps) {
    step();
    ++s;
    if (!callbacks_.empty()) run_callbacks();
    if ((s % 10) == 0 && unbalanced_ratio() < ratio) break;
    if (progress && (s & 63) == 0) {
      const auto now = std::chrono::steady_clock::now();
      if (std::chrono::duration<double>(now - last).count() > 1.0) {
        last = now;
        progress(s, max_steps);
      }
    }
  }
  if (progress) progress(s, s);
  return s;
}

// ---------------------------------------------------------------- measures

void World::enable_energy() {
  if (acc_.tracking) return;
  acc_ = Energy{};
  acc_.tracking = true;
  pe_strain_.assign(pairs_.size(), 0);
  pe_damp_.assign(pairs_.size(), 0);
  pe_fric_.assign(pairs_.size(), 0);
  we_strain_.assign(wplane_.size(), 0);
  we_damp_.assign(wplane_.size(), 0);
  we_fric_.assign(wplane_.size(), 0);
  we_bound_.assign(wplane_.size(), 0);
  // fill the strain terms now, without advancing any history (nothing moves)
  if (!balls_.empty()) {
    if (mats_.changed()) mats_.resolve();
    update_neighbors(!list_valid_);
    compute_forces(0.0);
    forces_valid_ = true;
  }
}

Energy World::energy() {
  Energy e = acc_;
  const std::size_t n = balls_.size();
  const auto& b = balls_;
  const bool clumps = !clumps_.empty();
  e.kinetic = det_sum(n, [&](std::size_t i) {
    if (clumps && b.owner[i] >= 0) return 0.0;  // counted with its clump
    return 0.5 * b.mass[i] * b.vel[i].squaredNorm() + 0.5 / b.inv_inertia[i] * b.spin[i].squaredNorm();
  });
  const Vec3 g = opt_.gravity;
  e.gravity = det_sum(n, [&](std::size_t i) { return clumps && b.owner[i] >= 0 ? 0.0 : -b.mass[i] * g.dot(b.pos[i]); });
  for (const Clump& c : clumps_) {
    if (!c.alive()) continue;
    e.kinetic += c.rb.kinetic_energy();
    e.gravity -= c.rb.mass() * g.dot(c.rb.pos());
  }
  for (const Body& body : bodies_) {
    e.kinetic += body.rb.kinetic_energy();
    e.gravity -= body.rb.mass() * g.dot(body.rb.pos());
  }
  e.strain += cable_strain_;
  if (!bonds_.empty()) e.strain += bond_strain();
  if (acc_.tracking) {
    // fold the per-contact accumulators into the totals (histories of separated contacts were
    // already folded when the list was rebuilt)
    e.strain += det_sum(pe_strain_.size(), [&](std::size_t k) { return pe_strain_[k]; }) +
               det_sum(we_strain_.size(), [&](std::size_t k) { return we_strain_[k]; });
    e.damping += det_sum(pe_damp_.size(), [&](std::size_t k) { return pe_damp_[k]; }) +
                 det_sum(we_damp_.size(), [&](std::size_t k) { return we_damp_[k]; });
    e.friction += det_sum(pe_fric_.size(), [&](std::size_t k) { return pe_fric_[k]; }) +
                  det_sum(we_fric_.size(), [&](std::size_t k) { return we_fric_[k]; });
    e.boundary += det_sum(we_bound_.size(), [&](std::size_t k) { return we_bound_[k]; });
    e.strain += mesh_strain_;
  }
  return e;
}

double World::unbalanced_ratio() const {
  const std::size_t n = balls_.size();
  if (n == 0) return 0;
  // mean |resultant| over mean |normal contact force| (PFC's ratio, with normal forces)
  // a clump counts once, with its resultant (its members' forces do not balance one by one)
  const bool clumps = !clumps_.empty();
  double fsum = det_sum(n, [&](std::size_t i) { return clumps && balls_.owner[i] >= 0 ? 0.0 : balls_.force[i].norm(); });
  std::size_t objects = n;
  for (const Clump& c : clumps_) {
    if (!c.alive()) continue;
    fsum += c.unbalanced.norm();
    objects -= c.slots.size() - 1;
  }
  const double csum = row_fn_.size() == n ? det_sum(n, [&](std::size_t i) { return row_fn_[i]; }) : 0.0;
  const std::size_t nc = contact_count();
  if (nc == 0 || csum == 0) return kInf;
  return (fsum / static_cast<double>(objects)) / (csum / static_cast<double>(nc));
}

std::size_t World::contact_count() const {
  std::size_t c = 0;
  for (auto t : touch_) c += t;
  for (auto t : wtouch_) c += t;
  return c + mesh_contacts_.size();
}

std::size_t World::ball_contact_count() const {
  std::size_t c = 0;
  for (auto t : touch_) c += t;
  return c;
}

std::uint64_t World::state_hash() const {
  // FNV-1a over the raw bits
  std::uint64_t h = 1469598103934665603ull;
  auto mix = [&h](const void* p, std::size_t bytes) {
    const auto* c = static_cast<const unsigned char*>(p);
    for (std::size_t i = 0; i < bytes; ++i) {
      h ^= c[i];
      h *= 1099511628211ull;
    }
  };
  for (std::size_t i = 0; i < balls_.size(); ++i) {
    mix(balls_.pos[i].data(), 24);
    mix(balls_.vel[i].data(), 24);
    mix(balls_.spin[i].data(), 24);
    mix(balls_.force[i].data(), 24);
    mix(&balls_.id[i], 8);
  }
  for (const auto& hh : hist_) mix(hh.ft.data(), 24);
  for (const Bond& b : bonds_) {
    mix(&b.fn, 8);
    mix(b.fs.data(), 24);
    mix(&b.mt, 8);
    mix(b.mb.data(), 24);
  }
  return h;
}

}  // namespace scree
