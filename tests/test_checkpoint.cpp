// Checkpoints: N + N steps equal N steps, checkpoint, restore, N steps, bit for bit, in a scene
// with every kind of state (balls, planes, a mesh body on a cable, clumps, Walton-Braun history,
// local damping, energy tracking); bad files are refused and nothing is overwritten.
#include <catch2/catch.hpp>

#include <unistd.h>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "engine/core/error.hpp"
#include "engine/generate/generate.hpp"
#include "engine/geometry/mesh.hpp"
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
