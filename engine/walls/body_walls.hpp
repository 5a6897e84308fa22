#pragma once
// Contacts between a body's meshes and the walls it is told to touch (w:body_contact): every
// vertex of the body's contact meshes against one plane, or one mesh that no body carries, as a
// linear spring and dashpot along the wall's normal with a Coulomb-limited shear spring. A scene
// that declares none runs none of it. Only vertices are tested: an edge of the body that crosses
// a wall between its ends, or a wall's corner that pokes into a face of the body, is not seen.
#include <cstdint>
#include <vector>

#include "engine/core/types.hpp"

namespace scree::io {
class ByteWriter;
class ByteReader;
}  // namespace scree::io

namespace scree {

/// Arguments of w:body_contact{...}: a body's vertices against a plane (index) or a mesh (index).
struct BodyWallSpec {
  std::int32_t body = -1;
  std::int32_t plane = -1;  ///< index into the planes, or -1
  std::int32_t mesh = -1;   ///< index into the meshes (one no body carries), or -1
  double kn = 0;            ///< normal stiffness per vertex, N/m
  double ks = -1;           ///< shear stiffness per vertex, N/m (< 0: kn)
  double friction = 0;      ///< Coulomb coefficient
  double damping = 0;       ///< critical-damping ratio zeta of the normal dashpot, with the body's mass
  double reach = -1;        ///< how far behind the wall a vertex still counts as touching, m (< 0: a default)
};

/// One declared body-wall contact and its loads in the last step.
struct BodyWall {
  std::int32_t body = -1, plane = -1, mesh = -1;
  std::int32_t touching = 0;  ///< vertices in contact in the last step
  std::int32_t warned = 0;    ///< 1 once a vertex went past half the reach (said once in the log)
  std::int32_t unused = 0;    ///< explicit padding: checkpoints and the state hash read every byte
  double kn = 0, ks = 0, friction = 0;
  double zeta = 0;     ///< the damping ratio as given
  double c = 0;        ///< normal dashpot 2 zeta sqrt(kn m_body), N s/m
  double c_shear = 0;  ///< shear dashpot 2 zeta sqrt(ks m_body), N s/m
  double reach = 0;    ///< m
  std::int64_t id = 0;
  Vec3 force = Vec3::Zero();   ///< on the body, N, world
  Vec3 torque = Vec3::Zero();  ///< on the body about its cg, N m, world
};

/// A vertex in contact, with the history of its shear spring.
struct BodyWallContact {
  std::int32_t wall = -1;     ///< index into BodyWallStore::walls
  std::int32_t mesh = -1;     ///< the body's mesh the vertex belongs to
  std::int32_t vertex = -1;   ///< index into that mesh's vertices
  std::int32_t unused = 0;    ///< explicit padding: checkpoints and the state hash read every byte
  Vec3 shear = Vec3::Zero();  ///< shear spring force on the body, N, world
  double overlap = 0;         ///< how far the vertex is behind the wall, m
};

/// The declared body-wall contacts and the vertices touching now.
struct BodyWallStore {
  std::vector<BodyWall> walls;
  std::vector<BodyWallContact> contacts;  ///< ascending (wall, mesh, vertex)
  double strain = 0;                      ///< elastic energy in the touching vertices' springs, J

  bool empty() const { return walls.empty(); }
  std::size_t bytes() const;
  void save(io::ByteWriter& w) const;
  void load(io::ByteReader& r);
};

}  // namespace scree
