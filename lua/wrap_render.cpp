// w:snapshot, scree.plot, w:plot and colours.
#include "lua/wrap.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>

#include "engine/core/log.hpp"
#include "lua/runtime.hpp"
#include "lua/sandbox.hpp"
#include "render/draw.hpp"
#include "render/plot.hpp"
#include "render/scene.hpp"

namespace scree::lua {

namespace {

std::string join_names(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

/// A colour: a name, "#rrggbb" or {r, g, b} in [0, 1].
bool to_color(lua_State* L, int idx, render::Rgb& out) {
  if (lua_type(L, idx) == LUA_TSTRING) return render::parse_color(lua_tostring(L, idx), out);
  Vec3 v;
  if (lua_type(L, idx) == LUA_TTABLE && lua_rawlen(L, idx) == 3 && to_vec(L, idx, v) && (v.array() >= 0).all() && (v.array() <= 1).all()) {
    out = {static_cast<float>(v.x()), static_cast<float>(v.y()), static_cast<float>(v.z())};
    return true;
  }
  return false;
}

/// A relative output name goes into the run's output folder (beside the .h5 file).
std::string out_path(RunContext* ctx, const std::string& name) {
  std::filesystem::path p(name);
  if (p.is_relative()) p = std::filesystem::path(ctx ? ctx->out_dir : std::string("out")) / p;
  check_write(p.string(), "output file");
  std::error_code ec;
  if (p.has_parent_path()) std::filesystem::create_directories(p.parent_path(), ec);
  return p.string();
}

/// "fill_%04d.png" -> "fill_0007.png": one integer conversion (%d, %5d, %04d), %% for a percent sign.
std::string numbered(const std::string& pattern, int k, const std::string& call) {
  std::string out;
  int conversions = 0;
  for (std::size_t i = 0; i < pattern.size(); ++i) {
    if (pattern[i] != '%') {
      out += pattern[i];
      continue;
    }
    if (i + 1 < pattern.size() && pattern[i + 1] == '%') {
      out += '%';
      ++i;
      continue;
    }
    std::size_t j = i + 1;
    while (j < pattern.size() && (std::isdigit(static_cast<unsigned char>(pattern[j])) || pattern[j] == '0')) ++j;
    if (j >= pattern.size() || pattern[j] != 'd' || j - i > 4)
      fail(call + ": file: only an integer conversion such as %04d may appear in the name (got \"" + pattern + "\")");
    char b[64];
    std::snprintf(b, sizeof b, ("%" + pattern.substr(i + 1, j - i - 1) + "d").c_str(), k);
    out += b;
    ++conversions;
    i = j;
  }
  if (conversions > 1) fail(call + ": file: at most one frame number (%04d) in the name (got \"" + pattern + "\")");
  return out;
}

// camera = a preset, or { eye =, target =, up =, fov =, view =, follow = body, size = }
void snapshot_camera(lua_State* L, const World* w, render::CameraSpec& cam) {
  lua_getfield(L, 2, "camera");
  if (lua_type(L, -1) == LUA_TSTRING) {
    cam.preset = lua_tostring(L, -1);
  } else if (lua_type(L, -1) == LUA_TTABLE) {
    const int c = lua_gettop(L);
    check_keys(L, c, "snapshot: camera", {"eye", "target", "up", "fov", "view", "follow", "size"});
    cam.preset = opt_str(L, c, "view", "iso");
    if (has(L, c, "eye")) cam.eye = opt_vec(L, c, "eye", Vec3::Zero(), "snapshot: camera");
    if (has(L, c, "target")) cam.target = opt_vec(L, c, "target", Vec3::Zero(), "snapshot: camera");
    if (has(L, c, "up")) cam.up = opt_vec(L, c, "up", Vec3::UnitZ(), "snapshot: camera");
    cam.fov_deg = opt_num(L, c, "fov", 30);
    if (!(cam.fov_deg > 1 && cam.fov_deg < 170)) fail("snapshot: camera.fov must be between 1 and 170 degrees (got " + fmt_num(cam.fov_deg) + ")");
    cam.follow_size = opt_num(L, c, "size", 0);
    lua_getfield(L, c, "follow");
    if (!lua_isnil(L, -1)) {
      LBody* b = check_body(L, -1, "snapshot: camera.follow");
      if (b->w != w) fail("snapshot: camera.follow: the body belongs to another world");
      cam.follow = static_cast<int>(b->idx);
    }
    lua_pop(L, 1);
  } else if (!lua_isnil(L, -1)) {
    fail("snapshot: camera must be a preset (" + join_names(render::camera_presets()) +
         ") or a table { eye, target, up, fov, view, follow, size } (got " + describe(L, -1) + ")");
  }
  lua_pop(L, 1);
  const auto& presets = render::camera_presets();
  if (std::find(presets.begin(), presets.end(), cam.preset) == presets.end())
    fail("snapshot: unknown camera preset '" + cam.preset + "' (presets: " + join_names(presets) + ")");
}

// a colour field by name, or a fixed colour by name or "#rrggbb"
void set_color_field(render::ColorSpec& color, const std::string& f) {
  const auto& fields = render::color_fields();
  if (std::find(fields.begin(), fields.end(), f) != fields.end()) {
    color.field = f;
    return;
  }
  render::Rgb rgb;
  if (render::parse_color(f, rgb)) {
    color.field = "fixed";
    color.fixed = rgb;
    return;
  }
  fail("snapshot: unknown colour field '" + f + "' (fields: " + join_names(fields) + "; or a colour: " + join_names(render::color_names()) +
       ", \"#rrggbb\", {r, g, b})");
}

// color = { field =, measure = q }: the measure, or -1
int color_measure(lua_State* L, int ci, const World* w, render::ColorSpec& color) {
  check_keys(L, ci, "snapshot: color", {"field", "measure"});
  lua_getfield(L, ci, "field");
  if (lua_type(L, -1) != LUA_TSTRING) fail("snapshot: color.field must be a field name (got " + describe(L, -1) + ")");
  set_color_field(color, lua_tostring(L, -1));
  lua_pop(L, 1);
  int measure = -1;
  lua_getfield(L, ci, "measure");
  if (!lua_isnil(L, -1)) {
    auto* q = static_cast<LMeasure*>(luaL_testudata(L, -1, kMeasureMT));
    if (!q) fail("snapshot: color.measure must be a measure from w:measure (got " + describe(L, -1) + ")");
    if (q->w != w) fail("snapshot: color.measure belongs to another world");
    measure = static_cast<int>(q->idx);
  }
  lua_pop(L, 1);
  if (color.field == "inside" && measure < 0) fail("snapshot: color = { field = \"inside\" } needs measure = a measure from w:measure");
  return measure;
}

// color = a field, a colour or { field =, measure = }: the measure colouring by "inside", or -1
int snapshot_color(lua_State* L, const World* w, render::ColorSpec& color) {
  int measure = -1;
  lua_getfield(L, 2, "color");
  const int ci = lua_gettop(L);
  if (lua_type(L, ci) == LUA_TSTRING) {
    set_color_field(color, lua_tostring(L, ci));
  } else if (lua_type(L, ci) == LUA_TTABLE && lua_rawlen(L, ci) == 0) {
    measure = color_measure(L, ci, w, color);
  } else if (lua_type(L, ci) == LUA_TTABLE) {
    render::Rgb rgb;
    if (!to_color(L, ci, rgb)) fail("snapshot: color as {r, g, b} needs three numbers in [0, 1]");
    color.field = "fixed";
    color.fixed = rgb;
  } else if (!lua_isnil(L, ci)) {
    fail("snapshot: color must be a field name, a colour or { field = , measure = } (got " + describe(L, ci) + ")");
  }
  lua_pop(L, 1);
  if (color.field == "inside" && measure < 0) fail("snapshot: color \"inside\" needs a measure: color = { field = \"inside\", measure = q }");
  return measure;
}

// colormap = name, range = { lo, hi }
void snapshot_map(lua_State* L, render::ColorSpec& color) {
  color.map = opt_str(L, 2, "colormap", "viridis");
  if (!render::is_colormap(color.map)) fail("snapshot: unknown colormap '" + color.map + "' (maps: " + join_names(render::colormap_names()) + ")");
  lua_getfield(L, 2, "range");
  if (!lua_isnil(L, -1)) {
    double r[2] = {0, 0};
    bool ok = lua_rawlen(L, -1) == 2;
    for (int k = 0; ok && k < 2; ++k) {
      lua_rawgeti(L, -1, k + 1);
      ok = lua_type(L, -1) == LUA_TNUMBER && std::isfinite(lua_tonumber(L, -1));
      r[k] = lua_tonumber(L, -1);
      lua_pop(L, 1);
    }
    if (!ok || !(r[1] > r[0])) fail("snapshot: range must be {lo, hi} with lo < hi");
    color.range = std::array<double, 2>{r[0], r[1]};
  }
  lua_pop(L, 1);
}

// cut = { point =, normal = }
void snapshot_cut(lua_State* L, render::SceneOptions& o) {
  lua_getfield(L, 2, "cut");
  if (!lua_isnil(L, -1)) {
    if (lua_type(L, -1) != LUA_TTABLE) fail("snapshot: cut must be { point = {x, y, z}, normal = {x, y, z} } (got " + describe(L, -1) + ")");
    const int c = lua_gettop(L);
    check_keys(L, c, "snapshot: cut", {"point", "normal"});
    const Vec3 p = opt_vec(L, c, "point", Vec3::Zero(), "snapshot: cut");
    const Vec3 n = opt_vec(L, c, "normal", Vec3::Zero(), "snapshot: cut");
    if (!(n.norm() > 0)) fail("snapshot: cut.normal must be a non-zero vector");
    o.cut = std::array<Vec3, 2>{p, n};
  }
  lua_pop(L, 1);
}

// hide = a group or a list of groups ("none": hide nothing)
void snapshot_hide(lua_State* L, render::SceneOptions& o) {
  lua_getfield(L, 2, "hide");
  if (!lua_isnil(L, -1)) {
    o.hide.clear();
    each_value(L, -1, [&](int i) {
      if (lua_type(L, i) != LUA_TSTRING)
        fail("snapshot: hide takes group names (" + join_names(render::hide_groups()) + "; got " + describe(L, i) + ")");
      const std::string g = lua_tostring(L, i);
      const auto& gs = render::hide_groups();
      if (g == "none") return;
      if (std::find(gs.begin(), gs.end(), g) == gs.end()) fail("snapshot: hide: unknown group '" + g + "' (groups: " + join_names(gs) + ", none)");
      o.hide.push_back(g);
    });
  }
  lua_pop(L, 1);
}

// caption = true, false or a text; background = a colour
void snapshot_caption(lua_State* L, render::SceneOptions& o) {
  lua_getfield(L, 2, "caption");
  if (lua_type(L, -1) == LUA_TBOOLEAN)
    o.caption = lua_toboolean(L, -1) != 0;
  else if (lua_type(L, -1) == LUA_TSTRING)
    o.caption_text = lua_tostring(L, -1);
  else if (!lua_isnil(L, -1))
    fail("snapshot: caption must be true, false or a string (got " + describe(L, -1) + ")");
  lua_pop(L, 1);
  lua_getfield(L, 2, "background");
  if (!lua_isnil(L, -1) && !to_color(L, -1, o.background)) fail("snapshot: background must be a colour (got " + describe(L, -1) + ")");
  lua_pop(L, 1);
}

int w_snapshot(lua_State* L) {
  LWorld* lw = check_world(L, 1);
  check_opts(L, 2, spec_of("snapshot"));
  render::SceneOptions o;
  o.width = static_cast<int>(opt_num(L, 2, "width", 1280));
  o.height = static_cast<int>(opt_num(L, 2, "height", 720));
  snapshot_camera(L, lw->w, o.camera);
  const int measure = snapshot_color(L, lw->w, o.color);
  snapshot_map(L, o.color);
  lua_getfield(L, 2, "legend");
  o.legend = lua_isnil(L, -1) ? true : lua_toboolean(L, -1) != 0;
  lua_pop(L, 1);
  lua_getfield(L, 2, "edges");
  o.edges = lua_isnil(L, -1) ? true : lua_toboolean(L, -1) != 0;
  lua_pop(L, 1);
  snapshot_cut(L, o);
  snapshot_hide(L, o);
  snapshot_caption(L, o);
  const std::string pattern = opt_str(L, 2, "file", "");
  if (pattern.empty()) fail("snapshot: file must be a non-empty name");
  if (!lw->snapshots) lw->snapshots = new std::map<std::string, int>();
  int& counter = (*lw->snapshots)[pattern];
  const std::string path = out_path(lw->ctx, numbered(pattern, counter, "snapshot"));
  const render::Scene scene = render::build_scene(render::input_from_world(*lw->w, measure), o);
  for (const auto& msg : scene.warnings) log_line(LogLevel::warn, "snapshot " + path + ": " + msg);
  render::snapshot(scene, path);
  ++counter;
  lua_pushstring(L, path.c_str());
  return 1;
}

/// A Lua list of numbers.
std::vector<double> number_list(lua_State* L, int idx, const std::string& what) {
  idx = lua_absindex(L, idx);
  if (lua_type(L, idx) != LUA_TTABLE) fail(what + " must be a list of numbers (got " + describe(L, idx) + ")");
  const auto n = static_cast<lua_Integer>(lua_rawlen(L, idx));
  std::vector<double> v;
  v.reserve(static_cast<std::size_t>(n));
  for (lua_Integer i = 1; i <= n; ++i) {
    lua_rawgeti(L, idx, i);
    if (lua_type(L, -1) != LUA_TNUMBER) fail(what + strf("[%lld] must be a number (got ", static_cast<long long>(i)) + describe(L, -1) + ")");
    v.push_back(lua_tonumber(L, -1));
    lua_pop(L, 1);
  }
  return v;
}

void plot_common(lua_State* L, int idx, render::PlotSpec& p, const char* call) {
  p.file = out_path(g_ctx, opt_str(L, idx, "file", ""));
  p.title = opt_str(L, idx, "title", p.title);
  p.xlabel = opt_str(L, idx, "xlabel", p.xlabel);
  p.ylabel = opt_str(L, idx, "ylabel", p.ylabel);
  p.width = static_cast<int>(opt_num(L, idx, "width", p.width));
  p.height = static_cast<int>(opt_num(L, idx, "height", p.height));
  lua_getfield(L, idx, "points");
  p.points = lua_toboolean(L, -1) != 0;
  lua_pop(L, 1);
  lua_getfield(L, idx, "logy");
  p.logy = lua_toboolean(L, -1) != 0;
  lua_pop(L, 1);
  if (opt_str(L, idx, "file", "").empty()) fail(std::string(call) + ": file must be a non-empty name");
}

// x = { ... }, y = { ... }: one curve (x defaults to 1, 2, ...)
render::PlotSeries xy_curve(lua_State* L, const render::PlotSpec& p) {
  render::PlotSeries s;
  lua_getfield(L, 1, "y");
  s.y = number_list(L, -1, "plot: y");
  lua_pop(L, 1);
  lua_getfield(L, 1, "x");
  if (lua_isnil(L, -1))
    for (std::size_t i = 0; i < s.y.size(); ++i) s.x.push_back(static_cast<double>(i + 1));
  else
    s.x = number_list(L, -1, "plot: x");
  lua_pop(L, 1);
  s.label = opt_str(L, 1, "label", p.ylabel);
  return s;
}

// series = { {x = ..., y = ..., label = ...}, ... }: several curves
void curve_list(lua_State* L, render::PlotSpec& p) {
  lua_getfield(L, 1, "series");
  const int t = lua_gettop(L);
  const auto n = static_cast<lua_Integer>(lua_rawlen(L, t));
  if (n == 0) fail("plot: series must be a non-empty list of { x = ..., y = ..., label = ... }");
  for (lua_Integer i = 1; i <= n; ++i) {
    lua_rawgeti(L, t, i);
    const int e = lua_gettop(L);
    const std::string what = strf("plot: series[%lld]", static_cast<long long>(i));
    if (lua_type(L, e) != LUA_TTABLE) fail(what + " must be a table { x = ..., y = ..., label = ... }");
    check_keys(L, e, what, {"x", "y", "label"});
    render::PlotSeries s;
    lua_getfield(L, e, "x");
    s.x = number_list(L, -1, what + ".x");
    lua_pop(L, 1);
    lua_getfield(L, e, "y");
    s.y = number_list(L, -1, what + ".y");
    lua_pop(L, 1);
    s.label = opt_str(L, e, "label", "");
    p.series.push_back(std::move(s));
    lua_pop(L, 1);
  }
  lua_pop(L, 1);
}

int l_plot(lua_State* L) {
  check_opts(L, 1, spec_of("plot"));
  render::PlotSpec p;
  plot_common(L, 1, p, "plot");
  const bool xy = has(L, 1, "y"), many = has(L, 1, "series");
  if (xy == many) fail("plot: give x and y, or series = { {x = ..., y = ..., label = ...}, ... } (one of them)");
  if (xy)
    p.series.push_back(xy_curve(L, p));
  else
    curve_list(L, p);
  render::plot(p);
  lua_pushstring(L, p.file.c_str());
  return 1;
}

int w_plot(lua_State* L) {
  LWorld* lw = check_world(L, 1);
  check_opts(L, 2, spec_of("plot_series"));
  if (!lw->ctx) fail("plot: no run file (scree run opens one)");
  const std::string name = opt_str(L, 2, "series", "");
  io::H5Run& f = lw->ctx->file();
  const int id = f.find_series(name);
  if (id < 0) fail("plot: this run has no series '" + name + "' (make one with w:series)");
  const std::string xcol = opt_str(L, 2, "x", "");
  std::vector<std::string> ycols;
  lua_getfield(L, 2, "y");
  if (lua_type(L, -1) == LUA_TSTRING) {
    ycols.emplace_back(lua_tostring(L, -1));
  } else if (lua_type(L, -1) == LUA_TTABLE) {
    const auto n = static_cast<lua_Integer>(lua_rawlen(L, -1));
    for (lua_Integer i = 1; i <= n; ++i) {
      lua_rawgeti(L, -1, i);
      if (lua_type(L, -1) != LUA_TSTRING) fail("plot: y must list column names (got " + describe(L, -1) + ")");
      ycols.emplace_back(lua_tostring(L, -1));
      lua_pop(L, 1);
    }
  }
  lua_pop(L, 1);
  if (ycols.empty()) fail("plot: y must be a column name or a list of them");
  render::PlotSpec p;
  p.title = name;
  p.xlabel = xcol;
  if (ycols.size() == 1) p.ylabel = ycols[0];
  plot_common(L, 2, p, "plot");
  const std::vector<double> x = f.column(id, xcol);
  if (x.empty()) fail("plot: series '" + name + "' has no rows yet");
  for (const auto& c : ycols) p.series.push_back({x, f.column(id, c), c});
  render::plot(p);
  lua_pushstring(L, p.file.c_str());
  return 1;
}

}  // namespace

void open_render(lua_State* L, int lib) {
  add_methods(L, kWorldMT, {{"snapshot", guarded<w_snapshot>}, {"plot", guarded<w_plot>}});
  add_functions(L, lib, {{"plot", guarded<l_plot>}});
}

}  // namespace scree::lua
