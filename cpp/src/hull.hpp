// The exact convex hull of a point set (Quickhull on exact orientation predicates), and the test that replaces a
// closed mesh by it when the mesh is convex up to float rounding (docs/design.md, Numbers).
#pragma once

#include <array>
#include <vector>

#include <glm/vec3.hpp>

#include "snap_grid.hpp"

namespace pip::detail {

/// Triangles of the convex hull of p, counter-clockwise seen from outside, as indices into p. Exact: a point is a
/// corner only when it is strictly outside the hull of the others' so far (orient3d > 0), so points on a facet or
/// an edge are left out and exactly coplanar triangles remain separate (the caller merges them). Empty when all
/// points lie in one plane.
/// Complexity: O(n log n) expected for points in general position; O(n·h) at worst for h hull vertices.
std::vector<std::array<int, 3>> convex_hull(const std::vector<glm::dvec3>& p);

/// What near_convex_hull found.
struct NearHull {
  std::vector<int> offset{0}, index;  ///< the hull's faces, compressed rows in the caller's vertex numbers
  int dropped = 0;                    ///< vertices that are not corners of the hull
  double deviation = 0;               ///< how far inside the hull its vertices lie, at most
  double volume = 0;                  ///< the hull's, in the original coordinates
  std::vector<glm::dvec3> normals;    ///< per face: its unit normal on the grid (the faces are planar there)
  std::vector<int> nearest;           ///< vertex -> the nearest hull corner along the mesh's edges
};

/// The largest inward deviation from its hull that float32 rounding can give a convex mesh whose vertex norms
/// are at most `radius`: see hull.cpp.
double rounding_bound(double radius);

/// The hull of a closed mesh's vertices p, built on `grid` (the Gauss map's, snap_grid.hpp) so that it is
/// exactly convex there: its faces are the hull's faces on the grid (exactly coplanar triangles merged, points on
/// its edges left out), on the vertices' original coordinates. Only when every vertex that is not a hull corner
/// lies within `bound` inside the hull along the normal of each of its faces, and the hull exceeds the mesh's
/// `volume` by at most bound times its area (faces that cut through the hull between vertices on it take
/// volume); otherwise no faces. Depths are measured in the original coordinates. The mesh's faces are compressed
/// rows: face f is index[offset[f]] .. index[offset[f + 1] - 1]. Each depth is found by a walk over the hull from
/// the facets at the nearest corner (along the mesh's edges): an upper bound, so a mesh is never taken for its
/// hull beyond the bound.
/// Complexity: the hull's, plus O(V + sum of face sizes) and a short walk per face corner that is not a corner.
NearHull near_convex_hull(const std::vector<glm::dvec3>& p, const std::vector<int>& offset,
                          const std::vector<int>& index, double volume, double bound, const SnapGrid& grid);

}  // namespace pip::detail
