// Forces are gathered per ball in a fixed order, so any thread count gives the same bits; so do
// the clump passes and the ball-mesh contacts (found in parallel, reduced in row order).
#include <omp.h>
#include <catch2/catch.hpp>

#include "engine/generate/generate.hpp"
#include "engine/geometry/mesh.hpp"
#include "helpers.hpp"

using namespace scree;

namespace {
std::uint64_t run_bed(int threads) {
  omp_set_num_threads(threads);
  WorldOptions o;
  o.gravity = Vec3(0, 0, -9.81);
  o.safety = 0.5;
  o.seed = 11;
  World w(o);
  const auto m = w.add_material(test::make_material("rock", 2650, 1e5, 5e4, 0.5, 0.05));
  ContactSpec cs;
  cs.a = cs.b = m;
  cs.damping_normal = 0.2;
  cs.damping_shear = 0.1;
  w.set_contact(cs);
  test::add_open_box(w, 0.25, 0.25);
  GenerateSpec g;
  g.lo = Vec3(0, 0, 0);
  g.hi = Vec3(0.25, 0.25, 0.1);
  g.material = m;
  g.rmin = 0.003;
  g.rmax = 0.005;
  g.count = 5000;  // above the size where loops go parallel
  g.vel = Vec3(0, 0, -2.0);
  const auto balls = generate_balls(w, g).balls;
  for (int i = 0; i < 1000; ++i) {
    w.step();
    if (i == 150)  // deletions reorder rows mid-run
      for (std::size_t k = 0; k < balls.size(); k += 7) w.delete_ball(balls[k]);
  }
  REQUIRE(w.contact_count() > 1000);
  REQUIRE(w.neighbor_builds() > 2);
  return w.state_hash();
}

// Clumps poured onto a mesh floor with a mesh body dropped on them, local damping and energy
// tracking: every clump pass and the mesh contacts of many rows (several blocks) run in parallel
struct ClumpPrint {
  std::uint64_t hash;
  Vec3 body_pos, body_force, clump_pos, floor_force;
  Quat clump_q;
  double damping, friction, strain;
  std::size_t mesh_contacts;
  bool operator==(const ClumpPrint& o) const {
    return hash == o.hash && body_pos == o.body_pos && body_force == o.body_force && clump_pos == o.clump_pos && floor_force == o.floor_force &&
           clump_q.coeffs() == o.clump_q.coeffs() && damping == o.damping && friction == o.friction && strain == o.strain &&
           mesh_contacts == o.mesh_contacts;
  }
};

ClumpPrint run_clumps(int threads) {
  omp_set_num_threads(threads);
  WorldOptions o;
  o.gravity = Vec3(0, 0, -9.81);
  o.seed = 5;
  o.energy = true;
  World w(o);
  const auto rock = w.add_material(test::make_material("rock", 2500, 2e4, 2e4, 0.5, 0.2));
  ContactSpec cs;
  cs.a = cs.b = rock;
  cs.damping_normal = 0.3;
  w.set_contact(cs);
  // the floor: a mesh of 2 x 16 x 16 triangles, every bottom grain touches it
  TriangleSoup floor;
  const int nf = 16;
  const double span = 0.3;
  for (int a = 0; a < nf; ++a)
    for (int b = 0; b < nf; ++b) {
      const double x0 = span * a / nf, x1 = span * (a + 1) / nf, y0 = span * b / nf, y1 = span * (b + 1) / nf;
      floor.push_back({{Vec3(x0, y0, 0), Vec3(x1, y0, 0), Vec3(x1, y1, 0)}});
      floor.push_back({{Vec3(x0, y0, 0), Vec3(x1, y1, 0), Vec3(x0, y1, 0)}});
    }
  MeshSpec fs;
  fs.mesh = std::make_shared<const TriMesh>(make_mesh(floor));
  fs.material = rock;
  const std::size_t floor_mesh = w.add_mesh(fs);
  ClumpTemplate t;
  t.name = "pair";
  t.spheres = {{{0, 0, 0, 0.004}}, {{0.005, 0, 0, 0.0035}}};
  ClumpSpec c;
  c.tmpl = static_cast<std::int32_t>(w.add_clump_template(t));
  c.material = rock;
  const int side = 24, layers = 2;  // 1152 clumps, 2304 balls: above the ball loops' threshold too
  for (int l = 0; l < layers; ++l)
    for (int a = 0; a < side; ++a)
      for (int b = 0; b < side; ++b) {
        c.pos = Vec3(0.01 + 0.0115 * a, 0.01 + 0.0115 * b, 0.006 + 0.011 * l);
        c.orientation = Quat(Eigen::AngleAxisd(0.7 * (a + 3 * b + 5 * l), Vec3(1, 2, 3).normalized()));
        w.add_clump(c);
      }
  MeshSpec ms;
  ms.mesh = std::make_shared<const TriMesh>(make_mesh(box_soup(Vec3(-0.04, -0.04, -0.01), Vec3(0.04, 0.04, 0.01))));
  ms.pos = Vec3(0.15, 0.15, 0.05);
  ms.material = rock;
  BodySpec bs;
  bs.walls = {static_cast<std::int32_t>(w.add_mesh(ms))};
  bs.density = 500;
  bs.vel = Vec3(0.2, 0, -0.5);
  w.add_body(bs);
  for (int i = 0; i < 1500; ++i) w.step();
  REQUIRE(w.mesh_contact_count() > 400);  // more than six blocks of rows
  const Energy e = w.energy();
  return {w.state_hash(),
          w.bodies()[0].rb.pos(),
          w.bodies()[0].contact_force,
          w.clumps()[100].rb.pos(),
          w.meshes()[floor_mesh].force,
          w.clumps()[100].rb.orientation(),
          e.damping,
          e.friction,
          e.strain,
          w.mesh_contact_count()};
}
}  // namespace

TEST_CASE("1, 2 and 3 threads give bit-identical clumps on meshes", "[determinism]") {
  const int saved = omp_get_max_threads();
  const ClumpPrint a = run_clumps(1);
  const ClumpPrint b = run_clumps(2);
  const ClumpPrint c = run_clumps(3);
  omp_set_num_threads(saved);
  REQUIRE(a.damping > 0);
  REQUIRE(a == b);
  REQUIRE(a == c);
}

TEST_CASE("1, 2, 3, 4 and 8 threads give bit-identical states", "[determinism]") {
  const int saved = omp_get_max_threads();
  const std::uint64_t h1 = run_bed(1);
  const std::uint64_t h1b = run_bed(1);
  REQUIRE(h1 == h1b);
  for (int t : {2, 3, 4, 8}) {
    INFO("threads " << t);
    const std::uint64_t h = run_bed(t);
    CHECK(h == h1);
  }
  omp_set_num_threads(saved);
}
