#include "engine/collision/pair_contacts.hpp"

#include <algorithm>

#include "engine/core/log.hpp"
#include "engine/core/memory.hpp"
#include "engine/core/parallel.hpp"
#include "engine/io/checkpoint.hpp"

namespace scree {

static_assert(io::kBlittable<ContactHistory>);
static_assert(io::kBlittable<ContactAux>);

std::size_t PairContacts::touching() const {
  std::size_t c = 0;
  for (auto t : touch) c += t;
  return c;
}

void PairContacts::fold_dissipation(Energy& acc) const {
  for (double v : e_damp) acc.damping += v;
  for (double v : e_fric) acc.friction += v;
}

void PairContacts::collect_keyed() {
  carry.clear(true);
  for (std::size_t i = 0; i + 1 < list.start.size() && i < old_ids.size(); ++i) {
    for (std::int32_t k = list.start[i]; k < list.start[i + 1]; ++k) {
      const auto kk = static_cast<std::size_t>(k);
      if (!touch[kk]) continue;
      std::int64_t a = old_ids[i], b = old_ids[static_cast<std::size_t>(list.other[kk])];
      ContactHistory h = hist[kk];
      if (a > b) {  // store the shear state as seen from the lower id
        std::swap(a, b);
        h.shear = -h.shear;
      }
      carry.push(contact_key(a, b), h, aux, kk);
    }
  }
  carry.sort();
}

void PairContacts::collect_rows() {
  carry.clear(false);
  const std::size_t n = list.start.empty() ? 0 : list.start.size() - 1;
  carry.start.resize(n + 1);
  for (std::size_t i = 0; i < n; ++i) {
    carry.start[i] = static_cast<std::int32_t>(carry.entries.size());
    for (std::int32_t k = list.start[i]; k < list.start[i + 1]; ++k) {
      const auto kk = static_cast<std::size_t>(k);
      if (touch[kk]) carry.push(static_cast<std::uint64_t>(list.other[kk]), hist[kk], aux, kk);
    }
  }
  carry.start[n] = static_cast<std::int32_t>(carry.entries.size());
}

void PairContacts::build(const Balls& balls, double skin, bool clumps, bool need_aux, bool tracking) {
  const std::size_t n = balls.size();
  build_pair_list(balls, grid, skin, list, clumps);
  const std::size_t np = size();
  // the row that halves the work of the pair-force loop: a touching pair costs about four apart
  // ones (the weights are fixed numbers, so the split never depends on timing or threads)
  split = 0;
  if (n > 0) {
    std::vector<std::uint32_t>& cost = row_cost;
    cost.assign(n + 1, 0);
    for (std::size_t i = 0; i < n; ++i) {
      std::uint32_t c = 0;
      for (std::int32_t k = list.start[i]; k < list.start[i + 1]; ++k) {
        const auto j = static_cast<std::size_t>(list.other[static_cast<std::size_t>(k)]);
        const double rs = balls.radius[i] + balls.radius[j];
        c += (balls.pos[i] - balls.pos[j]).squaredNorm() < rs * rs ? 4u : 1u;
      }
      cost[i + 1] = cost[i] + c;
    }
    split = static_cast<std::size_t>(std::lower_bound(cost.begin(), cost.end(), cost[n] / 2) - cost.begin());
    split = std::min(split, n);
  }
  assign_grow(hist, np, ContactHistory{});
  assign_grow(touch, np, 0);
  if (need_aux)
    assign_grow(aux, np, ContactAux{});
  else
    aux.clear();
  if (tracking) {
    assign_grow(e_strain, np, 0.0);
    assign_grow(e_damp, np, 0.0);
    assign_grow(e_fric, np, 0.0);
  }
}

void PairContacts::carry_keyed(const std::vector<std::int64_t>& ids, bool need_aux) {
  if (!carry.keyed || carry.empty()) return;
  par_for(ids.size(), [&](std::size_t i) {
    for (std::int32_t k = list.start[i]; k < list.start[i + 1]; ++k) {
      const auto kk = static_cast<std::size_t>(k);
      std::int64_t a = ids[i], b = ids[static_cast<std::size_t>(list.other[kk])];
      const bool swapped = a > b;
      if (swapped) std::swap(a, b);
      const std::int64_t e = carry.find(contact_key(a, b));
      if (e < 0) continue;
      ContactHistory h = carry.entries[static_cast<std::size_t>(e)].h;
      if (swapped) h.shear = -h.shear;
      hist[kk] = h;
      touch[kk] = 1;
      if (need_aux && !carry.aux.empty()) aux[kk] = carry.aux[static_cast<std::size_t>(e)];
    }
  });
}

void PairContacts::merge_rows(bool need_aux) {
  if (carry.keyed || carry.empty()) return;
  const std::size_t n = std::min(list.start.empty() ? 0 : list.start.size() - 1, carry.start.empty() ? 0 : carry.start.size() - 1);
  par_for(n, [&](std::size_t i) {
    std::int32_t a = carry.start[i];
    const std::int32_t a_end = carry.start[i + 1];
    for (std::int32_t k = list.start[i]; k < list.start[i + 1] && a < a_end; ++k) {
      const auto j = static_cast<std::uint64_t>(list.other[static_cast<std::size_t>(k)]);
      while (a < a_end && carry.entries[static_cast<std::size_t>(a)].key < j) ++a;
      if (a < a_end && carry.entries[static_cast<std::size_t>(a)].key == j) {
        hist[static_cast<std::size_t>(k)] = carry.entries[static_cast<std::size_t>(a)].h;
        touch[static_cast<std::size_t>(k)] = 1;
        if (need_aux && !carry.aux.empty()) aux[static_cast<std::size_t>(k)] = carry.aux[static_cast<std::size_t>(a)];
      }
    }
  });
}

void PairContacts::save(io::ByteWriter& w) const {
  w.put_vec(list.start);
  w.put_vec(list.other);
  // two empty arrays where the reverse rows were (files written before keep them; load skips them)
  w.put_vec(std::vector<std::int32_t>{});
  w.put_vec(std::vector<std::int32_t>{});
  w.put_vec(hist);
  w.put_vec(touch);
  w.put_vec(aux);
  w.put_vec(row_fn);
  w.put<std::uint64_t>(split);
  w.put_vec(e_strain);
  w.put_vec(e_damp);
  w.put_vec(e_fric);
  w.put_vec(old_ids);
}

void PairContacts::load(io::ByteReader& r) {
  r.get_vec(list.start);
  r.get_vec(list.other);
  std::vector<std::int32_t> reverse_start, reverse_pair;  // files written before: the reverse rows, no longer used
  r.get_vec(reverse_start);
  r.get_vec(reverse_pair);
  r.get_vec(hist);
  r.get_vec(touch);
  r.get_vec(aux);
  r.get_vec(row_fn);
  split = r.get<std::uint64_t>();
  r.get_vec(e_strain);
  r.get_vec(e_damp);
  r.get_vec(e_fric);
  r.get_vec(old_ids);
  // a half list over the rows of its build (old_ids): partners above their row, reverse rows
  // that name pairs of the list, per-pair arrays of the list's length
  const io::LoadCheck check(r.what());
  const std::size_t np = size(), rows = check.rows("pairs.start", list.start, np);
  check.size("pairs.old_ids", old_ids, rows);
  for (std::size_t i = 0; i < rows; ++i)
    for (std::int32_t k = list.start[i]; k < list.start[i + 1]; ++k) {
      const std::int32_t j = list.other[static_cast<std::size_t>(k)];
      if (j <= static_cast<std::int32_t>(i) || j >= static_cast<std::int32_t>(rows) ||
          (k > list.start[i] && j <= list.other[static_cast<std::size_t>(k) - 1]))
        check.fail(strf("pairs.other[%d]", k), std::to_string(j),
                   strf("a partner of row %zu is a row from %zu to %zu, ascending", i, i + 1, rows - 1));
    }
  check.size("pairs.hist", hist, np);
  check.size("pairs.touch", touch, np);
  check.size_or_empty("pairs.aux", aux, np);
  check.size_or_empty("pairs.e_strain", e_strain, np);
  check.size_or_empty("pairs.e_damp", e_damp, np);
  check.size_or_empty("pairs.e_fric", e_fric, np);
  if (split > rows) check.fail("pairs.split", std::to_string(split), strf("it must be from 0 to %zu", rows));
}

std::size_t PairContacts::bytes() const {
  return list.bytes() + capacity_bytes(hist, touch, aux, cross, row_fn, row_cost, e_strain, e_damp, e_fric, old_ids);
}

std::size_t PairContacts::previous_bytes() const { return carry.bytes(); }

}  // namespace scree
