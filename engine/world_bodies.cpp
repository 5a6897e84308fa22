// Meshes, bodies, cables and measures: the parts of the World that move walls (thesis ch. 3).
// A scene without them runs none of this: every loop here is over empty lists.
#include <algorithm>
#include <chrono>
#include <cmath>

#include "engine/contact/models.hpp"
#include "engine/core/error.hpp"
#include "engine/core/log.hpp"
#include "engine/core/parallel.hpp"
#include "engine/world.hpp"

namespace scree {

namespace {

constexpr std::uint32_t kFeatureShift = 30;
std::uint32_t feature_key(Feature f, std::int32_t index) {
  return (static_cast<std::uint32_t>(f) << kFeatureShift) | static_cast<std::uint32_t>(index);
}

Mat3 rotation_of(const Vec3& w, double dt) {
  const double a = w.norm() * dt;
  if (!(a > 0)) return Mat3::Identity();
  return Eigen::AngleAxisd(a, w.normalized()).toRotationMatrix();
}

}  // namespace

// ---------------------------------------------------------------- creation

std::size_t World::add_mesh(const MeshSpec& s) {
  if (!s.mesh || s.mesh->tris.empty()) throw Error("mesh: no triangles");
  if (s.material < 0 || s.material >= mats_.size()) throw Error("mesh: unknown material");
  MeshWall m;
  m.name = s.name;
  m.mesh = s.mesh;
  m.grid = std::make_shared<const TriangleGrid>(*s.mesh);
  m.material = s.material;
  m.contact = s.contact;
  m.id = next_wall_id_++;
  m.rot = s.orientation.normalized().toRotationMatrix();
  const Vec3 centre_local = 0.5 * (s.mesh->lo + s.mesh->hi);
  // pose: x_world = pos + R x_local; the pivot is the given centre or the box centre
  const Vec3 pivot = s.center ? *s.center : Vec3(s.pos + m.rot * centre_local);
  m.pivot = pivot;
  m.pivot_local = m.rot.transpose() * (pivot - s.pos);
  m.vel = s.vel;
  m.spin = s.spin;
  for (const Vec3& v : s.mesh->verts) m.reach = std::max(m.reach, (v - m.pivot_local).norm());
  m.pivot0 = m.pivot;
  m.rot0 = m.rot;
  bo_.meshes.push_back(std::move(m));
  list_valid_ = false;
  forces_valid_ = false;
  dt_dirty_ = true;
  return bo_.meshes.size() - 1;
}

std::size_t World::add_body(const BodySpec& s) {
  Body b;
  b.id = static_cast<std::int64_t>(bo_.bodies.size()) + 1;
  Quat frame = Quat::Identity();
  Vec3 origin_world = Vec3::Zero();  // where the reference frame's origin is now
  for (std::int32_t wi : s.walls) {
    if (wi < 0 || static_cast<std::size_t>(wi) >= bo_.meshes.size()) throw Error("body: unknown wall");
    if (bo_.meshes[static_cast<std::size_t>(wi)].body >= 0)
      throw Error(strf("body: mesh wall %lld already belongs to body %d", static_cast<long long>(bo_.meshes[static_cast<std::size_t>(wi)].id),
                       bo_.meshes[static_cast<std::size_t>(wi)].body + 1));
  }
  if (!s.walls.empty()) {
    const MeshWall& m0 = bo_.meshes[static_cast<std::size_t>(s.walls[0])];
    frame = Quat(m0.rot).normalized();
    origin_world = m0.to_world(Vec3::Zero());
    for (std::int32_t wi : s.walls) {
      const MeshWall& m = bo_.meshes[static_cast<std::size_t>(wi)];
      if ((m.rot - m0.rot).norm() > 1e-12 || (m.to_world(Vec3::Zero()) - origin_world).norm() > 1e-12)
        throw Error("body: its meshes must share one frame (give them the same pos and orientation)");
    }
  }
  if (s.density > 0 && s.mass > 0) throw Error("body: give mass or density, not both");
  double mass = s.mass;
  Vec3 cg = s.cg.value_or(Vec3::Zero());
  Mat3 inertia = s.inertia.value_or(Mat3::Zero());
  // the shift of an inertia tensor from the centre of mass to a point at offset c, per unit mass
  auto shift = [](const Vec3& c) { return Mat3(c.squaredNorm() * Mat3::Identity() - c * c.transpose()); };
  if (s.density > 0) {
    // mass properties of the solid the closed meshes bound, in the reference frame
    if (s.walls.empty()) throw Error("body: density needs walls (closed meshes) to compute the mass from");
    double vol = 0;
    Vec3 first = Vec3::Zero();
    Mat3 about_origin = Mat3::Zero();  // per unit density
    for (std::int32_t wi : s.walls) {
      const MeshWall& m = bo_.meshes[static_cast<std::size_t>(wi)];
      MassProperties mp;
      try {
        mp = mass_properties(*m.mesh);
      } catch (const Error& e) {
        throw Error(std::string("body: density given, but mesh '") + m.name + "': " + e.what());
      }
      vol += mp.volume;
      first += mp.volume * mp.centroid;
      about_origin += mp.inertia + mp.volume * shift(mp.centroid);
    }
    mass = s.density * vol;
    if (!s.cg) cg = first / vol;
    if (!s.inertia) inertia = s.density * about_origin - mass * shift(cg);
  }
  if (!(mass > 0) || !std::isfinite(mass)) throw Error(strf("body: mass must be > 0 (got %g)", mass));
  if (!s.inertia && !(s.density > 0))
    throw Error("body: give inertia = {{Ixx,Ixy,Ixz},{Iyx,Iyy,Iyz},{Izx,Izy,Izz}} about the cg, or density with closed meshes");
  // a body without walls: its reference frame is the world frame at creation
  b.rb = RigidBody(mass, inertia, Vec3(origin_world + frame * cg), frame);
  b.cg_local = cg;
  b.rb.set_locks(s.locks);
  b.rb.set_vel(s.vel);
  b.rb.set_spin(s.spin);
  b.walls = s.walls;
  const auto bi = static_cast<std::int32_t>(bo_.bodies.size());
  for (std::int32_t wi : s.walls) {
    MeshWall& m = bo_.meshes[static_cast<std::size_t>(wi)];
    m.body = bi;
    // the mesh now turns about the body's cg: how far its vertices reach from it
    m.reach = 0;
    for (const Vec3& v : m.mesh->verts) m.reach = std::max(m.reach, (v - cg).norm());
  }
  bo_.bodies.push_back(b);
  sync_meshes();
  list_valid_ = false;
  forces_valid_ = false;
  dt_dirty_ = true;
  return bo_.bodies.size() - 1;
}

std::size_t World::add_cable(const CableSpec& s) {
  if (s.body < 0 || static_cast<std::size_t>(s.body) >= bo_.bodies.size()) throw Error("cable: unknown body");
  if (!(s.stiffness > 0) || !std::isfinite(s.stiffness)) throw Error(strf("cable: stiffness must be > 0 (got %g)", s.stiffness));
  if (!std::isfinite(s.speed)) throw Error("cable: speed must be finite");
  const Body& b = bo_.bodies[static_cast<std::size_t>(s.body)];
  Cable c;
  c.body = s.body;
  c.hitch_local = s.hitch;
  c.anchor = s.anchor;
  c.stiffness = s.stiffness;
  c.speed = s.speed;
  if (!(s.damping >= 0) || !std::isfinite(s.damping)) throw Error(strf("cable: damping must be >= 0 (got %g)", s.damping));
  c.damping = 2 * s.damping * std::sqrt(s.stiffness * b.rb.mass());
  c.hitch = b.to_world(s.hitch);
  c.length = (c.anchor - c.hitch).norm();
  if (!(c.length > 0)) throw Error("cable: the anchor coincides with the hitch point");
  c.rest = c.length;  // starts taut at zero tension
  c.id = static_cast<std::int64_t>(bo_.cables.size()) + 1;
  // a hitch far from the body is likely a unit or frame mistake
  double size = 0;
  for (std::int32_t wi : b.walls)
    size = std::max(size, (bo_.meshes[static_cast<std::size_t>(wi)].mesh->hi - bo_.meshes[static_cast<std::size_t>(wi)].mesh->lo).norm());
  const double dist = (s.hitch - b.cg_local).norm();
  if (size > 0 && dist > 2 * size)
    log_line(LogLevel::warn, strf("cable %lld: the hitch point is %.3g m from the body's centre of gravity, %.3g x the size of its meshes (%.3g m); "
                                  "is it in the body's frame and in metres?",
                                  static_cast<long long>(c.id), dist, dist / size, size));
  bo_.cables.push_back(c);
  forces_valid_ = false;
  dt_dirty_ = true;
  return bo_.cables.size() - 1;
}

std::size_t World::add_measure(std::int32_t mesh) {
  if (mesh < 0 || static_cast<std::size_t>(mesh) >= bo_.meshes.size()) throw Error("measure: unknown mesh");
  const MeshWall& m = bo_.meshes[static_cast<std::size_t>(mesh)];
  Measure q;
  q.mesh = mesh;
  try {
    q.inside = std::make_shared<const InsideTest>(*m.mesh);
    q.volume = mass_properties(*m.mesh).volume;
  } catch (const Error& e) {
    throw Error(std::string("measure: mesh '") + m.name + "' " + e.what());
  }
  bo_.measures.push_back(q);
  return bo_.measures.size() - 1;
}

const Measure& World::measure(std::size_t k) {
  Measure& q = bo_.measures.at(k);
  if (q.step == step_) return q;
  const auto t0 = std::chrono::steady_clock::now();
  const MeshWall& m = bo_.meshes[static_cast<std::size_t>(q.mesh)];
  const InsideTest& in = *q.inside;
  // world bounding box of the mesh as a pre-filter, then the local-frame test
  const Vec3 lo = in.lo(), hi = in.hi();
  Vec3 wlo = Vec3::Constant(kInf), whi = Vec3::Constant(-kInf);
  for (int c = 0; c < 8; ++c) {
    const Vec3 corner((c & 1) ? hi.x() : lo.x(), (c & 2) ? hi.y() : lo.y(), (c & 4) ? hi.z() : lo.z());
    const Vec3 w = m.to_world(corner);
    wlo = wlo.cwiseMin(w);
    whi = whi.cwiseMax(w);
  }
  std::size_t count = 0;
  double mass = 0, vol = 0;
  for (std::size_t i = 0; i < balls_.size(); ++i) {
    const Vec3& p = balls_.pos[i];
    if ((p.array() < wlo.array()).any() || (p.array() > whi.array()).any()) continue;
    if (!in.inside(m.to_local(p))) continue;
    ++count;
    mass += cl_.clumps.empty() ? balls_.mass[i] : mass_share(i);
    const double r = balls_.radius[i];
    vol += 4.0 / 3.0 * kPi * r * r * r;
  }
  q.count = count;
  q.mass = mass;
  q.ball_volume = vol;
  q.step = step_;
  q.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return q;
}

// ---------------------------------------------------------------- motion

void World::sync_meshes() {
  for (std::size_t bi = 0; bi < bo_.bodies.size(); ++bi) {
    const Body& b = bo_.bodies[bi];
    const Mat3 r = b.rb.orientation().toRotationMatrix();
    for (std::int32_t wi : b.walls) {
      MeshWall& m = bo_.meshes[static_cast<std::size_t>(wi)];
      m.pivot_local = b.cg_local;
      m.pivot = b.rb.pos();
      m.rot = r;
      m.vel = b.rb.vel();
      m.spin = b.rb.spin();
    }
  }
}

// the walls whose motion is prescribed: planes and meshes that belong to no body
void World::move_walls(double dt) {
  for (Plane& p : pw_.planes) p.point += dt * p.vel;
  for (MeshWall& m : bo_.meshes) {
    if (m.body >= 0) continue;
    m.pivot += dt * m.vel;
    if (m.spin.squaredNorm() > 0) m.rot = rotation_of(m.spin, dt) * m.rot;
  }
}

double World::mesh_displacement() const {
  double d = 0;
  for (const MeshWall& m : bo_.meshes) d = std::max(d, m.moved());
  return d;
}

// ---------------------------------------------------------------- contacts

void World::build_mesh_candidates() {
  const std::size_t n = balls_.size();
  mc_.cand.clear();
  mc_.rows.clear();
  if (bo_.meshes.empty()) {
    mc_.start.clear();
    return;
  }
  mc_.start.assign(n + 1, 0);
  std::vector<std::int32_t> tris;
  for (std::size_t i = 0; i < n; ++i) {
    const double reach = balls_.radius[i] + skin_;
    const std::size_t before = mc_.cand.size();
    for (std::size_t mi = 0; mi < bo_.meshes.size(); ++mi) {
      const MeshWall& m = bo_.meshes[mi];
      if (!m.contact) continue;
      const Vec3 p = m.to_local(balls_.pos[i]);
      if ((p.array() < m.mesh->lo.array() - reach).any() || (p.array() > m.mesh->hi.array() + reach).any()) continue;
      tris.clear();
      m.grid->query(p, reach, tris);
      std::sort(tris.begin(), tris.end());
      for (std::int32_t t : tris) mc_.cand.push_back({static_cast<std::int32_t>(mi), t});
    }
    if (mc_.cand.size() > before) mc_.rows.push_back(static_cast<std::int32_t>(i));
    mc_.start[i + 1] = static_cast<std::int32_t>(mc_.cand.size());
  }
  for (MeshWall& m : bo_.meshes) {
    m.pivot0 = m.pivot;
    m.rot0 = m.rot;
  }
}

// one ball row's contacts with the meshes: its own force and torque, and the records (contacts
// and wall loads) the ordered reduction in mesh_forces applies
void World::mesh_row(std::size_t i, double dt_hist, bool track, MeshBlock& out) {
  struct Hit {
    std::int32_t mesh, tri;
    ClosestPoint cp;
    Vec3 n;  // world, from the surface towards the ball centre
    double dist;
  };
  thread_local std::vector<Hit> hits, kept;
  thread_local std::vector<std::uint8_t> claimed;
  const auto& old = mc_.old_contacts;
  const double r = balls_.radius[i];
  const Vec3& x = balls_.pos[i];
  hits.clear();
  std::int32_t last_mesh = -1;
  Vec3 p_local = Vec3::Zero();
  for (std::int32_t k = mc_.start[i]; k < mc_.start[i + 1]; ++k) {
    const MeshCandidate& c = mc_.cand[static_cast<std::size_t>(k)];
    const MeshWall& m = bo_.meshes[static_cast<std::size_t>(c.mesh)];
    if (c.mesh != last_mesh) {
      p_local = m.to_local(x);
      last_mesh = c.mesh;
    }
    // the distance to the triangle's plane bounds the distance to the triangle from below: most
    // candidates (listed within the reach and skin) are out of touch by it, with no projection
    const TriMesh& tm = *m.mesh;
    const auto t = static_cast<std::size_t>(c.tri);
    const double plane = tm.normals[t].dot(p_local - tm.verts[static_cast<std::size_t>(tm.tris[t][0])]);
    if (!(plane * plane < r * r)) continue;
    const ClosestPoint cp = closest_on_triangle(tm, c.tri, p_local);
    if (!(cp.dist2 < r * r)) continue;
    Hit h{c.mesh, c.tri, cp, Vec3::Zero(), std::sqrt(cp.dist2)};
    h.n = h.dist > 1e-12 * r ? Vec3(m.rot * (p_local - cp.point) / h.dist) : Vec3(m.rot * m.mesh->normals[static_cast<std::size_t>(c.tri)]);
    hits.push_back(h);
  }
  if (hits.empty()) return;
  // one contact per feature, per connected patch: a face hides the edges and vertices of its
  // triangle, an edge hides its end vertices; of contacts whose normals differ by less than
  // 30 degrees (one smooth patch, e.g. the facets of a tessellated curve) only the deepest counts
  std::sort(hits.begin(), hits.end(), [](const Hit& a, const Hit& b) { return a.dist < b.dist; });
  kept.clear();
  for (const Hit& h : hits) {
    const TriMesh& mm = *bo_.meshes[static_cast<std::size_t>(h.mesh)].mesh;
    bool drop = false;
    for (const Hit& k : kept) {
      if (k.mesh != h.mesh) continue;
      if (k.cp.feature == h.cp.feature && k.cp.index == h.cp.index)
        drop = true;
      else if (k.n.dot(h.n) > 0.8660254037844386)
        drop = true;
      else if (k.cp.feature == Feature::Face) {
        const auto& te = mm.tri_edges[static_cast<std::size_t>(k.cp.index)];
        const auto& tv = mm.tris[static_cast<std::size_t>(k.cp.index)];
        if (h.cp.feature == Feature::Edge && (te[0] == h.cp.index || te[1] == h.cp.index || te[2] == h.cp.index)) drop = true;
        if (h.cp.feature == Feature::Vertex && (tv[0] == h.cp.index || tv[1] == h.cp.index || tv[2] == h.cp.index)) drop = true;
      } else if (k.cp.feature == Feature::Edge && h.cp.feature == Feature::Vertex) {
        const auto& ev = mm.edges[static_cast<std::size_t>(k.cp.index)];
        if (ev[0] == h.cp.index || ev[1] == h.cp.index) drop = true;
      }
      if (drop) break;
    }
    if (!drop) kept.push_back(h);
  }
  // the previous contacts of this ball
  const auto lo =
      std::lower_bound(old.begin(), old.end(), static_cast<std::int32_t>(i), [](const MeshContact& c, std::int32_t row) { return c.row < row; });
  auto hi_it = lo;
  while (hi_it != old.end() && hi_it->row == static_cast<std::int32_t>(i)) ++hi_it;
  claimed.assign(static_cast<std::size_t>(hi_it - lo), 0);
  for (const Hit& h : kept) {
    const MeshWall& m = bo_.meshes[static_cast<std::size_t>(h.mesh)];
    MeshContact mc{static_cast<std::int32_t>(i),
                   balls_.slot[i],
                   balls_.gen_of_slot(balls_.slot[i]),
                   h.mesh,
                   feature_key(h.cp.feature, h.cp.index),
                   0,
                   h.n,
                   ContactHistory{},
                   ContactAux{}};
    // carry the history of the same feature, else of the closest normal on the same mesh
    std::ptrdiff_t best = -1;
    double best_dot = 0.7;
    for (auto it = lo; it != hi_it; ++it) {
      const auto o = static_cast<std::size_t>(it - lo);
      if (claimed[o] || it->mesh != h.mesh) continue;
      if (it->feature == mc.feature) {
        best = static_cast<std::ptrdiff_t>(o);
        break;
      }
      const double d = it->n.dot(h.n);
      if (d > best_dot) {
        best_dot = d;
        best = static_cast<std::ptrdiff_t>(o);
      }
    }
    if (best >= 0) {
      claimed[static_cast<std::size_t>(best)] = 1;
      mc.h = (lo + best)->h;
      mc.aux = (lo + best)->aux;
    }
    const Vec3 point = m.to_world(h.cp.point);
    ContactFrame f;
    f.n = h.n;
    f.overlap = r - h.dist;
    const double ci = h.dist;
    const Vec3 vrel = balls_.vel[i] - m.velocity_at(point);
    f.vn = vrel.dot(f.n);
    f.vt = vrel - f.vn * f.n - (ci * balls_.spin[i]).cross(f.n);
    f.r_eff = r;
    f.m_eff = balls_.mass[i];
    f.dt = dt_hist;
    const PairParams& p = mats_.pair(balls_.material[i], m.material);
    ContactResult res = contact_force(f, p, mc.h, need_aux_ ? &mc.aux : nullptr);
    const Vec3 roll = p.mu_roll > 0 ? rolling_moment(f, p, balls_.spin[i] - m.spin, res) : Vec3::Zero();
    balls_.force[i] += res.force;
    balls_.torque[i] += -ci * f.n.cross(res.ft) + roll;
    if (pc_.row_fn.size() == balls_.size()) pc_.row_fn[i] += res.normal;
    // the reaction on the wall acts at the contact point (ball centre - ci n)
    MeshLoad l;
    l.force = res.force;
    l.torque = (point - m.pivot).cross(res.force) + roll;
    out.max_rel = std::max(out.max_rel, f.overlap / r);
    if (track) {
      l.strain = res.strain;
      l.damping = res.damping_work;
      l.friction = res.friction_work;
      l.boundary = m.body < 0 ? res.force.dot(m.velocity_at(point)) * dt_hist : 0.0;
    }
    out.contacts.push_back(mc);
    out.loads.push_back(l);
  }
}

void World::mesh_forces(double dt_hist) {
  for (MeshWall& m : bo_.meshes) {
    m.force.setZero();
    m.torque.setZero();
  }
  for (Body& b : bo_.bodies) {
    b.contact_force.setZero();
    b.contact_torque.setZero();
  }
  std::swap(mc_.old_contacts, mc_.contacts);
  mc_.contacts.clear();
  mc_.strain = 0;
  if (bo_.meshes.empty() || mc_.start.size() != balls_.size() + 1) {
    mc_.old_contacts.clear();
    return;
  }
  // the previous contacts by current row (rows change at deletions and reorderings)
  auto& old = mc_.old_contacts;
  {
    std::size_t keep = 0;
    bool sorted = true;
    for (std::size_t k = 0; k < old.size(); ++k) {
      MeshContact c = old[k];
      if (static_cast<std::size_t>(c.slot) >= balls_.slot_count() || balls_.gen_of_slot(c.slot) != c.gen || balls_.row_of_slot(c.slot) < 0) continue;
      c.row = balls_.row_of_slot(c.slot);
      if (keep > 0 && c.row < old[keep - 1].row) sorted = false;
      old[keep++] = c;
    }
    old.resize(keep);
    if (!sorted) std::stable_sort(old.begin(), old.end(), [](const MeshContact& a, const MeshContact& b) { return a.row < b.row; });
  }
  const bool track = ledger_.acc.tracking;
  // rows in fixed blocks: each block finds its rows' contacts and forces in parallel (a row
  // writes only its own ball), then the blocks are reduced in row order onto the walls, so the
  // walls' loads and the energy terms are summed in the same order on any thread count
  const std::size_t nrows = mc_.rows.size();
  constexpr std::size_t kRowsPerBlock = 64;
  const std::size_t nblocks = (nrows + kRowsPerBlock - 1) / kRowsPerBlock;
  if (mc_.blocks.size() < nblocks) mc_.blocks.resize(nblocks);
  auto block = [&](std::size_t bi) {
    MeshBlock& out = mc_.blocks[bi];
    out.contacts.clear();
    out.loads.clear();
    out.max_rel = 0;
    const std::size_t q1 = std::min(nrows, (bi + 1) * kRowsPerBlock);
    for (std::size_t q = bi * kRowsPerBlock; q < q1; ++q) mesh_row(static_cast<std::size_t>(mc_.rows[q]), dt_hist, track, out);
  };
  par_for(nblocks, block, 2);  // three blocks or more: fewer rows are not worth a fork
  for (std::size_t bi = 0; bi < nblocks; ++bi) {
    const MeshBlock& out = mc_.blocks[bi];
    for (std::size_t k = 0; k < out.contacts.size(); ++k) {
      const MeshLoad& l = out.loads[k];
      MeshWall& m = bo_.meshes[static_cast<std::size_t>(out.contacts[k].mesh)];
      m.force -= l.force;
      m.torque -= l.torque;
      if (track) {
        mc_.strain += l.strain;
        ledger_.acc.damping += l.damping;
        ledger_.acc.friction += l.friction;
        ledger_.acc.boundary += l.boundary;
      }
    }
    mc_.contacts.insert(mc_.contacts.end(), out.contacts.begin(), out.contacts.end());
    max_rel_overlap_ = std::max(max_rel_overlap_, out.max_rel);
  }
  for (std::size_t mi = 0; mi < bo_.meshes.size(); ++mi) {
    const MeshWall& m = bo_.meshes[mi];
    if (m.body < 0) continue;
    Body& b = bo_.bodies[static_cast<std::size_t>(m.body)];
    b.contact_force += m.force;
    b.contact_torque += m.torque + (m.pivot - b.rb.pos()).cross(m.force);
  }
}

void World::body_loads(double dt_hist) {
  bo_.cable_strain = 0;
  for (Body& b : bo_.bodies) {
    b.rb.clear_loads();
    b.rb.add_force(b.contact_force);
    b.rb.add_torque(b.contact_torque);
  }
  for (Cable& c : bo_.cables) {
    Body& b = bo_.bodies[static_cast<std::size_t>(c.body)];
    const Vec3 hitch = b.to_world(c.hitch_local);
    const Vec3 old_force = c.force, old_hitch = c.hitch;
    const double old_tension = c.tension;
    const Vec3 d = c.anchor - hitch;
    c.length = d.norm();
    const double stretch = c.length - c.rest;
    // a dashpot beside the spring acts on the stretch rate (hitch moving away, reel pulling in),
    // only while stretched, and never pushes
    double dash = 0;
    if (stretch > 0 && c.damping > 0 && c.length > 0) {
      const Vec3 vh = b.rb.vel() + b.rb.spin().cross(hitch - b.rb.pos());
      const double rate = -vh.dot(d / c.length) + c.speed;
      dash = c.damping * rate;
    }
    c.tension = stretch > 0 ? std::max(0.0, c.stiffness * stretch + dash) : 0.0;
    if (ledger_.acc.tracking && dt_hist > 0 && stretch > 0 && c.damping > 0) {
      // what the dashpot takes: its force (tension less the spring's, also while the two cancel) x rate
      const Vec3 vh = b.rb.vel() + b.rb.spin().cross(hitch - b.rb.pos());
      const double rate = -vh.dot(d / c.length) + c.speed;
      ledger_.acc.damping += (c.tension - c.stiffness * stretch) * rate * dt_hist;
    }
    c.force = c.length > 0 ? Vec3(c.tension * d / c.length) : Vec3::Zero();
    c.hitch = hitch;
    if (dt_hist > 0) {
      // work on the body (trapezoidal), and by the reel on the cable
      const double w = 0.5 * (old_force + c.force).dot(hitch - old_hitch);
      c.work += w;
      if (ledger_.acc.tracking) ledger_.acc.boundary += 0.5 * (old_tension + c.tension) * c.speed * dt_hist;
    }
    if (stretch > 0) bo_.cable_strain += 0.5 * c.stiffness * stretch * stretch;
    b.rb.add_force_at(c.force, hitch);
  }
  if (!bw_.empty()) body_wall_forces(dt_hist);
}

}  // namespace scree
