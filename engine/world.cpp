#include "engine/world.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "engine/contact/models.hpp"
#include "engine/contact/registry.hpp"
#include "engine/core/error.hpp"
#include "engine/core/log.hpp"
#include "engine/core/memory.hpp"
#include "engine/core/parallel.hpp"

namespace scree {

World::World(const WorldOptions& opt) : opt_(opt), rng_(opt.seed) {
  if (!opt_.dt_auto && !(opt_.dt > 0)) throw Error(strf("dt must be > 0 (got %g)", opt_.dt));
  if (!(opt_.safety > 0)) throw Error(strf("safety must be > 0 (got %g)", opt_.safety));
  if (!(opt_.max_move > 0) || !std::isfinite(opt_.max_move))
    throw Error(strf("max_move must be finite and > 0 (got %g)", static_cast<double>(opt_.max_move)));
  ledger_.acc.tracking = opt_.energy;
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

void check_position(const std::string& what, const Vec3& p) {
  if (!p.allFinite()) throw Error(strf("%s (%g, %g, %g) must be finite", what.c_str(), p.x(), p.y(), p.z()));
  if (!(p.cwiseAbs().maxCoeff() <= kMaxCoordinate))
    throw Error(strf("%s (%g, %g, %g) is beyond %g m from the origin: each coordinate of a position must stay within %g m of it", what.c_str(), p.x(),
                     p.y(), p.z(), kMaxCoordinate, kMaxCoordinate));
}

void check_ball_mass(const std::string& what, double r, const Material& m) {
  const double mass = 4.0 / 3.0 * kPi * r * r * r * m.density, inertia = 0.4 * mass * r * r;
  if (!(mass > 0) || !(inertia > 0) || !std::isfinite(mass) || !std::isfinite(inertia))
    throw Error(
        strf("%s: radius %g m and density %g kg/m^3 (material '%s') give a mass of %g kg and a moment of inertia of %g kg m^2: "
             "both must be finite and > 0",
             what.c_str(), r, m.density, m.name.c_str(), mass, inertia));
}

Handle World::add_ball(const BallSpec& s) {
  if (!(s.radius > 0)) throw Error(strf("ball: radius must be > 0 (got %g)", s.radius));
  if (!std::isfinite(s.radius)) throw Error(strf("ball: radius must be finite (got %g)", s.radius));
  if (s.material <= 0 || s.material >= mats_.size()) throw Error("ball: a ball needs a material (not 'rigid')");
  const Material& m = mats_[s.material];
  check_position("ball: pos", s.pos);
  check_ball_mass("ball", s.radius, m);
  if (!s.vel.allFinite() || !s.spin.allFinite()) throw Error("ball: vel and spin must be finite");
  if (balls_.size() >= ball_limit_) throw LimitReached(strf("the limit of %zu balls is reached (--max-balls)", ball_limit_));
  const std::size_t i = balls_.add_row();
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
  list_valid_ = false;
  forces_valid_ = false;
  dt_dirty_ = true;
  return balls_.handle_of_row(i);
}

bool World::alive(Handle h) const { return balls_.alive(h); }

std::size_t World::row(Handle h) const { return balls_.row(h); }

Handle World::handle_of_row(std::size_t r) const { return balls_.handle_of_row(r); }

void World::set_ball_material(Handle h, std::int32_t material) {
  const std::size_t i = row(h);
  if (material <= 0 || material >= mats_.size()) throw Error("set_material: a ball needs a material (not 'rigid')");
  if (balls_.owner[i] >= 0)
    throw Error(strf("ball %lld is a member of clump %d: its material is the clump's", static_cast<long long>(balls_.id[i]), balls_.owner[i] + 1));
  const double r = balls_.radius[i];
  const double mass = 4.0 / 3.0 * kPi * r * r * r * mats_[material].density;
  if (!(mass > 0)) throw Error("set_material: material '" + mats_[material].name + "' needs a density > 0");
  check_ball_mass("set_material", r, mats_[material]);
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
  balls_.queue_delete(h.slot);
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
  pw_.planes.push_back(p);
  list_valid_ = false;
  forces_valid_ = false;
  dt_dirty_ = true;
  return pw_.planes.size() - 1;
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
  // the materials present: every ball material and every wall material (walls that touch)
  const std::int32_t nm = mats_.size();
  std::vector<std::uint8_t> present(static_cast<std::size_t>(nm), 0), on_wall(static_cast<std::size_t>(nm), 0);
  std::vector<std::size_t> count(static_cast<std::size_t>(nm), 0);
  for (std::int32_t m : balls_.material) {
    present[static_cast<std::size_t>(m)] = 1;
    ++count[static_cast<std::size_t>(m)];
  }
  for (const Plane& p : pw_.planes) present[static_cast<std::size_t>(p.material)] = on_wall[static_cast<std::size_t>(p.material)] = 1;
  for (const MeshWall& m : bo_.meshes)
    if (m.contact) present[static_cast<std::size_t>(m.material)] = on_wall[static_cast<std::size_t>(m.material)] = 1;
  // a pair occurs only where a ball is involved: a ball of a against a wall or a ball of b (two
  // balls when a == b), or the other way round; walls never touch walls
  auto can_meet = [&](std::int32_t a, std::int32_t b) {
    const auto ua = static_cast<std::size_t>(a), ub = static_cast<std::size_t>(b);
    if (a == b) return count[ua] >= 2 || (count[ua] >= 1 && on_wall[ua]);
    return (count[ua] > 0 && (count[ub] > 0 || on_wall[ub])) || (count[ub] > 0 && on_wall[ua]);
  };
  // every pair that can occur must have what its model reads; a model with a rule of its own
  // for the balls (a Rayleigh time) gives that rule for the pairs of that model, and the spring
  // rule below covers the material's other pairs: a ball takes the shorter of the two
  std::vector<std::uint32_t> ball_rules(static_cast<std::size_t>(nm), 0);
  for (std::int32_t a = 1; a < nm; ++a) {
    for (std::int32_t b = 0; b < nm; ++b) {
      if (!can_meet(a, b)) continue;
      const PairParams& p = mats_.pair(a, b);
      check_model_inputs(p, mats_[a], mats_[b]);
      ball_rules[static_cast<std::size_t>(a)] |= ball_rule(p);
    }
  }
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
      if (ball_rule(p) && can_meet(a, b)) continue;  // its model's own rule holds for it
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
  CriticalStep best;
  for (std::size_t i = 0; i < balls_.size(); ++i) {
    if (const std::uint32_t rules = ball_rules[static_cast<std::size_t>(balls_.material[i])]) {
      const double t = ball_rule_step(rules, mats_[balls_.material[i]], balls_.radius[i]);
      if (t < best.dt) best = CriticalStep{t, balls_.id[i], balls_.material[i], balls_.material[i], false, 0.0};
    }
  }
  const bool clumped = !cl_.clumps.empty();
  for (std::size_t i = 0; i < balls_.size(); ++i) {
    // a clump's members move with it: its own rule below
    if (clumped && balls_.owner[i] >= 0 && cl_.clumps[static_cast<std::size_t>(balls_.owner[i])].alive()) continue;
    const auto a = static_cast<std::size_t>(balls_.material[i]);
    const double m = balls_.mass[i];
    const double r = balls_.radius[i];
    // translation: sqrt(m/kn) (thesis eq. 2.2.1)
    if (kn_max[a] > 0) {
      const double t = std::sqrt(m / kn_max[a]) * damp_n[a];
      if (t < best.dt) {
        best = CriticalStep{t, balls_.id[i], static_cast<std::int32_t>(a), kn_arg[a], false, kn_max[a]};
        best.dashpot = damp_n[a];
      }
    }
    // rotation: sqrt(I/(ks r^2)); eq. 2.2.1 writes sqrt(I/ks), whose units only work with the lever arm
    if (ks_max[a] > 0) {
      const double inertia = 0.4 * m * r * r;
      const double t = std::sqrt(inertia / (ks_max[a] * r * r)) * damp_s[a];
      if (t < best.dt) {
        best = CriticalStep{t, balls_.id[i], static_cast<std::int32_t>(a), ks_arg[a], true, ks_max[a]};
        best.dashpot = damp_s[a];
      }
    }
  }
  // a clump: its mass and principal moments (not a member's own) on the stiffest contact one of
  // its members can make, one contact at a time as for a ball: translation sqrt(M / kn); rotation
  // about each principal axis k, sqrt(I_k / (kn d^2)) for the normal force, which passes through
  // the member's centre at a distance d from the axis, and sqrt(I_k / (ks (d + r)^2)) for the shear
  // force at the member's surface
  if (clumped) {
    const ClumpMembers& cm = clump_members();
    for (std::size_t j = 0; j < cm.clump.size(); ++j) {
      const Clump& c = cl_.clumps[static_cast<std::size_t>(cm.clump[j])];
      const double mass = c.rb.mass();
      const Vec3 moments = c.rb.moments();
      for (std::int32_t q = cm.start[j]; q < cm.start[j + 1]; ++q) {
        const auto i = static_cast<std::size_t>(cm.row[static_cast<std::size_t>(q)]);
        const auto a = static_cast<std::size_t>(balls_.material[i]);
        const Vec3& arm = cm.local[static_cast<std::size_t>(q)];  // principal frame
        auto consider = [&](double t, bool rotation, bool shear) {
          if (!(t < best.dt)) return;
          best = CriticalStep{t, balls_.id[i], static_cast<std::int32_t>(a), shear ? ks_arg[a] : kn_arg[a], shear, shear ? ks_max[a] : kn_max[a]};
          best.dashpot = shear ? damp_s[a] : damp_n[a];
          best.clump = c.id;
          best.clump_rotation = rotation;
        };
        if (kn_max[a] > 0) consider(std::sqrt(mass / kn_max[a]) * damp_n[a], false, false);
        for (int k = 0; k < 3; ++k) {
          const double d = std::sqrt(std::max(0.0, arm.squaredNorm() - arm[k] * arm[k]));
          if (kn_max[a] > 0 && d > 0) consider(std::sqrt(moments[k] / (kn_max[a] * d * d)) * damp_n[a], true, false);
          const double lever = d + balls_.radius[i];
          if (ks_max[a] > 0) consider(std::sqrt(moments[k] / (ks_max[a] * lever * lever)) * damp_s[a], true, true);
        }
      }
    }
  }
  // a cable on a body: the spring-mass step of the body's translation and rotation
  for (std::size_t bi = 0; bi < bo_.bodies.size(); ++bi) {
    double k = 0, kr2 = 0, c_sum = 0;
    for (const Cable& c : bo_.cables) {
      if (c.body != static_cast<std::int32_t>(bi)) continue;
      k += c.stiffness;
      c_sum += c.damping;
      kr2 += c.stiffness * (c.hitch_local - bo_.bodies[bi].cg_local).squaredNorm();
    }
    if (!(k > 0)) continue;
    const RigidBody& rb = bo_.bodies[bi].rb;
    // a dashpot of ratio zeta shortens the stable step by sqrt(1 + zeta^2) - zeta
    const double zeta = c_sum / (2 * std::sqrt(k * rb.mass()));
    double t = std::sqrt(rb.mass() / k) * (std::sqrt(1 + zeta * zeta) - zeta);
    if (kr2 > 0) t = std::min(t, std::sqrt(rb.moments().minCoeff() / kr2) * (std::sqrt(1 + zeta * zeta) - zeta));
    if (t < best.dt) {
      best = CriticalStep{t, -1, -1, -1, false, k};
      best.body = static_cast<std::int32_t>(bi);
    }
  }
  // a body against the stiffest ball contact its meshes can make: its own mass on that spring
  // (the balls' rule above holds the wall still; a body lighter than the grains it touches
  // oscillates faster than they do), translation sqrt(M/k) and rotation sqrt(I_min/(k L^2))
  // with L the farthest vertex from its cg
  for (std::size_t bi = 0; bi < bo_.bodies.size(); ++bi) {
    const Body& body = bo_.bodies[bi];
    double k_eff = 0, reach = 0;
    for (std::int32_t wi : body.walls) {
      const MeshWall& m = bo_.meshes[static_cast<std::size_t>(wi)];
      if (!m.contact) continue;
      for (const Vec3& v : m.mesh->verts) reach = std::max(reach, (v - body.cg_local).norm());
      for (std::int32_t a = 1; a < nm; ++a) {
        if (count[static_cast<std::size_t>(a)] == 0) continue;
        const PairParams& p = mats_.pair(a, m.material);
        const double fn = (std::sqrt(1 + p.zeta_n * p.zeta_n) - p.zeta_n) / normal_stiffening(p);
        k_eff = std::max(k_eff, std::max(p.kn, p.ks) / (fn * fn));
      }
    }
    if (!(k_eff > 0)) continue;
    const RigidBody& rb = body.rb;
    double t = std::sqrt(rb.mass() / k_eff);
    if (reach > 0) t = std::min(t, std::sqrt(rb.moments().minCoeff() / (k_eff * reach * reach)));
    if (t < best.dt) {
      best = CriticalStep{t, -1, -1, -1, false, k_eff};
      best.body = static_cast<std::int32_t>(bi);
      best.body_contact = true;
    }
  }
  // a body against its declared walls (w:body_contact): its mass on every vertex's spring at
  // once (all vertices touching: a bound), translation and rotation as above
  for (const BodyWall& bw : bw_.walls) {
    const Body& body = bo_.bodies[static_cast<std::size_t>(bw.body)];
    double reach = 0, verts = 0;
    for (std::int32_t wi : body.walls) {
      const MeshWall& m = bo_.meshes[static_cast<std::size_t>(wi)];
      if (!m.contact) continue;
      verts += static_cast<double>(m.mesh->verts.size());
      for (const Vec3& v : m.mesh->verts) reach = std::max(reach, (v - body.cg_local).norm());
    }
    const double k = std::max(bw.kn, bw.ks) * verts;
    if (!(k > 0)) continue;
    const RigidBody& rb = body.rb;
    // the dashpots of all vertices together (normal and shear alike): ratio zeta sqrt(verts) on the summed spring
    const double zeta = bw.zeta * std::sqrt(verts);
    const double f = std::sqrt(1 + zeta * zeta) - zeta;
    double t = std::sqrt(rb.mass() / k) * f;
    if (reach > 0) t = std::min(t, std::sqrt(rb.moments().minCoeff() / (k * reach * reach)) * f);
    if (t < best.dt) {
      best = CriticalStep{t, -1, -1, -1, false, k};
      best.body = bw.body;
      best.wall_contact = true;
      best.dashpot = f;
    }
  }
  if (!bd_.bonds.empty()) bond_critical_step(best, kn_max, ks_max, damp_n, damp_s);
  return best;
}

namespace {
// why no time step is stable: what limits the critical step that came out 0 (or NaN)
std::string zero_step_text(const CriticalStep& c, const MaterialTable& mats, const Balls& balls) {
  const std::string head = strf("the critical time step is %g s, so no time step is stable: ", c.dt);
  if (c.body >= 0 && c.wall_contact)
    return head + strf("body %d is too light for its wall contacts (w:body_contact, %g N/m over all its vertices)", c.body + 1, c.stiffness);
  if (c.body >= 0 && c.body_contact) return head + strf("body %d is too light for its stiffest ball contact (%g N/m)", c.body + 1, c.stiffness);
  if (c.body >= 0) return head + strf("the cables of body %d (%g N/m in all) are too stiff for its mass", c.body + 1, c.stiffness);
  double mass = 0, radius = 0;
  for (std::size_t i = 0; i < balls.size(); ++i)
    if (balls.id[i] == c.ball_id) {
      mass = balls.mass[i];
      radius = balls.radius[i];
    }
  const std::string ball = strf("ball %lld (material '%s', radius %g m, mass %g kg)", static_cast<long long>(c.ball_id),
                                c.material >= 0 ? mats[c.material].name.c_str() : "?", radius, mass);
  if (c.bond >= 0) return head + ball + strf(" and its bond %lld (stiffness %g)", static_cast<long long>(c.bond), c.stiffness);
  if (c.stiffness == 0) return head + "the Rayleigh time of " + ball + ". Check the material's young, poisson and density";
  return head + ball +
         strf(" against '%s', %s stiffness %g N/m", c.other >= 0 ? mats[c.other].name.c_str() : "?", c.rotational ? "shear" : "normal", c.stiffness) +
         ". Give finite, smaller stiffnesses (kn, ks, young), a restitution well above 0, or larger balls";
}
}  // namespace

void World::recompute_dt() {
  dt_dirty_ = false;
  const CriticalStep c = critical_step();
  if (!(c.dt > 0)) {
    dt_dirty_ = true;  // asked again at the next run
    throw Error(zero_step_text(c, mats_, balls_));
  }
  if (opt_.dt_auto) {
    if (!std::isfinite(c.dt)) {
      dt_ = 1e-4;  // nothing to limit it yet (no balls); any value will be recomputed
      return;
    }
    const double nd = opt_.safety * c.dt;
    if (nd != dt_ && c.body >= 0 && c.wall_contact)
      log_line(LogLevel::info,
               strf("dt = %.4g s (safety %.3g x critical %.4g s): limited by body %d on its wall contacts (%.4g N/m over all vertices)", nd,
                    opt_.safety, c.dt, c.body + 1, c.stiffness));
    else if (nd != dt_ && c.body >= 0 && c.body_contact)
      log_line(LogLevel::info,
               strf("dt = %.4g s (safety %.3g x critical %.4g s): limited by body %d, light against its stiffest ball contact (%.4g N/m)", nd,
                    opt_.safety, c.dt, c.body + 1, c.stiffness));
    else if (nd != dt_ && c.body >= 0)
      log_line(LogLevel::info, strf("dt = %.4g s (safety %.3g x critical %.4g s): limited by the cables of body %d (%.4g N/m in all)", nd,
                                    opt_.safety, c.dt, c.body + 1, c.stiffness));
    else if (nd != dt_ && c.bond >= 0)
      log_line(LogLevel::info,
               strf("dt = %.4g s (safety %.3g x critical %.4g s): limited by ball %lld (%s) and its bond %lld, %s stiffness %.4g %s", nd, opt_.safety,
                    c.dt, static_cast<long long>(c.ball_id), mats_[c.material].name.c_str(), static_cast<long long>(c.bond),
                    c.rotational ? "rotational" : "translational", c.stiffness, c.rotational ? "N m/rad" : "N/m"));
    else if (nd != dt_ && c.clump >= 0)
      log_line(LogLevel::info,
               strf("dt = %.4g s (safety %.3g x critical %.4g s): limited by the %s of clump %lld (%s) on its member ball %lld's contact "
                    "against %s, %s stiffness %.4g N/m%s",
                    nd, opt_.safety, c.dt, c.clump_rotation ? "rotation" : "translation", static_cast<long long>(c.clump),
                    mats_[c.material].name.c_str(), static_cast<long long>(c.ball_id), mats_[c.other].name.c_str(), c.rotational ? "shear" : "normal",
                    c.stiffness, c.dashpot < 1 ? strf(", its dashpot x%.3g", c.dashpot).c_str() : ""));
    else if (nd != dt_ && c.stiffness == 0)
      log_line(LogLevel::info, strf("dt = %.4g s (safety %.3g x critical %.4g s): the Rayleigh time of ball %lld (%s)", nd, opt_.safety, c.dt,
                                    static_cast<long long>(c.ball_id), mats_[c.material].name.c_str()));
    else if (nd != dt_)
      // the dashpot's share named: removing a dashpot (a settle's damping switched off) lengthens
      // the step for the same ball and stiffness, up to 1.92x at a ratio of 0.7
      log_line(LogLevel::info,
               strf("dt = %.4g s (safety %.3g x critical %.4g s): limited by ball %lld (%s) against %s, %s stiffness %.4g N/m%s", nd, opt_.safety,
                    c.dt, static_cast<long long>(c.ball_id), mats_[c.material].name.c_str(), mats_[c.other].name.c_str(),
                    c.rotational ? "shear" : "normal", c.stiffness, c.dashpot < 1 ? strf(", its dashpot x%.3g", c.dashpot).c_str() : ""));
    dt_ = nd;
  } else {
    dt_ = opt_.dt;
    if (!std::isfinite(c.dt) || !(dt_ > c.dt)) return;
    const std::string what =
        c.body >= 0 && c.wall_contact   ? strf("body %d on its wall contacts", c.body + 1)
        : c.body >= 0 && c.body_contact ? strf("body %d against its stiffest ball contact", c.body + 1)
        : c.body >= 0                   ? strf("the cables of body %d", c.body + 1)
        : c.clump >= 0     ? strf("the %s of clump %lld on its member ball %lld's contact", c.clump_rotation ? "rotation" : "translation",
                                  static_cast<long long>(c.clump), static_cast<long long>(c.ball_id))
        : c.stiffness == 0 ? strf("the Rayleigh time of ball %lld (%s)", static_cast<long long>(c.ball_id), mats_[c.material].name.c_str())
                           : strf("ball %lld, %s against %s", static_cast<long long>(c.ball_id), mats_[c.material].name.c_str(),
                                  c.other >= 0 ? mats_[c.other].name.c_str() : "its bond");
    // past the integrator's stability limit no scene survives: stop before the first step
    if (dt_ > kStableStepMultiple * c.dt) {
      dt_dirty_ = true;  // asked again at the next run
      throw Error(
          strf("fixed dt = %.4g s is %.3g x the critical step %.4g s (%s), above the stability limit of %g x: the run would diverge. "
               "Likely fix: dt = \"auto\" (safety x the critical step) or a fixed dt of at most %.4g s",
               dt_, dt_ / c.dt, c.dt, what.c_str(), kStableStepMultiple, c.dt));
    }
    log_line(LogLevel::warn,
             strf("fixed dt = %.4g s is %.3g x the critical step %.4g s (%s): the run may diverge", dt_, dt_ / c.dt, c.dt, what.c_str()));
  }
}

void World::apply_edits() {
  if (balls_.apply_deletions(step_)) {
    if (!bd_.empty()) remove_dead_bonds();
    list_valid_ = false;
    forces_valid_ = false;
    dt_dirty_ = true;
  }
  if (dt_dirty_) recompute_dt();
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
  // rebuild only when something has moved more than half the skin (balls: measured during the drift)
  if (!force_rebuild && list_valid_ && std::sqrt(max_disp2_) + std::max(pw_.moved(), mesh_displacement()) <= 0.5 * skin_) return;
  ++builds_;
  // fold the per-contact dissipation into the totals before the per-contact arrays are rebuilt
  if (ledger_.acc.tracking) {
    pc_.fold_dissipation(ledger_.acc);
    pw_.fold_dissipation(ledger_.acc);
  }
  // every 16th build, reorder the balls along the cells so that neighbours sit close in memory
  // (in space order also when the cells are hashed: CellGrid::spatial_order)
  const bool permute = builds_ % 16 == 1 && n > 1000;
  // when no row moved since the last build, histories carry over by merging each row's old and
  // new (sorted) partner lists; otherwise through keys of stable ids
  const bool rows_same = !permute && pc_.old_ids.size() == n && pc_.old_ids == balls_.id;
  pc_.carry.clear(true);
  pw_.carry.clear(true);
  if (!rows_same && (list_valid_ || !pc_.hist.empty())) {
    pc_.collect_keyed();
    pw_.collect_keyed(pc_.old_ids);
  }
  if (rows_same) {
    pc_.collect_rows();
    pw_.collect_rows();
  }
  // the renumbering follows cells sized by the largest radius up to kLargeRadius x the median:
  // cells that coarse keep the members of a clump in nearby rows, which the clump passes read
  // (the search's finer cells would scatter them); the search's cells are sized for its own work
  if (permute) {
    pc_.grid.build(balls_.pos, 2 * renumber_radius(balls_.radius) + skin_);
    balls_.permute_rows(pc_.grid.spatial_order(balls_.pos));
  }
  const double rcell = grid_radius(balls_.radius, balls_.pos, skin_);
  pc_.grid.build(balls_.pos, 2 * rcell + skin_);
  need_aux_ = false;
  for (const ContactSpec& cs : mats_.contacts()) need_aux_ = need_aux_ || model_needs_aux(cs.model);
  const bool track = ledger_.acc.tracking;
  pc_.build(balls_, skin_, !cl_.clumps.empty(), need_aux_, track);
  pw_.build(balls_, skin_, need_aux_, track);
  pc_.carry_keyed(balls_.id, need_aux_);
  pw_.carry_keyed(balls_.id, need_aux_);
  if (rows_same) {
    pc_.merge_rows(need_aux_);
    pw_.merge_rows(n, need_aux_);
  }
  pc_.old_ids = balls_.id;
  par_for(n, [&](std::size_t i) { balls_.pos0[i] = balls_.pos[i]; });
  pw_.mark_built();
  build_mesh_candidates();
  list_valid_ = true;
}

void World::integrate_positions(double dt) {
  const std::size_t n = balls_.size();
  const double h = 0.5 * dt;
  const bool damp = any_local_damping_ && fdamp_.size() == n;
  const bool clumps = !cl_.clumps.empty();
  // balls: first half kick and drift, with the largest displacement since the last build. The
  // arrays' addresses are copied into the closure and the new velocity and position kept in
  // locals: Eigen's vector stores may alias anything, so through the arrays the compiler would
  // load every address again after each store, and the row it has just stored
  const std::int32_t* owner = balls_.owner.data();
  const Vec3 *force = balls_.force.data(), *torque = balls_.torque.data(), *pos0 = balls_.pos0.data();
  const Vec3 *fd = fdamp_.data(), *td = tdamp_.data();
  const double *im = balls_.inv_mass.data(), *ii = balls_.inv_inertia.data();
  Vec3 *vel = balls_.vel.data(), *spin = balls_.spin.data(), *pos = balls_.pos.data();
  max_disp2_ = par_max(n, [=](std::size_t i) {
    if (clumps && owner[i] >= 0) return 0.0;  // placed by its clump (place_members)
    Vec3 f = force[i], t = torque[i];
    if (damp) {
      f += fd[i];
      t += td[i];
    }
    const Vec3 v = vel[i] + h * im[i] * f;
    const Vec3 w = spin[i] + h * ii[i] * t;
    const Vec3 p = pos[i] + dt * v;
    const double d2 = (p - pos0[i]).squaredNorm();
    vel[i] = v;
    spin[i] = w;
    pos[i] = p;
    return d2;
  });
  // clumps: their rigid-body first half is the next phase's (place_members), in one pass with
  // their members' new poses
  // bodies: the rigid-body first half; their meshes follow; the cables reel in
  if (!bo_.bodies.empty()) {
    for (Body& b : bo_.bodies) b.rb.first_half(dt, opt_.gravity);
    sync_meshes();
  }
  for (Cable& c : bo_.cables) c.rest -= c.speed * dt;
}

void World::integrate_velocities(double dt) {
  const std::size_t n = balls_.size();
  const double h = 0.5 * dt;
  const bool damp = any_local_damping_ && fdamp_.size() == n;
  const bool clumps = !cl_.clumps.empty();
  // the clumps' second half ran with their loads (clump_loads): their members' velocities are
  // checked here with the free balls
  // a row's state is fit to go on: squares of velocity and spin that do not overflow (no NaN or
  // inf either), a position within kMaxCoordinate, and a speed at which the next step moves the
  // ball less than max_move of its radius (check_state says which)
  const double move = static_cast<double>(opt_.max_move), dt2 = dt * dt;
  // (the addresses in the closure and the new state in locals, as in integrate_positions)
  const std::int32_t* owner = balls_.owner.data();
  const Vec3 *force = balls_.force.data(), *torque = balls_.torque.data(), *pos = balls_.pos.data();
  const Vec3 *fd = fdamp_.data(), *td = tdamp_.data();
  const double *im = balls_.inv_mass.data(), *ii = balls_.inv_inertia.data(), *radius = balls_.radius.data();
  Vec3 *vel = balls_.vel.data(), *spin = balls_.spin.data();
  auto state_ok = [=](std::size_t i, const Vec3& v, const Vec3& w) {
    const double v2 = v.squaredNorm(), reach = move * radius[i];
    return std::isfinite(v2 + w.squaredNorm()) && pos[i].cwiseAbs().maxCoeff() <= kMaxCoordinate && v2 * dt2 <= reach * reach;
  };
  // the first row with a state unfit to go on (as a max of -row, to reuse the reduction)
  const double neg_bad = par_max(n, [=](std::size_t i) -> double {
    if (clumps && owner[i] >= 0) {
      // its velocity was set by its clump: check it, change nothing
      if (!state_ok(i, vel[i], spin[i])) return static_cast<double>(n - i);
      return 0.0;
    }
    Vec3 f = force[i], t = torque[i];
    if (damp) {
      f += fd[i];
      t += td[i];
    }
    const Vec3 v = vel[i] + h * im[i] * f;
    const Vec3 w = spin[i] + h * ii[i] * t;
    vel[i] = v;
    spin[i] = w;
    // NaN/inf anywhere in the state shows up in the velocity or the force
    if (!state_ok(i, v, w)) return static_cast<double>(n - i);
    return 0.0;
  });
  first_bad_ = neg_bad > 0 ? n - static_cast<std::size_t>(neg_bad) : n;
  if (!bo_.bodies.empty()) {
    for (Body& b : bo_.bodies) b.rb.second_half(dt, opt_.gravity);
    sync_meshes();
  }
}

void World::check_state() {
  const std::size_t n = balls_.size();
  const std::size_t bad = first_bad_;
  if (bad < n) {
    const Vec3 &p = balls_.pos[bad], &v = balls_.vel[bad], &w = balls_.spin[bad];
    const std::string state = strf("pos %g %g %g, vel %g %g %g, spin %g %g %g", p.x(), p.y(), p.z(), v.x(), v.y(), v.z(), w.x(), w.y(), w.z());
    const auto id = static_cast<long long>(balls_.id[bad]);
    const char* mat = mats_[balls_.material[bad]].name.c_str();
    if (!p.allFinite() || !v.allFinite() || !w.allFinite())
      throw Error(
          strf("step %lld: ball %lld has a non-finite position or velocity (%s). "
               "Likely fix: a smaller time step (safety), or check the stiffness, density and radius of material '%s'",
               static_cast<long long>(step_), id, state.c_str(), mat));
    if (!(p.cwiseAbs().maxCoeff() <= kMaxCoordinate))
      throw Error(
          strf("step %lld: ball %lld is beyond %g m from the origin (%s): each coordinate of a position must stay within %g m of it. "
               "Likely fix: walls that hold the balls, or delete the balls that leave the scene",
               static_cast<long long>(step_), id, kMaxCoordinate, state.c_str(), kMaxCoordinate));
    if (!std::isfinite(v.squaredNorm() + w.squaredNorm()))
      throw Error(
          strf("step %lld: ball %lld moves so fast that the square of its velocity or spin overflows (%s). "
               "Likely fix: a smaller time step (safety), or check the stiffness, density and radius of material '%s'",
               static_cast<long long>(step_), id, state.c_str(), mat));
    // faster than max_move radii per step: it could pass through a wall or a ball unseen
    const double r = balls_.radius[bad], speed = v.norm();
    const std::string cause = opt_.dt_auto
                                  ? strf("the time step %.4g s (safety %.3g) is too long for that speed", dt_, opt_.safety)
                                  : strf("the fixed time step %.4g s is too long for that speed, or above the stable step (w:critical_dt())", dt_);
    throw Error(
        strf("step %lld: ball %lld moves at %.4g m/s, %.3g m per step of %.4g s: %.3g of its radius %.4g m (limit max_move = %g), so it "
             "could pass through a wall or another ball between two steps unseen (%s). Cause: %s, or energy from an unstable contact. "
             "Likely fix: a smaller time step (dt, safety), slower impacts or softer contacts; raise max_move only for balls in free flight",
             static_cast<long long>(step_), id, speed, speed * dt_, dt_, speed * dt_ / r, r, static_cast<double>(opt_.max_move), state.c_str(),
             cause.c_str()));
  }
  if (max_rel_overlap_ > opt_.max_overlap) {
    // find the offending contact (rare path: sequential)
    for (std::size_t i = 0; i < n; ++i) {
      for (std::int32_t k = pc_.list.start[i]; k < pc_.list.start[i + 1]; ++k) {
        const auto j = static_cast<std::size_t>(pc_.list.other[static_cast<std::size_t>(k)]);
        const double ov = balls_.radius[i] + balls_.radius[j] - (balls_.pos[i] - balls_.pos[j]).norm();
        if (ov / std::min(balls_.radius[i], balls_.radius[j]) > opt_.max_overlap)
          throw Error(
              strf("step %lld: runaway overlap between balls %lld and %lld: %.3g m, %.0f%% of the smaller radius (limit %.0f%%). "
                   "Likely fix: stiffer contacts, a smaller time step (safety), or slower impacts",
                   static_cast<long long>(step_), static_cast<long long>(balls_.id[i]), static_cast<long long>(balls_.id[j]), ov,
                   100 * ov / std::min(balls_.radius[i], balls_.radius[j]), 100 * opt_.max_overlap));
      }
      for (std::int32_t k = pw_.start[i]; k < pw_.start[i + 1]; ++k) {
        const Plane& pl = pw_.planes[static_cast<std::size_t>(pw_.plane[static_cast<std::size_t>(k)])];
        const double ov = balls_.radius[i] - std::abs((balls_.pos[i] - pl.point).dot(pl.normal));
        if (ov / balls_.radius[i] > opt_.max_overlap)
          throw Error(
              strf("step %lld: runaway overlap between ball %lld and wall %lld: %.3g m, %.0f%% of its radius (limit %.0f%%). "
                   "Likely fix: stiffer contacts, a smaller time step (safety), or slower impacts",
                   static_cast<long long>(step_), static_cast<long long>(balls_.id[i]), static_cast<long long>(pl.id), ov,
                   100 * ov / balls_.radius[i], 100 * opt_.max_overlap));
      }
    }
    for (const MeshContact& c : mc_.contacts) {
      const auto i = static_cast<std::size_t>(c.row);
      const MeshWall& m = bo_.meshes[static_cast<std::size_t>(c.mesh)];
      const Vec3 p = m.to_local(balls_.pos[i]);
      double d2 = kInf;
      for (std::int32_t k = mc_.start[i]; k < mc_.start[i + 1]; ++k)
        if (mc_.cand[static_cast<std::size_t>(k)].mesh == c.mesh)
          d2 = std::min(d2, closest_on_triangle(*m.mesh, mc_.cand[static_cast<std::size_t>(k)].tri, p).dist2);
      const double ov = balls_.radius[i] - std::sqrt(d2);
      if (ov / balls_.radius[i] > opt_.max_overlap)
        throw Error(
            strf("step %lld: runaway overlap between ball %lld and mesh wall %lld (%s): %.3g m, %.0f%% of its radius (limit %.0f%%). "
                 "Likely fix: stiffer contacts, a smaller time step (safety), or slower impacts",
                 static_cast<long long>(step_), static_cast<long long>(balls_.id[i]), static_cast<long long>(m.id), m.name.c_str(), ov,
                 100 * ov / balls_.radius[i], 100 * opt_.max_overlap));
    }
  }
}

// One step: the phase table of docs/architecture.md, one timed call per row. A phase that a
// scene does not use (bonds, meshes) is not entered.
void World::step() {
  auto phase = [this](Phase p, auto&& f) {
    ScopedPhase t(times_, p);
    f();
  };
  phase(Phase::edits, [&] { apply_edits(); });
  if (!forces_valid_) refresh_forces();
  const double dt = dt_;
  phase(Phase::move_walls, [&] { move_walls(dt); });
  phase(Phase::integrate_positions, [&] { integrate_positions(dt); });
  if (!cl_.clumps.empty()) phase(Phase::place_members, [&] { place_members(dt); });
  phase(Phase::neighbors, [&] { update_neighbors(false); });
  phase(Phase::pair_forces, [&] { pair_forces(dt); });
  phase(Phase::wall_forces, [&] { wall_forces(dt); });
  if (!bo_.meshes.empty()) phase(Phase::mesh_forces, [&] { mesh_forces(dt); });
  if (!bd_.empty()) phase(Phase::bonds, [&] { bond_forces(dt); });
  phase(Phase::loads, [&] { body_and_clump_loads(dt, dt); });
  phase(Phase::local_damping, [&] { local_damping(dt); });
  phase(Phase::integrate_velocities, [&] { integrate_velocities(dt); });
  time_ += dt;
  ++step_;
  phase(Phase::checks, [&] { check_state(); });
}

// The forces of the current state without advancing any history (nothing has moved): after an
// edit made them stale (balls, walls or pair entries added, balls deleted, state written from
// Lua, energy tracking started). The same force phases as a step, each under its own timer.
void World::refresh_forces() {
  auto phase = [this](Phase p, auto&& f) {
    ScopedPhase t(times_, p);
    f();
  };
  phase(Phase::neighbors, [&] { update_neighbors(!list_valid_); });
  phase(Phase::pair_forces, [&] { pair_forces(0.0); });
  phase(Phase::wall_forces, [&] { wall_forces(0.0); });
  if (!bo_.meshes.empty()) phase(Phase::mesh_forces, [&] { mesh_forces(0.0); });
  if (!bd_.empty()) phase(Phase::bonds, [&] { bond_forces(0.0); });
  phase(Phase::loads, [&] { body_and_clump_loads(0.0, 0.0); });
  phase(Phase::local_damping, [&] { local_damping(0.0); });
  forces_valid_ = true;
}

int World::every(const Schedule& s, std::function<void()> fn) { return sched_.add(s, std::move(fn), step_, time_); }

std::int64_t World::advance(const Until& u) {
  const bool by_steps = u.steps >= 0, by_time = u.time >= 0, by_ratio = u.ratio > 0;
  const double duration = by_time ? u.time - time_ : 0;
  auto last = std::chrono::steady_clock::now();
  std::int64_t s = 0;
  auto report = [&] {
    if (by_steps)
      progress(s, u.steps);
    else if (by_ratio)
      progress(s, u.max_steps);
    else {
      const double frac = duration > 0 ? 1.0 - (u.time - time_) / duration : 1.0;
      progress(s, frac > 0 ? static_cast<std::int64_t>(static_cast<double>(s) / frac) : s);
    }
  };
  if (progress) progress(0, -1);
  for (;;) {
    if (by_steps && s >= u.steps) break;
    if (by_time && !(time_ < u.time - 1e-9 * dt())) break;
    if (by_ratio && s >= u.max_steps) break;
    if (by_time && !(time_ + dt_ > time_))
      throw Error(strf("run: the time step %g s no longer advances the time %.17g s (it is below the time's rounding)", dt_, time_));
    step();
    ++s;
    if (!sched_.empty()) {
      ScopedPhase t(times_, Phase::callbacks);
      sched_.run_due(step_, time_, dt_);
    }
    if (by_ratio && (s % 10) == 0 && unbalanced_ratio() < u.ratio) break;
    if (poll && (s & 15) == 0) poll();
    if (progress && (s & 63) == 1) {
      const auto now = std::chrono::steady_clock::now();
      if (std::chrono::duration<double>(now - last).count() > 1.0) {
        last = now;
        report();
      }
    }
  }
  if (progress) progress(s, by_steps ? u.steps : s);
  return s;
}

void World::run_steps(std::int64_t nsteps) {
  if (nsteps < 0) throw Error(strf("run: steps must be >= 0 (got %lld)", static_cast<long long>(nsteps)));
  Until u;
  u.steps = nsteps;
  advance(u);
}

void World::run_time(double duration) {
  if (!(duration >= 0) || !std::isfinite(duration)) throw Error(strf("run: time must be >= 0 (got %g)", duration));
  Until u;
  u.time = time_ + duration;
  advance(u);
}

std::int64_t World::solve(double ratio, std::int64_t max_steps) {
  if (!(ratio > 0)) throw Error(strf("solve: ratio must be > 0 (got %g)", ratio));
  Until u;
  u.ratio = ratio;
  u.max_steps = max_steps;
  return advance(u);
}

// ---------------------------------------------------------------- measures

void World::enable_energy() {
  if (ledger_.acc.tracking) return;
  ledger_.acc = Energy{};
  ledger_.acc.tracking = true;
  pc_.e_strain.assign(pc_.list.size(), 0);
  pc_.e_damp.assign(pc_.list.size(), 0);
  pc_.e_fric.assign(pc_.list.size(), 0);
  pw_.e_strain.assign(pw_.plane.size(), 0);
  pw_.e_damp.assign(pw_.plane.size(), 0);
  pw_.e_fric.assign(pw_.plane.size(), 0);
  pw_.e_bound.assign(pw_.plane.size(), 0);
  // fill the strain terms now, without advancing any history (nothing moves)
  if (!balls_.empty()) {
    if (mats_.changed()) mats_.resolve();
    refresh_forces();
  }
}

Energy World::energy() {
  Energy e = ledger_.acc;
  const std::size_t n = balls_.size();
  const auto& b = balls_;
  const bool clumps = !cl_.clumps.empty();
  e.kinetic = det_sum(n, [&](std::size_t i) {
    if (clumps && b.owner[i] >= 0) return 0.0;  // counted with its clump
    return 0.5 * b.mass[i] * b.vel[i].squaredNorm() + 0.5 / b.inv_inertia[i] * b.spin[i].squaredNorm();
  });
  const Vec3 g = opt_.gravity;
  e.gravity = det_sum(n, [&](std::size_t i) { return clumps && b.owner[i] >= 0 ? 0.0 : -b.mass[i] * g.dot(b.pos[i]); });
  for (const Clump& c : cl_.clumps) {
    if (!c.alive()) continue;
    e.kinetic += c.rb.kinetic_energy();
    e.gravity -= c.rb.mass() * g.dot(c.rb.pos());
  }
  for (const Body& body : bo_.bodies) {
    e.kinetic += body.rb.kinetic_energy();
    e.gravity -= body.rb.mass() * g.dot(body.rb.pos());
  }
  e.strain += bo_.cable_strain + bw_.strain;
  if (!bd_.bonds.empty()) e.strain += bond_strain();
  if (ledger_.acc.tracking) {
    // fold the per-contact accumulators into the totals (histories of separated contacts were
    // already folded when the list was rebuilt)
    e.strain += det_sum(pc_.e_strain.size(), [&](std::size_t k) { return pc_.e_strain[k]; }) +
                det_sum(pw_.e_strain.size(), [&](std::size_t k) { return pw_.e_strain[k]; });
    e.damping += det_sum(pc_.e_damp.size(), [&](std::size_t k) { return pc_.e_damp[k]; }) +
                 det_sum(pw_.e_damp.size(), [&](std::size_t k) { return pw_.e_damp[k]; });
    e.friction += det_sum(pc_.e_fric.size(), [&](std::size_t k) { return pc_.e_fric[k]; }) +
                  det_sum(pw_.e_fric.size(), [&](std::size_t k) { return pw_.e_fric[k]; });
    e.boundary += det_sum(pw_.e_bound.size(), [&](std::size_t k) { return pw_.e_bound[k]; });
    e.strain += mc_.strain;
  }
  return e;
}

double World::unbalanced_ratio() const {
  const std::size_t n = balls_.size();
  if (n == 0) return 0;
  // mean |resultant| over mean |normal contact force| (PFC's ratio, with normal forces)
  // a clump counts once, with its resultant (its members' forces do not balance one by one)
  const bool clumps = !cl_.clumps.empty();
  double fsum = det_sum(n, [&](std::size_t i) { return clumps && balls_.owner[i] >= 0 ? 0.0 : balls_.force[i].norm(); });
  std::size_t objects = n;
  for (const Clump& c : cl_.clumps) {
    if (!c.alive()) continue;
    fsum += c.unbalanced.norm();
    objects -= c.slots.size() - 1;
  }
  const double csum = pc_.row_fn.size() == n ? det_sum(n, [&](std::size_t i) { return pc_.row_fn[i]; }) : 0.0;
  const std::size_t nc = contact_count();
  if (nc == 0 || csum == 0) return kInf;
  return (fsum / static_cast<double>(objects)) / (csum / static_cast<double>(nc));
}

std::size_t World::contact_count() const { return pc_.touching() + pw_.touching() + mc_.contacts.size(); }

std::size_t World::ball_contact_count() const { return pc_.touching(); }

std::vector<World::MemoryPart> World::memory() const {
  return {{"balls", balls_.bytes()},
          {"handles", balls_.handle_bytes()},
          {"grid", pc_.grid.bytes()},
          {"pairs", pc_.bytes()},
          {"pairs_previous", pc_.previous_bytes()},
          {"planes", pw_.bytes()},
          {"mesh_contacts", mc_.bytes()},
          {"meshes", bo_.bytes()},
          {"clumps", cl_.bytes()},
          {"bonds", bd_.bytes()},
          {"body_walls", bw_.bytes()},
          {"damping", capacity_bytes(fdamp_, tdamp_)}};
}

}  // namespace scree
