#pragma once
// Helpers for tests that use the file system or run the scree executable as a user would.
#include <sys/wait.h>
#include <unistd.h>
#include <catch2/catch.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

namespace scree::test {

/// A folder under the system temp dir, one per test binary and tag (kept, for inspection).
inline std::filesystem::path temp_dir(const std::string& tag) {
  const auto d = std::filesystem::temp_directory_path() / ("scree_" + tag + "_" + std::to_string(::getpid()));
  std::filesystem::create_directories(d);
  return d;
}

/// A fresh folder per test, removed afterwards so reruns start clean.
struct TempDir {
  std::filesystem::path dir;
  explicit TempDir(const std::string& tag) : dir(std::filesystem::temp_directory_path() / ("scree_" + tag + "_" + std::to_string(::getpid()))) {
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(dir, ec);
  }
  std::string file(const std::string& name) const { return (dir / name).string(); }
};

/// What a command printed (stdout and stderr) and its exit code.
struct CmdResult {
  int code;
  std::string out;
};

inline CmdResult run_cmd(const std::string& cmd) {
  CmdResult r{0, ""};
  FILE* p = ::popen((cmd + " 2>&1").c_str(), "r");
  REQUIRE(p != nullptr);
  char buf[4096];
  while (std::fgets(buf, sizeof buf, p)) r.out += buf;
  const int st = ::pclose(p);
  r.code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

/// Write `text` to script.lua in the tag's folder and run it there:
/// `cd DIR && ENV scree run script.lua --quiet --out out EXTRA`.
inline CmdResult run_script_in(const std::string& tag, const std::string& text, const std::string& extra = "", const std::string& env = "") {
  const auto d = temp_dir(tag);
  std::ofstream(d / "script.lua") << text;
  return run_cmd("cd " + d.string() + " && " + env + " " + SCREE_BINARY + " run script.lua --quiet --out out " + extra);
}

}  // namespace scree::test
