-- Lesson 8: the dragline in miniature (docs/tutorial/08_dragline.md).
--
-- Lessons 5-7 put together, as the thesis's numerical model does: a 1:18 scale dragline bucket
-- (a mesh on a free rigid body with the mass and inertia of the real one) sits in a bed of
-- grains and is dragged by two cables reeled in at a steady speed. It digs in, fills, and the
-- cables' pull, the bucket's pitch and the mass inside are logged against its position. The
-- energy budget accounts for the reels' work: what the grains and the bucket gained, what
-- friction and damping took.
--
--   build/scree run scenarios/tutorial/08_dragline.lua [--set distance=0.25] [--set speed=0.2]
--       [--set depth=0.025] [--set planar=1] [--set cable_damping=0] [--set kn=1e6]
--
-- The bucket is scenarios/lib/bucket.lua's; scenarios/03_bucket_drag.lua and scenarios/dragline.lua
-- are the full-size versions. Leaves 08_side.png (a side view cut at the bucket's symmetry plane),
-- 08_follow.png (the bucket and the grains it holds) and plots of the cable force, the pitch
-- and the mass inside against the bucket's position (08_forces.png, 08_pitch.png, 08_mass.png).
local args = require("args") -- scenarios/lib/args.lua: the --set knobs
local bucket = require("bucket") -- scenarios/lib/bucket.lua: the bucket's mesh, volume and body

local distance = args.positive("distance", 0.25) -- drag distance, m
local speed = args.positive("speed", 0.2) -- reel-in speed, m/s
local depth = args.positive("depth", 0.025) -- the lip starts this far below the surface, m
local planar = args.flag("planar", true) -- lock the bucket to the x-z plane (no sideways motion, roll or yaw)
local cable_damping = args.number("cable_damping", 0) -- 0: pure spring cables (the thesis)
local kn = args.positive("kn", 1e6) -- grain stiffness, N/m (the thesis: 1e7; softer runs faster)
if depth > 0.05 then args.bad("depth", "the lip may start at most 0.05 m below the surface of this 0.06 m bed") end

local g = 9.81
local bed = { x = 0.4 + distance, y = 0.36, z = 0.06 }
local w = scree.world{ gravity = { 0, 0, -g }, dt = "auto", safety = 0.8, seed = 7 }
local rock = w:material{ name = "rock", density = 1523, kn = kn, ks = kn, friction = 0.48, local_damping = 0.15 }
local steel = w:material{ name = "steel", density = 7850, kn = 10 * kn, ks = 10 * kn, friction = 0.3 }
w:box{ min = { 0, -bed.y / 2, 0 }, max = { bed.x, bed.y / 2, 1 }, material = steel, open = "top" }

-- 1. the bed (lesson 3): a loose cloud, its fall, a settle, cut level at bed.z
local rmin, rmax = 0.011, 0.014
local mean_volume = math.pi * (rmax ^ 4 - rmin ^ 4) / (rmax - rmin) / 3
local n = math.floor(0.6 * bed.x * bed.y * bed.z * 1.15 / mean_volume)
local cloud = n * mean_volume / (0.3 * bed.x * bed.y)
w:generate{ region = { min = { 0, -bed.y / 2, 0.001 }, max = { bed.x, bed.y / 2, 0.001 + cloud } }, material = rock, radius = { rmin, rmax },
            count = n }
w:run{ time = math.sqrt(2 * cloud / g) + 0.1 }
w:solve{ ratio = 1e-2, max_steps = 20000 }
local cut = w:balls{ region = { min = { -1, -1, bed.z }, max = { 2, 1, 2 } } }
cut:delete()
w:run{ steps = 200 }

print(string.format("bed: %d grains of %.3f kg, cut level at %.3f m; dt %.3g s", w.ball_count, w:balls():mass(), bed.z, w.dt))

-- 2. the bucket at the back of the bed, its lip `depth` below the surface, the grains in its way cleared
local top = 0
for _, b in ipairs(w:balls()) do top = math.max(top, b.pos.z + b.radius) end
local lip = { bucket.L + 0.02, 0, top - depth }
local cleared = bucket.carve(w, lip, false)
local B = bucket.build(w, { lip = lip, material = steel, lock = planar and { "y", "roll", "yaw" } or nil })
local body, inside = B.body, B.inside
print(string.format("bucket: %.3f kg, %d triangles, its volume %.2f L, the lip %.3f m below the surface; %d grains cleared", body.mass,
                    B.shell.triangles, 1e3 * inside.volume, depth, cleared))

-- 3. the cables from the hitches to a drag origin 2 m ahead; the bucket settles in on slack cables
local cables = {}
for k, hitch in ipairs(B.hitches) do
  cables[k] = w:cable{ body = body, hitch = hitch, anchor = { lip[1] + 2.0, hitch[2], lip[3] + hitch[3] }, stiffness = 2e5, speed = 0,
                       damping = cable_damping }
end
w:run{ time = 0.05 }

-- 4. the drag: the reels ramp to `speed` over 0.1 s; log every 5 ms; the energy budget from here
local e0 = w:energy()
local total0 = e0.total
local log = w:series("bucket")
local x0 = body.pos.x
local fmax, pull_sum, pull_n, half_mass = 0, 0, 0, nil
local function record(w)
  local f1, f2 = cables[1].tension, cables[2].tension
  fmax = math.max(fmax, f1 + f2)
  pull_sum, pull_n = pull_sum + cables[1].force.x + cables[2].force.x, pull_n + 1
  if not half_mass and body.pos.x - x0 > distance / 2 then half_mass = inside.mass end
  log:row{ t = w.time, x = body.pos.x, z = body.pos.z, pitch = math.deg(body.pitch), force = f1 + f2, mass = inside.mass }
end
local RAMP, t0 = 0.1, w.time
w:every(20, function(w)
  local f = math.min(1, (w.time - t0) / RAMP)
  for _, c in ipairs(cables) do c.speed = f * speed end
end)
w:every({ time = 0.005 }, record)
local halve = { point = { 0, 0, 0 }, normal = { 0, -1, 0 } }
record(w)
w:run{ time = distance / speed + RAMP / 2 }
record(w)
local e = w:energy()
local moved = body.pos.x - x0
local mean_pull = pull_sum / pull_n
local work = e.boundary - e0.boundary
local drift = e.total - total0
print(string.format("dragged %.3f m in %.2f s: mean pull %.1f N, peak %.1f N; pitch %.1f deg; %.3f kg inside (%d grains), %.3f kg half way",
                    moved, distance / speed + RAMP / 2, mean_pull, fmax, math.deg(body.pitch), inside.mass, inside.count, half_mass or 0))
print(string.format("energy: the reels did %.3f J; friction took %.3f J, damping %.3f J, the rest is kinetic, potential and spring "
                    .. "energy; the budget is off by %.4f J (%.2f %% of the work)", work, e.friction - e0.friction, e.damping - e0.damping,
                    drift, 100 * math.abs(drift) / work))

w:snapshot{ file = "08_side.png", width = 960, height = 540, camera = "side", color = "speed", range = { 0, 1.5 * speed }, cut = halve,
            caption = "the dragline bucket after the drag, cut at y = 0" }
bucket.pictures(w, { prefix = "08", width = 960, height = 540, body = body, inside = inside, series = "bucket",
                     plots = { { "force", "forces", "cable force, both cables [N]" }, { "pitch", "pitch", "pitch [deg]" },
                               { "mass", "mass", "mass inside the bucket [kg]" } } })

-- what the student should see, checked
local function check(ok, msg, ...)
  if not ok then error(string.format(msg, ...), 2) end
end
check(moved > 0.7 * distance, "the bucket moved %.3f m of the %.3f m the reels wound in", moved, distance)
check(inside.mass > 0 and half_mass and inside.mass >= half_mass, "the bucket should fill as it goes (%.3f kg half way, %.3f kg at the end)",
      half_mass or 0, inside.mass)
-- the reels' work goes somewhere: the budget closes to the first-order error of the dissipation
-- terms, a few per cent of the energy that flowed
check(math.abs(drift) < 0.05 * work, "the energy budget is off by %.3f J, %.1f %% of the reels' work %.3f J", drift, 100 * math.abs(drift) / work,
      work)
print("lesson 8: OK")
