#pragma once
// Basic value types shared by the whole engine (Eigen underneath).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <limits>

namespace scree {

using Vec3 = Eigen::Vector3d;     ///< a 3-vector in SI units, world frame unless named otherwise
using Mat3 = Eigen::Matrix3d;     ///< a 3x3 tensor
using Quat = Eigen::Quaterniond;  ///< unit quaternion, body -> world

inline constexpr double kInf = std::numeric_limits<double>::infinity();
inline constexpr double kPi = 3.14159265358979323846;

/// A reference to an object that survives reordering: a slot plus the slot's generation.
struct Handle {
  std::int32_t slot = -1;
  std::uint32_t gen = 0;
};

}  // namespace scree
