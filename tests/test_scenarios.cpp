// Every scenario runs small and asserts its own outcome (the script errors when it does not hold).
#include <catch2/catch.hpp>

#include "host.hpp"

#include <sys/wait.h>
#include <cstdio>
#include <filesystem>
#include <string>

namespace {
using Result = scree::test::CmdResult;
Result run_scenario(const std::string& name, const std::string& extra = "") {
  const auto out = scree::test::temp_dir("scn");
  return scree::test::run_cmd(std::string(SCREE_BINARY) + " run " + SCREE_SOURCE_DIR + "/scenarios/" + name + " --quiet --set small=1 --out " +
                              out.string() + " " + extra);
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
