#pragma once
// One input of the STL fuzz target: an STL file (ASCII or binary) read, welded into a mesh and
// queried as a mesh wall or a measure uses it (the triangle grid, the inside test, the mass
// properties). Shared by fuzz_stl.cpp and the regression replay (tests/test_fuzz_replay.cpp).
#include <cstdint>
#include <vector>

#include "engine/core/error.hpp"
#include "engine/geometry/mesh.hpp"
#include "fuzz/fuzz_common.hpp"

namespace scree::fuzz {

/// nullptr, or what went wrong that is not a crash.
inline const char* run_stl(ScratchFile& file, const std::uint8_t* data, std::size_t size) {
  try {
    const TriangleSoup soup = read_stl(file.write(data, size));
    const TriMesh m = make_mesh(soup);
    const TriangleGrid grid(m);
    std::vector<std::int32_t> near;
    const Vec3 mid = (m.lo + m.hi) / 2;
    grid.query(mid, 0.25 * (m.hi - m.lo).norm(), near);
    for (const std::int32_t t : near) (void)closest_on_triangle(m, t, mid);
    if (m.closed()) {
      const InsideTest inside(m);
      (void)inside.inside(mid);
      (void)mass_properties(m);
    }
  } catch (const Error&) {
    // refused with a message: what a reader should do with a bad file
  }
  return nullptr;
}

}  // namespace scree::fuzz
