// Exact self-intersection of a polygon mesh (the test Polyhedron construction runs; src/self_intersection.hpp).
#pragma once

#include <array>
#include <cstddef>
#include <vector>

namespace pip {

/// The pairs of faces (i, j), i < j, that meet other than along a vertex or an edge they share in the mesh:
/// faces that cross, a face touching another's interior or edge, coplanar faces that overlap. Exact (no
/// tolerance), on the faces that Polyhedron's constructor tests: vertices welded within kWeldDistance and bent
/// faces split as it does, so the pairs name the faces behind its kSelfIntersecting error. The mesh need not be
/// closed or manifold. Defined in polyhedron.cpp, beside the conditioning it shares.
/// @param xyz           #V by 3, row-major, finite
/// @param face_sizes    #F
/// @param face_indices  sum(face_sizes), each in [0, #V)
/// @param limit         at most this many pairs, the smallest first
/// @throws GeometryError for a non-finite coordinate or an index out of range
/// Complexity: O(n log n + k) for n triangles and k pairs of overlapping triangle boxes.
std::vector<std::array<int, 2>> self_intersections(const std::vector<double>& xyz, const std::vector<int>& face_sizes,
                                                   const std::vector<int>& face_indices, std::size_t limit);

}  // namespace pip
