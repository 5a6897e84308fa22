#pragma once
// Small builders shared by the C++ tests.
#include <cmath>

#include "engine/world.hpp"

namespace scree::test {

/// A world with no gravity unless given, fixed dt, one material.
inline World make_world(double dt, Vec3 g = Vec3::Zero()) {
  WorldOptions o;
  o.gravity = g;
  o.dt_auto = false;
  o.dt = dt;
  return World(o);
}

inline Material make_material(const char* name, double density, double kn, double ks, double mu, double alpha = 0) {
  Material m;
  m.name = name;
  m.density = density;
  m.kn = kn;
  m.ks = ks;
  m.friction = mu;
  m.local_damping = alpha;
  return m;
}

/// The floor and four side walls of an open box [0, lx] x [0, ly], rigid.
inline void add_open_box(World& w, double lx, double ly) {
  w.add_plane(Vec3::Zero(), Vec3::UnitZ(), 0);
  w.add_plane(Vec3::Zero(), Vec3::UnitX(), 0);
  w.add_plane(Vec3(lx, 0, 0), Vec3::UnitX(), 0);
  w.add_plane(Vec3::Zero(), Vec3::UnitY(), 0);
  w.add_plane(Vec3(0, ly, 0), Vec3::UnitY(), 0);
}

inline double sphere_mass(double r, double rho) { return 4.0 / 3.0 * kPi * r * r * r * rho; }

}  // namespace scree::test
