// Clumps: the mass properties of a union of spheres (VALIDATION §7), principal axes, a clump
// falling at g, coming to rest on a plane, bad templates, and the thesis's rock shapes.
#include <Eigen/Eigenvalues>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <memory>

#include "checks.hpp"
#include "engine/core/error.hpp"
#include "engine/generate/rock_shapes.hpp"
#include "engine/geometry/mesh.hpp"
#include "helpers.hpp"

using namespace scree;
using scree::test::check_rel;
using scree::test::make_material;
using scree::test::make_world;

TEST_CASE("two overlapping spheres: the union's exact mass and inertia", "[bodies]") {
  // R = 0.01 m, d = 0.01 m, rho = 2500: V = 2 (4/3) pi R^3 - pi (4R + d)(2R - d)^2 / 12
  const double R = 0.01, d = 0.01, rho = 2500;
  const UnionProperties u = union_properties({{{-d / 2, 0, 0, R}}, {{d / 2, 0, 0, R}}});
  const double v_exact = 2 * 4.0 / 3.0 * kPi * R * R * R - kPi * (4 * R + d) * (2 * R - d) * (2 * R - d) / 12;
  const std::string c = "clump §7 two spheres";
  check_rel(c, "volume, m^3 (closed form)", u.volume, v_exact, 1e-3);
  check_rel(c, "volume, m^3 (closed form: 7.068583e-6)", u.volume, 7.068583e-6, 1e-3);
  check_rel(c, "mass, kg", rho * u.volume, 1.767146e-2, 1e-3);
  check_rel(c, "I_xx (axis), kg m^2", rho * u.inertia(0, 0), 7.510370e-7, 1e-3);
  check_rel(c, "I_yy, kg m^2", rho * u.inertia(1, 1), 1.303270e-6, 1e-3);
  check_rel(c, "I_zz, kg m^2", rho * u.inertia(2, 2), 1.303270e-6, 1e-3);
  CHECK(u.centroid.norm() < 1e-12);
  CHECK(std::abs(u.inertia(0, 1)) + std::abs(u.inertia(0, 2)) + std::abs(u.inertia(1, 2)) < 1e-6 * u.inertia(0, 0));
  CHECK(u.error < 1e-3);
  // the naive sum double-counts the lens: 1.1852 x the mass
  CHECK(2 * 4.0 / 3.0 * kPi * R * R * R / u.volume == Approx(1.1852).epsilon(1e-3));
  // an offset pair: the centroid is the midpoint
  const UnionProperties off = union_properties({{{1.0, 2.0, 3.0, R}}, {{1.0 + d, 2.0, 3.0, R}}});
  CHECK((off.centroid - Vec3(1.0 + d / 2, 2.0, 3.0)).norm() < 1e-9);
  CHECK(off.volume == Approx(u.volume).epsilon(1e-6));
}

TEST_CASE("an asymmetric three-sphere clump: principal axes of the exact tensor", "[bodies]") {
  // disjoint spheres: the union is the sum, exact by the parallel-axis theorem
  const std::vector<std::array<double, 4>> sp = {{{0, 0, 0, 0.01}}, {{0.03, 0.005, 0, 0.008}}, {{0.004, 0.025, 0.012, 0.006}}};
  const UnionProperties u = union_properties(sp);
  CHECK(u.method == "disjoint");
  double v = 0;
  Vec3 c = Vec3::Zero();
  for (const auto& s : sp) {
    const double vi = 4.0 / 3.0 * kPi * s[3] * s[3] * s[3];
    v += vi;
    c += vi * Vec3(s[0], s[1], s[2]);
  }
  c /= v;
  Mat3 exact = Mat3::Zero();
  for (const auto& s : sp) {
    const double vi = 4.0 / 3.0 * kPi * s[3] * s[3] * s[3];
    const Vec3 r = Vec3(s[0], s[1], s[2]) - c;
    exact += vi * (0.4 * s[3] * s[3] * Mat3::Identity() + r.squaredNorm() * Mat3::Identity() - r * r.transpose());
  }
  CHECK((u.inertia - exact).norm() < 1e-12 * exact.norm());
  // a clump of it: its principal axes are the eigenvectors of the exact tensor
  World w = make_world(1e-5);
  w.add_material(make_material("rock", 2000, 1e6, 1e6, 0.5));
  ClumpTemplate t;
  t.name = "three";
  t.spheres = sp;
  ClumpSpec cs;
  cs.tmpl = static_cast<std::int32_t>(w.add_clump_template(t));
  cs.material = 1;
  const std::size_t k = w.add_clump(cs);
  const RigidBody& rb = w.clumps()[k].rb;
  Eigen::SelfAdjointEigenSolver<Mat3> es(2000 * exact);
  for (int a = 0; a < 3; ++a) {
    CHECK(rb.moments()[a] == Approx(es.eigenvalues()[a]).epsilon(1e-10));
    const Vec3 axis = rb.principal_orientation() * Vec3::Unit(a);
    CHECK(std::abs(axis.dot(es.eigenvectors().col(a))) == Approx(1).epsilon(1e-9));
  }
  CHECK(rb.mass() == Approx(2000 * v).epsilon(1e-12));
}

TEST_CASE("a clump of overlapping spheres falls at g and tumbles freely", "[bodies]") {
  const double g = 9.81;
  World w = make_world(1e-4, Vec3(0, 0, -g));
  w.add_material(make_material("rock", 2500, 1e6, 1e6, 0.5));
  ClumpTemplate t;
  t.name = "rod";
  t.spheres = {{{0, 0, 0, 0.01}}, {{0.012, 0, 0, 0.01}}, {{0.024, 0, 0, 0.01}}};
  ClumpSpec cs;
  cs.tmpl = static_cast<std::int32_t>(w.add_clump_template(t));
  cs.material = 1;
  cs.pos = Vec3(0, 0, 1);
  cs.spin = Vec3(0, 3, 0);
  const std::size_t k = w.add_clump(cs);
  for (int s = 0; s < 2000; ++s) w.step();
  const Clump& c = w.clumps()[k];
  // no double-counted weight: the centroid falls exactly as a point (velocity Verlet is exact)
  CHECK(c.rb.pos().z() == Approx(1 - 0.5 * g * 0.04).epsilon(1e-12));
  CHECK(c.rb.vel().z() == Approx(-g * 0.2).epsilon(1e-12));
  CHECK(c.rb.spin().y() == Approx(3).epsilon(1e-12));
  // members sit at their template places, turned with the clump
  const Mat3 r = c.rb.orientation().toRotationMatrix();
  for (std::size_t m = 0; m < c.slots.size(); ++m) {
    const Handle h{c.slots[m], 0};
    const std::size_t i = w.row(h);
    CHECK((w.balls().pos[i] - (c.rb.pos() + r * c.local[m])).norm() < 1e-12);
    CHECK((w.balls().vel[i] - (c.rb.vel() + c.rb.spin().cross(r * c.local[m]))).norm() < 1e-12);
  }
  CHECK(std::abs(r(2, 0)) > 0.5);  // it turned 0.6 rad about y
}

TEST_CASE("a clump comes to rest on a plane and its weight is carried", "[bodies]") {
  const double g = 9.81;
  World w = make_world(2e-5, Vec3(0, 0, -g));
  w.add_material(make_material("rock", 2500, 1e6, 1e6, 0.5, 0.3));
  const std::size_t floor = w.add_plane(Vec3::Zero(), Vec3::UnitZ(), 0);
  ClumpTemplate t;
  t.name = "tri";
  t.spheres = {{{0, 0, 0, 0.01}}, {{0.015, 0, 0, 0.01}}, {{0.007, 0.013, 0.004, 0.008}}};
  ClumpSpec cs;
  cs.tmpl = static_cast<std::int32_t>(w.add_clump_template(t));
  cs.material = 1;
  cs.pos = Vec3(0, 0, 0.03);
  cs.orientation = Quat(Eigen::AngleAxisd(0.4, Vec3(1, 1, 0).normalized()));
  const std::size_t k = w.add_clump(cs);
  for (int s = 0; s < 40000; ++s) w.step();
  const Clump& c = w.clumps()[k];
  CHECK(c.rb.vel().norm() < 1e-4);
  CHECK(c.rb.spin().norm() < 1e-2);
  CHECK(-w.planes()[floor].force.z() == Approx(c.rb.mass() * g).epsilon(1e-3));  // the wall feels the weight of the union
  CHECK(w.unbalanced_ratio() < 1e-3);
  const Energy e = w.energy();
  CHECK(e.kinetic < 1e-9);
}

TEST_CASE("shear springs carry over neighbour rebuilds and renumbering: clumps held by friction on a slope do not creep", "[bodies]") {
  // Gravity 15 degrees off the normal (tan 15 = 0.27 < mu = 0.5): one tripod on a plane, one on a
  // bed of fixed balls. A ball flying past with a small skin forces a rebuild every few steps,
  // and with more than 1000 balls every 16th build renumbers the rows. A spring lost at a
  // rebuild lets its clump slip F / ks (~1e-7 m) before it holds again: ~1e-4 m over the run.
  const double g = 9.81, tilt = 15.0 * kPi / 180.0;
  WorldOptions o;
  o.gravity = g * Vec3(std::sin(tilt), 0, -std::cos(tilt));
  o.dt_auto = false;
  o.dt = 2e-5;
  o.skin = 1e-4;
  World w(o);
  const std::int32_t rock = w.add_material(make_material("rock", 2500, 1e6, 1e5, 0.5, 0.3));
  w.add_plane(Vec3::Zero(), Vec3::UnitZ(), 0);
  // the bed: 34 x 34 fixed balls of 5 mm, not touching each other
  const double rb = 0.005, pitch = 0.0101;
  for (int a = 0; a < 34; ++a)
    for (int b = 0; b < 34; ++b) {
      BallSpec s;
      s.pos = Vec3(a * pitch, b * pitch, rb);
      s.radius = rb;
      s.material = rock;
      const std::size_t r = w.row(w.add_ball(s));
      w.balls().inv_mass[r] = 0;
      w.balls().inv_inertia[r] = 0;
    }
  ClumpTemplate t;
  t.name = "tripod";
  t.spheres = {{{0, 0, 0, 0.01}}, {{0.02, 0, 0, 0.01}}, {{0.01, 0.017, 0, 0.01}}};
  ClumpSpec cs;
  cs.tmpl = static_cast<std::int32_t>(w.add_clump_template(t));
  cs.material = rock;
  cs.pos = Vec3(0.6, 0.1, 0.0101);  // on the plane, away from the bed
  const std::size_t on_plane = w.add_clump(cs);
  cs.pos = Vec3(0.15, 0.15, 0.03);  // dropped onto the bed
  const std::size_t on_bed = w.add_clump(cs);
  for (int s = 0; s < 10000; ++s) w.step();  // settle (0.2 s)
  const Vec3 p0 = w.clumps()[on_plane].rb.pos(), q0 = w.clumps()[on_bed].rb.pos();
  INFO("settled at " << p0.transpose() << " and " << q0.transpose() << ", " << w.ball_contact_count() << " ball contacts");
  REQUIRE(w.ball_contact_count() >= 3);  // the bed tripod rests on balls
  BallSpec fly;
  fly.pos = Vec3(2.0, 0.1, 0.5);
  fly.radius = 0.004;
  fly.material = rock;
  fly.vel = Vec3(0, 2, 0);
  w.add_ball(fly);
  const std::int64_t builds0 = w.neighbor_builds();
  for (int s = 0; s < 10000; ++s) w.step();  // 0.2 s
  const std::int64_t builds = w.neighbor_builds() - builds0;
  INFO("rebuilds " << builds);
  REQUIRE(builds > 1000);
  const double dp = (w.clumps()[on_plane].rb.pos() - p0).norm(), dq = (w.clumps()[on_bed].rb.pos() - q0).norm();
  INFO("creep on the plane " << dp << " m, on the bed " << dq << " m");
  CHECK(dp < 1e-6);
  CHECK(dq < 1e-6);
}

TEST_CASE("bad clump templates are named", "[bodies]") {
  CHECK_THROWS_WITH(union_properties({}), Catch::Contains("no spheres"));
  CHECK_THROWS_WITH(union_properties({{{0, 0, 0, 0.01}}, {{0.01, 0, 0, -0.002}}}), Catch::Contains("sphere 2 has radius -0.002"));
  World w = make_world(1e-5);
  w.add_material(make_material("rock", 2500, 1e6, 1e6, 0.5));
  ClumpTemplate t;
  t.name = "a";
  t.spheres = {{{0, 0, 0, 0.01}}};
  w.add_clump_template(t);
  CHECK_THROWS_WITH(w.add_clump_template(t), Catch::Contains("exists already"));
  ClumpSpec cs;
  cs.tmpl = 0;
  cs.material = 1;
  w.add_clump(cs);
  // a member cannot be deleted on its own
  CHECK_THROWS_WITH(w.delete_ball(w.handle_of_row(0)), Catch::Contains("member of clump 1"));
}

TEST_CASE("a clump template fills a closed shape with spheres inside it", "[bodies]") {
  // a 1 x 1 x 3 box: the first sphere is the inscribed one (r = 0.5), every sphere lies inside,
  // and more spheres cover more of the volume
  const TriMesh box = make_mesh(box_soup(Vec3(0, 0, 0), Vec3(1, 1, 3)));
  const auto few = fill_mesh(box, 3, 1.0);
  const auto many = fill_mesh(box, 30, 1.0);
  REQUIRE(few.size() == 3);
  CHECK(few[0][3] == Approx(0.5).margin(1.5 / 24));  // a grid point within half a cell of the axis
  for (const auto& s : many) {
    const Vec3 c(s[0], s[1], s[2]);
    const double lo = std::min({c.x(), c.y(), c.z(), 1 - c.x(), 1 - c.y(), 3 - c.z()});
    CHECK(s[3] <= lo + 1e-12);  // inside the box
  }
  const double v3 = union_properties(few).volume, v30 = union_properties(many).volume;
  CHECK(v30 > v3);
  CHECK(v30 < 3.0);
  CHECK(v30 > 0.6 * 3.0);
  // the union's centroid sits on the box's axis of symmetry (to the grid's resolution)
  const UnionProperties u = union_properties(many);
  CHECK(std::abs(u.centroid.x() - 0.5) < 0.05);
  CHECK(std::abs(u.centroid.y() - 0.5) < 0.05);
  CHECK_THROWS_WITH(fill_mesh(box, 0, 0.9), Catch::Contains("spheres must be >= 1"));
  TriangleSoup open = box_soup(Vec3::Zero(), Vec3::Ones());
  open.pop_back();
  CHECK_THROWS_WITH(fill_mesh(make_mesh(open), 5, 0.9), Catch::Contains("open"));
}

TEST_CASE("the four rock shapes of thesis §5.1 are templates of bounding diameter 1", "[bodies]") {
  const std::vector<ClumpTemplate> shapes = rock_shapes();
  REQUIRE(shapes.size() == 4);
  const char* names[4] = {"elongated", "pyramid", "flat", "round"};
  World w = make_world(1e-4);
  for (std::size_t k = 0; k < 4; ++k) {
    CAPTURE(names[k]);
    REQUIRE(shapes[k].name == names[k]);
    const ClumpTemplate& t = w.clump_templates()[w.add_clump_template(shapes[k])];
    CHECK(t.bound == Approx(0.5).epsilon(1e-3));  // normalised with a coarser quadrature of the centroid
    // extents along x, y, z of the union
    Vec3 lo = Vec3::Constant(kInf), hi = Vec3::Constant(-kInf);
    for (const auto& s : t.spheres) {
      lo = lo.cwiseMin(Vec3(s[0], s[1], s[2]) - Vec3::Constant(s[3]));
      hi = hi.cwiseMax(Vec3(s[0], s[1], s[2]) + Vec3::Constant(s[3]));
    }
    const Vec3 ext = hi - lo;
    if (k == 0) CHECK(ext.x() > 2 * ext.y());                               // elongated: sides above 2:1
    if (k == 2) CHECK((ext.x() < 2 * ext.y() && ext.z() < 0.5 * ext.x()));  // flat
    if (k == 3) CHECK(ext.maxCoeff() < 1.2 * ext.minCoeff());               // round, nearly
  }
}

TEST_CASE("the PFC3D 3.0 mass convention: two overlapping spheres summed against the lens formula", "[bodies]") {
  // two equal spheres R a distance d apart: the union is 2 V1 less the lens pi (4R + d)(2R - d)^2 / 12;
  // the sum (PFC3D 3.0's clump) is 2 V1, the lens counted twice
  const double R = 0.01, rho = 1523;
  const double v1 = 4.0 / 3.0 * kPi * R * R * R;
  const std::string c = "clump mass convention";
  for (const double d : {0.25 * R, 0.5 * R, R, 1.5 * R}) {
    CAPTURE(d / R);
    const std::vector<std::array<double, 4>> sp = {{{-d / 2, 0, 0, R}}, {{d / 2, 0, 0, R}}};
    const double lens = kPi * (4 * R + d) * (2 * R - d) * (2 * R - d) / 12;
    const UnionProperties u = template_properties(sp, MassConvention::exact_union);
    const UnionProperties s = template_properties(sp, MassConvention::sum);
    check_rel(c, "union volume, m^3 (2 V1 - lens)", u.volume, 2 * v1 - lens, 1e-3);
    check_rel(c, "sum volume, m^3 (2 V1)", s.volume, 2 * v1, 1e-12);
    CHECK(s.method == "sum");
    CHECK(s.error == 0);
    CHECK(s.centroid.norm() < 1e-15);
    // each sphere whole about the midpoint: I_xx = 2 (2/5) V1 R^2, I_yy = I_zz = 2 V1 (2/5 R^2 + d^2/4)
    check_rel(c, "sum I_xx per unit density", s.inertia(0, 0), 2 * v1 * 0.4 * R * R, 1e-12);
    check_rel(c, "sum I_yy per unit density", s.inertia(1, 1), 2 * v1 * (0.4 * R * R + 0.25 * d * d), 1e-12);
    check_rel(c, "sum I_zz per unit density", s.inertia(2, 2), 2 * v1 * (0.4 * R * R + 0.25 * d * d), 1e-12);
    // clumps of either template: the mass ratio is the lens counted twice over once
    World w = make_world(1e-5);
    w.add_material(make_material("rock", rho, 1e6, 1e6, 0.5));
    ClumpTemplate tu, ts;
    tu.name = "union";
    ts.name = "sum";
    tu.spheres = ts.spheres = sp;
    ts.mass = MassConvention::sum;
    ClumpSpec cu, cs;
    cu.tmpl = static_cast<std::int32_t>(w.add_clump_template(tu));
    cs.tmpl = static_cast<std::int32_t>(w.add_clump_template(ts));
    cu.material = cs.material = 1;
    cs.pos = Vec3(0.1, 0, 0);
    cu.scale = cs.scale = 2;  // lengths doubled: masses 8 times
    const double mu = w.clumps()[w.add_clump(cu)].rb.mass(), ms = w.clumps()[w.add_clump(cs)].rb.mass();
    check_rel(c, "union clump mass, kg", mu, 8 * rho * (2 * v1 - lens), 1e-3);
    check_rel(c, "sum clump mass, kg", ms, 8 * rho * 2 * v1, 1e-12);
    // either way the solid the spheres fill is the union
    CHECK(w.clump_templates()[1].union_volume == Approx(u.volume).epsilon(1e-12));
    CHECK(w.clump_templates()[0].union_volume == Approx(u.volume).epsilon(1e-12));
    if (d == R) CHECK(ms / mu == Approx(1.1852).epsilon(1e-3));  // 18.5 % heavier at d = R
  }
  // unequal spheres: the sum's centroid is the volume-weighted mean of the centres
  const UnionProperties s = sum_properties({{{0, 0, 0, 0.02}}, {{0.01, 0, 0, 0.01}}});
  CHECK(s.centroid.x() == Approx(0.01 * 1.0 / 9.0).epsilon(1e-12));
}

TEST_CASE("a clump template's mass convention survives a checkpoint", "[bodies]") {
  World w = make_world(1e-5);
  w.add_material(make_material("rock", 2000, 1e6, 1e6, 0.5));
  ClumpTemplate t;
  t.name = "pair";
  t.spheres = {{{-0.004, 0, 0, 0.005}}, {{0.004, 0, 0, 0.004}}};
  t.mass = MassConvention::sum;
  ClumpSpec cs;
  cs.tmpl = static_cast<std::int32_t>(w.add_clump_template(t));
  cs.material = 1;
  w.add_clump(cs);
  const std::string path = "clump_mass_convention.h5";
  w.checkpoint(path);
  const std::unique_ptr<World> r = World::restore(path);
  const ClumpTemplate& back = r->clump_templates()[0];
  CHECK(back.mass == MassConvention::sum);
  CHECK(back.union_volume == Approx(w.clump_templates()[0].union_volume).epsilon(1e-15));
  CHECK(back.union_volume < back.props.volume);
  CHECK(r->clumps()[0].rb.mass() == w.clumps()[0].rb.mass());
  std::remove(path.c_str());
}
