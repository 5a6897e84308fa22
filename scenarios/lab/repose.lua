-- Angle of repose of the rock (thesis §5.6), both ways of fig. 5.13:
--   method=funnel (the thesis's test, §5.6.1): a given mass of rock falls into a conical funnel of
--     a given outlet diameter whose outlet stands a given height above a rough floor; it runs
--     out onto the floor and heaps up; the angle is fitted to the heap's surface all round.
--   method=wall (the retaining wall): a column of rock settled behind a wall in a slot with
--     frictionless sides; the wall is taken away, the column slumps, and the angle is fitted to
--     the slope it leaves (as scenarios/repose.lua).
-- In theory both give the same angle, set by the internal friction (§5.6).
--
--   build/scree run scenarios/lab/repose.lua [--set method=funnel|wall] [--set size=tiny|small|full]
--       [--set friction=0.48] [--set amount=KG] [--set outlet=D] [--set drop=H] [--set rounds=4] [--set mass=union|sum]
--       [--set damping=local15] [--set stiffness=F] [--set seed=7]
--
-- funnel: `amount` kg of rock (default: about 900 rocks at size tiny, 2500 small, 5000 full),
-- outlet `outlet` m across (default 3.5 of the largest rocks), the outlet `drop` m above the floor
-- (default the height of the heap the amount makes at 40 degrees: the heap's tip reaches the
-- outlet, as in a fixed-funnel test, and the rock does not fall far), poured in `rounds` loose
-- clouds one after the other; the funnel's wall
-- is steel (friction 0.3) at 30 degrees from the vertical. wall: the column 7 x 3.5 x 7 of the
-- largest rocks (times the size's scale). The floor has the rock's friction. Writes
-- repose_<method>.png (a side view with the fitted slope drawn on it), repose_<method>_profile.png
-- (the surface cells and the fitted line) and repose_<method>.txt, and ends with
--   result: angle=... method=... friction=... cells=... atan_friction=...
local lab = require("lab")
local args = lab.args

local P = lab.size()
if P.particles ~= "rock" then args.bad("particles", "the repose test pours the rock (particles=rock)") end
local S = lab.scheme(P)
local method = args.choice("method", "funnel", { "funnel", "wall" })
local t0 = scree.clock()
local w, M = lab.world(P, S)
w:plane{ point = { 0, 0, 0 }, normal = { 0, 0, 1 }, material = M.base }
local bin = 0.5 * P.dmax
local fit, view, ribbons, extra, cells

if method == "funnel" then
  -- the rock that is poured: the amount, in rocks of the mix
  lab.particles(w, P)                                 -- (reads the shapes' volumes into lab.templates)
  local n_default = ({ tiny = 900, small = 2500, full = 5000 })[P.name]
  local v_rock = 0
  for _, s in ipairs(lab.rock.SHAPES) do v_rock = v_rock + s[2] * lab.templates[s[1]] end
  local d3 = 0
  local pts = lab.rock.psd(P.coarse)
  for i = 2, #pts do
    local a, b, f = pts[i - 1][1], pts[i][1], pts[i][2] - pts[i - 1][2]
    d3 = d3 + f * (b ^ 4 - a ^ 4) / (4 * (b - a))
  end
  local m_rock = S.density * v_rock * d3
  local amount = args.positive("amount", n_default * m_rock)
  local count = math.ceil(amount / m_rock)
  -- the heap it makes at 40 degrees (bulk solid share 0.48), and the funnel above it
  local heap_v = count * v_rock * d3 / 0.48
  local heap_r = (3 * heap_v / (math.pi * math.tan(math.rad(40)))) ^ (1 / 3)
  local heap_h = heap_r * math.tan(math.rad(40))
  local ro = 0.5 * args.positive("outlet", 3.5 * P.dmax)
  local zo = args.positive("drop", heap_h)
  local cone = math.rad(30)                             -- the funnel's wall from the vertical
  local rt = math.max(2.2 * ro, ro + 2 * P.dmax)
  local zt = zo + (rt - ro) / math.tan(cone)
  local tris, n = {}, 32
  for i = 0, n - 1 do
    local a, b = 2 * math.pi * i / n, 2 * math.pi * (i + 1) / n
    local p0, q0 = { ro * math.cos(a), ro * math.sin(a), zo }, { ro * math.cos(b), ro * math.sin(b), zo }
    local p1, q1 = { rt * math.cos(a), rt * math.sin(a), zt }, { rt * math.cos(b), rt * math.sin(b), zt }
    tris[#tris + 1] = { p0, q0, q1 }
    tris[#tris + 1] = { p0, q1, p1 }
  end
  w:mesh{ triangles = tris, material = M.steel }
  -- the rock, poured in `rounds` loose clouds over the funnel's mouth, each held by a sleeve
  -- while it falls in and released once the one before has fallen (one tall cloud's top rocks
  -- would land at over 5 m/s: the rock is poured, not thrown)
  local rounds = args.get("rounds", 4)
  if math.type(rounds) ~= "integer" or rounds < 1 then args.bad("rounds", "expected a whole number of pours >= 1") end
  local half = rt / math.sqrt(2) - 0.5 * P.dmax
  local area = 4 * half * half
  local per = math.ceil(count / rounds)
  local cloud = per * (math.pi / 6) * d3 / (0.25 * area)   -- loose: a quarter rock by volume
  -- the sleeve holds all of it, should the rock stand above the mouth between the pours
  lab.cylinder(w, { radius = rt, z0 = zt - 0.001, height = rounds * cloud + 0.02, material = M.steel, floor = false })
  print(string.format("funnel: outlet %.3g m across %.3g m above the floor, mouth %.3g m across at %.3g m; %d rocks (%.3g kg) over it in %d clouds of %.3g m",
                      2 * ro, zo, 2 * rt, zt, count, count * m_rock, rounds, cloud))
  -- the pour: the scheme's damping while the rock runs (the test runs as the dragline does), until
  -- the funnel is empty and the heap at rest
  lab.set_damping(w, S, false)
  local left = count
  for _ = 1, rounds do
    local k = math.min(per, left)
    if k <= 0 then break end
    local base = zt                               -- above the mouth, or above the rock where it stands higher
    for _, c in ipairs(w:clumps()) do base = math.max(base, c.pos.z + 0.5 * c.scale) end
    lab.generate(w, P, { -half, -half, base + 0.005 }, { half, half, base + 0.005 + cloud }, k)
    left = left - k
    lab.set_damping(w, S, false)
    w:run{ time = math.sqrt(2 * (cloud + zt - zo) / 9.81) }   -- the cloud's top down to the outlet
  end
  w:run{ time = math.sqrt(2 * zo / 9.81) }
  local inside
  for _ = 1, 20 do
    inside = 0
    for _, c in ipairs(w:clumps()) do if c.pos.z > zo - 0.5 * P.dmax then inside = inside + 1 end end
    if inside == 0 then break end
    w:run{ time = 0.1 }
  end
  lab.check(inside == 0, "%d rocks still stand in the funnel after %.2f s: it arches (a wider outlet?)", inside, w.time)
  w:solve{ ratio = P.solve, max_steps = math.ceil(P.settle / w.dt) }
  -- the heap's axis: the centroid of the rock; its surface in 8 sectors about it
  local cx, cy, m = 0, 0, 0
  for _, c in ipairs(w:clumps()) do cx, cy, m = cx + c.mass * c.pos.x, cy + c.mass * c.pos.y, m + c.mass end
  cx, cy = cx / m, cy / m
  cells = lab.surface(w, bin, function(b) return math.sqrt((b.pos.x - cx) ^ 2 + (b.pos.y - cy) ^ 2) end,
                            function(b) return math.floor((math.atan(b.pos.y - cy, b.pos.x - cx) + math.pi) / (2 * math.pi) * 8) % 8 + 1 end, 8)
  fit = lab.fit_slope(cells)
  -- the fitted cone on the picture: the line on both sides of the axis, in front of the heap
  local r1, r2 = (fit.intercept - 0.85 * fit.hmax) / -fit.slope, (fit.intercept - 0.1 * fit.hmax) / -fit.slope
  local z1, z2 = fit.intercept + fit.slope * r1, fit.intercept + fit.slope * r2
  ribbons = { { { cx + r1, z1 }, { cx + r2, z2 } }, { { cx - r1, z1 }, { cx - r2, z2 } } }
  view = { xlo = cx - 1.2 * r2, xhi = cx + 1.2 * r2, zlo = 0, zhi = zt + 0.05, y = cy - r2 - P.dmax }
  extra = { { "amount", count * m_rock }, { "outlet", 2 * ro }, { "drop", zo } }
else
  -- the column behind its retaining wall, in a slot with frictionless sides
  local s = 7 * P.dmax * P.scale
  local Wc, Dc, Hc = s, 0.5 * s, s
  local RUN = 3 * Hc
  w:plane{ point = { 0, 0, 0 }, normal = { 1, 0, 0 }, material = M.mirror }
  w:plane{ point = { 0, 0, 0 }, normal = { 0, 1, 0 }, material = M.mirror }
  w:plane{ point = { 0, Dc, 0 }, normal = { 0, -1, 0 }, material = M.mirror }
  local gate = w:mesh{ triangles = { { { Wc, -0.01, -0.01 }, { Wc, Dc + 0.01, -0.01 }, { Wc, Dc + 0.01, 3 * Hc } },
                                     { { Wc, -0.01, -0.01 }, { Wc, Dc + 0.01, 3 * Hc }, { Wc, -0.01, 3 * Hc } } }, material = M.mirror }
  local poured = lab.rock.pour(w, S, { lo = { 0, 0, 0 }, hi = { Wc, Dc, 0 } }, Hc, { coarse = P.coarse, solve = P.solve, settle = 0.5 * P.settle,
                                                                                           shapes = M.shapes })
  lab.strike(w, P, Hc)
  print(string.format("wall: a column %.3g x %.3g x %.3g m, %d rocks poured, %d standing", Wc, Dc, Hc, poured, #w:clumps()))
  lab.set_damping(w, S, false)
  gate.pos = { RUN, 0, 0 }                      -- to the far end of the floor, beyond the run-out
  w:run{ time = 0.4 }
  w:solve{ ratio = P.solve, max_steps = math.ceil(P.settle / w.dt) }
  cells = lab.surface(w, bin, function(b) return b.pos.x end)
  fit = lab.fit_slope(cells)
  local x1, x2 = (fit.intercept - 0.9 * fit.hmax) / -fit.slope, (fit.intercept - 0.1 * fit.hmax) / -fit.slope
  ribbons = { { { x1, fit.intercept + fit.slope * x1 }, { x2, fit.intercept + fit.slope * x2 } } }
  view = { xlo = 0, xhi = math.max(x2 + P.dmax, 1.5 * Wc), zlo = 0, zhi = 1.2 * Hc, y = -0.02 }
  extra = { { "column", Hc } }
end
local angle = fit.angle
local limit = math.deg(math.atan(S.friction))

-- the picture, with the fitted slope drawn on it, and the profile
for _, r in ipairs(ribbons) do lab.ribbon(w, r[1], r[2], view.y, 0.012 * (view.zhi - view.zlo)) end
local W, Hp = P.picture[1], P.picture[2]
w:snapshot{ file = "repose_" .. method .. ".png", width = W, height = Hp, color = "z", camera = lab.side_camera(view.xlo, view.xhi, view.zlo, view.zhi, W / Hp),
            caption = string.format("angle of repose %.1f deg (%s, friction %.2f)", angle, method, S.friction) }
local xs, zs, ax, az = {}, {}, {}, {}
for i = 1, #fit.x do xs[i], zs[i] = 1e3 * fit.x[i], 1e3 * fit.z[i] end
for i, c in ipairs(cells) do ax[i], az[i] = 1e3 * c.x, 1e3 * c.z end
local lx = { xs[1], xs[1] }
for _, x in ipairs(xs) do lx[1], lx[2] = math.min(lx[1], x), math.max(lx[2], x) end
scree.plot{ file = "repose_" .. method .. "_profile.png", points = true,
            title = string.format("%s: angle of repose %.1f deg from %d surface cells", method, angle, fit.n),
            xlabel = method == "funnel" and "distance from the heap's axis [mm]" or "x beyond the column's back [mm]", ylabel = "surface height [mm]",
            series = { { x = ax, y = az, label = method == "funnel" and "surface (median of 8 sectors)" or "surface" },
                       { x = xs, y = zs, label = "the cells fitted: 20-80 % of the height" },
                       { x = lx, y = { 1e3 * fit.intercept + fit.slope * lx[1], 1e3 * fit.intercept + fit.slope * lx[2] },
                         label = string.format("fitted: %.1f deg", angle) } } }
local f = assert(io.open(scree.out .. "/repose_" .. method .. ".txt", "w"))
f:write(string.format("angle %.6g\nmethod %s\nfriction %.6g\natan_friction %.6g\ncells %d\nsize %s\n", angle, method, S.friction, limit, fit.n, P.name))
f:close()

-- what a pile of frictional rock must show: a slope that falls away from the crest, no steeper
-- than the angle its grains can hold in a free face (interlocking clumps stand steeper than
-- atan(friction), so the bound is 70 degrees), and not flatter than 10 degrees with friction 0.3 or more
lab.check(angle > 0 and angle < 70, "the fitted slope (%.1f deg) does not fall away from the crest at a standing angle", angle)
if S.friction >= 0.3 then lab.check(angle > 10, "rock of friction %.2f slumped to %.1f deg: flatter than any frictional pile", S.friction, angle) end
print(string.format("repose: %.1f s of wall time", scree.clock() - t0))
local res = { { "angle", angle }, { "method", method }, { "friction", S.friction }, { "cells", fit.n }, { "atan_friction", limit } }
for _, kv in ipairs(extra) do res[#res + 1] = kv end
res[#res + 1] = { "size", P.name }
lab.result(res)
