// open_scree: every domain's module (lua/wrap_*.cpp) and the plain values of the scree table.
#include "lua/binding.hpp"

#include <omp.h>

#include <string>

#include <cmath>
#include <cstdlib>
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

}  // namespace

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
  add_functions(L, lib, {{"help", guarded<l_help>}, {"check_options", guarded<l_check_options>}});
  lua_pushstring(L, SCREE_VERSION);
  lua_setfield(L, -2, "version");
  push_args(L, ctx);
  lua_setfield(L, -2, "args");
  lua_pushstring(L, ctx ? ctx->out_dir.c_str() : "out");
  lua_setfield(L, -2, "out");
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
