// w:plane, w:box and the plane's fields (the engine's Plane).
#include "lua/wrap.hpp"

#include "engine/edit/edit.hpp"
#include "lua/runtime.hpp"

namespace scree::lua {

namespace {

int w_plane(lua_State* L) {
  LWorld* lw = check_world(L, 1);
  check_opts(L, 2, spec_of("plane"));
  const Vec3 pt = opt_vec(L, 2, "point", Vec3::Zero(), "plane");
  const Vec3 n = opt_vec(L, 2, "normal", Vec3::UnitZ(), "plane");
  if (n.norm() == 0) fail("plane: normal must not be the zero vector");
  const std::int32_t m = opt_mat(L, 2, "material", *lw->w, 0, "plane");
  const Vec3 v = opt_vec(L, 2, "vel", Vec3::Zero(), "plane");
  const std::size_t idx = lw->w->add_plane(pt, n, m, v);
  push_child(L, kPlaneMT, 1, LPlane{lw->w, idx});
  return 1;
}

int w_box(lua_State* L) {
  LWorld* lw = check_world(L, 1);
  check_opts(L, 2, spec_of("box"));
  BoxSpec s;
  s.lo = opt_vec(L, 2, "min", Vec3::Zero(), "box");
  s.hi = opt_vec(L, 2, "max", Vec3::Zero(), "box");
  if (!((s.hi - s.lo).array() > 0).all()) fail("box: max must exceed min on every axis");
  s.material = opt_mat(L, 2, "material", *lw->w, 0, "box");
  lua_getfield(L, 2, "open");
  each_value(L, -1, [&](int idx) {
    if (lua_type(L, idx) != LUA_TSTRING) fail("box: open must name faces: top, bottom, x-, x+, y-, y+ (got " + describe(L, idx) + ")");
    std::string f = lua_tostring(L, idx);
    if (f == "top") f = "z+";
    if (f == "bottom") f = "z-";
    for (std::size_t k = 0; k < kBoxFaces.size(); ++k)
      if (f == kBoxFaces[k]) {
        s.open[k] = true;
        return;
      }
    fail("box: unknown face '" + f + "' (accepted: top, bottom, x-, x+, y-, y+)");
  });
  lua_pop(L, 1);
  const std::vector<std::size_t> planes = add_box(*lw->w, s);
  lua_createtable(L, static_cast<int>(planes.size()), 0);
  for (std::size_t k = 0; k < planes.size(); ++k) {
    push_child(L, kPlaneMT, 1, LPlane{lw->w, planes[k]});
    lua_rawseti(L, -2, static_cast<lua_Integer>(k + 1));
  }
  return 1;
}

int w_planes(lua_State* L) {
  LWorld* lw = check_world(L, 1);
  lua_createtable(L, static_cast<int>(lw->w->planes().size()), 0);
  for (std::size_t k = 0; k < lw->w->planes().size(); ++k) {
    push_child(L, kPlaneMT, 1, LPlane{lw->w, k});
    lua_rawseti(L, -2, static_cast<lua_Integer>(k + 1));
  }
  return 1;
}

int plane_index(lua_State* L) {
  auto* w = static_cast<LPlane*>(luaL_testudata(L, 1, kPlaneMT));
  if (!w) fail("expected a plane");
  const Plane& p = w->w->planes()[w->idx];
  const std::string k = lua_tostring(L, 2) ? lua_tostring(L, 2) : "?";
  if (k == "point")
    push_vec(L, p.point);
  else if (k == "normal")
    push_vec(L, p.normal);
  else if (k == "vel")
    push_vec(L, p.vel);
  else if (k == "force")
    push_vec(L, p.force);
  else if (k == "id")
    lua_pushinteger(L, p.id);
  else
    fail("plane has no field '" + k + "' (fields: point, normal, vel, force, id)");
  return 1;
}

int plane_newindex(lua_State* L) {
  auto* w = static_cast<LPlane*>(luaL_testudata(L, 1, kPlaneMT));
  if (!w) fail("expected a plane");
  const std::string k = lua_tostring(L, 2) ? lua_tostring(L, 2) : "?";
  if (k != "vel") fail("plane field '" + k + "' cannot be set (settable: vel)");
  w->w->planes()[w->idx].vel = check_vec(L, 3, "plane.vel");
  return 0;
}

}  // namespace

void open_plane(lua_State* L, int) {
  make_meta(L, kPlaneMT, {{"__index", guarded<plane_index>}, {"__newindex", guarded<plane_newindex>}}, {});
  add_methods(L, kWorldMT, {{"plane", guarded<w_plane>}, {"planes", guarded<w_planes>}, {"box", guarded<w_box>}});
}

}  // namespace scree::lua
