#pragma once
// Triangle meshes: STL import, topology (shared edges and vertices), closest-point queries that
// name the feature (face, edge, vertex) they land on, point-in-mesh, and the mass properties of
// a closed mesh. Everything here works in the mesh's own (local) frame; walls and bodies place
// a mesh in the world with a pose.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "engine/core/types.hpp"

namespace scree {

/// An indexed triangle mesh with its topology.
struct TriMesh {
  std::vector<Vec3> verts;                        ///< vertex positions, m (after scaling)
  std::vector<std::array<std::int32_t, 3>> tris;  ///< vertex indices, counter-clockwise seen from outside
  // filled by make_mesh():
  std::vector<Vec3> normals;                           ///< unit face normals (right-hand rule)
  std::vector<std::array<std::int32_t, 2>> edges;      ///< unique edges as vertex pairs, first < second
  std::vector<std::array<std::int32_t, 3>> tri_edges;  ///< per triangle: edge ids of (v0v1, v1v2, v2v0)
  std::vector<std::int32_t> edge_tris;                 ///< per edge: number of triangles using it
  Vec3 lo = Vec3::Zero(), hi = Vec3::Zero();           ///< bounding box
  std::size_t dropped_degenerate = 0;                  ///< triangles dropped for (near) zero area
  std::size_t open_edges = 0;                          ///< edges used by one triangle only
  std::size_t nonmanifold_edges = 0;                   ///< edges used by more than two triangles
  std::size_t inconsistent_edges = 0;                  ///< edges two neighbours traverse in the same direction

  bool closed() const { return open_edges == 0 && nonmanifold_edges == 0; }
};

/// The first `most` open edges as "(x, y, z)-(x, y, z)" corner pairs, then "and N more".
std::string open_edge_list(const TriMesh& m, std::size_t most);

/// Triangles as three corners each (as an STL file lists them).
using TriangleSoup = std::vector<std::array<Vec3, 3>>;

/// Read an ASCII or binary STL file, scaled by `scale`. Throws scree::Error naming the file for
/// a missing, unreadable, empty or truncated file or a malformed line (with its line number).
TriangleSoup read_stl(const std::string& path, double scale = 1.0);

/// The 12 triangles of the box [lo, hi], counter-clockwise seen from outside.
TriangleSoup box_soup(const Vec3& lo, const Vec3& hi);

/// An icosahedron centred on the origin with its faces split in four `subdivisions` times
/// (0..8, 20 x 4^n triangles) and the new corners pushed out to radius r; counter-clockwise seen
/// from outside. Every corner lies on the sphere, so the solid is slightly smaller than the ball.
TriangleSoup icosphere_soup(double r, int subdivisions);

/// Weld coincident corners (within `weld` x the bounding-box diagonal), drop degenerate
/// triangles (counted), build the topology. Throws scree::Error when no triangle is left.
TriMesh make_mesh(const TriangleSoup& soup, double weld = 1e-9);

/// Which part of a triangle a closest point lies on.
enum class Feature : std::uint8_t { Face, Edge, Vertex };

/// The closest point of a mesh triangle to a query point.
struct ClosestPoint {
  Vec3 point = Vec3::Zero();
  double dist2 = kInf;  ///< squared distance to the query point
  Feature feature = Feature::Face;
  std::int32_t index = -1;  ///< face: triangle index; edge: edge id; vertex: vertex index
};

/// Heap bytes of a mesh's arrays.
std::size_t mesh_bytes(const TriMesh& m);

/// Closest point on triangle `t` of `m` to `p`, with the global id of the feature it lies on.
ClosestPoint closest_on_triangle(const TriMesh& m, std::int32_t t, const Vec3& p);

/// A uniform grid over the triangles of a mesh (local frame) for proximity queries.
class TriangleGrid {
 public:
  TriangleGrid() = default;
  /// `cell` <= 0 picks a size from the mean edge length.
  explicit TriangleGrid(const TriMesh& m, double cell = -1);
  /// Append to `out` (without duplicates) every triangle whose bounding box, grown by r,
  /// contains c. Candidates only: the caller measures distances. Safe to call from several
  /// threads at once (no scratch state).
  void query(const Vec3& c, double r, std::vector<std::int32_t>& out) const;
  std::size_t bytes() const;

 private:
  std::int32_t cell_index(double x, int axis) const;

  Vec3 lo_ = Vec3::Zero(), hi_ = Vec3::Zero();
  double cell_ = 1;
  std::array<std::int32_t, 3> dims_{0, 0, 0};
  std::vector<std::int32_t> start_, items_;         // CSR: cell -> triangles
  std::vector<Vec3> box_lo_, box_hi_;               // per triangle bounding box
  std::vector<std::array<std::int32_t, 3>> first_;  // per triangle: its lowest cell, to drop duplicates
};

/// Point-in-mesh for a closed mesh (thesis §3.3, made robust): counts the triangles a ray along
/// +x crosses, with exact 2-D orientation tests and a symbolic perturbation so a ray through an
/// edge or vertex crosses exactly one of the triangles around it. Nonzero winding number decides
/// for a consistently oriented mesh (either way out), crossing parity otherwise. Points exactly
/// on the surface may go either way.
class InsideTest {
 public:
  InsideTest() = default;
  /// Throws scree::Error if the mesh is not closed ("open mesh: N open edges (the first four as
  /// corner pairs, mesh frame)").
  /// The test keeps its own copy of what it needs: `m` may go away afterwards.
  explicit InsideTest(const TriMesh& m);
  bool inside(const Vec3& p) const;
  const Vec3& lo() const { return lo_; }
  const Vec3& hi() const { return hi_; }

  std::size_t bytes() const;

 private:
  /// What one crossing test needs of a triangle: its corners and face normal.
  struct Tri {
    std::array<Vec3, 3> v;
    Vec3 n;
  };
  Vec3 lo_ = Vec3::Zero(), hi_ = Vec3::Zero();
  bool winding_ = true;  // nonzero winding rule when consistently oriented, else parity
  // triangles binned by their (y, z) extent, for rays along +x
  double cy_ = 1, cz_ = 1;
  std::int32_t ny_ = 0, nz_ = 0;
  std::vector<std::int32_t> start_, items_;
  std::vector<Tri> tris_;
};

/// Volume, centroid and inertia of the solid a closed, outward-oriented mesh bounds.
struct MassProperties {
  double volume = 0;             ///< m^3
  Vec3 centroid = Vec3::Zero();  ///< m
  Mat3 inertia = Mat3::Zero();   ///< about the centroid, for unit density, kg m^2 per (kg/m^3)
};

/// Exact (divergence theorem) mass properties. Throws scree::Error for an open mesh or one
/// whose volume comes out negative (facing inwards).
MassProperties mass_properties(const TriMesh& m);

}  // namespace scree
