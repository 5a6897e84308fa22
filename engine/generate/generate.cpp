#include "engine/generate/generate.hpp"

#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "engine/core/error.hpp"
#include "engine/core/log.hpp"

namespace scree {

GenerateResult generate_balls(World& w, const GenerateSpec& spec_in) {
  const Vec3 ext = spec_in.hi - spec_in.lo;
  if (!(ext.x() > 0 && ext.y() > 0 && ext.z() > 0))
    throw Error(strf("generate: region max must exceed min on every axis (size %g x %g x %g)", ext.x(), ext.y(), ext.z()));
  GenerateSpec s = spec_in;
  if (s.psd) {
    s.rmin = 0.5 * s.psd->dmin();
    s.rmax = 0.5 * s.psd->dmax();
  }
  auto draw = [&](std::mt19937_64& g, std::uniform_real_distribution<double>& u) {
    return s.psd ? 0.5 * s.psd->sample(g) : s.rmin + (s.rmax - s.rmin) * u(g);
  };
  if (!(s.rmin > 0) || s.rmax < s.rmin)
    throw Error(strf("generate: radius range must satisfy 0 < min <= max (got %g, %g)", s.rmin, s.rmax));
  if (2 * s.rmax > ext.minCoeff())
    throw Error(strf("generate: balls of radius %g do not fit in a region %g wide", s.rmax, ext.minCoeff()));
  if (s.material <= 0 || s.material >= w.materials().size()) throw Error("generate: unknown material");
  if (!s.shapes.empty()) {
    if (s.count < 0) throw Error("generate: shapes need count = N (porosity counts balls, not clumps)");
    double sum = 0;
    for (const auto& [t, f] : s.shapes) {
      if (t < 0 || static_cast<std::size_t>(t) >= w.clump_templates().size()) throw Error("generate: unknown clump template in shapes");
      if (!(f >= 0)) throw Error(strf("generate: shape fractions must be >= 0 (got %g)", f));
      sum += f;
    }
    if (std::abs(sum - 1) > 1e-9) throw Error(strf("generate: shape fractions must sum to 1 (they sum to %.6g)", sum));
  }
  std::mt19937_64& rng = w.rng();
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  const double vol_region = ext.x() * ext.y() * ext.z();
  auto vol = [](double r) { return 4.0 / 3.0 * kPi * r * r * r; };

  // draw the radii first: a count, or enough solid volume for the porosity
  std::vector<double> radii;
  if (s.count >= 0) {
    radii.resize(static_cast<std::size_t>(s.count));
    for (double& r : radii) r = draw(rng, uni);
  } else {
    if (!(s.porosity > 0 && s.porosity < 1)) throw Error(strf("generate: porosity must be in (0, 1) (got %g)", s.porosity));
    const double target = (1 - s.porosity) * vol_region;
    double v = 0;
    while (v < target) {
      const double r = draw(rng, uni);
      // stop at the ball that lands closest to the target volume
      if (v + vol(r) > target && (v + vol(r) - target) > (target - v)) break;
      radii.push_back(r);
      v += vol(r);
    }
  }
  // biggest first: they are the hardest to place
  std::sort(radii.begin(), radii.end(), std::greater<>());

  // hash grid of the balls that can touch the region (existing ones included)
  const double h = 2 * s.rmax;
  auto cell_key = [&](const Vec3& p) {
    const auto cx = static_cast<std::int64_t>(std::floor(p.x() / h));
    const auto cy = static_cast<std::int64_t>(std::floor(p.y() / h));
    const auto cz = static_cast<std::int64_t>(std::floor(p.z() / h));
    return (cx * 73856093) ^ (cy * 19349663) ^ (cz * 83492791);
  };
  struct Placed {
    Vec3 p;
    double r;
  };
  std::unordered_map<std::int64_t, std::vector<Placed>> grid;
  double rbig = s.rmax;
  const Balls& b = w.balls();
  for (std::size_t i = 0; i < b.size(); ++i) rbig = std::max(rbig, b.radius[i]);
  for (std::size_t i = 0; i < b.size(); ++i) {
    const Vec3& p = b.pos[i];
    if ((p.array() < (s.lo.array() - b.radius[i] - s.rmax)).any() || (p.array() > (s.hi.array() + b.radius[i] + s.rmax)).any()) continue;
    grid[cell_key(p)].push_back({p, b.radius[i]});
  }
  // existing balls bigger than 2 rmax need a wider search
  const int reach = static_cast<int>(std::ceil((rbig + s.rmax) / h));
  auto free_at = [&](const Vec3& p, double r) {
    const auto cx = static_cast<std::int64_t>(std::floor(p.x() / h));
    const auto cy = static_cast<std::int64_t>(std::floor(p.y() / h));
    const auto cz = static_cast<std::int64_t>(std::floor(p.z() / h));
    for (std::int64_t dz = -reach; dz <= reach; ++dz)
      for (std::int64_t dy = -reach; dy <= reach; ++dy)
        for (std::int64_t dx = -reach; dx <= reach; ++dx) {
          auto it = grid.find(((cx + dx) * 73856093) ^ ((cy + dy) * 19349663) ^ ((cz + dz) * 83492791));
          if (it == grid.end()) continue;
          for (const Placed& q : it->second) {
            const double rr = r + q.r;
            if ((p - q.p).squaredNorm() < rr * rr) return false;
          }
        }
    return true;
  };

  const std::int64_t max_attempts = s.attempts > 0 ? s.attempts : 200 * static_cast<std::int64_t>(radii.size()) + 10000;
  GenerateResult out;
  std::vector<Placed> placed;
  placed.reserve(radii.size());
  double solid = 0;
  for (double r : radii) {
    bool ok = false;
    while (out.attempts < max_attempts) {
      ++out.attempts;
      const Vec3 p(s.lo.x() + r + (ext.x() - 2 * r) * uni(rng), s.lo.y() + r + (ext.y() - 2 * r) * uni(rng),
                   s.lo.z() + r + (ext.z() - 2 * r) * uni(rng));
      if (free_at(p, r)) {
        placed.push_back({p, r});
        grid[cell_key(p)].push_back({p, r});
        solid += vol(r);
        ok = true;
        break;
      }
    }
    if (!ok) {
      throw Error(strf("generate: the region is too small: placed %zu of %zu balls without overlap in %lld attempts "
                       "(porosity reached %.3f). Random placement jams near porosity 0.62: enlarge the region, ask for fewer "
                       "balls or a higher porosity, and let a loose bed settle under gravity for a denser one",
                       placed.size(), radii.size(), static_cast<long long>(out.attempts), 1 - solid / vol_region));
    }
  }
  // with a psd: the produced distribution at each sieve size, on the basis the target was given in
  // (for clumps: of their bounding diameters)
  auto report_psd = [&]() {
    if (!s.psd) return;
    double total = 0;
    for (const Placed& q : placed) total += s.psd->by_mass() ? q.r * q.r * q.r : 1.0;
    for (const auto& [d, f] : s.psd->points()) {
      double below = 0;
      for (const Placed& q : placed)
        if (2 * q.r <= d * (1 + 1e-12)) below += s.psd->by_mass() ? q.r * q.r * q.r : 1.0;
      const double produced = total > 0 ? below / total : 0.0;
      out.psd_table.push_back({d, f, produced});
      out.psd_worst = std::max(out.psd_worst, std::abs(produced - f));
    }
  };
  report_psd();
  if (!s.shapes.empty()) {
    // a clump in each placed bounding sphere: template by number fraction, random orientation
    solid = 0;
    for (const Placed& q : placed) {
      double u = uni(rng), acc = 0;
      std::size_t k = 0;
      for (; k + 1 < s.shapes.size(); ++k) {
        acc += s.shapes[k].second;
        if (u < acc) break;
      }
      const ClumpTemplate& t = w.clump_templates()[static_cast<std::size_t>(s.shapes[k].first)];
      ClumpSpec cs;
      cs.tmpl = s.shapes[k].first;
      cs.material = s.material;
      cs.pos = q.p;
      cs.vel = s.vel;
      cs.scale = q.r / t.bound;
      cs.orientation = random_orientation(rng);
      const std::size_t ci = w.add_clump(cs);
      out.clumps.push_back(ci);
      for (std::int32_t slot : w.clumps()[ci].slots) out.balls.push_back(w.handle_of_slot(slot));
      solid += t.props.volume * cs.scale * cs.scale * cs.scale;
    }
    out.porosity = 1 - solid / vol_region;
    return out;
  }
  // add them in placement order
  out.balls.reserve(placed.size());
  for (const Placed& q : placed) {
    BallSpec bs;
    bs.pos = q.p;
    bs.radius = q.r;
    bs.material = s.material;
    bs.vel = s.vel;
    out.balls.push_back(w.add_ball(bs));
  }
  out.porosity = 1 - solid / vol_region;
  return out;
}

}  // namespace scree
