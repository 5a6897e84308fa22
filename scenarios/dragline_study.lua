-- The thesis's study matrix (chapters 7 and 8) with repeats: every case from several seeds (beds
-- poured apart), one `scree run scenarios/dragline.lua` per case and seed, each into its own
-- folder, so the matrix resumes where it stopped and can be finished over several sittings.
--
--   scree run scenarios/dragline_study.lua [--set size=small] [--set seeds=3] [--set first_seed=1]
--       [--set distance=3 | --set time=2] [--set runner=serial|parallel|slurm|list|merge|status]
--       [--set jobs=2] [--set only=GROUP] [--set matrix=thesis|check] [--set extra="--set stiffness=1"]
--       [--out study]
--
-- The seeds are first_seed, first_seed + 1, ... (seeds of them). Every case drags `distance` bucket
-- lengths of reeled-in cable (so the speeds cover the same ground), or, with --set time, that many
-- simulated seconds (the thesis's full-size runs were 2 s each; the speed group then covers
-- different distances).
--
-- The groups (thesis §7.1-7.2, §8.2-8.4), all at table 5.1's rock as scenarios/lib/rock.lua has it:
--   damping          1.44 deg, 0.2 m/s: local 0.05, local 0.15 and viscous 0.8 (PFC's "global"
--                    damping is Scree's local damping)
--   inclination      1.44, 15 and 25 deg at 0.2 m/s with viscous 0.8 (§8.4)
--   inclination_local the same with local 0.15 (§7.1)
--   speed            0.1, 0.16 and 0.2 m/s at 1.44 deg, local 0.15, over the same drag distance
-- Shared cases run once: 9 cases per seed. `matrix=check` is a two-case matrix (0.1 and 0.2 m/s,
-- one bed, a quarter of a bucket length: the cables take up the slack the bucket's settling left)
-- for trying the runners.
--
-- The runners: `status` says which beds and runs have finished and how far a stopped run got;
-- `list` writes the job lists (jobs_beds.txt, jobs_cases.txt: one shell command per
-- line) and the Slurm scripts and stops; `serial` runs the lines one after the other; `parallel`
-- runs them with GNU parallel (`--set jobs=N` at once; `--set sshlogin=host1,host2` spreads them
-- over hosts that see the same folders); `slurm` submits two job arrays (the beds, then the cases
-- after them) with sbatch; `merge` gathers what the case folders hold into study.md and the
-- plots. serial and parallel merge at the end; a finished run leaves `done` in its folder and is
-- skipped from then on, so a rerun finishes only what is missing, and a case that was stopped
-- midway (killed, out of time) goes on from its last resume checkpoint. The beds are poured
-- first, one job per bed, because cases that share a bed would otherwise pour it at the same time.
local args = require("args")                    -- scenarios/lib/args.lua: the --set knobs
local rock = require("rock")                    -- scenarios/lib/rock.lua: which schemes share a bed
local size = args.choice("size", "small", { "tiny", "small", "full" })
local only = args.get("only")
local GROUPS = { "damping", "inclination", "inclination_local", "speed" }
if only ~= nil then args.choice("only", nil, GROUPS) end
local matrix = args.choice("matrix", "thesis", { "thesis", "check" })
local runner = args.choice("runner", "serial", { "serial", "parallel", "slurm", "list", "merge", "status" })
local nseeds = args.get("seeds", 3)
if math.type(nseeds) ~= "integer" or nseeds < 1 then args.bad("seeds", "expected a whole number of seeds >= 1") end
local first_seed = args.get("first_seed", 1)
if math.type(first_seed) ~= "integer" then args.bad("first_seed", "expected a whole number (the first seed of the matrix)") end
local last_seed = first_seed + nseeds - 1
local drag_time = args.get("time")
if drag_time ~= nil then
  if args.get("distance") ~= nil then args.bad("time", "give time or distance, not both") end
  drag_time = args.positive("time")                 -- simulated seconds of drag for every case
end
local distance = args.positive("distance", matrix == "check" and 0.25 or 3)   -- bucket lengths of drag (the check: enough for the cables to pull)
local how_far = drag_time and string.format("--set time=%g", drag_time) or string.format("--set distance=%g", distance)
local jobs = args.get("jobs", 2)
if math.type(jobs) ~= "integer" or jobs < 1 then args.bad("jobs", "expected a whole number of jobs >= 1") end
local threads = args.get("threads_per_job", runner == "serial" and scree.threads or 1)
local sshlogin = args.get("sshlogin")
local extra = args.get("extra", "")
local here = scree.script_dir .. "/"

local function sh(s) return "'" .. tostring(s):gsub("'", "'\\''") .. "'" end
local CWD = (function()
  local p = io.popen("pwd")
  local d = p:read("l")
  p:close()
  return d or "."
end)()
local function abs(p)
  if p:sub(1, 1) == "/" then return p end
  return CWD .. "/" .. p
end
local ROOT = abs(scree.out)
local EXE, DRAGLINE = abs(scree.exe), abs(here .. "dragline.lua")

-- ------------------------------------------------------------------ the matrix
local function group_cases(name)
  if matrix == "check" then
    return name == "speed" and { { inclination = 1.44, speed = 0.1 }, { inclination = 1.44, speed = 0.2 } } or {}
  end
  if name == "damping" then
    return { { inclination = 1.44, speed = 0.2, damping = "local05" }, { inclination = 1.44, speed = 0.2, damping = "local15" },
             { inclination = 1.44, speed = 0.2, damping = "viscous" } }
  elseif name == "inclination" then
    return { { inclination = 1.44, speed = 0.2, damping = "viscous" }, { inclination = 15, speed = 0.2, damping = "viscous" },
             { inclination = 25, speed = 0.2, damping = "viscous" } }
  elseif name == "inclination_local" then
    return { { inclination = 1.44, speed = 0.2, damping = "local15" }, { inclination = 15, speed = 0.2, damping = "local15" },
             { inclination = 25, speed = 0.2, damping = "local15" } }
  else
    return { { inclination = 1.44, speed = 0.1, damping = "local15" }, { inclination = 1.44, speed = 0.16, damping = "local15" },
             { inclination = 1.44, speed = 0.2, damping = "local15" } }
  end
end
local LABEL = {
  damping = function(c) return c.damping end,
  inclination = function(c) return string.format("%.3g deg", c.inclination) end,
  inclination_local = function(c) return string.format("%.3g deg", c.inclination) end,
  speed = function(c) return string.format("%.3g m/s", c.speed) end,
}
local function case_name(c) return string.format("i%.4g_v%.3g_%s", c.inclination, c.speed, c.damping or "local15") end

local cases, by_name = {}, {}
for _, g in ipairs(GROUPS) do
  if not only or only == g then
    for _, c in ipairs(group_cases(g)) do
      c.damping = c.damping or "local15"
      local n = case_name(c)
      if not by_name[n] then
        by_name[n] = c
        cases[#cases + 1] = n
      end
    end
  end
end

local function dir_of(name, seed) return string.format("%s/%s_s%d", ROOT, name, seed) end
local function common(c, seed)
  return string.format("--quiet --threads %d --set size=%s --set inclination=%g --set speed=%g --set damping=%s --set seed=%d --set cache=%s %s",
                       threads, size, c.inclination, c.speed, c.damping, seed, sh(ROOT .. "/beds"), extra)
end
-- one line per bed (a scheme, an inclination and a seed): pour and settle it
local bed_lines, case_lines, seen = {}, {}, {}
local bed_dirs, case_dirs = {}, {}             -- for runner=status
for seed = first_seed, last_seed do
  for _, name in ipairs(cases) do
    local c = by_name[name]
    -- schemes with the same rock (local05 and local15) share a bed (scenarios/lib/rock.lua)
    local bed = string.format("bed_%s_i%.4g_s%d", rock.bed_scheme(c.damping), c.inclination, seed)
    if not seen[bed] then
      seen[bed] = true
      local d = ROOT .. "/beds/" .. bed
      bed_dirs[#bed_dirs + 1] = d
      -- the same distance (or time) as the cases: the bed's length (its floor's parabola, its
      -- checkpoint's name) follows the drag, so a bed poured for another would not be the cases' own
      bed_lines[#bed_lines + 1] = string.format("test -f %s || { mkdir -p %s && %s run %s %s %s --set pour_only=1 --out %s >> %s 2>&1 && touch %s; }",
                                                sh(d .. "/done"), sh(d), sh(EXE), sh(DRAGLINE), common(c, seed), how_far, sh(d), sh(d .. "/log.txt"),
                                                sh(d .. "/done"))
    end
    local d = dir_of(name, seed)
    case_dirs[#case_dirs + 1] = d
    -- a case stopped midway resumes from its last checkpoint when its line runs again (dragline.lua
    -- keeps one every 0.25 s of drag in its folder); each sitting's output is added to its log
    case_lines[#case_lines + 1] = string.format("test -f %s || { mkdir -p %s && %s run %s %s %s --out %s >> %s 2>&1 && touch %s; }",
                                                sh(d .. "/done"), sh(d), sh(EXE), sh(DRAGLINE), common(c, seed), how_far, sh(d),
                                                sh(d .. "/log.txt"), sh(d .. "/done"))
  end
end

-- runner=status: what has finished, what stopped midway (and how far it got), what has not started
if runner == "status" then
  local function exists(p) local f = io.open(p, "r"); if f then f:close() end; return f ~= nil end
  local done_beds, pouring = 0, {}
  for _, d in ipairs(bed_dirs) do
    if exists(d .. "/done") then done_beds = done_beds + 1
    else
      -- a pour stopped midway (in the tile or the bed): it goes on from its checkpoint when its line runs again
      for _, what in ipairs({ "bed", "tile" }) do
        local f = d .. "/" .. what .. "_resume.lua"
        if not exists(f) then f = f .. ".tmp" end
        if exists(f) then
          local ok, st = pcall(dofile, f)
          local n = ok and type(st) == "table" and math.tointeger(st.sittings)
          pouring[#pouring + 1] = string.format("  pouring  %s: stopped in the %s, %s so far", d:match("[^/]+$"), what,
                                                n and string.format("%d sitting(s)", n) or "its state unreadable (" .. f .. ")")
          break
        end
      end
    end
  end
  print(string.format("study: beds %d of %d poured%s", done_beds, #bed_dirs, #pouring > 0 and string.format(", %d stopped midway (they resume)", #pouring) or ""))
  for _, l in ipairs(pouring) do print(l) end
  local counts = { done = 0, stopped = 0, waiting = 0 }
  for _, d in ipairs(case_dirs) do
    local name = d:match("[^/]+$")
    if exists(d .. "/done") then
      counts.done = counts.done + 1
      print("  done     " .. name)
    elseif exists(d .. "/dragline_resume.lua") then
      counts.stopped = counts.stopped + 1
      local ok, st = pcall(dofile, d .. "/dragline_resume.lua")
      if ok and st.time then
        print(string.format("  stopped  %s: %.3f of %.3f s dragged, %d sitting(s), %.0f s of wall time so far", name, st.time - st.t0, st.t_end - st.t0,
                            st.sittings, st.wall))
      else
        print("  stopped  " .. name)
      end
    else
      counts.waiting = counts.waiting + 1
      print("  to run   " .. name .. (exists(d .. "/log.txt") and " (started, no resume checkpoint yet)" or ""))
    end
  end
  print(string.format("study: runs %d done, %d stopped midway (they resume), %d to run, of %d", counts.done, counts.stopped, counts.waiting, #case_dirs))
  return
end

local function write_lines(path, lines)
  local f = assert(io.open(path, "w"))
  for _, l in ipairs(lines) do f:write(l, "\n") end
  f:close()
end
os.execute("mkdir -p " .. sh(ROOT .. "/beds"))
local BEDS, CASES = ROOT .. "/jobs_beds.txt", ROOT .. "/jobs_cases.txt"
write_lines(BEDS, bed_lines)
write_lines(CASES, case_lines)
-- Slurm: one array task per line of a job list
for _, s in ipairs({ { "beds", BEDS, #bed_lines }, { "cases", CASES, #case_lines } }) do
  write_lines(string.format("%s/study_%s.sbatch", ROOT, s[1]), {
    "#!/bin/bash",
    string.format("#SBATCH --job-name=scree-%s", s[1]),
    string.format("#SBATCH --array=1-%d", s[3]),
    string.format("#SBATCH --cpus-per-task=%d", threads),
    string.format("#SBATCH --output=%s/slurm_%s_%%a.txt", ROOT, s[1]),
    string.format("line=$(sed -n \"${SLURM_ARRAY_TASK_ID}p\" %s)", sh(s[2])),
    "exec bash -c \"$line\"",
  })
end
print(string.format("study: %d cases x %d seeds = %d runs, %d beds; job lists %s and %s", #cases, nseeds, #case_lines, #bed_lines, BEDS, CASES))

-- ------------------------------------------------------------------ running
local function run(cmd)
  local ok, how, code = os.execute(cmd)
  return ok, how, code
end
if runner == "list" then
  print("study: run them with   parallel -j " .. jobs .. " < " .. BEDS .. " && parallel -j " .. jobs .. " < " .. CASES)
  print("study: or with Slurm   sbatch " .. ROOT .. "/study_beds.sbatch, then study_cases.sbatch after it (--dependency=afterok:ID)")
  print("study: then merge      scree run " .. here .. "dragline_study.lua --set runner=merge (with the same --set values) --out " .. scree.out)
  return
elseif runner == "serial" then
  for _, l in ipairs(bed_lines) do run(l) end
  for i, l in ipairs(case_lines) do
    print(string.format("study: run %d/%d", i, #case_lines))
    run(l)
  end
elseif runner == "parallel" then
  if not run("command -v parallel > /dev/null") then error("study: runner=parallel needs GNU parallel (apt-get install parallel)") end
  local where = sshlogin and (" --sshlogin " .. sh(sshlogin) .. " --workdir " .. sh(ROOT)) or ""
  for _, list in ipairs({ BEDS, CASES }) do
    run(string.format("parallel --will-cite -j %d%s --joblog %s < %s", jobs, where, sh(list .. ".log"), sh(list)))
  end
elseif runner == "slurm" then
  if not run("command -v sbatch > /dev/null") then error("study: runner=slurm needs Slurm's sbatch (apt-get install slurm-wlm, and a cluster)") end
  local p = io.popen("sbatch --parsable " .. sh(ROOT .. "/study_beds.sbatch"))
  local id = p:read("l")
  p:close()
  if not id or not id:match("^%d+") then error("study: sbatch did not give a job id for the beds (got " .. tostring(id) .. ")") end
  local q = io.popen(string.format("sbatch --parsable --dependency=afterok:%s %s", id:match("^%d+"), sh(ROOT .. "/study_cases.sbatch")))
  local id2 = q:read("l")
  q:close()
  print(string.format("study: submitted beds as job %s and cases as job %s; merge when they are done (runner=merge)", id, tostring(id2)))
  return
end

-- ------------------------------------------------------------------ merging
local function finished(name, seed) local f = io.open(dir_of(name, seed) .. "/done", "r"); if f then f:close() end; return f ~= nil end
local function read_csv(path)
  local f = io.open(path, "r")
  if not f then return nil end
  local head, cols = nil, {}
  for line in f:lines() do
    local v = {}
    for x in line:gmatch("[^,]+") do v[#v + 1] = x end
    if not head then
      head = v
      for _, h in ipairs(head) do cols[h] = {} end
    else
      for i, h in ipairs(head) do cols[h][#cols[h] + 1] = tonumber(v[i]) end
    end
  end
  f:close()
  return cols
end
-- a finished run's series (false when it has not finished or has none), read once for the tables and the plots
local series_of = {}
local function finished_series(name, seed)
  local key = name .. "_s" .. seed
  if series_of[key] == nil then
    local d = finished(name, seed) and read_csv(dir_of(name, seed) .. "/dragline.csv")
    series_of[key] = (d and d.lengths and #d.lengths > 0) and d or false
  end
  return series_of[key]
end
local function read_report(path)
  local f = io.open(path, "r")
  if not f then return nil end
  local r = {}
  for line in f:lines() do
    local k, v = line:match("^(%w[%w_]*) (.+)$")
    if k and not line:find(":") then r[k] = tonumber(v) or v end
  end
  f:close()
  return r
end
-- mean and sample standard deviation of what is there
local function stats(xs)
  local n, s = #xs, 0
  for _, x in ipairs(xs) do s = s + x end
  local m = n > 0 and s / n or 0 / 0
  local v = 0
  for _, x in ipairs(xs) do v = v + (x - m) ^ 2 end
  return m, n > 1 and math.sqrt(v / (n - 1)) or 0 / 0, n
end
local function pm(xs, fmt)
  local m, sd, n = stats(xs)
  if n == 0 then return "-" end
  if n == 1 then return string.format(fmt, m) end
  return string.format(fmt .. " ± " .. fmt, m, sd)
end

local METRICS = { { "fill", "fill, kg", "%.2f" }, { "peak", "peak drag, N", "%.0f" }, { "mean_drag", "mean drag, N", "%.0f" },
                  { "work", "work, J", "%.1f" }, { "work_corrected", "work less weight, J", "%.1f" }, { "cg_drop", "cg drop, mm", "%.1f", 1e3 },
                  { "lengths", "drag, bucket lengths", "%.2f" }, { "wall_per_second", "wall s per sim s", "%.0f" } }
-- fill and work less the weight at every half bucket length of drag that a finished run reached: mean ± sd
-- over the finished seeds that got there (the row of a run's series nearest the station)
local STATION = 0.5
local function along_the_drag(g, gc)
  local runs, top = {}, 0
  for _, c in ipairs(gc) do
    local name = case_name(c)
    runs[name] = {}
    for seed = first_seed, last_seed do
      local d = finished_series(name, seed)
      if d and d.mass and d.work_corrected then
        local far = 0
        for _, x in ipairs(d.lengths) do far = math.max(far, x) end
        runs[name][#runs[name] + 1] = { d = d, far = far }
        top = math.max(top, far)
      end
    end
  end
  local stations = {}
  for k = 1, math.floor(top / STATION + 1e-9) do stations[k] = k * STATION end
  if #stations == 0 then return "" end
  local lines = { string.format("\nFill, kg / work less the weight along the slope, J, at every %.3g bucket lengths of drag "
                                  .. "(mean ± sd over the finished seeds that got there; n: how many, where fewer did):\n", STATION) }
  local head, rule = { "case" }, { "---" }
  for _, x in ipairs(stations) do head[#head + 1] = string.format("%.3g", x); rule[#rule + 1] = "---" end
  lines[#lines + 1] = "| " .. table.concat(head, " | ") .. " |\n|" .. table.concat(rule, "|") .. "|"
  for _, c in ipairs(gc) do
    local name = case_name(c)
    local row = { LABEL[g](c) }
    for _, x in ipairs(stations) do
      local fill, work = {}, {}
      for _, r in ipairs(runs[name]) do
        if r.far >= x then
          local best, at = math.huge, 1
          for i, l in ipairs(r.d.lengths) do
            if math.abs(l - x) < best then best, at = math.abs(l - x), i end
          end
          fill[#fill + 1], work[#work + 1] = r.d.mass[at], r.d.work_corrected[at]
        end
      end
      local cell = #fill > 0 and (pm(fill, "%.2f") .. " / " .. pm(work, "%.0f")) or "-"
      if #fill > 0 and #fill < #runs[name] then cell = cell .. string.format(" (n %d)", #fill) end
      row[#row + 1] = cell
    end
    lines[#lines + 1] = "| " .. table.concat(row, " | ") .. " |"
  end
  return table.concat(lines, "\n")
end

local seeds_said = nseeds == 1 and string.format("seed %d", first_seed) or string.format("%d seeds (%d-%d)", nseeds, first_seed, last_seed)
local out = { string.format("# Dragline study (size %s, %s, %s of drag)\n", size, seeds_said,
                            drag_time and string.format("%.3g s", drag_time) or string.format("%.3g bucket lengths", distance)),
              "Each cell is the mean ± the sample standard deviation over the seeds that have finished (n).\n" }
local summary, pending = {}, 0
for _, name in ipairs(cases) do
  local c = by_name[name]
  local vals, classes, n = {}, {}, 0
  for _, m in ipairs(METRICS) do vals[m[1]] = {} end
  for seed = first_seed, last_seed do
    -- a run counts once it has finished (its script's checks passed): the folder's `done`
    local r = finished(name, seed) and read_report(dir_of(name, seed) .. "/dragline_report.txt")
    if r then
      n = n + 1
      for _, m in ipairs(METRICS) do
        if type(r[m[1]]) == "number" then table.insert(vals[m[1]], r[m[1]] * (m[4] or 1)) end
      end
      classes[#classes + 1] = tostring(r.class)
    else
      pending = pending + 1
    end
  end
  summary[name] = { c = c, vals = vals, classes = classes, n = n }
end
for _, g in ipairs(GROUPS) do
  local gc = group_cases(g)
  if (not only or only == g) and #gc > 0 then
    out[#out + 1] = string.format("\n## %s\n", g)
    local head, rule = { "case", "n", "classes" }, { "---", "---", "---" }
    for _, m in ipairs(METRICS) do head[#head + 1] = m[2]; rule[#rule + 1] = "---" end
    out[#out + 1] = "| " .. table.concat(head, " | ") .. " |\n|" .. table.concat(rule, "|") .. "|"
    local series = {}
    for _, c in ipairs(gc) do
      local name = case_name(c)
      local s = summary[name]
      local row = { LABEL[g](c), tostring(s.n), #s.classes > 0 and table.concat(s.classes, ", ") or "pending" }
      for _, m in ipairs(METRICS) do row[#row + 1] = pm(s.vals[m[1]], m[3]) end
      out[#out + 1] = "| " .. table.concat(row, " | ") .. " |"
      for seed = first_seed, last_seed do
        local d = finished_series(name, seed)
        if d then series[#series + 1] = { x = d.lengths, y = d, label = string.format("%s s%d", LABEL[g](c), seed) } end
      end
    end
    out[#out + 1] = along_the_drag(g, gc)
    for _, q in ipairs({ { "drag", "drag force (both cables) [N]" }, { "mass", "mass in the bucket [kg]" }, { "pitch", "pitch [deg]" },
                         { "z", "cg z [m]" }, { "work_corrected", "work less the weight along the slope [J]" } }) do
      local ss = {}
      for _, s in ipairs(series) do ss[#ss + 1] = { x = s.x, y = s.y[q[1]], label = s.label } end
      if #ss > 0 then
        scree.plot{ file = string.format("study_%s_%s.png", g, q[1]), series = ss, xlabel = "drag distance [bucket lengths]", ylabel = q[2],
                    title = string.format("dragline study: %s (size %s)", g, size) }
        out[#out + 1] = string.format("\n![%s](study_%s_%s.png)", q[1], g, q[1])
      end
    end
  end
end
local f = assert(io.open(ROOT .. "/study.md", "w"))
f:write(table.concat(out, "\n"), "\n")
f:close()
print(string.format("study: %d of %d runs finished, table in %s/study.md", #case_lines - pending, #case_lines, ROOT))
if pending > 0 and (runner == "serial" or runner == "parallel") then
  error(string.format("study: %d of %d runs did not finish; each case folder's log.txt says why (a rerun runs only those)", pending, #case_lines))
end
