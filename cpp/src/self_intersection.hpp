// Exact self-intersection of a polygon mesh: the pairs of faces that meet other than along what they share in
// the mesh (a shared vertex, or a shared edge, which is an edge of both). Faces that cross, a face that touches
// another's interior or boundary, and coplanar faces that overlap (two coincident cubes) all count.
//
// Each polygon is tested as triangles (a strictly convex one in a balanced triangulation, so that a 24,000-gon
// cap gives small triangles; any other by ear clipping that tests an ear only against the corners that are not
// convex, found through a grid, so that a float32 24,000-gon whose rim wobbles is O(n log n) too) and every
// decision is an exact orientation of the input's double coordinates (orient.hpp), so there is no tolerance:
// touching is touching. The broad phase sorts the triangles' bounding boxes and sweeps them along their longest
// axis.
#pragma once

#include <array>
#include <cstddef>
#include <vector>

#include <glm/vec3.hpp>

namespace pip::detail {

/// Polygons as compressed rows: polygon p is index[offset[p]] .. index[offset[p + 1] - 1], counter-clockwise
/// or clockwise (orientation does not matter). `face` names each polygon in the caller's numbering; polygons
/// with one name are the pieces of one face and are not tested against each other.
struct PolygonMesh {
  const std::vector<glm::dvec3>& points;
  const std::vector<int>& offset;  ///< #P + 1
  const std::vector<int>& index;   ///< offset.back()
  const std::vector<int>& face;    ///< #P
};

/// The pairs (i, j), i < j, of face names whose faces intersect other than along their shared vertices and
/// edges, sorted, each once. Vertices are shared when their indices are equal: two indices at one position
/// are a contact. A polygon that repeats a vertex is taken with the repeats squeezed out, and triangles of
/// zero area (collinear corners) are left out: they cover no surface that other triangles do not.
/// Complexity: O(n log n + k) for n triangles and k pairs of overlapping boxes (about n on meshes whose faces
/// are small next to the whole); O(s²) for each non-convex polygon of s corners.
std::vector<std::array<int, 2>> self_intersections(const PolygonMesh& mesh);

/// A triangle of one of a PolygonMesh's polygons, as self_intersections takes them apart.
struct MeshTriangle {
  std::array<int, 3> v;  ///< mesh vertex indices, in the polygon's order
  int face;              ///< the polygon's face name
};

/// The triangles of every polygon, those of zero area left out.
std::vector<MeshTriangle> polygon_triangles(const PolygonMesh& mesh);

/// The triangles of every polygon (those of zero area left out) and, in `pairs`, every pair of them (indices,
/// i < j) of different faces whose bounding boxes (rounded outward to float) overlap.
std::vector<MeshTriangle> overlapping_triangles(const PolygonMesh& mesh, std::vector<std::array<int, 2>>& pairs);

/// Throws GeometryError (kSelfIntersecting) naming the number of intersecting pairs and the first of them.
void check_self_intersection(const PolygonMesh& mesh);

}  // namespace pip::detail
