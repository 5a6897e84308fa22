#include "engine/dynamics/clump_store.hpp"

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
}

}  // namespace scree
