-- Cost of w:measure (point-in-mesh, thesis §3.3) on a large bed: N balls on a lattice filling a
-- box, a closed bucket-sized mesh (an icosphere-like closed shape given by triangles) moved to
-- several poses; reports the median seconds per evaluation and balls tested per second.
--
--   build/scree run bench/measure.lua [--set n=100000] [--set reps=15] [--set facets=2000]
local n = scree.args.n or 100000
local reps = scree.args.reps or 15
local facets = scree.args.facets or 2000

local w = scree.world{ gravity = { 0, 0, 0 }, dt = 1e-5 }
local m = w:material{ name = "grain", density = 2500, kn = 1e6 }
-- lattice of N balls filling [0, 1] x [0, 0.5] x [0, 0.2]
local side = (n / (1 * 0.5 * 0.2)) ^ (1 / 3)
local nx, ny = math.ceil(side), math.ceil(0.5 * side)
local nz = math.ceil(n / (nx * ny))
local h = 1 / nx
local k = 0
for i = 0, nx - 1 do
  for j = 0, ny - 1 do
    for l = 0, nz - 1 do
      if k < n then
        w:ball{ pos = { (i + 0.5) * h, (j + 0.5) * h, (l + 0.5) * h }, radius = 0.3 * h, material = m }
        k = k + 1
      end
    end
  end
end
-- a closed ellipsoid of about `facets` triangles (latitude-longitude), 0.3 x 0.25 x 0.17 m like the bucket's volume
local tris = {}
local nlat = math.max(4, math.floor(math.sqrt(facets / 2)))
local nlon = 2 * nlat
local function pt(a, b) return { 0.15 * math.sin(a) * math.cos(b), 0.125 * math.sin(a) * math.sin(b), 0.085 * math.cos(a) } end
for i = 0, nlat - 1 do
  local a0, a1 = math.pi * i / nlat, math.pi * (i + 1) / nlat
  for j = 0, nlon - 1 do
    local b0, b1 = 2 * math.pi * j / nlon, 2 * math.pi * (j + 1) / nlon
    if i > 0 then tris[#tris + 1] = { pt(a0, b0), pt(a1, b0), pt(a0, b1) } end
    if i < nlat - 1 then tris[#tris + 1] = { pt(a0, b1), pt(a1, b0), pt(a1, b1) } end
  end
end
local mesh = w:mesh{ triangles = tris, pos = { 0.5, 0.25, 0.1 }, contact = false }
local body = w:body{ walls = mesh, mass = 1, inertia = { { 1, 0, 0 }, { 0, 1, 0 }, { 0, 0, 1 } } }
local q = w:measure{ mesh = mesh }
local times = {}
local count = 0
for r = 1, reps do
  body.pos = { 0.3 + 0.4 * r / reps, 0.25, 0.1 }
  w:run{ steps = 1 }
  count = q.count
  times[#times + 1] = q.seconds
end
table.sort(times)
local med = times[math.floor((#times + 1) / 2)]
print(string.format("measure: %d balls, %d triangles, %d inside: median %.4f s per evaluation (%.3g balls/s), min %.4f s, max %.4f s",
                    w.ball_count, mesh.triangles, count, med, w.ball_count / med, times[1], times[#times]))
