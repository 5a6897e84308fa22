// Checkpoints: N + N steps equal N steps, checkpoint, restore, N steps, bit for bit, in a scene
// with every kind of state (balls, planes, a mesh body on a cable, clumps, Walton-Braun history,
// local damping, energy tracking); bad files are refused and nothing is overwritten.
#include <catch2/catch.hpp>

#include <hdf5.h>
#include <unistd.h>
#include <algorithm>
#include <cstddef>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>

#include "engine/core/error.hpp"
#include "engine/core/log.hpp"
#include "engine/generate/generate.hpp"
#include "engine/geometry/mesh.hpp"
#include "engine/io/h5file.hpp"
#include "helpers.hpp"
#include "host.hpp"

using namespace scree;
namespace fs = std::filesystem;

namespace {

fs::path temp_dir() { return test::temp_dir("ckpt"); }

std::unique_ptr<World> make_scene() {
  WorldOptions o;
  o.gravity = Vec3(0, 0, -9.81);
  o.seed = 3;
  o.energy = true;
  auto w = std::make_unique<World>(o);
  Material rock = test::make_material("rock", 2500, 1e5, 1e5, 0.5, 0.1);
  Material sand = test::make_material("sand", 2000, 1e5, 1e5, 0.4);
  const auto r = w->add_material(rock);
  const auto s = w->add_material(sand);
  ContactSpec wb;
  wb.a = s;
  wb.b = s;
  wb.model = "walton_braun";
  wb.restitution = 0.6;
  w->set_contact(wb);
  ContactSpec lin;
  lin.a = r;
  lin.b = r;
  lin.damping_normal = 0.2;
  w->set_contact(lin);
  test::add_open_box(*w, 0.2, 0.2);
  GenerateSpec g;
  g.lo = Vec3(0, 0, 0);
  g.hi = Vec3(0.2, 0.2, 0.06);
  g.rmin = 0.003;
  g.rmax = 0.004;
  g.count = 900;
  g.material = r;
  generate_balls(*w, g);
  g.lo.z() = 0.06;
  g.hi.z() = 0.1;
  g.count = 500;
  g.material = s;
  generate_balls(*w, g);
  ClumpTemplate t;
  t.name = "pair";
  t.spheres = {{{0, 0, 0, 0.005}}, {{0.006, 0, 0, 0.005}}};
  ClumpSpec cs;
  cs.tmpl = static_cast<std::int32_t>(w->add_clump_template(t));
  cs.material = r;
  for (int k = 0; k < 4; ++k) {
    cs.pos = Vec3(0.04 + 0.04 * k, 0.1, 0.12);
    cs.orientation = Quat(Eigen::AngleAxisd(0.3 * k, Vec3(0, 1, 1).normalized()));
    w->add_clump(cs);
  }
  MeshSpec ms;
  ms.mesh = std::make_shared<const TriMesh>(make_mesh(box_soup(Vec3(-0.03, -0.03, -0.01), Vec3(0.03, 0.03, 0.01))));
  ms.pos = Vec3(0.1, 0.1, 0.15);
  const std::size_t mi = w->add_mesh(ms);
  BodySpec bs;
  bs.walls = {static_cast<std::int32_t>(mi)};
  bs.density = 800;
  bs.vel = Vec3(0, 0, -1);  // thrown down onto the grains
  const std::size_t bi = w->add_body(bs);
  CableSpec c;
  c.body = static_cast<std::int32_t>(bi);
  c.hitch = Vec3(0.03, 0, 0);
  c.anchor = Vec3(1.0, 0.1, 0.0);  // below and ahead: the body falls onto the grains, then is dragged
  c.stiffness = 500;
  c.speed = 0.05;
  w->add_cable(c);
  w->add_measure(static_cast<std::int32_t>(mi));
  // a few parallel bonds in the lower layer, weak enough that some break when the body lands
  BondSpec bond;
  bond.kind = BondKind::parallel;
  bond.kn = 1e8;
  bond.ks = 1e8;
  bond.normal_strength = 3e4;
  bond.shear_strength = 3e4;
  bond.gap = 3e-3;
  std::vector<Handle> first;
  for (std::size_t i = 0; i < 200; ++i) first.push_back(w->handle_of_row(i));
  w->bond_all(bond, &first);
  return w;
}

struct Fingerprint {
  std::uint64_t hash;
  Vec3 body_pos, body_spin, clump_pos;
  Quat clump_q;
  double tension, work, strain, damping, friction, boundary;
  std::size_t mesh_contacts, bonds, breaks;
};

Fingerprint print(World& w) {
  const Energy e = w.energy();
  return {w.state_hash(),
          w.bodies()[0].rb.pos(),
          w.bodies()[0].rb.spin(),
          w.clumps()[2].rb.pos(),
          w.clumps()[2].rb.orientation(),
          w.cables()[0].tension,
          w.cables()[0].work,
          e.strain,
          e.damping,
          e.friction,
          e.boundary,
          w.mesh_contact_count(),
          w.bonds().size(),
          w.bond_breaks().size()};
}

bool same(const Fingerprint& a, const Fingerprint& b) {
  return a.hash == b.hash && a.body_pos == b.body_pos && a.body_spin == b.body_spin && a.clump_pos == b.clump_pos &&
         a.clump_q.coeffs() == b.clump_q.coeffs() && a.tension == b.tension && a.work == b.work && a.strain == b.strain && a.damping == b.damping &&
         a.friction == b.friction && a.boundary == b.boundary && a.mesh_contacts == b.mesh_contacts && a.bonds == b.bonds && a.breaks == b.breaks;
}

}  // namespace

TEST_CASE("a restored checkpoint continues bit for bit", "[io]") {
  const int n = 3000;  // past several neighbour builds, a reordering (every 16th build) and mesh contacts
  auto a = make_scene();
  for (int s = 0; s < 2 * n; ++s) a->step();
  const Fingerprint whole = print(*a);

  auto b = make_scene();
  for (int s = 0; s < n; ++s) b->step();
  const fs::path file = temp_dir() / "mid.h5";
  b->checkpoint(file.string());
  const Fingerprint at_checkpoint = print(*b);
  auto c = World::restore(file.string());
  CHECK(same(print(*c), at_checkpoint));
  std::size_t touched = 0;  // steps with ball-mesh contacts after the restore
  for (int s = 0; s < n; ++s) {
    c->step();
    touched += c->mesh_contact_count() > 0;
  }
  const Fingerprint resumed = print(*c);
  // the checkpointed run itself is not disturbed by writing the checkpoint
  for (int s = 0; s < n; ++s) b->step();
  CHECK(same(print(*b), whole));
  CHECK(c->neighbor_builds() == a->neighbor_builds());
  CHECK(c->step_count() == 2 * n);
  CHECK(c->time() == a->time());
  CHECK(touched > 100);  // the body reached the grains
  CHECK(same(resumed, whole));
  CHECK(resumed.bonds > 0);
  CHECK(c->measure(0).count == a->measure(0).count);
}

TEST_CASE("bad checkpoint files are refused and nothing is overwritten", "[io]") {
  const fs::path d = temp_dir();
  auto w = make_scene();
  const fs::path good = d / "good.h5";
  w->checkpoint(good.string());
  const auto size = fs::file_size(good);
  // missing, not HDF5, truncated, damaged
  CHECK_THROWS_WITH(World::restore((d / "none.h5").string()), Catch::Contains("none.h5") && Catch::Contains("no such file"));
  std::ofstream(d / "text.h5") << "not a checkpoint\n";
  CHECK_THROWS_WITH(World::restore((d / "text.h5").string()), Catch::Contains("not a readable HDF5 file"));
  {
    std::ifstream in(good, std::ios::binary);
    std::vector<char> bytes((std::istreambuf_iterator<char>(in)), {});
    std::ofstream out(d / "cut.h5", std::ios::binary);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size() / 2));
  }
  CHECK_THROWS_WITH(World::restore((d / "cut.h5").string()), Catch::Contains("cut.h5"));
  {
    // flip one byte in the middle of the state
    fs::copy_file(good, d / "bad.h5", fs::copy_options::overwrite_existing);
    std::fstream f(d / "bad.h5", std::ios::binary | std::ios::in | std::ios::out);
    f.seekp(static_cast<std::streamoff>(size - 4096));
    char ch = 0;
    f.read(&ch, 1);
    f.seekp(static_cast<std::streamoff>(size - 4096));
    ch = static_cast<char>(ch ^ 0x5a);
    f.write(&ch, 1);
  }
  CHECK_THROWS_WITH(World::restore((d / "bad.h5").string()), Catch::Contains("bad.h5"));
  // a checkpoint into a folder that does not exist fails and leaves no file behind
  CHECK_THROWS_WITH(w->checkpoint((d / "nope" / "x.h5").string()), Catch::Contains("cannot create"));
  CHECK(!fs::exists(d / "nope" / "x.h5.tmp"));
  // the good file is still good
  CHECK(World::restore(good.string())->balls().size() == w->balls().size());
}

TEST_CASE("a checkpoint saved from a different scene is refused, naming what differs", "[io]") {
  const io::SceneTags here{{"bed", "parabolic"}, {"inclination", "1.44"}, {"size", "small"}};
  CHECK(io::scene_differences(here, here).empty());
  const io::SceneTags other{{"bed", "rect"}, {"inclination", "1.44"}, {"seed", "9"}};
  const std::string d = io::scene_differences(other, here);
  CHECK_THAT(d, Catch::Contains("bed = rect in the file, parabolic here"));
  CHECK_THAT(d, Catch::Contains("size = (none) in the file, small here"));
  CHECK_THAT(d, Catch::Contains("seed = 9 in the file, (none) here"));
  CHECK_THAT(d, !Catch::Contains("inclination"));

  const fs::path f = temp_dir() / "scene.h5";
  auto w = make_scene();
  w->checkpoint(f.string(), other);
  CHECK(io::read_checkpoint_scene(f.string()) == other);
  CHECK_NOTHROW(World::restore(f.string(), &other));
  CHECK_NOTHROW(World::restore(f.string()));  // no expectation: any scene
  try {
    World::restore(f.string(), &here);
    FAIL("a checkpoint of another scene was accepted");
  } catch (const Error& e) {
    CHECK_THAT(e.what(), Catch::Contains("was saved from a different scene: bed = rect in the file, parabolic here"));
    CHECK_THAT(e.what(), Catch::Contains(f.string()));
  }
  CHECK_THROWS_WITH(w->checkpoint(f.string(), io::SceneTags{{"a\tb", "x"}}), Catch::Contains("may not hold tabs or line breaks"));
  CHECK(io::read_checkpoint_scene(f.string()) == other);  // the failed save left the good file
}

// ---------------------------------------------------------------- forged and foreign files

namespace {

using Bytes = std::vector<unsigned char>;

template <class T>
void put(Bytes& b, const T& v) {
  const auto* p = reinterpret_cast<const unsigned char*>(&v);
  b.insert(b.end(), p, p + sizeof(T));
}
template <class T>
void put_vec(Bytes& b, const std::vector<T>& v) {
  put<std::uint64_t>(b, v.size());
  for (const T& x : v) put(b, x);
}
template <class T>
Bytes bytes_of(const T& v) {
  Bytes b;
  put(b, v);
  return b;
}
Bytes cat(std::initializer_list<Bytes> parts) {
  Bytes b;
  for (const Bytes& p : parts) b.insert(b.end(), p.begin(), p.end());
  return b;
}

// where `pattern` lies in the state (it must occur exactly once)
std::size_t find_once(const Bytes& state, const Bytes& pattern) {
  const auto it = std::search(state.begin(), state.end(), pattern.begin(), pattern.end());
  REQUIRE(it != state.end());
  REQUIRE(std::search(it + 1, state.end(), pattern.begin(), pattern.end()) == state.end());
  return static_cast<std::size_t>(it - state.begin());
}

// a copy of the state with `value` written at `at`, saved under a checksum made as restore
// checks it (io::write_checkpoint hashes what it is given): a forgery only the range checks see
template <class T>
std::string forge(const fs::path& dir, const std::string& name, Bytes state, std::size_t at, const T& value) {
  REQUIRE(at + sizeof(T) <= state.size());
  std::memcpy(state.data() + at, &value, sizeof(T));
  const std::string path = (dir / (name + ".h5")).string();
  io::write_checkpoint(path, state, 0, 0.0);
  return path;
}

}  // namespace

TEST_CASE("a forged checkpoint (an index changed, the checksum made to match) is refused naming the field and the value", "[robustness]") {
  const fs::path d = test::temp_dir("forge");
  auto w = make_scene();
  for (int s = 0; s < 20; ++s) w->step();  // contact lists, histories and a measure to save
  const std::string good = (d / "good.h5").string();
  w->checkpoint(good);
  const Bytes state = io::read_checkpoint(good);
  const Balls& b = w->balls();
  const std::size_t n = b.size();
  auto refused = [&](const std::string& path, const std::string& text) {
    INFO(path);
    CHECK_THROWS_WITH(World::restore(path), Catch::Contains(path) && Catch::Contains(text) && Catch::Contains("the file is damaged"));
  };
  // an unforged copy through the same path restores
  CHECK(World::restore(forge(d, "same", state, 0, state[0]))->balls().size() == n);

  // a ball's material (3 materials: rigid, rock, sand)
  const std::size_t material = find_once(state,
                                         [&] {
                                           Bytes p;
                                           put_vec(p, b.material);
                                           return p;
                                         }()) +
                               8;
  refused(forge(d, "material", state, material + 4 * 5, std::int32_t{9}), "balls.material[5] = 9 is out of range: it must be from 1 to 2");
  refused(forge(d, "material_rigid", state, material + 4 * 5, std::int32_t{0}), "balls.material[5] = 0 is out of range");
  // a ball's clump (4 clumps)
  const std::size_t owner = find_once(state,
                                      [&] {
                                        Bytes p;
                                        put_vec(p, b.owner);
                                        return p;
                                      }()) +
                            8;
  refused(forge(d, "owner", state, owner + 4 * 7, std::int32_t{77}), "balls.owner[7] = 77 is out of range: it must be from -1 to 3");
  // the pair list: after the ball store (no free or pending slots, then the next id) its row
  // starts, then its partners
  // (deleted_id and deleted_step: -1 for every slot; no free or pending slots; the next id)
  const std::vector<std::int64_t> never(n, -1);
  Bytes tail;
  put_vec(tail, never);
  put_vec(tail, never);
  put<std::uint64_t>(tail, 0);
  put<std::uint64_t>(tail, 0);
  const std::size_t start = find_once(state, tail) + tail.size() + 8;
  const std::size_t other = start + 8 + 4 * (n + 1) + 8;
  refused(forge(d, "pair_other", state, other, static_cast<std::int32_t>(n + 7)), "pairs.other[0] = " + std::to_string(n + 7) + " is out of range");
  refused(forge(d, "pair_start", state, start + 8 + 4 * 3, std::int32_t{-4}), "pairs.start[3] = -4 is out of range");
  // a pair-table entry's material
  const ContactSpec& c0 = w->materials().contacts()[0];
  const std::size_t contact =
      find_once(state, cat({bytes_of(c0.a), bytes_of(c0.b), bytes_of(std::uint64_t{c0.model.size()}), Bytes(c0.model.begin(), c0.model.end())}));
  refused(forge(d, "contact", state, contact, std::int32_t{12}), "contacts[0].a = 12 is out of range: it must be from 0 to 2");
  // a plane's material
  const std::size_t planes = find_once(state,
                                       [&] {
                                         Bytes p;
                                         put_vec(p, w->planes());
                                         return p;
                                       }()) +
                             8;
  refused(forge(d, "plane", state, planes + 2 * sizeof(Plane) + offsetof(Plane, material), std::int32_t{40}),
          "planes[2].material = 40 is out of range");
  // a mesh triangle's corner
  const TriMesh& mesh = *w->meshes()[0].mesh;
  const std::size_t tris = find_once(state,
                                     [&] {
                                       Bytes p;
                                       put_vec(p, mesh.tris);
                                       return p;
                                     }()) +
                           8;
  refused(forge(d, "triangle", state, tris + 12 * 3 + 4, std::int32_t{1000}), "meshes[0].tris[3][1] = 1000 is out of range: it must be from 0 to 7");
  // a cable's body
  const std::size_t cables = find_once(state,
                                       [&] {
                                         Bytes p;
                                         put_vec(p, w->cables());
                                         return p;
                                       }()) +
                             8;
  refused(forge(d, "cable", state, cables + offsetof(Cable, body), std::int32_t{3}), "cables[0].body = 3 is out of range: it must be from 0 to 0");
  // a bond's ball, and its kind (an enum byte)
  REQUIRE(!w->bonds().empty());
  const std::size_t bonds = find_once(state,
                                      [&] {
                                        Bytes p;
                                        put_vec(p, w->bonds());
                                        return p;
                                      }()) +
                            8;
  refused(forge(d, "bond_slot", state, bonds + offsetof(Bond, slot_a), std::int32_t{99999}), "bonds[0].slot_a = 99999 is out of range");
  refused(forge(d, "bond_kind", state, bonds + offsetof(Bond, kind), std::uint8_t{7}), "bonds[0].kind = 7 is out of range: it must be from 0 to 1");
  // a clump's template and member
  const Clump& k1 = w->clumps()[1];
  const std::size_t clump = find_once(state, cat({bytes_of(k1.rb), bytes_of(k1.tmpl), [&] {
                                                    Bytes p;
                                                    put_vec(p, k1.slots);
                                                    return p;
                                                  }()}));
  refused(forge(d, "clump_template", state, clump + sizeof(RigidBody), std::int32_t{4}),
          "clumps[1].tmpl = 4 is out of range: it must be from 0 to 0");
  refused(forge(d, "clump_member", state, clump + sizeof(RigidBody) + 4 + 8, std::int32_t{-5}), "clumps[1].slots[0] = -5 is out of range");
  // a flag of the options (a bool read byte for byte) and the fixed step
  refused(forge(d, "flag", state, 8 + offsetof(WorldOptions, energy), std::uint8_t{2}), "options.energy = 2 is out of range: a flag is 0 or 1");
  // a ball's velocity
  const std::size_t vel = find_once(state,
                                    [&] {
                                      Bytes p;
                                      put_vec(p, b.vel);
                                      return p;
                                    }()) +
                          8;
  refused(forge(d, "velocity", state, vel + 24 * 4 + 8, std::numeric_limits<double>::quiet_NaN()), "balls.vel[4] = (");
  // the forged files did not disturb the good one
  CHECK(World::restore(good)->balls().size() == n);
}

TEST_CASE("random one-word edits of a checkpoint (checksum made to match) are refused or restore and run, never crash", "[robustness]") {
  const fs::path d = test::temp_dir("forge_sweep");
  // a small scene with every kind of state: the edits land everywhere in a short stream
  WorldOptions o;
  o.energy = true;
  World w(o);
  const auto rock = w.add_material(test::make_material("rock", 2500, 1e5, 1e5, 0.5, 0.1));
  ContactSpec wb;
  wb.a = wb.b = rock;
  wb.model = "walton_braun";
  wb.restitution = 0.6;
  w.set_contact(wb);
  test::add_open_box(w, 0.05, 0.05);
  for (int i = 0; i < 12; ++i) {
    BallSpec s;
    s.radius = 0.004;
    s.material = rock;
    s.pos = Vec3(0.008 + 0.0085 * (i % 4), 0.01 + 0.01 * (i / 4), 0.004);
    w.add_ball(s);
  }
  ClumpTemplate t;
  t.name = "pair";
  t.spheres = {{{0, 0, 0, 0.004}}, {{0.005, 0, 0, 0.004}}};
  ClumpSpec cs;
  cs.tmpl = static_cast<std::int32_t>(w.add_clump_template(t));
  cs.material = rock;
  cs.pos = Vec3(0.025, 0.025, 0.02);
  w.add_clump(cs);
  MeshSpec ms;
  ms.mesh = std::make_shared<const TriMesh>(make_mesh(box_soup(Vec3(-0.01, -0.01, -0.003), Vec3(0.01, 0.01, 0.003))));
  ms.pos = Vec3(0.025, 0.025, 0.03);
  BodySpec bs;
  bs.walls = {static_cast<std::int32_t>(w.add_mesh(ms))};
  bs.density = 800;
  CableSpec c;
  c.body = static_cast<std::int32_t>(w.add_body(bs));
  c.anchor = Vec3(0.2, 0.025, 0.03);
  c.stiffness = 50;
  w.add_cable(c);
  w.add_measure(0);
  BondSpec bond;
  bond.kn = bond.ks = 1e8;
  bond.normal_strength = bond.shear_strength = 1e6;
  bond.gap = 1e-3;
  w.bond_all(bond);
  for (int s = 0; s < 200; ++s) w.step();
  const std::string good = (d / "good.h5").string();
  w.checkpoint(good);
  const Bytes state = io::read_checkpoint(good);
  std::mt19937_64 rng(7);
  int refused = 0, ran = 0, stopped = 0;
  const int edits = 1000;
  for (int e = 0; e < edits; ++e) {
    const std::size_t at = std::uniform_int_distribution<std::size_t>(0, state.size() - 4)(rng);
    const std::int32_t values[] = {-1, -2, 7, 1 << 20, 0x7fffffff, static_cast<std::int32_t>(0xff800000u)};
    const std::int32_t v = values[std::uniform_int_distribution<int>(0, 5)(rng)];
    const std::string path = forge(d, "edit", state, at, v);
    std::unique_ptr<World> r;
    try {
      r = World::restore(path);
    } catch (const Error&) {
      ++refused;
      continue;
    }
    try {
      for (int s = 0; s < 5; ++s) r->step();
      ++ran;
    } catch (const Error&) {
      ++stopped;  // a restored state that the step's own checks stop, with a report
    }
  }
  INFO("refused " << refused << ", ran " << ran << ", stopped " << stopped);
  CHECK(refused + ran + stopped == edits);
  CHECK(refused > edits / 4);
}

TEST_CASE("restore refuses a file that is not a checkpoint, saying what it is", "[robustness]") {
  const fs::path d = test::temp_dir("not_ckpt");
  std::ofstream(d / "notes.txt") << "a text file\n";
  CHECK_THROWS_WITH(World::restore((d / "notes.txt").string()), Catch::Contains("notes.txt") && Catch::Contains("not a readable HDF5 file"));
  std::ofstream(d / "empty.h5").close();
  CHECK_THROWS_WITH(World::restore((d / "empty.h5").string()), Catch::Contains("empty.h5") && Catch::Contains("not a readable HDF5 file"));
  {
    io::H5Run run((d / "run.h5").string());
    run.meta_string("script", "x");
  }
  CHECK_THROWS_WITH(World::restore((d / "run.h5").string()),
                    Catch::Contains("run.h5") && Catch::Contains("a Scree run file (series and frames), not a checkpoint"));
  // an HDF5 file with nothing in it
  const std::string bare = (d / "bare.h5").string();
  H5Fclose(H5Fcreate(bare.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT));
  CHECK_THROWS_WITH(World::restore(bare), Catch::Contains("bare.h5") && Catch::Contains("an HDF5 file, but not a Scree checkpoint (no /checkpoint)"));
}

TEST_CASE("a checkpoint never overwrites a file that is not a checkpoint; a stray .tmp is cleaned or named", "[robustness]") {
  const fs::path d = test::temp_dir("ckpt_overwrite");
  auto w = make_scene();
  // a text file, a run file and a folder of that name are left alone, named
  std::ofstream(d / "notes.txt") << "keep me\n";
  CHECK_THROWS_WITH(w->checkpoint((d / "notes.txt").string()),
                    Catch::Contains("notes.txt") && Catch::Contains("exists and it is not an HDF5 file, so it is not overwritten"));
  std::ifstream in(d / "notes.txt");
  std::string line;
  std::getline(in, line);
  CHECK(line == "keep me");
  {
    io::H5Run run((d / "run.h5").string());
    run.frame_begin(0.0, 0);
    CHECK_THROWS_WITH(w->checkpoint((d / "run.h5").string()), Catch::Contains("run.h5") && Catch::Contains("not overwritten"));
  }
  CHECK_THROWS_WITH(w->checkpoint((d / "run.h5").string()), Catch::Contains("it is a Scree run file (series and frames), not a checkpoint"));
  CHECK(io::count_frames((d / "run.h5").string()) == 1);
  fs::create_directories(d / "folder");
  CHECK_THROWS_WITH(w->checkpoint((d / "folder").string()), Catch::Contains("folder") && Catch::Contains("not a file"));
  // an earlier checkpoint is replaced
  const std::string ck = (d / "ck.h5").string();
  w->checkpoint(ck);
  w->step();
  CHECK_NOTHROW(w->checkpoint(ck));
  CHECK(World::restore(ck)->step_count() == 1);
  // a .tmp a killed checkpoint left (empty, or HDF5) is removed with a warning
  std::vector<std::string> lines;
  auto old = set_log_sink([&](LogLevel, const std::string& s) { lines.push_back(s); });
  std::ofstream(ck + ".tmp").close();
  CHECK_NOTHROW(w->checkpoint(ck));
  fs::copy_file(ck, ck + ".tmp");
  CHECK_NOTHROW(w->checkpoint(ck));
  set_log_sink(old);
  CHECK(!fs::exists(ck + ".tmp"));
  CHECK(std::count_if(lines.begin(), lines.end(),
                      [](const std::string& s) { return s.find("left by a checkpoint that did not finish") != std::string::npos; }) == 2);
  // one that is someone else's file stops the checkpoint, named
  std::ofstream(ck + ".tmp") << "not ours\n";
  CHECK_THROWS_WITH(w->checkpoint(ck), Catch::Contains("ck.h5.tmp' is in the way"));
  CHECK(fs::exists(ck + ".tmp"));
  CHECK(World::restore(ck)->step_count() == 1);
}

TEST_CASE("a restored world's callbacks, registered again, continue on their saved schedules", "[io]") {
  // a step-count and a simulated-time schedule, whose due times the checkpoint must carry: the
  // time one is registered off the step grid, so restarting it at the restore would shift it
  struct Log {
    std::vector<std::int64_t> steps;
    std::vector<double> times;
  };
  auto watch = [](World& w, Log& log, double interval) {
    w.every(Schedule{7, 0}, [&w, &log] { log.steps.push_back(w.step_count()); });
    w.every(Schedule{0, interval}, [&w, &log] { log.times.push_back(w.time()); });
  };
  auto run = [](World& w, std::int64_t steps) { w.run_steps(steps); };
  const std::int64_t n = 705;  // the restore off both schedules' grids
  auto a = make_scene();
  run(*a, 13);  // the callbacks start between steps 13 and 14 of the run
  Log whole;
  watch(*a, whole, 3.7 * a->dt());
  run(*a, 2 * n);
  const Fingerprint end = print(*a);

  auto b = make_scene();
  run(*b, 13);
  Log first;
  watch(*b, first, 3.7 * b->dt());
  run(*b, n);
  const fs::path file = temp_dir() / "schedules.h5";
  b->checkpoint(file.string());
  auto c = World::restore(file.string());
  Log second = first;
  watch(*c, second, 3.7 * c->dt());
  run(*c, n);
  CHECK(same(print(*c), end));
  CHECK(second.steps == whole.steps);
  CHECK(second.times == whole.times);  // bit for bit
  CHECK(whole.times.size() > 300);

  // registered with another interval, the first callback and those after it start afresh
  auto d = World::restore(file.string());
  Log fresh;
  d->every(Schedule{5, 0}, [&] { fresh.steps.push_back(d->step_count()); });
  d->every(Schedule{0, 3.7 * d->dt()}, [&] { fresh.times.push_back(d->time()); });
  run(*d, 20);
  CHECK(fresh.steps == std::vector<std::int64_t>{13 + n + 5, 13 + n + 10, 13 + n + 15, 13 + n + 20});
  REQUIRE_FALSE(fresh.times.empty());
  CHECK(fresh.times.front() >= d->time() - 20 * d->dt() + 3.7 * d->dt() - 1e-12);  // due 3.7 steps after the restore, not on the old grid
}
