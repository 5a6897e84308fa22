#pragma once
// One input of the option fuzz target: the option validator (check_opts) against the schema.
// The input picks a call and builds its option table: keys from the schema (of this call or another) or raw bytes, values
// of every Lua type, numbers at and next to each option's bounds, vectors in both forms, nested
// tables and tables whose metamethods raise errors. check_opts runs inside lua_pcall as a binding
// runs it. The oracle: the stack is balanced, a refusal names the call, and a table that is
// accepted holds only the call's keys, each of its type and in its range, every required key given.
// Shared by fuzz_options.cpp and the regression replay (tests/test_fuzz_replay.cpp).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "engine/core/error.hpp"
#include "fuzz/fuzz_common.hpp"
#include "lua/runtime.hpp"
#include "lua/schema.hpp"

namespace scree::fuzz {

namespace detail {

using namespace scree::lua;

inline const CallSpec* g_spec = nullptr;
inline constexpr const char* kKeyRefusal = ": option keys must be names (got ";
inline std::string g_message;
inline bool g_accepted = false;
inline bool g_unbalanced = false;

inline int run_check(lua_State* L) {
  const int top = lua_gettop(L);
  try {
    check_opts(L, 1, *g_spec);
    g_accepted = true;
  } catch (const Error& e) {
    g_message = e.what();
  }
  g_unbalanced = lua_gettop(L) != top;
  return 0;
}

inline int raise_error(lua_State* L) { return luaL_error(L, "metamethod raised an error"); }
inline int nop(lua_State*) { return 0; }

/// A number near an option's bounds, or a special value.
inline double pick_number(fuzz::Bytes& in, const OptSpec* o) {
  const double inf = std::numeric_limits<double>::infinity();
  switch (in.u8() % 12) {
    case 0:
      return in.raw<double>();
    case 1:
      return static_cast<double>(static_cast<std::int8_t>(in.u8()));
    case 2:
      return inf;
    case 3:
      return -inf;
    case 4:
      return std::nan("");
    case 5:
      return o ? o->lo : 0.0;
    case 6:
      return o ? o->hi : 1.0;
    case 7:
      return o ? std::nextafter(o->lo, -inf) : -0.0;
    case 8:
      return o ? std::nextafter(o->hi, inf) : 1e308;
    case 9:
      return o ? std::nextafter(o->lo, inf) : 5e-324;
    case 10:
      return o ? std::nextafter(o->hi, -inf) : 9007199254740993.0;
    default:
      return static_cast<double>(in.raw<std::int32_t>()) / 1024.0;
  }
}

inline void push_value(lua_State* L, fuzz::Bytes& in, const OptSpec* o, int depth);

/// A table: a vector (list or x, y, z), or a few arbitrary entries; maybe with raising metamethods.
inline void push_table(lua_State* L, fuzz::Bytes& in, const OptSpec* o, int depth) {
  const std::uint8_t form = in.u8();
  lua_newtable(L);
  const int n = form % 5;
  if ((form & 0x10) != 0) {
    for (int i = 1; i <= n; ++i) {
      push_value(L, in, o, depth + 1);
      lua_rawseti(L, -2, i);
    }
  } else {
    static const char* const xyz[] = {"x", "y", "z", "min", "max", "field"};
    for (int i = 0; i < n; ++i) {
      lua_pushstring(L, xyz[in.u8() % 6]);
      push_value(L, in, o, depth + 1);
      lua_rawset(L, -3);
    }
  }
  if ((form & 0x20) != 0) {
    lua_newtable(L);
    lua_pushcfunction(L, raise_error);
    lua_setfield(L, -2, "__index");
    lua_pushcfunction(L, raise_error);
    lua_setfield(L, -2, "__len");
    lua_pushcfunction(L, raise_error);
    lua_setfield(L, -2, "__tostring");
    lua_setmetatable(L, -2);
  }
}

inline void push_value(lua_State* L, fuzz::Bytes& in, const OptSpec* o, int depth) {
  switch (in.u8() % 10) {
    case 0:
      lua_pushnumber(L, pick_number(in, o));
      break;
    case 1:
      lua_pushinteger(L, in.raw<std::int64_t>());
      break;
    case 2: {
      // an integer at or next to a bound
      const double b = o ? (in.u8() & 1 ? o->hi : o->lo) : 0.0;
      const double c = std::isfinite(b) && std::abs(b) < 9e18 ? std::round(b) : 0.0;
      lua_pushinteger(L, static_cast<lua_Integer>(c) + static_cast<lua_Integer>(in.u8() % 3) - 1);
      break;
    }
    case 3: {
      const std::string s = in.str(24);
      lua_pushlstring(L, s.data(), s.size());
      break;
    }
    case 4:
      lua_pushstring(L, "auto");
      break;
    case 5:
      lua_pushboolean(L, in.u8() & 1);
      break;
    case 6:
      if (depth < 3)
        push_table(L, in, o, depth);
      else
        lua_pushnumber(L, pick_number(in, o));
      break;
    case 7:
      lua_pushcfunction(L, nop);
      break;
    case 8: {
      // a material handle (its metatable is the one the bindings register) or a stray userdata
      lua_newuserdatauv(L, sizeof(LMat), 1);
      if (in.u8() & 1) luaL_setmetatable(L, kMatMT);
      break;
    }
    default:
      lua_pushlightuserdata(L, &g_spec);
      break;
  }
}

/// Whether v passes option o's range (as the schema documents it).
inline bool in_range(const OptSpec& o, double v) {
  if (!std::isfinite(v)) return false;
  if (o.lo_open ? !(v > o.lo) : !(v >= o.lo)) return false;
  return o.hi_open ? v < o.hi : v <= o.hi;
}

/// The accepted table at idx, checked independently of check_opts.
inline const char* check_accepted(lua_State* L, int idx, const CallSpec& spec) {
  lua_pushnil(L);
  while (lua_next(L, idx) != 0) {
    if (lua_type(L, -2) != LUA_TSTRING) return "a non-string key was accepted";
    const OptSpec* o = nullptr;
    for (const OptSpec& s : spec.opts)
      if (s.key == lua_tostring(L, -2)) o = &s;
    if (!o) return "an unknown key was accepted";
    const int t = lua_type(L, -1);
    const bool numeric = o->type == OptType::number || o->type == OptType::integer || o->type == OptType::number_or_auto;
    if (numeric && t == LUA_TNUMBER && !in_range(*o, lua_tonumber(L, -1))) return "a number out of range was accepted";
    if ((o->type == OptType::number || o->type == OptType::integer) && t != LUA_TNUMBER) return "a non-number was accepted for a number";
    if (o->type == OptType::integer && std::floor(lua_tonumber(L, -1)) != lua_tonumber(L, -1)) return "a fraction was accepted for an integer";
    if (o->type == OptType::string && t != LUA_TSTRING) return "a non-string was accepted for a string";
    if (o->type == OptType::boolean && t != LUA_TBOOLEAN) return "a non-boolean was accepted for a boolean";
    if (o->type == OptType::function && t != LUA_TFUNCTION) return "a non-function was accepted for a function";
    lua_pop(L, 1);
  }
  for (const OptSpec& s : spec.opts) {
    if (!s.required) continue;
    lua_pushlstring(L, s.key.data(), s.key.size());
    if (lua_rawget(L, idx) == LUA_TNIL) return "a table without a required key was accepted";
    lua_pop(L, 1);
  }
  return nullptr;
}

inline lua_State* state() {
  static lua_State* L = [] {
    lua_State* s = luaL_newstate();
    luaL_newmetatable(s, kMatMT);
    lua_pop(s, 1);
    return s;
  }();
  return L;
}

}  // namespace detail

/// nullptr, or the oracle's complaint.
inline const char* run_options(const std::uint8_t* data, std::size_t size) {
  using namespace detail;
  fuzz::Bytes in(data, size);
  const auto& all = calls();
  const CallSpec& spec = all[in.u8() % all.size()];
  lua_State* L = state();
  const int top = lua_gettop(L);
  lua_pushcfunction(L, run_check);
  lua_newtable(L);
  const int n = in.u8() % 12;
  std::vector<std::string> odd_keys;
  for (int i = 0; i < n && !in.empty(); ++i) {
    const std::uint8_t how = in.u8();
    const OptSpec* o = nullptr;
    if (how % 8 < 5 && !spec.opts.empty()) {
      o = &spec.opts[in.u8() % spec.opts.size()];
      lua_pushlstring(L, o->key.data(), o->key.size());
    } else if (how % 8 == 5) {
      const CallSpec& other = all[in.u8() % all.size()];
      if (other.opts.empty()) continue;
      const OptSpec& k = other.opts[in.u8() % other.opts.size()];
      lua_pushlstring(L, k.key.data(), k.key.size());
    } else if (how % 8 == 6) {
      push_value(L, in, nullptr, 2);  // a key of any type
      if (lua_isnil(L, -1) || (lua_type(L, -1) == LUA_TNUMBER && std::isnan(lua_tonumber(L, -1)))) {
        lua_pop(L, 1);
        continue;
      }
    } else {
      const std::string k = in.str(16);
      lua_pushlstring(L, k.data(), k.size());
    }
    push_value(L, in, o, 0);
    lua_rawset(L, -3);
  }
  // how a message names each key that is not a string, as the table holds it (Lua stores a
  // float key of integral value, -0.0 included, as an integer)
  lua_pushnil(L);
  while (lua_next(L, -2) != 0) {
    lua_pop(L, 1);
    if (lua_type(L, -1) != LUA_TSTRING) odd_keys.push_back(describe(L, -1));
  }
  lua_pushvalue(L, -1);
  lua_insert(L, top + 1);  // keep the table below the call for the oracle
  g_spec = &spec;
  g_message.clear();
  g_accepted = false;
  const int status = lua_pcall(L, 1, 0, 0);
  if (status != LUA_OK) {
    lua_pop(L, 1);  // a metamethod's error: raised as a script would see it
  } else if (g_accepted) {
    if (const char* why = check_accepted(L, top + 1, spec)) {
      lua_settop(L, top);
      return why;
    }
  } else if (g_message.compare(0, spec.name.size(), spec.name) != 0) {
    lua_settop(L, top);
    return "a refusal does not name the call";
  } else if (const auto at = g_message.find(kKeyRefusal); at != std::string::npos) {
    const std::string got = g_message.substr(at + std::strlen(kKeyRefusal), g_message.size() - at - std::strlen(kKeyRefusal) - 1);
    if (std::find(odd_keys.begin(), odd_keys.end(), got) == odd_keys.end()) {
      lua_settop(L, top);
      return "a refused key is named as something the table does not hold";
    }
  }
  const bool balanced = lua_gettop(L) == top + 1;
  lua_settop(L, top);
  if (!balanced) return "the stack is unbalanced after the call";
  lua_gc(L, LUA_GCCOLLECT);
  return g_unbalanced ? "check_opts left the stack unbalanced" : nullptr;
}

}  // namespace scree::fuzz
