// Measures of raw polygon meshes (Blender-style loops, not yet a Polyhedron): volume integrals, loose parts
// and the length of the Gauss-map arcs, each one pass over the loops. The add-on's core/solids.py and
// core/estimate.py call them on every build, on meshes of up to millions of loops.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <vector>

#include "pip/polyhedron.hpp"

namespace pip {

/// A mesh as the add-on reads it from Blender.
/// vertices #V by 3 row-major; face_sizes #F; face_indices sum(face_sizes), each in [0, #V).
struct LoopMesh {
  const std::vector<double>& vertices;
  const std::vector<int>& face_sizes;
  const std::vector<int>& face_indices;
  int num_vertices() const { return static_cast<int>(vertices.size() / 3); }
};

/// Volume, centroid and covariance (∫(x-c)(x-c)ᵀ / volume) of the solid a closed outward mesh bounds.
struct Moments {
  double volume = 0.0;
  std::array<double, 3> centroid{};
  std::array<double, 9> covariance{};  ///< 3 by 3 row-major
};

/// @throws std::invalid_argument when the sizes do not add up to the loops or an index is out of range.
void check_loops(const LoopMesh& mesh);

/// Exact volume integrals over the signed tetrahedra of each polygon's fan (from its first corner) and the
/// vertex mean, which keeps the products small. Volume 0 (|volume| < 1e-300): centroid = vertex mean,
/// covariance 0. A polygon with fewer than 3 corners adds nothing. @pre check_loops. Complexity O(V + loops).
Moments mesh_moments(const LoopMesh& mesh);

/// Loose parts (polygons connected through shared vertices).
struct Parts {
  int count = 0;
  std::vector<int> face_part;    ///< #F part of each polygon
  std::vector<int> vertex_part;  ///< #V part of each vertex, -1 for a vertex no polygon uses
};

/// Parts numbered in order of their lowest vertex index, so the numbering is stable for an unchanged mesh.
/// @pre check_loops. Complexity O(V + loops·α) (union–find).
Parts mesh_parts(const LoopMesh& mesh);

/// Σ over the edges shared by two polygons (each once) of the angle between their unit Newell normals: the
/// total length of the Gauss-map arcs. Edges with no opposite loop are skipped; degenerate polygons have a
/// zero normal (angle π/2 against any other). @pre check_loops. Complexity O(V + loops·d), d the vertex degree.
double gauss_arc_length(const LoopMesh& mesh);

/// #F: the polygons that cancel in pairs, each pair two polygons with the same vertices in opposite cyclic
/// order (a wall inside a solid with nothing on either side, where an Array modifier glues copies): polygons
/// taken in increasing order, each paired with the lowest-numbered opposite one not paired yet. Vertices are
/// compared by index. @pre check_loops. Complexity O(loops) expected (a hash table of cycles).
std::vector<uint8_t> opposite_faces(const LoopMesh& mesh);

/// A mesh with its bent polygons replaced by their triangles (split_bent_polygons).
struct BentSplit {
  int bent = 0;                         ///< how many polygons were bent (0: every output is the input as it was)
  std::vector<int> face_sizes;          ///< #F' polygons: each input polygon whole or as its triangles, in order
  std::vector<int> face_indices;        ///< sum(face_sizes)
  std::vector<int> owners;              ///< #F' the input polygon each output polygon comes from
  std::vector<int> triangle_polygons;   ///< #T the output polygon of each triangle of a whole polygon, else -1
};

/// The add-on's split of bent polygons (core/solids.py split_bent): a polygon of more than 3 corners is bent
/// when a corner lies off its Newell plane (the normal Σ rᵢ × rᵢ₊₁ of the corners r relative to its first
/// one) by more than sin(max(angle, 1e-12)) times its size (the largest |rᵢ|); a bent polygon is replaced by
/// its triangles of `triangles`, the tessellation Blender draws it with, so the solid is the one it shows.
/// Polygons within the tolerance and flat concave ones stay whole. triangles #T by 3 vertex indices,
/// triangle_polygons #T the polygon of each (grouped or not; a polygon's triangles keep their order).
/// @pre check_loops; triangle indices in [0, #V) and polygons in [0, #F) (@throws std::invalid_argument).
/// Complexity O(loops + T).
BentSplit split_bent_polygons(const LoopMesh& mesh, const std::vector<int>& triangles,
                              const std::vector<int>& triangle_polygons, double angle);

/// A mesh's polygons with straight corners split into convex pieces (convex_pieces).
struct ConvexPieces {
  int split = 0;                 ///< how many polygons were split (0: the other arrays are empty)
  std::vector<int> face_sizes;   ///< #F' polygons: each input polygon whole or as its pieces, in input order
  std::vector<int> corners;      ///< sum(face_sizes): the input corner (index into face_indices) of each corner
  std::vector<int> owners;       ///< #F' the input polygon each output polygon comes from
};

/// The polygons with a straight corner (its two sides on one line up to `angle` radians, or its vertex within
/// float32 rounding of the line through its neighbours) cut along diagonals into convex pieces none of whose
/// corners is straight: an exact solid's polygon has corners on its straight sides where a neighbour's vertex
/// is, and Blender's tessellation of it makes zero-area triangles there, which its GPU shading turns into
/// black pixels (#12). The pieces are an ear-clipping triangulation that never clips at a straight or reflex
/// corner, choosing the ear of the largest smallest angle, with diagonals then removed wherever both their
/// ends stay strictly convex (Hertel–Mehlhorn). A polygon that passes a vertex twice, has no area, or cannot be
/// cut so (not simple in its plane) is kept whole, as is every polygon without a straight corner.
/// @pre check_loops. Complexity O(loops) for polygons kept whole, O(n³) for a split polygon of n corners.
ConvexPieces convex_pieces(const LoopMesh& mesh, double angle);

/// The edges of a polygon mesh and the edge of every corner (mesh_edges).
struct MeshEdges {
  std::vector<int> vertices;    ///< #E by 2: (lower, higher) vertex of each edge, in increasing (lower, higher)
  std::vector<int> loop_edges;  ///< #loops: the edge from each corner to its polygon's next corner
};

/// The edges Blender's calc_edges makes for the polygons (face_sizes #F, face_indices their corners over
/// vertex_count vertices), in increasing order of (lower, higher) vertex, and each corner's edge: what the
/// add-on writes into a new mesh (#13). nullopt when a corner has its next one's vertex (a zero-length edge).
/// @throws std::invalid_argument for sizes that do not add up or indices out of range. Complexity O(V + loops·d),
/// d the vertex degree.
std::optional<MeshEdges> mesh_edges(const std::vector<int>& face_sizes, const std::vector<int>& face_indices,
                                    int vertex_count);

/// #E: the lower-numbered of the two faces of every edge of `p` (edge ids as in Polyhedron::edges), which the
/// add-on maps to an input polygon for an edge's material. Complexity O(E).
std::vector<int> edge_faces(const Polyhedron& p);

}  // namespace pip
