// A polygon's plane: its Newell normal and a basis to see it in two dimensions. Shared by the passes over raw
// loops (bent_split.cpp, convex_pieces.cpp, face_match.cpp) that each had their own copy.
#pragma once

#include <cmath>
#include <utility>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

namespace pip::detail {

/// Newell's sum Σ rᵢ × rᵢ₊₁ of the corners at(0..n) relative to the first (which keeps the sum accurate far from
/// the origin): the plane's normal times twice the area for a planar polygon, the least-squares normal otherwise.
template <class At>
glm::dvec3 newell_sum(int n, const At& at) {
  const glm::dvec3 first = at(0);
  glm::dvec3 sum(0.0);
  for (int j = 0; j < n; ++j) sum += glm::cross(at(j) - first, at(j + 1 < n ? j + 1 : 0) - first);
  return sum;
}

/// (u, v): unit vectors spanning the plane of the unit `normal`, u ⟂ the axis along which the normal is smallest
/// and u × v = normal, so a counter-clockwise polygon seen from its normal stays counter-clockwise in (u, v);
/// both zero for a zero normal.
inline std::pair<glm::dvec3, glm::dvec3> plane_basis(const glm::dvec3& normal) {
  int axis = std::abs(normal.y) < std::abs(normal.x) ? 1 : 0;
  if (std::abs(normal.z) < std::abs(normal[axis])) axis = 2;
  glm::dvec3 e(0.0);
  e[axis] = 1.0;
  glm::dvec3 u = glm::cross(normal, e);
  const double length = glm::length(u);
  if (length > 0.0) u /= length;
  return {u, glm::cross(normal, u)};
}

}  // namespace pip::detail
