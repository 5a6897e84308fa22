-- Lesson 2: contact models and restitution (docs/tutorial/02_restitution.md).
--
-- Two balls meet head on in zero gravity. The coefficient of restitution e is the ratio of their
-- speed of separation to their speed of approach. Each contact model is given a target e and the
-- script measures what comes out: the linear model through a dashpot ratio zeta chosen for e,
-- Hertz-Mindlin and Walton-Braun through their `restitution` parameter. It also draws the force
-- against the overlap during one impact: the three models' hysteresis loops.
--
--   build/scree run scenarios/tutorial/02_restitution.lua [--set e=0.5] [--set speed=1]
--       [--set kn=1e6] [--set young=1e9] [--set safety=0.02]
--
-- Leaves 02_restitution.png (measured against set e) and 02_loops.png (force against overlap).
local args = require("args") -- scenarios/lib/args.lua: the --set knobs

local e_loop = args.positive("e", 0.5) -- the restitution of the force-overlap loops
local speed = args.positive("speed", 1.0) -- speed of approach, m/s
local kn = args.positive("kn", 1e6) -- the balls' kn (linear and Walton-Braun), N/m
local young = args.positive("young", 1e9) -- the balls' Young's modulus (Hertz-Mindlin), Pa
local safety = args.positive("safety", 0.02) -- small: the dashpots read mid-step velocities
if e_loop > 1 then args.bad("e", "a restitution is in (0, 1]") end
if safety > 2 then args.bad("safety", "the world takes a safety factor in (0, 2]") end

local radius, density = 0.01, 2650
local E_SET = { 0.1, 0.3, 0.5, 0.7, 0.9 }
-- the linear dashpot with the force clipped at zero (termination = "force") gives a higher e
-- for the same zeta: Schwager & Poeschel (2007), for the zeta that gives these e unclipped
local CLIPPED = { [0.1] = 0.2527, [0.3] = 0.3971, [0.5] = 0.5503, [0.7] = 0.7182, [0.9] = 0.9020 }

-- the critical-damping ratio of a linear dashpot that gives restitution e
local function zeta_of(e) return -math.log(e) / math.sqrt(math.pi ^ 2 + math.log(e) ^ 2) end

-- one head-on impact; returns the measured e, the contact time and the force-overlap record
local function impact(model, e, v, clipped)
  local w = scree.world{ gravity = { 0, 0, 0 }, dt = "auto", safety = safety }
  local m = w:material{ name = "glass", density = density, kn = kn, ks = kn, young = young, poisson = 0.25, friction = 0 }
  if model == "linear" then
    w:contact{ between = { m, m }, model = "linear", damping = { viscous = { normal = zeta_of(e), shear = 0 } },
               termination = clipped and "force" or nil }
  else
    w:contact{ between = { m, m }, model = model, restitution = e }
  end
  local gap = 1e-4
  local a = w:ball{ pos = { -radius - gap / 2, 0, 0 }, radius = radius, material = m, vel = { v / 2, 0, 0 } }
  local b = w:ball{ pos = { radius + gap / 2, 0, 0 }, radius = radius, material = m, vel = { -v / 2, 0, 0 } }
  local rec = { overlap = {}, force = {}, steps = 0 }
  w:every(1, function(w)
    if w.contacts > 0 then
      rec.steps = rec.steps + 1
      local d = b.pos.x - a.pos.x
      rec.overlap[#rec.overlap + 1] = 1e3 * (2 * radius - d) -- mm
      rec.force[#rec.force + 1] = -a.force.x -- the push between the balls, N
    end
  end)
  -- run until the balls have met and parted
  w:run{ time = 2 * gap / v }
  while rec.steps == 0 or w.contacts > 0 do w:run{ steps = 50 } end
  rec.e = (b.vel.x - a.vel.x) / v
  rec.time = rec.steps * w.dt
  rec.dt = w.dt
  return rec
end

-- part 1: measured against set e, for each model
local rows = {
  { model = "linear", label = "linear (dashpot zeta from e)" },
  { model = "hertz_mindlin", label = "Hertz-Mindlin (restitution = e)" },
  { model = "walton_braun", label = "Walton-Braun (restitution = e)" },
  { model = "linear", clipped = true, label = "linear, force clipped at zero" },
}
print(string.format("%-32s %s", "model", "e set -> e measured"))
local worst = 0
for _, r in ipairs(rows) do
  r.x, r.y = {}, {}
  local line = {}
  for _, e in ipairs(E_SET) do
    local rec = impact(r.model, e, speed, r.clipped)
    r.x[#r.x + 1], r.y[#r.y + 1] = e, rec.e
    line[#line + 1] = string.format("%.1f -> %.4f", e, rec.e)
    local expect = r.clipped and CLIPPED[e] or e
    worst = math.max(worst, math.abs(rec.e - expect))
    -- the dashpots read mid-step velocities: e is off by an error of first order in the step
    -- (0.002 at safety 0.02, 0.011 at 0.1); Walton-Braun has no dashpot and is exact
    if math.abs(rec.e - expect) > 0.01 + 0.1 * safety then
      error(string.format("%s: e = %.3g measured %.4f, expected %.4f", r.label, e, rec.e, expect))
    end
  end
  print(string.format("%-32s %s", r.label, table.concat(line, ", ")))
end
print(string.format("largest deviation from the expected e: %.4f", worst))

-- part 2: the contact time. Linear: half a damped period, pi / (w0 sqrt(1 - zeta^2)), w0 =
-- sqrt(k/m*), the same at every speed. Hertz: it grows as the impact gets gentler, t ~ v^(-1/5).
local m_star = 4 / 3 * math.pi * radius ^ 3 * density / 2
local k = kn / 2 -- two balls of kn in series
local z = zeta_of(e_loop)
local t_linear = math.pi / (math.sqrt(k / m_star) * math.sqrt(1 - z ^ 2))
local lin1, lin10 = impact("linear", e_loop, speed), impact("linear", e_loop, 10 * speed)
local hz1, hz10 = impact("hertz_mindlin", e_loop, speed), impact("hertz_mindlin", e_loop, 10 * speed)
print(string.format("linear contact time %.4g s at %.3g m/s, %.4g s at %.3g m/s (closed form %.4g s)", lin1.time, speed, lin10.time,
                    10 * speed, t_linear))
print(string.format("Hertz contact time %.4g s at %.3g m/s, %.4g s at %.3g m/s: ratio %.3f (10^(-1/5) = %.3f)", hz1.time, speed, hz10.time,
                    10 * speed, hz10.time / hz1.time, 10 ^ (-0.2)))

-- part 3: the force-overlap loops of one impact at e_loop
local loops = {}
for _, r in ipairs({ { "linear", "linear" }, { "hertz_mindlin", "Hertz-Mindlin" }, { "walton_braun", "Walton-Braun" } }) do
  local rec = impact(r[1], e_loop, speed)
  loops[#loops + 1] = { x = rec.overlap, y = rec.force, label = string.format("%s (e = %.3f)", r[2], rec.e) }
end

local ideal = { x = { 0, 1 }, y = { 0, 1 }, label = "measured = set" }
local curves = { ideal }
for _, r in ipairs(rows) do curves[#curves + 1] = { x = r.x, y = r.y, label = r.label } end
scree.plot{ file = "02_restitution.png", title = string.format("restitution of a head-on impact at %.3g m/s", speed), xlabel = "e set",
            ylabel = "e measured", points = true, series = curves }
scree.plot{ file = "02_loops.png", title = string.format("one impact at %.3g m/s, e = %.2f: force against overlap", speed, e_loop),
            xlabel = "overlap [mm]", ylabel = "normal force [N]", series = loops }

-- what the student should see, checked (the loop above checked each e)
local function check(ok, msg, ...)
  if not ok then error(string.format(msg, ...), 2) end
end
-- the contact time is counted in whole steps: it is known to one step
check(math.abs(lin1.time - t_linear) <= 1.5 * lin1.dt, "linear contact time %.4g s, closed form %.4g s", lin1.time, t_linear)
check(math.abs(lin10.time - lin1.time) <= 1.5 * lin1.dt, "the linear contact time should not depend on the speed (%.4g s, %.4g s)", lin1.time,
      lin10.time)
check(math.abs(hz10.time / hz1.time - 10 ^ (-0.2)) < 0.03, "Hertz contact times %.4g s and %.4g s: ratio %.3f, expected 10^(-1/5) = %.3f",
      hz1.time, hz10.time, hz10.time / hz1.time, 10 ^ (-0.2))
print("lesson 2: OK")
