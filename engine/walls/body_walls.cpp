#include "engine/walls/body_walls.hpp"

#include "engine/core/log.hpp"
#include "engine/core/memory.hpp"
#include "engine/io/checkpoint.hpp"

namespace scree {

static_assert(io::kBlittable<BodyWall>);
static_assert(io::kBlittable<BodyWallContact>);

void BodyWallStore::save(io::ByteWriter& w) const {
  w.put_vec(walls);
  w.put_vec(contacts);
  w.put(strain);
}

void BodyWallStore::load(io::ByteReader& r) {
  r.get_vec(walls);
  r.get_vec(contacts);
  strain = r.get<double>();
  // the bodies, planes, meshes and vertices they name are checked by the World
  const io::LoadCheck check(r.what());
  for (std::size_t k = 0; k < contacts.size(); ++k)
    check.index(strf("body_walls.contacts[%zu].wall", k), contacts[k].wall, 0, static_cast<long long>(walls.size()));
}

std::size_t BodyWallStore::bytes() const { return capacity_bytes(walls, contacts); }

}  // namespace scree
