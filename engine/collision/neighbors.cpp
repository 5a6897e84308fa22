#include "engine/collision/neighbors.hpp"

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
  // cap the number of cells at ~2 per ball so a stray ball far away cannot blow up memory
  const double cap = std::max<double>(2.0 * static_cast<double>(n), 64.0);
  for (;;) {
    const Vec3 ext = (hi - lo) / h;
    const double cells = (std::floor(ext.x()) + 1) * (std::floor(ext.y()) + 1) * (std::floor(ext.z()) + 1);
    if (cells <= cap) break;
    h *= std::cbrt(cells / cap) * 1.01;
  }
  origin = lo;
  nx = static_cast<int>(std::floor((hi.x() - lo.x()) / h)) + 1;
  ny = static_cast<int>(std::floor((hi.y() - lo.y()) / h)) + 1;
  nz = static_cast<int>(std::floor((hi.z() - lo.z()) / h)) + 1;
  cell_of.resize(n);
  const double inv_h = 1.0 / h;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 r = (pos[i] - origin) * inv_h;
    const int cx = std::min(nx - 1, static_cast<int>(r.x()));
    const int cy = std::min(ny - 1, static_cast<int>(r.y()));
    const int cz = std::min(nz - 1, static_cast<int>(r.z()));
    cell_of[i] = cx + nx * (cy + ny * cz);
  }
  // counting sort keeps ascending row order within each cell
  start.assign(static_cast<std::size_t>(cells()) + 1, 0);
  for (std::size_t i = 0; i < n; ++i) ++start[static_cast<std::size_t>(cell_of[i]) + 1];
  for (std::size_t c = 0; c < static_cast<std::size_t>(cells()); ++c) start[c + 1] += start[c];
  order.resize(n);
  std::vector<std::int32_t> fill(start.begin(), start.end() - 1);
  for (std::size_t i = 0; i < n; ++i) order[static_cast<std::size_t>(fill[static_cast<std::size_t>(cell_of[i])]++)] = static_cast<std::int32_t>(i);
}

namespace {
// reverse rows: for each partner row, the pairs that name it, in pair order
void build_reverse(std::size_t n, PairList& out) {
  out.rstart.assign(n + 1, 0);
  for (std::int32_t j : out.other) ++out.rstart[static_cast<std::size_t>(j) + 1];
  for (std::size_t k = 0; k < n; ++k) out.rstart[k + 1] += out.rstart[k];
  out.rpair.resize(out.other.size());
  std::vector<std::int32_t> fill(out.rstart.begin(), out.rstart.end() - 1);
  for (std::size_t p = 0; p < out.other.size(); ++p)
    out.rpair[static_cast<std::size_t>(fill[static_cast<std::size_t>(out.other[p])]++)] = static_cast<std::int32_t>(p);
}
}  // namespace

void build_pair_list(const Balls& balls, const CellGrid& grid, double skin, PairList& out, bool skip_same_owner) {
  const std::size_t n = balls.size();
  const std::int32_t* owner = skip_same_owner ? balls.owner.data() : nullptr;
  const auto& pos = balls.pos;
  const auto& rad = balls.radius;
  out.start.assign(n + 1, 0);
  // each thread takes a contiguous block of rows; blocks are joined in order, so the list is
  // the same for any thread count
  // contiguous blocks of rows are searched independently and joined in order, so the list is
  // the same for any thread count (and for any number of blocks)
  const std::size_t nb = n > 2048 ? static_cast<std::size_t>(std::max(1, omp_get_max_threads())) * 4 : 1;
  // fresh buffers every build would fault in new pages each time
  std::vector<std::vector<std::int32_t>>& part_other = out.scratch;
  part_other.resize(nb);
  auto search_block = [&](std::size_t blk) {
    const std::size_t lo = n * blk / nb, hi = n * (blk + 1) / nb;
    auto& mine = part_other[blk];
    mine.clear();
    mine.reserve((hi - lo) * 8);
    for (std::size_t i = lo; i < hi; ++i) {
      const int c = grid.cell_of[i];
      const int cx = c % grid.nx, cy = (c / grid.nx) % grid.ny, cz = c / (grid.nx * grid.ny);
      const std::size_t row_begin = mine.size();
      for (int dz = -1; dz <= 1; ++dz) {
        const int z = cz + dz;
        if (z < 0 || z >= grid.nz) continue;
        for (int dy = -1; dy <= 1; ++dy) {
          const int y = cy + dy;
          if (y < 0 || y >= grid.ny) continue;
          for (int dx = -1; dx <= 1; ++dx) {
            const int x = cx + dx;
            if (x < 0 || x >= grid.nx) continue;
            const auto cc = static_cast<std::size_t>(x + grid.nx * (y + grid.ny * z));
            for (std::int32_t s = grid.start[cc]; s < grid.start[cc + 1]; ++s) {
              const std::int32_t j = grid.order[static_cast<std::size_t>(s)];
              if (static_cast<std::size_t>(j) <= i) continue;
              if (owner && owner[i] >= 0 && owner[i] == owner[j]) continue;
              const double reach = rad[i] + rad[static_cast<std::size_t>(j)] + skin;
              if ((pos[i] - pos[static_cast<std::size_t>(j)]).squaredNorm() < reach * reach) mine.push_back(j);
            }
          }
        }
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
  out.other.reserve(static_cast<std::size_t>(out.start[n]));
  for (auto& part : part_other) out.other.insert(out.other.end(), part.begin(), part.end());
  build_reverse(n, out);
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
  build_reverse(n, out);
}

}  // namespace scree
