#pragma once
// Clumps: rigid bodies whose member spheres are ordinary ball rows (owner = the clump's index).
// Collision sees the members; their forces reduce onto the clump, which places them after each
// half step. The store owns the templates and the clumps.
#include <cstdint>
#include <vector>

#include "engine/core/types.hpp"
#include "engine/dynamics/clump.hpp"
#include "engine/dynamics/rigid_body.hpp"

namespace scree::io {
class ByteWriter;
class ByteReader;
}  // namespace scree::io

namespace scree {

/// A clump in the world: a rigid body whose member spheres are ordinary ball rows (owner = its
/// index). Collision sees the members; their forces reduce onto the clump.
struct Clump {
  RigidBody rb;
  std::int32_t tmpl = -1;
  std::vector<std::int32_t> slots;  ///< member ball slots (stable across reorders)
  std::vector<Vec3> local;          ///< member centres relative to the centroid, template frame
  std::int64_t id = 0;
  Vec3 unbalanced = Vec3::Zero();                ///< resultant of contacts and weight in the last step (no damping), N
  bool alive() const { return !slots.empty(); }  ///< false once deleted
};

/// Every live clump's members as flat arrays, clump after clump, which the per-step passes read
/// instead of each clump's own vectors and slot lookups. Derived from the clumps' slots and
/// offsets and remade when the clumps or the balls' rows change (World::clump_members); never saved.
struct ClumpMembers {
  std::vector<std::int32_t> clump;            ///< the live clumps, in index order
  std::vector<std::int32_t> start;            ///< the members of clump[j] are [start[j], start[j + 1])
  std::vector<std::int32_t> row;              ///< each member's ball row
  std::vector<Vec3> local;                    ///< each member's centre relative to the centroid, in its clump's principal axes
  std::uint64_t layout = ~std::uint64_t{0};   ///< the balls' row layout they were made for
  std::uint64_t version = ~std::uint64_t{0};  ///< the clumps' version they were made for
};

struct ClumpStore {
  std::vector<ClumpTemplate> templates;
  std::vector<Clump> clumps;
  std::uint64_t version = 0;  ///< changes with every clump added or deleted (or loaded)
  ClumpMembers members;       ///< the flat member arrays (a cache)
  /// Each clump's rotation (principal axes -> world) at this step's pose, by clump index: made in
  /// the step's first pass (World::place_members) and read by its second half in the same step,
  /// so the orientation is turned into a matrix once a step. Never saved; stale between steps.
  std::vector<Mat3> rotation;
  /// Each clump's local-damping work in the last loads pass, by position in the member arrays
  /// (scratch of World::clump_loads while energy is tracked; never saved).
  std::vector<double> work;

  bool empty() const { return clumps.empty(); }
  std::size_t bytes() const;
  void save(io::ByteWriter& w) const;
  void load(io::ByteReader& r);
};

}  // namespace scree
