// Faces of a sum that rounding split in pieces, merged back (see kSplitFaceAngle).
#pragma once

#include <optional>
#include <vector>

#include <glm/vec3.hpp>

#include "pip/polyhedron.hpp"

namespace pip::detail {

/// Two adjacent output faces whose normals agree within this angle are one face of the sum split by
/// rounding: an edge of one operand parallel to a face of the other whose faces are planar only up to
/// rounding (a prism rotated about an axis in double) leaves the face's point a hair off the edge's arc,
/// and the overlay then cuts the F⊕E face into an F⊕V and E⊕E pieces. The pieces' normals agree to double
/// rounding (1e-16 rad), while true neighbours differ at least by the float32 noise of the input (1e-7 rad).
inline constexpr double kSplitFaceAngle = 1e-10;

/// The mesh with its split faces merged, as a conditioned Polyhedron (vertex_map and face_map say where
/// each vertex and face went), or nothing when no face is split, which is the common case: O(output).
/// `points` are the vertex positions of one member of the family (the merge holds for all members since
/// the pieces' normals do not depend on the weights).
std::optional<Polyhedron> merge_split_faces(const std::vector<glm::dvec3>& points, const std::vector<int>& face_sizes,
                                            const std::vector<int>& face_indices,
                                            const std::vector<glm::dvec3>& face_normals);

}  // namespace pip::detail
