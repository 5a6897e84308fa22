-- The speed/accuracy trade, knob by knob, over ensembles of seeds: runs bench/tradeoffs/case.lua
-- (a column of grains settled and collapsed) once per knob setting and seed, each knob changed
-- alone from a reference, and writes
--   docs/tradeoffs.md              the knob table (between its BEGIN/END knobs markers)
--   docs/tradeoffs_pareto.png      cost against error, one point per setting, the Pareto front
--   lua/modules/tradeoffs_data.lua the table for the advisor (scree advise, require("scree.advise"))
-- Every run's result is kept in bench/results/tradeoffs/ and reused, so the study resumes where
-- it stopped; delete a file to rerun that run.
--
--   scree run bench/tradeoffs/run.lua [--set seeds=5] [--set only=safety] [--set report=0]
--
-- Time it on a quiet machine: the costs are wall times. Each run uses one thread except the
-- threads knob's.
local here = scree.script_dir .. "/"
package.path = here .. "../../scenarios/lib/?.lua;" .. package.path
local args = require("args")
local nseeds = args.get("seeds", 5)
if math.type(nseeds) ~= "integer" or nseeds < 2 then args.bad("seeds", "expected a whole number of seeds >= 2 (an interval needs two)") end
local only = args.get("only")
local report = args.flag("report", 1)
local ROOT = here .. "../../"
local RESULTS = ROOT .. "bench/results/tradeoffs/"

-- the reference and the knobs: each knob's levels change that option alone; `ref` is the level
-- its errors and costs are measured against (the global reference's value unless said)
local BASE = { safety = 0.2, stiffness = 1, model = "linear", damping = "viscous", coarse = 1, grain = "ball", skin = 0.1, threads = 1 }
local KNOBS = {
  { name = "safety", what = "safety factor on the critical step", levels = { 0.2, 0.4, 0.6, 0.8, 1.0 } },
  { name = "stiffness", what = "contact stiffness, x 1e5 N/m (the rock's table value scaled)", levels = { 1, 0.01, 0.1, 10 } },
  { name = "model", what = "contact model (e = 0.5 in each)", levels = { "linear", "hertz_mindlin", "walton_braun" } },
  { name = "damping", what = "damping scheme (viscous: dashpots for e = 0.5; local: PFC local damping alone)", levels = { "viscous", "local15", "local70", "both" } },
  { name = "coarse", what = "particle coarsening (grain size x)", levels = { 1, 1.3, 1.6, 2 } },
  { name = "grain", what = "two-sphere grains as a clump against a parallel-bonded pair (and single spheres)", ref = "bonded", levels = { "bonded", "clump", "ball" } },
  { name = "skin", what = "Verlet skin, x the mean diameter (the neighbour list's rebuild policy)", levels = { 0.1, 0.02, 0.3, 1.0 } },
  { name = "threads", what = "OpenMP threads", levels = { 1, 2 } },
}
local OBS = { { "porosity", "porosity of the settled column" }, { "runout", "runout / column height" }, { "height", "height left at the back / column height" } }

local function settings(knob, level)
  local s = {}
  for k, v in pairs(BASE) do s[k] = v end
  if knob.ref ~= nil then s[knob.name] = knob.ref end
  s[knob.name] = level
  return s
end
local function key(s)
  return string.format("safety%g_k%g_%s_%s_c%g_%s_skin%g_t%d", s.safety, s.stiffness, s.model, s.damping, s.coarse, s.grain, s.skin, s.threads)
end
local function read_result(path)
  local f = io.open(path, "r")
  if not f then return nil end
  local line = f:read("l")
  f:close()
  if not line then return nil end
  local r = {}
  for k, v in line:gmatch("(%w[%w_]*)=([^%s]+)") do r[k] = tonumber(v) end
  return r.wall and r or nil
end

-- ------------------------------------------------------------------ the runs
os.execute("mkdir -p " .. string.format("%q", RESULTS))
local runs, todo = {}, 0
for _, kn in ipairs(KNOBS) do
  if not only or only == kn.name then
    for _, lv in ipairs(kn.levels) do
      local s = settings(kn, lv)
      runs[key(s)] = s
    end
  end
end
local keys = {}
for k in pairs(runs) do keys[#keys + 1] = k end
table.sort(keys)
for _, k in ipairs(keys) do
  local s = runs[k]
  for seed = 1, nseeds do
    local path = string.format("%s%s_s%d.txt", RESULTS, k, seed)
    if not read_result(path) then
      todo = todo + 1
      local cmd = string.format("%q run %q --quiet --threads %d --out /tmp/scree_tradeoffs --set seed=%d --set safety=%g --set stiffness=%g --set model=%s --set damping=%s --set coarse=%g --set grain=%s --set skin=%g --set file=%q > /dev/null",
                                scree.exe, here .. "case.lua", s.threads, seed, s.safety, s.stiffness, s.model, s.damping, s.coarse, s.grain, s.skin, path)
      print(string.format("tradeoffs: %s seed %d", k, seed))
      if not os.execute(cmd) then
        -- a setting past the stability limit stops itself: record it as such
        local f = assert(io.open(path, "w"))
        f:write("failed=1 wall=0\n")
        f:close()
      end
    end
  end
end
print(string.format("tradeoffs: %d settings x %d seeds, %d run now", #keys, nseeds, todo))
if not report then return end

-- ------------------------------------------------------------------ statistics
-- Student's t quantile for a two-sided 95 % interval, by degrees of freedom
local T95 = { 12.71, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179, 2.160, 2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086 }
local function t95(df) return T95[math.max(1, math.min(#T95, math.floor(df)))] end
local function mean_sd(xs)
  local n, s = #xs, 0
  for _, x in ipairs(xs) do s = s + x end
  local m = s / n
  local v = 0
  for _, x in ipairs(xs) do v = v + (x - m) ^ 2 end
  return m, n > 1 and math.sqrt(v / (n - 1)) or 0, n
end
-- The mean of the per-seed differences (the same seed gives the same initial bed to both
-- settings) over the reference mean, and the half-width of its 95 % interval (paired t): what
-- separates the method's error from the beds' scatter. `a` and `b` are indexed by seed.
local function rel_diff(a, b)
  local d, ref = {}, {}
  for seed = 1, nseeds do
    if a[seed] and b[seed] then d[#d + 1] = a[seed] - b[seed] end
    if b[seed] then ref[#ref + 1] = b[seed] end
  end
  local md, sd, n = mean_sd(d)
  local mb, sb = mean_sd(ref)
  local scale = math.abs(mb) > 0 and math.abs(mb) or 1
  return md / scale, n > 1 and t95(n - 1) * sd / math.sqrt(n) / scale or 0 / 0, sb / scale
end
-- the finished runs of a setting by seed, their number and the number stopped
local function ensemble(s)
  local e, n, failed = {}, 0, 0
  for seed = 1, nseeds do
    local r = read_result(string.format("%s%s_s%d.txt", RESULTS, key(s), seed))
    if r and not r.failed then
      e[seed], n = r, n + 1
    elseif r then
      failed = failed + 1
    end
  end
  return e, failed, n
end
-- one observable by seed (nil where a seed did not finish)
local function column(e, name)
  local xs = {}
  for seed = 1, nseeds do
    local r = e[seed]
    if r then xs[seed] = name == "cost" and r.wall / r.simulated or r[name] end
  end
  return xs
end
local function values(xs)
  local v = {}
  for seed = 1, nseeds do
    if xs[seed] then v[#v + 1] = xs[seed] end
  end
  return v
end

local rows, data = {}, {}
for _, kn in ipairs(KNOBS) do
  if not only or only == kn.name then
    local ref_level = kn.ref ~= nil and kn.ref or BASE[kn.name]
    local ref, _, nref = ensemble(settings(kn, ref_level))
    if nref >= 2 then
      for _, lv in ipairs(kn.levels) do
        local e, failed, ne = ensemble(settings(kn, lv))
        local row = { knob = kn.name, level = tostring(lv), ref = tostring(ref_level), n = ne, failed = failed, is_ref = lv == ref_level }
        if ne >= 2 then
          local mc = mean_sd(values(column(e, "cost")))
          local mr = mean_sd(values(column(ref, "cost")))
          row.cost = mc / mr
          row.cost_s = mc
          row.error, row.error_hi = 0, 0
          row.obs = {}
          for _, o in ipairs(OBS) do
            local d, hw, scatter = rel_diff(column(e, o[1]), column(ref, o[1]))
            row.obs[o[1]] = { d = d, hw = hw, scatter = scatter }
            row.error = math.max(row.error, math.abs(d))
            row.error_hi = math.max(row.error_hi, math.abs(d) + hw)
          end
          row.energy = (mean_sd(values(column(e, "energy_error"))))
        end
        rows[#rows + 1] = row
      end
    end
  end
end

-- ------------------------------------------------------------------ the report
local function pct(x) return string.format("%+.1f", 100 * x) end
local out = {}
out[#out + 1] = string.format("Scene: a column of about 300 grains (r = 4 mm, e = 0.5, friction 0.5) settled in a 60 x 30 mm box and let go; %d seeds per setting (the seed jitters and sizes every grain, so each is another bed). Reference: safety 0.2, stiffness 1e5 N/m, linear model with dashpots, single spheres, skin 0.1 d, one thread.\n", nseeds)
out[#out + 1] = "Each error is the mean over the seeds of the setting's result less the reference's on the same seed (the same initial bed), over the reference's mean, ± the half-width of its 95 % interval (paired t over the seeds): an error smaller than its interval is not told apart from the beds' scatter. Scatter is the reference ensemble's standard deviation over its mean. Cost is the mean wall time per simulated second against the reference's. Energy is the drift of the energy budget over the collapse, over the gravity energy released.\n"
out[#out + 1] = "| knob | setting | cost | porosity, % | runout, % | height, % | worst, % (95 % bound) | energy drift | n |"
out[#out + 1] = "|---|---|---|---|---|---|---|---|---|"
for _, r in ipairs(rows) do
  if r.cost then
    local cells = {}
    for _, o in ipairs(OBS) do
      local x = r.obs[o[1]]
      cells[#cells + 1] = r.is_ref and string.format("ref (scatter %.1f)", 100 * x.scatter) or string.format("%s ± %.1f", pct(x.d), 100 * x.hw)
    end
    out[#out + 1] = string.format("| %s | %s%s | %.2fx | %s | %s | %s | %s | %.2g | %d%s |", r.knob, r.level, r.is_ref and " (ref)" or "", r.cost, cells[1], cells[2],
                                  cells[3], r.is_ref and "-" or string.format("%.1f (%.1f)", 100 * r.error, 100 * r.error_hi), r.energy, r.n,
                                  r.failed > 0 and string.format(", %d stopped", r.failed) or "")
  else
    out[#out + 1] = string.format("| %s | %s | - | - | - | - | - | - | %d%s |", r.knob, r.level, r.n, r.failed > 0 and string.format(", %d stopped (unstable)", r.failed) or "")
  end
end
local table_md = table.concat(out, "\n")

local DOC = ROOT .. "docs/tradeoffs.md"
local doc
do
  local f = io.open(DOC, "r")
  doc = f and f:read("a") or "# Speed against accuracy\n"
  if f then f:close() end
end
local BEGIN, END = "<!-- BEGIN knobs (bench/tradeoffs/run.lua) -->", "<!-- END knobs -->"
local a, b = doc:find(BEGIN, 1, true), doc:find(END, 1, true)
if a and b then
  doc = doc:sub(1, a + #BEGIN - 1) .. "\n" .. table_md .. "\n" .. doc:sub(b)
else
  doc = doc .. "\n## The knob table\n\n" .. BEGIN .. "\n" .. table_md .. "\n" .. END .. "\n"
end
do
  local f = assert(io.open(DOC, "w"))
  f:write(doc)
  f:close()
end

-- cost against the worst error: a curve per knob through its settings, and the Pareto front
-- (the references themselves, at cost 1 and no error, are left out of the log axis)
local series, pts = {}, {}
for _, kn in ipairs(KNOBS) do
  local ps = {}
  for _, r in ipairs(rows) do
    if r.knob == kn.name and r.cost and not r.is_ref then ps[#ps + 1] = { r.cost, math.max(1e-4, r.error) } end
  end
  table.sort(ps, function(p, q) return p[1] < q[1] end)
  local xs, ys = {}, {}
  for _, p in ipairs(ps) do
    xs[#xs + 1], ys[#ys + 1] = p[1], p[2]
    pts[#pts + 1] = p
  end
  if #xs > 0 then series[#series + 1] = { x = xs, y = ys, label = kn.name } end
end
table.sort(pts, function(p, q) return p[1] < q[1] end)
local fx, fy, best = {}, {}, math.huge
for _, p in ipairs(pts) do
  if p[2] < best then
    best = p[2]
    fx[#fx + 1], fy[#fy + 1] = p[1], p[2]
  end
end
table.insert(series, 1, { x = fx, y = fy, label = "Pareto front (cheapest for its error)" })
local png = scree.plot{ file = "tradeoffs_pareto.png", series = series, points = true, logy = true, xlabel = "cost against the knob's reference (wall time per simulated second)",
                        ylabel = "worst error in porosity, runout, height (fraction)", title = "speed against accuracy: the column scene" }
os.execute(string.format("cp %q %q", png, ROOT .. "docs/tradeoffs_pareto.png"))

-- the advisor's table
do
  local f = assert(io.open(ROOT .. "lua/modules/tradeoffs_data.lua", "w"))
  f:write("-- Generated by bench/tradeoffs/run.lua from bench/results/tradeoffs/: the knob table of docs/tradeoffs.md\n")
  f:write("-- for the advisor (require(\"scree.advise\"), scree advise). Do not edit by hand.\n")
  f:write(string.format("return {\n  scene = %q,\n  seeds = %d,\n  rows = {\n",
                        "a column of ~300 grains settled and collapsed (bench/tradeoffs/case.lua)", nseeds))
  for _, r in ipairs(rows) do
    if r.cost then
      f:write(string.format("    { knob = %q, level = %q, ref = %q, cost = %.4g, error = %.4g, error_hi = %.4g, energy = %.4g, n = %d },\n", r.knob, r.level, r.ref,
                            r.cost, r.error, r.error_hi, r.energy, r.n))
    end
  end
  f:write("  },\n}\n")
  f:close()
end
print("tradeoffs: wrote docs/tradeoffs.md, docs/tradeoffs_pareto.png and lua/modules/tradeoffs_data.lua")
