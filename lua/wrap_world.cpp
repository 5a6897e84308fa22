// scree.world, scree.restore and scree.clock; the world's fields, running it (run, solve, every), its
// measures (energy, critical_dt, unbalanced, summary, timers) and checkpoints.
#include "lua/wrap.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>
#include <utility>

#include "engine/core/log.hpp"
#include "engine/query/summary.hpp"
#include "lua/guards.hpp"
#include "lua/progress.hpp"
#include "lua/runtime.hpp"
#include "lua/sandbox.hpp"

namespace scree::lua {

namespace {

// a world userdata owning `world`, with the progress line wired to the run
void push_world(lua_State* L, World* world) {
  auto* lw = static_cast<LWorld*>(lua_newuserdatauv(L, sizeof(LWorld), 0));
  new (lw) LWorld();
  luaL_setmetatable(L, kWorldMT);
  lw->w = world;
  lw->ctx = g_ctx;
  if (g_ctx) {
    RunContext* c = g_ctx;
    world->poll = [c] { poll_guards(*c); };
    if (c->limits.max_balls > 0) {
      const auto most = static_cast<std::size_t>(c->limits.max_balls);
      world->set_ball_limit(most);
      if (world->balls().size() > most)
        throw LimitReached(strf("the world holds %zu balls, more than the limit of %zu (--max-balls)", world->balls().size(), most));
    }
  }
  if (g_ctx) {
    // progress on the terminal, or plain lines every 10 s in a log
    RunContext* ctx = g_ctx;
    World* w = lw->w;
    const auto origin = std::chrono::steady_clock::now();
    auto clock = std::make_shared<ProgressClock>();
    auto last_line = std::make_shared<double>(-1e9);
    w->progress = [ctx, w, origin, clock, last_line](std::int64_t done, std::int64_t total) {
      if (ctx->quiet) return;
      const double now = std::chrono::duration<double>(std::chrono::steady_clock::now() - origin).count();
      if (total < 0) {  // a run starts: its first line comes with the first measured rate
        clock->start(now);
        *last_line = -1e9;
        return;
      }
      clock->tick(done, now);
      const double el = clock->elapsed();
      const bool finished = done >= total;
      if (!ctx->progress_tty && !finished && el - *last_line < 10.0) return;
      if (!ctx->progress_tty && finished && el < 10.0) return;  // short runs stay quiet in logs
      *last_line = el;
      const double rate = clock->rate();
      const double eta = rate > 0 ? static_cast<double>(total - done) / rate : 0;
      std::fprintf(stderr, "%sstep %lld (%lld/%lld)  t = %.5g s  balls %zu  %.0f steps/s  ETA %.0f s%s", ctx->progress_tty ? "\r" : "",
                   static_cast<long long>(w->step_count()), static_cast<long long>(done), static_cast<long long>(total), w->time(), w->balls().size(),
                   rate, eta, ctx->progress_tty ? (finished ? "\n" : "   ") : "\n");
      std::fflush(stderr);
    };
  }
}

int l_world(lua_State* L) {
  WorldOptions opt;
  if (!lua_isnoneornil(L, 1)) {
    check_opts(L, 1, spec_of("world"));
    opt.gravity = opt_vec(L, 1, "gravity", opt.gravity, "world");
    lua_getfield(L, 1, "dt");
    if (lua_type(L, -1) == LUA_TNUMBER) {
      opt.dt_auto = false;
      opt.dt = lua_tonumber(L, -1);
    }
    lua_pop(L, 1);
    opt.safety = opt_num(L, 1, "safety", opt.safety);
    opt.seed = static_cast<std::uint64_t>(opt_num(L, 1, "seed", static_cast<double>(opt.seed)));
    opt.skin = opt_num(L, 1, "skin", opt.skin);
    opt.max_overlap = opt_num(L, 1, "max_overlap", opt.max_overlap);
    opt.max_move = static_cast<float>(opt_num(L, 1, "max_move", static_cast<double>(opt.max_move)));
    lua_getfield(L, 1, "energy");
    opt.energy = lua_toboolean(L, -1);
    lua_pop(L, 1);
  }
  push_world(L, new World(opt));
  if (g_ctx) g_ctx->file().meta_number("seed", static_cast<double>(opt.seed));
  return 1;
}

// relative checkpoint names live in the run's output folder
std::string checkpoint_path(const std::string& name) {
  if (name.empty()) fail("checkpoint: give a file name");
  if (name[0] == '/' || !g_ctx) return name;
  return (std::filesystem::path(g_ctx->out_dir) / name).string();
}

// a flat table of scene tags { key = string | number | boolean, ... }, in key order
io::SceneTags check_scene(lua_State* L, int idx, const char* what) {
  if (lua_type(L, idx) != LUA_TTABLE) fail(std::string(what) + ": the scene must be a table { key = value, ... } (got " + describe(L, idx) + ")");
  std::vector<std::pair<std::string, std::string>> tags;
  idx = lua_absindex(L, idx);
  lua_pushnil(L);
  while (lua_next(L, idx) != 0) {
    if (lua_type(L, -2) != LUA_TSTRING) fail(std::string(what) + ": scene keys must be strings (got " + describe(L, -2) + ")");
    std::string key = lua_tostring(L, -2), value;
    switch (lua_type(L, -1)) {
      case LUA_TSTRING:
        value = lua_tostring(L, -1);
        break;
      case LUA_TBOOLEAN:
        value = lua_toboolean(L, -1) ? "true" : "false";
        break;
      case LUA_TNUMBER:
        value = lua_isinteger(L, -1) ? strf("%lld", static_cast<long long>(lua_tointeger(L, -1))) : strf("%.15g", lua_tonumber(L, -1));
        break;
      default:
        fail(std::string(what) + ": scene value '" + key + "' must be a string, number or boolean (got " + describe(L, -1) + ")");
    }
    tags.emplace_back(std::move(key), std::move(value));
    lua_pop(L, 1);
  }
  std::sort(tags.begin(), tags.end());
  return tags;
}

int w_checkpoint(lua_State* L) {
  LWorld* lw = check_world(L, 1);
  if (lua_type(L, 2) != LUA_TSTRING) fail("checkpoint: give a file name, w:checkpoint(\"settled.h5\") (got " + describe(L, 2) + ")");
  const std::string path = checkpoint_path(lua_tostring(L, 2));
  check_write(path, "checkpoint");
  lw->w->checkpoint(path, lua_isnoneornil(L, 3) ? io::SceneTags{} : check_scene(L, 3, "checkpoint"));
  lua_pushstring(L, path.c_str());
  return 1;
}

int l_restore(lua_State* L) {
  if (lua_type(L, 1) != LUA_TSTRING) fail("restore: give a checkpoint file name (got " + describe(L, 1) + ")");
  std::string path = lua_tostring(L, 1);
  // as given (relative to the working folder), else in the run's output folder
  if (!std::filesystem::exists(path)) path = checkpoint_path(path);
  check_read(path, "restore");
  if (lua_isnoneornil(L, 2)) {
    push_world(L, World::restore(path).release());
  } else {
    const io::SceneTags expect = check_scene(L, 2, "restore");
    push_world(L, World::restore(path, &expect).release());
  }
  return 1;
}

int world_gc(lua_State* L) {
  auto* lw = static_cast<LWorld*>(luaL_testudata(L, 1, kWorldMT));
  if (lw && lw->w) {
    delete lw->w;
    lw->w = nullptr;
  }
  if (lw) {
    delete lw->snapshots;
    lw->snapshots = nullptr;
  }
  return 0;
}

// For the scope of w:run or w:solve: callbacks find the running thread, a stop (a limit, a
// signal) names this world's step, and the rows logged by callbacks are flushed at the end.
struct Running {
  LWorld* lw;
  lua_State* prev;
  World* prev_world;
  Running(LWorld* l, lua_State* L) : lw(l), prev(l->running), prev_world(l->ctx ? l->ctx->running : nullptr) {
    lw->running = L;
    if (lw->ctx) lw->ctx->running = lw->w;
  }
  Running(const Running&) = delete;
  Running& operator=(const Running&) = delete;
  ~Running() {
    lw->running = prev;
    if (!lw->ctx) return;
    lw->ctx->running = prev_world;
    try {
      if (lw->ctx->h5) lw->ctx->h5->maybe_flush(0.0);
    } catch (const std::exception& e) {
      log_line(LogLevel::warn, std::string("flushing the run file: ") + e.what());
    }
  }
};

int w_run(lua_State* L) {
  LWorld* lw = check_world(L, 1);
  check_opts(L, 2, spec_of("run"));
  const bool s = has(L, 2, "steps"), t = has(L, 2, "time");
  if (s == t) fail("run: give exactly one of steps and time");
  write_tables_meta(*lw->w, lw->ctx);  // the pair table may have changed since the last run
  const Running running(lw, L);
  if (s) {
    lw->w->run_steps(static_cast<std::int64_t>(opt_num(L, 2, "steps", 0)));
  } else {
    // a time takes at most as many steps of the current dt as steps = N may give
    const double duration = opt_num(L, 2, "time", 0), step = lw->w->dt();
    double most = 0;
    for (const OptSpec& o : spec_of("run").opts)
      if (o.key == "steps") most = o.hi;
    if (duration / step > most)
      fail(strf("run: time = %g s is %.3g steps of dt = %.4g s, more than the %g steps a run may take", duration, duration / step, step, most));
    lw->w->run_time(duration);
  }
  return 0;
}

int w_solve(lua_State* L) {
  LWorld* lw = check_world(L, 1);
  check_opts(L, 2, spec_of("solve"));
  const double ratio = opt_num(L, 2, "ratio", 1e-5);
  const auto max_steps = static_cast<std::int64_t>(opt_num(L, 2, "max_steps", 1e7));
  lua_getfield(L, 2, "warn");
  const bool warn = lua_isnil(L, -1) || lua_toboolean(L, -1);
  lua_pop(L, 1);
  write_tables_meta(*lw->w, lw->ctx);  // the pair table may have changed since the last run
  const Running running(lw, L);
  const std::int64_t n = lw->w->solve(ratio, max_steps);
  const double r = lw->w->unbalanced_ratio();
  if (warn && r >= ratio)
    log_line(LogLevel::warn, strf("solve: ratio %.3g not reached after %lld steps (now %.3g)", ratio, static_cast<long long>(n), r));
  lua_pushinteger(L, n);
  return 1;
}

int w_every(lua_State* L) {
  LWorld* lw = check_world(L, 1);
  Schedule sched;
  if (lua_type(L, 2) == LUA_TNUMBER) {
    // the range of { steps = N }, checked before the conversion (a larger count would overflow)
    const OptSpec* range = nullptr;
    for (const OptSpec& o : spec_of("every").opts)
      if (o.key == "steps") range = &o;
    const double n = lua_tonumber(L, 2);
    if (!(n >= range->lo && n <= range->hi) || std::floor(n) != n)
      fail("every: the step interval must be an integer in [" + fmt_num(range->lo) + ", " + fmt_num(range->hi) + "] (got " +
           (lua_isinteger(L, 2) ? std::to_string(lua_tointeger(L, 2)) : fmt_num(n)) + ")");
    sched.steps = static_cast<std::int64_t>(n);
  } else if (lua_type(L, 2) == LUA_TTABLE) {
    check_opts(L, 2, spec_of("every"));
    const bool s = has(L, 2, "steps"), t = has(L, 2, "time");
    if (s == t) fail("every: give exactly one of steps and time");
    sched.steps = static_cast<std::int64_t>(opt_num(L, 2, "steps", 0));
    sched.time = opt_num(L, 2, "time", 0);
  } else {
    fail("every: first argument must be a step count or { steps = N } / { time = T } (got " + describe(L, 2) + ")");
  }
  if (lua_type(L, 3) != LUA_TFUNCTION) fail("every: second argument must be a function (got " + describe(L, 3) + ")");
  luaL_where(L, 1);
  std::string where = lua_tostring(L, -1);
  lua_pop(L, 1);
  while (!where.empty() && (where.back() == ' ' || where.back() == ':')) where.pop_back();
  lua_pushvalue(L, 3);
  const int fref = luaL_ref(L, LUA_REGISTRYINDEX);
  if (lw->self_ref == LUA_NOREF) {
    lua_pushvalue(L, 1);
    lw->self_ref = luaL_ref(L, LUA_REGISTRYINDEX);
  }
  World* w = lw->w;
  lw->w->every(sched, [lw, w, fref, where]() {
    lua_State* T = lw->running;
    if (!T) return;
    lua_rawgeti(T, LUA_REGISTRYINDEX, fref);
    lua_rawgeti(T, LUA_REGISTRYINDEX, lw->self_ref);
    if (lua_pcall(T, 1, 0, 0) != LUA_OK) {
      std::string msg = lua_type(T, -1) == LUA_TSTRING ? lua_tostring(T, -1) : "(error object is not a string)";
      lua_pop(T, 1);
      throw LocatedError(msg + " (in the callback registered at " + where + ", at step " + std::to_string(w->step_count()) + ")");
    }
  });
  return 0;
}

int w_energy(lua_State* L) {
  LWorld* lw = check_world(L, 1);
  if (!lw->w->energy().tracking) {
    lw->w->enable_energy();
    log_line(LogLevel::info, strf("energy tracking starts at step %lld: friction, damping and boundary accumulate from here",
                                  static_cast<long long>(lw->w->step_count())));
  }
  const Energy e = lw->w->energy();
  lua_createtable(L, 0, 7);
  auto set = [&](const char* k, double v) {
    lua_pushnumber(L, v);
    lua_setfield(L, -2, k);
  };
  set("kinetic", e.kinetic);
  set("gravity", e.gravity);
  set("strain", e.strain);
  set("friction", e.friction);
  set("damping", e.damping);
  set("boundary", e.boundary);
  set("total", energy_total(e));
  return 1;
}

int w_critical_dt(lua_State* L) {
  LWorld* lw = check_world(L, 1);
  const CriticalStep c = lw->w->critical_step();
  lua_pushnumber(L, c.dt);
  lua_createtable(L, 0, 6);
  lua_pushinteger(L, c.ball_id);
  lua_setfield(L, -2, "ball");
  if (c.material >= 0) {
    lua_pushstring(L, lw->w->materials()[c.material].name.c_str());
    lua_setfield(L, -2, "material");
    lua_pushstring(L, lw->w->materials()[c.other].name.c_str());
    lua_setfield(L, -2, "other");
  }
  lua_pushstring(L, c.rotational ? "shear" : "normal");
  lua_setfield(L, -2, "mode");
  lua_pushnumber(L, c.stiffness);
  lua_setfield(L, -2, "stiffness");
  lua_pushnumber(L, c.dashpot);
  lua_setfield(L, -2, "dashpot");
  if (c.bond >= 0) {
    lua_pushinteger(L, static_cast<lua_Integer>(c.bond));
    lua_setfield(L, -2, "bond");
  }
  if (c.clump >= 0) {  // a clump's mass or principal moment on a member's contact
    lua_pushinteger(L, static_cast<lua_Integer>(c.clump));
    lua_setfield(L, -2, "clump");
    lua_pushstring(L, c.clump_rotation ? "rotation" : "translation");
    lua_setfield(L, -2, "motion");
  }
  if (c.body >= 0) {  // a body's cables, or its own mass against its ball contacts (mode "body")
    lua_pushinteger(L, c.body + 1);
    lua_setfield(L, -2, "body");
    if (c.body_contact || c.wall_contact) {
      lua_pushstring(L, c.wall_contact ? "wall" : "body");
      lua_setfield(L, -2, "mode");
    }
  }
  return 2;
}

int w_summary(lua_State* L) {
  const Summary s = summary(*check_world(L, 1)->w);
  lua_createtable(L, 0, 6);
  lua_pushnumber(L, s.kinetic_translation);
  lua_setfield(L, -2, "kinetic_translation");
  lua_pushnumber(L, s.kinetic_rotation);
  lua_setfield(L, -2, "kinetic_rotation");
  push_vec(L, s.com);
  lua_setfield(L, -2, "com");
  lua_pushnumber(L, s.max_z);
  lua_setfield(L, -2, "max_z");
  lua_pushnumber(L, s.mass);
  lua_setfield(L, -2, "mass");
  lua_pushnumber(L, s.coordination);
  lua_setfield(L, -2, "coordination");
  return 1;
}

int w_timers(lua_State* L) {
  LWorld* lw = check_world(L, 1);
  const PhaseTimes& t = lw->w->phase_times();
  lua_createtable(L, 0, static_cast<int>(Phase::count));
  for (int k = 0; k < static_cast<int>(Phase::count); ++k) {
    lua_pushnumber(L, t.seconds(static_cast<Phase>(k)));
    lua_setfield(L, -2, std::string(kPhaseNames[static_cast<std::size_t>(k)]).c_str());
  }
  return 1;
}

// A "Key:  N kB" line of /proc/self/status in bytes, or -1 (not Linux).
double proc_status_bytes(const char* key) {
  std::FILE* f = std::fopen("/proc/self/status", "r");
  if (!f) return -1;
  char line[256];
  double v = -1;
  const std::size_t n = std::strlen(key);
  while (std::fgets(line, sizeof line, f))
    if (std::strncmp(line, key, n) == 0 && line[n] == ':') {
      v = 1024.0 * std::strtod(line + n + 1, nullptr);
      break;
    }
  std::fclose(f);
  return v;
}

int w_memory(lua_State* L) {
  LWorld* lw = check_world(L, 1);
  const auto parts = lw->w->memory();
  lua_createtable(L, 0, static_cast<int>(parts.size()) + 3);
  double total = 0;
  for (const auto& p : parts) {
    lua_pushnumber(L, static_cast<double>(p.bytes));
    lua_setfield(L, -2, p.name);
    total += static_cast<double>(p.bytes);
  }
  lua_pushnumber(L, total);
  lua_setfield(L, -2, "total");
  for (const auto& [key, name] : {std::pair{"VmRSS", "process"}, std::pair{"VmHWM", "process_peak"}}) {
    const double v = proc_status_bytes(key);
    if (v < 0) continue;
    lua_pushnumber(L, v);
    lua_setfield(L, -2, name);
  }
  return 1;
}

int l_clock(lua_State* L) {
  lua_pushnumber(L, std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count());
  return 1;
}

int w_unbalanced(lua_State* L) {
  lua_pushnumber(L, check_world(L, 1)->w->unbalanced_ratio());
  return 1;
}

int world_index(lua_State* L) {
  LWorld* lw = check_world(L, 1);
  const char* k = lua_tostring(L, 2);
  if (!k) fail("world: bad key " + describe(L, 2));
  luaL_getmetatable(L, kWorldMT);
  lua_getfield(L, -1, "methods");
  lua_getfield(L, -1, k);
  if (!lua_isnil(L, -1)) return 1;
  lua_pop(L, 3);
  World& w = *lw->w;
  const std::string key = k;
  if (key == "time")
    lua_pushnumber(L, w.time());
  else if (key == "step")
    lua_pushinteger(L, w.step_count());
  else if (key == "dt")
    lua_pushnumber(L, w.dt());
  else if (key == "safety")
    lua_pushnumber(L, w.safety());
  else if (key == "ball_count")
    lua_pushinteger(L, static_cast<lua_Integer>(w.balls().size()));
  else if (key == "contacts")
    lua_pushinteger(L, static_cast<lua_Integer>(w.contact_count()));
  else if (key == "gravity")
    push_vec(L, w.gravity());
  else if (key == "seed")
    lua_pushinteger(L, static_cast<lua_Integer>(w.seed()));
  else if (key == "neighbor_builds")
    lua_pushinteger(L, w.neighbor_builds());
  else if (key == "pairs")
    lua_pushinteger(L, static_cast<lua_Integer>(w.pair_count()));
  else if (key == "bonds")
    lua_pushinteger(L, static_cast<lua_Integer>(w.bonds().size()));
  else if (key == "broken_bonds")
    lua_pushinteger(L, static_cast<lua_Integer>(w.bond_breaks().size()));
  else
    fail("world has no field or method '" + key +
         "' (fields: time, step, dt, safety, ball_count, contacts, pairs, bonds, broken_bonds, gravity, seed, neighbor_builds; scree help lists "
         "the methods)");
  return 1;
}

int world_newindex(lua_State* L) {
  LWorld* lw = check_world(L, 1);
  const std::string k = lua_tostring(L, 2) ? lua_tostring(L, 2) : "?";
  if (k == "dt") {
    if (lua_type(L, 3) == LUA_TSTRING && std::string(lua_tostring(L, 3)) == "auto")
      lw->w->set_dt_auto(lw->w->safety());
    else if (lua_type(L, 3) == LUA_TNUMBER) {
      // the range of scree.world{ dt = }, so that both ways take the same values
      check_value(spec_of("world"), "dt", lua_tonumber(L, 3), "dt");
      lw->w->set_dt(lua_tonumber(L, 3));
    } else
      fail("dt must be a number or \"auto\" (got " + describe(L, 3) + ")");
  } else if (k == "safety") {
    if (lua_type(L, 3) != LUA_TNUMBER) fail("safety must be a number (got " + describe(L, 3) + ")");
    check_value(spec_of("world"), "safety", lua_tonumber(L, 3), "safety");
    lw->w->set_dt_auto(lua_tonumber(L, 3));
  } else if (k == "gravity") {
    lw->w->set_gravity(check_vec(L, 3, "gravity"));
  } else {
    fail("world field '" + k + "' cannot be set (settable: dt, safety, gravity)");
  }
  return 0;
}

}  // namespace

void open_world(lua_State* L, int lib) {
  make_meta(L, kWorldMT, {{"__index", guarded<world_index>}, {"__newindex", guarded<world_newindex>}, {"__gc", world_gc}},
            {{"checkpoint", guarded<w_checkpoint>},
             {"run", guarded<w_run>},
             {"solve", guarded<w_solve>},
             {"every", guarded<w_every>},
             {"energy", guarded<w_energy>},
             {"critical_dt", guarded<w_critical_dt>},
             {"unbalanced", guarded<w_unbalanced>},
             {"summary", guarded<w_summary>},
             {"timers", guarded<w_timers>},
             {"memory", guarded<w_memory>}});
  add_functions(L, lib, {{"world", guarded<l_world>}, {"restore", guarded<l_restore>}, {"clock", l_clock}});
}

}  // namespace scree::lua
