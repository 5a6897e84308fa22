#pragma once
// Balls as structure-of-arrays. One field table (SCREE_BALL_FIELDS) declares every per-ball
// array once; allocation, swap-removal, reordering, HDF5 frames and Lua access all read it.
#include <cstdint>
#include <string_view>
#include <vector>

#include "engine/core/types.hpp"

namespace scree {

/// Field flags: what the field table entry is used for.
enum FieldFlags : unsigned {
  kFieldFrame = 1u << 0,     ///< written into /frames/<k>
  kFieldLuaRead = 1u << 1,   ///< readable as a ball property from Lua
  kFieldLuaWrite = 1u << 2,  ///< writable from Lua (Vec3 states; radius through set_ball_radius)
};

// X(name, type, components, unit, flags, doc)
#define SCREE_BALL_FIELDS(X)                                                                     \
  X(pos, Vec3, 3, "m", kFieldFrame | kFieldLuaRead | kFieldLuaWrite, "centre position")          \
  X(vel, Vec3, 3, "m/s", kFieldFrame | kFieldLuaRead | kFieldLuaWrite, "translational velocity") \
  X(spin, Vec3, 3, "rad/s", kFieldFrame | kFieldLuaRead | kFieldLuaWrite, "angular velocity")    \
  X(force, Vec3, 3, "N", kFieldFrame | kFieldLuaRead, "resultant force of the last step")        \
  X(torque, Vec3, 3, "N m", kFieldLuaRead, "resultant moment of the last step")                  \
  X(radius, double, 1, "m", kFieldFrame | kFieldLuaRead | kFieldLuaWrite, "radius")              \
  X(mass, double, 1, "kg", kFieldLuaRead, "mass (from radius and material density)")             \
  X(inv_mass, double, 1, "1/kg", 0u, "1/mass; 0 for a ball whose translation is fixed")          \
  X(inv_inertia, double, 1, "1/(kg m^2)", 0u, "1/moment of inertia (solid sphere: 2/5 m r^2)")   \
  X(pos0, Vec3, 3, "m", 0u, "position at the last neighbour-list build")                         \
  X(material, std::int32_t, 1, "", kFieldFrame | kFieldLuaRead, "material index")                \
  X(id, std::int64_t, 1, "", kFieldFrame | kFieldLuaRead, "stable id, unique for the run")       \
  X(slot, std::int32_t, 1, "", 0u, "handle slot that refers to this row")                        \
  X(owner, std::int32_t, 1, "", kFieldLuaRead, "the clump this ball is a member of, or -1")

/// The per-ball arrays; row i of every array is ball i. Rows move on removal and reordering:
/// hold a Handle, not a row.
struct Balls {
#define SCREE_DECLARE_FIELD(name, type, comps, unit, flags, doc) std::vector<type> name;
  SCREE_BALL_FIELDS(SCREE_DECLARE_FIELD)
#undef SCREE_DECLARE_FIELD

  /// Number of balls.
  std::size_t size() const { return pos.size(); }
  bool empty() const { return pos.empty(); }
  /// Append one row with every field value-initialised; returns its row index.
  std::size_t push_back_default();
  /// Remove row i by moving the last row into it (the caller fixes the slot map).
  void swap_remove(std::size_t i);
  /// Reorder the rows: new row k takes old row perm[k].
  void permute(const std::vector<std::int32_t>& perm);
  /// Heap bytes of the per-ball arrays (capacities).
  std::size_t bytes() const;
};

/// A description of one field for output and bindings.
struct FieldInfo {
  std::string_view name;
  int components;  ///< 1 or 3
  std::string_view unit;
  unsigned flags;
  std::string_view doc;
};

/// The field table, in declaration order.
const std::vector<FieldInfo>& ball_fields();

}  // namespace scree
