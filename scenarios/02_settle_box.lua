-- A bed of rock grains poured into an open-top box and settled under gravity: the first step of
-- every drag simulation in the thesis (§6.2 drag bed). Logs the settling history to HDF5 and
-- writes the settled bed as a frame.
--
--   scree run scenarios/02_settle_box.lua [--set n=5000] [--set small=1] [--threads 2]
local args = require("args")                   -- scenarios/lib/args.lua: the --set knobs
local small = args.flag("small", false)
local n = args.positive("n", small and 600 or 5000)
local lx, ly = 0.3, 0.3
if small then lx, ly = 0.12, 0.12 end

local w = scree.world{ gravity = { 0, 0, -9.81 }, dt = "auto", safety = 0.8, seed = 42 }
-- thesis-like rock, softened to kn = 1e6 N/m (table 4.1 shows the trajectory is insensitive above
-- 5e6 for the drag; a settling bed tolerates softer grains)
local rock = w:material{ name = "rock", density = 2650, kn = 2e6, ks = 1e6, friction = 0.5, local_damping = 0.05 }
local steel = w:material{ name = "steel", density = 7850, kn = 2e7, ks = 1e7, friction = 0.3 }
w:contact{ between = { rock, rock }, model = "linear", damping = { viscous = { normal = 0.3, shear = 0.0 } } }
w:contact{ between = { rock, steel }, model = "linear", damping = { viscous = { normal = 0.3, shear = 0.0 } } }
w:box{ min = { 0, 0, 0 }, max = { lx, ly, 1.0 }, material = steel, open = "top" }

-- pour: random non-overlapping placement in a loose cloud above the floor
local rmin, rmax = 0.004, 0.006
local mean_vol = math.pi * (rmax ^ 4 - rmin ^ 4) / (rmax - rmin) / 3   -- mean of 4/3 pi r^3 over the range
local height = n * mean_vol / (0.25 * lx * ly)                       -- a cloud of solid fraction 0.25
local g = w:generate{ region = { min = { 0, 0, 0.002 }, max = { lx, ly, 0.002 + height } }, material = rock,
                      radius = { rmin, rmax }, count = n }
print(string.format("generated %d balls in a %.3f m high cloud (porosity %.3f); dt = %.3g s", #g, height, g.porosity, w.dt))

local log = w:series("settle")
local s0 = w:summary()
local peak = 0
local function record(w)
  local s = w:summary()
  peak = math.max(peak, s.kinetic_translation)
  log:row{ t = w.time, step = w.step, kinetic = s.kinetic_translation + s.kinetic_rotation, z_com = s.com.z,
           coordination = s.coordination, ratio = w:unbalanced() }
end
w:every(200, record)
w:frame()
-- pictures go beside the .h5 file; small runs (the test suite) draw them small
local W, H = 1280, 720
if small then W, H = 320, 180 end
w:snapshot{ file = "settle_poured.png", width = W, height = H, camera = "iso", color = "z", caption = "poured" }
local steps = w:solve{ ratio = small and 2e-3 or 1e-3, max_steps = small and 40000 or 120000 }
record(w)
w:frame()
w:snapshot{ file = "settle_settled.png", width = W, height = H, camera = "iso", color = "z", caption = "settled" }
-- a cutaway at mid-depth coloured by grain size: how the sizes mixed on the way down
w:snapshot{ file = "settle_cut_radius.png", width = W, height = H, camera = "side", color = "radius",
            cut = { point = { 0, ly / 2, 0 }, normal = { 0, -1, 0 } }, caption = "cut at y = " .. ly / 2 }
w:plot{ series = "settle", x = "t", y = "kinetic", file = "settle_kinetic.png", logy = true, xlabel = "t [s]", ylabel = "kinetic energy [J]" }
w:plot{ series = "settle", x = "t", y = "z_com", file = "settle_zcom.png", xlabel = "t [s]", ylabel = "centre of mass z [m]" }

-- the bed: porosity below 80 % of the highest centre, away from the walls' ordering
local s = w:summary()
local top = s.max_z
local solid = 0
local inside = true
for _, b in ipairs(w:balls()) do
  local p = b.pos
  if p.x < -b.radius or p.x > lx + b.radius or p.y < -b.radius or p.y > ly + b.radius or p.z < 0 then inside = false end
  if p.z < 0.8 * top then solid = solid + 4 / 3 * math.pi * b.radius ^ 3 end
end
local porosity = 1 - solid / (lx * ly * 0.8 * top)
print(string.format("settled after %d steps (t = %.3f s): bed height %.4f m, porosity %.3f, z_com %.4f m, coordination %.2f",
                    steps, w.time, top, porosity, s.com.z, s.coordination))

-- outcomes this scenario asserts
assert(inside, "a ball left the box")
assert(s.com.z < s0.com.z, "the bed did not settle")
assert(s.kinetic_translation < 1e-3 * peak, string.format("still moving: kinetic %.3g J vs peak %.3g J", s.kinetic_translation, peak))
assert(porosity > 0.3 and porosity < 0.5, string.format("porosity %.3f of a settled sphere bed should be 0.35-0.45", porosity))
assert(s.coordination > 3, string.format("coordination %.2f too low for a settled bed", s.coordination))
print("settle box: OK")
