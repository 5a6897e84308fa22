#include "render/scene.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>

#include "engine/core/error.hpp"
#include "engine/io/h5file.hpp"
#include "engine/world.hpp"

namespace scree::render {

namespace {

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

bool contains(const std::vector<std::string>& v, const std::string& x) { return std::find(v.begin(), v.end(), x) != v.end(); }

Vec3f f3(const Vec3& v) { return v.cast<float>(); }

// Sutherland-Hodgman: the part of a polygon with side(p) <= 0
template <class F>
std::vector<Vec3> clip_polygon(const std::vector<Vec3>& poly, F side) {
  std::vector<Vec3> out;
  const std::size_t n = poly.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3& a = poly[i];
    const Vec3& b = poly[(i + 1) % n];
    const double sa = side(a), sb = side(b);
    if (sa <= 0) out.push_back(a);
    if ((sa <= 0) != (sb <= 0)) out.push_back(a + (b - a) * (sa / (sa - sb)));
  }
  return out;
}

// the polygon where a plane cuts the box [lo, hi], corners in order around it
std::vector<Vec3> plane_box_polygon(const Vec3& p, const Vec3& n, const Vec3& lo, const Vec3& hi) {
  std::vector<Vec3> pts;
  Vec3 c[8];
  for (int k = 0; k < 8; ++k) c[k] = Vec3((k & 1) ? hi.x() : lo.x(), (k & 2) ? hi.y() : lo.y(), (k & 4) ? hi.z() : lo.z());
  for (int a = 0; a < 8; ++a)
    for (int bit = 1; bit < 8; bit <<= 1) {
      if (a & bit) continue;
      const int b = a | bit;
      const double sa = (c[a] - p).dot(n), sb = (c[b] - p).dot(n);
      if (sa == 0) pts.push_back(c[a]);
      if ((sa < 0 && sb > 0) || (sa > 0 && sb < 0)) pts.push_back(c[a] + (c[b] - c[a]) * (sa / (sa - sb)));
      if (sb == 0 && (a | bit) == 7) pts.push_back(c[b]);
    }
  if (pts.size() < 3) return {};
  Vec3 m = Vec3::Zero();
  for (const auto& q : pts) m += q;
  m /= static_cast<double>(pts.size());
  const Vec3 u = n.unitOrthogonal(), v = n.cross(u);
  std::sort(pts.begin(), pts.end(),
            [&](const Vec3& a, const Vec3& b) { return std::atan2((a - m).dot(v), (a - m).dot(u)) < std::atan2((b - m).dot(v), (b - m).dot(u)); });
  pts.erase(std::unique(pts.begin(), pts.end(), [](const Vec3& a, const Vec3& b) { return (a - b).norm() < 1e-12; }), pts.end());
  return pts.size() >= 3 ? pts : std::vector<Vec3>{};
}

struct Dir {
  Vec3 to_eye, up;
};
Dir preset_dir(const std::string& preset) {
  if (preset == "front") return {Vec3(1, 0, 0), Vec3(0, 0, 1)};
  if (preset == "side") return {Vec3(0, -1, 0), Vec3(0, 0, 1)};
  if (preset == "top") return {Vec3(0, 0, 1), Vec3(0, 1, 0)};
  if (preset == "iso") return {Vec3(0.6, -1.0, 0.7).normalized(), Vec3(0, 0, 1)};
  throw Error("unknown camera preset '" + preset + "' (presets: " + join(camera_presets()) + ")");
}

std::string fmt3(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3g", v);
  return b;
}

}  // namespace

const std::vector<std::string>& camera_presets() {
  static const std::vector<std::string> p = {"front", "side", "top", "iso"};
  return p;
}
const std::vector<std::string>& color_fields() {
  static const std::vector<std::string> f = {"speed", "force", "z", "radius", "spin", "material", "inside"};
  return f;
}
const std::vector<std::string>& hide_groups() {
  static const std::vector<std::string> g = {"balls", "walls", "planes", "meshes", "bodies", "virtual", "cables"};
  return g;
}
std::string field_unit(const std::string& f) {
  if (f == "speed") return "m/s";
  if (f == "force") return "N";
  if (f == "z" || f == "radius") return "m";
  if (f == "spin") return "rad/s";
  return "";
}

SceneInput input_from_world(World& w, int measure) {
  SceneInput in;
  const Balls& b = w.balls();
  in.pos = b.pos;
  in.vel = b.vel;
  in.force = b.force;
  in.spin = b.spin;
  in.radius = b.radius;
  in.material = b.material;
  for (std::int32_t k = 0; k < w.materials().size(); ++k) in.material_names.push_back(w.materials()[k].name);
  for (const MeshWall& m : w.meshes()) {
    SceneInput::Mesh o;
    o.verts.reserve(m.mesh->verts.size());
    for (const Vec3& v : m.mesh->verts) o.verts.push_back(m.to_world(v));
    o.tris = m.mesh->tris;
    o.virtual_ = !m.contact;
    o.body = m.body;
    in.meshes.push_back(std::move(o));
  }
  for (const Plane& p : w.planes()) in.planes.push_back({p.point, p.normal});
  for (const Cable& c : w.cables()) in.cables.push_back({c.hitch, c.anchor});
  for (const Body& bd : w.bodies()) in.body_cg.push_back(bd.rb.pos());
  if (measure >= 0) {
    const Measure& q = w.measure(static_cast<std::size_t>(measure));
    const MeshWall& m = w.meshes()[static_cast<std::size_t>(q.mesh)];
    in.inside.resize(b.size());
    for (std::size_t i = 0; i < b.size(); ++i) in.inside[i] = q.inside->inside(m.to_local(b.pos[i])) ? 1 : 0;
  }
  in.time = w.time();
  in.step = w.step_count();
  return in;
}

SceneInput input_from_frame(const io::FrameData& f, const std::string& materials_meta) {
  SceneInput in;
  auto vec = [&](const char* name, std::vector<Vec3>& out) {
    const std::vector<double>* v = f.field(name);
    if (!v || v->size() != 3 * f.n) return;
    out.resize(f.n);
    for (std::size_t i = 0; i < f.n; ++i) out[i] = Vec3((*v)[3 * i], (*v)[3 * i + 1], (*v)[3 * i + 2]);
  };
  vec("pos", in.pos);
  if (in.pos.size() != f.n || f.n == 0) {
    if (f.n > 0) throw Error("the frame has no pos field of shape (n, 3)");
  }
  vec("vel", in.vel);
  vec("force", in.force);
  vec("spin", in.spin);
  const std::vector<double>* r = f.field("radius");
  if (f.n > 0 && (!r || r->size() != f.n)) throw Error("the frame has no radius field");
  if (r) in.radius = *r;
  if (const std::vector<double>* m = f.field("material"); m && m->size() == f.n)
    for (double x : *m) in.material.push_back(static_cast<std::int32_t>(x));
  std::istringstream s(materials_meta);
  std::string line;
  while (std::getline(s, line)) in.material_names.push_back(line.substr(0, line.find(':')));
  in.time = f.time;
  in.step = f.step;
  return in;
}

Camera fit_camera(const std::string& preset, const std::vector<Vec3>& pts, const std::vector<double>& radii, double aspect, double fov_deg) {
  const Dir d = preset_dir(preset);
  const Vec3 f = -d.to_eye;
  const Vec3 r = f.cross(d.up).normalized(), u = r.cross(f);
  const double tv = std::tan(fov_deg * kPi / 360.0), th = tv * aspect, m = 0.9;
  Vec3 lo = Vec3::Constant(kInf), hi = Vec3::Constant(-kInf);
  for (const Vec3& p : pts) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  if (pts.empty()) lo = hi = Vec3::Zero();
  Vec3 c = 0.5 * (lo + hi);
  const double diag = (hi - lo).norm();
  double dist = 0;
  auto rad = [&](std::size_t i) { return i < radii.size() ? radii[i] : 0.0; };
  for (int it = 0; it < 4; ++it) {
    // the distance at which every point fits, then centre the projected extent
    dist = 0;
    for (std::size_t i = 0; i < pts.size(); ++i) {
      const Vec3 q = pts[i] - c;
      dist = std::max(dist, std::max((std::abs(q.dot(r)) + rad(i)) / (th * m), (std::abs(q.dot(u)) + rad(i)) / (tv * m)) - q.dot(f));
    }
    dist = std::max(dist, 1e-6 + diag * 0.01);
    double xmin = kInf, xmax = -kInf, ymin = kInf, ymax = -kInf;
    for (std::size_t i = 0; i < pts.size(); ++i) {
      const Vec3 q = pts[i] - (c - f * dist);
      const double z = std::max(q.dot(f), 1e-12);
      xmin = std::min(xmin, (q.dot(r) - rad(i)) / z);
      xmax = std::max(xmax, (q.dot(r) + rad(i)) / z);
      ymin = std::min(ymin, (q.dot(u) - rad(i)) / z);
      ymax = std::max(ymax, (q.dot(u) + rad(i)) / z);
    }
    if (pts.empty()) break;
    c += r * (0.5 * (xmin + xmax) * dist) + u * (0.5 * (ymin + ymax) * dist);
  }
  Camera cam;
  cam.target = c;
  cam.eye = c - f * dist;
  cam.up = d.up;
  cam.fov_deg = fov_deg;
  return cam;
}

Camera fit_camera(const std::string& preset, const Vec3& lo, const Vec3& hi, double aspect, double fov_deg) {
  std::vector<Vec3> corner;
  for (int k = 0; k < 8; ++k) corner.emplace_back((k & 1) ? hi.x() : lo.x(), (k & 2) ? hi.y() : lo.y(), (k & 4) ? hi.z() : lo.z());
  return fit_camera(preset, corner, {}, aspect, fov_deg);
}

int overlay_scale(int height) { return std::max(1, height / 300); }

int legend_width(const Legend& l, int width, int height) {
  if (!l.on) return 0;
  const int s = overlay_scale(height), pad = 6 * s;
  int w = text_width(l.title, s);
  if (l.categorical) {
    for (const auto& [name, c] : l.entries) w = std::max(w, 11 * s + text_width(name, s));
  } else {
    int lw = 0;
    for (int k = 0; k <= 4; ++k) lw = std::max(lw, text_width(fmt3(l.lo + (l.hi - l.lo) * k / 4.0), s));
    w = std::max(w, 16 * s + lw);
  }
  return std::min(width / 2, w + 3 * pad);
}

Scene build_scene(const SceneInput& in, const SceneOptions& opt) {
  if (opt.width < 1 || opt.height < 1)
    throw Error("the image size must be at least 1 x 1 (got " + std::to_string(opt.width) + " x " + std::to_string(opt.height) + ")");
  const ColorSpec& cs = opt.color;
  if (cs.field != "fixed" && !contains(color_fields(), cs.field))
    throw Error("unknown colour field '" + cs.field + "' (fields: " + join(color_fields()) + "; or a colour: " + join(color_names()) +
                ", \"#rrggbb\")");
  if (!is_colormap(cs.map)) throw Error("unknown colour map '" + cs.map + "' (maps: " + join(colormap_names()) + ")");
  for (const auto& h : opt.hide)
    if (!contains(hide_groups(), h)) throw Error("unknown group '" + h + "' to hide (groups: " + join(hide_groups()) + ")");
  preset_dir(opt.camera.preset);  // validates
  if (cs.field == "inside" && in.inside.size() != in.pos.size())
    throw Error("color = \"inside\" needs a measure: color = { field = \"inside\", measure = q }");

  const auto hidden = [&](const char* g) { return contains(opt.hide, g); };
  const bool walls_hidden = hidden("walls");
  Scene s;
  s.width = opt.width;
  s.height = opt.height;
  s.background = opt.background;
  const bool has_cut = opt.cut.has_value();
  const Vec3 cut_p = has_cut ? (*opt.cut)[0] : Vec3::Zero();
  const Vec3 cut_n = has_cut ? Vec3((*opt.cut)[1].normalized()) : Vec3::UnitZ();
  const auto side = [&](const Vec3& p) { return has_cut ? (p - cut_p).dot(cut_n) : -1.0; };

  Vec3 lo = Vec3::Constant(kInf), hi = Vec3::Constant(-kInf);
  auto grow = [&](const Vec3& p, double r) {
    lo = lo.cwiseMin(p - Vec3::Constant(r));
    hi = hi.cwiseMax(p + Vec3::Constant(r));
  };

  // balls: the values of the field over the visible ones, then their colours
  std::vector<std::size_t> vis;
  double rmax = 0;
  if (!hidden("balls"))
    for (std::size_t i = 0; i < in.pos.size(); ++i)
      if (side(in.pos[i]) <= 0) vis.push_back(i);
  auto value = [&](std::size_t i) -> double {
    const std::string& f = cs.field;
    if (f == "speed") return i < in.vel.size() ? in.vel[i].norm() : 0.0;
    if (f == "force") return i < in.force.size() ? in.force[i].norm() : 0.0;
    if (f == "spin") return i < in.spin.size() ? in.spin[i].norm() : 0.0;
    if (f == "z") return in.pos[i].z();
    if (f == "radius") return in.radius[i];
    return 0.0;
  };
  const bool categorical = cs.field == "material" || cs.field == "inside";
  double vlo = 0, vhi = 1;
  if (cs.field != "fixed" && !categorical) {
    if (cs.range) {
      vlo = (*cs.range)[0];
      vhi = (*cs.range)[1];
    } else if (!vis.empty()) {
      vlo = kInf;
      vhi = -kInf;
      for (std::size_t i : vis) {
        const double v = value(i);
        vlo = std::min(vlo, v);
        vhi = std::max(vhi, v);
      }
      if (!(vhi > vlo)) vhi = vlo + std::max(std::abs(vlo) * 1e-3, 1e-12);
    }
  }
  const Rgb in_col{0.90f, 0.35f, 0.15f}, out_col{0.70f, 0.72f, 0.76f};
  std::vector<int> mats_seen;
  s.spheres.reserve(vis.size());
  for (std::size_t i : vis) {
    Rgb c = cs.fixed;
    if (cs.field == "material") {
      const int m = i < in.material.size() ? in.material[i] : 0;
      c = category_color(m - 1);
      if (std::find(mats_seen.begin(), mats_seen.end(), m) == mats_seen.end()) mats_seen.push_back(m);
    } else if (cs.field == "inside") {
      c = in.inside[i] ? in_col : out_col;
    } else if (cs.field != "fixed") {
      c = colormap(cs.map, (value(i) - vlo) / (vhi - vlo));
    }
    s.spheres.push_back({f3(in.pos[i]), static_cast<float>(in.radius[i]), c});
    grow(in.pos[i], in.radius[i]);
    rmax = std::max(rmax, in.radius[i]);
  }

  // meshes: triangles clipped by the cut, feature edges
  const Rgb body_col{0.85f, 0.52f, 0.25f}, wall_col{0.66f, 0.69f, 0.74f}, virt_col{0.25f, 0.65f, 0.95f}, edge_col{0.18f, 0.18f, 0.2f};
  if (!walls_hidden && !hidden("meshes"))
    for (const auto& m : in.meshes) {
      if (m.virtual_ && hidden("virtual")) continue;
      if (m.body >= 0 && !m.virtual_ && hidden("bodies")) continue;
      const Rgb col = m.virtual_ ? virt_col : (m.body >= 0 ? body_col : wall_col);
      std::map<std::pair<std::int32_t, std::int32_t>, std::vector<Vec3>> edge_normals;
      for (const auto& t : m.tris) {
        const Vec3 &a = m.verts[static_cast<std::size_t>(t[0])], &b = m.verts[static_cast<std::size_t>(t[1])],
                   &c = m.verts[static_cast<std::size_t>(t[2])];
        Vec3 n = (b - a).cross(c - a);
        if (!(n.norm() > 0)) continue;
        n.normalize();
        for (int e = 0; e < 3; ++e) {
          const std::int32_t i0 = t[static_cast<std::size_t>(e)], i1 = t[static_cast<std::size_t>((e + 1) % 3)];
          edge_normals[{std::min(i0, i1), std::max(i0, i1)}].push_back(n);
        }
        const std::vector<Vec3> poly = clip_polygon({a, b, c}, side);
        for (std::size_t k = 1; k + 1 < poly.size(); ++k) {
          s.tris.push_back({{f3(poly[0]), f3(poly[k]), f3(poly[k + 1])}, f3(n), col, m.virtual_ ? 0.25f : 1.0f});
          for (const Vec3* p : {&poly[0], &poly[k], &poly[k + 1]}) grow(*p, 0);
        }
      }
      if (!opt.edges || m.virtual_) continue;
      for (const auto& [e, ns] : edge_normals) {
        bool feature = ns.size() != 2;
        if (!feature) feature = std::abs(ns[0].dot(ns[1])) < std::cos(25.0 * kPi / 180.0);
        if (!feature) continue;
        const std::vector<Vec3> seg = clip_polygon({m.verts[static_cast<std::size_t>(e.first)], m.verts[static_cast<std::size_t>(e.second)]}, side);
        if (seg.size() >= 2) s.lines.push_back({f3(seg[0]), f3(seg[1]), edge_col, 1.5f});
      }
    }

  if (!(lo.array() <= hi.array()).all()) {  // nothing to bound: the planes' points, or the origin
    lo = hi = Vec3::Zero();
    for (const auto& p : in.planes) grow(p.point, 0);
    grow(0.5 * (lo + hi), 0.5);
  }
  // planes: a patch where each cuts the content's box, grown a little
  struct Patch {
    std::vector<Vec3> poly;
    Vec3 point, normal;
  };
  std::vector<Patch> patches;
  if (!walls_hidden && !hidden("planes")) {
    const double g = std::max(0.01 * (hi - lo).norm(), rmax);
    const Vec3 plo = lo - Vec3::Constant(g), phi = hi + Vec3::Constant(g);
    for (const auto& p : in.planes) {
      std::vector<Vec3> poly = clip_polygon(plane_box_polygon(p.point, p.normal.normalized(), plo, phi), side);
      if (poly.size() >= 3) patches.push_back({poly, p.point, p.normal.normalized()});
    }
  }
  Vec3 flo = lo, fhi = hi;
  for (const auto& p : patches)
    for (const Vec3& q : p.poly) {
      flo = flo.cwiseMin(q);
      fhi = fhi.cwiseMax(q);
    }
  s.lo = flo;
  s.hi = fhi;

  // legend first: it decides how wide the 3D view is
  if (opt.legend && cs.field != "fixed") {
    s.legend.on = true;
    s.legend.map = cs.map;
    if (cs.field == "material") {
      s.legend.categorical = true;
      s.legend.title = "material";
      std::sort(mats_seen.begin(), mats_seen.end());
      for (int m : mats_seen)
        s.legend.entries.emplace_back(m >= 0 && static_cast<std::size_t>(m) < in.material_names.size()
                                          ? in.material_names[static_cast<std::size_t>(m)]
                                          : "material " + std::to_string(m),
                                      category_color(m - 1));
    } else if (cs.field == "inside") {
      s.legend.categorical = true;
      s.legend.title = "measure";
      s.legend.entries = {{"inside", in_col}, {"outside", out_col}};
    } else {
      const std::string unit = field_unit(cs.field);
      s.legend.title = cs.field + (unit.empty() ? "" : " [" + unit + "]");
      s.legend.lo = vlo;
      s.legend.hi = vhi;
    }
  }
  s.view_width = std::max(1, opt.width - legend_width(s.legend, opt.width, opt.height));
  const double aspect = static_cast<double>(s.view_width) / opt.height;

  // camera
  const CameraSpec& c = opt.camera;
  if (c.follow >= 0) {
    if (static_cast<std::size_t>(c.follow) >= in.body_cg.size()) throw Error("camera.follow: no body " + std::to_string(c.follow));
    const Vec3 cg = in.body_cg[static_cast<std::size_t>(c.follow)];
    double size = c.follow_size;
    if (!(size > 0)) {
      for (const auto& m : in.meshes)
        if (m.body == c.follow)
          for (const Vec3& v : m.verts) size = std::max(size, (v - cg).norm());
      size = size > 0 ? 0.75 * size : 0.5;
    }
    s.camera = fit_camera(c.preset, cg - Vec3::Constant(size), cg + Vec3::Constant(size), aspect, c.fov_deg);
  } else {
    // fit what is drawn, not its box: ball centres with their radii, triangle and patch corners
    std::vector<Vec3> pts;
    std::vector<double> radii;
    pts.reserve(s.spheres.size() + 3 * s.tris.size());
    for (const auto& sp : s.spheres) {
      pts.push_back(sp.c.cast<double>());
      radii.push_back(sp.r);
    }
    for (const auto& t : s.tris)
      for (const auto& v : t.v) pts.push_back(v.cast<double>());
    for (const auto& p : patches)
      for (const Vec3& q : p.poly) pts.push_back(q);
    if (pts.empty()) {
      pts = {flo, fhi};
    }
    s.camera = fit_camera(c.preset, pts, radii, aspect, c.fov_deg);
  }
  if (c.target) s.camera.target = *c.target;
  if (c.up) s.camera.up = *c.up;
  if (c.eye) {
    s.camera.eye = *c.eye;
    if (!c.target) s.camera.target = 0.5 * (flo + fhi);
  }
  s.camera.fov_deg = c.fov_deg;
  const Vec3 fwd = s.camera.target - s.camera.eye;
  if (!(fwd.norm() > 0)) throw Error("camera: eye and target are the same point");
  if (fwd.normalized().cross(s.camera.up.normalized()).norm() < 1e-6)
    s.camera.up = std::abs(fwd.normalized().z()) > 0.9 ? Vec3::UnitY() : Vec3::UnitZ();

  // plane patches seen from the side the balls are on (the near walls of a box stay open)
  const Rgb plane_col{0.88f, 0.88f, 0.90f}, plane_edge{0.55f, 0.56f, 0.60f};
  for (const auto& p : patches) {
    if ((s.camera.eye - p.point).dot(p.normal) <= 0) continue;
    for (std::size_t k = 1; k + 1 < p.poly.size(); ++k)
      s.tris.push_back({{f3(p.poly[0]), f3(p.poly[k]), f3(p.poly[k + 1])}, f3(p.normal), plane_col, 1.0f});
    for (std::size_t k = 0; k < p.poly.size(); ++k) s.lines.push_back({f3(p.poly[k]), f3(p.poly[(k + 1) % p.poly.size()]), plane_edge, 1.0f});
  }
  if (!hidden("cables"))
    for (const auto& cb : in.cables) {
      const std::vector<Vec3> seg = clip_polygon({cb[0], cb[1]}, side);
      if (seg.size() >= 2) s.lines.push_back({f3(seg[0]), f3(seg[1]), Rgb{0.1f, 0.1f, 0.1f}, 2.0f});
    }

  // a camera that sees nothing is most likely a mistake
  if (!s.spheres.empty() || !s.tris.empty()) {
    const Vec3 f = fwd.normalized(), r = f.cross(s.camera.up).normalized(), u = r.cross(f);
    const double tv = std::tan(s.camera.fov_deg * kPi / 360.0), th = tv * aspect;
    auto seen = [&](const Vec3f& pf) {
      const Vec3 q = pf.cast<double>() - s.camera.eye;
      const double z = q.dot(f);
      return z > 0 && std::abs(q.dot(r)) <= th * z && std::abs(q.dot(u)) <= tv * z;
    };
    bool any = false;
    for (const auto& sp : s.spheres)
      if (seen(sp.c)) {
        any = true;
        break;
      }
    if (!any)
      for (const auto& t : s.tris)
        if (seen(t.v[0])) {
          any = true;
          break;
        }
    if (!any) s.warnings.push_back("the camera sees nothing of the scene (check eye and target)");
  }

  if (opt.caption) {
    char b[96];
    std::snprintf(b, sizeof b, "t = %.4f s  step %lld", in.time, in.step);
    s.caption = opt.caption_text.empty() ? std::string(b) : opt.caption_text + "   " + b;
  }
  return s;
}

void draw_overlay(Image& img, const Scene& s) {
  const int sc = overlay_scale(s.height), pad = 6 * sc;
  const Rgb ink{0.08f, 0.08f, 0.1f};
  const Legend& l = s.legend;
  if (l.on) {
    const int x0 = s.view_width + pad;
    int y = 2 * pad;
    img.fill_rect(s.view_width, 0, s.width - s.view_width, s.height, s.background);
    draw_text(img, x0, y, l.title, ink, sc);
    y += (kGlyphH + 6) * sc;
    if (l.categorical) {
      for (const auto& [name, c] : l.entries) {
        img.fill_rect(x0, y, 7 * sc, 7 * sc, c);
        img.frame_rect(x0, y, 7 * sc, 7 * sc, ink);
        draw_text(img, x0 + 11 * sc, y, name, ink, sc);
        y += (kGlyphH + 5) * sc;
      }
    } else {
      const int bar_w = 10 * sc;
      const int bar_h = std::max(8, std::min(s.height * 6 / 10, s.height - y - 3 * pad));
      for (int k = 0; k < bar_h; ++k) img.fill_rect(x0, y + k, bar_w, 1, colormap(l.map, 1.0 - static_cast<double>(k) / std::max(1, bar_h - 1)));
      img.frame_rect(x0, y, bar_w, bar_h, ink);
      for (int k = 0; k <= 4; ++k) {
        const int ty = y + (bar_h - 1) * (4 - k) / 4;
        img.fill_rect(x0 + bar_w, ty, 2 * sc, sc, ink);
        const int gy = std::clamp(ty - kGlyphH * sc / 2, 0, s.height - kGlyphH * sc);
        draw_text(img, x0 + bar_w + 4 * sc, gy, fmt3(l.lo + (l.hi - l.lo) * k / 4.0), ink, sc);
      }
    }
  }
  if (!s.caption.empty()) {
    const int tw = text_width(s.caption, sc), th = kGlyphH * sc;
    const int x = pad / 2 + sc, y = s.height - th - pad / 2 - sc;
    img.fill_rect(x - 2 * sc, y - 2 * sc, tw + 4 * sc, th + 4 * sc, Rgb{1, 1, 1}, 0.75f);
    draw_text(img, x, y, s.caption, ink, sc);
  }
}

}  // namespace scree::render
