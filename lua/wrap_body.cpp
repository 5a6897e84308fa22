// w:mesh, w:meshes, w:body, w:cable, w:measure and their fields.
#include "lua/wrap.hpp"

#include <array>
#include <cmath>
#include <filesystem>
#include <memory>

#include "engine/core/log.hpp"
#include "engine/geometry/mesh.hpp"
#include "engine/query/summary.hpp"
#include "lua/runtime.hpp"
#include "lua/sandbox.hpp"

namespace scree::lua {

namespace {

// triangles = { {a, b, c}, ... }, times scale
TriangleSoup lua_triangles(lua_State* L, double scale) {
  TriangleSoup soup;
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
  return soup;
}

// file = "name.stl": relative names are relative to the script's folder, then to the working directory
TriangleSoup stl_file(lua_State* L, double scale, std::string& name) {
  std::string path = opt_str(L, 2, "file", "");
  if (g_ctx && !path.empty() && path[0] != '/') {
    const std::filesystem::path near = std::filesystem::path(g_ctx->script_path).parent_path() / path;
    if (std::filesystem::exists(near)) path = near.string();
  }
  check_read(path, "mesh: file");
  TriangleSoup soup = read_stl(path, scale);
  name = std::filesystem::path(path).filename().string();
  return soup;
}

// what welding the triangles dropped or found wrong
void log_mesh_repairs(const TriMesh& mesh, const std::string& name) {
  if (mesh.dropped_degenerate > 0)
    log_line(LogLevel::info, strf("mesh '%s': dropped %zu degenerate triangles", name.c_str(), mesh.dropped_degenerate));
  if (mesh.nonmanifold_edges > 0)
    log_line(LogLevel::warn, strf("mesh '%s': %zu non-manifold edges (shared by more than two triangles)", name.c_str(), mesh.nonmanifold_edges));
  if (mesh.inconsistent_edges > 0)
    log_line(LogLevel::warn,
             strf("mesh '%s': %zu edges where neighbouring triangles disagree on orientation", name.c_str(), mesh.inconsistent_edges));
}

int w_mesh(lua_State* L) {
  LWorld* lw = check_world(L, 1);
  check_opts(L, 2, spec_of("mesh"));
  const bool file = has(L, 2, "file"), tris = has(L, 2, "triangles");
  if (file == tris) fail("mesh: give file = \"name.stl\" or triangles = { {a, b, c}, ... } (one of them)");
  const double scale = opt_num(L, 2, "scale", 1.0);
  MeshSpec s;
  const TriangleSoup soup = file ? stl_file(L, scale, s.name) : lua_triangles(L, scale);
  auto mesh = std::make_shared<TriMesh>(make_mesh(soup));
  log_mesh_repairs(*mesh, s.name);
  s.mesh = mesh;
  s.material = opt_mat(L, 2, "material", *lw->w, 0, "mesh");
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
  push_child(L, kMeshMT, 1, LMesh{lw->w, lw->w->add_mesh(s)});
  return 1;
}

// the handles of every object of one kind, in creation order: { handle, ... }
template <class Handle>
int push_all(lua_State* L, const char* meta, std::size_t n) {
  LWorld* lw = check_world(L, 1);
  lua_createtable(L, static_cast<int>(n), 0);
  for (std::size_t k = 0; k < n; ++k) {
    push_child(L, meta, 1, Handle{lw->w, k});
    lua_rawseti(L, -2, static_cast<lua_Integer>(k + 1));
  }
  return 1;
}
int w_meshes(lua_State* L) { return push_all<LMesh>(L, kMeshMT, check_world(L, 1)->w->meshes().size()); }

int mesh_index(lua_State* L) {
  LMesh* h = check_mesh(L, 1, "mesh");
  const MeshWall& m = h->w->meshes()[h->idx];
  const std::string k = lua_tostring(L, 2) ? lua_tostring(L, 2) : "?";
  if (k == "id")
    lua_pushinteger(L, m.id);
  else if (k == "triangles")
    lua_pushinteger(L, static_cast<lua_Integer>(m.mesh->tris.size()));
  else if (k == "vertices")
    lua_pushinteger(L, static_cast<lua_Integer>(m.mesh->verts.size()));
  else if (k == "dropped")
    lua_pushinteger(L, static_cast<lua_Integer>(m.mesh->dropped_degenerate));
  else if (k == "open_edges")
    lua_pushinteger(L, static_cast<lua_Integer>(m.mesh->open_edges));
  else if (k == "nonmanifold_edges")
    lua_pushinteger(L, static_cast<lua_Integer>(m.mesh->nonmanifold_edges));
  else if (k == "closed")
    lua_pushboolean(L, m.mesh->closed());
  else if (k == "pos")
    push_vec(L, m.to_world(Vec3::Zero()));
  else if (k == "orientation")
    push_quat(L, Quat(m.rot).normalized());
  else if (k == "vel")
    push_vec(L, m.vel);
  else if (k == "spin")
    push_vec(L, m.spin);
  else if (k == "force")
    push_vec(L, m.force);
  else if (k == "torque")
    push_vec(L, m.torque);
  else if (k == "lo")
    push_vec(L, m.mesh->lo);
  else if (k == "hi")
    push_vec(L, m.mesh->hi);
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
  if (k == "vel")
    m.vel = check_vec(L, 3, "mesh.vel");
  else if (k == "spin")
    m.spin = check_vec(L, 3, "mesh.spin");
  else if (k == "pos")
    m.pivot = check_vec(L, 3, "mesh.pos") + m.rot * m.pivot_local;  // a jump: contacts re-found at the next step
  else
    fail("mesh field '" + k + "' cannot be set (settable: pos, vel, spin)");
  h->w->touch_bodies();
  return 0;
}

// walls = a mesh or a list of meshes of this world
void body_walls(lua_State* L, const World* w, BodySpec& s) {
  lua_getfield(L, 2, "walls");
  if (!lua_isnil(L, -1)) {
    if (luaL_testudata(L, -1, kMeshMT)) {
      LMesh* m = check_mesh(L, -1, "body: walls");
      if (m->w != w) fail("body: the mesh belongs to another world");
      s.walls.push_back(static_cast<std::int32_t>(m->idx));
    } else {
      if (lua_type(L, -1) != LUA_TTABLE) fail("body: walls must be a mesh or a list of meshes (got " + describe(L, -1) + ")");
      for (lua_Integer i = 1; i <= static_cast<lua_Integer>(lua_rawlen(L, -1)); ++i) {
        lua_rawgeti(L, -1, i);
        LMesh* m = check_mesh(L, -1, strf("body: walls[%lld]", static_cast<long long>(i)));
        if (m->w != w) fail("body: the mesh belongs to another world");
        s.walls.push_back(static_cast<std::int32_t>(m->idx));
        lua_pop(L, 1);
      }
    }
  }
  lua_pop(L, 1);
}

// lock = a degree of freedom or a list of them
void body_locks(lua_State* L, Locks& locks) {
  const char* names[6] = {"x", "y", "z", "roll", "pitch", "yaw"};
  lua_getfield(L, 2, "lock");
  each_value(L, -1, [&](int idx) {
    const std::string v = lua_type(L, idx) == LUA_TSTRING ? lua_tostring(L, idx) : "";
    for (int k = 0; k < 6; ++k)
      if (v == names[k]) {
        (k < 3 ? locks.move : locks.turn)[static_cast<std::size_t>(k % 3)] = true;
        return;
      }
    fail("body: lock names degrees of freedom: x, y, z (translation), roll, pitch, yaw (rotation about world x, y, z) (got " + describe(L, idx) +
         ")");
  });
  lua_pop(L, 1);
}

int w_body(lua_State* L) {
  LWorld* lw = check_world(L, 1);
  check_opts(L, 2, spec_of("body"));
  BodySpec s;
  body_walls(L, lw->w, s);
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
  body_locks(L, s.locks);
  push_child(L, kBodyMT, 1, LBody{lw->w, lw->w->add_body(s)});
  return 1;
}

int body_index(lua_State* L) {
  LBody* h = check_body(L, 1, "body");
  const Body& b = h->w->bodies()[h->idx];
  const std::string k = lua_tostring(L, 2) ? lua_tostring(L, 2) : "?";
  if (k == "pos")
    push_vec(L, b.rb.pos());
  else if (k == "vel")
    push_vec(L, b.rb.vel());
  else if (k == "spin")
    push_vec(L, b.rb.spin());
  else if (k == "orientation")
    push_quat(L, b.rb.orientation());
  else if (k == "force")
    push_vec(L, b.rb.force());
  else if (k == "torque")
    push_vec(L, b.rb.torque());
  else if (k == "contact_force")
    push_vec(L, b.contact_force);
  else if (k == "yaw")
    lua_pushnumber(L, yaw_pitch_roll(b.rb.orientation())[0]);
  else if (k == "pitch")
    lua_pushnumber(L, yaw_pitch_roll(b.rb.orientation())[1]);
  else if (k == "roll")
    lua_pushnumber(L, yaw_pitch_roll(b.rb.orientation())[2]);
  else if (k == "mass")
    lua_pushnumber(L, b.rb.mass());
  else if (k == "inertia")
    push_mat3(L, b.rb.inertia_world());
  else if (k == "moments")
    push_vec(L, b.rb.moments());
  else if (k == "cg")
    push_vec(L, b.cg_local);
  else if (k == "id")
    lua_pushinteger(L, b.id);
  else if (k == "kinetic")
    lua_pushnumber(L, b.rb.kinetic_energy());
  else
    fail("body has no field '" + k +
         "' (fields: pos, vel, spin, orientation, force, torque, contact_force, pitch, roll, yaw, mass, inertia, moments, cg, id, kinetic)");
  return 1;
}

int body_newindex(lua_State* L) {
  LBody* h = check_body(L, 1, "body");
  Body& b = h->w->bodies()[h->idx];
  const std::string k = lua_tostring(L, 2) ? lua_tostring(L, 2) : "?";
  if (k == "vel")
    b.rb.set_vel(check_vec(L, 3, "body.vel"));
  else if (k == "spin")
    b.rb.set_spin(check_vec(L, 3, "body.spin"));
  else if (k == "pos")
    b.rb.set_pos(check_vec(L, 3, "body.pos"));
  else if (k == "orientation")
    b.rb.set_orientation(check_quat(L, 3, "body.orientation"));
  else
    fail("body field '" + k + "' cannot be set (settable: pos, vel, spin, orientation)");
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
  if (k == "force")
    push_vec(L, c.force);
  else if (k == "tension")
    lua_pushnumber(L, c.tension);
  else if (k == "length")
    lua_pushnumber(L, c.length);
  else if (k == "rest")
    lua_pushnumber(L, c.rest);
  else if (k == "taut")
    lua_pushboolean(L, c.tension > 0);
  else if (k == "work")
    lua_pushnumber(L, c.work);
  else if (k == "hitch")
    push_vec(L, c.hitch);
  else if (k == "anchor")
    push_vec(L, c.anchor);
  else if (k == "speed")
    lua_pushnumber(L, c.speed);
  else if (k == "stiffness")
    lua_pushnumber(L, c.stiffness);
  else if (k == "id")
    lua_pushinteger(L, c.id);
  else
    fail("cable has no field '" + k + "' (fields: force, tension, length, rest, taut, work, hitch, anchor, speed, stiffness, id)");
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

int w_body_contact(lua_State* L) {
  LWorld* lw = check_world(L, 1);
  check_opts(L, 2, spec_of("body_contact"));
  BodyWallSpec s;
  lua_getfield(L, 2, "body");
  LBody* b = check_body(L, -1, "body_contact: body");
  if (b->w != lw->w) fail("body_contact: the body belongs to another world");
  s.body = static_cast<std::int32_t>(b->idx);
  lua_pop(L, 1);
  lua_getfield(L, 2, "wall");
  if (auto* p = static_cast<LPlane*>(luaL_testudata(L, -1, kPlaneMT))) {
    if (p->w != lw->w) fail("body_contact: the plane belongs to another world");
    s.plane = static_cast<std::int32_t>(p->idx);
  } else if (auto* m = static_cast<LMesh*>(luaL_testudata(L, -1, kMeshMT))) {
    if (m->w != lw->w) fail("body_contact: the mesh belongs to another world");
    s.mesh = static_cast<std::int32_t>(m->idx);
  } else {
    fail("body_contact: wall must be a plane or a mesh (got " + describe(L, -1) + ")");
  }
  lua_pop(L, 1);
  s.kn = opt_num(L, 2, "stiffness", 0);
  s.ks = opt_num(L, 2, "shear", -1);
  s.friction = opt_num(L, 2, "friction", 0);
  s.damping = opt_num(L, 2, "damping", 0);
  s.reach = opt_num(L, 2, "reach", -1);
  const std::size_t idx = lw->w->add_body_wall(s);
  push_child(L, kBodyWallMT, 1, LBodyWall{lw->w, idx});
  return 1;
}

int body_contact_index(lua_State* L) {
  auto* h = static_cast<LBodyWall*>(luaL_testudata(L, 1, kBodyWallMT));
  if (!h) fail("expected a body contact");
  const BodyWall& c = h->w->body_walls()[h->idx];
  const std::string k = lua_tostring(L, 2) ? lua_tostring(L, 2) : "?";
  if (k == "force")
    push_vec(L, c.force);
  else if (k == "torque")
    push_vec(L, c.torque);
  else if (k == "touching")
    lua_pushinteger(L, c.touching);
  else if (k == "stiffness")
    lua_pushnumber(L, c.kn);
  else if (k == "friction")
    lua_pushnumber(L, c.friction);
  else if (k == "reach")
    lua_pushnumber(L, c.reach);
  else if (k == "id")
    lua_pushinteger(L, c.id);
  else
    fail("body contact has no field '" + k + "' (fields: force, torque, touching, stiffness, friction, reach, id)");
  return 1;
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
  if (k == "count")
    lua_pushinteger(L, static_cast<lua_Integer>(q.count));
  else if (k == "mass")
    lua_pushnumber(L, q.mass);
  else if (k == "volume")
    lua_pushnumber(L, q.volume);
  else if (k == "ball_volume")
    lua_pushnumber(L, q.ball_volume);
  else if (k == "seconds")
    lua_pushnumber(L, q.seconds);
  else
    fail("measure has no field '" + k + "' (fields: count, mass, volume, ball_volume, seconds)");
  return 1;
}

int w_bodies(lua_State* L) { return push_all<LBody>(L, kBodyMT, check_world(L, 1)->w->bodies().size()); }
int w_cables(lua_State* L) { return push_all<LCable>(L, kCableMT, check_world(L, 1)->w->cables().size()); }
int w_measures(lua_State* L) { return push_all<LMeasure>(L, kMeasureMT, check_world(L, 1)->w->measure_count()); }
int w_body_contacts(lua_State* L) { return push_all<LBodyWall>(L, kBodyWallMT, check_world(L, 1)->w->body_walls().size()); }

}  // namespace

void open_body(lua_State* L, int) {
  make_meta(L, kMeshMT, {{"__index", guarded<mesh_index>}, {"__newindex", guarded<mesh_newindex>}}, {});
  make_meta(L, kBodyMT, {{"__index", guarded<body_index>}, {"__newindex", guarded<body_newindex>}}, {});
  make_meta(L, kCableMT, {{"__index", guarded<cable_index>}, {"__newindex", guarded<cable_newindex>}}, {});
  make_meta(L, kMeasureMT, {{"__index", guarded<measure_index>}}, {});
  make_meta(L, kBodyWallMT, {{"__index", guarded<body_contact_index>}}, {});
  add_methods(L, kWorldMT,
              {{"mesh", guarded<w_mesh>},
               {"meshes", guarded<w_meshes>},
               {"body", guarded<w_body>},
               {"cable", guarded<w_cable>},
               {"body_contact", guarded<w_body_contact>},
               {"measure", guarded<w_measure>},
               {"bodies", guarded<w_bodies>},
               {"cables", guarded<w_cables>},
               {"measures", guarded<w_measures>},
               {"body_contacts", guarded<w_body_contacts>}});
}

}  // namespace scree::lua
