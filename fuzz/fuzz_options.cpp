// libFuzzer entry of the option-validator target (harness_options.hpp).
#include <cstdio>

#include "fuzz/harness_options.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (const char* why = scree::fuzz::run_options(data, size)) {
    std::fprintf(stderr, "%s: %s\n", "fuzz_options", why);  // what the oracle found; then a crash libFuzzer reports
    __builtin_trap();
  }
  return 0;
}
