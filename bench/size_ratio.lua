-- A wide size ratio must not slow the neighbour search: one ball of 0.1 m diameter resting on a
-- bed of 20 000 grains of 2 mm (size ratio 50). Prints the wall time per step of the bed alone
-- and with the big ball, and their ratio (the goal: at most 1.5).
--   scree run bench/size_ratio.lua [--threads 2] [--set grains=20000] [--set steps=2000]
-- The cells of the neighbour grid are sized by the grains; the big ball searches the cells within
-- its own reach (a two-level search). With cells sized by the largest ball every grain's search
-- would cover ~50^3 times the volume it needs.
local a = scree.args
local grains = a.grains or 20000
local steps = a.steps or 2000
local r = 0.001                     -- grain radius (2 mm diameter)
local R = 0.05                      -- big ball radius (0.1 m diameter)
local L = 0.12                      -- box side

local w = scree.world{ gravity = { 0, 0, -9.81 }, seed = 3 }
local m = w:material{ name = "grain", density = 2650, kn = 1e4, ks = 1e4, friction = 0.5, local_damping = 0.7 }
w:box{ min = { 0, 0, 0 }, max = { L, L, 1 }, material = m, open = "top" }
local h = grains * 4 / 3 * math.pi * r ^ 3 / (0.2 * L * L)
w:generate{ region = { min = { 0, 0, 0 }, max = { L, L, h } }, material = m, radius = r, count = grains }
w:solve{ ratio = 2e-2, max_steps = 8000 }
local top = 0
for _, b in ipairs(w:balls()) do top = math.max(top, b.pos.z + b.radius) end

local function per_step(label)
  w:run{ steps = 50 }  -- settle into the new state (a rebuild, the contacts' first steps)
  local builds0, t0 = w.neighbor_builds, scree.clock()
  w:run{ steps = steps }
  local dt = (scree.clock() - t0) / steps
  print(string.format("%-22s %6d balls  %8.3f ms per step  %5.1f Mparticle-steps/s  %d neighbour builds", label, w.ball_count,
                      1e3 * dt, w.ball_count / dt / 1e6, w.neighbor_builds - builds0))
  return dt
end

local alone = per_step("grains alone")
w:ball{ pos = { L / 2, L / 2, top + R + 0.0005 }, radius = R, material = m, vel = { 0, 0, -0.05 } }
local with_big = per_step("grains + one 0.1 m ball")
print(string.format("size ratio %.0f: %.2fx the cost per step of the grains alone", R / r, with_big / alone))
