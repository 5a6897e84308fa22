// Triangle meshes: STL import (ASCII and binary, bad files), welding and topology, closest
// features, the proximity grid against brute force, point-in-mesh against analytic shapes
// (rays through edges and vertices included), and mass properties against hand formulae.
#include <catch2/catch.hpp>

#include <unistd.h>
#include "host.hpp"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "engine/core/error.hpp"
#include "engine/geometry/mesh.hpp"

using namespace scree;
using Catch::Matchers::Contains;
using Catch::Matchers::StartsWith;

namespace {

namespace fs = std::filesystem;

// A fresh directory per test, removed afterwards.
struct TempDir : scree::test::TempDir {
  explicit TempDir(const std::string& tag) : scree::test::TempDir("mesh_" + tag) {}
};

void write_text(const std::string& path, const std::string& text) { std::ofstream(path, std::ios::binary) << text; }

/// ASCII STL with deliberately wrong normals (the reader must ignore them).
std::string ascii_stl(const TriangleSoup& soup) {
  std::string s = "solid test\n";
  char buf[200];
  for (const auto& t : soup) {
    s += "  facet normal 0 0 -1\n    outer loop\n";
    for (const Vec3& p : t) {
      std::snprintf(buf, sizeof buf, "      vertex %.17g %.17g %.17g\n", p.x(), p.y(), p.z());
      s += buf;
    }
    s += "    endloop\n  endfacet\n";
  }
  return s + "endsolid test\n";
}

/// Binary STL whose 80-byte header starts with "solid", as some exporters write it.
std::string binary_stl(const TriangleSoup& soup) {
  std::string s(80, ' ');
  std::memcpy(s.data(), "solid exported as binary", 24);
  const auto n = static_cast<std::uint32_t>(soup.size());
  s.append(reinterpret_cast<const char*>(&n), 4);
  for (const auto& t : soup) {
    float f[12] = {0, 0, 1};
    for (int k = 0; k < 3; ++k)
      for (int a = 0; a < 3; ++a) f[3 + 3 * k + a] = static_cast<float>(t[static_cast<std::size_t>(k)][a]);
    s.append(reinterpret_cast<const char*>(f), sizeof f);
    s.append(2, '\0');
  }
  return s;
}

std::string error_of(const std::function<void()>& fn) {
  try {
    fn();
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

/// The mesh's triangles as sets of corner positions, to compare meshes regardless of numbering.
std::multiset<std::vector<double>> tri_set(const TriMesh& m) {
  std::multiset<std::vector<double>> s;
  for (const auto& t : m.tris) {
    // rotate so the smallest corner comes first: keeps the orientation, drops the start
    std::array<Vec3, 3> c;
    for (std::size_t k = 0; k < 3; ++k) c[k] = m.verts[static_cast<std::size_t>(t[k])];
    std::size_t first = 0;
    for (std::size_t k = 1; k < 3; ++k)
      if (std::lexicographical_compare(c[k].data(), c[k].data() + 3, c[first].data(), c[first].data() + 3)) first = k;
    std::vector<double> key;
    for (std::size_t k = 0; k < 3; ++k)
      for (int a = 0; a < 3; ++a) key.push_back(c[(first + k) % 3][a]);
    s.insert(key);
  }
  return s;
}

/// A prism of height h over a 2-D triangulation (CCW triangles), closed, facing outwards.
TriangleSoup prism_soup(const std::vector<Eigen::Vector2d>& pts, const std::vector<std::array<int, 3>>& tris, double h) {
  TriangleSoup soup;
  auto at = [&](int i, double z) { return Vec3(pts[static_cast<std::size_t>(i)].x(), pts[static_cast<std::size_t>(i)].y(), z); };
  std::map<std::pair<int, int>, int> uses;
  for (const auto& t : tris) {
    soup.push_back({at(t[0], h), at(t[1], h), at(t[2], h)});  // top, seen from +z
    soup.push_back({at(t[0], 0), at(t[2], 0), at(t[1], 0)});  // bottom, reversed
    for (int k = 0; k < 3; ++k) ++uses[{t[static_cast<std::size_t>(k)], t[static_cast<std::size_t>((k + 1) % 3)]}];
  }
  // a rim edge is walked by one triangle only, interior on its left: the wall faces right
  for (const auto& [e, n] : uses) {
    if (uses.count({e.second, e.first})) continue;
    const auto [a, b] = e;
    soup.push_back({at(a, 0), at(b, 0), at(b, h)});
    soup.push_back({at(a, 0), at(b, h), at(a, h)});
  }
  return soup;
}

/// L-shaped prism: [0,2]x[0,1] plus [0,1]x[1,2], z in [0,1], triangulated without T-junctions.
TriangleSoup l_prism() {
  const std::vector<Eigen::Vector2d> p = {{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}};
  return prism_soup(p, {{0, 1, 2}, {0, 2, 3}, {0, 3, 4}, {0, 4, 5}}, 1);
}
bool in_l(const Vec3& p) {
  const bool xy = (p.x() > 0 && p.x() < 2 && p.y() > 0 && p.y() < 1) || (p.x() > 0 && p.x() < 1 && p.y() > 0 && p.y() < 2);
  return xy && p.z() > 0 && p.z() < 1;
}

/// A square ring (torus-like, genus 1): [0,3]^2 minus [1,2]^2, z in [0,1].
TriangleSoup ring_prism() {
  const std::vector<Eigen::Vector2d> p = {{0, 0}, {3, 0}, {3, 3}, {0, 3}, {1, 1}, {2, 1}, {2, 2}, {1, 2}};
  return prism_soup(p, {{0, 1, 5}, {0, 5, 4}, {1, 2, 6}, {1, 6, 5}, {2, 3, 7}, {2, 7, 6}, {3, 0, 4}, {3, 4, 7}}, 1);
}
bool in_ring(const Vec3& p) {
  const bool outer = p.x() > 0 && p.x() < 3 && p.y() > 0 && p.y() < 3 && p.z() > 0 && p.z() < 1;
  const bool hole = p.x() >= 1 && p.x() <= 2 && p.y() >= 1 && p.y() <= 2;
  return outer && !hole;
}

/// Inside a convex mesh: behind every face plane. -1 for points within `margin` of a plane.
int in_convex(const TriMesh& m, const Vec3& p, double margin) {
  double worst = -kInf;
  for (std::size_t t = 0; t < m.tris.size(); ++t) worst = std::max(worst, m.normals[t].dot(p - m.verts[static_cast<std::size_t>(m.tris[t][0])]));
  if (std::abs(worst) < margin) return -1;
  return worst < 0 ? 1 : 0;
}

/// An analytic inside function made safe near the surface: -1 unless all 27 probes around p
/// (offsets of `margin`) agree.
int settled(const std::function<bool(const Vec3&)>& in, const Vec3& p, double margin) {
  const bool c = in(p);
  for (int i = -1; i <= 1; ++i)
    for (int j = -1; j <= 1; ++j)
      for (int k = -1; k <= 1; ++k)
        if (in(p + margin * Vec3(i, j, k)) != c) return -1;
  return c ? 1 : 0;
}

/// The box's inertia about its own centre, for unit density.
Mat3 box_inertia(const Vec3& size) {
  const double m = size.prod();
  const Vec3 s2 = size.cwiseProduct(size);
  return (m / 12 * Vec3(s2.y() + s2.z(), s2.x() + s2.z(), s2.x() + s2.y())).asDiagonal();
}

/// Parallel-axis shift of an inertia tensor by d for mass m.
Mat3 shifted(const Mat3& i, double m, const Vec3& d) { return i + m * (d.squaredNorm() * Mat3::Identity() - d * d.transpose()); }

TriMesh unit_cube() { return make_mesh(box_soup(Vec3::Zero(), Vec3::Ones())); }

}  // namespace

// ---------------------------------------------------------------------------------------------
// STL and topology

TEST_CASE("ASCII and binary STL of a cube give the same welded mesh", "[geometry]") {
  TempDir tmp("cube");
  const TriangleSoup cube = box_soup(Vec3::Zero(), Vec3::Ones());
  write_text(tmp.file("a.stl"), ascii_stl(cube));
  write_text(tmp.file("b.stl"), binary_stl(cube));
  const TriMesh a = make_mesh(read_stl(tmp.file("a.stl")));
  const TriMesh b = make_mesh(read_stl(tmp.file("b.stl")));
  for (const TriMesh* m : {&a, &b}) {
    REQUIRE(m->verts.size() == 8);
    REQUIRE(m->tris.size() == 12);
    REQUIRE(m->edges.size() == 18);
    REQUIRE(m->closed());
    REQUIRE(m->inconsistent_edges == 0);
    REQUIRE(m->dropped_degenerate == 0);
    REQUIRE(m->lo.isApprox(Vec3::Zero()));
    REQUIRE(m->hi.isApprox(Vec3::Ones()));
    // every edge has two triangles; tri_edges name the right vertex pairs
    for (std::int32_t n : m->edge_tris) REQUIRE(n == 2);
    for (std::size_t t = 0; t < m->tris.size(); ++t)
      for (std::size_t k = 0; k < 3; ++k) {
        const auto e = m->edges[static_cast<std::size_t>(m->tri_edges[t][k])];
        const std::int32_t u = m->tris[t][k], w = m->tris[t][(k + 1) % 3];
        REQUIRE(e[0] == std::min(u, w));
        REQUIRE(e[1] == std::max(u, w));
      }
    // normals come from the winding (the file's normals say -z for all): outward
    for (std::size_t t = 0; t < m->tris.size(); ++t) {
      Vec3 c = Vec3::Zero();
      for (auto v : m->tris[t]) c += m->verts[static_cast<std::size_t>(v)] / 3;
      REQUIRE(m->normals[t].dot(c - Vec3::Constant(0.5)) > 0.49);
      REQUIRE(m->normals[t].norm() == Approx(1));
    }
    REQUIRE(mass_properties(*m).volume == Approx(1).epsilon(1e-12));
  }
  REQUIRE(tri_set(a) == tri_set(b));
  const TriMesh mm = make_mesh(read_stl(tmp.file("b.stl"), 1e-3));
  REQUIRE(mm.verts.size() == 8);
  REQUIRE(mass_properties(mm).volume == Approx(1e-9).epsilon(1e-6));
  REQUIRE(mm.hi.isApprox(Vec3::Constant(1e-3)));
}

TEST_CASE("ASCII STL tolerates CRLF, blank lines, several solids and exponents", "[geometry]") {
  TempDir tmp("tolerant");
  const std::string one =
      "solid a\r\nfacet normal 0 0 1\r\nouter loop\r\nvertex 0 0 0\r\nvertex 1E0 0 0\r\n"
      "vertex 0 +1.0 0\r\nendloop\r\nendfacet\r\nendsolid a\r\n\r\n";
  write_text(tmp.file("t.stl"), one + one);
  const TriangleSoup s = read_stl(tmp.file("t.stl"), 2);
  REQUIRE(s.size() == 2);
  REQUIRE(s[0][1] == Vec3(2, 0, 0));
  REQUIRE(s[1][2] == Vec3(0, 2, 0));
}

TEST_CASE("bad STL files name the file and what is wrong", "[geometry]") {
  TempDir tmp("bad");
  const TriangleSoup cube = box_soup(Vec3::Zero(), Vec3::Ones());

  const std::string missing = tmp.file("missing.stl");
  std::string e = error_of([&] { read_stl(missing); });
  REQUIRE_THAT(e, StartsWith(missing) && Contains("cannot open") && Contains("No such file or directory"));

  write_text(tmp.file("empty.stl"), "");
  REQUIRE_THAT(error_of([&] { read_stl(tmp.file("empty.stl")); }), StartsWith(tmp.file("empty.stl")) && Contains("empty"));

  std::string bin = binary_stl(cube);
  bin.resize(bin.size() - 30);  // 11.4 records left
  write_text(tmp.file("trunc.stl"), bin);
  REQUIRE_THAT(error_of([&] { read_stl(tmp.file("trunc.stl")); }),
               StartsWith(tmp.file("trunc.stl")) && Contains("truncated: header says 12 triangles, file holds 11"));

  std::string text = ascii_stl(cube);
  const std::size_t at = text.find("vertex", text.find("vertex", text.find("vertex") + 1) + 1);  // third vertex line
  text.replace(at, text.find('\n', at) - at, "vertex 1 2");
  write_text(tmp.file("malformed.stl"), text);
  e = error_of([&] { read_stl(tmp.file("malformed.stl")); });
  REQUIRE_THAT(e, StartsWith(tmp.file("malformed.stl") + ":6:") && Contains("'vertex 1 2'"));

  write_text(tmp.file("nan.stl"),
             "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex nan 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid\n");
  REQUIRE_THAT(error_of([&] { read_stl(tmp.file("nan.stl")); }), StartsWith(tmp.file("nan.stl") + ":5:") && Contains("non-finite"));

  write_text(tmp.file("short.stl"), "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nendloop\nendfacet\nendsolid\n");
  REQUIRE_THAT(error_of([&] { read_stl(tmp.file("short.stl")); }), StartsWith(tmp.file("short.stl") + ":7:") && Contains("2 vertices"));

  write_text(tmp.file("none.stl"), "solid nothing\nendsolid nothing\n");
  REQUIRE_THAT(error_of([&] { read_stl(tmp.file("none.stl")); }), StartsWith(tmp.file("none.stl")) && Contains("no triangles"));
  write_text(tmp.file("none_bin.stl"), binary_stl({}));
  REQUIRE_THAT(error_of([&] { read_stl(tmp.file("none_bin.stl")); }), Contains("no triangles"));

  write_text(tmp.file("junk.stl"), "hello");
  REQUIRE_THAT(error_of([&] { read_stl(tmp.file("junk.stl")); }), StartsWith(tmp.file("junk.stl")) && Contains("not an STL"));

  write_text(tmp.file("ok.stl"), binary_stl(cube));
  REQUIRE_THAT(error_of([&] { read_stl(tmp.file("ok.stl"), 0); }), Contains("scale must be a positive"));
  REQUIRE_THAT(error_of([&] { read_stl(tmp.file("ok.stl"), -1); }), Contains("scale must be a positive"));

  // a file of degenerate triangles reads, but leaves no mesh
  TriangleSoup flat = {{Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(2, 0, 0)}, {Vec3(0, 0, 0), Vec3(0, 0, 0), Vec3(0, 1, 0)}};
  write_text(tmp.file("degenerate.stl"), ascii_stl(flat));
  const TriangleSoup s = read_stl(tmp.file("degenerate.stl"));
  REQUIRE(s.size() == 2);
  REQUIRE_THAT(error_of([&] { make_mesh(s); }), Contains("mesh has no triangles (2 degenerate ones dropped)"));
}

TEST_CASE("welding joins corners within the tolerance, across cell boundaries", "[geometry]") {
  // every corner copy jittered independently by up to 4e-7 per axis; the weld tolerance is
  // 1e-6 x the diagonal (~3.4), so copies of one vertex stay within 0.4 tol of each other but
  // often land in different hash cells
  TriangleSoup sphere = icosphere_soup(1, 3);
  const TriMesh exact = make_mesh(sphere);
  REQUIRE(exact.verts.size() == 642);  // 10 x 4^3 + 2
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-4e-7, 4e-7);
  for (auto& t : sphere)
    for (Vec3& p : t) p += Vec3(u(rng), u(rng), u(rng));
  const TriMesh m = make_mesh(sphere, 1e-6);
  REQUIRE(m.verts.size() == 642);
  REQUIRE(m.tris.size() == 1280);
  REQUIRE(m.closed());
  REQUIRE(m.inconsistent_edges == 0);
  // too small a tolerance keeps the copies apart
  const TriMesh loose = make_mesh(sphere, 1e-12);
  REQUIRE(loose.verts.size() > 3000);
  REQUIRE(loose.open_edges > 0);
}

TEST_CASE("degenerate triangles are dropped and counted", "[geometry]") {
  TriangleSoup s = box_soup(Vec3::Zero(), Vec3::Ones());
  s.push_back({Vec3(0, 0, 0), Vec3(0.5, 0, 0), Vec3(1, 0, 0)});      // collinear, new middle vertex
  s.push_back({Vec3(1, 1, 1), Vec3(1, 1, 1), Vec3(0, 1, 1)});        // repeated corner
  s.push_back({Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0.5, 0, 1e-12)});  // area 5e-13 < 1e-12 x diag^2
  const TriMesh m = make_mesh(s);
  REQUIRE(m.dropped_degenerate == 3);
  REQUIRE(m.tris.size() == 12);
  REQUIRE(m.verts.size() == 8);  // the unused midpoint is gone
  REQUIRE(m.closed());
}

TEST_CASE("topology flags open, non-manifold and inconsistently oriented meshes", "[geometry]") {
  const TriangleSoup cube = box_soup(Vec3::Zero(), Vec3::Ones());
  SECTION("cube minus one face: four open edges") {
    TriangleSoup s;
    for (const auto& t : cube)
      if (!(t[0].z() == 1 && t[1].z() == 1 && t[2].z() == 1)) s.push_back(t);
    REQUIRE(s.size() == 10);
    const TriMesh m = make_mesh(s);
    REQUIRE(m.open_edges == 4);
    REQUIRE(m.nonmanifold_edges == 0);
    REQUIRE(!m.closed());
    REQUIRE_THAT(error_of([&] { InsideTest t(m); }), Contains("open mesh: 4 open edges ("));
    // the open edges are named: the rim of the missing top face, corners at z = 1
    const std::string rim = open_edge_list(m, 4);
    for (const char* e : {"(0, 0, 1)", "(1, 0, 1)", "(0, 1, 1)", "(1, 1, 1)"}) CHECK_THAT(rim, Contains(e));
    CHECK_THAT(rim, !Contains(", 0)"));
    CHECK_THAT(open_edge_list(m, 1), Contains("and 3 more"));
    REQUIRE_THAT(error_of([&] { mass_properties(m); }), Contains("4 open edges"));
  }
  SECTION("a fin on a cube edge: three triangles on one edge") {
    TriangleSoup s = cube;
    s.push_back({Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0.5, -1, -1)});
    const TriMesh m = make_mesh(s);
    REQUIRE(m.nonmanifold_edges >= 1);
    REQUIRE(m.open_edges == 2);
    REQUIRE(!m.closed());
    REQUIRE_THAT(error_of([&] { InsideTest t(m); }),
                 Contains("open mesh: 2 open edges ((1, 0, 0)-(0.5, -1, -1), (0, 0, 0)-(0.5, -1, -1)), 1 non-manifold"));
  }
  SECTION("one flipped triangle: its three edges are inconsistent") {
    TriangleSoup s = cube;
    std::swap(s[5][1], s[5][2]);
    const TriMesh m = make_mesh(s);
    REQUIRE(m.closed());
    REQUIRE(m.inconsistent_edges == 3);
    REQUIRE_THAT(error_of([&] { mass_properties(m); }), Contains("3 edges join triangles of opposite orientation"));
    // still closed, so the parity count classifies points correctly
    InsideTest in(m);
    REQUIRE(in.inside(Vec3(0.5, 0.5, 0.5)));
    REQUIRE(in.inside(Vec3(0.1, 0.8, 0.3)));
    REQUIRE(!in.inside(Vec3(-0.5, 0.5, 0.5)));
    REQUIRE(!in.inside(Vec3(1.5, 0.2, 0.7)));
  }
}

// ---------------------------------------------------------------------------------------------
// Closest features

TEST_CASE("closest point on a triangle: face, each edge, each vertex", "[geometry]") {
  const TriMesh m = make_mesh({{Vec3(0, 0, 0), Vec3(2, 0, 0), Vec3(0, 2, 0)}});
  auto vert = [&](const Vec3& p) {
    for (std::size_t i = 0; i < m.verts.size(); ++i)
      if (m.verts[i] == p) return static_cast<std::int32_t>(i);
    return -1;
  };
  auto edge = [&](const Vec3& p, const Vec3& q) {
    const std::int32_t a = std::min(vert(p), vert(q)), b = std::max(vert(p), vert(q));
    for (std::size_t e = 0; e < m.edges.size(); ++e)
      if (m.edges[e][0] == a && m.edges[e][1] == b) return static_cast<std::int32_t>(e);
    return -1;
  };
  struct Case {
    Vec3 p, point;
    Feature f;
    std::int32_t index;
  };
  const Vec3 a(0, 0, 0), b(2, 0, 0), c(0, 2, 0);
  const std::vector<Case> cases = {
      {Vec3(0.5, 0.25, 0.75), Vec3(0.5, 0.25, 0), Feature::Face, 0},
      {Vec3(0.5, 0.25, -0.75), Vec3(0.5, 0.25, 0), Feature::Face, 0},
      {Vec3(0.5, -1, 1), Vec3(0.5, 0, 0), Feature::Edge, edge(a, b)},
      {Vec3(1.5, 1.5, 0.5), Vec3(1, 1, 0), Feature::Edge, edge(b, c)},
      {Vec3(-0.5, 1.25, -0.25), Vec3(0, 1.25, 0), Feature::Edge, edge(c, a)},
      {Vec3(-1, -0.5, 0.5), a, Feature::Vertex, vert(a)},
      {Vec3(3, -0.5, 0), b, Feature::Vertex, vert(b)},
      {Vec3(3, 0.5, 0), b, Feature::Vertex, vert(b)},  // beyond edge bc only, past its end
      {Vec3(-0.1, 3, 1), c, Feature::Vertex, vert(c)},
  };
  for (const Case& k : cases) {
    INFO("p = " << k.p.transpose());
    const ClosestPoint r = closest_on_triangle(m, 0, k.p);
    REQUIRE(r.feature == k.f);
    REQUIRE(r.index == k.index);
    REQUIRE(r.index >= 0);
    REQUIRE((r.point - k.point).norm() < 1e-14);
    REQUIRE(r.dist2 == Approx((k.p - k.point).squaredNorm()));
  }
}

TEST_CASE("closest point is no farther than any point of the triangle", "[geometry]") {
  // a scalene, tilted triangle; compare with a dense barycentric sampling
  const TriMesh m = make_mesh({{Vec3(0.1, -0.3, 0.2), Vec3(1.7, 0.4, -0.5), Vec3(-0.4, 1.1, 0.9)}});
  const Vec3 a = m.verts[0], b = m.verts[1], c = m.verts[2];
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-2, 3);
  for (int i = 0; i < 300; ++i) {
    const Vec3 p(u(rng), u(rng), u(rng));
    const ClosestPoint r = closest_on_triangle(m, 0, p);
    double best = kInf;
    const int n = 60;
    for (int x = 0; x <= n; ++x)
      for (int y = 0; x + y <= n; ++y) {
        const Vec3 s = a + (b - a) * x / n + (c - a) * y / n;
        best = std::min(best, (p - s).squaredNorm());
      }
    REQUIRE(best >= r.dist2 - 1e-12);
    // and the sampling gets close to it (grid spacing ~0.03)
    REQUIRE(std::sqrt(best) - std::sqrt(r.dist2) < 0.05);
    // the point lies on the feature it names
    const Vec3 n3 = (b - a).cross(c - a).normalized();
    REQUIRE(std::abs(n3.dot(r.point - a)) < 1e-12);
    if (r.feature == Feature::Vertex) REQUIRE(r.point == m.verts[static_cast<std::size_t>(r.index)]);
    if (r.feature == Feature::Edge) {
      const auto e = m.edges[static_cast<std::size_t>(r.index)];
      const Vec3 e0 = m.verts[static_cast<std::size_t>(e[0])], e1 = m.verts[static_cast<std::size_t>(e[1])];
      REQUIRE((r.point - e0).cross(e1 - e0).norm() < 1e-12);
    }
    if (r.feature == Feature::Face) REQUIRE((p - r.point).cross(n3).norm() < 1e-12);
  }
}

TEST_CASE("closest features are named the same from every triangle that shares them", "[geometry]") {
  SECTION("flat square: a point above the diagonal") {
    const Vec3 a(0, 0, 0), b(1, 0, 0), c(1, 1, 0), d(0, 1, 0);
    const TriMesh m = make_mesh({{a, b, c}, {a, c, d}});
    for (double s : {0.3, 0.5, 0.7, 1.0 / 3, 0.123456789}) {
      const Vec3 p(s, s, 0.8);
      const ClosestPoint r0 = closest_on_triangle(m, 0, p), r1 = closest_on_triangle(m, 1, p);
      REQUIRE(r0.feature == Feature::Edge);
      REQUIRE(r1.feature == Feature::Edge);
      REQUIRE(r0.index == r1.index);
      REQUIRE(r0.point == r1.point);  // bit for bit
      REQUIRE(r0.dist2 == r1.dist2);
      REQUIRE((r0.point - Vec3(s, s, 0)).norm() < 1e-15);
    }
  }
  SECTION("a ridge: a point above the crest") {
    const TriMesh m = make_mesh({{Vec3(0, 0, 0), Vec3(1, 0, -0.5), Vec3(1, 1, 0)}, {Vec3(0, 0, 0), Vec3(1, 1, 0), Vec3(0, 1, -0.5)}});
    const Vec3 p(0.4, 0.4, 1);
    const ClosestPoint r0 = closest_on_triangle(m, 0, p), r1 = closest_on_triangle(m, 1, p);
    REQUIRE(r0.feature == Feature::Edge);
    REQUIRE(r1.feature == Feature::Edge);
    REQUIRE(r0.index == r1.index);
    REQUIRE(r0.point == r1.point);
  }
  SECTION("a fan of six triangles: a point above the apex") {
    for (double apex_z : {0.0, 0.2}) {
      TriangleSoup s;
      const Vec3 apex(0, 0, apex_z);
      for (int k = 0; k < 6; ++k) {
        const double t0 = k * kPi / 3, t1 = (k + 1) * kPi / 3;
        s.push_back({apex, Vec3(std::cos(t0), std::sin(t0), 0), Vec3(std::cos(t1), std::sin(t1), 0)});
      }
      const TriMesh m = make_mesh(s);
      REQUIRE(m.verts.size() == 7);
      std::set<std::int32_t> ids;
      for (std::int32_t t = 0; t < 6; ++t) {
        const ClosestPoint r = closest_on_triangle(m, t, Vec3(0, 0, 1));
        REQUIRE(r.feature == Feature::Vertex);
        REQUIRE(r.point == apex);
        ids.insert(r.index);
      }
      REQUIRE(ids.size() == 1);
      REQUIRE(m.verts[static_cast<std::size_t>(*ids.begin())] == apex);
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Triangle grid

namespace {
// a closed 72-sided prism of radius 1 along y (0..1): long thin side strips and two fans, the
// shape of a rotating drum, where triangles are far longer than they are wide
TriangleSoup prism_soup() {
  TriangleSoup s;
  const int k = 72;
  for (int i = 0; i < k; ++i) {
    const double a = 2 * kPi * i / k, b = 2 * kPi * (i + 1) / k;
    const Vec3 p0(std::cos(a), 0, std::sin(a)), p1(std::cos(b), 0, std::sin(b)), q0(p0.x(), 1, p0.z()), q1(p1.x(), 1, p1.z());
    s.push_back({p0, p1, q1});
    s.push_back({p0, q1, q0});
    s.push_back({Vec3(0, 0, 0), p1, p0});
    s.push_back({Vec3(0, 1, 0), q0, q1});
  }
  return s;
}
}  // namespace

TEST_CASE("triangle grid returns every triangle near a point, once", "[geometry]") {
  for (const TriMesh& m : {make_mesh(icosphere_soup(1, 3)), make_mesh(prism_soup())}) {
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> u(-1.6, 1.6), ur(0, 0.4);
    for (double cell : {-1.0, 0.05, 0.7, 1e-9}) {  // default, small, large, absurdly small (capped)
      const TriangleGrid g(m, cell);
      std::vector<std::int32_t> got;
      for (int i = 0; i < 400; ++i) {
        const Vec3 c(u(rng), u(rng), u(rng));
        const double r = i % 50 == 0 ? 3.0 : ur(rng);
        got.clear();
        g.query(c, r, got);
        const std::set<std::int32_t> set(got.begin(), got.end());
        REQUIRE(set.size() == got.size());  // no duplicates
        int missing = 0, wrong = 0;
        for (std::int32_t t = 0; t < static_cast<std::int32_t>(m.tris.size()); ++t) {
          // every triangle truly within r must be there
          if (closest_on_triangle(m, t, c).dist2 < r * r && set.count(t) == 0) ++missing;
          // and exactly those whose box, grown by r, holds c
          Vec3 lo = Vec3::Constant(kInf), hi = Vec3::Constant(-kInf);
          for (auto v : m.tris[static_cast<std::size_t>(t)]) {
            lo = lo.cwiseMin(m.verts[static_cast<std::size_t>(v)]);
            hi = hi.cwiseMax(m.verts[static_cast<std::size_t>(v)]);
          }
          const bool in_box = ((c.array() + r) >= lo.array()).all() && ((c.array() - r) <= hi.array()).all();
          if (set.count(t) != (in_box ? 1u : 0u)) ++wrong;
        }
        REQUIRE(missing == 0);
        REQUIRE(wrong == 0);
      }
      // far away, or a negative radius: nothing
      got.clear();
      g.query(Vec3(10, 0, 0), 1, got);
      g.query(Vec3(0, 0, 0), -1, got);
      REQUIRE(got.empty());
      // a sphere that reaches the mesh from far outside the grid still finds it
      g.query(Vec3(0, 0, -10), 9.5, got);
      REQUIRE(!got.empty());
    }
  }
  // an empty grid answers nothing
  std::vector<std::int32_t> none;
  TriangleGrid().query(Vec3::Zero(), 1, none);
  REQUIRE(none.empty());
  REQUIRE(!InsideTest().inside(Vec3::Zero()));
  // a flat mesh (no extent along z) still works
  const TriMesh flat = make_mesh({{Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)}});
  const TriangleGrid gf(flat);
  gf.query(Vec3(0.2, 0.2, 0.01), 0.05, none);
  REQUIRE(none == std::vector<std::int32_t>{0});
  none.clear();
  gf.query(Vec3(0.2, 0.2, 0.1), 0.05, none);
  REQUIRE(none.empty());
}

// ---------------------------------------------------------------------------------------------
// Point in mesh

namespace {

/// Classify `n` random points in the mesh's box grown by 10% against `truth` (-1 = too close to
/// call). Returns the misclassification count and checks the inside fraction against `volume`.
void check_random(const TriMesh& m, const std::function<int(const Vec3&)>& truth, int n, std::uint64_t seed) {
  const InsideTest in(m);
  const Vec3 lo = m.lo - 0.1 * (m.hi - m.lo), hi = m.hi + 0.1 * (m.hi - m.lo);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  int wrong = 0, inside = 0, counted = 0;
  for (int i = 0; i < n; ++i) {
    const Vec3 p = lo + (hi - lo).cwiseProduct(Vec3(u(rng), u(rng), u(rng)));
    const bool got = in.inside(p);
    inside += got;
    const int want = truth(p);
    if (want < 0) continue;
    ++counted;
    if (got != (want == 1)) ++wrong;
  }
  REQUIRE(counted > n - 10);
  REQUIRE(wrong == 0);
  // the inside fraction estimates the volume: within 4 standard deviations
  const double box = (hi - lo).prod(), frac = static_cast<double>(inside) / n;
  const double v = mass_properties(m).volume, pv = v / box;
  REQUIRE(std::abs(frac - pv) < 4 * std::sqrt(pv * (1 - pv) / n));
}

/// Points on a lattice of coordinates that put rays through vertices, along edges and across
/// face diagonals of an axis-aligned mesh; all those `truth` can call must be right.
void check_lattice(const InsideTest& in, const std::function<bool(const Vec3&)>& truth, const std::vector<double>& xs,
                   const std::vector<double>& yz) {
  int checked = 0;
  for (double x : xs)
    for (double y : yz)
      for (double z : yz) {
        const Vec3 p(x, y, z);
        const int want = settled(truth, p, 1e-9);
        if (want < 0) continue;  // on the surface
        INFO("p = " << p.transpose());
        REQUIRE(in.inside(p) == (want == 1));
        ++checked;
      }
  REQUIRE(checked > 20);
}

}  // namespace

TEST_CASE("inside test: cube, random points and rays through its edges and vertices", "[geometry]") {
  const TriMesh m = unit_cube();
  auto in_cube = [](const Vec3& p) { return (p.array() > 0).all() && (p.array() < 1).all(); };
  check_random(
      m, [&](const Vec3& p) { return settled(in_cube, p, 1e-9); }, 20000, 1);
  const InsideTest in(m);
  // y, z at 0 and 1: rays along the cube's edges (points outside) or through the far face's
  // corners; y = z and y = 1 - z run over both possible face diagonals
  check_lattice(in, in_cube, {-0.5, -1e-3, 0.25, 0.5, 0.75, 0.999, 1.5}, {-0.25, 0, 0.25, 0.5, 0.75, 1, 1.25});
  REQUIRE(in.inside(Vec3(0.5, 0.5, 0.5)));
  REQUIRE(in.inside(Vec3(0.999, 0.5, 0.5)));
  REQUIRE(!in.inside(Vec3(-0.5, 0, 0)));    // along the bottom front edge
  REQUIRE(!in.inside(Vec3(-0.5, 1, 1)));    // along the top back edge
  REQUIRE(!in.inside(Vec3(-0.5, 0.5, 0)));  // in the plane of the bottom face
  REQUIRE(in.lo() == Vec3::Zero());
  REQUIRE(in.hi() == Vec3::Ones());
}

TEST_CASE("inside test: icosphere, random points and rays through every vertex and edge", "[geometry]") {
  const TriMesh m = make_mesh(icosphere_soup(1, 3));
  check_random(
      m, [&](const Vec3& p) { return in_convex(m, p, 1e-9); }, 30000, 2);
  const InsideTest in(m);
  int checked = 0;
  for (std::size_t v = 0; v < m.verts.size(); ++v) {
    const Vec3& q = m.verts[v];
    // the ray from each start passes exactly through vertex q
    for (double x : {-1.5, q.x() - 0.3, q.x() - 0.01, q.x() + 0.01, 0.0}) {
      const Vec3 p(x, q.y(), q.z());
      const int want = in_convex(m, p, 1e-9);
      if (want < 0) continue;
      INFO("vertex " << v << " p = " << p.transpose());
      REQUIRE(in.inside(p) == (want == 1));
      ++checked;
    }
  }
  for (const auto& e : m.edges) {
    // through a point on the edge (as close as rounding allows)
    const Vec3 q = 0.5 * (m.verts[static_cast<std::size_t>(e[0])] + m.verts[static_cast<std::size_t>(e[1])]);
    for (double x : {-1.5, 0.0, q.x() - 0.01}) {
      const Vec3 p(x, q.y(), q.z());
      const int want = in_convex(m, p, 1e-9);
      if (want < 0) continue;
      REQUIRE(in.inside(p) == (want == 1));
      ++checked;
    }
  }
  REQUIRE(checked > 2000);
}

TEST_CASE("inside test: rays within rounding of the edges of a rotated icosphere", "[geometry]") {
  // a point a + t (b - a) lies within an ulp of edge ab: an inexact orientation test can then
  // put the ray inside both triangles of the edge, or neither, and miscount
  const Mat3 rot = Eigen::AngleAxisd(0.9, Vec3(0.3, -1, 0.2).normalized()).toRotationMatrix();
  TriangleSoup s = icosphere_soup(1, 2);
  for (auto& t : s)
    for (Vec3& p : t) p = rot * p;
  const TriMesh m = make_mesh(s);
  const InsideTest in(m);
  std::mt19937_64 rng(8);
  std::uniform_real_distribution<double> u(0.05, 0.95);
  int wrong = 0, checked = 0;
  for (const auto& e : m.edges)
    for (int k = 0; k < 40; ++k) {
      const Vec3 a = m.verts[static_cast<std::size_t>(e[0])], b = m.verts[static_cast<std::size_t>(e[1])];
      const Vec3 q = a + u(rng) * (b - a);
      for (double x : {-2.0, 0.0, q.x() - 0.05}) {
        const Vec3 p(x, q.y(), q.z());
        const int want = in_convex(m, p, 1e-9);
        if (want < 0) continue;
        ++checked;
        if (in.inside(p) != (want == 1)) ++wrong;
      }
    }
  REQUIRE(checked > 30000);
  REQUIRE(wrong == 0);
}

TEST_CASE("inside test: non-convex L prism and a square ring", "[geometry]") {
  SECTION("L prism") {
    const TriMesh m = make_mesh(l_prism());
    REQUIRE(m.closed());
    REQUIRE(m.inconsistent_edges == 0);
    REQUIRE(m.tris.size() == 20);
    check_random(
        m, [](const Vec3& p) { return settled(in_l, p, 1e-9); }, 20000, 3);
    const InsideTest in(m);
    check_lattice(in, in_l, {-0.5, 0.5, 0.999, 1.0, 1.5, 2.5}, {-0.5, 0, 0.5, 1, 1.5, 2, 2.5});
    // along the reflex edge's plane y = 1, through x = 1 (a vertex column of the caps)
    REQUIRE(in.inside(Vec3(0.5, 1, 0.5)));
    REQUIRE(!in.inside(Vec3(-0.5, 1, 0.5)));
    REQUIRE(!in.inside(Vec3(2.5, 1, 0.5)));
  }
  SECTION("square ring (genus one)") {
    const TriMesh m = make_mesh(ring_prism());
    REQUIRE(m.closed());
    REQUIRE(m.inconsistent_edges == 0);
    REQUIRE(static_cast<long>(m.verts.size()) - static_cast<long>(m.edges.size()) + static_cast<long>(m.tris.size()) == 0);
    check_random(
        m, [](const Vec3& p) { return settled(in_ring, p, 1e-9); }, 20000, 4);
    const InsideTest in(m);
    check_lattice(in, in_ring, {-0.5, 0.5, 1.5, 2.5, 3.5}, {-0.5, 0, 0.5, 1, 1.5, 2, 2.5, 3, 3.5});
    REQUIRE(!in.inside(Vec3(1.5, 1.5, 0.5)));  // in the hole
    REQUIRE(in.inside(Vec3(0.5, 1.5, 0.5)));   // the ray then crosses the hole
  }
}

TEST_CASE("inside test: rotated cube and an inward-facing mesh", "[geometry]") {
  // a rotated cube: no face is axis-aligned, the bins are uneven
  const Mat3 r = (Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized())).toRotationMatrix();
  TriangleSoup s = box_soup(Vec3::Constant(-0.5), Vec3::Constant(0.5));
  for (auto& t : s)
    for (Vec3& p : t) p = r * p;
  const TriMesh m = make_mesh(s);
  check_random(
      m,
      [&](const Vec3& p) {
        const Vec3 q = r.transpose() * p;
        const double d = 0.5 - q.cwiseAbs().maxCoeff();
        return std::abs(d) < 1e-9 ? -1 : (d > 0 ? 1 : 0);
      },
      20000, 6);
  // all triangles reversed: consistently oriented, winding -1 inside, still inside
  TriangleSoup inv = box_soup(Vec3::Zero(), Vec3::Ones());
  for (auto& t : inv) std::swap(t[1], t[2]);
  const TriMesh mi = make_mesh(inv);
  const InsideTest in(mi);
  REQUIRE(in.inside(Vec3(0.5, 0.5, 0.5)));
  REQUIRE(!in.inside(Vec3(1.5, 0.5, 0.5)));
  REQUIRE_THAT(error_of([&] { mass_properties(mi); }), Contains("mesh faces inwards (volume -1 m^3); reverse the triangle order"));
}

// ---------------------------------------------------------------------------------------------
// Mass properties

TEST_CASE("mass properties of boxes, straight and rotated", "[geometry]") {
  SECTION("unit cube") {
    const MassProperties mp = mass_properties(unit_cube());
    REQUIRE(mp.volume == Approx(1).epsilon(1e-14));
    REQUIRE((mp.centroid - Vec3::Constant(0.5)).norm() < 1e-14);
    REQUIRE((mp.inertia - Mat3::Identity() / 6).norm() < 1e-14);
  }
  SECTION("1 x 2 x 3 box far from the origin") {
    const Vec3 lo(10, -5, 3), size(1, 2, 3);
    const MassProperties mp = mass_properties(make_mesh(box_soup(lo, lo + size)));
    REQUIRE(mp.volume == Approx(6).epsilon(1e-12));
    REQUIRE((mp.centroid - (lo + size / 2)).norm() < 1e-12);
    // I_xx = m (b^2 + c^2) / 12 = 6 x 13 / 12
    REQUIRE(mp.inertia(0, 0) == Approx(6.5).epsilon(1e-12));
    REQUIRE(mp.inertia(1, 1) == Approx(5.0).epsilon(1e-12));
    REQUIRE(mp.inertia(2, 2) == Approx(2.5).epsilon(1e-12));
    REQUIRE((mp.inertia - box_inertia(size)).norm() < 1e-11);
  }
  SECTION("rotated box: I = R I0 R^T") {
    const Mat3 r = (Eigen::AngleAxisd(0.4, Vec3::UnitZ()) * Eigen::AngleAxisd(-1.1, Vec3(1, 1, 0).normalized())).toRotationMatrix();
    const Vec3 size(1, 2, 3), shift(0.3, -2, 5);
    TriangleSoup s = box_soup(-size / 2, size / 2);
    for (auto& t : s)
      for (Vec3& p : t) p = r * p + shift;
    const MassProperties mp = mass_properties(make_mesh(s));
    REQUIRE(mp.volume == Approx(6).epsilon(1e-12));
    REQUIRE((mp.centroid - shift).norm() < 1e-12);
    const Mat3 want = r * box_inertia(size) * r.transpose();
    REQUIRE(std::abs(want(0, 1)) > 0.1);  // off-diagonal terms are really tested
    REQUIRE(std::abs(want(1, 2)) > 0.1);
    REQUIRE((mp.inertia - want).norm() < 1e-11);
    REQUIRE((mp.inertia - mp.inertia.transpose()).norm() < 1e-13);
  }
}

TEST_CASE("mass properties of an L prism from its two boxes", "[geometry]") {
  const MassProperties mp = mass_properties(make_mesh(l_prism()));
  // box A [0,2]x[0,1]x[0,1] (mass 2, centre (1, .5, .5)), box B [0,1]x[1,2]x[0,1] (1, (.5, 1.5, .5))
  REQUIRE(mp.volume == Approx(3).epsilon(1e-14));
  const Vec3 c(5.0 / 6, 5.0 / 6, 0.5);
  REQUIRE((mp.centroid - c).norm() < 1e-14);
  const Mat3 want = shifted(box_inertia(Vec3(2, 1, 1)), 2, Vec3(1, 0.5, 0.5) - c) + shifted(box_inertia(Vec3(1, 1, 1)), 1, Vec3(0.5, 1.5, 0.5) - c);
  REQUIRE((mp.inertia - want).norm() < 1e-13);
  // the product of inertia by hand: -(2 (1/6)(-1/3) + 1 (-1/3)(2/3)) = 1/3
  REQUIRE(mp.inertia(0, 1) == Approx(1.0 / 3).epsilon(1e-12));
}

TEST_CASE("mass properties of an icosphere approach the ball's", "[geometry]") {
  const double r = 0.7;
  double prev_dv = kInf, prev_di = kInf;
  for (int n = 2; n <= 5; ++n) {
    const TriMesh m = make_mesh(icosphere_soup(r, n));
    const MassProperties mp = mass_properties(m);
    const double v = 4.0 / 3 * kPi * r * r * r;
    const double i_ball = 0.4 * v * r * r;
    // the polyhedron is inscribed: smaller than the ball, less so with each subdivision
    REQUIRE(mp.volume < v);
    const double dv = (v - mp.volume) / v, di = (i_ball - mp.inertia(0, 0)) / i_ball;
    REQUIRE(di > 0);
    REQUIRE(dv < 0.5 * prev_dv);  // error ~ edge length^2: quarters each time
    REQUIRE(di < 0.5 * prev_di);
    prev_dv = dv;
    prev_di = di;
    // icosahedral symmetry makes the tensor isotropic; centred on the origin
    REQUIRE(mp.centroid.norm() < 1e-14);
    REQUIRE((mp.inertia - mp.inertia(0, 0) * Mat3::Identity()).norm() < 1e-12 * mp.inertia(0, 0));
    if (n >= 4) {
      REQUIRE(dv < 0.01);
      REQUIRE(di < 0.01);
    }
  }
}

TEST_CASE("mesh builders reject bad sizes", "[geometry]") {
  REQUIRE_THAT(error_of([] { box_soup(Vec3::Zero(), Vec3(1, 0, 1)); }), Contains("max must exceed min"));
  REQUIRE_THAT(error_of([] { icosphere_soup(0, 2); }), Contains("radius must be positive"));
  REQUIRE_THAT(error_of([] { icosphere_soup(1, 9); }), Contains("subdivisions must be 0..8"));
  REQUIRE(icosphere_soup(2, 0).size() == 20);
  REQUIRE(icosphere_soup(2, 2).size() == 320);
  REQUIRE_THAT(error_of([] { make_mesh({}); }), Contains("mesh has no triangles"));
  REQUIRE(make_mesh(box_soup(Vec3::Zero(), Vec3::Ones()), 0).verts.size() == 8);  // exact welding
  REQUIRE_THAT(error_of([] { make_mesh(box_soup(Vec3::Zero(), Vec3::Ones()), -1); }), Contains("weld tolerance"));
}
