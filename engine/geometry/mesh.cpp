#include "engine/geometry/mesh.hpp"

#include <algorithm>
#include <bit>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <memory>
#include <string_view>
#include <unordered_map>

#include "engine/core/error.hpp"
#include "engine/core/log.hpp"
#include "engine/core/memory.hpp"

namespace scree {

namespace {

// ---------------------------------------------------------------------------------------------
// STL reading

/// The whole file as bytes; throws naming the file when it cannot be opened or read.
std::string slurp(const std::string& path) {
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> f(std::fopen(path.c_str(), "rb"), &std::fclose);
  if (!f) throw Error(path + ": cannot open: " + std::strerror(errno));
  std::string data;
  char buf[1 << 16];
  for (;;) {
    const std::size_t got = std::fread(buf, 1, sizeof buf, f.get());
    data.append(buf, got);
    if (got < sizeof buf) break;
  }
  if (std::ferror(f.get())) throw Error(path + ": cannot read: " + std::strerror(errno));
  return data;
}

/// An ASCII STL starts with "solid", holds no NUL byte (binary records nearly always do) and
/// names at least one facet or the end of the solid.
bool looks_ascii(const std::string& d) {
  const std::size_t b = d.find_first_not_of(" \t\r\n");
  if (b == std::string::npos || d.compare(b, 5, "solid") != 0) return false;
  if (d.find('\0') != std::string::npos) return false;
  return d.find("facet") != std::string::npos || d.find("endsolid") != std::string::npos;
}

/// A corner in file units times `scale`; throws when it is not finite.
Vec3 scaled(const std::array<double, 3>& c, double scale, const std::string& where) {
  const Vec3 v = Vec3(c[0], c[1], c[2]) * scale;
  if (!v.allFinite()) throw Error(where + ": non-finite coordinate");
  return v;
}

TriangleSoup parse_binary(const std::string& path, const std::string& d, std::uint32_t n, double scale) {
  static_assert(std::endian::native == std::endian::little, "binary STL reading assumes a little-endian host");
  TriangleSoup soup(n);
  for (std::uint32_t i = 0; i < n; ++i) {
    const char* rec = d.data() + 84 + 50 * static_cast<std::size_t>(i);
    float f[9];
    std::memcpy(f, rec + 12, sizeof f);  // skip the stored normal: it is recomputed
    for (int k = 0; k < 3; ++k)
      soup[i][static_cast<std::size_t>(k)] = scaled({f[3 * k], f[3 * k + 1], f[3 * k + 2]}, scale, strf("%s: triangle %u", path.c_str(), i + 1));
  }
  return soup;
}

/// Parse a number the whole of which is `tok` (locale independent).
bool parse_number(std::string_view tok, double& out) {
  if (!tok.empty() && tok.front() == '+') tok.remove_prefix(1);
  const auto [end, ec] = std::from_chars(tok.data(), tok.data() + tok.size(), out);
  return ec == std::errc() && end == tok.data() + tok.size();
}

TriangleSoup parse_ascii(const std::string& path, const std::string& d, double scale) {
  TriangleSoup soup;
  std::array<Vec3, 3> corners;
  int ncorners = 0;
  bool in_facet = false;
  std::size_t line_no = 0, facet_line = 0;
  std::size_t pos = 0;
  while (pos < d.size()) {
    std::size_t eol = d.find('\n', pos);
    if (eol == std::string::npos) eol = d.size();
    std::string_view line(d.data() + pos, eol - pos);
    pos = eol + 1;
    ++line_no;
    // split into whitespace-separated tokens
    std::string_view tok[6];
    int ntok = 0;
    std::size_t i = 0;
    while (i < line.size()) {
      while (i < line.size() && std::isspace(static_cast<unsigned char>(line[i]))) ++i;
      if (i == line.size()) break;
      const std::size_t j = i;
      while (i < line.size() && !std::isspace(static_cast<unsigned char>(line[i]))) ++i;
      if (ntok < 6) tok[ntok] = line.substr(j, i - j);
      ++ntok;
    }
    if (ntok == 0) continue;
    const std::size_t b = line.find_first_not_of(" \t");
    std::string text(line.substr(b, line.find_last_not_of(" \t\r") + 1 - b));
    if (text.size() > 80) text = text.substr(0, 77) + "...";
    auto fail = [&](const char* why) { return Error(strf("%s:%zu: %s: '%s'", path.c_str(), line_no, why, text.c_str())); };
    const std::string_view kw = tok[0];
    if (kw == "vertex") {
      std::array<double, 3> c{};
      if (ntok != 4 || !parse_number(tok[1], c[0]) || !parse_number(tok[2], c[1]) || !parse_number(tok[3], c[2]))
        throw fail("malformed vertex line (expected 'vertex x y z')");
      if (!in_facet) throw fail("vertex outside a facet");
      if (ncorners == 3) throw fail("more than three vertices in a facet");
      corners[static_cast<std::size_t>(ncorners++)] = scaled(c, scale, strf("%s:%zu", path.c_str(), line_no));
    } else if (kw == "facet") {
      if (in_facet) throw fail(strf("facet begun on line %zu is not closed", facet_line).c_str());
      in_facet = true;
      facet_line = line_no;
      ncorners = 0;
    } else if (kw == "endfacet") {
      if (!in_facet) throw fail("endfacet without a facet");
      if (ncorners != 3) throw fail(strf("facet has %d vertices, expected 3", ncorners).c_str());
      soup.push_back(corners);
      in_facet = false;
    } else if (kw == "outer" || kw == "endloop" || kw == "solid" || kw == "endsolid") {
      // structure only
    } else {
      throw fail("unexpected line in an ASCII STL");
    }
  }
  if (in_facet) throw Error(strf("%s:%zu: file ends inside the facet begun on line %zu", path.c_str(), line_no, facet_line));
  return soup;
}

}  // namespace

TriangleSoup read_stl(const std::string& path, double scale) {
  if (!(scale > 0) || !std::isfinite(scale)) throw Error(strf("%s: scale must be a positive number (got %g)", path.c_str(), scale));
  const std::string d = slurp(path);
  if (d.empty()) throw Error(path + ": empty file");
  TriangleSoup soup;
  std::uint32_t n = 0;
  if (d.size() >= 84) std::memcpy(&n, d.data() + 80, 4);
  const std::uint64_t expect = 84 + 50 * static_cast<std::uint64_t>(n);
  if (d.size() >= 84 && expect == d.size()) {
    soup = parse_binary(path, d, n, scale);
  } else if (looks_ascii(d)) {
    soup = parse_ascii(path, d, scale);
  } else if (d.size() < 84) {
    throw Error(strf("%s: not an STL file (%zu bytes: too short for a binary STL and no ASCII 'solid ... facet')", path.c_str(), d.size()));
  } else {
    const std::size_t holds = (d.size() - 84) / 50;
    if (expect > d.size()) throw Error(strf("%s: truncated: header says %u triangles, file holds %zu", path.c_str(), n, holds));
    throw Error(strf("%s: binary STL header says %u triangles (%llu bytes) but the file has %zu bytes", path.c_str(), n,
                     static_cast<unsigned long long>(expect), d.size()));
  }
  if (soup.empty()) throw Error(path + ": no triangles");
  return soup;
}

// ---------------------------------------------------------------------------------------------
// Builders

namespace {

/// Turn each triangle to face away from `centre` (for convex solids built by hand).
void orient_outwards(TriangleSoup& soup, const Vec3& centre) {
  for (auto& t : soup) {
    const Vec3 n = (t[1] - t[0]).cross(t[2] - t[0]);
    if (n.dot((t[0] + t[1] + t[2]) / 3 - centre) < 0) std::swap(t[1], t[2]);
  }
}

}  // namespace

TriangleSoup box_soup(const Vec3& lo, const Vec3& hi) {
  if (!(lo.array() < hi.array()).all() || !lo.allFinite() || !hi.allFinite())
    throw Error(strf("box: max must exceed min on every axis (size %g x %g x %g)", hi.x() - lo.x(), hi.y() - lo.y(), hi.z() - lo.z()));
  auto corner = [&](int bits) { return Vec3(bits & 1 ? hi.x() : lo.x(), bits & 2 ? hi.y() : lo.y(), bits & 4 ? hi.z() : lo.z()); };
  // the six faces as corner-bit quads, each walked around its rim
  static constexpr int quads[6][4] = {{0, 2, 6, 4}, {1, 3, 7, 5}, {0, 1, 5, 4}, {2, 3, 7, 6}, {0, 1, 3, 2}, {4, 5, 7, 6}};
  TriangleSoup soup;
  for (const auto& q : quads) {
    soup.push_back({corner(q[0]), corner(q[1]), corner(q[2])});
    soup.push_back({corner(q[0]), corner(q[2]), corner(q[3])});
  }
  orient_outwards(soup, (lo + hi) / 2);
  return soup;
}

TriangleSoup icosphere_soup(double r, int subdivisions) {
  if (!(r > 0) || !std::isfinite(r)) throw Error(strf("icosphere: radius must be positive (got %g)", r));
  if (subdivisions < 0 || subdivisions > 8) throw Error(strf("icosphere: subdivisions must be 0..8 (got %d)", subdivisions));
  const double g = (1 + std::sqrt(5.0)) / 2;
  std::vector<Vec3> v = {{-1, g, 0},  {1, g, 0},  {-1, -g, 0}, {1, -g, 0}, {0, -1, g},  {0, 1, g},
                         {0, -1, -g}, {0, 1, -g}, {g, 0, -1},  {g, 0, 1},  {-g, 0, -1}, {-g, 0, 1}};
  for (Vec3& p : v) p.normalize();
  std::vector<std::array<std::int32_t, 3>> f = {{0, 11, 5},  {0, 5, 1},  {0, 1, 7},  {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
                                                {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
                                                {3, 8, 9},   {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
  for (auto& t : f)
    if ((v[t[1]] - v[t[0]]).cross(v[t[2]] - v[t[0]]).dot(v[t[0]]) < 0) std::swap(t[1], t[2]);
  for (int s = 0; s < subdivisions; ++s) {
    std::unordered_map<std::uint64_t, std::int32_t> mid;
    auto midpoint = [&](std::int32_t a, std::int32_t b) {
      const std::uint64_t key = (static_cast<std::uint64_t>(std::min(a, b)) << 32) | static_cast<std::uint32_t>(std::max(a, b));
      auto [it, fresh] = mid.try_emplace(key, static_cast<std::int32_t>(v.size()));
      if (fresh) v.push_back((v[a] + v[b]).normalized());
      return it->second;
    };
    std::vector<std::array<std::int32_t, 3>> next;
    next.reserve(4 * f.size());
    for (const auto& t : f) {
      const std::int32_t ab = midpoint(t[0], t[1]), bc = midpoint(t[1], t[2]), ca = midpoint(t[2], t[0]);
      next.push_back({t[0], ab, ca});
      next.push_back({ab, t[1], bc});
      next.push_back({ca, bc, t[2]});
      next.push_back({ab, bc, ca});
    }
    f.swap(next);
  }
  TriangleSoup soup;
  soup.reserve(f.size());
  for (const auto& t : f) soup.push_back({r * v[t[0]], r * v[t[1]], r * v[t[2]]});
  return soup;
}

// ---------------------------------------------------------------------------------------------
// Welding and topology

namespace {

struct CellKey {
  std::int64_t x, y, z;
  bool operator==(const CellKey&) const = default;
};
struct CellHash {
  std::size_t operator()(const CellKey& k) const {
    const auto u = [](std::int64_t v) { return static_cast<std::uint64_t>(v); };
    return static_cast<std::size_t>((u(k.x) * 73856093u) ^ (u(k.y) * 19349663u) ^ (u(k.z) * 83492791u));
  }
};

}  // namespace

TriMesh make_mesh(const TriangleSoup& soup, double weld) {
  if (!(weld >= 0) || !std::isfinite(weld)) throw Error(strf("mesh: weld tolerance must be >= 0 (got %g)", weld));
  if (soup.empty()) throw Error("mesh has no triangles");
  if (soup.size() > static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max() / 3))
    throw Error(strf("mesh: %zu triangles are more than this build can index", soup.size()));
  Vec3 lo = Vec3::Constant(kInf), hi = Vec3::Constant(-kInf);
  for (std::size_t t = 0; t < soup.size(); ++t)
    for (const Vec3& p : soup[t]) {
      if (!p.allFinite()) throw Error(strf("mesh: triangle %zu has a non-finite corner", t + 1));
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
  const double diag = (hi - lo).norm();
  const double tol = weld * diag, tol2 = tol * tol;
  // cells no smaller than the tolerance: a partner within tol lies in one of the 27 cells
  // around; no smaller than 1e-12 x diag either, so cell numbers stay far inside int64
  const double h = std::max(tol, 1e-12 * diag) > 0 ? std::max(tol, 1e-12 * diag) : 1.0;
  auto cell_of = [&](const Vec3& p) {
    const Vec3 q = (p - lo) / h;
    return CellKey{static_cast<std::int64_t>(std::floor(q.x())), static_cast<std::int64_t>(std::floor(q.y())),
                   static_cast<std::int64_t>(std::floor(q.z()))};
  };
  std::unordered_map<CellKey, std::int32_t, CellHash> head;  // cell -> first vertex in it
  head.reserve(soup.size() * 2);
  std::vector<Vec3> welded;
  std::vector<std::int32_t> next;  // per vertex: the next vertex in its cell
  auto weld_corner = [&](const Vec3& p) {
    const CellKey k = cell_of(p);
    for (std::int64_t dz = -1; dz <= 1; ++dz)
      for (std::int64_t dy = -1; dy <= 1; ++dy)
        for (std::int64_t dx = -1; dx <= 1; ++dx) {
          auto it = head.find({k.x + dx, k.y + dy, k.z + dz});
          if (it == head.end()) continue;
          for (std::int32_t v = it->second; v >= 0; v = next[static_cast<std::size_t>(v)])
            if ((welded[static_cast<std::size_t>(v)] - p).squaredNorm() <= tol2) return v;
        }
    const auto v = static_cast<std::int32_t>(welded.size());
    welded.push_back(p);
    auto [it, fresh] = head.try_emplace(k, v);
    next.push_back(fresh ? -1 : it->second);
    it->second = v;
    return v;
  };

  TriMesh m;
  const double min_area = 1e-12 * diag * diag;
  std::vector<std::int32_t> remap;
  for (const auto& t : soup) {
    const std::array<std::int32_t, 3> idx = {weld_corner(t[0]), weld_corner(t[1]), weld_corner(t[2])};
    remap.resize(welded.size(), -1);
    const Vec3 &a = welded[static_cast<std::size_t>(idx[0])], &b = welded[static_cast<std::size_t>(idx[1])],
               &c = welded[static_cast<std::size_t>(idx[2])];
    if (idx[0] == idx[1] || idx[1] == idx[2] || idx[2] == idx[0] || !(0.5 * (b - a).cross(c - a).norm() >= min_area) || diag == 0) {
      ++m.dropped_degenerate;
      continue;
    }
    // keep only the vertices some kept triangle uses, numbered in first use
    std::array<std::int32_t, 3> out{};
    for (int k = 0; k < 3; ++k) {
      std::int32_t& r = remap[static_cast<std::size_t>(idx[static_cast<std::size_t>(k)])];
      if (r < 0) {
        r = static_cast<std::int32_t>(m.verts.size());
        m.verts.push_back(welded[static_cast<std::size_t>(idx[static_cast<std::size_t>(k)])]);
      }
      out[static_cast<std::size_t>(k)] = r;
    }
    m.tris.push_back(out);
  }
  if (m.tris.empty()) throw Error(strf("mesh has no triangles (%zu degenerate ones dropped)", m.dropped_degenerate));

  m.lo = Vec3::Constant(kInf);
  m.hi = Vec3::Constant(-kInf);
  for (const Vec3& p : m.verts) {
    m.lo = m.lo.cwiseMin(p);
    m.hi = m.hi.cwiseMax(p);
  }
  m.normals.reserve(m.tris.size());
  for (const auto& t : m.tris)
    m.normals.push_back((m.verts[static_cast<std::size_t>(t[1])] - m.verts[static_cast<std::size_t>(t[0])])
                            .cross(m.verts[static_cast<std::size_t>(t[2])] - m.verts[static_cast<std::size_t>(t[0])])
                            .normalized());

  // unique edges; `forward` counts the triangles walking an edge from its lower vertex up
  std::unordered_map<std::uint64_t, std::int32_t> edge_id;
  edge_id.reserve(m.tris.size() * 2);
  std::vector<std::int32_t> forward;
  m.tri_edges.resize(m.tris.size());
  for (std::size_t t = 0; t < m.tris.size(); ++t)
    for (std::size_t k = 0; k < 3; ++k) {
      const std::int32_t u = m.tris[t][k], w = m.tris[t][(k + 1) % 3];
      const std::int32_t a = std::min(u, w), b = std::max(u, w);
      const std::uint64_t key = (static_cast<std::uint64_t>(a) << 32) | static_cast<std::uint32_t>(b);
      auto [it, fresh] = edge_id.try_emplace(key, static_cast<std::int32_t>(m.edges.size()));
      if (fresh) {
        m.edges.push_back({a, b});
        m.edge_tris.push_back(0);
        forward.push_back(0);
      }
      const auto e = static_cast<std::size_t>(it->second);
      m.tri_edges[t][k] = it->second;
      ++m.edge_tris[e];
      if (u < w) ++forward[e];
    }
  for (std::size_t e = 0; e < m.edges.size(); ++e) {
    const std::int32_t n = m.edge_tris[e];
    if (n == 1) ++m.open_edges;
    if (n > 2) ++m.nonmanifold_edges;
    if (n == 2 && forward[e] != 1) ++m.inconsistent_edges;
  }
  return m;
}

// ---------------------------------------------------------------------------------------------
// Closest point

namespace {

// Barycentric coordinates (and edge parameters) this close to 0 count as on the boundary, so a
// point above a shared edge or vertex gets the same feature from every triangle around it.
constexpr double kSnap = 1e-10;

/// Closest point on edge `e`, computed from the edge's own vertex order so every triangle
/// sharing the edge gets the same bits.
ClosestPoint closest_on_edge(const TriMesh& m, std::int32_t e, const Vec3& p) {
  const auto& ev = m.edges[static_cast<std::size_t>(e)];
  const Vec3& a = m.verts[static_cast<std::size_t>(ev[0])];
  const Vec3& b = m.verts[static_cast<std::size_t>(ev[1])];
  const Vec3 d = b - a;
  const double s = (p - a).dot(d) / d.squaredNorm();
  ClosestPoint c;
  if (s <= kSnap) {
    c.point = a;
    c.feature = Feature::Vertex;
    c.index = ev[0];
  } else if (s >= 1 - kSnap) {
    c.point = b;
    c.feature = Feature::Vertex;
    c.index = ev[1];
  } else {
    c.point = a + s * d;
    c.feature = Feature::Edge;
    c.index = e;
  }
  c.dist2 = (p - c.point).squaredNorm();
  return c;
}

}  // namespace

ClosestPoint closest_on_triangle(const TriMesh& m, std::int32_t t, const Vec3& p) {
  const auto& tv = m.tris[static_cast<std::size_t>(t)];
  const Vec3& a = m.verts[static_cast<std::size_t>(tv[0])];
  const Vec3 v0 = m.verts[static_cast<std::size_t>(tv[1])] - a, v1 = m.verts[static_cast<std::size_t>(tv[2])] - a;
  const Vec3 v2 = p - a;
  const double d00 = v0.dot(v0), d01 = v0.dot(v1), d11 = v1.dot(v1), d20 = v2.dot(v0), d21 = v2.dot(v1);
  const double den = d00 * d11 - d01 * d01;
  // barycentric coordinates of p's projection on the plane: u (corner 0), v (1), w (2)
  const double v = (d11 * d20 - d01 * d21) / den, w = (d00 * d21 - d01 * d20) / den, u = 1 - v - w;
  if (u > kSnap && v > kSnap && w > kSnap) {
    ClosestPoint c;
    c.point = a + v * v0 + w * v1;
    c.dist2 = (p - c.point).squaredNorm();
    c.feature = Feature::Face;
    c.index = t;
    return c;
  }
  // outside (or on the rim): the closest point is on an edge p lies beyond; edge k joins
  // corners k and k+1, so its opposite coordinate is w, u, v for k = 0, 1, 2
  const bool beyond[3] = {!(w > kSnap), !(u > kSnap), !(v > kSnap)};
  const auto& te = m.tri_edges[static_cast<std::size_t>(t)];
  ClosestPoint best;
  for (std::size_t k = 0; k < 3; ++k) {
    if (!beyond[k]) continue;
    const ClosestPoint c = closest_on_edge(m, te[k], p);
    if (c.dist2 < best.dist2) best = c;
  }
  return best;
}

// ---------------------------------------------------------------------------------------------
// Triangle grid

TriangleGrid::TriangleGrid(const TriMesh& m, double cell) {
  const std::size_t n = m.tris.size();
  if (n == 0) return;
  box_lo_.resize(n);
  box_hi_.resize(n);
  lo_ = Vec3::Constant(kInf);
  hi_ = Vec3::Constant(-kInf);
  for (std::size_t t = 0; t < n; ++t) {
    Vec3 l = m.verts[static_cast<std::size_t>(m.tris[t][0])], h = l;
    for (std::size_t k = 1; k < 3; ++k) {
      l = l.cwiseMin(m.verts[static_cast<std::size_t>(m.tris[t][k])]);
      h = h.cwiseMax(m.verts[static_cast<std::size_t>(m.tris[t][k])]);
    }
    box_lo_[t] = l;
    box_hi_[t] = h;
    lo_ = lo_.cwiseMin(l);
    hi_ = hi_.cwiseMax(h);
  }
  const Vec3 ext = hi_ - lo_;
  if (!(cell > 0) || !std::isfinite(cell)) {
    // the mean of each triangle's shortest edge: the width of a strip or a fan's sector, where
    // the mean edge would make a cell as long as the strip (a drum's 72 side strips and two
    // fans in 18 cells of ~100 triangles each, every query walking them)
    double sum = 0;
    for (const auto& t : m.tris) {
      double shortest = kInf;
      for (std::size_t k = 0; k < 3; ++k)
        shortest = std::min(shortest, (m.verts[static_cast<std::size_t>(t[(k + 1) % 3])] - m.verts[static_cast<std::size_t>(t[k])]).norm());
      sum += shortest;
    }
    cell = sum / static_cast<double>(n);
    if (!(cell > 0) || !std::isfinite(cell)) cell = ext.maxCoeff() > 0 ? ext.maxCoeff() : 1.0;
  }
  // at most ~8 cells per triangle and 64^3 in all, however small the cell asked for, and at
  // most ~32 cell entries per triangle (a few large triangles among small ones span many cells)
  const double cap = std::clamp(8.0 * static_cast<double>(n), 64.0, 262144.0);
  const double entries_cap = std::max(32.0 * static_cast<double>(n), 4096.0);
  for (int guard = 0;; ++guard) {
    double cells = 1;
    for (int a = 0; a < 3; ++a) {
      dims_[static_cast<std::size_t>(a)] = static_cast<std::int32_t>(std::clamp(std::ceil(ext[a] / cell), 1.0, 262144.0));
      cells *= dims_[static_cast<std::size_t>(a)];
    }
    if (guard > 60) break;
    if (cells > cap) {
      cell *= std::max(1.01, std::cbrt(cells / cap));
      continue;
    }
    // the cell entries the triangles' boxes would make at this size
    cell_ = cell;
    double entries = 0;
    for (std::size_t t = 0; t < n; ++t) {
      double span = 1;
      for (int a = 0; a < 3; ++a) span *= cell_index(box_hi_[t][a], a) - cell_index(box_lo_[t][a], a) + 1;
      entries += span;
    }
    if (entries <= entries_cap) break;
    cell *= 1.26;
  }
  cell_ = cell;
  const auto ncell = static_cast<std::size_t>(dims_[0]) * static_cast<std::size_t>(dims_[1]) * static_cast<std::size_t>(dims_[2]);
  first_.resize(n);
  std::vector<std::array<std::int32_t, 3>> last(n);
  for (std::size_t t = 0; t < n; ++t)
    for (int a = 0; a < 3; ++a) {
      first_[t][static_cast<std::size_t>(a)] = cell_index(box_lo_[t][a], a);
      last[t][static_cast<std::size_t>(a)] = cell_index(box_hi_[t][a], a);
    }
  // CSR in two passes: count, then fill
  start_.assign(ncell + 1, 0);
  auto each_cell = [&](std::size_t t, auto&& fn) {
    for (std::int32_t z = first_[t][2]; z <= last[t][2]; ++z)
      for (std::int32_t y = first_[t][1]; y <= last[t][1]; ++y)
        for (std::int32_t x = first_[t][0]; x <= last[t][0]; ++x)
          fn(static_cast<std::size_t>(x) +
             static_cast<std::size_t>(dims_[0]) * (static_cast<std::size_t>(y) + static_cast<std::size_t>(dims_[1]) * static_cast<std::size_t>(z)));
  };
  for (std::size_t t = 0; t < n; ++t) each_cell(t, [&](std::size_t c) { ++start_[c + 1]; });
  for (std::size_t c = 0; c < ncell; ++c) start_[c + 1] += start_[c];
  items_.resize(static_cast<std::size_t>(start_[ncell]));
  std::vector<std::int32_t> fill(start_.begin(), start_.end() - 1);
  for (std::size_t t = 0; t < n; ++t)
    each_cell(t, [&](std::size_t c) { items_[static_cast<std::size_t>(fill[c]++)] = static_cast<std::int32_t>(t); });
}

std::int32_t TriangleGrid::cell_index(double x, int axis) const {
  const double s = std::floor((x - lo_[axis]) / cell_);
  if (!(s > 0)) return 0;  // NaN too
  const std::int32_t top = dims_[static_cast<std::size_t>(axis)] - 1;
  return s >= top ? top : static_cast<std::int32_t>(s);
}

void TriangleGrid::query(const Vec3& c, double r, std::vector<std::int32_t>& out) const {
  if (dims_[0] == 0 || !(r >= 0)) return;
  const Vec3 qlo = c.array() - r, qhi = c.array() + r;
  if (!(qlo.array() <= hi_.array()).all() || !(qhi.array() >= lo_.array()).all()) return;
  std::array<std::int32_t, 3> i0{}, i1{};
  for (int a = 0; a < 3; ++a) {
    i0[static_cast<std::size_t>(a)] = cell_index(qlo[a], a);
    i1[static_cast<std::size_t>(a)] = cell_index(qhi[a], a);
  }
  for (std::int32_t z = i0[2]; z <= i1[2]; ++z)
    for (std::int32_t y = i0[1]; y <= i1[1]; ++y)
      for (std::int32_t x = i0[0]; x <= i1[0]; ++x) {
        const std::size_t cell =
            static_cast<std::size_t>(x) +
            static_cast<std::size_t>(dims_[0]) * (static_cast<std::size_t>(y) + static_cast<std::size_t>(dims_[1]) * static_cast<std::size_t>(z));
        for (std::int32_t k = start_[cell]; k < start_[cell + 1]; ++k) {
          const auto t = static_cast<std::size_t>(items_[static_cast<std::size_t>(k)]);
          // a triangle spans several cells: report it only from the first cell the query and
          // the triangle share
          const auto& f = first_[t];
          if (std::max(f[0], i0[0]) != x || std::max(f[1], i0[1]) != y || std::max(f[2], i0[2]) != z) continue;
          if ((qhi.array() >= box_lo_[t].array()).all() && (qlo.array() <= box_hi_[t].array()).all()) out.push_back(static_cast<std::int32_t>(t));
        }
      }
}

// ---------------------------------------------------------------------------------------------
// Point in mesh

namespace {

// Exact 2-D orientation in the (y, z) plane. A floating-point filter settles almost every
// call; the rest are summed exactly as floating-point expansions (Shewchuk 1997).

inline void two_sum(double a, double b, double& s, double& e) {
  s = a + b;
  const double bv = s - a, av = s - bv;
  e = (a - av) + (b - bv);
}

/// Sign of the exact sum of `n` doubles.
int exact_sign(const double* x, int n) {
  double e[16];
  int len = 0;
  for (int i = 0; i < n; ++i) {
    double q = x[i];
    int k = 0;
    for (int j = 0; j < len; ++j) {
      double s, err;
      two_sum(q, e[j], s, err);
      if (err != 0) e[k++] = err;
      q = s;
    }
    if (q != 0 || k == 0) e[k++] = q;
    len = k;
  }
  // components grow in magnitude without overlapping: the last one carries the sign
  return (e[len - 1] > 0) - (e[len - 1] < 0);
}

/// Sign of (b - a) x (q - a) in the (y, z) plane, exactly.
int orient_yz(const Vec3& a, const Vec3& b, const Vec3& q) {
  const double l = (b.y() - a.y()) * (q.z() - a.z()), r = (b.z() - a.z()) * (q.y() - a.y());
  const double det = l - r;
  const double bound = 3.3306690738754716e-16 * (std::abs(l) + std::abs(r));
  if (det > bound) return 1;
  if (-det > bound) return -1;
  // det = by qz - by az - ay qz - bz qy + bz ay + az qy, each product split exactly in two
  const double f[6][2] = {{b.y(), q.z()}, {-b.y(), a.z()}, {-a.y(), q.z()}, {-b.z(), q.y()}, {b.z(), a.y()}, {a.z(), q.y()}};
  double terms[12];
  for (int i = 0; i < 6; ++i) {
    const double p = f[i][0] * f[i][1];
    terms[2 * i] = p;
    terms[2 * i + 1] = std::fma(f[i][0], f[i][1], -p);
  }
  return exact_sign(terms, 12);
}

/// orient_yz with q moved to (q.y + eps, q.z + eps^2) for an infinitesimal eps (simulation of
/// simplicity): never 0 unless a and b project to one point. A ray through an edge or vertex
/// then crosses exactly one of the triangles around it, the same one whichever asks.
int orient_yz_sos(const Vec3& a, const Vec3& b, const Vec3& q) {
  const int s = orient_yz(a, b, q);
  if (s != 0) return s;
  if (a.z() != b.z()) return a.z() > b.z() ? 1 : -1;
  if (a.y() != b.y()) return b.y() > a.y() ? 1 : -1;
  return 0;
}

}  // namespace

std::string open_edge_list(const TriMesh& m, std::size_t most) {
  std::string s;
  std::size_t listed = 0;
  for (std::size_t e = 0; e < m.edges.size() && listed < most; ++e) {
    if (m.edge_tris[e] != 1) continue;
    const Vec3 &a = m.verts[static_cast<std::size_t>(m.edges[e][0])], &b = m.verts[static_cast<std::size_t>(m.edges[e][1])];
    s += strf("%s(%.4g, %.4g, %.4g)-(%.4g, %.4g, %.4g)", listed ? ", " : "", a.x(), a.y(), a.z(), b.x(), b.y(), b.z());
    ++listed;
  }
  if (m.open_edges > listed) s += strf(", and %zu more", m.open_edges - listed);
  return s;
}

InsideTest::InsideTest(const TriMesh& m) {
  if (m.open_edges > 0)
    throw Error(m.nonmanifold_edges > 0
                    ? strf("open mesh: %zu open edges (%s), %zu non-manifold edges", m.open_edges, open_edge_list(m, 4).c_str(), m.nonmanifold_edges)
                    : strf("open mesh: %zu open edges (%s)", m.open_edges, open_edge_list(m, 4).c_str()));
  if (m.nonmanifold_edges > 0) throw Error(strf("non-manifold mesh: %zu edges are shared by more than two triangles", m.nonmanifold_edges));
  if (m.tris.empty()) throw Error("inside test: mesh has no triangles");
  winding_ = m.inconsistent_edges == 0;
  lo_ = Vec3::Constant(kInf);
  hi_ = Vec3::Constant(-kInf);
  for (const Vec3& p : m.verts) {
    lo_ = lo_.cwiseMin(p);
    hi_ = hi_.cwiseMax(p);
  }
  // keep the triangles a ray along +x can cross: not those seen edge-on from the x axis
  tris_.reserve(m.tris.size());
  for (const auto& t : m.tris) {
    Tri tr;
    for (std::size_t k = 0; k < 3; ++k) tr.v[k] = m.verts[static_cast<std::size_t>(t[k])];
    if (orient_yz(tr.v[0], tr.v[1], tr.v[2]) == 0) continue;
    tr.n = (tr.v[1] - tr.v[0]).cross(tr.v[2] - tr.v[0]);
    tris_.push_back(tr);
  }
  // about one (y, z) cell per triangle
  const double ey = hi_.y() - lo_.y(), ez = hi_.z() - lo_.z();
  const double target = std::clamp(static_cast<double>(tris_.size()), 1.0, 262144.0);
  const double c = std::sqrt(std::max(ey * ez, 1e-300) / target);
  ny_ = static_cast<std::int32_t>(std::clamp(std::ceil(ey / c), 1.0, 1024.0));
  nz_ = static_cast<std::int32_t>(std::clamp(std::ceil(ez / c), 1.0, 1024.0));
  cy_ = ey > 0 ? ey / ny_ : 1.0;
  cz_ = ez > 0 ? ez / nz_ : 1.0;
  auto iy = [&](double y) { return std::clamp(static_cast<std::int32_t>(std::floor((y - lo_.y()) / cy_)), 0, ny_ - 1); };
  auto iz = [&](double z) { return std::clamp(static_cast<std::int32_t>(std::floor((z - lo_.z()) / cz_)), 0, nz_ - 1); };
  start_.assign(static_cast<std::size_t>(ny_) * static_cast<std::size_t>(nz_) + 1, 0);
  for (int pass = 0; pass < 2; ++pass) {
    std::vector<std::int32_t> fill(start_.begin(), start_.end() - 1);
    for (std::size_t t = 0; t < tris_.size(); ++t) {
      const auto& v = tris_[t].v;
      const std::int32_t y0 = iy(std::min({v[0].y(), v[1].y(), v[2].y()})), y1 = iy(std::max({v[0].y(), v[1].y(), v[2].y()}));
      const std::int32_t z0 = iz(std::min({v[0].z(), v[1].z(), v[2].z()})), z1 = iz(std::max({v[0].z(), v[1].z(), v[2].z()}));
      for (std::int32_t z = z0; z <= z1; ++z)
        for (std::int32_t y = y0; y <= y1; ++y) {
          const auto cell = static_cast<std::size_t>(y + ny_ * z);
          if (pass == 0)
            ++start_[cell + 1];
          else
            items_[static_cast<std::size_t>(fill[cell]++)] = static_cast<std::int32_t>(t);
        }
    }
    if (pass == 0) {
      for (std::size_t k = 1; k < start_.size(); ++k) start_[k] += start_[k - 1];
      items_.resize(static_cast<std::size_t>(start_.back()));
    }
  }
}

bool InsideTest::inside(const Vec3& p) const {
  if (tris_.empty()) return false;
  // the ray runs from p along +x; it misses everything outside the (y, z) box or past hi.x
  if (!(p.x() <= hi_.x() && p.y() >= lo_.y() && p.y() <= hi_.y() && p.z() >= lo_.z() && p.z() <= hi_.z())) return false;
  const std::int32_t y = std::clamp(static_cast<std::int32_t>(std::floor((p.y() - lo_.y()) / cy_)), 0, ny_ - 1);
  const std::int32_t z = std::clamp(static_cast<std::int32_t>(std::floor((p.z() - lo_.z()) / cz_)), 0, nz_ - 1);
  const auto cell = static_cast<std::size_t>(y + ny_ * z);
  int winding = 0, crossings = 0;
  for (std::int32_t k = start_[cell]; k < start_[cell + 1]; ++k) {
    const Tri& t = tris_[static_cast<std::size_t>(items_[static_cast<std::size_t>(k)])];
    // the (perturbed) ray pierces the triangle when p is on the same side of all three edges
    const int s = orient_yz_sos(t.v[0], t.v[1], p);
    if (s == 0 || orient_yz_sos(t.v[1], t.v[2], p) != s || orient_yz_sos(t.v[2], t.v[0], p) != s) continue;
    // ... and ahead of p when p lies behind the plane as seen along +x
    const double behind = t.n.dot(t.v[0] - p);
    if (s > 0 ? behind > 0 : behind < 0) {
      winding += s;
      ++crossings;
    }
  }
  return winding_ ? winding != 0 : (crossings & 1) != 0;
}

// ---------------------------------------------------------------------------------------------
// Mass properties

MassProperties mass_properties(const TriMesh& m) {
  if (!m.closed())
    throw Error(strf("mass properties need a closed mesh (%zu open edges, %zu non-manifold edges)", m.open_edges, m.nonmanifold_edges));
  if (m.inconsistent_edges > 0)
    throw Error(strf("mass properties: %zu edges join triangles of opposite orientation; make all triangles face outwards", m.inconsistent_edges));
  // signed tetrahedra from a point near the mesh (less cancellation than the origin)
  const Vec3 o = (m.lo + m.hi) / 2;
  double vol6 = 0;             // 6 x volume
  Vec3 mom24 = Vec3::Zero();   // 24 x first moment
  Mat3 cov120 = Mat3::Zero();  // 120 x integral of x x^T
  for (const auto& t : m.tris) {
    Mat3 a;
    for (int k = 0; k < 3; ++k) a.col(k) = m.verts[static_cast<std::size_t>(t[static_cast<std::size_t>(k)])] - o;
    const double det = a.determinant();
    vol6 += det;
    mom24 += det * (a.col(0) + a.col(1) + a.col(2));
    // integral over the tetrahedron (0, a0, a1, a2) of x x^T = det/120 (A S A^T), S = 1 + 11^T
    const Vec3 s = a.col(0) + a.col(1) + a.col(2);
    cov120 += det * (a * a.transpose() + s * s.transpose());
  }
  MassProperties mp;
  mp.volume = vol6 / 6;
  const double diag = (m.hi - m.lo).norm();
  if (mp.volume < 0) throw Error(strf("mesh faces inwards (volume %g m^3); reverse the triangle order", mp.volume));
  if (!(mp.volume > 1e-15 * diag * diag * diag)) throw Error(strf("mesh encloses no volume (%g m^3)", mp.volume));
  const Vec3 c = mom24 / 24 / mp.volume;
  mp.centroid = o + c;
  const Mat3 cov = cov120 / 120 - mp.volume * c * c.transpose();  // about the centroid
  mp.inertia = cov.trace() * Mat3::Identity() - cov;
  return mp;
}

std::size_t mesh_bytes(const TriMesh& m) { return capacity_bytes(m.verts, m.tris, m.normals, m.edges, m.tri_edges, m.edge_tris); }

std::size_t TriangleGrid::bytes() const { return capacity_bytes(start_, items_, box_lo_, box_hi_, first_); }

std::size_t InsideTest::bytes() const { return capacity_bytes(start_, items_, tris_); }

}  // namespace scree
