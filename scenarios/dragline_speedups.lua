-- The speed/accuracy trade of the thesis's chapter 4 speed-ups, measured: the same dragline case
-- run plainly (whole bed, no symmetry plane, no removal) and with each speed-up alone (soil cells
-- §4.1.1.5, symmetry plane §4.1.1.6, obsolete-ball removal §4.1.1.4) and with the thesis's pair
-- (cells + symmetry). For each: wall time per simulated second, its speed-up, and the deviation
-- of drag force, pitch, cg trajectory and fill mass from the plain run. Writes speedups.md in the
-- output folder (docs/speedups.md is this file from a recorded run) and overlay plots.
--
--   scree run scenarios/dragline_speedups.lua [--set size=tiny] [--set time=0.5] [--out speedups]
local args = require("args")                    -- scenarios/lib/args.lua: the --set knobs
local size = args.choice("size", "tiny", { "tiny", "small", "full" })
local time = args.number("time")
local here = scree.script_dir .. "/"

local variants = {
  { name = "plain", set = "--set cells=0 --set symmetry=0 --set removal=0 --set planar=1" },
  { name = "soil cells", set = "--set cells=1 --set symmetry=0 --set removal=0 --set planar=1" },
  { name = "symmetry plane", set = "--set cells=0 --set symmetry=1 --set removal=0" },
  { name = "removal", set = "--set cells=0 --set symmetry=0 --set removal=1 --set planar=1" },
  { name = "cells + symmetry", set = "--set cells=1 --set symmetry=1 --set removal=0" },
}

local function read_csv(path)
  local f = assert(io.open(path, "r"), "speedups: no " .. path)
  local head, cols = nil, {}
  for line in f:lines() do
    local v = {}
    for x in line:gmatch("[^,]+") do v[#v + 1] = x end
    if not head then head = v; for _, h in ipairs(head) do cols[h] = {} end
    else for i, h in ipairs(head) do cols[h][#cols[h] + 1] = tonumber(v[i]) end end
  end
  f:close()
  return cols
end
local function report_value(path, key)
  for line in io.lines(path) do
    local v = line:match("^" .. key .. " (%S+)$")
    if v then return tonumber(v) end
  end
end
-- a series at time t, linear between logged rows
local function at(d, key, t)
  local ts = d.t
  if t <= ts[1] then return d[key][1] end
  for i = 2, #ts do
    if ts[i] >= t then
      local f = (t - ts[i - 1]) / (ts[i] - ts[i - 1])
      return d[key][i - 1] + f * (d[key][i] - d[key][i - 1])
    end
  end
  return d[key][#ts]
end
local function mean(d, key, t0, t1)
  local s, n = 0, 0
  for i, t in ipairs(d.t) do if t >= t0 and t <= t1 then s = s + d[key][i]; n = n + 1 end end
  return s / math.max(n, 1)
end

local results = {}
for _, v in ipairs(variants) do
  local dir = scree.out .. "/" .. v.name:gsub("[^%w]+", "_")
  local cmd = string.format("%q run %q --quiet --threads %d --out %q --set size=%s --set cache=%q %s %s", scree.exe, here .. "dragline.lua",
                            scree.threads, dir, size, scree.out .. "/cache", time and ("--set time=" .. time) or "", v.set)
  print("speedups: " .. v.name)
  assert(os.execute(cmd), "speedups: the run failed: " .. cmd)
  results[#results + 1] = { name = v.name, d = read_csv(dir .. "/dragline.csv"), wall = report_value(dir .. "/dragline_report.txt", "wall_per_second") }
end

local base = results[1]
local t1 = base.d.t[#base.d.t]
local t0 = base.d.t[1]
local function deviations(r)
  -- drag: the mean over the drag (stick-slip averaged out) and the peak; pitch and cg: RMS over time;
  -- fill: the final mass
  local n, sp, sx = 0, 0, 0
  for k = 0, 100 do
    local t = t0 + (t1 - t0) * k / 100
    local dp = at(r.d, "pitch", t) - at(base.d, "pitch", t)
    local dx, dz = at(r.d, "x", t) - at(base.d, "x", t), at(r.d, "z", t) - at(base.d, "z", t)
    sp, sx, n = sp + dp * dp, sx + dx * dx + dz * dz, n + 1
  end
  local function peak(d) local m = 0; for _, f in ipairs(d.drag) do m = math.max(m, f) end; return m end
  local mb, mr = mean(base.d, "drag", t0, t1), mean(r.d, "drag", t0, t1)
  local fb, fr = at(base.d, "mass", t1), at(r.d, "mass", t1)
  local balls = 0
  for _, b in ipairs(r.d.balls) do balls = balls + b end
  return { drag = 100 * (mr - mb) / mb, peak = 100 * (peak(r.d) - peak(base.d)) / peak(base.d), pitch = math.sqrt(sp / n),
           cg = 1e3 * math.sqrt(sx / n), fill = fb > 0 and 100 * (fr - fb) / fb or 0, balls = balls / #r.d.balls }
end

local f = assert(io.open(scree.out .. "/speedups.md", "w"))
f:write(string.format("Size `%s`, %.3g s of drag, 1.44 degrees, 0.2 m/s, local damping 0.15; %d threads. Deviations are from the plain run "
                      .. "(whole bed, no symmetry plane, no removal; the bucket planar-locked in every run so that only the speed-up differs).\n\n",
                      size, t1 - t0, scree.threads))
f:write("| run | mean balls | wall s per simulated s | speed-up | mean drag | peak drag | pitch RMS, deg | cg path RMS, mm | fill mass |\n")
f:write("|---|---|---|---|---|---|---|---|---|\n")
for _, r in ipairs(results) do
  local e = deviations(r)
  f:write(string.format("| %s | %.0f | %.1f | %.2fx | %+.0f %% | %+.0f %% | %.2f | %.1f | %+.0f %% |\n", r.name, e.balls, r.wall, base.wall / r.wall,
                        e.drag, e.peak, e.pitch, e.cg, e.fill))
end
f:close()
for _, q in ipairs({ { "drag", "drag force [N]" }, { "pitch", "pitch [deg]" }, { "z", "cg z [m]" }, { "mass", "mass in the bucket [kg]" } }) do
  local series = {}
  for _, r in ipairs(results) do series[#series + 1] = { x = r.d.x, y = r.d[q[1]], label = r.name } end
  scree.plot{ file = "speedups_" .. q[1] .. ".png", series = series, xlabel = "cg x [m]", ylabel = q[2], title = "speed-ups vs the plain run" }
end
print("speedups: table in " .. scree.out .. "/speedups.md")
