#pragma once
// What stops a run cleanly from outside the script: --time-limit, --memory-limit, --max-balls,
// SIGINT and SIGTERM, and os.exit. Each flushes and closes the run file before the process
// ends, so that every row written up to that moment stays readable; a kill (SIGKILL) still loses
// at most the rows of the last flush budget (kFlushBudget) since a count hook flushes on time
// even while a long callback runs.
#include <string>

#include "lua/binding.hpp"

namespace scree::lua {

/// Exit status of a run stopped by one of its limits.
constexpr int kExitLimit = 3;
/// Seconds of wall time after which buffered rows are written, even inside a callback.
constexpr double kFlushBudget = 2.0;

/// The count hook (limits, signals and the flush budget), the cap on Lua's own memory, and
/// os.exit closing the run file first. Signals only where `signals` is set (scree run).
void install_guards(lua_State* L, RunContext& ctx, bool signals);

/// Between engine steps (World::poll): a signal or a limit throws LimitReached, ctx.stop_code
/// set to the exit status.
void poll_guards(RunContext& ctx);

/// End the process now: "FILE:LINE: stopped: WHY at step N" on stderr, the run file flushed and
/// closed, exit status `code`. `level` is the stack level of the script line to name (0 in a
/// hook, 1 in a C function called from the script).
[[noreturn]] void stop_run(lua_State* L, RunContext& ctx, const std::string& why, int code, int level);

/// When a guard fired during the script (Lua ran out of its capped memory, say) but the script
/// ended by an error: the message to print instead and its exit status; "" when none fired.
std::string guard_message(RunContext& ctx);

}  // namespace scree::lua
