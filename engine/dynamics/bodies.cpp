#include "engine/dynamics/bodies.hpp"

#include "engine/core/error.hpp"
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

void BodyStore::load(io::ByteReader& r, const std::string& what) {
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
    if (q.mesh < 0 || static_cast<std::size_t>(q.mesh) >= meshes.size()) throw Error(what + ": a measure names a missing mesh");
    q.inside = std::make_shared<const InsideTest>(*meshes[static_cast<std::size_t>(q.mesh)].mesh);
    measures.push_back(std::move(q));
  }
  cable_strain = r.get<double>();
}

}  // namespace scree
