// H5Run: series/frames/meta round trips read back with the plain HDF5 C API, error messages,
// the crash-safety promise (a SIGKILLed run leaves a readable file), and what a World writes.
#include <catch2/catch.hpp>

#include <hdf5.h>
#include <poll.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>
#include "host.hpp"

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "engine/core/error.hpp"
#include "engine/io/frames.hpp"
#include "engine/io/h5file.hpp"
#include "helpers.hpp"

namespace {

namespace fs = std::filesystem;
using scree::io::H5Run;

// A fresh directory per test, removed afterwards.
struct TempDir : scree::test::TempDir {
  explicit TempDir(const std::string& tag) : scree::test::TempDir("h5_" + tag) {}
};

// Read-only handle for checking files; no lock so it can share a file H5Run still holds.
hid_t open_ro(const std::string& path) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
  H5Pset_file_locking(fapl, false, true);
  hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, fapl);
  H5Pclose(fapl);
  return f;
}

std::vector<hsize_t> dims_of(hid_t file, const std::string& dataset) {
  hid_t d = H5Dopen2(file, dataset.c_str(), H5P_DEFAULT);
  REQUIRE(d >= 0);
  hid_t s = H5Dget_space(d);
  std::vector<hsize_t> dims(static_cast<std::size_t>(H5Sget_simple_extent_ndims(s)));
  H5Sget_simple_extent_dims(s, dims.data(), nullptr);
  H5Sclose(s);
  H5Dclose(d);
  return dims;
}

template <class T>
std::vector<T> read_all(hid_t file, const std::string& dataset, hid_t mem_type) {
  std::size_t n = 1;
  for (hsize_t d : dims_of(file, dataset)) n *= static_cast<std::size_t>(d);
  std::vector<T> out(n);
  hid_t d = H5Dopen2(file, dataset.c_str(), H5P_DEFAULT);
  if (n > 0) REQUIRE(H5Dread(d, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) >= 0);
  H5Dclose(d);
  return out;
}

std::vector<double> read_doubles(hid_t file, const std::string& dataset) { return read_all<double>(file, dataset, H5T_NATIVE_DOUBLE); }

// Attribute `name` of the object at `object` (a path inside the file).
hid_t open_attr(hid_t file, const std::string& object, const std::string& name) {
  hid_t a = H5Aopen_by_name(file, object.c_str(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT);
  REQUIRE(a >= 0);
  return a;
}

std::string read_string_attr(hid_t file, const std::string& object, const std::string& name) {
  hid_t a = open_attr(file, object, name);
  hid_t t = H5Tcopy(H5T_C_S1);
  H5Tset_size(t, H5T_VARIABLE);
  H5Tset_cset(t, H5T_CSET_UTF8);
  char* text = nullptr;
  REQUIRE(H5Aread(a, t, &text) >= 0);
  std::string out = text != nullptr ? text : "";
  H5free_memory(text);
  H5Tclose(t);
  H5Aclose(a);
  return out;
}

template <class T>
T read_scalar_attr(hid_t file, const std::string& object, const std::string& name, hid_t mem_type) {
  hid_t a = open_attr(file, object, name);
  T value{};
  REQUIRE(H5Aread(a, mem_type, &value) >= 0);
  H5Aclose(a);
  return value;
}

bool exists(hid_t file, const std::string& path) { return H5Lexists(file, path.c_str(), H5P_DEFAULT) > 0; }

bool have_h5dump() { return std::system("command -v h5dump >/dev/null 2>&1") == 0; }

}  // namespace

TEST_CASE("H5Run series round trip through flushes and close", "[io]") {
  TempDir tmp("series");
  const std::string path = tmp.file("run.h5");
  const int n_rows = 2500;  // crosses two 1024-row chunk boundaries
  {
    H5Run run(path);
    CHECK(run.path() == path);
    const int energy = run.series("energy");
    CHECK(run.series("energy") == energy);  // same name, same table
    const int other = run.series("walls");
    CHECK(other != energy);
    for (int i = 0; i < n_rows; ++i) {
      const double t = 1e-3 * i;
      if (i % 2 == 0)
        run.append(energy, {{"time", t}, {"kinetic", std::sin(t)}, {"step", double(i)}});
      else  // any column order is accepted after the first row
        run.append(energy, {{"step", double(i)}, {"time", t}, {"kinetic", std::sin(t)}});
      if (i == 999 || i == 2047) run.flush();
    }
    // wider than HDF5's default of 8 links kept in a group's header
    const int wide = run.series("wide");
    for (int r = 0; r < 3; ++r) {
      std::vector<std::pair<std::string, double>> row;
      for (int c = 0; c < 20; ++c) row.emplace_back("c" + std::to_string(c), 100.0 * r + c);
      run.append(wide, row);
    }
    CHECK(run.rows(energy) == std::size_t(n_rows));
    CHECK(run.rows(other) == 0);
    CHECK(run.columns(energy) == std::vector<std::string>{"time", "kinetic", "step"});
    run.meta_string("script", "-- héllo\nprint(1)\n");
    run.meta_string("version", "0.0");
    run.meta_string("version", "0.1");  // overwrite
    run.meta_number("seed", 42.0);
    run.meta_number("seed", 7.0);
    // the last 452 rows are still buffered: the destructor must flush them
  }
  hid_t f = open_ro(path);
  REQUIRE(f >= 0);
  CHECK(exists(f, "/meta"));
  CHECK(exists(f, "/frames"));
  CHECK_FALSE(exists(f, "/series/walls"));  // a series reaches the file with its first rows
  REQUIRE(dims_of(f, "/series/energy/time") == std::vector<hsize_t>{hsize_t(n_rows)});
  const auto time = read_doubles(f, "/series/energy/time");
  const auto kinetic = read_doubles(f, "/series/energy/kinetic");
  const auto step = read_doubles(f, "/series/energy/step");
  REQUIRE(kinetic.size() == std::size_t(n_rows));
  REQUIRE(step.size() == std::size_t(n_rows));
  bool all_equal = true;
  for (int i = 0; i < n_rows; ++i) {
    const double t = 1e-3 * i;
    const auto k = std::size_t(i);
    all_equal = all_equal && time[k] == t && kinetic[k] == std::sin(t) && step[k] == double(i);
  }
  CHECK(all_equal);
  CHECK(read_doubles(f, "/series/wide/c0") == std::vector<double>{0, 100, 200});
  CHECK(read_doubles(f, "/series/wide/c19") == std::vector<double>{19, 119, 219});
  CHECK(read_string_attr(f, "/meta", "script") == "-- héllo\nprint(1)\n");
  CHECK(read_string_attr(f, "/meta", "version") == "0.1");
  CHECK(read_scalar_attr<double>(f, "/meta", "seed", H5T_NATIVE_DOUBLE) == 7.0);
  // the fixed column order is kept on disk as a string list
  {
    hid_t a = open_attr(f, "/series/energy", "columns");
    hid_t t = H5Tcopy(H5T_C_S1);
    H5Tset_size(t, H5T_VARIABLE);
    hid_t s = H5Aget_space(a);
    REQUIRE(H5Sget_simple_extent_npoints(s) == 3);
    char* names[3] = {nullptr, nullptr, nullptr};
    REQUIRE(H5Aread(a, t, names) >= 0);
    CHECK(std::string(names[0]) == "time");
    CHECK(std::string(names[1]) == "kinetic");
    CHECK(std::string(names[2]) == "step");
    for (char* p : names) H5free_memory(p);
    H5Sclose(s);
    H5Tclose(t);
    H5Aclose(a);
  }
  H5Fclose(f);
  CHECK_FALSE(fs::exists(path + ".partial"));
  if (have_h5dump()) CHECK(std::system(("h5dump -H '" + path + "' >/dev/null 2>&1").c_str()) == 0);
}

TEST_CASE("read_series gives a series back in its column order, and names what a file holds", "[io]") {
  TempDir tmp("read_series");
  const std::string path = tmp.file("run.h5");
  {
    H5Run run(path);
    const int s = run.series("bucket");
    for (int i = 0; i < 1500; ++i) run.append(s, {{"t", 0.005 * i}, {"force1", std::cos(0.01 * i)}, {"x", -1.0 * i}});
    run.append(run.series("energy"), {{"kinetic", 1.0}});
  }
  const scree::io::SeriesData d = scree::io::read_series(path, "bucket");
  REQUIRE(d.columns == std::vector<std::string>{"t", "force1", "x"});
  REQUIRE(d.values.size() == 3);
  REQUIRE(d.values[1].size() == 1500);
  bool equal = true;
  for (int i = 0; i < 1500; ++i) {
    const auto k = std::size_t(i);
    equal = equal && d.values[0][k] == 0.005 * i && d.values[1][k] == std::cos(0.01 * i) && d.values[2][k] == -1.0 * i;
  }
  CHECK(equal);
  CHECK_THROWS_WITH(scree::io::read_series(path, "walls"), Catch::Contains("has no series 'walls' (it holds: bucket, energy)"));
  CHECK_THROWS_WITH(scree::io::read_series(tmp.file("none.h5"), "bucket"), Catch::Contains("no such file"));
  // and from Lua: the columns by name, and their order
  std::ofstream(tmp.file("read.lua")) << "local s, names = scree.read_series('" << path << "', 'bucket')\n"
                                      << "print(table.concat(names, ','), #s.t, s.force1[1], s.x[1500])\n";
  const auto r = scree::test::run_cmd(std::string(SCREE_BINARY) + " run " + tmp.file("read.lua") + " --quiet --out " + tmp.file("out"));
  INFO(r.out);
  CHECK(r.code == 0);
  CHECK_THAT(r.out, Catch::Contains("t,force1,x\t1500\t1.0\t-1499.0"));
}

TEST_CASE("H5Run replaces the file of an earlier run", "[io]") {
  TempDir tmp("replace");
  const std::string path = tmp.file("run.h5");
  {
    H5Run first(path);
    first.append(first.series("old"), {{"x", 1.0}});
  }
  {
    H5Run second(path);
    second.meta_string("script", "second");
  }
  hid_t f = open_ro(path);
  REQUIRE(f >= 0);
  CHECK_FALSE(exists(f, "/series/old"));
  CHECK(read_string_attr(f, "/meta", "script") == "second");
  H5Fclose(f);
}

TEST_CASE("H5Run maybe_flush writes rows only when due", "[io]") {
  TempDir tmp("maybe");
  const std::string path = tmp.file("run.h5");
  H5Run run(path);
  const int id = run.series("s");
  run.append(id, {{"a", 1.0}});
  run.maybe_flush(3600.0);  // not due: rows stay in memory, the column does not exist yet
  hid_t f = open_ro(path);
  REQUIRE(f >= 0);
  CHECK_FALSE(exists(f, "/series/s/a"));
  run.maybe_flush(0.0);  // due
  REQUIRE(exists(f, "/series/s/a"));
  CHECK(read_doubles(f, "/series/s/a") == std::vector<double>{1.0});
  H5Fclose(f);
}

TEST_CASE("H5Run rejects rows whose columns differ from the first row", "[io]") {
  TempDir tmp("mismatch");
  H5Run run(tmp.file("run.h5"));
  const int id = run.series("energy");
  run.append(id, {{"kinetic", 1.0}, {"potential", 2.0}});
  try {
    run.append(id, {{"kinetic", 1.0}, {"strain", 2.0}});
    FAIL("a row with an unknown column was accepted");
  } catch (const scree::Error& e) {
    const std::string msg = e.what();
    CHECK_THAT(msg, Catch::Contains("energy"));
    CHECK_THAT(msg, Catch::Contains("missing column(s) 'potential'"));
    CHECK_THAT(msg, Catch::Contains("unknown column(s) 'strain'"));
  }
  CHECK_THROWS_WITH(run.append(id, {{"kinetic", 1.0}}), Catch::Contains("'potential'"));
  CHECK_THROWS_WITH(run.append(id, {{"kinetic", 1.0}, {"potential", 2.0}, {"extra", 3.0}}), Catch::Contains("unknown column(s) 'extra'"));
  CHECK_THROWS_WITH(run.append(id, {{"kinetic", 1.0}, {"kinetic", 2.0}}), Catch::Contains("given twice 'kinetic'"));
  CHECK(run.rows(id) == 1);  // failed rows leave nothing behind
  CHECK_THROWS_AS(run.append(99, {{"x", 1.0}}), scree::Error);
  CHECK_THROWS_WITH(run.series("a/b"), Catch::Contains("invalid series name 'a/b'"));
  const int bad = run.series("bad");
  CHECK_THROWS_WITH(run.append(bad, {{"x", 1.0}, {"x", 2.0}}), Catch::Contains("given twice"));
  CHECK(run.columns(bad).empty());  // a rejected first row fixes nothing
  run.append(bad, {{"y", 1.0}});
  CHECK(run.columns(bad) == std::vector<std::string>{"y"});
}

TEST_CASE("H5Run frames hold fields with units, time and step", "[io]") {
  TempDir tmp("frames");
  const std::string path = tmp.file("run.h5");
  const std::vector<double> pos = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1};
  const std::vector<double> radius = {0.1, 0.2, 0.3, 0.4};
  const std::vector<long long> ids = {10, 11, 12, 1LL << 40};
  {
    H5Run run(path);
    CHECK(run.frame_begin(0.0, 0) == 0);
    const int k = run.frame_begin(0.25, 12345678901LL);
    CHECK(k == 1);
    CHECK(run.frames() == 2);
    run.frame_field(k, "pos", pos.data(), 4, 3, "m");
    run.frame_field(k, "radius", radius.data(), 4, 1, "m");
    run.frame_field_i64(k, "id", ids.data(), 4);
    run.frame_field(0, "pos", nullptr, 0, 3, "m");  // an empty scene is still a frame
    CHECK_THROWS_WITH(run.frame_field(k, "pos", pos.data(), 4, 3, "m"), Catch::Contains("already has a field 'pos'"));
    CHECK_THROWS_WITH(run.frame_field(2, "pos", pos.data(), 4, 3, "m"), Catch::Contains("no frame 2"));
    CHECK_THROWS_AS(run.frame_field(k, "vel", pos.data(), 4, 0, "m/s"), scree::Error);
  }
  hid_t f = open_ro(path);
  REQUIRE(f >= 0);
  CHECK(read_scalar_attr<double>(f, "/frames/1", "time", H5T_NATIVE_DOUBLE) == 0.25);
  CHECK(read_scalar_attr<long long>(f, "/frames/1", "step", H5T_NATIVE_LLONG) == 12345678901LL);
  CHECK(read_scalar_attr<long long>(f, "/frames/0", "step", H5T_NATIVE_LLONG) == 0);
  CHECK(dims_of(f, "/frames/1/pos") == std::vector<hsize_t>{4, 3});
  CHECK(dims_of(f, "/frames/1/radius") == std::vector<hsize_t>{4});
  CHECK(dims_of(f, "/frames/0/pos") == std::vector<hsize_t>{0, 3});
  CHECK(read_doubles(f, "/frames/1/pos") == pos);
  CHECK(read_doubles(f, "/frames/1/radius") == radius);
  CHECK(read_all<long long>(f, "/frames/1/id", H5T_NATIVE_LLONG) == ids);
  CHECK(read_string_attr(f, "/frames/1/pos", "unit") == "m");
  CHECK(read_string_attr(f, "/frames/1/id", "unit").empty());
  H5Fclose(f);
}

TEST_CASE("H5Run on an unwritable path raises scree::Error naming the path", "[io]") {
  TempDir tmp("unwritable");
  const std::string missing = tmp.file("no_such_dir/run.h5");
  try {
    H5Run run(missing);
    FAIL("created a file in a missing directory");
  } catch (const scree::Error& e) {
    CHECK_THAT(std::string(e.what()), Catch::Contains(missing) && Catch::Contains("does not exist"));
  }
  // a directory in the way of the file is neither replaced nor leaves debris
  const std::string in_the_way = tmp.file("subdir");
  fs::create_directories(in_the_way);
  CHECK_THROWS_WITH(H5Run(in_the_way), Catch::Contains("cannot create " + in_the_way));
  CHECK(fs::is_directory(in_the_way));
  CHECK_FALSE(fs::exists(in_the_way + ".partial"));
  // a read-only directory (root ignores permissions, so only check as a normal user)
  if (::geteuid() != 0) {
    const fs::path ro = tmp.dir / "ro";
    fs::create_directories(ro);
    fs::permissions(ro, fs::perms::owner_read | fs::perms::owner_exec);
    CHECK_THROWS_WITH(H5Run((ro / "run.h5").string()), Catch::Contains((ro / "run.h5").string()));
    fs::permissions(ro, fs::perms::owner_all);
  }
}

TEST_CASE("H5Run file survives SIGKILL mid-run", "[io]") {
  TempDir tmp("kill");
  const std::string path = tmp.file("killed.h5");
  int ready[2];
  REQUIRE(::pipe(ready) == 0);
  const pid_t pid = ::fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    // Child: log forever, flushing every few ms, until killed. Never returns into Catch.
    ::close(ready[0]);
    try {
      H5Run run(path);
      run.meta_string("script", "-- killed run");
      const int id = run.series("log");
      const double p[3] = {1, 2, 3};
      run.frame_field(run.frame_begin(0.0, 0), "pos", p, 1, 3, "m");
      bool told = false;
      for (long long i = 0;;) {
        for (int r = 0; r < 7; ++r, ++i) run.append(id, {{"t", double(i)}, {"x", 0.5 * double(i)}});
        run.flush();
        if (!told && run.rows(id) >= 50) {
          const char byte = 1;
          if (::write(ready[1], &byte, 1) != 1) ::_exit(2);
          told = true;
        }
        ::usleep(2000);
      }
    } catch (...) {
      ::_exit(1);
    }
  }
  ::close(ready[1]);
  // Wait (at most 20 s) until 50 rows are on disk, then let it run on a little and kill it.
  pollfd pfd{ready[0], POLLIN, 0};
  const bool child_ready = ::poll(&pfd, 1, 20000) == 1;
  char byte = 0;
  const bool got_byte = child_ready && ::read(ready[0], &byte, 1) == 1;
  std::this_thread::sleep_for(std::chrono::milliseconds(150));
  ::kill(pid, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ::close(ready[0]);
  REQUIRE(got_byte);
  REQUIRE(WIFSIGNALED(status));
  REQUIRE(WTERMSIG(status) == SIGKILL);

  hid_t f = open_ro(path);
  REQUIRE(f >= 0);
  REQUIRE(exists(f, "/series/log/t"));
  REQUIRE(exists(f, "/series/log/x"));
  const auto t = read_doubles(f, "/series/log/t");
  const auto x = read_doubles(f, "/series/log/x");
  CHECK(t.size() >= 50);
  CHECK(x.size() >= 50);
  bool in_order = true;
  for (std::size_t i = 0; i < t.size(); ++i) in_order = in_order && std::isfinite(t[i]) && t[i] == double(i);
  for (std::size_t i = 0; i < x.size(); ++i) in_order = in_order && std::isfinite(x[i]) && x[i] == 0.5 * double(i);
  CHECK(in_order);
  CHECK(read_string_attr(f, "/meta", "script") == "-- killed run");
  CHECK(read_doubles(f, "/frames/0/pos") == std::vector<double>{1, 2, 3});
  H5Fclose(f);
  if (have_h5dump()) {
    REQUIRE(std::system(("h5dump -H '" + path + "' >/dev/null 2>&1").c_str()) == 0);
  } else {
    WARN("h5dump not on PATH; skipped the h5dump check");
  }
}

TEST_CASE("write_frame puts every frame-flagged ball field of a World into /frames/<k>; the tables go into /meta", "[io]") {
  TempDir tmp("world_frame");
  const std::string path = tmp.file("run.h5");
  scree::World w = scree::test::make_world(1e-5, scree::Vec3(0, 0, -9.81));
  const auto m = w.add_material(scree::test::make_material("rock", 2650, 1e6, 5e5, 0.4));
  scree::BallSpec s;
  s.material = m;
  for (int k = 0; k < 3; ++k) {
    s.pos = scree::Vec3(0.1 * k, 0, 1);
    s.radius = 0.01 * (k + 1);
    s.vel = scree::Vec3(0, k, 0);
    w.add_ball(s);
  }
  for (int k = 0; k < 10; ++k) w.step();
  {
    H5Run run(path);
    CHECK(scree::io::write_frame(run, w) == 0);
    scree::io::write_tables_meta(run, w);
    CHECK(scree::io::write_frame(run, w) == 1);
  }
  const scree::io::FrameData fr = scree::io::read_frame(path, 1);
  CHECK(fr.n == 3);
  CHECK(fr.step == 10);
  CHECK(fr.time == w.time());
  std::vector<std::string> names;
  for (const auto& f : scree::ball_fields())
    if (f.flags & scree::kFieldFrame) names.emplace_back(f.name);
  names.emplace_back("clump");  // derived from owner: the clump's id, -1 for these free balls
  REQUIRE(fr.fields.size() == names.size());
  for (std::size_t k = 0; k < names.size(); ++k) CHECK(fr.fields[k].first == names[k]);
  const scree::Balls& b = w.balls();
  const std::vector<double>& pos = *fr.field("pos");
  const std::vector<double>& radius = *fr.field("radius");
  const std::vector<double>& id = *fr.field("id");
  for (std::size_t i = 0; i < 3; ++i) {
    for (std::size_t c = 0; c < 3; ++c) CHECK(pos[3 * i + c] == b.pos[i][static_cast<int>(c)]);
    CHECK(radius[i] == b.radius[i]);
    CHECK(id[i] == static_cast<double>(b.id[i]));
    CHECK((*fr.field("clump"))[i] == -1);
  }
  CHECK(scree::io::read_meta_string(path, "materials") ==
        "rigid: density=0 kn=inf ks=inf friction=inf local_damping=0 young=inf poisson=0\n"
        "rock: density=2650 kn=1e+06 ks=500000 friction=0.4 local_damping=0 young=nan poisson=nan\n");
  hid_t f = open_ro(path);
  REQUIRE(f >= 0);
  CHECK(read_scalar_attr<double>(f, "/meta", "dt", H5T_NATIVE_DOUBLE) == 1e-5);
  H5Fclose(f);
}

TEST_CASE("write_frame puts the walls and bodies into /walls/<k> and /bodies/<k>, posed, and an XDMF sidecar beside the file", "[io]") {
  TempDir tmp("walls_frame");
  const std::string path = tmp.file("run.h5");
  scree::World w = scree::test::make_world(1e-4, scree::Vec3(0, 0, -9.81));
  w.add_plane(scree::Vec3(0, 0, 0), scree::Vec3(0, 0, 1), 0);
  scree::MeshSpec fixed;
  fixed.mesh = std::make_shared<scree::TriMesh>(scree::make_mesh(scree::box_soup(scree::Vec3(1, 0, 0), scree::Vec3(1.1, 0.1, 0.1))));
  w.add_mesh(fixed);
  scree::MeshSpec moving = fixed;
  moving.mesh = std::make_shared<scree::TriMesh>(scree::make_mesh(scree::box_soup(scree::Vec3(0, 0, 0.5), scree::Vec3(0.1, 0.1, 0.6))));
  const auto plate = static_cast<std::int32_t>(w.add_mesh(moving));
  scree::BodySpec bs;
  bs.walls = {plate};
  bs.mass = 1;
  bs.inertia = scree::Mat3::Identity() * 0.01;
  bs.spin = scree::Vec3(0, 0, 1);
  w.add_body(bs);
  {
    H5Run run(path);
    CHECK(scree::io::write_frame(run, w) == 0);
    for (int k = 0; k < 50; ++k) w.step();
    CHECK(scree::io::write_frame(run, w) == 1);
    CHECK(run.xdmf_path() == tmp.file("run.xmf"));
  }
  hid_t f = open_ro(path);
  REQUIRE(f >= 0);
  CHECK(dims_of(f, "/walls/1/plane_points") == std::vector<hsize_t>{4, 3});
  CHECK(dims_of(f, "/walls/1/plane_triangles") == std::vector<hsize_t>{2, 3});
  CHECK(read_scalar_attr<double>(f, "/walls/1", "time", H5T_NATIVE_DOUBLE) == w.time());
  // the patch lies in the plane, is patch_size wide and centred under the scene
  const std::vector<double> corners = read_doubles(f, "/walls/1/plane_points");
  const double size = read_scalar_attr<double>(f, "/walls/1", "patch_size", H5T_NATIVE_DOUBLE);
  for (int c = 0; c < 4; ++c) CHECK(corners[static_cast<std::size_t>(3 * c + 2)] == 0.0);
  CHECK(std::hypot(corners[3] - corners[0], corners[4] - corners[1]) == Approx(size));
  // the body's mesh at its pose at frame 1: every vertex as MeshWall::to_world has it
  const scree::MeshWall& m = w.meshes()[static_cast<std::size_t>(plate)];
  const std::string g = "/walls/1/mesh_" + std::to_string(m.id);
  const std::vector<double> pts = read_doubles(f, g + "/points");
  REQUIRE(pts.size() == 3 * m.mesh->verts.size());
  for (std::size_t v = 0; v < m.mesh->verts.size(); ++v)
    for (int c = 0; c < 3; ++c) CHECK(pts[3 * v + static_cast<std::size_t>(c)] == m.to_world(m.mesh->verts[v])[c]);
  CHECK(read_all<long long>(f, "/walls/1/mesh_body", H5T_NATIVE_LLONG) == std::vector<long long>{-1, w.bodies()[0].id});
  CHECK(read_string_attr(f, g, "name") == "triangles");
  // stored once: the triangles of every later frame, the vertices of the mesh that did not move
  const auto same = [&](const std::string& a, const std::string& b) {  // one object under both paths
    H5O_info_t ia, ib;
    REQUIRE(H5Oget_info_by_name2(f, a.c_str(), &ia, H5O_INFO_BASIC, H5P_DEFAULT) >= 0);
    REQUIRE(H5Oget_info_by_name2(f, b.c_str(), &ib, H5O_INFO_BASIC, H5P_DEFAULT) >= 0);
    return ia.addr == ib.addr;
  };
  const std::string g0 = "/walls/0/mesh_" + std::to_string(m.id), fixed_id = std::to_string(w.meshes()[0].id);
  // (both meshes are boxes: their triangles are the same bytes, so any frame-0 copy may serve)
  CHECK((same(g0 + "/triangles", g + "/triangles") || same("/walls/0/mesh_" + fixed_id + "/triangles", g + "/triangles")));
  CHECK_FALSE(same(g0 + "/points", g + "/points"));
  CHECK(same("/walls/0/mesh_" + fixed_id + "/points", "/walls/1/mesh_" + fixed_id + "/points"));
  // the body's pose
  const std::vector<double> q = read_doubles(f, "/bodies/1/body_orientation");
  const scree::Quat o = w.bodies()[0].rb.orientation();
  CHECK(q == std::vector<double>{o.w(), o.x(), o.y(), o.z()});
  CHECK(read_doubles(f, "/bodies/1/body_pos")[2] == w.bodies()[0].rb.pos().z());
  H5Fclose(f);
  // the sidecar: two time steps, each mesh as triangles over its frame's posed vertices
  std::ifstream in(tmp.file("run.xmf"));
  const std::string xmf((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  CHECK(xmf.find("CollectionType=\"Temporal\"") != std::string::npos);
  CHECK(xmf.find("<Time Value=\"0\"/>") != std::string::npos);
  CHECK(xmf.find("run.h5:" + g + "/points") != std::string::npos);
  CHECK(xmf.find("TopologyType=\"Triangle\" NumberOfElements=\"12\"") != std::string::npos);
  CHECK(xmf.find("Name=\"planes\"") != std::string::npos);
  CHECK(xmf.find("Name=\"bodies\"") != std::string::npos);
  CHECK(xmf.find("Name=\"balls\"") == std::string::npos);  // no balls: no balls block
}
