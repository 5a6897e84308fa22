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
  if (!(m.kn > 0) && !(m.young > 0)) fail("material '" + m.name + "': give kn (linear model) or young and poisson (Hertzian models)");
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

// the model's parameters, from the contact-model table: each given key must be one the model
// takes, numbers and names go in first, then the checks across them
void contact_params_from(lua_State* L, ContactSpec& s) {
  for (const ContactParam* prm : contact_params())
    if (has(L, 2, std::string(prm->key).c_str())) require_model_param(s.model, prm->key);
  for (const ContactParam* prm : contact_params()) {
    const std::string k(prm->key);
    if (!has(L, 2, k.c_str())) continue;
    if (prm->kind == ParamKind::number)
      apply_contact_param(s, k, opt_num(L, 2, k.c_str(), 0));
    else if (prm->kind == ParamKind::choice)
      apply_contact_param(s, k, std::string_view(opt_str(L, 2, k.c_str(), "")));
  }
  check_contact_spec(s);
}

// a critical-damping ratio in the parameter's range
double damping_ratio(lua_State* L, int idx, const ContactParam& prm, const char* what) {
  const std::string k(prm.key);
  if (lua_type(L, idx) != LUA_TNUMBER) fail("contact: " + k + " " + what + " must be a number (got " + describe(L, idx) + ")");
  const double z = lua_tonumber(L, idx);
  if (!(z >= prm.lo && z <= prm.hi))
    fail("contact: " + k + " " + what + " must be a critical-damping ratio in [" + fmt_num(prm.lo) + ", " + fmt_num(prm.hi) + "] (got " + fmt_num(z) +
         ")");
  return z;
}

// unknown keys of a damping table, named with the accepted ones
void damping_keys(lua_State* L, int t, const std::string& what, const char* a, const char* b, const char* accepted) {
  lua_pushnil(L);
  while (lua_next(L, t)) {
    const char* k = lua_type(L, -2) == LUA_TSTRING ? lua_tostring(L, -2) : "?";
    if (std::strcmp(k, a) && (!b || std::strcmp(k, b))) fail("contact: " + what + ": unknown option '" + k + "' (accepted: " + accepted + ")");
    lua_pop(L, 1);
  }
}

// a ratio table, { viscous = zeta } or { viscous = { normal = , shear = } } (the dashpots)
void contact_ratios(lua_State* L, const ContactParam& prm, ContactSpec& s) {
  const std::string k(prm.key);
  lua_getfield(L, 2, k.c_str());
  if (!lua_isnil(L, -1)) {
    const int d = lua_gettop(L);
    damping_keys(L, d, k, "viscous", nullptr, "viscous");
    lua_getfield(L, d, "viscous");
    if (lua_type(L, -1) == LUA_TNUMBER) {
      apply_contact_param(s, k, damping_ratio(L, -1, prm, "viscous"));
    } else if (lua_type(L, -1) == LUA_TTABLE) {
      const int v = lua_gettop(L);
      damping_keys(L, v, k + ".viscous", "normal", "shear", "normal, shear");
      lua_getfield(L, v, "normal");
      if (!lua_isnil(L, -1)) apply_contact_param(s, k, RatioPart::normal, damping_ratio(L, -1, prm, "viscous.normal"));
      lua_getfield(L, v, "shear");
      if (!lua_isnil(L, -1)) apply_contact_param(s, k, RatioPart::shear, damping_ratio(L, -1, prm, "viscous.shear"));
      lua_pop(L, 2);
    } else if (!lua_isnil(L, -1)) {
      fail("contact: " + k + ".viscous must be a number or { normal = , shear = } (got " + describe(L, -1) + ")");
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
  s.model = opt_str(L, 2, "model", s.model);
  contact_model_index(s.model);  // names the registered ones if unknown
  contact_params_from(L, s);
  for (const ContactParam* prm : contact_params())
    if (prm->kind == ParamKind::ratios) contact_ratios(L, *prm, s);
  lw->w->set_contact(s);
  return 0;
}

int mat_index(lua_State* L) {
  auto* m = static_cast<LMat*>(luaL_testudata(L, 1, kMatMT));
  if (!m) fail("expected a material");
  const Material& x = m->w->materials()[m->idx];
  const std::string k = lua_tostring(L, 2) ? lua_tostring(L, 2) : "?";
  if (k == "name")
    lua_pushstring(L, x.name.c_str());
  else if (k == "density")
    lua_pushnumber(L, x.density);
  else if (k == "kn")
    lua_pushnumber(L, x.kn);
  else if (k == "ks")
    lua_pushnumber(L, x.ks);
  else if (k == "friction")
    lua_pushnumber(L, x.friction);
  else if (k == "local_damping")
    lua_pushnumber(L, x.local_damping);
  else if (k == "young")
    lua_pushnumber(L, x.young);
  else if (k == "poisson")
    lua_pushnumber(L, x.poisson);
  else
    fail("material has no field '" + k + "' (fields: name, density, kn, ks, friction, local_damping, young, poisson)");
  return 1;
}

int mat_newindex(lua_State* L) {
  auto* m = static_cast<LMat*>(luaL_testudata(L, 1, kMatMT));
  if (!m) fail("expected a material");
  const std::string k = lua_tostring(L, 2) ? lua_tostring(L, 2) : "?";
  if (lua_type(L, 3) != LUA_TNUMBER) fail("material." + k + " must be a number (got " + describe(L, 3) + ")");
  const double v = lua_tonumber(L, 3);
  Material& x = m->w->materials().mutable_material(m->idx);
  // the ranges of w:material's options
  if (k == "friction") {
    check_value(spec_of("material"), k, v, "material." + k);
    x.friction = v;
  } else if (k == "local_damping") {
    check_value(spec_of("material"), k, v, "material." + k);
    x.local_damping = v;
  } else if (k == "kn" || k == "ks") {
    check_value(spec_of("material"), k, v, "material." + k);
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
