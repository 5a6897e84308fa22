#include "engine/edit/edit.hpp"

#include <cmath>

#include "engine/core/error.hpp"
#include "engine/core/log.hpp"
#include "engine/world.hpp"

namespace scree {

void check_free_ball(const World& w, Handle h) {
  const std::size_t i = w.row(h);
  const Balls& b = w.balls();
  if (b.owner[i] >= 0)
    throw Error(strf("ball %lld is a member of clump %d: set the clump's pos, vel, spin or orientation instead", static_cast<long long>(b.id[i]),
                     b.owner[i] + 1));
}

void set_ball_radius(World& w, Handle h, double r) {
  check_free_ball(w, h);
  if (!(r > 0)) throw Error(strf("ball radius must be > 0 (got %g)", r));
  if (!std::isfinite(r)) throw Error(strf("ball radius must be finite (got %g)", r));
  const std::size_t i = w.row(h);
  Balls& b = w.balls();
  check_ball_mass("ball.radius", r, w.materials()[b.material[i]]);
  const double m = 4.0 / 3.0 * kPi * r * r * r * w.materials()[b.material[i]].density;
  b.radius[i] = r;
  b.mass[i] = m;
  b.inv_mass[i] = 1 / m;
  b.inv_inertia[i] = 1 / (0.4 * m * r * r);
  w.touch_balls(true);  // the radius changes which pairs are listed
}

std::vector<std::size_t> add_box(World& w, const BoxSpec& s) {
  if (!((s.hi - s.lo).array() > 0).all()) throw Error("box: max must exceed min on every axis");
  std::vector<std::size_t> planes;
  for (int f = 0; f < 6; ++f) {
    if (s.open[static_cast<std::size_t>(f)]) continue;
    const int axis = f / 2;
    Vec3 n = Vec3::Zero();
    n[axis] = (f % 2) ? -1.0 : 1.0;  // pointing into the box
    planes.push_back(w.add_plane((f % 2) ? s.hi : s.lo, n, s.material));
  }
  return planes;
}

}  // namespace scree
