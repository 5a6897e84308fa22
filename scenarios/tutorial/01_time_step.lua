-- Lesson 1: the time step and energy of a ball drop (docs/tutorial/01_time_step.md).
--
-- A ball falls 1 m onto a rigid floor with no damping and bounces for 5.5 s, as in thesis §4.2.1.
-- Nothing dissipates energy, so kinetic + potential + spring energy should stay at its first
-- value; the explicit time integration makes it wander, the more so the larger the time step.
-- The step is a safety factor times the critical step sqrt(m/k) (thesis eq. 4.2.1).
--
--   build/scree run scenarios/tutorial/01_time_step.lua [--set safety=0.6] [--set kn=1.75e7]
--       [--set ks=1.75e7] [--set height=1] [--set duration=5.5] [--set zeta=0.1]
--
-- Leaves 01_energy.png (the energy error against time at the reference and the chosen safety
-- factor) and 01_height.png (the bounces) in the output folder.
local args = require("args") -- scenarios/lib/args.lua: the --set knobs

local safety = args.positive("safety", 0.6) -- the factor under study (the thesis settled on 0.6)
local kn = args.positive("kn", 1.75e7) -- the thesis's calibrated rock, N/m
local ks = args.positive("ks", kn)
local height = args.positive("height", 1.0) -- drop height of the ball's centre, m
local duration = args.positive("duration", 5.5) -- simulated seconds (the thesis ran 5.5 s)
local zeta = args.number("zeta", 0.1) -- dashpot ratio of part 3
if safety > 2 then args.bad("safety", "the world takes a safety factor in (0, 2]") end
if zeta < 0 or zeta > 1 then args.bad("zeta", "a critical-damping ratio is in [0, 1]") end

local radius, density, g = 0.0125, 2650, 9.81
local REFERENCE = 0.1 -- a small factor: the run the chosen one is compared with

-- one drop: a world, a ball, a floor; the energy error sampled every 1 ms
local function drop(factor, damping)
  local w = scree.world{ gravity = { 0, 0, -g }, dt = "auto", safety = factor, energy = true }
  local rock = w:material{ name = "rock", density = density, kn = kn, ks = ks, friction = 0.5 }
  w:plane{ point = { 0, 0, 0 }, normal = { 0, 0, 1 } } -- rigid: the contact has the ball's own kn and ks
  if damping then w:contact{ between = { rock, "rigid" }, damping = { viscous = { normal = damping, shear = 0 } } } end
  local b = w:ball{ pos = { 0, 0, height }, radius = radius, material = rock }
  local e0 = w:energy()
  local total0 = e0.kinetic + e0.gravity + e0.strain
  local run = { w = w, ball = b, t = {}, err = {}, z = {}, worst = 0, first_touch = nil }
  w:every({ time = 1e-3 }, function(w)
    local e = w:energy()
    -- without a dashpot the budget is kinetic + gravity + strain; with one, damping joins it
    local err = (e.kinetic + e.gravity + e.strain + e.damping - total0) / total0
    run.t[#run.t + 1], run.err[#run.err + 1], run.z[#run.z + 1] = w.time, err, b.pos.z
    run.worst = math.max(run.worst, math.abs(err))
  end)
  -- an impact lasts a fraction of a millisecond: watch for the first one at every step
  w:every(1, function(w)
    if not run.first_touch and w.contacts > 0 then run.first_touch = w.time end
  end)
  w:run{ time = duration }
  run.dt, run.steps = w.dt, w.step
  -- the first rebound's apex: the highest sample after the first impact, before the second
  run.apex = 0
  for i, t in ipairs(run.t) do
    if t > run.first_touch + 0.01 and run.z[i] < run.apex then break end
    if t > run.first_touch + 0.01 then run.apex = run.z[i] end
  end
  run.mechanical = w:energy().kinetic + w:energy().gravity + w:energy().strain
  run.total0 = total0
  return run
end

-- part 1: the critical step by hand. The stiffest contact the ball makes is with the rigid floor:
-- kn and ks themselves. Translation sqrt(m/kn); rotation sqrt(I/(ks r^2)) = sqrt(0.4 m/ks).
local mass = 4 / 3 * math.pi * radius ^ 3 * density
local translation, rotation = math.sqrt(mass / kn), math.sqrt(0.4 * mass / ks)
local by_hand = math.min(translation, rotation)
local probe = scree.world{}
local probe_rock = probe:material{ name = "rock", density = density, kn = kn, ks = ks }
probe:plane{ point = { 0, 0, 0 }, normal = { 0, 0, 1 } }
probe:ball{ pos = { 0, 0, height }, radius = radius, material = probe_rock }
local critical, info = probe:critical_dt()
print(string.format("ball %.4f kg: sqrt(m/kn) = %.4g s, sqrt(0.4 m/ks) = %.4g s; Scree's critical step %.4g s (%s mode)", mass, translation,
                    rotation, critical, info.mode))
-- a contact lasts half a period of the spring, pi sqrt(m/kn): how many steps resolve it
print(string.format("one impact lasts %.4g s: %.1f steps at safety %.2f, %.1f at %.2f", math.pi * translation,
                    math.pi * translation / (safety * critical), safety, math.pi * translation / (REFERENCE * critical), REFERENCE))

-- part 2: the drop at the reference factor and at the chosen one
local ref = drop(REFERENCE)
local run = drop(safety)
local fall = math.sqrt(2 * (height - radius) / g) -- free fall until the ball touches the floor
for _, r in ipairs({ ref, run }) do
  print(string.format("safety %.2f: dt %.4g s, %d steps, largest energy error %.3f %%, first touch at %.4f s (free fall: %.4f s)",
                      r == ref and REFERENCE or safety, r.dt, r.steps, 100 * r.worst, r.first_touch, fall))
end

-- part 3: a dashpot on the floor contact takes energy out at every bounce; the budget still
-- closes, because what the dashpot takes is counted in w:energy().damping
local damped = drop(REFERENCE, zeta)
-- a linear dashpot of ratio zeta gives the restitution e = exp(-pi zeta / sqrt(1 - zeta^2)); the
-- ball rebounds to e^2 of its fall
local e = zeta < 1 and math.exp(-math.pi * zeta / math.sqrt(1 - zeta ^ 2)) or 0
local rebound = radius + e ^ 2 * (height - radius)
print(string.format("with a dashpot (zeta %.2f, e = %.3f): first rebound to %.4f m (e^2 of the fall: %.4f m); mechanical energy %.3f J "
                    .. "of %.3f J left after %.1f s; budget error %.3f %%", zeta, e, damped.apex, rebound, damped.mechanical, damped.total0,
                    duration, 100 * damped.worst))

-- the pictures: the energy error over time, and the bounces
local function percent(list)
  local p = {}
  for i, v in ipairs(list) do p[i] = 100 * v end
  return p
end
scree.plot{ file = "01_energy.png", title = "ball drop: (E - E0) / E0 at two safety factors", xlabel = "t [s]", ylabel = "energy error [%]",
            series = { { x = ref.t, y = percent(ref.err), label = string.format("safety %.2f", REFERENCE) },
                       { x = run.t, y = percent(run.err), label = string.format("safety %.2f", safety) } } }
scree.plot{ file = "01_height.png", title = "ball drop: height of the ball's centre", xlabel = "t [s]", ylabel = "z [m]",
            series = { { x = run.t, y = run.z, label = string.format("no damping, safety %.2f", safety) },
                       { x = damped.t, y = damped.z, label = string.format("dashpot zeta %.2f", zeta) } } }

-- what the student should see, checked
local function check(ok, msg, ...)
  if not ok then error(string.format(msg, ...), 2) end
end
check(math.abs(critical - by_hand) <= 1e-9 * by_hand, "the critical step %.6g s differs from min(sqrt(m/kn), sqrt(0.4 m/ks)) = %.6g s",
      critical, by_hand)
check(math.abs(run.dt - safety * critical) <= 1e-9 * run.dt, "dt %.6g s is not safety x critical = %.6g s", run.dt, safety * critical)
-- free flight is exact (velocity Verlet follows the parabola): the ball touches within a sample of 1 ms
check(math.abs(ref.first_touch - fall) <= 1e-3 + ref.dt, "the first touch at %.4f s is not the free-fall time %.4f s", ref.first_touch, fall)
-- the error of an impact grows with (dt / contact time)^2: 31 steps per impact keep it near 0.2 %
check(ref.worst < 0.01, "at safety %.2f the energy wandered %.3f %%: more than 1 %%", REFERENCE, 100 * ref.worst)
if safety >= 0.4 then
  check(run.worst > ref.worst, "the energy error at safety %.2f (%.3g) should exceed the one at %.2f (%.3g)", safety, run.worst, REFERENCE,
        ref.worst)
end
-- with no dissipation the ball comes back to its height (to the energy error)
check(math.abs(ref.apex - height) < 0.005 * height, "at safety %.2f the first rebound reached %.4f m, not %.4f m", REFERENCE, ref.apex, height)
check(math.abs(damped.apex - rebound) < 0.01 * height, "the damped ball rebounded to %.4f m, not e^2 of its fall (%.4f m)", damped.apex,
      rebound)
if zeta > 0 then
  check(damped.mechanical < 0.9 * damped.total0, "the dashpot took only %.1f %% of the energy", 100 * (1 - damped.mechanical / damped.total0))
  -- the dashpot's work is summed with mid-step velocities, an error of first order in the step
  -- that grows with zeta (0.7 % at zeta 0.1, 3.7 % at 0.7)
  check(damped.worst < 0.01 + 0.1 * zeta, "with the dashpot counted, the budget is off by %.3f %%", 100 * damped.worst)
end
print("lesson 1: OK")
