// The exact sums the exact solid needs where the general method decided within a tolerance (near_sums.cpp).
#pragma once

#include <vector>

#include "pip/combine.hpp"
#include "pip/polyhedron.hpp"

namespace pip::detail {

/// A two-shape family with the faces general_boundary needs added, and for each of its faces the face of the
/// given family it stands for (parent[f] == f for the family's own faces, which come first and keep their
/// numbers; so do its vertices).
struct NearSums {
  Combination family;
  std::vector<int> parent;
};

/// The family of a and b (k = 2; its sources name a's and b's vertices) with every face that the general
/// method may have rounded made again from exact sums: where a face is not exactly planar (`planar[f]` false:
/// a sum of features parallel only within the tolerance, or of a face bent by float32 rounding), or where a
/// neighbour of its features lies within 1e-4 rad of its plane (a decision near a tie), the sums of every
/// vertex with every triangle and every edge with every edge of those features and such neighbours, on the
/// triangles polygon_triangles makes of a's and b's faces (the ones the membership test uses). A face that is
/// not planar is replaced, a planar one kept beside them. Every face added is a sum of points of the two
/// boundaries, so it lies in the combination; near a tie the exact boundary is made of such sums.
/// Complexity: O(F + Σ over the faces remade of |near features of a| · |near features of b|).
NearSums with_near_sums(const Polyhedron& a, const Polyhedron& b, const Combination& family,
                        const std::vector<char>& planar);

}  // namespace pip::detail
