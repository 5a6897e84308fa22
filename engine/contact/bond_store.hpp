#pragma once
// The bonds (contact and parallel, bond.hpp) in ascending id, the loads of their last
// evaluation and the log of breaks. Bonds name their balls by slot, so neither a rebuild nor a
// reorder touches them.
#include <cstdint>
#include <vector>

#include "engine/contact/bond.hpp"
#include "engine/core/types.hpp"

namespace scree::io {
class ByteWriter;
class ByteReader;
}  // namespace scree::io

namespace scree {

struct BondStore {
  std::vector<Bond> bonds;
  /// What one bond put on its balls in the last evaluation (scratch of the bond pass).
  struct Load {
    Vec3 f, ta, tb;
    bool broke;
  };
  std::vector<Load> load;
  std::vector<BondBreak> breaks;
  std::int64_t next_id = 1;
  double released = 0;  ///< strain energy released by breaks since tracking started, J

  bool empty() const { return bonds.empty(); }
  std::size_t bytes() const;
  void save(io::ByteWriter& w) const;
  void load_state(io::ByteReader& r);
};

}  // namespace scree
