// Which corner of which source each corner of a PIP takes its looks from (normal, UV, attributes, edge flags),
// in one pass over the PIP's corners (issue #13). The rules are the add-on's, documented in
// python/pip_addon/looks.py; this is their only implementation.
#pragma once

#include <cstdint>
#include <vector>

namespace pip {

/// One source's Blender corners (loops), its positions already moved into the PIP's frame (its alignment).
/// loop_vertex, loop_polygon, loop_next (the next loop of the same polygon), loop_edge #L; corner_normals #L by 3
/// and polygon_normals #P by 3, unit, row-major; smooth #P; edge_sharp, edge_seam #E (0 or 1).
/// The arrays are borrowed: they must outlive the call.
struct SourceCorners {
  int num_vertices = 0, num_loops = 0, num_polygons = 0, num_edges = 0;
  const int32_t* loop_vertex = nullptr;
  const int32_t* loop_polygon = nullptr;
  const int32_t* loop_next = nullptr;
  const int32_t* loop_edge = nullptr;
  const double* corner_normals = nullptr;
  const double* polygon_normals = nullptr;
  const uint8_t* smooth = nullptr;
  const uint8_t* edge_sharp = nullptr;
  const uint8_t* edge_seam = nullptr;
};

/// A family of k controls as the add-on holds it (core.family.CombinationMesh). M vertices, F faces, C corners:
/// face_sizes #F, face_indices #C in [0, M), face_shape #F in [0, k) (the source a face takes its looks from),
/// face_dims and face_polygons #F by k (the dimension of each shape's feature, and the source polygon of a
/// dimension-2 one, else -1), middle #M by 3 (the positions where no face is degenerate), ends k arrays #M
/// (the vertex of source i each PIP vertex lies on at its end). Borrowed, like SourceCorners.
struct FamilyCorners {
  int k = 0, num_vertices = 0, num_faces = 0, num_corners = 0;
  const int32_t* face_sizes = nullptr;
  const int32_t* face_indices = nullptr;
  const int32_t* face_shape = nullptr;
  const int32_t* face_dims = nullptr;
  const int32_t* face_polygons = nullptr;
  const double* middle = nullptr;
  std::vector<const int32_t*> ends;
};

/// What the PIP's mesh gets, per corner in face order.
struct CornerLooks {
  std::vector<int32_t> loops;    ///< #C the loop of source face_shape[face] the corner takes UVs, attributes from
  std::vector<double> normals;   ///< #C by 3 unit corner normals
  std::vector<uint8_t> smooth;   ///< #F smooth-shading flag
  std::vector<int32_t> sharp;    ///< #S by 2 PIP vertex pairs of sharp edges (source sharp edges, kind borders)
  std::vector<int32_t> seam;     ///< #S by 2 PIP vertex pairs of seams
  std::vector<double> face_normals;  ///< #F by 3 unit Newell normals at the middle
};

/// The looks of every corner of `family` from `sources` (k of them, in control order), as looks.py documents:
/// a corner of a face some source gives a face to takes the loop of that polygon at its end vertex (or, where
/// the polygon has no loop there, the loop at that vertex whose polygon normal is nearest the face's);
/// an edge ⊕ edge face blends the shaded normals of its smooth edges. Ties go to the lowest loop index.
/// @pre every index in range (checked: std::invalid_argument names the first that is not), every end vertex
/// used by some loop. Complexity O(C·d + L + C log C), d the largest number of loops at one source vertex.
CornerLooks corner_looks(const FamilyCorners& family, const std::vector<SourceCorners>& sources);

/// #P: for each of the `num_points` points (#P by 3), the vertex of `positions` (#V by 3) at exactly that
/// position (bit for bit, +0 and -0 apart) that some loop of `loop_vertex` (#L) uses, else -1. When two used
/// vertices share one position every answer is -1: which of them is nearest is then the caller's k-d tree's
/// call (looks.SourceLooks.nearest_vertex). @pre loop_vertex in [0, #V). Complexity O(V + L + P) expected.
std::vector<int32_t> exact_vertices(const double* positions, int num_vertices, const int32_t* loop_vertex,
                                    int num_loops, const double* points, int num_points);

}  // namespace pip
