-- The --set knobs of a scenario: `scree run script.lua --set name=value` puts the value in
-- scree.args.name, typed (a number, true or false, or else a string). These helpers read one knob
-- with its default and check it; a bad value stops the script with an error at the line that read
-- it, naming the knob and what it takes:
--
--   script.lua:12: --set planar=maybe: expected a yes/no value (1, 0, true, false, yes, no, on, off)
--
--   local args = require("args")          -- scenarios/lib/args.lua
--   local small  = args.flag("small", false)          -- 1/0, true/false, yes/no, on/off
--   local size   = args.choice("size", "small", { "tiny", "small", "full" })
--   local speed  = args.positive("speed", 0.2)        -- a number > 0
--   local seed   = args.number("seed", 7)             -- any number
--   local cache  = args.get("cache", scree.out)       -- as given, unchecked
--   if speed > 1 then args.bad("speed", "the drag speed must be in (0, 1] m/s") end
local args = {}

local given = (scree and scree.args) or {}

-- "--set name=value: msg", raised at `level` (the line of the script that read the knob).
local function fail(name, msg, level)
  error(string.format("--set %s=%s: %s", name, tostring(given[name]), msg), level + 1)
end

--- The value of knob `name` as given, or `default` when it was not set.
function args.get(name, default)
  local v = given[name]
  if v == nil then return default end
  return v
end

--- Every knob given, as a new table { name = value } (a run's record of how it was made).
function args.all()
  local t = {}
  for k, v in pairs(given) do t[k] = v end
  return t
end

--- Stop the script with "--set name=value: msg" at the line that calls this.
function args.bad(name, msg)
  fail(name, msg, 2)
end

local TRUE = { [1] = true, [true] = true, ["1"] = true, ["true"] = true, yes = true, on = true }
local FALSE = { [0] = true, [false] = true, ["0"] = true, ["false"] = true, no = true, off = true }

--- A yes/no knob as a boolean: 1, true, yes, on (any case) are true; 0, false, no, off are false.
--- `default` may be a boolean or 1/0.
function args.flag(name, default)
  local v = args.get(name, default)
  if type(v) == "string" then v = v:lower() end
  if TRUE[v] then return true end
  if FALSE[v] then return false end
  fail(name, "expected a yes/no value (1, 0, true, false, yes, no, on, off)", 2)
end

--- A number knob (nil when neither set nor defaulted).
function args.number(name, default)
  local v = args.get(name, default)
  if v ~= nil and type(v) ~= "number" then fail(name, "expected a number", 2) end
  return v
end

--- A number knob that must be > 0.
function args.positive(name, default)
  local v = args.get(name, default)
  if type(v) ~= "number" or v <= 0 then fail(name, "expected a number > 0", 2) end
  return v
end

--- A knob that must be one of `choices` (strings or numbers).
function args.choice(name, default, choices)
  local v = args.get(name, default)
  for _, c in ipairs(choices) do
    if v == c then return v end
  end
  local names = {}
  for i, c in ipairs(choices) do names[i] = tostring(c) end
  fail(name, "expected one of " .. table.concat(names, ", "), 2)
end

return args
