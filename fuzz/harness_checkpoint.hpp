#pragma once
// One input of the checkpoint fuzz target: the state byte stream a checkpoint holds, written as
// a checkpoint file with a matching checksum (so that every input reaches the loader, as a
// forged file would) and restored; the restored world then takes `steps` steps, as a script
// that restores it would. Shared by fuzz_checkpoint.cpp and the regression replay.
#include <cstdint>
#include <vector>

#include "engine/core/error.hpp"
#include "engine/io/checkpoint.hpp"
#include "engine/world.hpp"
#include "fuzz/fuzz_common.hpp"

namespace scree::fuzz {

/// nullptr, or what went wrong that is not a crash.
inline const char* run_checkpoint(ScratchFile& file, const std::uint8_t* data, std::size_t size, int steps) {
  const std::vector<unsigned char> state(data, data + size);
  io::write_checkpoint(file.path(), state, 0, 0.0);
  try {
    const auto w = World::restore(file.path());
    for (int k = 0; k < steps; ++k) w->step();
    (void)w->state_hash();
  } catch (const Error&) {
    // refused with a message
  }
  return nullptr;
}

}  // namespace scree::fuzz
