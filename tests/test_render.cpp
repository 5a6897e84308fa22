// The renderer: colour maps, the scene builder (no GL), the camera presets' framing, a golden
// image within a pixel tolerance, PNG round trips, a clear error when OSMesa has no context,
// and the Lua side (w:snapshot, scree.plot, w:plot, scree render).
#include <catch2/catch.hpp>

#include <sys/wait.h>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "engine/core/error.hpp"
#include "engine/geometry/mesh.hpp"
#include "host.hpp"
#include "render/draw.hpp"
#include "render/image.hpp"
#include "render/plot.hpp"
#include "render/scene.hpp"

namespace fs = std::filesystem;
using namespace scree;
using namespace scree::render;

namespace {

fs::path temp_dir() { return scree::test::temp_dir("render"); }

using Result = scree::test::CmdResult;
using scree::test::run_cmd;
Result run_script(const std::string& text, const std::string& env = "") { return scree::test::run_script_in("render", text, "", env); }

bool near(const Rgb& c, unsigned hex, float tol = 1.5f / 255) {
  const Rgb h{static_cast<float>((hex >> 16) & 0xff) / 255, static_cast<float>((hex >> 8) & 0xff) / 255, static_cast<float>(hex & 0xff) / 255};
  return std::abs(c.r - h.r) <= tol && std::abs(c.g - h.g) <= tol && std::abs(c.b - h.b) <= tol;
}

// a known small scene: a 3 x 2 x 2 block of balls with speeds 0..11 m/s beside a box mesh
SceneInput known_scene() {
  SceneInput in;
  int k = 0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 2; ++j)
      for (int l = 0; l < 2; ++l) {
        in.pos.emplace_back(0.1 * i, 0.1 * j, 0.05 + 0.1 * l);
        in.vel.emplace_back(static_cast<double>(k++), 0, 0);
        in.radius.push_back(0.045);
        in.material.push_back(1);
      }
  in.material_names = {"rigid", "rock"};
  SceneInput::Mesh m;
  for (const auto& t : box_soup(Vec3(0.3, -0.05, 0), Vec3(0.45, 0.15, 0.12))) {
    const auto base = static_cast<std::int32_t>(m.verts.size());
    for (const Vec3& v : t) m.verts.push_back(v);
    m.tris.push_back({base, base + 1, base + 2});
  }
  in.meshes.push_back(m);
  in.planes.push_back({Vec3(0, 0, 0), Vec3(0, 0, 1)});
  in.cables.push_back({Vec3(0.45, 0.05, 0.06), Vec3(2.0, 0.05, 0.06)});
  in.time = 0.25;
  in.step = 1234;
  return in;
}

// the bounding box of the pixels that differ from the background
struct Box {
  int x0 = 1 << 30, y0 = 1 << 30, x1 = -1, y1 = -1;
};
Box content_box(const Image& img, Rgb bg, int width) {
  Box b;
  const int br = static_cast<int>(bg.r * 255 + 0.5f), bgg = static_cast<int>(bg.g * 255 + 0.5f), bb = static_cast<int>(bg.b * 255 + 0.5f);
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < width; ++x) {
      const std::uint8_t* p = img.at(x, y);
      if (std::abs(p[0] - br) + std::abs(p[1] - bgg) + std::abs(p[2] - bb) > 12) {
        b.x0 = std::min(b.x0, x);
        b.y0 = std::min(b.y0, y);
        b.x1 = std::max(b.x1, x);
        b.y1 = std::max(b.y1, y);
      }
    }
  return b;
}

}  // namespace

TEST_CASE("colour maps: the ends, the middle, clamping and names", "[render]") {
  REQUIRE(near(colormap("viridis", 0.0), 0x440154));
  REQUIRE(near(colormap("viridis", 0.5), 0x21918c));
  REQUIRE(near(colormap("viridis", 1.0), 0xfde725));
  REQUIRE(near(colormap("viridis", -3.0), 0x440154));  // clamped
  REQUIRE(near(colormap("viridis", 7.0), 0xfde725));
  const Rgb g = colormap("gray", 0.5);
  REQUIRE(g.r == Approx((0x1a + 0xf0) / 2.0 / 255).margin(1e-6));
  REQUIRE(near(colormap("coolwarm", 0.5), 0xdddddd));
  REQUIRE_THROWS_WITH(colormap("jet", 0.5), Catch::Contains("unknown colour map 'jet'"));
  Rgb c;
  REQUIRE(parse_color("#ff8000", c));
  REQUIRE(near(c, 0xff8000));
  REQUIRE(parse_color("grey", c));
  REQUIRE_FALSE(parse_color("#ff80", c));
  REQUIRE_FALSE(parse_color("mauve", c));
}

TEST_CASE("the scene builder without GL: counts, colours, legend range, cut and hide", "[render]") {
  const SceneInput in = known_scene();
  SceneOptions o;
  o.width = 320;
  o.height = 200;
  Scene s = build_scene(in, o);
  REQUIRE(s.spheres.size() == 12);
  REQUIRE(s.tris.size() >= 12);  // the box mesh, plus the floor patch when it is seen from above
  REQUIRE(s.legend.on);
  REQUIRE(s.legend.title == "speed [m/s]");
  REQUIRE(s.legend.lo == 0.0);
  REQUIRE(s.legend.hi == 11.0);
  REQUIRE(near(s.spheres.front().col, 0x440154));  // slowest ball: the map's low end
  REQUIRE(near(s.spheres.back().col, 0xfde725));   // fastest: its high end
  REQUIRE(s.view_width < o.width);                 // the legend takes a strip on the right
  REQUIRE(s.caption.find("step 1234") != std::string::npos);

  o.color.range = std::array<double, 2>{0.0, 22.0};
  s = build_scene(in, o);
  REQUIRE(s.legend.hi == 22.0);
  REQUIRE(near(s.spheres.back().col, 0x21918c, 3.0f / 255));  // 11 of 22: the middle

  // a cut at x = 0.15 facing +x hides the balls at x = 0.2 and the whole mesh
  o.cut = std::array<Vec3, 2>{Vec3(0.15, 0, 0), Vec3(1, 0, 0)};
  s = build_scene(in, o);
  REQUIRE(s.spheres.size() == 8);
  for (const auto& t : s.tris)
    for (const auto& v : t.v) REQUIRE(v.x() <= 0.15f + 1e-6f);
  // a cut through the mesh clips its triangles at the plane
  o.cut = std::array<Vec3, 2>{Vec3(0.4, 0, 0), Vec3(1, 0, 0)};
  o.hide = {"planes"};
  s = build_scene(in, o);
  REQUIRE(s.spheres.size() == 12);
  float xmax = 0;
  for (const auto& t : s.tris)
    for (const auto& v : t.v) xmax = std::max(xmax, v.x());
  REQUIRE(xmax == Approx(0.4f).margin(1e-5));
  o.cut.reset();

  o.hide = {"balls"};
  REQUIRE(build_scene(in, o).spheres.empty());
  o.hide = {"walls", "cables"};
  s = build_scene(in, o);
  REQUIRE(s.tris.empty());
  REQUIRE(s.lines.empty());
  o.hide = {"cables"};
  o.edges = false;
  s = build_scene(in, o);
  for (const auto& l : s.lines) REQUIRE(l.width < 2.0f);  // only the floor patch's outline

  o = SceneOptions{};
  o.color.field = "material";
  s = build_scene(in, o);
  REQUIRE(s.legend.categorical);
  REQUIRE(s.legend.entries.size() == 1);
  REQUIRE(s.legend.entries[0].first == "rock");

  o.color.field = "temperature";
  REQUIRE_THROWS_WITH(build_scene(in, o), Catch::Contains("unknown colour field 'temperature'") && Catch::Contains("speed, force, z"));
  o.color.field = "inside";
  REQUIRE_THROWS_WITH(build_scene(in, o), Catch::Contains("needs a measure"));
  o.color.field = "speed";
  o.hide = {"clouds"};
  REQUIRE_THROWS_WITH(build_scene(in, o), Catch::Contains("unknown group 'clouds'"));
  o.hide = {};
  o.camera.preset = "under";
  REQUIRE_THROWS_WITH(build_scene(in, o), Catch::Contains("presets: front, side, top, iso"));

  // a camera looking away warns
  o.camera = CameraSpec{};
  o.camera.eye = Vec3(0, 0, 5);
  o.camera.target = Vec3(0, 0, 10);
  s = build_scene(in, o);
  REQUIRE(s.warnings.size() == 1);
  REQUIRE_THAT(s.warnings[0], Catch::Contains("sees nothing"));
}

TEST_CASE("the preset cameras fit the scene: it fills the image and is not clipped", "[render]") {
  SceneInput in = known_scene();
  in.planes.clear();
  in.cables.clear();
  for (const std::string preset : {"front", "side", "top", "iso"}) {
    SceneOptions o;
    o.width = 160;
    o.height = 100;
    o.legend = false;
    o.caption = false;
    o.camera.preset = preset;
    const Scene s = build_scene(in, o);
    const Image img = draw(s);
    const Box b = content_box(img, o.background, s.view_width);
    INFO(preset << ": content " << b.x0 << ".." << b.x1 << " x " << b.y0 << ".." << b.y1);
    REQUIRE(b.x1 >= 0);
    // not clipped: nothing on the border rows and columns
    REQUIRE(b.x0 > 0);
    REQUIRE(b.y0 > 0);
    REQUIRE(b.x1 < img.width - 1);
    REQUIRE(b.y1 < img.height - 1);
    // fills the image: within 15 % of both edges along at least one axis
    const bool wide = b.x0 < 0.15 * img.width && b.x1 > 0.85 * img.width;
    const bool tall = b.y0 < 0.15 * img.height && b.y1 > 0.85 * img.height;
    REQUIRE((wide || tall));
  }
}

TEST_CASE("a known scene matches its golden PNG within a pixel tolerance", "[render]") {
  SceneOptions o;
  o.width = 96;
  o.height = 64;
  o.legend = false;
  o.caption = false;
  const Image img = draw(build_scene(known_scene(), o));
  const std::string golden = std::string(SCREE_SOURCE_DIR) + "/tests/data/render_golden.png";
  if (const char* u = std::getenv("SCREE_UPDATE_GOLDEN"); u && std::string(u) == "1") {
    write_png(golden, img);
    WARN("wrote " << golden);
  }
  REQUIRE(fs::exists(golden));  // regenerate with SCREE_UPDATE_GOLDEN=1 build/tests/scree_tests "[render]"
  const Image ref = read_png(golden);
  const ImageDiff d = compare(img, ref);
  INFO("mean |diff| " << d.mean_abs << ", differing pixels " << 100 * d.frac_differing << " %");
  write_png((temp_dir() / "render_now.png").string(), img);
  REQUIRE(d.mean_abs < 2.0);
  REQUIRE(d.frac_differing < 0.01);
  // and the image is not blank: the balls' colours are in it
  REQUIRE(content_box(img, o.background, img.width).x1 > 0);
}

TEST_CASE("the legend and caption are drawn with the built-in font", "[render]") {
  REQUIRE(glyph('A')[0] != 0);
  REQUIRE(glyph(' ')[3] == 0);
  REQUIRE(glyph('\x01') == glyph('?'));
  REQUIRE(text_width("abc", 2) == 3 * 12 - 2);
  SceneOptions o;
  o.width = 320;
  o.height = 200;
  const Scene s = build_scene(known_scene(), o);
  const Image img = draw(s);
  // ink in the legend strip and in the caption's corner
  const Box legend = content_box(Image(img), o.background, img.width);
  REQUIRE(legend.x1 > s.view_width);
  int dark = 0;
  for (int y = img.height - 12; y < img.height; ++y)
    for (int x = 0; x < 60; ++x) dark += img.at(x, y)[0] < 60;
  REQUIRE(dark > 20);
}

TEST_CASE("no OSMesa context is a clear error", "[render]") {
  SceneOptions o;
  o.width = 64;
  o.height = 48;
  const Scene s = build_scene(known_scene(), o);
  simulate_context_failure(true);
  REQUIRE_THROWS_WITH(draw(s), Catch::Contains("cannot create an OSMesa context"));
  simulate_context_failure(false);
  Scene big = s;
  big.width = 100000;
  big.height = 100000;
  REQUIRE_THROWS_WITH(draw(big), Catch::Contains("cannot create an OSMesa context for a 100000 x 100000 image"));
  REQUIRE_NOTHROW(draw(s));  // and the renderer still works afterwards
}

TEST_CASE("PNG round trip through libpng, and an unwritable file is named", "[render]") {
  Image img(7, 5, Rgb{0.2f, 0.4f, 0.6f});
  img.fill_rect(2, 1, 3, 2, Rgb{1, 0, 0});
  const std::string p = (temp_dir() / "round.png").string();
  write_png(p, img);
  const Image back = read_png(p);
  REQUIRE(back.width == 7);
  REQUIRE(back.height == 5);
  REQUIRE(back.rgb == img.rgb);
  REQUIRE_THROWS_WITH(write_png("/nonexistent_dir/x.png", img), Catch::Contains("cannot write '/nonexistent_dir/x.png'"));
  std::ofstream(temp_dir() / "not.png") << "hello";
  REQUIRE_THROWS_WITH(read_png((temp_dir() / "not.png").string()), Catch::Contains("not.png"));
}

TEST_CASE("w:snapshot from Lua: frame-numbered files in the output folder, on a schedule", "[render]") {
  const Result r = run_script(
      "local w = scree.world{ gravity = {0, 0, -9.81} }\n"
      "local rock = w:material{ name = 'rock', density = 2650, kn = 1e6, ks = 1e6 }\n"
      "w:plane{ point = {0, 0, 0}, normal = {0, 0, 1} }\n"
      "for i = 0, 9 do w:ball{ pos = {0.02 * i, 0, 0.011}, radius = 0.01, material = rock } end\n"
      "w:every(10, function(w) w:snapshot{ file = 'shot_%04d.png', width = 64, height = 48, camera = 'side' } end)\n"
      "w:run{ steps = 30 }\n"
      "print(w:snapshot{ file = 'last.png', width = 80, height = 40, color = 'sand', camera = { eye = {0.1, -1, 0.3}, target = {0.1, 0, 0} } })\n");
  INFO(r.out);
  REQUIRE(r.code == 0);
  const fs::path out = temp_dir() / "out";
  for (const char* f : {"shot_0000.png", "shot_0001.png", "shot_0002.png"}) REQUIRE(fs::exists(out / f));
  REQUIRE_THAT(r.out, Catch::Contains("out/last.png"));
  REQUIRE(read_png((out / "last.png").string()).width == 80);
}

TEST_CASE("w:snapshot: bad options name the script line and what is accepted", "[render]") {
  const std::string head =
      "local w = scree.world{}\n"
      "w:ball{ pos = {0, 0, 0}, radius = 0.01, material = w:material{ name = 'r', density = 1, kn = 1 } }\n";
  Result r = run_script(head + "w:snapshot{ file = 'a.png', color = 'temperature' }\n");
  REQUIRE(r.code == 1);
  REQUIRE_THAT(r.out, Catch::Contains("script.lua:3: snapshot: unknown colour field 'temperature' (fields: speed, force, z"));
  r = run_script(head + "w:snapshot{ file = 'a.png', camera = 'under' }\n");
  REQUIRE_THAT(r.out, Catch::Contains("script.lua:3: snapshot: unknown camera preset 'under' (presets: front, side, top, iso)"));
  r = run_script(head + "w:snapshot{ file = 'a.png', camera = { eye = {1, 1, 1}, zoom = 2 } }\n");
  REQUIRE_THAT(r.out, Catch::Contains("script.lua:3: snapshot: camera: unknown option 'zoom'"));
  r = run_script(head + "w:snapshot{ file = 'a.png', color = 'inside' }\n");
  REQUIRE_THAT(r.out, Catch::Contains("script.lua:3: snapshot: color \"inside\" needs a measure"));
  r = run_script(head + "w:snapshot{ file = 'a.png', hide = 'clouds' }\n");
  REQUIRE_THAT(r.out, Catch::Contains("script.lua:3: snapshot: hide: unknown group 'clouds'"));
  r = run_script(head + "w:snapshot{ file = 'a_%s.png' }\n");
  REQUIRE_THAT(r.out, Catch::Contains("script.lua:3: snapshot: file: only an integer conversion"));
  r = run_script(head + "w:snapshot{ file = '/proc/scree_cannot.png', width = 32, height = 32 }\n");
  REQUIRE_THAT(r.out, Catch::Contains("script.lua:3: cannot write '/proc/scree_cannot.png'"));
  r = run_script(head + "w:snapshot{ file = 'a.png', width = 8 }\n");
  REQUIRE_THAT(r.out, Catch::Contains("script.lua:3: snapshot: width must be >= 16"));
}

TEST_CASE("plots through gnuplot: scree.plot, w:plot from a series, and a missing gnuplot", "[render]") {
  if (find_gnuplot().empty()) {
    WARN("gnuplot is not installed: skipped");
    return;
  }
  const std::string script =
      "local w = scree.world{}\n"
      "local log = w:series('s')\n"
      "for i = 1, 20 do log:row{ x = i * 0.1, a = i * i, b = 3 * i } end\n"
      "print(w:plot{ series = 's', x = 'x', y = { 'a', 'b' }, file = 'ab.png', ylabel = 'value' })\n"
      "print(scree.plot{ file = 'xy.png', x = {1, 2, 3}, y = {1, 4, 9}, title = \"it's a plot\" })\n"
      "print(scree.plot{ file = 'two.png', series = { {x = {1, 2}, y = {1, 2}, label = 'one'}, {x = {1, 2}, y = {2, 1}} } })\n";
  Result r = run_script(script);
  INFO(r.out);
  REQUIRE(r.code == 0);
  const fs::path out = temp_dir() / "out";
  for (const char* f : {"ab.png", "xy.png", "two.png"}) {
    const Image img = read_png((out / f).string());
    REQUIRE(img.width == 900);
  }
  r = run_script("local w = scree.world{}\nw:plot{ series = 'nope', x = 'x', y = 'y', file = 'n.png' }\n");
  REQUIRE_THAT(r.out, Catch::Contains("script.lua:2: plot: this run has no series 'nope'"));
  r = run_script(
      "local w = scree.world{}\nlocal s = w:series('s')\ns:row{ x = 1, y = 2 }\nw:plot{ series = 's', x = 'x', y = 'z', file = 'n.png' }\n");
  REQUIRE_THAT(r.out, Catch::Contains("script.lua:4: series 's' has no column 'z' (columns: x, y)"));
  r = run_script("scree.plot{ file = 'n.png', x = {1, 2}, y = {1, 2} }\n", "SCREE_GNUPLOT=/nonexistent/gnuplot");
  REQUIRE(r.code == 1);
  REQUIRE_THAT(r.out, Catch::Contains("script.lua:1: plot: gnuplot not found"));
}

TEST_CASE("scree render draws a saved frame without rerunning, and names a missing frame", "[render]") {
  Result r = run_script(
      "local w = scree.world{}\n"
      "local rock = w:material{ name = 'rock', density = 2650, kn = 1e6, ks = 1e6 }\n"
      "for i = 0, 9 do w:ball{ pos = {0.02 * i, 0, 0}, radius = 0.01, material = rock, vel = {i, 0, 0} } end\n"
      "w:frame()\n");
  REQUIRE(r.code == 0);
  const fs::path h5 = temp_dir() / "out" / "script.h5";
  const fs::path png = temp_dir() / "frame.png";
  r = run_cmd(std::string(SCREE_BINARY) + " render " + h5.string() + " --frame 0 --out " + png.string() + " --camera side --size 120x80");
  INFO(r.out);
  REQUIRE(r.code == 0);
  REQUIRE(read_png(png.string()).width == 120);
  r = run_cmd(std::string(SCREE_BINARY) + " render " + h5.string() + " --frame 4 --out " + png.string());
  REQUIRE(r.code == 1);
  REQUIRE_THAT(r.out, Catch::Contains("has no frame 4 (it holds frames 0 to 0)"));
  r = run_cmd(std::string(SCREE_BINARY) + " render " + h5.string() + " --color heat");
  REQUIRE(r.code == 1);
  REQUIRE_THAT(r.out, Catch::Contains("unknown colour field 'heat'"));
}
