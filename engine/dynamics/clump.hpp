#pragma once
// Clump templates: rigid sets of overlapping spheres, with the mass properties of their union
// (overlaps count once; the default) or of the sum of their spheres (overlaps counted as often as
// they are covered, as PFC3D 3.0 gave a clump its members' masses). DESIGN §3, thesis §2.5.1 and §5.1.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "engine/core/types.hpp"

namespace scree {

/// Volume, centroid and inertia (about the centroid, unit density) of a union of spheres.
struct UnionProperties {
  double volume = 0;             ///< m^3
  Vec3 centroid = Vec3::Zero();  ///< m
  Mat3 inertia = Mat3::Zero();   ///< kg m^2 per kg/m^3, about the centroid
  double error = 0;              ///< estimated relative error of the volume (0 when exact)
  std::string method;            ///< "sphere", "disjoint" (exact) or "columns N" (quadrature)
};

/// Mass properties of the union of spheres {x, y, z, r}. Exact when no two spheres overlap;
/// otherwise each column of an N x N grid across the union gets the exact x-intervals the
/// spheres cover (their union counted once) and the moments of those intervals, summed by the
/// midpoint rule; the error estimate compares N with N/2. Throws scree::Error for an empty
/// list or a non-positive radius (naming the sphere).
UnionProperties union_properties(const std::vector<std::array<double, 4>>& spheres, int columns = 512);

/// Mass properties of spheres {x, y, z, r} each taken whole and summed, overlaps counted more than
/// once (PFC3D 3.0's clump: mass, centroid and inertia of its member balls). Always exact
/// (method "sum"). Throws as union_properties does.
UnionProperties sum_properties(const std::vector<std::array<double, 4>>& spheres);

/// How a clump template takes its mass from its spheres.
enum class MassConvention : std::uint8_t {
  exact_union,  ///< the union of the spheres, an overlap counted once (the solid the spheres fill)
  sum,          ///< the sum of the spheres, an overlap counted once per sphere covering it (PFC3D 3.0)
};

/// union_properties or sum_properties, as `mass` says.
UnionProperties template_properties(const std::vector<std::array<double, 4>>& spheres, MassConvention mass);

struct TriMesh;

/// Spheres that fill a closed mesh (a clump template from a shape): candidate centres on a
/// `resolution`^3 grid inside the mesh, each with its distance to the surface; the deepest
/// uncovered candidate becomes a sphere of that radius (so every sphere lies inside the mesh),
/// until `max_spheres` are placed or the spheres hold `coverage` of the candidates. Throws
/// scree::Error for an open mesh or when no candidate lies inside.
std::vector<std::array<double, 4>> fill_mesh(const TriMesh& m, int max_spheres, double coverage, int resolution = 24);

/// A clump template: member spheres in the template frame and the mass properties a clump of it
/// carries (the union's or the sum's, as `mass` says).
struct ClumpTemplate {
  std::string name;
  std::vector<std::array<double, 4>> spheres;  ///< x, y, z, r in the template frame
  MassConvention mass = MassConvention::exact_union;
  UnionProperties props;    ///< what a clump carries: density x props.volume is its mass at scale 1
  double union_volume = 0;  ///< the solid the spheres fill (the union, an overlap counted once), m^3
  double bound = 0;         ///< radius of the smallest sphere about the centroid that holds every member, m
};

}  // namespace scree
