#include "engine/contact/bond.hpp"

#include <algorithm>

#include "engine/core/error.hpp"
#include "engine/core/log.hpp"

namespace scree {

void init_bond(Bond& b, const BondSpec& s, double ra, double rb) {
  if (!(s.kn > 0) || !std::isfinite(s.kn)) throw Error(strf("bond: kn must be > 0 (got %g)", s.kn));
  if (!(s.ks > 0) || !std::isfinite(s.ks)) throw Error(strf("bond: ks must be > 0 (got %g)", s.ks));
  if (!(s.normal_strength > 0)) throw Error(strf("bond: strength.normal must be > 0 (got %g)", s.normal_strength));
  if (!(s.shear_strength > 0)) throw Error(strf("bond: strength.shear must be > 0 (got %g)", s.shear_strength));
  if (!(s.radius > 0) || !std::isfinite(s.radius)) throw Error(strf("bond: radius (multiplier) must be > 0 (got %g)", s.radius));
  b.kind = s.kind;
  b.kn = s.kn;
  b.ks = s.ks;
  b.sn = s.normal_strength;
  b.ss = s.shear_strength;
  if (s.kind == BondKind::parallel) {
    b.R = s.radius * std::min(ra, rb);
    const double r2 = b.R * b.R;
    b.A = kPi * r2;
    b.I = kPi * r2 * r2 / 4;
    b.J = kPi * r2 * r2 / 2;
    b.Kn = s.kn * b.A;
    b.Ks = s.ks * b.A;
    b.Kt = s.ks * b.J;
    b.Kb = s.kn * b.I;
  } else {
    b.R = 0;
    b.A = 1;
    b.I = b.J = 0;
    b.Kn = s.kn;
    b.Ks = s.ks;
    b.Kt = b.Kb = 0;
  }
  b.fn = 0;
  b.fs.setZero();
  b.mt = 0;
  b.mb.setZero();
  b.sigma = b.tau = 0;
}

}  // namespace scree
