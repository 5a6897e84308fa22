-- Angle of repose of the dragline rock (thesis §5.6, fig. 5.13's retaining-wall test): a column
-- of the rock (clumps of the four shapes on the sieve curve, table 5.1's material for a damping
-- scheme) is poured and settled behind a retaining wall, the wall is taken away, the rock slumps
-- onto a rough floor, and the angle of the slope it leaves is fitted to its surface profile.
--
--   build/scree run scenarios/repose.lua [--set damping=local15|local05|viscous]
--       [--set stiffness=0.1] [--set coarse=1] [--set seed=7] [--set height=0.2] [--set width=0.2]
--       [--set depth=0.1] [--set time=1.5] [--set pictures=1]
--
-- The side walls are frictionless (a slice of a long pile, no wall friction holding it up); the
-- floor has the rock's friction. Writes repose_profile.csv (x, surface height), repose_report.txt
-- (the angle against atan(friction), the dragline's inclination limit) and two side snapshots.
local rocks = require("rock")

local args = require("args")                    -- scenarios/lib/args.lua: the --set knobs
local arg, bad, positive = args.get, args.bad, args.positive

local scheme = arg("damping", "local15")
if rocks.SCHEMES[scheme] == nil then bad("damping", "expected one of local15, local05, viscous") end
local stiff = positive("stiffness", 0.1)
if stiff > 1 then bad("stiffness", "the stiffness factor must be in (0, 1]") end
local coarse = positive("coarse", 1)
local Hc, Wc, D = positive("height", 0.2), positive("width", 0.2), positive("depth", 0.1)
local slump_time = positive("time", 1.5)
local seed = arg("seed", 7)
local pictures = args.flag("pictures", true)
local S = rocks.scheme(scheme, stiff)
local dmax = rocks.dmax(coarse)
if Wc < 4 * dmax or D < 2 * dmax or Hc < 4 * dmax then
  error(string.format("the column (--set width=%.3g, depth=%.3g, height=%.3g m) must be at least 4 x 2 x 4 of the largest rock (%.3g m)", Wc, D, Hc, dmax))
end
local RUN = 3 * Hc              -- the floor reaches this far beyond the wall: room for the run-out

local w = scree.world{ gravity = { 0, 0, -9.81 }, dt = "auto", safety = 0.8, seed = seed }
local _, _, mirror = rocks.materials(w, S)
local base = w:material{ name = "base", density = 7850, kn = S.kn, ks = S.kn, friction = S.friction }
w:plane{ point = { 0, 0, 0 }, normal = { 0, 0, 1 }, material = base }
w:plane{ point = { 0, 0, 0 }, normal = { 1, 0, 0 }, material = mirror }        -- the back of the column
w:plane{ point = { 0, 0, 0 }, normal = { 0, 1, 0 }, material = mirror }
w:plane{ point = { 0, D, 0 }, normal = { 0, -1, 0 }, material = mirror }
local wall = w:mesh{ triangles = { { { Wc, -0.01, -0.01 }, { Wc, D + 0.01, -0.01 }, { Wc, D + 0.01, 2 * Hc } },
                                   { { Wc, -0.01, -0.01 }, { Wc, D + 0.01, 2 * Hc }, { Wc, -0.01, 2 * Hc } } }, material = mirror }
-- the column, poured and settled, cut at its height
local poured, steps = rocks.pour(w, S, { lo = { 0, 0, 0 }, hi = { Wc, D, 0 } }, Hc, { coarse = coarse, solve = 1e-2, settle = 0.25 })
local cut = 0
for _, c in ipairs(w:clumps()) do if c.pos.z > Hc then w:delete(c); cut = cut + 1 end end
w:run{ steps = 200 }
w:solve{ ratio = 1e-2, max_steps = math.ceil(0.1 / w.dt) }
print(string.format("column: %d clumps (%d balls) poured, %d cut above %.3f m, %d settling steps", poured, w.ball_count, cut, Hc, steps))
local function side(name, caption)
  if pictures then
    w:snapshot{ file = name, width = 960, height = 400, camera = "side", color = "speed", range = { 0, 0.5 }, caption = caption }
  end
end
side("repose_column.png", "the column behind its retaining wall")

-- the slump: the wall goes, the rock runs out and comes to rest with the scheme's damping
rocks.set_damping(w, S, false)
wall.pos = { RUN, 0, 0 }                            -- to the far end of the floor, beyond the run-out
local t0 = w.time
w:run{ time = 0.5 * slump_time }
w:solve{ ratio = 1e-3, max_steps = math.ceil(0.5 * slump_time / w.dt) }
local ke = w:energy().kinetic
side("repose_slope.png", string.format("after %.2f s of slump, %s", w.time - t0, scheme))

-- the surface profile: the top of the highest clump in bins of half the largest rock
local bin = 0.5 * dmax
local nb = math.ceil((Wc + RUN) / bin)
local top = {}
for k = 1, nb do top[k] = 0 end
for _, c in ipairs(w:clumps()) do
  local k = math.floor(c.pos.x / bin) + 1
  if k >= 1 and k <= nb then top[k] = math.max(top[k], c.pos.z + 0.5 * c.scale) end
end
-- the slope: a least-squares line through the bins whose surface stands between 20 % and 80 % of
-- the highest, beyond the crest (the rock that did not move stands flat at the column's top)
local hmax = 0
for k = 1, nb do hmax = math.max(hmax, top[k]) end
local sx, sz, sxx, sxz, n = 0, 0, 0, 0, 0
local f = assert(io.open(scree.out .. "/repose_profile.csv", "w"))
f:write("x,height\n")
for k = 1, nb do
  local x = (k - 0.5) * bin
  f:write(string.format("%.5g,%.5g\n", x, top[k]))
  if top[k] > 0.2 * hmax and top[k] < 0.8 * hmax then
    sx, sz, sxx, sxz, n = sx + x, sz + top[k], sxx + x * x, sxz + x * top[k], n + 1
  end
end
f:close()
if n < 3 then error(string.format("the slope has %d bins between 20 and 80 %% of its height: too few to fit (a taller or wider column?)", n)) end
local slope = (n * sxz - sx * sz) / (n * sxx - sx * sx)
local angle = math.deg(math.atan(-slope))
local limit = math.deg(math.atan(S.friction))
local report = {
  string.format("angle of repose: %.1f deg (retaining-wall test, %d bins fitted, slope %.3f)", angle, n, slope),
  string.format("rock: %s scheme, friction %.2f (atan = %.1f deg, the dragline's inclination limit), kn %.3g N/m, sizes x%.3g", scheme,
                S.friction, limit, S.kn, coarse),
  string.format("column %.3g x %.3g x %.3g m, %d clumps; at rest after %.2f s (kinetic %.3g J)", Wc, D, Hc, #w:clumps(), w.time - t0, ke),
}
local rf = assert(io.open(scree.out .. "/repose_report.txt", "w"))
for _, line in ipairs(report) do print(line); rf:write(line, "\n") end
rf:write(string.format("angle %.6g\nlimit %.6g\n", angle, limit))
rf:close()
assert(angle > 0 and angle < 90, "the fitted slope does not fall away from the column")
print("repose: OK")
