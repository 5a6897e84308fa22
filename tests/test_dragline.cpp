// The dragline study (scenarios/dragline.lua) at its tiny size: the script itself asserts that the
// bucket advances, taut cables pull and slack ones do not, and that the mass bookkeeping of the
// soil cells balances to the ball; these tests read what it wrote and add the comparisons between
// runs, and the bad input a user can give it.
#include <catch2/catch.hpp>

#include "host.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace {
using scree::test::CmdResult;
namespace fs = std::filesystem;

// one cache of tile and bed checkpoints for every run here (they are reused, as a study reuses them)
const fs::path& cache() {
  static const fs::path c = scree::test::temp_dir("dragline_cache");
  return c;
}
CmdResult dragline(const std::string& out, const std::string& sets) {
  return scree::test::run_cmd(std::string(SCREE_BINARY) + " run " + SCREE_SOURCE_DIR + "/scenarios/dragline.lua --quiet --threads 2 --out " + out +
                              " --set size=tiny --set pictures=0 --set cache=" + cache().string() + " " + sets);
}

using Columns = std::map<std::string, std::vector<double>>;
Columns read_csv(const std::string& path) {
  std::ifstream f(path);
  REQUIRE(f.good());
  std::string line;
  std::getline(f, line);
  std::vector<std::string> head;
  std::stringstream hs(line);
  for (std::string h; std::getline(hs, h, ',');) head.push_back(h);
  Columns c;
  while (std::getline(f, line)) {
    std::stringstream ls(line);
    std::size_t i = 0;
    for (std::string v; std::getline(ls, v, ',') && i < head.size(); ++i) c[head[i]].push_back(std::stod(v));
  }
  return c;
}
double mean(const std::vector<double>& v, std::size_t from, std::size_t to) {
  double s = 0;
  for (std::size_t i = from; i < to; ++i) s += v[i];
  return s / static_cast<double>(to - from);
}
}  // namespace

TEST_CASE("dragline: the bucket advances, fills, and the soil cells balance their mass", "[dragline]") {
  const auto out = scree::test::temp_dir("dragline_cells");
  // 1 s of drag: in a tiny bed the first grains enter after ~0.6-0.9 s (one pour: 0 grains at
  // 0.6 s, 96 at 1 s), so a shorter drag tests the pour, not the filling
  const CmdResult r = dragline(out.string(), "--set time=1.0");
  INFO(r.out);
  REQUIRE(r.code == 0);
  REQUIRE_THAT(r.out, Catch::Contains("dragline: OK"));
  const Columns c = read_csv((out / "dragline.csv").string());
  const std::size_t n = c.at("t").size();
  REQUIRE(n > 50);
  // the bucket advances: the cg moves forward by at least a quarter of the cable reeled in
  CHECK(c.at("x").back() - c.at("x").front() > 0.25 * 0.2 * (c.at("t").back() - c.at("t").front()));
  // mass enters and rises: more in the last quarter than in the first
  CHECK(c.at("mass").back() > 0);
  CHECK(mean(c.at("mass"), 3 * n / 4, n) > mean(c.at("mass"), 0, n / 4));
  // the cables: positive while taut, zero when slack (the script asserts both at every logged row,
  // reading cable.taut); here: the bucket is pulled through the second half of the drag
  CHECK(mean(c.at("drag"), n / 2, n) > 0);
  // soil cells: a cell was inserted ahead (and the script checked present = start + inserted -
  // deleted to round-off, and the ball count exactly)
  CHECK(c.at("inserted").back() > 0);
  REQUIRE_THAT(r.out, Catch::Contains("mass bookkeeping: start"));
}

TEST_CASE("dragline: the soil cells stop at the floor's end, and the floor holds their first window", "[dragline]") {
  const auto out = scree::test::temp_dir("dragline_floor_end");
  // a window of 6 bucket lengths for a drag planned to need 5: the floor is laid for the window
  // (else its last tile would have no floor under it), and the window is at the floor's end from
  // the start, so the first cell it wants ahead would lie past the floor: none is laid (the
  // script asserts that no clump fell off the floor)
  const CmdResult r = dragline(out.string(), "--set time=0.1 --set window=6");
  INFO(r.out);
  REQUIRE(r.code == 0);
  REQUIRE_THAT(r.out, Catch::Contains("dragline: OK"));
  CHECK_THAT(r.out, Catch::Contains("soil cells: the window reached the floor's end") && Catch::Contains("no cell was laid past it"));
  CHECK_THAT(r.out, Catch::Contains("inserted 0.0000 kg (0 cells, 0 balls)"));
}

TEST_CASE("dragline: the symmetric run's doubled loads agree with the whole run's", "[dragline]") {
  // the same tiny case with a symmetry plane (half the bed, half the bucket, loads doubled) and
  // without (the whole bed, the bucket locked planar as well so only the plane differs)
  const auto a = scree::test::temp_dir("dragline_half"), b = scree::test::temp_dir("dragline_whole");
  const CmdResult ra = dragline(a.string(), "--set time=0.4 --set symmetry=1 --set cells=0");
  INFO(ra.out);
  REQUIRE(ra.code == 0);
  const CmdResult rb = dragline(b.string(), "--set time=0.4 --set symmetry=0 --set cells=0 --set planar=1");
  INFO(rb.out);
  REQUIRE(rb.code == 0);
  const Columns h = read_csv((a / "dragline.csv").string()), f = read_csv((b / "dragline.csv").string());
  const std::size_t n = std::min(h.at("t").size(), f.at("t").size());
  // mean drag over the second half of the drag, where both are pulled. The two beds are poured
  // separately (a tiny bed is a few rocks across the bucket) and the plane changes the flow (no
  // friction, no grains crossing it). Over seeds 7, 8 and 9 (0.4 s each, docs/dragline.md) the
  // half model's doubled mean drag was 70, 28 and 49 N and the whole model's 45, 42 and 41 N: a
  // ratio of 0.66 to 1.56; seed 7 poured again after the contact loop changed its rounding gave
  // 64 and 27 N (2.37). Bed-to-bed scatter of this size is the whole effect at size tiny, so the
  // check is only that the two pull comparable loads, within a factor of 3: a missing doubling (a
  // factor of 2) could hide in this scatter, which only ensembles of larger beds can resolve.
  const double dh = mean(h.at("drag"), n / 2, n), df = mean(f.at("drag"), n / 2, n);
  INFO("mean drag: half x 2 = " << dh << " N, whole = " << df << " N");
  CHECK(dh > 0);
  CHECK(df > 0);
  CHECK(std::abs(std::log(dh / df)) < std::log(3.0));
  // and the doubled mass: both measure the same (tiny) amount entering, never a negative one
  CHECK(*std::min_element(h.at("mass").begin(), h.at("mass").end()) >= 0);
}

TEST_CASE("dragline: the back wall follows the soil cells' back face and holds a steep bed, across a resume", "[dragline]") {
  const auto out = scree::test::temp_dir("dragline_back_wall");
  // 25 degrees, viscous: the rock behind the bucket held the bed up the slope; once the first cell
  // goes (lip one length on: ~0.6 s of drag at 0.5 m/s) the wall takes its place. The first sitting
  // stops after the wall has moved, the second restores it from the checkpoint and goes on.
  const std::string sets = "--set inclination=25 --set damping=viscous --set speed=0.5 --set time=1 --set back_wall=1";
  const CmdResult first = dragline(out.string(), sets + " --set stop_after=0.75");
  INFO(first.out);
  REQUIRE(first.code == 75);
  const CmdResult r = dragline(out.string(), sets);
  INFO(r.out);
  REQUIRE(r.code == 0);
  // the script asserts that no ball got behind the wall; here: it moved, and the rock leans on it
  // (on a bed tilted past its floor's friction angle, atan 0.3 = 16.7 deg, the rock needs it)
  REQUIRE_THAT(r.out, Catch::Contains("dragline: OK") && Catch::Contains("sitting 2"));
  const auto at = r.out.find("back wall: followed the soil cells' back face ");
  REQUIRE(at != std::string::npos);
  const auto lean_at = r.out.find("leaned on it with up to ", at);
  REQUIRE(lean_at != std::string::npos);
  CHECK(std::stod(r.out.substr(lean_at + std::string("leaned on it with up to ").size())) > 0.5);
  const Columns c = read_csv((out / "dragline.csv").string());
  CHECK(*std::min_element(c.at("back").begin(), c.at("back").end()) < -0.5);  // pushed towards -x, down the slope
  CHECK(c.at("deleted").back() > 0);
}

TEST_CASE("dragline: bad input is refused with the value and what it must be", "[dragline]") {
  const auto out = scree::test::temp_dir("dragline_bad");
  SECTION("an inclination the bed cannot hold") {
    const CmdResult r = dragline(out.string(), "--set inclination=30");
    CHECK(r.code != 0);
    CHECK_THAT(r.out, Catch::Contains("dragline.lua:") && Catch::Contains("--set inclination=30") && Catch::Contains("angle of repose"));
  }
  SECTION("a drag speed outside the calibrated range") {
    const CmdResult r = dragline(out.string(), "--set speed=0");
    CHECK(r.code != 0);
    CHECK_THAT(r.out, Catch::Contains("--set speed=0") && Catch::Contains("(0, 1] m/s"));
  }
  SECTION("a soil-cell window shorter than the bucket needs") {
    const CmdResult r = dragline(out.string(), "--set window=2");
    CHECK(r.code != 0);
    CHECK_THAT(r.out, Catch::Contains("--set window=2") && Catch::Contains("must hold the bucket"));
  }
  SECTION("a back wall without the soil cells it follows") {
    const CmdResult r = dragline(out.string(), "--set back_wall=1 --set cells=0");
    CHECK(r.code != 0);
    CHECK_THAT(r.out, Catch::Contains("--set back_wall=1") && Catch::Contains("needs --set cells=1"));
  }
  SECTION("an unknown damping scheme") {
    const CmdResult r = dragline(out.string(), "--set damping=global");
    CHECK(r.code != 0);
    CHECK_THAT(r.out, Catch::Contains("--set damping=global") && Catch::Contains("local15, local05, viscous"));
  }
  SECTION("a bucket volume that is not closed") {
    // the built-in volume less its top: an open STL, refused by the measure naming its open edges
    const std::string stl = (out / "open.stl").string();
    std::ofstream(stl) << "solid open\n"
                          "facet normal 0 0 -1\nouter loop\nvertex 0 -0.1 0\nvertex -0.2 0.1 0\nvertex 0 0.1 0\nendloop\nendfacet\n"
                          "facet normal 0 0 -1\nouter loop\nvertex 0 -0.1 0\nvertex -0.2 -0.1 0\nvertex -0.2 0.1 0\nendloop\nendfacet\n"
                          "endsolid open\n";
    const CmdResult r = dragline(out.string(), "--set volume=" + stl);
    CHECK(r.code != 0);
    CHECK_THAT(r.out, Catch::Contains("open mesh: 4 open edges (") && Catch::Contains("(0, -0.1, 0)"));
  }
  SECTION("a checkpoint from a different scene") {
    // the tiny tile of the first test (local damping 0.15) offered to a viscous run
    fs::path tile;
    for (const auto& e : fs::directory_iterator(cache()))
      if (e.path().filename().string().rfind("tile_tiny_parabolic_local15_half", 0) == 0) tile = e.path();
    if (tile.empty()) {
      const CmdResult made = dragline(out.string(), "--set time=0.05");
      REQUIRE(made.code == 0);
      tile = cache() / "tile_tiny_parabolic_local15_half_s7_k0.1.h5";
    }
    REQUIRE(fs::exists(tile));
    const CmdResult r = dragline(out.string(), "--set damping=viscous --set tile_checkpoint=" + tile.string());
    CHECK(r.code != 0);
    CHECK_THAT(r.out, Catch::Contains("was saved from a different scene") && Catch::Contains("damping = local15 in the file, viscous here"));
  }
}

TEST_CASE("dragline: a drag stopped and resumed twice equals the drag run through, bit for bit", "[dragline]") {
  const auto whole = scree::test::temp_dir("dragline_through");
  // the pieces in a folder named relative to the working folder, as the default `--out out` is
  const std::string rel = "dragline_pieces";
  const fs::path pieces = fs::current_path() / rel;
  fs::remove_all(pieces);
  const CmdResult a = dragline(whole.string(), "--set time=0.3");
  INFO(a.out);
  REQUIRE(a.code == 0);
  // three sittings of 0.1 s of drag: each of the first two ends with a resume checkpoint and
  // exit status 75 (not done), the third finishes
  const std::string sets = "--set time=0.3 --set stop_after=0.1";
  const CmdResult first = dragline(rel, sets);
  INFO(first.out);
  REQUIRE(first.code == 75);
  CHECK_THAT(first.out, Catch::Contains("dragline: stopped after 0.1 s of drag in this sitting"));
  REQUIRE(fs::exists(pieces / "dragline_resume.h5"));
  REQUIRE(fs::exists(pieces / "dragline_resume.lua"));
  // a resume with other knobs is refused, naming what differs, and keeps the files
  const CmdResult other = dragline(rel, "--set time=0.3 --set speed=0.15");
  INFO(other.out);
  CHECK(other.code != 0);
  CHECK_THAT(other.out, Catch::Contains("dragline.lua:") && Catch::Contains("speed=0.15") && Catch::Contains("--set resume=0 starts afresh"));
  REQUIRE(fs::exists(pieces / "dragline_resume.h5"));
  const CmdResult second = dragline(rel, sets);
  INFO(second.out);
  REQUIRE(second.code == 75);
  CHECK_THAT(second.out, Catch::Contains("dragline: resumed from") && Catch::Contains("sitting 2"));
  const CmdResult third = dragline(rel, sets);
  INFO(third.out);
  REQUIRE(third.code == 0);
  CHECK_THAT(third.out, Catch::Contains("sitting 3") && Catch::Contains("dragline: OK") && Catch::Contains("3 sittings"));
  // the same rows to the last digit, and the resume files gone
  const auto text = [](const fs::path& p) {
    std::ifstream f(p);
    return std::string((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  };
  const std::string csv = text(whole / "dragline.csv");
  CHECK(csv.size() > 1000);
  CHECK(text(pieces / "dragline.csv") == csv);
  CHECK_FALSE(fs::exists(pieces / "dragline_resume.h5"));
  CHECK_FALSE(fs::exists(pieces / "dragline_resume.lua"));
}

TEST_CASE("dragline: a pour stopped at each of its checkpoints resumes and makes the same tile and bed, bit for bit", "[dragline]") {
  // its own caches: a tile and a bed poured straight, and the same poured in sittings
  const auto straight = scree::test::temp_dir("dragline_pour_straight");
  const auto pieces = scree::test::temp_dir("dragline_pour_pieces");
  const auto pour = [](const fs::path& out, const std::string& sets) {
    return scree::test::run_cmd(std::string(SCREE_BINARY) + " run " + SCREE_SOURCE_DIR + "/scenarios/dragline.lua --quiet --threads 2 --out " +
                                out.string() + " --set size=tiny --set pictures=0 --set pour_only=1 --set cache=" + out.string() + " " + sets);
  };
  const CmdResult a = pour(straight, "--set settle=0.1");
  INFO(a.out);
  REQUIRE(a.code == 0);
  // a sitting stops at every resume checkpoint (after the cloud's fall, between the settles'
  // pieces of 0.02 s, in the settle after the cut, in the bed's settle)
  const std::string sets = "--set settle=0.1 --set checkpoint_every=0.02 --set stop_pour_after=1e-6";
  const CmdResult first = pour(pieces, sets);
  INFO(first.out);
  REQUIRE(first.code == 75);
  CHECK_THAT(first.out, Catch::Contains("tile: stopped after") && Catch::Contains("round 1, fallen"));
  REQUIRE(fs::exists(pieces / "tile_resume.h5"));
  REQUIRE(fs::exists(pieces / "tile_resume.lua"));
  // a resume with other knobs is refused, naming what differs, and keeps the files
  const CmdResult other = pour(pieces, sets + " --set speed=0.15");
  INFO(other.out);
  CHECK(other.code != 0);
  CHECK_THAT(other.out, Catch::Contains("speed=0.15") && Catch::Contains("--set resume=0 starts afresh"));
  REQUIRE(fs::exists(pieces / "tile_resume.h5"));
  std::string all;
  int sittings = 1, code = 75;
  while (code == 75 && sittings < 40) {
    const CmdResult r = pour(pieces, sets);
    INFO(r.out);
    REQUIRE((r.code == 0 || r.code == 75));
    CHECK_THAT(r.out, Catch::Contains("resumed the pour from"));
    all += r.out;
    code = r.code;
    ++sittings;
  }
  REQUIRE(code == 0);
  INFO(all);
  CHECK(sittings >= 8);
  CHECK_THAT(all, Catch::Contains("(sitting 2: round 1, fallen)") && Catch::Contains(": round 1, settling)") &&
                      Catch::Contains(": settling after the cut)") && Catch::Contains("bed: resumed the pour") && Catch::Contains("bed ready"));
  for (const char* f : {"tile_resume.h5", "tile_resume.lua", "bed_resume.h5", "bed_resume.lua"}) CHECK_FALSE(fs::exists(pieces / f));
  // the two tiles and the two beds hold the same clumps to the last bit, at the same step
  {
    std::ofstream f(pieces / "compare.lua");
    f << "for _, name in ipairs({ 'tile', 'bed' }) do\n"
         "  local function file(dir) local p = io.popen('ls ' .. dir .. '/' .. name .. '_*.h5'); local s = p:read('l'); p:close(); return s end\n"
         "  local a, b = scree.restore(file(os.getenv('A'))), scree.restore(file(os.getenv('B')))\n"
         "  local ca, cb = a:clumps(), b:clumps()\n"
         "  assert(a.step == b.step and #ca == #cb, name .. ': steps ' .. a.step .. ' and ' .. b.step .. ', clumps ' .. #ca .. ' and ' .. #cb)\n"
         "  for i = 1, #ca do\n"
         "    local p, q, u, v = ca[i].pos, cb[i].pos, ca[i].vel, cb[i].vel\n"
         "    assert(p.x == q.x and p.y == q.y and p.z == q.z and u.x == v.x and u.y == v.y and u.z == v.z, name .. ': clump ' .. i .. ' differs')\n"
         "  end\n"
         "  print(name .. ': the same ' .. #ca .. ' clumps at step ' .. a.step)\n"
         "end\n";
  }
  const CmdResult cmp = scree::test::run_cmd("A=" + straight.string() + " B=" + pieces.string() + " " + SCREE_BINARY + " run " +
                                             (pieces / "compare.lua").string() + " --quiet --out " + (pieces / "cmp").string());
  INFO(cmp.out);
  CHECK(cmp.code == 0);
  CHECK_THAT(cmp.out, Catch::Contains("tile: the same") && Catch::Contains("bed: the same"));
}

TEST_CASE("dragline: local damping 0.05 and 0.15 share one bed (the same rock, settled alike)", "[dragline]") {
  const auto out = scree::test::temp_dir("dragline_shared_bed");
  const CmdResult a = dragline(out.string(), "--set damping=local15 --set pour_only=1");
  INFO(a.out);
  REQUIRE(a.code == 0);
  const CmdResult b = dragline(out.string(), "--set damping=local05 --set pour_only=1");
  INFO(b.out);
  REQUIRE(b.code == 0);
  CHECK_THAT(b.out, Catch::Contains("bed: reused") && Catch::Contains("_local15_half_"));
  // (the viscous scheme's rock differs, and so does its bed: ctest study_jobs lists it apart)
}
