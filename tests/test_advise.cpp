// The advisor (require("scree.advise"), scree advise) answers from the measured knob table only:
// the cheapest setting whose 95 % upper error bound is within the target, the reference
// otherwise. Checked on a table of known rows injected in place of the generated one.
#include <catch2/catch.hpp>

#include <string>

#include "host.hpp"

TEST_CASE("the advisor picks the cheapest measured setting within the error, naming its row", "[lua]") {
  const std::string script = R"(
package.loaded["scree.tradeoffs_data"] = { scene = "test", seeds = 5, rows = {
  { knob = "safety", level = "0.2", ref = "0.2", cost = 1, error = 0, error_hi = 0, energy = 0, n = 5 },
  { knob = "safety", level = "0.4", ref = "0.2", cost = 0.5, error = 0.01, error_hi = 0.03, energy = 0, n = 5 },
  { knob = "safety", level = "0.8", ref = "0.2", cost = 0.25, error = 0.04, error_hi = 0.08, energy = 0, n = 5 },
  { knob = "model", level = "linear", ref = "linear", cost = 1, error = 0, error_hi = 0, energy = 0, n = 5 },
  { knob = "model", level = "hertz_mindlin", ref = "linear", cost = 0.9, error = 0.2, error_hi = 0.3, energy = 0, n = 5 },
} }
local advise = require("scree.advise")
local function pick(e)
  local got = {}
  for _, a in ipairs(advise.advise{ error = e }) do got[a.knob] = a.level .. "@" .. a.row end
  return got
end
assert(pick(0.05).safety == "0.4@2", pick(0.05).safety)
assert(pick(0.1).safety == "0.8@3", pick(0.1).safety)
assert(pick(0.01).safety == "0.2@1", pick(0.01).safety)
assert(pick(0.5).model == "hertz_mindlin@5" and pick(0.1).model == "linear@4")
local text = advise.report{ error = 0.05 }
assert(text:find("0.4 instead of 0.2: cost 0.50x, error 1.0 %% %(at most 3.0 %%%), row 2"), text)
assert(text:find("model      keep linear"), text)
print("advise ok")
advise.advise{ error = -1 }
)";
  const auto r = scree::test::run_script_in("advise", script);
  INFO(r.out);
  CHECK(r.out.find("advise ok") != std::string::npos);
  CHECK(r.code == 1);
  CHECK(r.out.find("script.lua:23: advise: error must be a number > 0") != std::string::npos);
}
