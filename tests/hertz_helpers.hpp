#pragma once
// Shared pieces of the Hertzian validation tests (VALIDATION.md §0 and §1).
#include <cmath>

#include "helpers.hpp"

namespace scree::test {

struct Elastic {
  double delta_max, f_max, t_c;
};

/// Classical elastic Hertz impact at approach speed v (VALIDATION §0).
inline Elastic hertz_theory(double m_eff, double r_eff, double e_star, double v) {
  const double dmax = std::pow(15.0 * m_eff * v * v / (16.0 * e_star * std::sqrt(r_eff)), 0.4);
  return {dmax, 4.0 / 3.0 * e_star * std::sqrt(r_eff) * std::pow(dmax, 1.5), 2.9432 * dmax / v};
}

/// A Hertzian material (friction comes from the pair's contact entry).
inline Material elastic(const char* name, double young, double poisson, double rho) {
  Material m;
  m.name = name;
  m.density = rho;
  m.young = young;
  m.poisson = poisson;
  m.friction = 0.0;
  return m;
}

/// E* of a sphere against a rigid plane, E/(1 - nu^2); two like spheres: half of it.
inline double e_star_wall(const Material& m) { return m.young / (1 - m.poisson * m.poisson); }

}  // namespace scree::test
