-- A bed of a million balls (docs/tradeoffs.md, "Stability at the extremes"): a lattice of
-- 2 mm grains dropped into a box, linear contacts with dashpots, dt auto, run for a number of
-- steps; prints the build time, the throughput, the peak memory of the process (VmHWM) and its
-- share per ball, and checks that the state stayed finite and the bed fell as it should.
--   build/scree run bench/million.lua --threads 2 [--set n=1000000] [--set steps=200]
local a = scree.args
local n = a.n or 1000000
local steps = a.steps or 200
local r = 0.001
local function vm(key)  -- a line of /proc/self/status, kB
  local f = io.open("/proc/self/status", "r")
  if not f then return nil end
  for line in f:lines() do
    local v = line:match("^" .. key .. ":%s+(%d+) kB")
    if v then
      f:close()
      return tonumber(v)
    end
  end
  f:close()
end
local rss0 = vm("VmRSS")
local t0 = scree.clock()
local w = scree.world{ gravity = { 0, 0, -9.81 }, dt = "auto", safety = 0.8 }
local m = w:material{ name = "grain", density = 2650, kn = 1e4, ks = 5e3, friction = 0.5 }
w:contact{ between = { m, m }, model = "linear", damping = { viscous = { normal = 0.2, shear = 0 } } }
local side = math.ceil((n / 4) ^ (1 / 2))  -- a slab: side x side, four layers for a million
local layers = math.ceil(n / (side * side))
local pitch = 2.2 * r
w:box{ min = { 0, 0, 0 }, max = { side * pitch, side * pitch, 10 }, material = m, open = "top" }
for k = 0, n - 1 do
  local i, j, l = k % side, (k // side) % side, k // (side * side)
  w:ball{ pos = { (i + 0.5) * pitch, (j + 0.5) * pitch, (l + 0.5) * pitch }, radius = r, material = m }
end
local t_build = scree.clock() - t0
w:run{ steps = 1 }  -- the first neighbour build
local t_first = scree.clock() - t0 - t_build
local z0 = w:summary().com[3]
local t1 = scree.clock()
w:run{ steps = steps }
local t_run = scree.clock() - t1
local s = w:summary()
local hwm = vm("VmHWM")
print(string.format("%d balls (%d x %d x %d lattice), dt = %.3g s, %d threads", w.ball_count, side, side, layers, w.dt, scree.threads))
print(string.format("build %.1f s, first step (neighbour list) %.1f s, %d steps %.1f s: %.2f Mparticle-steps/s", t_build, t_first, steps, t_run,
                    w.ball_count * steps / t_run / 1e6))
if hwm and rss0 then
  print(string.format("peak memory %.0f MB (before the world %.0f MB): %.2f kB per ball", hwm / 1024, rss0 / 1024, (hwm - rss0) / w.ball_count))
end
local zc = s.com[3]
print(string.format("z_com %.6f m after %d steps (%.6f m at the start), coordination %.2f, %d contacts", zc, steps, z0, s.coordination, w.contacts))
if not (zc == zc) or zc >= z0 then error("million: the bed did not fall (z_com " .. tostring(zc) .. ")") end
