// scree repl as a user meets it, with its input piped in: each line runs at once, values of
// expressions are printed, an error is shown and the prompt goes on, end of input quits.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <string>

#include "host.hpp"

namespace {
// `scree repl --out DIR < input`, stdout and stderr together
scree::test::CmdResult run_repl(const scree::test::TempDir& d, const std::string& input) {
  std::ofstream(d.file("input.txt")) << input;
  return scree::test::run_cmd(std::string(SCREE_BINARY) + " repl --out " + d.file("out") + " < " + d.file("input.txt"));
}
}  // namespace

TEST_CASE("scree repl runs piped lines with the API loaded", "[repl]") {
  const scree::test::TempDir d("repl");
  const scree::test::CmdResult r = run_repl(d,
                                            "w = scree.world{ dt = 1e-4 }\n"
                                            "print(w.dt)\n"
                                            "m = w:material{ name = 'rock', density = 2650, kn = 1e6 }\n"
                                            "w:ball{ pos = {0, 0, 1}, radius = 0.01, material = m }\n"
                                            "w:ball{ pos = {0, 0, 1}, radius = -1, material = m }\n"
                                            "for i = 1, 2 do\n"
                                            "  print('line', i)\n"
                                            "end\n"
                                            "w:run{ steps = 50 }\n"
                                            "w.step, w.ball_count\n"
                                            "undefined_name\n"
                                            "print('still here')\n");
  INFO(r.out);
  REQUIRE(r.code == 0);
  REQUIRE_THAT(r.out, Catch::Contains("0.0001\n"));                                    // print(w.dt)
  REQUIRE_THAT(r.out, Catch::Contains("ball 1\n"));                                    // an expression's value
  REQUIRE_THAT(r.out, Catch::Contains("stdin:1: ball: radius must be > 0 (got -1)"));  // shown, not fatal
  REQUIRE_THAT(r.out, Catch::Contains("line\t1\nline\t2\n"));                          // a statement over three lines
  REQUIRE_THAT(r.out, Catch::Contains("50\t1\n"));                                     // two values, tab-separated
  REQUIRE_THAT(r.out, Catch::Contains("still here"));                                  // globals are loose at the prompt
  REQUIRE(std::filesystem::exists(d.file("out") + "/repl.h5"));
}

TEST_CASE("scree repl reports an unfinished statement at the end of input", "[repl]") {
  const scree::test::TempDir d("repl_eof");
  const scree::test::CmdResult r = run_repl(d, "x = 1\nfor i = 1, 2 do\n");
  INFO(r.out);
  REQUIRE(r.code == 0);
  REQUIRE_THAT(r.out, Catch::Contains("stdin:1: 'end' expected near <eof>"));
}
