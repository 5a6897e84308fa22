-- One run of the trade-off study's reference scene (bench/tradeoffs/run.lua runs them all): a
-- column of grains poured behind a gate in a box, settled, then let go (the gate pulled away)
-- so that it collapses onto the floor ahead of it — a settled bed and a granular flow in one
-- scene, small enough for ensembles of seeds. It prints one line
--   result: porosity=... runout=... height=... energy_error=... wall=... simulated=... balls=... steps=...
-- and writes it to --set file=PATH when given.
--
--   scree run bench/tradeoffs/case.lua [--set seed=1] [--set safety=0.2] [--set stiffness=1]
--       [--set model=linear|hertz_mindlin|walton_braun] [--set damping=viscous|local15|local70|both]
--       [--set coarse=1] [--set grain=ball|clump|bonded] [--set skin=0.1] [--set file=result.txt]
--
-- The observables: porosity of the settled column (below 80 % of its height), runout (how far
-- past the gate the front of the collapsed heap lies, over the column's height; the front is the
-- 98th percentile of the grains' x), height (what stands at the back wall after the collapse,
-- over the column's height) and energy_error (the drift of the energy budget over the collapse
-- — kinetic + gravity + strain + dissipated stays constant in exact arithmetic — over the
-- gravity energy released). Costs: wall and simulated seconds of the whole scene.
package.path = scree.script_dir .. "/../../scenarios/lib/?.lua;" .. package.path
local args = require("args")  -- scenarios/lib/args.lua
local seed = math.floor(args.number("seed", 1))
local safety = args.positive("safety", 0.2)
local stiff = args.positive("stiffness", 1)
local model = args.choice("model", "linear", { "linear", "hertz_mindlin", "walton_braun" })
local damping = args.choice("damping", "viscous", { "viscous", "local15", "local70", "both" })
local coarse = args.positive("coarse", 1)
local grain = args.choice("grain", "ball", { "ball", "clump", "bonded" })
local skin = args.positive("skin", 0.1)       -- Verlet skin over the mean grain diameter
local file = args.get("file")

local R0 = 0.004 * coarse                        -- mean sphere radius
local X, Y, H0 = 0.06, 0.03, 0.11                -- column width (x), box depth (y), fill height
local KN = 1e5 * stiff * coarse                  -- contact stiffness; kn ~ E R keeps the rock the same rock when grains grow
local E_RESTITUTION = 0.5
local w = scree.world{ gravity = { 0, 0, -9.81 }, dt = "auto", safety = safety, seed = seed, skin = skin * 2 * R0, energy = true }
local rock = w:material{ name = "rock", density = 2650, kn = KN, ks = KN, friction = 0.5,
                         local_damping = (damping == "local15" or damping == "both") and 0.15 or damping == "local70" and 0.7 or 0,
                         young = 3 * KN / (4 * math.sqrt(R0 / 2 * 0.01 * R0)) * 2 * (1 - 0.25 ^ 2), poisson = 0.25 }
local wall = w:material{ name = "wall", density = 7850, kn = KN, ks = KN, friction = 0.3, young = 2e11, poisson = 0.3 }
-- one contact model for every pair, the same restitution e = 0.5 in each (the linear model's
-- dashpot ratio from e, Hertz-Mindlin's and Walton-Braun's restitution directly); the Hertz
-- modulus is the one whose force matches kn at an overlap of 1 % of the radius
local zeta = -math.log(E_RESTITUTION) / math.sqrt(math.pi ^ 2 + math.log(E_RESTITUTION) ^ 2)
local viscous = damping == "viscous" or damping == "both"
for _, pair in ipairs({ { rock, rock }, { rock, wall } }) do
  if model == "linear" then
    w:contact{ between = pair, model = "linear", damping = viscous and { viscous = { normal = zeta, shear = 0 } } or nil }
  elseif model == "hertz_mindlin" then
    w:contact{ between = pair, model = "hertz_mindlin", restitution = viscous and E_RESTITUTION or 1 }
  else
    w:contact{ between = pair, model = "walton_braun", restitution = viscous and E_RESTITUTION or 1 }
  end
end
w:plane{ point = { 0, 0, 0 }, normal = { 0, 0, 1 }, material = wall }
w:plane{ point = { 0, 0, 0 }, normal = { 1, 0, 0 }, material = wall }
w:plane{ point = { 0, 0, 0 }, normal = { 0, 1, 0 }, material = wall }
w:plane{ point = { 0, Y, 0 }, normal = { 0, -1, 0 }, material = wall }
local gate = w:plane{ point = { X, 0, 0 }, normal = { -1, 0, 0 }, material = wall }

-- the grains on a jittered lattice (the seed moves every grain and draws its size: radius R0 x
-- [0.8, 1.2]); a clump or bonded pair is two touching spheres of 0.6 R0 (the same shape both ways)
math.randomseed(seed)
local cell = 2.5 * R0
local nx, ny, nz = math.floor(X / cell), math.floor(Y / cell), math.floor(1.6 * H0 / cell)
local template
if grain == "clump" then
  template = w:clump_template{ name = "pair", spheres = { { -0.6 * R0, 0, 0, 0.6 * R0 }, { 0.6 * R0, 0, 0, 0.6 * R0 } } }
end
local kb = 100 * KN / (math.pi * (0.6 * R0) ^ 2)  -- bonds 100x stiffer than the contacts (thesis §4.4)
for k = 0, nz - 1 do
  for j = 0, ny - 1 do
    for i = 0, nx - 1 do
      local c = { (i + 0.5) * cell + (math.random() - 0.5) * 0.2 * R0, (j + 0.5) * cell + (math.random() - 0.5) * 0.2 * R0,
                  (k + 0.5) * cell + (math.random() - 0.5) * 0.2 * R0 }
      local s = 0.8 + 0.4 * math.random()
      if grain == "ball" then
        w:ball{ pos = c, radius = s * R0 * 0.95, material = rock }
      else
        local a = 2 * math.pi * math.random()
        local q = { math.cos(a / 2), 0, 0, math.sin(a / 2) }  -- turned about z
        if grain == "clump" then
          w:clump{ template = template, pos = c, orientation = q, material = rock, scale = s }
        else
          local d = { 0.6 * R0 * s * math.cos(a), 0.6 * R0 * s * math.sin(a), 0 }
          local b1 = w:ball{ pos = { c[1] - d[1], c[2] - d[2], c[3] }, radius = 0.6 * R0 * s, material = rock }
          local b2 = w:ball{ pos = { c[1] + d[1], c[2] + d[2], c[3] }, radius = 0.6 * R0 * s, material = rock }
          w:bond_all{ balls = { b1, b2 }, kn = kb, ks = kb }
        end
      end
    end
  end
end

local t0 = scree.clock()
-- settle: the cloud falls for 0.25 s, then until the unbalanced-force ratio is 1e-2, at most 0.25 s more
w:run{ time = 0.25 }
w:solve{ ratio = 1e-2, max_steps = math.ceil(0.25 / w.dt) }
local s = w:summary()
local top = s.max_z
local solid = 0
for _, b in ipairs(w:balls()) do
  if b.pos.z < 0.8 * top then solid = solid + 4 / 3 * math.pi * b.radius ^ 3 end
end
local porosity = 1 - solid / (X * Y * 0.8 * top)
-- the collapse: the gate pulled away faster than a grain falls, then 0.3 s of flow
local function budget()
  local e = w:energy()
  return e.kinetic + e.gravity + e.strain + e.friction + e.damping - e.boundary, e.gravity
end
gate.vel = { 20, 0, 0 }
local b0, g0 = budget()
w:run{ time = 0.3 }
local b1, g1 = budget()
local wall_s = scree.clock() - t0
local xs, back = {}, 0
for _, b in ipairs(w:balls()) do
  xs[#xs + 1] = b.pos.x
  if b.pos.x < 2 * R0 then back = math.max(back, b.pos.z + b.radius) end
end
table.sort(xs)
local front = xs[math.max(1, math.floor(0.98 * #xs))]
local released = math.abs(g0 - g1)
local line = string.format("result: porosity=%.6g runout=%.6g height=%.6g energy_error=%.6g wall=%.6g simulated=%.6g balls=%d steps=%d top=%.6g",
                           porosity, (front - X) / top, back / top, math.abs(b1 - b0) / math.max(released, 1e-30), wall_s, w.time, w.ball_count,
                           w.step, top)
print(line)
if file then
  local f = assert(io.open(file, "w"))
  f:write(line, "\n")
  f:close()
end
