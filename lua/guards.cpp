#include "lua/guards.hpp"

#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>

#include "engine/core/error.hpp"
#include "engine/core/log.hpp"
#include "engine/world.hpp"
#include "lua/runtime.hpp"

namespace scree::lua {

namespace {

using Clock = std::chrono::steady_clock;

// Lua instructions between two visits of the hook: ~50 us of script at 2e8 instructions/s, so
// its clock read costs well under 0.1 % and an endless loop is seen at once
constexpr int kHookCount = 10000;
// resident memory is read from /proc at most this often (a read is a few microseconds)
constexpr double kMemoryCheckSeconds = 0.1;

RunContext* g_guarded = nullptr;  // the run the guards watch (one per process)
volatile std::sig_atomic_t g_signal = 0;
Clock::time_point g_last_memory_check{};

// Lua's allocator with a cap: allocations past the memory limit set `hit` (the hook then stops
// the run); one that would go far past it is refused, so that string.rep("x", 1e12) fails at
// once instead of exhausting the machine. Small overshoots are let through: a refusal inside
// the binding's own calls would unwind C++ frames by longjmp.
struct CappedAlloc {
  lua_Alloc next = nullptr;
  void* next_ud = nullptr;
  std::size_t used = 0, cap = 0, hard_cap = 0;
  bool hit = false;
};
CappedAlloc g_alloc;

void* capped_alloc(void* ud, void* ptr, std::size_t osize, std::size_t nsize) {
  auto* a = static_cast<CappedAlloc*>(ud);
  const std::size_t old = ptr ? osize : 0;
  if (nsize > old) {
    const std::size_t after = a->used + (nsize - old);
    if (after > a->cap) a->hit = true;
    if (after > a->hard_cap) return nullptr;
  }
  void* p = a->next(a->next_ud, ptr, osize, nsize);
  if (p || nsize == 0) a->used = a->used - old + nsize;
  return p;
}

double resident_mb() {
  std::ifstream f("/proc/self/statm");
  long long pages = 0, resident = 0;
  if (!(f >> pages >> resident)) return 0;
  return static_cast<double>(resident) * static_cast<double>(sysconf(_SC_PAGESIZE)) / (1024.0 * 1024.0);
}

const char* signal_name(int sig) { return sig == SIGINT ? "SIGINT" : sig == SIGTERM ? "SIGTERM" : "a signal"; }

extern "C" void on_signal(int sig) { g_signal = sig; }  // SA_RESETHAND: a second one kills at once

// Whether the run must stop now; if so, why and with which exit status.
bool stop_due(RunContext& ctx, std::string& why, int& code) {
  if (g_signal) {
    why = std::string("stopped by signal ") + signal_name(g_signal);
    code = 128 + g_signal;
    return true;
  }
  const RunLimits& lim = ctx.limits;
  const auto now = Clock::now();
  if (lim.time_s > 0) {
    const double el = std::chrono::duration<double>(now - ctx.started).count();
    if (el > lim.time_s) {
      why = strf("the time limit of %g s is reached (--time-limit; %.1f s since the script started)", lim.time_s, el);
      code = kExitLimit;
      return true;
    }
  }
  if (lim.memory_mb > 0) {
    if (g_alloc.hit) {
      why = strf("the memory limit of %g MB is reached (--memory-limit; Lua's own memory is %.1f MB)", lim.memory_mb,
                 static_cast<double>(g_alloc.used) / (1024.0 * 1024.0));
      code = kExitLimit;
      return true;
    }
    if (std::chrono::duration<double>(now - g_last_memory_check).count() > kMemoryCheckSeconds) {
      g_last_memory_check = now;
      const double rss = resident_mb();
      if (rss > lim.memory_mb) {
        why = strf("the memory limit of %g MB is reached (--memory-limit; the process holds %.1f MB)", lim.memory_mb, rss);
        code = kExitLimit;
        return true;
      }
    }
  }
  return false;
}

void hook(lua_State* L, lua_Debug*) {
  RunContext* ctx = g_guarded;
  if (!ctx) return;
  std::string why;
  int code = 0;
  if (stop_due(*ctx, why, code)) stop_run(L, *ctx, why, code, 0);
  // rows appended before a long callback reach the disk within the flush budget
  if (ctx->h5) {
    try {
      ctx->h5->maybe_flush(kFlushBudget);
    } catch (const std::exception& e) {
      log_line(LogLevel::warn, std::string("flushing the run file: ") + e.what());
    }
  }
}

void close_run_file(RunContext& ctx) {
  if (!ctx.h5) return;
  try {
    ctx.h5->flush();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "scree: %s\n", e.what());
  }
  ctx.h5.reset();
}

// os.exit: the run file closed first (its buffered rows written), then Lua's own os.exit
int os_exit(lua_State* L) {
  if (g_guarded) close_run_file(*g_guarded);
  lua_pushvalue(L, lua_upvalueindex(1));
  lua_insert(L, 1);
  lua_call(L, lua_gettop(L) - 1, 0);
  return 0;
}

// "script.lua:12: " for the script line at `level`, or ""
std::string where(lua_State* L, int level) {
  lua_Debug ar;
  for (int l = level; lua_getstack(L, l, &ar); ++l) {
    lua_getinfo(L, "Sl", &ar);
    if (ar.currentline > 0) return strf("%s:%d: ", ar.short_src, ar.currentline);
  }
  return "";
}

}  // namespace

void install_guards(lua_State* L, RunContext& ctx, bool signals) {
  g_guarded = &ctx;
  lua_sethook(L, hook, LUA_MASKCOUNT, kHookCount);
  if (ctx.limits.memory_mb > 0) {
    g_alloc.next = lua_getallocf(L, &g_alloc.next_ud);
    g_alloc.used = static_cast<std::size_t>(lua_gc(L, LUA_GCCOUNT)) * 1024 + static_cast<std::size_t>(lua_gc(L, LUA_GCCOUNTB));
    g_alloc.cap = static_cast<std::size_t>(ctx.limits.memory_mb * 1024 * 1024);
    g_alloc.hard_cap = g_alloc.cap + std::max<std::size_t>(g_alloc.cap / 8, 16u << 20);
    lua_setallocf(L, capped_alloc, &g_alloc);
  }
  if (signals) {
    struct sigaction sa {};
    sa.sa_handler = on_signal;
    sa.sa_flags = SA_RESETHAND | SA_RESTART;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, nullptr);
    sigaction(SIGTERM, &sa, nullptr);
  }
  // os.exit closes the run file first (the sandbox replaces os.exit by a refusal afterwards)
  lua_getglobal(L, "os");
  if (lua_istable(L, -1)) {
    lua_getfield(L, -1, "exit");
    if (lua_isfunction(L, -1)) {
      lua_pushcclosure(L, os_exit, 1);
      lua_setfield(L, -2, "exit");
    } else {
      lua_pop(L, 1);
    }
  }
  lua_pop(L, 1);
}

void poll_guards(RunContext& ctx) {
  std::string why;
  int code = 0;
  if (!stop_due(ctx, why, code)) return;
  ctx.stop_code = code;
  // the step now: by the time the error reaches the script the run has unwound
  if (ctx.running) why += strf(" at step %lld (t = %.6g s)", static_cast<long long>(ctx.running->step_count()), ctx.running->time());
  throw LimitReached(why);
}

void stop_run(lua_State* L, RunContext& ctx, const std::string& why, int code, int level) {
  std::string at;
  if (ctx.running) at = strf(" at step %lld (t = %.6g s)", static_cast<long long>(ctx.running->step_count()), ctx.running->time());
  std::fflush(stdout);
  std::fprintf(stderr, "%sstopped: %s%s\n", L ? where(L, level).c_str() : "", why.c_str(), at.c_str());
  const std::string file = ctx.h5 ? ctx.h5->path() : "";
  close_run_file(ctx);
  if (!file.empty()) std::fprintf(stderr, "scree: %s holds everything written before the stop\n", file.c_str());
  std::fflush(stderr);
  std::exit(code);
}

std::string guard_message(RunContext& ctx) {
  std::string why;
  int code = 0;
  if (!stop_due(ctx, why, code)) return "";
  ctx.stop_code = code;
  return why;
}

void stop_limit(lua_State* L, const char* why) {
  if (!g_guarded) {
    std::snprintf(g_errbuf, sizeof g_errbuf, "%s", why);
    raise_errbuf(L, false);
    __builtin_unreachable();  // lua_error does not return
  }
  stop_run(L, *g_guarded, why, g_guarded->stop_code ? g_guarded->stop_code : kExitLimit, 1);
}

}  // namespace scree::lua
