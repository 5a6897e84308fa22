-- The "linear" benchmark scene of ../shared/peers/PEERS.md §2.4 (or, with --set model=hertz_mindlin,
-- the "settle" scene of §2.3; --set model=walton_braun: the linear scene's grains with the
-- Walton-Braun model, e = 0.5), run the way LIGGGHTS runs it:
-- same initial lattice (read from gen_scene.py's data file), same parameters, fixed dt = 4e-5 s,
-- 10 000 steps, thermo line every 1000 steps. Prints LIGGGHTS-style lines so that one parser
-- reads both codes' logs (bench/summarize.py).
--   scree run bench/linear.lua --set data=data.10000 --set lx=0.3 --set ly=0.24 [--set steps=10000]
local a = scree.args
local data = assert(a.data, "--set data=FILE (from ../shared/peers/gen_scene.py)")
local lx, ly = assert(a.lx, "--set lx="), assert(a.ly, "--set ly=")
local steps = a.steps or 10000
local model = a.model or "linear"

local w = scree.world{ gravity = {0, 0, -9.81}, dt = 4.0e-5, skin = 0.002 }
local m
if model == "hertz_mindlin" then
  -- the "settle" scene (PEERS §2.3): E = 5e7 Pa, nu = 0.3, e = 0.5, mu = 0.5; the walls are of the
  -- same material (not rigid), as in LIGGGHTS' in.settle
  m = w:material{ name = "grain", density = 2650, young = 5.0e7, poisson = 0.3, friction = 0.5 }
  w:contact{ between = { m, m }, model = model, restitution = 0.5 }
elseif model == "walton_braun" then
  -- the same grains and walls as the linear scene; mode 1 with e = 0.5 (k2 = 4 k1), the
  -- default tangential law (gamma = 1/3)
  m = w:material{ name = "grain", density = 2650, kn = 4.0e4, ks = 2.0e4, friction = 0.5 }
  w:contact{ between = { m, m }, model = model, restitution = 0.5, gamma = a.gamma }
else
  -- particle-particle kn = 2e4 N/m from two materials of 4e4 in series; the walls get the same
  -- material, so every contact has kn = 2e4, kt = 1e4 (PEERS §2.4)
  m = w:material{ name = "grain", density = 2650, kn = 4.0e4, ks = 2.0e4, friction = 0.5 }
  -- zeta = -ln(e)/sqrt(pi^2 + ln^2 e) for e = 0.5; c_n = 2 zeta sqrt(m* kn); no shear dashpot
  w:contact{ between = { m, m }, model = model, damping = { viscous = { normal = 0.21545376, shear = 0 } } }
end
w:box{ min = {0, 0, 0}, max = {lx, ly, 1.0}, material = m, open = "top" }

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
                      s.com.z, s.max_z, s.coordination, scree.clock() - t0))
end
print("Step Atoms KinEng rke zcom zmax coord CPU")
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
