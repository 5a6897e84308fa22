// The Lua host as a user meets it: errors name the script line and the value, option tables are
// checked against the schema, callbacks report their step, and the run file survives a failure.
#include <catch2/catch.hpp>

#include <sys/wait.h>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>

#include "host.hpp"

namespace fs = std::filesystem;

namespace {

using Result = scree::test::CmdResult;
using scree::test::run_cmd;

fs::path temp_dir() { return scree::test::temp_dir("lua"); }

// write `text` to script.lua in the test folder and run it
Result run_script(const std::string& text, const std::string& extra = "") { return scree::test::run_script_in("lua", text, extra); }

const char* kHead =
    "local w = scree.world{ gravity = {0, 0, -9.81} }\n"                                            // 1
    "local m = w:material{ name = 'rock', density = 2650, kn = 1e6, ks = 1e6, friction = 0.5 }\n";  // 2

}  // namespace

TEST_CASE("a bad value names the script line, the call and the value", "[lua]") {
  const Result r = run_script(std::string(kHead) + "w:ball{ pos = {0, 0, 1}, radius = -0.01, material = m }\n");
  REQUIRE(r.code == 1);
  REQUIRE_THAT(r.out, Catch::Contains("script.lua:3: ball: radius must be > 0 (got -0.01)"));
}

TEST_CASE("an unknown option is named with the accepted list", "[lua]") {
  const Result r = run_script(std::string(kHead) + "w:ball{ pos = {0, 0, 1}, radus = 0.01, material = m }\n");
  REQUIRE(r.code == 1);
  REQUIRE_THAT(r.out, Catch::Contains("script.lua:3: ball: unknown option 'radus' (accepted: pos, radius, material, vel, spin)"));
}

TEST_CASE("types, materials and ranges are checked", "[lua]") {
  Result r = run_script("local w = scree.world{ dt = 'fast' }\n");
  REQUIRE(r.code == 1);
  REQUIRE_THAT(r.out, Catch::Contains("script.lua:1: world: dt must be a number or \"auto\" (got \"fast\")"));
  r = run_script(std::string(kHead) + "w:ball{ pos = {0, 0, 1}, radius = 0.01, material = 'sand' }\n");
  REQUIRE_THAT(r.out, Catch::Contains("script.lua:3: ball: material: unknown material 'sand' (defined: rigid, rock)"));
  r = run_script("local w = scree.world{}\nw:material{ name = 'x', density = 1000, kn = 1e5, friction = -0.1 }\n");
  REQUIRE_THAT(r.out, Catch::Contains("script.lua:2: material: friction must be >= 0 (got -0.1)"));
  r = run_script("local w = scree.world{}\nw:material{ name = 'x', density = 0, kn = 1e5 }\n");
  REQUIRE_THAT(r.out, Catch::Contains("script.lua:2: material: density must be > 0 (got 0)"));
  r = run_script("local w = scree.world{}\nw:material{ name = 'x', density = 1000, kn = -5 }\n");
  REQUIRE_THAT(r.out, Catch::Contains("script.lua:2: material: kn must be > 0 (got -5)"));
  r = run_script(std::string(kHead) + "w:contact{ between = { m, m }, model = 'hooke' }\n");
  REQUIRE_THAT(r.out, Catch::Contains("script.lua:3: unknown contact model 'hooke' (registered: linear, hertz_mindlin, walton_braun)"));
  r = run_script(std::string(kHead) + "w:contact{ between = { m, m }, damping = { viscous = 1.5 } }\n");
  REQUIRE_THAT(r.out, Catch::Contains("script.lua:3: contact: damping viscous must be a critical-damping ratio in [0, 1] (got 1.5)"));
}

TEST_CASE("contact-model bad input is named with the script line", "[lua]") {
  const std::string head(kHead);
  // Poisson's ratio outside [0, 0.5)
  Result r = run_script(head + "w:material{ name = 'g', density = 2500, young = 1e9, poisson = 0.5 }\n");
  REQUIRE(r.code == 1);
  REQUIRE_THAT(r.out, Catch::Contains("script.lua:3: material: poisson must be < 0.5 (got 0.5)"));
  r = run_script(head + "w:material{ name = 'g', density = 2500, young = 1e9, poisson = -0.1 }\n");
  REQUIRE_THAT(r.out, Catch::Contains("script.lua:3: material: poisson must be >= 0 (got -0.1)"));
  // restitution outside (0, 1]
  r = run_script(head + "w:contact{ between = { m, m }, model = 'hertz_mindlin', restitution = 0 }\n");
  REQUIRE_THAT(r.out, Catch::Contains("script.lua:3: contact: restitution must be > 0 (got 0)"));
  r = run_script(head + "w:contact{ between = { m, m }, model = 'walton_braun', restitution = 1.2 }\n");
  REQUIRE_THAT(r.out, Catch::Contains("script.lua:3: contact: restitution must be <= 1 (got 1.2)"));
  // a parameter the model does not take is named, with the ones it takes
  r = run_script(head + "w:contact{ between = { m, m }, model = 'hertz_mindlin', kn = 1e5 }\n");
  REQUIRE_THAT(r.out, Catch::Contains(
                          "script.lua:3: contact: model 'hertz_mindlin' does not take kn (it takes: restitution, friction, termination, rolling)"));
  r = run_script(head + "w:contact{ between = { m, m }, model = 'linear', gamma = 0.3 }\n");
  REQUIRE_THAT(r.out, Catch::Contains("script.lua:3: contact: model 'linear' does not take gamma"));
  // the new options' values
  r = run_script(head + "w:contact{ between = { m, m }, model = 'walton_braun', gamma = 1.5 }\n");
  REQUIRE_THAT(r.out, Catch::Contains("script.lua:3: contact: gamma must be <= 1 (got 1.5)"));
  r = run_script(head + "w:contact{ between = { m, m }, model = 'hertz_mindlin', termination = 'zero' }\n");
  REQUIRE_THAT(r.out, Catch::Contains("script.lua:3: contact: termination must be \"overlap\" or \"force\" (got \"zero\")"));
  // a material property the model needs is missing: the pair, the model, the property and the
  // material are named at the run that needs them
  r = run_script(head +
                 "w:contact{ between = { m, 'rigid' }, model = 'hertz_mindlin' }\n"  // 3
                 "w:plane{ point = {0, 0, 0}, normal = {0, 0, 1} }\n"                // 4
                 "w:ball{ pos = {0, 0, 0.1}, radius = 0.01, material = m }\n"        // 5
                 "w:run{ steps = 1 }\n");                                            // 6
  REQUIRE(r.code == 1);
  REQUIRE_THAT(r.out, Catch::Contains("script.lua:6: contact rock-rigid uses model 'hertz_mindlin', which needs young of material 'rock'"));
  // and both options work when valid
  r = run_script(head +
                 "w:contact{ between = { m, m }, model = 'walton_braun', gamma = 0.5, restitution = 0.8 }\n"
                 "w:contact{ between = { m, 'rigid' }, termination = 'force', damping = { viscous = 0.3 } }\nprint('ok')\n");
  INFO(r.out);
  REQUIRE(r.code == 0);
}

TEST_CASE("a material used only by walls needs no parameters for pairs that never touch", "[lua]") {
  // Hertzian rock and steel (no kn): the pair table names no steel-steel or glass-steel entry, whose
  // default linear model would need kn; walls never touch walls, so the run starts
  const std::string head =
      "local w = scree.world{}\n"
      "local rock = w:material{ name = 'rock', density = 2650, young = 1e8, poisson = 0.25 }\n"
      "local steel = w:material{ name = 'steel', density = 7850, young = 2e11, poisson = 0.3 }\n"
      "local glass = w:material{ name = 'glass', density = 2500, kn = 1e7 }\n"
      "w:contact{ between = { rock, steel }, model = 'hertz_mindlin', restitution = 0.5 }\n";
  const std::string walls =
      "w:box{ min = {0, 0, 0}, max = {0.1, 0.1, 0.1}, material = steel, open = 'top' }\n"
      "w:mesh{ triangles = { { {0, 0, 0.05}, {0.1, 0, 0.05}, {0, 0.1, 0.05} } }, material = glass, contact = false }\n"
      "w:plane{ point = {0, 0, 0.2}, normal = {0, 0, 1}, material = glass }\n";
  // one ball: rock meets steel and glass (rock-glass is linear, from rock's missing kn: refused)
  Result r = run_script(head + walls + "w:ball{ pos = {0.05, 0.05, 0.05}, radius = 0.01, material = rock }\nw:run{ steps = 5 }\n");
  REQUIRE(r.code == 1);
  REQUIRE_THAT(r.out, Catch::Contains("script.lua:10: contact rock-glass uses model 'linear', which needs kn and ks"));
  // the glass plane gone (the virtual glass mesh touches nothing): steel-steel and glass-steel are never checked
  r = run_script(head +
                 "w:box{ min = {0, 0, 0}, max = {0.1, 0.1, 0.1}, material = steel, open = 'top' }\n"                                // 6
                 "w:mesh{ triangles = { { {0, 0, 0.05}, {0.1, 0, 0.05}, {0, 0.1, 0.05} } }, material = glass, contact = false }\n"  // 7
                 "w:ball{ pos = {0.05, 0.05, 0.05}, radius = 0.01, material = rock }\n"                                             // 8
                 "w:run{ steps = 5 }\nprint('ran', w.step)\n");
  INFO(r.out);
  REQUIRE(r.code == 0);
  REQUIRE_THAT(r.out, Catch::Contains("ran\t5"));
  // a second rock ball: the rock-rock pair (linear, no kn) can occur and is still refused at the start
  r = run_script(head +
                 "w:box{ min = {0, 0, 0}, max = {0.1, 0.1, 0.1}, material = steel, open = 'top' }\n"  // 6
                 "w:ball{ pos = {0.05, 0.05, 0.05}, radius = 0.01, material = rock }\n"               // 7
                 "w:ball{ pos = {0.02, 0.05, 0.05}, radius = 0.01, material = rock }\n"               // 8
                 "w:run{ steps = 5 }\n");                                                             // 9
  REQUIRE(r.code == 1);
  REQUIRE_THAT(r.out, Catch::Contains("script.lua:9: contact rock-rock uses model 'linear', which needs kn and ks (give material 'rock' kn"));
}

TEST_CASE("strict globals: an unset global or a new one is an error naming the line", "[lua]") {
  // a read of a name never set (a typo) and an assignment of a new global both stop the script
  Result r = run_script("local speed = 0.2\nlocal v = 2 * sped\n");
  REQUIRE(r.code == 1);
  REQUIRE_THAT(r.out, Catch::Contains("script.lua:2: global 'sped' is not defined (declare it with local;"));
  r = run_script("local w = scree.world{}\nn = 5\n");
  REQUIRE(r.code == 1);
  REQUIRE_THAT(r.out, Catch::Contains("script.lua:2: assignment to undeclared global 'n' (declare it with local, or make a global on purpose "
                                      "with rawset(_G, \"n\", value); scree.globals(\"loose\") or --loose-globals turns this check off)"));
  r = run_script("function helper() end\n");
  REQUIRE_THAT(r.out, Catch::Contains("script.lua:1: assignment to undeclared global 'helper'"));
  // the same inside a callback (with the callback's own report) and inside a required module
  r = run_script(std::string(kHead) +
                 "w:ball{ pos = {0, 0, 1}, radius = 0.01, material = m }\n"  // 3
                 "w:every(10, function(w)\n"                                 // 4
                 "  count = (count or 0) + 1\n"                              // 5
                 "end)\n"                                                    // 6
                 "w:run{ steps = 20 }\n");                                   // 7
  REQUIRE(r.code == 1);
  REQUIRE_THAT(r.out, Catch::Contains("script.lua:5: global 'count' is not defined"));
  REQUIRE_THAT(r.out, Catch::Contains("(in the callback registered at script.lua:4, at step 10)"));
  const auto d = temp_dir();
  std::ofstream(d / "strict_mod.lua") << "local M = {}\nfunction M.f() return missing_name end\nreturn M\n";
  r = run_script("local mod = require('strict_mod')\nmod.f()\n");
  REQUIRE(r.code == 1);
  REQUIRE_THAT(r.out, Catch::Contains("strict_mod.lua:2: global 'missing_name' is not defined"));
  // locals, the libraries, scree and globals made on purpose are unaffected
  r = run_script(
      "local x = 1\nlocal function f() return x + math.pi end\nrawset(_G, 'shared', 2)\nshared = shared + f()\n"
      "print(string.format('%.4f', shared), type(scree.world), scree.globals())\n");
  INFO(r.out);
  REQUIRE(r.code == 0);
  REQUIRE_THAT(r.out, Catch::Contains("6.1416\tfunction\tstrict"));
}

TEST_CASE("strict globals can be turned off by the script or on the command line", "[lua]") {
  Result r = run_script("print(scree.globals('loose'))\nn = 5\nprint(n, undefined, scree.globals())\nscree.globals('strict')\nq = 1\n");
  REQUIRE(r.code == 1);
  REQUIRE_THAT(r.out, Catch::Contains("strict\n5\tnil\tloose\n"));
  REQUIRE_THAT(r.out, Catch::Contains("script.lua:5: assignment to undeclared global 'q'"));
  r = run_script("n = 5\nprint(n, undefined, scree.globals())\n", "--loose-globals");
  INFO(r.out);
  REQUIRE(r.code == 0);
  REQUIRE_THAT(r.out, Catch::Contains("5\tnil\tloose"));
  r = run_script("scree.globals('lax')\n");
  REQUIRE_THAT(r.out, Catch::Contains("script.lua:1: globals: expected \"strict\" or \"loose\" (got \"lax\")"));
}

TEST_CASE("a region too small for the count is a clear error", "[lua]") {
  const Result r =
      run_script(std::string(kHead) + "w:generate{ region = { min = {0,0,0}, max = {0.05,0.05,0.05} }, material = m, radius = 0.01, count = 100 }\n");
  REQUIRE(r.code == 1);
  REQUIRE_THAT(r.out, Catch::Contains("script.lua:3: generate: the region is too small"));
}

TEST_CASE("an error inside a callback names its line and the step", "[lua]") {
  const Result r = run_script(std::string(kHead) +
                              "w:ball{ pos = {0, 0, 1}, radius = 0.01, material = m }\n"  // 3
                              "w:every(10, function(w)\n"                                 // 4
                              "  if w.step >= 30 then error('boom') end\n"                // 5
                              "end)\n"                                                    // 6
                              "w:run{ steps = 100 }\n");                                  // 7
  REQUIRE(r.code == 1);
  REQUIRE_THAT(r.out, Catch::Contains("script.lua:5: boom (in the callback registered at script.lua:4, at step 30)"));
}

TEST_CASE("a deleted ball is named when used", "[lua]") {
  const Result r = run_script(std::string(kHead) +
                              "local b = w:ball{ pos = {0, 0, 1}, radius = 0.01, material = m }\n"
                              "w:delete(b)\nw:run{ steps = 5 }\nprint(b.pos)\n");
  REQUIRE(r.code == 1);
  REQUIRE_THAT(r.out, Catch::Contains("script.lua:6: ball 1 was deleted at step 0"));
}

TEST_CASE("the run file stays readable after a failing script", "[lua][io]") {
  const Result r = run_script(std::string(kHead) +
                              "local b = w:ball{ pos = {0, 0, 1}, radius = 0.01, material = m }\n"
                              "local log = w:series('fall')\n"
                              "w:every(10, function(w) log:row{ t = w.time, z = b.pos.z } end)\n"
                              "w:run{ steps = 200 }\n"
                              "w:frame()\n"
                              "error('stop here')\n");
  REQUIRE(r.code == 1);
  REQUIRE_THAT(r.out, Catch::Contains("script.lua:8: stop here"));
  const fs::path h5 = temp_dir() / "out" / "script.h5";
  REQUIRE(fs::exists(h5));
  const Result d = run_cmd("h5dump -d /series/fall/z " + h5.string());
  REQUIRE(d.code == 0);
  REQUIRE_THAT(d.out, Catch::Contains("DATASPACE  SIMPLE { ( 20 ) / ( H5S_UNLIMITED ) }"));
  const Result meta = run_cmd("h5dump -a /meta/script " + h5.string());
  REQUIRE_THAT(meta.out, Catch::Contains("stop here"));
  const Result frame = run_cmd("h5dump -H -d /frames/0/pos " + h5.string());
  REQUIRE(frame.code == 0);
}

TEST_CASE("--set values reach scree.args with their types", "[lua]") {
  const Result r = run_script("print(scree.args.n + 1, scree.args.name, scree.args.flag == true)\n", "--set n=41 --set name=bed --set flag=true");
  REQUIRE(r.code == 0);
  REQUIRE_THAT(r.out, Catch::Contains("42\tbed\ttrue"));
}

TEST_CASE("vec3 values behave like vectors", "[lua]") {
  const Result r = run_script(
      "local v = scree.vec3(1, 2, 3)\nlocal u = v + {1, 1, 1}\n"
      "assert(u.x == 2 and u[3] == 4 and (2 * v).y == 4 and (v / 2).z == 1.5 and (-v).x == -1)\n"
      "assert(math.abs(scree.vec3(3, 4, 0):norm() - 5) < 1e-15 and v:dot(v) == 14)\n"
      "assert(scree.vec3(1,0,0):cross({0,1,0}) == scree.vec3(0,0,1))\nprint(tostring(v))\n");
  REQUIRE(r.code == 0);
  REQUIRE_THAT(r.out, Catch::Contains("vec3(1, 2, 3)"));
}

TEST_CASE("w:critical_dt names the dashpot's share of the step; removing it lengthens the step by that factor", "[lua]") {
  // a viscous ratio zeta shortens the spring's stable step by sqrt(1 + zeta^2) - zeta (0.5207
  // at 0.7): a settle's dashpots switched off make the same ball and stiffness 1.92x faster
  const Result r = run_script(
      "local w = scree.world{}\nlocal m = w:material{ name = 'rock', density = 1523, kn = 1e6, ks = 1e6 }\n"
      "for i = 1, 3 do w:ball{ pos = {0.02 * i, 0, 0.05}, radius = 0.005, material = m } end\n"
      "w:contact{ between = { 'rock', 'rock' }, model = 'linear', damping = { viscous = 0.7 } }\n"
      "local dt1, a = w:critical_dt()\n"
      "w:contact{ between = { 'rock', 'rock' }, model = 'linear' }\n"
      "local dt2, b = w:critical_dt()\n"
      "local f = math.sqrt(1 + 0.49) - 0.7\n"
      "assert(math.abs(a.dashpot - f) < 1e-12 and b.dashpot == 1, a.dashpot .. ' ' .. b.dashpot)\n"
      "assert(a.ball == b.ball and a.stiffness == b.stiffness and a.mode == b.mode)\n"
      "assert(math.abs(dt2 / dt1 - 1 / f) < 1e-12, dt2 / dt1)\nprint('ok')\n");
  INFO(r.out);
  REQUIRE(r.code == 0);
  REQUIRE_THAT(r.out, Catch::Contains("ok"));
}

TEST_CASE("w:material leaves what is not given at the engine's defaults", "[lua]") {
  const Result r = run_script(
      "local w = scree.world{}\nlocal m = w:material{ name = 'rock', density = 2650, kn = 1e6 }\n"
      "assert(m.friction == 0.5 and m.local_damping == 0 and m.ks == 1e6 and m.young ~= m.young)\n"
      "local g = w:material{ name = 'glass', density = 2500, young = 5e10, poisson = 0.2 }\n"
      "assert(g.kn == 0 and g.ks == 0 and g.friction == 0.5)\nprint('ok')\n");
  INFO(r.out);
  REQUIRE(r.code == 0);
  REQUIRE_THAT(r.out, Catch::Contains("ok"));
}

TEST_CASE("ball writes: the Lua-writable fields, radius with its mass, clump members refused", "[lua]") {
  const Result r = run_script(std::string(kHead) +
                              "local b = w:ball{ pos = {0, 0, 1}, radius = 0.01, material = m }\n"  // 3
                              "local m0 = b.mass\nb.radius = 0.02\nb.pos = {1, 2, 3}\nb.vel = {0, 0, 1}\nb.spin = {0, 1, 0}\n"
                              "assert(b.mass / m0 == 8 and b.pos.y == 2 and b.vel.z == 1 and b.spin.y == 1)\n"  // 9
                              "print(pcall(function() b.mass = 1 end))\n"
                              "print(pcall(function() b.radius = -1 end))\n"
                              "local t = w:clump_template{ name = 'pair', spheres = { {0, 0, 0, 0.01}, {0.012, 0, 0, 0.01} } }\n"
                              "w:clump{ template = t, material = m, pos = {0, 1, 0} }\n"
                              "local mem = w:balls{ clumped = true }[1]\n"
                              "print(pcall(function() mem.radius = 0.5 end))\n");  // 15
  INFO(r.out);
  REQUIRE(r.code == 0);
  REQUIRE_THAT(r.out, Catch::Contains("script.lua:10: ball field 'mass' cannot be set (settable: pos, vel, spin, radius)"));
  REQUIRE_THAT(r.out, Catch::Contains("script.lua:11: ball.radius must be a number > 0 (got -1)"));
  REQUIRE_THAT(r.out, Catch::Contains("script.lua:15: ball 2 is a member of clump 1: set the clump's pos, vel, spin or orientation instead"));
}

// the dashpot's work is summed with half-step velocities: first order in omega dt (0.06 here)
TEST_CASE("ball fields read and write as properties; energy balance from Lua", "[lua]") {
  const Result r = run_script(std::string(kHead) +
                              "w.safety = 0.1\nw:contact{ between = { m, 'rigid' }, damping = { viscous = 0.5 } }\n"
                              "w:plane{ point = {0, 0, 0}, normal = {0, 0, 1} }\n"
                              "local b = w:ball{ pos = {0, 0, 0.05}, radius = 0.01, material = m }\n"
                              "b.vel = {1, 0, 0}\nassert(b.vel.x == 1 and b.material == 'rock' and b.id == 1)\n"
                              "local e0 = w:energy()\nw:run{ time = 0.5 }\nlocal e = w:energy()\n"
                              "assert(e.friction > 0 and e.damping > 0)\n"
                              "assert(math.abs(e.total - e0.total) < 5e-2 * (e.friction + e.damping), e.total .. ' ' .. e0.total)\n"
                              "assert(b.pos.z < 0.0101 and w.contacts == 1)\nprint('ok', b.mass)\n");
  INFO(r.out);
  REQUIRE(r.code == 0);
  REQUIRE_THAT(r.out, Catch::Contains("ok"));
}

TEST_CASE("w:memory: what a scene does not use holds nothing; the parts add up to the total", "[lua]") {
  const Result r = run_script(std::string(kHead) +
                              "w:box{ min = {0, 0, 0}, max = {0.2, 0.2, 1}, material = m, open = 'top' }\n"
                              "local n = 0\n"
                              "for i = 0, 9 do for j = 0, 9 do for k = 0, 19 do\n"
                              "  w:ball{ pos = {0.01 + 0.02 * i, 0.01 + 0.02 * j, 0.01 + 0.021 * k}, radius = 0.01, material = m }\n"
                              "  n = n + 1\nend end end\n"
                              "w:run{ time = 0.05 }\n"
                              "local mem = w:memory()\n"
                              "for _, k in ipairs{ 'clumps', 'bonds', 'meshes', 'mesh_contacts', 'body_walls', 'damping' } do\n"
                              "  assert(mem[k] == 0, k .. ' ' .. mem[k])\nend\n"
                              "local sum = 0\n"
                              "for k, v in pairs(mem) do if k ~= 'total' and k ~= 'process' and k ~= 'process_peak' then sum = sum + v end end\n"
                              "assert(sum == mem.total, sum .. ' ' .. mem.total)\n"
                              "assert(mem.balls >= 196 * n and mem.balls < 2 * 196 * n, mem.balls)\n"
                              "assert(mem.pairs > 0 and mem.planes > 0 and mem.grid > 0)\n"
                              "assert(mem.process_peak >= mem.process and mem.process > mem.total)\n"
                              "print('ok', n, w.pairs, mem.pairs_previous)\n");
  INFO(r.out);
  REQUIRE(r.code == 0);
  REQUIRE_THAT(r.out, Catch::Contains("ok\t2000"));
}

TEST_CASE("scree help documents every call from the schema; docs/lua-api.md matches it", "[lua]") {
  const Result h = run_cmd(std::string(SCREE_BINARY) + " help ball");
  REQUIRE(h.code == 0);
  REQUIRE_THAT(h.out, Catch::Contains("radius (number, required) > 0"));
  const Result md = run_cmd(std::string(SCREE_BINARY) + " help --markdown");
  std::ifstream f(std::string(SCREE_SOURCE_DIR) + "/docs/lua-api.md");
  std::stringstream ss;
  ss << f.rdbuf();
  // regenerate with: build/scree help --markdown > docs/lua-api.md
  REQUIRE(md.out == ss.str());
}

TEST_CASE("mesh, body, cable and measure bad input names the script line", "[lua]") {
  const std::string head(kHead);
  const std::string box =  // a closed unit cube as triangles, line 3
      "local c = { {0,0,0},{1,0,0},{1,1,0},{0,1,0},{0,0,1},{1,0,1},{1,1,1},{0,1,1} }\n"
      "local function q(a, b, cc, d) return { c[a], c[b], c[cc] }, { c[a], c[cc], c[d] } end\n"
      "local t = {}\n"
      "for _, f in ipairs({ {1,4,3,2}, {5,6,7,8}, {1,2,6,5}, {2,3,7,6}, {3,4,8,7}, {4,1,5,8} }) do\n"
      "  local x, y = q(f[1], f[2], f[3], f[4]); t[#t + 1] = x; t[#t + 1] = y\n"
      "end\n";  // lines 3-8
  // STL files: missing, empty, truncated
  Result r = run_script(head + "w:mesh{ file = 'nope.stl' }\n");
  REQUIRE(r.code == 1);
  REQUIRE_THAT(r.out, Catch::Contains("script.lua:3: ") && Catch::Contains("nope.stl") && Catch::Contains("cannot open"));
  {
    const fs::path d = temp_dir();
    std::ofstream(d / "empty.stl").close();
    std::ofstream bin(d / "short.stl", std::ios::binary);
    const std::string header(80, ' ');
    bin.write(header.data(), 80);
    const std::uint32_t n = 12;
    bin.write(reinterpret_cast<const char*>(&n), 4);
    bin.write(header.data(), 50);  // one facet of twelve
  }
  r = run_script(head + "w:mesh{ file = 'empty.stl' }\n");
  REQUIRE_THAT(r.out, Catch::Contains("script.lua:3: ") && Catch::Contains("empty.stl") && Catch::Contains("empty"));
  r = run_script(head + "w:mesh{ file = 'short.stl' }\n");
  REQUIRE_THAT(r.out, Catch::Contains("script.lua:3: ") && Catch::Contains("truncated") && Catch::Contains("12"));
  // neither or both sources; a bad corner
  r = run_script(head + "w:mesh{ material = m }\n");
  REQUIRE_THAT(r.out, Catch::Contains("script.lua:3: mesh: give file"));
  r = run_script(head + "w:mesh{ triangles = { { {0,0,0}, {1,0,0}, 'x' } } }\n");
  REQUIRE_THAT(r.out, Catch::Contains("script.lua:3: mesh: triangles[1][3] must be a vector"));
  // bodies: mass, inertia (not symmetric, not positive definite)
  r = run_script(head + box + "local s = w:mesh{ triangles = t }\nw:body{ walls = s, mass = 0, inertia = {{1,0,0},{0,1,0},{0,0,1}} }\n");
  REQUIRE_THAT(r.out, Catch::Contains("script.lua:10: body: mass must be > 0 (got 0)"));
  r = run_script(head + box + "local s = w:mesh{ triangles = t }\nw:body{ walls = s, mass = 1, inertia = {{1,0.5,0},{0,1,0},{0,0,1}} }\n");
  REQUIRE_THAT(r.out, Catch::Contains("script.lua:10: body: the inertia tensor is not symmetric: entry (1,2) = 0.5 but (2,1) = 0"));
  r = run_script(head + box + "local s = w:mesh{ triangles = t }\nw:body{ walls = s, mass = 1, inertia = {{1,0,0},{0,-1,0},{0,0,1}} }\n");
  REQUIRE_THAT(r.out, Catch::Contains("script.lua:10: body: the inertia tensor is not positive definite"));
  r = run_script(head + box + "local s = w:mesh{ triangles = t }\nw:body{ walls = s, mass = 1, inertia = {{1,0,0},{0,1,0}} }\n");
  REQUIRE_THAT(r.out, Catch::Contains("script.lua:10: body: inertia must be a 3x3 table"));
  r = run_script(head + box +
                 "local s = w:mesh{ triangles = t }\nw:body{ walls = s, mass = 1, inertia = {{1,0,0},{0,1,0},{0,0,1}}, lock = 'sideways' }\n");
  REQUIRE_THAT(r.out, Catch::Contains("script.lua:10: body: lock names degrees of freedom"));
  // a body from a closed mesh and a density works, and its mass is the cube's
  r = run_script(head + box + "local s = w:mesh{ triangles = t }\nlocal b = w:body{ walls = s, density = 500 }\nprint('mass', b.mass, b.pos.z)\n");
  REQUIRE(r.code == 0);
  REQUIRE_THAT(r.out, Catch::Contains("mass\t500.0\t0.5"));
  // a far hitch warns; a cable without a body is named
  r = run_script(head + box +
                 "local s = w:mesh{ triangles = t }\nlocal b = w:body{ walls = s, density = 500 }\n"
                 "w:cable{ body = b, hitch = { 100, 0, 0 }, anchor = { 200, 0, 0 }, stiffness = 1e4 }\n");
  REQUIRE(r.code == 0);
  REQUIRE_THAT(r.out, Catch::Contains("warning: cable 1: the hitch point is") && Catch::Contains("in metres"));
  r = run_script(head + "w:cable{ body = m, hitch = {0,0,0}, anchor = {1,0,0}, stiffness = 1e4 }\n");
  REQUIRE_THAT(r.out, Catch::Contains("script.lua:3: cable: body must be a body from w:body"));
  // an open mesh given to measure: the open edges are counted
  r = run_script(head + box + "t[#t] = nil; t[#t] = nil\nlocal s = w:mesh{ triangles = t }\nw:measure{ mesh = s }\n");
  REQUIRE(r.code == 1);
  REQUIRE_THAT(r.out, Catch::Contains("script.lua:11: measure: mesh 'triangles'") && Catch::Contains("4 open edges"));
}

TEST_CASE("clump templates and clumps from Lua", "[lua]") {
  const std::string head(kHead);
  Result r = run_script(head +
                        "local t = w:clump_template{ name = 'pair', spheres = { {0,0,0,0.01}, {0.01,0,0,0.01} } }\n"
                        "local c = w:clump{ template = 'pair', pos = {0, 0, 1}, material = m, orientation = 'random' }\n"
                        "w:run{ steps = 100 }\n"
                        "print(string.format('clump %.4e %.4e %d %s %.4f', t.volume, c.mass, c.count, c.template, c.vel.z / (-9.81 * w.time)))\n");
  REQUIRE(r.code == 0);
  // V = (9/4) pi R^3 for d = R (VALIDATION §7), m = 2650 V, and the clump falls at g
  REQUIRE_THAT(r.out, Catch::Contains("clump 7.0686e-06 1.8732e-02 2 pair 1.0000"));
  r = run_script(head + "w:clump_template{ name = 'x', spheres = { {0,0,0,0.01}, {0.01,0,0,0} } }\n");
  REQUIRE_THAT(r.out, Catch::Contains("script.lua:3: clump template: sphere 2 has radius 0 (must be > 0)"));
  r = run_script(head + "w:clump_template{ name = 'x', spheres = {} }\n");
  REQUIRE_THAT(r.out, Catch::Contains("script.lua:3: clump_template: spheres is empty"));
  r = run_script(head + "w:clump{ template = 'nope', pos = {0,0,0}, material = m }\n");
  REQUIRE_THAT(r.out, Catch::Contains("script.lua:3: clump: unknown template 'nope' (defined: none)"));
  r = run_script(head +
                 "w:clump_template{ name = 'p', spheres = { {0,0,0,0.01} } }\n"
                 "local c = w:clump{ template = 'p', pos = {0,0,0}, material = m }\n"
                 "w:delete(w:balls()[1])\n");
  REQUIRE_THAT(r.out, Catch::Contains("script.lua:5: ball 1 is a member of clump 1: delete the clump instead"));
}

TEST_CASE("generate from sieve data reports its distribution", "[lua]") {
  const std::string head(kHead);
  Result r = run_script(head +
                        "local g = w:generate{ region = { min = {0,0,0}, max = {1,1,1} }, material = m, count = 2000,\n"
                        "                      psd = { {0.004, 0}, {0.008, 0.5}, {0.012, 1} } }\n"
                        "print(#g, #g.psd, g.psd[2][1], g.psd[2][2], g.psd_error < 0.05)\n");
  REQUIRE(r.code == 0);
  REQUIRE_THAT(r.out, Catch::Contains("2000\t3\t0.008\t0.5\ttrue"));
  REQUIRE_THAT(r.out, Catch::Contains("passing by number, produced/target at each size"));
  r = run_script(head +
                 "w:generate{ region = { min = {0,0,0}, max = {1,1,1} }, material = m, count = 10,\n"
                 "            psd = { {0.004, 0}, {0.003, 1} } }\n");
  REQUIRE_THAT(r.out, Catch::Contains("script.lua:3: psd: sizes must increase: point 2 (0.003) follows 0.004"));
  r = run_script(head +
                 "w:generate{ region = { min = {0,0,0}, max = {1,1,1} }, material = m, count = 10, radius = 0.01,\n"
                 "            psd = { {0.004, 0}, {0.008, 1} } }\n");
  REQUIRE_THAT(r.out, Catch::Contains("script.lua:3: generate: give exactly one of radius and psd"));
}

TEST_CASE("checkpoint and restore from Lua", "[lua][io]") {
  const std::string head(kHead);
  Result r = run_script(head +
                        "w:box{ min = {0,0,0}, max = {0.1,0.1,1}, open = 'top' }\n"
                        "w:generate{ region = { min = {0,0,0}, max = {0.1,0.1,0.1} }, material = m, radius = 0.005, count = 100 }\n"
                        "w:run{ steps = 200 }\n"
                        "local path = w:checkpoint('bed.h5')\n"
                        "w:run{ steps = 200 }\n"
                        "local w2 = scree.restore('bed.h5')\n"
                        "w2:run{ steps = 200 }\n"
                        "local a, b = w:balls()[7].pos, w2:balls()[7].pos\n"
                        "print('same', a == b, w2.step, path)\n");
  REQUIRE(r.code == 0);
  REQUIRE_THAT(r.out, Catch::Contains("same\ttrue\t400\tout/bed.h5"));
  r = run_script(head + "local w2 = scree.restore('missing.h5')\n");
  REQUIRE_THAT(r.out, Catch::Contains("script.lua:3: checkpoint 'out/missing.h5': no such file"));
}

TEST_CASE("groups: filters, count, mass, set_material, delete", "[lua]") {
  const std::string head(kHead);
  const Result r = run_script(head +
                              "local heavy = w:material{ name = 'heavy', density = 5300, kn = 1e6 }\n"
                              "local g = w:generate{ region = { min = {0,0,0}, max = {1,1,1} }, material = m, radius = 0.01, count = 400 }\n"
                              "local low = w:balls{ region = { min = {0,0,0}, max = {1,1,0.5} } }\n"
                              "local n_low = #low\n"
                              "for _, b in ipairs(low) do assert(b.pos.z <= 0.5) end\n"
                              "local m1 = low:mass()\n"
                              "low:set_material(heavy)\n"
                              "print('ratio', string.format('%.6f', low:mass() / m1), #w:balls{ material = heavy } == n_low)\n"
                              "local s = w:balls{ sphere = { center = {0.5,0.5,0.5}, radius = 0.3 } }\n"
                              "for _, b in ipairs(s) do assert((b.pos - scree.vec3(0.5,0.5,0.5)):norm() <= 0.3) end\n"
                              "g:delete()\n"
                              "w:run{ steps = 1 }\n"
                              "print('left', w.ball_count, #w:balls{ clumped = true })\n");
  REQUIRE(r.code == 0);
  REQUIRE_THAT(r.out, Catch::Contains("ratio\t2.000000\ttrue"));
  REQUIRE_THAT(r.out, Catch::Contains("left\t0\t0"));
}

TEST_CASE("the four rock shapes, generated as a mix by number fraction", "[lua]") {
  const std::string head(kHead);
  Result r = run_script(head +
                        "local shapes = w:rock_shapes()\n"
                        "local g = w:generate{ region = { min = {0,0,0}, max = {1,1,1} }, material = m, count = 2000,\n"
                        "  psd = { {0.01, 0}, {0.02, 1} },\n"
                        "  shapes = { {shapes.elongated, 0.35}, {'pyramid', 0.25}, {'flat', 0.15}, {'round', 0.25} } }\n"
                        "local n = {}\n"
                        "for _, c in ipairs(g.clumps) do n[c.template] = (n[c.template] or 0) + 1 end\n"
                        "print(string.format('mix %d %.2f %.2f %.2f %.2f %.3f', #g.clumps, n.elongated / 2000, n.pyramid / 2000,\n"
                        "  n.flat / 2000, n.round / 2000, shapes.round.bound))\n"
                        "local members = 0\n"
                        "for _, c in ipairs(g.clumps) do if c.template == 'flat' then members = members + c.count end end\n"
                        "print('flat members', #w:balls{ template = 'flat' } == members)\n"
                        "w:run{ steps = 10 }\n");
  REQUIRE(r.code == 0);
  // number fractions within sampling error (sigma = sqrt(p(1-p)/2000) <= 0.011): printed to 0.01
  REQUIRE_THAT(r.out, Catch::Matches("(.|\\n)*mix 2000 0\\.3[3-7] 0\\.2[3-7] 0\\.1[3-7] 0\\.2[3-7] 0\\.500(.|\\n)*"));
  REQUIRE_THAT(r.out, Catch::Contains("flat members\ttrue"));
  r = run_script(head +
                 "local s = w:rock_shapes()\n"
                 "w:generate{ region = { min = {0,0,0}, max = {1,1,1} }, material = m, count = 10, radius = 0.01,\n"
                 "  shapes = { {s.flat, 0.5}, {s.round, 0.4} } }\n");
  REQUIRE_THAT(r.out, Catch::Contains("script.lua:4: generate: shape fractions must sum to 1 (they sum to 0.9)"));
}

TEST_CASE("a clump template filled from a mesh or an STL file", "[lua]") {
  const std::string head(kHead);
  const std::string cube =
      "local c = { {0,0,0},{1,0,0},{1,1,0},{0,1,0},{0,0,1},{1,0,1},{1,1,1},{0,1,1} }\n"
      "local tris = {}\n"
      "for _, f in ipairs({ {1,4,3,2}, {5,6,7,8}, {1,2,6,5}, {2,3,7,6}, {3,4,8,7}, {4,1,5,8} }) do\n"
      "  tris[#tris+1] = { c[f[1]], c[f[2]], c[f[3]] }; tris[#tris+1] = { c[f[1]], c[f[3]], c[f[4]] }\n"
      "end\n";  // lines 3-7
  Result r = run_script(head + cube +
                        "local shape = w:mesh{ triangles = tris, contact = false, scale = 0.02 }\n"
                        "local t = w:clump_template{ name = 'cube', fill = { mesh = shape, count = 9 } }\n"
                        "print('filled', t.count, t.volume < 8e-6, t.volume > 4e-6)\n"
                        "w:clump{ template = t, pos = {0, 0, 1}, material = m }\n");
  REQUIRE(r.code == 0);
  REQUIRE_THAT(r.out, Catch::Contains("filled\t9\ttrue\ttrue"));
  REQUIRE_THAT(r.out, Catch::Contains("9 spheres fill the shape; their union is"));
  r = run_script(head + "w:clump_template{ name = 'x', fill = { file = 'none.stl' } }\n");
  REQUIRE_THAT(r.out, Catch::Contains("script.lua:3: ") && Catch::Contains("none.stl"));
  r = run_script(head + "w:clump_template{ name = 'x' }\n");
  REQUIRE_THAT(r.out, Catch::Contains("script.lua:3: clump_template: give spheres"));
}

TEST_CASE("clump members: fields, groups and measured mass", "[lua]") {
  const std::string head(kHead);
  const std::string clumps =
      "local t = w:clump_template{ name = 'pair', spheres = { {0,0,0,0.01}, {0.01,0,0,0.01} } }\n"
      "local c = w:clump{ template = t, pos = {0.5, 0.5, 0.5}, material = m }\n";  // lines 3-4
  Result r = run_script(head + clumps + "w:balls()[1].vel = {1, 0, 0}\n");
  REQUIRE_THAT(r.out, Catch::Contains("script.lua:5: ball 1 is a member of clump 1: set the clump's"));
  r = run_script(head + clumps +
                 "w:ball{ pos = {0.1, 0.1, 0.1}, radius = 0.01, material = m }\n"
                 "w:balls():delete()\n");
  REQUIRE_THAT(r.out,
               Catch::Contains("script.lua:6: group:delete: ball 1 of the group is a member of clump 1") && Catch::Contains("nothing was changed"));
  // the members' masses add up to the clump's (the union), not to the two spheres
  r = run_script(head + clumps + "print(string.format('mass %.6f %.6f', w:balls():mass(), c.mass))\n");
  REQUIRE(r.code == 0);
  REQUIRE_THAT(r.out, Catch::Contains("mass 0.018732 0.018732"));  // 2650 x (9/4) pi R^3
  // another world's mesh is refused
  r = run_script(head +
                 "local w2 = scree.world{}\nlocal s = w2:mesh{ triangles = { { {0,0,0}, {1,0,0}, {0,1,0} } } }\n"
                 "w:body{ walls = s, mass = 1, inertia = {{1,0,0},{0,1,0},{0,0,1}} }\n");
  REQUIRE_THAT(r.out, Catch::Contains("script.lua:5: body: the mesh belongs to another world"));
}

TEST_CASE("deleting a clump removes its members", "[lua]") {
  const std::string head(kHead);
  const Result r = run_script(head +
                              "w:plane{ point = {0,0,0}, normal = {0,0,1} }\n"
                              "local t = w:clump_template{ name = 'pair', spheres = { {0,0,0,0.01}, {0.01,0,0,0.01} } }\n"
                              "local a = w:clump{ template = t, pos = {0, 0, 0.05}, material = m }\n"
                              "local b = w:clump{ template = t, pos = {0.1, 0, 0.05}, material = m }\n"
                              "w:run{ steps = 100 }\n"
                              "w:delete(a)\n"
                              "w:run{ steps = 100 }\n"
                              "print('left', w.ball_count, a.alive, b.alive, b.count, w:balls():mass() == b.mass)\n"
                              "local e = w:energy()\n"
                              "print('ke', e.kinetic > 0)\n"
                              "a.vel = {1, 0, 0}\n");
  REQUIRE_THAT(r.out, Catch::Contains("left\t2\tfalse\ttrue\t2\ttrue"));
  REQUIRE_THAT(r.out, Catch::Contains("ke\ttrue"));
  REQUIRE_THAT(r.out, Catch::Contains("script.lua:13: clump 1 was deleted"));
}

TEST_CASE("scenarios/lib/args.lua reads --set knobs: yes/no values both ways, checked numbers and choices", "[lua]") {
  const std::string head = std::string("package.path = '") + SCREE_SOURCE_DIR + "/scenarios/lib/?.lua;' .. package.path\n" +  // 1
                           "local args = require('args')\n";                                                                  // 2
  const std::string show =
      "print('flags', args.flag('a', true), args.flag('b', true), args.flag('c', true), args.flag('d', false), args.flag('e', false), "
      "args.flag('unset', true), args.flag('unset', 0))\n"
      "print('values', args.positive('speed', 0.2), args.number('seed', 7), args.choice('size', 'small', { 'tiny', 'small' }), "
      "args.get('cache', 'out'))\n";
  // false, 0 and no switch a knob off (the bucket scenario's `planar ~= 0` took false for on)
  Result r = run_script(head + show, "--set a=false --set b=0 --set c=NO --set d=yes --set e=1 --set speed=0.5 --set size=tiny");
  REQUIRE(r.code == 0);
  CHECK_THAT(r.out, Catch::Contains("flags\tfalse\tfalse\tfalse\ttrue\ttrue\ttrue\tfalse"));
  CHECK_THAT(r.out, Catch::Contains("values\t0.5\t7\ttiny\tout"));
  // a bad value stops the script at the line that read it, naming the knob, its value and what it takes
  r = run_script(head + "local planar = args.flag('planar', true)\n", "--set planar=maybe");
  CHECK(r.code == 1);
  CHECK_THAT(r.out, Catch::Contains("script.lua:3: --set planar=maybe: expected a yes/no value"));
  r = run_script(head + "local s = args.positive('speed', 0.2)\n", "--set speed=-1");
  CHECK_THAT(r.out, Catch::Contains("script.lua:3: --set speed=-1: expected a number > 0"));
  r = run_script(head + "local s = args.choice('size', 'small', { 'tiny', 'small' })\n", "--set size=huge");
  CHECK_THAT(r.out, Catch::Contains("script.lua:3: --set size=huge: expected one of tiny, small"));
  r = run_script(head + "\nargs.bad('kn', 'too soft')\n", "--set kn=10");
  CHECK_THAT(r.out, Catch::Contains("script.lua:4: --set kn=10: too soft"));
  // a script in a subfolder finds the lib/ folder one level up (scenarios/tutorial/ -> scenarios/lib/)
  const fs::path d = temp_dir() / "nested";
  fs::create_directories(d / "lib");
  fs::create_directories(d / "tutorial");
  std::ofstream(d / "lib" / "knob.lua") << "return { answer = 42 }\n";
  std::ofstream(d / "tutorial" / "lesson.lua") << "print('answer', require('knob').answer)\n";
  r = run_cmd("cd " + d.string() + " && " + SCREE_BINARY + " run tutorial/lesson.lua --quiet --out out");
  CHECK_THAT(r.out, Catch::Contains("answer\t42"));
  // every scenario reads its knobs through the module, none through scree.args directly
  for (const auto& e : fs::recursive_directory_iterator(fs::path(SCREE_SOURCE_DIR) / "scenarios")) {
    if (e.path().extension() != ".lua" || e.path().filename() == "args.lua") continue;
    std::ifstream in(e.path());
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    INFO(e.path().string());
    CHECK(text.find("scree.args") == std::string::npos);
  }
}

// a closed 0.2 x 0.2 x 0.1 m box mesh resting 1 mm above z = 0: seven lines of a script
const std::string kBoxMesh =
    "local box = w:mesh{ triangles = {\n"
    "  {{-0.1,-0.1,0},{0.1,0.1,0},{0.1,-0.1,0}}, {{-0.1,-0.1,0},{-0.1,0.1,0},{0.1,0.1,0}},\n"
    "  {{-0.1,-0.1,0.1},{0.1,-0.1,0.1},{0.1,0.1,0.1}}, {{-0.1,-0.1,0.1},{0.1,0.1,0.1},{-0.1,0.1,0.1}},\n"
    "  {{-0.1,-0.1,0},{0.1,-0.1,0},{0.1,-0.1,0.1}}, {{-0.1,-0.1,0},{0.1,-0.1,0.1},{-0.1,-0.1,0.1}},\n"
    "  {{-0.1,0.1,0},{0.1,0.1,0.1},{0.1,0.1,0}}, {{-0.1,0.1,0},{-0.1,0.1,0.1},{0.1,0.1,0.1}},\n"
    "  {{-0.1,-0.1,0},{-0.1,-0.1,0.1},{-0.1,0.1,0.1}}, {{-0.1,-0.1,0},{-0.1,0.1,0.1},{-0.1,0.1,0}},\n"
    "  {{0.1,-0.1,0},{0.1,0.1,0},{0.1,0.1,0.1}}, {{0.1,-0.1,0},{0.1,0.1,0.1},{0.1,-0.1,0.1}} }, pos = {0, 0, 0.001} }\n";

TEST_CASE("w:body_contact: a box body rests on a plane by its vertices; bad walls are named with the script line", "[lua]") {
  const Result r = run_script(
      "local w = scree.world{ gravity = {0, 0, -9.81} }\n"
      "local floor = w:plane{ point = {0, 0, 0}, normal = {0, 0, 1} }\n" +
      kBoxMesh +
      "local b = w:body{ walls = box, density = 1000 }\n"  // 10
      "local c = w:body_contact{ body = b, wall = floor, stiffness = 1e5, damping = 0.5, friction = 0.3 }\n"
      "w:run{ time = 0.5 }\n"
      "assert(c.touching == 4, c.touching)\n"
      "assert(math.abs(c.force.z / (b.mass * 9.81) - 1) < 1e-6, c.force.z)\n"
      "assert(math.abs(0.05 - b.pos.z - b.mass * 9.81 / 4e5) < 1e-8, b.pos.z)\n"
      "assert(c.id == 1 and c.stiffness == 1e5 and c.friction == 0.3 and math.abs(c.reach - 0.05 * math.sqrt(0.09)) < 1e-12)\n"
      "local _, info = w:critical_dt()\nassert(info.mode == 'wall' and info.body == 1, info.mode)\n"
      "print(pcall(function() w:body_contact{ body = b, wall = box, stiffness = 1e5 } end))\n"  // 19
      "print(pcall(function() w:body_contact{ body = b, wall = 3, stiffness = 1e5 } end))\n"
      "print(pcall(function() w:body_contact{ body = b, wall = floor, stiffness = -1 } end))\n"
      "print('ok')\n");
  INFO(r.out);
  REQUIRE(r.code == 0);
  REQUIRE_THAT(r.out, Catch::Contains("ok"));
  CHECK_THAT(r.out, Catch::Contains("script.lua:19: body_contact: mesh 'triangles' moves with body 1"));
  CHECK_THAT(r.out, Catch::Contains("script.lua:20: body_contact: wall must be a plane or a mesh (got 3)"));
  CHECK_THAT(r.out, Catch::Contains("script.lua:21: body_contact: stiffness"));
}

TEST_CASE("a restored world gives its bodies, cables, measures and body contacts back, and its callbacks go on on time", "[lua][io]") {
  const std::string make =
      "local w = scree.world{ gravity = {0, 0, -9.81}, dt = 1e-4 }\n"
      "local floor = w:plane{ point = {0, 0, 0}, normal = {0, 0, 1} }\n" +
      kBoxMesh +
      "local b = w:body{ walls = box, density = 1000 }\n"
      "w:cable{ body = b, hitch = {0.1, 0, 0.05}, anchor = {2, 0, 0.05}, stiffness = 1e4, speed = 0.1 }\n"
      "w:body_contact{ body = b, wall = floor, stiffness = 1e5, damping = 0.5, friction = 0.3 }\n"
      "w:measure{ mesh = box }\n"
      "local seen = {}\n"
      "local function watch(w) w:every({ time = 0.00123 }, function(w) seen[#seen + 1] = w.time end) end\n"
      "local function calls() local t = {} for i, x in ipairs(seen) do t[i] = string.format('%.17g', x) end return table.concat(t, ' ') end\n";
  // one run of 0.2 s, and the same stopped at 0.1 s, saved, restored and run on: every call's
  // time the same (restarted at the restore, the schedule's grid would move)
  const Result whole = run_script(make +
                                  "watch(w)\nw:run{ time = 0.2 }\n"
                                  "print(string.format('end %.17g %d %s', b.pos.x, #seen, calls()))\n");
  const Result halves = run_script(make +
                                   "watch(w)\nw:run{ time = 0.1 }\nw:checkpoint('half.h5')\n"
                                   "local w2 = scree.restore('half.h5')\n"
                                   "local bs, cs, ms, ks = w2:bodies(), w2:cables(), w2:measures(), w2:body_contacts()\n"
                                   "print('lists', #bs, #cs, #ms, #ks, bs[1].id, cs[1].speed, ms[1].volume > 0, ks[1].stiffness)\n"
                                   "watch(w2)\nw2:run{ time = 0.1 }\n"
                                   "print(string.format('end %.17g %d %s', bs[1].pos.x, #seen, calls()))\n");
  INFO(whole.out);
  INFO(halves.out);
  REQUIRE(whole.code == 0);
  REQUIRE(halves.code == 0);
  CHECK_THAT(halves.out, Catch::Contains("lists\t1\t1\t1\t1\t1\t0.1\ttrue\t100000.0"));
  const auto end_line = [](const std::string& s) { return s.substr(s.find("end ")); };
  CHECK(end_line(halves.out) == end_line(whole.out));
}

TEST_CASE("the progress line of a restored world gives the rate of the run's own steps", "[lua]") {
  // a world saved after 200 000 steps runs on, restored, at no more than 1 000 steps/s (each step
  // waits a millisecond of processor time): its log line must say so, whatever the saved count
  const auto d = scree::test::temp_dir("lua_progress");
  std::ofstream(d / "script.lua") << "local w = scree.world{ gravity = {0, 0, 0} }\n"
                                     "local m = w:material{ name = 'rock', density = 2650, kn = 1e6, ks = 1e6 }\n"
                                     "w:ball{ pos = {0, 0, 0.5}, radius = 0.01, material = m }\n"
                                     "w:run{ steps = 200000 }\n"
                                     "w:checkpoint('state.h5')\n"
                                     "local r = scree.restore('state.h5')\n"
                                     "r:every(1, function() local t = os.clock() while os.clock() - t < 1e-3 do end end)\n"
                                     "r:run{ steps = 1500 }\n";
  const Result r = run_cmd("cd " + d.string() + " && " + SCREE_BINARY + " run script.lua --out out");
  INFO(r.out);
  REQUIRE(r.code == 0);
  std::istringstream lines(r.out);
  std::string line;
  int seen = 0;
  while (std::getline(lines, line)) {
    const auto at = line.find(" steps/s");
    // the restored run's lines (a slow build may print one for the first run too)
    if (line.rfind("step ", 0) != 0 || at == std::string::npos || line.find("/1500)") == std::string::npos) continue;
    const auto from = line.rfind(' ', at - 1);
    const double rate = std::stod(line.substr(from + 1, at - from - 1));
    INFO(line);
    REQUIRE(rate > 0);
    REQUIRE(rate <= 1100);
    ++seen;
  }
  REQUIRE(seen >= 1);
}
