#include "engine/generate/psd.hpp"

#include <algorithm>
#include <cmath>

#include "engine/core/error.hpp"
#include "engine/core/log.hpp"

namespace scree {

SieveDistribution::SieveDistribution(std::vector<std::pair<double, double>> p, bool by_mass) : pts_(std::move(p)), by_mass_(by_mass) {
  if (pts_.size() < 2) throw Error("psd: give at least two points { {size, passing}, ... }");
  for (std::size_t k = 0; k < pts_.size(); ++k) {
    const auto [d, f] = pts_[k];
    if (!(d > 0) || !std::isfinite(d)) throw Error(strf("psd: point %zu has size %g (must be > 0)", k + 1, d));
    if (!(f >= 0 && f <= 1)) throw Error(strf("psd: point %zu has passing fraction %g (must be in [0, 1])", k + 1, f));
    if (k > 0 && !(d > pts_[k - 1].first)) throw Error(strf("psd: sizes must increase: point %zu (%g) follows %g", k + 1, d, pts_[k - 1].first));
    if (k > 0 && f < pts_[k - 1].second)
      throw Error(strf("psd: passing fractions must not decrease: point %zu (%g) follows %g", k + 1, f, pts_[k - 1].second));
  }
  if (pts_.back().second != 1) throw Error(strf("psd: the largest size must pass everything (fraction 1, got %g)", pts_.back().second));
  if (by_mass_) {
    // mass spread evenly over each interval in d: number density ~ (dm/dd) / d^3
    // the mass passing the smallest size sits at that size: number weight f0 / d0^3
    cum_.assign(pts_.size(), 0);
    cum_[0] = pts_[0].second / (pts_[0].first * pts_[0].first * pts_[0].first);
    for (std::size_t k = 0; k + 1 < pts_.size(); ++k) {
      const double a = pts_[k].first, b = pts_[k + 1].first, dm = pts_[k + 1].second - pts_[k].second;
      cum_[k + 1] = cum_[k] + dm / (b - a) * 0.5 * (1 / (a * a) - 1 / (b * b));
    }
  }
  if (pts_.front().second > 0)
    log_line(LogLevel::info,
             strf("psd: %.3g of the material passes the smallest size %g; it is drawn at that size", pts_.front().second, pts_.front().first));
}

double SieveDistribution::passing(double d) const {
  if (d <= pts_.front().first) return d < pts_.front().first ? 0.0 : pts_.front().second;
  if (d >= pts_.back().first) return 1;
  const auto it = std::lower_bound(pts_.begin(), pts_.end(), d, [](const auto& p, double x) { return p.first < x; });
  const auto& b = *it;
  const auto& a = *(it - 1);
  return a.second + (b.second - a.second) * (d - a.first) / (b.first - a.first);
}

double SieveDistribution::sample(std::mt19937_64& rng) const {
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  const double u = uni(rng);
  if (!by_mass_) {
    // inverse of the piecewise-linear number CDF; the fraction below the smallest size sits at it
    if (u <= pts_.front().second) return pts_.front().first;
    for (std::size_t k = 0; k + 1 < pts_.size(); ++k) {
      const auto& a = pts_[k];
      const auto& b = pts_[k + 1];
      if (u <= b.second && b.second > a.second) return a.first + (b.first - a.first) * (u - a.second) / (b.second - a.second);
    }
    return pts_.back().first;
  }
  // mass basis: pick an interval by its number weight, then d with density ~ d^-3 in it
  const double total = cum_.back();
  if (!(total > 0)) return pts_.front().first;  // all the mass below the smallest size
  const double t = u * total;
  if (t < cum_[0]) return pts_.front().first;
  std::size_t k = 0;
  while (k + 2 < pts_.size() && cum_[k + 1] < t) ++k;
  const double a = pts_[k].first, b = pts_[k + 1].first;
  const double v = uni(rng);
  return 1 / std::sqrt(1 / (a * a) - v * (1 / (a * a) - 1 / (b * b)));
}

}  // namespace scree
