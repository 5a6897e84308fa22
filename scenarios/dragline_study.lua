-- The thesis's study matrix (chapters 7 and 8), one `scree run scenarios/dragline.lua` per case,
-- each into its own folder (one HDF5 run file, plots, snapshots, report and CSV per case), then
-- overlay plots per quantity against the cg x-coordinate, like thesis figures 7.2-7.9 and 8.1-8.7,
-- and a summary table (study.md) beside them.
--
--   scree run scenarios/dragline_study.lua [--set size=small] [--set only=inclination|speed|damping]
--                                          [--set extra="--set cells=0"] [--out study]
--
-- The cases: 1.44, 15 and 25 degrees at 0.2 m/s; 0.1, 0.16 and 0.2 m/s at 1.44 degrees; the three
-- damping schemes (local 0.05, local 0.15, viscous 0.8) at 1.44 degrees and 0.2 m/s: seven runs,
-- the 1.44-degree, 0.2 m/s, local 0.15 case serving all three groups. Beds are checkpointed in the
-- study's folder and reused by every case that shares them. At size small: 35 min on 2 cores.
local args = require("args")                    -- scenarios/lib/args.lua: the --set knobs
local size = args.choice("size", "small", { "tiny", "small", "full" })
local only = args.get("only")
if only ~= nil then args.choice("only", nil, { "inclination", "speed", "damping" }) end
local extra = args.get("extra", "")
local here = scree.script_dir .. "/"

local groups = {
  { name = "inclination", label = function(c) return string.format("%.3g deg", c.inclination) end,
    cases = { { inclination = 1.44, speed = 0.2 }, { inclination = 15, speed = 0.2 }, { inclination = 25, speed = 0.2 } } },
  { name = "speed", label = function(c) return string.format("%.3g m/s", c.speed) end,
    cases = { { inclination = 1.44, speed = 0.1 }, { inclination = 1.44, speed = 0.16 }, { inclination = 1.44, speed = 0.2 } } },
  { name = "damping", label = function(c) return c.damping end,
    cases = { { inclination = 1.44, speed = 0.2, damping = "local05" }, { inclination = 1.44, speed = 0.2, damping = "local15" },
              { inclination = 1.44, speed = 0.2, damping = "viscous" } } },
}

local function case_name(c)
  return string.format("i%.4g_v%.3g_%s", c.inclination, c.speed, c.damping or "local15")
end

-- the series a case wrote (dragline.csv): a table of columns
local function read_csv(path)
  local f = io.open(path, "r")
  if not f then return nil end
  local head, cols = nil, {}
  for line in f:lines() do
    local v = {}
    for x in line:gmatch("[^,]+") do v[#v + 1] = x end
    if not head then
      head = v
      for _, h in ipairs(head) do cols[h] = {} end
    else
      for i, h in ipairs(head) do cols[h][#cols[h] + 1] = tonumber(v[i]) end
    end
  end
  f:close()
  return cols
end
local function read_report(path)
  local r = {}
  local f = io.open(path, "r")
  if not f then return r end
  for line in f:lines() do
    local k, v = line:match("^(%w[%w_]*) (.+)$")
    if k and not line:find(":") then r[k] = tonumber(v) or v end
  end
  f:close()
  return r
end

local done, rows = {}, {}
for _, g in ipairs(groups) do
  if not only or only == g.name then
    local runs = {}
    for _, c in ipairs(g.cases) do
      local name = case_name(c)
      local dir = scree.out .. "/" .. name
      if not done[name] then
        -- every case shares the study folder's beds: --set bed_checkpoint is left to the case's own naming
        local cmd = string.format("%q run %q --quiet --threads %d --out %q --set size=%s --set inclination=%g --set speed=%g --set damping=%s --set cache=%q %s",
                                  scree.exe, here .. "dragline.lua", scree.threads, dir, size, c.inclination, c.speed, c.damping or "local15", scree.out, extra)
        print("study: " .. name)
        local t0 = scree.clock()
        local ok = os.execute(cmd)
        if not ok then error("study: case " .. name .. " failed (see " .. dir .. "/dragline_report.txt and the command's output): " .. cmd) end
        done[name] = scree.clock() - t0
        local rep = read_report(dir .. "/dragline_report.txt")
        rows[#rows + 1] = { name = name, c = c, rep = rep, wall = done[name] }
      end
      runs[#runs + 1] = { label = g.label(c), data = read_csv(dir .. "/dragline.csv") }
    end
    -- overlay plots, one per quantity
    for _, q in ipairs({ { "drag", "drag force (both cables) [N]" }, { "pitch", "pitch [deg]" }, { "z", "cg z [m]" },
                         { "work", "work done [J]" }, { "mass", "mass in the bucket [kg]" } }) do
      local series = {}
      for _, r in ipairs(runs) do series[#series + 1] = { x = r.data.x, y = r.data[q[1]], label = r.label } end
      scree.plot{ file = string.format("study_%s_%s.png", g.name, q[1]), series = series, xlabel = "cg x [m]", ylabel = q[2],
                  title = "dragline study: " .. g.name }
    end
  end
end

-- the summary table
local f = assert(io.open(scree.out .. "/study.md", "w"))
f:write(string.format("# Dragline study (size %s)\n\n", size))
f:write("| case | inclination, deg | speed, m/s | damping | class | fill, kg | peak drag, N | wall s per simulated s |\n|---|---|---|---|---|---|---|---|\n")
for _, r in ipairs(rows) do
  f:write(string.format("| %s | %.3g | %.3g | %s | %s | %.2f | %.0f | %.0f |\n", r.name, r.c.inclination, r.c.speed, r.c.damping or "local15",
                        tostring(r.rep.class), r.rep.fill or 0, r.rep.peak or 0, r.rep.wall_per_second or 0))
end
f:close()
print("study: " .. #rows .. " cases, table in " .. scree.out .. "/study.md")
