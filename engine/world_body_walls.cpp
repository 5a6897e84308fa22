// Body-wall contacts (w:body_contact): a body's mesh vertices against a plane or a fixed mesh,
// e.g. a bucket that digs down to the rig's rigid floor. The wall has a front and a back: a
// plane's front is the side its normal points to, a mesh's the side its triangles face
// (counter-clockwise seen from the front). A vertex up to `reach` behind the wall touches it.
#include <algorithm>
#include <cmath>

#include "engine/core/error.hpp"
#include "engine/core/log.hpp"
#include "engine/world.hpp"

namespace scree {

namespace {

// where a vertex (world) is behind a wall, and by how much
struct Touch {
  bool hit = false;
  double overlap = 0;         // m
  Vec3 n = Vec3::Zero();      // unit, from the vertex towards the wall's front (the push on the body)
  Vec3 point = Vec3::Zero();  // the wall point it touches, world
};

Touch behind_plane(const Plane& p, const Vec3& x, double reach) {
  Touch t;
  const double d = p.normal.dot(x - p.point);
  if (!(d < 0 && d > -reach)) return t;
  t.hit = true;
  t.overlap = -d;
  t.n = p.normal;
  t.point = x - d * p.normal;
  return t;
}

Touch behind_mesh(const MeshWall& m, const Vec3& x, double reach, std::vector<std::int32_t>& tris) {
  Touch t;
  const Vec3 p = m.to_local(x);
  const TriMesh& tm = *m.mesh;
  if ((p.array() < tm.lo.array() - reach).any() || (p.array() > tm.hi.array() + reach).any()) return t;
  tris.clear();
  m.grid->query(p, reach, tris);
  ClosestPoint best;
  std::int32_t best_tri = -1;
  for (std::int32_t k : tris) {
    const ClosestPoint cp = closest_on_triangle(tm, k, p);
    if (cp.dist2 < best.dist2 || (cp.dist2 == best.dist2 && k < best_tri)) {
      best = cp;
      best_tri = k;
    }
  }
  if (best_tri < 0 || !(best.dist2 < reach * reach)) return t;
  const Vec3& face = tm.normals[static_cast<std::size_t>(best_tri)];
  if (!(face.dot(p - best.point) < 0)) return t;  // in front of the wall, or on it
  t.hit = true;
  t.overlap = std::sqrt(best.dist2);
  t.n = t.overlap > 1e-12 * reach ? Vec3(m.rot * (best.point - p) / t.overlap) : Vec3(m.rot * face);
  t.point = m.to_world(best.point);
  return t;
}

}  // namespace

std::size_t World::add_body_wall(const BodyWallSpec& s) {
  if (s.body < 0 || static_cast<std::size_t>(s.body) >= bo_.bodies.size()) throw Error("body_contact: unknown body");
  if ((s.plane >= 0) == (s.mesh >= 0)) throw Error("body_contact: give one wall, a plane or a mesh");
  if (s.plane >= 0 && static_cast<std::size_t>(s.plane) >= pw_.planes.size()) throw Error("body_contact: unknown plane");
  if (s.mesh >= 0) {
    if (static_cast<std::size_t>(s.mesh) >= bo_.meshes.size()) throw Error("body_contact: unknown mesh");
    const MeshWall& m = bo_.meshes[static_cast<std::size_t>(s.mesh)];
    if (m.body >= 0)
      throw Error(
          strf("body_contact: mesh '%s' moves with body %d; a body touches planes and meshes that no body carries", m.name.c_str(), m.body + 1));
    if (!m.contact) throw Error(strf("body_contact: mesh '%s' is virtual (contact = false)", m.name.c_str()));
  }
  if (!(s.kn > 0) || !std::isfinite(s.kn)) throw Error(strf("body_contact: stiffness must be > 0 (got %g)", s.kn));
  const double ks = s.ks < 0 ? s.kn : s.ks;
  if (!std::isfinite(ks)) throw Error(strf("body_contact: shear stiffness must be finite (got %g)", ks));
  if (!(s.friction >= 0) || !std::isfinite(s.friction)) throw Error(strf("body_contact: friction must be >= 0 (got %g)", s.friction));
  if (!(s.damping >= 0) || !std::isfinite(s.damping)) throw Error(strf("body_contact: damping must be >= 0 (got %g)", s.damping));
  const Body& b = bo_.bodies[static_cast<std::size_t>(s.body)];
  double size = 0;
  std::size_t verts = 0;
  for (std::int32_t wi : b.walls) {
    const MeshWall& m = bo_.meshes[static_cast<std::size_t>(wi)];
    if (!m.contact) continue;
    size = std::max(size, (m.mesh->hi - m.mesh->lo).norm());
    verts += m.mesh->verts.size();
  }
  if (verts == 0) throw Error(strf("body_contact: body %d has no mesh that touches (contact = true)", s.body + 1));
  BodyWall w;
  w.body = s.body;
  w.plane = s.plane;
  w.mesh = s.mesh;
  w.kn = s.kn;
  w.ks = ks;
  w.friction = s.friction;
  w.zeta = s.damping;
  w.c = 2 * s.damping * std::sqrt(s.kn * b.rb.mass());
  w.c_shear = 2 * s.damping * std::sqrt(ks * b.rb.mass());
  w.reach = s.reach < 0 ? 0.05 * size : s.reach;
  if (!(w.reach > 0) || !std::isfinite(w.reach)) throw Error(strf("body_contact: reach must be > 0 (got %g)", w.reach));
  w.id = static_cast<std::int64_t>(bw_.walls.size()) + 1;
  // vertices that start behind the wall are pushed out by their springs at once: say so
  std::size_t behind = 0;
  double deepest = 0;
  std::vector<std::int32_t> scratch;
  for (std::int32_t wi : b.walls) {
    const MeshWall& m = bo_.meshes[static_cast<std::size_t>(wi)];
    if (!m.contact) continue;
    for (const Vec3& v : m.mesh->verts) {
      const Vec3 x = m.to_world(v);
      const Touch t = s.plane >= 0 ? behind_plane(pw_.planes[static_cast<std::size_t>(s.plane)], x, w.reach)
                                   : behind_mesh(bo_.meshes[static_cast<std::size_t>(s.mesh)], x, w.reach, scratch);
      if (!t.hit) continue;
      ++behind;
      deepest = std::max(deepest, t.overlap);
    }
  }
  if (behind > 0)
    log_line(LogLevel::warn, strf("body_contact %lld: %zu of body %d's vertices start behind the wall (the deepest by %.3g m, %.3g N at its "
                                  "stiffness); they are pushed out from the first step",
                                  static_cast<long long>(w.id), behind, s.body + 1, deepest, s.kn * deepest));
  bw_.walls.push_back(w);
  forces_valid_ = false;
  dt_dirty_ = true;
  return bw_.walls.size() - 1;
}

// After body_loads has cleared the bodies' loads: each declared wall's touching vertices, in
// (wall, mesh, vertex) order, with the shear history of the same vertex carried from the last step.
void World::body_wall_forces(double dt_hist) {
  thread_local std::vector<BodyWallContact> old;
  thread_local std::vector<std::int32_t> tris, walls;
  old.swap(bw_.contacts);
  bw_.contacts.clear();
  bw_.strain = 0;
  const bool track = ledger_.acc.tracking;
  std::size_t o = 0;  // the merge pointer into the last step's contacts
  auto key_less = [](const BodyWallContact& a, std::int32_t wall, std::int32_t mesh, std::int32_t vertex) {
    if (a.wall != wall) return a.wall < wall;
    if (a.mesh != mesh) return a.mesh < mesh;
    return a.vertex < vertex;
  };
  for (std::size_t wk = 0; wk < bw_.walls.size(); ++wk) {
    BodyWall& bw = bw_.walls[wk];
    bw.force.setZero();
    bw.torque.setZero();
    bw.touching = 0;
    Body& b = bo_.bodies[static_cast<std::size_t>(bw.body)];
    const Plane* plane = bw.plane >= 0 ? &pw_.planes[static_cast<std::size_t>(bw.plane)] : nullptr;
    MeshWall* wall = bw.mesh >= 0 ? &bo_.meshes[static_cast<std::size_t>(bw.mesh)] : nullptr;
    walls.assign(b.walls.begin(), b.walls.end());
    std::sort(walls.begin(), walls.end());
    for (std::int32_t mi : walls) {
      const MeshWall& m = bo_.meshes[static_cast<std::size_t>(mi)];
      if (!m.contact) continue;
      // the whole mesh within m.reach of its cg: skip it when that sphere is clear of the wall
      if (plane && plane->normal.dot(m.pivot - plane->point) > m.reach) continue;
      if (wall) {
        const Vec3 c = wall->to_local(m.pivot);
        const Vec3 gap = (wall->mesh->lo - c).cwiseMax(c - wall->mesh->hi).cwiseMax(Vec3::Zero());
        if (gap.norm() > m.reach + bw.reach) continue;
      }
      const auto& verts = m.mesh->verts;
      for (std::size_t vk = 0; vk < verts.size(); ++vk) {
        const Vec3 x = m.to_world(verts[vk]);
        const Touch t = plane ? behind_plane(*plane, x, bw.reach) : behind_mesh(*wall, x, bw.reach, tris);
        if (!t.hit) continue;
        const auto vi = static_cast<std::int32_t>(vk);
        const auto wi = static_cast<std::int32_t>(wk);
        while (o < old.size() && key_less(old[o], wi, mi, vi)) ++o;
        Vec3 shear = Vec3::Zero();
        if (o < old.size() && old[o].wall == wi && old[o].mesh == mi && old[o].vertex == vi) {
          // the old shear turned into the new tangent plane, its length kept
          const Vec3& s0 = old[o].shear;
          shear = s0 - s0.dot(t.n) * t.n;
          const double l = shear.norm();
          if (l > 0) shear *= s0.norm() / l;
        }
        const double shear_energy0 = bw.ks > 0 ? 0.5 * shear.squaredNorm() / bw.ks : 0.0;
        const Vec3 v_wall = plane ? plane->vel : wall->velocity_at(t.point);
        const Vec3 vrel = m.velocity_at(x) - v_wall;
        const double vn = vrel.dot(t.n);  // > 0: the vertex moves out of the wall
        const Vec3 vt = vrel - vn * t.n;
        // normal: spring and dashpot, never pulling; shear: spring and dashpot (the same damping
        // ratio, with the shear stiffness) up to the Coulomb limit, where the spring slips to it
        const double spring = bw.kn * t.overlap;
        const double fn = std::max(0.0, spring - bw.c * vn);
        shear -= bw.ks * dt_hist * vt;
        Vec3 ft = shear - bw.c_shear * vt;
        const double limit = bw.friction * fn, fl = ft.norm();
        const bool slip = fl > limit;
        if (slip) {
          ft = fl > 0 ? Vec3(ft * (limit / fl)) : Vec3::Zero();
          shear = ft;
        }
        const Vec3 f = fn * t.n + ft;
        b.rb.add_force_at(f, x);
        bw.force += f;
        bw.torque += (x - b.rb.pos()).cross(f);
        if (plane)
          pw_.planes[static_cast<std::size_t>(bw.plane)].force -= f;
        else {
          wall->force -= f;
          wall->torque -= (t.point - wall->pivot).cross(f);
        }
        const double shear_energy = bw.ks > 0 ? 0.5 * shear.squaredNorm() / bw.ks : 0.0;
        bw_.strain += 0.5 * spring * t.overlap + shear_energy;
        if (track) {
          ledger_.acc.damping += -(fn - spring) * vn * dt_hist;  // the normal dashpot's share, against the motion
          // what the tangential force takes from the motion less what its spring stores: the
          // slip's work while sliding, the shear dashpot's while sticking
          const double taken = -ft.dot(vt) * dt_hist - (shear_energy - shear_energy0);
          (slip ? ledger_.acc.friction : ledger_.acc.damping) += taken;
          ledger_.acc.boundary += f.dot(v_wall) * dt_hist;  // work of a moving wall on the body
        }
        if (!bw.warned && t.overlap > 0.5 * bw.reach) {
          bw.warned = 1;
          log_line(LogLevel::warn, strf("step %lld: body_contact %lld: a vertex of body %d is %.3g m behind the wall, past half its reach (%.3g m); "
                                        "beyond the reach it goes through. Likely fix: a larger stiffness or reach",
                                        static_cast<long long>(step_), static_cast<long long>(bw.id), bw.body + 1, t.overlap, bw.reach));
        }
        ++bw.touching;
        BodyWallContact c;
        c.wall = wi;
        c.mesh = mi;
        c.vertex = vi;
        c.shear = shear;
        c.overlap = t.overlap;
        bw_.contacts.push_back(c);
      }
    }
  }
}

}  // namespace scree
