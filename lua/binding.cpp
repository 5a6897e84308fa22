#include "lua/binding.hpp"

#include <omp.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <sstream>

#include "engine/contact/registry.hpp"
#include "engine/core/error.hpp"
#include "engine/core/log.hpp"
#include "engine/generate/generate.hpp"
#include "engine/world.hpp"
#include "lua/schema.hpp"
#include "render/draw.hpp"
#include "render/plot.hpp"
#include "render/scene.hpp"

namespace scree::lua {

// ---------------------------------------------------------------- run file

io::H5Run& RunContext::file() {
  if (!h5) {
    std::error_code ec;
    std::filesystem::create_directories(out_dir, ec);
    if (ec) throw Error("cannot create output directory '" + out_dir + "': " + ec.message());
    std::string stem = std::filesystem::path(script_path).stem().string();
    if (stem.empty()) stem = "run";
    h5 = std::make_unique<io::H5Run>((std::filesystem::path(out_dir) / (stem + ".h5")).string());
    h5->meta_string("script", script_text);
    h5->meta_string("script_path", script_path);
    std::string a;
    for (const auto& [k, v] : args) a += (a.empty() ? "" : "\n") + k + "=" + v;
    h5->meta_string("args", a);
    h5->meta_string("version", SCREE_VERSION);
    h5->meta_string("units", "SI: m, kg, s, N, J, rad; z is up");
    h5->flush();
  }
  return *h5;
}

namespace {

// ---------------------------------------------------------------- errors

/// An error whose message already starts with `file:line:` (from a callback).
struct LocatedError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// the message is copied here so that no C++ object is alive when lua_error longjmps
thread_local char g_errbuf[4096];

template <int (*F)(lua_State*)>
int guarded(lua_State* L) {
  bool located = false;
  try {
    return F(L);
  } catch (const LocatedError& e) {
    std::snprintf(g_errbuf, sizeof g_errbuf, "%s", e.what());
    located = true;
  } catch (const std::exception& e) {
    std::snprintf(g_errbuf, sizeof g_errbuf, "%s", e.what());
  }
  if (located) {
    lua_pushstring(L, g_errbuf);
  } else {
    luaL_where(L, 1);
    lua_pushstring(L, g_errbuf);
    lua_concat(L, 2);
  }
  return lua_error(L);
}

[[noreturn]] void fail(const std::string& msg) { throw Error(msg); }

std::string fmt_num(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

std::string describe(lua_State* L, int idx) {
  switch (lua_type(L, idx)) {
    case LUA_TNUMBER: return fmt_num(lua_tonumber(L, idx));
    case LUA_TSTRING: return std::string("\"") + lua_tostring(L, idx) + "\"";
    case LUA_TNIL: return "nil";
    case LUA_TBOOLEAN: return lua_toboolean(L, idx) ? "true" : "false";
    default: return luaL_typename(L, idx);
  }
}

// ---------------------------------------------------------------- userdata types

constexpr const char* kWorldMT = "scree.World";
constexpr const char* kBallMT = "scree.Ball";
constexpr const char* kMatMT = "scree.Material";
constexpr const char* kWallMT = "scree.Wall";
constexpr const char* kVecMT = "scree.vec3";
constexpr const char* kSeriesMT = "scree.Series";
constexpr const char* kGroupMT = "scree.Group";
constexpr const char* kMeshMT = "scree.Mesh";
constexpr const char* kBodyMT = "scree.Body";
constexpr const char* kCableMT = "scree.Cable";
constexpr const char* kMeasureMT = "scree.Measure";
constexpr const char* kTemplateMT = "scree.ClumpTemplate";
constexpr const char* kClumpMT = "scree.Clump";

struct LWorld {
  World* w = nullptr;
  RunContext* ctx = nullptr;
  lua_State* running = nullptr;  // the thread inside w:run, for callbacks
  int self_ref = LUA_NOREF;
  std::map<std::string, int>* snapshots = nullptr;  // w:snapshot's counter per file pattern (frame numbers)
};
struct LBall {
  World* w;
  Handle h;
};
struct LMat {
  World* w;
  std::int32_t idx;
};
struct LWall {
  World* w;
  std::size_t idx;
};
struct LTemplate {
  World* w;
  std::size_t idx;
};
struct LClump {
  World* w;
  std::size_t idx;
};
struct LSeries {
  RunContext* ctx;
  int id;
};

RunContext* g_ctx = nullptr;

LWorld* check_world(lua_State* L, int idx) {
  auto* p = static_cast<LWorld*>(luaL_testudata(L, idx, kWorldMT));
  if (!p || !p->w) fail("expected a world (did you write w.f() instead of w:f()?)");
  return p;
}

template <class T>
T* push_child(lua_State* L, const char* mt, int world_idx, const T& v) {
  world_idx = lua_absindex(L, world_idx);
  auto* p = static_cast<T*>(lua_newuserdatauv(L, sizeof(T), 1));
  *p = v;
  luaL_setmetatable(L, mt);
  // keep the world alive while a handle to one of its objects exists
  lua_pushvalue(L, world_idx);
  lua_setiuservalue(L, -2, 1);
  return p;
}

void push_vec(lua_State* L, const Vec3& v) {
  auto* p = static_cast<double*>(lua_newuserdatauv(L, 3 * sizeof(double), 0));
  p[0] = v.x();
  p[1] = v.y();
  p[2] = v.z();
  luaL_setmetatable(L, kVecMT);
}

bool to_vec(lua_State* L, int idx, Vec3& out) {
  idx = lua_absindex(L, idx);
  if (auto* p = static_cast<double*>(luaL_testudata(L, idx, kVecMT))) {
    out = Vec3(p[0], p[1], p[2]);
    return true;
  }
  if (lua_type(L, idx) != LUA_TTABLE) return false;
  if (lua_rawlen(L, idx) == 3) {
    for (int c = 0; c < 3; ++c) {
      lua_rawgeti(L, idx, c + 1);
      if (lua_type(L, -1) != LUA_TNUMBER) {
        lua_pop(L, 1);
        return false;
      }
      out[c] = lua_tonumber(L, -1);
      lua_pop(L, 1);
    }
    return true;
  }
  const char* names[3] = {"x", "y", "z"};
  for (int c = 0; c < 3; ++c) {
    lua_getfield(L, idx, names[c]);
    if (lua_type(L, -1) != LUA_TNUMBER) {
      lua_pop(L, 1);
      return false;
    }
    out[c] = lua_tonumber(L, -1);
    lua_pop(L, 1);
  }
  return true;
}

Vec3 check_vec(lua_State* L, int idx, const std::string& what) {
  Vec3 v;
  if (!to_vec(L, idx, v)) fail(what + " must be a vector {x, y, z} (got " + describe(L, idx) + ")");
  if (!v.allFinite()) fail(what + " must be finite");
  return v;
}

std::int32_t to_material(lua_State* L, int idx, World& w, const std::string& what) {
  if (auto* m = static_cast<LMat*>(luaL_testudata(L, idx, kMatMT))) {
    if (m->w != &w) fail(what + ": the material belongs to another world");
    return m->idx;
  }
  if (lua_type(L, idx) == LUA_TSTRING) {
    const std::string name = lua_tostring(L, idx);
    const std::int32_t i = w.materials().find(name);
    if (i < 0) {
      std::string known;
      for (std::int32_t k = 0; k < w.materials().size(); ++k) known += (k ? ", " : "") + w.materials()[k].name;
      fail(what + ": unknown material '" + name + "' (defined: " + known + ")");
    }
    return i;
  }
  fail(what + " must be a material or a material name (got " + describe(L, idx) + ")");
}

// ---------------------------------------------------------------- option tables

/// Check an option table against its schema: unknown keys, types, ranges, required keys.
void check_opts(lua_State* L, int idx, const CallSpec& spec) {
  idx = lua_absindex(L, idx);
  const std::string call(spec.name);
  if (lua_type(L, idx) != LUA_TTABLE) fail(call + ": expected an option table { ... } (got " + describe(L, idx) + ")");
  lua_pushnil(L);
  while (lua_next(L, idx) != 0) {
    if (lua_type(L, -2) != LUA_TSTRING) {
      lua_pop(L, 2);
      fail(call + ": option keys must be names (got " + describe(L, -1) + ")");
    }
    const std::string key = lua_tostring(L, -2);
    const OptSpec* o = nullptr;
    for (const OptSpec& s : spec.opts)
      if (s.key == key) o = &s;
    if (!o) {
      std::string accepted;
      for (const OptSpec& s : spec.opts) accepted += (accepted.empty() ? "" : ", ") + std::string(s.key);
      lua_pop(L, 2);
      fail(call + ": unknown option '" + key + "' (accepted: " + accepted + ")");
    }
    const int t = lua_type(L, -1);
    bool ok = true;
    std::string want;
    switch (o->type) {
      case OptType::number: ok = t == LUA_TNUMBER; want = "a number"; break;
      case OptType::integer:
        ok = t == LUA_TNUMBER && std::floor(lua_tonumber(L, -1)) == lua_tonumber(L, -1);
        want = "an integer";
        break;
      case OptType::string: ok = t == LUA_TSTRING; want = "a string"; break;
      case OptType::boolean: ok = t == LUA_TBOOLEAN; want = "true or false"; break;
      case OptType::table: ok = t == LUA_TTABLE; want = "a table"; break;
      case OptType::function: ok = t == LUA_TFUNCTION; want = "a function"; break;
      case OptType::vec3: {
        Vec3 v;
        ok = to_vec(L, -1, v);
        want = "a vector {x, y, z}";
        break;
      }
      case OptType::material: ok = t == LUA_TSTRING || luaL_testudata(L, -1, kMatMT); want = "a material or material name"; break;
      case OptType::number_or_auto:
        ok = t == LUA_TNUMBER || (t == LUA_TSTRING && std::strcmp(lua_tostring(L, -1), "auto") == 0);
        want = "a number or \"auto\"";
        break;
      case OptType::any: break;
    }
    if (!ok) {
      const std::string got = describe(L, -1);
      lua_pop(L, 2);
      fail(call + ": " + key + " must be " + want + " (got " + got + ")");
    }
    if (t == LUA_TNUMBER && (o->type == OptType::number || o->type == OptType::integer || o->type == OptType::number_or_auto)) {
      const double v = lua_tonumber(L, -1);
      const bool below = o->lo_open ? !(v > o->lo) : !(v >= o->lo);
      const bool above = o->hi_open ? !(v < o->hi) : !(v <= o->hi);
      if (below || above) {
        std::string rule;
        if (below) rule = std::string(o->lo_open ? "> " : ">= ") + fmt_num(o->lo);
        else rule = std::string(o->hi_open ? "< " : "<= ") + fmt_num(o->hi);
        lua_pop(L, 2);
        fail(call + ": " + key + " must be " + rule + " (got " + fmt_num(v) + ")");
      }
    }
    lua_pop(L, 1);
  }
  for (const OptSpec& s : spec.opts) {
    if (!s.required) continue;
    lua_getfield(L, idx, std::string(s.key).c_str());
    const bool missing = lua_isnil(L, -1);
    lua_pop(L, 1);
    if (missing) fail(call + ": missing required option '" + std::string(s.key) + "'");
  }
}

const CallSpec& spec_of(const char* name) { return *find_call(name); }

bool has(lua_State* L, int idx, const char* key) {
  lua_getfield(L, idx, key);
  const bool r = !lua_isnil(L, -1);
  lua_pop(L, 1);
  return r;
}
double opt_num(lua_State* L, int idx, const char* key, double def) {
  lua_getfield(L, idx, key);
  const double v = lua_isnil(L, -1) ? def : lua_tonumber(L, -1);
  lua_pop(L, 1);
  return v;
}
std::string opt_str(lua_State* L, int idx, const char* key, const std::string& def) {
  lua_getfield(L, idx, key);
  const std::string v = lua_isnil(L, -1) ? def : lua_tostring(L, -1);
  lua_pop(L, 1);
  return v;
}
Vec3 opt_vec(lua_State* L, int idx, const char* key, const Vec3& def, const std::string& call) {
  lua_getfield(L, idx, key);
  Vec3 v = def;
  if (!lua_isnil(L, -1)) v = check_vec(L, -1, call + ": " + key);
  lua_pop(L, 1);
  return v;
}
std::int32_t opt_mat(lua_State* L, int idx, const char* key, World& w, std::int32_t def, const std::string& call) {
  lua_getfield(L, idx, key);
  std::int32_t m = def;
  if (!lua_isnil(L, -1)) m = to_material(L, -1, w, call + ": " + key);
  lua_pop(L, 1);
  return m;
}

// ---------------------------------------------------------------- vec3

double* check_vecud(lua_State* L, int idx) {
  auto* p = static_cast<double*>(luaL_testudata(L, idx, kVecMT));
  if (!p) fail("expected a vec3 (got " + describe(L, idx) + ")");
  return p;
}

int l_vec3(lua_State* L) {
  if (lua_gettop(L) == 1) {
    push_vec(L, check_vec(L, 1, "vec3"));
    return 1;
  }
  Vec3 v;
  for (int c = 0; c < 3; ++c) {
    if (lua_type(L, c + 1) != LUA_TNUMBER) fail("vec3: component " + std::to_string(c + 1) + " must be a number (got " + describe(L, c + 1) + ")");
    v[c] = lua_tonumber(L, c + 1);
  }
  push_vec(L, v);
  return 1;
}
int vec_index(lua_State* L) {
  const double* p = check_vecud(L, 1);
  if (lua_type(L, 2) == LUA_TNUMBER) {
    const lua_Integer i = lua_tointeger(L, 2);
    if (i < 1 || i > 3) fail("vec3 index must be 1, 2 or 3 (got " + describe(L, 2) + ")");
    lua_pushnumber(L, p[i - 1]);
    return 1;
  }
  const char* k = lua_tostring(L, 2);
  if (!k) fail("vec3: bad key");
  if (!std::strcmp(k, "x")) lua_pushnumber(L, p[0]);
  else if (!std::strcmp(k, "y")) lua_pushnumber(L, p[1]);
  else if (!std::strcmp(k, "z")) lua_pushnumber(L, p[2]);
  else {
    luaL_getmetatable(L, kVecMT);
    lua_getfield(L, -1, "methods");
    lua_getfield(L, -1, k);
    if (lua_isnil(L, -1)) fail(std::string("vec3 has no field '") + k + "' (x, y, z, 1-3, norm, dot, cross, unit)");
  }
  return 1;
}
int vec_add(lua_State* L) {
  push_vec(L, check_vec(L, 1, "vec3 +") + check_vec(L, 2, "vec3 +"));
  return 1;
}
int vec_sub(lua_State* L) {
  push_vec(L, check_vec(L, 1, "vec3 -") - check_vec(L, 2, "vec3 -"));
  return 1;
}
int vec_mul(lua_State* L) {
  if (lua_type(L, 1) == LUA_TNUMBER) push_vec(L, lua_tonumber(L, 1) * check_vec(L, 2, "vec3 *"));
  else if (lua_type(L, 2) == LUA_TNUMBER) push_vec(L, lua_tonumber(L, 2) * check_vec(L, 1, "vec3 *"));
  else fail("vec3 * needs a number on one side (use v:dot(u) or v:cross(u))");
  return 1;
}
int vec_div(lua_State* L) {
  if (lua_type(L, 2) != LUA_TNUMBER) fail("vec3 / needs a number divisor");
  push_vec(L, check_vec(L, 1, "vec3 /") / lua_tonumber(L, 2));
  return 1;
}
int vec_unm(lua_State* L) {
  push_vec(L, -check_vec(L, 1, "vec3"));
  return 1;
}
int vec_eq(lua_State* L) {
  lua_pushboolean(L, check_vec(L, 1, "vec3") == check_vec(L, 2, "vec3"));
  return 1;
}
int vec_tostring(lua_State* L) {
  const double* p = check_vecud(L, 1);
  char b[128];
  std::snprintf(b, sizeof b, "vec3(%.9g, %.9g, %.9g)", p[0], p[1], p[2]);
  lua_pushstring(L, b);
  return 1;
}
int vec_len(lua_State* L) {
  lua_pushinteger(L, 3);
  return 1;
}
int vec_norm(lua_State* L) {
  lua_pushnumber(L, check_vec(L, 1, "vec3").norm());
  return 1;
}
int vec_dot(lua_State* L) {
  lua_pushnumber(L, check_vec(L, 1, "vec3").dot(check_vec(L, 2, "dot: argument")));
  return 1;
}
int vec_cross(lua_State* L) {
  push_vec(L, check_vec(L, 1, "vec3").cross(check_vec(L, 2, "cross: argument")));
  return 1;
}
int vec_unit(lua_State* L) {
  const Vec3 v = check_vec(L, 1, "vec3");
  if (v.norm() == 0) fail("vec3:unit() of a zero vector");
  push_vec(L, v.normalized());
  return 1;
}

// ---------------------------------------------------------------- world

void push_world(lua_State* L, World* world);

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
    opt.seed = static_cast<std::uint64_t>(opt_num(L, 1, "seed", 1));
    opt.skin = opt_num(L, 1, "skin", -1);
    opt.max_overlap = opt_num(L, 1, "max_overlap", opt.max_overlap);
    lua_getfield(L, 1, "energy");
    opt.energy = lua_toboolean(L, -1);
    lua_pop(L, 1);
  }
  push_world(L, new World(opt));
  if (g_ctx) g_ctx->file().meta_number("seed", static_cast<double>(opt.seed));
  return 1;
}

// a world userdata owning `world`, with the progress line wired to the run
void push_world(lua_State* L, World* world) {
  auto* lw = static_cast<LWorld*>(lua_newuserdatauv(L, sizeof(LWorld), 0));
  new (lw) LWorld();
  luaL_setmetatable(L, kWorldMT);
  lw->w = world;
  lw->ctx = g_ctx;
  if (g_ctx) {
    // progress on the terminal, or plain lines every 10 s in a log
    RunContext* ctx = g_ctx;
    World* w = lw->w;
    auto t0 = std::make_shared<std::chrono::steady_clock::time_point>(std::chrono::steady_clock::now());
    auto last_line = std::make_shared<double>(-1e9);
    auto s0 = std::make_shared<std::int64_t>(0);
    w->progress = [ctx, w, t0, last_line, s0](std::int64_t done, std::int64_t total) {
      if (ctx->quiet) return;
      if (done <= 1) {
        *t0 = std::chrono::steady_clock::now();
        *s0 = w->step_count();
      }
      const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - *t0).count();
      const bool finished = done >= total;
      if (!ctx->progress_tty && !finished && el - *last_line < 10.0) return;
      if (!ctx->progress_tty && finished && el < 10.0) return;  // short runs stay quiet in logs
      *last_line = el;
      const double rate = el > 0 ? static_cast<double>(w->step_count() - *s0) / el : 0;
      const double eta = rate > 0 ? static_cast<double>(total - done) / rate : 0;
      std::fprintf(stderr, "%sstep %lld (%lld/%lld)  t = %.5g s  balls %zu  %.0f steps/s  ETA %.0f s%s", ctx->progress_tty ? "\r" : "",
                   static_cast<long long>(w->step_count()), static_cast<long long>(done), static_cast<long long>(total), w->time(),
                   w->balls().size(), rate, eta, ctx->progress_tty ? (finished ? "\n" : "   ") : "\n");
      std::fflush(stderr);
    };
  }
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
      case LUA_TSTRING: value = lua_tostring(L, -1); break;
      case LUA_TBOOLEAN: value = lua_toboolean(L, -1) ? "true" : "false"; break;
      case LUA_TNUMBER:
        value = lua_isinteger(L, -1) ? strf("%lld", static_cast<long long>(lua_tointeger(L, -1))) : strf("%.15g", lua_tonumber(L, -1));
        break;
      default: fail(std::string(what) + ": scene value '" + key + "' must be a string, number or boolean (got " + describe(L, -1) + ")");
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
  lw->w->checkpoint(path, lua_isnoneornil(L, 3) ? io::SceneTags{} : check_scene(L, 3, "checkpoint"));
  lua_pushstring(L, path.c_str());
  return 1;
}

int l_restore(lua_State* L) {
  if (lua_type(L, 1) != LUA_TSTRING) fail("restore: give a checkpoint file name (got " + describe(L, 1) + ")");
  std::string path = lua_tostring(L, 1);
  // as given (relative to the working folder), else in the run's output folder
  if (!std::filesystem::exists(path)) path = checkpoint_path(path);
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

void write_tables_meta(World& w, RunContext* ctx) {
  if (!ctx) return;
  std::ostringstream m, p;
  const MaterialTable& mt = w.materials();
  for (std::int32_t i = 0; i < mt.size(); ++i) {
    const Material& x = mt[i];
    m << x.name << ": density=" << x.density << " kn=" << x.kn << " ks=" << x.ks << " friction=" << x.friction
      << " local_damping=" << x.local_damping << " young=" << x.young << " poisson=" << x.poisson << "\n";
  }
  for (const ContactSpec& s : mt.contacts()) p << mt[s.a].name << "-" << mt[s.b].name << ": " << contact_spec_text(s) << "\n";
  ctx->file().meta_string("materials", m.str());
  ctx->file().meta_string("pairs", p.str());
  ctx->file().meta_number("dt", w.dt());
}

int w_material(lua_State* L) {
  LWorld* lw = check_world(L, 1);
  check_opts(L, 2, spec_of("material"));
  Material m;
  m.name = opt_str(L, 2, "name", "");
  if (m.name.empty()) fail("material: name must not be empty");
  m.density = opt_num(L, 2, "density", 0);
  m.kn = opt_num(L, 2, "kn", 0);
  m.ks = opt_num(L, 2, "ks", m.kn);
  m.friction = opt_num(L, 2, "friction", 0.5);
  m.local_damping = opt_num(L, 2, "local_damping", 0);
  m.young = opt_num(L, 2, "young", NAN);
  m.poisson = opt_num(L, 2, "poisson", NAN);
  if (!(m.kn > 0) && !(m.young > 0))
    fail("material '" + m.name + "': give kn (linear model) or young and poisson (Hertzian models)");
  const std::int32_t idx = lw->w->add_material(m);
  push_child(L, kMatMT, 1, LMat{lw->w, idx});
  return 1;
}

int w_contact(lua_State* L) {
  LWorld* lw = check_world(L, 1);
  check_opts(L, 2, spec_of("contact"));
  World& w = *lw->w;
  ContactSpec s;
  lua_getfield(L, 2, "between");
  if (lua_rawlen(L, -1) != 2) fail("contact: between must list two materials (got " + std::to_string(lua_rawlen(L, -1)) + ")");
  lua_rawgeti(L, -1, 1);
  s.a = to_material(L, -1, w, "contact: between[1]");
  lua_pop(L, 1);
  lua_rawgeti(L, -1, 2);
  s.b = to_material(L, -1, w, "contact: between[2]");
  lua_pop(L, 2);
  s.model = opt_str(L, 2, "model", s.model);
  contact_model_index(s.model);  // names the registered ones if unknown
  // the model's parameters, from the contact-model table: numbers and names, the checks across
  // them, then the ratio tables
  for (const ContactParam* prm : contact_params())
    if (has(L, 2, std::string(prm->key).c_str())) require_model_param(s.model, prm->key);
  for (const ContactParam* prm : contact_params()) {
    const std::string k(prm->key);
    if (!has(L, 2, k.c_str())) continue;
    if (prm->kind == ParamKind::number) apply_contact_param(s, k, opt_num(L, 2, k.c_str(), 0));
    else if (prm->kind == ParamKind::choice) apply_contact_param(s, k, std::string_view(opt_str(L, 2, k.c_str(), "")));
  }
  check_contact_spec(s);
  for (const ContactParam* prm : contact_params()) {
    if (prm->kind != ParamKind::ratios) continue;
    const std::string k(prm->key);
    lua_getfield(L, 2, k.c_str());
    if (!lua_isnil(L, -1)) {
      const int d = lua_gettop(L);
      lua_pushnil(L);
      while (lua_next(L, d)) {
        const char* o = lua_type(L, -2) == LUA_TSTRING ? lua_tostring(L, -2) : "?";
        if (std::strcmp(o, "viscous") != 0) fail("contact: " + k + ": unknown option '" + o + "' (accepted: viscous)");
        lua_pop(L, 1);
      }
      lua_getfield(L, d, "viscous");
      auto ratio = [&](int idx, const char* what) {
        if (lua_type(L, idx) != LUA_TNUMBER) fail("contact: " + k + " " + what + " must be a number (got " + describe(L, idx) + ")");
        const double z = lua_tonumber(L, idx);
        if (!(z >= prm->lo && z <= prm->hi))
          fail("contact: " + k + " " + what + " must be a critical-damping ratio in [" + fmt_num(prm->lo) + ", " + fmt_num(prm->hi) + "] (got " +
               fmt_num(z) + ")");
        return z;
      };
      if (lua_type(L, -1) == LUA_TNUMBER) {
        apply_contact_param(s, k, ratio(-1, "viscous"));
      } else if (lua_type(L, -1) == LUA_TTABLE) {
        const int v = lua_gettop(L);
        lua_pushnil(L);
        while (lua_next(L, v)) {
          const char* o = lua_type(L, -2) == LUA_TSTRING ? lua_tostring(L, -2) : "?";
          if (std::strcmp(o, "normal") && std::strcmp(o, "shear")) fail("contact: " + k + ".viscous: unknown option '" + o + "' (accepted: normal, shear)");
          lua_pop(L, 1);
        }
        lua_getfield(L, v, "normal");
        if (!lua_isnil(L, -1)) apply_contact_param(s, k, RatioPart::normal, ratio(-1, "viscous.normal"));
        lua_getfield(L, v, "shear");
        if (!lua_isnil(L, -1)) apply_contact_param(s, k, RatioPart::shear, ratio(-1, "viscous.shear"));
        lua_pop(L, 2);
      } else if (!lua_isnil(L, -1)) {
        fail("contact: " + k + ".viscous must be a number or { normal = , shear = } (got " + describe(L, -1) + ")");
      }
      lua_pop(L, 1);
    }
    lua_pop(L, 1);
  }
  w.set_contact(s);
  return 0;
}

void push_ball(lua_State* L, int world_idx, World* w, Handle h) { push_child(L, kBallMT, world_idx, LBall{w, h}); }

int w_ball(lua_State* L) {
  LWorld* lw = check_world(L, 1);
  check_opts(L, 2, spec_of("ball"));
  BallSpec s;
  s.pos = opt_vec(L, 2, "pos", Vec3::Zero(), "ball");
  s.radius = opt_num(L, 2, "radius", 0);
  s.material = opt_mat(L, 2, "material", *lw->w, -1, "ball");
  if (s.material == 0) fail("ball: material 'rigid' is for walls");
  s.vel = opt_vec(L, 2, "vel", Vec3::Zero(), "ball");
  s.spin = opt_vec(L, 2, "spin", Vec3::Zero(), "ball");
  if (!(lw->w->materials()[s.material].density > 0)) fail("ball: material density must be > 0");
  const Handle h = lw->w->add_ball(s);
  push_ball(L, 1, lw->w, h);
  return 1;
}

void push_group(lua_State* L, int world_idx, World* w, const std::vector<Handle>& hs) {
  world_idx = lua_absindex(L, world_idx);
  lua_createtable(L, static_cast<int>(hs.size()), 0);
  for (std::size_t i = 0; i < hs.size(); ++i) {
    push_ball(L, world_idx, w, hs[i]);
    lua_rawseti(L, -2, static_cast<lua_Integer>(i + 1));
  }
  luaL_setmetatable(L, kGroupMT);
}

int w_generate(lua_State* L) {
  LWorld* lw = check_world(L, 1);
  check_opts(L, 2, spec_of("generate"));
  GenerateSpec s;
  lua_getfield(L, 2, "region");
  s.lo = opt_vec(L, -1, "min", Vec3::Zero(), "generate: region");
  s.hi = opt_vec(L, -1, "max", Vec3::Zero(), "generate: region");
  if (!has(L, -1, "min") || !has(L, -1, "max")) fail("generate: region needs min and max corners");
  lua_pop(L, 1);
  s.material = opt_mat(L, 2, "material", *lw->w, -1, "generate");
  if (s.material == 0) fail("generate: material 'rigid' is for walls");
  if (has(L, 2, "shapes")) {
    // { {template, fraction}, ... }: clumps instead of balls
    lua_getfield(L, 2, "shapes");
    for (lua_Integer k = 1; k <= static_cast<lua_Integer>(lua_rawlen(L, -1)); ++k) {
      lua_rawgeti(L, -1, k);
      if (lua_type(L, -1) != LUA_TTABLE || lua_rawlen(L, -1) != 2)
        fail(strf("generate: shapes[%lld] must be { template, fraction }", static_cast<long long>(k)));
      lua_rawgeti(L, -1, 1);
      std::int32_t t = -1;
      if (auto* tp = static_cast<LTemplate*>(luaL_testudata(L, -1, kTemplateMT))) {
        if (tp->w != lw->w) fail("generate: a shapes template belongs to another world");
        t = static_cast<std::int32_t>(tp->idx);
      }
      else if (lua_type(L, -1) == LUA_TSTRING)
        for (std::size_t q = 0; q < lw->w->clump_templates().size(); ++q)
          if (lw->w->clump_templates()[q].name == lua_tostring(L, -1)) t = static_cast<std::int32_t>(q);
      if (t < 0) fail(strf("generate: shapes[%lld][1] must be a clump template or the name of one (got ", static_cast<long long>(k)) + describe(L, -1) + ")");
      lua_rawgeti(L, -2, 2);
      if (lua_type(L, -1) != LUA_TNUMBER) fail(strf("generate: shapes[%lld][2] must be a number fraction", static_cast<long long>(k)));
      s.shapes.emplace_back(t, lua_tonumber(L, -1));
      lua_pop(L, 3);
    }
    lua_pop(L, 1);
  }
  const bool by_radius = has(L, 2, "radius"), by_psd = has(L, 2, "psd");
  if (by_radius == by_psd) fail("generate: give exactly one of radius and psd");
  if (by_psd) {
    lua_getfield(L, 2, "psd");
    std::vector<std::pair<double, double>> pts;
    for (lua_Integer k = 1; k <= static_cast<lua_Integer>(lua_rawlen(L, -1)); ++k) {
      lua_rawgeti(L, -1, k);
      if (lua_type(L, -1) != LUA_TTABLE)
        fail(strf("generate: psd[%lld] must be { size, fraction passing } (got ", static_cast<long long>(k)) + describe(L, -1) +
             "); write psd = { {size, passing}, ... }");
      lua_rawgeti(L, -1, 1);
      lua_rawgeti(L, -2, 2);
      if (lua_type(L, -1) != LUA_TNUMBER || lua_type(L, -2) != LUA_TNUMBER)
        fail(strf("generate: psd[%lld] must be { size, fraction passing } (two numbers)", static_cast<long long>(k)));
      pts.emplace_back(lua_tonumber(L, -2), lua_tonumber(L, -1));
      lua_pop(L, 3);
    }
    lua_pop(L, 1);
    const std::string basis = opt_str(L, 2, "basis", "number");
    if (basis != "number" && basis != "mass") fail("generate: basis must be \"number\" or \"mass\" (got \"" + basis + "\")");
    s.psd.emplace(pts, basis == "mass");
  }
  lua_getfield(L, 2, "radius");
  if (by_psd) {
    // sizes from the sieve data
  } else if (lua_type(L, -1) == LUA_TNUMBER) {
    s.rmin = s.rmax = lua_tonumber(L, -1);
  } else if (lua_type(L, -1) == LUA_TTABLE && lua_rawlen(L, -1) == 2) {
    lua_rawgeti(L, -1, 1);
    lua_rawgeti(L, -2, 2);
    if (lua_type(L, -1) != LUA_TNUMBER || lua_type(L, -2) != LUA_TNUMBER) fail("generate: radius range must be two numbers { min, max }");
    s.rmin = lua_tonumber(L, -2);
    s.rmax = lua_tonumber(L, -1);
    lua_pop(L, 2);
  } else {
    fail("generate: radius must be a number or a range { min, max } (got " + describe(L, -1) + ")");
  }
  lua_pop(L, 1);
  const bool c = has(L, 2, "count"), p = has(L, 2, "porosity");
  if (c == p) fail("generate: give exactly one of count and porosity");
  s.count = c ? static_cast<std::int64_t>(opt_num(L, 2, "count", 0)) : -1;
  s.porosity = p ? opt_num(L, 2, "porosity", 0) : -1;
  s.vel = opt_vec(L, 2, "vel", Vec3::Zero(), "generate");
  s.attempts = static_cast<std::int64_t>(opt_num(L, 2, "attempts", 0));
  if (!(lw->w->materials()[s.material].density > 0)) fail("generate: material density must be > 0");
  const GenerateResult r = generate_balls(*lw->w, s);
  push_group(L, 1, lw->w, r.balls);
  lua_pushnumber(L, r.porosity);
  lua_setfield(L, -2, "porosity");
  if (!r.clumps.empty()) {
    lua_createtable(L, static_cast<int>(r.clumps.size()), 0);
    for (std::size_t k = 0; k < r.clumps.size(); ++k) {
      push_child(L, kClumpMT, 1, LClump{lw->w, r.clumps[k]});
      lua_rawseti(L, -2, static_cast<lua_Integer>(k + 1));
    }
    lua_setfield(L, -2, "clumps");
  }
  if (s.psd) {
    // { {size, target, produced}, ... } and the worst deviation, also logged
    lua_createtable(L, static_cast<int>(r.psd_table.size()), 0);
    std::string line;
    for (std::size_t k = 0; k < r.psd_table.size(); ++k) {
      lua_createtable(L, 3, 0);
      for (int col = 0; col < 3; ++col) {
        lua_pushnumber(L, r.psd_table[k][static_cast<std::size_t>(col)]);
        lua_rawseti(L, -2, col + 1);
      }
      lua_rawseti(L, -2, static_cast<lua_Integer>(k + 1));
      line += strf(" %g: %.3f/%.3f", r.psd_table[k][0], r.psd_table[k][2], r.psd_table[k][1]);
    }
    lua_setfield(L, -2, "psd");
    lua_pushnumber(L, r.psd_worst);
    lua_setfield(L, -2, "psd_error");
    log_line(LogLevel::info, strf("generate: %zu balls; passing by %s, produced/target at each size:%s (worst %.3f)", r.balls.size(),
                                  s.psd->by_mass() ? "mass" : "number", line.c_str(), r.psd_worst));
  }
  return 1;
}

int w_plane(lua_State* L) {
  LWorld* lw = check_world(L, 1);
  check_opts(L, 2, spec_of("plane"));
  const Vec3 pt = opt_vec(L, 2, "point", Vec3::Zero(), "plane");
  const Vec3 n = opt_vec(L, 2, "normal", Vec3::UnitZ(), "plane");
  if (n.norm() == 0) fail("plane: normal must not be the zero vector");
  const std::int32_t m = opt_mat(L, 2, "material", *lw->w, 0, "plane");
  const Vec3 v = opt_vec(L, 2, "vel", Vec3::Zero(), "plane");
  const std::size_t idx = lw->w->add_plane(pt, n, m, v);
  push_child(L, kWallMT, 1, LWall{lw->w, idx});
  return 1;
}

int w_box(lua_State* L) {
  LWorld* lw = check_world(L, 1);
  check_opts(L, 2, spec_of("box"));
  const Vec3 lo = opt_vec(L, 2, "min", Vec3::Zero(), "box"), hi = opt_vec(L, 2, "max", Vec3::Zero(), "box");
  if (!((hi - lo).array() > 0).all()) fail("box: max must exceed min on every axis");
  const std::int32_t m = opt_mat(L, 2, "material", *lw->w, 0, "box");
  const char* faces[6] = {"x-", "x+", "y-", "y+", "z-", "z+"};
  bool open[6] = {false, false, false, false, false, false};
  lua_getfield(L, 2, "open");
  auto mark = [&](int idx) {
    if (lua_type(L, idx) != LUA_TSTRING) fail("box: open must name faces: top, bottom, x-, x+, y-, y+ (got " + describe(L, idx) + ")");
    std::string f = lua_tostring(L, idx);
    if (f == "top") f = "z+";
    if (f == "bottom") f = "z-";
    for (int k = 0; k < 6; ++k)
      if (f == faces[k]) {
        open[k] = true;
        return;
      }
    fail("box: unknown face '" + f + "' (accepted: top, bottom, x-, x+, y-, y+)");
  };
  if (lua_type(L, -1) == LUA_TTABLE) {
    for (lua_Integer i = 1; i <= static_cast<lua_Integer>(lua_rawlen(L, -1)); ++i) {
      lua_rawgeti(L, -1, i);
      mark(-1);
      lua_pop(L, 1);
    }
  } else if (!lua_isnil(L, -1)) {
    mark(-1);
  }
  lua_pop(L, 1);
  lua_newtable(L);
  int k = 0;
  for (int f = 0; f < 6; ++f) {
    if (open[f]) continue;
    const int axis = f / 2;
    Vec3 pt = (f % 2) ? hi : lo;
    Vec3 n = Vec3::Zero();
    n[axis] = (f % 2) ? -1.0 : 1.0;  // pointing into the box
    const std::size_t idx = lw->w->add_plane(pt, n, m);
    push_child(L, kWallMT, 1, LWall{lw->w, idx});
    lua_rawseti(L, -2, ++k);
  }
  return 1;
}

int w_run(lua_State* L) {
  LWorld* lw = check_world(L, 1);
  check_opts(L, 2, spec_of("run"));
  const bool s = has(L, 2, "steps"), t = has(L, 2, "time");
  if (s == t) fail("run: give exactly one of steps and time");
  write_tables_meta(*lw->w, lw->ctx);  // the pair table may have changed since the last run
  lua_State* prev = lw->running;
  lw->running = L;
  struct Restore {
    LWorld* lw;
    lua_State* prev;
    ~Restore() {
      lw->running = prev;
      if (lw->ctx && lw->ctx->h5) lw->ctx->h5->maybe_flush(0.0);
    }
  } restore{lw, prev};
  if (s) lw->w->run_steps(static_cast<std::int64_t>(opt_num(L, 2, "steps", 0)));
  else lw->w->run_time(opt_num(L, 2, "time", 0));
  return 0;
}

int w_solve(lua_State* L) {
  LWorld* lw = check_world(L, 1);
  check_opts(L, 2, spec_of("solve"));
  const double ratio = opt_num(L, 2, "ratio", 1e-5);
  const auto max_steps = static_cast<std::int64_t>(opt_num(L, 2, "max_steps", 1e7));
  write_tables_meta(*lw->w, lw->ctx);  // the pair table may have changed since the last run
  lua_State* prev = lw->running;
  lw->running = L;
  struct Restore {
    LWorld* lw;
    lua_State* prev;
    ~Restore() { lw->running = prev; }
  } restore{lw, prev};
  const std::int64_t n = lw->w->solve(ratio, max_steps);
  const double r = lw->w->unbalanced_ratio();
  if (r >= ratio)
    log_line(LogLevel::warn, strf("solve: ratio %.3g not reached after %lld steps (now %.3g)", ratio, static_cast<long long>(n), r));
  lua_pushinteger(L, n);
  return 1;
}

int w_every(lua_State* L) {
  LWorld* lw = check_world(L, 1);
  Schedule sched;
  if (lua_type(L, 2) == LUA_TNUMBER) {
    const double n = lua_tonumber(L, 2);
    if (!(n >= 1) || std::floor(n) != n) fail("every: the step interval must be an integer >= 1 (got " + fmt_num(n) + ")");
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

std::vector<LBall*> group_balls(lua_State* L, int idx, const char* what);
void no_members(const std::vector<LBall*>& balls, const char* what);

int w_delete(lua_State* L) {
  LWorld* lw = check_world(L, 1);
  if (auto* c = static_cast<LClump*>(luaL_testudata(L, 2, kClumpMT))) {
    if (c->w != lw->w) fail("delete: the clump belongs to another world");
    lw->w->delete_clump(c->idx);
  } else if (auto* b = static_cast<LBall*>(luaL_testudata(L, 2, kBallMT))) {
    lw->w->delete_ball(b->h);
  } else if (lua_type(L, 2) == LUA_TTABLE) {
    const auto balls = group_balls(L, 2, "delete");
    for (LBall* bb : balls)
      if (bb->w != lw->w) fail("delete: the group holds balls of another world");
    no_members(balls, "delete");
    for (LBall* bb : balls) lw->w->delete_ball(bb->h);
  } else {
    fail("delete: expected a ball or a group (got " + describe(L, 2) + ")");
  }
  return 0;
}

// the filters w:balls and w:clumps share: region = { min, max } (true when given) and a template by name
bool opt_region(lua_State* L, int idx, const std::string& what, Vec3& lo, Vec3& hi) {
  if (!has(L, idx, "region")) return false;
  lua_getfield(L, idx, "region");
  if (lua_type(L, -1) != LUA_TTABLE || !has(L, -1, "min") || !has(L, -1, "max")) fail(what + ": region needs min and max corners");
  lo = opt_vec(L, -1, "min", lo, what + ": region");
  hi = opt_vec(L, -1, "max", hi, what + ": region");
  lua_pop(L, 1);
  return true;
}
std::int32_t opt_template(lua_State* L, int idx, const World& w, const std::string& what) {
  if (!has(L, idx, "template")) return -1;
  const std::string name = opt_str(L, idx, "template", "");
  for (std::size_t k = 0; k < w.clump_templates().size(); ++k)
    if (w.clump_templates()[k].name == name) return static_cast<std::int32_t>(k);
  fail(what + ": unknown clump template '" + name + "'");
}

int w_balls(lua_State* L) {
  LWorld* lw = check_world(L, 1);
  const Balls& b = lw->w->balls();
  // optional filters: a box region, a sphere, a material, clump members or free balls
  bool box = false, sphere = false;
  Vec3 lo = Vec3::Zero(), hi = Vec3::Zero(), centre = Vec3::Zero();
  double radius = 0;
  std::int32_t mat = -1;
  int owned = -1;  // -1 any, 0 free balls only, 1 clump members only
  std::int32_t tmpl = -1;  // members of clumps of this template
  if (!lua_isnoneornil(L, 2)) {
    check_opts(L, 2, spec_of("balls"));
    box = opt_region(L, 2, "balls", lo, hi);
    if (has(L, 2, "sphere")) {
      lua_getfield(L, 2, "sphere");
      if (lua_type(L, -1) != LUA_TTABLE || !has(L, -1, "center") || !has(L, -1, "radius")) fail("balls: sphere needs center and radius");
      centre = opt_vec(L, -1, "center", centre, "balls: sphere");
      radius = opt_num(L, -1, "radius", 0);
      sphere = true;
      lua_pop(L, 1);
    }
    mat = opt_mat(L, 2, "material", *lw->w, -1, "balls");
    tmpl = opt_template(L, 2, *lw->w, "balls");
    if (has(L, 2, "clumped")) {
      lua_getfield(L, 2, "clumped");
      owned = lua_toboolean(L, -1) ? 1 : 0;
      lua_pop(L, 1);
    }
  }
  std::vector<Handle> hs;
  for (std::size_t r = 0; r < b.size(); ++r) {
    const Vec3& p = b.pos[r];
    if (box && ((p.array() < lo.array()).any() || (p.array() > hi.array()).any())) continue;
    if (sphere && (p - centre).norm() > radius) continue;
    if (mat >= 0 && b.material[r] != mat) continue;
    if (owned >= 0 && (b.owner[r] >= 0) != (owned == 1)) continue;
    if (tmpl >= 0 && (b.owner[r] < 0 || lw->w->clumps()[static_cast<std::size_t>(b.owner[r])].tmpl != tmpl)) continue;
    hs.push_back(lw->w->handle_of_row(r));
  }
  push_group(L, 1, lw->w, hs);
  return 1;
}

int w_clumps(lua_State* L) {
  LWorld* lw = check_world(L, 1);
  bool box = false;
  Vec3 lo = Vec3::Zero(), hi = Vec3::Zero();
  std::int32_t tmpl = -1;
  if (!lua_isnoneornil(L, 2)) {
    check_opts(L, 2, spec_of("clumps"));
    box = opt_region(L, 2, "clumps", lo, hi);
    tmpl = opt_template(L, 2, *lw->w, "clumps");
  }
  lua_newtable(L);
  lua_Integer n = 0;
  const auto& cs = lw->w->clumps();
  for (std::size_t k = 0; k < cs.size(); ++k) {
    const Clump& c = cs[k];
    if (!c.alive()) continue;
    const Vec3& p = c.rb.pos();
    if (box && ((p.array() < lo.array()).any() || (p.array() > hi.array()).any())) continue;
    if (tmpl >= 0 && c.tmpl != tmpl) continue;
    push_child(L, kClumpMT, 1, LClump{lw->w, k});
    lua_rawseti(L, -2, ++n);
  }
  return 1;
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
  set("total", e.kinetic + e.gravity + e.strain + e.friction + e.damping - e.boundary);
  return 1;
}

int w_critical_dt(lua_State* L) {
  LWorld* lw = check_world(L, 1);
  const CriticalStep c = lw->w->critical_step();
  lua_pushnumber(L, c.dt);
  lua_createtable(L, 0, 5);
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
  if (c.bond >= 0) {
    lua_pushinteger(L, static_cast<lua_Integer>(c.bond));
    lua_setfield(L, -2, "bond");
  }
  return 2;
}

int w_summary(lua_State* L) {
  LWorld* lw = check_world(L, 1);
  const Balls& b = lw->w->balls();
  double kt = 0, kr = 0, m = 0, zmax = -kInf;
  Vec3 com = Vec3::Zero();
  for (std::size_t i = 0; i < b.size(); ++i) {
    kt += 0.5 * b.mass[i] * b.vel[i].squaredNorm();
    kr += 0.5 / b.inv_inertia[i] * b.spin[i].squaredNorm();
    com += b.mass[i] * b.pos[i];
    m += b.mass[i];
    zmax = std::max(zmax, b.pos[i].z());
  }
  lua_createtable(L, 0, 6);
  lua_pushnumber(L, kt);
  lua_setfield(L, -2, "kinetic_translation");
  lua_pushnumber(L, kr);
  lua_setfield(L, -2, "kinetic_rotation");
  push_vec(L, m > 0 ? Vec3(com / m) : Vec3::Zero());
  lua_setfield(L, -2, "com");
  lua_pushnumber(L, b.size() ? zmax : 0.0);
  lua_setfield(L, -2, "max_z");
  lua_pushnumber(L, m);
  lua_setfield(L, -2, "mass");
  lua_pushnumber(L, b.size() ? 2.0 * static_cast<double>(lw->w->ball_contact_count()) / static_cast<double>(b.size()) : 0.0);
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

int l_clock(lua_State* L) {
  lua_pushnumber(L, std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count());
  return 1;
}

int w_unbalanced(lua_State* L) {
  lua_pushnumber(L, check_world(L, 1)->w->unbalanced_ratio());
  return 1;
}

int w_series(lua_State* L) {
  LWorld* lw = check_world(L, 1);
  if (lua_type(L, 2) != LUA_TSTRING) fail("series: name must be a string (got " + describe(L, 2) + ")");
  const std::string name = lua_tostring(L, 2);
  if (name.empty() || name.find('/') != std::string::npos) fail("series: name must be non-empty and contain no '/' (got \"" + name + "\")");
  if (!lw->ctx) fail("series: no run file (scree run opens one)");
  write_tables_meta(*lw->w, lw->ctx);
  const int id = lw->ctx->file().series(name);
  push_child(L, kSeriesMT, 1, LSeries{lw->ctx, id});
  return 1;
}

int series_row(lua_State* L) {
  auto* s = static_cast<LSeries*>(luaL_testudata(L, 1, kSeriesMT));
  if (!s) fail("row: expected a series (write log:row{...})");
  if (lua_type(L, 2) != LUA_TTABLE) fail("row: expected a table { column = number, ... } (got " + describe(L, 2) + ")");
  std::vector<std::pair<std::string, double>> row;
  lua_pushnil(L);
  while (lua_next(L, 2)) {
    if (lua_type(L, -2) != LUA_TSTRING) fail("row: column names must be strings");
    const std::string k = lua_tostring(L, -2);
    double v;
    if (lua_type(L, -1) == LUA_TNUMBER) v = lua_tonumber(L, -1);
    else if (lua_type(L, -1) == LUA_TBOOLEAN) v = lua_toboolean(L, -1) ? 1 : 0;
    else fail("row: column '" + k + "' must be a number (got " + describe(L, -1) + ")");
    row.emplace_back(k, v);
    lua_pop(L, 1);
  }
  if (row.empty()) fail("row: a row needs at least one column");
  std::sort(row.begin(), row.end());
  s->ctx->file().append(s->id, row);
  s->ctx->file().maybe_flush();
  return 0;
}

template <class T>
void frame_field(io::H5Run& f, int k, const char* name, const std::vector<T>& v, const char* unit) {
  if constexpr (std::is_same_v<T, Vec3>) {
    std::vector<double> flat(3 * v.size());
    for (std::size_t i = 0; i < v.size(); ++i)
      for (int c = 0; c < 3; ++c) flat[3 * i + static_cast<std::size_t>(c)] = v[i][c];
    f.frame_field(k, name, flat.data(), v.size(), 3, unit);
  } else if constexpr (std::is_same_v<T, double>) {
    f.frame_field(k, name, v.data(), v.size(), 1, unit);
  } else {
    std::vector<long long> iv(v.begin(), v.end());
    f.frame_field_i64(k, name, iv.data(), iv.size(), unit);
  }
}

int w_frame(lua_State* L) {
  LWorld* lw = check_world(L, 1);
  if (!lw->ctx) fail("frame: no run file (scree run opens one)");
  write_tables_meta(*lw->w, lw->ctx);
  io::H5Run& f = lw->ctx->file();
  const int k = f.frame_begin(lw->w->time(), lw->w->step_count());
  const Balls& b = lw->w->balls();
#define SCREE_FRAME(name, type, comps, unit, flags, doc) \
  if ((flags) & kFieldFrame) frame_field(f, k, #name, b.name, unit);
  SCREE_BALL_FIELDS(SCREE_FRAME)
#undef SCREE_FRAME
  f.flush();
  lua_pushinteger(L, k);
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
  if (key == "time") lua_pushnumber(L, w.time());
  else if (key == "step") lua_pushinteger(L, w.step_count());
  else if (key == "dt") lua_pushnumber(L, w.dt());
  else if (key == "safety") lua_pushnumber(L, w.safety());
  else if (key == "ball_count") lua_pushinteger(L, static_cast<lua_Integer>(w.balls().size()));
  else if (key == "contacts") lua_pushinteger(L, static_cast<lua_Integer>(w.contact_count()));
  else if (key == "gravity") push_vec(L, w.gravity());
  else if (key == "seed") lua_pushinteger(L, static_cast<lua_Integer>(w.seed()));
  else if (key == "neighbor_builds") lua_pushinteger(L, w.neighbor_builds());
  else if (key == "pairs") lua_pushinteger(L, static_cast<lua_Integer>(w.pair_count()));
  else if (key == "bonds") lua_pushinteger(L, static_cast<lua_Integer>(w.bonds().size()));
  else if (key == "broken_bonds") lua_pushinteger(L, static_cast<lua_Integer>(w.bond_breaks().size()));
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
    if (lua_type(L, 3) == LUA_TSTRING && std::string(lua_tostring(L, 3)) == "auto") lw->w->set_dt_auto(lw->w->safety());
    else if (lua_type(L, 3) == LUA_TNUMBER) {
      if (!(lua_tonumber(L, 3) > 0)) fail("dt must be > 0 (got " + fmt_num(lua_tonumber(L, 3)) + ")");
      lw->w->set_dt(lua_tonumber(L, 3));
    } else fail("dt must be a number or \"auto\" (got " + describe(L, 3) + ")");
  } else if (k == "safety") {
    if (lua_type(L, 3) != LUA_TNUMBER || !(lua_tonumber(L, 3) > 0)) fail("safety must be a number > 0 (got " + describe(L, 3) + ")");
    lw->w->set_dt_auto(lua_tonumber(L, 3));
  } else if (k == "gravity") {
    lw->w->set_gravity(check_vec(L, 3, "gravity"));
  } else {
    fail("world field '" + k + "' cannot be set (settable: dt, safety, gravity)");
  }
  return 0;
}

// ---------------------------------------------------------------- ball

LBall* check_ball(lua_State* L, int idx) {
  auto* b = static_cast<LBall*>(luaL_testudata(L, idx, kBallMT));
  if (!b) fail("expected a ball (got " + describe(L, idx) + ")");
  return b;
}

void push_field(lua_State* L, const Vec3& v) { push_vec(L, v); }
void push_field(lua_State* L, double v) { lua_pushnumber(L, v); }
void push_field(lua_State* L, std::int32_t v) { lua_pushinteger(L, v); }
void push_field(lua_State* L, std::int64_t v) { lua_pushinteger(L, v); }

int ball_index(lua_State* L) {
  LBall* b = check_ball(L, 1);
  const char* k = lua_tostring(L, 2);
  if (!k) fail("ball: bad key " + describe(L, 2));
  const std::string key = k;
  if (key == "alive") {
    lua_pushboolean(L, b->w->alive(b->h));
    return 1;
  }
  const std::size_t r = b->w->row(b->h);
  const Balls& bs = b->w->balls();
  if (key == "material") {
    lua_pushstring(L, b->w->materials()[bs.material[r]].name.c_str());
    return 1;
  }
#define SCREE_READ(name, type, comps, unit, flags, doc) \
  if (((flags) & kFieldLuaRead) && key == #name) {       \
    push_field(L, bs.name[r]);                           \
    return 1;                                            \
  }
  SCREE_BALL_FIELDS(SCREE_READ)
#undef SCREE_READ
  std::string known;
  for (const FieldInfo& f : ball_fields())
    if (f.flags & kFieldLuaRead) known += (known.empty() ? "" : ", ") + std::string(f.name);
  fail("ball has no field '" + key + "' (fields: " + known + ", alive)");
}

int ball_newindex(lua_State* L) {
  LBall* b = check_ball(L, 1);
  const std::string key = lua_tostring(L, 2) ? lua_tostring(L, 2) : "?";
  const std::size_t r = b->w->row(b->h);
  Balls& bs = b->w->balls();
  if (bs.owner[r] >= 0)
    fail(strf("ball %lld is a member of clump %d: set the clump's pos, vel, spin or orientation instead", static_cast<long long>(bs.id[r]),
              bs.owner[r] + 1));
  if (key == "pos" || key == "vel" || key == "spin") {
    const Vec3 v = check_vec(L, 3, "ball." + key);
    (key == "pos" ? bs.pos : key == "vel" ? bs.vel : bs.spin)[r] = v;
  } else if (key == "radius") {
    if (lua_type(L, 3) != LUA_TNUMBER || !(lua_tonumber(L, 3) > 0)) fail("ball.radius must be a number > 0 (got " + describe(L, 3) + ")");
    const double rad = lua_tonumber(L, 3);
    const double m = 4.0 / 3.0 * kPi * rad * rad * rad * b->w->materials()[bs.material[r]].density;
    bs.radius[r] = rad;
    bs.mass[r] = m;
    bs.inv_mass[r] = 1 / m;
    bs.inv_inertia[r] = 1 / (0.4 * m * rad * rad);
  } else {
    fail("ball field '" + key + "' cannot be set (settable: pos, vel, spin, radius)");
  }
  b->w->touch_balls(key == "pos" || key == "radius");
  return 0;
}

int ball_tostring(lua_State* L) {
  LBall* b = check_ball(L, 1);
  if (!b->w->alive(b->h)) {
    lua_pushstring(L, "ball (deleted)");
  } else {
    const std::size_t r = b->w->row(b->h);
    lua_pushfstring(L, "ball %d", static_cast<int>(b->w->balls().id[r]));
  }
  return 1;
}

int ball_eq(lua_State* L) {
  auto* a = static_cast<LBall*>(luaL_testudata(L, 1, kBallMT));
  auto* c = static_cast<LBall*>(luaL_testudata(L, 2, kBallMT));
  lua_pushboolean(L, a && c && a->w == c->w && a->h.slot == c->h.slot && a->h.gen == c->h.gen);
  return 1;
}

// ---------------------------------------------------------------- material, wall

int mat_index(lua_State* L) {
  auto* m = static_cast<LMat*>(luaL_testudata(L, 1, kMatMT));
  if (!m) fail("expected a material");
  const Material& x = m->w->materials()[m->idx];
  const std::string k = lua_tostring(L, 2) ? lua_tostring(L, 2) : "?";
  if (k == "name") lua_pushstring(L, x.name.c_str());
  else if (k == "density") lua_pushnumber(L, x.density);
  else if (k == "kn") lua_pushnumber(L, x.kn);
  else if (k == "ks") lua_pushnumber(L, x.ks);
  else if (k == "friction") lua_pushnumber(L, x.friction);
  else if (k == "local_damping") lua_pushnumber(L, x.local_damping);
  else if (k == "young") lua_pushnumber(L, x.young);
  else if (k == "poisson") lua_pushnumber(L, x.poisson);
  else fail("material has no field '" + k + "' (fields: name, density, kn, ks, friction, local_damping, young, poisson)");
  return 1;
}

int mat_newindex(lua_State* L) {
  auto* m = static_cast<LMat*>(luaL_testudata(L, 1, kMatMT));
  if (!m) fail("expected a material");
  const std::string k = lua_tostring(L, 2) ? lua_tostring(L, 2) : "?";
  if (lua_type(L, 3) != LUA_TNUMBER) fail("material." + k + " must be a number (got " + describe(L, 3) + ")");
  const double v = lua_tonumber(L, 3);
  Material& x = m->w->materials().mutable_material(m->idx);
  if (k == "friction") {
    if (!(v >= 0)) fail("material.friction must be >= 0 (got " + fmt_num(v) + ")");
    x.friction = v;
  } else if (k == "local_damping") {
    if (!(v >= 0 && v < 1)) fail("material.local_damping must be in [0, 1) (got " + fmt_num(v) + ")");
    x.local_damping = v;
  } else if (k == "kn" || k == "ks") {
    if (!(v > 0)) fail("material." + k + " must be > 0 (got " + fmt_num(v) + ")");
    (k == "kn" ? x.kn : x.ks) = v;
  } else {
    fail("material field '" + k + "' cannot be set (settable: friction, local_damping, kn, ks)");
  }
  m->w->touch_balls(false);
  return 0;
}

int wall_index(lua_State* L) {
  auto* w = static_cast<LWall*>(luaL_testudata(L, 1, kWallMT));
  if (!w) fail("expected a wall");
  const Plane& p = w->w->planes()[w->idx];
  const std::string k = lua_tostring(L, 2) ? lua_tostring(L, 2) : "?";
  if (k == "point") push_vec(L, p.point);
  else if (k == "normal") push_vec(L, p.normal);
  else if (k == "vel") push_vec(L, p.vel);
  else if (k == "force") push_vec(L, p.force);
  else if (k == "id") lua_pushinteger(L, p.id);
  else fail("wall has no field '" + k + "' (fields: point, normal, vel, force, id)");
  return 1;
}

int wall_newindex(lua_State* L) {
  auto* w = static_cast<LWall*>(luaL_testudata(L, 1, kWallMT));
  if (!w) fail("expected a wall");
  const std::string k = lua_tostring(L, 2) ? lua_tostring(L, 2) : "?";
  if (k != "vel") fail("wall field '" + k + "' cannot be set (settable: vel)");
  w->w->planes()[w->idx].vel = check_vec(L, 3, "wall.vel");
  return 0;
}

// ---------------------------------------------------------------- meshes, bodies, cables, measures

struct LMesh {
  World* w;
  std::size_t idx;
};
struct LBody {
  World* w;
  std::size_t idx;
};
struct LCable {
  World* w;
  std::size_t idx;
};
struct LMeasure {
  World* w;
  std::size_t idx;
};

Quat check_quat(lua_State* L, int idx, const std::string& what) {
  idx = lua_absindex(L, idx);
  if (lua_type(L, idx) != LUA_TTABLE || lua_rawlen(L, idx) != 4) fail(what + " must be a quaternion {w, x, y, z} (got " + describe(L, idx) + ")");
  double q[4];
  for (int c = 0; c < 4; ++c) {
    lua_rawgeti(L, idx, c + 1);
    if (lua_type(L, -1) != LUA_TNUMBER) fail(what + " must be a quaternion {w, x, y, z} of numbers");
    q[c] = lua_tonumber(L, -1);
    lua_pop(L, 1);
  }
  const double n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  if (!(n > 0) || !std::isfinite(n)) fail(what + " must be a non-zero quaternion {w, x, y, z}");
  if (std::abs(n - 1) > 1e-6) fail(what + strf(" must be a unit quaternion (its norm is %.9g)", n));
  return Quat(q[0], q[1], q[2], q[3]).normalized();
}

void push_quat(lua_State* L, const Quat& q) {
  lua_createtable(L, 4, 0);
  const double v[4] = {q.w(), q.x(), q.y(), q.z()};
  for (int c = 0; c < 4; ++c) {
    lua_pushnumber(L, v[c]);
    lua_rawseti(L, -2, c + 1);
  }
}

Mat3 check_mat3(lua_State* L, int idx, const std::string& what) {
  idx = lua_absindex(L, idx);
  const std::string form = " must be a 3x3 table {{xx, xy, xz}, {yx, yy, yz}, {zx, zy, zz}}";
  if (lua_type(L, idx) != LUA_TTABLE || lua_rawlen(L, idx) != 3) fail(what + form + " (got " + describe(L, idx) + ")");
  Mat3 m;
  for (int r = 0; r < 3; ++r) {
    lua_rawgeti(L, idx, r + 1);
    Vec3 row;
    if (!to_vec(L, -1, row)) fail(what + form + strf(" (row %d is ", r + 1) + describe(L, -1) + ")");
    m.row(r) = row.transpose();
    lua_pop(L, 1);
  }
  return m;
}

void push_mat3(lua_State* L, const Mat3& m) {
  lua_createtable(L, 3, 0);
  for (int r = 0; r < 3; ++r) {
    lua_createtable(L, 3, 0);
    for (int c = 0; c < 3; ++c) {
      lua_pushnumber(L, m(r, c));
      lua_rawseti(L, -2, c + 1);
    }
    lua_rawseti(L, -2, r + 1);
  }
}

/// Yaw, pitch and roll of a reference -> world rotation (z-y-x order: R = Rz(yaw) Ry(pitch) Rx(roll)), rad.
Vec3 yaw_pitch_roll(const Quat& q) {
  const Mat3 r = q.toRotationMatrix();
  const double pitch = std::asin(std::clamp(-r(2, 0), -1.0, 1.0));
  return Vec3(std::atan2(r(1, 0), r(0, 0)), pitch, std::atan2(r(2, 1), r(2, 2)));
}

int w_mesh(lua_State* L) {
  LWorld* lw = check_world(L, 1);
  check_opts(L, 2, spec_of("mesh"));
  World& w = *lw->w;
  const bool file = has(L, 2, "file"), tris = has(L, 2, "triangles");
  if (file == tris) fail("mesh: give file = \"name.stl\" or triangles = { {a, b, c}, ... } (one of them)");
  const double scale = opt_num(L, 2, "scale", 1.0);
  TriangleSoup soup;
  MeshSpec s;
  if (file) {
    std::string path = opt_str(L, 2, "file", "");
    // relative names are relative to the script's folder, then to the working directory
    if (g_ctx && !path.empty() && path[0] != '/') {
      const std::filesystem::path near = std::filesystem::path(g_ctx->script_path).parent_path() / path;
      if (std::filesystem::exists(near)) path = near.string();
    }
    soup = read_stl(path, scale);
    s.name = std::filesystem::path(path).filename().string();
  } else {
    lua_getfield(L, 2, "triangles");
    const auto n = static_cast<lua_Integer>(lua_rawlen(L, -1));
    if (n == 0) fail("mesh: triangles is empty");
    for (lua_Integer t = 1; t <= n; ++t) {
      lua_rawgeti(L, -1, t);
      if (lua_type(L, -1) != LUA_TTABLE || lua_rawlen(L, -1) != 3)
        fail(strf("mesh: triangles[%lld] must be three corners { a, b, c } (got ", static_cast<long long>(t)) + describe(L, -1) + ")");
      std::array<Vec3, 3> tri;
      for (int c = 0; c < 3; ++c) {
        lua_rawgeti(L, -1, c + 1);
        tri[static_cast<std::size_t>(c)] = scale * check_vec(L, -1, strf("mesh: triangles[%lld][%d]", static_cast<long long>(t), c + 1));
        lua_pop(L, 1);
      }
      soup.push_back(tri);
      lua_pop(L, 1);
    }
    lua_pop(L, 1);
  }
  auto mesh = std::make_shared<TriMesh>(make_mesh(soup));
  if (mesh->dropped_degenerate > 0)
    log_line(LogLevel::info, strf("mesh '%s': dropped %zu degenerate triangles", s.name.c_str(), mesh->dropped_degenerate));
  if (mesh->nonmanifold_edges > 0)
    log_line(LogLevel::warn, strf("mesh '%s': %zu non-manifold edges (shared by more than two triangles)", s.name.c_str(), mesh->nonmanifold_edges));
  if (mesh->inconsistent_edges > 0)
    log_line(LogLevel::warn, strf("mesh '%s': %zu edges where neighbouring triangles disagree on orientation", s.name.c_str(), mesh->inconsistent_edges));
  s.mesh = mesh;
  s.material = opt_mat(L, 2, "material", w, 0, "mesh");
  s.pos = opt_vec(L, 2, "pos", Vec3::Zero(), "mesh");
  if (has(L, 2, "orientation")) {
    lua_getfield(L, 2, "orientation");
    s.orientation = check_quat(L, -1, "mesh: orientation");
    lua_pop(L, 1);
  }
  s.vel = opt_vec(L, 2, "vel", Vec3::Zero(), "mesh");
  s.spin = opt_vec(L, 2, "spin", Vec3::Zero(), "mesh");
  if (has(L, 2, "center")) s.center = opt_vec(L, 2, "center", Vec3::Zero(), "mesh");
  lua_getfield(L, 2, "contact");
  if (!lua_isnil(L, -1)) s.contact = lua_toboolean(L, -1);
  lua_pop(L, 1);
  const std::size_t idx = w.add_mesh(s);
  push_child(L, kMeshMT, 1, LMesh{lw->w, idx});
  return 1;
}

int w_meshes(lua_State* L) {
  LWorld* lw = check_world(L, 1);
  lua_createtable(L, static_cast<int>(lw->w->meshes().size()), 0);
  for (std::size_t k = 0; k < lw->w->meshes().size(); ++k) {
    push_child(L, kMeshMT, 1, LMesh{lw->w, k});
    lua_rawseti(L, -2, static_cast<lua_Integer>(k + 1));
  }
  return 1;
}

LMesh* check_mesh(lua_State* L, int idx, const std::string& what) {
  auto* m = static_cast<LMesh*>(luaL_testudata(L, idx, kMeshMT));
  if (!m) fail(what + " must be a mesh from w:mesh (got " + describe(L, idx) + ")");
  return m;
}

int mesh_index(lua_State* L) {
  LMesh* h = check_mesh(L, 1, "mesh");
  const MeshWall& m = h->w->meshes()[h->idx];
  const std::string k = lua_tostring(L, 2) ? lua_tostring(L, 2) : "?";
  if (k == "id") lua_pushinteger(L, m.id);
  else if (k == "triangles") lua_pushinteger(L, static_cast<lua_Integer>(m.mesh->tris.size()));
  else if (k == "vertices") lua_pushinteger(L, static_cast<lua_Integer>(m.mesh->verts.size()));
  else if (k == "dropped") lua_pushinteger(L, static_cast<lua_Integer>(m.mesh->dropped_degenerate));
  else if (k == "open_edges") lua_pushinteger(L, static_cast<lua_Integer>(m.mesh->open_edges));
  else if (k == "nonmanifold_edges") lua_pushinteger(L, static_cast<lua_Integer>(m.mesh->nonmanifold_edges));
  else if (k == "closed") lua_pushboolean(L, m.mesh->closed());
  else if (k == "pos") push_vec(L, m.to_world(Vec3::Zero()));
  else if (k == "orientation") push_quat(L, Quat(m.rot).normalized());
  else if (k == "vel") push_vec(L, m.vel);
  else if (k == "spin") push_vec(L, m.spin);
  else if (k == "force") push_vec(L, m.force);
  else if (k == "torque") push_vec(L, m.torque);
  else if (k == "lo") push_vec(L, m.mesh->lo);
  else if (k == "hi") push_vec(L, m.mesh->hi);
  else
    fail("mesh has no field '" + k +
         "' (fields: id, triangles, vertices, dropped, open_edges, nonmanifold_edges, closed, pos, orientation, vel, spin, force, torque, lo, hi)");
  return 1;
}

int mesh_newindex(lua_State* L) {
  LMesh* h = check_mesh(L, 1, "mesh");
  MeshWall& m = h->w->meshes()[h->idx];
  const std::string k = lua_tostring(L, 2) ? lua_tostring(L, 2) : "?";
  if (m.body >= 0) fail("mesh field '" + k + "' cannot be set: the mesh moves with body " + std::to_string(m.body + 1));
  if (k == "vel") m.vel = check_vec(L, 3, "mesh.vel");
  else if (k == "spin") m.spin = check_vec(L, 3, "mesh.spin");
  else if (k == "pos") m.pivot = check_vec(L, 3, "mesh.pos") + m.rot * m.pivot_local;  // a jump: contacts re-found at the next step
  else fail("mesh field '" + k + "' cannot be set (settable: pos, vel, spin)");
  h->w->touch_bodies();
  return 0;
}

int w_body(lua_State* L) {
  LWorld* lw = check_world(L, 1);
  check_opts(L, 2, spec_of("body"));
  World& w = *lw->w;
  BodySpec s;
  lua_getfield(L, 2, "walls");
  if (!lua_isnil(L, -1)) {
    if (luaL_testudata(L, -1, kMeshMT)) {
      LMesh* m = check_mesh(L, -1, "body: walls");
      if (m->w != lw->w) fail("body: the mesh belongs to another world");
      s.walls.push_back(static_cast<std::int32_t>(m->idx));
    } else {
      if (lua_type(L, -1) != LUA_TTABLE) fail("body: walls must be a mesh or a list of meshes (got " + describe(L, -1) + ")");
      for (lua_Integer i = 1; i <= static_cast<lua_Integer>(lua_rawlen(L, -1)); ++i) {
        lua_rawgeti(L, -1, i);
        LMesh* m = check_mesh(L, -1, strf("body: walls[%lld]", static_cast<long long>(i)));
        if (m->w != lw->w) fail("body: the mesh belongs to another world");
        s.walls.push_back(static_cast<std::int32_t>(m->idx));
        lua_pop(L, 1);
      }
    }
  }
  lua_pop(L, 1);
  s.mass = opt_num(L, 2, "mass", 0);
  s.density = opt_num(L, 2, "density", 0);
  if (has(L, 2, "cg")) s.cg = opt_vec(L, 2, "cg", Vec3::Zero(), "body");
  if (has(L, 2, "inertia")) {
    lua_getfield(L, 2, "inertia");
    s.inertia = check_mat3(L, -1, "body: inertia");
    lua_pop(L, 1);
  }
  s.vel = opt_vec(L, 2, "vel", Vec3::Zero(), "body");
  s.spin = opt_vec(L, 2, "spin", Vec3::Zero(), "body");
  lua_getfield(L, 2, "lock");
  if (!lua_isnil(L, -1)) {
    const char* names[6] = {"x", "y", "z", "roll", "pitch", "yaw"};
    auto mark = [&](int idx) {
      const std::string v = lua_type(L, idx) == LUA_TSTRING ? lua_tostring(L, idx) : "";
      for (int k = 0; k < 6; ++k)
        if (v == names[k]) {
          (k < 3 ? s.locks.move : s.locks.turn)[static_cast<std::size_t>(k % 3)] = true;
          return;
        }
      fail("body: lock names degrees of freedom: x, y, z (translation), roll, pitch, yaw (rotation about world x, y, z) (got " +
           describe(L, idx) + ")");
    };
    if (lua_type(L, -1) == LUA_TTABLE) {
      for (lua_Integer i = 1; i <= static_cast<lua_Integer>(lua_rawlen(L, -1)); ++i) {
        lua_rawgeti(L, -1, i);
        mark(-1);
        lua_pop(L, 1);
      }
    } else {
      mark(-1);
    }
  }
  lua_pop(L, 1);
  const std::size_t idx = w.add_body(s);
  push_child(L, kBodyMT, 1, LBody{lw->w, idx});
  return 1;
}

LBody* check_body(lua_State* L, int idx, const std::string& what) {
  auto* b = static_cast<LBody*>(luaL_testudata(L, idx, kBodyMT));
  if (!b) fail(what + " must be a body from w:body (got " + describe(L, idx) + ")");
  return b;
}

int body_index(lua_State* L) {
  LBody* h = check_body(L, 1, "body");
  const Body& b = h->w->bodies()[h->idx];
  const std::string k = lua_tostring(L, 2) ? lua_tostring(L, 2) : "?";
  if (k == "pos") push_vec(L, b.rb.pos());
  else if (k == "vel") push_vec(L, b.rb.vel());
  else if (k == "spin") push_vec(L, b.rb.spin());
  else if (k == "orientation") push_quat(L, b.rb.orientation());
  else if (k == "force") push_vec(L, b.rb.force());
  else if (k == "torque") push_vec(L, b.rb.torque());
  else if (k == "contact_force") push_vec(L, b.contact_force);
  else if (k == "yaw") lua_pushnumber(L, yaw_pitch_roll(b.rb.orientation())[0]);
  else if (k == "pitch") lua_pushnumber(L, yaw_pitch_roll(b.rb.orientation())[1]);
  else if (k == "roll") lua_pushnumber(L, yaw_pitch_roll(b.rb.orientation())[2]);
  else if (k == "mass") lua_pushnumber(L, b.rb.mass());
  else if (k == "inertia") push_mat3(L, b.rb.inertia_world());
  else if (k == "moments") push_vec(L, b.rb.moments());
  else if (k == "cg") push_vec(L, b.cg_local);
  else if (k == "id") lua_pushinteger(L, b.id);
  else if (k == "kinetic") lua_pushnumber(L, b.rb.kinetic_energy());
  else
    fail("body has no field '" + k +
         "' (fields: pos, vel, spin, orientation, force, torque, contact_force, pitch, roll, yaw, mass, inertia, moments, cg, id, kinetic)");
  return 1;
}

int body_newindex(lua_State* L) {
  LBody* h = check_body(L, 1, "body");
  Body& b = h->w->bodies()[h->idx];
  const std::string k = lua_tostring(L, 2) ? lua_tostring(L, 2) : "?";
  if (k == "vel") b.rb.set_vel(check_vec(L, 3, "body.vel"));
  else if (k == "spin") b.rb.set_spin(check_vec(L, 3, "body.spin"));
  else if (k == "pos") b.rb.set_pos(check_vec(L, 3, "body.pos"));
  else if (k == "orientation") b.rb.set_orientation(check_quat(L, 3, "body.orientation"));
  else fail("body field '" + k + "' cannot be set (settable: pos, vel, spin, orientation)");
  h->w->touch_bodies();
  return 0;
}

int w_cable(lua_State* L) {
  LWorld* lw = check_world(L, 1);
  check_opts(L, 2, spec_of("cable"));
  CableSpec s;
  lua_getfield(L, 2, "body");
  LBody* b = check_body(L, -1, "cable: body");
  if (b->w != lw->w) fail("cable: the body belongs to another world");
  s.body = static_cast<std::int32_t>(b->idx);
  lua_pop(L, 1);
  s.hitch = opt_vec(L, 2, "hitch", Vec3::Zero(), "cable");
  s.anchor = opt_vec(L, 2, "anchor", Vec3::Zero(), "cable");
  s.stiffness = opt_num(L, 2, "stiffness", 0);
  s.speed = opt_num(L, 2, "speed", 0);
  s.damping = opt_num(L, 2, "damping", 0);
  const std::size_t idx = lw->w->add_cable(s);
  push_child(L, kCableMT, 1, LCable{lw->w, idx});
  return 1;
}

int cable_index(lua_State* L) {
  auto* h = static_cast<LCable*>(luaL_testudata(L, 1, kCableMT));
  if (!h) fail("expected a cable");
  const Cable& c = h->w->cables()[h->idx];
  const std::string k = lua_tostring(L, 2) ? lua_tostring(L, 2) : "?";
  if (k == "force") push_vec(L, c.force);
  else if (k == "tension") lua_pushnumber(L, c.tension);
  else if (k == "length") lua_pushnumber(L, c.length);
  else if (k == "rest") lua_pushnumber(L, c.rest);
  else if (k == "taut") lua_pushboolean(L, c.tension > 0);
  else if (k == "work") lua_pushnumber(L, c.work);
  else if (k == "hitch") push_vec(L, c.hitch);
  else if (k == "anchor") push_vec(L, c.anchor);
  else if (k == "speed") lua_pushnumber(L, c.speed);
  else if (k == "stiffness") lua_pushnumber(L, c.stiffness);
  else if (k == "id") lua_pushinteger(L, c.id);
  else fail("cable has no field '" + k + "' (fields: force, tension, length, rest, taut, work, hitch, anchor, speed, stiffness, id)");
  return 1;
}

int cable_newindex(lua_State* L) {
  auto* h = static_cast<LCable*>(luaL_testudata(L, 1, kCableMT));
  if (!h) fail("expected a cable");
  Cable& c = h->w->cables()[h->idx];
  const std::string k = lua_tostring(L, 2) ? lua_tostring(L, 2) : "?";
  if (k == "speed") {
    if (lua_type(L, 3) != LUA_TNUMBER || !std::isfinite(lua_tonumber(L, 3))) fail("cable.speed must be a number (got " + describe(L, 3) + ")");
    c.speed = lua_tonumber(L, 3);
  } else {
    fail("cable field '" + k + "' cannot be set (settable: speed)");
  }
  return 0;
}

int w_measure(lua_State* L) {
  LWorld* lw = check_world(L, 1);
  check_opts(L, 2, spec_of("measure"));
  lua_getfield(L, 2, "mesh");
  LMesh* m = check_mesh(L, -1, "measure: mesh");
  if (m->w != lw->w) fail("measure: the mesh belongs to another world");
  lua_pop(L, 1);
  const std::size_t idx = lw->w->add_measure(static_cast<std::int32_t>(m->idx));
  push_child(L, kMeasureMT, 1, LMeasure{lw->w, idx});
  return 1;
}

int measure_index(lua_State* L) {
  auto* h = static_cast<LMeasure*>(luaL_testudata(L, 1, kMeasureMT));
  if (!h) fail("expected a measure");
  const std::string k = lua_tostring(L, 2) ? lua_tostring(L, 2) : "?";
  const Measure& q = h->w->measure(h->idx);
  if (k == "count") lua_pushinteger(L, static_cast<lua_Integer>(q.count));
  else if (k == "mass") lua_pushnumber(L, q.mass);
  else if (k == "volume") lua_pushnumber(L, q.volume);
  else if (k == "ball_volume") lua_pushnumber(L, q.ball_volume);
  else if (k == "seconds") lua_pushnumber(L, q.seconds);
  else fail("measure has no field '" + k + "' (fields: count, mass, volume, ball_volume, seconds)");
  return 1;
}

// ---------------------------------------------------------------- clumps


void check_keys(lua_State* L, int idx, const std::string& what, std::initializer_list<const char*> keys);

int w_clump_template(lua_State* L) {
  LWorld* lw = check_world(L, 1);
  check_opts(L, 2, spec_of("clump_template"));
  ClumpTemplate t;
  t.name = opt_str(L, 2, "name", "");
  if (has(L, 2, "fill") == has(L, 2, "spheres")) fail("clump_template: give spheres = { ... } or fill = { mesh = m | file = ..., ... } (one of them)");
  if (has(L, 2, "fill")) {
    // spheres that fill a closed shape (a w:mesh, or an STL file read here)
    lua_getfield(L, 2, "fill");
    if (lua_type(L, -1) != LUA_TTABLE) fail("clump_template: fill must be a table { mesh = m | file = \"rock.stl\", count =, coverage =, resolution =, scale = }");
    check_keys(L, -1, "clump_template: fill", {"mesh", "file", "scale", "count", "coverage", "resolution"});
    std::shared_ptr<const TriMesh> mesh;
    if (has(L, -1, "mesh")) {
      lua_getfield(L, -1, "mesh");
      LMesh* lm = check_mesh(L, -1, "clump_template: fill.mesh");
      mesh = lm->w->meshes()[lm->idx].mesh;
      lua_pop(L, 1);
    } else if (has(L, -1, "file")) {
      mesh = std::make_shared<TriMesh>(make_mesh(read_stl(opt_str(L, -1, "file", ""), opt_num(L, -1, "scale", 1.0))));
    } else {
      fail("clump_template: fill needs mesh = m or file = \"name.stl\"");
    }
    const int count = static_cast<int>(opt_num(L, -1, "count", 20));
    const double coverage = opt_num(L, -1, "coverage", 0.95);
    const int res = static_cast<int>(opt_num(L, -1, "resolution", 24));
    lua_pop(L, 1);
    try {
      t.spheres = fill_mesh(*mesh, count, coverage, res);
    } catch (const Error& e) {
      fail(std::string(e.what()) + " (template '" + t.name + "')");
    }
    const std::size_t idx = lw->w->add_clump_template(t);
    const ClumpTemplate& made = lw->w->clump_templates()[idx];
    const double mv = mass_properties(*mesh).volume;
    log_line(LogLevel::info, strf("clump template '%s': %zu spheres fill the shape; their union is %.1f %% of its volume (%.4g of %.4g m^3)",
                                  t.name.c_str(), made.spheres.size(), 100 * made.props.volume / mv, made.props.volume, mv));
    push_child(L, kTemplateMT, 1, LTemplate{lw->w, idx});
    return 1;
  }
  lua_getfield(L, 2, "spheres");
  const auto n = static_cast<lua_Integer>(lua_rawlen(L, -1));
  if (n == 0) fail("clump_template: spheres is empty: give { {x, y, z, r}, ... }");
  for (lua_Integer k = 1; k <= n; ++k) {
    lua_rawgeti(L, -1, k);
    if (lua_type(L, -1) != LUA_TTABLE || lua_rawlen(L, -1) != 4)
      fail(strf("clump_template: spheres[%lld] must be {x, y, z, r} (got ", static_cast<long long>(k)) + describe(L, -1) + ")");
    std::array<double, 4> s{};
    for (int c = 0; c < 4; ++c) {
      lua_rawgeti(L, -1, c + 1);
      if (lua_type(L, -1) != LUA_TNUMBER) fail(strf("clump_template: spheres[%lld][%d] must be a number", static_cast<long long>(k), c + 1));
      s[static_cast<std::size_t>(c)] = lua_tonumber(L, -1);
      lua_pop(L, 1);
    }
    t.spheres.push_back(s);
    lua_pop(L, 1);
  }
  lua_pop(L, 1);
  const std::size_t idx = lw->w->add_clump_template(t);
  push_child(L, kTemplateMT, 1, LTemplate{lw->w, idx});
  return 1;
}

int template_index(lua_State* L) {
  auto* h = static_cast<LTemplate*>(luaL_testudata(L, 1, kTemplateMT));
  if (!h) fail("expected a clump template");
  const ClumpTemplate& t = h->w->clump_templates()[h->idx];
  const std::string k = lua_tostring(L, 2) ? lua_tostring(L, 2) : "?";
  if (k == "name") lua_pushstring(L, t.name.c_str());
  else if (k == "count") lua_pushinteger(L, static_cast<lua_Integer>(t.spheres.size()));
  else if (k == "volume") lua_pushnumber(L, t.props.volume);
  else if (k == "centroid") push_vec(L, t.props.centroid);
  else if (k == "inertia") push_mat3(L, t.props.inertia);
  else if (k == "error") lua_pushnumber(L, t.props.error);
  else if (k == "method") lua_pushstring(L, t.props.method.c_str());
  else if (k == "bound") lua_pushnumber(L, t.bound);
  else fail("clump template has no field '" + k + "' (fields: name, count, volume, centroid, inertia (unit density), error, method)");
  return 1;
}

int w_clump(lua_State* L) {
  LWorld* lw = check_world(L, 1);
  check_opts(L, 2, spec_of("clump"));
  World& w = *lw->w;
  ClumpSpec s;
  lua_getfield(L, 2, "template");
  if (auto* t = static_cast<LTemplate*>(luaL_testudata(L, -1, kTemplateMT))) {
    if (t->w != lw->w) fail("clump: the template belongs to another world");
    s.tmpl = static_cast<std::int32_t>(t->idx);
  } else if (lua_type(L, -1) == LUA_TSTRING) {
    const std::string name = lua_tostring(L, -1);
    std::string known;
    for (std::size_t k = 0; k < w.clump_templates().size(); ++k) {
      if (w.clump_templates()[k].name == name) s.tmpl = static_cast<std::int32_t>(k);
      known += (k ? ", " : "") + w.clump_templates()[k].name;
    }
    if (s.tmpl < 0) fail("clump: unknown template '" + name + "' (defined: " + (known.empty() ? "none" : known) + ")");
  } else {
    fail("clump: template must be a template from w:clump_template or its name (got " + describe(L, -1) + ")");
  }
  lua_pop(L, 1);
  s.material = opt_mat(L, 2, "material", w, -1, "clump");
  s.pos = opt_vec(L, 2, "pos", Vec3::Zero(), "clump");
  lua_getfield(L, 2, "orientation");
  if (lua_type(L, -1) == LUA_TSTRING) {
    if (std::string(lua_tostring(L, -1)) != "random") fail("clump: orientation must be {w, x, y, z} or \"random\"");
    s.orientation = random_orientation(w.rng());  // uniform over rotations, from the world's seeded generator
  } else if (!lua_isnil(L, -1)) {
    s.orientation = check_quat(L, -1, "clump: orientation");
  }
  lua_pop(L, 1);
  s.vel = opt_vec(L, 2, "vel", Vec3::Zero(), "clump");
  s.spin = opt_vec(L, 2, "spin", Vec3::Zero(), "clump");
  s.scale = opt_num(L, 2, "scale", 1.0);
  const std::size_t idx = w.add_clump(s);
  push_child(L, kClumpMT, 1, LClump{lw->w, idx});
  return 1;
}

// The four rock shapes of thesis §5.1 (fig. 5.1) as clump templates, each with a bounding
// diameter of 1 (scale them with w:clump{ scale = } or let w:generate size them)
int w_rock_shapes(lua_State* L) {
  LWorld* lw = check_world(L, 1);
  struct Shape {
    const char* name;
    std::vector<std::array<double, 4>> spheres;
  };
  const std::vector<Shape> shapes = {
      // 1: long, sides in a ratio above 2
      {"elongated", {{{-0.3, 0, 0, 0.18}}, {{-0.1, 0, 0, 0.2}}, {{0.1, 0, 0, 0.2}}, {{0.3, 0, 0, 0.18}}}},
      // 2: a pyramid: a wide base of three and an apex
      {"pyramid", {{{0.22, 0, -0.1, 0.2}}, {{-0.11, 0.19, -0.1, 0.2}}, {{-0.11, -0.19, -0.1, 0.2}}, {{0, 0, 0.18, 0.16}}}},
      // 3: flat: length / width < 2, height / length < 0.5
      {"flat", {{{-0.2, -0.14, 0, 0.15}}, {{0.2, -0.14, 0, 0.15}}, {{-0.2, 0.14, 0, 0.15}}, {{0.2, 0.14, 0, 0.15}}, {{0, 0, 0, 0.15}}}},
      // 4: round, slightly out of true
      {"round", {{{-0.06, 0, 0, 0.42}}, {{0.06, 0.02, 0, 0.42}}}},
  };
  lua_newtable(L);
  for (const Shape& sh : shapes) {
    ClumpTemplate t;
    t.name = sh.name;
    t.spheres = sh.spheres;
    // normalise the bounding diameter to 1
    const UnionProperties u = union_properties(t.spheres, 64);
    double bound = 0;
    for (const auto& sp : t.spheres) bound = std::max(bound, (Vec3(sp[0], sp[1], sp[2]) - u.centroid).norm() + sp[3]);
    for (auto& sp : t.spheres)
      for (double& v : sp) v *= 0.5 / bound;
    const std::size_t idx = lw->w->add_clump_template(t);
    push_child(L, kTemplateMT, 1, LTemplate{lw->w, idx});
    lua_setfield(L, -2, sh.name);
  }
  return 1;
}

int clump_index(lua_State* L) {
  auto* h = static_cast<LClump*>(luaL_testudata(L, 1, kClumpMT));
  if (!h) fail("expected a clump");
  const Clump& c = h->w->clumps()[h->idx];
  const std::string k = lua_tostring(L, 2) ? lua_tostring(L, 2) : "?";
  if (k == "pos") push_vec(L, c.rb.pos());
  else if (k == "vel") push_vec(L, c.rb.vel());
  else if (k == "spin") push_vec(L, c.rb.spin());
  else if (k == "orientation") push_quat(L, c.rb.orientation());
  else if (k == "mass") lua_pushnumber(L, c.rb.mass());
  else if (k == "inertia") push_mat3(L, c.rb.inertia_world());
  else if (k == "moments") push_vec(L, c.rb.moments());
  else if (k == "force") push_vec(L, c.unbalanced);
  else if (k == "id") lua_pushinteger(L, c.id);
  else if (k == "count") lua_pushinteger(L, static_cast<lua_Integer>(c.slots.size()));
  else if (k == "template") lua_pushstring(L, h->w->clump_templates()[static_cast<std::size_t>(c.tmpl)].name.c_str());
  else if (k == "alive") lua_pushboolean(L, c.alive());
  else if ((k == "scale" || k == "material") && !c.alive()) fail(strf("clump %lld was deleted", static_cast<long long>(c.id)));
  else if (k == "scale") {
    // the first member's radius over the template's: the scale the clump was made with
    const Balls& b = h->w->balls();
    const double r0 = h->w->clump_templates()[static_cast<std::size_t>(c.tmpl)].spheres.front()[3];
    lua_pushnumber(L, b.radius[h->w->row(h->w->handle_of_slot(c.slots.front()))] / r0);
  } else if (k == "material") {
    const Balls& b = h->w->balls();
    push_child(L, kMatMT, 1, LMat{h->w, b.material[h->w->row(h->w->handle_of_slot(c.slots.front()))]});
  } else
    fail("clump has no field '" + k + "' (fields: pos, vel, spin, orientation, mass, inertia, moments, force, id, count, template, scale, material, alive)");
  return 1;
}

int clump_newindex(lua_State* L) {
  auto* h = static_cast<LClump*>(luaL_testudata(L, 1, kClumpMT));
  if (!h) fail("expected a clump");
  Clump& c = h->w->clumps()[h->idx];
  const std::string k = lua_tostring(L, 2) ? lua_tostring(L, 2) : "?";
  if (!c.alive()) fail(strf("clump %lld was deleted", static_cast<long long>(c.id)));
  if (k == "vel") c.rb.set_vel(check_vec(L, 3, "clump.vel"));
  else if (k == "spin") c.rb.set_spin(check_vec(L, 3, "clump.spin"));
  else if (k == "pos") c.rb.set_pos(check_vec(L, 3, "clump.pos"));
  else if (k == "orientation") c.rb.set_orientation(check_quat(L, 3, "clump.orientation"));
  else fail("clump field '" + k + "' cannot be set (settable: pos, vel, spin, orientation)");
  h->w->touch_clumps();
  return 0;
}

// ---------------------------------------------------------------- snapshots and plots

/// Unknown keys of a nested option table (camera, cut, color) are errors naming the accepted ones.
void check_keys(lua_State* L, int idx, const std::string& what, std::initializer_list<const char*> keys) {
  idx = lua_absindex(L, idx);
  lua_pushnil(L);
  while (lua_next(L, idx) != 0) {
    lua_pop(L, 1);
    if (lua_type(L, -1) != LUA_TSTRING) continue;  // list parts are checked by the caller
    const std::string k = lua_tostring(L, -1);
    bool ok = false;
    std::string accepted;
    for (const char* a : keys) {
      ok = ok || k == a;
      accepted += (accepted.empty() ? "" : ", ") + std::string(a);
    }
    if (!ok) {
      lua_pop(L, 1);
      fail(what + ": unknown option '" + k + "' (accepted: " + accepted + ")");
    }
  }
}

std::string join_names(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

/// A colour: a name, "#rrggbb" or {r, g, b} in [0, 1].
bool to_color(lua_State* L, int idx, render::Rgb& out) {
  if (lua_type(L, idx) == LUA_TSTRING) return render::parse_color(lua_tostring(L, idx), out);
  Vec3 v;
  if (lua_type(L, idx) == LUA_TTABLE && lua_rawlen(L, idx) == 3 && to_vec(L, idx, v) && (v.array() >= 0).all() && (v.array() <= 1).all()) {
    out = {static_cast<float>(v.x()), static_cast<float>(v.y()), static_cast<float>(v.z())};
    return true;
  }
  return false;
}

/// A relative output name goes into the run's output folder (beside the .h5 file).
std::string out_path(RunContext* ctx, const std::string& name) {
  std::filesystem::path p(name);
  if (p.is_relative()) p = std::filesystem::path(ctx ? ctx->out_dir : std::string("out")) / p;
  std::error_code ec;
  if (p.has_parent_path()) std::filesystem::create_directories(p.parent_path(), ec);
  return p.string();
}

/// "fill_%04d.png" -> "fill_0007.png": one integer conversion (%d, %5d, %04d), %% for a percent sign.
std::string numbered(const std::string& pattern, int k, const std::string& call) {
  std::string out;
  int conversions = 0;
  for (std::size_t i = 0; i < pattern.size(); ++i) {
    if (pattern[i] != '%') {
      out += pattern[i];
      continue;
    }
    if (i + 1 < pattern.size() && pattern[i + 1] == '%') {
      out += '%';
      ++i;
      continue;
    }
    std::size_t j = i + 1;
    while (j < pattern.size() && (std::isdigit(static_cast<unsigned char>(pattern[j])) || pattern[j] == '0')) ++j;
    if (j >= pattern.size() || pattern[j] != 'd' || j - i > 4)
      fail(call + ": file: only an integer conversion such as %04d may appear in the name (got \"" + pattern + "\")");
    char b[64];
    std::snprintf(b, sizeof b, ("%" + pattern.substr(i + 1, j - i - 1) + "d").c_str(), k);
    out += b;
    ++conversions;
    i = j;
  }
  if (conversions > 1) fail(call + ": file: at most one frame number (%04d) in the name (got \"" + pattern + "\")");
  return out;
}

int w_snapshot(lua_State* L) {
  LWorld* lw = check_world(L, 1);
  check_opts(L, 2, spec_of("snapshot"));
  World& w = *lw->w;
  render::SceneOptions o;
  o.width = static_cast<int>(opt_num(L, 2, "width", 1280));
  o.height = static_cast<int>(opt_num(L, 2, "height", 720));
  int measure = -1;

  lua_getfield(L, 2, "camera");
  if (lua_type(L, -1) == LUA_TSTRING) {
    o.camera.preset = lua_tostring(L, -1);
  } else if (lua_type(L, -1) == LUA_TTABLE) {
    const int c = lua_gettop(L);
    check_keys(L, c, "snapshot: camera", {"eye", "target", "up", "fov", "view", "follow", "size"});
    o.camera.preset = opt_str(L, c, "view", "iso");
    if (has(L, c, "eye")) o.camera.eye = opt_vec(L, c, "eye", Vec3::Zero(), "snapshot: camera");
    if (has(L, c, "target")) o.camera.target = opt_vec(L, c, "target", Vec3::Zero(), "snapshot: camera");
    if (has(L, c, "up")) o.camera.up = opt_vec(L, c, "up", Vec3::UnitZ(), "snapshot: camera");
    o.camera.fov_deg = opt_num(L, c, "fov", 30);
    if (!(o.camera.fov_deg > 1 && o.camera.fov_deg < 170)) fail("snapshot: camera.fov must be between 1 and 170 degrees (got " + fmt_num(o.camera.fov_deg) + ")");
    o.camera.follow_size = opt_num(L, c, "size", 0);
    lua_getfield(L, c, "follow");
    if (!lua_isnil(L, -1)) {
      LBody* b = check_body(L, -1, "snapshot: camera.follow");
      if (b->w != &w) fail("snapshot: camera.follow: the body belongs to another world");
      o.camera.follow = static_cast<int>(b->idx);
    }
    lua_pop(L, 1);
  } else if (!lua_isnil(L, -1)) {
    fail("snapshot: camera must be a preset (" + join_names(render::camera_presets()) + ") or a table { eye, target, up, fov, view, follow, size } (got " +
         describe(L, -1) + ")");
  }
  lua_pop(L, 1);
  const auto& presets = render::camera_presets();
  if (std::find(presets.begin(), presets.end(), o.camera.preset) == presets.end())
    fail("snapshot: unknown camera preset '" + o.camera.preset + "' (presets: " + join_names(presets) + ")");

  lua_getfield(L, 2, "color");
  const int ci = lua_gettop(L);
  auto set_field = [&](const std::string& f) {
    const auto& fields = render::color_fields();
    if (std::find(fields.begin(), fields.end(), f) != fields.end()) {
      o.color.field = f;
      return;
    }
    render::Rgb rgb;
    if (render::parse_color(f, rgb)) {
      o.color.field = "fixed";
      o.color.fixed = rgb;
      return;
    }
    fail("snapshot: unknown colour field '" + f + "' (fields: " + join_names(fields) + "; or a colour: " + join_names(render::color_names()) +
         ", \"#rrggbb\", {r, g, b})");
  };
  if (lua_type(L, ci) == LUA_TSTRING) {
    set_field(lua_tostring(L, ci));
  } else if (lua_type(L, ci) == LUA_TTABLE && lua_rawlen(L, ci) == 0) {
    check_keys(L, ci, "snapshot: color", {"field", "measure"});
    lua_getfield(L, ci, "field");
    if (lua_type(L, -1) != LUA_TSTRING) fail("snapshot: color.field must be a field name (got " + describe(L, -1) + ")");
    set_field(lua_tostring(L, -1));
    lua_pop(L, 1);
    lua_getfield(L, ci, "measure");
    if (!lua_isnil(L, -1)) {
      auto* q = static_cast<LMeasure*>(luaL_testudata(L, -1, kMeasureMT));
      if (!q) fail("snapshot: color.measure must be a measure from w:measure (got " + describe(L, -1) + ")");
      if (q->w != &w) fail("snapshot: color.measure belongs to another world");
      measure = static_cast<int>(q->idx);
    }
    lua_pop(L, 1);
    if (o.color.field == "inside" && measure < 0) fail("snapshot: color = { field = \"inside\" } needs measure = a measure from w:measure");
  } else if (lua_type(L, ci) == LUA_TTABLE) {
    render::Rgb rgb;
    if (!to_color(L, ci, rgb)) fail("snapshot: color as {r, g, b} needs three numbers in [0, 1]");
    o.color.field = "fixed";
    o.color.fixed = rgb;
  } else if (!lua_isnil(L, ci)) {
    fail("snapshot: color must be a field name, a colour or { field = , measure = } (got " + describe(L, ci) + ")");
  }
  lua_pop(L, 1);
  if (o.color.field == "inside" && measure < 0) fail("snapshot: color \"inside\" needs a measure: color = { field = \"inside\", measure = q }");

  o.color.map = opt_str(L, 2, "colormap", "viridis");
  if (!render::is_colormap(o.color.map)) fail("snapshot: unknown colormap '" + o.color.map + "' (maps: " + join_names(render::colormap_names()) + ")");
  lua_getfield(L, 2, "range");
  if (!lua_isnil(L, -1)) {
    double r[2] = {0, 0};
    bool ok = lua_rawlen(L, -1) == 2;
    for (int k = 0; ok && k < 2; ++k) {
      lua_rawgeti(L, -1, k + 1);
      ok = lua_type(L, -1) == LUA_TNUMBER && std::isfinite(lua_tonumber(L, -1));
      r[k] = lua_tonumber(L, -1);
      lua_pop(L, 1);
    }
    if (!ok || !(r[1] > r[0])) fail("snapshot: range must be {lo, hi} with lo < hi");
    o.color.range = std::array<double, 2>{r[0], r[1]};
  }
  lua_pop(L, 1);
  lua_getfield(L, 2, "legend");
  o.legend = lua_isnil(L, -1) ? true : lua_toboolean(L, -1) != 0;
  lua_pop(L, 1);
  lua_getfield(L, 2, "edges");
  o.edges = lua_isnil(L, -1) ? true : lua_toboolean(L, -1) != 0;
  lua_pop(L, 1);

  lua_getfield(L, 2, "cut");
  if (!lua_isnil(L, -1)) {
    if (lua_type(L, -1) != LUA_TTABLE) fail("snapshot: cut must be { point = {x, y, z}, normal = {x, y, z} } (got " + describe(L, -1) + ")");
    const int c = lua_gettop(L);
    check_keys(L, c, "snapshot: cut", {"point", "normal"});
    const Vec3 p = opt_vec(L, c, "point", Vec3::Zero(), "snapshot: cut");
    const Vec3 n = opt_vec(L, c, "normal", Vec3::Zero(), "snapshot: cut");
    if (!(n.norm() > 0)) fail("snapshot: cut.normal must be a non-zero vector");
    o.cut = std::array<Vec3, 2>{p, n};
  }
  lua_pop(L, 1);

  lua_getfield(L, 2, "hide");
  if (!lua_isnil(L, -1)) {
    o.hide.clear();
    auto add = [&](int i) {
      if (lua_type(L, i) != LUA_TSTRING) fail("snapshot: hide takes group names (" + join_names(render::hide_groups()) + "; got " + describe(L, i) + ")");
      const std::string g = lua_tostring(L, i);
      const auto& gs = render::hide_groups();
      if (g == "none") return;
      if (std::find(gs.begin(), gs.end(), g) == gs.end()) fail("snapshot: hide: unknown group '" + g + "' (groups: " + join_names(gs) + ", none)");
      o.hide.push_back(g);
    };
    if (lua_type(L, -1) == LUA_TTABLE) {
      const auto n = static_cast<int>(lua_rawlen(L, -1));
      for (int k = 1; k <= n; ++k) {
        lua_rawgeti(L, -1, k);
        add(lua_gettop(L));
        lua_pop(L, 1);
      }
    } else {
      add(lua_gettop(L));
    }
  }
  lua_pop(L, 1);

  lua_getfield(L, 2, "caption");
  if (lua_type(L, -1) == LUA_TBOOLEAN) o.caption = lua_toboolean(L, -1) != 0;
  else if (lua_type(L, -1) == LUA_TSTRING) o.caption_text = lua_tostring(L, -1);
  else if (!lua_isnil(L, -1)) fail("snapshot: caption must be true, false or a string (got " + describe(L, -1) + ")");
  lua_pop(L, 1);
  lua_getfield(L, 2, "background");
  if (!lua_isnil(L, -1) && !to_color(L, -1, o.background)) fail("snapshot: background must be a colour (got " + describe(L, -1) + ")");
  lua_pop(L, 1);

  const std::string pattern = opt_str(L, 2, "file", "");
  if (pattern.empty()) fail("snapshot: file must be a non-empty name");
  if (!lw->snapshots) lw->snapshots = new std::map<std::string, int>();
  int& counter = (*lw->snapshots)[pattern];
  const std::string path = out_path(lw->ctx, numbered(pattern, counter, "snapshot"));
  const render::Scene scene = render::build_scene(render::input_from_world(w, measure), o);
  for (const auto& msg : scene.warnings) log_line(LogLevel::warn, "snapshot " + path + ": " + msg);
  render::snapshot(scene, path);
  ++counter;
  lua_pushstring(L, path.c_str());
  return 1;
}

/// A Lua list of numbers.
std::vector<double> number_list(lua_State* L, int idx, const std::string& what) {
  idx = lua_absindex(L, idx);
  if (lua_type(L, idx) != LUA_TTABLE) fail(what + " must be a list of numbers (got " + describe(L, idx) + ")");
  const auto n = static_cast<lua_Integer>(lua_rawlen(L, idx));
  std::vector<double> v;
  v.reserve(static_cast<std::size_t>(n));
  for (lua_Integer i = 1; i <= n; ++i) {
    lua_rawgeti(L, idx, i);
    if (lua_type(L, -1) != LUA_TNUMBER) fail(what + strf("[%lld] must be a number (got ", static_cast<long long>(i)) + describe(L, -1) + ")");
    v.push_back(lua_tonumber(L, -1));
    lua_pop(L, 1);
  }
  return v;
}

void plot_common(lua_State* L, int idx, render::PlotSpec& p, const char* call) {
  p.file = out_path(g_ctx, opt_str(L, idx, "file", ""));
  p.title = opt_str(L, idx, "title", p.title);
  p.xlabel = opt_str(L, idx, "xlabel", p.xlabel);
  p.ylabel = opt_str(L, idx, "ylabel", p.ylabel);
  p.width = static_cast<int>(opt_num(L, idx, "width", p.width));
  p.height = static_cast<int>(opt_num(L, idx, "height", p.height));
  lua_getfield(L, idx, "points");
  p.points = lua_toboolean(L, -1) != 0;
  lua_pop(L, 1);
  lua_getfield(L, idx, "logy");
  p.logy = lua_toboolean(L, -1) != 0;
  lua_pop(L, 1);
  if (opt_str(L, idx, "file", "").empty()) fail(std::string(call) + ": file must be a non-empty name");
}

int l_plot(lua_State* L) {
  check_opts(L, 1, spec_of("plot"));
  render::PlotSpec p;
  plot_common(L, 1, p, "plot");
  const bool xy = has(L, 1, "y"), many = has(L, 1, "series");
  if (xy == many) fail("plot: give x and y, or series = { {x = ..., y = ..., label = ...}, ... } (one of them)");
  if (xy) {
    render::PlotSeries s;
    lua_getfield(L, 1, "y");
    s.y = number_list(L, -1, "plot: y");
    lua_pop(L, 1);
    lua_getfield(L, 1, "x");
    if (lua_isnil(L, -1))
      for (std::size_t i = 0; i < s.y.size(); ++i) s.x.push_back(static_cast<double>(i + 1));
    else
      s.x = number_list(L, -1, "plot: x");
    lua_pop(L, 1);
    s.label = opt_str(L, 1, "label", p.ylabel);
    p.series.push_back(std::move(s));
  } else {
    lua_getfield(L, 1, "series");
    const int t = lua_gettop(L);
    const auto n = static_cast<lua_Integer>(lua_rawlen(L, t));
    if (n == 0) fail("plot: series must be a non-empty list of { x = ..., y = ..., label = ... }");
    for (lua_Integer i = 1; i <= n; ++i) {
      lua_rawgeti(L, t, i);
      const int e = lua_gettop(L);
      const std::string what = strf("plot: series[%lld]", static_cast<long long>(i));
      if (lua_type(L, e) != LUA_TTABLE) fail(what + " must be a table { x = ..., y = ..., label = ... }");
      check_keys(L, e, what, {"x", "y", "label"});
      render::PlotSeries s;
      lua_getfield(L, e, "x");
      s.x = number_list(L, -1, what + ".x");
      lua_pop(L, 1);
      lua_getfield(L, e, "y");
      s.y = number_list(L, -1, what + ".y");
      lua_pop(L, 1);
      s.label = opt_str(L, e, "label", "");
      p.series.push_back(std::move(s));
      lua_pop(L, 1);
    }
    lua_pop(L, 1);
  }
  render::plot(p);
  lua_pushstring(L, p.file.c_str());
  return 1;
}

int w_plot(lua_State* L) {
  LWorld* lw = check_world(L, 1);
  check_opts(L, 2, spec_of("plot_series"));
  if (!lw->ctx) fail("plot: no run file (scree run opens one)");
  const std::string name = opt_str(L, 2, "series", "");
  io::H5Run& f = lw->ctx->file();
  const int id = f.find_series(name);
  if (id < 0) fail("plot: this run has no series '" + name + "' (make one with w:series)");
  const std::string xcol = opt_str(L, 2, "x", "");
  std::vector<std::string> ycols;
  lua_getfield(L, 2, "y");
  if (lua_type(L, -1) == LUA_TSTRING) {
    ycols.emplace_back(lua_tostring(L, -1));
  } else if (lua_type(L, -1) == LUA_TTABLE) {
    const auto n = static_cast<lua_Integer>(lua_rawlen(L, -1));
    for (lua_Integer i = 1; i <= n; ++i) {
      lua_rawgeti(L, -1, i);
      if (lua_type(L, -1) != LUA_TSTRING) fail("plot: y must list column names (got " + describe(L, -1) + ")");
      ycols.emplace_back(lua_tostring(L, -1));
      lua_pop(L, 1);
    }
  }
  lua_pop(L, 1);
  if (ycols.empty()) fail("plot: y must be a column name or a list of them");
  render::PlotSpec p;
  p.title = name;
  p.xlabel = xcol;
  if (ycols.size() == 1) p.ylabel = ycols[0];
  plot_common(L, 2, p, "plot");
  const std::vector<double> x = f.column(id, xcol);
  if (x.empty()) fail("plot: series '" + name + "' has no rows yet");
  for (const auto& c : ycols) p.series.push_back({x, f.column(id, c), c});
  render::plot(p);
  lua_pushstring(L, p.file.c_str());
  return 1;
}

// ---------------------------------------------------------------- bonds

constexpr const char* kBondMT = "scree.Bond";
struct LBond {
  World* w;
  std::int64_t id;
};

// the bond options shared by w:bond and w:bond_all
BondSpec bond_spec(lua_State* L, int idx, const char* call) {
  BondSpec s;
  const std::string kind = opt_str(L, idx, "kind", "parallel");
  if (kind == "parallel") s.kind = BondKind::parallel;
  else if (kind == "contact") s.kind = BondKind::contact;
  else fail(std::string(call) + ": kind must be \"parallel\" or \"contact\" (got \"" + kind + "\")");
  s.kn = opt_num(L, idx, "kn", 0);
  s.ks = opt_num(L, idx, "ks", 0);
  s.radius = opt_num(L, idx, "radius", 1);
  s.gap = opt_num(L, idx, "gap", 0);
  lua_getfield(L, idx, "strength");
  if (lua_type(L, -1) == LUA_TTABLE) {
    for (const char* k : {"normal", "shear"}) {
      lua_getfield(L, -1, k);
      if (!lua_isnil(L, -1) && lua_type(L, -1) != LUA_TNUMBER)
        fail(std::string(call) + ": strength." + k + " must be a number (got " + describe(L, -1) + ")");
      if (!lua_isnil(L, -1)) (std::string(k) == "normal" ? s.normal_strength : s.shear_strength) = lua_tonumber(L, -1);
      lua_pop(L, 1);
    }
    lua_pushnil(L);
    while (lua_next(L, -2) != 0) {
      const std::string key = lua_type(L, -2) == LUA_TSTRING ? lua_tostring(L, -2) : "?";
      lua_pop(L, 1);
      if (key != "normal" && key != "shear") fail(std::string(call) + ": strength has no field '" + key + "' (fields: normal, shear)");
    }
  } else if (!lua_isnil(L, -1)) {
    fail(std::string(call) + ": strength must be { normal = , shear = } (got " + describe(L, -1) + ")");
  }
  lua_pop(L, 1);
  return s;
}

void push_bond(lua_State* L, int world_idx, World* w, std::int64_t id) { push_child(L, kBondMT, world_idx, LBond{w, id}); }

int w_bond(lua_State* L) {
  LWorld* lw = check_world(L, 1);
  check_opts(L, 2, spec_of("bond"));
  lua_getfield(L, 2, "a");
  LBall* ba = check_ball(L, -1);
  if (ba->w != lw->w) fail("bond: ball a belongs to another world");
  const Handle a = ba->h;
  lua_getfield(L, 2, "b");
  LBall* bb = check_ball(L, -1);
  if (bb->w != lw->w) fail("bond: ball b belongs to another world");
  const Handle b = bb->h;
  lua_pop(L, 2);
  const BondSpec s = bond_spec(L, 2, "bond");
  push_bond(L, 1, lw->w, lw->w->add_bond(a, b, s));
  return 1;
}

int w_bond_all(lua_State* L) {
  LWorld* lw = check_world(L, 1);
  check_opts(L, 2, spec_of("bond_all"));
  const BondSpec s = bond_spec(L, 2, "bond_all");
  std::vector<Handle> group;
  lua_getfield(L, 2, "balls");
  const bool has_group = !lua_isnil(L, -1);
  if (has_group) {
    if (lua_type(L, -1) != LUA_TTABLE) fail("bond_all: balls must be a group or a list of balls (got " + describe(L, -1) + ")");
    for (lua_Integer k = 1; k <= static_cast<lua_Integer>(lua_rawlen(L, -1)); ++k) {
      lua_rawgeti(L, -1, k);
      {
        LBall* gb = check_ball(L, -1);
        if (gb->w != lw->w) fail("bond_all: a ball of balls belongs to another world");
        group.push_back(gb->h);
      }
      lua_pop(L, 1);
    }
  }
  lua_pop(L, 1);
  lua_pushinteger(L, static_cast<lua_Integer>(lw->w->bond_all(s, has_group ? &group : nullptr)));
  return 1;
}

int w_bond_breaks(lua_State* L) {
  LWorld* lw = check_world(L, 1);
  const auto& log = lw->w->bond_breaks();
  lua_createtable(L, static_cast<int>(log.size()), 0);
  for (std::size_t k = 0; k < log.size(); ++k) {
    const BondBreak& e = log[k];
    lua_createtable(L, 0, 9);
    auto set = [&](const char* name, double v) {
      lua_pushnumber(L, v);
      lua_setfield(L, -2, name);
    };
    auto seti = [&](const char* name, std::int64_t v) {
      lua_pushinteger(L, static_cast<lua_Integer>(v));
      lua_setfield(L, -2, name);
    };
    seti("step", e.step);
    set("time", e.time);
    seti("bond", e.bond);
    seti("a", e.id_a);
    seti("b", e.id_b);
    lua_pushstring(L, e.tension ? "tension" : "shear");
    lua_setfield(L, -2, "cause");
    set("sigma", e.sigma);
    set("tau", e.tau);
    set("energy", e.energy);
    lua_rawseti(L, -2, static_cast<lua_Integer>(k + 1));
  }
  return 1;
}

int bond_index(lua_State* L) {
  auto* h = static_cast<LBond*>(luaL_testudata(L, 1, kBondMT));
  if (!h) fail("expected a bond");
  const std::string k = lua_tostring(L, 2) ? lua_tostring(L, 2) : "?";
  const Bond* b = h->w->find_bond(h->id);
  if (k == "id") {
    lua_pushinteger(L, static_cast<lua_Integer>(h->id));
    return 1;
  }
  if (k == "intact") {
    lua_pushboolean(L, b != nullptr);
    return 1;
  }
  if (!b) {
    for (const BondBreak& e : h->w->bond_breaks())
      if (e.bond == h->id) fail(strf("bond %lld broke at step %lld (%s)", static_cast<long long>(h->id), static_cast<long long>(e.step), e.tension ? "tension" : "shear"));
    fail(strf("bond %lld was removed with one of its balls", static_cast<long long>(h->id)));
  }
  if (k == "a" || k == "b") {
    lua_getiuservalue(L, 1, 1);
    push_ball(L, -1, h->w, k == "a" ? Handle{b->slot_a, b->gen_a} : Handle{b->slot_b, b->gen_b});
  } else if (k == "kind") lua_pushstring(L, b->kind == BondKind::parallel ? "parallel" : "contact");
  else if (k == "kn") lua_pushnumber(L, b->kn);
  else if (k == "ks") lua_pushnumber(L, b->ks);
  else if (k == "radius") lua_pushnumber(L, b->R);
  else if (k == "normal_force") lua_pushnumber(L, b->fn);
  else if (k == "shear_force") push_vec(L, b->fs);
  else if (k == "twist") lua_pushnumber(L, b->mt);
  else if (k == "bending") push_vec(L, b->mb);
  else if (k == "sigma") lua_pushnumber(L, b->sigma);
  else if (k == "tau") lua_pushnumber(L, b->tau);
  else if (k == "strain") lua_pushnumber(L, b->strain());
  else
    fail("bond has no field '" + k +
         "' (fields: id, intact, a, b, kind, kn, ks, radius, normal_force, shear_force, twist, bending, sigma, tau, strain)");
  return 1;
}

// ---------------------------------------------------------------- group

int group_count(lua_State* L) {
  lua_pushinteger(L, static_cast<lua_Integer>(lua_rawlen(L, 1)));
  return 1;
}

// the live balls of a group (deleted ones are skipped), with their world
std::vector<LBall*> group_balls(lua_State* L, int idx, const char* what) {
  if (lua_type(L, idx) != LUA_TTABLE) fail(std::string(what) + ": expected a group (got " + describe(L, idx) + ")");
  std::vector<LBall*> out;
  const auto n = static_cast<lua_Integer>(lua_rawlen(L, idx));
  for (lua_Integer i = 1; i <= n; ++i) {
    lua_rawgeti(L, idx, i);
    auto* b = static_cast<LBall*>(luaL_testudata(L, -1, kBallMT));
    lua_pop(L, 1);
    if (!b) fail(strf("%s: group element %lld is not a ball", what, static_cast<long long>(i)));
    if (b->w->alive(b->h)) out.push_back(b);
  }
  return out;
}

int group_mass(lua_State* L) {
  double m = 0;
  for (LBall* b : group_balls(L, 1, "group:mass")) m += b->w->mass_share(b->w->row(b->h));
  lua_pushnumber(L, m);
  return 1;
}

// refuse a group that holds clump members before anything changes
void no_members(const std::vector<LBall*>& balls, const char* what) {
  for (LBall* b : balls) {
    const std::size_t r = b->w->row(b->h);
    if (b->w->balls().owner[r] >= 0)
      fail(strf("%s: ball %lld of the group is a member of clump %d (filter with w:balls{ clumped = false }); nothing was changed", what,
                static_cast<long long>(b->w->balls().id[r]), b->w->balls().owner[r] + 1));
  }
}

int group_delete(lua_State* L) {
  const auto balls = group_balls(L, 1, "group:delete");
  no_members(balls, "group:delete");
  for (LBall* b : balls) b->w->delete_ball(b->h);
  return 0;
}

int group_set_material(lua_State* L) {
  const auto balls = group_balls(L, 1, "group:set_material");
  if (balls.empty()) return 0;
  World& w = *balls.front()->w;
  const std::int32_t m = to_material(L, 2, w, "group:set_material");
  if (m == 0) fail("group:set_material: material 'rigid' is for walls");
  no_members(balls, "group:set_material");
  for (LBall* b : balls) w.set_ball_material(b->h, m);
  return 0;
}

int l_help(lua_State* L) {
  const char* topic = lua_tostring(L, 1);
  lua_pushstring(L, help_text(topic ? topic : "").c_str());
  return 1;
}

void make_meta(lua_State* L, const char* name, std::initializer_list<luaL_Reg> meta, std::initializer_list<luaL_Reg> methods) {
  luaL_newmetatable(L, name);
  for (const luaL_Reg& r : meta) {
    lua_pushcfunction(L, r.func);
    lua_setfield(L, -2, r.name);
  }
  lua_newtable(L);
  for (const luaL_Reg& r : methods) {
    lua_pushcfunction(L, r.func);
    lua_setfield(L, -2, r.name);
  }
  lua_setfield(L, -2, "methods");
  lua_pop(L, 1);
}

}  // namespace

void open_scree(lua_State* L, RunContext* ctx) {
  g_ctx = ctx;
  make_meta(L, kWorldMT, {{"__index", guarded<world_index>}, {"__newindex", guarded<world_newindex>}, {"__gc", world_gc}},
            {{"material", guarded<w_material>},
             {"contact", guarded<w_contact>},
             {"ball", guarded<w_ball>},
             {"generate", guarded<w_generate>},
             {"plane", guarded<w_plane>},
             {"box", guarded<w_box>},
             {"mesh", guarded<w_mesh>},
             {"body", guarded<w_body>},
             {"cable", guarded<w_cable>},
             {"measure", guarded<w_measure>},
             {"clump_template", guarded<w_clump_template>},
             {"clump", guarded<w_clump>},
             {"clumps", guarded<w_clumps>},
             {"meshes", guarded<w_meshes>},
             {"rock_shapes", guarded<w_rock_shapes>},
             {"checkpoint", guarded<w_checkpoint>},
             {"bond", guarded<w_bond>},
             {"bond_all", guarded<w_bond_all>},
             {"bond_breaks", guarded<w_bond_breaks>},
             {"run", guarded<w_run>},
             {"solve", guarded<w_solve>},
             {"every", guarded<w_every>},
             {"delete", guarded<w_delete>},
             {"balls", guarded<w_balls>},
             {"energy", guarded<w_energy>},
             {"critical_dt", guarded<w_critical_dt>},
             {"unbalanced", guarded<w_unbalanced>},
             {"summary", guarded<w_summary>},
             {"timers", guarded<w_timers>},
             {"series", guarded<w_series>},
             {"frame", guarded<w_frame>},
             {"snapshot", guarded<w_snapshot>},
             {"plot", guarded<w_plot>}});
  make_meta(L, kBallMT, {{"__index", guarded<ball_index>}, {"__newindex", guarded<ball_newindex>}, {"__tostring", guarded<ball_tostring>}, {"__eq", ball_eq}}, {});
  make_meta(L, kMatMT, {{"__index", guarded<mat_index>}, {"__newindex", guarded<mat_newindex>}}, {});
  make_meta(L, kWallMT, {{"__index", guarded<wall_index>}, {"__newindex", guarded<wall_newindex>}}, {});
  make_meta(L, kMeshMT, {{"__index", guarded<mesh_index>}, {"__newindex", guarded<mesh_newindex>}}, {});
  make_meta(L, kBodyMT, {{"__index", guarded<body_index>}, {"__newindex", guarded<body_newindex>}}, {});
  make_meta(L, kCableMT, {{"__index", guarded<cable_index>}, {"__newindex", guarded<cable_newindex>}}, {});
  make_meta(L, kMeasureMT, {{"__index", guarded<measure_index>}}, {});
  make_meta(L, kTemplateMT, {{"__index", guarded<template_index>}}, {});
  make_meta(L, kClumpMT, {{"__index", guarded<clump_index>}, {"__newindex", guarded<clump_newindex>}}, {});
  make_meta(L, kBondMT, {{"__index", guarded<bond_index>}}, {});
  make_meta(L, kVecMT,
            {{"__index", guarded<vec_index>},
             {"__add", guarded<vec_add>},
             {"__sub", guarded<vec_sub>},
             {"__mul", guarded<vec_mul>},
             {"__div", guarded<vec_div>},
             {"__unm", guarded<vec_unm>},
             {"__eq", guarded<vec_eq>},
             {"__len", vec_len},
             {"__tostring", guarded<vec_tostring>}},
            {{"norm", guarded<vec_norm>}, {"dot", guarded<vec_dot>}, {"cross", guarded<vec_cross>}, {"unit", guarded<vec_unit>}});
  make_meta(L, kSeriesMT, {}, {{"row", guarded<series_row>}});
  luaL_getmetatable(L, kSeriesMT);
  lua_getfield(L, -1, "methods");
  lua_setfield(L, -2, "__index");
  lua_pop(L, 1);
  make_meta(L, kGroupMT, {}, {{"count", group_count}, {"mass", guarded<group_mass>}, {"delete", guarded<group_delete>},
                              {"set_material", guarded<group_set_material>}});
  luaL_getmetatable(L, kGroupMT);
  lua_getfield(L, -1, "methods");
  lua_setfield(L, -2, "__index");
  lua_pop(L, 1);

  lua_newtable(L);
  lua_pushcfunction(L, guarded<l_world>);
  lua_setfield(L, -2, "world");
  lua_pushcfunction(L, guarded<l_vec3>);
  lua_setfield(L, -2, "vec3");
  lua_pushcfunction(L, guarded<l_restore>);
  lua_setfield(L, -2, "restore");
  lua_pushcfunction(L, l_clock);
  lua_setfield(L, -2, "clock");
  lua_pushcfunction(L, guarded<l_help>);
  lua_setfield(L, -2, "help");
  lua_pushcfunction(L, guarded<l_plot>);
  lua_setfield(L, -2, "plot");
  lua_pushstring(L, SCREE_VERSION);
  lua_setfield(L, -2, "version");
  lua_newtable(L);
  if (ctx) {
    for (const auto& [k, v] : ctx->args) {
      char* end = nullptr;
      const double d = std::strtod(v.c_str(), &end);
      if (!v.empty() && end && *end == '\0') {
        if (std::floor(d) == d && std::abs(d) < 9e15) lua_pushinteger(L, static_cast<lua_Integer>(d));
        else lua_pushnumber(L, d);
      } else if (v == "true" || v == "false") {
        lua_pushboolean(L, v == "true");
      } else {
        lua_pushstring(L, v.c_str());
      }
      lua_setfield(L, -2, k.c_str());
    }
  }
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
}

}  // namespace scree::lua
