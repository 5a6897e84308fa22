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

}  // namespace scree
