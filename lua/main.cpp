// The `scree` command: run a Lua scenario, or print help generated from the schema.
#include <omp.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>

#include "engine/core/error.hpp"
#include "engine/io/h5file.hpp"
#include "lua/binding.hpp"
#include "lua/guards.hpp"
#include "lua/sandbox.hpp"
#include "lua/schema.hpp"
#include "render/draw.hpp"
#include "render/scene.hpp"

namespace {

constexpr int kMaxThreads = 1024;                     // --threads
constexpr long long kMinSize = 16, kMaxSize = 16384;  // --size, as w:snapshot's width and height
constexpr long long kMaxBalls = 1000000000000LL;      // --max-balls

int usage(FILE* f) {
  std::fputs(
      "usage: scree run script.lua [--threads N] [--out DIR] [--set name=value ...] [--quiet] [--loose-globals]\n"
      "                    [--sandbox] [--time-limit SECONDS] [--memory-limit MB] [--max-balls N] [--allow-debug]\n"
      "       scree repl [--threads N] [--out DIR] [--set name=value ...]   an interactive Lua prompt with the API loaded\n"
      "                    (also plain `scree` on a terminal)\n"
      "       scree render run.h5 [--frame K] [--out file.png] [--camera iso] [--color speed] [--colormap viridis]\n"
      "                    [--size 1280x720]   draw a saved frame (default: the last) without rerunning\n"
      "       scree advise [--error 0.05]   the cheapest knob settings the measured trade-off table says stay within an error\n"
      "       scree help [topic]        documentation of every call (scree help --markdown: the API reference)\n"
      "       scree --version\n",
      f);
  return f == stderr ? 2 : 0;
}

// an option's whole value as an integer in [lo, hi], or nullopt: digits and nothing else, and a
// value past the range is refused, not wrapped
std::optional<long long> parse_int(const std::string& v, long long lo, long long hi) {
  if (v.empty() || !std::all_of(v.begin(), v.end(), [](char c) { return c >= '0' && c <= '9'; })) return std::nullopt;
  errno = 0;
  char* end = nullptr;
  const long long n = std::strtoll(v.c_str(), &end, 10);
  if (errno == ERANGE || !end || *end || n < lo || n > hi) return std::nullopt;
  return n;
}

// an option's whole value as a finite number > 0, or nullopt
std::optional<double> parse_positive(const std::string& v) {
  char* end = nullptr;
  errno = 0;
  const double d = std::strtod(v.c_str(), &end);
  if (v.empty() || errno == ERANGE || !end || *end || !std::isfinite(d) || !(d > 0)) return std::nullopt;
  return d;
}

// appends a traceback to errors that carry no location (runtime errors in scripts do)
int msghandler(lua_State* L) {
  const char* msg = lua_tostring(L, 1);
  if (!msg) msg = lua_pushfstring(L, "(error object is a %s value)", luaL_typename(L, 1));
  lua_pushstring(L, msg);
  return 1;
}

// The options of `scree run` and `scree repl`, from argv[first] on; a script name only where
// `script` is set. Returns -1 when they are good, else the exit status.
struct RunOptions {
  int threads = 0;
  bool loose = false;
};

int parse_run_options(int argc, char** argv, int first, bool script, scree::lua::RunContext& ctx, RunOptions& o) {
  for (int i = first; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&](const char* what) -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "scree: %s needs a value\n", what);
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--threads") {
      const std::string v = next("--threads");
      const auto n = parse_int(v, 1, kMaxThreads);
      if (!n) {
        std::fprintf(stderr, "scree: --threads must be an integer from 1 to %d (got '%s')\n", kMaxThreads, v.c_str());
        return 2;
      }
      o.threads = static_cast<int>(*n);
    } else if (a == "--out") {
      ctx.out_dir = next("--out");
    } else if (a == "--set") {
      const std::string kv = next("--set");
      const auto eq = kv.find('=');
      if (eq == std::string::npos || eq == 0) {
        std::fprintf(stderr, "scree: --set expects name=value (got '%s')\n", kv.c_str());
        return 2;
      }
      ctx.args.emplace_back(kv.substr(0, eq), kv.substr(eq + 1));
    } else if (a == "--quiet") {
      ctx.quiet = true;
    } else if (a == "--loose-globals") {
      o.loose = true;
    } else if (a == "--sandbox") {
      ctx.sandbox = true;
    } else if (a == "--allow-debug") {
      ctx.allow_debug = true;
    } else if (a == "--time-limit" || a == "--memory-limit") {
      const std::string v = next(a.c_str());
      const auto d = parse_positive(v);
      if (!d) {
        std::fprintf(stderr, "scree: %s must be a number > 0 (%s; got '%s')\n", a.c_str(), a == "--time-limit" ? "seconds" : "MB", v.c_str());
        return 2;
      }
      (a == "--time-limit" ? ctx.limits.time_s : ctx.limits.memory_mb) = *d;
    } else if (a == "--max-balls") {
      const std::string v = next("--max-balls");
      const auto n = parse_int(v, 1, kMaxBalls);
      if (!n) {
        std::fprintf(stderr, "scree: --max-balls must be an integer from 1 to %lld (got '%s')\n", kMaxBalls, v.c_str());
        return 2;
      }
      ctx.limits.max_balls = *n;
    } else if (script && ctx.script_path.empty() && a.rfind("--", 0) != 0) {
      ctx.script_path = a;
    } else {
      std::fprintf(stderr, "scree: unknown option '%s'\n", a.c_str());
      return usage(stderr);
    }
  }
  if (ctx.sandbox && ctx.allow_debug) {
    std::fprintf(stderr, "scree: --allow-debug cannot be combined with --sandbox (the debug library can corrupt the host)\n");
    return 2;
  }
  if (o.threads > 0) omp_set_num_threads(o.threads);
  ctx.progress_tty = isatty(2) != 0;
  return -1;
}

// A Lua state with the standard libraries (text chunks only, debug restricted, unless
// --allow-debug) and scree, require() searching the script's folders, the guards (limits,
// signals where `signals`, os.exit closing the run file), the sandbox if asked, and strict
// globals unless asked otherwise
lua_State* open_lua(scree::lua::RunContext& ctx, bool strict, bool signals) {
  lua_State* L = luaL_newstate();
  scree::lua::open_libraries(L, ctx);
  scree::lua::open_scree(L, &ctx);
  {
    // require() finds modules beside the script, in its lib/ folder and in the lib/ folder one
    // level up (scenarios/tutorial/x.lua finds scenarios/lib/args.lua) before Lua's defaults
    std::string dir = std::filesystem::path(ctx.script_path).parent_path().string();
    if (dir.empty()) dir = ".";
    lua_getglobal(L, "package");
    lua_getfield(L, -1, "path");
    const std::string path = dir + "/?.lua;" + dir + "/lib/?.lua;" + dir + "/../lib/?.lua;" + (lua_tostring(L, -1) ? lua_tostring(L, -1) : "");
    lua_pop(L, 1);
    lua_pushstring(L, path.c_str());
    lua_setfield(L, -2, "path");
    lua_pop(L, 1);
  }
  scree::lua::install_guards(L, ctx, signals);
  if (ctx.sandbox) scree::lua::apply_sandbox(L, ctx);
  // last, so that only the script's own globals are checked
  scree::lua::set_strict_globals(L, strict);
  return L;
}

// Close the run file before Lua (the worlds) goes, so that everything written so far stays
// readable; then the state. Returns rc, or 1 when the file could not be flushed.
int close_lua(lua_State* L, scree::lua::RunContext& ctx, int rc) {
  try {
    if (ctx.h5) ctx.h5->flush();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "scree: %s\n", e.what());
    rc = 1;
  }
  lua_close(L);
  ctx.h5.reset();
  return rc;
}

int run(int argc, char** argv) {
  scree::lua::RunContext ctx;
  RunOptions o;
  if (const int rc = parse_run_options(argc, argv, 2, true, ctx, o); rc >= 0) return rc;
  if (ctx.script_path.empty()) return usage(stderr);
  std::error_code ec;
  if (std::filesystem::is_directory(ctx.script_path, ec)) {
    std::fprintf(stderr, "scree: '%s' is a directory, not a script\n", ctx.script_path.c_str());
    return 1;
  }
  std::ifstream in(ctx.script_path, std::ios::binary);
  if (!in) {
    std::fprintf(stderr, "scree: cannot open script '%s'\n", ctx.script_path.c_str());
    return 1;
  }
  std::stringstream ss;
  ss << in.rdbuf();
  ctx.script_text = ss.str();

  lua_State* L = open_lua(ctx, !o.loose, true);
  int rc = 0;
  lua_pushcfunction(L, msghandler);
  const int base = lua_gettop(L);
  if (luaL_loadbufferx(L, ctx.script_text.data(), ctx.script_text.size(), ("@" + ctx.script_path).c_str(), "t") != LUA_OK ||
      lua_pcall(L, 0, 0, base) != LUA_OK) {
    const char* msg = lua_tostring(L, -1);
    std::fprintf(stderr, "%s\n", msg ? msg : "(error)");
    rc = 1;
    // an error that a guard caused (Lua's capped memory ran out): say which limit
    if (const std::string why = scree::lua::guard_message(ctx); !why.empty()) {
      std::fprintf(stderr, "scree: stopped: %s\n", why.c_str());
      rc = ctx.stop_code;
    }
  }
  return close_lua(L, ctx, rc);
}

// Whether a chunk failed to compile only because it is not finished yet (lua.c's test: the
// message ends at <eof>), so the prompt reads another line
bool incomplete(lua_State* L, int status) {
  if (status != LUA_ERRSYNTAX) return false;
  std::size_t n = 0;
  const char* msg = lua_tolstring(L, -1, &n);
  constexpr std::string_view mark = "<eof>";
  return msg && n >= mark.size() && std::string_view(msg + n - mark.size()) == mark;
}

// Compile a chunk typed at the prompt: as an expression first (`return chunk`, so that `w.dt`
// prints its value), else as statements. Leaves the function or the error message on the stack.
int load_line(lua_State* L, const std::string& chunk) {
  const std::string ret = "return " + chunk + ";";
  if (luaL_loadbufferx(L, ret.data(), ret.size(), "=stdin", "t") == LUA_OK) return LUA_OK;
  lua_pop(L, 1);
  return luaL_loadbufferx(L, chunk.data(), chunk.size(), "=stdin", "t");
}

// scree repl: an interactive Lua prompt with the API loaded. Each line (or each group of lines
// that completes a statement) runs at once; the values of an expression are printed as print()
// would; an error is shown and the prompt goes on; end of input (Ctrl-D) quits.
int repl(int argc, char** argv, int first) {
  scree::lua::RunContext ctx;
  RunOptions o;
  o.loose = true;  // each line is its own chunk: `w = scree.world{}` must leave a global behind
  if (const int rc = parse_run_options(argc, argv, first, false, ctx, o); rc >= 0) return rc;
  ctx.script_path = "repl";  // the run file is <out>/repl.h5; its /meta script is the lines typed
  lua_State* L = open_lua(ctx, false, false);
  const bool tty = isatty(0) != 0;
  if (tty)
    std::printf("scree %s, Lua 5.4 with the scree API loaded: w = scree.world{}, then w:ball{ ... }; scree.help() lists every call. Ctrl-D quits.\n",
                SCREE_VERSION);
  std::string chunk, line;
  for (;;) {
    if (tty) {
      std::fputs(chunk.empty() ? "> " : ">> ", stdout);
      std::fflush(stdout);
    }
    const bool eof = !std::getline(std::cin, line);
    if (eof && chunk.empty()) break;
    if (!eof) chunk += (chunk.empty() ? "" : "\n") + line;
    const int status = load_line(L, chunk);
    if (!eof && incomplete(L, status)) {
      lua_pop(L, 1);
      continue;
    }
    if (status == LUA_OK) {
      ctx.script_text += chunk + "\n";
      const int fn = lua_gettop(L);
      lua_pushcfunction(L, msghandler);
      lua_insert(L, fn);
      if (lua_pcall(L, 0, LUA_MULTRET, fn) == LUA_OK) {
        const int results = lua_gettop(L) - fn;
        if (results > 0) {
          // the results through print, as lua.c does
          lua_getglobal(L, "print");
          lua_insert(L, fn + 1);
          if (lua_pcall(L, results, 0, fn) != LUA_OK) std::fprintf(stderr, "%s\n", lua_tostring(L, -1));
        }
      } else {
        std::fprintf(stderr, "%s\n", lua_tostring(L, -1));
      }
      lua_settop(L, fn - 1);
    } else {
      std::fprintf(stderr, "%s\n", lua_tostring(L, -1));
      lua_pop(L, 1);
    }
    std::fflush(stdout);
    std::fflush(stderr);
    chunk.clear();
    if (eof) break;  // an unfinished statement at the end of input is reported, as lua.c does
  }
  if (tty) std::fputs("\n", stdout);
  return close_lua(L, ctx, 0);
}

// scree advise --error E: the embedded scree.advise module's report on the measured knob table
int advise_cmd(int argc, char** argv) {
  double error = 0.05;
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--error" && i + 1 < argc) {
      const auto d = parse_positive(argv[++i]);
      if (!d || *d >= 10) {
        std::fprintf(stderr, "scree: --error must be a number > 0 and < 10, a relative error such as 0.05 (got '%s')\n", argv[i]);
        return 2;
      }
      error = *d;
    } else {
      std::fprintf(stderr, "scree: unknown option '%s'\n", a.c_str());
      return usage(stderr);
    }
  }
  scree::lua::RunContext ctx;
  ctx.script_path = "advise";
  lua_State* L = luaL_newstate();
  scree::lua::open_libraries(L, ctx);
  scree::lua::open_scree(L, nullptr);
  lua_pushcfunction(L, msghandler);
  const int base = lua_gettop(L);
  const std::string chunk = "local e = ... return require('scree.advise').report{ error = e }";
  luaL_loadbufferx(L, chunk.data(), chunk.size(), "=advise", "t");
  lua_pushnumber(L, error);
  int rc = 0;
  if (lua_pcall(L, 1, 1, base) == LUA_OK) {
    std::printf("%s\n", lua_tostring(L, -1));
  } else {
    std::fprintf(stderr, "scree advise: %s\n", lua_tostring(L, -1));
    rc = 1;
  }
  lua_close(L);
  return rc;
}

// scree render run.h5 --frame K ...: a saved frame to PNG
int render_cmd(int argc, char** argv) {
  std::string file, out, camera = "iso", color = "speed", map = "viridis";
  int frame = -1, width = 1280, height = 720;
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&](const char* what) -> std::string {
      if (i + 1 >= argc) throw scree::Error(std::string(what) + " needs a value");
      return argv[++i];
    };
    if (a == "--frame") {
      const std::string v = next("--frame");
      const auto n = parse_int(v, 0, std::numeric_limits<int>::max());
      if (!n) throw scree::Error("--frame must be an integer from 0 to " + std::to_string(std::numeric_limits<int>::max()) + " (got '" + v + "')");
      frame = static_cast<int>(*n);
    } else if (a == "--out") {
      out = next("--out");
    } else if (a == "--camera") {
      camera = next("--camera");
    } else if (a == "--color") {
      color = next("--color");
    } else if (a == "--colormap") {
      map = next("--colormap");
    } else if (a == "--size") {
      // WIDTHxHEIGHT and nothing else, each in the range w:snapshot takes
      const std::string v = next("--size");
      const auto x = v.find('x');
      const auto w = x == std::string::npos ? std::nullopt : parse_int(v.substr(0, x), kMinSize, kMaxSize);
      const auto h = x == std::string::npos ? std::nullopt : parse_int(v.substr(x + 1), kMinSize, kMaxSize);
      if (!w || !h)
        throw scree::Error("--size must be WIDTHxHEIGHT, each an integer from " + std::to_string(kMinSize) + " to " + std::to_string(kMaxSize) +
                           " (got '" + v + "')");
      width = static_cast<int>(*w);
      height = static_cast<int>(*h);
    } else if (file.empty() && a.rfind("--", 0) != 0) {
      file = a;
    } else {
      std::fprintf(stderr, "scree: unknown option '%s'\n", a.c_str());
      return usage(stderr);
    }
  }
  if (file.empty()) return usage(stderr);
  if (frame < 0) {
    const int n = scree::io::count_frames(file);
    if (n == 0) throw scree::Error("'" + file + "' holds no frames (w:frame() writes them)");
    frame = n - 1;
  }
  const scree::io::FrameData f = scree::io::read_frame(file, frame);
  scree::render::SceneOptions o;
  o.width = width;
  o.height = height;
  o.camera.preset = camera;
  scree::render::Rgb fixed;
  if (scree::render::parse_color(color, fixed)) {
    o.color.field = "fixed";
    o.color.fixed = fixed;
  } else {
    o.color.field = color;
  }
  if (color == "inside") throw scree::Error("--color inside needs the measure's mesh, which the run file does not hold");
  o.color.map = map;
  o.caption_text = std::filesystem::path(file).filename().string() + " frame " + std::to_string(frame);
  const scree::render::Scene scene =
      scree::render::build_scene(scree::render::input_from_frame(f, scree::io::read_meta_string(file, "materials")), o);
  for (const auto& w : scene.warnings) std::fprintf(stderr, "scree render: warning: %s\n", w.c_str());
  if (out.empty()) {
    const std::filesystem::path p(file);
    out = (p.parent_path() / (p.stem().string() + "_frame" + std::to_string(frame) + ".png")).string();
  }
  scree::render::snapshot(scene, out);
  std::printf("%s\n", out.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  // OpenMP threads that spin while waiting collapse on a shared machine (one descheduled thread
  // stalls every barrier), so Scree waits passively unless the user chose a policy. libgomp reads
  // the variable when it loads, hence the re-exec.
  if (!std::getenv("OMP_WAIT_POLICY")) {
    ::setenv("OMP_WAIT_POLICY", "PASSIVE", 1);
    ::execv("/proc/self/exe", argv);  // returns only on failure: then carry on as we are
  }
  if (argc < 2) {
    // bare `scree` on a terminal: the prompt
    if (isatty(0) && isatty(1)) return repl(argc, argv, 1);
    return usage(stderr);
  }
  const std::string cmd = argv[1];
  if (cmd == "--version") {
    std::printf("scree %s\n", SCREE_VERSION);
    return 0;
  }
  if (cmd == "help" || cmd == "--help" || cmd == "-h") {
    if (argc > 2 && std::string(argv[2]) == "--markdown") {
      std::fputs(scree::lua::reference_markdown().c_str(), stdout);
      return 0;
    }
    const std::string topic = argc > 2 ? argv[2] : "";
    std::fputs(scree::lua::help_text(topic).c_str(), stdout);
    return (topic.empty() || scree::lua::find_call(topic) || topic == "models") ? 0 : 1;
  }
  if (cmd == "run") {
    try {
      return run(argc, argv);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "scree: %s\n", e.what());
      return 1;
    }
  }
  if (cmd == "repl") {
    try {
      return repl(argc, argv, 2);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "scree: %s\n", e.what());
      return 1;
    }
  }
  if (cmd == "advise") return advise_cmd(argc, argv);
  if (cmd == "render") {
    try {
      return render_cmd(argc, argv);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "scree render: %s\n", e.what());
      return 1;
    }
  }
  std::fprintf(stderr, "scree: unknown command '%s'\n", cmd.c_str());
  return usage(stderr);
}
