-- Lesson 5: walls from STL and a moving mesh (docs/tutorial/05_drum.md).
--
-- A rotating drum, the classic test of a flowing granular bed: a closed cylinder read from an
-- STL file (drum.stl beside this script, in millimetres), turning about its axis at a prescribed
-- speed. The grains are carried up the rising side until they roll down a sloping surface.
-- Once the flow is steady, the bed's weight, hanging off-centre, is what the drum's motor must
-- hold: the torque the grains put on the drum equals M g times the horizontal offset of their
-- centre of mass from the axis.
--
--   build/scree run scenarios/tutorial/05_drum.lua [--set omega=2] [--set n=450] [--set friction=0.5]
--       [--set wall_friction=0.5] [--set spin_up=1] [--set measure=1] [--set damping=0]
--
-- Leaves 05_drum.png (the flowing bed, seen along the axis) and 05_torque.png (the drum's torque
-- against M g x) in the output folder.
local args = require("args") -- scenarios/lib/args.lua: the --set knobs

local omega = args.positive("omega", 2.0) -- drum speed, rad/s
local n = math.floor(args.positive("n", 450)) -- grains
local friction = args.number("friction", 0.5) -- between grains
local wall_friction = args.number("wall_friction", 0.5) -- of the drum's steel
local spin_up = args.positive("spin_up", 1.0) -- simulated seconds before measuring
local measure = args.positive("measure", 1.0) -- simulated seconds of measurement
local damping = args.number("damping", 0) -- PFC local damping of the grains
if damping < 0 or damping >= 1 then args.bad("damping", "local damping is in [0, 1)") end
if friction < 0 or wall_friction < 0 then args.bad(friction < 0 and "friction" or "wall_friction", "a friction coefficient is >= 0") end

local g = 9.81
local w = scree.world{ gravity = { 0, 0, -g }, dt = "auto", safety = 0.5, seed = 11 }
local rock = w:material{ name = "rock", density = 2650, kn = 2e5, ks = 2e5, friction = friction, local_damping = damping }
local steel = w:material{ name = "steel", density = 7850, kn = 2e5, ks = 2e5, friction = wall_friction }
w:contact{ between = { rock, rock }, damping = { viscous = { normal = 0.3, shear = 0 } } }
w:contact{ between = { rock, steel }, damping = { viscous = { normal = 0.3, shear = 0 } } }

-- the drum: radius 100 mm, 40 mm long, its axis along y through the origin. The file is in mm:
-- scale = 1e-3. It turns about +y (seen from -y, as the picture is, clockwise), about the
-- centre of its bounding box, which is on the axis.
local drum = w:mesh{ file = "drum.stl", scale = 1e-3, material = steel, spin = { 0, omega, 0 } }
local R, axis = drum.hi.x, { x = 0, z = 0 } -- lo, hi: the bounding box in the mesh frame, scaled
print(string.format("drum.stl: %d triangles, %d vertices, closed %s, %d open edges; radius %.3f m, %.3f m long", drum.triangles,
                    drum.vertices, tostring(drum.closed), drum.open_edges, R, drum.hi.y - drum.lo.y))

-- the grains: a loose cloud in the square inscribed in the drum's section, between its end caps
local h = 0.95 * R / math.sqrt(2)
local bed = w:generate{ region = { min = { -h, 0.002, -h }, max = { h, 0.038, h } }, material = rock, radius = { 0.004, 0.005 }, count = n }
local mass = bed:mass()
print(string.format("%d grains, %.3f kg; dt %.3g s; the drum turns once in %.2f s", #bed, mass, w.dt, 2 * math.pi / omega))

-- the torque the grains put on the drum about its axis (mesh.torque is about the spin centre),
-- and the moment of their weight about the axis, M g (x_com - x_axis), every 20 steps
local t, torque, moment = {}, {}, {}
local sum_torque, sum_moment, samples = 0, 0, 0
local t_measure = spin_up
w:every(20, function(w)
  local s = w:summary()
  local T = drum.torque.y
  local Mg = g * s.mass * (s.com.x - axis.x)
  t[#t + 1], torque[#torque + 1], moment[#moment + 1] = w.time, T, Mg
  if w.time >= t_measure then
    sum_torque, sum_moment, samples = sum_torque + T, sum_moment + Mg, samples + 1
  end
end)
w:run{ time = spin_up + measure }
local T, Mg = sum_torque / samples, sum_moment / samples
local s = w:summary()
-- for a bed with a flat surface, the centre of mass lies on the radius square to the surface:
-- the surface's slope is the angle of that radius from the vertical
local lean = math.deg(math.atan(-(s.com.x - axis.x), -(s.com.z - axis.z)))
print(string.format("over the last %.2f s: drum torque %.4f N m, M g x_com %.4f N m (%.1f %% apart); the bed leans %.1f deg", measure, T,
                    Mg, 100 * math.abs(T - Mg) / math.abs(Mg), lean))

w:snapshot{ file = "05_drum.png", width = 960, height = 720, camera = "side", color = "speed", range = { 0, omega * R },
            cut = { point = { 0, 0.001, 0 }, normal = { 0, -1, 0 } }, caption = string.format("rotating drum, %.2g rad/s", omega) }
scree.plot{ file = "05_torque.png", title = "rotating drum: the torque on the drum and the moment of the bed's weight", xlabel = "t [s]",
            ylabel = "N m", series = { { x = t, y = torque, label = "drum.torque.y" }, { x = t, y = moment, label = "M g x_com" } } }

-- what the student should see, checked
local function check(ok, msg, ...)
  if not ok then error(string.format(msg, ...), 2) end
end
check(drum.closed and drum.open_edges == 0, "drum.stl should be a closed surface")
check(math.abs(R - 0.1) < 1e-3, "drum.stl read at scale 1e-3 should have a radius of 0.1 m (got %.4g m)", R)
-- turning about +y carries the grains up the -x side: the bed's centre of mass moves to x < 0
check(s.com.x < axis.x - 0.005, "the bed should be carried up the rising (-x) side: x_com = %.4f m", s.com.x)
check(lean > 5 and lean < 60, "the bed leans %.1f deg: a flowing bed slopes at 15-45 deg", lean)
-- steady flow: the bed's angular momentum hardly changes, so the drum's torque balances the moment
-- of the weight; what is left is the fluctuation of a few hundred grains, a few per cent
-- (local damping is a force from outside on every moving grain: with it, the balance is off)
if damping == 0 then
  check(math.abs(T - Mg) < 0.05 * math.abs(Mg), "the drum's torque %.4f N m does not balance M g x_com = %.4f N m", T, Mg)
end
-- every grain stayed inside the drum
for _, b in ipairs(bed) do
  local p = b.pos
  if math.sqrt(p.x ^ 2 + p.z ^ 2) > R or p.y < 0 or p.y > 0.04 then error(string.format("grain %d left the drum at %s", b.id, tostring(p))) end
end
print("lesson 5: OK")
