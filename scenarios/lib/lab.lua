-- The calibration lab of thesis chapter 5: what scenarios/lab/density.lua, compression.lua,
-- repose.lua and calibrate.lua share, so that a rock of one's own can be put through the same
-- tests and calibrated against one's own laboratory numbers.
--
--   local lab = require("lab")                    -- scenarios/lib/lab.lua
--   local P = lab.size()                           -- --set size=tiny|small|full: the preset
--   local S = lab.scheme(P)                        -- table 5.1's rock (--set damping=, stiffness=, density=, friction=)
--   local w, M = lab.world(P, S)                   -- a world, the materials and the rock shapes (--set mass=union|sum)
--   local c = lab.cylinder(w, { radius =, height =, material = M.steel })   -- a rigid container
--   lab.pour(w, P, S, c, height)                   -- rock poured into it in rounds and settled
--   local b = lab.bulk(w, P, c, height)            -- mass inside / container volume, porosity
--   lab.result{ { "bulk_density", 812.3 }, ... }    -- the closing "result: key=value ..." line
--
-- Knobs every lab script reads (besides its own):
--   size       tiny | small | full (default small): the rock's coarseness, stiffness and the rig's scale
--   damping    local15 | local05 | viscous (default local15): table 5.1's row
--   stiffness  factor on table 5.1's kn = ks (default: the size's, 0.005 for tiny (0.1 in compression),
--              0.1 for small, 1 for full)
--   density    particle density, kg/m^3 (default table 5.1's)
--   friction   particle friction (default table 5.1's)
--   mass       union | sum (default union): how a clump takes its mass from its spheres (w:clump_template)
--   particles  rock | spheres (default rock): the four rock shapes, or monosized spheres (a physics check)
--   damped     1 | 0: pour with the settling damping (default for the rock, as the dragline's bed) or
--              the scheme's (default for spheres)
--   seed       the world's seed (default 7)
local rocks = require("rock")
local args = require("args")

local lab = { rock = rocks, args = args }

-- the sizes: the rock's coarseness (its sieve curve times this), the stiffness factor on table
-- 5.1's kn = ks for pouring and settling (the packing hardly depends on it, thesis §5.4; tiny
-- pours soft for a time step 4.5 times longer; the repose tests run at it too) and for the
-- confined compression, which loads the rock, the rig's scale (lengths in the scripts are in units of the largest rock), the
-- unbalanced-force ratio a settle aims at and the most simulated seconds it may take
lab.SIZES = {
  tiny = { name = "tiny", coarse = 1.6, stiffness = 0.005, test_stiffness = 0.1, scale = 0.65, solve = 5e-2, settle = 0.8, picture = { 640, 480 } },
  small = { name = "small", coarse = 1.6, stiffness = 0.1, test_stiffness = 0.1, scale = 1.0, solve = 2e-2, settle = 1.0, picture = { 960, 720 } },
  full = { name = "full", coarse = 1.0, stiffness = 1.0, test_stiffness = 1.0, scale = 1.25, solve = 1e-2, settle = 1.0, picture = { 1280, 960 } },
}

--- The size preset chosen by --set size= (a copy), with dmax, the largest rock's bounding diameter.
function lab.size(default)
  local name = args.choice("size", default or "small", { "tiny", "small", "full" })
  local P = {}
  for k, v in pairs(lab.SIZES[name]) do P[k] = v end
  P.dmax = rocks.dmax(P.coarse)
  P.seed = args.number("seed", 7)
  P.particles = args.choice("particles", "rock", { "rock", "spheres" })
  P.mass = args.choice("mass", "union", { "union", "sum" })
  -- pour with the settling damping (rock.lua's, as the dragline's bed is poured) or with the
  -- scheme's own; spheres by default with the scheme's (the settling damping freezes them looser
  -- than random loose packing, docs/calibration.md)
  P.damped = args.flag("damped", P.particles ~= "spheres")
  return P
end

--- Table 5.1's row for --set damping= with the knobs stiffness, density and friction applied.
function lab.scheme(P, over)
  over = over or {}
  local name = args.choice("damping", "local15", { "local15", "local05", "viscous" })
  local stiff = over.stiffness or args.positive("stiffness", P.stiffness)
  local S = rocks.scheme(name, stiff)
  S.name, S.factor = name, stiff
  S.density = over.density or args.positive("density", S.density)
  S.friction = over.friction or args.number("friction", S.friction)
  if over.kn then S.kn = over.kn end
  if S.friction < 0 then args.bad("friction", "a friction coefficient is >= 0") end
  return S
end

--- rock.set_damping for a bed of clumps or of free spheres: the settling damping (settling =
--- true) or the scheme's, on the material "rock" and its contacts.
function lab.set_damping(w, S, settling)
  if #w:clumps() > 0 then return rocks.set_damping(w, S, settling) end
  lab.materials[w].rock.local_damping = settling and rocks.SETTLE_DAMPING or (S.local_damping or 0)
  for _, other in ipairs({ "rock", "steel", "mirror" }) do
    local zeta = settling and 0.7 or (other ~= "mirror" and S.viscous or nil)
    w:contact{ between = { "rock", other }, model = "linear", damping = zeta and { viscous = zeta } or nil }
  end
end

--- A world with gravity, the automatic time step and the materials rock, steel (the rig), mirror
--- (frictionless) and base (a rough floor of the rock's friction); with the four rock shapes
--- defined in the mass convention P.mass. Returns the world and { rock, steel, mirror, base, shapes }.
function lab.world(P, S)
  local w = scree.world{ gravity = { 0, 0, -9.81 }, dt = "auto", safety = 0.8, seed = P.seed }
  local rock, steel, mirror = rocks.materials(w, S)
  local base = w:material{ name = "base", density = 7850, kn = S.kn, ks = S.kn, friction = S.friction }
  local shapes = w:rock_shapes{ mass = P.mass }
  lab.materials[w] = { rock = rock, steel = steel, mirror = mirror, base = base, shapes = shapes }
  return w, lab.materials[w]
end

-- the materials of each world lab.world made (a sphere bed has no clump to find its material by)
lab.materials = setmetatable({}, { __mode = "k" })

--- The knobs that decide a scene, for checkpoint tags and file names.
function lab.scene(P, S, extra)
  local t = { size = P.name, particles = P.particles, mass = P.mass, seed = P.seed, damping = S.name,
              kn = S.kn, density = S.density, friction = S.friction }
  for k, v in pairs(extra or {}) do t[k] = v end
  return t
end

--- A rigid cylinder standing on z = z0: its wall a mesh of `segments` facets (default 48), its
--- floor a plane (floor = false: none). opts: radius (to the facets' corners), height, material,
--- center {x, y} (default 0, 0), z0 (default 0). Returns { mesh, floor, radius, apothem, area
--- (the polygon's, m^2), z0, height, center }.
function lab.cylinder(w, o)
  local n, R, z0 = o.segments or 48, o.radius, o.z0 or 0
  local cx, cy = (o.center or { 0, 0 })[1], (o.center or { 0, 0 })[2]
  local z1 = z0 + o.height
  local tris = {}
  for i = 0, n - 1 do
    local a, b = 2 * math.pi * i / n, 2 * math.pi * (i + 1) / n
    local p = { cx + R * math.cos(a), cy + R * math.sin(a) }
    local q = { cx + R * math.cos(b), cy + R * math.sin(b) }
    tris[#tris + 1] = { { p[1], p[2], z0 }, { q[1], q[2], z0 }, { q[1], q[2], z1 } }
    tris[#tris + 1] = { { p[1], p[2], z0 }, { q[1], q[2], z1 }, { p[1], p[2], z1 } }
  end
  local c = { radius = R, apothem = R * math.cos(math.pi / n), area = 0.5 * n * R * R * math.sin(2 * math.pi / n), z0 = z0,
              height = o.height, center = { cx, cy }, material = o.material }
  c.mesh = w:mesh{ triangles = tris, material = o.material }
  if o.floor ~= false then c.floor = w:plane{ point = { 0, 0, z0 }, normal = { 0, 0, 1 }, material = o.floor_material or o.material } end
  return c
end

--- A disc of radius r in the plane z = 0 of its own frame (a platen, a gate), facing up and down.
function lab.disc(w, r, material, pos, n)
  n = n or 32
  local tris = {}
  for i = 0, n - 1 do
    local a, b = 2 * math.pi * i / n, 2 * math.pi * (i + 1) / n
    tris[#tris + 1] = { { 0, 0, 0 }, { r * math.cos(a), r * math.sin(a), 0 }, { r * math.cos(b), r * math.sin(b), 0 } }
  end
  return w:mesh{ triangles = tris, material = material, pos = pos }
end

-- the mean cube of the bounding diameter drawn from the sieve curve (by number, linear in d)
local function mean_d3(P)
  if P.particles == "spheres" then return P.dmax ^ 3 end
  local d3, pts = 0, rocks.psd(P.coarse)
  for i = 2, #pts do
    local a, b, f = pts[i - 1][1], pts[i][1], pts[i][2] - pts[i - 1][2]
    d3 = d3 + f * (b ^ 4 - a ^ 4) / (4 * (b - a))
  end
  return d3
end

-- the union volume of each rock shape (bounding diameter 1), read once
lab.templates = nil
local function template_volumes(w)
  if lab.templates then return end
  lab.templates = {}
  local probe = scree.world{ gravity = { 0, 0, 0 }, dt = 1e-5 }
  for name, t in pairs(probe:rock_shapes()) do lab.templates[name] = t.union_volume end
end

--- Particles generated in the box lo..hi: `count` rocks of the sieve curve and shape mix, or
--- monosized spheres of diameter dmax. Returns the group.
function lab.generate(w, P, lo, hi, count, vel)
  if P.particles == "spheres" then
    return w:generate{ region = { min = lo, max = hi }, material = "rock", radius = 0.5 * P.dmax, count = count, vel = vel }
  end
  return w:generate{ region = { min = lo, max = hi }, material = "rock", psd = rocks.psd(P.coarse), shapes = rocks.SHAPES,
                     count = count, vel = vel }
end

--- Every particle as { pos, top (highest point, approximately), mass, solid (volume), handle }:
--- the clumps, or the free balls of a sphere bed.
function lab.particles(w, P)
  local out = {}
  if P.particles == "spheres" then
    for _, b in ipairs(w:balls()) do
      out[#out + 1] = { pos = b.pos, top = b.pos.z + b.radius, r = b.radius, mass = b.mass, solid = 4 / 3 * math.pi * b.radius ^ 3, handle = b }
    end
  else
    template_volumes(w)
    for _, c in ipairs(w:clumps()) do
      out[#out + 1] = { pos = c.pos, top = c.pos.z + 0.5 * c.scale, r = 0.5 * c.scale, mass = c.mass,
                        solid = lab.templates[c.template] * c.scale ^ 3, handle = c }
    end
  end
  return out
end

--- Pours particles into the cylinder c until the settled bed stands above `height` over its
--- floor: a loose cloud over the whole cross-section (the particles of the square that stand
--- outside the cylinder taken away) falls and settles with the settling damping
--- (rock.set_damping); another round while the bed stands too low. A sleeve over the cylinder's
--- wall holds the cloud while it falls and is taken away after. Returns the number poured and the
--- settling steps.
function lab.pour(w, P, S, c, height)
  template_volumes(w)
  local d3 = mean_d3(P)
  local v = P.particles == "spheres" and math.pi / 6 * d3 or 0
  if P.particles ~= "spheres" then
    for _, s in ipairs(rocks.SHAPES) do v = v + s[2] * lab.templates[s[1]] * d3 end
  end
  local half = c.apothem - 0.002
  local surface, n, steps = c.z0, 0, 0
  for _ = 1, 4 do
    local k = math.ceil((height + P.dmax - (surface - c.z0)) * c.area * lab.fill(P) / v)
    local cloud = lab.cloud_height(P, c, k)
    local top = c.z0 + c.height
    local sleeve = surface + cloud > top and lab.cylinder(w, { radius = c.radius, center = c.center, z0 = top - 0.001,
                                                               height = surface + cloud + 0.01 - top + 0.001, material = c.material,
                                                               floor = false }).mesh
    local g = lab.generate(w, P, { c.center[1] - half, c.center[2] - half, surface + 0.002 },
                           { c.center[1] + half, c.center[2] + half, surface + 0.002 + cloud }, math.ceil(k * 4 / math.pi))
    -- the new particles in the square's corners, outside the cylinder
    for _, p in ipairs(g.clumps or {}) do
      local dx, dy = p.pos.x - c.center[1], p.pos.y - c.center[2]
      if math.sqrt(dx * dx + dy * dy) > c.apothem - 0.5 * p.scale - 0.001 then w:delete(p) end
    end
    if not g.clumps then
      for _, b in ipairs(g) do
        local dx, dy = b.pos.x - c.center[1], b.pos.y - c.center[2]
        if math.sqrt(dx * dx + dy * dy) > c.apothem - b.radius - 0.001 then w:delete(b) end
      end
    end
    lab.set_damping(w, S, P.damped)
    w:run{ time = math.sqrt(2 * cloud / 9.81) + 0.03 }
    steps = steps + w:solve{ ratio = P.solve, max_steps = math.ceil(P.settle / w.dt) }
    if sleeve then sleeve.pos = { 0, 0, 100 } end   -- out of the way, far above
    local zs = {}
    local ps = lab.particles(w, P)
    n = #ps
    for _, p in ipairs(ps) do zs[#zs + 1] = p.top end
    table.sort(zs)
    surface = zs[math.max(1, math.floor(0.95 * #zs))]
    if surface - c.z0 > height then break end
  end
  return n, steps
end

--- The solid share of a settled bed, a little over: spheres 0.62, the rock shapes 0.52.
function lab.fill(P) return P.particles == "spheres" and 0.62 or 0.52 end

--- The height of a cloud of k particles over the cylinder's cross-section (their bounding spheres
--- at a solid share of 0.35, spheres at 0.25: random placement jams near 0.3), at least three
--- particles deep.
function lab.cloud_height(P, c, k)
  return math.max(k * (math.pi / 6) * mean_d3(P) / ((P.particles == "spheres" and 0.25 or 0.35) * c.area), 3 * P.dmax)
end

--- Copies the particles of world `src` (a restored bed) into `dst` with the material "rock" of
--- dst, at rest: a bed made again with other particle properties (a density cannot be changed on
--- a clump that exists).
function lab.copy_bed(src, dst, P)
  if P.particles == "spheres" then
    for _, b in ipairs(src:balls()) do dst:ball{ pos = b.pos, radius = b.radius, material = "rock" } end
  else
    for _, c in ipairs(src:clumps()) do
      dst:clump{ template = c.template, pos = c.pos, orientation = c.orientation, scale = c.scale, material = "rock" }
    end
  end
end

--- True when the file exists.
function lab.exists(path)
  local f = io.open(path, "rb")
  if f then f:close() end
  return f ~= nil
end

--- Strikes the bed off level with z = z: deletes every particle whose centre lies above it (the
--- laboratory's straightedge across the rim), then lets the rest settle again. Returns the count.
function lab.strike(w, P, z)
  local cut = 0
  for _, p in ipairs(lab.particles(w, P)) do
    if p.pos.z > z then w:delete(p.handle); cut = cut + 1 end
  end
  w:run{ steps = 100 }
  w:solve{ ratio = P.solve, max_steps = math.ceil(0.5 * P.settle / w.dt) }
  return cut
end

--- The bulk density of what stands in the cylinder c up to `height` over its floor (particles
--- counted by their centres, as a strike-off leaves them): { mass (kg), solid (m^3, the solid
--- the particles fill), volume (the container's, m^3), count, bulk_density (kg/m^3),
--- porosity (1 - solid / volume), core_porosity (the same from the particle centres in a core a
--- largest rock clear of the wall, the floor and the surface: the packing without the wall
--- effect) }.
function lab.bulk(w, P, c, height)
  local b = { mass = 0, solid = 0, count = 0, volume = c.area * height }
  local core = { solid = 0, r = c.apothem - P.dmax, z0 = c.z0 + P.dmax, z1 = c.z0 + height - P.dmax }
  for _, p in ipairs(lab.particles(w, P)) do
    local dx, dy = p.pos.x - c.center[1], p.pos.y - c.center[2]
    local r = math.sqrt(dx * dx + dy * dy)
    if p.pos.z <= c.z0 + height and r < c.radius then
      b.mass, b.solid, b.count = b.mass + p.mass, b.solid + p.solid, b.count + 1
      if r < core.r and p.pos.z > core.z0 and p.pos.z < core.z1 then core.solid = core.solid + p.solid end
    end
  end
  b.bulk_density = b.mass / b.volume
  b.porosity = 1 - b.solid / b.volume
  if core.r > 0 and core.z1 > core.z0 then
    b.core_porosity = 1 - core.solid / (math.pi * core.r ^ 2 * (core.z1 - core.z0))
  end
  return b
end

--- Least-squares line z = a + b x through the points; returns b, a, n.
function lab.fit_line(xs, zs)
  local sx, sz, sxx, sxz, n = 0, 0, 0, 0, #xs
  for i = 1, n do sx, sz, sxx, sxz = sx + xs[i], sz + zs[i], sxx + xs[i] ^ 2, sxz + xs[i] * zs[i] end
  local b = (n * sxz - sx * sz) / (n * sxx - sx * sx)
  return b, (sz - b * sx) / n, n
end

--- A thin ribbon mesh along the segment p..q (x, z) in the plane y = y, `width` wide: a fitted
--- line drawn into a side view. Add it when the test is over (it is a wall like any other).
function lab.ribbon(w, p, q, y, width)
  local dx, dz = q[1] - p[1], q[2] - p[2]
  local l = math.sqrt(dx * dx + dz * dz)
  local nx, nz = -dz / l * 0.5 * width, dx / l * 0.5 * width
  local a, b = { p[1] - nx, y, p[2] - nz }, { q[1] - nx, y, q[2] - nz }
  local c, d = { q[1] + nx, y, q[2] + nz }, { p[1] + nx, y, p[2] + nz }
  return w:mesh{ triangles = { { a, b, c }, { a, c, d } }, material = "steel" }
end

--- A side view (from -y) with a nearly parallel projection, so that a ribbon drawn in front of the
--- particles lies over the silhouette it was fitted to: the box lo..hi (x, z) framed.
function lab.side_camera(xlo, xhi, zlo, zhi, aspect)
  local cx, cz = 0.5 * (xlo + xhi), 0.5 * (zlo + zhi)
  local half = math.max(0.5 * (zhi - zlo), 0.5 * (xhi - xlo) / aspect) * 1.15
  local fov = 4
  local dist = half / math.tan(math.rad(fov / 2))
  return { eye = { cx, -dist, cz }, target = { cx, 0, cz }, up = { 0, 0, 1 }, fov = fov }
end

--- The surface of a heap or a slope: the highest point of any ball in each cell of `bin` along
--- the coordinate `coord(ball)` (the distance from a heap's axis, or x along a slope), in
--- `sectors` sectors about the axis (a heap) or one (a slope). Returns the cells as { x, z }, in
--- order of x.
function lab.surface(w, bin, coord, sector, sectors)
  local top = {}
  for _, b in ipairs(w:balls()) do
    local x = coord(b)
    if x >= 0 then
      local k = math.floor(x / bin) + 1
      local s = sector and sector(b) or 1
      local key = s * 100000 + k
      top[key] = math.max(top[key] or 0, b.pos.z + b.radius)
    end
  end
  -- each cell's height: the median over the sectors (a sector with nothing in the cell counts 0),
  -- so that a rock that rolled away from a heap on its own does not make a surface
  local kmax = 0
  for key in pairs(top) do kmax = math.max(kmax, key % 100000) end
  local cells = {}
  for k = 1, kmax do
    local zs = {}
    for s = 1, sectors or 1 do zs[s] = top[s * 100000 + k] or 0 end
    table.sort(zs)
    local m = #zs % 2 == 1 and zs[(#zs + 1) // 2] or 0.5 * (zs[#zs // 2] + zs[#zs // 2 + 1])
    cells[k] = { x = (k - 0.5) * bin, z = m }
  end
  return cells
end

--- The angle of repose fitted to surface cells (lab.surface, in order of x): a least-squares
--- line through the cells standing between 20 % and 80 % of the highest, from the highest
--- outward down to the toe (the first cell at or below 20 %), so that the flat crest and rocks
--- that ran out beyond the toe are left out. Returns { angle (degrees), slope, intercept, n, hmax,
--- x = {...}, z = {...} (the cells fitted) }.
function lab.fit_slope(cells)
  local hmax, top = 0, 1
  for i, c in ipairs(cells) do
    if c.z > hmax then hmax, top = c.z, i end
  end
  local xs, zs = {}, {}
  for i = top, #cells do
    local c = cells[i]
    if c.z <= 0.2 * hmax then break end
    if c.z < 0.8 * hmax then xs[#xs + 1], zs[#zs + 1] = c.x, c.z end
  end
  if #xs < 3 then error(string.format("the slope has %d cells between 20 and 80 %% of its height: too few to fit", #xs), 2) end
  local b, a, n = lab.fit_line(xs, zs)
  return { angle = math.deg(math.atan(-b)), slope = b, intercept = a, n = n, hmax = hmax, x = xs, z = zs }
end

--- Stops the script with the message when the physics check fails.
function lab.check(ok, fmt, ...)
  if not ok then error("physics check: " .. string.format(fmt, ...), 2) end
end

--- Prints the one closing line "result: key=value ..." from { { key, value }, ... } in order
--- (numbers with 6 significant digits).
function lab.result(pairs_)
  local parts = {}
  for _, kv in ipairs(pairs_) do
    local v = kv[2]
    if type(v) == "number" then v = string.format("%.6g", v) end
    parts[#parts + 1] = kv[1] .. "=" .. tostring(v)
  end
  local line = "result: " .. table.concat(parts, " ")
  print(line)
  return line
end

return lab
