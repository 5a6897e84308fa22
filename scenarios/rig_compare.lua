-- A run laid over a rig's log, as the thesis's figures 8.1-8.3 lay the simulations over the
-- experiment: the rig's logs reduced with scree.rig (rig.reduce on its setup file), the run's
-- bucket series read from its HDF5 file, and the drag force, the pitch and the cg's height
-- plotted against the drag distance (the cg's advance along x from the drag's start) on common
-- axes, with the RMS difference of each over the distance both cover. Ends with
--
--   result: force_rms=... pitch_rms=... cg_rms=... distance=...   (N, deg, m, m)
--
--   scree run scenarios/rig_compare.lua --set rig=SETUP.lua --set run=RUN.h5 [--out folder]
--
--   rig       the rig's setup file: a Lua file returning rig.reduce's table (logs, sensors, calibration);
--             its relative file names are taken from its folder (scenarios/rig_roundtrip.lua writes one)
--   run       a run file with a bucket series (scenarios/dragline.lua's out/dragline.h5)
--   series    the run's series (default bucket)
--   pictures  1 (default) | 0
--
-- The RMS differences are taken at the rig's samples: each against the run at the same drag
-- distance. Both distances count from the rig's first reduced sample (the rig's t counts from the
-- start spike, the run's from its first row: both from the drag's start). A curve keeps the
-- samples where the cg's advance reaches a new maximum, so that it is a function of the distance
-- even where the bucket slips back; the cg height is compared as its change from that start, so
-- the rig's frame and the run's need not share an origin.
local rig = require("scree.rig")

local args = require("args")                  -- scenarios/lib/args.lua: the --set knobs
local fmt = string.format
local bad = args.bad
local A = { rig = args.get("rig"), run = args.get("run"), series = args.get("series") }
if type(A.rig) ~= "string" then bad("rig", "give the rig's setup file, --set rig=out/rig/setup.lua") end
if type(A.run) ~= "string" then bad("run", "give a run file, --set run=out/dragline/dragline.h5") end
local pictures = args.flag("pictures", true)

-- the rig: its setup is data only (no globals), its files beside it
local chunk, err = loadfile(A.rig, "t", {})
if not chunk then bad("rig", err) end
local ok, setup = pcall(chunk)
if not ok or type(setup) ~= "table" then bad("rig", "the setup file must return a table (" .. tostring(ok and type(setup) or setup) .. ")") end
setup.dir = setup.dir or A.rig:match("(.*)/") or "."
local w = scree.world{}
setup.log = w:series("rig")
local R, info = rig.reduce(setup)

-- the run
local S = scree.read_series(A.run, A.series or "bucket")
for _, c in ipairs({ "t", "x", "z", "pitch", "force1", "force2" }) do
  if not S[c] then bad("run", fmt("its series '%s' has no column '%s'", A.series or "bucket", c)) end
end

-- a curve against the drag distance, from the position at time t0 after the drag's start: the
-- samples where the cg's advance reaches a new maximum
local function value_at(t, v, s)
  if s <= t[1] then return v[1] end
  local lo, hi = 1, #t
  if s >= t[hi] then return v[hi] end
  while hi - lo > 1 do local m = (lo + hi) // 2; if t[m] <= s then lo = m else hi = m end end
  return v[lo] + (s - t[lo]) / (t[hi] - t[lo]) * (v[hi] - v[lo])
end
local function curve(t, x, z, pitch, f1, f2, t0)
  local c = { d = {}, force = {}, pitch = {}, z = {} }
  local x0, z0 = value_at(t, x, t[1] + t0), value_at(t, z, t[1] + t0)
  local best = -math.huge
  for i = 1, #x do
    local d = x[i] - x0
    if t[i] >= t[1] + t0 and d > best then
      best = d
      local n = #c.d + 1
      c.d[n], c.force[n], c.pitch[n], c.z[n] = d, f1[i] + f2[i], pitch[i], z[i] - z0
    end
  end
  return c
end
-- both from the rig's first reduced sample: its t counts from the start spike, the run's from its first row
local cr = curve(R.t, R.x, R.z, R.pitch, R.force1, R.force2, 0)
local cs = curve(S.t, S.x, S.z, S.pitch, S.force1, S.force2, R.t[1])
local D = math.min(cr.d[#cr.d], cs.d[#cs.d])
if not (D > 0) then error(fmt("rig_compare: no common drag distance (the rig advances %.3g m, the run %.3g m)", cr.d[#cr.d], cs.d[#cs.d])) end

-- at each rig sample within the common distance, the run at the same distance
local rms, n = { force = 0, pitch = 0, z = 0 }, 0
for k = 1, #cr.d do
  if cr.d[k] <= D then
    n = n + 1
    for key in pairs(rms) do rms[key] = rms[key] + (cr[key][k] - value_at(cs.d, cs[key], cr.d[k])) ^ 2 end
  end
end
for key in pairs(rms) do rms[key] = math.sqrt(rms[key] / n) end
print(fmt("rig_compare: rig %s (%d rows, lag %.4f s) against run %s (%d rows): %d rig samples over %.4g m of drag", A.rig, #R.t, info.lag, A.run, #S.x,
          n, D))

if pictures then
  local name = A.run:match("([^/]+/[^/]+)$") or A.run                 -- runs are often all dragline.h5: keep the folder
  local function fig(file, key, ylabel, title)
    scree.plot{ file = file, title = title, xlabel = "drag distance (cg x advance) [m]", ylabel = ylabel,
                series = { { x = cs.d, y = cs[key], label = "run " .. name }, { x = cr.d, y = cr[key], label = "rig (reduced)" } } }
  end
  fig("rig_compare_force.png", "force", "drag force [N]", fmt("drag force (rms difference %.3g N)", rms.force))
  fig("rig_compare_pitch.png", "pitch", "pitch [deg]", fmt("bucket pitch (rms difference %.3g deg)", rms.pitch))
  fig("rig_compare_cg.png", "z", "cg z change [m]", fmt("cg path (rms difference %.3g m)", rms.z))
end
print(fmt("result: force_rms=%.4g pitch_rms=%.4g cg_rms=%.4g distance=%.4g", rms.force, rms.pitch, rms.z, D))
