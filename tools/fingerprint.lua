-- Prints the exact state (hexadecimal floats) of a handful of small scenes after a few hundred
-- steps, one line per object: a refactoring that must not change the physics is checked by
-- diffing this output between two builds (tools/fingerprint.sh OLD NEW).
--   scree run tools/fingerprint.lua --quiet [--threads N]
-- Covers the linear, Hertz-Mindlin and Walton-Braun models, viscous and local damping, rolling
-- resistance, moving planes, clumps, parallel and contact bonds, prescribed meshes, a body on
-- cables, a measure, deletions and the energy ledger.
local function f(x) return string.format("%a", x) end
local function v(p) return f(p.x) .. " " .. f(p.y) .. " " .. f(p.z) end

local function dump(name, w)
  print(string.format("== %s step %d time %s dt %s balls %d contacts %d", name, w.step, f(w.time), f(w.dt), w.ball_count,
                      w.contacts))
  for _, b in ipairs(w:balls()) do
    print(b.id, v(b.pos), v(b.vel), v(b.spin), v(b.force), f(b.radius))
  end
  local e = w:energy()
  print("energy", f(e.kinetic), f(e.gravity), f(e.strain), f(e.friction), f(e.damping), f(e.boundary))
end

-- 1. three models side by side in one box, with a moving plane and deletions
do
  local w = scree.world{ gravity = { 0, 0, -9.81 }, seed = 3, energy = true }
  local a = w:material{ name = "a", density = 2650, kn = 1e5, ks = 8e4, young = 1e8, poisson = 0.25, friction = 0.4, local_damping = 0.1 }
  local b = w:material{ name = "b", density = 2000, kn = 1e5, young = 5e7, poisson = 0.3, friction = 0.3 }
  local c = w:material{ name = "c", density = 2400, kn = 2e5, ks = 2e5, friction = 0.5 }
  w:contact{ between = { a, a }, model = "linear", damping = { viscous = 0.2 }, rolling = 0.05 }
  w:contact{ between = { b, b }, model = "hertz_mindlin", restitution = 0.6 }
  w:contact{ between = { a, b }, model = "hertz_mindlin", restitution = 0.5 }
  w:contact{ between = { c, c }, model = "walton_braun", unload_growth = 50 }
  w:contact{ between = { a, c }, model = "walton_braun", restitution = 0.8 }
  w:box{ min = { 0, 0, 0 }, max = { 0.1, 0.1, 0.3 }, open = "top" }
  w:plane{ point = { 0, 0, 0.25 }, normal = { 0, 0, -1 }, vel = { 0, 0, -0.05 } }
  w:generate{ region = { min = { 0, 0, 0 }, max = { 0.1, 0.1, 0.06 } }, material = a, radius = { 0.004, 0.006 }, count = 60, vel = { 0, 0, -1 } }
  w:generate{ region = { min = { 0, 0, 0.06 }, max = { 0.1, 0.1, 0.12 } }, material = b, radius = { 0.004, 0.006 }, count = 60, vel = { 0, 0, -1 } }
  w:generate{ region = { min = { 0, 0, 0.12 }, max = { 0.1, 0.1, 0.18 } }, material = c, radius = { 0.004, 0.006 }, count = 60, vel = { 0, 0, -1 } }
  w:run{ steps = 3000 }
  local k = 0
  for _, ball in ipairs(w:balls()) do
    k = k + 1
    if k % 17 == 0 then w:delete(ball) end
  end
  w:run{ steps = 1000 }
  dump("models", w)
end

-- 2. clumps and bonded balls on a prescribed mesh floor
do
  local w = scree.world{ gravity = { 0, 0, -9.81 }, seed = 5 }
  local r = w:material{ name = "r", density = 1500, kn = 1e5, ks = 1e5, friction = 0.5, local_damping = 0.2 }
  local floor = w:mesh{ triangles = { { { -0.2, -0.2, 0 }, { 0.2, -0.2, 0 }, { 0.2, 0.2, 0 } },
                                      { { -0.2, -0.2, 0 }, { 0.2, 0.2, 0 }, { -0.2, 0.2, 0 } } },
                        vel = { 0.01, 0, 0 } }
  local t = w:clump_template{ name = "pair", spheres = { { -0.004, 0, 0, 0.005 }, { 0.004, 0, 0, 0.004 } } }
  for i = 0, 4 do
    for j = 0, 4 do
      w:clump{ template = t, pos = { -0.05 + 0.025 * i, -0.05 + 0.025 * j, 0.02 }, material = r, orientation = "random", vel = { 0, 0, -1 } }
    end
  end
  local g = w:generate{ region = { min = { -0.06, -0.06, 0.04 }, max = { 0.06, 0.06, 0.07 } }, material = r,
                        radius = 0.005, count = 30, vel = { 0, 0, -1 } }
  w:run{ steps = 2500 }
  w:bond_all{ gap = 0.002, kn = 1e9, ks = 1e9, strength = { normal = 2e5, shear = 2e5 } }
  w:run{ steps = 500 }
  dump("clumps+bonds", w)
  for _, cl in ipairs(w:clumps()) do print("clump", v(cl.pos), v(cl.vel), v(cl.spin)) end
  print("breaks", #w:bond_breaks())
end

-- 3. a closed mesh body pulled by a cable through balls, with a measure
do
  local w = scree.world{ gravity = { 0, 0, -9.81 }, seed = 9, energy = true }
  local r = w:material{ name = "r", density = 1500, kn = 2e5, ks = 2e5, friction = 0.5 }
  local s = w:material{ name = "s", density = 7800, kn = 2e6, ks = 2e6, friction = 0.3 }
  w:box{ min = { 0, -0.05, 0 }, max = { 0.3, 0.05, 1 }, open = "top" }
  w:generate{ region = { min = { 0, -0.05, 0 }, max = { 0.3, 0.05, 0.05 } }, material = r, radius = { 0.004, 0.005 }, count = 200, vel = { 0, 0, -0.5 } }
  w:run{ steps = 2000 }
  local h = 0.02
  local P = { { 0, -h, 0 }, { h, -h, 0 }, { h, h, 0 }, { 0, h, 0 }, { 0, -h, h }, { h, -h, h }, { h, h, h }, { 0, h, h } }
  local function q(a, b, c, d) return { { P[a], P[b], P[c] }, { P[a], P[c], P[d] } } end
  local tris = {}
  for _, quad in ipairs({ q(1, 4, 3, 2), q(5, 6, 7, 8), q(1, 2, 6, 5), q(2, 3, 7, 6), q(3, 4, 8, 7), q(4, 1, 5, 8) }) do
    for _, tr in ipairs(quad) do tris[#tris + 1] = tr end
  end
  local m = w:mesh{ triangles = tris, material = s, pos = { 0.03, 0, 0.065 } }
  local body = w:body{ walls = m, density = 2000, lock = { "y", "roll", "yaw" } }
  w:cable{ body = body, hitch = { h, 0, h / 2 }, anchor = { 1.0, 0, 0.045 }, stiffness = 2e4, speed = 0.2, damping = 0.1 }
  local box = w:mesh{ triangles = tris, pos = { 0.1, 0, 0 }, contact = false }
  local meas = w:measure{ mesh = box }
  w:run{ steps = 3000 }
  dump("body", w)
  print("body", v(body.pos), v(body.vel), v(body.spin))
  print("measure", f(meas.mass))
end

-- 4. a bed large enough for the parallel paths (thousands of rows), with clumps among the balls
do
  local w = scree.world{ gravity = { 0, 0, -9.81 }, seed = 11 }
  local r = w:material{ name = "r", density = 2650, kn = 1e5, ks = 1e5, friction = 0.5, local_damping = 0.1 }
  w:box{ min = { 0, 0, 0 }, max = { 0.3, 0.3, 1 }, open = "top" }
  local t = w:clump_template{ name = "tri", spheres = { { 0, 0, 0, 0.003 }, { 0.004, 0, 0, 0.003 }, { 0, 0.004, 0, 0.0025 } } }
  w:generate{ region = { min = { 0, 0, 0 }, max = { 0.3, 0.3, 0.1 } }, material = r, radius = { 0.0025, 0.004 }, count = 4000,
              vel = { 0, 0, -0.5 } }
  for i = 0, 19 do
    for j = 0, 19 do
      w:clump{ template = t, pos = { 0.01 + 0.014 * i, 0.01 + 0.014 * j, 0.11 }, material = r, orientation = "random" }
    end
  end
  w:run{ steps = 5000 }
  dump("bed", w)
end
