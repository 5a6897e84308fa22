-- Lesson 9: calibrating a material (docs/tutorial/09_calibration.md).
--
-- A DEM grain's friction cannot be measured on a real grain: it is calibrated, by running a
-- test the laboratory also runs and adjusting it until the simulation gives the laboratory's
-- result (thesis chapter 5). Here the test is an angle of repose: a column of grains behind a
-- retaining wall in a narrow slot; the wall is taken away, the grains slump, and the slope they
-- come to rest at is measured. The loop: run at two frictions, interpolate the friction that
-- should give the target angle, run it, repeat until the angle is within the tolerance.
--
--   build/scree run scenarios/tutorial/09_calibration.lua [--set target=24] [--set tolerance=2]
--       [--set rolling=0.1] [--set trials=5] [--set n=450] [--set seed=2]
--
-- The column is settled once and saved (09_column.h5, a checkpoint); every trial restores it.
-- Leaves 09_slope.png (the last trial's pile), 09_profiles.png (every trial's surface) and
-- 09_calibration.png (angle against friction, with the target) in the output folder.
local args = require("args") -- scenarios/lib/args.lua: the --set knobs

local target = args.positive("target", 24) -- the laboratory's angle of repose, degrees
local tolerance = args.positive("tolerance", 2) -- how close is close enough, degrees
local rolling = args.number("rolling", 0.1) -- rolling resistance of the grains (held fixed)
local trials = math.floor(args.positive("trials", 5)) -- the most runs the loop may take
local n = math.floor(args.positive("n", 450))
local seed = math.floor(args.number("seed", 2))
if target >= 60 then args.bad("target", "an angle of repose is below 60 degrees") end
if rolling < 0 then args.bad("rolling", "a rolling-resistance coefficient is >= 0") end

local W, D, H, RUN = 0.08, 0.03, 0.11, 0.25 -- column width, slot depth, column height, floor beyond the wall (m)
local rmin, rmax = 0.004, 0.005

-- 1. the column, poured and settled behind the retaining wall, then saved
local w = scree.world{ gravity = { 0, 0, -9.81 }, dt = "auto", safety = 0.5, seed = seed }
local rock = w:material{ name = "rock", density = 2650, kn = 1e5, ks = 1e5, friction = 0.5, local_damping = 0.2 }
local base = w:material{ name = "base", density = 7850, kn = 1e5, ks = 1e5, friction = 1.0 } -- a rough floor: the grains' friction applies
local mirror = w:material{ name = "mirror", density = 7850, kn = 1e5, ks = 1e5, friction = 0 } -- frictionless slot walls
for _, other in ipairs({ rock, base }) do
  w:contact{ between = { rock, other }, rolling = rolling, damping = { viscous = { normal = 0.3, shear = 0 } } }
end
w:plane{ point = { 0, 0, 0 }, normal = { 0, 0, 1 }, material = base }
w:plane{ point = { 0, 0, 0 }, normal = { 1, 0, 0 }, material = mirror } -- the back of the column
w:plane{ point = { 0, 0, 0 }, normal = { 0, 1, 0 }, material = mirror } -- the slot's two sides
w:plane{ point = { 0, D, 0 }, normal = { 0, -1, 0 }, material = mirror }
local gate = w:mesh{ triangles = { { { W, -0.01, -0.01 }, { W, D + 0.01, -0.01 }, { W, D + 0.01, 3 * H } },
                                   { { W, -0.01, -0.01 }, { W, D + 0.01, 3 * H }, { W, -0.01, 3 * H } } }, material = mirror }
local mean_volume = math.pi * (rmax ^ 4 - rmin ^ 4) / (rmax - rmin) / 3
local cloud = n * mean_volume / (0.3 * W * D)
w:generate{ region = { min = { 0, 0, 0.001 }, max = { W, D, 0.001 + cloud } }, material = rock, radius = { rmin, rmax }, count = n }
-- the fall, and time to come to rest (rolling resistance chatters near standstill, so the
-- unbalanced-force ratio of such a bed stays near 0.02: run for a time instead of w:solve)
w:run{ time = math.sqrt(2 * cloud / 9.81) + 0.5 }
local cut = w:balls{ region = { min = { -1, -1, H }, max = { 1, 1, 1 } } }
local standing = w.ball_count - #cut
cut:delete()
w:run{ steps = 100 }
w:checkpoint("09_column.h5", { test = "repose", n = n, seed = seed, rolling = rolling })
print(string.format("column: %d grains, %.3f x %.3f x %.3f m behind the wall (%d cut off the top); dt %.3g s", standing, W, D, H, #cut, w.dt))

-- 2. one trial: restore the column, set the friction, take the wall away, let the grains slump
-- and come to rest, fit the slope of their surface
local function trial(mu)
  local t = scree.restore("09_column.h5", { test = "repose", n = n, seed = seed, rolling = rolling })
  -- the friction of the grain pairs and of the grains on the floor, set in the pair table (an
  -- entry replaces the pair's earlier one whole: give its rolling and damping again)
  for _, other in ipairs({ "rock", "base" }) do
    t:contact{ between = { "rock", other }, friction = mu, rolling = rolling, damping = { viscous = { normal = 0.3, shear = 0 } } }
  end
  t:meshes()[1].pos = { RUN, 0, 0 } -- the gate goes to the far end of the floor
  t:run{ time = 0.9 } -- the slump is over in about half a second
  -- the surface: the top of the highest grain in each cell of a grid a grain wide (across the
  -- slot as well as along it, for more points on the slope)
  local cell = 2 * rmax
  local nx, ny = math.ceil((W + RUN) / cell), math.max(1, math.floor(D / cell))
  local top = {}
  for k = 1, nx * ny do top[k] = 0 end
  for _, b in ipairs(t:balls()) do
    local i, j = math.floor(b.pos.x / cell), math.min(ny - 1, math.floor(b.pos.y / (D / ny)))
    if i >= 0 and i < nx and j >= 0 then top[i * ny + j + 1] = math.max(top[i * ny + j + 1], b.pos.z + b.radius) end
  end
  -- a least-squares line through the cells between 20 % and 80 % of the highest
  local hmax = 0
  for k = 1, nx * ny do hmax = math.max(hmax, top[k]) end
  local sx, sz, sxx, sxz, m = 0, 0, 0, 0, 0
  local profile = { x = {}, z = {} }
  for i = 0, nx - 1 do
    local x, h = (i + 0.5) * cell, 0
    for j = 0, ny - 1 do
      local z = top[i * ny + j + 1]
      h = h + z / ny
      if z > 0.2 * hmax and z < 0.8 * hmax then sx, sz, sxx, sxz, m = sx + x, sz + z, sxx + x * x, sxz + x * z, m + 1 end
    end
    profile.x[i + 1], profile.z[i + 1] = 1e3 * x, 1e3 * h
  end
  if m < 3 then error(string.format("friction %.3g: only %d bins on the slope, too few to fit", mu, m)) end
  local slope = (m * sxz - sx * sz) / (m * sxx - sx * sx)
  return math.deg(math.atan(-slope)), profile, t
end

-- 3. the loop: two frictions to start; then the friction where the straight line through every
-- trial so far meets the target (each trial is noisy, a line through all of them less so), until
-- a trial lands within the tolerance
local mus, angles, profiles = {}, {}, {}
local function run(mu)
  local a, p, t = trial(mu)
  mus[#mus + 1], angles[#angles + 1], profiles[#profiles + 1] = mu, a, { x = p.x, y = p.z, label = string.format("friction %.3f: %.1f deg", mu, a) }
  print(string.format("trial %d: friction %.3f -> angle of repose %.1f deg (target %.1f +- %.1f)", #mus, mu, a, target, tolerance))
  return t
end
run(0.2)
local last = run(0.8)
while math.abs(angles[#angles] - target) > tolerance and #mus < trials do
  local k, sm, sa, smm, sma = #mus, 0, 0, 0, 0
  for i = 1, k do sm, sa, smm, sma = sm + mus[i], sa + angles[i], smm + mus[i] ^ 2, sma + mus[i] * angles[i] end
  local b = (k * sma - sm * sa) / (k * smm - sm * sm) -- degrees per unit of friction
  local a0 = (sa - b * sm) / k
  local mu = b > 0 and (target - a0) / b or mus[k]
  last = run(math.max(0.02, math.min(2.0, mu)))
end
local found = mus[#mus]
print(string.format("calibrated: friction %.3f gives %.1f deg after %d trials", found, angles[#angles], #mus))

last:snapshot{ file = "09_slope.png", width = 960, height = 400, camera = "side", color = "z", hide = { "virtual", "meshes" },
               caption = string.format("friction %.3f: %.1f deg", found, angles[#angles]) }
scree.plot{ file = "09_profiles.png", title = "surface of the slumped column, each trial", xlabel = "x [mm]", ylabel = "surface height [mm]",
            series = profiles }
local sorted = {}
for i = 1, #mus do sorted[i] = { mus[i], angles[i] } end
table.sort(sorted, function(a, b) return a[1] < b[1] end)
local sx, sy = {}, {}
for i, p in ipairs(sorted) do sx[i], sy[i] = p[1], p[2] end
-- the straight line through every trial, as the loop used it
local k, sm, sa, smm, sma = #mus, 0, 0, 0, 0
for i = 1, k do sm, sa, smm, sma = sm + mus[i], sa + angles[i], smm + mus[i] ^ 2, sma + mus[i] * angles[i] end
local b = (k * sma - sm * sa) / (k * smm - sm * sm)
local a0 = (sa - b * sm) / k
scree.plot{ file = "09_calibration.png", title = "calibration: angle of repose against friction", xlabel = "grain friction", ylabel = "angle [deg]",
            points = true, series = { { x = sx, y = sy, label = "trials" },
                                      { x = { sx[1], sx[#sx] }, y = { a0 + b * sx[1], a0 + b * sx[#sx] }, label = "line through the trials" },
                                      { x = { sx[1], sx[#sx] }, y = { target, target }, label = "target" } } }

-- what the student should see, checked
local function check(ok, msg, ...)
  if not ok then error(string.format(msg, ...), 2) end
end
-- more friction holds a steeper slope
check(angles[2] > angles[1] + 3, "friction 0.8 gave %.1f deg, hardly more than friction 0.2 (%.1f deg)", angles[2], angles[1])
check(math.abs(angles[#angles] - target) <= tolerance, "no friction within %d trials gave %.1f +- %.1f deg (last: %.3f -> %.1f deg)", trials,
      target, tolerance, found, angles[#angles])
print("lesson 9: OK")
