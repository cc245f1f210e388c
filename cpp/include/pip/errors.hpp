// Errors raised by the kernel for bad input geometry.
#pragma once

#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace pip {

/// What is wrong with an input polyhedron; the bindings map every kind to pipcore.GeometryError.
enum class GeometryProblem {
  kEmpty,              ///< no vertices or no faces
  kNonFinite,          ///< a NaN or infinite coordinate
  kIndexOutOfRange,    ///< a face refers to a vertex that does not exist
  kDegenerateFace,     ///< a face with fewer than 3 distinct vertices
  kNotClosed,          ///< boundary edges (an edge used by one face only)
  kNotManifold,        ///< an edge used by more than two faces, or a vertex whose faces form no single fan
  kInconsistentOrientation,  ///< two faces traverse a shared edge in the same direction
  kInsideOut,          ///< consistently oriented but clockwise seen from outside (negative volume)
  kZeroVolume,         ///< flat or empty solid
  kNotConvex,          ///< the convex method was asked for a non-convex polyhedron
  kUnresolvable,       ///< convex within tolerance but too close to degenerate for the exact predicates
  kSelfIntersecting,   ///< two faces meet other than along a shared vertex or edge (cross, touch or overlap)
};

/// Thrown for invalid input geometry; what() names the problem and its size. vertices() and faces() are the
/// vertices and faces it names, in the caller's input numbering (never welded or compacted numbers), so that a
/// caller can select them; empty when the problem concerns the whole polyhedron.
class GeometryError : public std::invalid_argument {
 public:
  GeometryError(GeometryProblem problem, const std::string& message, std::vector<int> vertices = {},
                std::vector<int> faces = {})
      : std::invalid_argument(message), problem_(problem), vertices_(std::move(vertices)), faces_(std::move(faces)) {}
  GeometryProblem problem() const { return problem_; }
  const std::vector<int>& vertices() const { return vertices_; }
  const std::vector<int>& faces() const { return faces_; }

 private:
  GeometryProblem problem_;
  std::vector<int> vertices_, faces_;
};

}  // namespace pip
