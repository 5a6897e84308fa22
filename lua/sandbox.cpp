#include "lua/sandbox.hpp"

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <vector>

#include "lua/runtime.hpp"

namespace scree::lua {

namespace fs = std::filesystem;

namespace {

constexpr const char* kSandboxWhy = "is not available in the sandbox (scree run --sandbox)";
constexpr const char* kDebugWhy =
    "is off: it can change a userdata's metatable or a function's upvalues and so corrupt the host "
    "(scree run --allow-debug turns the whole debug library on)";

// the folders the sandbox reads in and writes under, canonical; set by apply_sandbox
struct Roots {
  bool on = false;
  std::vector<fs::path> read;
  fs::path write;
};
Roots g_roots;

fs::path canonical_of(const std::string& p) {
  std::error_code ec;
  fs::path c = fs::weakly_canonical(fs::absolute(p, ec), ec);
  if (ec) c = fs::absolute(p).lexically_normal();
  if (!c.has_filename() && c.has_parent_path()) c = c.parent_path();  // "dir/" -> "dir"
  return c;
}

bool inside(const fs::path& p, const fs::path& root) {
  const auto [r, q] = std::mismatch(root.begin(), root.end(), p.begin(), p.end());
  (void)q;
  return r == root.end();
}

// The sandbox's refusal of reading (or writing) `path`, or "" when it is allowed.
std::string refusal(const std::string& path, const std::string& what, bool write);

// Raise the refusal of `path`, if any, at the calling line; no C++ object is alive when it does.
void refuse_path(lua_State* L, const char* path, const char* what, bool write) {
  bool refused = false;
  {
    const std::string m = refusal(path, what, write);
    refused = !m.empty();
    if (refused) std::snprintf(g_errbuf, sizeof g_errbuf, "%s", m.c_str());
  }
  if (refused) raise_errbuf(L, false);
}

// A function that raises "<name> <why>" at the calling line.
int refuse(lua_State* L) { return luaL_error(L, "%s %s", lua_tostring(L, lua_upvalueindex(1)), lua_tostring(L, lua_upvalueindex(2))); }

void set_refusal(lua_State* L, int table, const char* lib, const char* name, const char* why) {
  table = lua_absindex(L, table);
  lua_pushfstring(L, "%s.%s", lib, name);
  lua_pushstring(L, why);
  lua_pushcclosure(L, refuse, 2);
  lua_setfield(L, table, name);
}

// ---------------------------------------------------------------- text-only loading

// load(chunk [, chunkname [, mode [, env]]]) with mode "t": a precompiled chunk is refused
int safe_load(lua_State* L) {
  if (lua_type(L, 3) == LUA_TSTRING && std::strchr(lua_tostring(L, 3), 'b'))
    return luaL_error(L, "load: binary chunks (mode \"%s\") are off; scree run --allow-debug allows them", lua_tostring(L, 3));
  const int n = lua_gettop(L);
  if (n < 3) lua_settop(L, 2);
  lua_pushstring(L, "t");
  if (n >= 3) lua_replace(L, 3);
  lua_pushvalue(L, lua_upvalueindex(1));
  lua_insert(L, 1);
  lua_call(L, lua_gettop(L) - 1, LUA_MULTRET);
  return lua_gettop(L);
}

// loadfile([filename [, mode [, env]]]) as text only, inside the sandbox's folders
int safe_loadfile(lua_State* L) {
  const char* file = luaL_optstring(L, 1, nullptr);
  if (lua_type(L, 2) == LUA_TSTRING && std::strchr(lua_tostring(L, 2), 'b'))
    return luaL_error(L, "loadfile: binary chunks (mode \"%s\") are off; scree run --allow-debug allows them", lua_tostring(L, 2));
  if (file) refuse_path(L, file, "loadfile", false);
  const bool env = !lua_isnone(L, 3);
  if (luaL_loadfilex(L, file, "t") != LUA_OK) {
    lua_pushnil(L);
    lua_insert(L, -2);
    return 2;  // nil, message
  }
  if (env) {
    lua_pushvalue(L, 3);
    if (!lua_setupvalue(L, -2, 1)) lua_pop(L, 1);
  }
  return 1;
}

int safe_dofile(lua_State* L) {
  const char* file = luaL_optstring(L, 1, nullptr);
  if (file) refuse_path(L, file, "dofile", false);
  lua_settop(L, 1);
  if (luaL_loadfilex(L, file, "t") != LUA_OK) return lua_error(L);
  lua_call(L, 0, LUA_MULTRET);
  return lua_gettop(L) - 1;
}

// package.searchers[2]: Lua files along package.path, loaded as text
int lua_searcher(lua_State* L) {
  const char* name = luaL_checkstring(L, 1);
  lua_getfield(L, lua_upvalueindex(1), "searchpath");
  lua_pushstring(L, name);
  lua_getfield(L, lua_upvalueindex(1), "path");
  if (lua_type(L, -1) != LUA_TSTRING) return luaL_error(L, "'package.path' must be a string");
  lua_call(L, 2, 2);
  if (lua_isnil(L, -2)) return 1;  // the list of files tried
  lua_pop(L, 1);
  const char* file = lua_tostring(L, -1);  // kept on the stack
  refuse_path(L, file, "require", false);
  if (luaL_loadfilex(L, file, "t") != LUA_OK)
    return luaL_error(L, "error loading module '%s' from file '%s':\n\t%s", name, file, lua_tostring(L, -1));
  lua_pushvalue(L, -2);
  return 2;
}

// ---------------------------------------------------------------- sandboxed io

bool writes(const char* mode) { return std::strpbrk(mode, "wa+") != nullptr; }

int sandbox_io_open(lua_State* L) {
  const char* file = luaL_checkstring(L, 1);
  refuse_path(L, file, "io.open", writes(luaL_optstring(L, 2, "r")));
  lua_pushvalue(L, lua_upvalueindex(1));
  lua_insert(L, 1);
  lua_call(L, lua_gettop(L) - 1, LUA_MULTRET);
  return lua_gettop(L);
}

int sandbox_io_lines(lua_State* L) {
  if (!lua_isnoneornil(L, 1)) refuse_path(L, luaL_checkstring(L, 1), "io.lines", false);
  lua_pushvalue(L, lua_upvalueindex(1));
  lua_insert(L, 1);
  lua_call(L, lua_gettop(L) - 1, LUA_MULTRET);
  return lua_gettop(L);
}

// replace t[name] by closure(F, t[name])
void wrap_field(lua_State* L, int table, const char* name, lua_CFunction f) {
  table = lua_absindex(L, table);
  lua_getfield(L, table, name);
  lua_pushcclosure(L, f, 1);
  lua_setfield(L, table, name);
}

const char* const kDebugNames[] = {"debug",      "gethook",      "getinfo",   "getlocal",       "getmetatable", "getregistry",
                                   "getupvalue", "getuservalue", "sethook",   "setcstacklimit", "setlocal",     "setmetatable",
                                   "setupvalue", "setuservalue", "traceback", "upvalueid",      "upvaluejoin"};

// debug: refusals in place of every function except those in `keep` (taken from the real library)
void restrict_debug(lua_State* L, const char* why, bool keep_read_only) {
  luaL_requiref(L, LUA_DBLIBNAME, luaopen_debug, 0);  // the real one, not made global
  const int real = lua_gettop(L);
  lua_newtable(L);
  for (const char* n : kDebugNames) {
    if (keep_read_only && (std::strcmp(n, "traceback") == 0 || std::strcmp(n, "getinfo") == 0)) {
      lua_getfield(L, real, n);
      lua_setfield(L, -2, n);
    } else {
      set_refusal(L, -1, "debug", n, why);
    }
  }
  lua_setglobal(L, LUA_DBLIBNAME);
  lua_pop(L, 1);
  // require("debug") finds the restricted table too
  lua_getfield(L, LUA_REGISTRYINDEX, LUA_LOADED_TABLE);
  lua_getglobal(L, LUA_DBLIBNAME);
  lua_setfield(L, -2, LUA_DBLIBNAME);
  lua_pop(L, 1);
}

}  // namespace

void open_libraries(lua_State* L, const RunContext& ctx) {
  const luaL_Reg libs[] = {{LUA_GNAME, luaopen_base},        {LUA_LOADLIBNAME, luaopen_package}, {LUA_COLIBNAME, luaopen_coroutine},
                           {LUA_TABLIBNAME, luaopen_table},  {LUA_IOLIBNAME, luaopen_io},        {LUA_OSLIBNAME, luaopen_os},
                           {LUA_STRLIBNAME, luaopen_string}, {LUA_MATHLIBNAME, luaopen_math},    {LUA_UTF8LIBNAME, luaopen_utf8}};
  for (const luaL_Reg& l : libs) {
    luaL_requiref(L, l.name, l.func, 1);
    lua_pop(L, 1);
  }
  if (ctx.allow_debug) {
    luaL_requiref(L, LUA_DBLIBNAME, luaopen_debug, 1);
    lua_pop(L, 1);
    return;
  }
  restrict_debug(L, kDebugWhy, true);
  // text chunks only
  lua_pushglobaltable(L);
  wrap_field(L, -1, "load", safe_load);
  lua_pushcfunction(L, safe_loadfile);
  lua_setfield(L, -2, "loadfile");
  lua_pushcfunction(L, safe_dofile);
  lua_setfield(L, -2, "dofile");
  lua_pop(L, 1);
  lua_getglobal(L, LUA_LOADLIBNAME);
  lua_getfield(L, -1, "searchers");
  lua_pushvalue(L, -2);
  lua_pushcclosure(L, lua_searcher, 1);
  lua_rawseti(L, -2, 2);
  lua_pop(L, 2);
}

void apply_sandbox(lua_State* L, RunContext& ctx) {
  // the folders
  std::string dir = fs::path(ctx.script_path).parent_path().string();
  if (dir.empty()) dir = ".";
  g_roots.on = true;
  g_roots.read = {canonical_of(dir), canonical_of(dir + "/../lib"), canonical_of(ctx.out_dir)};
  g_roots.write = canonical_of(ctx.out_dir);

  // os: time and dates only
  lua_getglobal(L, LUA_OSLIBNAME);
  for (const char* n : {"execute", "exit", "getenv", "remove", "rename", "setlocale", "tmpname"}) set_refusal(L, -1, "os", n, kSandboxWhy);
  lua_pop(L, 1);
  // io: reading and writing files inside the sandbox's folders, the standard streams
  lua_getglobal(L, LUA_IOLIBNAME);
  wrap_field(L, -1, "open", sandbox_io_open);
  wrap_field(L, -1, "lines", sandbox_io_lines);
  for (const char* n : {"popen", "input", "output", "tmpfile"}) set_refusal(L, -1, "io", n, kSandboxWhy);
  lua_pop(L, 1);
  // no C code: package.loadlib refused, only the preload and text Lua searchers
  lua_getglobal(L, LUA_LOADLIBNAME);
  set_refusal(L, -1, "package", "loadlib", kSandboxWhy);
  lua_pushstring(L, "");
  lua_setfield(L, -2, "cpath");
  lua_getfield(L, -1, "searchers");
  for (lua_Integer i = static_cast<lua_Integer>(lua_rawlen(L, -1)); i > 2; --i) {
    lua_pushnil(L);
    lua_rawseti(L, -2, i);
  }
  lua_pop(L, 1);
  // require() searches the script's folder, its lib/ and the lib/ beside it, nothing system-wide
  const std::string path = dir + "/?.lua;" + dir + "/lib/?.lua;" + dir + "/../lib/?.lua";
  lua_pushstring(L, path.c_str());
  lua_setfield(L, -2, "path");
  lua_pop(L, 1);
  // no debug library at all
  restrict_debug(L, kSandboxWhy, false);
  // what a driver script would use to start further runs
  lua_getglobal(L, "scree");
  lua_pushnil(L);
  lua_setfield(L, -2, "exe");
  lua_pop(L, 1);
}

namespace {
std::string refusal(const std::string& path, const std::string& what, bool write) {
  if (!g_roots.on) return "";
  const fs::path p = canonical_of(path);
  if (write) {
    if (inside(p, g_roots.write)) return "";
    return what + ": '" + path + "' is outside the output folder " + g_roots.write.string() + ", the only place the sandbox writes";
  }
  for (const fs::path& r : g_roots.read)
    if (inside(p, r)) return "";
  return what + ": '" + path + "' is outside the folders the sandbox reads (the script's folder " + g_roots.read[0].string() + ", " +
         g_roots.read[1].string() + " and the output folder " + g_roots.read[2].string() + ")";
}
}  // namespace

void check_read(const std::string& path, const std::string& what) {
  if (const std::string m = refusal(path, what, false); !m.empty()) fail(m);
}

void check_write(const std::string& path, const std::string& what) {
  if (const std::string m = refusal(path, what, true); !m.empty()) fail(m);
}

}  // namespace scree::lua
