// libFuzzer entry of the option-validator target (harness_options.hpp).
#include "fuzz/harness_options.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (scree::fuzz::run_options(data, size)) __builtin_trap();
  return 0;
}
