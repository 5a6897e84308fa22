// Every scenario runs small and asserts its own outcome (the script errors when it does not hold).
#include <catch2/catch.hpp>

#include <cstdio>
#include <filesystem>
#include <string>
#include <sys/wait.h>

namespace {
struct Result {
  int code;
  std::string out;
};
Result run_scenario(const std::string& name, const std::string& extra = "") {
  const auto out = std::filesystem::temp_directory_path() / ("scree_scn_" + std::to_string(::getpid()));
  const std::string cmd = std::string(SCREE_BINARY) + " run " + SCREE_SOURCE_DIR + "/scenarios/" + name +
                          " --quiet --set small=1 --out " + out.string() + " " + extra + " 2>&1";
  Result r{0, ""};
  FILE* p = ::popen(cmd.c_str(), "r");
  REQUIRE(p);
  char buf[4096];
  while (std::fgets(buf, sizeof buf, p)) r.out += buf;
  const int st = ::pclose(p);
  r.code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}
}  // namespace

TEST_CASE("scenario 01: ball drop safety-factor study", "[scenario]") {
  const Result r = run_scenario("01_ball_drop.lua");
  INFO(r.out);
  REQUIRE(r.code == 0);
  REQUIRE_THAT(r.out, Catch::Contains("ball drop: OK"));
}

TEST_CASE("scenario 02: settling bed", "[scenario]") {
  const Result r = run_scenario("02_settle_box.lua", "--threads 2");
  INFO(r.out);
  REQUIRE(r.code == 0);
  REQUIRE_THAT(r.out, Catch::Contains("settle box: OK"));
}

TEST_CASE("scenario 03: bucket dragged through a bed", "[scenario]") {
  const Result r = run_scenario("03_bucket_drag.lua", "--threads 2");
  INFO(r.out);
  REQUIRE(r.code == 0);
  REQUIRE_THAT(r.out, Catch::Contains("bucket drag: OK"));
}
