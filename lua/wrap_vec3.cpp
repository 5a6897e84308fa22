// scree.vec3: a 3-vector userdata with arithmetic and methods.
#include "lua/wrap.hpp"

#include <cstdio>
#include <cstring>

#include "lua/runtime.hpp"

namespace scree::lua {

namespace {

double* check_vecud(lua_State* L, int idx) {
  auto* p = static_cast<double*>(luaL_testudata(L, idx, kVecMT));
  if (!p) fail("expected a vec3 (got " + describe(L, idx) + ")");
  return p;
}

int l_vec3(lua_State* L) {
  if (lua_gettop(L) == 1) {
    push_vec(L, check_vec(L, 1, "vec3"));
    return 1;
  }
  Vec3 v;
  for (int c = 0; c < 3; ++c) {
    if (lua_type(L, c + 1) != LUA_TNUMBER) fail("vec3: component " + std::to_string(c + 1) + " must be a number (got " + describe(L, c + 1) + ")");
    v[c] = lua_tonumber(L, c + 1);
  }
  push_vec(L, v);
  return 1;
}

int vec_index(lua_State* L) {
  const double* p = check_vecud(L, 1);
  if (lua_type(L, 2) == LUA_TNUMBER) {
    const lua_Integer i = lua_tointeger(L, 2);
    if (i < 1 || i > 3) fail("vec3 index must be 1, 2 or 3 (got " + describe(L, 2) + ")");
    lua_pushnumber(L, p[i - 1]);
    return 1;
  }
  const char* k = lua_tostring(L, 2);
  if (!k) fail("vec3: bad key");
  if (!std::strcmp(k, "x"))
    lua_pushnumber(L, p[0]);
  else if (!std::strcmp(k, "y"))
    lua_pushnumber(L, p[1]);
  else if (!std::strcmp(k, "z"))
    lua_pushnumber(L, p[2]);
  else {
    luaL_getmetatable(L, kVecMT);
    lua_getfield(L, -1, "methods");
    lua_getfield(L, -1, k);
    if (lua_isnil(L, -1)) fail(std::string("vec3 has no field '") + k + "' (x, y, z, 1-3, norm, dot, cross, unit)");
  }
  return 1;
}

int vec_add(lua_State* L) {
  push_vec(L, check_vec(L, 1, "vec3 +") + check_vec(L, 2, "vec3 +"));
  return 1;
}

int vec_sub(lua_State* L) {
  push_vec(L, check_vec(L, 1, "vec3 -") - check_vec(L, 2, "vec3 -"));
  return 1;
}

int vec_mul(lua_State* L) {
  if (lua_type(L, 1) == LUA_TNUMBER)
    push_vec(L, lua_tonumber(L, 1) * check_vec(L, 2, "vec3 *"));
  else if (lua_type(L, 2) == LUA_TNUMBER)
    push_vec(L, lua_tonumber(L, 2) * check_vec(L, 1, "vec3 *"));
  else
    fail("vec3 * needs a number on one side (use v:dot(u) or v:cross(u))");
  return 1;
}

int vec_div(lua_State* L) {
  if (lua_type(L, 2) != LUA_TNUMBER) fail("vec3 / needs a number divisor");
  push_vec(L, check_vec(L, 1, "vec3 /") / lua_tonumber(L, 2));
  return 1;
}

int vec_unm(lua_State* L) {
  push_vec(L, -check_vec(L, 1, "vec3"));
  return 1;
}

int vec_eq(lua_State* L) {
  lua_pushboolean(L, check_vec(L, 1, "vec3") == check_vec(L, 2, "vec3"));
  return 1;
}

int vec_tostring(lua_State* L) {
  const double* p = check_vecud(L, 1);
  char b[128];
  std::snprintf(b, sizeof b, "vec3(%.9g, %.9g, %.9g)", p[0], p[1], p[2]);
  lua_pushstring(L, b);
  return 1;
}

int vec_len(lua_State* L) {
  lua_pushinteger(L, 3);
  return 1;
}

int vec_norm(lua_State* L) {
  lua_pushnumber(L, check_vec(L, 1, "vec3").norm());
  return 1;
}

int vec_dot(lua_State* L) {
  lua_pushnumber(L, check_vec(L, 1, "vec3").dot(check_vec(L, 2, "dot: argument")));
  return 1;
}

int vec_cross(lua_State* L) {
  push_vec(L, check_vec(L, 1, "vec3").cross(check_vec(L, 2, "cross: argument")));
  return 1;
}

int vec_unit(lua_State* L) {
  const Vec3 v = check_vec(L, 1, "vec3");
  if (v.norm() == 0) fail("vec3:unit() of a zero vector");
  push_vec(L, v.normalized());
  return 1;
}

}  // namespace

void open_vec3(lua_State* L, int lib) {
  make_meta(L, kVecMT,
            {{"__index", guarded<vec_index>},
             {"__add", guarded<vec_add>},
             {"__sub", guarded<vec_sub>},
             {"__mul", guarded<vec_mul>},
             {"__div", guarded<vec_div>},
             {"__unm", guarded<vec_unm>},
             {"__eq", guarded<vec_eq>},
             {"__len", vec_len},
             {"__tostring", guarded<vec_tostring>}},
            {{"norm", guarded<vec_norm>}, {"dot", guarded<vec_dot>}, {"cross", guarded<vec_cross>}, {"unit", guarded<vec_unit>}});
  add_functions(L, lib, {{"vec3", guarded<l_vec3>}});
}

}  // namespace scree::lua
