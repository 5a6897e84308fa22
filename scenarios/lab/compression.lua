-- Confined compression of the rock (thesis §5.5.2): a sample poured into a rigid steel cylinder is
-- pressed by a platen driven by a servo, loaded to a set force and relaxed, cycle after cycle,
-- until two consecutive loading curves agree; the bulk stiffness is the gradient of the last
-- loading curve, K = dF / dl (eq. 5.5.1; the confined test needs no scaling, so K is in N/m).
--
--   build/scree run scenarios/lab/compression.lua [--set size=tiny|small|full] [--set stiffness=F]
--       [--set stress=50e3] [--set speed=V] [--set tolerance=0.05] [--set cycles=8] [--set mass=union|sum]
--       [--set particles=rock|spheres] [--set damping=local15] [--set seed=7]
--
-- The cylinder is 8 of the largest rocks across (as the density container) and the sample 0.6 of
-- that high. The rock is poured with the size's settling stiffness and tested with table 5.1's
-- kn = ks times `stiffness` (default 0.1 at size tiny and small, 1 full). The servo sets the
-- platen's speed every 10 steps from the force it reads: up to `speed` (0.1 m/s at size tiny,
-- else 0.05; the platen is first lowered at that speed until it carries 5 %) while far from the
-- target, slowing in proportion over the last quarter of the force range; the target is the set
-- force (stress x the platen's area) while loading and 5 % of it while unloading. Two loading
-- curves agree when the gradient fitted between 25 % and 95 % of the set force and the
-- displacement over that range both differ by less than `tolerance`. Writes
-- compression_curves.png (force against displacement, each cycle), compression_sample.png and the
-- series /series/compression of out/compression.h5, and ends with
--   result: K=... cycles=... K_first=... modulus=... stress=... converged=...
local lab = require("lab")
local args = lab.args

local P = lab.size()
local S = lab.scheme(P, { stiffness = args.positive("stiffness", P.test_stiffness) })
local pour = lab.scheme(P, { stiffness = P.stiffness })
local stress = args.positive("stress", 50e3)
local tol = args.positive("tolerance", 0.05)
local max_cycles = math.floor(args.positive("cycles", 8))
local speed = args.positive("speed", P.name == "tiny" and 0.1 or 0.05)
if max_cycles < 2 then args.bad("cycles", "two loading curves are needed to compare") end
if P.particles == "spheres" then P.dmax = 0.5 * P.dmax end
local D = 8 * P.dmax * P.scale
local H = 0.6 * D
local t0 = scree.clock()

-- 1. the sample: poured soft, struck off, then given the test's stiffness
local w, M = lab.world(P, pour)
local c = lab.cylinder(w, { radius = 0.5 * D / math.cos(math.pi / 48), height = H + 3 * P.dmax, material = M.steel })
local poured = lab.pour(w, P, pour, c, H)
lab.strike(w, P, c.z0 + H)
for _, m in ipairs({ M.rock, M.steel, M.mirror, M.base }) do m.kn, m.ks = S.kn, S.kn end
lab.set_damping(w, S, true)
w:run{ time = 0.02 }
w:solve{ ratio = P.solve, max_steps = math.ceil(0.1 / w.dt) }
local sample = lab.bulk(w, P, c, H)
print(string.format("sample: %d particles in a %.3g m cylinder, %.3g m high, porosity %.3f; tested at kn = ks = %.3g N/m (dt %.3g s)", sample.count, D,
                    H, sample.porosity, S.kn, w.dt))

-- 2. the platen, a disc just clear of the wall, set down on the highest member
local top = c.z0
for _, b in ipairs(w:balls()) do top = math.max(top, b.pos.z + b.radius) end
local R = c.apothem - 0.05 * P.dmax
local area = math.pi * R * R
local Fmax, Fmin = stress * area, 0.05 * stress * area
local platen = lab.disc(w, R, M.steel, { c.center[1], c.center[2], top + 0.001 })
local weight = sample.mass * 9.81
-- seated: lowered at the test's speed until it carries the unloading force; displacements count from there
lab.set_damping(w, S, false)
platen.vel = { 0, 0, -speed }
local seat = 0
while platen.force.z < Fmin and seat < math.ceil(2 * P.dmax / speed / w.dt) do
  w:run{ steps = 10 }
  seat = seat + 10
end
local z_start = platen.pos.z

-- 3. the cycles: the servo reads the platen's force every 10 steps and sets its speed
local log = w:series("compression")
local curves, ks, spans = {}, {}, {}
local cycle, phase, converged = 1, "load", false
curves[1] = { load = { dl = {}, F = {} }, unload = { dl = {}, F = {} } }
local peak_floor, steps = 0, 0
local budget = math.ceil(max_cycles * 2 * (8 * P.dmax) / speed / w.dt)   -- a generous bound on the steps
-- the loading curve's gradient (least squares between 25 % and 95 % of the set force) and its
-- displacement over that range
local function gradient(cv)
  local xs, ys = {}, {}
  local lo, hi
  for i = 1, #cv.F do
    if cv.F[i] >= 0.25 * Fmax and cv.F[i] <= 0.95 * Fmax then
      xs[#xs + 1], ys[#ys + 1] = cv.dl[i], cv.F[i]
      lo, hi = lo or cv.dl[i], cv.dl[i]
    end
  end
  if #xs < 4 then error(string.format("cycle %d: only %d points of the loading curve between 25 and 95 %% of the set force (a slower speed?)", cycle, #xs)) end
  return (lab.fit_line(xs, ys)), hi - lo
end
while steps < budget do
  w:run{ steps = 10 }
  steps = steps + 10
  local F = platen.force.z
  local dl = z_start - platen.pos.z
  local cv = curves[cycle][phase]
  cv.dl[#cv.dl + 1], cv.F[#cv.F + 1] = dl, F
  log:row{ t = w.time, cycle = cycle, loading = phase == "load" and 1 or 0, dl = dl, force = F, floor = -c.floor.force.z }
  if phase == "load" then
    peak_floor = math.max(peak_floor, -c.floor.force.z)
    if F >= Fmax then
      ks[cycle], spans[cycle] = gradient(cv)
      print(string.format("cycle %d: loaded to %.4g N at %.4g mm; K = %.4g N/m over a span of %.4g mm", cycle, F, 1e3 * dl, ks[cycle], 1e3 * spans[cycle]))
      if cycle > 1 and math.abs(ks[cycle] - ks[cycle - 1]) <= tol * ks[cycle] and math.abs(spans[cycle] - spans[cycle - 1]) <= tol * spans[cycle] then
        converged = true
        break
      end
      if cycle == max_cycles then break end
      phase = "unload"
    else
      platen.vel = { 0, 0, -speed * math.max(0.1, math.min(1, 4 * (Fmax - F) / Fmax)) }
    end
  end
  if phase == "unload" then
    if F <= Fmin then
      cycle, phase = cycle + 1, "load"
      curves[cycle] = { load = { dl = {}, F = {} }, unload = { dl = {}, F = {} } }
    else
      platen.vel = { 0, 0, speed * math.max(0.1, math.min(1, 4 * (F - Fmin) / Fmax)) }
    end
  end
end
platen.vel = { 0, 0, 0 }
local K = ks[#ks]
local modulus = K * H / area                -- the constrained modulus, Pa

-- 4. the plot and the picture
local series = {}
for k, cv in ipairs(curves) do
  local function mm(t) local o = {}; for i, v in ipairs(t) do o[i] = 1e3 * v end; return o end
  local function kn(t) local o = {}; for i, v in ipairs(t) do o[i] = 1e-3 * v end; return o end
  if #cv.load.dl > 1 then series[#series + 1] = { x = mm(cv.load.dl), y = kn(cv.load.F), label = string.format("cycle %d loading", k) } end
  if #cv.unload.dl > 1 then series[#series + 1] = { x = mm(cv.unload.dl), y = kn(cv.unload.F), label = string.format("cycle %d unloading", k) } end
end
scree.plot{ file = "compression_curves.png", title = string.format("confined compression: K = %.3g N/m after %d cycles", K, #ks),
            xlabel = "platen displacement [mm]", ylabel = "platen force [kN]", series = series }
local W, Hp = P.picture[1], P.picture[2]
w:snapshot{ file = "compression_sample.png", width = W, height = Hp, color = "force",
            camera = lab.side_camera(c.center[1] - 0.5 * D, c.center[1] + 0.5 * D, c.z0, top + P.dmax, W / Hp),
            cut = { point = { 0, c.center[2], 0 }, normal = { 0, -1, 0 } },
            caption = string.format("K = %.3g N/m, cycle %d at %.3g kN", K, #ks, 1e-3 * platen.force.z) }

-- 5. what a confined compression must show
lab.check(converged, "the loading curves did not agree within %d cycles (K: %s)", max_cycles, table.concat(ks, ", "))
-- the first loading rearranges the rock into the voids (the thesis's §5.5): it is the softest
lab.check(ks[1] <= 1.02 * K, "the first loading (K = %.4g N/m) is stiffer than the last (%.4g N/m)", ks[1], K)
-- a loop dissipates: at half the set force the unloading stands at a larger displacement
local function at(cv, f)
  for i = 2, #cv.F do
    if (cv.F[i - 1] - f) * (cv.F[i] - f) <= 0 and cv.F[i] ~= cv.F[i - 1] then
      return cv.dl[i - 1] + (f - cv.F[i - 1]) * (cv.dl[i] - cv.dl[i - 1]) / (cv.F[i] - cv.F[i - 1])
    end
  end
end
local last = curves[#ks - 1]
local dl_load, dl_unload = at(last.load, 0.5 * Fmax), at(last.unload, 0.5 * Fmax)
lab.check(dl_load and dl_unload and dl_unload >= dl_load, "cycle %d does not dissipate: unloading at %s mm, loading at %s mm at half the force", #ks - 1,
          tostring(dl_unload and 1e3 * dl_unload), tostring(dl_load and 1e3 * dl_load))
-- Janssen: the wall's friction carries part of the load, so the floor sees at most the platen's
-- force and the sample's weight (5 % for the dynamic part); with wall friction 0.3 and a
-- sample 0.6 diameters high, exp(-4 x 0.3 x 0.4 x 0.6) = 0.75 of it arrives, so not below 0.4
lab.check(peak_floor <= 1.05 * (Fmax + weight) and peak_floor >= 0.4 * Fmax, "the floor carried %.4g N under a platen force of %.4g N (and %.4g N of weight)",
          peak_floor, Fmax, weight)
print(string.format("compression: %.1f s of wall time, %d steps of cycles", scree.clock() - t0, steps))
lab.result{ { "K", K }, { "cycles", #ks }, { "K_first", ks[1] }, { "modulus", modulus }, { "stress", stress }, { "kn", S.kn },
            { "porosity", sample.porosity }, { "converged", converged }, { "size", P.name } }
