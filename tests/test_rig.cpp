// The scree.rig module (lua/modules/rig.lua) as a script meets it: require works with no file
// beside the script, each reduction against a case worked by hand or computed here
// independently, bad input named at the script's line, and the virtual rig's round trip.
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "engine/core/types.hpp"
#include "host.hpp"

namespace {

namespace fs = std::filesystem;
using scree::Mat3;
using scree::Vec3;
using scree::test::CmdResult;

// a script in the rig test folder, with the module required on line 1
CmdResult run_rig(const std::string& body) { return scree::test::run_script_in("rig", "local rig = require('scree.rig')\n" + body); }

// the `name=value` pairs a script printed, one or more per line
std::map<std::string, double> values(const std::string& out) {
  std::map<std::string, double> v;
  std::istringstream s(out);
  for (std::string tok; s >> tok;) {
    const auto eq = tok.find('=');
    if (eq == std::string::npos || eq == 0) continue;
    try {
      v[tok.substr(0, eq)] = std::stod(tok.substr(eq + 1));
    } catch (const std::exception&) {
    }
  }
  return v;
}

double at(const std::map<std::string, double>& v, const std::string& k) {
  INFO("the script printed no " << k);
  REQUIRE(v.count(k) == 1);
  return v.at(k);
}

// eq. B.1.4 written out again here: delta L of the pulley assembly at shaft distance d
double delta_length(double d, double w, double r1, double r2) {
  const double a1 = std::asin((r2 - r1) / d), a2 = std::asin(2 * r1 / d);
  return 2 * d + 2 * std::hypot(d, w) + std::hypot(d * std::cos(a1), w) + d * std::cos(a2) + a1 * r2 + (M_PI - a1) * r1 + 2 * a2 * r1;
}

Mat3 rz_ry_rx(double pitch, double yaw, double roll) {
  const double k = M_PI / 180;
  return (Eigen::AngleAxisd(yaw * k, Vec3::UnitZ()) * Eigen::AngleAxisd(pitch * k, Vec3::UnitY()) * Eigen::AngleAxisd(roll * k, Vec3::UnitX()))
      .toRotationMatrix();
}

}  // namespace

TEST_CASE("rig: load cell, piston speed, drag speed and cable sensor against hand-worked values", "[rig]") {
  const CmdResult r = run_rig(
      "local function p(k, v) print(string.format('%s=%.17g', k, v)) end\n"
      "p('F', rig.load_cell(1.2))\n"                                               // 1.2e-3 / 2e-3 x 100 x 9.81
      "p('F2', rig.load_cell(1, { rated = 2.5e-3, capacity_kg = 50, g = 10 }))\n"  // 0.4 x 50 x 10
      "local L = rig.load_cell({ 0, 2 })\np('L1', L[1]) p('L2', L[2])\n"           // a list comes back
      "local v = rig.piston_speed({ 0, 0.04, 0.08, 0.14 }, { 5, 5.5, 5.7, 5.4 }, 0.004)\n"
      "for i = 1, 4 do p('v' .. i, v[i]) end\n"
      "p('V', rig.drag_speed(2, 6))\n"  // 6 (0.0686 x 2 + 0.0115)
      "p('V2', rig.drag_speed(1, 5, { slope = 0.1, intercept = 0 }))\n"
      "p('r', rig.cable_sensor(5))\n"  // half of 10 V on 2 m
      "p('r2', rig.cable_sensor(2, { range = 1, full_scale = 5 }))\n");
  INFO(r.out);
  REQUIRE(r.code == 0);
  const auto v = values(r.out);
  CHECK(at(v, "F") == Approx(588.6).epsilon(1e-14));
  CHECK(at(v, "F2") == Approx(200).epsilon(1e-14));
  CHECK(at(v, "L1") == 0);
  CHECK(at(v, "L2") == Approx(981).epsilon(1e-14));
  CHECK(at(v, "v2") == Approx(0.05).epsilon(1e-12));   // 0.004 x 0.5 / 0.04
  CHECK(at(v, "v3") == Approx(0.02).epsilon(1e-12));   // 0.004 x 0.2 / 0.04
  CHECK(at(v, "v4") == Approx(-0.02).epsilon(1e-12));  // 0.004 x -0.3 / 0.06
  CHECK(at(v, "v1") == at(v, "v2"));                   // the first sample takes the second's
  CHECK(at(v, "V") == Approx(0.8922).epsilon(1e-14));
  CHECK(at(v, "V2") == Approx(0.5).epsilon(1e-14));
  CHECK(at(v, "r") == Approx(1).epsilon(1e-15));
  CHECK(at(v, "r2") == Approx(0.4).epsilon(1e-15));
}

TEST_CASE("rig: c_v from the pulley geometry against closed forms and an independent delta L", "[rig]") {
  const CmdResult r = run_rig(
      "local function p(k, v) print(string.format('%s=%.17g', k, v)) end\n"
      // equal pulleys, no sideways step: alpha1 = 0, sin(alpha2) = 2 r / d = 1/2, c_v = 5 + cos(alpha2)
      "p('equal', rig.cable_speed_factor{ d12 = 0.16, pulley_width = 0, r1 = 0.04, r2 = 0.04 })\n"
      // no radii: six strands, four of them stepping w sideways: c_v = 3 + 3 d / sqrt(d^2 + w^2)
      "p('strands', rig.cable_speed_factor{ d12 = 0.1, pulley_width = 0.1, r1 = 0, r2 = 0 })\n"
      // a general geometry: at d12, over a stroke, and delta L itself
      "local g = { d12 = 0.3, pulley_width = 0.025, r1 = 0.04, r2 = 0.05 }\n"
      "p('at', rig.cable_speed_factor(g))\n"
      "p('length', rig.pulley_length(g))\n"
      "g.stroke = 0.4\nlocal cv, info = rig.cable_speed_factor(g)\n"
      "p('mean', cv) p('min', info.min) p('max', info.max) p('error', info.error)\n");
  INFO(r.out);
  REQUIRE(r.code == 0);
  const auto v = values(r.out);
  CHECK(at(v, "equal") == Approx(5 + std::sqrt(3.0) / 2).epsilon(1e-14));
  CHECK(at(v, "strands") == Approx(3 + 3 / std::sqrt(2.0)).epsilon(1e-14));
  const double d = 0.3, w = 0.025, r1 = 0.04, r2 = 0.05, h = 1e-5;
  CHECK(at(v, "length") == Approx(delta_length(d, w, r1, r2)).epsilon(1e-14));
  // the module differentiates delta L in closed form; here a central difference of the formula above
  CHECK(at(v, "at") == Approx((delta_length(d + h, w, r1, r2) - delta_length(d - h, w, r1, r2)) / (2 * h)).epsilon(1e-8));
  CHECK(at(v, "mean") == Approx((delta_length(d + 0.4, w, r1, r2) - delta_length(d, w, r1, r2)) / 0.4).epsilon(1e-13));
  // the mean lies between the least and greatest speed ratio, and the stated error is their spread
  CHECK(at(v, "min") < at(v, "mean"));
  CHECK(at(v, "mean") < at(v, "max"));
  CHECK(at(v, "error") == Approx(std::max(at(v, "max") / at(v, "mean") - 1, 1 - at(v, "min") / at(v, "mean"))).epsilon(1e-12));
}

TEST_CASE("rig: trilateration recovers a known point on either side of a tilted sensor plane", "[rig]") {
  // the sensors and the point in a frame of their own, then turned and moved to an arbitrary pose
  const Mat3 R = rz_ry_rx(23, -41, 67);
  const Vec3 o(0.3, -1.2, 2.5);
  const Vec3 p[3] = {o + R * Vec3(0, 0, 0), o + R * Vec3(2, 0, 0), o + R * Vec3(0.4, 3, 0)};
  const Vec3 below = o + R * Vec3(0.7, 1.1, -0.9), above = o + R * Vec3(0.7, 1.1, 0.9);
  // (p2 - p1) x (p3 - p1) is R z: side 1 is `above`
  std::ostringstream s;
  s.precision(17);
  auto lua_vec = [&](const Vec3& a) {
    std::ostringstream t;
    t.precision(17);
    t << "{" << a.x() << ", " << a.y() << ", " << a.z() << "}";
    return t.str();
  };
  // the three forms a point may take: a table, a vec3 and named fields
  s << "local p1, p2, p3 = " << lua_vec(p[0]) << ", scree.vec3(" << p[1].x() << ", " << p[1].y() << ", " << p[1].z() << "), { x = " << p[2].x()
    << ", y = " << p[2].y() << ", z = " << p[2].z() << " }\n";
  s << "local r = { " << (below - p[0]).norm() << ", " << (below - p[1]).norm() << ", " << (below - p[2]).norm() << " }\n";
  s << "local a = rig.trilaterate(p1, p2, p3, r[1], r[2], r[3], -1)\nlocal b = rig.trilaterate(p1, p2, p3, r[1], r[2], r[3])\n"
       "print(string.format('ax=%.17g ay=%.17g az=%.17g bx=%.17g by=%.17g bz=%.17g', a.x, a.y, a.z, b.x, b.y, b.z))\n";
  const CmdResult r = run_rig(s.str());
  INFO(s.str() << r.out);
  REQUIRE(r.code == 0);
  const auto v = values(r.out);
  CHECK((Vec3(at(v, "ax"), at(v, "ay"), at(v, "az")) - below).norm() < 1e-12);
  CHECK((Vec3(at(v, "bx"), at(v, "by"), at(v, "bz")) - above).norm() < 1e-12);
}

TEST_CASE("rig: cg at zero angles and at a general pose against the matrix product", "[rig]") {
  const CmdResult r = run_rig(
      "local function p(k, v) print(string.format('%s=%.17g', k, v)) end\n"
      "local a, pac = { 1, 2, 3 }, { -0.022, 0.01, -0.138 }\n"
      "local c0 = rig.cg(a, 0, 0, 0, pac)\np('c0x', c0.x) p('c0y', c0.y) p('c0z', c0.z)\n"
      "local c = rig.cg(scree.vec3(1, 2, 3), 20, -35, 10, { x = -0.022, y = 0.01, z = -0.138 })\np('cx', c.x) p('cy', c.y) p('cz', c.z)\n"
      "local R = rig.rotation(20, -35, 10)\nfor i = 1, 3 do for j = 1, 3 do p('R' .. i .. j, R[i][j]) end end\n"
      "local o = rig.orientation({ pitch = 21.7, yaw = { -38.2, 0 }, roll = 10.9 }, { pitch = 1.7, yaw = -3.2, roll = 0.9 })\n"
      "p('pitch', o.pitch) p('yaw1', o.yaw[1]) p('yaw2', o.yaw[2]) p('roll', o.roll)\n");
  INFO(r.out);
  REQUIRE(r.code == 0);
  const auto v = values(r.out);
  const Vec3 a(1, 2, 3), pac(-0.022, 0.01, -0.138);
  CHECK((Vec3(at(v, "c0x"), at(v, "c0y"), at(v, "c0z")) - (a + pac)).norm() < 1e-15);
  const Mat3 R = rz_ry_rx(20, -35, 10);
  CHECK((Vec3(at(v, "cx"), at(v, "cy"), at(v, "cz")) - (a + R * pac)).norm() < 1e-14);
  Mat3 m;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) m(i, j) = at(v, "R" + std::to_string(i + 1) + std::to_string(j + 1));
  CHECK((m - R).norm() < 1e-14);
  CHECK((m.transpose() * m - Mat3::Identity()).norm() < 1e-14);
  // eq. C.5.2 as printed (transposed, so that it maps bucket to rig) is not a rotation: at roll
  // 30 degrees alone its second row has length sqrt(1.25)
  const double f = M_PI / 6, t = 0, ps = 0;
  const Vec3 printed_row2(-std::sin(ps) * std::cos(f) + std::cos(ps) * std::sin(f), std::cos(ps) * std::cos(f) + std::sin(ps) * std::sin(f),
                          std::cos(t) * std::sin(f));
  CHECK(printed_row2.norm() == Approx(std::sqrt(1.25)));
  CHECK(at(v, "pitch") == Approx(20));
  CHECK(at(v, "yaw1") == Approx(-35));
  CHECK(at(v, "yaw2") == Approx(3.2));
  CHECK(at(v, "roll") == Approx(10));
}

TEST_CASE("rig: the loggers' lag from the start spike, and their files read back", "[rig]") {
  const auto d = scree::test::temp_dir("rig");
  // a spider log at 25 Hz from clock 0, an inclinometer log from clock 50 s starting 0.4 s later
  // (same instants); the bucket starts at sample 30 of the spider's, 20 of the inclinometer's
  {
    std::ofstream a(d / "spider.csv"), b(d / "incl.csv");
    a << "# a comment\nt, f1, f2, dp, rv1, rv2, rv3\n";
    b << "t,pitch,yaw,roll\n";
    for (int k = 0; k < 40; ++k) {
      const double wiggle = 1e-4 * std::sin(k * 1.7);
      a << 0.04 * k << "," << (k >= 30 ? 0.3 : 0.01) + wiggle << ",0.02,5,5,5,6\n";
      if (k >= 10) b << 50 + 0.04 * (k - 10) << "," << (k >= 30 ? 4 : 1.7) + wiggle << ",-3.2,0.9\n";
    }
    std::ofstream(d / "short.csv") << "t,f1,f2,dp,rv1,rv2\n0,1,1,1,1,1\n0.04,1,1,1,1,1\n";
  }
  const CmdResult r = run_rig(
      "local a, b = rig.read('spider.csv'), rig.read('incl.csv')\n"
      "local lag, at = rig.sync({ t = a.t, x = a.f1 }, { t = b.t, x = b.pitch })\n"
      "print(string.format('lag=%.17g ia=%d ib=%d na=%d nb=%d f1=%.17g', lag, at.a, at.b, a.n, b.n, a.f1[31]))\n"
      "print('kinds=' .. a.kind .. ',' .. b.kind)\n");
  INFO(r.out);
  REQUIRE(r.code == 0);
  const auto v = values(r.out);
  CHECK(at(v, "lag") == Approx(50 - 0.4).epsilon(1e-14));
  CHECK(at(v, "ia") == 31);
  CHECK(at(v, "ib") == 21);
  CHECK(at(v, "na") == 40);
  CHECK(at(v, "nb") == 30);
  CHECK(at(v, "f1") == Approx(0.3 + 1e-4 * std::sin(30 * 1.7)));
  CHECK_THAT(r.out, Catch::Contains("kinds=spider,inclinometer"));
  // a file without one of the spider's columns is named with what it lacks and what it has
  const CmdResult bad = run_rig("local s = rig.read('short.csv')\n");
  CHECK(bad.code == 1);
  CHECK_THAT(
      bad.out,
      Catch::Contains(
          "script.lua:2: rig.read: short.csv is missing column rv3 of a spider log (t, f1, f2, dp, rv1, rv2, rv3); it has: t, f1, f2, dp, rv1, rv2"));
}

TEST_CASE("rig: bad input names the script line, the function and the value", "[rig]") {
  struct Case {
    std::string call, message;
  };
  const Case cases[] = {
      {"rig.trilaterate({0,0,0}, {1,0,0}, {2,0,0}, 1, 1, 1)", "script.lua:2: rig.trilaterate: the sensors are in a line"},
      {"rig.trilaterate({0,0,0}, {3,0,0}, {0,3,0}, 1, 1.5, 2)",
       "script.lua:2: rig.trilaterate: spheres 1 and 2 do not meet: r1 + r2 = 2.5 m is 0.5 m short of |p2 - p1| = 3 m"},
      {"rig.trilaterate({0,0,0}, {3,0,0}, {0,3,0}, 5, 1.5, 2)",
       "script.lua:2: rig.trilaterate: spheres 1 and 2 do not meet: |r1 - r2| = 3.5 m exceeds |p2 - p1| = 3 m by 0.5 m"},
      // spheres 1 and 2 meet in the circle x = 1, radius sqrt(3) about the x axis; p3 = (0, 3, 0) is
      // sqrt(1 + (3 - sqrt(3))^2) = 1.61484 m from its nearest point, sqrt(1 + (3 + sqrt(3))^2) =
      // 4.83656 m from its farthest
      {"rig.trilaterate({0,0,0}, {2,0,0}, {0,3,0}, 2, 2, 1.5)",
       "script.lua:2: rig.trilaterate: sphere 3 does not reach the circle where spheres 1 and 2 meet: r3 = 1.5 m is 0.114836 m short"},
      {"rig.trilaterate({0,0,0}, {2,0,0}, {0,3,0}, 2, 2, 5.5)",
       "script.lua:2: rig.trilaterate: sphere 3 passes beyond the circle where spheres 1 and 2 meet: r3 = 5.5 m is 0.663441 m too long"},
      {"rig.trilaterate({0,0,0}, {2,0,0}, {0,3,0}, 2, 2, 2, 0)", "script.lua:2: rig.trilaterate: side must be 1 or -1 (got 0)"},
      {"rig.trilaterate({0,0}, {2,0,0}, {0,3,0}, 2, 2, 2)", "script.lua:2: rig.trilaterate: p1 must be a vector {x, y, z} (got table)"},
      {"rig.trilaterate({0,0,0}, {2,0,0}, {0,3,0}, -2, 2, 2)", "script.lua:2: rig.trilaterate: r1 must be > 0 (got -2)"},
      {"rig.load_cell(1, { rate = 2 })", "script.lua:2: rig.load_cell: unknown option 'rate' (accepted: rated, capacity_kg, g)"},
      {"rig.load_cell('1.2')", "script.lua:2: rig.load_cell: f must be a number or a list of numbers (got \"1.2\")"},
      {"rig.load_cell(1, { rated = 0 })", "script.lua:2: rig.load_cell: rated must be > 0 (got 0)"},
      {"rig.piston_speed({0, 0.04, 0.04}, {1, 2, 3}, 0.004)", "script.lua:2: rig.piston_speed: t must increase: t[3] = 0.04 after t[2] = 0.04"},
      {"rig.piston_speed({0, 0.04}, {1, 2, 3}, 0.004)", "script.lua:2: rig.piston_speed: t and dp must have the same length (got 2 and 3)"},
      {"rig.cable_speed_factor{ d12 = 0.05, pulley_width = 0, r1 = 0.04, r2 = 0.05 }",
       "script.lua:2: rig.cable_speed_factor: d12 = 0.05 m is too short: a crossed strand between two r1 = 0.04 pulleys needs d12 > 2 r1"},
      {"rig.cable_speed_factor{ d12 = 0.3, r1 = 0.04, r2 = 0.05 }", "script.lua:2: rig.cable_speed_factor: missing required option 'pulley_width'"},
      {"rig.orientation({ pitch = 1, yaw = 2 }, {})", "script.lua:2: rig.orientation: angles.roll is missing"},
      {"rig.sync({ t = {0, 0.1, 0.2, 0.3}, x = {0, 0, 0, 0} }, { t = {0, 0.1, 0.2, 0.3}, x = {0, 0, 0, 1} }, { quiet = 0.25 })",
       "script.lua:2: rig.sync: a: no start spike"},
      {"rig.cg({0,0,0}, 'up', 0, 0, {0,0,1})", "script.lua:2: rig.cg: pitch must be a finite number (got \"up\")"},
      {"rig.read('nope.csv')", "script.lua:2: rig.read: cannot open nope.csv"},
      {"rig.reduce{ spider = 'x.csv', c_p = 1, p_ac = {0,0,0} }", "script.lua:2: rig.reduce: missing required option 'sensors'"},
  };
  for (const Case& c : cases) {
    const CmdResult r = run_rig(c.call + "\n");
    INFO(c.call << "\n" << r.out);
    CHECK(r.code == 1);
    CHECK_THAT(r.out, Catch::Contains(c.message));
  }
}

TEST_CASE("rig: the module is documented in scree help", "[rig]") {
  const CmdResult h = scree::test::run_cmd(std::string(SCREE_BINARY) + " help rig.trilaterate");
  CHECK(h.code == 0);
  CHECK_THAT(h.out, Catch::Contains("C.3.2-C.3.12"));
  const CmdResult i = scree::test::run_cmd(std::string(SCREE_BINARY) + " help");
  CHECK_THAT(i.out, Catch::Contains("module scree.rig") && Catch::Contains("rig.reduce{"));
}

TEST_CASE("rig: the virtual rig's round trip at size tiny recovers what it was given", "[rig]") {
  const auto out = scree::test::temp_dir("rig_roundtrip");
  const std::string exe = std::string(SCREE_BINARY) + " run " + SCREE_SOURCE_DIR + "/scenarios/";
  const CmdResult r = scree::test::run_cmd(exe + "rig_roundtrip.lua --quiet --threads 2 --out " + out.string() + " --set size=tiny --set pictures=0");
  INFO(r.out);
  REQUIRE(r.code == 0);
  // the script asserts each error below 2 x what its noise predicts (and above 0.3 x); here the
  // result line's values are checked once more against the noise stated in docs/rig.md
  REQUIRE_THAT(r.out, Catch::Contains("result: force_rms="));
  const auto v = values(r.out.substr(r.out.rfind("result:")));
  CHECK(at(v, "force_rms") < 2 * 0.981);
  CHECK(at(v, "speed_rms") < 0.01);
  CHECK(at(v, "anchor_rms") < 0.005);
  CHECK(at(v, "cg_rms") < 0.005);
  CHECK(at(v, "pitch_rms") < 0.21);
  const std::string run = (out / "dragline" / "dragline.h5").string();
  REQUIRE(fs::exists(run));
  REQUIRE(fs::exists(out / "rig" / "setup.lua"));

  // noise-free, the reduction is exact but for the CSV's ten digits and c_v taken constant
  const auto quiet = scree::test::temp_dir("rig_quiet");
  const CmdResult q =
      scree::test::run_cmd(exe + "rig_roundtrip.lua --quiet --out " + quiet.string() + " --set run=" + run + " --set noise=0 --set pictures=0");
  INFO(q.out);
  REQUIRE(q.code == 0);
  const auto u = values(q.out.substr(q.out.rfind("result:")));
  CHECK(at(u, "force_rms") < 1e-6);
  CHECK(at(u, "anchor_rms") < 1e-8);
  CHECK(at(u, "cg_rms") < 1e-8);
  CHECK(at(u, "pitch_rms") < 1e-8);
  CHECK(at(u, "speed_rms") > 0);  // the pulleys' c_v is not constant over the stroke...
  CHECK(at(u, "speed_rms") < 2e-3);

  // the overlay of the run on the virtual rig's log: the same data, so the cg path agrees to the noise
  const CmdResult c = scree::test::run_cmd(exe + "rig_compare.lua --quiet --out " + out.string() +
                                           " --set rig=" + (out / "rig" / "setup.lua").string() + " --set run=" + run);
  INFO(c.out);
  REQUIRE(c.code == 0);
  const auto w = values(c.out.substr(c.out.rfind("result:")));
  CHECK(at(w, "distance") > 0.05);
  CHECK(at(w, "cg_rms") < 0.005);
  CHECK(at(w, "pitch_rms") < 0.5);
  CHECK(fs::exists(out / "rig_compare_force.png"));
  CHECK(fs::exists(out / "rig_compare_cg.png"));
}
