// libFuzzer entry of the run-file target (harness_runfile.hpp).
#include "fuzz/harness_runfile.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static scree::fuzz::ScratchFile file("runfile");
  static const bool once = (scree::fuzz::quiet(), true);
  (void)once;
  if (scree::fuzz::run_runfile(file, data, size)) __builtin_trap();
  return 0;
}
