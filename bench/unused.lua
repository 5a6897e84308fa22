-- What a scene does not use costs nothing: the same bed of grains (a lattice dropped into a box,
-- the linear model with dashpots) run once as it is and once with each optional feature present
-- but idle — a bond, a clump, a mesh, a measure far from the grains (resting on a floor of
-- their own, which the bare scene has too); a callback that does
-- nothing; rolling resistance and a Walton-Braun model on a material pair no grain uses — and,
-- for comparison, energy tracking switched on. Variants are interleaved over repetitions (the
-- machine's noise spreads over all of them); the table gives each variant's median wall time
-- against the bare scene's.
--
--   scree run bench/unused.lua [--set n=4000] [--set steps=3000] [--set reps=3] [--set only=VARIANT] --threads 1
--
-- Writes bench/results/unused.md (copied into docs/benchmarks.md by
-- `SCENE=unused python3 bench/update_docs.py`).
local a = scree.args
local n = a.n or 4000
local steps = a.steps or 3000
local reps = a.reps or 3
local r = 0.002
local here = scree.script_dir .. "/"

local VARIANTS = {
  { "none", "the bare scene" },
  { "bond", "one parallel bond between two balls far from the bed" },
  { "clump", "one two-sphere clump far from the bed" },
  { "mesh", "one fixed 12-triangle box mesh far from the bed" },
  { "measure", "a mass measure on that mesh" },
  { "callback", "w:every(100) with an empty function" },
  { "rolling", "rolling resistance on a material pair no ball uses" },
  { "walton_braun", "a Walton-Braun model on a material pair no ball uses" },
  { "energy", "energy tracking on (a feature in use, for scale)" },
}

local function build(v)
  local w = scree.world{ gravity = { 0, 0, -9.81 }, dt = 2e-5, energy = v == "energy" }
  local m = w:material{ name = "grain", density = 2650, kn = 4e4, ks = 2e4, friction = 0.5 }
  local spare = w:material{ name = "spare", density = 2650, kn = 4e4, ks = 2e4, friction = 0.5 }
  w:contact{ between = { m, m }, model = "linear", damping = { viscous = { normal = 0.215, shear = 0 } } }
  if v == "rolling" then w:contact{ between = { spare, spare }, model = "linear", rolling = 0.1 } end
  if v == "walton_braun" then w:contact{ between = { spare, spare }, model = "walton_braun", restitution = 0.5 } end
  local side = math.ceil(math.sqrt(n / 10))
  local lx = side * 2.2 * r
  w:box{ min = { 0, 0, 0 }, max = { lx, lx, 1 }, material = m, open = "top" }
  local k = 0
  while k < n do
    local i, j, l = k % side, (k // side) % side, k // (side * side)
    w:ball{ pos = { (i + 0.5) * 2.2 * r, (j + 0.5) * 2.2 * r, (l + 0.5) * 2.2 * r }, radius = r, material = m }
    k = k + 1
  end
  -- the idle objects rest on a floor of their own far from the bed (in every variant, the bare
  -- one too): a body falling freely there would move past half the skin every few steps and
  -- rebuild the whole bed's neighbour list, which is the cost of motion, not of a feature
  local far = { 10, 10, 10 }
  w:plane{ point = { far[1], far[2], far[3] - r }, normal = { 0, 0, 1 }, material = spare }
  if v == "bond" then
    local b1 = w:ball{ pos = far, radius = r, material = spare }
    local b2 = w:ball{ pos = { far[1] + 2 * r, far[2], far[3] }, radius = r, material = spare }
    w:bond_all{ balls = { b1, b2 }, kn = 1e9, ks = 1e9 }
  elseif v == "clump" then
    local t = w:clump_template{ name = "pair", spheres = { { -r / 2, 0, 0, r }, { r / 2, 0, 0, r } } }
    w:clump{ template = t, pos = far, material = spare }
  elseif v == "mesh" or v == "measure" then
    local x0, x1 = far[1], far[1] + 0.05
    local c = { { x0, x0, x0 }, { x1, x0, x0 }, { x1, x1, x0 }, { x0, x1, x0 }, { x0, x0, x1 }, { x1, x0, x1 }, { x1, x1, x1 }, { x0, x1, x1 } }
    local f = { { 1, 3, 2 }, { 1, 4, 3 }, { 5, 6, 7 }, { 5, 7, 8 }, { 1, 2, 6 }, { 1, 6, 5 }, { 2, 3, 7 }, { 2, 7, 6 }, { 3, 4, 8 }, { 3, 8, 7 }, { 4, 1, 5 }, { 4, 5, 8 } }
    local tris = {}
    for _, t in ipairs(f) do tris[#tris + 1] = { c[t[1]], c[t[2]], c[t[3]] } end
    local mesh = w:mesh{ triangles = tris, material = spare }
    if v == "measure" then w:measure{ mesh = mesh } end
  elseif v == "callback" then
    w:every(100, function() end)
  end
  collectgarbage()
  return w
end

if a.only then  -- --set only=NAME: that variant alone (for a profiler)
  local keep = {}
  for _, v in ipairs(VARIANTS) do
    if v[1] == a.only then keep[#keep + 1] = v end
  end
  if #keep == 0 then error("unused: --set only=" .. tostring(a.only) .. " is not a variant") end
  VARIANTS = keep
end
local times = {}
for _, v in ipairs(VARIANTS) do times[v[1]] = {} end
for rep = 1, reps do
  for _, v in ipairs(VARIANTS) do
    local w = build(v[1])
    w:run{ steps = 10 }                    -- the first neighbour build outside the timing
    local t0 = scree.clock()
    w:run{ steps = steps }
    local t = scree.clock() - t0
    table.insert(times[v[1]], t)
    print(string.format("rep %d %-13s %.3f s", rep, v[1], t))
    w = nil
    collectgarbage()
  end
end
local function median(xs)
  local c = {}
  for i, x in ipairs(xs) do c[i] = x end
  table.sort(c)
  local m = #c
  return m % 2 == 1 and c[(m + 1) // 2] or 0.5 * (c[m // 2] + c[m // 2 + 1])
end
local base = times.none and median(times.none) or 0
local out = { string.format("%d balls, %d steps of dt = 2e-5 s, %d interleaved repetitions, %d thread(s), %s.\n", n, steps, reps, scree.threads, os.date("!%Y-%m-%d")),
              "| present, unused | what | median wall, s | against the bare scene |", "|---|---|---|---|" }
for _, v in ipairs(VARIANTS) do
  local m = median(times[v[1]])
  out[#out + 1] = string.format("| %s | %s | %.3f | %.3f |", v[1], v[2], m, m / base)
end
local text = table.concat(out, "\n")
print(text)
if not a.only then
  local f = assert(io.open(here .. "results/unused.md", "w"))
  f:write(text, "\n")
  f:close()
end
