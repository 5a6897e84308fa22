-- Thesis §4.2.1 (fig. 4.10): a ball dropped from 1 m onto a rigid floor with no damping. With
-- no dissipation the energy should stay constant; the explicit step makes it wander. The thesis
-- lowered PFC's safety factor until the wander stayed inside a 2 % band and settled on 0.6.
-- This scenario repeats that study: one drop per safety factor, the largest energy error over
-- the run, side by side with the time step it costs.
--
--   scree run scenarios/01_ball_drop.lua [--set duration=5.5] [--set small=1]
local args = require("args")                   -- scenarios/lib/args.lua: the --set knobs
local small = args.flag("small", false)
local duration = args.positive("duration", small and 1.0 or 5.5)
local factors = { 0.1, 0.2, 0.4, 0.6, 0.8, 1.0 }

-- the thesis's calibrated rock (chapter 5): kn = ks = 1.75e7 N/m; a 25 mm ball
local radius, density, kn = 0.0125, 2650, 1.75e7

local log = nil
local results = {}
for _, safety in ipairs(factors) do
  local w = scree.world{ gravity = { 0, 0, -9.81 }, dt = "auto", safety = safety, energy = true }
  local rock = w:material{ name = "rock", density = density, kn = kn, ks = kn, friction = 0.5 }
  w:plane{ point = { 0, 0, 0 }, normal = { 0, 0, 1 } }   -- rigid floor: the contact stiffness is the ball's kn
  local b = w:ball{ pos = { 0, 0, 1.0 }, radius = radius, material = rock }
  local e0 = w:energy()
  local total0 = e0.kinetic + e0.gravity + e0.strain
  -- worst: in flight, i.e. the bounce height the thesis watched; worst_contact: sampled during
  -- contacts too, where the step's energy error oscillates and is largest
  local worst, worst_contact, bounces, touching = 0, 0, 0, false
  w:every(5, function(w)
    local e = w:energy()
    local err = math.abs(e.kinetic + e.gravity + e.strain - total0) / total0
    local now = w.contacts > 0
    if err > worst_contact then worst_contact = err end
    if not now and err > worst then worst = err end
    if now and not touching then bounces = bounces + 1 end
    touching = now
  end)
  w:run{ time = duration }
  local dt_crit = w:critical_dt()
  results[#results + 1] = { safety = safety, dt = w.dt, error = worst, error_contact = worst_contact, steps = w.step,
                            bounces = bounces, per_contact = math.pi * math.sqrt(b.mass / kn) / w.dt }
  if not log then log = w:series("safety_study") end
  log:row{ safety = safety, dt = w.dt, critical_dt = dt_crit, max_energy_error = worst,
           max_energy_error_in_contact = worst_contact, steps = w.step, bounces = bounces }
end

print(string.format("%-7s %-11s %-9s %-8s %-14s %-14s %s", "safety", "dt [s]", "steps", "bounces",
                    "|dE|/E0 flight", "|dE|/E0 any", "steps/contact"))
for _, r in ipairs(results) do
  print(string.format("%-7.2f %-11.4g %-9d %-8d %-14.3e %-14.3e %.1f", r.safety, r.dt, r.steps, r.bounces, r.error,
                      r.error_contact, r.per_contact))
end

-- the thesis accepted the factor whose energy stayed inside a 2 % band; say which ones do here
local inside = {}
for _, r in ipairs(results) do
  if r.error <= 0.02 then inside[#inside + 1] = string.format("%.2f", r.safety) end
end
print("inside the thesis's 2% band (in flight): safety " .. table.concat(inside, ", "))

-- the study as a picture (out/ball_drop_error.png): the energy error against the safety factor
local fs, ef, ec = {}, {}, {}
for _, r in ipairs(results) do
  fs[#fs + 1] = r.safety
  ef[#ef + 1] = math.max(r.error, 1e-9)
  ec[#ec + 1] = math.max(r.error_contact, 1e-9)
end
scree.plot{ file = "ball_drop_error.png", title = "ball drop: energy error against the safety factor (thesis fig. 4.10)",
            xlabel = "safety factor", ylabel = "largest |dE| / E0", logy = true, points = true,
            series = { { x = fs, y = ef, label = "in flight" }, { x = fs, y = ec, label = "any time (in contact too)" } } }

-- outcomes this scenario asserts. The error of one impact depends on where the contact starts
-- within a step (it cancels when the contact lasts a whole number of steps), so it is not
-- monotonic in the factor bounce by bounce; what must hold is that small factors are accurate
-- and the largest ones are worse.
local function worst_of(lo, hi)
  local m = 0
  for _, r in ipairs(results) do
    if r.safety >= lo and r.safety <= hi then m = math.max(m, r.error) end
  end
  return m
end
for _, r in ipairs(results) do
  if r.bounces < 1 then error("the ball never reached the floor at safety " .. r.safety) end
end
if worst_of(0, 0.2) > 0.01 then error(string.format("energy error %.3g at safety <= 0.2 exceeds 1%%", worst_of(0, 0.2))) end
if worst_of(0.8, 1.0) <= worst_of(0, 0.1) then
  error("the energy error should grow with the safety factor")
end
print("ball drop: OK")
