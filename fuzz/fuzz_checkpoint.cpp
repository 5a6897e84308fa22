// libFuzzer entry of the checkpoint target (harness_checkpoint.hpp). SCREE_FUZZ_STEPS sets the
// steps a restored world takes (default 2; 0 fuzzes the loading alone).
#include <cstdio>
#include <cstdlib>

#include "fuzz/harness_checkpoint.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static scree::fuzz::ScratchFile file("checkpoint");
  static const int steps = (scree::fuzz::quiet(), std::getenv("SCREE_FUZZ_STEPS") ? std::atoi(std::getenv("SCREE_FUZZ_STEPS")) : 2);
  if (const char* why = scree::fuzz::run_checkpoint(file, data, size, steps)) {
    std::fprintf(stderr, "%s: %s\n", "fuzz_checkpoint", why);  // what the oracle found; then a crash libFuzzer reports
    __builtin_trap();
  }
  return 0;
}
