-- The crushed rock of the dragline study (thesis chapter 5): the calibrated materials of table
-- 5.1 for each damping scheme, clumps of the four §5.1 shapes on a sieve curve, and the pour that
-- fills a box with it. Shared by scenarios/dragline.lua and scenarios/repose.lua.
--
--   local rock = require("rock")
--   local S = rock.scheme("local15", stiffness)        -- a copy of table 5.1's row
--   local mat = rock.materials(w, S)                  -- rock, steel, mirror
--   rock.set_damping(w, S, true)                      -- settling damping; false: the scheme's own
--   rock.pour(w, { lo = {...}, hi = {...} }, height, { coarse =, solve =, settle = [, pieces =] })
--   rock.settle(w, ratio, max_steps [, st, pieces])    -- w:solve, in resumable pieces
local M = {}

-- thesis table 5.1: the calibrated rock for each damping scheme
M.SCHEMES = {
  local05 = { density = 1523, kn = 1e7, friction = 0.48, local_damping = 0.05 },
  local15 = { density = 1523, kn = 1e7, friction = 0.48, local_damping = 0.15 },
  viscous = { density = 1518, kn = 1.75e7, friction = 0.53, viscous = 0.8 },
}

-- sieve data for the rock (bounding diameters, by number, thesis §5.3) and the shape mix (§5.2);
-- Scree's stand-in for the thesis's figures 5.2 and 5.4, see docs/dragline.md
M.PSD = { { 0.0132, 0 }, { 0.019, 0.35 }, { 0.0265, 0.85 }, { 0.0375, 1 } }
M.SHAPES = { { "elongated", 0.3 }, { "pyramid", 0.25 }, { "flat", 0.2 }, { "round", 0.25 } }

-- the schemes in a fixed order; bed_scheme(name) is the first with the same rock as `name`
M.ORDER = { "local15", "local05", "viscous" }

-- Tiles and beds are poured and settled with the settling damping below whatever the scheme, so
-- schemes whose rock is the same (density, stiffness and friction: local05 and local15) make the
-- same bed bit for bit; they share one, named after the first of them in M.ORDER
function M.bed_scheme(name)
  local a = M.SCHEMES[name]
  for _, other in ipairs(M.ORDER) do
    local b = M.SCHEMES[other]
    if b.density == a.density and b.kn == a.kn and b.friction == a.friction then return other end
  end
  return name
end

-- beds settle with local damping 0.7 (PFC's way to reach equilibrium quickly) and contact
-- dashpots of critical-damping ratio 0.7 against bouncing; runs use the scheme's own
M.SETTLE_DAMPING = 0.7

-- table 5.1's row for a scheme, its kn = ks times `stiffness` (the thesis's §4.2.2 trade)
function M.scheme(name, stiffness)
  local S = {}
  for k, v in pairs(M.SCHEMES[name]) do S[k] = v end
  S.kn = S.kn * (stiffness or 1)
  return S
end

-- the sieve curve with every size times `coarse`
function M.psd(coarse)
  local p = {}
  for i, s in ipairs(M.PSD) do p[i] = { s[1] * coarse, s[2] } end
  return p
end

-- the largest bounding diameter of the curve
function M.dmax(coarse) return M.PSD[#M.PSD][1] * coarse end

function M.materials(w, S)
  local rock = w:material{ name = "rock", density = S.density, kn = S.kn, ks = S.kn, friction = S.friction,
                           local_damping = M.SETTLE_DAMPING }
  local steel = w:material{ name = "steel", density = 7850, kn = S.kn, ks = S.kn, friction = 0.3 }
  local mirror = w:material{ name = "mirror", density = 7850, kn = S.kn, ks = S.kn, friction = 0 }
  return rock, steel, mirror
end

-- the settling damping (settling = true) or the scheme's: local damping on the rock, and the
-- viscous scheme's dashpots on rock-rock and rock-bucket contacts (as PFC's viscous damping on
-- balls and walls), none on the frictionless mirror
function M.set_damping(w, S, settling)
  w:clumps()[1].material.local_damping = settling and M.SETTLE_DAMPING or (S.local_damping or 0)
  for _, other in ipairs({ "rock", "steel", "mirror" }) do
    local zeta = settling and 0.7 or (other ~= "mirror" and S.viscous or nil)
    w:contact{ between = { "rock", other }, model = "linear", damping = zeta and { viscous = zeta } or nil }
  end
end

-- Settles (w:solve) until the mean unbalanced-force ratio falls below `ratio` or max_steps have
-- gone, and warns once when it is the budget. Returns the steps taken. With `pieces` ({ every =
-- simulated seconds, save = function(st) }) it solves in pieces of that many seconds' steps
-- (rounded up to a multiple of 10, so the ratio is tested at the same steps as by one call and
-- the settle is the same bit for bit) and calls pieces.save(st) between them; st.settled counts
-- the steps so far (a state saved there continues the settle).
function M.settle(w, ratio, max_steps, st, pieces)
  st = st or {}
  st.settled = st.settled or 0
  local piece = pieces and pieces.every > 0 and 10 * math.ceil(pieces.every / w.dt / 10)
  while true do
    local want = max_steps - st.settled
    if piece then want = math.min(want, piece) end
    local s = w:solve{ ratio = ratio, max_steps = want, warn = false }
    st.settled = st.settled + s
    if s < want or w:unbalanced() < ratio or st.settled >= max_steps then break end
    pieces.save(st)
  end
  local taken = st.settled
  st.settled = nil
  if w:unbalanced() >= ratio then
    io.stderr:write(string.format("warning: solve: ratio %.3g not reached after %d steps (now %.3g)\n", ratio, taken, w:unbalanced()))
  end
  return taken
end

-- Pours rock into the box lo..hi (walls already in place) in rounds until the settled rock stands
-- above `height`: each round a loose cloud above the surface, its fall and a settle. Returns the
-- clumps poured and the settling steps taken. opts: coarse, solve (unbalanced ratio), settle
-- (the most simulated seconds each settle may take), shapes (the templates of w:rock_shapes when
-- the world has them already; otherwise pour defines them), pieces (M.settle's: the settles in
-- pieces, pieces.save(st) after each round's fall and between the pieces; pieces.state: a state
-- saved so, on the world saved with it, to go on from).
function M.pour(w, S, box, height, opts)
  local pieces = opts.pieces
  local lo, hi = box.lo, box.hi
  local st = pieces and pieces.state
  if not st then
    local t = opts.shapes or w:rock_shapes()
    -- count from the mean union volume of the mix and the mean cube of the drawn diameter
    local d3, pts = 0, M.psd(opts.coarse)
    for i = 2, #pts do
      local a, b, f = pts[i - 1][1], pts[i][1], pts[i][2] - pts[i - 1][2]
      d3 = d3 + f * (b ^ 4 - a ^ 4) / (4 * (b - a))
    end
    local v = 0
    for _, s in ipairs(M.SHAPES) do v = v + s[2] * t[s[1]].volume end
    st = { round = 1, n = 0, steps = 0, surface = lo[3], v = v, d3 = d3, falling_done = false }
  end
  local pts = M.psd(opts.coarse)
  local area = (hi[1] - lo[1]) * (hi[2] - lo[2])
  local dmax = M.dmax(opts.coarse)
  local v, d3 = st.v, st.d3
  while st.round <= 6 do
    if not st.falling_done then
      local k = math.ceil(1.1 * (height + dmax - (st.surface - lo[3])) * area * 0.33 / (v * d3))   -- these shapes fill about a third
      local cloud = math.max(k * (math.pi / 6) * d3 / (0.35 * area), 4 * dmax)   -- a loose cloud, at least four rocks deep
      w:generate{ region = { min = { lo[1], lo[2], st.surface + 0.002 }, max = { hi[1], hi[2], st.surface + 0.002 + cloud } }, material = "rock",
                  psd = pts, shapes = M.SHAPES, count = k }
      st.n = st.n + k
      M.set_damping(w, S, true)
      w:run{ time = math.sqrt(2 * cloud / 9.81) }
      st.falling_done = true
      if pieces then pieces.save(st) end
    end
    st.steps = st.steps + M.settle(w, opts.solve, math.ceil(opts.settle / w.dt), st, pieces)
    local zs = {}
    for _, c in ipairs(w:clumps()) do zs[#zs + 1] = c.pos.z end
    table.sort(zs)
    st.surface = zs[math.max(1, math.floor(0.95 * #zs))]
    st.round, st.falling_done = st.round + 1, false
    if st.surface - lo[3] > height + 0.25 * dmax then break end
    if pieces and st.round <= 6 then pieces.save(st) end
  end
  return st.n, st.steps
end

return M
