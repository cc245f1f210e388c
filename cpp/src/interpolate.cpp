#include "pip/pip.hpp"

namespace pip {

Pip interpolate(const Polyhedron& a, const Polyhedron& b, Method method) {
  const bool convex = a.is_convex() && b.is_convex();
  if (method == Method::kGeneral || (method == Method::kAuto && !convex)) return interpolate_general(a, b);
  return interpolate_convex(a, b);
}

std::vector<glm::dvec3> positions(const Pip& pip, double t) {
  std::vector<glm::dvec3> p(pip.v0.size());
  for (size_t i = 0; i < p.size(); ++i) p[i] = (1 - t) * pip.v0[i] + t * pip.v1[i];
  return p;
}

}  // namespace pip
