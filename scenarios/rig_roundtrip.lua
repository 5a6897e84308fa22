-- The virtual rig: what the thesis's test rig (chapter 6, appendices B and C) would have logged
-- of a dragline run, reduced again with scree.rig and compared with the run's own series. The
-- run's bucket series (/series/bucket of its HDF5 file) is the truth; from it, at the loggers'
-- rate, come the two load cells' mV/V, the LVDT on the piston behind the pulley assembly, the
-- three cable sensors' volts and the inclinometer's angles with their offsets, each with stated
-- noise, on two loggers whose clocks differ, with the start spike both record. The logs go to
-- out/rig/ (spider.csv, inclinometer.csv and setup.lua, the rig's calibration), rig.reduce reads
-- them back, and the script ends with
--
--   result: force_rms=... speed_rms=... anchor_rms=... cg_rms=... pitch_rms=...   (N, m/s, m, m, deg)
--
-- asserting each below a tolerance derived from the injected noise (docs/rig.md).
--
--   scree run scenarios/rig_roundtrip.lua [--set size=tiny] [--set run=FILE.h5] [--out folder]
--
--   run       a dragline run file to take the truth from (default: make one with scenarios/dragline.lua)
--   size      tiny (default) | small | full: the size of the dragline run made when no run is given
--   series    the run's series (default bucket)
--   noise     factor on every sensor's noise (default 1; 0: noise-free, then only the pulleys' c_v error is left)
--   seed      the noise's random seed (default 1)
--   rate      the loggers' sampling rate, Hz (default 25)
--   cache     the dragline run's checkpoint folder (default its output folder)
--   wobble    1 (default) | 0: give a planar run's bucket a wobble in yaw (3 deg, 0.4 s) and roll (2 deg, 0.3 s)
--   pictures  1 (default) | 0: the plots of truth against reduction
--
-- Frames: the rig's frame is the dragline's bed frame (x along the bed in the drag direction, z
-- normal to the bed's floor); the bucket frame is scenarios/lib/bucket.lua's.
local rig = require("scree.rig")

local args = require("args")                  -- scenarios/lib/args.lua: the --set knobs
local arg, bad = args.get, args.bad
local function number(name, default, lo)
  local v = arg(name, default)
  if type(v) ~= "number" or v < lo then bad(name, string.format("expected a number >= %g", lo)) end
  return v
end
local here = scree.script_dir .. "/"
local fmt = string.format

-- ------------------------------------------------------------------ the rig (stated, docs/rig.md)
local rate = number("rate", 25, 1)
local DT = 1 / rate
local noise = number("noise", 1, 0)
local seed = arg("seed", 1)
local pictures = args.flag("pictures", true)
local RIG = {
  load_cell = { rated = 2e-3, capacity_kg = 100 },            -- 2 mV/V at 100 kg (§C.1)
  lvdt_range = 100, stroke = 0.4,                              -- the LVDT reads 100 mV/V over the 400 mm stroke
  dp0 = 5,                                                     -- its reading at the drag's start, mV/V
  pulleys = { d12 = 0.30, pulley_width = 0.025, r1 = 0.04, r2 = 0.05, stroke = 0.4 },
  cable_sensor = { range = 2, full_scale = 10 },               -- ASM W12: 2 m on 10 V (§C.3)
  offsets = { pitch = 1.7, yaw = -3.2, roll = 0.9 },           -- the inclinometer's zero, degrees (§B.1.1)
  anchor = { -0.020, 0, 0.200 },                               -- the arch anchor in the bucket frame, m
  cg = { -0.042, 0, 0.062 },                                   -- appendix A's cg (scenarios/lib/bucket.lua)
  lead = 38,                                                   -- samples at rest before the drag starts
  delay = 10,                                                  -- the inclinometer starts this many samples later...
  clock = 100,                                                 -- ...with its clock reading 100 s
  calibration = 25,                                            -- samples averaged for the offsets
  spike = { f = 0.05, pitch = 2 },                             -- the jolt at the start: mV/V on both cells, degrees
  sigma = { f = 0.002, dp = 0.005, rv = 0.005, angle = 0.1 },  -- noise: mV/V, mV/V, V, degrees (times --set noise)
}
local c_p = RIG.stroke / RIG.lvdt_range
local SIG = {}
for k, v in pairs(RIG.sigma) do SIG[k] = v * noise end
local p_ac = { RIG.cg[1] - RIG.anchor[1], RIG.cg[2] - RIG.anchor[2], RIG.cg[3] - RIG.anchor[3] }

-- ------------------------------------------------------------------ the truth: a dragline run
local run = arg("run", nil)
if run == nil then
  local size = arg("size", "tiny")
  if size ~= "tiny" and size ~= "small" and size ~= "full" then bad("size", "expected one of tiny, small, full") end
  local dir = scree.out .. "/dragline"
  local cache = arg("cache", nil)
  local cmd = fmt("%q run %q --quiet --threads %d --out %q --set size=%s --set pictures=0%s", scree.exe, here .. "dragline.lua", scree.threads, dir,
                  size, cache and fmt(" --set cache=%q", cache) or "")
  print("rig: the truth from " .. cmd)
  if not os.execute(cmd) then error("rig: the dragline run failed: " .. cmd) end
  run = dir .. "/dragline.h5"
end
if type(run) ~= "string" then bad("run", "expected a run file's path") end
local series_name = arg("series", "bucket")
local truth = scree.read_series(run, series_name)
for _, c in ipairs({ "t", "x", "z", "pitch", "roll", "force1", "force2" }) do
  if not truth[c] then error(fmt("rig: series '%s' of %s has no column '%s' (the dragline's /series/bucket has t, x, z, pitch, roll, force1, force2)", series_name, run, c)) end
end
local N = #truth.t
if N < 2 then error(fmt("rig: series '%s' of %s holds %d rows", series_name, run, N)) end
local T0, T1 = truth.t[1], truth.t[N]
-- a planar run logs no y or yaw and a roll of 0: y and yaw are then 0, and unless --set wobble=0
-- the bucket is given a wobble in yaw and roll (the cg's path kept), so that the round trip
-- exercises the whole rotation of eq. C.5.1
local planar = not truth.yaw
local flat = true
for i = 1, N do flat = flat and truth.roll[i] == 0 end
local WOBBLE = (planar and flat and arg("wobble", 1) ~= 0) and { yaw = 3, yaw_period = 0.4, roll = 2, roll_period = 0.3 } or nil
local zero = {}
for i = 1, N do zero[i] = 0 end
truth.y, truth.yaw = truth.y or zero, truth.yaw or zero

-- the truth at time s (at rest, as at the first row, before the drag starts)
local function at(s)
  local r = {}
  if s <= T0 then
    for k, v in pairs(truth) do r[k] = v[1] end
  else
    local lo, hi = 1, N
    while hi - lo > 1 do local m = (lo + hi) // 2; if truth.t[m] <= s then lo = m else hi = m end end
    local u = math.min(1, (s - truth.t[lo]) / (truth.t[hi] - truth.t[lo]))
    for k, v in pairs(truth) do r[k] = v[lo] + u * (v[hi] - v[lo]) end
    if WOBBLE then
      r.yaw = WOBBLE.yaw * math.sin(2 * math.pi * (s - T0) / WOBBLE.yaw_period)
      r.roll = WOBBLE.roll * math.sin(2 * math.pi * (s - T0) / WOBBLE.roll_period)
    end
  end
  return r
end
-- the synthesis computes what it needs itself, apart from scree.rig, so that the round trip
-- checks the module rather than agreeing with it: the rotation as the product of the three turns
local function mul(A, B)
  local C = {}
  for i = 1, 3 do
    C[i] = {}
    for j = 1, 3 do C[i][j] = A[i][1] * B[1][j] + A[i][2] * B[2][j] + A[i][3] * B[3][j] end
  end
  return C
end
local function rotation(pitch, yaw, roll)
  local t, p, f = math.rad(pitch), math.rad(yaw), math.rad(roll)
  local Rz = { { math.cos(p), -math.sin(p), 0 }, { math.sin(p), math.cos(p), 0 }, { 0, 0, 1 } }
  local Ry = { { math.cos(t), 0, math.sin(t) }, { 0, 1, 0 }, { -math.sin(t), 0, math.cos(t) } }
  local Rx = { { 1, 0, 0 }, { 0, math.cos(f), -math.sin(f) }, { 0, math.sin(f), math.cos(f) } }
  return mul(Rz, mul(Ry, Rx))
end
local function anchor_of(r)
  local R = rotation(r.pitch, r.yaw, r.roll)
  local a = {}
  for i = 1, 3 do a[i] = ({ r.x, r.y, r.z })[i] - (R[i][1] * p_ac[1] + R[i][2] * p_ac[2] + R[i][3] * p_ac[3]) end
  return a
end

-- the three cable sensors over the anchor's path, in a plane parallel to the bed 0.7 m above it,
-- ordered so that (p2 - p1) x (p3 - p1) points down to the bucket (side 1)
local xlo, xhi, ztop = math.huge, -math.huge, -math.huge
for i = 1, N do
  local a = anchor_of(at(truth.t[i]))
  xlo, xhi, ztop = math.min(xlo, a[1]), math.max(xhi, a[1]), math.max(ztop, a[3])
end
local xm, zs = (xlo + xhi) / 2, ztop + 0.7
local SENSORS = { { xm - 0.6, -0.5, zs }, { xm - 0.6, 0.5, zs }, { xm + 0.9, 0, zs } }

-- ------------------------------------------------------------------ the sensors
math.randomseed(seed)
local function gauss(sigma)
  if sigma == 0 then return 0 end
  return sigma * math.sqrt(-2 * math.log(1 - math.random())) * math.cos(2 * math.pi * math.random())
end
local function dist(a, p) return math.sqrt((a[1] - p[1]) ^ 2 + (a[2] - p[2]) ^ 2 + (a[3] - p[3]) ^ 2) end

-- the piston's shaft distance for cable reeled in s: delta L(d12) - delta L(d12 at the start) = s,
-- with eq. B.1.4 written out here and solved by bisection
local PL = RIG.pulleys
local function delta_length(d)
  local w, r1, r2 = PL.pulley_width, PL.r1, PL.r2
  local a1, a2 = math.asin((r2 - r1) / d), math.asin(2 * r1 / d)
  return 2 * d + 2 * math.sqrt(d * d + w * w) + math.sqrt((d * math.cos(a1)) ^ 2 + w * w) + d * math.cos(a2) + a1 * r2 + (math.pi - a1) * r1 + 2 * a2 * r1
end
local L0 = delta_length(PL.d12)
local function shaft(s)
  local lo, hi = PL.d12 + math.min(s / 7, s / 5) - 0.01, PL.d12 + math.max(s / 7, s / 5) + 0.01   -- c_v lies between 5 and 7 here
  for _ = 1, 80 do
    local m = 0.5 * (lo + hi)
    if delta_length(m) - L0 < s then lo = m else hi = m end
  end
  return 0.5 * (lo + hi)
end

-- the cable moves with the bucket: what it has reeled in is the cg's advance along x
local function reeled(r) return r.x - truth.x[1] end
local cells = RIG.load_cell.capacity_kg * 9.81 / (RIG.load_cell.rated * 1e3)  -- N per mV/V
local rigdir = scree.out .. "/rig"
os.execute(fmt("mkdir -p %q", rigdir))
local spider = assert(io.open(rigdir .. "/spider.csv", "w"))
spider:write(fmt("# virtual HBM spider of %s (series %s) at %g Hz, noise x %g, seed %s\n", run, series_name, rate, noise, tostring(seed)))
spider:write("t,f1,f2,dp,rv1,rv2,rv3\n")
local K = RIG.lead + math.floor((T1 - T0) / DT + 1e-9)
for k = 0, K do
  local s = T0 + (k - RIG.lead) * DT
  local r = at(s)
  local a = anchor_of(r)
  local jolt = k == RIG.lead and RIG.spike.f or 0
  local f1 = r.force1 / cells + jolt + gauss(SIG.f)
  local f2 = r.force2 / cells + jolt + gauss(SIG.f)
  local dp = RIG.dp0 + (shaft(reeled(r)) - PL.d12) / c_p + gauss(SIG.dp)
  local rv = {}
  for i = 1, 3 do
    local d = dist(a, SENSORS[i])
    if d > RIG.cable_sensor.range then error(fmt("rig: cable sensor %d would read %.3f m, beyond its %g m range", i, d, RIG.cable_sensor.range)) end
    rv[i] = d / RIG.cable_sensor.range * RIG.cable_sensor.full_scale + gauss(SIG.rv)
  end
  spider:write(fmt("%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g\n", k * DT, f1, f2, dp, rv[1], rv[2], rv[3]))
end
spider:close()

local incl = assert(io.open(rigdir .. "/inclinometer.csv", "w"))
incl:write(fmt("# virtual 3DM-G of %s (series %s) at %g Hz, noise x %g, seed %s\n", run, series_name, rate, noise, tostring(seed)))
incl:write("t,pitch,yaw,roll\n")
for j = 0, K - RIG.delay do
  local k = j + RIG.delay                                        -- the same instant's spider sample
  local r = at(T0 + (k - RIG.lead) * DT)
  local jolt = k == RIG.lead and RIG.spike.pitch or 0
  incl:write(fmt("%.10g,%.10g,%.10g,%.10g\n", RIG.clock + j * DT, r.pitch + RIG.offsets.pitch + jolt + gauss(SIG.angle),
                 r.yaw + RIG.offsets.yaw + gauss(SIG.angle), r.roll + RIG.offsets.roll + gauss(SIG.angle)))
end
incl:close()

-- the offsets as a user would have them: the mean of a calibration record with the bucket aligned
local offsets = {}
for _, k in ipairs({ "pitch", "yaw", "roll" }) do
  local sum = 0
  for _ = 1, RIG.calibration do sum = sum + RIG.offsets[k] + gauss(SIG.angle) end
  offsets[k] = sum / RIG.calibration
end

-- the rig's setup file: what rig.reduce needs besides the logs
local function v3(p) return fmt("{ %.17g, %.17g, %.17g }", p[1], p[2], p[3]) end
do
  local f = assert(io.open(rigdir .. "/setup.lua", "w"))
  f:write(fmt("-- the virtual rig's calibration (scenarios/rig_roundtrip.lua); rig.reduce(setup) reduces its logs\nreturn {\n"))
  f:write('  spider = "spider.csv", inclinometer = "inclinometer.csv",\n')
  f:write(fmt("  sensors = { %s, %s, %s }, side = 1,\n", v3(SENSORS[1]), v3(SENSORS[2]), v3(SENSORS[3])))
  f:write(fmt("  cable_sensor = { range = %.17g, full_scale = %.17g },\n", RIG.cable_sensor.range, RIG.cable_sensor.full_scale))
  f:write(fmt("  load_cell = { rated = %.17g, capacity_kg = %.17g },\n", RIG.load_cell.rated, RIG.load_cell.capacity_kg))
  f:write(fmt("  c_p = %.17g,\n  pulleys = { d12 = %.17g, pulley_width = %.17g, r1 = %.17g, r2 = %.17g, stroke = %.17g },\n", c_p, PL.d12,
              PL.pulley_width, PL.r1, PL.r2, PL.stroke))
  f:write(fmt("  offsets = { pitch = %.17g, yaw = %.17g, roll = %.17g },\n", offsets.pitch, offsets.yaw, offsets.roll))
  f:write(fmt("  p_ac = %s,\n}\n", v3(p_ac)))
  f:close()
end

-- ------------------------------------------------------------------ the reduction
local setup = assert(loadfile(rigdir .. "/setup.lua", "t", {}))()
setup.dir = rigdir
local w = scree.world{}
setup.log = w:series("rig")
local red, info = rig.reduce(setup)
local lag = RIG.clock - RIG.delay * DT
print(fmt("rig: %d spider samples, %d inclinometer samples at %g Hz; lag %.4f s (stated %.4f s), c_v %.5f, %d rows reduced", K + 1, K - RIG.delay + 1,
          rate, info.lag, lag, info.c_v, info.rows))
-- the jolt must stand out of the noise (rig.sync's k = 8 standard deviations) for the spike to be found
assert(math.abs(info.lag - lag) < DT / 2, fmt("rig: the loggers' lag came out %.4f s, not %.4f s: the start spike (%g mV/V, %g deg) was not found in noise x %g",
                                              info.lag, lag, RIG.spike.f, RIG.spike.pitch, noise))

-- ------------------------------------------------------------------ truth against reduction
local sq = { force = 0, speed = 0, anchor = 0, cg = 0, pitch = 0, yaw = 0, roll = 0 }
local gdop, vsq = 0, 0
local M = info.rows
local plot = { d = {}, force = {}, force_red = {}, pitch = {}, pitch_red = {}, z = {}, z_red = {} }
for n = 1, M do
  local s = red.t[n] + T0                                        -- the spike is the drag's start
  local r, rp = at(s), at(s - DT)
  local a = anchor_of(r)
  local v = (reeled(r) - reeled(rp)) / DT
  sq.force = sq.force + (red.force1[n] - r.force1) ^ 2 + (red.force2[n] - r.force2) ^ 2
  sq.speed = sq.speed + (red.speed[n] - v) ^ 2
  sq.anchor = sq.anchor + (red.ax[n] - a[1]) ^ 2 + (red.ay[n] - a[2]) ^ 2 + (red.az[n] - a[3]) ^ 2
  sq.cg = sq.cg + (red.x[n] - r.x) ^ 2 + (red.y[n] - r.y) ^ 2 + (red.z[n] - r.z) ^ 2
  sq.pitch = sq.pitch + (red.pitch[n] - r.pitch) ^ 2
  sq.yaw, sq.roll = sq.yaw + (red.yaw[n] - r.yaw) ^ 2, sq.roll + (red.roll[n] - r.roll) ^ 2
  vsq = vsq + v * v
  -- the anchor's dilution of precision: |G^-1|_F^2, G's rows the unit vectors from the sensors
  local G = {}
  for i = 1, 3 do
    local d = dist(a, SENSORS[i])
    G[i] = { (a[1] - SENSORS[i][1]) / d, (a[2] - SENSORS[i][2]) / d, (a[3] - SENSORS[i][3]) / d }
  end
  local det = G[1][1] * (G[2][2] * G[3][3] - G[2][3] * G[3][2]) - G[1][2] * (G[2][1] * G[3][3] - G[2][3] * G[3][1]) +
              G[1][3] * (G[2][1] * G[3][2] - G[2][2] * G[3][1])
  local cof = 0
  for i = 1, 3 do
    for j = 1, 3 do
      local i1, i2, j1, j2 = i % 3 + 1, (i + 1) % 3 + 1, j % 3 + 1, (j + 1) % 3 + 1
      cof = cof + (G[i1][j1] * G[i2][j2] - G[i1][j2] * G[i2][j1]) ^ 2
    end
  end
  gdop = gdop + cof / (det * det)
  plot.d[n] = reeled(r)
  plot.force[n], plot.force_red[n] = r.force1 + r.force2, red.drag[n]
  plot.pitch[n], plot.pitch_red[n] = r.pitch, red.pitch[n]
  plot.z[n], plot.z_red[n] = r.z, red.z[n]
end
local rms = { force = math.sqrt(sq.force / (2 * M)), speed = math.sqrt(sq.speed / M), anchor = math.sqrt(sq.anchor / M), cg = math.sqrt(sq.cg / M),
              pitch = math.sqrt(sq.pitch / M) }
print(fmt("rig: yaw and roll rms %.4g and %.4g deg%s", math.sqrt(sq.yaw / M), math.sqrt(sq.roll / M),
          WOBBLE and fmt(" (the planar run given a wobble: yaw %g deg over %g s, roll %g deg over %g s)", WOBBLE.yaw, WOBBLE.yaw_period, WOBBLE.roll,
                         WOBBLE.roll_period) or ""))

-- what the noise predicts (docs/rig.md, "Tolerances"): the RMS of each reduced quantity's error
local _, pul = rig.cable_speed_factor(PL)
local sr = SIG.rv * RIG.cable_sensor.range / RIG.cable_sensor.full_scale
local sa = math.rad(SIG.angle) * math.sqrt(1 + 1 / RIG.calibration)
local pac2 = p_ac[1] ^ 2 + p_ac[2] ^ 2 + p_ac[3] ^ 2
local noise_part = {
  force = SIG.f * cells,
  speed = math.sqrt(2) * info.c_v * c_p * SIG.dp / DT,
  anchor = sr * math.sqrt(gdop / M),
  pitch = SIG.angle * math.sqrt(1 + 1 / RIG.calibration),
}
noise_part.cg = math.sqrt(noise_part.anchor ^ 2 + 3 * sa * sa * pac2)
local expect = {}
for k, v in pairs(noise_part) do expect[k] = v end
expect.speed = math.sqrt(noise_part.speed ^ 2 + (pul.error * math.sqrt(vsq / M)) ^ 2)   -- and c_v taken constant
local ORDER = { "force", "speed", "anchor", "cg", "pitch" }
local UNIT = { force = "N", speed = "m/s", anchor = "m", cg = "m", pitch = "deg" }
local tol = {}
for _, k in ipairs(ORDER) do
  tol[k] = 2 * expect[k] + 1e-6
  print(fmt("rig: %-6s rms %.4g %s, predicted %.4g (noise %.4g), tolerance %.4g", k, rms[k], UNIT[k], expect[k], noise_part[k], tol[k]))
end

if pictures then
  local function fig(file, ykey, ylabel, title)
    scree.plot{ file = file, title = title, xlabel = "drag distance (cg x advance) [m]", ylabel = ylabel, points = true,
                series = { { x = plot.d, y = plot[ykey], label = "run (truth)" }, { x = plot.d, y = plot[ykey .. "_red"], label = "virtual rig, reduced" } } }
  end
  fig("rig_roundtrip_force.png", "force", "drag force [N]", "drag force: run and virtual rig")
  fig("rig_roundtrip_pitch.png", "pitch", "pitch [deg]", "bucket pitch: run and virtual rig")
  fig("rig_roundtrip_cg.png", "z", "cg z [m]", "cg height: run and virtual rig")
end

print(fmt("result: force_rms=%.4g speed_rms=%.4g anchor_rms=%.4g cg_rms=%.4g pitch_rms=%.4g", rms.force, rms.speed, rms.anchor, rms.cg, rms.pitch))
for _, k in ipairs(ORDER) do
  assert(rms[k] <= tol[k], fmt("rig: the %s error %.4g %s exceeds its tolerance %.4g (2 x the %.4g the noise predicts)", k, rms[k], UNIT[k], tol[k], expect[k]))
  -- an error far below the noise would mean the noise never reached the reduction
  assert(rms[k] >= 0.3 * noise_part[k], fmt("rig: the %s error %.4g %s is below 0.3 x the %.4g the injected noise predicts", k, rms[k], UNIT[k], noise_part[k]))
end
