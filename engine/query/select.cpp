#include "engine/query/select.hpp"

#include "engine/world.hpp"

namespace scree {

std::vector<Handle> select_balls(const World& w, const BallFilter& f) {
  const Balls& b = w.balls();
  std::vector<Handle> hs;
  for (std::size_t r = 0; r < b.size(); ++r) {
    const Vec3& p = b.pos[r];
    if (f.region && !f.region->contains(p)) continue;
    if (f.centre && (p - *f.centre).norm() > f.radius) continue;
    if (f.material >= 0 && b.material[r] != f.material) continue;
    if (f.clumped && (b.owner[r] >= 0) != *f.clumped) continue;
    if (f.tmpl >= 0 && (b.owner[r] < 0 || w.clumps()[static_cast<std::size_t>(b.owner[r])].tmpl != f.tmpl)) continue;
    hs.push_back(w.handle_of_row(r));
  }
  return hs;
}

std::vector<std::size_t> select_clumps(const World& w, const ClumpFilter& f) {
  const auto& cs = w.clumps();
  std::vector<std::size_t> out;
  for (std::size_t k = 0; k < cs.size(); ++k) {
    const Clump& c = cs[k];
    if (!c.alive()) continue;
    if (f.region && !f.region->contains(c.rb.pos())) continue;
    if (f.tmpl >= 0 && c.tmpl != f.tmpl) continue;
    out.push_back(k);
  }
  return out;
}

}  // namespace scree
