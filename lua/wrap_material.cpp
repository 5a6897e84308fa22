// w:material, w:contact (the pair table) and the material's fields.
#include "lua/wrap.hpp"

#include <cstring>

#include "engine/contact/registry.hpp"
#include "lua/runtime.hpp"

namespace scree::lua {

namespace {

int w_material(lua_State* L) {
  LWorld* lw = check_world(L, 1);
  check_opts(L, 2, spec_of("material"));
  Material m;  // what is not given keeps the engine's default (ks: kn)
  m.name = opt_str(L, 2, "name", "");
  if (m.name.empty()) fail("material: name must not be empty");
  m.density = opt_num(L, 2, "density", m.density);
  m.kn = opt_num(L, 2, "kn", m.kn);
  m.ks = opt_num(L, 2, "ks", m.ks);
  m.friction = opt_num(L, 2, "friction", m.friction);
  m.local_damping = opt_num(L, 2, "local_damping", m.local_damping);
  m.young = opt_num(L, 2, "young", m.young);
  m.poisson = opt_num(L, 2, "poisson", m.poisson);
  if (!(m.kn > 0) && !(m.young > 0))
    fail("material '" + m.name + "': give kn (linear model) or young and poisson (Hertzian models)");
  const std::int32_t idx = lw->w->add_material(m);
  push_child(L, kMatMT, 1, LMat{lw->w, idx});
  return 1;
}

// between = { a, b }: the pair's two materials
void contact_between(lua_State* L, World& w, ContactSpec& s) {
  lua_getfield(L, 2, "between");
  if (lua_rawlen(L, -1) != 2) fail("contact: between must list two materials (got " + std::to_string(lua_rawlen(L, -1)) + ")");
  lua_rawgeti(L, -1, 1);
  s.a = to_material(L, -1, w, "contact: between[1]");
  lua_pop(L, 1);
  lua_rawgeti(L, -1, 2);
  s.b = to_material(L, -1, w, "contact: between[2]");
  lua_pop(L, 2);
}

// an option the model does not take is an error naming those it takes
void check_model_takes(lua_State* L, const std::string& model) {
  const auto& row = contact_models()[static_cast<std::size_t>(contact_model_index(model))];  // names the registered ones if unknown
  for (const char* k : {"kn", "ks", "friction", "damping", "restitution", "rolling", "unload_growth", "termination", "gamma"}) {
    if (!has(L, 2, k)) continue;
    bool takes = false;
    std::string list;
    for (const auto& prm : row.params) {
      takes = takes || prm.name == k;
      list += (list.empty() ? "" : ", ") + std::string(prm.name);
    }
    if (!takes) fail("contact: model '" + model + "' does not take " + k + " (it takes: " + list + ")");
  }
}

// a critical-damping ratio in [0, 1]
double damping_ratio(lua_State* L, int idx, const char* what) {
  if (lua_type(L, idx) != LUA_TNUMBER) fail(std::string("contact: damping ") + what + " must be a number (got " + describe(L, idx) + ")");
  const double z = lua_tonumber(L, idx);
  if (!(z >= 0 && z <= 1)) fail(std::string("contact: damping ") + what + " must be a critical-damping ratio in [0, 1] (got " + fmt_num(z) + ")");
  return z;
}

// unknown keys of a damping table, named with the accepted ones
void damping_keys(lua_State* L, int t, const char* what, const char* a, const char* b, const char* accepted) {
  lua_pushnil(L);
  while (lua_next(L, t)) {
    const char* k = lua_type(L, -2) == LUA_TSTRING ? lua_tostring(L, -2) : "?";
    if (std::strcmp(k, a) && (!b || std::strcmp(k, b)))
      fail(std::string("contact: ") + what + ": unknown option '" + k + "' (accepted: " + accepted + ")");
    lua_pop(L, 1);
  }
}

// damping = { viscous = zeta } or { viscous = { normal = , shear = } }: the dashpot ratios
void contact_damping(lua_State* L, ContactSpec& s) {
  lua_getfield(L, 2, "damping");
  if (!lua_isnil(L, -1)) {
    const int d = lua_gettop(L);
    damping_keys(L, d, "damping", "viscous", nullptr, "viscous");
    lua_getfield(L, d, "viscous");
    if (lua_type(L, -1) == LUA_TNUMBER) {
      s.damping_normal = s.damping_shear = damping_ratio(L, -1, "viscous");
    } else if (lua_type(L, -1) == LUA_TTABLE) {
      const int v = lua_gettop(L);
      damping_keys(L, v, "damping.viscous", "normal", "shear", "normal, shear");
      lua_getfield(L, v, "normal");
      if (!lua_isnil(L, -1)) s.damping_normal = damping_ratio(L, -1, "viscous.normal");
      lua_getfield(L, v, "shear");
      if (!lua_isnil(L, -1)) s.damping_shear = damping_ratio(L, -1, "viscous.shear");
      lua_pop(L, 2);
    } else if (!lua_isnil(L, -1)) {
      fail("contact: damping.viscous must be a number or { normal = , shear = } (got " + describe(L, -1) + ")");
    }
    lua_pop(L, 1);
  }
  lua_pop(L, 1);
}

int w_contact(lua_State* L) {
  LWorld* lw = check_world(L, 1);
  check_opts(L, 2, spec_of("contact"));
  ContactSpec s;
  contact_between(L, *lw->w, s);
  s.model = opt_str(L, 2, "model", "linear");
  check_model_takes(L, s.model);
  if (has(L, 2, "restitution")) s.restitution = opt_num(L, 2, "restitution", 1);
  s.rolling = opt_num(L, 2, "rolling", 0);
  if (has(L, 2, "unload_growth")) s.unload_growth = opt_num(L, 2, "unload_growth", 0);
  if (has(L, 2, "gamma")) s.gamma = opt_num(L, 2, "gamma", 1.0 / 3.0);
  if (has(L, 2, "termination")) {
    const std::string t = opt_str(L, 2, "termination", "overlap");
    if (t != "overlap" && t != "force") fail("contact: termination must be \"overlap\" or \"force\" (got \"" + t + "\")");
    s.end_at_zero_force = t == "force";
  }
  if (s.unload_growth && s.restitution) fail("contact: give restitution (mode 1) or unload_growth (mode 2), not both");
  if (has(L, 2, "kn")) s.kn = opt_num(L, 2, "kn", 0);
  if (has(L, 2, "ks")) s.ks = opt_num(L, 2, "ks", 0);
  if (has(L, 2, "friction")) s.friction = opt_num(L, 2, "friction", 0);
  contact_damping(L, s);
  lw->w->set_contact(s);
  return 0;
}

int mat_index(lua_State* L) {
  auto* m = static_cast<LMat*>(luaL_testudata(L, 1, kMatMT));
  if (!m) fail("expected a material");
  const Material& x = m->w->materials()[m->idx];
  const std::string k = lua_tostring(L, 2) ? lua_tostring(L, 2) : "?";
  if (k == "name") lua_pushstring(L, x.name.c_str());
  else if (k == "density") lua_pushnumber(L, x.density);
  else if (k == "kn") lua_pushnumber(L, x.kn);
  else if (k == "ks") lua_pushnumber(L, x.ks);
  else if (k == "friction") lua_pushnumber(L, x.friction);
  else if (k == "local_damping") lua_pushnumber(L, x.local_damping);
  else if (k == "young") lua_pushnumber(L, x.young);
  else if (k == "poisson") lua_pushnumber(L, x.poisson);
  else fail("material has no field '" + k + "' (fields: name, density, kn, ks, friction, local_damping, young, poisson)");
  return 1;
}

int mat_newindex(lua_State* L) {
  auto* m = static_cast<LMat*>(luaL_testudata(L, 1, kMatMT));
  if (!m) fail("expected a material");
  const std::string k = lua_tostring(L, 2) ? lua_tostring(L, 2) : "?";
  if (lua_type(L, 3) != LUA_TNUMBER) fail("material." + k + " must be a number (got " + describe(L, 3) + ")");
  const double v = lua_tonumber(L, 3);
  Material& x = m->w->materials().mutable_material(m->idx);
  if (k == "friction") {
    if (!(v >= 0)) fail("material.friction must be >= 0 (got " + fmt_num(v) + ")");
    x.friction = v;
  } else if (k == "local_damping") {
    if (!(v >= 0 && v < 1)) fail("material.local_damping must be in [0, 1) (got " + fmt_num(v) + ")");
    x.local_damping = v;
  } else if (k == "kn" || k == "ks") {
    if (!(v > 0)) fail("material." + k + " must be > 0 (got " + fmt_num(v) + ")");
    (k == "kn" ? x.kn : x.ks) = v;
  } else {
    fail("material field '" + k + "' cannot be set (settable: friction, local_damping, kn, ks)");
  }
  m->w->touch_balls(false);
  return 0;
}

}  // namespace

void open_material(lua_State* L, int) {
  make_meta(L, kMatMT, {{"__index", guarded<mat_index>}, {"__newindex", guarded<mat_newindex>}}, {});
  add_methods(L, kWorldMT, {{"material", guarded<w_material>}, {"contact", guarded<w_contact>}});
}

}  // namespace scree::lua
