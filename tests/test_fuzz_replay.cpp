// The fuzz targets' inputs replayed in the ordinary build: every seed of fuzz/corpus/<target>/
// and every input that once crashed or hung a target (tests/data/fuzz/<target>/, named for what
// it found) goes through the same harness the fuzzer runs (fuzz/harness_*.hpp). A crash fails
// the suite; under -DSCREE_SANITIZE=ON so does a memory error or undefined behaviour.
#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "fuzz/harness_checkpoint.hpp"
#include "fuzz/harness_options.hpp"
#include "fuzz/harness_runfile.hpp"
#include "fuzz/harness_stl.hpp"

namespace fs = std::filesystem;

namespace {

// the inputs of one target, in name order
std::vector<fs::path> inputs(const std::string& target) {
  std::vector<fs::path> out;
  for (const fs::path& dir :
       {fs::path(SCREE_SOURCE_DIR) / "fuzz" / "corpus" / target, fs::path(SCREE_SOURCE_DIR) / "tests" / "data" / "fuzz" / target}) {
    if (!fs::is_directory(dir)) continue;
    for (const auto& e : fs::directory_iterator(dir))
      if (e.is_regular_file()) out.push_back(e.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<std::uint8_t> bytes(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

template <class Run>
void replay(const std::string& target, Run run) {
  const auto files = inputs(target);
  REQUIRE(!files.empty());  // the seeds at least
  for (const fs::path& p : files) {
    INFO(p.string());
    const std::vector<std::uint8_t> b = bytes(p);
    const char* why = run(b.data(), b.size());
    CHECK(why == nullptr);
  }
}

}  // namespace

TEST_CASE("fuzz inputs: STL files are read or refused", "[robustness]") {
  scree::fuzz::ScratchFile file("replay-stl");
  replay("stl", [&](const std::uint8_t* d, std::size_t n) { return scree::fuzz::run_stl(file, d, n); });
}

TEST_CASE("fuzz inputs: checkpoint states are restored and stepped, or refused", "[robustness]") {
  scree::fuzz::ScratchFile file("replay-checkpoint");
  replay("checkpoint", [&](const std::uint8_t* d, std::size_t n) { return scree::fuzz::run_checkpoint(file, d, n, 2); });
}

TEST_CASE("fuzz inputs: option tables are accepted only within the schema", "[robustness]") {
  replay("options", [&](const std::uint8_t* d, std::size_t n) { return scree::fuzz::run_options(d, n); });
}

TEST_CASE("fuzz inputs: run files are read or refused", "[robustness]") {
  scree::fuzz::ScratchFile file("replay-runfile");
  replay("runfile", [&](const std::uint8_t* d, std::size_t n) { return scree::fuzz::run_runfile(file, d, n); });
}

// ---------------------------------------------------------------- what the inputs found

TEST_CASE("a frame dataset of three dimensions is skipped, not read past its shape", "[robustness]") {
  // a run file (made with h5py) whose /frames/0 holds pos (2, 3), radius (2) and rotation (2, 3, 3)
  const std::string path = std::string(SCREE_SOURCE_DIR) + "/tests/data/fuzz/runfile/frame_rank3_dataset";
  const scree::io::FrameData f = scree::io::read_frame(path, 0);
  CHECK(f.n == 2);
  CHECK(f.field("pos") != nullptr);
  CHECK(f.field("radius") != nullptr);
  CHECK(f.field("rotation") == nullptr);
}

TEST_CASE("a checkpoint whose state is not one-dimensional is refused", "[robustness]") {
  // /checkpoint/state of shape (4, 4) with every attribute a checkpoint has
  const std::string path = std::string(SCREE_SOURCE_DIR) + "/tests/data/fuzz/runfile/checkpoint_state_rank2";
  CHECK_THROWS_WITH(scree::io::read_checkpoint(path), Catch::Contains("the state is not a one-dimensional byte array"));
}

TEST_CASE("an option key that is not a name is named as it is", "[robustness]") {
  lua_State* L = luaL_newstate();
  lua_newtable(L);
  lua_pushinteger(L, 7);
  lua_rawseti(L, -2, 1);  // w:ball{ 7 }
  std::string msg;
  try {
    scree::lua::check_opts(L, -1, scree::lua::spec_of("ball"));
  } catch (const scree::Error& e) {
    msg = e.what();
  }
  lua_close(L);
  CHECK(msg == "ball: option keys must be names (got 1)");
}
