// Writes the seed corpora of the fuzz targets: fuzz/corpus/<target>/ (small valid inputs).
// Usage: make_seeds FUZZ_DIR. Rerun after a change to a format, and commit what it writes.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "engine/core/log.hpp"
#include "engine/geometry/mesh.hpp"
#include "engine/io/checkpoint.hpp"
#include "engine/io/frames.hpp"
#include "engine/io/h5file.hpp"
#include "engine/world.hpp"

using namespace scree;
namespace fs = std::filesystem;

namespace {

void put(const fs::path& p, const std::string& bytes) {
  std::ofstream(p, std::ios::binary) << bytes;
  std::printf("%s: %zu bytes\n", p.c_str(), bytes.size());
}

std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

// a run file with its datasets stored contiguously (h5repack, of hdf5-tools): the same groups,
// datasets and attributes in a tenth of the bytes that the writer's chunks take
std::string compact(const fs::path& p) {
  const fs::path out = fs::path(p).replace_extension(".compact.h5");
  const std::string cmd = "h5repack -l CONTI '" + p.string() + "' '" + out.string() + "'";
  if (std::system(cmd.c_str()) != 0) {
    std::fprintf(stderr, "make_seeds: %s failed\n", cmd.c_str());
    std::exit(1);
  }
  std::string s = slurp(out);
  fs::remove(out);
  return s;
}

std::string ascii_stl(const TriangleSoup& soup, const char* eol) {
  std::string s = std::string("solid seed") + eol;
  for (const auto& t : soup) {
    const Vec3 n = (t[1] - t[0]).cross(t[2] - t[0]).normalized();
    s += strf("  facet normal %g %g %g%s    outer loop%s", n.x(), n.y(), n.z(), eol, eol);
    for (const Vec3& v : t) s += strf("      vertex %g %g %g%s", v.x(), v.y(), v.z(), eol);
    s += std::string("    endloop") + eol + "  endfacet" + eol;
  }
  return s + "endsolid seed" + eol;
}

std::string binary_stl(const TriangleSoup& soup) {
  std::string s(80, ' ');
  const auto n = static_cast<std::uint32_t>(soup.size());
  s.append(reinterpret_cast<const char*>(&n), 4);
  for (const auto& t : soup) {
    const Vec3 nv = (t[1] - t[0]).cross(t[2] - t[0]).normalized();
    float f[12] = {float(nv.x()), float(nv.y()), float(nv.z())};
    for (int k = 0; k < 3; ++k)
      for (int c = 0; c < 3; ++c) f[3 + 3 * k + c] = static_cast<float>(t[static_cast<std::size_t>(k)][c]);
    s.append(reinterpret_cast<const char*>(f), sizeof f);
    s.append(2, '\0');
  }
  return s;
}

Material material(const char* name, double density, double kn, double alpha = 0) {
  Material m;
  m.name = name;
  m.density = density;
  m.kn = kn;
  m.ks = kn;
  m.friction = 0.5;
  m.local_damping = alpha;
  return m;
}

// a few balls on a floor, two materials, a Walton-Braun pair with contact history
std::unique_ptr<World> balls_world() {
  WorldOptions o;
  o.gravity = Vec3(0, 0, -9.81);
  o.seed = 7;
  auto w = std::make_unique<World>(o);
  const auto r = w->add_material(material("rock", 2650, 1e5, 0.1));
  const auto s = w->add_material(material("sand", 2000, 1e5));
  ContactSpec wb;
  wb.a = s;
  wb.b = s;
  wb.model = "walton_braun";
  wb.restitution = 0.6;
  w->set_contact(wb);
  w->add_plane(Vec3::Zero(), Vec3::UnitZ(), r);
  for (int i = 0; i < 4; ++i) {
    BallSpec b;
    b.pos = Vec3(0.019 * i, 0, 0.0099);
    b.radius = 0.01;
    b.material = i % 2 ? s : r;
    w->add_ball(b);
  }
  w->run_steps(5);
  return w;
}

// a mesh body on a cable with a measure, a clump, two bonded balls, energy tracking
std::unique_ptr<World> bodies_world() {
  WorldOptions o;
  o.gravity = Vec3(0, 0, -9.81);
  o.energy = true;
  auto w = std::make_unique<World>(o);
  const auto r = w->add_material(material("rock", 2650, 1e5));
  w->add_plane(Vec3::Zero(), Vec3::UnitZ(), r);
  BallSpec b;
  b.radius = 0.01;
  b.material = r;
  b.pos = Vec3(0, 0, 0.01);
  const Handle a = w->add_ball(b);
  b.pos = Vec3(0.02, 0, 0.01);
  const Handle c = w->add_ball(b);
  BondSpec bond;
  bond.kn = 1e8;
  bond.ks = 1e8;
  w->add_bond(a, c, bond);
  ClumpTemplate t;
  t.name = "pair";
  t.spheres = {{{0, 0, 0, 0.005}}, {{0.006, 0, 0, 0.005}}};
  ClumpSpec cs;
  cs.tmpl = static_cast<std::int32_t>(w->add_clump_template(t));
  cs.material = r;
  cs.pos = Vec3(0.1, 0, 0.02);
  w->add_clump(cs);
  MeshSpec ms;
  ms.mesh = std::make_shared<const TriMesh>(make_mesh(box_soup(Vec3(-0.03, -0.03, -0.01), Vec3(0.03, 0.03, 0.01))));
  ms.pos = Vec3(0, 0.1, 0.05);
  const std::size_t mi = w->add_mesh(ms);
  BodySpec bs;
  bs.walls = {static_cast<std::int32_t>(mi)};
  bs.density = 800;
  const std::size_t bi = w->add_body(bs);
  CableSpec cable;
  cable.body = static_cast<std::int32_t>(bi);
  cable.hitch = Vec3(0.03, 0, 0);
  cable.anchor = Vec3(1.0, 0.1, 0.0);
  cable.stiffness = 500;
  cable.speed = 0.05;
  w->add_cable(cable);
  w->add_measure(static_cast<std::int32_t>(mi));
  w->run_steps(3);
  return w;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: make_seeds FUZZ_DIR\n");
    return 2;
  }
  const fs::path corpus = fs::path(argv[1]) / "corpus";
  for (const char* t : {"stl", "checkpoint", "options", "runfile"}) fs::create_directories(corpus / t);

  // STL: a box and a tetrahedron, ASCII (LF and CRLF) and binary, and an open sheet
  const TriangleSoup box = box_soup(Vec3(0, 0, 0), Vec3(1, 2, 0.5));
  const TriangleSoup tet = {{Vec3(0, 0, 0), Vec3(0, 1, 0), Vec3(1, 0, 0)},
                            {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 0, 1)},
                            {Vec3(0, 0, 0), Vec3(0, 0, 1), Vec3(0, 1, 0)},
                            {Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1)}};
  put(corpus / "stl" / "box_ascii", ascii_stl(box, "\n"));
  put(corpus / "stl" / "tet_ascii_crlf", ascii_stl(tet, "\r\n"));
  put(corpus / "stl" / "box_binary", binary_stl(box));
  put(corpus / "stl" / "tet_binary", binary_stl(tet));
  put(corpus / "stl" / "sheet_ascii", ascii_stl({tet[0], tet[1]}, "\n"));

  // checkpoints: the state stream of an empty world, of balls in contact, of bodies and clumps
  const fs::path tmp = fs::temp_directory_path() / "scree-make-seeds.h5";
  auto state_of = [&](const World& w) {
    w.checkpoint(tmp.string());
    const std::vector<unsigned char> s = io::read_checkpoint(tmp.string());
    return std::string(s.begin(), s.end());
  };
  put(corpus / "checkpoint" / "empty", state_of(World(WorldOptions{})));
  const auto bw = balls_world();
  put(corpus / "checkpoint" / "balls", state_of(*bw));
  const auto dw = bodies_world();
  put(corpus / "checkpoint" / "bodies", state_of(*dw));

  // option tables: a few bytes pick a call and build its table (fuzz_options.cpp); one seed per
  // call of the schema's first 16 with three keys each
  for (int c = 0; c < 16; ++c) {
    std::string s;
    s += static_cast<char>(c);
    s += static_cast<char>(3);
    for (int k = 0; k < 3; ++k) s += std::string{char(0), char(k), char(0), char(5), char(0)};
    put(corpus / "options" / ("call" + std::to_string(c)), s);
  }

  // run files: two frames of the bodies world with a series; one of the balls world; a checkpoint
  {
    const fs::path run = fs::temp_directory_path() / "scree-make-seeds-run.h5";
    {
      io::H5Run f(run.string());
      io::write_tables_meta(f, *dw);
      const int s = f.series("settle");
      for (int i = 0; i < 3; ++i) f.append(s, {{"t", 0.1 * i}, {"ke", 1.0 / (i + 1)}});
      io::write_frame(f, *dw);
      dw->run_steps(2);
      io::write_frame(f, *dw);
    }
    put(corpus / "runfile" / "bodies_run", compact(run));
    {
      io::H5Run f(run.string());
      io::write_tables_meta(f, *bw);
      io::write_frame(f, *bw);
    }
    put(corpus / "runfile" / "balls_run", compact(run));
    fs::remove(run);
    fs::remove(fs::path(run).replace_extension(".xmf"));
    bw->checkpoint(tmp.string());
    put(corpus / "runfile" / "balls_checkpoint", slurp(tmp));
  }
  fs::remove(tmp);
  return 0;
}
