#include "engine/contact/bond_store.hpp"

#include "engine/io/checkpoint.hpp"

namespace scree {

static_assert(io::kBlittable<Bond>);
static_assert(io::kBlittable<BondBreak>);

void BondStore::save(io::ByteWriter& w) const {
  w.put_vec(bonds);
  w.put_vec(breaks);
  w.put(next_id);
  w.put(released);
}

void BondStore::load_state(io::ByteReader& r) {
  r.get_vec(bonds);
  r.get_vec(breaks);
  next_id = r.get<std::int64_t>();
  released = r.get<double>();
}

}  // namespace scree
