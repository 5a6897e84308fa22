-- The 1:18 scale dragline bucket of thesis appendix A, simplified as in §4.1.1.2 (no arch, no
-- top rail, uniform plates, the teeth closed into one lip plate): a mesh shell, a closed virtual
-- volume for the mass measure (§3.3), and the rigid body with appendix A's mass, cg and inertia.
--
-- Bucket frame (the mesh frame): origin at the centre of the lip, x forward (the drag direction),
-- y across, z up. Appendix A gives the CAD model's values with x across, y up and z forward; here
-- they are the same numbers with the axes renamed: cg = (-0.042, 0, 0.062) m,
-- I = {{0.161, 0, -0.014}, {0, 0.158, 0}, {-0.014, 0, 0.23}} kg m^2 about the cg.
--
--   local bucket = require("bucket")
--   local b = bucket.build(w, { lip = {x, y, z}, material = steel, half = false, lock = {"y", "roll", "yaw"} })
--   -- b.body, b.shell, b.volume (meshes), b.inside (the measure), b.hitches (reference frame)
local M = {}

-- sizes, m: floor length, width, side height, set-back of the sides' top front corner; the lip
-- plate reaches TOOTH ahead of the lip and DROP below it; hitch points 0.31 m apart at the front
-- of the side plates, level with the lip (where a dragline's drag chains hitch: a pull 6.2 cm
-- below the cg that holds the bucket's nose up against the teeth's resistance; hitches 5 cm up
-- let the small dragline run tip the bucket over its teeth to 72 degrees, docs/notes.md)
M.L, M.W, M.H, M.A = 0.285, 0.25, 0.165, 0.06
M.TOOTH, M.DROP = 0.05, 0.02
M.HITCH = { x = -0.01, y = 0.155, z = 0 }
M.MASS = 7.891
M.CG = { -0.042, 0, 0.062 }
M.INERTIA = { { 0.161, 0, -0.014 }, { 0, 0.158, 0 }, { -0.014, 0, 0.23 } }

-- the shell between y0 and y1 (-W/2..W/2, or 0..W/2 for the half at a symmetry plane), every
-- normal facing the inside
function M.shell(y0, y1)
  local L, H, A, T, D = M.L, M.H, M.A, M.TOOTH, M.DROP
  local tris = {}
  local function quad(a, b, c, d) tris[#tris + 1] = { a, b, c }; tris[#tris + 1] = { a, c, d } end
  quad({ 0, y0, 0 }, { 0, y1, 0 }, { -L, y1, 0 }, { -L, y0, 0 })        -- floor
  quad({ -L, y0, 0 }, { -L, y1, 0 }, { -L, y1, H }, { -L, y0, H })       -- back
  if y0 < 0 then                                                          -- the side at -W/2
    tris[#tris + 1] = { { 0, y0, 0 }, { -L, y0, 0 }, { -L, y0, H } }
    tris[#tris + 1] = { { 0, y0, 0 }, { -L, y0, H }, { -A, y0, H } }
  end
  tris[#tris + 1] = { { 0, y1, 0 }, { -L, y1, H }, { -L, y1, 0 } }      -- the side at +W/2
  tris[#tris + 1] = { { 0, y1, 0 }, { -A, y1, H }, { -L, y1, H } }
  quad({ 0, y0, 0 }, { T, y0, -D }, { T, y1, -D }, { 0, y1, 0 })        -- lip and teeth
  return tris
end

-- a closed prism: the polygon poly (in x-z) swept from y0 to y1, normals outward
function M.prism(poly, y0, y1)
  local t, area = {}, 0
  for i = 1, #poly do
    local p, q = poly[i], poly[i % #poly + 1]
    area = area + p[1] * q[2] - q[1] * p[2]
  end
  if area < 0 then local r = {}; for i = #poly, 1, -1 do r[#r + 1] = poly[i] end; poly = r end
  for i = 2, #poly - 1 do                                              -- caps
    t[#t + 1] = { { poly[1][1], y0, poly[1][2] }, { poly[i][1], y0, poly[i][2] }, { poly[i + 1][1], y0, poly[i + 1][2] } }
    t[#t + 1] = { { poly[1][1], y1, poly[1][2] }, { poly[i + 1][1], y1, poly[i + 1][2] }, { poly[i][1], y1, poly[i][2] } }
  end
  for i = 1, #poly do                                                  -- sides
    local p, q = poly[i], poly[i % #poly + 1]
    t[#t + 1] = { { p[1], y0, p[2] }, { q[1], y1, q[2] }, { q[1], y0, q[2] } }
    t[#t + 1] = { { p[1], y0, p[2] }, { p[1], y1, p[2] }, { q[1], y1, q[2] } }
  end
  return t
end

-- the volume the floor, back and sides enclose: 10.5 L for the whole bucket
function M.volume(y0, y1)
  return M.prism({ { 0, 0 }, { -M.L, 0 }, { -M.L, M.H }, { -M.A, M.H } }, y0, y1)
end

-- does a sphere of radius r at p (world) touch the bucket's box or its teeth, lip at `lip`?
function M.hits(lip, p, r, y0, y1)
  local dx, dz = p.x - lip[1], p.z - lip[3]
  local across = p.y > lip[2] + y0 - r and p.y < lip[2] + y1 + r
  local box = dx > -M.L - r and dx < r and dz > -r and dz < M.H + r
  local teeth = dx > -r and dx < M.TOOTH + r and dz > -M.DROP - r and dz < r
  return across and (box or teeth)
end

-- clear the grains (free balls, and clumps by their bounding sphere: diameter = scale for the
-- rock shapes) from the bucket's inside and around its walls and teeth (PFC's way of seating a
-- wall in a bed). Returns the number of balls and clumps removed.
function M.carve(w, lip, half)
  local y0, y1 = half and 0 or -M.W / 2, M.W / 2
  local balls, clumps = 0, 0
  for _, c in ipairs(w:clumps()) do
    if M.hits(lip, c.pos, c.scale / 2, y0, y1) then w:delete(c); clumps = clumps + 1 end
  end
  local free = {}
  for _, b in ipairs(w:balls{ clumped = false }) do
    if M.hits(lip, b.pos, b.radius, y0, y1) then free[#free + 1] = b end
  end
  for _, b in ipairs(free) do w:delete(b) end
  return #free, clumps
end

-- the bucket in w with its lip at `lip`: o.material (the shell's), o.half (only y >= 0, with half
-- the mass and inertia, for a symmetry plane at y = lip.y), o.lock (body locks)
function M.build(w, o)
  local half = o.half
  local y0, y1 = half and 0 or -M.W / 2, M.W / 2
  local f = half and 0.5 or 1
  local shell = w:mesh{ triangles = M.shell(y0, y1), material = o.material, pos = o.lip }
  -- o.volume: an STL file of the bucket's volume (bucket frame) instead of the built-in prism
  local volume = o.volume and w:mesh{ file = o.volume, pos = o.lip, contact = false }
                 or w:mesh{ triangles = M.volume(y0, y1), pos = o.lip, contact = false }
  local inertia = {}
  for i = 1, 3 do inertia[i] = {}; for j = 1, 3 do inertia[i][j] = f * M.INERTIA[i][j] end end
  local body = w:body{ walls = { shell, volume }, mass = f * M.MASS, cg = M.CG, inertia = inertia, lock = o.lock }
  local inside = w:measure{ mesh = volume }
  local hitches = {}
  for _, s in ipairs(half and { M.HITCH.y } or { -M.HITCH.y, M.HITCH.y }) do hitches[#hitches + 1] = { M.HITCH.x, s, M.HITCH.z } end
  return { body = body, shell = shell, volume = volume, inside = inside, hitches = hitches, half = half }
end

-- the pictures every bucket scenario ends with: a view following the body (cut at y = 0, the grains
-- inside the measure highlighted) and the logged series against the cg x-coordinate, as the thesis
-- plots them. plots = { {y column(s), file, y label}, ... }
function M.pictures(w, o)
  w:snapshot{ file = o.prefix .. "_follow.png", width = o.width, height = o.height, camera = { follow = o.body, view = "iso" },
              cut = { point = { 0, 0, 0 }, normal = { 0, -1, 0 } }, color = { field = "inside", measure = o.inside },
              caption = "inside the bucket, cut at y = 0" }
  for _, p in ipairs(o.plots) do
    w:plot{ series = o.series, x = "x", y = p[1], file = o.prefix .. "_" .. p[2] .. ".png", xlabel = "cg x [m]", ylabel = p[3] }
  end
end

return M
