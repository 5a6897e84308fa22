// libFuzzer entry of the STL target (harness_stl.hpp).
#include <cstdio>

#include "fuzz/harness_stl.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static scree::fuzz::ScratchFile file("stl");
  static const bool once = (scree::fuzz::quiet(), true);
  (void)once;
  if (const char* why = scree::fuzz::run_stl(file, data, size)) {
    std::fprintf(stderr, "%s: %s\n", "fuzz_stl", why);  // what the oracle found; then a crash libFuzzer reports
    __builtin_trap();
  }
  return 0;
}
