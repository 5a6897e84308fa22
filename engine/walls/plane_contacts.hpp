#pragma once
// The planes and their contacts with balls. A ball's plane candidates are a compressed row
// (start/plane, listed when the centre is within r + skin of the plane), with per-contact
// history, results and energy terms in parallel arrays; the previous build's rows carry the
// histories over a rebuild.
#include <cstdint>
#include <vector>

#include "engine/collision/pair_contacts.hpp"
#include "engine/contact/frame.hpp"
#include "engine/core/energy.hpp"
#include "engine/state/balls.hpp"
#include "engine/walls/plane.hpp"

namespace scree {

struct PlaneContacts {
  std::vector<Plane> planes;
  std::vector<std::int32_t> start, plane;  ///< per ball row: its candidates plane[start[i] .. start[i+1])
  std::vector<std::int32_t> rows;          ///< the rows that have candidates, ascending (from start)
  std::vector<ContactHistory> hist;
  std::vector<std::uint8_t> touch;
  std::vector<ContactAux> aux;                            ///< only while some pair's model needs it
  std::vector<Vec3> f;                                    ///< force on the ball of each contact, last evaluation
  std::vector<double> e_strain, e_damp, e_fric, e_bound;  ///< only while energy is tracked
  HistoryCarry carry;                                     ///< the last build's touching contacts, over a rebuild

  std::size_t size() const { return plane.size(); }
  std::size_t touching() const;

  // the rebuild, in the order World::update_neighbors calls it (see PairContacts)
  void fold_dissipation(Energy& acc) const;
  /// Keep the touching histories under (ball id, wall id) keys; `old_ids` are the ids by row.
  void collect_keyed(const std::vector<std::int64_t>& old_ids);
  /// Keep the touching histories by row and plane (no row moved: merge later).
  void collect_rows();
  /// Each ball's candidate planes (centre within r + skin) and fresh per-contact arrays.
  void build(const Balls& balls, double skin, bool need_aux, bool tracking);
  void carry_keyed(const std::vector<std::int64_t>& ids, bool need_aux);
  void merge_rows(std::size_t n, bool need_aux);
  /// The largest distance a plane moved since the last build, m.
  double moved() const;
  /// Record the planes' positions at this build.
  void mark_built();
  /// The rows with candidates, from `start`.
  void list_rows();
  std::size_t bytes() const;
  void save(io::ByteWriter& w) const;
  void load(io::ByteReader& r);
};

}  // namespace scree
