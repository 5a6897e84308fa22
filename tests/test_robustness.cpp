// Hostile but fair input: values that used to hang a run, pass a documented range or get a vague
// report are refused with the script line and the value, or work. The hangs run under `timeout`,
// so that a regression fails the test instead of stalling the suite.
#include <catch2/catch.hpp>

#include <hdf5.h>

#include <cmath>
#include <filesystem>
#include <string>

#include "engine/core/scheduler.hpp"
#include "engine/io/h5file.hpp"
#include "engine/state/materials.hpp"
#include "host.hpp"

namespace fs = std::filesystem;

namespace {

using Result = scree::test::CmdResult;
using scree::test::run_cmd;

const char* kTag = "robustness";

// write `text` to script.lua in the test folder and run it, stopped after a minute
Result run_script(const std::string& text, const std::string& extra = "") { return scree::test::run_script_in(kTag, text, extra, "timeout 60"); }

const char* kHead =
    "local w = scree.world{ dt = 1e-4, gravity = {0, 0, 0} }\n"                           // 1
    "local m = w:material{ name = 'rock', density = 2650, kn = 1e5, friction = 0.5 }\n";  // 2

}  // namespace

// ---------------------------------------------------------------- hangs

TEST_CASE("a time schedule is advanced past the current time, once per step at most", "[robustness]") {
  using scree::Scheduler;
  // the old catch-up loop could not move 1.0 by 1e-14 in reasonable time, nor at all by 1e-17
  for (const double interval : {1e-14, 1e-17, 1e-320}) {
    const double next = Scheduler::next_after(interval, interval, 1.0);
    INFO(interval);
    REQUIRE(next > 1.0);
    REQUIRE(next < 1.0 + 1e-12);  // due again at the next step of any time step above 1e-12 s
  }
  // ordinary intervals keep the times they always had: the sum of the intervals
  REQUIRE(Scheduler::next_after(0.25, 0.25, 0.6) == 0.75);
  REQUIRE(Scheduler::next_after(0.1, 0.1, 0.25) == 0.1 + 0.1 + 0.1);
}

TEST_CASE("w:every with an interval below the time step runs once per step and returns", "[robustness]") {
  Result r = run_script(std::string(kHead) +
                        "w:ball{ pos = {0, 0, 0}, radius = 0.01, material = m }\n"  // 3
                        "local n, k = 0, 0\n"
                        "w:every({ time = 1e-14 }, function() n = n + 1 end)\n"
                        "w:every({ time = 2.5e-4 }, function() k = k + 1 end)\n"
                        "w:run{ steps = 20 }\n"
                        "print('calls ' .. n .. ' ' .. k)\n");
  INFO(r.out);
  REQUIRE(r.code == 0);
  // every step; and 2.5 steps apart: steps 3, 5, 8, 10, 13, 15, 18, 20
  REQUIRE_THAT(r.out, Catch::Contains("calls 20 8"));
}

TEST_CASE("infinite stiffnesses are refused, naming the value", "[robustness]") {
  const std::string world = "local w = scree.world{}\n";
  Result r = run_script(world + "w:material{ name = 'x', density = 2650, kn = math.huge }\n");
  REQUIRE(r.code == 1);
  REQUIRE_THAT(r.out, Catch::Contains("script.lua:2: material: kn must be finite (got inf)"));
  r = run_script(world + "w:material{ name = 'x', density = 2650, kn = 1e6, ks = math.huge }\n");
  REQUIRE_THAT(r.out, Catch::Contains("script.lua:2: material: ks must be finite (got inf)"));
  r = run_script(world + "w:material{ name = 'x', density = 2650, young = math.huge, poisson = 0.3 }\n");
  REQUIRE_THAT(r.out, Catch::Contains("script.lua:2: material: young must be finite (got inf)"));
  r = run_script(std::string(kHead) + "m.kn = math.huge\n");
  REQUIRE_THAT(r.out, Catch::Contains("script.lua:3: material.kn must be finite (got inf)"));
  r = run_script(std::string(kHead) + "w:contact{ between = { m, m }, kn = math.huge }\n");
  REQUIRE_THAT(r.out, Catch::Contains("script.lua:3: contact: kn must be finite (got inf)"));
}

TEST_CASE("finite stiffnesses that leave no stable time step are refused, naming the value", "[robustness]") {
  Result r = run_script(std::string(kHead) + "w:contact{ between = { m, m }, model = 'walton_braun', restitution = 1e-300 }\n");
  REQUIRE(r.code == 1);
  REQUIRE_THAT(r.out, Catch::Contains("script.lua:3: contact: restitution = 1e-300 is too small: the unloading stiffness k2 = k1/e^2 overflows"));
  // two large finite stiffnesses in series stay finite (their product overflows)
  REQUIRE(scree::series(1e300, 1e300) == 5e299);
  REQUIRE(scree::series(1e6, 1e6) == 5e5);
  // finite values whose critical step still comes out 0 (the mass over the stiffness underflows):
  // refused at the run, automatic or fixed dt, instead of a run that never ends
  for (const char* dt : {"", "dt = 1e-4"}) {
    r = run_script(std::string("local w = scree.world{ ") + dt +
                   " }\n"
                   "local m = w:material{ name = 'rock', density = 2650, kn = 1e300 }\n"
                   "w:ball{ pos = {0, 0, 0}, radius = 1e-60, material = m }\n"
                   "w:run{ time = 0.01 }\n");  // 4
    INFO(r.out);
    REQUIRE(r.code == 1);
    REQUIRE_THAT(r.out, Catch::Contains("script.lua:4: the critical time step is 0 s, so no time step is stable: ball 1 (material 'rock', radius "
                                        "1e-60 m") &&
                            Catch::Contains("normal stiffness 5e+299 N/m"));
  }
}

TEST_CASE("w:run{ time } is capped as steps is", "[robustness]") {
  Result r = run_script(std::string(kHead) + "w:run{ time = 1e300 }\n");
  REQUIRE(r.code == 1);
  REQUIRE_THAT(r.out,
               Catch::Contains("script.lua:3: run: time = 1e+300 s is 1e+304 steps of dt = 0.0001 s, more than the 1e+15 steps a run may take"));
  r = run_script(std::string(kHead) + "w:run{ time = math.huge }\n");
  REQUIRE_THAT(r.out, Catch::Contains("script.lua:3: run: time must be finite (got inf)"));
  // a stiffness whose step is tiny but not 0: the run would take forever
  r = run_script(
      "local w = scree.world{}\n"
      "local m = w:material{ name = 'rock', density = 2650, kn = 1e300 }\n"
      "w:ball{ pos = {0, 0, 0}, radius = 0.01, material = m }\n"
      "w:run{ time = 0.01 }\n");
  REQUIRE(r.code == 1);
  REQUIRE_THAT(r.out, Catch::Contains("script.lua:4: run: time = 0.01 s is") && Catch::Contains("more than the 1e+15 steps a run may take"));
  // within the cap it runs
  r = run_script(std::string(kHead) + "w:ball{ pos = {0, 0, 0}, radius = 0.01, material = m }\nw:run{ time = 1e-3 }\nprint('step ' .. w.step)\n");
  INFO(r.out);
  REQUIRE(r.code == 0);
  REQUIRE_THAT(r.out, Catch::Contains("step 10"));
}

TEST_CASE("w.safety and w.dt take the values scree.world takes", "[robustness]") {
  Result r = run_script("local w = scree.world{ safety = 100 }\n");
  REQUIRE(r.code == 1);
  REQUIRE_THAT(r.out, Catch::Contains("script.lua:1: world: safety must be <= 2 (got 100)"));
  r = run_script("local w = scree.world{}\nw.safety = 100\n");
  REQUIRE(r.code == 1);
  REQUIRE_THAT(r.out, Catch::Contains("script.lua:2: safety must be <= 2 (got 100)"));
  r = run_script("local w = scree.world{}\nw.safety = 0\n");
  REQUIRE_THAT(r.out, Catch::Contains("script.lua:2: safety must be > 0 (got 0)"));
  r = run_script("local w = scree.world{}\nw.dt = math.huge\n");
  REQUIRE_THAT(r.out, Catch::Contains("script.lua:2: dt must be finite (got inf)"));
  r = run_script("local w = scree.world{}\nw.safety = 2\nw.dt = 1e-5\nprint(w.dt)\n");
  INFO(r.out);
  REQUIRE(r.code == 0);
}

TEST_CASE("w:every's step count is checked against its range before it is converted", "[robustness]") {
  Result r = run_script(std::string(kHead) + "w:every(2^63 - 2048, function() end)\n");
  REQUIRE(r.code == 1);
  REQUIRE_THAT(r.out, Catch::Contains("script.lua:3: every: the step interval must be an integer in [1, 1e+15] (got 9.22337e+18)"));
  r = run_script(std::string(kHead) + "w:every(1 << 62, function() end)\n");
  REQUIRE(r.code == 1);
  REQUIRE_THAT(r.out, Catch::Contains("script.lua:3: every: the step interval must be an integer in [1, 1e+15] (got 4611686018427387904)"));
  r = run_script(std::string(kHead) + "w:every(0.5, function() end)\n");
  REQUIRE_THAT(r.out, Catch::Contains("script.lua:3: every: the step interval must be an integer in [1, 1e+15] (got 0.5)"));
  // the largest count is taken, and never fires within a short run
  r = run_script(std::string(kHead) + "local n = 0\nw:every(1e15, function() n = n + 1 end)\nw:run{ steps = 5 }\nprint('calls ' .. n)\n");
  INFO(r.out);
  REQUIRE(r.code == 0);
  REQUIRE_THAT(r.out, Catch::Contains("calls 0"));
}

// ---------------------------------------------------------------- command-line numbers

TEST_CASE("command-line numbers are whole, in range and named when not", "[robustness]") {
  const fs::path d = scree::test::temp_dir(kTag);
  Result r = run_script("local w = scree.world{}\nprint('ran')\n", "--threads 4294967297");
  REQUIRE(r.code == 2);
  REQUIRE_THAT(r.out, Catch::Contains("scree: --threads must be an integer from 1 to 1024 (got '4294967297')"));
  REQUIRE_THAT(r.out, !Catch::Contains("ran"));
  r = run_script("print('ran')\n", "--threads 2x");
  REQUIRE_THAT(r.out, Catch::Contains("--threads must be an integer from 1 to 1024 (got '2x')"));
  r = run_script("print('ran')\n", "--threads 2");
  REQUIRE(r.code == 0);
  REQUIRE_THAT(r.out, Catch::Contains("ran"));
  // a directory is not a script
  fs::create_directories(d / "adir");
  r = run_cmd("cd " + d.string() + " && " + SCREE_BINARY + " run adir --quiet --out out");
  REQUIRE(r.code == 1);
  REQUIRE_THAT(r.out, Catch::Contains("scree: 'adir' is a directory, not a script"));
  // a run file with one frame
  r = run_script(std::string(kHead) + "w:ball{ pos = {0, 0, 0}, radius = 0.01, material = m }\nw:frame()\n");
  REQUIRE(r.code == 0);
  const std::string render = std::string(SCREE_BINARY) + " render " + (d / "out" / "script.h5").string() + " --out " + (d / "f.png").string();
  r = run_cmd(render + " --frame 4294967296");
  REQUIRE(r.code == 1);
  REQUIRE_THAT(r.out, Catch::Contains("scree render: --frame must be an integer from 0 to 2147483647 (got '4294967296')"));
  r = run_cmd(render + " --size 64x64garbage");
  REQUIRE(r.code == 1);
  REQUIRE_THAT(r.out, Catch::Contains("scree render: --size must be WIDTHxHEIGHT, each an integer from 16 to 16384 (got '64x64garbage')"));
  for (const char* bad : {"64", "x64", "64x", "-64x64", "64x+64", "64x99999999999999999999", "8x8"}) {
    r = run_cmd(render + " --size " + bad);
    INFO(bad);
    REQUIRE(r.code == 1);
    REQUIRE_THAT(r.out, Catch::Contains("--size must be WIDTHxHEIGHT"));
  }
  r = run_cmd(render + " --frame 0 --size 64x48");
  INFO(r.out);
  REQUIRE(r.code == 0);
}

// ---------------------------------------------------------------- messages that say what is wrong

TEST_CASE("an infinite radius or density is refused where it is given", "[robustness]") {
  Result r = run_script(std::string(kHead) + "w:ball{ pos = {0, 0, 0}, radius = math.huge, material = m }\n");
  REQUIRE(r.code == 1);
  REQUIRE_THAT(r.out, Catch::Contains("script.lua:3: ball: radius must be finite (got inf)"));
  r = run_script("local w = scree.world{}\nw:material{ name = 'x', density = math.huge, kn = 1e6 }\n");
  REQUIRE_THAT(r.out, Catch::Contains("script.lua:2: material: density must be finite (got inf)"));
  r = run_script(std::string(kHead) + "local b = w:ball{ pos = {0, 0, 0}, radius = 0.01, material = m }\nb.radius = math.huge\n");
  REQUIRE_THAT(r.out, Catch::Contains("script.lua:4: ball.radius must be finite (got inf)"));
  // a vector names its value
  r = run_script(std::string(kHead) + "w:ball{ pos = {0, 0, 0}, radius = 0.01, vel = {0, 0/0, 0}, material = m }\n");
  REQUIRE_THAT(r.out, Catch::Contains("script.lua:3: ball: vel must be finite (got {0, "));
}

TEST_CASE("a position out of bounds or a mass that overflows is named as such, not as non-finite", "[robustness]") {
  // finite, but the mass overflows
  Result r = run_script(std::string(kHead) + "w:ball{ pos = {0, 0, 0}, radius = 1e200, material = m }\n");
  REQUIRE(r.code == 1);
  REQUIRE_THAT(r.out, Catch::Contains("script.lua:3: ball: radius 1e+200 m and density 2650 kg/m^3 (material 'rock') give a mass of inf kg"));
  r = run_script(std::string(kHead) + "w:ball{ pos = {0, 0, 1e300}, radius = 0.01, material = m }\n");
  REQUIRE(r.code == 1);
  REQUIRE_THAT(r.out, Catch::Contains("script.lua:3: ball: pos (0, 0, 1e+300) is beyond 1e+09 m from the origin: each coordinate of a position "
                                      "must stay within 1e+09 m of it"));
  r = run_script(std::string(kHead) + "local b = w:ball{ pos = {0, 0, 0}, radius = 0.01, material = m }\nb.pos = {-1e12, 0, 0}\n");
  REQUIRE_THAT(r.out, Catch::Contains("script.lua:4: ball.pos (-1e+12, 0, 0) is beyond 1e+09 m from the origin"));
  // a ball that gets there stops the run, named with its state
  r = run_script(std::string(kHead) +
                 "w:ball{ pos = {0, 0, 9.99e8}, vel = {0, 0, 1e11}, radius = 0.01, material = m }\n"
                 "w:run{ steps = 10 }\n");  // 4
  REQUIRE(r.code == 1);
  REQUIRE_THAT(r.out, Catch::Contains("script.lua:4: step 1: ball 1 is beyond 1e+09 m from the origin (pos 0 0 1.009e+09, vel 0 0 1e+11"));
  REQUIRE_THAT(r.out, !Catch::Contains("non-finite"));
  // finite velocities whose squares overflow
  r = run_script(
      "local w = scree.world{ dt = 1e-250, gravity = {0, 0, 0} }\n"
      "local m = w:material{ name = 'rock', density = 2650, kn = 1e6 }\n"
      "w:ball{ pos = {0, 0, 0}, vel = {1e200, 0, 0}, radius = 0.01, material = m }\n"
      "w:run{ steps = 1 }\n");  // 4
  REQUIRE(r.code == 1);
  REQUIRE_THAT(r.out,
               Catch::Contains("script.lua:4: step 1: ball 1 moves so fast that the square of its velocity or spin overflows (pos 1e-50 0 0, vel "
                               "1e+200 0 0"));
}

// ---------------------------------------------------------------- damaged run files

TEST_CASE("scree render refuses a frame whose data do not match its checksum, naming the frame", "[robustness]") {
  const fs::path d = scree::test::temp_dir(kTag);
  Result r = run_script(std::string(kHead) +
                        "w:ball{ pos = {0, 0, 0}, radius = 0.01, material = m }\n"
                        "w:ball{ pos = {0.05, 0, 0}, radius = 0.02, material = m, vel = {0, 1, 0} }\n"
                        "w:frame()\nw:run{ steps = 5 }\nw:frame()\n");
  REQUIRE(r.code == 0);
  const std::string file = (d / "out" / "script.h5").string();
  CHECK_NOTHROW(scree::io::read_frame(file, 1));  // written with its checksum, read back whole
  {
    // one value changed on disk, as a bad sector or a careless edit would
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    REQUIRE(f >= 0);
    const hid_t ds = H5Dopen2(f, "/frames/1/radius", H5P_DEFAULT);
    REQUIRE(ds >= 0);
    double radius[2] = {0, 0};
    REQUIRE(H5Dread(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, radius) >= 0);
    radius[1] = 0.0201;
    REQUIRE(H5Dwrite(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, radius) >= 0);
    H5Dclose(ds);
    H5Fclose(f);
  }
  CHECK_THROWS_WITH(scree::io::read_frame(file, 1), Catch::Contains(file) && Catch::Contains("frame 1 is damaged"));
  const std::string render = std::string(SCREE_BINARY) + " render " + file + " --size 64x48 --out " + (d / "f.png").string();
  r = run_cmd(render + " --frame 1");
  INFO(r.out);
  CHECK(r.code == 1);
  CHECK_THAT(r.out, Catch::Contains("frame 1 is damaged: its data do not match the checksum written with them"));
  r = run_cmd(render + " --frame 0");
  CHECK(r.code == 0);
}

// ---------------------------------------------------------------- tunnelling and unstable steps

TEST_CASE("a ball too fast for the time step is stopped before it can pass through a wall", "[robustness]") {
  // 1000 m/s at a plane: about 17 radii per step of the automatic dt
  const std::string scene =
      "local m = w:material{ name = 'rock', density = 2650, kn = 1e5 }\n"  // 2
      "w:plane{ point = {0, 0, 0}, normal = {0, 0, 1} }\n"                 // 3
      "w:ball{ pos = {0, 0, 1}, vel = {0, 0, -1000}, radius = 0.01, material = m }\n"
      "w:run{ steps = 100 }\n";  // 5
  Result r = run_script("local w = scree.world{}\n" + scene);
  INFO(r.out);
  REQUIRE(r.code == 1);
  REQUIRE_THAT(r.out, Catch::Contains("script.lua:5: step 1: ball 1 moves at 1000 m/s") && Catch::Contains("(limit max_move = 0.5)") &&
                          Catch::Contains("could pass through a wall or another ball between two steps unseen") &&
                          Catch::Contains("Likely fix: a smaller time step"));
  // under g = 1e12 the same
  r = run_script(
      "local w = scree.world{ gravity = {0, 0, -1e12} }\n"
      "local m = w:material{ name = 'rock', density = 2650, kn = 1e5 }\n"
      "w:plane{ point = {0, 0, 0}, normal = {0, 0, 1} }\n"
      "w:ball{ pos = {0, 0, 0.011}, radius = 0.01, material = m }\n"
      "w:run{ steps = 100 }\n");
  REQUIRE(r.code == 1);
  REQUIRE_THAT(r.out, Catch::Contains("script.lua:5: step 1: ball 1 moves at"));
  // a ball in free flight may be allowed to
  r = run_script(
      "local w = scree.world{ max_move = 1000, gravity = {0, 0, 0} }\n"
      "local m = w:material{ name = 'rock', density = 2650, kn = 1e5 }\n"
      "w:ball{ pos = {0, 0, 1}, vel = {0, 0, -1000}, radius = 0.01, material = m }\n"
      "w:run{ steps = 10 }\nprint('ran')\n");
  CHECK(r.code == 0);
  CHECK_THAT(r.out, Catch::Contains("ran"));
  r = run_script("local w = scree.world{ max_move = 0 }\n");
  CHECK_THAT(r.out, Catch::Contains("script.lua:1: world: max_move must be > 0 (got 0)"));
}

TEST_CASE("a fixed dt above the stability limit stops the run before its first step, one ball or many", "[robustness]") {
  const std::string head =
      "local w = scree.world{}\n"
      "local m = w:material{ name = 'rock', density = 2650, kn = 1e5 }\n"
      "w:plane{ point = {0, 0, 0}, normal = {0, 0, 1} }\n";
  // one ball resting on a plane, dt = 10 x critical: it used to fly off to z = 21.8 m and exit 0
  Result r = run_script(head +
                        "w:ball{ pos = {0, 0, 0.0099}, radius = 0.01, material = m }\n"  // 4
                        "w.dt = 10 * w:critical_dt()\n"
                        "w:run{ steps = 1000 }\n");  // 6
  INFO(r.out);
  REQUIRE(r.code == 1);
  REQUIRE_THAT(r.out, Catch::Contains("script.lua:6: fixed dt = ") && Catch::Contains("is 10 x the critical step") &&
                          Catch::Contains("above the stability limit of 2 x: the run would diverge") && Catch::Contains("Likely fix: dt = \"auto\""));
  // a bed of 50 balls at 3 x
  r = run_script(head +
                 "w:generate{ region = { min = {0, 0, 0}, max = {0.1, 0.1, 0.1} }, material = m, radius = {0.005, 0.006}, count = 50 }\n"
                 "w.dt = 3 * w:critical_dt()\n"
                 "w:run{ steps = 1000 }\n");
  REQUIRE(r.code == 1);
  REQUIRE_THAT(r.out, Catch::Contains("script.lua:6: fixed dt = ") && Catch::Contains("is 3 x the critical step"));
  // below the limit it runs (with the warning it had)
  r = run_script(head +
                 "local b = w:ball{ pos = {0, 0, 0.0099}, radius = 0.01, material = m }\n"
                 "w.dt = 1.5 * w:critical_dt()\n"
                 "w:run{ steps = 1000 }\nprint('z ' .. b.pos.z)\n");
  CHECK(r.code == 0);
  CHECK_THAT(r.out, Catch::Contains("the run may diverge"));
}

TEST_CASE("w:checkpoint onto the run file's own name is refused and the run file keeps its frames", "[robustness]") {
  const fs::path d = scree::test::temp_dir(kTag);
  Result r = run_script(std::string(kHead) +
                        "w:ball{ pos = {0, 0, 0}, radius = 0.01, material = m }\n"
                        "w:frame()\n"
                        "w:checkpoint('script.h5')\n");  // 5: the output folder's script.h5 is this run's file
  INFO(r.out);
  REQUIRE(r.code == 1);
  REQUIRE_THAT(r.out, Catch::Contains("script.lua:5:") && Catch::Contains("script.h5") && Catch::Contains("so it is not overwritten"));
  CHECK(scree::io::count_frames((d / "out" / "script.h5").string()) == 1);
  CHECK_NOTHROW(scree::io::read_frame((d / "out" / "script.h5").string(), 0));
}
