// Checkpoints: the World's complete state as a byte stream (engine/io/checkpoint.hpp holds the
// file container). Everything a step reads is saved — including the neighbour list, its split
// and the contact histories — so that a restored world continues bit for bit; scratch buffers
// that a step rewrites before reading are not.
#include <sstream>

#include "engine/contact/registry.hpp"
#include "engine/core/error.hpp"
#include "engine/core/log.hpp"
#include "engine/io/checkpoint.hpp"
#include "engine/world.hpp"

namespace scree {

namespace {

static_assert(io::kBlittable<RigidBody>);
static_assert(io::kBlittable<Plane>);
static_assert(io::kBlittable<Cable>);
static_assert(io::kBlittable<Energy>);
static_assert(io::kBlittable<WorldOptions>);
static_assert(io::kBlittable<ContactHistory>);
static_assert(io::kBlittable<ContactAux>);
static_assert(io::kBlittable<Bond>);
static_assert(io::kBlittable<BondBreak>);

constexpr std::uint64_t kMagic = 0x5343524545434b31ull;  // "SCREECK1"

}  // namespace

void World::checkpoint(const std::string& path, const io::SceneTags& scene) const {
  std::vector<unsigned char> state;
  save_state(state);
  io::write_checkpoint(path, state, static_cast<long long>(step_), time_, scene);
  log_line(LogLevel::info, strf("checkpoint '%s': step %lld, t = %.6g s, %zu balls, %zu bytes", path.c_str(), static_cast<long long>(step_), time_,
                                balls_.size(), state.size()));
}

std::unique_ptr<World> World::restore(const std::string& path, const io::SceneTags* expect) {
  if (expect) {
    const std::string diff = io::scene_differences(io::read_checkpoint_scene(path), *expect);
    if (!diff.empty()) throw Error("checkpoint '" + path + "' was saved from a different scene: " + diff);
  }
  const std::vector<unsigned char> state = io::read_checkpoint(path);
  io::ByteReader r(state, "checkpoint '" + path + "'");
  if (r.get<std::uint64_t>() != kMagic) throw Error("checkpoint '" + path + "': the state does not start like a Scree world");
  const auto opt = r.get<WorldOptions>();
  auto w = std::make_unique<World>(opt);
  w->load_state(state, "checkpoint '" + path + "'");
  return w;
}

void World::save_state(std::vector<unsigned char>& out) const {
  io::ByteWriter w;
  w.put(kMagic);
  w.put(opt_);
  // materials (index 0 is the built-in rigid one) and the pair table, replayed on restore
  w.put<std::int32_t>(mats_.size());
  for (std::int32_t i = 1; i < mats_.size(); ++i) {
    const Material& m = mats_[i];
    w.put_str(m.name);
    for (double v : {m.density, m.kn, m.ks, m.friction, m.local_damping, m.young, m.poisson}) w.put(v);
    w.put<std::uint8_t>(m.rigid);
  }
  w.put<std::uint64_t>(mats_.contacts().size());
  for (const ContactSpec& c : mats_.contacts()) save_contact_spec(w, c);
  // balls: every field of the table
#define SCREE_SAVE_FIELD(name, type, comps, unit, flags, doc) w.put_vec(balls_.name);
  SCREE_BALL_FIELDS(SCREE_SAVE_FIELD)
#undef SCREE_SAVE_FIELD
  w.put_vec(planes_);
  w.put_vec(row_of_slot_);
  w.put_vec(gen_of_slot_);
  w.put_vec(deleted_id_);
  w.put_vec(deleted_step_);
  w.put_vec(free_slots_);
  w.put_vec(pending_delete_);
  // the neighbour list and what the next step reads of it
  w.put_vec(pairs_.start);
  w.put_vec(pairs_.other);
  w.put_vec(pairs_.rstart);
  w.put_vec(pairs_.rpair);
  w.put_vec(hist_);
  w.put_vec(touch_);
  w.put_vec(row_fn_);
  w.put<std::uint64_t>(split_);
  w.put_vec(pe_strain_);
  w.put_vec(pe_damp_);
  w.put_vec(pe_fric_);
  w.put_vec(wstart_);
  w.put_vec(wplane_);
  w.put_vec(whist_);
  w.put_vec(wtouch_);
  w.put_vec(we_strain_);
  w.put_vec(we_damp_);
  w.put_vec(we_fric_);
  w.put_vec(we_bound_);
  w.put_vec(wf_);
  w.put_vec(fdamp_);
  w.put_vec(tdamp_);
  w.put<std::uint8_t>(any_local_damping_);
  w.put_vec(old_ids_);
  w.put<std::uint8_t>(need_aux_);
  w.put_vec(aux_);
  w.put_vec(waux_);
  for (double v : {skin_, dt_, time_, max_rel_overlap_, max_disp2_}) w.put(v);
  for (bool b : {list_valid_, forces_valid_, dt_dirty_}) w.put<std::uint8_t>(b);
  for (std::int64_t v : {step_, builds_, next_id_, next_wall_id_}) w.put(v);
  w.put<std::uint64_t>(first_bad_);
  // clumps
  w.put<std::uint64_t>(templates_.size());
  for (const ClumpTemplate& t : templates_) {
    w.put_str(t.name);
    w.put_vec(t.spheres);
    w.put(t.props.volume);
    w.put(t.props.centroid);
    w.put(t.props.inertia);
    w.put(t.props.error);
    w.put_str(t.props.method);
    w.put(t.bound);
  }
  w.put<std::uint64_t>(clumps_.size());
  for (const Clump& c : clumps_) {
    w.put(c.rb);
    w.put(c.tmpl);
    w.put_vec(c.slots);
    w.put_vec(c.local);
    w.put(c.id);
    w.put(c.unbalanced);
  }
  // meshes, bodies, cables, measures
  w.put<std::uint64_t>(meshes_.size());
  for (const MeshWall& m : meshes_) {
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
  w.put<std::uint64_t>(bodies_.size());
  for (const Body& b : bodies_) {
    w.put(b.rb);
    w.put(b.cg_local);
    w.put_vec(b.walls);
    w.put(b.id);
    w.put(b.contact_force);
    w.put(b.contact_torque);
  }
  w.put_vec(cables_);
  w.put<std::uint64_t>(measures_.size());
  for (const Measure& q : measures_) {
    w.put(q.mesh);
    w.put(q.volume);
    w.put(q.step);
    w.put<std::uint64_t>(q.count);
    w.put(q.mass);
    w.put(q.ball_volume);
    w.put(q.seconds);
  }
  w.put_vec(mcstart_);
  w.put_vec(mcand_);
  w.put_vec(mrows_);
  w.put_vec(mesh_contacts_);
  w.put(mesh_strain_);
  w.put(cable_strain_);
  w.put_vec(bonds_);
  w.put_vec(bond_breaks_);
  w.put(next_bond_id_);
  w.put(bond_released_);
  w.put(acc_);
  std::ostringstream rng;
  rng << rng_;
  w.put_str(rng.str());
  w.put(kMagic);
  out = w.bytes();
}

void World::load_state(const std::vector<unsigned char>& in, const std::string& what) {
  io::ByteReader r(in, what);
  r.get<std::uint64_t>();
  opt_ = r.get<WorldOptions>();
  const auto nm = r.get<std::int32_t>();
  for (std::int32_t i = 1; i < nm; ++i) {
    Material m;
    m.name = r.get_str();
    for (double* v : {&m.density, &m.kn, &m.ks, &m.friction, &m.local_damping, &m.young, &m.poisson}) *v = r.get<double>();
    m.rigid = r.get<std::uint8_t>() != 0;
    mats_.add(m);
  }
  const auto nc = r.get<std::uint64_t>();
  for (std::uint64_t k = 0; k < nc; ++k) mats_.set_contact(load_contact_spec(r));
  mats_.resolve();
#define SCREE_LOAD_FIELD(name, type, comps, unit, flags, doc) r.get_vec(balls_.name);
  SCREE_BALL_FIELDS(SCREE_LOAD_FIELD)
#undef SCREE_LOAD_FIELD
  r.get_vec(planes_);
  r.get_vec(row_of_slot_);
  r.get_vec(gen_of_slot_);
  r.get_vec(deleted_id_);
  r.get_vec(deleted_step_);
  r.get_vec(free_slots_);
  r.get_vec(pending_delete_);
  r.get_vec(pairs_.start);
  r.get_vec(pairs_.other);
  r.get_vec(pairs_.rstart);
  r.get_vec(pairs_.rpair);
  r.get_vec(hist_);
  r.get_vec(touch_);
  r.get_vec(row_fn_);
  split_ = r.get<std::uint64_t>();
  r.get_vec(pe_strain_);
  r.get_vec(pe_damp_);
  r.get_vec(pe_fric_);
  r.get_vec(wstart_);
  r.get_vec(wplane_);
  r.get_vec(whist_);
  r.get_vec(wtouch_);
  r.get_vec(we_strain_);
  r.get_vec(we_damp_);
  r.get_vec(we_fric_);
  r.get_vec(we_bound_);
  r.get_vec(wf_);
  r.get_vec(fdamp_);
  r.get_vec(tdamp_);
  any_local_damping_ = r.get<std::uint8_t>() != 0;
  r.get_vec(old_ids_);
  need_aux_ = r.get<std::uint8_t>() != 0;
  r.get_vec(aux_);
  r.get_vec(waux_);
  for (double* v : {&skin_, &dt_, &time_, &max_rel_overlap_, &max_disp2_}) *v = r.get<double>();
  for (bool* b : {&list_valid_, &forces_valid_, &dt_dirty_}) *b = r.get<std::uint8_t>() != 0;
  for (std::int64_t* v : {&step_, &builds_, &next_id_, &next_wall_id_}) *v = r.get<std::int64_t>();
  first_bad_ = r.get<std::uint64_t>();
  // scratch the force loop writes before it reads, sized for the list
  pf_.resize(pairs_.size());
  ptj_.resize(pairs_.size());
  const auto nt = r.get<std::uint64_t>();
  for (std::uint64_t k = 0; k < nt; ++k) {
    ClumpTemplate t;
    t.name = r.get_str();
    r.get_vec(t.spheres);
    t.props.volume = r.get<double>();
    t.props.centroid = r.get<Vec3>();
    t.props.inertia = r.get<Mat3>();
    t.props.error = r.get<double>();
    t.props.method = r.get_str();
    t.bound = r.get<double>();
    templates_.push_back(std::move(t));
  }
  const auto ncl = r.get<std::uint64_t>();
  for (std::uint64_t k = 0; k < ncl; ++k) {
    Clump c;
    c.rb = r.get<RigidBody>();
    c.tmpl = r.get<std::int32_t>();
    r.get_vec(c.slots);
    r.get_vec(c.local);
    c.id = r.get<std::int64_t>();
    c.unbalanced = r.get<Vec3>();
    clumps_.push_back(std::move(c));
  }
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
    meshes_.push_back(std::move(m));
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
    bodies_.push_back(std::move(b));
  }
  r.get_vec(cables_);
  const auto nq = r.get<std::uint64_t>();
  for (std::uint64_t k = 0; k < nq; ++k) {
    Measure q;
    q.mesh = r.get<std::int32_t>();
    q.volume = r.get<double>();
    q.step = r.get<std::int64_t>();
    q.count = r.get<std::uint64_t>();
    q.mass = r.get<double>();
    q.ball_volume = r.get<double>();
    q.seconds = r.get<double>();
    if (q.mesh < 0 || static_cast<std::size_t>(q.mesh) >= meshes_.size()) throw Error(what + ": a measure names a missing mesh");
    q.inside = std::make_shared<const InsideTest>(*meshes_[static_cast<std::size_t>(q.mesh)].mesh);
    measures_.push_back(std::move(q));
  }
  r.get_vec(mcstart_);
  r.get_vec(mcand_);
  r.get_vec(mrows_);
  r.get_vec(mesh_contacts_);
  mesh_strain_ = r.get<double>();
  cable_strain_ = r.get<double>();
  r.get_vec(bonds_);
  r.get_vec(bond_breaks_);
  next_bond_id_ = r.get<std::int64_t>();
  bond_released_ = r.get<double>();
  acc_ = r.get<Energy>();
  std::istringstream rng(r.get_str());
  rng >> rng_;
  if (r.get<std::uint64_t>() != kMagic || !r.done()) throw Error(what + ": the state does not end where it should (an incompatible checkpoint)");
}

}  // namespace scree
