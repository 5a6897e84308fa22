#pragma once
// The thin Lua 5.4 binding: check -> call World -> push. No physics here.
#include <chrono>
#include <cstdint>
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

namespace scree {
class World;
}

namespace scree::lua {

/// Limits that stop a run cleanly (0: none). They work with and without the sandbox.
struct RunLimits {
  double time_s = 0;           ///< --time-limit: wall seconds from the start of the script
  double memory_mb = 0;        ///< --memory-limit: resident memory of the process, MB (2^20 bytes)
  std::int64_t max_balls = 0;  ///< --max-balls: balls per world
};

/// What a run shares between the host and the binding: the script, its arguments and its output file.
struct RunContext {
  std::string script_path;
  std::string script_text;
  std::string out_dir = "out";
  std::vector<std::pair<std::string, std::string>> args;
  std::unique_ptr<io::H5Run> h5;  ///< opened by the first scree.world{}
  bool progress_tty = false;
  bool quiet = false;
  /// --sandbox: no shell, files read only inside the script's folder, written only under out_dir.
  bool sandbox = false;
  /// --allow-debug: the whole debug library and binary chunks (off by default).
  bool allow_debug = false;
  RunLimits limits;
  std::chrono::steady_clock::time_point started = std::chrono::steady_clock::now();
  /// The world inside w:run, if any (a stop names its step).
  World* running = nullptr;
  /// Set when a guard decided to stop the run (the exit status it gives), 0 otherwise.
  int stop_code = 0;
  /// The run file, opened (with /meta written) on first use.
  io::H5Run& file();
};

/// Register the `scree` library in L (scree.world, scree.vec3, scree.args, ...).
void open_scree(lua_State* L, RunContext* ctx);

/// Strict globals on (a metatable on _G: reading an unset global or assigning a new one is an
/// error naming the line) or off. Install after the libraries and `scree` are loaded.
void set_strict_globals(lua_State* L, bool strict);

}  // namespace scree::lua
