#pragma once
// Bulk figures of a World that it does not store: w:summary's sums, the energy ledger's total,
// a clump's scale and material, a body's yaw, pitch and roll. Public API only.
#include <cstddef>
#include <cstdint>

#include "engine/core/types.hpp"

namespace scree {

class World;
struct Energy;

/// Bulk figures of the balls (w:summary).
struct Summary {
  double kinetic_translation = 0;  ///< J
  double kinetic_rotation = 0;     ///< J
  Vec3 com = Vec3::Zero();         ///< centre of mass, m (0 without mass)
  double max_z = 0;                ///< highest centre, m (0 without balls)
  double mass = 0;                 ///< kg
  double coordination = 0;         ///< ball-ball contacts per ball (a contact counts for both balls)
};

Summary summary(const World& w);

/// kinetic + gravity + strain + friction + damping - boundary: constant while energy is conserved.
double energy_total(const Energy& e);

/// The scale a clump was made with: its first member's radius over the template's. Throws
/// scree::Error for a deleted clump.
double clump_scale(const World& w, std::size_t clump);
/// A clump's material (its first member's). Throws scree::Error for a deleted clump.
std::int32_t clump_material(const World& w, std::size_t clump);

/// Yaw, pitch and roll of a reference -> world rotation (z-y-x order: R = Rz(yaw) Ry(pitch) Rx(roll)), rad.
Vec3 yaw_pitch_roll(const Quat& q);

}  // namespace scree
