// Which face of a family each face of a solid made from it lies in: the origins a k-shape exact solid (folded
// from pair sums, python/pip_addon/core/exact_solid.py) takes its looks from (#12).
#pragma once

#include <vector>

#include "pip/measures.hpp"

namespace pip {

/// What match_family_faces found for each face, corner and vertex of the solid.
struct FaceMatch {
  std::vector<int> face_origins;    ///< #F the family face of each solid face
  std::vector<int> corner_origins;  ///< #L the flat family corner (index into face_indices) behind each corner
  std::vector<int> vertex_origins;  ///< #V the family vertex at each solid vertex, or -1
  int fallbacks = 0;                ///< faces that found no coplanar family face holding their interior point
};

/// Of the solid's size (its bounding diagonal): how far a face's interior point may lie off a family face's
/// plane and outside its polygon and still be in it, and the distance by which their unit normals may differ.
constexpr double kMatchTolerance = 1e-6;
/// Of the size: how near a corner must be to a family corner to be that family vertex.
constexpr double kOnEdgeTolerance = 1e-9;

/// The family face each face of `solid` lies in, where every face of the solid lies in a face of `family` (its
/// faces at the solid's weights, Σ wᵢ·controlsᵢ: a superset that covers the boundary; face_dims #G by k, the
/// dimension of each control's feature in each face). A face takes, among the family faces of an area
/// above 1e-24 size² whose unit Newell normal is within `match_tolerance` of its own, one whose plane holds an
/// interior point of it (the deepest of its centroid and its ears' centroids) within match_tolerance·size and
/// whose polygon holds that point to within the same: the deepest inside, then of the nearest plane, then of the
/// fewest dimensions summed over face_dims (a face ⊕ vertices keeps its own looks), then the lowest number. A
/// face merged from coplanar pieces of several family faces thus takes the one at its interior point. None
/// (counted in fallbacks): the nearest of those parallel faces to the point (plane distance and distance outside
/// the polygon), else the family face of the nearest normal. Each corner takes its family face's nearest corner,
/// and each vertex the family vertex there (within on_edge_tolerance·size, the last such corner's) or -1.
/// @pre nothing: sizes, shapes and indices are checked (std::invalid_argument names the first wrong one), every
/// solid face needs 3 corners, and the family a face of some area when the solid has faces.
/// Complexity O(F·c·n + L·n) expected, c the parallel family faces of a face and n their corners; the solid's
/// faces are matched in threads (in_threads.hpp).
FaceMatch match_family_faces(const LoopMesh& solid, const LoopMesh& family, const std::vector<int>& face_dims,
                             double match_tolerance = kMatchTolerance, double on_edge_tolerance = kOnEdgeTolerance);

}  // namespace pip
