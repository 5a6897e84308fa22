// w:bond, w:bond_all, w:bond_breaks and the bond's fields.
#include "lua/wrap.hpp"

#include "engine/core/log.hpp"
#include "lua/runtime.hpp"

namespace scree::lua {

namespace {

// the bond options shared by w:bond and w:bond_all
BondSpec bond_spec(lua_State* L, int idx, const char* call) {
  BondSpec s;
  const std::string kind = opt_str(L, idx, "kind", "parallel");
  if (kind == "parallel")
    s.kind = BondKind::parallel;
  else if (kind == "contact")
    s.kind = BondKind::contact;
  else
    fail(std::string(call) + ": kind must be \"parallel\" or \"contact\" (got \"" + kind + "\")");
  s.kn = opt_num(L, idx, "kn", 0);
  s.ks = opt_num(L, idx, "ks", 0);
  s.radius = opt_num(L, idx, "radius", 1);
  s.gap = opt_num(L, idx, "gap", 0);
  lua_getfield(L, idx, "strength");
  if (lua_type(L, -1) == LUA_TTABLE) {
    for (const char* k : {"normal", "shear"}) {
      lua_getfield(L, -1, k);
      if (!lua_isnil(L, -1) && lua_type(L, -1) != LUA_TNUMBER)
        fail(std::string(call) + ": strength." + k + " must be a number (got " + describe(L, -1) + ")");
      if (!lua_isnil(L, -1)) (std::string(k) == "normal" ? s.normal_strength : s.shear_strength) = lua_tonumber(L, -1);
      lua_pop(L, 1);
    }
    lua_pushnil(L);
    while (lua_next(L, -2) != 0) {
      const std::string key = lua_type(L, -2) == LUA_TSTRING ? lua_tostring(L, -2) : "?";
      lua_pop(L, 1);
      if (key != "normal" && key != "shear") fail(std::string(call) + ": strength has no field '" + key + "' (fields: normal, shear)");
    }
  } else if (!lua_isnil(L, -1)) {
    fail(std::string(call) + ": strength must be { normal = , shear = } (got " + describe(L, -1) + ")");
  }
  lua_pop(L, 1);
  return s;
}

void push_bond(lua_State* L, int world_idx, World* w, std::int64_t id) { push_child(L, kBondMT, world_idx, LBond{w, id}); }

int w_bond(lua_State* L) {
  LWorld* lw = check_world(L, 1);
  check_opts(L, 2, spec_of("bond"));
  lua_getfield(L, 2, "a");
  LBall* ba = check_ball(L, -1);
  if (ba->w != lw->w) fail("bond: ball a belongs to another world");
  const Handle a = ba->h;
  lua_getfield(L, 2, "b");
  LBall* bb = check_ball(L, -1);
  if (bb->w != lw->w) fail("bond: ball b belongs to another world");
  const Handle b = bb->h;
  lua_pop(L, 2);
  const BondSpec s = bond_spec(L, 2, "bond");
  push_bond(L, 1, lw->w, lw->w->add_bond(a, b, s));
  return 1;
}

int w_bond_all(lua_State* L) {
  LWorld* lw = check_world(L, 1);
  check_opts(L, 2, spec_of("bond_all"));
  const BondSpec s = bond_spec(L, 2, "bond_all");
  std::vector<Handle> group;
  lua_getfield(L, 2, "balls");
  const bool has_group = !lua_isnil(L, -1);
  if (has_group) {
    if (lua_type(L, -1) != LUA_TTABLE) fail("bond_all: balls must be a group or a list of balls (got " + describe(L, -1) + ")");
    for (lua_Integer k = 1; k <= static_cast<lua_Integer>(lua_rawlen(L, -1)); ++k) {
      lua_rawgeti(L, -1, k);
      {
        LBall* gb = check_ball(L, -1);
        if (gb->w != lw->w) fail("bond_all: a ball of balls belongs to another world");
        group.push_back(gb->h);
      }
      lua_pop(L, 1);
    }
  }
  lua_pop(L, 1);
  lua_pushinteger(L, static_cast<lua_Integer>(lw->w->bond_all(s, has_group ? &group : nullptr)));
  return 1;
}

int w_bond_breaks(lua_State* L) {
  LWorld* lw = check_world(L, 1);
  const auto& log = lw->w->bond_breaks();
  lua_createtable(L, static_cast<int>(log.size()), 0);
  for (std::size_t k = 0; k < log.size(); ++k) {
    const BondBreak& e = log[k];
    lua_createtable(L, 0, 9);
    auto set = [&](const char* name, double v) {
      lua_pushnumber(L, v);
      lua_setfield(L, -2, name);
    };
    auto seti = [&](const char* name, std::int64_t v) {
      lua_pushinteger(L, static_cast<lua_Integer>(v));
      lua_setfield(L, -2, name);
    };
    seti("step", e.step);
    set("time", e.time);
    seti("bond", e.bond);
    seti("a", e.id_a);
    seti("b", e.id_b);
    lua_pushstring(L, e.tension ? "tension" : "shear");
    lua_setfield(L, -2, "cause");
    set("sigma", e.sigma);
    set("tau", e.tau);
    set("energy", e.energy);
    lua_rawseti(L, -2, static_cast<lua_Integer>(k + 1));
  }
  return 1;
}

int bond_index(lua_State* L) {
  auto* h = static_cast<LBond*>(luaL_testudata(L, 1, kBondMT));
  if (!h) fail("expected a bond");
  const std::string k = lua_tostring(L, 2) ? lua_tostring(L, 2) : "?";
  const Bond* b = h->w->find_bond(h->id);
  if (k == "id") {
    lua_pushinteger(L, static_cast<lua_Integer>(h->id));
    return 1;
  }
  if (k == "intact") {
    lua_pushboolean(L, b != nullptr);
    return 1;
  }
  if (!b) {
    for (const BondBreak& e : h->w->bond_breaks())
      if (e.bond == h->id)
        fail(strf("bond %lld broke at step %lld (%s)", static_cast<long long>(h->id), static_cast<long long>(e.step),
                  e.tension ? "tension" : "shear"));
    fail(strf("bond %lld was removed with one of its balls", static_cast<long long>(h->id)));
  }
  if (k == "a" || k == "b") {
    lua_getiuservalue(L, 1, 1);
    push_ball(L, -1, h->w, k == "a" ? Handle{b->slot_a, b->gen_a} : Handle{b->slot_b, b->gen_b});
  } else if (k == "kind")
    lua_pushstring(L, b->kind == BondKind::parallel ? "parallel" : "contact");
  else if (k == "kn")
    lua_pushnumber(L, b->kn);
  else if (k == "ks")
    lua_pushnumber(L, b->ks);
  else if (k == "radius")
    lua_pushnumber(L, b->R);
  else if (k == "normal_force")
    lua_pushnumber(L, b->fn);
  else if (k == "shear_force")
    push_vec(L, b->fs);
  else if (k == "twist")
    lua_pushnumber(L, b->mt);
  else if (k == "bending")
    push_vec(L, b->mb);
  else if (k == "sigma")
    lua_pushnumber(L, b->sigma);
  else if (k == "tau")
    lua_pushnumber(L, b->tau);
  else if (k == "strain")
    lua_pushnumber(L, b->strain());
  else
    fail("bond has no field '" + k +
         "' (fields: id, intact, a, b, kind, kn, ks, radius, normal_force, shear_force, twist, bending, sigma, tau, strain)");
  return 1;
}

}  // namespace

void open_bond(lua_State* L, int) {
  make_meta(L, kBondMT, {{"__index", guarded<bond_index>}}, {});
  add_methods(L, kWorldMT, {{"bond", guarded<w_bond>}, {"bond_all", guarded<w_bond_all>}, {"bond_breaks", guarded<w_bond_breaks>}});
}

}  // namespace scree::lua
