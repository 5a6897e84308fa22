#pragma once
// Edits of a World that the bindings would otherwise make by hand, through its public API only:
// a ball's radius with the mass that follows, and a box of planes.
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "engine/core/types.hpp"

namespace scree {

class World;

/// Throws scree::Error when the ball is a clump member: its state is the clump's to set.
void check_free_ball(const World& w, Handle h);

/// Give a free ball another radius; its mass and inverse inertia (solid sphere) follow from
/// its material's density. Throws scree::Error for a clump member or a radius not > 0.
void set_ball_radius(World& w, Handle h, double r);

/// The faces of a box, in the order add_box makes them.
inline constexpr std::array<const char*, 6> kBoxFaces = {"x-", "x+", "y-", "y+", "z-", "z+"};

/// Arguments of w:box{...}.
struct BoxSpec {
  Vec3 lo = Vec3::Zero(), hi = Vec3::Zero();  ///< corners, m
  std::int32_t material = 0;                  ///< the planes' material (0: rigid)
  std::array<bool, 6> open{};                 ///< faces left out, in kBoxFaces order
};

/// The planes bounding a box, normals pointing into it, less its open faces; returns their
/// indices in kBoxFaces order. Throws scree::Error unless hi exceeds lo on every axis.
std::vector<std::size_t> add_box(World& w, const BoxSpec& s);

}  // namespace scree
