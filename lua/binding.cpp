// open_scree: every domain's module (lua/wrap_*.cpp) and the plain values of the scree table.
#include "lua/binding.hpp"

#include <omp.h>

#include <string>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>

#include "lua/modules.hpp"
#include "lua/runtime.hpp"
#include "lua/schema.hpp"
#include "lua/wrap.hpp"

namespace scree::lua {

namespace {

int l_help(lua_State* L) {
  const char* topic = lua_tostring(L, 1);
  lua_pushstring(L, help_text(topic ? topic : "").c_str());
  return 1;
}

// scree.check_options(call, options): the message check_opts would raise for the table, or nil;
// for Lua modules (scree.rig) whose option tables the schema documents and which raise the
// error themselves, at their caller's line
int l_check_options(lua_State* L) {
  if (lua_type(L, 1) != LUA_TSTRING) fail("check_options: call must be a call's name, as scree help lists them (got " + describe(L, 1) + ")");
  const CallSpec* call = find_call(lua_tostring(L, 1));
  if (!call) fail(std::string("check_options: no call '") + lua_tostring(L, 1) + "' in the schema (scree help lists them)");
  std::string msg;
  try {
    check_opts(L, 2, *call);
  } catch (const Error& e) {
    msg = e.what();
  }
  if (msg.empty())
    lua_pushnil(L);
  else
    lua_pushstring(L, msg.c_str());
  return 1;
}

// scree.args: the --set values, typed (integer, number, boolean or string)
void push_args(lua_State* L, const RunContext* ctx) {
  lua_newtable(L);
  if (!ctx) return;
  for (const auto& [k, v] : ctx->args) {
    char* end = nullptr;
    const double d = std::strtod(v.c_str(), &end);
    if (!v.empty() && end && *end == '\0') {
      if (std::floor(d) == d && std::abs(d) < 9e15)
        lua_pushinteger(L, static_cast<lua_Integer>(d));
      else
        lua_pushnumber(L, d);
    } else if (v == "true" || v == "false") {
      lua_pushboolean(L, v == "true");
    } else {
      lua_pushstring(L, v.c_str());
    }
    lua_setfield(L, -2, k.c_str());
  }
}

// ---------------------------------------------------------------- strict globals

constexpr const char* kStrictMT = "scree.strict_globals";
constexpr const char* kLooseHint = "scree.globals(\"loose\") or --loose-globals turns this check off";

// the key as a message names it: a global's name, or what else it is
const char* global_name(lua_State* L, int idx) { return lua_type(L, idx) == LUA_TSTRING ? lua_tostring(L, idx) : luaL_typename(L, idx); }

// _G.__index: only reached for a name that holds nothing; luaL_error prefixes the reading line
int strict_index(lua_State* L) { return luaL_error(L, "global '%s' is not defined (declare it with local; %s)", global_name(L, 2), kLooseHint); }

// _G.__newindex: only reached for a name that holds nothing yet
int strict_newindex(lua_State* L) {
  const char* name = global_name(L, 2);
  return luaL_error(L, "assignment to undeclared global '%s' (declare it with local, or make a global on purpose with rawset(_G, \"%s\", value); %s)",
                    name, name, kLooseHint);
}

bool strict_on(lua_State* L) {
  lua_pushglobaltable(L);
  const bool has = lua_getmetatable(L, -1) != 0;
  bool ours = false;
  if (has) {
    luaL_getmetatable(L, kStrictMT);
    ours = lua_rawequal(L, -1, -2) != 0;
    lua_pop(L, 2);
  }
  lua_pop(L, 1);
  return ours;
}

// scree.globals([mode]) -> the mode before the call
int l_globals(lua_State* L) {
  const bool was = strict_on(L);
  if (!lua_isnoneornil(L, 1)) {
    const char* mode = lua_type(L, 1) == LUA_TSTRING ? lua_tostring(L, 1) : nullptr;
    if (!mode || (std::strcmp(mode, "strict") != 0 && std::strcmp(mode, "loose") != 0))
      fail("globals: expected \"strict\" or \"loose\" (got " + describe(L, 1) + ")");
    set_strict_globals(L, std::strcmp(mode, "strict") == 0);
  }
  lua_pushstring(L, was ? "strict" : "loose");
  return 1;
}

}  // namespace

void set_strict_globals(lua_State* L, bool strict) {
  const bool on = strict_on(L);
  if (strict == on) return;
  lua_pushglobaltable(L);
  if (strict) {
    if (luaL_newmetatable(L, kStrictMT)) {
      lua_pushcfunction(L, strict_index);
      lua_setfield(L, -2, "__index");
      lua_pushcfunction(L, strict_newindex);
      lua_setfield(L, -2, "__newindex");
    }
  } else {
    lua_pushnil(L);
  }
  lua_setmetatable(L, -2);
  lua_pop(L, 1);
}

void open_scree(lua_State* L, RunContext* ctx) {
  g_ctx = ctx;
  lua_newtable(L);
  const int lib = lua_gettop(L);
  open_world(L, lib);
  open_vec3(L, lib);
  open_material(L, lib);
  open_ball(L, lib);
  open_plane(L, lib);
  open_body(L, lib);
  open_clump(L, lib);
  open_bond(L, lib);
  open_generate(L, lib);
  open_output(L, lib);
  open_render(L, lib);
  add_functions(L, lib, {{"help", guarded<l_help>}, {"check_options", guarded<l_check_options>}, {"globals", guarded<l_globals>}});
  lua_pushstring(L, SCREE_VERSION);
  lua_setfield(L, -2, "version");
  push_args(L, ctx);
  lua_setfield(L, -2, "args");
  lua_pushstring(L, ctx ? ctx->out_dir.c_str() : "out");
  lua_setfield(L, -2, "out");
  {
    // the script's folder, for files that travel with it ("" in the prompt)
    std::string dir = ctx ? std::filesystem::path(ctx->script_path).parent_path().string() : "";
    if (dir.empty() && ctx && ctx->script_path != "repl") dir = ".";
    lua_pushstring(L, dir.c_str());
    lua_setfield(L, -2, "script_dir");
  }
  {
    // the running binary, so that a driver script can start further runs (os.execute)
    std::error_code ec;
    const std::string exe = std::filesystem::read_symlink("/proc/self/exe", ec).string();
    lua_pushstring(L, ec ? "scree" : exe.c_str());
    lua_setfield(L, -2, "exe");
  }
  lua_pushinteger(L, omp_get_max_threads());
  lua_setfield(L, -2, "threads");
  lua_setglobal(L, "scree");
  open_modules(L);
}

}  // namespace scree::lua
