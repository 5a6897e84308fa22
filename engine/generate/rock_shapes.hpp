#pragma once
// The four crushed-rock shapes of thesis §5.1 (fig. 5.1) as clump templates.
#include <vector>

#include "engine/dynamics/clump.hpp"

namespace scree {

/// The templates elongated, pyramid, flat and round (names and spheres set, ready for
/// World::add_clump_template), each scaled to a bounding diameter of 1 m about its union's
/// centroid, so that a clump's scale, or a size drawn by generate, is its bounding diameter.
std::vector<ClumpTemplate> rock_shapes();

}  // namespace scree
