#include "engine/io/frames.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

#include "engine/contact/registry.hpp"
#include "engine/world.hpp"

namespace scree::io {

namespace {

// the frame's datasets by name, each with the bytes it stores (little-endian float64 or int64:
// this host's own order, checked below), for the frame's checksum
using FrameBytes = std::vector<std::pair<std::string, std::vector<unsigned char>>>;
static_assert(std::endian::native == std::endian::little, "the frame checksum hashes the stored little-endian bytes as they lie in memory");

template <class T>
void keep_bytes(FrameBytes& kept, const char* name, const T* data, std::size_t count) {
  std::vector<unsigned char> b(count * sizeof(T));
  if (count > 0) std::memcpy(b.data(), data, b.size());
  kept.emplace_back(name, std::move(b));
}

template <class T>
void frame_field(H5Run& f, int k, const char* name, const std::vector<T>& v, const char* unit, FrameBytes& kept) {
  if constexpr (std::is_same_v<T, Vec3>) {
    std::vector<double> flat(3 * v.size());
    for (std::size_t i = 0; i < v.size(); ++i)
      for (int c = 0; c < 3; ++c) flat[3 * i + static_cast<std::size_t>(c)] = v[i][c];
    f.frame_field(k, name, flat.data(), v.size(), 3, unit);
    keep_bytes(kept, name, flat.data(), flat.size());
  } else if constexpr (std::is_same_v<T, double>) {
    f.frame_field(k, name, v.data(), v.size(), 1, unit);
    keep_bytes(kept, name, v.data(), v.size());
  } else {
    std::vector<long long> iv(v.begin(), v.end());
    f.frame_field_i64(k, name, iv.data(), iv.size(), unit);
    keep_bytes(kept, name, iv.data(), iv.size());
  }
}

// Datasets of a frame group: vectors as (n, 3), quaternions as (n, 4) w x y z, matrices as (n, 3, 3).
DatasetSpec vec_data(const std::string& name, const std::vector<Vec3>& v, const std::string& unit) {
  DatasetSpec d{name, {v.size(), 3}, {}, {}, {}, unit, false};
  d.f64.reserve(3 * v.size());
  for (const Vec3& x : v) d.f64.insert(d.f64.end(), {x.x(), x.y(), x.z()});
  return d;
}
DatasetSpec num_data(const std::string& name, std::vector<double> v, const std::string& unit) {
  const std::size_t n = v.size();
  return {name, {n}, std::move(v), {}, {}, unit, false};
}
DatasetSpec id_data(const std::string& name, std::vector<long long> v) {
  const std::size_t n = v.size();
  return {name, {n}, {}, std::move(v), {}, "", false};
}
DatasetSpec quat_data(const std::string& name, const std::vector<Quat>& q) {
  DatasetSpec d{name, {q.size(), 4}, {}, {}, {}, "", false};
  for (const Quat& x : q) d.f64.insert(d.f64.end(), {x.w(), x.x(), x.y(), x.z()});
  return d;
}

// An axis-aligned box that grows to hold points.
struct Bounds {
  Vec3 lo = Vec3::Constant(kInf), hi = Vec3::Constant(-kInf);
  void add(const Vec3& p, double r = 0) {
    lo = lo.cwiseMin(p - Vec3::Constant(r));
    hi = hi.cwiseMax(p + Vec3::Constant(r));
  }
  bool empty() const { return !(lo.array() <= hi.array()).all(); }
};

// /walls/<k>: the planes (their state and a square patch each) and every mesh at its pose.
GroupSpec walls_group(const World& w) {
  GroupSpec g;
  Bounds box;
  const Balls& b = w.balls();
  for (std::size_t i = 0; i < b.size(); ++i) box.add(b.pos[i], b.radius[i]);
  std::vector<std::vector<Vec3>> posed;
  for (const MeshWall& m : w.meshes()) {
    std::vector<Vec3> p;
    p.reserve(m.mesh->verts.size());
    for (const Vec3& v : m.mesh->verts) p.push_back(m.to_world(v));
    for (const Vec3& v : p) box.add(v);
    posed.push_back(std::move(p));
  }
  const auto& planes = w.planes();
  for (const Plane& p : planes) box.add(p.point);

  if (!planes.empty()) {
    // a plane is infinite; its patch is a square of side `patch_size` (the diagonal of the box
    // that holds the balls, the mesh vertices and the plane points) centred where the box's centre
    // projects onto the plane, so every patch spans what the scene holds
    const double size = box.empty() || (box.hi - box.lo).norm() < 1e-12 ? 1.0 : (box.hi - box.lo).norm();
    const Vec3 c = box.empty() ? Vec3::Zero() : Vec3(0.5 * (box.lo + box.hi));
    g.numbers.emplace_back("patch_size", size);
    std::vector<Vec3> point, normal, vel, force, corners;
    std::vector<long long> id, material;
    DatasetSpec tris{"plane_triangles", {2 * planes.size(), 3}, {}, {}, {}, "", false};
    for (std::size_t i = 0; i < planes.size(); ++i) {
      const Plane& p = planes[i];
      const Vec3 n = p.normal.normalized();
      const Vec3 centre = c - (c - p.point).dot(n) * n;
      Vec3 axis = Vec3::Zero();
      int least = 0;
      for (int a = 1; a < 3; ++a)
        if (std::abs(n[a]) < std::abs(n[least])) least = a;
      axis[least] = 1;
      const Vec3 u = n.cross(axis).normalized(), v = n.cross(u);
      for (const auto& [su, sv] : {std::pair{-1, -1}, {1, -1}, {1, 1}, {-1, 1}}) corners.push_back(centre + 0.5 * size * (su * u + sv * v));
      const int o = static_cast<int>(4 * i);
      tris.i32.insert(tris.i32.end(), {o, o + 1, o + 2, o, o + 2, o + 3});
      point.push_back(p.point);
      normal.push_back(n);
      vel.push_back(p.vel);
      force.push_back(p.force);
      id.push_back(p.id);
      material.push_back(p.material);
    }
    g.datasets.push_back(id_data("plane_id", id));
    g.datasets.push_back(id_data("plane_material", material));
    g.datasets.push_back(vec_data("plane_point", point, "m"));
    g.datasets.push_back(vec_data("plane_normal", normal, ""));
    g.datasets.push_back(vec_data("plane_vel", vel, "m/s"));
    g.datasets.push_back(vec_data("plane_force", force, "N"));
    g.datasets.push_back(vec_data("plane_points", corners, "m"));
    g.datasets.push_back(std::move(tris));
  }

  const auto& meshes = w.meshes();
  if (!meshes.empty()) {
    std::vector<long long> id, material, body, contact;
    std::vector<Vec3> pivot, vel, spin, force, torque;
    DatasetSpec rotation{"mesh_rotation", {meshes.size(), 3, 3}, {}, {}, {}, "", false};
    for (std::size_t i = 0; i < meshes.size(); ++i) {
      const MeshWall& m = meshes[i];
      const long long body_id = m.body >= 0 ? w.bodies()[static_cast<std::size_t>(m.body)].id : -1;
      id.push_back(m.id);
      material.push_back(m.material);
      body.push_back(body_id);
      contact.push_back(m.contact ? 1 : 0);
      pivot.push_back(m.pivot);
      vel.push_back(m.vel);
      spin.push_back(m.spin);
      force.push_back(m.force);
      torque.push_back(m.torque);
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) rotation.f64.push_back(m.rot(r, c));

      GroupSpec mg;
      mg.name = "mesh_" + std::to_string(m.id);
      mg.integers = {{"id", m.id}, {"material", m.material}, {"body", body_id}, {"contact", m.contact ? 1 : 0}};
      mg.strings = {{"name", m.name}};
      DatasetSpec pts = vec_data("points", posed[i], "m");
      pts.share = true;  // a mesh that has not moved links the vertices it had
      DatasetSpec tri{"triangles", {m.mesh->tris.size(), 3}, {}, {}, {}, "", true};
      for (const auto& t : m.mesh->tris) tri.i32.insert(tri.i32.end(), {t[0], t[1], t[2]});
      mg.datasets.push_back(std::move(pts));
      mg.datasets.push_back(std::move(tri));
      g.groups.push_back(std::move(mg));
    }
    g.datasets.push_back(id_data("mesh_id", id));
    g.datasets.push_back(id_data("mesh_material", material));
    g.datasets.push_back(id_data("mesh_body", body));
    g.datasets.push_back(id_data("mesh_contact", contact));
    g.datasets.push_back(vec_data("mesh_pivot", pivot, "m"));
    g.datasets.push_back(std::move(rotation));
    g.datasets.push_back(vec_data("mesh_vel", vel, "m/s"));
    g.datasets.push_back(vec_data("mesh_spin", spin, "rad/s"));
    g.datasets.push_back(vec_data("mesh_force", force, "N"));
    g.datasets.push_back(vec_data("mesh_torque", torque, "N m"));
  }
  return g;
}

// /bodies/<k>: the bodies, the clumps and the cables.
GroupSpec bodies_group(const World& w) {
  GroupSpec g;
  if (!w.bodies().empty()) {
    std::vector<long long> id;
    std::vector<Vec3> pos, vel, spin, force, torque, cforce, ctorque;
    std::vector<Quat> orientation;
    std::vector<double> mass;
    for (const Body& b : w.bodies()) {
      id.push_back(b.id);
      pos.push_back(b.rb.pos());
      orientation.push_back(b.rb.orientation());
      vel.push_back(b.rb.vel());
      spin.push_back(b.rb.spin());
      force.push_back(b.rb.force());
      torque.push_back(b.rb.torque());
      cforce.push_back(b.contact_force);
      ctorque.push_back(b.contact_torque);
      mass.push_back(b.rb.mass());
    }
    g.datasets.push_back(id_data("body_id", id));
    g.datasets.push_back(vec_data("body_pos", pos, "m"));
    g.datasets.push_back(quat_data("body_orientation", orientation));
    g.datasets.push_back(vec_data("body_vel", vel, "m/s"));
    g.datasets.push_back(vec_data("body_spin", spin, "rad/s"));
    g.datasets.push_back(vec_data("body_force", force, "N"));
    g.datasets.push_back(vec_data("body_torque", torque, "N m"));
    g.datasets.push_back(vec_data("body_contact_force", cforce, "N"));
    g.datasets.push_back(vec_data("body_contact_torque", ctorque, "N m"));
    g.datasets.push_back(num_data("body_mass", std::move(mass), "kg"));
  }
  std::vector<long long> cid, tmpl;
  std::vector<Vec3> cpos, cvel, cspin;
  std::vector<Quat> corient;
  std::vector<double> cmass;
  for (const Clump& c : w.clumps()) {
    if (!c.alive()) continue;
    cid.push_back(c.id);
    tmpl.push_back(c.tmpl);
    cpos.push_back(c.rb.pos());
    corient.push_back(c.rb.orientation());
    cvel.push_back(c.rb.vel());
    cspin.push_back(c.rb.spin());
    cmass.push_back(c.rb.mass());
  }
  if (!cid.empty()) {
    g.datasets.push_back(id_data("clump_id", cid));
    g.datasets.push_back(id_data("clump_template", tmpl));
    g.datasets.push_back(vec_data("clump_pos", cpos, "m"));
    g.datasets.push_back(quat_data("clump_orientation", corient));
    g.datasets.push_back(vec_data("clump_vel", cvel, "m/s"));
    g.datasets.push_back(vec_data("clump_spin", cspin, "rad/s"));
    g.datasets.push_back(num_data("clump_mass", std::move(cmass), "kg"));
  }
  if (!w.cables().empty()) {
    std::vector<long long> id, body;
    std::vector<Vec3> ends, force;
    std::vector<double> tension, length;
    DatasetSpec lines{"cable_lines", {w.cables().size(), 2}, {}, {}, {}, "", false};
    for (const Cable& c : w.cables()) {
      id.push_back(c.id);
      body.push_back(w.bodies()[static_cast<std::size_t>(c.body)].id);
      const int o = static_cast<int>(ends.size());
      ends.push_back(c.hitch);
      ends.push_back(c.anchor);
      lines.i32.insert(lines.i32.end(), {o, o + 1});
      force.push_back(c.force);
      tension.push_back(c.tension);
      length.push_back(c.length);
    }
    g.datasets.push_back(id_data("cable_id", id));
    g.datasets.push_back(id_data("cable_body", body));
    g.datasets.push_back(vec_data("cable_points", ends, "m"));
    g.datasets.push_back(std::move(lines));
    g.datasets.push_back(vec_data("cable_force", force, "N"));
    g.datasets.push_back(num_data("cable_tension", std::move(tension), "N"));
    g.datasets.push_back(num_data("cable_length", std::move(length), "m"));
  }
  return g;
}

}  // namespace

int write_frame(H5Run& f, const World& w) {
  const int k = f.frame_begin(w.time(), w.step_count());
  const Balls& b = w.balls();
  FrameBytes kept;
#define SCREE_FRAME(name, type, comps, unit, flags, doc) \
  if ((flags)&kFieldFrame) frame_field(f, k, #name, b.name, unit, kept);
  SCREE_BALL_FIELDS(SCREE_FRAME)
#undef SCREE_FRAME
  // the clump each ball belongs to, by the clump's id (-1: a free ball)
  std::vector<long long> clump(b.size(), -1);
  for (std::size_t i = 0; i < b.size(); ++i)
    if (b.owner[i] >= 0) clump[i] = w.clumps()[static_cast<std::size_t>(b.owner[i])].id;
  f.frame_field_i64(k, "clump", clump.data(), clump.size());
  keep_bytes(kept, "clump", clump.data(), clump.size());
  // the checksum: CRC-32 over the datasets in name order, each its name then its bytes
  // (docs/hdf5.md; read_frame, and so `scree render`, refuses a frame that does not match)
  std::sort(kept.begin(), kept.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
  std::uint32_t crc = 0;
  for (const auto& [name, bytes] : kept) {
    crc = crc32(name.data(), name.size(), crc);
    crc = crc32(bytes.data(), bytes.size(), crc);
  }
  f.frame_integer(k, "checksum", static_cast<long long>(crc));
  f.frame_group("walls", k, walls_group(w));
  f.frame_group("bodies", k, bodies_group(w));
  f.flush();
  return k;
}

void write_tables_meta(H5Run& f, World& w) {
  std::ostringstream m, p;
  const MaterialTable& mt = w.materials();
  for (std::int32_t i = 0; i < mt.size(); ++i) {
    const Material& x = mt[i];
    m << x.name << ": density=" << x.density << " kn=" << x.kn << " ks=" << x.ks << " friction=" << x.friction << " local_damping=" << x.local_damping
      << " young=" << x.young << " poisson=" << x.poisson << "\n";
  }
  for (const ContactSpec& s : mt.contacts()) p << mt[s.a].name << "-" << mt[s.b].name << ": " << contact_spec_text(s) << "\n";
  f.meta_string("materials", m.str());
  f.meta_string("pairs", p.str());
  f.meta_number("dt", w.dt());
}

}  // namespace scree::io
