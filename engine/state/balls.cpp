#include "engine/state/balls.hpp"
#include "engine/core/memory.hpp"

#include <utility>

namespace scree {

std::size_t Balls::push_back_default() {
#define SCREE_PUSH(name, type, comps, unit, flags, doc) name.emplace_back(type{});
  SCREE_BALL_FIELDS(SCREE_PUSH)
#undef SCREE_PUSH
  // Eigen vectors are not zeroed by default construction
  const std::size_t i = size() - 1;
  pos[i].setZero();
  vel[i].setZero();
  spin[i].setZero();
  force[i].setZero();
  torque[i].setZero();
  pos0[i].setZero();
  return i;
}

void Balls::swap_remove(std::size_t i) {
  const std::size_t last = size() - 1;
#define SCREE_SWAP_REMOVE(name, type, comps, unit, flags, doc) \
  if (i != last) name[i] = name[last];                         \
  name.pop_back();
  SCREE_BALL_FIELDS(SCREE_SWAP_REMOVE)
#undef SCREE_SWAP_REMOVE
}

namespace {
template <class T>
void apply_perm(std::vector<T>& v, const std::vector<std::int32_t>& perm) {
  std::vector<T> out(v.size());
  for (std::size_t k = 0; k < perm.size(); ++k) out[k] = v[static_cast<std::size_t>(perm[k])];
  v.swap(out);
}
}  // namespace

void Balls::permute(const std::vector<std::int32_t>& perm) {
#define SCREE_PERMUTE(name, type, comps, unit, flags, doc) apply_perm(name, perm);
  SCREE_BALL_FIELDS(SCREE_PERMUTE)
#undef SCREE_PERMUTE
}

const std::vector<FieldInfo>& ball_fields() {
  static const std::vector<FieldInfo> table = {
#define SCREE_INFO(name, type, comps, unit, flags, doc) FieldInfo{#name, comps, unit, flags, doc},
      SCREE_BALL_FIELDS(SCREE_INFO)
#undef SCREE_INFO
  };
  return table;
}

std::size_t Balls::bytes() const {
  std::size_t b = 0;
#define SCREE_FIELD_BYTES(name, type, comps, unit, flags, doc) b += capacity_bytes(name);
  SCREE_BALL_FIELDS(SCREE_FIELD_BYTES)
#undef SCREE_FIELD_BYTES
  return b;
}

}  // namespace scree
