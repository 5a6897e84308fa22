#include "engine/collision/neighbors.hpp"
#include "engine/core/memory.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>

namespace scree {

void CellGrid::build(const std::vector<Vec3>& pos, double min_h) {
  const std::size_t n = pos.size();
  Vec3 lo = Vec3::Constant(kInf), hi = Vec3::Constant(-kInf);
  for (const Vec3& p : pos) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  if (n == 0) lo = hi = Vec3::Zero();
  h = std::max(min_h, 1e-12);
  // a ball at a non-finite position (the step's checks stop the run right after this build)
  // must not make the extent NaN: one cell holds all
  if (!(hi - lo).allFinite() || !std::isfinite(h)) {
    origin = Vec3::Zero();
    nx = ny = nz = 1;
    hashed = false;
    buckets = 1;
    cell_of.assign(n, 0);
    start.assign(2, 0);
    start[1] = static_cast<std::int32_t>(n);
    order.resize(n);
    for (std::size_t i = 0; i < n; ++i) order[i] = static_cast<std::int32_t>(i);
    return;
  }
  origin = lo;
  // cells per axis, held below 2^40 (positions lie within 1e9 m, so only a cell edge under
  // 1e-3 mm could reach it) so that the hashing's products stay exact
  auto count = [&](double e) { return static_cast<std::int64_t>(std::min(std::floor(e / h), 1099511627775.0)) + 1; };
  nx = count(hi.x() - lo.x());
  ny = count(hi.y() - lo.y());
  nz = count(hi.z() - lo.z());
  // dense while the box holds at most ~2 cells per ball; hashed buckets beyond
  const double cap = std::max<double>(2.0 * static_cast<double>(n), 64.0);
  const double dense = static_cast<double>(nx) * static_cast<double>(ny) * static_cast<double>(nz);
  hashed = dense > cap;
  if (hashed) {
    buckets = 64;
    while (static_cast<double>(buckets) < cap) buckets *= 2;
  } else {
    buckets = static_cast<std::size_t>(dense);
  }
  cell_of.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    std::int64_t x, y, z;
    coords(pos[i], x, y, z);
    cell_of[i] = static_cast<std::int32_t>(bucket(x, y, z));
  }
  // counting sort keeps ascending row order within each bucket
  start.assign(buckets + 1, 0);
  for (std::size_t i = 0; i < n; ++i) ++start[static_cast<std::size_t>(cell_of[i]) + 1];
  for (std::size_t c = 0; c < buckets; ++c) start[c + 1] += start[c];
  order.resize(n);
  std::vector<std::int32_t> fill(start.begin(), start.end() - 1);
  for (std::size_t i = 0; i < n; ++i) order[static_cast<std::size_t>(fill[static_cast<std::size_t>(cell_of[i])]++)] = static_cast<std::int32_t>(i);
}

std::vector<std::int32_t> CellGrid::spatial_order(const std::vector<Vec3>& pos) const {
  if (!hashed) return order;
  struct Key {
    std::int64_t z, y, x;
    std::int32_t row;
  };
  std::vector<Key> keys(pos.size());
  for (std::size_t i = 0; i < pos.size(); ++i) {
    coords(pos[i], keys[i].x, keys[i].y, keys[i].z);
    keys[i].row = static_cast<std::int32_t>(i);
  }
  std::sort(keys.begin(), keys.end(), [](const Key& a, const Key& b) {
    if (a.z != b.z) return a.z < b.z;
    if (a.y != b.y) return a.y < b.y;
    if (a.x != b.x) return a.x < b.x;
    return a.row < b.row;
  });
  std::vector<std::int32_t> out(keys.size());
  for (std::size_t i = 0; i < keys.size(); ++i) out[i] = keys[i].row;
  return out;
}

void CellGrid::coords(const Vec3& p, std::int64_t& x, std::int64_t& y, std::int64_t& z) const {
  const double inv_h = 1.0 / h;
  auto c = [&](double v, double o, std::int64_t m) {
    const double f = std::floor((v - o) * inv_h);
    return !(f > 0) ? std::int64_t{0} : f >= static_cast<double>(m - 1) ? m - 1 : static_cast<std::int64_t>(f);  // NaN: 0
  };
  x = c(p.x(), origin.x(), nx);
  y = c(p.y(), origin.y(), ny);
  z = c(p.z(), origin.z(), nz);
}

double renumber_radius(const std::vector<double>& radius) {
  double rmax = 0;
  for (double r : radius) rmax = std::max(rmax, r);
  if (radius.size() < 2) return rmax;
  // the median by selection on a copy (a renumbering is rarer still than a build)
  std::vector<double> r(radius);
  auto mid = r.begin() + static_cast<std::ptrdiff_t>(r.size() / 2);
  std::nth_element(r.begin(), mid, r.end());
  const double limit = kLargeRadius * *mid;
  if (rmax <= limit) return rmax;
  double cut = 0;
  for (double q : radius)
    if (q <= limit) cut = std::max(cut, q);
  return cut;
}

double grid_radius(const std::vector<double>& radius, const std::vector<Vec3>& pos, double skin) {
  const std::size_t n = radius.size();
  double rmin = kInf, rmax = 0;
  for (double r : radius) {
    rmin = std::min(rmin, r);
    rmax = std::max(rmax, r);
  }
  if (n < 2 || pos.size() != n || !(rmin < rmax)) return rmax;  // equal radii: nothing to choose
  // the radii at a few quantiles from the median up (selection on a copy: a build is rare next
  // to the steps between builds), and the two-class rule's cut, kLargeRadius x the median
  std::vector<double> r(radius);
  auto at = [&](double q) {
    auto it = r.begin() + static_cast<std::ptrdiff_t>(std::min(n - 1, static_cast<std::size_t>(q * static_cast<double>(n))));
    std::nth_element(r.begin(), it, r.end());
    return *it;
  };
  const double median = at(0.5);
  std::vector<double> cand{rmax};
  for (double q : {0.5, 0.6, 0.7, 0.8, 0.9, 0.95, 0.99}) cand.push_back(at(q));
  double cut = 0;
  for (double q : radius)
    if (q <= kLargeRadius * median) cut = std::max(cut, q);
  cand.push_back(cut);
  // the extent of the balls (finite ones)
  Vec3 lo = Vec3::Constant(kInf), hi = Vec3::Constant(-kInf);
  for (const Vec3& p : pos)
    if (p.allFinite()) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
  if (!(hi - lo).allFinite()) return rmax;
  // balls per unit volume where they are packed: the mean over the extent, or, when that is
  // emptier (a stray ball far away), a packing of 60 % of the balls' mean volume
  double vol = 0;
  for (double q : radius) vol += 4.0 / 3.0 * kPi * q * q * q;
  const double packed = 0.6 * static_cast<double>(n) / std::max(vol, 1e-300);
  // the estimated work of one build for a class boundary rb: a small row scans its 27 cells, a
  // large row the cells within its reach, twice (its own row and its small partners'), each cell
  // visit costing about one ball scanned (four when the cells are hashed)
  auto cost = [&](double rb) {
    const double h = 2 * rb + skin;
    if (!(h > 0)) return kInf;
    const Vec3 e = (hi - lo).cwiseMax(Vec3::Constant(h));
    const double cells = (std::floor(e.x() / h) + 1) * (std::floor(e.y() / h) + 1) * (std::floor(e.z() / h) + 1);
    const double visit = cells > std::max(2.0 * static_cast<double>(n), 64.0) ? 4.0 : 1.0;
    const double density = std::max(static_cast<double>(n) / (e.x() * e.y() * e.z()), packed);
    const double per_cell = std::min(static_cast<double>(n), density * h * h * h);
    double c = 0;
    for (double q : radius) {
      if (q <= rb) {
        c += 27 * (visit + per_cell);
      } else {
        const double m = 2 * (q + rmax + skin) / h + 1;
        c += 2 * m * m * m * (visit + per_cell);
      }
    }
    return c;
  };
  // the cheapest boundary; a tie keeps the larger (fewer large balls)
  std::sort(cand.begin(), cand.end(), std::greater<double>());
  double best = rmax, best_cost = cost(rmax);
  for (double rb : cand) {
    if (rb < median) continue;
    const double c = cost(rb);
    if (c < best_cost) best = rb, best_cost = c;
  }
  return best;
}

namespace {

// The cells a sphere of reach `reach` around p can touch, clamped to the grid.
struct CellBox {
  std::int64_t x0, x1, y0, y1, z0, z1;
};
CellBox cells_within(const CellGrid& g, const Vec3& p, double reach) {
  CellBox b{};
  g.coords(p - Vec3::Constant(reach), b.x0, b.y0, b.z0);
  g.coords(p + Vec3::Constant(reach), b.x1, b.y1, b.z1);
  return b;
}

}  // namespace

void build_pair_list(const Balls& balls, const CellGrid& grid, double skin, PairList& out, bool skip_same_owner) {
  const std::size_t n = balls.size();
  const std::int32_t* owner = skip_same_owner ? balls.owner.data() : nullptr;
  const auto& pos = balls.pos;
  const auto& rad = balls.radius;
  out.start.assign(n + 1, 0);
  // Two size classes. A pair of small balls (r <= (h - skin) / 2) is found in the 27 cells
  // around the row's cell. A large ball searches every cell within its own reach, and hands the
  // small partners with a lower row to those rows (`extra`), so every row still lists exactly
  // its partners j > i, ascending. With the grid sized by the largest radius there are no
  // large balls and this is the plain 27-cell search.
  const double r_small = 0.5 * (grid.h - skin) * (1 + 1e-9);  // the tolerance keeps a grid sized by the largest radius one-level
  double rmax = 0;
  for (double r : rad) rmax = std::max(rmax, r);
  std::vector<std::int32_t> large;
  for (std::size_t i = 0; i < n; ++i)
    if (rad[i] > r_small) large.push_back(static_cast<std::int32_t>(i));
  auto partner = [&](std::size_t i, std::size_t j) {
    if (owner && owner[i] >= 0 && owner[i] == owner[j]) return false;
    const double reach = rad[i] + rad[j] + skin;
    return (pos[i] - pos[j]).squaredNorm() < reach * reach;
  };
  // around a large ball: every ball within its reach, by cells
  auto around = [&](std::size_t i, std::vector<std::size_t>& scratch, auto&& take) {
    const CellBox b = cells_within(grid, pos[i], rad[i] + rmax + skin);
    grid.each_bucket(b.x0, b.x1, b.y0, b.y1, b.z0, b.z1, scratch, [&](std::size_t cc) {
      for (std::int32_t s = grid.start[cc]; s < grid.start[cc + 1]; ++s) {
        const auto j = static_cast<std::size_t>(grid.order[static_cast<std::size_t>(s)]);
        if (j != i && partner(i, j)) take(j);
      }
    });
  };
  // the large partners of small rows: (small row, large row) with small < large, by small row
  std::vector<std::pair<std::int32_t, std::int32_t>> extra;
  std::vector<std::size_t> scratch0;
  for (std::int32_t l : large)
    around(static_cast<std::size_t>(l), scratch0, [&](std::size_t j) {
      if (static_cast<std::int32_t>(j) < l && rad[j] <= r_small) extra.emplace_back(static_cast<std::int32_t>(j), l);
    });
  std::sort(extra.begin(), extra.end());
  // contiguous blocks of rows are searched independently and joined in order, so the list is
  // the same for any thread count (and for any number of blocks)
  const std::size_t nb = n > 2048 ? static_cast<std::size_t>(std::max(1, omp_get_max_threads())) * 4 : 1;
  // fresh buffers every build would fault in new pages each time
  std::vector<std::vector<std::int32_t>>& part_other = out.scratch;
  part_other.resize(nb);
  auto search_block = [&](std::size_t blk) {
    const std::size_t lo = n * blk / nb, hi = n * (blk + 1) / nb;
    auto& mine = part_other[blk];
    std::vector<std::size_t> scratch;
    mine.clear();
    mine.reserve((hi - lo) * 8);
    auto ex = std::lower_bound(extra.begin(), extra.end(), std::make_pair(static_cast<std::int32_t>(lo), std::int32_t{-1}));
    for (std::size_t i = lo; i < hi; ++i) {
      const std::size_t row_begin = mine.size();
      if (rad[i] > r_small) {
        around(i, scratch, [&](std::size_t j) {
          if (j > i) mine.push_back(static_cast<std::int32_t>(j));
        });
      } else if (grid.hashed) {
        // the 27 cells around the row's cell, each distinct bucket once (a bucket may hold
        // other cells' balls too: the distance test drops them)
        std::int64_t cx, cy, cz;
        grid.coords(pos[i], cx, cy, cz);
        grid.each_bucket(std::max<std::int64_t>(cx - 1, 0), std::min(cx + 1, grid.nx - 1), std::max<std::int64_t>(cy - 1, 0),
                         std::min(cy + 1, grid.ny - 1), std::max<std::int64_t>(cz - 1, 0), std::min(cz + 1, grid.nz - 1), scratch,
                         [&](std::size_t cc) {
                           for (std::int32_t s = grid.start[cc]; s < grid.start[cc + 1]; ++s) {
                             const auto j = static_cast<std::size_t>(grid.order[static_cast<std::size_t>(s)]);
                             if (j <= i || rad[j] > r_small) continue;
                             if (partner(i, j)) mine.push_back(static_cast<std::int32_t>(j));
                           }
                         });
        for (; ex != extra.end() && static_cast<std::size_t>(ex->first) == i; ++ex) mine.push_back(ex->second);
      } else {
        const auto c = static_cast<std::int64_t>(grid.cell_of[i]);
        const std::int64_t cx = c % grid.nx, cy = (c / grid.nx) % grid.ny, cz = c / (grid.nx * grid.ny);
        for (std::int64_t dz = -1; dz <= 1; ++dz) {
          const std::int64_t z = cz + dz;
          if (z < 0 || z >= grid.nz) continue;
          for (std::int64_t dy = -1; dy <= 1; ++dy) {
            const std::int64_t y = cy + dy;
            if (y < 0 || y >= grid.ny) continue;
            for (std::int64_t dx = -1; dx <= 1; ++dx) {
              const std::int64_t x = cx + dx;
              if (x < 0 || x >= grid.nx) continue;
              const auto cc = static_cast<std::size_t>(x + grid.nx * (y + grid.ny * z));
              // a cell's rows ascend: start past row i (the rows are in space order, so most
              // cells lie wholly before or after it)
              const std::int32_t* s0 = grid.order.data() + grid.start[cc];
              const std::int32_t* s1 = grid.order.data() + grid.start[cc + 1];
              if (s0 == s1 || s1[-1] <= static_cast<std::int32_t>(i)) continue;
              if (*s0 <= static_cast<std::int32_t>(i)) s0 = std::upper_bound(s0, s1, static_cast<std::int32_t>(i));
              for (; s0 != s1; ++s0) {
                const auto j = static_cast<std::size_t>(*s0);
                if (rad[j] > r_small) continue;  // a large partner comes from `extra`
                if (partner(i, j)) mine.push_back(static_cast<std::int32_t>(j));
              }
            }
          }
        }
        for (; ex != extra.end() && static_cast<std::size_t>(ex->first) == i; ++ex) mine.push_back(ex->second);
      }
      // ascending partners make the list independent of the cell traversal order
      std::sort(mine.begin() + static_cast<std::ptrdiff_t>(row_begin), mine.end());
      out.start[i + 1] = static_cast<std::int32_t>(mine.size() - row_begin);
    }
  };
  if (nb > 1) {
#pragma omp parallel for schedule(dynamic, 1)
    for (std::size_t blk = 0; blk < nb; ++blk) search_block(blk);
  } else {
    search_block(0);
  }
  for (std::size_t i = 0; i < n; ++i) out.start[i + 1] += out.start[i];
  out.other.clear();
  reserve_grow(out.other, static_cast<std::size_t>(out.start[n]));
  for (auto& part : part_other) out.other.insert(out.other.end(), part.begin(), part.end());
}

void build_pair_list_brute(const Balls& balls, double skin, PairList& out) {
  const std::size_t n = balls.size();
  out.start.assign(n + 1, 0);
  out.other.clear();
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j) {
      const double reach = balls.radius[i] + balls.radius[j] + skin;
      if ((balls.pos[i] - balls.pos[j]).squaredNorm() < reach * reach) out.other.push_back(static_cast<std::int32_t>(j));
    }
    out.start[i + 1] = static_cast<std::int32_t>(out.other.size());
  }
}

std::size_t CellGrid::bytes() const { return capacity_bytes(cell_of, start, order); }

std::size_t PairList::bytes() const {
  std::size_t b = capacity_bytes(start, other, scratch);
  for (const auto& s : scratch) b += capacity_bytes(s);
  return b;
}

}  // namespace scree
