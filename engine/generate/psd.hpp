#pragma once
// Size distributions from sieve data (thesis §5.3): cumulative fractions passing at mesh sizes,
// linearly interpolated between adjacent sizes.
#include <random>
#include <utility>
#include <vector>

namespace scree {

class SieveDistribution {
 public:
  SieveDistribution() = default;
  /// `points`: {diameter, fraction passing} with diameters strictly increasing and fractions
  /// non-decreasing from the first to 1 at the last; `by_mass`: the fractions are by mass
  /// (as a sieve analysis reports them) rather than by number (as the thesis used them).
  /// Throws scree::Error naming the offending point.
  SieveDistribution(std::vector<std::pair<double, double>> points, bool by_mass);

  /// A diameter drawn by number.
  double sample(std::mt19937_64& rng) const;
  /// The target fraction passing `d`, on the basis the distribution was given in.
  double passing(double d) const;
  double dmin() const { return pts_.front().first; }
  double dmax() const { return pts_.back().first; }
  bool by_mass() const { return by_mass_; }
  const std::vector<std::pair<double, double>>& points() const { return pts_; }

 private:
  std::vector<std::pair<double, double>> pts_;
  bool by_mass_ = false;
  std::vector<double> cum_;  // cumulative number weight per interval (mass basis)
};

}  // namespace scree
