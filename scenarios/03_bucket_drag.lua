-- The thesis's numerical model (chapter 3) at its smallest: a 1:18 scale dragline bucket made of
-- mesh walls, a free rigid body with the mass, inertia and centre of gravity of appendix A
-- (eq. A.0.8), pulled by two virtual spring cables hitched 0.31 m apart and reeled in at
-- 0.2 m/s, through a settled bed of balls. Logs, against the cg x-coordinate, the force in each
-- cable, the pitch, the cg height, the work done and the mass inside the bucket (§3.3).
--
--   scree run scenarios/03_bucket_drag.lua [--set small=1] [--set speed=0.2] [--set kn=1e6]
--                                          [--set distance=0.4] [--set planar=1] [--set cable_damping=0]
--                                          [--threads 2]
--
-- The bucket, its frame and appendix A's values are in scenarios/lib/bucket.lua. scenarios/dragline.lua
-- is the full study (clumps, inclination, soil cells, symmetry plane).
local args = require("args")                  -- scenarios/lib/args.lua: the --set knobs
local small = args.flag("small", false)
local speed = args.positive("speed", 0.2)
local kn = args.positive("kn", 1e6)          -- softened from the thesis's 1e7 (table 4.1 trade) to run in minutes
local distance = args.positive("distance", small and 0.15 or 0.4)
local planar = args.flag("planar", true)     -- symmetry: no sideways motion, roll or yaw (default on; planar=0 or false frees it)
local cable_damping = args.number("cable_damping", 0)   -- 0: the thesis's pure springs (§3.2); 0.5 calms the stick-slip

local bucket = require("bucket")              -- scenarios/lib/bucket.lua: the bucket's mesh, volume and body
local L = bucket.L
local DEPTH = small and 0.025 or 0.03         -- the lip starts this far below the bed surface
local bed = small and { x = 0.55, y = 0.36, z = 0.06 } or { x = 0.6 + distance, y = 0.45, z = 0.09 }
local rmin, rmax = 0.009, 0.012
if small then rmin, rmax = 0.011, 0.014 end

local w = scree.world{ gravity = { 0, 0, -9.81 }, dt = "auto", safety = 0.8, seed = 7 }
local rock = w:material{ name = "rock", density = 1523, kn = kn, ks = kn, friction = 0.48, local_damping = 0.15 }
local steel = w:material{ name = "steel", density = 7850, kn = 10 * kn, ks = 10 * kn, friction = 0.3 }
w:box{ min = { 0, -bed.y / 2, 0 }, max = { bed.x, bed.y / 2, 1 }, material = steel, open = "top" }

-- 1. the bed: pour a loose cloud, settle it, cut it level
local mean_vol = math.pi * (rmax ^ 4 - rmin ^ 4) / (rmax - rmin) / 3
local n = math.floor(0.6 * bed.x * bed.y * bed.z * 1.15 / mean_vol)
local cloud = n * mean_vol / (0.3 * bed.x * bed.y)
w:generate{ region = { min = { 0, -bed.y / 2, 0.001 }, max = { bed.x, bed.y / 2, 0.001 + cloud } }, material = rock,
            radius = { rmin, rmax }, count = n }
w:run{ time = math.sqrt(2 * cloud / 9.81) + 0.1 }                    -- the fall
local steps = w:solve{ ratio = small and 1e-2 or 2e-3, max_steps = small and 20000 or 80000 }
local cut = {}
for _, b in ipairs(w:balls()) do if b.pos.z > bed.z then cut[#cut + 1] = b end end
for _, b in ipairs(cut) do w:delete(b) end
w:run{ steps = 200 }
print(string.format("bed: %d balls after %d settling steps, %d cut above z = %.3f m; dt = %.3g s", w.ball_count, steps, #cut, bed.z, w.dt))

-- 2. the bucket (scenarios/lib/bucket.lua), placed at the back of the bed with its lip DEPTH below
-- the surface, the grains cleared from its inside and around its walls and teeth
local top = 0
for _, b in ipairs(w:balls()) do top = math.max(top, b.pos.z + b.radius) end
local lip = { L + 0.02, 0, top - DEPTH }
local carved = bucket.carve(w, lip, false)
local B = bucket.build(w, { lip = lip, material = steel, lock = planar and { "y", "roll", "yaw" } or nil })
local shell, bucket_body, inside = B.shell, B.body, B.inside
print(string.format("bucket: %d triangles, measure volume %.2f L, cg at (%.3f, %.3f, %.3f) m; %d grains cleared", shell.triangles,
                    inside.volume * 1e3, bucket_body.pos.x, bucket_body.pos.y, bucket_body.pos.z, carved))

-- 3. the cables: from the hitch points to a drag origin 2 m ahead, at the hitch height
local cables = {}
for k, hitch in ipairs(B.hitches) do
  cables[k] = w:cable{ body = bucket_body, hitch = hitch, anchor = { lip[1] + 2.0, hitch[2], lip[3] + hitch[3] }, stiffness = 2e5, speed = 0,
                       damping = cable_damping }
end

-- pictures beside the .h5 file: a side view cut at the symmetry plane y = 0 (the near half hidden),
-- coloured by speed, and a view that follows the bucket; small runs (the test suite) draw them small
local W, H = 1280, 720
if small then W, H = 320, 180 end
local halve = { point = { 0, 0, 0 }, normal = { 0, -1, 0 } }
local function side(name, caption)
  w:snapshot{ file = name, width = W, height = H, camera = "side", color = "speed", range = { 0, 1.5 * speed }, cut = halve, caption = caption }
end
side("bucket_start.png", "bucket drag, cut at y = 0")

-- let the bucket settle into the surface with slack cables, then reel in
w:run{ time = small and 0.05 or 0.15 }
local log = w:series("bucket")
local x0, fmax, entered = bucket_body.pos.x, 0, 0
local taut_positive = true
local function record(w)
  local q = inside
  local f1, f2 = cables[1].tension, cables[2].tension
  if (cables[1].taut and f1 <= 0) or (cables[2].taut and f2 <= 0) then taut_positive = false end
  fmax = math.max(fmax, f1 + f2)
  entered = q.mass
  log:row{ t = w.time, x = bucket_body.pos.x, z = bucket_body.pos.z, pitch = math.deg(bucket_body.pitch), force1 = f1, force2 = f2,
           work = cables[1].work + cables[2].work, mass = q.mass, count = q.count }
end
-- reel in, ramping the speed up over RAMP s so the cables do not snap taut
local RAMP, t0 = 0.1, w.time
w:every(20, function(w)
  local f = math.min(1, (w.time - t0) / RAMP)
  for _, c in ipairs(cables) do c.speed = f * speed end
end)
w:every({ time = 0.005 }, record)
if not small then   -- a film: frame-numbered side views as the bucket fills
  w:every({ time = (distance / speed) / 12 }, function(w) side("bucket_fill_%04d.png", "bucket drag, cut at y = 0") end)
end
record(w)
w:frame()
w:run{ time = distance / speed + RAMP / 2 }
record(w)
w:frame()

side("bucket_end.png", "bucket drag, cut at y = 0")
bucket.pictures(w, { prefix = "bucket", width = W, height = H, body = bucket_body, inside = inside, series = "bucket",
                     plots = { { { "force1", "force2" }, "forces", "cable force [N]" }, { "pitch", "pitch", "pitch [deg]" },
                               { "z", "cgz", "cg z [m]" }, { "work", "work", "work done by the cables [J]" },
                               { "mass", "mass", "mass inside the bucket [kg]" } } })

local moved = bucket_body.pos.x - x0
print(string.format("dragged %.3f m in %.2f s: peak drag %.1f N, pitch %.1f deg, cg z %.3f m, work %.2f J, mass inside %.3f kg (%d balls)",
                    moved, distance / speed + RAMP / 2, fmax, math.deg(bucket_body.pitch), bucket_body.pos.z, cables[1].work + cables[2].work,
                    inside.mass, inside.count))
local t = w:timers()
print(string.format("mesh contacts %.2f s, measures %.2g s each", t.mesh_forces, inside.seconds))

-- outcomes this scenario asserts
assert(moved > 0.5 * distance, string.format("the bucket moved %.3f m of %.3f m", moved, distance))
assert(entered > 0, "no mass entered the bucket")
assert(taut_positive, "a taut cable reported a non-positive force")
assert(fmax > 0, "the cables never pulled")
print("bucket drag: OK")
