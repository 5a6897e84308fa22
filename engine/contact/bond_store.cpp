#include "engine/contact/bond_store.hpp"

#include "engine/core/memory.hpp"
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
  // the kinds and flags are bytes read into enums and bools; the stiffnesses divide the strain
  // (the balls a bond names are checked against the ball slots by the World)
  const io::LoadCheck check(r.what());
  for (std::size_t k = 0; k < bonds.size(); ++k) {
    const Bond& b = bonds[k];
    const std::string at = "bonds[" + std::to_string(k) + "]";
    check.index(at + ".kind", static_cast<long long>(static_cast<std::uint8_t>(b.kind)), 0, 2);
    check.finite(at + ".Kn", b.Kn, 0);
    check.finite(at + ".Ks", b.Ks, 0);
    if (!(b.Kn > 0) || !(b.Ks > 0)) check.fail(at + ".Kn, Ks", std::to_string(b.Kn) + ", " + std::to_string(b.Ks), "a bond's stiffnesses are > 0");
    if (k > 0 && !(b.id > bonds[k - 1].id)) check.fail(at + ".id", std::to_string(b.id), "bonds are kept in ascending id");
  }
  for (std::size_t k = 0; k < breaks.size(); ++k) check.flag("bond_breaks[" + std::to_string(k) + "].tension", &breaks[k].tension);
}

std::size_t BondStore::bytes() const { return capacity_bytes(bonds, load, breaks); }

}  // namespace scree
