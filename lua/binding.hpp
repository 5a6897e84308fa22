#pragma once
// The thin Lua 5.4 binding: check -> call World -> push. No physics here.
#include <memory>
#include <string>
#include <utility>
#include <vector>

extern "C" {
#include <lauxlib.h>
#include <lua.h>
#include <lualib.h>
}

#include "engine/io/h5file.hpp"

namespace scree::lua {

/// What a run shares between the host and the binding: the script, its arguments and its output file.
struct RunContext {
  std::string script_path;
  std::string script_text;
  std::string out_dir = "out";
  std::vector<std::pair<std::string, std::string>> args;
  std::unique_ptr<io::H5Run> h5;  ///< opened by the first scree.world{}
  bool progress_tty = false;
  bool quiet = false;
  /// The run file, opened (with /meta written) on first use.
  io::H5Run& file();
};

/// Register the `scree` library in L (scree.world, scree.vec3, scree.args, ...).
void open_scree(lua_State* L, RunContext* ctx);

/// Strict globals on (a metatable on _G: reading an unset global or assigning a new one is an
/// error naming the line) or off. Install after the libraries and `scree` are loaded.
void set_strict_globals(lua_State* L, bool strict);

}  // namespace scree::lua
