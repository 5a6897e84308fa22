#include "render/draw.hpp"

#define GL_GLEXT_PROTOTYPES 1
#include <GL/gl.h>
#include <GL/glext.h>
#include <GL/osmesa.h>
#include <dlfcn.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <map>

#include "engine/core/error.hpp"
#include "engine/geometry/mesh.hpp"

namespace scree::render {

namespace {

bool g_fail = false;
constexpr int kMaxSide = 16384;

// OSMesa, and llvmpipe with it (some 45 MB of libraries), is loaded at the first picture, not at
// startup: a run that draws nothing never maps it. Every GL entry point goes through this table.
// clang-format off
#define SCREE_GL_FUNCTIONS(X) \
  X(glAttachShader) X(glBindAttribLocation) X(glBlendFunc) X(glClear) X(glClearColor) \
  X(glClearDepth) X(glCompileShader) X(glCreateProgram) X(glCreateShader) X(glDepthFunc) \
  X(glDepthMask) X(glDisable) X(glDisableVertexAttribArray) X(glDrawArrays) X(glEnable) \
  X(glEnableVertexAttribArray) X(glFinish) X(glGetError) X(glGetFloatv) X(glGetProgramInfoLog) \
  X(glGetProgramiv) X(glGetShaderInfoLog) X(glGetShaderiv) X(glGetUniformLocation) X(glLineWidth) \
  X(glLinkProgram) X(glPolygonOffset) X(glShaderSource) X(glUniform1f) X(glUniformMatrix4fv) \
  X(glUseProgram) X(glVertexAttribPointer) X(glViewport)
// clang-format on

struct GlApi {
#define SCREE_GL_POINTER(name) decltype(&::name) name = nullptr;
  SCREE_GL_FUNCTIONS(SCREE_GL_POINTER)
#undef SCREE_GL_POINTER
  decltype(&::OSMesaCreateContextExt) OSMesaCreateContextExt = nullptr;
  decltype(&::OSMesaMakeCurrent) OSMesaMakeCurrent = nullptr;
  bool loaded = false;
};
GlApi G;

void load_gl() {
  if (G.loaded) return;
  void* lib = nullptr;
  for (const char* name : {"libOSMesa.so.8", "libOSMesa.so"})
    if ((lib = dlopen(name, RTLD_NOW | RTLD_LOCAL))) break;
  if (!lib) throw Error(std::string("cannot load libOSMesa (is libosmesa6 installed?): ") + dlerror());
  auto get_proc = reinterpret_cast<decltype(&::OSMesaGetProcAddress)>(dlsym(lib, "OSMesaGetProcAddress"));
  auto find = [&](const char* name) -> void* {
    void* p = dlsym(lib, name);
    if (!p && get_proc) p = reinterpret_cast<void*>(get_proc(name));
    if (!p) throw Error(std::string("cannot load ") + name + " from libOSMesa");
    return p;
  };
  G.OSMesaCreateContextExt = reinterpret_cast<decltype(G.OSMesaCreateContextExt)>(find("OSMesaCreateContextExt"));
  G.OSMesaMakeCurrent = reinterpret_cast<decltype(G.OSMesaMakeCurrent)>(find("OSMesaMakeCurrent"));
#define SCREE_GL_LOAD(name) G.name = reinterpret_cast<decltype(G.name)>(find(#name));
  SCREE_GL_FUNCTIONS(SCREE_GL_LOAD)
#undef SCREE_GL_LOAD
  G.loaded = true;
}

const char* kSphereVS = R"(#version 120
attribute vec3 a_pos;
attribute float a_rad;
attribute vec3 a_col;
uniform mat4 u_mv, u_proj;
uniform float u_scale;
varying vec3 v_center, v_col;
varying float v_rad;
void main() {
  vec4 pv = u_mv * vec4(a_pos, 1.0);
  v_center = pv.xyz; v_rad = a_rad; v_col = a_col;
  gl_Position = u_proj * pv;
  float d = -pv.z;
  gl_PointSize = 2.0 * a_rad * u_scale / sqrt(max(d * d - a_rad * a_rad, 1e-20)) + 1.0;
})";

const char* kLight = R"(
vec3 shade(vec3 n, vec3 col) {
  vec3 l1 = normalize(vec3(-0.35, 0.55, 0.75));
  vec3 l2 = normalize(vec3(0.6, -0.3, 0.5));
  float d = 0.30 + 0.62 * max(dot(n, l1), 0.0) + 0.18 * max(dot(n, l2), 0.0);
  vec3 h = normalize(l1 + vec3(0.0, 0.0, 1.0));
  float s = 0.20 * pow(max(dot(n, h), 0.0), 40.0);
  return min(col * d + vec3(s), vec3(1.0));
})";

const char* kSphereFS = R"(
uniform mat4 u_proj;
varying vec3 v_center, v_col;
varying float v_rad;
void main() {
  vec2 q = gl_PointCoord * 2.0 - 1.0;
  q.y = -q.y;
  float d2 = dot(q, q);
  if (d2 > 1.0) discard;
  vec3 n = vec3(q, sqrt(1.0 - d2));
  vec4 c = u_proj * vec4(v_center + v_rad * n, 1.0);
  gl_FragDepth = 0.5 * (c.z / c.w) + 0.5;
  vec3 col = shade(n, v_col) * mix(0.55, 1.0, smoothstep(0.0, 0.35, n.z));
  gl_FragColor = vec4(col, 1.0);
})";

const char* kMeshVS = R"(#version 120
attribute vec3 a_pos;
attribute vec3 a_nrm;
attribute vec4 a_col;
uniform mat4 u_mv, u_proj;
varying vec3 v_n, v_p;
varying vec4 v_col;
void main() {
  vec4 pv = u_mv * vec4(a_pos, 1.0);
  v_p = pv.xyz; v_n = mat3(u_mv) * a_nrm; v_col = a_col;
  gl_Position = u_proj * pv;
})";

const char* kMeshFS = R"(
varying vec3 v_n, v_p;
varying vec4 v_col;
void main() {
  vec3 n = normalize(v_n);
  if (dot(n, -v_p) < 0.0) n = -n;
  gl_FragColor = vec4(shade(n, v_col.rgb), v_col.a);
})";

const char* kLineVS = R"(#version 120
attribute vec3 a_pos;
attribute vec3 a_col;
uniform mat4 u_mv, u_proj;
varying vec3 v_col;
void main() {
  v_col = a_col;
  gl_Position = u_proj * (u_mv * vec4(a_pos, 1.0));
  gl_Position.z -= 2e-4 * gl_Position.w;
})";

const char* kLineFS = R"(#version 120
varying vec3 v_col;
void main() { gl_FragColor = vec4(v_col, 1.0); })";

struct Ctx {
  OSMesaContext ctx = nullptr;
  std::vector<unsigned char> buf;
  GLuint sphere = 0, mesh = 0, line = 0;
  float max_point = 64;
};

Ctx& ctx() {
  static Ctx* c = new Ctx;  // kept to the end of the process: no GL teardown at exit
  return *c;
}

GLuint compile(GLenum kind, const std::string& src) {
  const GLuint s = G.glCreateShader(kind);
  const char* p = src.c_str();
  G.glShaderSource(s, 1, &p, nullptr);
  G.glCompileShader(s);
  GLint ok = 0;
  G.glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[2048] = {};
    G.glGetShaderInfoLog(s, sizeof log, nullptr, log);
    throw Error(std::string("render: shader does not compile: ") + log);
  }
  return s;
}

GLuint program(const std::string& vs, const std::string& fs, std::initializer_list<const char*> attribs) {
  const GLuint p = G.glCreateProgram();
  G.glAttachShader(p, compile(GL_VERTEX_SHADER, vs));
  G.glAttachShader(p, compile(GL_FRAGMENT_SHADER, fs));
  GLuint k = 0;
  for (const char* a : attribs) G.glBindAttribLocation(p, k++, a);
  G.glLinkProgram(p);
  GLint ok = 0;
  G.glGetProgramiv(p, GL_LINK_STATUS, &ok);
  if (!ok) {
    char log[2048] = {};
    G.glGetProgramInfoLog(p, sizeof log, nullptr, log);
    throw Error(std::string("render: shaders do not link: ") + log);
  }
  return p;
}

void make_current(int w, int h) {
  const std::string size = std::to_string(w) + " x " + std::to_string(h);
  if (g_fail) throw Error("cannot create an OSMesa context for a " + size + " image (simulated failure)");
  if (w < 1 || h < 1 || w > kMaxSide || h > kMaxSide)
    throw Error("cannot create an OSMesa context for a " + size + " image (each side must be 1 to " + std::to_string(kMaxSide) + " pixels)");
  load_gl();
  Ctx& c = ctx();
  if (!c.ctx) {
    c.ctx = G.OSMesaCreateContextExt(OSMESA_RGBA, 24, 0, 0, nullptr);
    if (!c.ctx) throw Error("cannot create an OSMesa context (is libosmesa6 installed and working?)");
  }
  c.buf.assign(static_cast<std::size_t>(w) * static_cast<std::size_t>(h) * 4, 0);
  if (!G.OSMesaMakeCurrent(c.ctx, c.buf.data(), GL_UNSIGNED_BYTE, w, h))
    throw Error("cannot create an OSMesa context for a " + size + " image (OSMesaMakeCurrent failed)");
  if (!c.sphere) {
    const std::string light = std::string("#version 120\n") + kLight;
    c.sphere = program(kSphereVS, light + kSphereFS, {"a_pos", "a_rad", "a_col"});
    c.mesh = program(kMeshVS, light + kMeshFS, {"a_pos", "a_nrm", "a_col"});
    c.line = program(kLineVS, kLineFS, {"a_pos", "a_col"});
    GLfloat range[2] = {1, 64};
    G.glGetFloatv(GL_ALIASED_POINT_SIZE_RANGE, range);
    c.max_point = range[1];
  }
}

Eigen::Matrix4f look_at(const Vec3& eye, const Vec3& target, const Vec3& up) {
  const Vec3 f = (target - eye).normalized(), r = f.cross(up).normalized(), u = r.cross(f);
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.block<1, 3>(0, 0) = r.transpose();
  m.block<1, 3>(1, 0) = u.transpose();
  m.block<1, 3>(2, 0) = -f.transpose();
  m(0, 3) = -r.dot(eye);
  m(1, 3) = -u.dot(eye);
  m(2, 3) = f.dot(eye);
  return m.cast<float>();
}

Eigen::Matrix4f perspective(double fovy_deg, double aspect, double n, double f) {
  const double t = 1.0 / std::tan(fovy_deg * kPi / 360.0);
  Eigen::Matrix4d m = Eigen::Matrix4d::Zero();
  m(0, 0) = t / aspect;
  m(1, 1) = t;
  m(2, 2) = (f + n) / (n - f);
  m(2, 3) = 2 * f * n / (n - f);
  m(3, 2) = -1;
  return m.cast<float>();
}

void uniforms(GLuint p, const Eigen::Matrix4f& mv, const Eigen::Matrix4f& proj) {
  G.glUseProgram(p);
  G.glUniformMatrix4fv(G.glGetUniformLocation(p, "u_mv"), 1, GL_FALSE, mv.data());
  G.glUniformMatrix4fv(G.glGetUniformLocation(p, "u_proj"), 1, GL_FALSE, proj.data());
}

// draw interleaved float vertices whose attributes 0, 1, 2 have the given component counts
void draw_interleaved(GLenum mode, const std::vector<float>& v, const std::array<int, 3>& sizes) {
  if (v.empty()) return;
  const int per = sizes[0] + sizes[1] + sizes[2];
  const auto stride = static_cast<GLsizei>(per * static_cast<int>(sizeof(float)));
  int offset = 0;
  for (GLuint a = 0; a < 3; ++a) {
    G.glEnableVertexAttribArray(a);
    G.glVertexAttribPointer(a, sizes[a], GL_FLOAT, GL_FALSE, stride, v.data() + offset);
    offset += sizes[a];
  }
  G.glDrawArrays(mode, 0, static_cast<GLsizei>(v.size() / static_cast<std::size_t>(per)));
  for (GLuint a = 0; a < 3; ++a) G.glDisableVertexAttribArray(a);
}

// position, normal, colour with alpha
void draw_mesh_vertices(const std::vector<float>& v) { draw_interleaved(GL_TRIANGLES, v, {3, 3, 4}); }

void push_vertex(std::vector<float>& v, const Vec3f& p, const Vec3f& n, const Rgb& c, float a) {
  v.insert(v.end(), {p.x(), p.y(), p.z(), n.x(), n.y(), n.z(), c.r, c.g, c.b, a});
}

}  // namespace

void simulate_context_failure(bool on) { g_fail = on; }
int max_image_size() { return kMaxSide; }

Image draw(const Scene& s) {
  const int W = s.width, H = s.height;
  make_current(W, H);
  Ctx& c = ctx();
  const int VW = std::clamp(s.view_width > 0 ? s.view_width : W, 1, W);
  const Camera& cam = s.camera;
  const Vec3 f = (cam.target - cam.eye).normalized();

  // depth range from what is drawn
  double zmin = kInf, zmax = 0;
  auto depth = [&](const Vec3& p, double r) {
    const double z = (p - cam.eye).dot(f);
    zmin = std::min(zmin, z - r);
    zmax = std::max(zmax, z + r);
  };
  for (int k = 0; k < 8; ++k) depth(Vec3((k & 1) ? s.hi.x() : s.lo.x(), (k & 2) ? s.hi.y() : s.lo.y(), (k & 4) ? s.hi.z() : s.lo.z()), 0);
  for (const Line& l : s.lines) {
    depth(l.a.cast<double>(), 0);
    depth(l.b.cast<double>(), 0);
  }
  if (!(zmax > 0)) zmax = 1;
  const double znear = std::max(zmax * 1e-4, zmin > 0 ? zmin * 0.8 : zmax * 1e-3), zfar = zmax * 1.2 + 1e-9;
  const Eigen::Matrix4f mv = look_at(cam.eye, cam.target, cam.up);
  const Eigen::Matrix4f proj = perspective(cam.fov_deg, static_cast<double>(VW) / H, znear, zfar);
  const float scale = static_cast<float>(0.5 * H / std::tan(cam.fov_deg * kPi / 360.0));

  G.glViewport(0, 0, VW, H);
  G.glClearColor(s.background.r, s.background.g, s.background.b, 1.0f);
  G.glClearDepth(1.0);
  G.glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  G.glEnable(GL_DEPTH_TEST);
  G.glDepthFunc(GL_LEQUAL);
  G.glDisable(GL_CULL_FACE);
  G.glDisable(GL_BLEND);
  G.glDepthMask(GL_TRUE);

  // opaque triangles (pushed back a little so edges show) and spheres too big for a sprite
  std::vector<float> opaque, clear;
  for (const Tri& t : s.tris) {
    std::vector<float>& v = t.alpha < 1 ? clear : opaque;
    for (const Vec3f& p : t.v) push_vertex(v, p, t.n, t.col, t.alpha);
  }
  std::vector<float> pts;
  pts.reserve(s.spheres.size() * 7);
  static const TriangleSoup ico = icosphere_soup(1.0, 3);
  const float limit = 0.9f * c.max_point;
  for (const Sphere& sp : s.spheres) {
    const float d = (sp.c.cast<double>() - cam.eye).dot(f);
    const float px = d > sp.r ? 2 * sp.r * scale / std::sqrt(d * d - sp.r * sp.r) : 1e9f;
    if (px < limit) {
      pts.insert(pts.end(), {sp.c.x(), sp.c.y(), sp.c.z(), sp.r, sp.col.r, sp.col.g, sp.col.b});
      continue;
    }
    if (d + sp.r <= 0) continue;
    for (const auto& t : ico)
      for (const Vec3& q : t) {
        const Vec3f n = q.cast<float>();
        push_vertex(opaque, sp.c + sp.r * n, n, sp.col, 1.0f);
      }
  }
  uniforms(c.mesh, mv, proj);
  G.glEnable(GL_POLYGON_OFFSET_FILL);
  G.glPolygonOffset(1.0f, 2.0f);
  draw_mesh_vertices(opaque);
  G.glDisable(GL_POLYGON_OFFSET_FILL);

  if (!pts.empty()) {
    uniforms(c.sphere, mv, proj);
    G.glUniform1f(G.glGetUniformLocation(c.sphere, "u_scale"), scale);
    G.glEnable(GL_VERTEX_PROGRAM_POINT_SIZE);
    G.glEnable(GL_POINT_SPRITE);
    draw_interleaved(GL_POINTS, pts, {3, 1, 3});  // centre, radius, colour
    G.glDisable(GL_POINT_SPRITE);
    G.glDisable(GL_VERTEX_PROGRAM_POINT_SIZE);
  }

  // lines, grouped by width
  if (!s.lines.empty()) {
    uniforms(c.line, mv, proj);
    std::map<float, std::vector<float>> by_width;
    for (const Line& l : s.lines) {
      auto& v = by_width[l.width];
      v.insert(v.end(), {l.a.x(), l.a.y(), l.a.z(), l.col.r, l.col.g, l.col.b, l.b.x(), l.b.y(), l.b.z(), l.col.r, l.col.g, l.col.b});
    }
    for (const auto& [w, v] : by_width) {
      G.glLineWidth(std::max(1.0f, w * static_cast<float>(H) / 720.0f));
      const GLsizei stride = 6 * sizeof(float);
      G.glEnableVertexAttribArray(0);
      G.glEnableVertexAttribArray(1);
      G.glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, stride, v.data());
      G.glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, stride, v.data() + 3);
      G.glDrawArrays(GL_LINES, 0, static_cast<GLsizei>(v.size() / 6));
      G.glDisableVertexAttribArray(0);
      G.glDisableVertexAttribArray(1);
    }
  }

  // translucent triangles last, without writing depth
  if (!clear.empty()) {
    uniforms(c.mesh, mv, proj);
    G.glEnable(GL_BLEND);
    G.glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
    G.glDepthMask(GL_FALSE);
    draw_mesh_vertices(clear);
    G.glDepthMask(GL_TRUE);
    G.glDisable(GL_BLEND);
  }
  G.glFinish();
  const GLenum err = G.glGetError();
  G.glUseProgram(0);
  if (err != GL_NO_ERROR) {
    char b[64];
    std::snprintf(b, sizeof b, "render: GL error 0x%04x", err);
    throw Error(b);
  }

  // the buffer's row 0 is the bottom
  Image img(W, H, s.background);
  for (int y = 0; y < H; ++y) {
    const unsigned char* src = &c.buf[static_cast<std::size_t>(H - 1 - y) * static_cast<std::size_t>(W) * 4];
    for (int x = 0; x < VW; ++x) std::memcpy(img.at(x, y), src + 4 * x, 3);
  }
  draw_overlay(img, s);
  return img;
}

void snapshot(const Scene& s, const std::string& png_path) { write_png(png_path, draw(s)); }

}  // namespace scree::render
