-- Lesson 3: settling a bed and the unbalanced-force ratio (docs/tutorial/03_settling.md).
--
-- A loose cloud of grains falls into a box and settles. w:solve runs until the unbalanced-force
-- ratio (mean resultant force on a grain over mean contact force) falls below a target: the
-- bed is then in equilibrium, each grain's contact forces balance its weight. With frictionless
-- side walls the floor must then carry the whole weight of the bed.
--
--   build/scree run scenarios/tutorial/03_settling.lua [--set n=800] [--set ratio=1e-3]
--       [--set damping=0.3] [--set wall_friction=0] [--set friction=0.5] [--set seed=3] [--set safety=0.5]
--
-- Leaves 03_ratio.png (the ratio and the kinetic energy against time) and 03_bed.png (the settled
-- bed) in the output folder.
local args = require("args") -- scenarios/lib/args.lua: the --set knobs

local n = math.floor(args.positive("n", 800)) -- grains
local ratio = args.positive("ratio", 1e-3) -- the target of w:solve
local damping = args.number("damping", 0.3) -- PFC local damping of the grains (PFC's default: 0.7)
local wall_friction = args.number("wall_friction", 0) -- friction of the side walls
local friction = args.number("friction", 0.5) -- friction of the grains
local seed = math.floor(args.number("seed", 3))
local safety = args.positive("safety", 0.5) -- below the usual 0.8: a packed grain has several springs at once
if ratio >= 1 then args.bad("ratio", "the unbalanced-force ratio target must be < 1") end
if damping < 0 or damping >= 1 then args.bad("damping", "local damping is in [0, 1)") end
if wall_friction < 0 then args.bad("wall_friction", "a friction coefficient is >= 0") end
if friction < 0 then args.bad("friction", "a friction coefficient is >= 0") end

local L, rmin, rmax, g = 0.1, 0.004, 0.006, 9.81
local w = scree.world{ gravity = { 0, 0, -g }, dt = "auto", safety = safety, seed = seed }
local rock = w:material{ name = "rock", density = 2650, kn = 1e6, ks = 1e6, friction = friction, local_damping = damping }
-- walls as stiff as a grain: the softest contact that keeps the time step of the grain pairs
local glass = w:material{ name = "glass", density = 2500, kn = 1e6, ks = 1e6, friction = wall_friction }
local steel = w:material{ name = "steel", density = 7850, kn = 1e6, ks = 1e6, friction = 0.5 }
-- a dashpot on grain contacts against bouncing while the cloud lands
w:contact{ between = { rock, rock }, damping = { viscous = { normal = 0.2, shear = 0 } } }
w:contact{ between = { rock, steel }, damping = { viscous = { normal = 0.2, shear = 0 } } }
local floor = w:plane{ point = { 0, 0, 0 }, normal = { 0, 0, 1 }, material = steel }
for _, p in ipairs({ { { 0, 0, 0 }, { 1, 0, 0 } }, { { L, 0, 0 }, { -1, 0, 0 } }, { { 0, 0, 0 }, { 0, 1, 0 } }, { { 0, L, 0 }, { 0, -1, 0 } } }) do
  w:plane{ point = p[1], normal = p[2], material = glass } -- the side walls
end

-- the cloud: random, non-overlapping, at a solid fraction of 0.25 (generate jams near 0.38)
local mean_volume = math.pi * (rmax ^ 4 - rmin ^ 4) / (rmax - rmin) / 3
local height = n * mean_volume / (0.25 * L * L)
local bed = w:generate{ region = { min = { 0, 0, 0.001 }, max = { L, L, 0.001 + height } }, material = rock, radius = { rmin, rmax }, count = n }
local weight = bed:mass() * g
print(string.format("%d grains, %.3f kg, in a %.3f m high cloud; dt %.3g s", #bed, bed:mass(), height, w.dt))

-- the history: the ratio and the kinetic energy every 100 steps
local log = w:series("settle")
local t, r, ke = {}, {}, {}
w:every(100, function(w)
  local s = w:summary()
  local u = w:unbalanced()
  log:row{ t = w.time, ratio = u, kinetic = s.kinetic_translation + s.kinetic_rotation, floor = floor.force.z }
  if u < math.huge then t[#t + 1], r[#r + 1], ke[#ke + 1] = w.time, u, s.kinetic_translation + s.kinetic_rotation end
end)
local steps = w:solve{ ratio = ratio, max_steps = 200000 }
local reached = w:unbalanced()

-- the bed: porosity of its lower part, coordination (contacts per grain), the floor's load
local s = w:summary()
local top = s.max_z
local solid = 0
for _, b in ipairs(bed) do
  if b.pos.z < 0.7 * top then solid = solid + 4 / 3 * math.pi * b.radius ^ 3 end
end
local porosity = 1 - solid / (L * L * 0.7 * top)
local carried = -floor.force.z / weight -- floor.force is the push of the grains on the floor
print(string.format("settled in %d steps (%.3f s simulated): ratio %.2g, bed %.4f m high, porosity %.3f, coordination %.2f", steps, w.time,
                    reached, top, porosity, s.coordination))
print(string.format("the floor carries %.2f N of the bed's weight %.2f N (%.1f %%); the side walls the rest", -floor.force.z, weight,
                    100 * carried))

w:snapshot{ file = "03_bed.png", width = 960, height = 720, camera = "iso", color = "radius", caption = "the settled bed, coloured by radius" }
scree.plot{ file = "03_ratio.png", title = "settling: unbalanced-force ratio and kinetic energy", xlabel = "t [s]", logy = true,
            series = { { x = t, y = r, label = "unbalanced-force ratio" }, { x = t, y = ke, label = "kinetic energy [J]" },
                       { x = { t[1], t[#t] }, y = { ratio, ratio }, label = "target ratio" } } }

-- what the student should see, checked
local function check(ok, msg, ...)
  if not ok then error(string.format(msg, ...), 2) end
end
check(reached < ratio, "w:solve stopped at ratio %.3g, above the target %.3g (a grain chattering at too large a step? try a smaller safety)",
      reached, ratio)
check(s.max_z < height, "the bed (top %.3f m) should stand lower than the cloud (%.3f m)", s.max_z, height)
-- a poured, settled bed of spheres has a porosity of 0.35-0.45 (denser with little friction);
-- the walls, ten grains apart, loosen the packing next to them
check(porosity > 0.3 and porosity < 0.5, "porosity %.3f is not that of a settled sphere bed (0.35-0.45, up to 0.5 in a narrow box)", porosity)
check(s.coordination > 3, "coordination %.2f: a settled bed has more than 3 contacts per grain", s.coordination)
-- equilibrium: the forces on the bed balance. Frictionless side walls push sideways only, so the
-- floor carries the weight, up to what the ratio leaves unbalanced (about ratio x the mean
-- contact force per grain, far below 1 %)
if wall_friction == 0 then
  check(math.abs(carried - 1) < 0.01, "the floor carries %.2f %% of the weight: the bed is not in equilibrium", 100 * carried)
else
  -- wall friction holds part of the bed up (Janssen): the floor carries less
  check(carried < 1.01, "the floor carries %.1f %% of the weight: more than all of it", 100 * carried)
end
print("lesson 3: OK")
