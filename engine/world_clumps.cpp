// Clumps: rigid sets of overlapping spheres (DESIGN §3). Members are ordinary ball rows that
// collide as spheres; their contact forces reduce onto the clump, which integrates as a rigid
// body (the integrator of engine/dynamics/rigid_body.hpp) and rewrites its members' poses.
// A scene without clumps runs none of this.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "engine/core/error.hpp"
#include "engine/core/log.hpp"
#include "engine/core/parallel.hpp"
#include "engine/world.hpp"

namespace scree {

std::size_t World::add_clump_template(const ClumpTemplate& t) {
  for (const ClumpTemplate& o : cl_.templates)
    if (o.name == t.name) throw Error("clump_template: a template named '" + t.name + "' exists already");
  ClumpTemplate c = t;
  c.props = template_properties(c.spheres, c.mass);  // validates the spheres
  c.union_volume = c.mass == MassConvention::exact_union ? c.props.volume : union_properties(c.spheres).volume;
  c.bound = 0;
  for (const auto& s : c.spheres) c.bound = std::max(c.bound, (Vec3(s[0], s[1], s[2]) - c.props.centroid).norm() + s[3]);
  cl_.templates.push_back(std::move(c));
  return cl_.templates.size() - 1;
}

std::size_t World::add_clump(const ClumpSpec& s) {
  if (s.tmpl < 0 || static_cast<std::size_t>(s.tmpl) >= cl_.templates.size()) throw Error("clump: unknown template");
  if (s.material <= 0 || s.material >= mats_.size()) throw Error("clump: a clump needs a material (not 'rigid')");
  const ClumpTemplate& t = cl_.templates[static_cast<std::size_t>(s.tmpl)];
  const double rho = mats_[s.material].density;
  if (!(rho > 0)) throw Error("clump: material '" + mats_[s.material].name + "' needs a density > 0");
  Clump c;
  c.tmpl = s.tmpl;
  c.id = static_cast<std::int64_t>(cl_.clumps.size()) + 1;
  if (!(s.scale > 0) || !std::isfinite(s.scale)) throw Error(strf("clump: scale must be > 0 (got %g)", s.scale));
  const double k = s.scale;
  c.rb = RigidBody(rho * t.props.volume * k * k * k, rho * t.props.inertia * (k * k * k * k * k), s.pos, s.orientation);
  c.rb.set_vel(s.vel);
  c.rb.set_spin(s.spin);
  const auto ci = static_cast<std::int32_t>(cl_.clumps.size());
  for (const auto& sp : t.spheres) {
    BallSpec b;
    b.radius = k * sp[3];
    b.material = s.material;
    const Handle h = add_ball(b);
    balls_.owner[row(h)] = ci;
    c.slots.push_back(h.slot);
    c.local.push_back(k * (Vec3(sp[0], sp[1], sp[2]) - t.props.centroid));
  }
  cl_.clumps.push_back(std::move(c));
  ++cl_.version;
  place_members(cl_.clumps.back(), true);
  list_valid_ = false;
  forces_valid_ = false;
  dt_dirty_ = true;
  return cl_.clumps.size() - 1;
}

double World::mass_share(std::size_t i) const {
  const std::int32_t o = balls_.owner[i];
  if (o < 0) return balls_.mass[i];
  const Clump& c = cl_.clumps[static_cast<std::size_t>(o)];
  if (!c.alive()) return balls_.mass[i];  // a deleted clump's members, gone at the next step
  double sum = 0;
  for (std::int32_t s : c.slots) sum += balls_.mass[static_cast<std::size_t>(balls_.row_of_slot(s))];
  return c.rb.mass() * balls_.mass[i] / sum;
}

void World::delete_clump(std::size_t k) {
  Clump& c = cl_.clumps.at(k);
  if (!c.alive()) throw Error(strf("clump %lld was deleted already", static_cast<long long>(c.id)));
  for (std::int32_t s : c.slots) balls_.queue_delete(s);
  ++cl_.version;
  c.slots.clear();
  c.local.clear();
  c.unbalanced.setZero();
}

void World::touch_clumps() {
  for (Clump& c : cl_.clumps)
    if (c.alive()) place_members(c, true);
  forces_valid_ = false;
  list_valid_ = false;
}

// member centres from the clump's pose (when `positions`), velocities and spins from its motion
// (the slow path, from the clump's own vectors: when a clump is made or written from a script)
void World::place_members(Clump& c, bool positions) {
  const Mat3 r = c.rb.orientation().toRotationMatrix();
  const Vec3 x = c.rb.pos(), v = c.rb.vel(), w = c.rb.spin();
  for (std::size_t k = 0; k < c.slots.size(); ++k) {
    const auto i = static_cast<std::size_t>(balls_.row_of_slot(c.slots[k]));
    const Vec3 arm = r * c.local[k];
    if (positions) balls_.pos[i] = x + arm;
    balls_.vel[i] = v + w.cross(arm);
    balls_.spin[i] = w;
  }
}

// the flat member arrays, remade when a clump was added or deleted or the balls' rows changed
// since they were made (called outside the parallel passes)
const ClumpMembers& World::clump_members() {
  ClumpMembers& m = cl_.members;
  if (m.layout == balls_.layout() && m.version == cl_.version) return m;
  m.clump.clear();
  m.start.assign(1, 0);
  m.row.clear();
  m.local.clear();
  for (std::size_t k = 0; k < cl_.clumps.size(); ++k) {
    const Clump& c = cl_.clumps[k];
    if (!c.alive()) continue;
    m.clump.push_back(static_cast<std::int32_t>(k));
    const Quat to_principal = c.rb.axes().conjugate();
    for (std::size_t q = 0; q < c.slots.size(); ++q) {
      m.row.push_back(balls_.row_of_slot(c.slots[q]));
      m.local.push_back(to_principal * c.local[q]);
    }
    m.start.push_back(static_cast<std::int32_t>(m.row.size()));
  }
  m.layout = balls_.layout();
  m.version = cl_.version;
  return m;
}

// the members of the j-th clump of the flat arrays at its pose, whose rotation (principal axes ->
// world) is `r`: centres when `positions` (the largest squared displacement of one since the last
// neighbour build is returned), velocities and spins
double World::place_members(std::size_t j, const ClumpMembers& m, const Mat3& rot, bool positions) {
  const Mat3 r = rot;  // a copy: the writes to the ball arrays below cannot change it
  const Clump& c = cl_.clumps[static_cast<std::size_t>(m.clump[j])];
  const Vec3 x = c.rb.pos(), v = c.rb.vel(), w = r * c.rb.spin_principal();
  double d2 = 0;
  // the addresses in locals and the new centre kept (Eigen's vector stores may alias anything:
  // through the arrays every address, and the centre just stored, would be loaded again)
  Vec3 *pos = balls_.pos.data(), *vel = balls_.vel.data(), *spin = balls_.spin.data();
  const Vec3* pos0 = balls_.pos0.data();
  const std::int32_t* row = m.row.data();
  const Vec3* local = m.local.data();
  for (std::int32_t q = m.start[j]; q < m.start[j + 1]; ++q) {
    const auto i = static_cast<std::size_t>(row[q]);
    const Vec3 arm = r * local[q];
    if (positions) {
      const Vec3 p = x + arm;
      d2 = std::max(d2, (p - pos0[i]).squaredNorm());
      pos[i] = p;
    }
    vel[i] = v + w.cross(arm);
    spin[i] = w;
  }
  return d2;
}

// the phase after the balls' first half: each clump's rigid-body first half, then its members at
// the new pose in the same pass, and their displacement since the last build for the neighbour
// list (each clump writes only its own members' rows: the clumps run in parallel)
// the clump's rotation is turned into a matrix here, once a step, and kept for the second half
void World::place_members(double dt) {
  const ClumpMembers& m = clump_members();
  const Vec3 g = opt_.gravity;
  cl_.rotation.resize(cl_.clumps.size());
  // the rigid-body first halves four clumps at a time (RigidBody::first_half_4: their chains of
  // dependent operations overlap), in fixed groups of four consecutive live clumps, so that no
  // result depends on the thread count; a clump with locks takes the single-body step
  const std::size_t nc = m.clump.size(), groups = (nc + 3) / 4;
  const double d2 = par_max(
      groups,
      [&](std::size_t q) {
        RigidBody* lane[4];
        int n = 0;
        const std::size_t j0 = 4 * q, j1 = std::min(nc, j0 + 4);
        for (std::size_t j = j0; j < j1; ++j) {
          RigidBody& rb = cl_.clumps[static_cast<std::size_t>(m.clump[j])].rb;
          if (rb.locks().any())
            rb.first_half(dt, g);
          else
            lane[n++] = &rb;
        }
        if (n > 0) RigidBody::first_half_4(lane, n, dt, g);
        double d = 0;
        for (std::size_t j = j0; j < j1; ++j) {
          const auto k = static_cast<std::size_t>(m.clump[j]);
          cl_.rotation[k] = cl_.clumps[k].rb.principal_orientation().toRotationMatrix();
          d = std::max(d, place_members(j, m, cl_.rotation[k], true));
        }
        return d;
      },
      false, kClumpParMin / 4);
  max_disp2_ = std::max(max_disp2_, d2);
}

// One pass per clump after the forces (the loads phase): the members' contact forces (their
// force less their own weight: the clump carries the weight of the union, not of the sum) and
// moments about the centroid; PFC local damping on that resultant (weight included), per
// component, with the damping coefficient of its members' material; then, in a step
// (dt_kick > 0), the rigid-body second half, and the members take the new velocities (the pose
// has not changed since place_members(dt) in this step, nor has its rotation matrix). Fused, the
// three read each clump once; they ran as three passes before, with the same arithmetic.
void World::clump_loads(double dt_hist, double dt_kick) {
  const ClumpMembers& m = clump_members();
  const Vec3 g = opt_.gravity;
  const bool track = ledger_.acc.tracking;
  if (track) cl_.work.resize(m.clump.size());
  par_for(
      m.clump.size(),
      [&](std::size_t j) {
        const auto k = static_cast<std::size_t>(m.clump[j]);
        Clump& c = cl_.clumps[k];
        c.rb.clear_loads();
        const Vec3 x = c.rb.pos();
        // summed in locals (the ball arrays could alias the clump's, which would keep the sums
        // in memory), in the same order as adding to the cleared loads one by one
        Vec3 fsum = Vec3::Zero(), tsum = Vec3::Zero();
        for (std::int32_t q = m.start[j]; q < m.start[j + 1]; ++q) {
          const auto i = static_cast<std::size_t>(m.row[static_cast<std::size_t>(q)]);
          const Vec3 f = balls_.force[i] - balls_.mass[i] * g;
          fsum += f;
          tsum += (balls_.pos[i] - x).cross(f) + balls_.torque[i];
        }
        c.rb.add_force(fsum);
        c.rb.add_torque(tsum);
        c.unbalanced = c.rb.force() + c.rb.mass() * g;
        const auto i0 = static_cast<std::size_t>(m.row[static_cast<std::size_t>(m.start[j])]);
        const double a = mats_[balls_.material[i0]].local_damping;
        double work = 0;
        if (a > 0) {
          const Vec3 f = c.unbalanced, t = c.rb.torque();
          const Vec3 v = c.rb.vel(), w = c.rb.spin();
          Vec3 fd, td;
          // the signs without branches: they follow the motion and mispredict half the time
          for (int q = 0; q < 3; ++q) {
            fd[q] = -a * std::abs(f[q]) * static_cast<double>((v[q] > 0) - (v[q] < 0));
            td[q] = -a * std::abs(t[q]) * static_cast<double>((w[q] > 0) - (w[q] < 0));
          }
          c.rb.add_force(fd);
          c.rb.add_torque(td);
          work = -(fd.dot(v) + td.dot(w)) * dt_hist;
        }
        if (track) cl_.work[j] = work;
        if (dt_kick > 0) {
          const Mat3& r = cl_.rotation[k];
          c.rb.second_half(dt_kick, g, r);
          place_members(j, m, r, false);
        }
      },
      kClumpParMin);
  // the damping's work in fixed blocks of the clump order, whatever the threads
  if (track)
    ledger_.acc.damping += det_sum(
        m.clump.size(), [&](std::size_t j) { return cl_.work[j]; }, kClumpParMin);
}

}  // namespace scree
