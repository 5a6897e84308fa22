#include "engine/dynamics/bodies.hpp"

#include <set>
#include <string>

#include "engine/core/error.hpp"
#include "engine/core/log.hpp"
#include "engine/core/memory.hpp"
#include "engine/io/checkpoint.hpp"

namespace scree {

static_assert(io::kBlittable<Cable>);

void BodyStore::save(io::ByteWriter& w) const {
  w.put<std::uint64_t>(meshes.size());
  for (const MeshWall& m : meshes) {
    w.put_str(m.name);
    const TriMesh& t = *m.mesh;
    w.put_vec(t.verts);
    w.put_vec(t.tris);
    w.put_vec(t.normals);
    w.put_vec(t.edges);
    w.put_vec(t.tri_edges);
    w.put_vec(t.edge_tris);
    w.put(t.lo);
    w.put(t.hi);
    for (std::size_t v : {t.dropped_degenerate, t.open_edges, t.nonmanifold_edges, t.inconsistent_edges}) w.put<std::uint64_t>(v);
    w.put(m.material);
    w.put(m.id);
    w.put(m.body);
    w.put<std::uint8_t>(m.contact);
    for (const Vec3& v : {m.pivot_local, m.pivot, m.vel, m.spin, m.pivot0, m.force, m.torque}) w.put(v);
    w.put(m.rot);
    w.put(m.rot0);
    w.put(m.reach);
  }
  w.put<std::uint64_t>(bodies.size());
  for (const Body& b : bodies) {
    w.put(b.rb);
    w.put(b.cg_local);
    w.put_vec(b.walls);
    w.put(b.id);
    w.put(b.contact_force);
    w.put(b.contact_torque);
  }
  w.put_vec(cables);
  // a measure's last count is state (it is reused within a step); its wall time is not
  w.put<std::uint64_t>(measures.size());
  for (const Measure& q : measures) {
    w.put(q.mesh);
    w.put(q.volume);
    w.put(q.step);
    w.put<std::uint64_t>(q.count);
    w.put(q.mass);
    w.put(q.ball_volume);
  }
  w.put(cable_strain);
}

namespace {

// a mesh's topology refers to its own vertices, edges and triangles only: checked before the
// triangle grid (and anything else) reads it
void check_mesh(const io::LoadCheck& check, const std::string& at, const TriMesh& t) {
  const auto nv = static_cast<long long>(t.verts.size()), nt = static_cast<long long>(t.tris.size()), ne = static_cast<long long>(t.edges.size());
  if (nt == 0) check.count(at + ".tris", 0, 1);
  check.finite_all(at + ".verts", t.verts);
  for (std::size_t k = 0; k < t.tris.size(); ++k)
    for (int c = 0; c < 3; ++c) check.index(strf("%s.tris[%zu][%d]", at.c_str(), k, c), t.tris[k][static_cast<std::size_t>(c)], 0, nv);
  check.size(at + ".normals", t.normals, t.tris.size());
  check.finite_all(at + ".normals", t.normals);
  for (std::size_t k = 0; k < t.edges.size(); ++k)
    for (int c = 0; c < 2; ++c) check.index(strf("%s.edges[%zu][%d]", at.c_str(), k, c), t.edges[k][static_cast<std::size_t>(c)], 0, nv);
  check.size(at + ".tri_edges", t.tri_edges, t.tris.size());
  for (std::size_t k = 0; k < t.tri_edges.size(); ++k)
    for (int c = 0; c < 3; ++c) check.index(strf("%s.tri_edges[%zu][%d]", at.c_str(), k, c), t.tri_edges[k][static_cast<std::size_t>(c)], 0, ne);
  check.size(at + ".edge_tris", t.edge_tris, t.edges.size());
  if (!t.lo.allFinite() || !t.hi.allFinite() || !(t.lo.array() <= t.hi.array()).all())
    check.fail(at + ".bounds", strf("(%g, %g, %g) to (%g, %g, %g)", t.lo.x(), t.lo.y(), t.lo.z(), t.hi.x(), t.hi.y(), t.hi.z()), "a finite box");
}

}  // namespace

void BodyStore::load(io::ByteReader& r, const std::string& what) {
  const io::LoadCheck check(what);
  const auto nmesh = r.get<std::uint64_t>();
  for (std::uint64_t k = 0; k < nmesh; ++k) {
    MeshWall m;
    m.name = r.get_str();
    auto t = std::make_shared<TriMesh>();
    r.get_vec(t->verts);
    r.get_vec(t->tris);
    r.get_vec(t->normals);
    r.get_vec(t->edges);
    r.get_vec(t->tri_edges);
    r.get_vec(t->edge_tris);
    t->lo = r.get<Vec3>();
    t->hi = r.get<Vec3>();
    for (std::size_t* v : {&t->dropped_degenerate, &t->open_edges, &t->nonmanifold_edges, &t->inconsistent_edges}) *v = r.get<std::uint64_t>();
    check_mesh(check, strf("meshes[%llu]", static_cast<unsigned long long>(k)), *t);
    m.mesh = t;
    m.grid = std::make_shared<const TriangleGrid>(*t);
    m.material = r.get<std::int32_t>();
    m.id = r.get<std::int64_t>();
    m.body = r.get<std::int32_t>();
    m.contact = r.get<std::uint8_t>() != 0;
    for (Vec3* v : {&m.pivot_local, &m.pivot, &m.vel, &m.spin, &m.pivot0, &m.force, &m.torque}) *v = r.get<Vec3>();
    m.rot = r.get<Mat3>();
    m.rot0 = r.get<Mat3>();
    m.reach = r.get<double>();
    const std::string at = strf("meshes[%llu]", static_cast<unsigned long long>(k));
    for (const auto& [name, v] :
         {std::pair{".pivot_local", &m.pivot_local}, {".pivot", &m.pivot}, {".vel", &m.vel}, {".spin", &m.spin}, {".pivot0", &m.pivot0}})
      if (!v->allFinite()) check.not_finite(at + name, v->x(), v->y(), v->z());
    if (!m.rot.allFinite() || !m.rot0.allFinite()) check.fail(at + ".rot", "a matrix with a non-finite entry", "a rotation");
    check.finite(at + ".reach", m.reach, 0);
    meshes.push_back(std::move(m));
  }
  const auto nb = r.get<std::uint64_t>();
  for (std::uint64_t k = 0; k < nb; ++k) {
    Body b;
    b.rb = r.get<RigidBody>();
    b.cg_local = r.get<Vec3>();
    r.get_vec(b.walls);
    b.id = r.get<std::int64_t>();
    b.contact_force = r.get<Vec3>();
    b.contact_torque = r.get<Vec3>();
    if (const std::string bad = b.rb.check(); !bad.empty()) check.refuse(strf("bodies[%llu]", static_cast<unsigned long long>(k)), bad);
    bodies.push_back(std::move(b));
  }
  r.get_vec(cables);
  const auto nq = r.get<std::uint64_t>();
  for (std::uint64_t k = 0; k < nq; ++k) {
    Measure q;
    q.mesh = r.get<std::int32_t>();
    q.volume = r.get<double>();
    q.step = r.get<std::int64_t>();
    q.count = r.get<std::uint64_t>();
    q.mass = r.get<double>();
    q.ball_volume = r.get<double>();
    check.index(strf("measures[%llu].mesh", static_cast<unsigned long long>(k)), q.mesh, 0, static_cast<long long>(meshes.size()));
    q.inside = std::make_shared<const InsideTest>(*meshes[static_cast<std::size_t>(q.mesh)].mesh);
    measures.push_back(std::move(q));
  }
  cable_strain = r.get<double>();
}

std::size_t BodyStore::bytes() const {
  std::size_t b = capacity_bytes(meshes, bodies, cables, measures);
  std::set<const void*> seen;  // meshes, grids and inside tests are shared between walls
  for (const MeshWall& m : meshes) {
    if (m.mesh && seen.insert(m.mesh.get()).second) b += sizeof(TriMesh) + mesh_bytes(*m.mesh);
    if (m.grid && seen.insert(m.grid.get()).second) b += sizeof(TriangleGrid) + m.grid->bytes();
  }
  for (const Measure& q : measures)
    if (q.inside && seen.insert(q.inside.get()).second) b += sizeof(InsideTest) + q.inside->bytes();
  for (const Body& o : bodies) b += capacity_bytes(o.walls);
  return b;
}

}  // namespace scree
