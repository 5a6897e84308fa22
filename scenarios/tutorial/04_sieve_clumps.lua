-- Lesson 4: sieve curves and rock shapes as clumps (docs/tutorial/04_sieve_clumps.md).
--
-- Part 1 draws grain sizes from a sieve curve (cumulative fraction passing at each sieve size),
-- once with the fractions read by number of grains and once by mass, and compares what was
-- produced with the curve. Part 2 makes the thesis's four crushed-rock shapes as clumps (rigid
-- sets of overlapping spheres), drops a mix of them into a box and lets it settle: the clumps
-- stay rigid, weigh what their union of spheres holds, and pack looser than spheres.
--
--   build/scree run scenarios/tutorial/04_sieve_clumps.lua [--set n=3000] [--set clumps=160]
--       [--set elongated=0.3] [--set pyramid=0.25] [--set flat=0.2] [--set round=0.25] [--set seed=5]
--
-- Leaves 04_sieve.png (the curve and what each basis produced) and 04_clumps.png (the settled
-- clumps, one colour per shape) in the output folder.
local args = require("args") -- scenarios/lib/args.lua: the --set knobs

local n = math.floor(args.positive("n", 3000)) -- grains drawn for the sieve test
local nclumps = math.floor(args.positive("clumps", 160))
local mix = { { "elongated", args.number("elongated", 0.3) }, { "pyramid", args.number("pyramid", 0.25) },
              { "flat", args.number("flat", 0.2) }, { "round", args.number("round", 0.25) } }
local seed = math.floor(args.number("seed", 5))
local sum = 0
for _, m in ipairs(mix) do
  if m[2] < 0 then args.bad(m[1], "a number fraction is >= 0") end
  sum = sum + m[2]
end
if math.abs(sum - 1) > 1e-9 then error(string.format("the shape fractions (--set elongated=, pyramid=, flat=, round=) sum to %.4g, not 1", sum)) end

-- the sieve curve of the rock (bounding diameters, m; cumulative fraction passing)
local PSD = { { 0.0132, 0 }, { 0.019, 0.35 }, { 0.0265, 0.85 }, { 0.0375, 1 } }

-- part 1: n grains by each basis, in a roomy region (nothing runs: generation only)
local sieve = {}
for _, basis in ipairs({ "number", "mass" }) do
  local w = scree.world{ seed = seed }
  local rock = w:material{ name = "rock", density = 2650, kn = 1e6 }
  local side = (n * 4e-5 / 0.2) ^ (1 / 3) -- a cloud of solid fraction about 0.2
  local g = w:generate{ region = { min = { 0, 0, 0 }, max = { side, side, side } }, material = rock, psd = PSD, basis = basis, count = n }
  -- the produced curve, both by number and by mass, from the radii
  local d, total_mass = {}, 0
  for i, b in ipairs(g) do
    d[i] = { 2 * b.radius, b.mass }
    total_mass = total_mass + b.mass
  end
  table.sort(d, function(a, b) return a[1] < b[1] end)
  local curve = { x = {}, number = {}, mass = {} }
  local passing = 0
  for i, v in ipairs(d) do
    passing = passing + v[2]
    if i % math.max(1, n // 200) == 0 or i == #d then
      curve.x[#curve.x + 1] = 1e3 * v[1]
      curve.number[#curve.number + 1] = i / #d
      curve.mass[#curve.mass + 1] = passing / total_mass
    end
  end
  local below = 0 -- the share of the grains, by number, that pass the second sieve
  for _, v in ipairs(d) do if v[1] < PSD[2][1] then below = below + 1 end end
  sieve[basis] = { error = g.psd_error, table = g.psd, curve = curve, below = below / #d }
  print(string.format("by %s: %d grains, largest deviation from the curve %.4f at the sieve sizes; %.0f %% of the grains pass %.0f mm",
                      basis, #g, g.psd_error, 100 * sieve[basis].below, 1e3 * PSD[2][1]))
end

-- part 2: the four shapes as clump templates; a mix of clumps settled in a box
local w = scree.world{ gravity = { 0, 0, -9.81 }, dt = "auto", safety = 0.5, seed = seed }
local shapes = w:rock_shapes() -- templates named elongated, pyramid, flat, round; bounding diameter 1 m
for _, m in ipairs(mix) do
  local t = shapes[m[1]]
  print(string.format("template %-9s %d spheres, union volume %.4f m^3 per m^3 of bounding sphere (%.0f %%)", t.name, t.count, t.volume,
                      100 * t.volume / (math.pi / 6)))
end
local L = 0.15
-- soft springs (1e5 N/m): the smallest member spheres are 1.6 mm across, and the time step goes with
-- sqrt(m/k) of the clumps' mass and moments; a 10-layer bed still overlaps by far less than a micrometre
local KN = 1e5
local steel = w:material{ name = "steel", density = 7850, kn = KN, ks = KN, friction = 0.3 }
w:box{ min = { 0, 0, 0 }, max = { L, L, 1 }, material = steel, open = "top" }
-- one material per shape (identical but for the name) so that the picture colours them apart
local colour = {}
local made = {}
for k, m in ipairs(mix) do
  colour[k] = w:material{ name = m[1], density = 2650, kn = KN, ks = KN, friction = 0.5, local_damping = 0.7 }
  w:contact{ between = { colour[k], steel }, damping = { viscous = { normal = 0.3, shear = 0 } } }
  for j = 1, k do w:contact{ between = { colour[k], colour[j] }, damping = { viscous = { normal = 0.3, shear = 0 } } } end
end
local placed = 0
for k, m in ipairs(mix) do
  local count = k < #mix and math.floor(m[2] * nclumps + 0.5) or nclumps - placed
  if count > 0 then
    local g = w:generate{ region = { min = { 0, 0, 0.002 }, max = { L, L, 0.3 } }, material = colour[k], psd = PSD,
                          shapes = { { m[1], 1 } }, count = count }
    made[m[1]] = g.clumps
    placed = placed + count
  end
end
print(string.format("%d clumps (%d spheres) in the cloud; dt %.3g s", #w:clumps(), w.ball_count, w.dt))

-- the distances between the members of each clump, before the fall
local function member_distances()
  local by_owner = {}
  for _, b in ipairs(w:balls{ clumped = true }) do
    local o = by_owner[b.owner] or {}
    o[#o + 1] = b.pos
    by_owner[b.owner] = o
  end
  local d = {}
  for owner, ps in pairs(by_owner) do
    for i = 1, #ps do
      for j = i + 1, #ps do d[#d + 1] = { owner, i, j, (ps[i] - ps[j]):norm() } end
    end
  end
  table.sort(d, function(a, b) return a[1] < b[1] or (a[1] == b[1] and (a[2] < b[2] or (a[2] == b[2] and a[3] < b[3]))) end)
  return d
end
local before = member_distances()
w:run{ time = 0.25 } -- the fall
-- interlocking clumps creep into place for a long time; a loose ratio is enough for a porosity
local RATIO = 5e-2
local steps = w:solve{ ratio = RATIO, max_steps = 80000 }
local after = member_distances()

-- the settled bed: solid fraction from the clumps' union volumes below 70 % of the top
local top = 0
for _, c in ipairs(w:clumps()) do top = math.max(top, c.pos.z) end
local solid, worst_mass = 0, 0
for _, c in ipairs(w:clumps()) do
  local t = shapes[c.template]
  local expect = 2650 * t.volume * c.scale ^ 3 -- the union's volume grows with the cube of the size
  worst_mass = math.max(worst_mass, math.abs(c.mass - expect) / expect)
  if c.pos.z < 0.7 * top then solid = solid + c.mass / 2650 end
end
local porosity = 1 - solid / (L * L * 0.7 * top)
local worst_rigid = 0
for i, d in ipairs(before) do worst_rigid = math.max(worst_rigid, math.abs(after[i][4] - d[4]) / d[4]) end
print(string.format("settled in %d steps: ratio %.2g, the bed's porosity %.3f (a sphere bed: 0.35-0.45)", steps, w:unbalanced(), porosity))
print(string.format("member distances kept to %.1e, clump masses = density x union volume to %.1e", worst_rigid, worst_mass))

w:snapshot{ file = "04_clumps.png", width = 960, height = 720, camera = "iso", color = "material",
            caption = "settled rock clumps, one colour per shape" }
local curves = {}
local target = { x = {}, y = {} }
for i, p in ipairs(PSD) do target.x[i], target.y[i] = 1e3 * p[1], p[2] end
curves[1] = { x = target.x, y = target.y, label = "sieve curve" }
curves[2] = { x = sieve.number.curve.x, y = sieve.number.curve.number, label = "drawn by number: passing by number" }
curves[3] = { x = sieve.mass.curve.x, y = sieve.mass.curve.mass, label = "drawn by mass: passing by mass" }
curves[4] = { x = sieve.mass.curve.x, y = sieve.mass.curve.number, label = "drawn by mass: passing by number" }
scree.plot{ file = "04_sieve.png", title = string.format("sieve curve and %d grains drawn from it", n), xlabel = "size (bounding diameter) [mm]",
            ylabel = "fraction passing", points = false, series = curves }

-- what the student should see, checked
local function check(ok, msg, ...)
  if not ok then error(string.format(msg, ...), 2) end
end
-- a random sample of n lies within 1.95/sqrt(n) of its curve 99.9 % of the time (Kolmogorov-Smirnov);
-- read by mass, the few large grains carry much of the mass: the sample counts as fewer
local ks = 1.95 / math.sqrt(n)
check(sieve.number.error < ks, "by number the sample is %.4f from its curve: more than the 0.1 %% bound %.4f", sieve.number.error, ks)
check(sieve.mass.error < 3 * ks, "by mass the sample is %.4f from its curve: more than %.4f", sieve.mass.error, 3 * ks)
-- read by mass, the curve asks for many more small grains: 35 % of the mass below 19 mm is far
-- more than 35 % of the grains, since a grain's mass goes with the cube of its size
check(sieve.mass.below > PSD[2][2] + 0.1, "by mass, %.0f %% of the grains pass %.0f mm: hardly more than the %.0f %% of the mass",
      100 * sieve.mass.below, 1e3 * PSD[2][1], 100 * PSD[2][2])
check(worst_rigid < 1e-9, "a clump deformed: member distances changed by %.3g", worst_rigid)
check(worst_mass < 1e-9, "a clump's mass differs from density x union volume x scale^3 by %.3g", worst_mass)
check(w:unbalanced() < RATIO, "the clumps did not settle (ratio %.3g)", w:unbalanced())
-- angular clumps interlock and pack looser than spheres (0.35-0.45)
check(porosity > 0.4 and porosity < 0.7, "the clump bed's porosity %.3f is outside 0.4-0.7", porosity)
for _, m in ipairs(mix) do
  local got = #w:clumps{ template = m[1] }
  local want = made[m[1]] and #made[m[1]] or 0
  check(got == want, "%d clumps of shape %s in the box, %d made", got, m[1], want)
end
print("lesson 4: OK")
