// Checkpoints: the World's complete state as a byte stream (engine/io/checkpoint.hpp holds the
// file container). Everything a step reads is saved — including the neighbour list, its split
// and the contact histories — so that a restored world continues bit for bit; scratch buffers
// that a step rewrites before reading are not.
#include <algorithm>
#include <cmath>
#include <sstream>
#include <tuple>

#include "engine/contact/registry.hpp"
#include "engine/core/error.hpp"
#include "engine/core/log.hpp"
#include "engine/io/checkpoint.hpp"
#include "engine/world.hpp"

namespace scree {

namespace {

static_assert(io::kBlittable<WorldOptions>);

constexpr std::uint64_t kMagic = 0x5343524545434b31ull;  // "SCREECK1"
// an optional section after the step's own state (a file without it is read as having none):
// the body-wall contacts, written only when some are declared, so older files still load
constexpr std::uint64_t kBodyWallsMagic = 0x5343524545425731ull;  // "SCREEBW1"
// another: when each w:every callback is next due (the callbacks themselves are Lua functions),
// written only when some are registered
constexpr std::uint64_t kScheduleMagic = 0x5343524545534331ull;  // "SCREESC1"
static_assert(io::kBlittable<Scheduler::Due>);

// the options the World's constructor and every step read, before either reads them
void check_options(const io::LoadCheck& check, const WorldOptions& o) {
  check.flag("options.dt_auto", &o.dt_auto);
  check.flag("options.energy", &o.energy);
  if (!o.gravity.allFinite()) check.not_finite("options.gravity", o.gravity.x(), o.gravity.y(), o.gravity.z());
  if (!(o.safety > 0 && o.safety <= 2)) check.fail("options.safety", strf("%g", o.safety), "it must be > 0 and <= 2");
  check.finite("options.dt", o.dt, 0);
  if (!o.dt_auto && !(o.dt > 0)) check.fail("options.dt", strf("%g", o.dt), "a fixed step is > 0");
  check.finite("options.skin", o.skin);
  if (!(o.max_overlap > 0) || !std::isfinite(o.max_overlap))
    check.fail("options.max_overlap", strf("%g", o.max_overlap), "it must be finite and > 0");
  check.finite("options.max_move", static_cast<double>(o.max_move), 0);
}

// a file written before max_move existed holds 0 in its place (padding): the default
WorldOptions with_defaults(WorldOptions o) {
  if (o.max_move == 0) o.max_move = kDefaultMaxMove;
  return o;
}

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
  const std::string what = "checkpoint '" + path + "'";
  try {
    io::ByteReader r(state, what);
    if (r.get<std::uint64_t>() != kMagic) throw Error(what + ": the state does not start like a Scree world");
    const auto opt = r.get<WorldOptions>();
    check_options(io::LoadCheck(what), opt);
    auto w = std::make_unique<World>(with_defaults(opt));
    w->load_state(state, what);
    return w;
  } catch (const Error& e) {
    // a check deeper down (a duplicate material name, an unknown contact model) names no file
    if (std::string(e.what()).rfind(what, 0) == 0) throw;
    throw Error(what + ": " + e.what() + " (the file is damaged or was not written by Scree)");
  }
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
  // the systems, each its own save
  balls_.save(w);
  pc_.save(w);
  pw_.save(w);
  w.put_vec(fdamp_);
  w.put_vec(tdamp_);
  w.put<std::uint8_t>(any_local_damping_);
  cl_.save(w);
  bo_.save(w);
  mc_.save(w);
  bd_.save(w);
  ledger_.save(w);
  // the step's own state
  w.put<std::uint8_t>(need_aux_);
  for (double v : {skin_, dt_, time_, max_rel_overlap_, max_disp2_}) w.put(v);
  for (bool b : {list_valid_, forces_valid_, dt_dirty_}) w.put<std::uint8_t>(b);
  for (std::int64_t v : {step_, builds_, next_wall_id_}) w.put(v);
  w.put<std::uint64_t>(first_bad_);
  std::ostringstream rng;
  rng << rng_;
  w.put_str(rng.str());
  if (!bw_.empty()) {
    w.put(kBodyWallsMagic);
    bw_.save(w);
  }
  const std::vector<Scheduler::Due> due = sched_.due();
  if (!due.empty()) {
    w.put(kScheduleMagic);
    w.put_vec(due);
  }
  w.put(kMagic);
  out = w.bytes();
}

void World::load_state(const std::vector<unsigned char>& in, const std::string& what) {
  io::ByteReader r(in, what);
  r.get<std::uint64_t>();
  opt_ = with_defaults(r.get<WorldOptions>());
  const auto nm = r.get<std::int32_t>();
  for (std::int32_t i = 1; i < nm; ++i) {
    Material m;
    m.name = r.get_str();
    for (double* v : {&m.density, &m.kn, &m.ks, &m.friction, &m.local_damping, &m.young, &m.poisson}) *v = r.get<double>();
    m.rigid = r.get<std::uint8_t>() != 0;
    mats_.add(m);
  }
  const io::LoadCheck check(what);
  if (nm < 1) check.fail("materials", std::to_string(nm), "there is at least the built-in rigid one");
  const auto nc = r.get<std::uint64_t>();
  for (std::uint64_t k = 0; k < nc; ++k) {
    const ContactSpec c = load_contact_spec(r);
    const std::string at = strf("contacts[%llu]", static_cast<unsigned long long>(k));
    check.index(at + ".a", c.a, 0, nm);
    check.index(at + ".b", c.b, 0, nm);
    contact_model_index(c.model);  // a model that exists (throws naming the registered ones)
    mats_.set_contact(c);
  }
  mats_.resolve();
  balls_.load(r);
  pc_.load(r);
  pw_.load(r);
  r.get_vec(fdamp_);
  r.get_vec(tdamp_);
  any_local_damping_ = r.get<std::uint8_t>() != 0;
  cl_.load(r);
  bo_.load(r, what);
  mc_.load(r);
  bd_.load_state(r);
  ledger_.load(r);
  need_aux_ = r.get<std::uint8_t>() != 0;
  for (double* v : {&skin_, &dt_, &time_, &max_rel_overlap_, &max_disp2_}) *v = r.get<double>();
  for (bool* b : {&list_valid_, &forces_valid_, &dt_dirty_}) *b = r.get<std::uint8_t>() != 0;
  for (std::int64_t* v : {&step_, &builds_, &next_wall_id_}) *v = r.get<std::int64_t>();
  first_bad_ = r.get<std::uint64_t>();
  const std::string rng_text = r.get_str();
  std::istringstream rng(rng_text);
  rng >> rng_;
  if (rng.fail()) check.fail("rng", "'" + rng_text.substr(0, 40) + (rng_text.size() > 40 ? "...'" : "'"), "the state of a 64-bit Mersenne twister");
  auto tag = r.get<std::uint64_t>();
  if (tag == kBodyWallsMagic) {
    bw_.load(r);
    tag = r.get<std::uint64_t>();
  }
  if (tag == kScheduleMagic) {
    std::vector<Scheduler::Due> due;
    r.get_vec(due);
    for (std::size_t k = 0; k < due.size(); ++k) {
      const Scheduler::Due& d = due[k];
      const std::string at = strf("schedules[%zu]", k);
      if (!(d.when.steps >= 0) || !(d.when.time >= 0) || !std::isfinite(d.when.time) || !(d.when.steps > 0 || d.when.time > 0))
        check.fail(at + ".interval", strf("%lld steps, %g s", static_cast<long long>(d.when.steps), d.when.time),
                   "a positive step count or a positive finite time");
      check.finite(at + ".next_time", d.next_time);
    }
    sched_.expect(std::move(due));
    tag = r.get<std::uint64_t>();
  }
  if (tag != kMagic || !r.done()) throw Error(what + ": the state does not end where it should (an incompatible checkpoint)");
  check_loaded(check);
}

// What the systems' own loads cannot know: indices from one system into another (materials,
// ball rows and slots, clumps, meshes, bodies), the lengths that follow the ball count, and the
// step's own numbers. Each is checked before the first step reads it.
void World::check_loaded(const io::LoadCheck& check) const {
  const std::size_t n = balls_.size(), slots = balls_.slot_count();
  const auto nm = static_cast<long long>(mats_.size());
  const auto nmesh = static_cast<long long>(bo_.meshes.size()), nbody = static_cast<long long>(bo_.bodies.size());
  // balls: a material of their own (not the rigid one), a clump that exists, a place in the world
  check.indices("balls.material", balls_.material, 1, nm);
  check.indices("balls.owner", balls_.owner, -1, static_cast<long long>(cl_.clumps.size()));
  for (std::size_t i = 0; i < n; ++i) {
    for (const auto& [name, p] : {std::pair{"balls.pos", &balls_.pos[i]}, {"balls.pos0", &balls_.pos0[i]}})
      if (!(p->cwiseAbs().maxCoeff() <= kMaxCoordinate))
        check.fail(strf("%s[%zu]", name, i), strf("(%g, %g, %g)", p->x(), p->y(), p->z()),
                   strf("each coordinate within %g m of the origin", kMaxCoordinate));
  }
  // contact lists: a valid list is over the current rows; the per-contact arrays the step writes
  const std::size_t pair_rows = pc_.list.start.empty() ? 0 : pc_.list.start.size() - 1;
  const std::size_t plane_rows = pw_.start.empty() ? 0 : pw_.start.size() - 1;
  if (list_valid_) {
    check.count("pairs.start rows", pair_rows, n);
    check.count("plane_contacts.start rows", plane_rows, n);
  }
  if (need_aux_) {
    check.size("pairs.aux", pc_.aux, pc_.size());
    check.size("plane_contacts.aux", pw_.aux, pw_.size());
  }
  check.flag("energy.tracking", &ledger_.acc.tracking);
  if (ledger_.acc.tracking) {
    for (const auto& [name, v] : {std::pair{"pairs.e_strain", &pc_.e_strain}, {"pairs.e_damp", &pc_.e_damp}, {"pairs.e_fric", &pc_.e_fric}})
      check.size(name, *v, pc_.size());
    for (const auto& [name, v] : {std::pair{"plane_contacts.e_strain", &pw_.e_strain},
                                  {"plane_contacts.e_damp", &pw_.e_damp},
                                  {"plane_contacts.e_fric", &pw_.e_fric},
                                  {"plane_contacts.e_bound", &pw_.e_bound}})
      check.size(name, *v, pw_.size());
  }
  for (std::size_t w = 0; w < pw_.planes.size(); ++w) check.index(strf("planes[%zu].material", w), pw_.planes[w].material, 0, nm);
  check.finite_all("local_damping.force", fdamp_);
  check.finite_all("local_damping.torque", tdamp_);
  // meshes, bodies, cables: each names what exists, and a body's meshes name it back
  for (std::size_t k = 0; k < bo_.meshes.size(); ++k) {
    const MeshWall& m = bo_.meshes[k];
    check.index(strf("meshes[%zu].material", k), m.material, 0, nm);
    check.index(strf("meshes[%zu].body", k), m.body, -1, nbody);
  }
  for (std::size_t b = 0; b < bo_.bodies.size(); ++b) {
    const Body& body = bo_.bodies[b];
    check.indices(strf("bodies[%zu].walls", b), body.walls, 0, nmesh);
    for (std::size_t k = 0; k < body.walls.size(); ++k)
      if (bo_.meshes[static_cast<std::size_t>(body.walls[k])].body != static_cast<std::int32_t>(b))
        check.fail(strf("bodies[%zu].walls[%zu]", b, k), std::to_string(body.walls[k]), "that mesh belongs to another body");
  }
  for (std::size_t k = 0; k < bo_.cables.size(); ++k) check.index(strf("cables[%zu].body", k), bo_.cables[k].body, 0, nbody);
  // body-wall contacts: a body, exactly one wall that exists (a mesh no body carries), a vertex of one of the body's meshes
  for (std::size_t k = 0; k < bw_.walls.size(); ++k) {
    const BodyWall& w = bw_.walls[k];
    check.index(strf("body_walls[%zu].body", k), w.body, 0, nbody);
    check.index(strf("body_walls[%zu].plane", k), w.plane, -1, static_cast<long long>(pw_.planes.size()));
    check.index(strf("body_walls[%zu].mesh", k), w.mesh, -1, nmesh);
    if ((w.plane >= 0) == (w.mesh >= 0)) check.fail(strf("body_walls[%zu].mesh", k), std::to_string(w.mesh), "one wall, a plane or a mesh");
    if (w.mesh >= 0 && bo_.meshes[static_cast<std::size_t>(w.mesh)].body >= 0)
      check.fail(strf("body_walls[%zu].mesh", k), std::to_string(w.mesh), "a mesh that no body carries");
    if (w.warned != 0 && w.warned != 1) check.fail(strf("body_walls[%zu].warned", k), std::to_string(w.warned), "a flag, 0 or 1");
    for (double v : {w.kn, w.ks, w.friction, w.zeta, w.c, w.c_shear}) check.finite(strf("body_walls[%zu] parameters", k), v, 0);
    if (!(w.reach > 0) || !std::isfinite(w.reach)) check.fail(strf("body_walls[%zu].reach", k), strf("%g", w.reach), "a reach is finite and > 0");
  }
  for (std::size_t k = 0; k < bw_.contacts.size(); ++k) {
    const BodyWallContact& c = bw_.contacts[k];
    const BodyWall& w = bw_.walls[static_cast<std::size_t>(c.wall)];
    const Body& body = bo_.bodies[static_cast<std::size_t>(w.body)];
    if (std::find(body.walls.begin(), body.walls.end(), c.mesh) == body.walls.end())
      check.fail(strf("body_walls.contacts[%zu].mesh", k), std::to_string(c.mesh), "a mesh of the contact's body");
    check.index(strf("body_walls.contacts[%zu].vertex", k), c.vertex, 0,
                static_cast<long long>(bo_.meshes[static_cast<std::size_t>(c.mesh)].mesh->verts.size()));
    if (k > 0 && !(std::tie(bw_.contacts[k - 1].wall, bw_.contacts[k - 1].mesh, bw_.contacts[k - 1].vertex) < std::tie(c.wall, c.mesh, c.vertex)))
      check.fail(strf("body_walls.contacts[%zu]", k), std::to_string(c.vertex), "contacts in ascending (wall, mesh, vertex) order");
  }
  // mesh contacts: candidates on triangles that exist, contacts of live balls on meshes that exist
  for (std::size_t k = 0; k < mc_.cand.size(); ++k) {
    const MeshCandidate& c = mc_.cand[k];
    check.index(strf("mesh_contacts.cand[%zu].mesh", k), c.mesh, 0, nmesh);
    check.index(strf("mesh_contacts.cand[%zu].tri", k), c.tri, 0,
                static_cast<long long>(bo_.meshes[static_cast<std::size_t>(c.mesh)].mesh->tris.size()));
  }
  for (std::size_t k = 0; k < mc_.contacts.size(); ++k) {
    const MeshContact& c = mc_.contacts[k];
    check.index(strf("mesh_contacts.contacts[%zu].row", k), c.row, 0, static_cast<long long>(n));
    check.index(strf("mesh_contacts.contacts[%zu].slot", k), c.slot, 0, static_cast<long long>(slots));
    check.index(strf("mesh_contacts.contacts[%zu].mesh", k), c.mesh, 0, nmesh);
  }
  // clumps: live members that name their clump; every ball that names a clump is one of them
  std::size_t members = 0;
  for (std::size_t k = 0; k < cl_.clumps.size(); ++k) {
    const Clump& c = cl_.clumps[k];
    check.indices(strf("clumps[%zu].slots", k), c.slots, 0, static_cast<long long>(slots));
    for (std::size_t q = 0; q < c.slots.size(); ++q) {
      const std::int32_t row = balls_.row_of_slot(c.slots[q]);
      if (row < 0 || balls_.owner[static_cast<std::size_t>(row)] != static_cast<std::int32_t>(k))
        check.fail(strf("clumps[%zu].slots[%zu]", k, q), std::to_string(c.slots[q]), "a member is a ball of this clump");
    }
    members += c.slots.size();
  }
  const auto owned = static_cast<std::size_t>(std::count_if(balls_.owner.begin(), balls_.owner.end(), [](std::int32_t o) { return o >= 0; }));
  check.count("clump members", members, owned);
  // bonds: between two live balls (a bond of a deleted ball goes with it)
  for (std::size_t k = 0; k < bd_.bonds.size(); ++k) {
    const Bond& b = bd_.bonds[k];
    for (const auto& [end, slot, gen] : {std::tuple{"slot_a", b.slot_a, b.gen_a}, {"slot_b", b.slot_b, b.gen_b}}) {
      check.index(strf("bonds[%zu].%s", k, end), slot, 0, static_cast<long long>(slots));
      if (balls_.row_of_slot(slot) < 0 || balls_.gen_of_slot(slot) != gen)
        check.fail(strf("bonds[%zu].%s", k, end), std::to_string(slot), "a bond joins two live balls");
    }
    if (b.slot_a == b.slot_b) check.fail(strf("bonds[%zu].slot_b", k), std::to_string(b.slot_b), "a bond joins two different balls");
  }
  // the step's own numbers
  if (!dt_dirty_ && !(dt_ > 0 && std::isfinite(dt_))) check.fail("dt", strf("%g", dt_), "a time step is finite and > 0");
  check.finite("time", time_);
  check.finite("skin", skin_);
  check.finite("max_overlap", max_rel_overlap_);
  check.finite("max_displacement", max_disp2_, 0);
  if (step_ < 0) check.fail("step", std::to_string(step_), "a step count is >= 0");
  if (builds_ < 0) check.fail("builds", std::to_string(builds_), "a count is >= 0");
  if (first_bad_ > n) check.fail("first_bad", std::to_string(first_bad_), strf("a row from 0 to %zu", n));
  std::int64_t max_wall = 0;
  for (const Plane& p : pw_.planes) max_wall = std::max(max_wall, p.id);
  for (const MeshWall& m : bo_.meshes) max_wall = std::max(max_wall, m.id);
  if (next_wall_id_ <= max_wall)
    check.fail("next_wall_id", std::to_string(next_wall_id_), strf("it must be above the largest wall id %lld", static_cast<long long>(max_wall)));
}

std::uint64_t World::state_hash() const {
  // FNV-1a over the checkpoint's bytes: the hash covers exactly what a checkpoint saves
  std::vector<unsigned char> bytes;
  save_state(bytes);
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

}  // namespace scree
