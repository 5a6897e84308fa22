#pragma once
// Random non-overlapping placement of balls in a box region (PFC's `ball generate`).
#include <array>
#include <cstdint>
#include <optional>
#include <vector>

#include "engine/generate/psd.hpp"
#include "engine/world.hpp"

namespace scree {

/// Arguments of w:generate{...}.
struct GenerateSpec {
  Vec3 lo = Vec3::Zero(), hi = Vec3::Zero();  ///< region corners, m
  std::int32_t material = -1;
  double rmin = 0, rmax = 0;             ///< uniform radius range, m (ignored with psd)
  std::optional<SieveDistribution> psd;  ///< diameters from sieve data instead
  /// clumps instead of balls: {template, number fraction} (fractions sum to 1); the drawn size is
  /// the diameter of each clump's bounding sphere; orientations uniformly random
  std::vector<std::pair<std::int32_t, double>> shapes;
  std::int64_t count = -1;    ///< number of balls, or
  double porosity = -1;       ///< target porosity of the region (count follows from it)
  std::int64_t attempts = 0;  ///< placement tries; 0 = 200 per ball + 10000
  Vec3 vel = Vec3::Zero();    ///< initial velocity of every ball
};

/// What generate produced.
struct GenerateResult {
  std::vector<Handle> balls;        ///< the balls made (clump members too)
  std::vector<std::size_t> clumps;  ///< the clumps made (with shapes)
  double porosity = 0;              ///< porosity of the region after placement
  std::int64_t attempts = 0;        ///< tries used
  /// with a psd: at each sieve size, the target fraction passing and the produced one (same basis)
  std::vector<std::array<double, 3>> psd_table;
  double psd_worst = 0;  ///< largest |produced - target| over the sieve sizes
};

/// Place balls uniformly at random, each wholly inside the region, overlapping neither each other
/// nor balls already in the world. Throws scree::Error when the region is too small.
GenerateResult generate_balls(World& w, const GenerateSpec& spec);

}  // namespace scree
