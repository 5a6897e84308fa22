#include "lua/runtime.hpp"

#include <cmath>
#include <cstdio>
#include <cstring>

#include "engine/core/log.hpp"
#include "engine/io/frames.hpp"

namespace scree::lua {

// ---------------------------------------------------------------- errors

thread_local char g_errbuf[4096];

int raise_errbuf(lua_State* L, bool located) {
  if (located) {
    lua_pushstring(L, g_errbuf);
  } else {
    luaL_where(L, 1);
    lua_pushstring(L, g_errbuf);
    lua_concat(L, 2);
  }
  return lua_error(L);
}

[[noreturn]] void fail(const std::string& msg) { throw Error(msg); }

std::string fmt_num(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

std::string describe(lua_State* L, int idx) {
  switch (lua_type(L, idx)) {
    case LUA_TNUMBER:
      return fmt_num(lua_tonumber(L, idx));
    case LUA_TSTRING:
      return std::string("\"") + lua_tostring(L, idx) + "\"";
    case LUA_TNIL:
      return "nil";
    case LUA_TBOOLEAN:
      return lua_toboolean(L, idx) ? "true" : "false";
    default:
      return luaL_typename(L, idx);
  }
}

// ---------------------------------------------------------------- userdata types

RunContext* g_ctx = nullptr;

LWorld* check_world(lua_State* L, int idx) {
  auto* p = static_cast<LWorld*>(luaL_testudata(L, idx, kWorldMT));
  if (!p || !p->w) fail("expected a world (did you write w.f() instead of w:f()?)");
  return p;
}

LBall* check_ball(lua_State* L, int idx) {
  auto* b = static_cast<LBall*>(luaL_testudata(L, idx, kBallMT));
  if (!b) fail("expected a ball (got " + describe(L, idx) + ")");
  return b;
}

void push_ball(lua_State* L, int world_idx, World* w, Handle h) { push_child(L, kBallMT, world_idx, LBall{w, h}); }

void push_group(lua_State* L, int world_idx, World* w, const std::vector<Handle>& hs) {
  world_idx = lua_absindex(L, world_idx);
  lua_createtable(L, static_cast<int>(hs.size()), 0);
  for (std::size_t i = 0; i < hs.size(); ++i) {
    push_ball(L, world_idx, w, hs[i]);
    lua_rawseti(L, -2, static_cast<lua_Integer>(i + 1));
  }
  luaL_setmetatable(L, kGroupMT);
}

void push_clumps(lua_State* L, int world_idx, World* w, const std::vector<std::size_t>& ks) {
  world_idx = lua_absindex(L, world_idx);
  lua_createtable(L, static_cast<int>(ks.size()), 0);
  for (std::size_t n = 0; n < ks.size(); ++n) {
    push_child(L, kClumpMT, world_idx, LClump{w, ks[n]});
    lua_rawseti(L, -2, static_cast<lua_Integer>(n + 1));
  }
}

LMesh* check_mesh(lua_State* L, int idx, const std::string& what) {
  auto* m = static_cast<LMesh*>(luaL_testudata(L, idx, kMeshMT));
  if (!m) fail(what + " must be a mesh from w:mesh (got " + describe(L, idx) + ")");
  return m;
}

LBody* check_body(lua_State* L, int idx, const std::string& what) {
  auto* b = static_cast<LBody*>(luaL_testudata(L, idx, kBodyMT));
  if (!b) fail(what + " must be a body from w:body (got " + describe(L, idx) + ")");
  return b;
}

// ---------------------------------------------------------------- values

void push_vec(lua_State* L, const Vec3& v) {
  auto* p = static_cast<double*>(lua_newuserdatauv(L, 3 * sizeof(double), 0));
  p[0] = v.x();
  p[1] = v.y();
  p[2] = v.z();
  luaL_setmetatable(L, kVecMT);
}

bool to_vec(lua_State* L, int idx, Vec3& out) {
  idx = lua_absindex(L, idx);
  if (auto* p = static_cast<double*>(luaL_testudata(L, idx, kVecMT))) {
    out = Vec3(p[0], p[1], p[2]);
    return true;
  }
  if (lua_type(L, idx) != LUA_TTABLE) return false;
  if (lua_rawlen(L, idx) == 3) {
    for (int c = 0; c < 3; ++c) {
      lua_rawgeti(L, idx, c + 1);
      if (lua_type(L, -1) != LUA_TNUMBER) {
        lua_pop(L, 1);
        return false;
      }
      out[c] = lua_tonumber(L, -1);
      lua_pop(L, 1);
    }
    return true;
  }
  // raw reads: a metamethod that raised an error here would unwind past C++ objects alive in
  // the caller (Lua's errors are longjmps), leaking them
  const char* names[3] = {"x", "y", "z"};
  for (int c = 0; c < 3; ++c) {
    lua_pushstring(L, names[c]);
    lua_rawget(L, idx);
    if (lua_type(L, -1) != LUA_TNUMBER) {
      lua_pop(L, 1);
      return false;
    }
    out[c] = lua_tonumber(L, -1);
    lua_pop(L, 1);
  }
  return true;
}

Vec3 check_vec(lua_State* L, int idx, const std::string& what) {
  Vec3 v;
  if (!to_vec(L, idx, v)) fail(what + " must be a vector {x, y, z} (got " + describe(L, idx) + ")");
  if (!v.allFinite()) fail(what + " must be finite (got {" + fmt_num(v.x()) + ", " + fmt_num(v.y()) + ", " + fmt_num(v.z()) + "})");
  return v;
}

std::int32_t to_material(lua_State* L, int idx, World& w, const std::string& what) {
  if (auto* m = static_cast<LMat*>(luaL_testudata(L, idx, kMatMT))) {
    if (m->w != &w) fail(what + ": the material belongs to another world");
    return m->idx;
  }
  if (lua_type(L, idx) == LUA_TSTRING) {
    const std::string name = lua_tostring(L, idx);
    const std::int32_t i = w.materials().find(name);
    if (i < 0) {
      std::string known;
      for (std::int32_t k = 0; k < w.materials().size(); ++k) known += (k ? ", " : "") + w.materials()[k].name;
      fail(what + ": unknown material '" + name + "' (defined: " + known + ")");
    }
    return i;
  }
  fail(what + " must be a material or a material name (got " + describe(L, idx) + ")");
}

Quat check_quat(lua_State* L, int idx, const std::string& what) {
  idx = lua_absindex(L, idx);
  if (lua_type(L, idx) != LUA_TTABLE || lua_rawlen(L, idx) != 4) fail(what + " must be a quaternion {w, x, y, z} (got " + describe(L, idx) + ")");
  double q[4];
  for (int c = 0; c < 4; ++c) {
    lua_rawgeti(L, idx, c + 1);
    if (lua_type(L, -1) != LUA_TNUMBER) fail(what + " must be a quaternion {w, x, y, z} of numbers");
    q[c] = lua_tonumber(L, -1);
    lua_pop(L, 1);
  }
  const double n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  if (!(n > 0) || !std::isfinite(n)) fail(what + " must be a non-zero quaternion {w, x, y, z}");
  if (std::abs(n - 1) > 1e-6) fail(what + strf(" must be a unit quaternion (its norm is %.9g)", n));
  return Quat(q[0], q[1], q[2], q[3]).normalized();
}

void push_quat(lua_State* L, const Quat& q) {
  lua_createtable(L, 4, 0);
  const double v[4] = {q.w(), q.x(), q.y(), q.z()};
  for (int c = 0; c < 4; ++c) {
    lua_pushnumber(L, v[c]);
    lua_rawseti(L, -2, c + 1);
  }
}

Mat3 check_mat3(lua_State* L, int idx, const std::string& what) {
  idx = lua_absindex(L, idx);
  const std::string form = " must be a 3x3 table {{xx, xy, xz}, {yx, yy, yz}, {zx, zy, zz}}";
  if (lua_type(L, idx) != LUA_TTABLE || lua_rawlen(L, idx) != 3) fail(what + form + " (got " + describe(L, idx) + ")");
  Mat3 m;
  for (int r = 0; r < 3; ++r) {
    lua_rawgeti(L, idx, r + 1);
    Vec3 row;
    if (!to_vec(L, -1, row)) fail(what + form + strf(" (row %d is ", r + 1) + describe(L, -1) + ")");
    m.row(r) = row.transpose();
    lua_pop(L, 1);
  }
  return m;
}

void push_mat3(lua_State* L, const Mat3& m) {
  lua_createtable(L, 3, 0);
  for (int r = 0; r < 3; ++r) {
    lua_createtable(L, 3, 0);
    for (int c = 0; c < 3; ++c) {
      lua_pushnumber(L, m(r, c));
      lua_rawseti(L, -2, c + 1);
    }
    lua_rawseti(L, -2, r + 1);
  }
}

// ---------------------------------------------------------------- option tables

namespace {
// whether the value on top has the option's type; `want` names the type for the message
bool type_ok(lua_State* L, OptType type, std::string& want) {
  const int t = lua_type(L, -1);
  switch (type) {
    case OptType::number:
      want = "a number";
      return t == LUA_TNUMBER;
    case OptType::integer:
      want = "an integer";
      return t == LUA_TNUMBER && std::floor(lua_tonumber(L, -1)) == lua_tonumber(L, -1);
    case OptType::string:
      want = "a string";
      return t == LUA_TSTRING;
    case OptType::boolean:
      want = "true or false";
      return t == LUA_TBOOLEAN;
    case OptType::table:
      want = "a table";
      return t == LUA_TTABLE;
    case OptType::function:
      want = "a function";
      return t == LUA_TFUNCTION;
    case OptType::vec3: {
      Vec3 v;
      want = "a vector {x, y, z}";
      return to_vec(L, -1, v);
    }
    case OptType::material:
      want = "a material or material name";
      return t == LUA_TSTRING || luaL_testudata(L, -1, kMatMT);
    case OptType::number_or_auto:
      want = "a number or \"auto\"";
      return t == LUA_TNUMBER || (t == LUA_TSTRING && std::strcmp(lua_tostring(L, -1), "auto") == 0);
    case OptType::any:
      break;
  }
  return true;
}

// the bound a number breaks ("finite", "> 0", "<= 1"), or "" within the option's range; every
// number must be finite (math.huge and NaN are refused whatever the range)
std::string range_rule(const OptSpec& o, double v) {
  if (!std::isfinite(v)) return "finite";
  const bool below = o.lo_open ? !(v > o.lo) : !(v >= o.lo);
  const bool above = o.hi_open ? !(v < o.hi) : !(v <= o.hi);
  if (below) return std::string(o.lo_open ? "> " : ">= ") + fmt_num(o.lo);
  if (above) return std::string(o.hi_open ? "< " : "<= ") + fmt_num(o.hi);
  return "";
}
}  // namespace

void check_opts(lua_State* L, int idx, const CallSpec& spec) {
  idx = lua_absindex(L, idx);
  const std::string call(spec.name);
  if (lua_type(L, idx) != LUA_TTABLE) fail(call + ": expected an option table { ... } (got " + describe(L, idx) + ")");
  lua_pushnil(L);
  while (lua_next(L, idx) != 0) {
    if (lua_type(L, -2) != LUA_TSTRING) {
      const std::string got = describe(L, -2);
      lua_pop(L, 2);
      fail(call + ": option keys must be names (got " + got + ")");
    }
    const std::string key = lua_tostring(L, -2);
    const OptSpec* o = nullptr;
    for (const OptSpec& s : spec.opts)
      if (s.key == key) o = &s;
    if (!o) {
      std::string accepted;
      for (const OptSpec& s : spec.opts) accepted += (accepted.empty() ? "" : ", ") + std::string(s.key);
      lua_pop(L, 2);
      fail(call + ": unknown option '" + key + "' (accepted: " + accepted + ")");
    }
    std::string want;
    if (!type_ok(L, o->type, want)) {
      const std::string got = describe(L, -1);
      lua_pop(L, 2);
      fail(call + ": " + key + " must be " + want + " (got " + got + ")");
    }
    if (lua_type(L, -1) == LUA_TNUMBER && (o->type == OptType::number || o->type == OptType::integer || o->type == OptType::number_or_auto)) {
      const double v = lua_tonumber(L, -1);
      const std::string rule = range_rule(*o, v);
      if (!rule.empty()) {
        lua_pop(L, 2);
        fail(call + ": " + key + " must be " + rule + " (got " + fmt_num(v) + ")");
      }
    }
    lua_pop(L, 1);
  }
  for (const OptSpec& s : spec.opts) {
    if (!s.required) continue;
    lua_pushlstring(L, s.key.data(), s.key.size());
    const bool missing = lua_rawget(L, idx) == LUA_TNIL;  // raw, as to_vec reads
    lua_pop(L, 1);
    if (missing) fail(call + ": missing required option '" + std::string(s.key) + "'");
  }
}

const CallSpec& spec_of(const char* name) { return *find_call(name); }

void check_value(const CallSpec& spec, std::string_view key, double v, const std::string& what) {
  for (const OptSpec& o : spec.opts) {
    if (o.key != key) continue;
    const std::string rule = range_rule(o, v);
    if (!rule.empty()) fail(what + " must be " + rule + " (got " + fmt_num(v) + ")");
    return;
  }
  fail(what + ": no such option in the schema of " + std::string(spec.name));
}

bool has(lua_State* L, int idx, const char* key) {
  lua_getfield(L, idx, key);
  const bool r = !lua_isnil(L, -1);
  lua_pop(L, 1);
  return r;
}

double opt_num(lua_State* L, int idx, const char* key, double def) {
  lua_getfield(L, idx, key);
  const double v = lua_isnil(L, -1) ? def : lua_tonumber(L, -1);
  lua_pop(L, 1);
  return v;
}

std::string opt_str(lua_State* L, int idx, const char* key, const std::string& def) {
  lua_getfield(L, idx, key);
  const std::string v = lua_isnil(L, -1) ? def : lua_tostring(L, -1);
  lua_pop(L, 1);
  return v;
}

Vec3 opt_vec(lua_State* L, int idx, const char* key, const Vec3& def, const std::string& call) {
  lua_getfield(L, idx, key);
  Vec3 v = def;
  if (!lua_isnil(L, -1)) v = check_vec(L, -1, call + ": " + key);
  lua_pop(L, 1);
  return v;
}

std::int32_t opt_mat(lua_State* L, int idx, const char* key, World& w, std::int32_t def, const std::string& call) {
  lua_getfield(L, idx, key);
  std::int32_t m = def;
  if (!lua_isnil(L, -1)) m = to_material(L, -1, w, call + ": " + key);
  lua_pop(L, 1);
  return m;
}

std::optional<Region> opt_region(lua_State* L, int idx, const std::string& what) {
  if (!has(L, idx, "region")) return std::nullopt;
  lua_getfield(L, idx, "region");
  if (lua_type(L, -1) != LUA_TTABLE || !has(L, -1, "min") || !has(L, -1, "max")) fail(what + ": region needs min and max corners");
  Region r;
  r.lo = opt_vec(L, -1, "min", r.lo, what + ": region");
  r.hi = opt_vec(L, -1, "max", r.hi, what + ": region");
  lua_pop(L, 1);
  return r;
}

std::int32_t opt_template(lua_State* L, int idx, const World& w, const std::string& what) {
  if (!has(L, idx, "template")) return -1;
  const std::string name = opt_str(L, idx, "template", "");
  for (std::size_t k = 0; k < w.clump_templates().size(); ++k)
    if (w.clump_templates()[k].name == name) return static_cast<std::int32_t>(k);
  fail(what + ": unknown clump template '" + name + "'");
}

void check_keys(lua_State* L, int idx, const std::string& what, std::initializer_list<const char*> keys) {
  idx = lua_absindex(L, idx);
  lua_pushnil(L);
  while (lua_next(L, idx) != 0) {
    lua_pop(L, 1);
    if (lua_type(L, -1) != LUA_TSTRING) continue;  // list parts are checked by the caller
    const std::string k = lua_tostring(L, -1);
    bool ok = false;
    std::string accepted;
    for (const char* a : keys) {
      ok = ok || k == a;
      accepted += (accepted.empty() ? "" : ", ") + std::string(a);
    }
    if (!ok) {
      lua_pop(L, 1);
      fail(what + ": unknown option '" + k + "' (accepted: " + accepted + ")");
    }
  }
}

// ---------------------------------------------------------------- registration

void make_meta(lua_State* L, const char* name, std::initializer_list<luaL_Reg> meta, std::initializer_list<luaL_Reg> methods) {
  luaL_newmetatable(L, name);
  for (const luaL_Reg& r : meta) {
    lua_pushcfunction(L, r.func);
    lua_setfield(L, -2, r.name);
  }
  lua_newtable(L);
  for (const luaL_Reg& r : methods) {
    lua_pushcfunction(L, r.func);
    lua_setfield(L, -2, r.name);
  }
  lua_setfield(L, -2, "methods");
  // getmetatable() on a handle gives its type name, not the table (whose functions check
  // their arguments, but a script has no business rewiring them)
  lua_pushstring(L, name);
  lua_setfield(L, -2, "__metatable");
  lua_pop(L, 1);
}

void add_methods(lua_State* L, const char* name, std::initializer_list<luaL_Reg> methods) {
  luaL_getmetatable(L, name);
  lua_getfield(L, -1, "methods");
  for (const luaL_Reg& r : methods) {
    lua_pushcfunction(L, r.func);
    lua_setfield(L, -2, r.name);
  }
  lua_pop(L, 2);
}

void add_functions(lua_State* L, int lib, std::initializer_list<luaL_Reg> fns) {
  for (const luaL_Reg& r : fns) {
    lua_pushcfunction(L, r.func);
    lua_setfield(L, lib, r.name);
  }
}

void write_tables_meta(World& w, RunContext* ctx) {
  if (ctx) io::write_tables_meta(ctx->file(), w);
}

}  // namespace scree::lua
