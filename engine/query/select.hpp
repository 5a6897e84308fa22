#pragma once
// Selections of balls and clumps by filter (w:balls{...}, w:clumps{...}), through the World's
// public API only.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include "engine/core/types.hpp"

namespace scree {

class World;

/// An axis-aligned box; a point on its boundary is inside.
struct Region {
  Vec3 lo = Vec3::Zero(), hi = Vec3::Zero();  ///< corners, m
  bool contains(const Vec3& p) const { return !((p.array() < lo.array()).any() || (p.array() > hi.array()).any()); }
};

/// A ball passes when it passes every filter given.
struct BallFilter {
  std::optional<Region> region;  ///< centre inside the box
  std::optional<Vec3> centre;    ///< with `radius`: centre within radius of this point
  double radius = 0;             ///< m
  std::int32_t material = -1;    ///< of this material (-1: any)
  std::optional<bool> clumped;   ///< true: clump members only; false: free balls only
  std::int32_t tmpl = -1;        ///< members of clumps of this template (-1: any)
};

/// The handles of the balls that pass, in row order.
std::vector<Handle> select_balls(const World& w, const BallFilter& f);

/// A clump passes when it is alive and passes every filter given.
struct ClumpFilter {
  std::optional<Region> region;  ///< centroid inside the box
  std::int32_t tmpl = -1;        ///< of this template (-1: any)
};

/// The indices of the clumps that pass, ascending.
std::vector<std::size_t> select_clumps(const World& w, const ClumpFilter& f);

}  // namespace scree
