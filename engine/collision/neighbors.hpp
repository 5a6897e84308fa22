#pragma once
// Broad phase: a cell grid and a Verlet list with a skin (DESIGN §3, §4). The list holds every
// pair closer than the sum of the radii plus the skin; it is rebuilt only when some ball has
// moved more than half the skin since the last build.
#include <algorithm>
#include <cstdint>
#include <vector>

#include "engine/core/types.hpp"
#include "engine/state/balls.hpp"

namespace scree {

/// A uniform grid over the balls' bounding box, balls counting-sorted by cell. Cells have the
/// edge asked for whatever the extent: when the box would hold more than ~2 cells per ball (one
/// ball flung far from the bed), the cells are hashed into ~2 buckets per ball instead of
/// stored densely, so that neither the memory nor the balls per cell grow with the extent.
struct CellGrid {
  Vec3 origin = Vec3::Zero();
  double h = 1;                         ///< cell edge, m
  std::int64_t nx = 1, ny = 1, nz = 1;  ///< cells along each axis of the bounding box
  bool hashed = false;                  ///< buckets of hashed cells (a bucket may hold several cells)
  std::size_t buckets = 1;              ///< dense: nx ny nz; hashed: a power of two
  std::vector<std::int32_t> cell_of;    ///< bucket of each ball row
  std::vector<std::int32_t> start;      ///< balls of bucket c: order[start[c] .. start[c+1])
  std::vector<std::int32_t> order;      ///< ball rows sorted by bucket, ascending row within a bucket

  /// Bin the balls into cells of edge >= min_h.
  void build(const std::vector<Vec3>& pos, double min_h);
  /// The rows in the cells' order, x fastest, then y, then z (ascending row within a cell): the
  /// order to renumber the balls in so that neighbours sit close in memory. Dense cells are
  /// already in that order; hashed buckets are not (their order is the hash's), so the rows are
  /// sorted by their cells' coordinates.
  std::vector<std::int32_t> spatial_order(const std::vector<Vec3>& pos) const;
  std::size_t cells() const { return buckets; }
  std::size_t bytes() const;
  /// The cell coordinates of a point, clamped to the grid.
  void coords(const Vec3& p, std::int64_t& x, std::int64_t& y, std::int64_t& z) const;
  /// The bucket of a cell.
  std::size_t bucket(std::int64_t x, std::int64_t y, std::int64_t z) const {
    if (!hashed) return static_cast<std::size_t>(x + nx * (y + ny * z));
    std::uint64_t k = static_cast<std::uint64_t>(x) * 0x9E3779B97F4A7C15ull ^ static_cast<std::uint64_t>(y) * 0xC2B2AE3D27D4EB4Full ^
                      static_cast<std::uint64_t>(z) * 0x165667B19E3779F9ull;
    k ^= k >> 29;
    return static_cast<std::size_t>(k & (buckets - 1));
  }
  /// Call f(bucket) once for each distinct bucket of the cells [x0, x1] x [y0, y1] x [z0, z1]
  /// (already clamped to the grid); `scratch` holds the hashed case's list.
  template <class F>
  void each_bucket(std::int64_t x0, std::int64_t x1, std::int64_t y0, std::int64_t y1, std::int64_t z0, std::int64_t z1,
                   std::vector<std::size_t>& scratch, F&& f) const {
    if (!hashed) {
      for (std::int64_t z = z0; z <= z1; ++z)
        for (std::int64_t y = y0; y <= y1; ++y)
          for (std::int64_t x = x0; x <= x1; ++x) f(bucket(x, y, z));
      return;
    }
    scratch.clear();
    for (std::int64_t z = z0; z <= z1; ++z)
      for (std::int64_t y = y0; y <= y1; ++y)
        for (std::int64_t x = x0; x <= x1; ++x) scratch.push_back(bucket(x, y, z));
    std::sort(scratch.begin(), scratch.end());
    scratch.erase(std::unique(scratch.begin(), scratch.end()), scratch.end());
    for (std::size_t b : scratch) f(b);
  }
};

/// Half neighbour list in compressed rows: row i lists partners j > i.
struct PairList {
  std::vector<std::int32_t> start;                 ///< size n+1; the pairs of row i are [start[i], start[i+1])
  std::vector<std::int32_t> other;                 ///< partner row j of each pair
  std::vector<std::vector<std::int32_t>> scratch;  ///< per-block partner buffers, kept to reuse their memory

  std::size_t size() const { return other.size(); }
  std::size_t bytes() const;
};

/// A ball larger than this many times the median radius is "large": the grid is sized by the
/// others and each large ball searches the cells within its own reach (a two-level search).
constexpr double kLargeRadius = 3.0;

/// The radius the grid's cells are sized by (edge 2 r + skin), the boundary of the two size
/// classes: of the largest radius, the radii at quantiles from the median up, and the largest
/// radius up to kLargeRadius times the median, the one with the least estimated search work for
/// these balls (a small row scans 27 cells; a larger ball searches the cells within its own
/// reach). Equal radii give the largest. The list found is the same whatever the choice.
double grid_radius(const std::vector<double>& radius, const std::vector<Vec3>& pos, double skin);

/// The radius of the cells the rows are renumbered along: the largest radius, or, when some
/// balls are larger than kLargeRadius times the median, the largest of the others.
double renumber_radius(const std::vector<double>& radius);

/// Build the half list from a binned grid: pairs with |xi - xj| < ri + rj + skin. Balls whose
/// radius exceeds (cell edge - skin) / 2 search the cells within their own reach. With
/// `skip_same_owner`, members of one clump (same owner >= 0) are never paired.
void build_pair_list(const Balls& balls, const CellGrid& grid, double skin, PairList& out, bool skip_same_owner = false);

/// The same list by brute force (for tests).
void build_pair_list_brute(const Balls& balls, double skin, PairList& out);

}  // namespace scree
