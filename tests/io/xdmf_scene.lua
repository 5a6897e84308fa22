-- A small run for the ParaView test (tests/io/paraview_check.py): a box of planes, loose balls and
-- two clumps, a fixed mesh and a two-triangle plate on a body pulled up by a cable, four frames
-- with balls deleted between them. Prints one `frame k: ...` line per frame with what ParaView
-- must find there.
local w = scree.world{ gravity = { 0, 0, -9.81 }, seed = 3 }
local rock = w:material{ name = "rock", density = 2650, kn = 1e5, ks = 1e5, friction = 0.5 }
local steel = w:material{ name = "steel", density = 7850, kn = 1e6, ks = 1e6, friction = 0.3 }
w:box{ min = { 0, 0, 0 }, max = { 0.2, 0.2, 0.3 }, material = steel, open = "top" }
w:generate{ region = { min = { 0, 0, 0 }, max = { 0.2, 0.2, 0.1 } }, material = rock, radius = { 0.008, 0.01 }, count = 60 }
local rod = w:clump_template{ name = "rod", spheres = { { 0, 0, 0, 0.008 }, { 0.01, 0, 0, 0.008 } } }
w:clump{ template = rod, pos = { 0.1, 0.1, 0.2 }, material = rock }
w:clump{ template = rod, pos = { 0.05, 0.1, 0.2 }, material = rock }
w:mesh{ triangles = { { { 0.3, 0, 0 }, { 0.4, 0, 0 }, { 0.4, 0.1, 0 } } }, material = steel }
local plate = w:mesh{ triangles = { { { 0.02, 0.02, 0.15 }, { 0.18, 0.02, 0.15 }, { 0.18, 0.18, 0.15 } },
                                    { { 0.02, 0.02, 0.15 }, { 0.18, 0.18, 0.15 }, { 0.02, 0.18, 0.15 } } }, material = steel }
local body = w:body{ walls = { plate }, mass = 1, inertia = { { 0.01, 0, 0 }, { 0, 0.01, 0 }, { 0, 0, 0.01 } },
                     lock = { "roll", "pitch", "yaw" } }
w:cable{ body = body, hitch = { 0.1, 0.1, 0.15 }, anchor = { 0.1, 0.1, 1.0 }, stiffness = 1e4, speed = 0.5 }
for k = 0, 3 do
  if k > 0 then
    w:run{ steps = 300 }
    w:delete(w:balls{ clumped = false }[1])   -- one ball fewer in each later frame
    w:run{ steps = 1 }
  end
  w:frame()
  print(string.format("frame %d: time=%.17g balls=%d clumps=%d planes=%d body_z=%.17g", k, w.time, w.ball_count, #w:clumps(), 5, body.pos.z))
end
