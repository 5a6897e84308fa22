// The run file (RunContext::file), w:series with its rows, w:frame, and scree.read_series.
#include "lua/wrap.hpp"

#include <algorithm>
#include <filesystem>

#include "engine/io/frames.hpp"
#include "lua/runtime.hpp"
#include "lua/sandbox.hpp"

namespace scree::lua {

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
    if (lua_type(L, -1) == LUA_TNUMBER)
      v = lua_tonumber(L, -1);
    else if (lua_type(L, -1) == LUA_TBOOLEAN)
      v = lua_toboolean(L, -1) ? 1 : 0;
    else
      fail("row: column '" + k + "' must be a number (got " + describe(L, -1) + ")");
    row.emplace_back(k, v);
    lua_pop(L, 1);
  }
  if (row.empty()) fail("row: a row needs at least one column");
  std::sort(row.begin(), row.end());
  s->ctx->file().append(s->id, row);
  s->ctx->file().maybe_flush();
  return 0;
}

int w_frame(lua_State* L) {
  LWorld* lw = check_world(L, 1);
  if (!lw->ctx) fail("frame: no run file (scree run opens one)");
  write_tables_meta(*lw->w, lw->ctx);
  lua_pushinteger(L, io::write_frame(lw->ctx->file(), *lw->w));
  return 1;
}

// scree.read_series(file, name): a series of a run file as { column = { values }, ... }, and
// the column names in their stored order
int l_read_series(lua_State* L) {
  if (lua_type(L, 1) != LUA_TSTRING) fail("read_series: file must be a run file's path (got " + describe(L, 1) + ")");
  if (lua_type(L, 2) != LUA_TSTRING) fail("read_series: name must be a series name, as given to w:series (got " + describe(L, 2) + ")");
  check_read(lua_tostring(L, 1), "read_series");
  const io::SeriesData s = io::read_series(lua_tostring(L, 1), lua_tostring(L, 2));
  lua_createtable(L, 0, static_cast<int>(s.columns.size()));
  lua_createtable(L, static_cast<int>(s.columns.size()), 0);
  for (std::size_t c = 0; c < s.columns.size(); ++c) {
    lua_createtable(L, static_cast<int>(s.values[c].size()), 0);
    for (std::size_t i = 0; i < s.values[c].size(); ++i) {
      lua_pushnumber(L, s.values[c][i]);
      lua_rawseti(L, -2, static_cast<lua_Integer>(i + 1));
    }
    lua_setfield(L, -3, s.columns[c].c_str());
    lua_pushstring(L, s.columns[c].c_str());
    lua_rawseti(L, -2, static_cast<lua_Integer>(c + 1));
  }
  return 2;
}

}  // namespace

void open_output(lua_State* L, int lib) {
  make_meta(L, kSeriesMT, {}, {{"row", guarded<series_row>}});
  luaL_getmetatable(L, kSeriesMT);
  lua_getfield(L, -1, "methods");
  lua_setfield(L, -2, "__index");
  lua_pop(L, 1);
  add_methods(L, kWorldMT, {{"series", guarded<w_series>}, {"frame", guarded<w_frame>}});
  add_functions(L, lib, {{"read_series", guarded<l_read_series>}});
}

}  // namespace scree::lua
