-- Seconds to render a 100k-ball snapshot at 1280x720 (OSMesa, llvmpipe), the median of a few
-- repeats after a first warm-up shot (which also creates the GL context and compiles shaders).
--
--   scree run bench/render.lua [--set n=100000] [--set repeats=5] [--threads 2]
local n = scree.args.n or 100000
local repeats = scree.args.repeats or 5
local w = scree.world{ gravity = { 0, 0, -9.81 }, seed = 3 }
local rock = w:material{ name = "rock", density = 2650, kn = 1e6, ks = 1e6 }
w:box{ min = { 0, 0, 0 }, max = { 1.0, 0.5, 1 }, open = "top" }
local t0 = scree.clock()
w:generate{ region = { min = { 0, 0, 0 }, max = { 1.0, 0.5, 0.35 } }, material = rock, radius = { 0.004, 0.006 }, count = n }
print(string.format("generated %d balls in %.2f s", w.ball_count, scree.clock() - t0))
-- give the balls some speed so the colour map has a range
for i, b in ipairs(w:balls()) do b.vel = { math.sin(i), math.cos(3 * i), 0 } end

local first = scree.clock()
w:snapshot{ file = "bench_render_warmup.png", camera = "iso" }
first = scree.clock() - first
local times = {}
for k = 1, repeats do
  local t = scree.clock()
  w:snapshot{ file = "bench_render.png", camera = "iso", color = "speed" }
  times[k] = scree.clock() - t
end
table.sort(times)
local median = times[(#times + 1) // 2]
print(string.format("render: %d balls at 1280x720: first %.3f s, median %.3f s (min %.3f, max %.3f) over %d", w.ball_count, first, median,
                    times[1], times[#times], repeats))
