#include "engine/generate/generate.hpp"

#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "engine/core/error.hpp"
#include "engine/core/log.hpp"

namespace scree {

namespace {

double sphere_volume(double r) { return 4.0 / 3.0 * kPi * r * r * r; }

struct Placed {
  Vec3 p;
  double r;
};

/// A hash grid of spheres (cell 2 rmax) that answers "does a sphere here overlap any?".
class PlacementGrid {
 public:
  PlacementGrid(double h, int reach) : h_(h), reach_(reach) {}
  void insert(const Placed& q) { cells_[key(cell(q.p.x()), cell(q.p.y()), cell(q.p.z()))].push_back(q); }
  bool free_at(const Vec3& p, double r) const {
    const std::int64_t cx = cell(p.x()), cy = cell(p.y()), cz = cell(p.z());
    for (std::int64_t dz = -reach_; dz <= reach_; ++dz)
      for (std::int64_t dy = -reach_; dy <= reach_; ++dy)
        for (std::int64_t dx = -reach_; dx <= reach_; ++dx) {
          auto it = cells_.find(key(cx + dx, cy + dy, cz + dz));
          if (it == cells_.end()) continue;
          for (const Placed& q : it->second) {
            const double rr = r + q.r;
            if ((p - q.p).squaredNorm() < rr * rr) return false;
          }
        }
    return true;
  }

 private:
  std::int64_t cell(double x) const { return static_cast<std::int64_t>(std::floor(x / h_)); }
  static std::int64_t key(std::int64_t cx, std::int64_t cy, std::int64_t cz) { return (cx * 73856093) ^ (cy * 19349663) ^ (cz * 83492791); }
  double h_;
  std::int64_t reach_;
  std::unordered_map<std::int64_t, std::vector<Placed>> cells_;
};

/// The spec with the psd's size range, checked against the world; throws scree::Error naming the problem.
GenerateSpec checked_spec(const World& w, const GenerateSpec& spec_in) {
  const Vec3 ext = spec_in.hi - spec_in.lo;
  if (!(ext.x() > 0 && ext.y() > 0 && ext.z() > 0))
    throw Error(strf("generate: region max must exceed min on every axis (size %g x %g x %g)", ext.x(), ext.y(), ext.z()));
  GenerateSpec s = spec_in;
  if (s.psd) {
    s.rmin = 0.5 * s.psd->dmin();
    s.rmax = 0.5 * s.psd->dmax();
  }
  if (!(s.rmin > 0) || s.rmax < s.rmin) throw Error(strf("generate: radius range must satisfy 0 < min <= max (got %g, %g)", s.rmin, s.rmax));
  if (2 * s.rmax > ext.minCoeff()) throw Error(strf("generate: balls of radius %g do not fit in a region %g wide", s.rmax, ext.minCoeff()));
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
  if (s.count < 0 && !(s.porosity > 0 && s.porosity < 1)) throw Error(strf("generate: porosity must be in (0, 1) (got %g)", s.porosity));
  return s;
}

/// The radii, largest first (they are the hardest to place): a count, or enough solid volume for the porosity.
std::vector<double> draw_radii(const GenerateSpec& s, double vol_region, std::mt19937_64& rng, std::uniform_real_distribution<double>& uni) {
  auto draw = [&] { return s.psd ? 0.5 * s.psd->sample(rng) : s.rmin + (s.rmax - s.rmin) * uni(rng); };
  std::vector<double> radii;
  if (s.count >= 0) {
    radii.resize(static_cast<std::size_t>(s.count));
    for (double& r : radii) r = draw();
  } else {
    const double target = (1 - s.porosity) * vol_region;
    double v = 0;
    while (v < target) {
      const double r = draw();
      // stop at the ball that lands closest to the target volume
      if (v + sphere_volume(r) > target && (v + sphere_volume(r) - target) > (target - v)) break;
      radii.push_back(r);
      v += sphere_volume(r);
    }
  }
  std::sort(radii.begin(), radii.end(), std::greater<>());
  return radii;
}

/// The grid of the balls that can touch the region, existing ones included.
PlacementGrid existing_balls(const World& w, const GenerateSpec& s) {
  const Balls& b = w.balls();
  double rbig = s.rmax;
  for (std::size_t i = 0; i < b.size(); ++i) rbig = std::max(rbig, b.radius[i]);
  // existing balls bigger than 2 rmax need a wider search
  const double h = 2 * s.rmax;
  PlacementGrid grid(h, static_cast<int>(std::ceil((rbig + s.rmax) / h)));
  for (std::size_t i = 0; i < b.size(); ++i) {
    const Vec3& p = b.pos[i];
    if ((p.array() < (s.lo.array() - b.radius[i] - s.rmax)).any() || (p.array() > (s.hi.array() + b.radius[i] + s.rmax)).any()) continue;
    grid.insert({p, b.radius[i]});
  }
  return grid;
}

/// With a psd: the produced distribution at each sieve size, on the basis the target was given in
/// (for clumps: of their bounding diameters).
void report_psd(const GenerateSpec& s, const std::vector<Placed>& placed, GenerateResult& out) {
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
}

/// A clump in each placed bounding sphere: template by number fraction, random orientation;
/// returns their solid volume.
double add_clumps(World& w, const GenerateSpec& s, const std::vector<Placed>& placed, std::mt19937_64& rng,
                  std::uniform_real_distribution<double>& uni, GenerateResult& out) {
  double solid = 0;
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
    solid += t.union_volume * cs.scale * cs.scale * cs.scale;
  }
  return solid;
}

}  // namespace

GenerateResult generate_balls(World& w, const GenerateSpec& spec_in) {
  const GenerateSpec s = checked_spec(w, spec_in);
  const Vec3 ext = s.hi - s.lo;
  std::mt19937_64& rng = w.rng();
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  const double vol_region = ext.x() * ext.y() * ext.z();
  const std::vector<double> radii = draw_radii(s, vol_region, rng, uni);
  PlacementGrid grid = existing_balls(w, s);

  // random sequential addition, biggest first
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
      if (grid.free_at(p, r)) {
        placed.push_back({p, r});
        grid.insert({p, r});
        solid += sphere_volume(r);
        ok = true;
        break;
      }
    }
    if (!ok) {
      throw Error(
          strf("generate: the region is too small: placed %zu of %zu balls without overlap in %lld attempts "
               "(porosity reached %.3f). Random placement jams near porosity 0.62: enlarge the region, ask for fewer "
               "balls or a higher porosity, and let a loose bed settle under gravity for a denser one",
               placed.size(), radii.size(), static_cast<long long>(out.attempts), 1 - solid / vol_region));
    }
  }
  report_psd(s, placed, out);
  if (!s.shapes.empty()) {
    out.porosity = 1 - add_clumps(w, s, placed, rng, uni, out) / vol_region;
    return out;
  }
  // add the balls in placement order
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
