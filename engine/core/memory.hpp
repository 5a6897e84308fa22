#pragma once
// Heap bytes held by containers, for w:memory(): capacity, not size, so that what a build keeps
// for reuse is counted too.
#include <cstddef>

namespace scree {

/// Bytes of the buffers of the given vectors (their capacities), summed.
template <class... V>
std::size_t capacity_bytes(const V&... v) {
  return ((v.capacity() * sizeof(typename V::value_type)) + ... + std::size_t{0});
}

/// Make room for n elements, with a quarter more when the buffer must grow: a list that grows a
/// little at every rebuild (a bed settling) would otherwise be reallocated to its exact size each
/// time, and every new buffer faults in fresh pages. Pages reserved and never written stay out
/// of the resident memory.
template <class V>
void reserve_grow(V& v, std::size_t n) {
  if (v.capacity() < n) v.reserve(n + n / 4);
}

/// v.assign(n, x) into a buffer grown as reserve_grow grows it.
template <class V>
void assign_grow(V& v, std::size_t n, const typename V::value_type& x) {
  reserve_grow(v, n);
  v.assign(n, x);
}

}  // namespace scree
