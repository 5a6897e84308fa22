// libFuzzer entry of the run-file target (harness_runfile.hpp).
#include <cstdio>

#include "fuzz/harness_runfile.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static scree::fuzz::ScratchFile file("runfile");
  static const bool once = (scree::fuzz::quiet(), true);
  (void)once;
  if (const char* why = scree::fuzz::run_runfile(file, data, size)) {
    std::fprintf(stderr, "%s: %s\n", "fuzz_runfile", why);  // what the oracle found; then a crash libFuzzer reports
    __builtin_trap();
  }
  return 0;
}
