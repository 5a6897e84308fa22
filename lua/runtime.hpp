#pragma once
// What every wrap_*.cpp shares: errors raised as Lua errors (guarded<>), the userdata types and
// their checks, vectors, option tables against the schema, and metatable registration.
#include <cstdint>
#include <cstdio>
#include <initializer_list>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/core/error.hpp"
#include "engine/query/select.hpp"
#include "engine/world.hpp"
#include "lua/binding.hpp"
#include "lua/schema.hpp"

namespace scree::lua {

// ---------------------------------------------------------------- errors

/// An error whose message already starts with `file:line:` (from a callback).
struct LocatedError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// The message being raised, copied out of the catch block so that no C++ object is alive
/// when lua_error longjmps.
extern thread_local char g_errbuf[4096];
/// Raise g_errbuf as a Lua error, prefixed with the script position unless it is `located`.
int raise_errbuf(lua_State* L, bool located);

/// A limit of the run was reached inside a call (LimitReached): the run ends cleanly, naming
/// the script line (lua/guards.cpp); without a run, an ordinary Lua error.
[[noreturn]] void stop_limit(lua_State* L, const char* why);

/// A C function whose C++ exceptions become Lua errors naming the script line.
template <int (*F)(lua_State*)>
int guarded(lua_State* L) {
  bool located = false, limit = false;
  try {
    return F(L);
  } catch (const LimitReached& e) {
    std::snprintf(g_errbuf, sizeof g_errbuf, "%s", e.what());
    limit = true;
  } catch (const LocatedError& e) {
    std::snprintf(g_errbuf, sizeof g_errbuf, "%s", e.what());
    located = true;
  } catch (const std::exception& e) {
    std::snprintf(g_errbuf, sizeof g_errbuf, "%s", e.what());
  }
  if (limit) stop_limit(L, g_errbuf);
  return raise_errbuf(L, located);
}

[[noreturn]] void fail(const std::string& msg);
/// A number as messages print it (%.6g).
std::string fmt_num(double v);
/// The value at idx as a message names it: 0.01, "sand", nil, true, table.
std::string describe(lua_State* L, int idx);

// ---------------------------------------------------------------- userdata types

constexpr const char* kWorldMT = "scree.World";
constexpr const char* kBallMT = "scree.Ball";
constexpr const char* kMatMT = "scree.Material";
constexpr const char* kPlaneMT = "scree.Plane";
constexpr const char* kVecMT = "scree.vec3";
constexpr const char* kSeriesMT = "scree.Series";
constexpr const char* kGroupMT = "scree.Group";
constexpr const char* kMeshMT = "scree.Mesh";
constexpr const char* kBodyMT = "scree.Body";
constexpr const char* kCableMT = "scree.Cable";
constexpr const char* kMeasureMT = "scree.Measure";
constexpr const char* kBodyWallMT = "scree.BodyContact";
constexpr const char* kTemplateMT = "scree.ClumpTemplate";
constexpr const char* kClumpMT = "scree.Clump";
constexpr const char* kBondMT = "scree.Bond";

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
struct LPlane {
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
struct LBodyWall {
  World* w;
  std::size_t idx;
};
struct LBond {
  World* w;
  std::int64_t id;
};

/// The run of this process (set by open_scree; null in a bare Lua state).
extern RunContext* g_ctx;

LWorld* check_world(lua_State* L, int idx);

/// Push a userdata of type T that refers to an object of the world at world_idx.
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

LBall* check_ball(lua_State* L, int idx);
void push_ball(lua_State* L, int world_idx, World* w, Handle h);
/// A group: a sequence of ball handles with the group methods.
void push_group(lua_State* L, int world_idx, World* w, const std::vector<Handle>& hs);
/// A list of clump handles.
void push_clumps(lua_State* L, int world_idx, World* w, const std::vector<std::size_t>& ks);
LMesh* check_mesh(lua_State* L, int idx, const std::string& what);
LBody* check_body(lua_State* L, int idx, const std::string& what);

// ---------------------------------------------------------------- values

void push_vec(lua_State* L, const Vec3& v);
/// A vec3, {x, y, z} or { x =, y =, z = } at idx; false if it is none of them.
bool to_vec(lua_State* L, int idx, Vec3& out);
/// A finite vector at idx, or an error naming `what`.
Vec3 check_vec(lua_State* L, int idx, const std::string& what);
/// A material handle or name at idx, as an index of w's table.
std::int32_t to_material(lua_State* L, int idx, World& w, const std::string& what);
Quat check_quat(lua_State* L, int idx, const std::string& what);
void push_quat(lua_State* L, const Quat& q);
Mat3 check_mat3(lua_State* L, int idx, const std::string& what);
void push_mat3(lua_State* L, const Mat3& m);

/// Call f(index) for each element of the list at idx, or once for a single value there; not for nil.
template <class F>
void each_value(lua_State* L, int idx, F&& f) {
  idx = lua_absindex(L, idx);
  if (lua_type(L, idx) == LUA_TTABLE) {
    for (lua_Integer i = 1; i <= static_cast<lua_Integer>(lua_rawlen(L, idx)); ++i) {
      lua_rawgeti(L, idx, i);
      f(lua_gettop(L));
      lua_pop(L, 1);
    }
  } else if (!lua_isnil(L, idx)) {
    f(idx);
  }
}

// ---------------------------------------------------------------- option tables

/// Check an option table against its schema: unknown keys, types, ranges, required keys.
void check_opts(lua_State* L, int idx, const CallSpec& spec);
const CallSpec& spec_of(const char* name);
/// Check one number against the range of option `key` of `spec` (a field written outside an
/// option table, such as w.safety = x): fails with "`what` must be RULE (got V)".
void check_value(const CallSpec& spec, std::string_view key, double v, const std::string& what);
/// Unknown keys of a nested option table (camera, cut, color) are errors naming the accepted ones.
void check_keys(lua_State* L, int idx, const std::string& what, std::initializer_list<const char*> keys);
bool has(lua_State* L, int idx, const char* key);
double opt_num(lua_State* L, int idx, const char* key, double def);
std::string opt_str(lua_State* L, int idx, const char* key, const std::string& def);
Vec3 opt_vec(lua_State* L, int idx, const char* key, const Vec3& def, const std::string& call);
std::int32_t opt_mat(lua_State* L, int idx, const char* key, World& w, std::int32_t def, const std::string& call);
/// The filters w:balls and w:clumps share: region = { min, max } and a template by name (-1: none given).
std::optional<Region> opt_region(lua_State* L, int idx, const std::string& what);
std::int32_t opt_template(lua_State* L, int idx, const World& w, const std::string& what);

// ---------------------------------------------------------------- registration

/// Create metatable `name` with the metamethods `meta` and a table `methods` (found by __index).
void make_meta(lua_State* L, const char* name, std::initializer_list<luaL_Reg> meta, std::initializer_list<luaL_Reg> methods);
/// Add functions to the methods of metatable `name` (each domain adds its w:... calls to the world's).
void add_methods(lua_State* L, const char* name, std::initializer_list<luaL_Reg> methods);
/// Set functions in the table at `lib` (the scree table).
void add_functions(lua_State* L, int lib, std::initializer_list<luaL_Reg> fns);

/// The material and pair tables into the run file, when there is one.
void write_tables_meta(World& w, RunContext* ctx);

}  // namespace scree::lua
