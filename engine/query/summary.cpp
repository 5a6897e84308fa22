#include "engine/query/summary.hpp"

#include <algorithm>
#include <cmath>

#include "engine/core/error.hpp"
#include "engine/core/log.hpp"
#include "engine/world.hpp"

namespace scree {

Summary summary(const World& w) {
  const Balls& b = w.balls();
  double kt = 0, kr = 0, m = 0, zmax = -kInf;
  Vec3 com = Vec3::Zero();
  for (std::size_t i = 0; i < b.size(); ++i) {
    kt += 0.5 * b.mass[i] * b.vel[i].squaredNorm();
    kr += 0.5 / b.inv_inertia[i] * b.spin[i].squaredNorm();
    com += b.mass[i] * b.pos[i];
    m += b.mass[i];
    zmax = std::max(zmax, b.pos[i].z());
  }
  Summary s;
  s.kinetic_translation = kt;
  s.kinetic_rotation = kr;
  s.com = m > 0 ? Vec3(com / m) : Vec3::Zero();
  s.max_z = b.size() ? zmax : 0.0;
  s.mass = m;
  s.coordination = b.size() ? 2.0 * static_cast<double>(w.ball_contact_count()) / static_cast<double>(b.size()) : 0.0;
  return s;
}

double energy_total(const Energy& e) { return e.kinetic + e.gravity + e.strain + e.friction + e.damping - e.boundary; }

namespace {
// the row of a live clump's first member
std::size_t first_member(const World& w, std::size_t clump) {
  const Clump& c = w.clumps()[clump];
  if (!c.alive()) throw Error(strf("clump %lld was deleted", static_cast<long long>(c.id)));
  return w.row(w.handle_of_slot(c.slots.front()));
}
}  // namespace

double clump_scale(const World& w, std::size_t clump) {
  const std::size_t r = first_member(w, clump);
  const double r0 = w.clump_templates()[static_cast<std::size_t>(w.clumps()[clump].tmpl)].spheres.front()[3];
  return w.balls().radius[r] / r0;
}

std::int32_t clump_material(const World& w, std::size_t clump) { return w.balls().material[first_member(w, clump)]; }

Vec3 yaw_pitch_roll(const Quat& q) {
  const Mat3 r = q.toRotationMatrix();
  const double pitch = std::asin(std::clamp(-r(2, 0), -1.0, 1.0));
  return Vec3(std::atan2(r(1, 0), r(0, 0)), pitch, std::atan2(r(2, 1), r(2, 2)));
}

}  // namespace scree
