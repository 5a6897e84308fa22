-- Lesson 7: the mass inside a moving mesh (docs/tutorial/07_measure.md).
--
-- A measure counts the grains whose centres lie inside a closed mesh, wherever the mesh is: the
-- thesis weighs the rock in a dragline bucket this way. Here the mesh is a virtual box (it
-- touches nothing) lowered at a steady speed through a settled bed, like a core sampler. The
-- mass it holds grows as it sinks in, as the bulk density times its immersed volume, and
-- levels off once it is under the surface.
--
--   build/scree run scenarios/tutorial/07_measure.lua [--set n=700] [--set speed=0.15]
--       [--set width=0.05] [--set height=0.03] [--set seed=8]
--
-- Leaves 07_sampler.png (the bed with the sampler and the grains it holds) and 07_mass.png (the
-- mass inside against the depth) in the output folder.
local args = require("args") -- scenarios/lib/args.lua: the --set knobs

local n = math.floor(args.positive("n", 700))
local speed = args.positive("speed", 0.15) -- the sampler's descent, m/s
local width = args.positive("width", 0.05) -- the sampler's side, m
local height = args.positive("height", 0.03) -- the sampler's height, m
local seed = math.floor(args.number("seed", 8))
local L = 0.1
if width > L then args.bad("width", string.format("the sampler must fit in the %.2f m box", L)) end

-- 1. a bed, poured and left to settle (lesson 3)
local w = scree.world{ gravity = { 0, 0, -9.81 }, dt = "auto", safety = 0.5, seed = seed }
local rock = w:material{ name = "rock", density = 2650, kn = 1e6, ks = 1e6, friction = 0.5, local_damping = 0.5 }
w:contact{ between = { rock, rock }, damping = { viscous = { normal = 0.2, shear = 0 } } }
local steel = w:material{ name = "steel", density = 7850, kn = 1e6, ks = 1e6, friction = 0.5 }
w:contact{ between = { rock, steel }, damping = { viscous = { normal = 0.2, shear = 0 } } }
w:box{ min = { 0, 0, 0 }, max = { L, L, 1 }, material = steel, open = "top" }
local mean_volume = math.pi * (0.006 ^ 4 - 0.004 ^ 4) / 0.002 / 3
local cloud = n * mean_volume / (0.25 * L * L)
local bed = w:generate{ region = { min = { 0, 0, 0.001 }, max = { L, L, 0.001 + cloud } }, material = rock, radius = { 0.004, 0.006 }, count = n }
-- the fall, and time to come to rest (nearly: the sampler touches nothing, it need not be still)
w:run{ time = math.sqrt(2 * cloud / 9.81) + 0.5 }
-- the surface: where the grains' tops stand, on average, in the top layer
local zs = {}
for i, b in ipairs(bed) do zs[i] = b.pos.z + b.radius end
table.sort(zs)
local surface = zs[math.floor(0.97 * #zs)]
-- the bulk density of the bed's middle (away from the floor's and the surface's layering), from
-- the grains whose centres lie in it: mass over volume, as the sampler will count them
local lo, hi = 0.25 * surface, 0.75 * surface
local middle = 0
for _, b in ipairs(bed) do if b.pos.z > lo and b.pos.z < hi then middle = middle + b.mass end end
local bulk = middle / (L * L * (hi - lo))
print(string.format("bed: %d grains, surface at %.4f m; bulk density of its middle %.0f kg/m^3 (solid fraction %.3f); dt %.3g s", #bed,
                    surface, bulk, bulk / 2650, w.dt))

-- 2. the sampler: a closed box mesh, virtual (contact = false), moving down at `speed`; its
-- bottom starts 1 cm above the surface and stops 5 mm above the floor
local function box_triangles(a, b)
  local c = { { a[1], a[2], a[3] }, { b[1], a[2], a[3] }, { b[1], b[2], a[3] }, { a[1], b[2], a[3] },
              { a[1], a[2], b[3] }, { b[1], a[2], b[3] }, { b[1], b[2], b[3] }, { a[1], b[2], b[3] } }
  local faces = { { 1, 4, 3, 2 }, { 5, 6, 7, 8 }, { 1, 2, 6, 5 }, { 2, 3, 7, 6 }, { 3, 4, 8, 7 }, { 4, 1, 5, 8 } } -- outward
  local t = {}
  for _, f in ipairs(faces) do
    t[#t + 1] = { c[f[1]], c[f[2]], c[f[3]] }
    t[#t + 1] = { c[f[1]], c[f[3]], c[f[4]] }
  end
  return t
end
local half = width / 2
local start = surface + 0.01
local sampler = w:mesh{ triangles = box_triangles({ -half, -half, 0 }, { half, half, height }), pos = { L / 2, L / 2, start },
                        vel = { 0, 0, -speed }, contact = false }
local q = w:measure{ mesh = sampler }
local travel = start - 0.005
print(string.format("sampler: %.3f x %.3f x %.3f m (%.3g L), closed %s, moving down %.3f m at %.3f m/s", width, width, height,
                    1e3 * q.volume, tostring(sampler.closed), travel, speed))

-- every 2 ms: the mass inside, and the same counted in Lua from the grains' centres
local depth, mass, expected = {}, {}, {}
local worst_count = 0
w:every({ time = 0.002 }, function(w)
  local p = sampler.pos
  local count, m = 0, 0
  for _, b in ipairs(bed) do
    local c = b.pos
    if c.x > p.x - half and c.x < p.x + half and c.y > p.y - half and c.y < p.y + half and c.z > p.z and c.z < p.z + height then
      count, m = count + 1, m + b.mass
    end
  end
  worst_count = math.max(worst_count, math.abs(count - q.count))
  local d = surface - p.z -- how far the sampler's bottom is below the surface
  depth[#depth + 1], mass[#mass + 1] = 1e3 * d, 1e3 * q.mass
  expected[#expected + 1] = 1e3 * bulk * width * width * math.max(0, math.min(d, height))
end)
w:run{ time = travel / speed }
sampler.vel = { 0, 0, 0 }
local immersed = bulk * q.volume
-- the mean of what it held while wholly under the surface
local full, samples = 0, 0
for i, d in ipairs(depth) do
  if d > 1e3 * height then full, samples = full + mass[i] / 1e3, samples + 1 end
end
full = full / samples
print(string.format("under the surface it held %.2f g on average (at the bottom: %d grains, %.2f g); bulk density x volume %.2f g",
                    1e3 * full, q.count, 1e3 * q.mass, 1e3 * immersed))

w:snapshot{ file = "07_sampler.png", width = 960, height = 720, camera = "iso", color = { field = "inside", measure = q }, hide = "none",
            cut = { point = { 0, L / 2, 0 }, normal = { 0, -1, 0 } }, caption = "the sampler (translucent) and the grains it holds, cut at y = L/2" }
scree.plot{ file = "07_mass.png", title = "mass inside a sampler lowered through the bed", xlabel = "depth of the sampler's bottom [mm]",
            ylabel = "mass inside [g]", series = { { x = depth, y = mass, label = "measure q.mass" },
                                                   { x = depth, y = expected, label = "bulk density x immersed volume" } } }

-- what the student should see, checked
local function check(ok, msg, ...)
  if not ok then error(string.format(msg, ...), 2) end
end
check(sampler.closed, "the sampler's mesh should be closed")
check(math.abs(q.volume - width * width * height) < 1e-9, "the sampler's volume %.6g m^3 is not %.6g m^3", q.volume, width * width * height)
-- the measure counts exactly the grains whose centres lie inside
check(worst_count == 0, "the measure and the count by hand differ by %d grains", worst_count)
check(mass[1] == 0, "the sampler held %.3g g before it touched the bed", mass[1])
-- under the surface it holds the bulk density times its volume, on average, to the graininess of
-- a sample of seventy grains (one grain more or less is 1.4 %; 10 %)
check(math.abs(full - immersed) < 0.1 * immersed, "under the surface the sampler held %.2f g, bulk density x volume is %.2f g", 1e3 * full,
      1e3 * immersed)
print("lesson 7: OK")
