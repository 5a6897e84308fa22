// Clump templates (w:clump_template, w:rock_shapes), w:clump, w:clumps and their fields.
#include "lua/wrap.hpp"

#include <array>
#include <memory>

#include "engine/core/log.hpp"
#include "engine/generate/rock_shapes.hpp"
#include "engine/geometry/mesh.hpp"
#include "engine/query/summary.hpp"
#include "lua/runtime.hpp"
#include "lua/sandbox.hpp"

namespace scree::lua {

namespace {

// fill = { mesh = m | file = "rock.stl", ... }: spheres that fill a closed shape (a w:mesh, or an STL file read here)
std::shared_ptr<const TriMesh> fill_spheres(lua_State* L, ClumpTemplate& t) {
  lua_getfield(L, 2, "fill");
  if (lua_type(L, -1) != LUA_TTABLE)
    fail("clump_template: fill must be a table { mesh = m | file = \"rock.stl\", count =, coverage =, resolution =, scale = }");
  check_keys(L, -1, "clump_template: fill", {"mesh", "file", "scale", "count", "coverage", "resolution"});
  std::shared_ptr<const TriMesh> mesh;
  if (has(L, -1, "mesh")) {
    lua_getfield(L, -1, "mesh");
    LMesh* lm = check_mesh(L, -1, "clump_template: fill.mesh");
    mesh = lm->w->meshes()[lm->idx].mesh;
    lua_pop(L, 1);
  } else if (has(L, -1, "file")) {
    const std::string file = opt_str(L, -1, "file", "");
    check_read(file, "clump_template: fill.file");
    mesh = std::make_shared<TriMesh>(make_mesh(read_stl(file, opt_num(L, -1, "scale", 1.0))));
  } else {
    fail("clump_template: fill needs mesh = m or file = \"name.stl\"");
  }
  const int count = static_cast<int>(opt_num(L, -1, "count", 20));
  const double coverage = opt_num(L, -1, "coverage", 0.95);
  const int res = static_cast<int>(opt_num(L, -1, "resolution", 24));
  lua_pop(L, 1);
  try {
    t.spheres = fill_mesh(*mesh, count, coverage, res);
  } catch (const Error& e) {
    fail(std::string(e.what()) + " (template '" + t.name + "')");
  }
  return mesh;
}

// spheres = { {x, y, z, r}, ... }
void sphere_list(lua_State* L, ClumpTemplate& t) {
  lua_getfield(L, 2, "spheres");
  const auto n = static_cast<lua_Integer>(lua_rawlen(L, -1));
  if (n == 0) fail("clump_template: spheres is empty: give { {x, y, z, r}, ... }");
  for (lua_Integer k = 1; k <= n; ++k) {
    lua_rawgeti(L, -1, k);
    if (lua_type(L, -1) != LUA_TTABLE || lua_rawlen(L, -1) != 4)
      fail(strf("clump_template: spheres[%lld] must be {x, y, z, r} (got ", static_cast<long long>(k)) + describe(L, -1) + ")");
    std::array<double, 4> s{};
    for (int c = 0; c < 4; ++c) {
      lua_rawgeti(L, -1, c + 1);
      if (lua_type(L, -1) != LUA_TNUMBER) fail(strf("clump_template: spheres[%lld][%d] must be a number", static_cast<long long>(k), c + 1));
      s[static_cast<std::size_t>(c)] = lua_tonumber(L, -1);
      lua_pop(L, 1);
    }
    t.spheres.push_back(s);
    lua_pop(L, 1);
  }
  lua_pop(L, 1);
}

// mass = "union" | "sum" of an option table at idx
MassConvention mass_convention(lua_State* L, int idx, const char* call) {
  const std::string m = opt_str(L, idx, "mass", "union");
  if (m == "union") return MassConvention::exact_union;
  if (m == "sum") return MassConvention::sum;
  fail(std::string(call) + ": mass must be \"union\" or \"sum\" (got \"" + m + "\")");
}

const char* mass_name(MassConvention m) { return m == MassConvention::sum ? "sum" : "union"; }

int w_clump_template(lua_State* L) {
  LWorld* lw = check_world(L, 1);
  check_opts(L, 2, spec_of("clump_template"));
  ClumpTemplate t;
  t.name = opt_str(L, 2, "name", "");
  t.mass = mass_convention(L, 2, "clump_template");
  if (has(L, 2, "fill") == has(L, 2, "spheres"))
    fail("clump_template: give spheres = { ... } or fill = { mesh = m | file = ..., ... } (one of them)");
  if (!has(L, 2, "fill")) {
    sphere_list(L, t);
    push_child(L, kTemplateMT, 1, LTemplate{lw->w, lw->w->add_clump_template(t)});
    return 1;
  }
  const std::shared_ptr<const TriMesh> mesh = fill_spheres(L, t);
  const std::size_t idx = lw->w->add_clump_template(t);
  const ClumpTemplate& made = lw->w->clump_templates()[idx];
  const double mv = mass_properties(*mesh).volume;
  log_line(LogLevel::info, strf("clump template '%s': %zu spheres fill the shape; their union is %.1f %% of its volume (%.4g of %.4g m^3)",
                                t.name.c_str(), made.spheres.size(), 100 * made.union_volume / mv, made.union_volume, mv));
  push_child(L, kTemplateMT, 1, LTemplate{lw->w, idx});
  return 1;
}

int template_index(lua_State* L) {
  auto* h = static_cast<LTemplate*>(luaL_testudata(L, 1, kTemplateMT));
  if (!h) fail("expected a clump template");
  const ClumpTemplate& t = h->w->clump_templates()[h->idx];
  const std::string k = lua_tostring(L, 2) ? lua_tostring(L, 2) : "?";
  if (k == "name")
    lua_pushstring(L, t.name.c_str());
  else if (k == "count")
    lua_pushinteger(L, static_cast<lua_Integer>(t.spheres.size()));
  else if (k == "volume")
    lua_pushnumber(L, t.props.volume);
  else if (k == "union_volume")
    lua_pushnumber(L, t.union_volume);
  else if (k == "mass")
    lua_pushstring(L, mass_name(t.mass));
  else if (k == "centroid")
    push_vec(L, t.props.centroid);
  else if (k == "inertia")
    push_mat3(L, t.props.inertia);
  else if (k == "error")
    lua_pushnumber(L, t.props.error);
  else if (k == "method")
    lua_pushstring(L, t.props.method.c_str());
  else if (k == "bound")
    lua_pushnumber(L, t.bound);
  else
    fail("clump template has no field '" + k +
         "' (fields: name, count, mass, volume, union_volume, centroid, inertia (unit density), error, method, bound)");
  return 1;
}

int w_clump(lua_State* L) {
  LWorld* lw = check_world(L, 1);
  check_opts(L, 2, spec_of("clump"));
  World& w = *lw->w;
  ClumpSpec s;
  lua_getfield(L, 2, "template");
  if (auto* t = static_cast<LTemplate*>(luaL_testudata(L, -1, kTemplateMT))) {
    if (t->w != lw->w) fail("clump: the template belongs to another world");
    s.tmpl = static_cast<std::int32_t>(t->idx);
  } else if (lua_type(L, -1) == LUA_TSTRING) {
    const std::string name = lua_tostring(L, -1);
    std::string known;
    for (std::size_t k = 0; k < w.clump_templates().size(); ++k) {
      if (w.clump_templates()[k].name == name) s.tmpl = static_cast<std::int32_t>(k);
      known += (k ? ", " : "") + w.clump_templates()[k].name;
    }
    if (s.tmpl < 0) fail("clump: unknown template '" + name + "' (defined: " + (known.empty() ? "none" : known) + ")");
  } else {
    fail("clump: template must be a template from w:clump_template or its name (got " + describe(L, -1) + ")");
  }
  lua_pop(L, 1);
  s.material = opt_mat(L, 2, "material", w, -1, "clump");
  s.pos = opt_vec(L, 2, "pos", Vec3::Zero(), "clump");
  lua_getfield(L, 2, "orientation");
  if (lua_type(L, -1) == LUA_TSTRING) {
    if (std::string(lua_tostring(L, -1)) != "random") fail("clump: orientation must be {w, x, y, z} or \"random\"");
    s.orientation = random_orientation(w.rng());  // uniform over rotations, from the world's seeded generator
  } else if (!lua_isnil(L, -1)) {
    s.orientation = check_quat(L, -1, "clump: orientation");
  }
  lua_pop(L, 1);
  s.vel = opt_vec(L, 2, "vel", Vec3::Zero(), "clump");
  s.spin = opt_vec(L, 2, "spin", Vec3::Zero(), "clump");
  s.scale = opt_num(L, 2, "scale", 1.0);
  const std::size_t idx = w.add_clump(s);
  push_child(L, kClumpMT, 1, LClump{lw->w, idx});
  return 1;
}

int w_rock_shapes(lua_State* L) {
  LWorld* lw = check_world(L, 1);
  MassConvention mass = MassConvention::exact_union;
  if (!lua_isnoneornil(L, 2)) {
    check_opts(L, 2, spec_of("rock_shapes"));
    mass = mass_convention(L, 2, "rock_shapes");
  }
  lua_newtable(L);
  for (ClumpTemplate t : rock_shapes()) {
    t.mass = mass;
    const std::size_t idx = lw->w->add_clump_template(t);
    push_child(L, kTemplateMT, 1, LTemplate{lw->w, idx});
    lua_setfield(L, -2, t.name.c_str());
  }
  return 1;
}

int clump_index(lua_State* L) {
  auto* h = static_cast<LClump*>(luaL_testudata(L, 1, kClumpMT));
  if (!h) fail("expected a clump");
  const Clump& c = h->w->clumps()[h->idx];
  const std::string k = lua_tostring(L, 2) ? lua_tostring(L, 2) : "?";
  if (k == "pos")
    push_vec(L, c.rb.pos());
  else if (k == "vel")
    push_vec(L, c.rb.vel());
  else if (k == "spin")
    push_vec(L, c.rb.spin());
  else if (k == "orientation")
    push_quat(L, c.rb.orientation());
  else if (k == "mass")
    lua_pushnumber(L, c.rb.mass());
  else if (k == "inertia")
    push_mat3(L, c.rb.inertia_world());
  else if (k == "moments")
    push_vec(L, c.rb.moments());
  else if (k == "force")
    push_vec(L, c.unbalanced);
  else if (k == "id")
    lua_pushinteger(L, c.id);
  else if (k == "count")
    lua_pushinteger(L, static_cast<lua_Integer>(c.slots.size()));
  else if (k == "template")
    lua_pushstring(L, h->w->clump_templates()[static_cast<std::size_t>(c.tmpl)].name.c_str());
  else if (k == "alive")
    lua_pushboolean(L, c.alive());
  else if (k == "scale")
    lua_pushnumber(L, clump_scale(*h->w, h->idx));
  else if (k == "material")
    push_child(L, kMatMT, 1, LMat{h->w, clump_material(*h->w, h->idx)});
  else
    fail("clump has no field '" + k +
         "' (fields: pos, vel, spin, orientation, mass, inertia, moments, force, id, count, template, scale, material, alive)");
  return 1;
}

int clump_newindex(lua_State* L) {
  auto* h = static_cast<LClump*>(luaL_testudata(L, 1, kClumpMT));
  if (!h) fail("expected a clump");
  Clump& c = h->w->clumps()[h->idx];
  const std::string k = lua_tostring(L, 2) ? lua_tostring(L, 2) : "?";
  if (!c.alive()) fail(strf("clump %lld was deleted", static_cast<long long>(c.id)));
  if (k == "vel")
    c.rb.set_vel(check_vec(L, 3, "clump.vel"));
  else if (k == "spin")
    c.rb.set_spin(check_vec(L, 3, "clump.spin"));
  else if (k == "pos")
    c.rb.set_pos(check_vec(L, 3, "clump.pos"));
  else if (k == "orientation")
    c.rb.set_orientation(check_quat(L, 3, "clump.orientation"));
  else
    fail("clump field '" + k + "' cannot be set (settable: pos, vel, spin, orientation)");
  h->w->touch_clumps();
  return 0;
}

int w_clumps(lua_State* L) {
  LWorld* lw = check_world(L, 1);
  ClumpFilter f;
  if (!lua_isnoneornil(L, 2)) {
    check_opts(L, 2, spec_of("clumps"));
    f.region = opt_region(L, 2, "clumps");
    f.tmpl = opt_template(L, 2, *lw->w, "clumps");
  }
  push_clumps(L, 1, lw->w, select_clumps(*lw->w, f));
  return 1;
}

}  // namespace

void open_clump(lua_State* L, int) {
  make_meta(L, kTemplateMT, {{"__index", guarded<template_index>}}, {});
  make_meta(L, kClumpMT, {{"__index", guarded<clump_index>}, {"__newindex", guarded<clump_newindex>}}, {});
  add_methods(L, kWorldMT,
              {{"clump_template", guarded<w_clump_template>},
               {"clump", guarded<w_clump>},
               {"clumps", guarded<w_clumps>},
               {"rock_shapes", guarded<w_rock_shapes>}});
}

}  // namespace scree::lua
