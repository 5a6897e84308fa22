#pragma once
// One input of the run-file fuzz target: a whole HDF5 file, read as `scree render` and
// scree.read_series read a run file (count the frames, read frames 0 and 1 and build the render
// scene from each, coloured by speed and by material, with /meta's material names; read the
// series "settle"), and by the checkpoint container's checks, which share the file layer.
// Shared by fuzz_runfile.cpp and the regression replay.
#include <hdf5.h>

#include <cstdint>
#include <string>

#include "engine/core/error.hpp"
#include "engine/io/checkpoint.hpp"
#include "engine/io/h5file.hpp"
#include "fuzz/fuzz_common.hpp"
#include "render/scene.hpp"

namespace scree::fuzz {

/// nullptr, or what went wrong that is not a crash.
inline const char* run_runfile(ScratchFile& file, const std::uint8_t* data, std::size_t size) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  const std::string& path = file.write(data, size);
  try {
    (void)io::count_frames(path);
  } catch (const Error&) {
  }
  for (int k = 0; k < 2; ++k) {
    try {
      const io::FrameData f = io::read_frame(path, k);
      const render::SceneInput in = render::input_from_frame(f, io::read_meta_string(path, "materials"));
      render::SceneOptions o;
      o.width = 64;
      o.height = 48;
      for (const char* field : {"speed", "material"}) {
        o.color.field = field;
        (void)render::build_scene(in, o);
      }
    } catch (const Error&) {
    }
  }
  try {
    (void)io::read_series(path, "settle");
  } catch (const Error&) {
  }
  try {
    (void)io::read_checkpoint_scene(path);
    (void)io::read_checkpoint(path);
  } catch (const Error&) {
  }
  return nullptr;
}

}  // namespace scree::fuzz
