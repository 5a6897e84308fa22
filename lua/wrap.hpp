#pragma once
// The Lua modules, one per domain (lua/wrap_*.cpp). Each registers its userdata types and adds
// its calls to the world's methods (open_world first: it makes the world's metatable) and to the
// scree table at `lib`.
#include "lua/binding.hpp"

namespace scree::lua {

void open_world(lua_State* L, int lib);     // scree.world, scree.restore, scree.clock; run, solve, every, measures, checkpoints
void open_vec3(lua_State* L, int lib);      // scree.vec3
void open_material(lua_State* L, int lib);  // w:material, w:contact
void open_ball(lua_State* L, int lib);      // w:ball, w:balls, w:delete, groups
void open_plane(lua_State* L, int lib);     // w:plane, w:box
void open_body(lua_State* L, int lib);      // w:mesh, w:meshes, w:body, w:cable, w:measure
void open_clump(lua_State* L, int lib);     // w:clump_template, w:clump, w:clumps, w:rock_shapes
void open_bond(lua_State* L, int lib);      // w:bond, w:bond_all, w:bond_breaks
void open_generate(lua_State* L, int lib);  // w:generate
void open_output(lua_State* L, int lib);    // w:series, w:frame, scree.read_series
void open_render(lua_State* L, int lib);    // w:snapshot, w:plot, scree.plot

}  // namespace scree::lua
