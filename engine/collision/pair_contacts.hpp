#pragma once
// Ball-ball contacts: the neighbour list (a half list in compressed rows, neighbors.hpp), the
// per-pair history and results, and the previous build's lists that carry histories over a
// rebuild. The World's pair-forces phase reads and writes these arrays.
#include <algorithm>
#include <cstdint>
#include <memory>
#include <vector>

#include "engine/collision/carry.hpp"
#include "engine/collision/neighbors.hpp"
#include "engine/contact/frame.hpp"
#include "engine/core/energy.hpp"
#include "engine/state/balls.hpp"

namespace scree::io {
class ByteWriter;
class ByteReader;
}  // namespace scree::io

namespace scree {

struct PairContacts {
  CellGrid grid;
  PairList list;
  std::vector<ContactHistory> hist;  ///< per pair: shear history (model-defined, frame.hpp)
  std::vector<std::uint8_t> touch;   ///< per pair: touching at the last evaluation
  std::vector<ContactAux> aux;       ///< per pair: extra history, only while some pair's model needs it
  /// A pair of the force loop's lower half whose partner is in the upper half: its force on i
  /// and torque on j, added to j after both halves.
  struct CrossLoad {
    std::int32_t k, j;
    Vec3 f, tj;
  };
  std::vector<CrossLoad> cross;                  ///< the last evaluation's cross pairs (scratch of the force pass)
  std::vector<double> row_fn;                    ///< per ball: sum of |normal force| of its pairs as i and its walls
  std::size_t split = 0;                         ///< first row of the upper half of the force loop
  std::vector<std::uint32_t> row_cost;           ///< prefix sums of the estimated pair work per row (scratch)
  std::vector<double> e_strain, e_damp, e_fric;  ///< per pair energy terms, only while energy is tracked
  std::vector<std::int64_t> old_ids;             ///< ball ids by row at the last build
  HistoryCarry carry;                            ///< the last build's touching contacts, over a rebuild

  std::size_t size() const { return list.other.size(); }
  std::size_t touching() const;

  // the rebuild, in the order World::update_neighbors calls it
  /// Add the per-pair dissipation to the ledger's totals (before the arrays are rebuilt).
  void fold_dissipation(Energy& acc) const;
  /// Keep the touching histories under stable keys (rows are about to move).
  void collect_keyed();
  /// Keep the touching histories by row and partner (no row moved: merge later).
  void collect_rows();
  /// The new list from the grid, the split of the force loop, and fresh per-pair arrays.
  void build(const Balls& balls, double skin, bool clumps, bool need_aux, bool tracking);
  /// Histories from the keyed store (after collect_keyed).
  void carry_keyed(const std::vector<std::int64_t>& ids, bool need_aux);
  /// Histories by merging each row's new sorted partners with its kept ones (after collect_rows).
  void merge_rows(bool need_aux);
  /// Heap bytes of the list and the per-pair arrays (the grid and the previous build apart).
  std::size_t bytes() const;
  /// Heap bytes of the last build's touching contacts, kept for the carry-over.
  std::size_t previous_bytes() const;
  void save(io::ByteWriter& w) const;
  /// Restores the list and histories; sizes the scratch buffers for it.
  void load(io::ByteReader& r);
};

}  // namespace scree
