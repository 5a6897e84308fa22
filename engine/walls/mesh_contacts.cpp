#include "engine/walls/mesh_contacts.hpp"

#include "engine/core/memory.hpp"
#include "engine/io/checkpoint.hpp"

namespace scree {

static_assert(io::kBlittable<MeshContact>);
static_assert(io::kBlittable<MeshCandidate>);

void MeshContacts::save(io::ByteWriter& w) const {
  w.put_vec(start);
  w.put_vec(cand);
  w.put_vec(rows);
  w.put_vec(contacts);
  w.put(strain);
}

void MeshContacts::load(io::ByteReader& r) {
  r.get_vec(start);
  r.get_vec(cand);
  r.get_vec(rows);
  r.get_vec(contacts);
  strain = r.get<double>();
  // the candidate rows and their contacts' rows are checked against the balls by the World
  const io::LoadCheck check(r.what());
  const std::size_t rows_n = check.rows("mesh_contacts.start", start, cand.size());
  check.indices("mesh_contacts.rows", rows, 0, static_cast<long long>(rows_n));
}

std::size_t MeshContacts::bytes() const {
  std::size_t b = capacity_bytes(start, cand, rows, contacts, old_contacts, blocks);
  for (const MeshBlock& k : blocks) b += capacity_bytes(k.contacts, k.loads);
  return b;
}

}  // namespace scree
