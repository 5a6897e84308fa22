-- scree.rig: the data reduction of the thesis's 1:18 test rig (appendices B and C), from the two
-- loggers' raw readings to drag force, drag speed, arch-anchor position, bucket orientation and
-- cg path, as a Scree series. Shipped inside the scree binary; docs/rig.md has the equations.
--
--   local rig = require("scree.rig")
--   local F = rig.load_cell(1.2)                         -- mV/V -> N
--   local a = rig.trilaterate(p1, p2, p3, r1, r2, r3)    -- the arch anchor, a vec3
--   local s = rig.reduce(dofile("setup.lua"))            -- the whole chain
--
-- Every public function checks its arguments; a bad one is a Lua error at the caller's line
-- naming the function and the value. Option tables are checked against the schema that
-- `scree help` prints (scree.check_options).
local M = {}

local sqrt, abs, sin, cos, asin, atan, rad, deg, pi = math.sqrt, math.abs, math.sin, math.cos, math.asin, math.atan, math.rad, math.deg, math.pi
local fmt = string.format

-- ------------------------------------------------------------------ errors

-- a failure inside the module: a table, so that the public wrapper can raise it at the
-- caller's line (an error with a string came from a bug here and keeps its own position)
local function fail(f, ...) error({ rig = fmt(f, ...) }, 0) end

local function public(name, f)
  return function(...)
    local r = table.pack(pcall(f, ...))
    if r[1] then return table.unpack(r, 2, r.n) end
    local e = r[2]
    if type(e) == "table" and e.rig then
      local msg = e.rig
      if msg:sub(1, #name + 2) ~= name .. ": " then msg = name .. ": " .. msg end
      error(msg, 2)
    end
    error(e, 0)
  end
end

local function show(v)
  if type(v) == "number" then return fmt("%.6g", v) end
  if type(v) == "string" then return '"' .. v .. '"' end
  return tostring(v == nil and "nil" or type(v))
end

local function options(call, o)
  if o == nil then return {} end
  local msg = scree.check_options(call, o)
  if msg then fail("%s", msg) end
  return o
end

local function number(v, what)
  if type(v) ~= "number" or v ~= v or v == math.huge or v == -math.huge then fail("%s must be a finite number (got %s)", what, show(v)) end
  return v
end

local function positive(v, what)
  number(v, what)
  if v <= 0 then fail("%s must be > 0 (got %s)", what, show(v)) end
  return v
end

-- a list of finite numbers (at least n of them)
local function numbers(v, what, n)
  if type(v) ~= "table" then fail("%s must be a list of numbers (got %s)", what, show(v)) end
  if #v < (n or 1) then fail("%s must hold at least %d values (got %d)", what, n or 1, #v) end
  for i = 1, #v do number(v[i], fmt("%s[%d]", what, i)) end
  return v
end

-- f applied to a number, or to each value of a list (a list comes back)
local function each(v, what, f)
  if type(v) == "number" then return f(number(v, what)) end
  if type(v) ~= "table" then fail("%s must be a number or a list of numbers (got %s)", what, show(v)) end
  numbers(v, what)
  local out = {}
  for i = 1, #v do out[i] = f(v[i]) end
  return out
end

-- ------------------------------------------------------------------ vectors (plain x, y, z)

local function vec(v, what)
  local x, y, z
  if type(v) == "userdata" then
    local ok
    ok, x, y, z = pcall(function() return v.x, v.y, v.z end)
    if not ok then x = nil end
  elseif type(v) == "table" then
    if #v == 3 then x, y, z = v[1], v[2], v[3] else x, y, z = v.x, v.y, v.z end
  end
  if type(x) ~= "number" or type(y) ~= "number" or type(z) ~= "number" then
    fail("%s must be a vector {x, y, z} (got %s)", what, show(v))
  end
  number(x, what .. ".x"); number(y, what .. ".y"); number(z, what .. ".z")
  return x, y, z
end

local function vout(x, y, z) return scree.vec3(x, y, z) end

-- ------------------------------------------------------------------ C.1 drag force

local LOAD_CELL = { rated = 2e-3, capacity_kg = 100, g = 9.81 }

-- eq. C.1.1 times g: F = (f / rated) x capacity x g, f in mV/V and rated in V/V
local function load_cell(f, o)
  o = options("rig.load_cell", o)
  local rated, cap, g = o.rated or LOAD_CELL.rated, o.capacity_kg or LOAD_CELL.capacity_kg, o.g or LOAD_CELL.g
  local k = 1e-3 / rated * cap * g
  return each(f, "f", function(x) return x * k end)
end

-- ------------------------------------------------------------------ B.1.1 / C.2.1 piston speed

-- v_t = c_p (dp_t - dp_{t-1}) / (t_t - t_{t-1}); the first sample, which has no predecessor,
-- takes the second's value so that the speeds line up with the samples
local function piston_speed(t, dp, c_p)
  numbers(t, "t", 2)
  numbers(dp, "dp", 2)
  if #t ~= #dp then fail("t and dp must have the same length (got %d and %d)", #t, #dp) end
  positive(c_p, "c_p")
  local v = {}
  for i = 2, #t do
    local dt = t[i] - t[i - 1]
    if not (dt > 0) then fail("t must increase: t[%d] = %s after t[%d] = %s", i, show(t[i]), i - 1, show(t[i - 1])) end
    v[i] = c_p * (dp[i] - dp[i - 1]) / dt
  end
  v[1] = v[2]
  return v
end

-- ------------------------------------------------------------------ B.1.3-B.1.6 cable speed

-- the pulley geometry of eq. B.1.5: the tangency angles, given the shaft distance d
local function pulley_angles(d, r1, r2)
  if abs(r2 - r1) >= d then fail("d12 = %s m is too short: an open strand from r1 = %s to r2 = %s needs d12 > |r2 - r1|", show(d), show(r1), show(r2)) end
  if 2 * r1 >= d then fail("d12 = %s m is too short: a crossed strand between two r1 = %s pulleys needs d12 > 2 r1", show(d), show(r1)) end
  return asin((r2 - r1) / d), asin(2 * r1 / d)
end

local function pulley_args(call, o)
  if type(o) ~= "table" then fail("expected an option table { d12 =, pulley_width =, r1 =, r2 = } (got %s)", show(o)) end
  options(call, o)
  return o.d12, o.pulley_width, o.r1, o.r2
end

-- eq. B.1.4: the length of the cable in the pulley assembly that changes with d12
local function delta_length(d, w, r1, r2)
  local a1, a2 = pulley_angles(d, r1, r2)
  local D12 = sqrt(d * d + w * w)
  local lt1 = sqrt((d * cos(a1)) ^ 2 + w * w)
  local lt2 = d * cos(a2)
  local st1, st12, st2 = a1 * r2, (pi - a1) * r1, a2 * r1
  return 2 * d + 2 * D12 + lt1 + lt2 + st1 + st12 + 2 * st2
end

-- d(delta L)/d(d12): the cable speed per unit piston speed at one shaft distance
local function speed_factor_at(d, w, r1, r2)
  local a1, a2 = pulley_angles(d, r1, r2)
  local D12 = sqrt(d * d + w * w)
  local lt1 = sqrt((d * cos(a1)) ^ 2 + w * w)
  return 2 + 2 * d / D12 + d / lt1 - (r2 - r1) ^ 2 / (d * d * cos(a1)) + cos(a2)
end

local function pulley_length(o)
  local d, w, r1, r2 = pulley_args("rig.pulley_length", o)
  return delta_length(d, w, r1, r2)
end

-- eq. B.1.6: c_v = v_cav / v_p; over a stroke (the piston at constant speed) the mean is the
-- change of delta L over the stroke
local function cable_speed_factor(o)
  local d, w, r1, r2 = pulley_args("rig.cable_speed_factor", o)
  local stroke = o.stroke or 0
  local cv
  if stroke > 0 then cv = (delta_length(d + stroke, w, r1, r2) - delta_length(d, w, r1, r2)) / stroke
  else cv = speed_factor_at(d, w, r1, r2) end
  local lo, hi, err = math.huge, -math.huge, 0
  local n = stroke > 0 and 100 or 0
  for i = 0, n do
    local c = speed_factor_at(d + stroke * i / math.max(n, 1), w, r1, r2)
    lo, hi, err = math.min(lo, c), math.max(hi, c), math.max(err, abs(c / cv - 1))
  end
  return cv, { min = lo, max = hi, error = err, length = delta_length(d, w, r1, r2) }
end

-- eq. B.1.2: the servo's speed against its input voltage (the rig's fit), through the pulleys
local DRAG_FIT = { slope = 0.0686, intercept = 0.0115 }
local function drag_speed(V, c_v, fit)
  positive(c_v, "c_v")
  fit = options("rig.drag_speed", fit)
  local a, b = fit.slope or DRAG_FIT.slope, fit.intercept or DRAG_FIT.intercept
  return each(V, "V", function(v) return c_v * (a * v + b) end)
end

-- ------------------------------------------------------------------ C.3 arch anchor

local CABLE_SENSOR = { range = 2, full_scale = 10 }

-- eq. C.3.1: r = (rv / full scale) x range
local function cable_sensor(rv, o)
  o = options("rig.cable_sensor", o)
  local k = (o.range or CABLE_SENSOR.range) / (o.full_scale or CABLE_SENSOR.full_scale)
  return each(rv, "rv", function(v) return v * k end)
end

-- eqs. C.3.2-C.3.12 in the frame v0 (p1 -> p2), v1 (the sensors' plane normal), v2 (in the
-- plane): the circle where spheres 1 and 2 meet, then the two points on it at r3 from p3
local function trilat(P, R, side)
  local x1, y1, z1 = P[1][1], P[1][2], P[1][3]
  local ex, ey, ez = P[2][1] - x1, P[2][2] - y1, P[2][3] - z1
  local D = sqrt(ex * ex + ey * ey + ez * ez)
  if D == 0 then fail("p1 and p2 are the same point (%s, %s, %s)", show(x1), show(y1), show(z1)) end
  ex, ey, ez = ex / D, ey / D, ez / D                                   -- v0
  local qx, qy, qz = P[3][1] - x1, P[3][2] - y1, P[3][3] - z1
  -- v1 = v0 x v_t with v_t = p3 - p1 (eq. C.3.5): normal to the sensors' plane
  local nx, ny, nz = ey * qz - ez * qy, ez * qx - ex * qz, ex * qy - ey * qx
  local nn = sqrt(nx * nx + ny * ny + nz * nz)
  local qq = sqrt(qx * qx + qy * qy + qz * qz)
  if nn <= 1e-9 * math.max(qq, D) then
    fail("the sensors are in a line (p3 is %s m off the line p1-p2): they fix no point", show(nn))
  end
  nx, ny, nz = nx / nn, ny / nn, nz / nn
  local ux, uy, uz = ey * nz - ez * ny, ez * nx - ex * nz, ex * ny - ey * nx   -- v2 = v0 x v1
  local r1, r2, r3 = R[1], R[2], R[3]
  -- eq. C.3.4: the circle's centre at x along v0 and its radius r
  local x = (r1 * r1 + D * D - r2 * r2) / (2 * D)
  if r1 + r2 < D then fail("spheres 1 and 2 do not meet: r1 + r2 = %s m is %s m short of |p2 - p1| = %s m", show(r1 + r2), show(D - r1 - r2), show(D)) end
  if abs(r1 - r2) > D then fail("spheres 1 and 2 do not meet: |r1 - r2| = %s m exceeds |p2 - p1| = %s m by %s m", show(abs(r1 - r2)), show(D), show(abs(r1 - r2) - D)) end
  local r = sqrt(math.max(0, r1 * r1 - x * x))
  -- eq. C.3.8: p3 in that frame (a = 0: p3 lies in the plane v1 is normal to)
  local c = qx * ex + qy * ey + qz * ez
  local b = qx * ux + qy * uy + qz * uz
  -- eq. C.3.9 has a root when r3 lies between p3's nearest and farthest distance to the circle
  local near, far = sqrt((x - c) ^ 2 + (r - abs(b)) ^ 2), sqrt((x - c) ^ 2 + (r + abs(b)) ^ 2)
  if r3 < near - 1e-12 * far then fail("sphere 3 does not reach the circle where spheres 1 and 2 meet: r3 = %s m is %s m short", show(r3), show(near - r3)) end
  if r3 > far + 1e-12 * far then fail("sphere 3 passes beyond the circle where spheres 1 and 2 meet: r3 = %s m is %s m too long", show(r3), show(r3 - far)) end
  -- eqs. C.3.9-C.3.11 with a = 0 (u = 0): b sin(theta) = C, and r sin(theta) = r C / b is the
  -- in-plane coordinate w; r cos(theta) = +-sqrt(r^2 - w^2), the two roots either side of the plane
  local w = math.max(-r, math.min(r, (r * r + b * b + (x - c) ^ 2 - r3 * r3) / (2 * b)))
  local h = side * sqrt(math.max(0, r * r - w * w))
  -- eq. C.3.12: back to the rig's frame
  return x1 + x * ex + h * nx + w * ux, y1 + x * ey + h * ny + w * uy, z1 + x * ez + h * nz + w * uz
end

local function check_side(side)
  if side == nil then return 1 end
  if side ~= 1 and side ~= -1 then fail("side must be 1 or -1 (got %s)", show(side)) end
  return side
end

local function trilaterate(p1, p2, p3, r1, r2, r3, side)
  local P = { { vec(p1, "p1") }, { vec(p2, "p2") }, { vec(p3, "p3") } }
  local R = { positive(r1, "r1"), positive(r2, "r2"), positive(r3, "r3") }
  return vout(trilat(P, R, check_side(side)))
end

-- ------------------------------------------------------------------ C.4 orientation and sync

local ANGLES = { "pitch", "yaw", "roll" }

-- eq. C.4.1: each angle less the inclinometer's offset read with the bucket aligned (B.1.1)
local function orientation(angles, offsets)
  if type(angles) ~= "table" then fail("angles must be a table { pitch =, yaw =, roll = } (got %s)", show(angles)) end
  if type(offsets) ~= "table" then fail("offsets must be a table { pitch =, yaw =, roll = } in degrees (got %s)", show(offsets)) end
  local out = {}
  for _, k in ipairs(ANGLES) do
    if angles[k] == nil then fail("angles.%s is missing (give pitch, yaw and roll, degrees)", k) end
    local o = number(offsets[k] == nil and 0 or offsets[k], "offsets." .. k)
    out[k] = each(angles[k], "angles." .. k, function(a) return a - o end)
  end
  return out
end

-- the start spike: the first sample after the quiet lead-in that departs from the lead-in's
-- mean by more than k times its standard deviation
local function onset(s, what, quiet, k)
  if type(s) ~= "table" then fail("%s must be a signal { t = {...}, x = {...} } (got %s)", what, show(s)) end
  numbers(s.t, what .. ".t", 3)
  numbers(s.x, what .. ".x", 3)
  if #s.t ~= #s.x then fail("%s.t and %s.x must have the same length (got %d and %d)", what, what, #s.t, #s.x) end
  local t, x = s.t, s.x
  local n, sum, sq = 0, 0, 0
  while n < #t and t[n + 1] - t[1] < quiet do n = n + 1; sum = sum + x[n]; sq = sq + x[n] * x[n] end
  if n < 3 then fail("%s: the quiet lead-in (the first %s s) holds %d samples; it needs at least 3", what, show(quiet), n) end
  local mean = sum / n
  local sd = sqrt(math.max(0, sq / n - mean * mean))
  local limit = math.max(k * sd, 1e-12 * (1 + abs(mean)))
  for i = n + 1, #t do
    if abs(x[i] - mean) > limit then return i end
  end
  fail("%s: no start spike: no sample after the first %s s departs from their mean %s by more than %s x their deviation %s",
       what, show(quiet), show(mean), show(k), show(sd))
end

local function sync_impl(a, b, o)
  o = options("rig.sync", o)
  local quiet, k = o.quiet or 0.5, o.k or 8
  local ia, ib = onset(a, "a", quiet, k), onset(b, "b", quiet, k)
  return b.t[ib] - a.t[ia], { a = ia, b = ib }
end

-- ------------------------------------------------------------------ C.5 centre of gravity

-- R = Rz(yaw) Ry(pitch) Rx(roll), angles in degrees: the transpose of eq. C.5.2's matrix with
-- the sin(pitch) factors it drops restored
local function rotation_rows(pitch, yaw, roll)
  local t, p, f = rad(pitch), rad(yaw), rad(roll)
  local ct, st, cp, sp, cf, sf = cos(t), sin(t), cos(p), sin(p), cos(f), sin(f)
  return { { cp * ct, cp * st * sf - sp * cf, cp * st * cf + sp * sf },
           { sp * ct, sp * st * sf + cp * cf, sp * st * cf - cp * sf },
           { -st, ct * sf, ct * cf } }
end

local function rotation(pitch, yaw, roll)
  return rotation_rows(number(pitch, "pitch"), number(yaw, "yaw"), number(roll, "roll"))
end

-- eq. C.5.1: p_cg = p_a + R p_ac
local function cg_of(ax, ay, az, R, px, py, pz)
  return ax + R[1][1] * px + R[1][2] * py + R[1][3] * pz,
         ay + R[2][1] * px + R[2][2] * py + R[2][3] * pz,
         az + R[3][1] * px + R[3][2] * py + R[3][3] * pz
end

local function cg(anchor, pitch, yaw, roll, p_ac)
  local ax, ay, az = vec(anchor, "anchor")
  local px, py, pz = vec(p_ac, "p_ac")
  return vout(cg_of(ax, ay, az, rotation(pitch, yaw, roll), px, py, pz))
end

-- ------------------------------------------------------------------ the loggers' files

local LOGGERS = {
  { kind = "spider", columns = { "t", "f1", "f2", "dp", "rv1", "rv2", "rv3" } },
  { kind = "inclinometer", columns = { "t", "pitch", "yaw", "roll" } },
}
local RESERVED = { kind = true, n = true, file = true, columns = true }

local function trim(s) return (s:gsub("^%s+", ""):gsub("%s+$", "")) end
local function split(line)
  local v = {}
  for field in (line .. ","):gmatch("([^,]*),") do v[#v + 1] = trim(field) end
  return v
end

-- a logger's CSV: a header line of column names, then one row of numbers per sample; blank
-- lines and lines starting with # are skipped
local function read(file)
  if type(file) ~= "string" then fail("file must be a CSV file's path (got %s)", show(file)) end
  local f, err = io.open(file, "r")
  if not f then fail("cannot open %s", err) end
  local head, cols, line_no, n = nil, {}, 0, 0
  for line in f:lines() do
    line_no = line_no + 1
    line = line:gsub("\r$", "")
    if line:match("^%s*$") or line:match("^%s*#") then goto next end
    if not head then
      head = split(line)
      for i, h in ipairs(head) do
        if h == "" then f:close(); fail("%s:%d: column %d of the header has no name", file, line_no, i) end
        if RESERVED[h] then f:close(); fail("%s:%d: a column may not be named '%s'", file, line_no, h) end
        if cols[h] then f:close(); fail("%s:%d: column '%s' appears twice", file, line_no, h) end
        cols[h] = {}
      end
    else
      local v = split(line)
      if #v ~= #head then f:close(); fail("%s:%d: %d values for %d columns", file, line_no, #v, #head) end
      n = n + 1
      for i, h in ipairs(head) do
        local x = tonumber(v[i])
        if not x then f:close(); fail("%s:%d: column '%s' is not a number ('%s')", file, line_no, h, v[i]) end
        cols[h][n] = x
      end
      if cols.t and n > 1 and not (cols.t[n] > cols.t[n - 1]) then
        f:close(); fail("%s:%d: t must increase (%s after %s)", file, line_no, show(cols.t[n]), show(cols.t[n - 1]))
      end
    end
    ::next::
  end
  f:close()
  if not head then fail("%s holds no header line", file) end
  local complete, best, missing = {}, nil, nil
  for _, L in ipairs(LOGGERS) do
    local miss = {}
    for _, c in ipairs(L.columns) do if not cols[c] then miss[#miss + 1] = c end end
    if #miss == 0 then complete[#complete + 1] = L.kind
    elseif not missing or #miss < #missing then best, missing = L, miss end
  end
  if #complete == 0 then
    fail("%s is missing column%s %s of a %s log (%s); it has: %s", file, #missing > 1 and "s" or "", table.concat(missing, ", "), best.kind,
         table.concat(best.columns, ", "), table.concat(head, ", "))
  end
  if n < 2 then fail("%s holds %d rows; a log needs at least 2", file, n) end
  cols.kind = #complete == 2 and "both" or complete[1]
  cols.n, cols.file, cols.columns = n, file, head
  return cols
end

-- ------------------------------------------------------------------ the whole chain

local function interp(t, x, s, i0)
  -- x at time s in the sorted times t, from index i0 on; returns the value and the index used
  local i = i0
  while i < #t - 1 and t[i + 1] < s do i = i + 1 end
  local u = (s - t[i]) / (t[i + 1] - t[i])
  return x[i] + u * (x[i + 1] - x[i]), i
end

local function log_of(v, what, dir)
  if type(v) == "string" then
    local path = v
    if dir and v:sub(1, 1) ~= "/" then path = dir .. "/" .. v end
    return read(path)
  end
  if type(v) == "table" and v.kind then return v end
  fail("%s must be a CSV file name or a log from rig.read (got %s)", what, show(v))
end

local function reduce(S)
  if type(S) ~= "table" then fail("expected a setup table { spider =, inclinometer =, sensors =, ... } (got %s)", show(S)) end
  options("rig.reduce", S)
  local A = log_of(S.spider, "spider", S.dir)
  if A.kind == "inclinometer" then fail("spider: %s is an inclinometer log (t, pitch, yaw, roll)", A.file or "the log") end
  local B = S.inclinometer and log_of(S.inclinometer, "inclinometer", S.dir) or (A.kind == "both" and A)
  if not B then fail("inclinometer: missing (give the inclinometer's log; only a log with every column serves as both)") end
  if B.kind == "spider" then fail("inclinometer: %s is a spider log (t, f1, f2, dp, rv1-rv3)", B.file or "the log") end

  -- geometry and calibration
  if type(S.sensors) ~= "table" or #S.sensors ~= 3 then fail("sensors must list the three cable sensors' positions { p1, p2, p3 } (got %s)", show(S.sensors)) end
  local P = {}
  for i = 1, 3 do P[i] = { vec(S.sensors[i], fmt("sensors[%d]", i)) } end
  local side = check_side(S.side)
  local px, py, pz = vec(S.p_ac, "p_ac")
  local c_p = positive(S.c_p, "c_p")
  local c_v = S.c_v
  if c_v == nil then
    if S.pulleys == nil then fail("give c_v or pulleys = { d12 =, pulley_width =, r1 =, r2 =, stroke = }") end
    c_v = cable_speed_factor(S.pulleys)
  end
  positive(c_v, "c_v")
  local offsets = S.offsets or {}
  if type(offsets) ~= "table" then fail("offsets must be a table { pitch =, yaw =, roll = } in degrees (got %s)", show(offsets)) end
  local skip = S.skip or 1

  -- the loggers' lag from the start spike (C.4), or as given
  local lag, ia, ib = S.lag, nil, nil
  local so = S.sync or {}
  if type(so) ~= "table" then fail("sync must be a table { spider =, inclinometer =, quiet =, k = } (got %s)", show(so)) end
  local ca, cb = so.spider or "f1", so.inclinometer or "pitch"
  options("rig.sync", { quiet = so.quiet, k = so.k })
  for key in pairs(so) do
    if key ~= "spider" and key ~= "inclinometer" and key ~= "quiet" and key ~= "k" then
      fail("sync: unknown option '%s' (accepted: spider, inclinometer, quiet, k)", tostring(key))
    end
  end
  if not A[ca] then fail("sync.spider: the spider log has no column '%s'", ca) end
  if not B[cb] then fail("sync.inclinometer: the inclinometer log has no column '%s'", cb) end
  local quiet, k = so.quiet or 0.5, so.k or 8
  ia = onset({ t = A.t, x = A[ca] }, "spider." .. ca, quiet, k)
  if lag == nil then
    ib = onset({ t = B.t, x = B[cb] }, "inclinometer." .. cb, quiet, k)
    lag = B.t[ib] - A.t[ia]
  end
  number(lag, "lag")

  local F1, F2 = load_cell(A.f1, S.load_cell), load_cell(A.f2, S.load_cell)
  local vp = piston_speed(A.t, A.dp, c_p)
  local cs = S.cable_sensor
  local R1, R2, R3 = cable_sensor(A.rv1, cs), cable_sensor(A.rv2, cs), cable_sensor(A.rv3, cs)
  local ang = orientation({ pitch = B.pitch, yaw = B.yaw, roll = B.roll }, offsets)

  local out = { t = {}, x = {}, y = {}, z = {}, pitch = {}, yaw = {}, roll = {}, force1 = {}, force2 = {}, drag = {}, speed = {}, work = {},
                ax = {}, ay = {}, az = {} }
  local t0, jb, work = A.t[ia], 1, 0
  local first = ia + skip
  for i = first, A.n do
    local tb = A.t[i] + lag
    local slack = 1e-9 * (B.t[B.n] - B.t[1])                          -- the clocks' sums round off
    if tb < B.t[1] - slack or tb > B.t[B.n] + slack then break end        -- the inclinometer's record has ended
    local ok, ax, ay, az = pcall(trilat, P, { R1[i], R2[i], R3[i] }, side)
    if not ok then
      if type(ax) == "table" and ax.rig then fail("sample %d (t = %s s): %s", i, show(A.t[i]), ax.rig) end
      error(ax, 0)
    end
    local a = {}
    for _, name in ipairs(ANGLES) do a[name], jb = interp(B.t, ang[name], tb, jb) end
    local x, y, z = cg_of(ax, ay, az, rotation_rows(a.pitch, a.yaw, a.roll), px, py, pz)
    local n = #out.t + 1
    local speed = c_v * vp[i]
    if n > 1 then work = work + 0.5 * ((F1[i] + F2[i]) * speed + out.drag[n - 1] * out.speed[n - 1]) * (A.t[i] - A.t[i - 1]) end
    local row = { t = A.t[i] - t0, x = x, y = y, z = z, pitch = a.pitch, yaw = a.yaw, roll = a.roll, force1 = F1[i], force2 = F2[i],
                  drag = F1[i] + F2[i], speed = speed, work = work, ax = ax, ay = ay, az = az }
    for key, v in pairs(row) do out[key][n] = v end
    if S.log then S.log:row(row) end
  end
  if #out.t == 0 then fail("no sample after the start spike is covered by both loggers (lag %s s)", show(lag)) end
  return out, { lag = lag, c_v = c_v, spike = ia, start = t0, rows = #out.t }
end

-- ------------------------------------------------------------------ the module

M.load_cell = public("rig.load_cell", load_cell)
M.piston_speed = public("rig.piston_speed", piston_speed)
M.pulley_length = public("rig.pulley_length", pulley_length)
M.cable_speed_factor = public("rig.cable_speed_factor", cable_speed_factor)
M.drag_speed = public("rig.drag_speed", drag_speed)
M.cable_sensor = public("rig.cable_sensor", cable_sensor)
M.trilaterate = public("rig.trilaterate", trilaterate)
M.orientation = public("rig.orientation", orientation)
M.sync = public("rig.sync", sync_impl)
M.rotation = public("rig.rotation", rotation)
M.cg = public("rig.cg", cg)
M.read = public("rig.read", read)
M.reduce = public("rig.reduce", reduce)
return M
