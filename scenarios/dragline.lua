-- The thesis's dragline study end to end (chapters 3, 4 and 8): a 1:18 scale bucket dragged by
-- two cables through a bed of crushed rock (clumps of the four rock shapes), with the speed-ups
-- of chapter 4 as switches. Logs, against the bucket's cg x-coordinate, the force in each cable,
-- pitch and roll, cg z, the work done by the cables and the mass inside the bucket, writes plots
-- and snapshots beside the run file and a short report (dragline_report.txt) that classifies the
-- run as engaged, partly engaged or not engaged (thesis §7.1).
--
--   scree run scenarios/dragline.lua [--set name=value ...] [--out folder] [--threads 2]
--
--   size         tiny | small | full   (default small: rock 1.6x coarser, see docs/dragline.md)
--   inclination  drag bed inclination, degrees (default 1.44; the thesis: 1.44, 15, 25)
--   speed        cable reel-in speed, m/s (default 0.2; the thesis: 0.1, 0.16, 0.2)
--   damping      local15 | local05 | viscous (thesis table 5.1; default local15)
--   bed          parabolic | rect (§4.1.1.1; default parabolic)
--   mass         union | sum  a clump's mass from the union of its spheres (default) or their sum, as
--                PFC3D 3.0 gave it and table 5.1's density assumes (docs/calibration.md)
--   cells        1 | 0  soil cells (§4.1.1.5; default 1)
--   symmetry     1 | 0  symmetry plane at y = 0 (§4.1.1.6; default 1)
--   removal      1 | 0  obsolete-particle removal behind the bucket (§4.1.1.4; default 0)
--   time         simulated drag time, s (default per size)
--   stiffness    factor on table 5.1's kn = ks (default 0.1 for tiny and small, 1 for full; §4.2.2's trade)
--   planar       1 | 0  lock the bucket to planar motion (default: on with the symmetry plane)
--   window       soil-cell window length in bucket lengths (default 4: 1 behind, 1 bucket, 2 ahead)
--   back_wall    1 | 0  a steel wall that follows the face the soil cells leave behind the bucket, holding
--                the bed up the slope as the deleted rock did (default 0: the face is free, as the
--                thesis's cells left it; docs/dragline.md shows a steep bed sliding without it)
--   seed, cable_damping, volume (an STL of the bucket volume for the mass measure), pictures (0: none),
--   cache (folder of the tile and bed checkpoints, default the output folder), tile_checkpoint, bed_checkpoint
--   (reuse these files: one saved from a different scene is an error naming what differs),
--   origin_distance, origin_height (the drag origin ahead of the hitches and above the bed surface, m),
--   hitch_height (the hitch points above the lip, m),
--   depth        the bed's depth, m (default per size: 0.12, 0.15, 0.18; the rig had a bucket width below the bucket, §6.2)
--   floor_contact 1 | 0  the bucket's vertices touch the bed's rigid floor (default 1; walls touch
--   only balls otherwise, and a bucket that digs to the floor goes through it), floor_stiffness
--   (N/m per vertex, default 1e6), floor_friction (default 0.3, dry steel on steel),
--   settle (the most simulated time each tile or bed settle may take, s; default per size; a cached
--   tile or bed is reused whatever budget made it)
--   checkpoint_every  simulated seconds between resume checkpoints in the output folder, of the
--                drag and of the pour's settles (default 0.25; 0: none); a drag or a pour that stops
--                before its end (killed, a time limit) goes on from the last one when the same
--                command runs again, bit for bit
--   stop_after   end this sitting after this many seconds of drag, with a resume checkpoint
--                (exit status 75: not finished); stop_pour_after: the same for the pour's simulated
--                seconds (the tile's and the bed's); resume (default 1; 0: start afresh)
--
-- Frames: the bed frame has x along the bed in the drag direction (up the slope), y across, z
-- normal to the bed's floor; gravity is turned by the inclination about y, so the bed, bucket
-- and pictures stay axis-aligned. The bucket frame is scenarios/lib/bucket.lua's.
local bucket = require("bucket")
local rocks = require("rock")
local sitting = require("sitting")              -- scenarios/lib/sitting.lua: resume checkpoints

local args = require("args")                    -- scenarios/lib/args.lua: the --set knobs
local arg, bad, pick, flag = args.get, args.bad, args.choice, args.flag

-- ------------------------------------------------------------------ the case
local size = pick("size", "small", { "tiny", "small", "full" })
local PRESETS = {
  --        coarse: rock sizes times this; clear: side clearance in bucket widths; depth: bed depth, m
  -- stiff: stiffness times this (the thesis's §4.2.2 trade: a softer rock, a longer time step);
  -- solve: the unbalanced-force ratio a settle aims at, settle: the most simulated time it may take, s
  tiny  = { coarse = 1.6, clear = 0.3, depth = 0.12, time = 0.5, stiff = 0.1, solve = 2e-2, settle = 0.25 },
  small = { coarse = 1.6, clear = 1.0, depth = 0.15, time = 1.2, stiff = 0.1, solve = 1e-2, settle = 0.4 },
  full  = { coarse = 1.0, clear = 1.0, depth = 0.18, time = 2.0, stiff = 1.0, solve = 5e-3, settle = 0.3 },
}
local P = {}
for k, v in pairs(PRESETS[size]) do P[k] = v end
P.settle = arg("settle", P.settle)
-- --set depth=D: the bed's depth, m (thesis §6.2: the rig left at least one bucket width of rock
-- between the bucket and every wall, the floor included; the presets are shallower, to stay cheap)
P.depth = arg("depth", P.depth)
if type(P.depth) ~= "number" or P.depth < 0.08 or P.depth > 1 then bad("depth", "the bed depth must be a number of metres in [0.08, 1]") end
if type(P.settle) ~= "number" or P.settle <= 0 then bad("settle", "the settle budget must be a number of simulated seconds > 0") end
local scheme = pick("damping", "local15", { "local15", "local05", "viscous" })
local bedshape = pick("bed", "parabolic", { "parabolic", "rect" })
-- how a clump takes its mass: "union" (the solid its spheres fill) or "sum" (PFC3D 3.0's, in which
-- table 5.1's density was calibrated; docs/calibration.md)
local massconv = pick("mass", "union", { "union", "sum" })
local cells = flag("cells", 1)
local symmetry = flag("symmetry", 1)
local removal = flag("removal", 0)
local planar = flag("planar", symmetry and 1 or 0)
local pictures = flag("pictures", 1)
local seed = arg("seed", 7)
local drag_time = arg("time", P.time)
local window = arg("window", 4)
local back_wall = flag("back_wall", 0)
if back_wall and not cells then bad("back_wall", "the back wall follows the soil cells' back face: it needs --set cells=1") end
if type(drag_time) ~= "number" or drag_time <= 0 then bad("time", "the drag time must be a number > 0 s") end
-- --set distance=N: drag N bucket lengths of reeled-in cable instead of a time, so that runs at
-- different speeds cover the same ground (the speed series)
local distance = arg("distance", nil)
if distance ~= nil then
  if args.get("time") ~= nil then bad("distance", "give time or distance, not both") end
  if type(distance) ~= "number" or distance <= 0 then bad("distance", "the drag distance must be a number of bucket lengths > 0") end
end
if type(window) ~= "number" then bad("window", "expected a number of bucket lengths") end
if cells and window < 3 then
  bad("window", string.format("the soil-cell window (%.3g bucket lengths = %.3f m) must hold the bucket with one length behind and at least one ahead (>= 3)",
                              window, window * bucket.L))
end

-- thesis table 5.1's calibrated rock for the scheme (scenarios/lib/rock.lua)
local stiff = arg("stiffness", P.stiff)           -- --set stiffness=1: table 5.1's kn at any size
if type(stiff) ~= "number" or stiff <= 0 or stiff > 1 then bad("stiffness", "the stiffness factor must be in (0, 1]") end
local S = rocks.scheme(scheme, stiff)

local inclination = arg("inclination", 1.44)
local speed = arg("speed", 0.2)
if type(inclination) ~= "number" then bad("inclination", "expected degrees") end
if distance ~= nil and type(speed) == "number" and speed > 0 then drag_time = distance * require("bucket").L / speed end
-- a cohesionless bed stands at most at its angle of repose; for these rocks about atan(friction)
local repose = math.deg(math.atan(S.friction))
if inclination < 0 or inclination >= repose then
  bad("inclination", string.format("the bed cannot hold at %.3g degrees: it must be in [0, %.1f) degrees, below the rock's angle of repose atan(friction %.2f) of the %s scheme",
                                   inclination, repose, S.friction, scheme))
end
if type(speed) ~= "number" or speed <= 0 or speed > 1 then
  bad("speed", "the drag speed must be in (0, 1] m/s (the thesis's range is 0.1-0.2 m/s; faster drags leave the quasi-static regime the rock was calibrated for)")
end

-- ------------------------------------------------------------------ the geometry (bed frame)
local L, W = bucket.L, bucket.W
local T = L                                     -- a soil cell (tile) is one bucket length long
local half = symmetry
local BW = W + 2 * P.clear * W                   -- bed width: the bucket plus the clearance each side (§6.2)
local y0, y1 = half and 0 or -BW / 2, BW / 2
local H = P.depth
local LIP0 = 2 * L                              -- the lip starts two bucket lengths from the back wall
local travel = speed * drag_time                -- the most the cables can reel in
local tiles = 4 + math.ceil(travel / T)         -- the bed: one length behind, the bucket, the travel, two ahead
if cells then tiles = math.max(tiles, math.ceil(window)) end  -- and at least the soil cells' first window
local BL = tiles * T
if cells then tiles = math.max(3, math.ceil(window)) end
local DEPTH = 0.03                              -- the lip starts this far below the surface
local function floor_z(x)                       -- the bed's floor: parabolic (§4.1.1.1) or flat
  if bedshape == "rect" then return 0 end
  local s = math.min(1, math.max(0, x / BL))
  return H * 0.75 * (1 - 4 * s * (1 - s))        -- depth H at the middle, H/4 at the ends: 25 % fewer grains
end
if bedshape == "parabolic" and floor_z(LIP0) > H - DEPTH - bucket.DROP - 0.02 then
  error(string.format("the parabolic bed (size %s, depth %.3f m) is too shallow under the bucket's start: floor at %.3f m; use bed=rect or a longer bed",
                      size, H, floor_z(LIP0)))
end

-- checkpoint names carry every tag a study or a seed scan varies, so that such runs share one cache folder
-- (a scheme whose rock another shares, local05's with local15's, uses that one's tile and bed:
-- both settle with the same settling damping, so they are the same bit for bit; rock.bed_scheme)
local bed_scheme = rocks.bed_scheme(scheme)
local tag = string.format("%s_%s_%s_%s_s%s_k%.3g", size, bedshape, bed_scheme, half and "half" or "full", tostring(seed), stiff)
local scene = { scene = "dragline", size = size, bed = bedshape, damping = bed_scheme, symmetry = half, seed = seed, coarse = P.coarse, kn = S.kn,
                width = BW, depth = H, tile = T, version = 1 }
if massconv == "sum" then tag, scene.mass = tag .. "_sum", "sum" end     -- (union caches keep their names and tags)
if H ~= PRESETS[size].depth then tag = tag .. string.format("_d%.4g", H) end  -- (a preset's depth keeps its names)

-- ------------------------------------------------------------------ materials and rock
local function set_damping(w, settling) rocks.set_damping(w, S, settling) end
local function materials(w) return rocks.materials(w, S) end

local function side_walls(w, steel, mirror, x0)
  w:plane{ point = { x0, 0, 0 }, normal = { 1, 0, 0 }, material = steel }
  w:plane{ point = { 0, y1, 0 }, normal = { 0, -1, 0 }, material = steel }
  if half then w:plane{ point = { 0, 0, 0 }, normal = { 0, 1, 0 }, material = mirror }   -- the symmetry plane
  else w:plane{ point = { 0, y0, 0 }, normal = { 0, 1, 0 }, material = steel } end
end
local function quad_x(x)                        -- a wall across the bed at x (front of a tile or the window)
  return { { { x, y0, -0.05 }, { x, y1, -0.05 }, { x, y1, 2 * H } }, { { x, y0, -0.05 }, { x, y1, 2 * H }, { x, y0, 2 * H } } }
end

-- 1. the pre-settled tile: rock poured into a box one bucket length long, settled, cut at depth H
local cache = arg("cache", scree.out)           -- where tile and bed checkpoints are kept (a study shares one)
-- absolute, so that w:checkpoint (which puts relative names into the output folder) and io.open agree
if cache:sub(1, 1) ~= "/" then cache = (os.getenv("PWD") or ".") .. "/" .. cache end
os.execute(string.format("mkdir -p %q", cache))
local tile_file = "tile_" .. tag .. ".h5"
local tile_path = cache .. "/" .. tile_file

-- a pour (the tile's rounds, the bed's settle) that stops midway goes on from its last resume
-- checkpoint in the output folder (tile_resume.h5 and .lua, bed_resume.h5 and .lua) when the same
-- command runs again, bit for bit: the settles run in pieces of checkpoint_every simulated seconds,
-- with a checkpoint after each round's fall and between the pieces; --set stop_pour_after=S ends
-- this sitting at the first checkpoint after S simulated seconds of pouring (exit status 75)
local OUT = scree.out:sub(1, 1) == "/" and scree.out or (os.getenv("PWD") or ".") .. "/" .. scree.out
local knobs = {}
for k, v in pairs(args.all()) do
  if k ~= "resume" and k ~= "stop_after" and k ~= "checkpoint_every" and k ~= "stop_pour_after" then knobs[#knobs + 1] = k .. "=" .. tostring(v) end
end
table.sort(knobs)
knobs = table.concat(knobs, " ")
local RESUMING = flag("resume", 1)
local CHECKPOINT_EVERY = arg("checkpoint_every", 0.25)
if type(CHECKPOINT_EVERY) ~= "number" or CHECKPOINT_EVERY < 0 then bad("checkpoint_every", "expected simulated seconds >= 0 (0: no resume checkpoints)") end
local STOP_POUR_AFTER = arg("stop_pour_after", nil)
if STOP_POUR_AFTER ~= nil and (type(STOP_POUR_AFTER) ~= "number" or STOP_POUR_AFTER <= 0) then
  bad("stop_pour_after", "expected simulated seconds of pouring > 0")
end
if STOP_POUR_AFTER and CHECKPOINT_EVERY == 0 then bad("stop_pour_after", "needs resume checkpoints to stop at (checkpoint_every > 0)") end
local poured_before = 0                         -- simulated seconds of the pours finished in this sitting
-- each pour's resume pair (what = "tile" or "bed"), tagged with its scene and the knobs
local function pour_sitting(what, tags)
  local t = {}
  for k, v in pairs(tags) do t[k] = v end
  t.knobs, t.pour = knobs, what
  return sitting.new(OUT .. "/" .. what .. "_resume", t)
end
-- where a saved pour stands, for the log
local function where(st)
  if st.pour == "bed" then return "settling" end
  if st.part == "cut" then return "settling after the cut" end
  local p = st.inner
  if not p.falling_done then return string.format("before round %d", p.round) end
  return string.format("round %d, %s", p.round, p.settled and "settling" or "fallen")
end
-- the state saved by a pour, on its restored world; nil when there is none
local function pour_resumed(r)
  if not RESUMING then return nil end
  local w, st = r:load()
  if not w then return nil end
  st.sittings = st.sittings + 1
  print(string.format("%s: resumed the pour from %s at t = %.4f s (sitting %d: %s)", st.pour, r.world, w.time, st.sittings, where(st)))
  return w, st
end
-- the pieces a pour settles in: a resume checkpoint between them; the sitting stops once it has
-- poured stop_pour_after simulated seconds
local function pour_pieces(r, w, st, t_start, inner)
  return { every = CHECKPOINT_EVERY, state = inner,
           save = function(s)
             if CHECKPOINT_EVERY == 0 then return end
             st.inner = s
             r:save(w, st)
             local poured = poured_before + (w.time - t_start)
             if STOP_POUR_AFTER and poured >= STOP_POUR_AFTER - 1e-9 then
               print(string.format("%s: stopped after %.3g s of pouring in this sitting (t = %.4f s, %s); run the same command again to resume",
                                   st.pour, poured, w.time, where(st)))
               os.exit(75)
             end
           end }
end
local function make_tile()
  local r = pour_sitting("tile", scene)
  local w, st = pour_resumed(r)
  if not w then
    w = scree.world{ gravity = { 0, 0, -9.81 }, dt = "auto", safety = 0.8, seed = seed }
    local _, steel, mirror = materials(w)
    side_walls(w, steel, mirror, 0)
    w:plane{ point = { 0, 0, 0 }, normal = { 0, 0, 1 }, material = steel }
    w:mesh{ triangles = quad_x(T), material = steel }
    st = { pour = "tile", part = "rounds", sittings = 1 }
  end
  local t_start = w.time
  if st.part == "rounds" then
    local shapes = not st.inner and w:rock_shapes{ mass = massconv } or nil
    st.n, st.steps = rocks.pour(w, S, { lo = { 0, y0, 0 }, hi = { T, y1, 0 } }, H, { coarse = P.coarse, solve = P.solve, settle = P.settle,
                                                                                       shapes = shapes, pieces = pour_pieces(r, w, st, t_start, st.inner) })
    st.cut = 0
    for _, c in ipairs(w:clumps()) do if c.pos.z > H then w:delete(c); st.cut = st.cut + 1 end end
    w:run{ steps = 200 }
    st.part, st.inner = "cut", nil
  end
  rocks.settle(w, P.solve, math.ceil(0.25 * P.settle / w.dt), st.inner or {}, pour_pieces(r, w, st, t_start, st.inner))
  print(string.format("tile: %d clumps (%d balls) poured, %d settling steps, %d cut above z = %.3f m", st.n, w.ball_count, st.steps, st.cut, H))
  w:checkpoint(tile_path, scene)
  poured_before = poured_before + (w.time - t_start)
  r:remove()
end
local exists = sitting.exists
-- --set tile_checkpoint=FILE / bed_checkpoint=FILE reuse given files; one saved from a different scene is an error naming what differs
tile_path = arg("tile_checkpoint", tile_path)
if not exists(tile_path) then make_tile()
else pour_sitting("tile", scene):remove() end   -- (a pair left by a pour stopped after it saved the tile)
local tile = {}
do
  local tw = scree.restore(tile_path, scene)
  for _, c in ipairs(tw:clumps()) do
    tile[#tile + 1] = { template = c.template, pos = c.pos, orientation = c.orientation, scale = c.scale, mass = c.mass, count = c.count }
  end
end

-- 2. the bed: tiles laid end to end (the whole bed, or the soil-cell window), settled under the
-- inclined gravity, saved and reused
local theta = math.rad(inclination)
local gravity = { -9.81 * math.sin(theta), 0, -9.81 * math.cos(theta) }
local bed_scene = {}
for k, v in pairs(scene) do bed_scene[k] = v end
bed_scene.inclination, bed_scene.cells, bed_scene.window, bed_scene.length = inclination, cells, cells and window or 0, BL
-- the file name holds every tag that differs between the cases of a study (a bed's length follows the drag time)
local bed_path = arg("bed_checkpoint", string.format("%s/bed_%s_%s_%.4g_L%.4g.h5", cache, tag, cells and ("cells" .. window) or "whole",
                                                     inclination, BL))
local function lay_tile(w, x)
  local m, n = 0, 0
  for _, c in ipairs(tile) do
    local p = { c.pos.x + x, c.pos.y, c.pos.z }
    if p[3] - c.scale / 2 > floor_z(p[1]) then
      w:clump{ template = c.template, pos = p, orientation = c.orientation, scale = c.scale, material = "rock" }
      m, n = m + c.mass, n + c.count
    end
  end
  return m, n
end
local function make_bed()
  local r = pour_sitting("bed", bed_scene)
  local w, st = pour_resumed(r)
  if not w then
    w = scree.world{ gravity = gravity, dt = "auto", safety = 0.8, seed = seed }
    local _, steel, mirror = materials(w)
    w:rock_shapes{ mass = massconv }
    side_walls(w, steel, mirror, 0)
    if bedshape == "rect" then w:plane{ point = { 0, 0, 0 }, normal = { 0, 0, 1 }, material = steel }
    else
      local tris, n = {}, 48
      for i = 0, n - 1 do
        local xa, xb = BL * i / n, BL * (i + 1) / n
        local za, zb = floor_z(xa), floor_z(xb)
        tris[#tris + 1] = { { xa, y0, za }, { xb, y0, zb }, { xb, y1, zb } }
        tris[#tris + 1] = { { xa, y0, za }, { xb, y1, zb }, { xa, y1, za } }
      end
      w:mesh{ triangles = tris, material = steel }
    end
    for k = 0, tiles - 1 do lay_tile(w, k * T) end
    set_damping(w, true)
    w:mesh{ triangles = quad_x(0), material = steel, pos = { tiles * T, 0, 0 } }   -- the front wall (moves with the soil cells)
    w:run{ steps = 1 }
    st = { pour = "bed", sittings = 1 }
  end
  local steps = rocks.settle(w, P.solve, math.ceil(P.settle / w.dt), st.inner or {}, pour_pieces(r, w, st, w.time, st.inner))
  print(string.format("bed: %d tiles, %d clumps (%d balls), %d settling steps at %.3g degrees", tiles, #w:clumps(), w.ball_count, steps, inclination))
  w:checkpoint(bed_path, bed_scene)
  r:remove()
  return w
end
-- --set pour_only=1: stop once the tile and the bed are saved (a study pours its beds first)
local pour_only = flag("pour_only", 0)

-- a drag that stopped (killed, out of time, --set stop_after) resumes from the last of its
-- checkpoints in the output folder: the world (dragline_resume.h5) and what this script keeps
-- (dragline_resume.lua: the rows logged so far, the bookkeeping, the clocks); --set resume=0
-- starts afresh. Both are removed when the run ends.
local drag_scene = {}
for k, v in pairs(bed_scene) do drag_scene[k] = v end
drag_scene.knobs, drag_scene.drag = knobs, 1
local drag_sitting = sitting.new(OUT .. "/dragline_resume", drag_scene)
local resumed                                   -- the saved state when resuming
if not pour_only and RESUMING then
  local rw, st = drag_sitting:load()
  if rw then resumed = st; resumed.w = rw end
end

local w, B, body, inside, front_wall, front, back_mesh, floor_contact, cables, z_settled, lip
local double = half and 2 or 1                    -- reported loads and mass are the whole bucket's
if resumed then
  -- the handles of the restored world, found as they were saved
  w = resumed.w
  local meshes = w:meshes()
  B = { shell = meshes[resumed.shell_mesh] }
  body, inside, cables = w:bodies()[1], w:measures()[1], w:cables()
  front_wall, front = meshes[resumed.front_mesh], resumed.front
  back_mesh = resumed.back_mesh and meshes[resumed.back_mesh]
  floor_contact = w:body_contacts()[1]
  z_settled, lip = resumed.z_settled, resumed.lip
  print(string.format("dragline: resumed from %s at t = %.4f s (%.3f s of %.3f s dragged, sitting %d)", drag_sitting.world, w.time, w.time - resumed.t0,
                      drag_time, resumed.sittings + 1))
else
  if exists(bed_path) then
    w = scree.restore(bed_path, bed_scene)
    pour_sitting("bed", bed_scene):remove()       -- (a pair left by a pour stopped after it saved the bed)
    print("bed: reused " .. bed_path)
  else
    w = make_bed()
  end
  if pour_only then
    print("dragline: bed ready in " .. bed_path)
    return
  end
  set_damping(w, false)
  local meshes = w:meshes()
  front_wall = meshes[#meshes]                    -- the bed's last mesh is its front wall
  front = front_wall.pos.x
  -- the back wall (--set back_wall=1) waits behind the bed's back plane until the first cell goes
  if back_wall then back_mesh = w:mesh{ triangles = quad_x(0), material = "steel", pos = { -0.05, 0, 0 } } end

  -- 3. the bucket, seated with its lip DEPTH below the surface, settled with slack cables
  -- the surface where the bucket starts: the height the top grains reach over its footprint
  local tops = {}
  for _, c in ipairs(w:clumps{ region = { min = { LIP0 - L, -1, -1 }, max = { LIP0 + bucket.TOOTH, 1, 1 } } }) do tops[#tops + 1] = c.pos.z + c.scale / 4 end
  table.sort(tops)
  local surface = #tops > 0 and tops[math.max(1, math.floor(0.9 * #tops))] or H
  lip = { LIP0, 0, surface - DEPTH }
  local _, carved_clumps = bucket.carve(w, lip, half)
  B = bucket.build(w, { lip = lip, material = "steel", half = half, volume = arg("volume", nil),
                        lock = planar and { "y", "roll", "yaw" } or nil })
  body, inside = B.body, B.inside
  print(string.format("bucket: measure volume %.2f L (whole bucket), cg (%.3f, %.3f, %.3f) m; %d clumps cleared",
                      double * inside.volume * 1e3, body.pos.x, body.pos.y, body.pos.z, carved_clumps))

  -- the rig's floor is rigid steel: the bucket's vertices touch the bed's floor (the parabolic
  -- mesh, or the plane z = 0 of a rectangular bed), stiff enough that its weight on two vertices
  -- sinks it by hundredths of a millimetre, damped, with dry steel friction
  if flag("floor_contact", 1) then
    local floor
    if bedshape == "rect" then
      for _, p in ipairs(w:planes()) do
        if p.normal.z > 0.999 and math.abs(p.point.z) < 1e-12 then floor = p end
      end
    else
      floor = w:meshes()[1]
    end
    assert(floor, "dragline: the bed's floor was not found")
    floor_contact = w:body_contact{ body = body, wall = floor, stiffness = arg("floor_stiffness", 1e6), damping = 0.3,
                                    friction = arg("floor_friction", 0.3) }
  end

  -- 4. the cables: from the hitch points to a fixed drag origin ahead of the bucket, above the bed
  local ORIGIN = { x = arg("origin_distance", 1.5), z = arg("origin_height", 0.25) }
  cables = {}
  local HITCH_Z = arg("hitch_height", bucket.HITCH.z)  -- the hitch points' height above the lip, m
  for k, h in ipairs(B.hitches) do
    h[3] = HITCH_Z
    local hx = lip[1] + h[1]
    cables[k] = w:cable{ body = body, hitch = h, anchor = { hx + ORIGIN.x, h[2], H + ORIGIN.z }, stiffness = 2e5 / double,
                         speed = 0, damping = arg("cable_damping", 0) }
  end
  -- the bucket settles into the bed on slack cables, then its cg height is averaged over 20 ms
  -- (it rattles on the rock at tens of hertz, a millimetre or so): the reference of the cg drop
  w:run{ time = size == "tiny" and 0.03 or 0.08 }
  local sum, k = 0, 0
  for _ = 1, 20 do
    w:run{ time = 0.001 }
    sum, k = sum + body.pos.z, k + 1
  end
  z_settled = sum / k
  print(string.format("bucket: settled, cg height %.4f m (mean of 20 ms; now %.4f m)", z_settled, body.pos.z))
end

-- mass bookkeeping: what the bed holds now, and every clump inserted or deleted from here on
local function present()
  local m = 0
  for _, c in ipairs(w:clumps()) do m = m + c.mass end
  return m
end
local book = resumed and resumed.book or { start = present(), start_balls = w.ball_count, inserted = 0, deleted = 0, inserted_balls = 0,
                                           deleted_balls = 0, cells_added = 0, cells_removed = 0, removals = 0 }
local function delete_behind(x)
  local m, n = 0, 0
  for _, c in ipairs(w:clumps{ region = { min = { -1, -1, -1 }, max = { x, 1, 1 } } }) do
    m, n = m + c.mass, n + c.count
    w:delete(c)
  end
  book.deleted, book.deleted_balls = book.deleted + m, book.deleted_balls + n
  return n
end
local lip_x = function() return B.shell.pos.x end
local back = resumed and resumed.back or 0
local function soil_cells()
  -- keep two bucket lengths (window - 2) ahead of the lip, but no cell past the end of the bed's
  -- floor (its rock would fall off the floor's end): a drag that outruns its planned length
  -- (the lip moves a little more than the cables reel in) keeps the last front
  while lip_x() + (window - 2) * L > front do
    if front + T > BL + 1e-9 then
      book.floor_end = book.floor_end or { t = w.time, lip = lip_x() }  -- when the window first wanted a cell past the floor
      break
    end
    front_wall.pos = { front + T, 0, 0 }
    local m, n = lay_tile(w, front)
    front = front + T
    book.inserted, book.inserted_balls, book.cells_added = book.inserted + m, book.inserted_balls + n, book.cells_added + 1
  end
  while lip_x() - 2 * L > back + T do                  -- one bucket length behind the bucket's back
    back = back + T
    delete_behind(back)
    book.cells_removed = book.cells_removed + 1
    book.back_due = back_mesh ~= nil              -- the back wall follows once the deletion has taken effect
  end
end
local function back_face()
  -- the back wall goes to the rearmost point of the rock left (the clumps kept have their centres
  -- past the cut, their members reach behind it), so it touches the face without overlapping it;
  -- called a step or more after the deletion, when the deleted balls are gone
  local rear = back
  for _, b in ipairs(w:balls{ region = { min = { back - L, -1, -1 }, max = { back + L, 1, 1 } } }) do rear = math.min(rear, b.pos.x - b.radius) end
  back_mesh.pos = { rear - 1e-4, 0, 0 }
  book.back_due, book.back_moves, book.back_x = false, (book.back_moves or 0) + 1, rear - 1e-4
end
local function soil_cells_and_back()
  if book.back_due then back_face() end
  soil_cells()
end

-- 5. logging: against the cg x-coordinate, as thesis figures 7.2-7.9 and 8.1-8.7
local log = w:series("bucket")
local rows = resumed and resumed.rows or {}
if resumed then for _, r in ipairs(rows) do log:row(r) end end   -- the rows of the earlier sittings, into this run file
local x0, z0 = resumed and resumed.x0 or body.pos.x, z_settled   -- the settled bucket
-- the bucket's weight along the slope, which the cables also work against (thesis §7.1, the
-- second fig. 7.5: "calculated using the inclination angle and initial weight of the bucket")
local slope_weight = double * body.mass * 9.81 * math.sin(math.rad(inclination))
local taut_positive, slack_zero = true, true
if resumed then taut_positive, slack_zero = resumed.taut_positive, resumed.slack_zero end
local function record(w)
  local f1 = cables[1].tension
  local f2 = half and f1 or cables[2].tension
  for _, c in ipairs(cables) do
    if c.taut and c.tension <= 0 then taut_positive = false end
    if not c.taut and c.tension ~= 0 then slack_zero = false end
  end
  local work = 0
  for _, c in ipairs(cables) do work = work + double * c.work end
  local r = { t = w.time, x = body.pos.x, z = body.pos.z, pitch = math.deg(body.pitch), roll = math.deg(body.roll), force1 = f1, force2 = f2,
              drag = f1 + f2, work = work, work_corrected = work - slope_weight * (body.pos.x - x0), lengths = (body.pos.x - x0) / L,
              mass = double * inside.mass,
              count = double * inside.count, balls = w.ball_count, front = front_wall.force.x, back = back_mesh and back_mesh.force.x or 0, inserted = book.inserted, deleted = book.deleted,
              floor = floor_contact and double * floor_contact.force:norm() or 0, floor_vertices = floor_contact and floor_contact.touching or 0 }
  rows[#rows + 1] = r
  log:row(r)
end

-- 6. pictures beside the run file: a side view cut at the symmetry plane y = 0 (the near half
-- hidden) coloured by speed, a view that follows the bucket with the grains inside highlighted
local PW, PH = 1280, 720
if size == "tiny" then PW, PH = 320, 180 end
local halve = { point = { 0, 0, 0 }, normal = { 0, -1, 0 } }
local function side(name)
  if pictures then
    w:snapshot{ file = name, width = PW, height = PH, camera = "side", color = "speed", range = { 0, 1.5 * speed }, cut = halve,
                caption = string.format("dragline %s, %.3g deg, %.3g m/s, cut at y = 0", scheme, inclination, speed) }
  end
end
if not resumed then side("dragline_start.png") end

-- 7. drag: reel in, ramping the speed up over RAMP s so the cables do not snap taut
local RAMP, t0 = 0.05, resumed and resumed.t0 or w.time
w:every(20, function(w)
  local f = math.min(1, (w.time - t0) / RAMP)
  for _, c in ipairs(cables) do c.speed = f * speed end
end)
w:every({ time = 0.005 }, record)
if cells then w:every({ time = 0.01 }, soil_cells_and_back) end
local REMOVAL_INTERVAL = 0.1
if removal then
  w:every({ time = REMOVAL_INTERVAL }, function(w)
    local n = delete_behind(lip_x() - 2 * L)
    if n > 0 then book.removals = book.removals + 1 end
  end)
end
local fill_k = resumed and resumed.fill_k or 0      -- the fill pictures' number (counted here, so that a resumed run goes on with it)
if pictures and size ~= "tiny" then
  w:every({ time = drag_time / 12 }, function(w)
    side(string.format("dragline_fill_%04d.png", fill_k))
    fill_k = fill_k + 1
  end)
end
-- stop before the lip reaches the front of the bed (a whole bed only; the soil cells keep ahead)
local stopped = resumed and resumed.stopped or nil
if not cells then
  w:every({ time = 0.01 }, function(w)
    if not stopped and lip_x() > BL - 1.5 * L then stopped = w.time end
  end)
end
if not resumed then
  record(w)
  w:frame()
end
local wall0, timers0 = scree.clock(), w:timers()
local t_end = resumed and resumed.t_end or w.time + drag_time
-- the drag's wall time and phases so far: this sitting's and the earlier ones'
local function spent()
  local t, now = {}, w:timers()
  for k, v in pairs(now) do t[k] = v - (timers0[k] or 0) + (resumed and resumed.timers[k] or 0) end
  return scree.clock() - wall0 + (resumed and resumed.wall or 0), t
end

-- resume checkpoints every CHECKPOINT_EVERY s of drag (0: none), between the 0.05 s pieces the
-- drag runs in (a resumed run runs the same pieces, so it continues bit for bit); --set
-- stop_after=S ends this sitting after S s of drag with a checkpoint (exit status 75: not done)
local STOP_AFTER = arg("stop_after", nil)
if STOP_AFTER ~= nil and (type(STOP_AFTER) ~= "number" or STOP_AFTER <= 0) then bad("stop_after", "expected simulated seconds of drag > 0") end
local sittings = resumed and resumed.sittings + 1 or 1
local next_checkpoint = resumed and resumed.next_checkpoint or t0 + CHECKPOINT_EVERY
local function index_of(list, h) for k, x in ipairs(list) do if x.id == h.id then return k end end end
local function save_resume()
  local wall_so_far, timers_so_far = spent()
  local meshes = w:meshes()
  local st = { step = w.step, time = w.time, t0 = t0, t_end = t_end, next_checkpoint = next_checkpoint, rows = rows, book = book, back = back, front = front,
               x0 = x0, z_settled = z_settled, lip = lip, taut_positive = taut_positive, slack_zero = slack_zero, stopped = stopped or false,
               fill_k = fill_k, wall = wall_so_far, timers = timers_so_far, sittings = sittings,
               shell_mesh = index_of(meshes, B.shell), front_mesh = index_of(meshes, front_wall), back_mesh = back_mesh and index_of(meshes, back_mesh) }
  drag_sitting:save(w, st)
end
local sitting_t = w.time
while w.time < t_end - 1e-9 and not stopped do
  w:run{ time = math.min(0.05, t_end - w.time) }
  local stop = STOP_AFTER and w.time - sitting_t >= STOP_AFTER - 1e-9
  if w.time < t_end - 1e-9 and not stopped and (stop or (CHECKPOINT_EVERY > 0 and w.time >= next_checkpoint - 1e-9)) then
    while next_checkpoint <= w.time + 1e-9 do next_checkpoint = next_checkpoint + CHECKPOINT_EVERY end
    save_resume()
    if stop then
      print(string.format("dragline: stopped after %.3g s of drag in this sitting (t = %.4f s of %.4f s); run the same command again to resume",
                          w.time - sitting_t, w.time - t0, t_end - t0))
      os.exit(75)
    end
  end
end
local wall, timers = spent()
local simulated = w.time - t0
record(w)
w:frame()


-- 8. the pictures, plots and the report
side("dragline_end.png")
if pictures then
  bucket.pictures(w, { prefix = "dragline", width = PW, height = PH, body = body, inside = inside, series = "bucket",
                       plots = { { { "force1", "force2" }, "forces", "cable force [N]" }, { { "pitch", "roll" }, "orientation", "angle [deg]" },
                                 { "z", "cgz", "cg z [m]" }, { { "work", "work_corrected" }, "work", "work done by the cables [J]" },
                                 { "mass", "mass", "mass inside the bucket [kg]" } } })
end

-- the series as CSV too, for the study and speed-up drivers (scenarios/dragline_study.lua)
local COLS = { "t", "x", "z", "pitch", "roll", "force1", "force2", "drag", "work", "work_corrected", "lengths", "mass", "count", "balls", "front",
               "back", "inserted", "deleted", "floor", "floor_vertices" }
do
  local f = assert(io.open(scree.out .. "/dragline.csv", "w"))
  f:write(table.concat(COLS, ","), "\n")
  for _, r in ipairs(rows) do
    local v = {}
    for i, c in ipairs(COLS) do v[i] = string.format("%.10g", r[c] or 0) end   -- (a row saved before its column existed: 0)
    f:write(table.concat(v, ","), "\n")
  end
  f:close()
end

-- classification. Thesis §7.1 words the three classes so: engaged, "the bucket will not lift and
-- the soil will flow over the teeth into the bucket"; partially engaged, the bucket lifts
-- "pivoting around the bucket teeth" until the soil shears, and with each cycle "the teeth
-- penetrate further into the soil ... increasing the drag force required"; not engaged, "the
-- teeth will slide over the surface of the material, resulting in little or no flow of material
-- into the bucket". The thesis read them off the drag force, pitch and cg curves by eye; the
-- thresholds below are Scree's own: engaged when the late drag is > 1.2x the early drag, the cg
-- fell > 5 mm below the settled bucket's and the fill is > 25 % of the bucket's capacity; partly
-- engaged when the drag rises or the fill is > 5 %; not engaged otherwise.
local n = #rows
local peak, zmin, first, last = 0, math.huge, {}, {}
local floor_peak, floor_first, floor_rows = 0, nil, 0
for _, r in ipairs(rows) do
  peak = math.max(peak, r.drag); zmin = math.min(zmin, r.z)
  if r.floor_vertices > 0 then
    floor_peak, floor_rows = math.max(floor_peak, r.floor), floor_rows + 1
    floor_first = floor_first or r.lengths
  end
end
local function mean(lo, hi, key) local s, k = 0, 0; for i = lo, hi do s = s + rows[i][key]; k = k + 1 end; return s / math.max(k, 1) end
local q = math.max(1, n // 4)
local drag_early, drag_late = mean(1 + q // 2, q + q // 2, "drag"), mean(n - q + 1, n, "drag")
local pitch_early, pitch_late = mean(1, q, "pitch"), mean(n - q + 1, n, "pitch")
local fill = rows[n].mass
local capacity = double * inside.volume * S.density * 0.6  -- the bucket's volume at the bed's packing (~0.6)
local dug = z0 - zmin
local rising = drag_late > 1.2 * drag_early
local class
if rising and dug > 0.005 and fill > 0.25 * capacity then class = "engaged"
elseif rising or fill > 0.05 * capacity then class = "partly engaged"
else class = "not engaged" end
local moved = body.pos.x - x0
local report = {
  string.format("dragline: size %s, bed %s, inclination %.3g deg, speed %.3g m/s, damping %s", size, bedshape, inclination, speed, scheme),
  string.format("speed-ups: soil cells %s, symmetry plane %s, obsolete-ball removal %s, planar lock %s",
                cells and ("on (window " .. window .. " bucket lengths)") or "off", half and "on" or "off", removal and "on" or "off", planar and "on" or "off"),
  string.format("classification: %s (the classes of thesis §7.1, with Scree's thresholds: drag rising %s [%.0f N -> %.0f N], cg fell %.1f mm below the settled bucket, fill %.2f kg = %.0f %% of the bucket's %.1f kg)",
                class, rising and "yes" or "no", drag_early, drag_late, 1e3 * dug, fill, 100 * fill / capacity, capacity),
  string.format("fill mass %.3f kg (%d grains) after %.2f bucket lengths, peak drag force %.1f N, mean %.1f N, work %.2f J (%.2f J less the bucket's weight along the slope)",
                fill, rows[n].count, rows[n].lengths, peak, mean(1, n, "drag"), rows[n].work, rows[n].work_corrected),
  string.format("pitch %.1f deg early -> %.1f deg late; cg moved %.3f m forward, cg z %.3f -> min %.3f -> %.3f m",
                pitch_early, pitch_late, moved, z0, zmin, body.pos.z),
  string.format("cost: %.3g s simulated in %.1f s wall (%.1f s wall per simulated second%s), dt %.3g s, %d balls at the end",
                simulated, wall, wall / simulated, sittings > 1 and string.format(", %d sittings", sittings) or "", w.dt, w.ball_count),
  (function()
    -- where the drag's wall time went: the step's phases (DESIGN §4), largest first
    local parts = {}
    for k, v in pairs(timers) do parts[#parts + 1] = { k, v } end
    table.sort(parts, function(a, b) return a[2] > b[2] end)
    local s = {}
    for _, p in ipairs(parts) do if p[2] > 0.005 * wall then s[#s + 1] = string.format("%s %.0f %%", p[1], 100 * p[2] / wall) end end
    return "phases of the drag's wall time: " .. table.concat(s, ", ")
  end)(),
  string.format("mass bookkeeping: start %.4f kg, inserted %.4f kg (%d cells, %d balls), deleted %.4f kg (%d cells, %d removals, %d balls), present %.4f kg",
                book.start, book.inserted, book.cells_added, book.inserted_balls, book.deleted, book.cells_removed, book.removals,
                book.deleted_balls, present()),
}
if back_mesh then
  local lean = 0
  for _, r in ipairs(rows) do lean = math.max(lean, -r.back) end
  report[#report + 1] = book.back_moves and string.format("back wall: followed the soil cells' back face %s, last to x = %.3f m; the rock leaned on it with up to %.1f N (the modelled bed's)",
                                                          book.back_moves == 1 and "once" or book.back_moves .. " times", book.back_x, lean)
    or "back wall: no cell was deleted, so it never moved (it waits behind the bed)"
end
if book.floor_end then
  report[#report + 1] = string.format("soil cells: the window reached the floor's end (x = %.3f m) at t = %.3f s, the lip %.2f bucket lengths short of it; no cell was laid past it",
                                      BL, book.floor_end.t, (BL - book.floor_end.lip) / L)
end
report[#report + 1] = string.format("floor: %.3f m under the lip at the start (the bed %.3f m deep, %s; thesis §6.2 left one bucket width, %.2f m, below the bucket)",
                                    lip[3] - floor_z(lip[1]), H, bedshape, W)
report[#report + 1] = not floor_contact and "bucket on the floor: not modelled (--set floor_contact=0): the bucket can pass through the bed's floor"
  or floor_first and string.format("bucket on the floor: touched from %.2f bucket lengths, in %d of %d samples, peak %.1f N", floor_first, floor_rows, n, floor_peak)
  or "bucket on the floor: never touched"
if stopped then report[#report + 1] = string.format("stopped at t = %.3f s: the lip reached the front of the bed", stopped) end
do
  local f = assert(io.open(scree.out .. "/dragline_report.txt", "w"))
  for _, line in ipairs(report) do print(line); f:write(line, "\n") end
  f:write(string.format("wall_per_second %.6g\nsimulated %.6g\nwall %.6g\npeak %.6g\nfill %.6g\nclass %s\n", wall / simulated, simulated, wall,
                        peak, fill, class))
  f:write(string.format("mean_drag %.6g\nwork %.6g\nwork_corrected %.6g\ncg_drop %.6g\nlengths %.6g\npitch_late %.6g\nseed %s\n", mean(1, n, "drag"),
                        rows[n].work, rows[n].work_corrected, dug, rows[n].lengths, pitch_late, tostring(seed)))
  f:write(string.format("floor_peak %.6g\nfloor_samples %d\nsittings %d\n", floor_peak, floor_rows, sittings))
  f:close()
end

-- what a run of any size must show (the test suite runs it tiny); one more step first, so that
-- deletions asked for in the last step (removal, soil cells) have taken effect
w:run{ steps = 1 }
local balance = book.start + book.inserted - book.deleted - present()
assert(math.abs(balance) < 1e-9 * (book.start + book.inserted), string.format("mass bookkeeping is off by %.3g kg", balance))
assert(w.ball_count == book.start_balls + book.inserted_balls - book.deleted_balls,
       string.format("ball bookkeeping: %d balls, expected %d", w.ball_count, book.start_balls + book.inserted_balls - book.deleted_balls))
assert(moved > 0.25 * speed * simulated, string.format("the bucket moved %.3f m in %.3g s at %.3g m/s", moved, simulated, speed))
assert(taut_positive, "a taut cable reported a non-positive force")
assert(slack_zero, "a slack cable reported a force")
assert(peak > 0, "the cables never pulled")
local fallen = #w:clumps{ region = { min = { -10, -10, -10 }, max = { 10, 10, -0.02 } } }
assert(fallen == 0, string.format("%d clumps fell off the bed's floor (their centres below z = -0.02 m)", fallen))
if back_mesh and book.back_x then
  local through = #w:balls{ region = { min = { -10, -10, -10 }, max = { book.back_x, 10, 10 } } }
  assert(through == 0, string.format("%d balls are behind the back wall (x < %.3f m)", through, book.back_x))
end
-- done: the resume files go (a run that failed above keeps them)
drag_sitting:remove()
print("dragline: OK")
