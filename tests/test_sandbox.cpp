// scree run --sandbox: what it refuses (naming the script line) and what it still allows; the
// limits that stop a run cleanly (--time-limit, --memory-limit, --max-balls) with and without
// it; signals and os.exit closing the run file; the debug library and binary chunks off by
// default. Every script runs under `timeout`, so that a limit that fails to stop a run fails
// the test instead of stalling the suite.
#include <catch2/catch.hpp>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>

#include "engine/io/h5file.hpp"
#include "host.hpp"

namespace fs = std::filesystem;

namespace {

using Result = scree::test::CmdResult;
using scree::test::run_cmd;

// A folder per test: <tmp>/scree_sandbox_<pid>/<name>/ holding script.lua, its out/ folder, and
// a sibling folder outside/ that a sandboxed script must not reach.
struct Case {
  fs::path root, dir;
  explicit Case(const std::string& name) {
    root = fs::temp_directory_path() / ("scree_sandbox_" + std::to_string(::getpid())) / name;
    fs::remove_all(root);
    dir = root / "student";
    fs::create_directories(dir);
    fs::create_directories(root / "outside");
  }
  Result run(const std::string& script, const std::string& opts, const std::string& env = "timeout 60") const {
    std::ofstream(dir / "script.lua") << script;
    return run_cmd("cd " + dir.string() + " && " + env + " " + SCREE_BINARY + " run script.lua --quiet --out out " + opts);
  }
  std::string h5() const { return (dir / "out" / "script.h5").string(); }
};

// a one-triangle ASCII STL
void write_stl(const fs::path& p) {
  std::ofstream(p)
      << "solid t\n facet normal 0 0 1\n  outer loop\n   vertex 0 0 0\n   vertex 1 0 0\n   vertex 0 1 0\n  endloop\n endfacet\nendsolid t\n";
}

const char* kWorld =
    "local w = scree.world{ dt = 1e-4, gravity = {0, 0, 0} }\n"                           // 1: no gravity, so a ball in a long run stays put
    "local m = w:material{ name = 'rock', density = 2650, kn = 1e5, friction = 0.5 }\n";  // 2

}  // namespace

// ---------------------------------------------------------------- refused calls

TEST_CASE("the sandbox refuses the shell, file changes, exits, C code and the debug library, naming the line", "[sandbox]") {
  Case c("refused");
  const std::pair<const char*, const char*> calls[] = {
      {"os.execute('touch ../outside/pwned')", "os.execute is not available in the sandbox"},
      {"os.remove('script.lua')", "os.remove is not available in the sandbox"},
      {"os.rename('script.lua', 'x.lua')", "os.rename is not available in the sandbox"},
      {"os.exit(0)", "os.exit is not available in the sandbox"},
      {"os.getenv('HOME')", "os.getenv is not available in the sandbox"},
      {"io.popen('ls')", "io.popen is not available in the sandbox"},
      {"io.output('../outside/x.txt')", "io.output is not available in the sandbox"},
      {"package.loadlib('libc.so.6', 'system')", "package.loadlib is not available in the sandbox"},
      {"debug.getinfo(1)", "debug.getinfo is not available in the sandbox"},
      {"debug.setmetatable(1, {})", "debug.setmetatable is not available in the sandbox"},
      {"io.open('/etc/passwd')", "io.open: '/etc/passwd' is outside the folders the sandbox reads"},
      {"io.open('../outside/x.txt', 'w')", "is outside the output folder"},
      {"io.open('notes.txt', 'w')", "is outside the output folder"},
      {"dofile('/etc/passwd')", "dofile: '/etc/passwd' is outside"},
      {"loadfile('../outside/x.lua')", "loadfile: '../outside/x.lua' is outside"},
  };
  for (const auto& [call, expect] : calls) {
    INFO(call);
    const Result r = c.run(std::string("local x = 1\n") + call + "\n", "--sandbox");
    INFO(r.out);
    CHECK(r.code == 1);
    CHECK(r.out.find("script.lua:2: ") != std::string::npos);
    CHECK(r.out.find(expect) != std::string::npos);
  }
  CHECK_FALSE(fs::exists(c.root / "outside" / "pwned"));
  CHECK(fs::exists(c.dir / "script.lua"));
  // C modules are not searched at all
  const Result r =
      c.run("assert(package.cpath == '')\nassert(#package.searchers == 2)\nlocal ok, e = pcall(require, 'lfs')\nassert(not ok)\nprint('ok')\n",
            "--sandbox");
  INFO(r.out);
  CHECK(r.code == 0);
}

TEST_CASE("the engine's readers read only inside the sandbox's folders; its writers write only under --out", "[sandbox]") {
  Case c("files");
  write_stl(c.dir / "floor.stl");
  write_stl(c.root / "outside" / "secret.stl");
  fs::create_symlink(c.root / "outside" / "secret.stl", c.dir / "link.stl");
  const std::string head = kWorld;
  // allowed: a mesh beside the script, a snapshot and a checkpoint under --out, reading back
  {
    const Result r = c.run(head +
                               "w:mesh{ file = 'floor.stl', material = m }\n"
                               "w:ball{ pos = {0.2, 0.2, 0.05}, radius = 0.01, material = m }\n"
                               "local s = w:series('z')\n"
                               "s:row{ t = 0, z = 1 }\n"
                               "w:snapshot{ file = 'pic.png', width = 64, height = 64 }\n"
                               "w:checkpoint('c.h5')\n"
                               "local w2 = scree.restore('c.h5')\n"
                               "local f = assert(io.open('out/notes.txt', 'w')); f:write('hi'); f:close()\n"
                               "for l in io.lines('floor.stl') do break end\n"
                               "print('ok', #w2:balls())\n",
                           "--sandbox");
    INFO(r.out);
    CHECK(r.code == 0);
    CHECK(r.out.find("ok\t1") != std::string::npos);
    CHECK(fs::exists(c.dir / "out" / "pic.png"));
    CHECK(fs::exists(c.dir / "out" / "notes.txt"));
  }
  const std::pair<std::string, std::string> refused[] = {
      {"w:mesh{ file = '" + (c.root / "outside" / "secret.stl").string() + "', material = m }", "mesh: file: '"},
      {"w:mesh{ file = 'link.stl', material = m }", "link.stl' is outside the folders the sandbox reads"},
      {"w:mesh{ file = '../outside/secret.stl', material = m }", "is outside the folders the sandbox reads"},
      {"w:snapshot{ file = '../../outside/pic.png', width = 64, height = 64 }", "output file: '"},
      {"w:checkpoint('" + (c.root / "outside" / "c.h5").string() + "')", "checkpoint: '"},
      {"scree.restore('" + (c.root / "outside" / "c.h5").string() + "')", "restore: '"},
      {"scree.read_series('/etc/hostname', 'x')", "read_series: '/etc/hostname' is outside"},
  };
  for (const auto& [call, expect] : refused) {
    INFO(call);
    const Result r = c.run(head + call + "\n", "--sandbox");
    INFO(r.out);
    CHECK(r.code == 1);
    CHECK(r.out.find("script.lua:3: ") != std::string::npos);
    CHECK(r.out.find(expect) != std::string::npos);
  }
  CHECK_FALSE(fs::exists(c.root / "outside" / "pic.png"));
  CHECK_FALSE(fs::exists(c.root / "outside" / "c.h5"));
  // without --sandbox the same mesh outside the script's folder loads
  const Result r = c.run(head + "w:mesh{ file = '../outside/secret.stl', material = m }\nprint('loaded')\n", "");
  INFO(r.out);
  CHECK(r.code == 0);
}

TEST_CASE("the sandbox keeps the pure Lua libraries, require of Lua files beside the script and scree.rig", "[sandbox]") {
  Case c("allowed");
  std::ofstream(c.dir / "helper.lua") << "return { twice = function(x) return 2 * x end }\n";
  const Result r = c.run(
      "local h = require('helper')\n"
      "local rig = require('scree.rig')\n"
      "assert(h.twice(21) == 42)\n"
      "assert(type(rig.trilaterate) == 'function')\n"
      "assert(string.format('%05.1f', math.pi) == '003.1')\n"
      "assert(table.concat({1, 2}, ',') == '1,2' and utf8.char(72) == 'H')\n"
      "assert(coroutine.wrap(function() coroutine.yield(7) end)() == 7)\n"
      "assert(type(os.clock()) == 'number' and type(os.time()) == 'number')\n"
      "assert(load('return 1 + 1')() == 2)\n"
      "io.write('written\\n')\n",
      "--sandbox");
  INFO(r.out);
  CHECK(r.code == 0);
  CHECK(r.out.find("written") != std::string::npos);
}

// ---------------------------------------------------------------- host hardening (every run)

TEST_CASE("binary chunks and the debug library's writers are off unless --allow-debug", "[sandbox]") {
  Case c("debug");
  {
    const Result r = c.run("local f = string.dump(function() return 1 end)\nassert(load(f))\n", "");
    INFO(r.out);
    CHECK(r.code == 1);
    CHECK(r.out.find("script.lua:2: ") != std::string::npos);
    CHECK(r.out.find("attempt to load a binary chunk") != std::string::npos);
  }
  {
    const Result r = c.run("local f = string.dump(function() return 1 end)\nload(f, 'x', 'b')\n", "");
    INFO(r.out);
    CHECK(r.code == 1);
    CHECK(r.out.find("script.lua:2: load: binary chunks") != std::string::npos);
  }
  {
    // what a script may read stays: getinfo and traceback
    const Result r = c.run(std::string(kWorld) + "local b = w:ball{ pos = {0, 0, 0}, radius = 0.01, material = m }\n" +
                               "assert(debug.getinfo(1, 'l').currentline == 4)\n"
                               "assert(type(debug.traceback()) == 'string')\n"
                               "assert(getmetatable(b) == 'scree.Ball')\n"
                               "debug.setmetatable(b, nil)\n",
                           "");
    INFO(r.out);
    CHECK(r.code == 1);
    CHECK(r.out.find("script.lua:7: debug.setmetatable is off") != std::string::npos);
  }
  {
    const Result r =
        c.run("local f = string.dump(function() return 5 end)\nassert(load(f)() == 5)\nassert(debug.getregistry())\nprint('ok')\n", "--allow-debug");
    INFO(r.out);
    CHECK(r.code == 0);
  }
  const Result r = c.run("print(1)\n", "--sandbox --allow-debug");
  CHECK(r.code == 2);
  CHECK(r.out.find("--allow-debug cannot be combined with --sandbox") != std::string::npos);
}

// ---------------------------------------------------------------- limits

TEST_CASE("--time-limit stops an endless loop, even one that catches errors, keeping the rows", "[sandbox]") {
  Case c("time");
  const std::string head = std::string(kWorld) + "local s = w:series('rows')\nfor i = 1, 5 do s:row{ i = i } end\n";
  for (const char* loop : {"while true do end\n", "while true do pcall(function() while true do end end) end\n"}) {
    INFO(loop);
    const auto t0 = std::chrono::steady_clock::now();
    // the option before the script's name, as any option may stand
    std::ofstream(c.dir / "script.lua") << head + loop;
    const Result r =
        run_cmd("cd " + c.dir.string() + " && timeout 30 " + SCREE_BINARY + " run --time-limit 1 script.lua --quiet --out out --sandbox");
    const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    INFO(r.out);
    CHECK(r.code == 3);
    CHECK(el < 10);
    CHECK(r.out.find("script.lua:5: stopped: the time limit of 1 s is reached (--time-limit") != std::string::npos);
    CHECK(r.out.find("holds everything written before the stop") != std::string::npos);
    CHECK(scree::io::read_series(c.h5(), "rows").values.at(0).size() == 5);
  }
  // inside w:run: stopped between steps, naming the step
  const Result r = c.run(head + "w:ball{ pos = {0, 0, 0}, radius = 0.01, material = m }\nw:run{ steps = 1000000000 }\n", "--time-limit 1");
  INFO(r.out);
  CHECK(r.code == 3);
  CHECK(r.out.find("script.lua:6: stopped: the time limit of 1 s is reached") != std::string::npos);
  CHECK(r.out.find(" at step ") != std::string::npos);
  CHECK(scree::io::read_series(c.h5(), "rows").values.at(0).size() == 5);
}

TEST_CASE("--max-balls and --memory-limit stop a run cleanly, naming the limit", "[sandbox]") {
  Case c("balls");
  const std::string head = std::string(kWorld) + "local s = w:series('rows')\ns:row{ i = 1 }\n";
  {
    const Result r = c.run(head + "for i = 1, 20 do w:ball{ pos = {i, 0, 0}, radius = 0.01, material = m } end\n", "--max-balls 10");
    INFO(r.out);
    CHECK(r.code == 3);
    CHECK(r.out.find("script.lua:5: stopped: the limit of 10 balls is reached (--max-balls)") != std::string::npos);
    CHECK(scree::io::read_series(c.h5(), "rows").values.at(0).size() == 1);
  }
  {
    // caught by pcall, the limit still ends the run
    const Result r = c.run(head + "for i = 1, 20 do pcall(w.ball, w, { pos = {i, 0, 0}, radius = 0.01, material = m }) end\nprint('survived')\n",
                           "--max-balls 10 --sandbox");
    INFO(r.out);
    CHECK(r.code == 3);
    CHECK(r.out.find("survived") == std::string::npos);
  }
  for (const char* grow : {"local t = {}\nfor i = 1, 1e9 do t[i] = i end\n", "local x = string.rep('x', 1 << 30)\n"}) {
    INFO(grow);
    const Result r = c.run(head + grow, "--memory-limit 300");
    INFO(r.out);
    CHECK(r.code == 3);
    CHECK(r.out.find("stopped: the memory limit of 300 MB is reached (--memory-limit") != std::string::npos);
    CHECK(scree::io::read_series(c.h5(), "rows").values.at(0).size() == 1);
  }
  const std::pair<const char*, const char*> bad[] = {{"--time-limit 0", "--time-limit must be a number > 0"},
                                                     {"--time-limit soon", "(seconds; got 'soon')"},
                                                     {"--memory-limit -5", "--memory-limit must be a number > 0 (MB; got '-5')"},
                                                     {"--max-balls 0", "--max-balls must be an integer from 1 to"},
                                                     {"--max-balls 1e3", "(got '1e3')"}};
  for (const auto& [opt, expect] : bad) {
    INFO(opt);
    const Result r = c.run("print(1)\n", opt);
    CHECK(r.code == 2);
    CHECK(r.out.find(expect) != std::string::npos);
  }
}

// ---------------------------------------------------------------- every row kept

TEST_CASE("SIGINT, SIGTERM and os.exit close the run file; a kill loses no row older than the flush budget", "[robustness]") {
  Case c("signals");
  const std::string head = std::string(kWorld) + "local s = w:series('rows')\nfor i = 1, 5 do s:row{ i = i } end\n";
  for (const auto& [sig, code, name] : {std::tuple{"INT", 130, "SIGINT"}, std::tuple{"TERM", 143, "SIGTERM"}}) {
    INFO(name);
    std::ofstream(c.dir / "script.lua") << head + "w:ball{ pos = {0, 0, 0}, radius = 0.01, material = m }\nw:run{ steps = 1000000000 }\n";
    const Result r = run_cmd("cd " + c.dir.string() + " && (" + SCREE_BINARY + " run script.lua --quiet --out out & p=$!; sleep 1.5; kill -" + sig +
                             " $p; wait $p; echo rc=$?)");
    INFO(r.out);
    CHECK(r.out.find("rc=" + std::to_string(code)) != std::string::npos);
    CHECK(r.out.find(std::string("stopped: stopped by signal ") + name + " at step ") != std::string::npos);
    CHECK(scree::io::read_series(c.h5(), "rows").values.at(0).size() == 5);
  }
  {
    // os.exit with rows still buffered
    const Result r = c.run(head + "os.exit(7)\n", "");
    CHECK(r.code == 7);
    CHECK(scree::io::read_series(c.h5(), "rows").values.at(0).size() == 5);
  }
  {
    // SIGKILL 3.5 s into a long callback: the rows logged before it reached the disk on the 2 s budget
    std::ofstream(c.dir / "script.lua") << head + "local t = os.clock()\nwhile os.clock() < t + 30 do end\n";
    const Result r = run_cmd("cd " + c.dir.string() + " && (" + SCREE_BINARY +
                             " run script.lua --quiet --out out & p=$!; sleep 3.5; kill -KILL $p; wait $p; echo rc=$?)");
    INFO(r.out);
    CHECK(r.out.find("rc=137") != std::string::npos);
    CHECK(scree::io::read_series(c.h5(), "rows").values.at(0).size() == 5);
  }
}
