// package.preload entries for the modules embedded in the binary (lua/modules.hpp).
#include "lua/modules.hpp"

#include <string>

extern "C" {
#include <lauxlib.h>
}

namespace scree::lua {

namespace {

// the preload loader of module number upvalue(1): run its chunk with the module's name, as
// require does for a file
int load_module(lua_State* L) {
  const EmbeddedModule& m = embedded_modules()[static_cast<std::size_t>(lua_tointeger(L, lua_upvalueindex(1)))];
  const std::string chunk = "@" + std::string(m.path);
  if (luaL_loadbufferx(L, m.source.data(), m.source.size(), chunk.c_str(), "t") != LUA_OK) return lua_error(L);
  lua_pushlstring(L, m.name.data(), m.name.size());
  lua_call(L, 1, 1);
  return 1;
}

}  // namespace

void open_modules(lua_State* L) {
  lua_getglobal(L, "package");
  if (lua_type(L, -1) != LUA_TTABLE) {
    lua_pop(L, 1);
    return;
  }
  lua_getfield(L, -1, "preload");
  for (std::size_t i = 0; i < embedded_modules().size(); ++i) {
    lua_pushinteger(L, static_cast<lua_Integer>(i));
    lua_pushcclosure(L, load_module, 1);
    lua_setfield(L, -2, std::string(embedded_modules()[i].name).c_str());
  }
  lua_pop(L, 2);
}

}  // namespace scree::lua
