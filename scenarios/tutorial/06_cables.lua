-- Lesson 6: a rigid body pulled by cables (docs/tutorial/06_cables.md).
--
-- A steel tray (a mesh of ten triangles carried by a free rigid body) hangs from four virtual
-- cables, springs reeled in from fixed anchors above its corners. Hanging still, the cables
-- carry its weight; grains poured into it add theirs, so the cables weigh them like a scale.
-- Then the four reels wind in: the tray rises at the reel speed and the cables' work lifts the
-- weight of the tray and the grains.
--
--   build/scree run scenarios/tutorial/06_cables.lua [--set n=300] [--set tray_mass=2]
--       [--set stiffness=2000] [--set cable_damping=0.5] [--set speed=0.05] [--set lift=1]
--
-- Leaves 06_tray.png (the tray on its cables) and 06_forces.png (what the cables carry against
-- time) in the output folder.
local args = require("args") -- scenarios/lib/args.lua: the --set knobs

local n = math.floor(args.positive("n", 300)) -- grains poured into the tray
local tray_mass = args.positive("tray_mass", 2.0) -- kg
local stiffness = args.positive("stiffness", 2000) -- each cable, N/m
local cable_damping = args.number("cable_damping", 0.5) -- critical-damping ratio of each cable's dashpot
local speed = args.positive("speed", 0.05) -- reel-in speed while lifting, m/s
local lift = args.positive("lift", 1.0) -- simulated seconds of lifting
if cable_damping < 0 then args.bad("cable_damping", "a damping ratio is >= 0") end

local g = 9.81
local w = scree.world{ gravity = { 0, 0, -g }, dt = "auto", safety = 0.5, seed = 4 }
local rock = w:material{ name = "rock", density = 2650, kn = 1e5, ks = 1e5, friction = 0.5, local_damping = 0.3 }
local steel = w:material{ name = "steel", density = 7850, kn = 1e5, ks = 1e5, friction = 0.4 }
w:contact{ between = { rock, rock }, damping = { viscous = { normal = 0.3, shear = 0 } } }
w:contact{ between = { rock, steel }, damping = { viscous = { normal = 0.3, shear = 0 } } }

-- the tray: an open box 0.2 x 0.2 x 0.05 m, its floor at z = 0.3 m; normals face the inside
local A, H, Z = 0.1, 0.05, 0.3
local function quad(t, a, b, c, d) t[#t + 1] = { a, b, c }; t[#t + 1] = { a, c, d } end
local tris = {}
quad(tris, { -A, -A, 0 }, { A, -A, 0 }, { A, A, 0 }, { -A, A, 0 }) -- floor
quad(tris, { -A, -A, 0 }, { -A, A, 0 }, { -A, A, H }, { -A, -A, H }) -- x-
quad(tris, { A, -A, 0 }, { A, -A, H }, { A, A, H }, { A, A, 0 }) -- x+
quad(tris, { -A, -A, 0 }, { -A, -A, H }, { A, -A, H }, { A, -A, 0 }) -- y-
quad(tris, { -A, A, 0 }, { A, A, 0 }, { A, A, H }, { -A, A, H }) -- y+
local shell = w:mesh{ triangles = tris, material = steel, pos = { 0, 0, Z } }
-- an open mesh bounds no solid: give the body its mass, centre of gravity and inertia (a box of
-- the tray's size, in the mesh frame)
local m = tray_mass
local tray = w:body{ walls = shell, mass = m, cg = { 0, 0, H / 3 },
                     inertia = { { m * (4 * A * A + H * H) / 12, 0, 0 }, { 0, m * (4 * A * A + H * H) / 12, 0 }, { 0, 0, m * 8 * A * A / 12 } } }

-- four cables from the rim's corners to anchors 0.7 m above them
local cables = {}
for _, c in ipairs({ { -A, -A }, { A, -A }, { A, A }, { -A, A } }) do
  cables[#cables + 1] = w:cable{ body = tray, hitch = { c[1], c[2], H }, anchor = { c[1], c[2], Z + H + 0.7 }, stiffness = stiffness,
                                 damping = cable_damping }
end

-- what the cables carry (the upward pull on the tray) and what the body weighs
local function pull()
  local f = 0
  for _, c in ipairs(cables) do f = f + c.force.z end
  return f
end
local t, f = {}, {}
w:every(20, function(w) t[#t + 1], f[#f + 1] = w.time, pull() end)

-- 1. the empty tray drops onto its cables (they start taut at zero tension) and comes to rest
w:run{ time = 0.5 }
local empty = pull()
local stretch = cables[1].length - cables[1].rest
print(string.format("empty: the cables pull %.3f N, the tray weighs %.3f N; each stretched %.2f mm (m g / 4k = %.2f mm)", empty, m * g,
                    1e3 * stretch, 1e3 * m * g / (4 * stiffness)))

-- 2. grains poured in from just above; the tray swings, the grains settle, the cables weigh them
local grains = w:generate{ region = { min = { -A + 0.005, -A + 0.005, tray.pos.z + 0.01 }, max = { A - 0.005, A - 0.005, tray.pos.z + 0.2 } },
                           material = rock, radius = { 0.005, 0.007 }, count = n }
local load = grains:mass()
w:run{ time = 0.4 }
w:solve{ ratio = 1e-2, max_steps = 40000 }
w:run{ time = 0.2 } -- the tray's own swing dies out on the cable dashpots
local full = pull()
print(string.format("loaded: %d grains of %.3f kg; the cables pull %.3f N, tray and grains weigh %.3f N", #grains, load, full,
                    (m + load) * g))

-- 3. the reels wind in together; the tray and its load rise at the reel speed
local z0, work0, t_lift = tray.pos.z, 0, w.time
for _, c in ipairs(cables) do work0 = work0 + c.work end
for _, c in ipairs(cables) do c.speed = speed end
w:run{ time = lift }
for _, c in ipairs(cables) do c.speed = 0 end
w:run{ time = 0.3 }
local rise = tray.pos.z - z0
local work = -work0
for _, c in ipairs(cables) do work = work + c.work end
local lifted = (m + load) * g * rise
print(string.format("lifted %.4f m in %.2f s (reels: %.4f m); the cables did %.4f J of work, the load's potential energy grew %.4f J", rise,
                    lift, speed * lift, work, lifted))

w:snapshot{ file = "06_tray.png", width = 960, height = 720, camera = "iso", color = "sand", caption = "a tray of grains on four cables" }
scree.plot{ file = "06_forces.png", title = "what the four cables carry", xlabel = "t [s]", ylabel = "upward pull on the tray [N]",
            series = { { x = t, y = f, label = "sum of cable.force.z" }, { x = { 0, t[#t] }, y = { m * g, m * g }, label = "tray weight" },
                       { x = { 0, t[#t] }, y = { (m + load) * g, (m + load) * g }, label = "tray + grains weight" },
                       { x = { t_lift, t_lift }, y = { 0, (m + load) * g }, label = "reels start" } } }

-- what the student should see, checked
local function check(ok, msg, ...)
  if not ok then error(string.format(msg, ...), 2) end
end
-- at rest the cables carry the weight (the dashpots have died out: 0.5 s is several periods of
-- 2 pi sqrt(m / 4k) = 0.1 s)
check(math.abs(empty - m * g) < 0.005 * m * g, "the cables carry %.3f N of the empty tray's %.3f N", empty, m * g)
check(math.abs(stretch - m * g / (4 * stiffness)) < 0.01 * stretch, "a cable stretched %.4g m, not m g / 4k = %.4g m", stretch,
      m * g / (4 * stiffness))
-- loaded, they carry the grains too: the balls' contact forces act on the body through its mesh
check(math.abs(full - (m + load) * g) < 0.01 * (m + load) * g, "the cables carry %.3f N; tray and grains weigh %.3f N", full, (m + load) * g)
-- lifting: once the motion is steady the stretch is the same as at rest, so the tray rises as
-- far as the reels wind in; the work goes into potential energy (the start and stop of the
-- motion cost a little kinetic energy, damped out)
check(math.abs(rise - speed * lift) < 0.02 * speed * lift, "the tray rose %.4f m, the reels wound in %.4f m", rise, speed * lift)
check(math.abs(work - lifted) < 0.03 * lifted, "the cables did %.4f J; lifting the load takes %.4f J", work, lifted)
print("lesson 6: OK")
