#pragma once
// Analytic walls: infinite planes that act on both sides, optionally moving at a constant velocity.
#include <cstdint>
#include <string>

#include "engine/core/types.hpp"

namespace scree {

/// An infinite plane wall.
struct Plane {
  Vec3 point = Vec3::Zero();    ///< a point on the plane (moves with vel), m
  Vec3 normal = Vec3::UnitZ();  ///< unit normal
  Vec3 vel = Vec3::Zero();      ///< prescribed translation velocity, m/s
  Vec3 point0 = Vec3::Zero();   ///< point at the last neighbour-list build
  std::int32_t material = 0;    ///< material index (0 = rigid)
  std::int32_t unused = 0;      ///< explicit padding: checkpoints and the state hash read every byte
  std::int64_t id = 0;          ///< stable wall id for output and contact keys
  Vec3 force = Vec3::Zero();    ///< force the balls exert on the wall in the last step, N
};

}  // namespace scree
