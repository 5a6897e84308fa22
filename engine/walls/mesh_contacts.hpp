#pragma once
// Ball-mesh contacts: each ball row's candidate triangles (found at every neighbour-list build)
// and the touching contacts, one per connected surface patch, with their history. The mesh
// narrow phase runs over fixed blocks of rows in parallel and reduces them in row order.
#include <cstdint>
#include <vector>

#include "engine/contact/frame.hpp"
#include "engine/core/types.hpp"

namespace scree::io {
class ByteWriter;
class ByteReader;
}  // namespace scree::io

namespace scree {

struct MeshCandidate {
  std::int32_t mesh, tri;
};

/// A touching ball-mesh contact.
struct MeshContact {
  std::int32_t row, slot;
  std::uint32_t gen;
  std::int32_t mesh;
  std::uint32_t feature;     ///< kind << 30 | index
  std::uint32_t unused = 0;  ///< explicit padding: checkpoints and the state hash read every byte
  Vec3 n;
  ContactHistory h;
  ContactAux aux;
};

/// What a ball-mesh contact puts on its wall, and its energy terms.
struct MeshLoad {
  Vec3 force = Vec3::Zero(), torque = Vec3::Zero();
  double strain = 0, damping = 0, friction = 0, boundary = 0;
};

/// The contacts of a block of rows, found in parallel, reduced in order.
struct MeshBlock {
  std::vector<MeshContact> contacts;
  std::vector<MeshLoad> loads;
  double max_rel = 0;
};

struct MeshContacts {
  std::vector<std::int32_t> start;  ///< per ball row: CSR into cand (empty when no meshes)
  std::vector<MeshCandidate> cand;
  std::vector<std::int32_t> rows;  ///< rows that have candidates
  std::vector<MeshContact> contacts, old_contacts;
  std::vector<MeshBlock> blocks;  ///< scratch of the narrow phase
  double strain = 0;              ///< strain energy of the touching contacts, J (while energy is tracked)

  std::size_t bytes() const;
  void save(io::ByteWriter& w) const;
  void load(io::ByteReader& r);
};

}  // namespace scree
