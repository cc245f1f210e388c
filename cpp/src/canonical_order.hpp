// The general exact boundary's input in an order of the kernel's own, so the solid is a function of the geometry
// and not of how the caller numbered it (#12).
#pragma once

#include <optional>
#include <vector>

#include "pip/boundary.hpp"
#include "pip/combine.hpp"
#include "pip/polyhedron.hpp"

namespace pip::detail {

/// A, B and their family renumbered by their coordinates alone, and the way back to the caller's numbers.
/// Vertices are ordered by their coordinates (a family vertex by its controls, then by its sources' canonical
/// numbers); each loop starts at its smallest vertex (the smallest of its rotations); faces are ordered by their
/// loops, then by their dims. Only vertices equal in all of that (none in a conditioned shape or in the families
/// the general method makes) and faces equal in all of that keep the caller's relative order, so renumbering,
/// permuting faces or rotating loops gives the same input, number for number.
struct CanonicalInput {
  std::optional<Polyhedron> a, b;  // absent: the caller's (rebuilding it changed it, which conditioning never does)
  Combination family;
  std::vector<int> face_of;    ///< canonical family face -> the caller's
  std::vector<int> corner_of;  ///< canonical corner (into family.face_indices) -> the caller's
  std::vector<int> vertex_of;  ///< canonical family vertex -> the caller's
};

/// Complexity: O(n log n) sorts over vertices and faces, plus a rebuild of A and B (their Polyhedron
/// construction: hashing and the self-intersection check, about 1% of the solid of torus 24×12 ⊕ cube).
/// @pre family.k == 2
CanonicalInput canonical_input(const Polyhedron& a, const Polyhedron& b, const Combination& family);

/// A boundary of in.family with its face, corner and vertex origins in the caller's numbers.
void to_caller(const CanonicalInput& in, Boundary& out);

}  // namespace pip::detail
