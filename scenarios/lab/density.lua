-- Bulk density of the rock (thesis §5.4): rock of the dragline's shapes and sieve curve is poured
-- into a rigid cylindrical container until it overflows, settles under gravity, is struck off
-- level with the rim, and the mass inside divided by the container's volume is the bulk
-- density. The porosity is 1 - (the solid the rocks fill) / (the container's volume).
--
--   build/scree run scenarios/lab/density.lua [--set size=tiny|small|full] [--set mass=union|sum]
--       [--set particles=rock|spheres] [--set density=1523] [--set damping=local15] [--set seed=7]
--       [--set diameter=D] [--set height=H] [--set damped=1|0] [--set reuse=1] [--set cache=DIR] [--set bed=FILE]
--
-- The container is 8 of the largest rocks across (0.36 m at size tiny, 0.48 m small, 0.375 m
-- full) and 0.75 of that deep, steel (friction 0.3). particles=spheres fills it with monosized
-- spheres of half the largest rock's size instead: the physics check of the test (a poured bed of
-- spheres packs between random close and random loose packing). Writes density_section.png (a
-- section through the axis), density_profile.png (porosity against height) and
-- density_report.txt, and ends with the line (the poured bed is saved as
-- DIR/density_bed_<size>_<particles>_<mass>_s<seed>.h5, DIR the output folder or --set cache=; a
-- later run of the same rock, container and seed with another particle density copies it and lets
-- it resettle, as thesis §5.4 adjusted the density; --set reuse=0 pours afresh)
--   result: bulk_density=... porosity=... core_porosity=... mass=... count=... density=... mass_convention=...
local lab = require("lab")
local args = lab.args

local P = lab.size()
local S = lab.scheme(P)
local D = args.positive("diameter", 8 * P.dmax * P.scale)
local H = args.positive("height", 0.8 * D)
-- spheres of half the largest rock; their time step is some ten times a rock's, so they may take
-- longer to settle for the same cost
if P.particles == "spheres" then P.dmax, P.settle = 0.5 * P.dmax, 3 * P.settle end
if D < 5 * P.dmax or H < 4 * P.dmax then
  args.bad("diameter", string.format("the container (%.3g x %.3g m) must be at least 5 x 4 of the largest particle (%.3g m)", D, H, P.dmax))
end
local t0 = scree.clock()

local w, M = lab.world(P, S)
-- the container, its wall a largest particle above the rim (z = H, where the bed is struck off)
local c = lab.cylinder(w, { radius = 0.5 * D / math.cos(math.pi / 48), height = H + P.dmax, material = M.steel })
-- the poured bed (before the strike-off) is saved; a run with other particle properties but the
-- same rock, container and seed (a calibration) copies it into this world and lets it resettle
local scene = lab.scene(P, S, { test = "density", diameter = D, height = H })
scene.density, scene.damped = nil, P.damped
local tag = string.format("%s_%s_%s_s%s%s", P.name, P.particles, P.mass, tostring(P.seed), P.damped and "" or "_free")
local bed = args.get("bed", string.format("%s/density_bed_%s.h5", args.get("cache", scree.out), tag))
local poured, steps
if args.flag("reuse", true) and lab.exists(bed) then
  local src = scree.restore(bed, scene)
  lab.copy_bed(src, w, P)
  lab.set_damping(w, S, P.damped)
  w:run{ time = 0.05 }
  poured = #lab.particles(w, P)
  steps = w:solve{ ratio = P.solve, max_steps = math.ceil(0.2 * P.settle / w.dt) }
  print(string.format("bed: %s reused, %d particles at %.6g kg/m^3, resettled", bed, poured, S.density))
else
  poured, steps = lab.pour(w, P, S, c, H)
  w:checkpoint(bed, scene)
end
local cut = lab.strike(w, P, c.z0 + H)
local b = lab.bulk(w, P, c, H)
print(string.format("container %.3g m across, %.3g m deep (%.4g m^3): %d particles poured, %d struck off the top, %d inside; %d settling steps",
                    D, H, b.volume, poured, cut, b.count, steps))

-- the porosity profile against height: the solid of the particles whose centres lie in each
-- layer (half a largest particle thick) over the layer's volume
local nz = math.max(4, math.floor(H / (0.5 * P.dmax)))
local dz = H / nz
local layer = {}
for k = 1, nz do layer[k] = 0 end
for _, p in ipairs(lab.particles(w, P)) do
  local k = math.floor((p.pos.z - c.z0) / dz) + 1
  if k >= 1 and k <= nz then layer[k] = layer[k] + p.solid end
end
local zs, ns = {}, {}
for k = 1, nz do zs[k], ns[k] = 1e3 * (k - 0.5) * dz, 1 - layer[k] / (c.area * dz) end

-- the pictures: a section through the axis, coloured by height; the porosity profile
local W, Hp = P.picture[1], P.picture[2]
w:snapshot{ file = "density_section.png", width = W, height = Hp, color = "z",
            camera = lab.side_camera(c.center[1] - 0.5 * D, c.center[1] + 0.5 * D, c.z0, c.z0 + H + P.dmax, W / Hp),
            cut = { point = { 0, c.center[2], 0 }, normal = { 0, -1, 0 } },
            caption = string.format("bulk density %.0f kg/m3, porosity %.3f (%s, mass %s)", b.bulk_density, b.porosity, P.particles, P.mass) }
scree.plot{ file = "density_profile.png", title = string.format("porosity against height (container mean %.3f)", b.porosity),
            xlabel = "height above the floor [mm]", ylabel = "porosity", points = true,
            series = { { x = zs, y = ns, label = "layers half a largest particle thick" },
                       { x = { 0, 1e3 * H }, y = { b.porosity, b.porosity }, label = "container" } } }
local f = assert(io.open(scree.out .. "/density_report.txt", "w"))
f:write(string.format("bulk density %.6g kg/m^3\nporosity %.6g\ncore porosity %.6g\nmass %.6g kg\ncount %d\nvolume %.6g m^3\n", b.bulk_density,
                      b.porosity, b.core_porosity or -1, b.mass, b.count, b.volume))
f:write(string.format("particles %s\nmass convention %s\nparticle density %.6g kg/m^3\nsize %s\n", P.particles, P.mass, S.density, P.name))
f:close()
-- what any poured bed must show
local lost = 0
for _, p in ipairs(lab.particles(w, P)) do
  local dx, dy = p.pos.x - c.center[1], p.pos.y - c.center[2]
  if p.pos.z < c.z0 or dx * dx + dy * dy > c.radius ^ 2 then lost = lost + 1 end
end
lab.check(lost == 0, "%d particles got out of the container (through its wall or floor)", lost)
if P.particles == "spheres" then
  -- random close packing (porosity 0.36) is the densest a random bed of equal spheres gets; a bed
  -- poured under gravity with friction 0.5 settles no looser than random loose packing (0.44-0.45,
  -- Onoda & Liniger 1990); 0.01 either side for the count of a few hundred centres in the core
  lab.check(b.core_porosity > 0.35 and b.core_porosity < 0.46, "monosized spheres packed at porosity %.3f in the core: outside random close (0.36) to random loose (0.45) packing",
            b.core_porosity)
else
  -- crushed aggregate poured loose leaves 40-50 % voids (its rodded bulk density at 35-45 %);
  -- clumps of a few spheres stand in the same range; far outside it the pour or the count is wrong
  lab.check(b.porosity > 0.3 and b.porosity < 0.6, "the rock packed at porosity %.3f: outside 0.3-0.6 (a loose crushed aggregate leaves 0.40-0.50)", b.porosity)
end
-- the wall only loosens the packing next to it: the container's porosity is not below the core's
if b.core_porosity then
  lab.check(b.porosity > b.core_porosity - 0.03, "the container's porosity %.3f is below its core's %.3f (the wall effect goes the other way)", b.porosity,
            b.core_porosity)
end
-- the union convention gives each clump the mass of the solid it fills: bulk density = (1 - n) rho
-- exactly; the sum counts the overlaps again, so the bed weighs more than its solid
local solid_density = (1 - b.porosity) * S.density
if P.mass == "union" or P.particles == "spheres" then
  lab.check(math.abs(b.bulk_density - solid_density) < 1e-9 * solid_density, "bulk density %.6g is not (1 - porosity) x density = %.6g", b.bulk_density,
            solid_density)
else
  lab.check(b.bulk_density > solid_density, "the summed clumps (%.6g kg/m^3) weigh no more than the solid they fill (%.6g)", b.bulk_density, solid_density)
end

print(string.format("density: %.1f s of wall time", scree.clock() - t0))
lab.result{ { "bulk_density", b.bulk_density }, { "porosity", b.porosity }, { "core_porosity", b.core_porosity or -1 }, { "mass", b.mass },
            { "count", b.count }, { "density", S.density }, { "mass_convention", P.mass }, { "particles", P.particles }, { "size", P.name } }
