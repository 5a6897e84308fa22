#pragma once
// The Lua modules shipped inside the scree binary (lua/modules/*.lua, embedded at build time by
// cmake/embed_lua.cmake): require("scree.rig") works from any script, with no file beside it.
#include <string_view>
#include <vector>

extern "C" {
#include <lua.h>
}

namespace scree::lua {

/// One embedded module: the name require() takes, its source path in the repository (the chunk
/// name its errors carry) and its text.
struct EmbeddedModule {
  std::string_view name;
  std::string_view path;
  std::string_view source;
};

/// Every embedded module (defined in the generated lua_modules.cpp).
const std::vector<EmbeddedModule>& embedded_modules();

/// Put a loader for each embedded module into package.preload (nothing without the package library).
void open_modules(lua_State* L);

}  // namespace scree::lua
