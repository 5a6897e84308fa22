#include "engine/state/ball_store.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "engine/core/error.hpp"
#include "engine/core/log.hpp"
#include "engine/core/memory.hpp"
#include "engine/io/checkpoint.hpp"

namespace scree {

std::size_t BallStore::add_row() {
  ++layout_;
  const std::size_t i = push_back_default();
  owner[i] = -1;
  id[i] = next_id_++;
  std::int32_t s;
  if (!free_slots_.empty()) {
    s = free_slots_.back();
    free_slots_.pop_back();
  } else {
    s = static_cast<std::int32_t>(row_of_slot_.size());
    row_of_slot_.push_back(-1);
    gen_of_slot_.push_back(0);
    deleted_id_.push_back(-1);
    deleted_step_.push_back(-1);
  }
  row_of_slot_[static_cast<std::size_t>(s)] = static_cast<std::int32_t>(i);
  slot[i] = s;
  return i;
}

bool BallStore::alive(Handle h) const {
  return h.slot >= 0 && static_cast<std::size_t>(h.slot) < row_of_slot_.size() && gen_of_slot_[static_cast<std::size_t>(h.slot)] == h.gen &&
         row_of_slot_[static_cast<std::size_t>(h.slot)] >= 0;
}

std::size_t BallStore::row(Handle h) const {
  if (!alive(h)) {
    if (h.slot >= 0 && static_cast<std::size_t>(h.slot) < row_of_slot_.size()) {
      // the slot may have been reused; the handle still names the ball it was made for only if gen matches
      const auto s = static_cast<std::size_t>(h.slot);
      if (gen_of_slot_[s] == h.gen + 1 || row_of_slot_[s] < 0)
        throw Error(strf("ball %lld was deleted at step %lld", static_cast<long long>(deleted_id_[s]), static_cast<long long>(deleted_step_[s])));
    }
    throw Error("stale ball handle (the ball was deleted)");
  }
  return static_cast<std::size_t>(row_of_slot_[static_cast<std::size_t>(h.slot)]);
}

void BallStore::queue_delete(std::int32_t s) {
  if (std::find(pending_delete_.begin(), pending_delete_.end(), s) == pending_delete_.end()) pending_delete_.push_back(s);
}

bool BallStore::apply_deletions(std::int64_t step) {
  if (pending_delete_.empty()) return false;
  ++layout_;
  std::sort(pending_delete_.begin(), pending_delete_.end());
  for (std::int32_t sl : pending_delete_) {
    const auto s = static_cast<std::size_t>(sl);
    const std::int32_t r = row_of_slot_[s];
    if (r < 0) continue;
    deleted_id_[s] = id[static_cast<std::size_t>(r)];
    deleted_step_[s] = step;
    const std::size_t last = size() - 1;
    const std::int32_t moved_slot = slot[last];
    swap_remove(static_cast<std::size_t>(r));
    if (static_cast<std::size_t>(r) != last) row_of_slot_[static_cast<std::size_t>(moved_slot)] = r;
    row_of_slot_[s] = -1;
    ++gen_of_slot_[s];
    free_slots_.push_back(sl);
  }
  pending_delete_.clear();
  return true;
}

void BallStore::permute_rows(const std::vector<std::int32_t>& perm) {
  ++layout_;
  permute(perm);
  for (std::size_t r = 0; r < size(); ++r) row_of_slot_[static_cast<std::size_t>(slot[r])] = static_cast<std::int32_t>(r);
}

void BallStore::save(io::ByteWriter& w) const {
#define SCREE_SAVE_FIELD(name, type, comps, unit, flags, doc) w.put_vec(name);
  SCREE_BALL_FIELDS(SCREE_SAVE_FIELD)
#undef SCREE_SAVE_FIELD
  w.put_vec(row_of_slot_);
  w.put_vec(gen_of_slot_);
  w.put_vec(deleted_id_);
  w.put_vec(deleted_step_);
  w.put_vec(free_slots_);
  w.put_vec(pending_delete_);
  w.put(next_id_);
}

void BallStore::load(io::ByteReader& r) {
  ++layout_;
#define SCREE_LOAD_FIELD(name, type, comps, unit, flags, doc) r.get_vec(name);
  SCREE_BALL_FIELDS(SCREE_LOAD_FIELD)
#undef SCREE_LOAD_FIELD
  r.get_vec(row_of_slot_);
  r.get_vec(gen_of_slot_);
  r.get_vec(deleted_id_);
  r.get_vec(deleted_step_);
  r.get_vec(free_slots_);
  r.get_vec(pending_delete_);
  next_id_ = r.get<std::int64_t>();
  // every row the same length; the slot map and its row map inverse to each other
  const io::LoadCheck check(r.what());
  const std::size_t n = size(), slots = row_of_slot_.size();
#define SCREE_CHECK_FIELD(name, type, comps, unit, flags, doc) check.size("balls." #name, name, n);
  SCREE_BALL_FIELDS(SCREE_CHECK_FIELD)
#undef SCREE_CHECK_FIELD
  check.size("balls.gen_of_slot", gen_of_slot_, slots);
  check.size("balls.deleted_id", deleted_id_, slots);
  check.size("balls.deleted_step", deleted_step_, slots);
  check.indices("balls.slot", slot, 0, static_cast<long long>(slots));
  check.indices("balls.row_of_slot", row_of_slot_, -1, static_cast<long long>(n));
  for (std::size_t i = 0; i < n; ++i)
    if (row_of_slot_[static_cast<std::size_t>(slot[i])] != static_cast<std::int32_t>(i))
      check.fail(strf("balls.row_of_slot[%d]", slot[i]), std::to_string(row_of_slot_[static_cast<std::size_t>(slot[i])]),
                 strf("ball row %zu holds that slot", i));
  for (std::size_t s = 0; s < slots; ++s)
    if (row_of_slot_[s] >= 0 && slot[static_cast<std::size_t>(row_of_slot_[s])] != static_cast<std::int32_t>(s))
      check.fail(strf("balls.row_of_slot[%zu]", s), std::to_string(row_of_slot_[s]), "that row holds another slot");
  check.indices("balls.free_slots", free_slots_, 0, static_cast<long long>(slots));
  for (std::size_t k = 0; k < free_slots_.size(); ++k)
    if (row_of_slot_[static_cast<std::size_t>(free_slots_[k])] >= 0)
      check.fail(strf("balls.free_slots[%zu]", k), std::to_string(free_slots_[k]), "a free slot holds no ball");
  check.indices("balls.pending_delete", pending_delete_, 0, static_cast<long long>(slots));
  // the numbers the step reads before any check of its own
  for (std::size_t i = 0; i < n; ++i) {
    const std::string row = strf("[%zu]", i);
    if (!(radius[i] > 0) || !std::isfinite(radius[i])) check.fail("balls.radius" + row, strf("%g", radius[i]), "a radius is finite and > 0");
    check.finite("balls.mass" + row, mass[i], 0);
    check.finite("balls.inv_mass" + row, inv_mass[i], 0);
    check.finite("balls.inv_inertia" + row, inv_inertia[i], 0);
    if (!(id[i] > 0 && id[i] < next_id_))
      check.fail("balls.id" + row, std::to_string(id[i]), strf("an id is from 1 to %lld", static_cast<long long>(next_id_ - 1)));
  }
  check.finite_all("balls.pos", pos);
  check.finite_all("balls.pos0", pos0);
  check.finite_all("balls.vel", vel);
  check.finite_all("balls.spin", spin);
  check.finite_all("balls.force", force);
  check.finite_all("balls.torque", torque);
}

std::size_t BallStore::handle_bytes() const {
  return capacity_bytes(row_of_slot_, gen_of_slot_, deleted_id_, deleted_step_, free_slots_, pending_delete_);
}

}  // namespace scree
