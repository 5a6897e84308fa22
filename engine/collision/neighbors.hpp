#pragma once
// Broad phase: a cell grid and a Verlet list with a skin (DESIGN §3, §4). The list holds every
// pair closer than the sum of the radii plus the skin; it is rebuilt only when some ball has
// moved more than half the skin since the last build.
#include <cstdint>
#include <vector>

#include "engine/core/types.hpp"
#include "engine/state/balls.hpp"

namespace scree {

/// A uniform grid over the balls' bounding box, balls counting-sorted by cell.
struct CellGrid {
  Vec3 origin = Vec3::Zero();
  double h = 1;  ///< cell edge, m
  int nx = 1, ny = 1, nz = 1;
  std::vector<std::int32_t> cell_of;  ///< cell of each ball row
  std::vector<std::int32_t> start;    ///< balls of cell c: order[start[c] .. start[c+1])
  std::vector<std::int32_t> order;    ///< ball rows sorted by cell, ascending row within a cell

  /// Bin the balls into cells of edge >= min_h (the grid grows its cells if there would be too many).
  void build(const std::vector<Vec3>& pos, double min_h);
  int cells() const { return nx * ny * nz; }
};

/// Half neighbour list in compressed rows: row i lists partners j > i.
struct PairList {
  std::vector<std::int32_t> start;                 ///< size n+1; the pairs of row i are [start[i], start[i+1])
  std::vector<std::int32_t> other;                 ///< partner row j of each pair
  std::vector<std::int32_t> rstart;                ///< size n+1; reverse rows: pairs where row k is the partner
  std::vector<std::int32_t> rpair;                 ///< pair indices, ascending within a reverse row
  std::vector<std::vector<std::int32_t>> scratch;  ///< per-block partner buffers, kept to reuse their memory

  std::size_t size() const { return other.size(); }
};

/// A ball larger than this many times the median radius is "large": the grid is sized by the
/// others and each large ball searches the cells within its own reach (a two-level search).
constexpr double kLargeRadius = 3.0;

/// The radius the grid's cells are sized by (edge 2 r + skin): the largest radius, or, when some
/// balls are larger than kLargeRadius times the median, the largest of the others.
double grid_radius(const std::vector<double>& radius);

/// Build the half list from a binned grid: pairs with |xi - xj| < ri + rj + skin. Balls whose
/// radius exceeds (cell edge - skin) / 2 search the cells within their own reach. With
/// `skip_same_owner`, members of one clump (same owner >= 0) are never paired.
void build_pair_list(const Balls& balls, const CellGrid& grid, double skin, PairList& out, bool skip_same_owner = false);

/// The same list by brute force (for tests).
void build_pair_list_brute(const Balls& balls, double skin, PairList& out);

}  // namespace scree
