#pragma once
// The ball store: the per-ball rows (the field table of balls.hpp) and the handles that name
// them. A Handle is {slot, generation}; the store maps slots to rows, keeps the generation of
// every slot and, for deleted balls, their id and the step they went. Deletions are queued and
// applied at the start of the next step.
#include <cstdint>
#include <vector>

#include "engine/core/types.hpp"
#include "engine/state/balls.hpp"

namespace scree::io {
class ByteWriter;
class ByteReader;
}  // namespace scree::io

namespace scree {

class BallStore : public Balls {
 public:
  /// Append a default row with a fresh id and a slot (a freed one first); returns its row.
  std::size_t add_row();
  bool alive(Handle h) const;
  /// The current row of a ball; throws scree::Error naming the ball if the handle is stale.
  std::size_t row(Handle h) const;
  Handle handle_of_row(std::size_t r) const {
    const std::int32_t s = slot[r];
    return Handle{s, gen_of_slot_[static_cast<std::size_t>(s)]};
  }
  Handle handle_of_slot(std::int32_t s) const { return Handle{s, gen_of_slot_[static_cast<std::size_t>(s)]}; }
  /// The row of a slot, or -1 when its ball was deleted.
  std::int32_t row_of_slot(std::int32_t s) const { return row_of_slot_[static_cast<std::size_t>(s)]; }
  std::uint32_t gen_of_slot(std::int32_t s) const { return gen_of_slot_[static_cast<std::size_t>(s)]; }
  std::size_t slot_count() const { return row_of_slot_.size(); }
  /// Queue a ball for removal at the next apply_deletions (once).
  void queue_delete(std::int32_t slot);
  bool deletions_pending() const { return !pending_delete_.empty(); }
  /// Remove the queued balls (swap-removal), recording their ids and `step`; true if any went.
  bool apply_deletions(std::int64_t step);
  /// Reorder the rows (new row k takes old row perm[k]); the slots follow.
  void permute_rows(const std::vector<std::int32_t>& perm);
  std::int64_t take_id() { return next_id_++; }
  /// Changes whenever a slot's row may change (a row added, rows removed or reordered, a load):
  /// a cache of rows looked up by slot (the clumps' member rows) is stale once it differs.
  std::uint64_t layout() const { return layout_; }

  void save(io::ByteWriter& w) const;
  void load(io::ByteReader& r);
  /// Heap bytes of the handle tables (slots, generations, the deleted ids).
  std::size_t handle_bytes() const;

 private:
  std::vector<std::int32_t> row_of_slot_;
  std::vector<std::uint32_t> gen_of_slot_;
  std::vector<std::int64_t> deleted_id_, deleted_step_;
  std::vector<std::int32_t> free_slots_;
  std::vector<std::int32_t> pending_delete_;  // slots
  std::int64_t next_id_ = 1;
  std::uint64_t layout_ = 0;
};

}  // namespace scree
