// The general exact boundary's input in an order of the kernel's own, so the solid is a function of the geometry
// and not of how the caller numbered it (#12).
#pragma once

#include <vector>

#include "pip/boundary.hpp"
#include "pip/combine.hpp"
#include "pip/polyhedron.hpp"
#include "shape_loops.hpp"

namespace pip::detail {

/// A, B and their family renumbered by their coordinates alone, and the way back to the caller's numbers.
/// Vertices are ordered by their coordinates (a family vertex by its controls, then by its sources' canonical
/// numbers); each loop starts at its smallest vertex (the smallest of its rotations); faces are ordered by their
/// dims, then by their loops. Only vertices equal in all of that (none in a conditioned shape or in the families
/// the general method makes) and faces equal in all of that keep the caller's relative order, so renumbering,
/// permuting faces or rotating loops gives the same input, number for number.
struct CanonicalInput {
  ShapeLoops a, b;
  Combination family;
  std::vector<int> face_of;    ///< canonical family face -> the caller's
  std::vector<int> corner_of;  ///< canonical corner (into family.face_indices) -> the caller's
  std::vector<int> vertex_of;  ///< canonical family vertex -> the caller's
};

/// Complexity: O(n log n) sorts over the vertices and faces of A, B and the family.
/// @pre family.k == 2
CanonicalInput canonical_input(const Polyhedron& a, const Polyhedron& b, const Combination& family);

/// A boundary of in.family with its face, corner and vertex origins in the caller's numbers.
void to_caller(const CanonicalInput& in, Boundary& out);

}  // namespace pip::detail
