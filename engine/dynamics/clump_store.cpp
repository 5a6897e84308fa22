#include "engine/dynamics/clump_store.hpp"

#include <cmath>
#include <string>

#include "engine/core/log.hpp"
#include "engine/core/memory.hpp"
#include "engine/io/checkpoint.hpp"

namespace scree {

static_assert(io::kBlittable<RigidBody>);

// A template's mass convention is not a field of the byte layout: props.method reads "sum" for the
// sum convention (and "sphere", "disjoint" or "columns N" for the union), so load() recovers it
// and the union's volume from what version 2 already stores.
void ClumpStore::save(io::ByteWriter& w) const {
  w.put<std::uint64_t>(templates.size());
  for (const ClumpTemplate& t : templates) {
    w.put_str(t.name);
    w.put_vec(t.spheres);
    w.put(t.props.volume);
    w.put(t.props.centroid);
    w.put(t.props.inertia);
    w.put(t.props.error);
    w.put_str(t.props.method);
    w.put(t.bound);
  }
  w.put<std::uint64_t>(clumps.size());
  for (const Clump& c : clumps) {
    w.put(c.rb);
    w.put(c.tmpl);
    w.put_vec(c.slots);
    w.put_vec(c.local);
    w.put(c.id);
    w.put(c.unbalanced);
  }
}

void ClumpStore::load(io::ByteReader& r) {
  ++version;
  members = ClumpMembers{};
  const auto nt = r.get<std::uint64_t>();
  for (std::uint64_t k = 0; k < nt; ++k) {
    ClumpTemplate t;
    t.name = r.get_str();
    r.get_vec(t.spheres);
    t.props.volume = r.get<double>();
    t.props.centroid = r.get<Vec3>();
    t.props.inertia = r.get<Mat3>();
    t.props.error = r.get<double>();
    t.props.method = r.get_str();
    t.bound = r.get<double>();
    t.mass = t.props.method == "sum" ? MassConvention::sum : MassConvention::exact_union;
    t.union_volume = t.mass == MassConvention::exact_union ? t.props.volume : union_properties(t.spheres).volume;
    templates.push_back(std::move(t));
  }
  const auto nc = r.get<std::uint64_t>();
  for (std::uint64_t k = 0; k < nc; ++k) {
    Clump c;
    c.rb = r.get<RigidBody>();
    c.tmpl = r.get<std::int32_t>();
    r.get_vec(c.slots);
    r.get_vec(c.local);
    c.id = r.get<std::int64_t>();
    c.unbalanced = r.get<Vec3>();
    clumps.push_back(std::move(c));
  }
  // templates of real spheres; each clump of a template that exists, one offset per member
  // (its member slots are checked against the balls by the World)
  const io::LoadCheck check(r.what());
  for (std::size_t k = 0; k < templates.size(); ++k) {
    const ClumpTemplate& t = templates[k];
    if (t.spheres.empty()) check.count(strf("clump_templates[%zu].spheres", k), 0, 1);
    for (std::size_t s = 0; s < t.spheres.size(); ++s) {
      const auto& sp = t.spheres[s];
      if (!std::isfinite(sp[0]) || !std::isfinite(sp[1]) || !std::isfinite(sp[2]) || !(sp[3] > 0) || !std::isfinite(sp[3]))
        check.fail(strf("clump_templates[%zu].spheres[%zu]", k, s), strf("{%g, %g, %g, %g}", sp[0], sp[1], sp[2], sp[3]),
                   "a sphere has a finite centre and a finite radius > 0");
    }
  }
  for (std::size_t k = 0; k < clumps.size(); ++k) {
    const Clump& c = clumps[k];
    const std::string at = strf("clumps[%zu]", k);
    if (!c.alive()) continue;
    check.index(at + ".tmpl", c.tmpl, 0, static_cast<long long>(templates.size()));
    check.size(at + ".local", c.local, c.slots.size());
    check.finite_all(at + ".local", c.local);
    if (const std::string bad = c.rb.check(); !bad.empty()) check.refuse(at, bad);
  }
}

std::size_t ClumpStore::bytes() const {
  std::size_t b = capacity_bytes(templates, clumps, members.clump, members.start, members.row, members.local, rotation, work);
  for (const ClumpTemplate& t : templates) b += capacity_bytes(t.spheres);
  for (const Clump& c : clumps) b += capacity_bytes(c.slots, c.local);
  return b;
}

}  // namespace scree
