#pragma once
// Bodies (rigid bodies that carry meshes), the cables that pull them and the measures that count
// the balls inside a closed mesh: the store that owns them together with every mesh wall.
#include <cstdint>
#include <memory>
#include <vector>

#include "engine/core/types.hpp"
#include "engine/dynamics/rigid_body.hpp"
#include "engine/geometry/mesh.hpp"
#include "engine/walls/mesh_wall.hpp"

namespace scree::io {
class ByteWriter;
class ByteReader;
}  // namespace scree::io

namespace scree {

/// A body in the world: a rigid body plus the meshes it carries.
struct Body {
  RigidBody rb;
  Vec3 cg_local = Vec3::Zero();  ///< centre of gravity in the reference (mesh) frame
  std::vector<std::int32_t> walls;
  std::int64_t id = 0;
  Vec3 contact_force = Vec3::Zero(), contact_torque = Vec3::Zero();  ///< from the balls, last step
  Vec3 to_world(const Vec3& x_local) const { return rb.pos() + rb.orientation() * (x_local - cg_local); }
};

/// A virtual drag cable (thesis §3.2): from a hitch point on a body to a fixed anchor, reeled
/// in at a constant speed; a spring that pulls only while stretched.
struct Cable {
  std::int32_t body = -1;
  std::int32_t unused = 0;          ///< explicit padding: checkpoints and the state hash read every byte
  Vec3 hitch_local = Vec3::Zero();  ///< in the body's reference (mesh) frame
  Vec3 anchor = Vec3::Zero();       ///< world
  double stiffness = 0;             ///< N/m
  double speed = 0;                 ///< reel-in speed, m/s
  double damping = 0;               ///< dashpot coefficient c = 2 zeta sqrt(k m_body), N s/m (0: the thesis's spring)
  double rest = 0;                  ///< unstretched length now, m
  // state after the last force evaluation
  Vec3 hitch = Vec3::Zero();  ///< hitch point, world
  double length = 0;          ///< |anchor - hitch|, m
  double tension = 0;         ///< N, >= 0
  Vec3 force = Vec3::Zero();  ///< on the body, N
  double work = 0;            ///< work done on the body so far, J
  std::int64_t id = 0;
};

/// A closed mesh that counts the balls inside it (thesis §3.3), moving with its body.
struct Measure {
  std::int32_t mesh = -1;  ///< index into the world's meshes
  std::shared_ptr<const InsideTest> inside;
  double volume = 0;  ///< of the closed mesh, m^3
  // last evaluation
  std::int64_t step = -1;
  std::size_t count = 0;
  double mass = 0;         ///< kg
  double ball_volume = 0;  ///< m^3 of the balls inside (by centre)
  double seconds = 0;      ///< wall time of the last evaluation, s (a timing: not saved, not hashed)
};

/// Every mesh wall (fixed, prescribed or a body's), the bodies, their cables and the measures.
struct BodyStore {
  std::vector<MeshWall> meshes;
  std::vector<Body> bodies;
  std::vector<Cable> cables;
  std::vector<Measure> measures;
  double cable_strain = 0;  ///< elastic energy in the cables, J

  /// Heap bytes of the stores and of the meshes, grids and inside tests they share (each once).
  std::size_t bytes() const;

  void save(io::ByteWriter& w) const;
  /// Restores the store; `what` names the file in messages.
  void load(io::ByteReader& r, const std::string& what);
};

}  // namespace scree
