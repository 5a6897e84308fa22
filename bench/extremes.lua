-- Where the stability limits lie (docs/tradeoffs.md, "Stability at the extremes"): prints the
-- measured rebound of a lone contact over the stiffness and the density, the fixed-step multiple
-- at which a falling stack first stops itself, and the impact speed at which a ball is stopped,
-- against the speed the formulas in the doc predict. A few seconds:
--   build/scree run bench/extremes.lua --quiet
local r, rho = 0.01, 2650
local mass = 4 / 3 * math.pi * r ^ 3 * rho

-- one ball touching a plane at `speed`, no gravity, dt auto: rebound / impact speed, or the report
local function bounce(kn, density, speed)
  local w = scree.world{ gravity = {0, 0, 0} }
  local m = w:material{ name = "m", density = density, kn = kn }
  w:plane{ point = {0, 0, 0}, normal = {0, 0, 1} }
  local b = w:ball{ pos = {0, 0, r}, vel = {0, 0, -speed}, radius = r, material = m }
  for _ = 1, 100000 do
    local ok, err = pcall(function() w:run{ steps = 1 } end)
    if not ok then return nil, tostring(err), w.step end
    if b.pos.z > r and b.vel.z > 0 then return b.vel.z / speed, nil, w.step end
  end
  return nil, "no rebound", w.step
end

print("rebound of an undamped linear contact, dt auto (safety 0.8), 0.1 m/s onto a plane")
print(string.format("%10s %10s %8s %6s", "kn N/m", "rho kg/m3", "e", "steps"))
for _, kn in ipairs{1e3, 1e5, 1e7, 1e9, 1e12} do
  local e, err, steps = bounce(kn, rho, 0.1)
  print(string.format("%10.0e %10g %8s %6d", kn, rho, e and string.format("%.4f", e) or err, steps))
end
for _, d in ipairs{10, 100, 20000} do
  local e, err, steps = bounce(1e5, d, 0.1)
  print(string.format("%10.0e %10g %8s %6d", 1e5, d, e and string.format("%.4f", e) or err, steps))
end

-- a loose stack of 27 balls in a box with fixed dt = f x critical: the step it stops at, or "ran"
print("\n27 balls falling in a box, fixed dt = f x the critical step, 4000 steps")
print(string.format("%6s %s", "f", "outcome"))
for _, f in ipairs{0.5, 0.9, 1.0, 1.2, 1.4, 1.6, 1.8, 1.9, 2.0, 2.1, 3, 5} do
  local w = scree.world{ gravity = {0, 0, -9.81} }
  local m = w:material{ name = "rock", density = rho, kn = 1e5 }
  w:box{ min = {0, 0, 0}, max = {0.08, 0.08, 1}, open = "top" }
  for i = 0, 26 do
    w:ball{ pos = {0.014 + 0.025 * (i % 3), 0.014 + 0.025 * (i // 3 % 3), 0.0125 + 0.025 * (i // 9)}, radius = r * (0.9 + 0.01 * i),
            material = m }
  end
  w.dt = f * w:critical_dt()
  local ok, err = pcall(function() w:run{ steps = 4000 } end)
  local e = w:energy()
  print(string.format("%6.2f %s", f, ok and string.format("ran (kinetic energy at the end %.3g J)", e.kinetic)
                                           or ("stopped at step " .. w.step .. ": " .. tostring(err):sub(1, 90))))
end

-- the impact speed at which a ball is stopped, dt auto, against the two limits:
-- max_move: v dt < 0.5 r; overlap: v sqrt(m/k) < 0.5 r (the peak overlap of a linear contact)
print("\nimpact onto a plane, dt auto: the slowest speed that is stopped (bisection), and the predictions")
print(string.format("%10s %12s %12s %12s", "kn N/m", "stopped at", "max_move v", "overlap v"))
for _, kn in ipairs{1e5, 1e6, 1e8} do
  local lo, hi = 0.01, 1e4
  for _ = 1, 40 do
    local mid = math.sqrt(lo * hi)
    local e = bounce(kn, rho, mid)
    if e then lo = mid else hi = mid end
  end
  local dt = 0.8 * math.sqrt(0.4 * mass / kn)
  print(string.format("%10.0e %12.4g %12.4g %12.4g", kn, hi, 0.5 * r / dt, 0.5 * r / math.sqrt(mass / kn)))
end
