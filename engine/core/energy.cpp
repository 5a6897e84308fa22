#include "engine/core/energy.hpp"

#include "engine/io/checkpoint.hpp"

namespace scree {

static_assert(io::kBlittable<Energy>);

void EnergyLedger::save(io::ByteWriter& w) const { w.put(acc); }

void EnergyLedger::load(io::ByteReader& r) { acc = r.get<Energy>(); }

}  // namespace scree
