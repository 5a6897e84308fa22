#include "engine/generate/rock_shapes.hpp"

#include <algorithm>

namespace scree {

std::vector<ClumpTemplate> rock_shapes() {
  std::vector<ClumpTemplate> shapes(4);
  // 1: long, sides in a ratio above 2
  shapes[0].name = "elongated";
  shapes[0].spheres = {{{-0.3, 0, 0, 0.18}}, {{-0.1, 0, 0, 0.2}}, {{0.1, 0, 0, 0.2}}, {{0.3, 0, 0, 0.18}}};
  // 2: a pyramid: a wide base of three and an apex
  shapes[1].name = "pyramid";
  shapes[1].spheres = {{{0.22, 0, -0.1, 0.2}}, {{-0.11, 0.19, -0.1, 0.2}}, {{-0.11, -0.19, -0.1, 0.2}}, {{0, 0, 0.18, 0.16}}};
  // 3: flat: length / width < 2, height / length < 0.5
  shapes[2].name = "flat";
  shapes[2].spheres = {{{-0.2, -0.14, 0, 0.15}}, {{0.2, -0.14, 0, 0.15}}, {{-0.2, 0.14, 0, 0.15}}, {{0.2, 0.14, 0, 0.15}}, {{0, 0, 0, 0.15}}};
  // 4: round, slightly out of true
  shapes[3].name = "round";
  shapes[3].spheres = {{{-0.06, 0, 0, 0.42}}, {{0.06, 0.02, 0, 0.42}}};
  for (ClumpTemplate& t : shapes) {
    // normalise the bounding diameter to 1
    const UnionProperties u = union_properties(t.spheres, 64);
    double bound = 0;
    for (const auto& sp : t.spheres) bound = std::max(bound, (Vec3(sp[0], sp[1], sp[2]) - u.centroid).norm() + sp[3]);
    for (auto& sp : t.spheres)
      for (double& v : sp) v *= 0.5 / bound;
  }
  return shapes;
}

}  // namespace scree
