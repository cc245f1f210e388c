// A shape as the exact solid reads it (solid.cpp, near_sums.cpp): its vertices and its faces as loops.
#pragma once

#include <vector>

#include <glm/vec3.hpp>

#include "pip/polyhedron.hpp"

namespace pip::detail {

struct ShapeLoops {
  std::vector<glm::dvec3> points;  ///< #V
  std::vector<int> sizes, index;   ///< Blender-style loops, counter-clockwise seen from outside
  int num_vertices() const { return static_cast<int>(points.size()); }
  int num_faces() const { return static_cast<int>(sizes.size()); }
};

inline ShapeLoops loops_of(const Polyhedron& p) {
  ShapeLoops out{std::vector<glm::dvec3>(p.num_vertices()), p.face_sizes(), p.face_indices()};
  for (int v = 0; v < p.num_vertices(); ++v) out.points[v] = p.vertex(v);
  return out;
}

}  // namespace pip::detail
