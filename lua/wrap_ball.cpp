// w:ball, the ball's fields, w:balls and groups, w:delete.
#include "lua/wrap.hpp"

#include <string_view>
#include <type_traits>

#include "engine/core/log.hpp"
#include "engine/edit/edit.hpp"
#include "lua/runtime.hpp"

namespace scree::lua {

namespace {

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

// refuse a group that holds clump members before anything changes
void no_members(const std::vector<LBall*>& balls, const char* what) {
  for (LBall* b : balls) {
    const std::size_t r = b->w->row(b->h);
    if (b->w->balls().owner[r] >= 0)
      fail(strf("%s: ball %lld of the group is a member of clump %d (filter with w:balls{ clumped = false }); nothing was changed", what,
                static_cast<long long>(b->w->balls().id[r]), b->w->balls().owner[r] + 1));
  }
}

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

int w_balls(lua_State* L) {
  LWorld* lw = check_world(L, 1);
  BallFilter f;
  if (!lua_isnoneornil(L, 2)) {
    check_opts(L, 2, spec_of("balls"));
    f.region = opt_region(L, 2, "balls");
    if (has(L, 2, "sphere")) {
      lua_getfield(L, 2, "sphere");
      if (lua_type(L, -1) != LUA_TTABLE || !has(L, -1, "center") || !has(L, -1, "radius")) fail("balls: sphere needs center and radius");
      f.centre = opt_vec(L, -1, "center", Vec3::Zero(), "balls: sphere");
      f.radius = opt_num(L, -1, "radius", 0);
      lua_pop(L, 1);
    }
    f.material = opt_mat(L, 2, "material", *lw->w, -1, "balls");
    f.tmpl = opt_template(L, 2, *lw->w, "balls");
    if (has(L, 2, "clumped")) {
      lua_getfield(L, 2, "clumped");
      f.clumped = lua_toboolean(L, -1) != 0;
      lua_pop(L, 1);
    }
  }
  push_group(L, 1, lw->w, select_balls(*lw->w, f));
  return 1;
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
  if (((flags)&kFieldLuaRead) && key == #name) {        \
    push_field(L, bs.name[r]);                          \
    return 1;                                           \
  }
  SCREE_BALL_FIELDS(SCREE_READ)
#undef SCREE_READ
  std::string known;
  for (const FieldInfo& f : ball_fields())
    if (f.flags & kFieldLuaRead) known += (known.empty() ? "" : ", ") + std::string(f.name);
  fail("ball has no field '" + key + "' (fields: " + known + ", alive)");
}

// the Vec3 state fields write straight into their row; any other type is refused at compile time below
template <class T>
bool write_vec_field(lua_State* L, std::vector<T>& v, std::size_t r, const std::string& what) {
  if constexpr (std::is_same_v<T, Vec3>) {
    v[r] = check_vec(L, 3, what);
    return true;
  } else {
    return false;
  }
}

int ball_newindex(lua_State* L) {
  LBall* b = check_ball(L, 1);
  const std::string key = lua_tostring(L, 2) ? lua_tostring(L, 2) : "?";
  check_free_ball(*b->w, b->h);
  if (key == "radius") {
    if (lua_type(L, 3) != LUA_TNUMBER || !(lua_tonumber(L, 3) > 0)) fail("ball.radius must be a number > 0 (got " + describe(L, 3) + ")");
    check_value(spec_of("ball"), "radius", lua_tonumber(L, 3), "ball.radius");
    set_ball_radius(*b->w, b->h, lua_tonumber(L, 3));
    return 0;
  }
  if (key == "pos") check_position("ball.pos", check_vec(L, 3, "ball.pos"));
  // the fields flagged Lua-write are the settable ones
  const std::size_t r = b->w->row(b->h);
  Balls& bs = b->w->balls();
#define SCREE_WRITE(name, type, comps, unit, flags, doc)                                                        \
  static_assert(!((flags)&kFieldLuaWrite) || std::is_same_v<type, Vec3> || std::string_view(#name) == "radius", \
                "a Lua-writable ball field is a Vec3 state or has a setter of its own");                        \
  if (((flags)&kFieldLuaWrite) && key == #name && write_vec_field(L, bs.name, r, "ball." + key)) {              \
    b->w->touch_balls(key == "pos");                                                                            \
    return 0;                                                                                                   \
  }
  SCREE_BALL_FIELDS(SCREE_WRITE)
#undef SCREE_WRITE
  std::string settable;
  for (const FieldInfo& f : ball_fields())
    if (f.flags & kFieldLuaWrite) settable += (settable.empty() ? "" : ", ") + std::string(f.name);
  fail("ball field '" + key + "' cannot be set (settable: " + settable + ")");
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

int group_count(lua_State* L) {
  lua_pushinteger(L, static_cast<lua_Integer>(lua_rawlen(L, 1)));
  return 1;
}

int group_mass(lua_State* L) {
  double m = 0;
  for (LBall* b : group_balls(L, 1, "group:mass")) m += b->w->mass_share(b->w->row(b->h));
  lua_pushnumber(L, m);
  return 1;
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

}  // namespace

void open_ball(lua_State* L, int) {
  make_meta(L, kBallMT,
            {{"__index", guarded<ball_index>}, {"__newindex", guarded<ball_newindex>}, {"__tostring", guarded<ball_tostring>}, {"__eq", ball_eq}},
            {});
  make_meta(
      L, kGroupMT, {},
      {{"count", group_count}, {"mass", guarded<group_mass>}, {"delete", guarded<group_delete>}, {"set_material", guarded<group_set_material>}});
  luaL_getmetatable(L, kGroupMT);
  lua_getfield(L, -1, "methods");
  lua_setfield(L, -2, "__index");
  lua_pop(L, 1);
  add_methods(L, kWorldMT, {{"ball", guarded<w_ball>}, {"balls", guarded<w_balls>}, {"delete", guarded<w_delete>}});
}

}  // namespace scree::lua
