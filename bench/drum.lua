-- The "drum" benchmark scene of ../shared/peers/PEERS.md §2.5: the "settle" material and contact law
-- (Hertz-Mindlin, E = 5e7 Pa, nu = 0.3, e = 0.5, mu = 0.5, §2.3) inside a closed 72-sided prism
-- (drum.stl, circumradius 0.18 m around the y axis, 0 <= y <= 0.18 m) that turns about the +y axis
-- through the origin at omega = +pi rad/s from t = 0, as the particles start to fall. Run the way
-- LIGGGHTS runs it (fix mesh/surface + move/mesh rotate): same initial state (gen_scene.py's data
-- file), fixed dt = 4e-5 s, 25 000 steps, a thermo line every 1000 steps. The output lines are the
-- LIGGGHTS ones, so that one parser reads every code's log (bench/summarize.py); as in the peers'
-- in.drum, the sixth thermo column is x_com, not z_max.
--   python3 ../shared/peers/gen_scene.py drum data.drum drum.stl
--   scree run bench/drum.lua --set data=data.drum --set stl=drum.stl [--set steps=25000]
local a = scree.args
local data = assert(a.data, "--set data=FILE (from ../shared/peers/gen_scene.py drum FILE STL)")
local stl = assert(a.stl, "--set stl=FILE (the drum.stl of ../shared/peers/gen_scene.py drum)")
local steps = a.steps or 25000

local w = scree.world{ gravity = {0, 0, -9.81}, dt = 4.0e-5, skin = 0.002 }
-- the walls are of the same material as the grains (not rigid), as in LIGGGHTS' in.drum (type 2)
local m = w:material{ name = "grain", density = 2650, young = 5.0e7, poisson = 0.3, friction = 0.5 }
w:contact{ between = { m, m }, model = "hertz_mindlin", restitution = 0.5 }
-- the 72-gon prism, turning about the y axis through the origin (LIGGGHTS: move/mesh rotate origin
-- 0 0 0 axis 0 1 0 period 2.0); the wall velocity at a contact point p is omega x p
local drum = w:mesh{ file = stl, material = m, spin = {0, math.pi, 0}, center = {0, 0, 0} }
assert(drum.triangles == 288 and drum.closed, "drum.stl: expected the closed 288-triangle prism of gen_scene.py")

local n = 0
local f = assert(io.open(data))
local in_atoms = false
for line in f:lines() do
  if line:match("^Atoms") then
    in_atoms = true
  elseif in_atoms then
    local id, ty, d, rho, x, y, z = line:match("^(%d+)%s+(%d+)%s+(%S+)%s+(%S+)%s+(%S+)%s+(%S+)%s+(%S+)")
    if id then
      w:ball{ pos = { tonumber(x), tonumber(y), tonumber(z) }, radius = tonumber(d) / 2, material = m }
      n = n + 1
      -- keep the option tables and discarded handles from piling up before the run
      if n % 2000 == 0 then collectgarbage() end
    end
  end
end
f:close()

local function thermo(t0)
  local s = w:summary()
  print(string.format("%d %d %.6g %.6g %.6f %.6f %.4f %.3f", w.step, n, s.kinetic_translation, s.kinetic_rotation,
                      s.com.z, s.com.x, s.coordination, scree.clock() - t0))
end
print("Step Atoms KinEng rke zcom xcom coord CPU")
local t0 = scree.clock()
local chunk = 1000
thermo(t0)
local done = 0
while done < steps do
  local k = math.min(chunk, steps - done)
  w:run{ steps = k }
  done = done + k
  thermo(t0)
end
local loop = scree.clock() - t0
local t = w:timers()
local parts = {}
for _, k in ipairs{ "edits", "move_walls", "integrate_positions", "place_members", "neighbors", "pair_forces", "wall_forces", "mesh_forces", "bonds", "loads", "local_damping", "integrate_velocities", "checks", "callbacks" } do
  parts[#parts + 1] = string.format("%s %.0f%%", k, 100 * t[k] / loop)
end
print("Phases: " .. table.concat(parts, " "))
print(string.format("Loop time of %.6g on %d procs for %d steps with %d atoms", loop, scree.threads, steps, n))
