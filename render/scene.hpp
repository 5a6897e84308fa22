#pragma once
// The render scene: plain lists of what a picture shows (spheres, triangles, lines), the
// camera, the legend and the caption, built from a World or a saved frame. Nothing here calls
// GL, so the builder is tested without a context (tests/test_render.cpp).
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "engine/core/types.hpp"
#include "render/image.hpp"

namespace scree {
class World;
namespace io {
struct FrameData;
}
}  // namespace scree

namespace scree::render {

using Vec3f = Eigen::Vector3f;

/// What a picture is made from: the state of a World, or of a saved frame.
struct SceneInput {
  std::vector<Vec3> pos, vel, force, spin;  ///< per ball (vel, force, spin may be empty)
  std::vector<double> radius;
  std::vector<std::int32_t> material;
  std::vector<std::uint8_t> inside;         ///< per ball, when a measure was asked for
  std::vector<std::string> material_names;  ///< by material index
  struct Mesh {
    std::vector<Vec3> verts;  ///< world coordinates
    std::vector<std::array<std::int32_t, 3>> tris;
    bool virtual_ = false;  ///< contact = false (a measure's volume)
    std::int32_t body = -1;
  };
  std::vector<Mesh> meshes;
  struct PlaneIn {
    Vec3 point, normal;
  };
  std::vector<PlaneIn> planes;
  std::vector<std::array<Vec3, 2>> cables;  ///< hitch -> anchor
  std::vector<Vec3> body_cg;
  double time = 0;
  long long step = 0;
};

/// The world's state now; `measure` >= 0 fills `inside` from that measure's mesh.
SceneInput input_from_world(World& w, int measure = -1);
/// A saved frame (io::read_frame); material names from the run's /meta materials text.
SceneInput input_from_frame(const io::FrameData& f, const std::string& materials_meta);

/// A resolved pinhole camera.
struct Camera {
  Vec3 eye{1, -1, 1}, target{0, 0, 0}, up{0, 0, 1};
  double fov_deg = 30;  ///< vertical field of view
};

/// How the camera is chosen.
struct CameraSpec {
  std::string preset = "iso";  ///< "front", "side", "top", "iso" (direction when fitting)
  std::optional<Vec3> eye, target, up;
  double fov_deg = 30;
  int follow = -1;         ///< body index: frame a region about its cg
  double follow_size = 0;  ///< half-width of that region, m (0: 0.75 x the body's mesh radius)
};

/// The camera presets.
const std::vector<std::string>& camera_presets();
/// Fit a camera looking from `preset`'s direction at the box [lo, hi] so the box fills the
/// image of aspect `aspect` (width / height) with a small margin.
Camera fit_camera(const std::string& preset, const Vec3& lo, const Vec3& hi, double aspect, double fov_deg = 30);
/// The same for a set of points, each with a radius (spheres) or none (radii shorter than pts).
Camera fit_camera(const std::string& preset, const std::vector<Vec3>& pts, const std::vector<double>& radii, double aspect, double fov_deg = 30);

/// How balls are coloured.
struct ColorSpec {
  std::string field = "speed";  ///< a field (color_fields()), or "fixed"
  Rgb fixed{0.78f, 0.63f, 0.40f};
  std::string map = "viridis";
  std::optional<std::array<double, 2>> range;
};
/// The colour fields, in documentation order.
const std::vector<std::string>& color_fields();
/// The unit shown in the legend for a field.
std::string field_unit(const std::string& field);

struct SceneOptions {
  int width = 1280, height = 720;
  CameraSpec camera;
  ColorSpec color;
  bool legend = true;
  std::optional<std::array<Vec3, 2>> cut;    ///< point, normal: hide what lies on the positive side
  std::vector<std::string> hide{"virtual"};  ///< groups not drawn (hide_groups())
  bool caption = true;
  std::string caption_text;  ///< shown before the time and step
  bool edges = true;         ///< dark lines along mesh feature edges
  Rgb background{1, 1, 1};
};
/// The groups `hide` accepts.
const std::vector<std::string>& hide_groups();

struct Sphere {
  Vec3f c;
  float r;
  Rgb col;
};
struct Tri {
  std::array<Vec3f, 3> v;
  Vec3f n;
  Rgb col;
  float alpha = 1;
};
struct Line {
  Vec3f a, b;
  Rgb col;
  float width = 1;  ///< pixels at 720 lines of height
};

struct Legend {
  bool on = false;
  std::string title;
  bool categorical = false;
  std::string map = "viridis";
  double lo = 0, hi = 1;
  std::vector<std::pair<std::string, Rgb>> entries;  ///< categorical entries
};

struct Scene {
  int width = 0, height = 0;
  int view_width = 0;  ///< width of the 3D view; the legend takes the rest on the right
  Rgb background{1, 1, 1};
  std::vector<Sphere> spheres;
  std::vector<Tri> tris;  ///< opaque and translucent (alpha < 1)
  std::vector<Line> lines;
  Camera camera;
  Legend legend;
  std::string caption;
  Vec3 lo = Vec3::Zero(), hi = Vec3::Zero();  ///< bounds of what is drawn (cables excluded)
  std::vector<std::string> warnings;
};

/// Build the scene. Throws scree::Error for an unknown field, colour map, preset or group.
Scene build_scene(const SceneInput& in, const SceneOptions& opt);

/// Legend strip width in pixels for a scene of this size (0 when there is no legend).
int legend_width(const Legend& l, int width, int height);
/// Text scale of the overlay (1 for small images, 2 at 720 lines, ...).
int overlay_scale(int height);
/// Draw the legend and caption onto a rendered image.
void draw_overlay(Image& img, const Scene& s);

}  // namespace scree::render
