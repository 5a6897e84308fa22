#include "engine/walls/plane_contacts.hpp"

#include <algorithm>
#include <cmath>

#include "engine/core/log.hpp"
#include "engine/core/memory.hpp"
#include "engine/core/parallel.hpp"
#include "engine/io/checkpoint.hpp"

namespace scree {

static_assert(io::kBlittable<Plane>);

std::size_t PlaneContacts::touching() const {
  std::size_t c = 0;
  for (auto t : touch) c += t;
  return c;
}

void PlaneContacts::fold_dissipation(Energy& acc) const {
  for (double v : e_damp) acc.damping += v;
  for (double v : e_fric) acc.friction += v;
  for (double v : e_bound) acc.boundary += v;
}

void PlaneContacts::collect_keyed(const std::vector<std::int64_t>& old_ids) {
  carry.clear(true);
  for (std::size_t i = 0; i + 1 < start.size() && i < old_ids.size(); ++i)
    for (std::int32_t k = start[i]; k < start[i + 1]; ++k) {
      const auto kk = static_cast<std::size_t>(k);
      if (touch[kk]) carry.push(contact_key(old_ids[i], planes[static_cast<std::size_t>(plane[kk])].id), hist[kk], aux, kk);
    }
  carry.sort();
}

void PlaneContacts::collect_rows() {
  carry.clear(false);
  const std::size_t n = start.empty() ? 0 : start.size() - 1;
  carry.start.resize(n + 1);
  for (std::size_t i = 0; i < n; ++i) {
    carry.start[i] = static_cast<std::int32_t>(carry.entries.size());
    for (std::int32_t k = start[i]; k < start[i + 1]; ++k) {
      const auto kk = static_cast<std::size_t>(k);
      if (touch[kk]) carry.push(static_cast<std::uint64_t>(plane[kk]), hist[kk], aux, kk);
    }
  }
  carry.start[n] = static_cast<std::int32_t>(carry.entries.size());
}

void PlaneContacts::build(const Balls& balls, double skin, bool need_aux, bool tracking) {
  const std::size_t n = balls.size();
  start.assign(n + 1, 0);
  plane.clear();
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t w = 0; w < planes.size(); ++w) {
      const double d = (balls.pos[i] - planes[w].point).dot(planes[w].normal);
      if (std::abs(d) < balls.radius[i] + skin) plane.push_back(static_cast<std::int32_t>(w));
    }
    start[i + 1] = static_cast<std::int32_t>(plane.size());
  }
  list_rows();
  const std::size_t nw = plane.size();
  hist.assign(nw, ContactHistory{});
  touch.assign(nw, 0);
  if (need_aux)
    aux.assign(nw, ContactAux{});
  else
    aux.clear();
  f.assign(nw, Vec3::Zero());
  if (tracking) {
    e_strain.assign(nw, 0);
    e_damp.assign(nw, 0);
    e_fric.assign(nw, 0);
    e_bound.assign(nw, 0);
  }
}

void PlaneContacts::carry_keyed(const std::vector<std::int64_t>& ids, bool need_aux) {
  if (!carry.keyed || carry.empty()) return;
  for (std::size_t i = 0; i < ids.size(); ++i)
    for (std::int32_t k = start[i]; k < start[i + 1]; ++k) {
      const auto kk = static_cast<std::size_t>(k);
      const std::int64_t e = carry.find(contact_key(ids[i], planes[static_cast<std::size_t>(plane[kk])].id));
      if (e < 0) continue;
      hist[kk] = carry.entries[static_cast<std::size_t>(e)].h;
      touch[kk] = 1;
      if (need_aux && !carry.aux.empty()) aux[kk] = carry.aux[static_cast<std::size_t>(e)];
    }
}

void PlaneContacts::merge_rows(std::size_t n, bool need_aux) {
  if (carry.keyed || carry.empty()) return;
  n = std::min(n, carry.start.empty() ? 0 : carry.start.size() - 1);
  par_for(n, [&](std::size_t i) {
    std::int32_t b = carry.start[i];
    const std::int32_t b_end = carry.start[i + 1];
    for (std::int32_t k = start[i]; k < start[i + 1] && b < b_end; ++k) {
      const auto w = static_cast<std::uint64_t>(plane[static_cast<std::size_t>(k)]);
      while (b < b_end && carry.entries[static_cast<std::size_t>(b)].key < w) ++b;
      if (b < b_end && carry.entries[static_cast<std::size_t>(b)].key == w) {
        hist[static_cast<std::size_t>(k)] = carry.entries[static_cast<std::size_t>(b)].h;
        touch[static_cast<std::size_t>(k)] = 1;
        if (need_aux && !carry.aux.empty()) aux[static_cast<std::size_t>(k)] = carry.aux[static_cast<std::size_t>(b)];
      }
    }
  });
}

double PlaneContacts::moved() const {
  double d = 0;
  for (const Plane& p : planes) d = std::max(d, (p.point - p.point0).norm());
  return d;
}

void PlaneContacts::list_rows() {
  rows.clear();
  for (std::size_t i = 0; i + 1 < start.size(); ++i)
    if (start[i + 1] > start[i]) rows.push_back(static_cast<std::int32_t>(i));
}

void PlaneContacts::mark_built() {
  for (Plane& p : planes) p.point0 = p.point;
}

void PlaneContacts::save(io::ByteWriter& w) const {
  w.put_vec(planes);
  w.put_vec(start);
  w.put_vec(plane);
  w.put_vec(hist);
  w.put_vec(touch);
  w.put_vec(aux);
  w.put_vec(f);
  w.put_vec(e_strain);
  w.put_vec(e_damp);
  w.put_vec(e_fric);
  w.put_vec(e_bound);
}

void PlaneContacts::load(io::ByteReader& r) {
  r.get_vec(planes);
  r.get_vec(start);
  r.get_vec(plane);
  r.get_vec(hist);
  r.get_vec(touch);
  r.get_vec(aux);
  r.get_vec(f);
  r.get_vec(e_strain);
  r.get_vec(e_damp);
  r.get_vec(e_fric);
  r.get_vec(e_bound);
  // each row's candidates name planes that exist, ascending; per-contact arrays of their length
  const io::LoadCheck check(r.what());
  const std::size_t nc = plane.size(), nrows = check.rows("plane_contacts.start", start, nc);
  for (std::size_t i = 0; i < nrows; ++i)
    for (std::int32_t k = start[i]; k < start[i + 1]; ++k) {
      const std::int32_t w = plane[static_cast<std::size_t>(k)];
      if (w < 0 || static_cast<std::size_t>(w) >= planes.size() || (k > start[i] && w <= plane[static_cast<std::size_t>(k) - 1]))
        check.fail(strf("plane_contacts.plane[%d]", k), std::to_string(w),
                   strf("a plane from 0 to %lld, ascending within row %zu", static_cast<long long>(planes.size()) - 1, i));
    }
  check.size("plane_contacts.hist", hist, nc);
  check.size("plane_contacts.touch", touch, nc);
  check.size("plane_contacts.f", f, nc);
  check.size_or_empty("plane_contacts.aux", aux, nc);
  check.size_or_empty("plane_contacts.e_strain", e_strain, nc);
  check.size_or_empty("plane_contacts.e_damp", e_damp, nc);
  check.size_or_empty("plane_contacts.e_fric", e_fric, nc);
  check.size_or_empty("plane_contacts.e_bound", e_bound, nc);
  for (std::size_t w = 0; w < planes.size(); ++w) {
    const Plane& p = planes[w];
    const std::string at = strf("planes[%zu]", w);
    for (const auto& [name, v] :
         {std::pair{".point", &p.point}, {".normal", &p.normal}, {".vel", &p.vel}, {".point0", &p.point0}, {".force", &p.force}})
      if (!v->allFinite()) check.not_finite(at + name, v->x(), v->y(), v->z());
    if (!(std::abs(p.normal.norm() - 1) < 1e-6))
      check.fail(at + ".normal", strf("(%g, %g, %g)", p.normal.x(), p.normal.y(), p.normal.z()), "a unit vector");
  }
  list_rows();
}

std::size_t PlaneContacts::bytes() const {
  return capacity_bytes(planes, start, plane, rows, hist, touch, aux, f, e_strain, e_damp, e_fric, e_bound) + carry.bytes();
}

}  // namespace scree
