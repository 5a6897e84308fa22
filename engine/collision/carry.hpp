#pragma once
// The touching contacts of the last neighbour build, kept over a rebuild so that their shear
// histories carry over to the new list. Only touching contacts are kept (about half of the
// listed pairs), each once: a key and its history, plus the extra history of models that need it.
// Two forms:
//  - by row, when no ball row moved since the last build: `start` gives each old row's entries,
//    keyed by the partner (a ball row or a plane index) in ascending order, so that each new
//    row's sorted partners merge with them in one pass;
//  - keyed, when rows moved (reordering, additions, deletions): keys of stable ids, sorted, found
//    by binary search.
#include <algorithm>
#include <cstdint>
#include <numeric>
#include <vector>

#include "engine/contact/frame.hpp"
#include "engine/core/memory.hpp"

namespace scree {

/// The key of a contact between two stable ids (ball-ball: lower id first; ball-wall: ball, wall).
inline std::uint64_t contact_key(std::int64_t a, std::int64_t b) { return (static_cast<std::uint64_t>(a) << 32) ^ static_cast<std::uint64_t>(b); }

struct CarryEntry {
  std::uint64_t key;  ///< by row: the partner; keyed: contact_key of the stable ids
  ContactHistory h;
};

struct HistoryCarry {
  bool keyed = false;
  std::vector<std::int32_t> start;  ///< by row: entries of old row i are [start[i], start[i + 1]); empty when keyed
  std::vector<CarryEntry> entries;
  std::vector<ContactAux> aux;      ///< parallel to entries, only while the contacts had extra history
  std::vector<std::int32_t> order;  ///< scratch of sort()

  /// Forget every entry (the buffers are kept for the next build).
  void clear(bool keyed_form) {
    keyed = keyed_form;
    start.clear();
    entries.clear();
    aux.clear();
  }
  bool empty() const { return entries.empty(); }
  void push(std::uint64_t key, const ContactHistory& h, const std::vector<ContactAux>& from, std::size_t k) {
    entries.push_back({key, h});
    if (!from.empty()) aux.push_back(from[k]);
  }
  /// Keyed form: sort the entries (and their aux) by key.
  void sort() {
    if (aux.empty()) {
      std::sort(entries.begin(), entries.end(), [](const CarryEntry& x, const CarryEntry& y) { return x.key < y.key; });
      return;
    }
    order.resize(entries.size());
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(),
              [&](std::int32_t x, std::int32_t y) { return entries[static_cast<std::size_t>(x)].key < entries[static_cast<std::size_t>(y)].key; });
    std::vector<CarryEntry> e(entries.size());
    std::vector<ContactAux> a(aux.size());
    for (std::size_t q = 0; q < order.size(); ++q) {
      e[q] = entries[static_cast<std::size_t>(order[q])];
      a[q] = aux[static_cast<std::size_t>(order[q])];
    }
    entries.swap(e);
    aux.swap(a);
  }
  /// Keyed form: the index of `key`'s entry, or -1.
  std::int64_t find(std::uint64_t key) const {
    auto it = std::lower_bound(entries.begin(), entries.end(), key, [](const CarryEntry& x, std::uint64_t v) { return x.key < v; });
    return (it != entries.end() && it->key == key) ? it - entries.begin() : -1;
  }
  std::size_t bytes() const { return capacity_bytes(start, entries, aux, order); }
};

}  // namespace scree
