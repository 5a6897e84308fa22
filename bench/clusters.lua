-- Clumps against parallel-bonded clusters (thesis §4.4, fig. 4.4): the same bed of three-sphere
-- rods (r = 5 mm spheres in a row, touching) built either as clumps or as balls joined by
-- parallel bonds 100 x stiffer than the contacts (the thesis: "at least two orders higher ... to
-- keep the bonded particles rigid"), dropped into a box and run for `time` simulated seconds.
-- Prints the wall time per simulated second, the step and the bond pass's share.
--   scree run bench/clusters.lua --set mode=clumps|bonds [--set nx=8 --set ny=8 --set nz=10 --set time=0.2]
local a = scree.args
local mode = a.mode or "bonds"
assert(mode == "clumps" or mode == "bonds", "--set mode=clumps or mode=bonds")
local nx, ny, nz = a.nx or 8, a.ny or 8, a.nz or 10
local T = a.time or 0.2
local r = 0.005
local kn = 1e5

local w = scree.world{ gravity = {0, 0, -9.81} }
local m = w:material{ name = "rock", density = 2500, kn = kn, ks = kn, friction = 0.5, local_damping = 0.3 }
local cell, dz = 8 * r, 2.4 * r
local lx, ly = nx * cell, ny * cell
w:box{ min = {0, 0, 0}, max = {lx, ly, 1}, open = "top" }

local t
if mode == "clumps" then
  t = w:clump_template{ name = "rod", spheres = { {-2 * r, 0, 0, r}, {0, 0, 0, r}, {2 * r, 0, 0, r} } }
end
-- bond stiffness: kn_bond A = 100 x the contact stiffness
local kb = 100 * kn / (math.pi * r * r)
local q = math.sqrt(0.5)
local count = 0
for k = 0, nz - 1 do
  for j = 0, ny - 1 do
    for i = 0, nx - 1 do
      local c = { (i + 0.5) * cell, (j + 0.5) * cell, r * 1.2 + k * dz }
      local along_y = k % 2 == 1
      if mode == "clumps" then
        w:clump{ template = t, pos = c, material = m, orientation = along_y and {q, 0, 0, q} or {1, 0, 0, 0} }
      else
        local g = {}
        for s = -1, 1 do
          local p = along_y and { c[1], c[2] + 2 * r * s, c[3] } or { c[1] + 2 * r * s, c[2], c[3] }
          g[#g + 1] = w:ball{ pos = p, radius = r, material = m }
        end
        w:bond_all{ balls = g, kn = kb, ks = kb }
      end
      count = count + 1
    end
  end
  collectgarbage()
end

local steps0 = w.step
local t0 = scree.clock()
w:run{ time = T }
local wall = scree.clock() - t0
local tm = w:timers()
local total = 0
for _, v in pairs(tm) do total = total + v end
print(string.format("mode %s clusters %d balls %d bonds %d dt %.4g steps %d wall %.3f s simulated %.3g s wall_per_simulated_s %.2f bond_share %.3f",
                    mode, count, w.ball_count, w.bonds, w.dt, w.step - steps0, wall, T, wall / T, total > 0 and tm.bonds / total or 0))
