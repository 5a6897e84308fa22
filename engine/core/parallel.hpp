#pragma once
// Parallel loops over rows or objects (OpenMP), shared by the World's passes. Every loop gives
// the same result on any thread count: items are independent, max is exact, and sums run in
// fixed blocks.
#include <algorithm>
#include <cstddef>

namespace scree {

/// Below this many items a loop over balls runs on one thread: fork/join would cost more than
/// the work. A loop over heavier items (clumps, mesh rows) passes its own threshold.
constexpr std::size_t kParMin = 2048;
/// A clump's pass (a rigid-body step, its members' poses) costs tens of ball rows: fork sooner.
constexpr std::size_t kClumpParMin = 64;

// the loops stay out of OpenMP entirely for small n: even an if(false) region makes libgomp
// resize its thread pool, which costs system calls on every step of a small world

/// f(i) for i in [0, n), in parallel when n > min_items.
template <class F>
void par_for(std::size_t n, F&& f, std::size_t min_items = kParMin) {
  if (n > min_items) {
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < n; ++i) f(i);
  } else {
    for (std::size_t i = 0; i < n; ++i) f(i);
  }
}

/// As par_for, with a max-reduction of what f returns (0 for n = 0).
template <class F>
double par_max(std::size_t n, F&& f, bool dynamic = false, std::size_t min_items = kParMin) {
  double m = 0;
  if (n > min_items) {
    if (dynamic) {
#pragma omp parallel for schedule(dynamic, 256) reduction(max : m)
      for (std::size_t i = 0; i < n; ++i) m = std::max(m, f(i));
    } else {
#pragma omp parallel for schedule(static) reduction(max : m)
      for (std::size_t i = 0; i < n; ++i) m = std::max(m, f(i));
    }
  } else {
    for (std::size_t i = 0; i < n; ++i) m = std::max(m, f(i));
  }
  return m;
}

/// The sum of f(i), in fixed blocks so the result does not depend on the thread count.
template <class F>
double det_sum(std::size_t n, F&& f, std::size_t min_items = kParMin) {
  constexpr std::size_t kBlocks = 64;
  double part[kBlocks] = {};
  auto block = [&](std::size_t b) {
    const std::size_t lo = n * b / kBlocks, hi = n * (b + 1) / kBlocks;
    double s = 0;
    for (std::size_t i = lo; i < hi; ++i) s += f(i);
    part[b] = s;
  };
  if (n > min_items) {
#pragma omp parallel for schedule(static)
    for (std::size_t b = 0; b < kBlocks; ++b) block(b);
  } else {
    for (std::size_t b = 0; b < kBlocks; ++b) block(b);
  }
  double s = 0;
  for (double v : part) s += v;
  return s;
}

}  // namespace scree
