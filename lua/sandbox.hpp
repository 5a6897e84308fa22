#pragma once
// The Lua libraries a script gets, and the sandbox for running scripts one does not trust
// (scree run --sandbox; docs/sandbox.md states what it promises and what it does not).
//
// Every run: the standard libraries, but chunks load as text only (load, loadfile, dofile and
// require refuse precompiled bytecode, which can crash the interpreter) and the debug library
// keeps only debug.traceback and debug.getinfo (the rest can swap a userdata's metatable or
// upvalues and so corrupt the host); --allow-debug gives both back.
//
// The sandbox adds: no os.execute, os.remove, os.rename, os.exit, os.getenv, os.tmpname,
// os.setlocale, io.popen, io.input, io.output, io.tmpfile, package.loadlib, C modules or debug
// library; io.open, io.lines, loadfile, dofile, require and the engine's readers (STL meshes,
// checkpoints, run files) read only inside the script's folder, the lib/ folder beside it and
// the output folder; every file written (run file, snapshots, plots, checkpoints, io.open for
// writing) goes under the output folder. A refused call is an error naming the script line.
#include <string>

#include "lua/binding.hpp"

namespace scree::lua {

/// Open the standard libraries into L as described above (before open_scree).
void open_libraries(lua_State* L, const RunContext& ctx);

/// Replace what the sandbox refuses by refusals (after open_scree and install_guards).
void apply_sandbox(lua_State* L, RunContext& ctx);

/// In the sandbox, an error naming `what` unless `path` lies inside the folders a script may
/// read; outside it nothing.
void check_read(const std::string& path, const std::string& what);
/// In the sandbox, an error naming `what` unless `path` lies under the output folder.
void check_write(const std::string& path, const std::string& what);

}  // namespace scree::lua
