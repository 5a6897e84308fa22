// w:generate: random placement of balls or clumps, by radius range or sieve data.
#include "lua/wrap.hpp"

#include "engine/core/log.hpp"
#include "engine/generate/generate.hpp"
#include "lua/runtime.hpp"

namespace scree::lua {

namespace {

// shapes = { {template, fraction}, ... }: clumps instead of balls
void generate_shapes(lua_State* L, const World* w, GenerateSpec& s) {
  lua_getfield(L, 2, "shapes");
  for (lua_Integer k = 1; k <= static_cast<lua_Integer>(lua_rawlen(L, -1)); ++k) {
    lua_rawgeti(L, -1, k);
    if (lua_type(L, -1) != LUA_TTABLE || lua_rawlen(L, -1) != 2)
      fail(strf("generate: shapes[%lld] must be { template, fraction }", static_cast<long long>(k)));
    lua_rawgeti(L, -1, 1);
    std::int32_t t = -1;
    if (auto* tp = static_cast<LTemplate*>(luaL_testudata(L, -1, kTemplateMT))) {
      if (tp->w != w) fail("generate: a shapes template belongs to another world");
      t = static_cast<std::int32_t>(tp->idx);
    } else if (lua_type(L, -1) == LUA_TSTRING)
      for (std::size_t q = 0; q < w->clump_templates().size(); ++q)
        if (w->clump_templates()[q].name == lua_tostring(L, -1)) t = static_cast<std::int32_t>(q);
    if (t < 0)
      fail(strf("generate: shapes[%lld][1] must be a clump template or the name of one (got ", static_cast<long long>(k)) + describe(L, -1) + ")");
    lua_rawgeti(L, -2, 2);
    if (lua_type(L, -1) != LUA_TNUMBER) fail(strf("generate: shapes[%lld][2] must be a number fraction", static_cast<long long>(k)));
    s.shapes.emplace_back(t, lua_tonumber(L, -1));
    lua_pop(L, 3);
  }
  lua_pop(L, 1);
}

// psd = { {size, passing}, ... } on basis = "number" | "mass"
void generate_psd(lua_State* L, GenerateSpec& s) {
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

// radius = r or a uniform range { min, max }
void generate_radius(lua_State* L, GenerateSpec& s) {
  lua_getfield(L, 2, "radius");
  if (lua_type(L, -1) == LUA_TNUMBER) {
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
}

// the sieve curve met: { {size, target, produced}, ... } and the worst deviation on the group, also logged
void push_psd_result(lua_State* L, const GenerateResult& r, bool by_mass) {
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
                                by_mass ? "mass" : "number", line.c_str(), r.psd_worst));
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
  if (has(L, 2, "shapes")) generate_shapes(L, lw->w, s);
  const bool by_radius = has(L, 2, "radius"), by_psd = has(L, 2, "psd");
  if (by_radius == by_psd) fail("generate: give exactly one of radius and psd");
  if (by_psd)
    generate_psd(L, s);
  else
    generate_radius(L, s);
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
    push_clumps(L, 1, lw->w, r.clumps);
    lua_setfield(L, -2, "clumps");
  }
  if (s.psd) push_psd_result(L, r, s.psd->by_mass());
  return 1;
}

}  // namespace

void open_generate(lua_State* L, int) { add_methods(L, kWorldMT, {{"generate", guarded<w_generate>}}); }

}  // namespace scree::lua
