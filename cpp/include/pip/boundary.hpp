// The exact solid of a combination at given weights: the closed, oriented boundary of Σ wᵢ·Pᵢ.
#pragma once

#include <vector>

#include <glm/vec3.hpp>

#include "pip/combine.hpp"

namespace pip {

/// A closed, oriented 2-manifold mesh: the boundary of one member of a family, with the family face behind
/// each of its faces and a family vertex at each of its vertices.
struct Boundary {
  std::vector<glm::dvec3> vertices;       ///< #V positions
  std::vector<int> face_sizes;            ///< #F
  std::vector<int> face_indices;          ///< sum(face_sizes), counter-clockwise seen from outside
  std::vector<glm::dvec3> face_normals;   ///< #F unit outward normals (those of the family faces)
  std::vector<int> face_origins;          ///< #F: the family (Combination) face each face is
  std::vector<int> corner_origins;        ///< sum(face_sizes): the family corner (index into its face_indices)
                                          ///< behind each corner, the first of those that merge into it
  std::vector<int> vertex_origins;        ///< #V: a family vertex at that place (the first one met)
};

/// The exact boundary of Σ weights[i]·Pᵢ of a convex combination (c.exact). Strictly positive weights give
/// the family's own faces, whose structure is the same for all of them (docs/design.md, "One structure for
/// all weights"). A zero weight collapses features: the faces that keep no area are dropped (a face keeps area
/// when a shape of non-zero weight gives it a face, or two such shapes give it non-parallel edges, decided
/// exactly on the controls), and vertices are merged when they come from the same vertex of every shape of
/// non-zero weight, so vertices are merged by the features they come from and never by a distance. The faces
/// kept have pairwise distinct normals (each is the face of the sum at its normal), so no two are coplanar.
/// @pre c.exact; weights.size() == c.k, every weight finite and >= 0, one of them > 0
/// (std::invalid_argument otherwise; GeometryError kUnresolvable if the result is not a closed 2-manifold,
/// which an exact combination never gives).
/// Complexity: O(k · (M + Σ face sizes)) expected, plus an exact cross product per face that only edges of
/// several shapes of non-zero weight make (k >= 3 with a zero weight).
Boundary boundary(const Combination& c, const std::vector<double>& weights);

}  // namespace pip
