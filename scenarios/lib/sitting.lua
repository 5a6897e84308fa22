-- Resume checkpoints for work that outlasts one sitting (a long pour, a long drag): the world
-- (w:checkpoint, which also keeps the neighbour list, the contact histories and when each
-- callback is next due, so the world continues bit for bit) and a Lua table of what the script
-- keeps beside it (its state), written so that a stop at any moment leaves a pair that loads
-- together. It renames and removes files, so it is not for scripts run under --sandbox.
--
--   local sitting = require("sitting")           -- scenarios/lib/sitting.lua
--   local r = sitting.new(folder .. "/bed_resume", scene)    -- bed_resume.h5 and bed_resume.lua
--   local w, st = r:load()      -- nil when there is nothing to resume; a pair saved with another
--                               -- scene is an error naming what differs
--   r:save(w, st)               -- st: numbers, strings, booleans and tables of them
--   r:remove()                  -- the work is done
--   sitting.serialize(v)        -- a Lua value as Lua source that loads back exactly
local sitting = {}

local function exists(path) local f = io.open(path, "rb"); if f then f:close() end; return f ~= nil end
sitting.exists = exists

--- A Lua value as Lua source that loads back exactly (numbers to the last bit).
function sitting.serialize(v)
  local t = type(v)
  if t == "number" then
    if math.type(v) == "integer" then return string.format("%d", v) end
    if v ~= v then return "(0/0)" elseif v == math.huge then return "(1/0)" elseif v == -math.huge then return "(-1/0)" end
    local x = string.format("%.17g", v)
    return x:find("[%.eEn]") and x or x .. ".0"
  elseif t == "boolean" then return tostring(v)
  elseif t == "string" then return string.format("%q", v)
  elseif t == "table" then
    local parts, keys = {}, {}
    for i = 1, #v do parts[i] = sitting.serialize(v[i]) end
    for k in pairs(v) do if math.type(k) ~= "integer" or k < 1 or k > #v then keys[#keys + 1] = k end end
    table.sort(keys)
    for _, k in ipairs(keys) do parts[#parts + 1] = "[" .. sitting.serialize(k) .. "]=" .. sitting.serialize(v[k]) end
    return "{" .. table.concat(parts, ",\n") .. "}"
  end
  error("sitting: cannot save a " .. t, 2)
end

local R = {}
R.__index = R

--- A resume pair at `base` (base.h5: the world, base.lua: the state), tagged with `scene`.
function sitting.new(base, scene)
  return setmetatable({ world = base .. ".h5", state = base .. ".lua", scene = scene }, R)
end

function R:exists() return exists(self.world) end

--- The saved world and state, or nil when there is none.
function R:load()
  if not exists(self.world) then return nil end
  local ok, w = pcall(scree.restore, self.world, self.scene)
  if not ok then
    error(string.format("%s\n(resuming needs the same --set values as the run that saved it; --set resume=0 starts afresh)", w), 2)
  end
  -- the state file of the same step (the newer one when the run stopped between the two writes;
  -- a .tmp cut short while it was written is the start of a save whose world never came)
  for _, f in ipairs({ self.state .. ".tmp", self.state }) do
    if exists(f) then
      local ok, st = pcall(dofile, f)
      if ok and type(st) == "table" then
        if st.step == w.step then return w, st end
      elseif f == self.state then
        error(string.format("%s: not a resume state (%s; --set resume=0 starts afresh)", f, tostring(st)), 2)
      end
    end
  end
  error(string.format("%s: no state file of step %d beside it (--set resume=0 starts afresh)", self.world, w.step), 2)
end

--- Saves the world and the state (st.step is set to the world's step).
function R:save(w, st)
  st.step = w.step
  -- the state first (as .tmp), the world (replaced whole), then the state's rename: a stop
  -- between any two leaves a state file of the checkpoint's step
  local tmp = self.state .. ".tmp"
  local f = assert(io.open(tmp, "w"))
  f:write("-- a resume state at step ", w.step, " (resumed by running the same command again)\nreturn ", sitting.serialize(st), "\n")
  f:close()
  w:checkpoint(self.world, self.scene)
  assert(os.rename(tmp, self.state))
end

--- Removes the pair (nothing left to resume).
function R:remove()
  for _, f in ipairs({ self.world, self.state, self.state .. ".tmp" }) do if exists(f) then os.remove(f) end end
end

return sitting
