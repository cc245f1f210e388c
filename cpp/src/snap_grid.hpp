// The integer grid on which the Gauss map computes exact normals (gauss_map.cpp, snap): one definition, shared
// with the exact hull (hull.cpp), which must be convex on this very grid for the convex method to accept it.
#pragma once

#include <algorithm>
#include <cmath>

#include <glm/common.hpp>
#include <glm/vec3.hpp>

#include "exact.hpp"

namespace pip::detail {

/// Coordinates are snapped to integers q = round((x - centre) · 2^shift).
struct SnapGrid {
  glm::dvec3 centre{0.0};
  int shift = 0;
  bool operator==(const SnapGrid& o) const { return centre == o.centre && shift == o.shift; }
  bool operator!=(const SnapGrid& o) const { return !(*this == o); }
};

/// The grid of points whose bounding box is [lo, hi]: centred on the box, so a small object far from the
/// origin keeps its resolution, and the centre is itself a grid point, so coordinates on the grid (axis-aligned
/// models) stay exact; a step of 2^-25 of the power of two above the half extent, so |q| <= 2^25 + 1.
inline SnapGrid snap_grid(const glm::dvec3& lo, const glm::dvec3& hi) {
  const glm::dvec3 half = 0.5 * (hi - lo);
  const double extent = std::max({half.x, half.y, half.z});
  SnapGrid g;
  g.shift = 25 - (std::ilogb(extent) + 1);
  g.centre = 0.5 * (lo + hi);
  for (int k = 0; k < 3; ++k) g.centre[k] = std::ldexp(std::nearbyint(std::ldexp(g.centre[k], g.shift)), -g.shift);
  return g;
}

inline IVec3 snap_point(const glm::dvec3& x, const SnapGrid& g) {
  const glm::dvec3 q = x - g.centre;
  return {std::llround(std::ldexp(q.x, g.shift)), std::llround(std::ldexp(q.y, g.shift)),
          std::llround(std::ldexp(q.z, g.shift))};
}

}  // namespace pip::detail
