#pragma once
// The energy ledger: the terms that accumulate while energy is tracked (dissipation by friction
// and damping, work done by moving walls and cables). The stored terms (kinetic, gravity,
// strain) are summed from the state when asked (World::energy).
#include <cstdint>

namespace scree {

/// The energy budget (w:energy()). friction, damping and boundary accumulate from the moment
/// tracking started; kinetic + gravity + strain + friction + damping - boundary stays constant.
struct Energy {
  double kinetic = 0;   ///< translational + rotational, J
  double gravity = 0;   ///< potential -m g.x, J (zero at the origin)
  double strain = 0;    ///< elastic energy stored in contact springs, J
  double friction = 0;  ///< dissipated by Coulomb slip, J
  double damping = 0;   ///< dissipated by dashpots and local damping, J
  double boundary = 0;  ///< work done on the system by moving walls and reeling cables, J
  bool tracking = false;
  std::uint8_t unused[7] = {};  ///< explicit padding: checkpoints and the state hash read every byte
};

namespace io {
class ByteWriter;
class ByteReader;
}  // namespace io

/// The accumulated terms (the stored ones are summed from the state when asked).
struct EnergyLedger {
  Energy acc;
  bool tracking() const { return acc.tracking; }
  void save(io::ByteWriter& w) const;
  void load(io::ByteReader& r);
};

}  // namespace scree
