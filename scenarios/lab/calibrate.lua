-- The calibration loop of thesis chapter 5, done by the machine: one of the lab's tests is run
-- again and again, a particle property adjusted between runs, until the test measures the
-- laboratory's value within a tolerance.
--
--   build/scree run scenarios/lab/calibrate.lua --set test=density|compression|repose --set target=VALUE
--       [--set tolerance=T] [--set iterations=8] [--set start=P0] [--set size=tiny|small|full]
--       [--set method=funnel|wall] [--set mass=union|sum] [--set damping=local15] [--set seed=7]
--       (the test script's knobs named in `passed` below are passed on to every run)
--
--   test         what is measured             what is adjusted                target's default
--   density      bulk density, kg/m^3 (§5.4)  particle density, kg/m^3        800
--   compression  bulk stiffness K, N/m (§5.5) stiffness factor on kn = ks     1.5e6
--   repose       angle of repose, deg (§5.6)  particle friction               38
--
-- (the targets' defaults are placeholders: give your rig's numbers). The tolerance defaults to
-- 1 % of the target (density), 5 % (compression) or 1.5 degrees (repose). The search is a
-- bracketed secant (regula falsi, Illinois variant): from the start value (table 5.1's) and a
-- second value guessed from it (the measured value taken as proportional to the property for
-- density and stiffness, a step of 0.15 in friction), the bracket is widened until the target
-- lies between two runs, then narrowed by the secant through its ends.
--
-- Each run is an ordinary lab script started as its own process, its output in
-- <out>/calibrate_<test>/run_NN/ (its log, pictures, plot and result line); a rerun with the same
-- knobs finds each finished run there and reads it again instead of running it, so a calibration
-- that was stopped resumes where it stopped. The density runs share one poured bed (density.lua's
-- cache). The history is the series /series/calibration of out/calibrate.h5 and
-- calibrate_<test>.png (the measured value against the property, with the target); the last run's
-- picture is copied to calibrate_<test>_last.png. Ends with
--   result: achieved=... iterations=... parameter=... value=... target=... test=... converged=...
local lab = require("lab")
local args = lab.args

local test = args.choice("test", "density", { "density", "compression", "repose" })
local P = lab.size()
local S = lab.scheme(P, { stiffness = 1 })                        -- table 5.1's row, unscaled
local DEFAULTS = {
  density = { target = 800, tol = 0.01, knob = "density", key = "bulk_density", start = S.density, lo = 1, hi = 1e5, unit = "kg/m^3" },
  compression = { target = 1.5e6, tol = 0.05, knob = "stiffness", key = "K", start = P.test_stiffness, lo = 1e-4, hi = 10, unit = "N/m" },
  repose = { target = 38, tol = nil, knob = "friction", key = "angle", start = S.friction, lo = 0.02, hi = 2, unit = "deg" },
}
local T = DEFAULTS[test]
local target = args.positive("target", T.target)
local tol = args.positive("tolerance", T.tol and T.tol * target or 1.5)
local max_runs = math.floor(args.positive("iterations", 8))
local start = args.positive("start", T.start)
if test == "repose" and target >= 70 then args.bad("target", "an angle of repose is below 70 degrees") end

-- the lab scripts beside this one, the knobs passed on to every run
local here = debug.getinfo(1, "S").source:gsub("^@", ""):match("(.*/)") or "./"
local folder = scree.out .. "/calibrate_" .. test
os.execute("mkdir -p '" .. folder .. "'")
local passed = { "size", "mass", "damping", "seed", "method", "particles", "stress", "speed", "cycles", "amount", "outlet", "drop", "diameter",
                 "height" }
for _, k in ipairs({ "density", "stiffness", "friction" }) do           -- the properties not adjusted, as given
  if k ~= T.knob then passed[#passed + 1] = k end
end
local common = {}
for _, k in ipairs(passed) do
  local v = args.get(k, nil)
  if v ~= nil then common[#common + 1] = string.format("--set %s=%s", k, tostring(v)) end
end
if test == "density" then common[#common + 1] = "--set cache='" .. folder .. "'" end
local signature = table.concat(common, " ")

-- one run of the test with the property at p: read from its folder when it finished before
local runs = {}
local function measure(p)
  local k = #runs + 1
  local dir = string.format("%s/run_%02d", folder, k)
  local log = dir .. "/log.txt"
  local f = io.open(log, "r")
  local text = f and f:read("a") or nil
  if f then f:close() end
  local knobs = string.format("--set %s=%.17g %s", T.knob, p, signature)
  if not (text and text:find("knobs: " .. knobs, 1, true) and text:find("\nresult: ")) then
    os.execute("mkdir -p '" .. dir .. "'")
    local g = assert(io.open(log, "w"))
    g:write("knobs: " .. knobs .. "\n")
    g:close()
    local cmd = string.format("'%s' run '%s%s.lua' --quiet --out '%s' %s >> '%s' 2>&1", scree.exe, here, test, dir, knobs, log)
    local ok = os.execute(cmd)
    f = assert(io.open(log, "r"))
    text = f:read("a")
    f:close()
    if not ok then error(string.format("run %d (%s = %.6g) failed; its log %s ends:\n%s", k, T.knob, p, log, text:sub(-1500))) end
  else
    print(string.format("run %d: %s = %.6g read back from %s", k, T.knob, p, log))
  end
  local line = text:match("\nresult: ([^\n]*)")
  if not line then error("run " .. k .. " printed no result line (" .. log .. ")") end
  local v = tonumber(line:match(T.key .. "=([^ ]+)"))
  if not v then error("run " .. k .. ": no " .. T.key .. " in its result line: " .. line) end
  runs[k] = { p = p, v = v, dir = dir }
  print(string.format("run %d: %s = %.6g -> %s = %.6g %s (target %.6g +- %.3g)", k, T.knob, p, T.key, v, T.unit, target, tol))
  return v - target
end

-- the bracketed secant: a, b with f(a) and f(b) of opposite signs, the Illinois halving of the
-- end that stays twice
local function clamp(p) return math.max(T.lo, math.min(T.hi, p)) end
local a, fa = start, measure(start)
local b
if test == "repose" then b = clamp(a + (fa < 0 and 0.15 or -0.15))
else b = clamp(a * (target / (fa + target))) end         -- the measured value proportional to the property
local fb = math.abs(fa) <= tol and fa or measure(b)
local best = math.abs(fa) <= tol and 1 or 2
-- widen until the target lies between two runs: the secant through the last two, at least
-- doubling the step, at most five times it
while math.abs(fb) > tol and fa * fb > 0 and #runs < max_runs do
  local step = b - a
  local sec = fb ~= fa and -fb * (b - a) / (fb - fa) or step
  if sec / step < 2 then sec = 2 * step elseif sec / step > 5 then sec = 5 * step end
  a, fa = b, fb
  b = clamp(b + sec)
  fb = measure(b)
end
local side = 0
while math.abs(fb) > tol and math.abs(fa) > tol and fa * fb < 0 and #runs < max_runs do
  local p = clamp(b - fb * (b - a) / (fb - fa))
  local fp = measure(p)
  if fp * fb < 0 then
    a, fa = b, fb
    side = 0
  else
    side = side + 1
    if side >= 2 then fa = 0.5 * fa end     -- Illinois: the end that stays counts less
  end
  b, fb = p, fp
end
for k, r in ipairs(runs) do
  if math.abs(r.v - target) < math.abs(runs[best].v - target) then best = k end
end
local found = runs[best]
local converged = math.abs(found.v - target) <= tol

-- the history: a series in the run file, a plot, the last run's picture
local w = scree.world{ gravity = { 0, 0, 0 }, dt = 1 }
local hist = w:series("calibration")
local px, py = {}, {}
for k, r in ipairs(runs) do
  hist:row{ run = k, parameter = r.p, value = r.v, target = target }
  px[k], py[k] = r.p, r.v
end
local order = {}
for k in ipairs(runs) do order[k] = k end
table.sort(order, function(i, j) return runs[i].p < runs[j].p end)
local sx, sy = {}, {}
for i, k in ipairs(order) do sx[i], sy[i] = px[k], py[k] end
w:plot{ series = "calibration", x = "run", y = { "value", "target" }, file = "calibrate_" .. test .. "_runs.png",
        title = string.format("%s: %s run by run", test, T.key), xlabel = "run", ylabel = T.key .. " [" .. T.unit .. "]" }
scree.plot{ file = "calibrate_" .. test .. ".png", points = true,
            title = string.format("calibration: %s against %s (%d runs)", T.key, T.knob, #runs),
            xlabel = T.knob, ylabel = T.key .. " [" .. T.unit .. "]",
            series = { { x = sx, y = sy, label = "runs" }, { x = { sx[1], sx[#sx] }, y = { target, target }, label = "target" },
                       { x = { sx[1], sx[#sx] }, y = { target - tol, target - tol }, label = "target - tolerance" },
                       { x = { sx[1], sx[#sx] }, y = { target + tol, target + tol }, label = "target + tolerance" } } }
local pics = { density = "density_section.png", compression = "compression_sample.png",
               repose = "repose_" .. tostring(args.get("method", "funnel")) .. ".png" }
local src = io.open(runs[#runs].dir .. "/" .. pics[test], "rb")
if src then
  local dst = assert(io.open(scree.out .. "/calibrate_" .. test .. "_last.png", "wb"))
  dst:write(src:read("a"))
  dst:close()
  src:close()
end
lab.check(converged, "no %s within %d runs gave %s = %.6g +- %.3g (closest: %.6g -> %.6g)", T.knob, max_runs, T.key, target, tol, found.p, found.v)
lab.result{ { "achieved", found.v }, { "iterations", #runs }, { "parameter", T.knob }, { "value", found.p }, { "target", target }, { "test", test },
            { "tolerance", tol }, { "converged", converged }, { "size", P.name } }
