#pragma once
// A triangle-mesh wall placed in the world. Its vertices stay in the mesh's own frame; the
// pose maps them to the world: x_world = c + R (x_local - c_local), where c is the pivot (a
// point the wall turns about: the centre of gravity of its body, or the point given for a
// prescribed spin). Contact queries transform the ball into the mesh frame instead of moving
// the mesh.
#include <cstdint>
#include <memory>
#include <string>

#include "engine/core/types.hpp"
#include "engine/geometry/mesh.hpp"

namespace scree {

struct MeshWall {
  std::string name;  ///< file name or "triangles", for messages
  std::shared_ptr<const TriMesh> mesh;
  std::shared_ptr<const TriangleGrid> grid;
  std::int32_t material = 0;
  std::int64_t id = 0;     ///< stable wall id (shared numbering with planes)
  std::int32_t body = -1;  ///< owning body, or -1
  bool contact = true;     ///< false: virtual (no contacts), e.g. the volume a measure counts in
  // pose and motion
  Vec3 pivot_local = Vec3::Zero();  ///< c_local, mesh frame
  Vec3 pivot = Vec3::Zero();        ///< c, world
  Mat3 rot = Mat3::Identity();      ///< R, mesh frame -> world
  Vec3 vel = Vec3::Zero();          ///< velocity of the pivot, m/s
  Vec3 spin = Vec3::Zero();         ///< angular velocity about the pivot, world frame, rad/s
  // at the last neighbour-list build
  Vec3 pivot0 = Vec3::Zero();
  Mat3 rot0 = Mat3::Identity();
  double reach = 0;  ///< largest |x_local - c_local| over the vertices, m
  // loads from the balls in the last step (on the wall), world frame; torque about the pivot
  Vec3 force = Vec3::Zero(), torque = Vec3::Zero();

  Vec3 to_world(const Vec3& x_local) const { return pivot + rot * (x_local - pivot_local); }
  Vec3 to_local(const Vec3& x_world) const { return pivot_local + rot.transpose() * (x_world - pivot); }
  /// Velocity of the wall material at a world point.
  Vec3 velocity_at(const Vec3& x_world) const { return vel + spin.cross(x_world - pivot); }
  /// An upper bound of how far any vertex has moved since the last build.
  double moved() const { return (pivot - pivot0).norm() + (rot - rot0).norm() * reach; }
};

}  // namespace scree
