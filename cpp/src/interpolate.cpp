// A PIP is the combination of two shapes (combine.hpp): this file only picks the method and reads the
// combination as a PIP.
#include "pip/pip.hpp"

#include "pip/combine.hpp"
#include "pip/errors.hpp"

namespace pip {
namespace {

/// The PIP is the k = 2 combination itself: it is moved in, not copied.
Pip as_pip(Combination c) { return Pip(std::move(c)); }

}  // namespace

Pip interpolate_general(const Polyhedron& a, const Polyhedron& b) {
  return as_pip(combine_general({&a, &b}));
}

Pip interpolate_general_indexed(const Polyhedron& a, const Polyhedron& b) {
  return as_pip(combine_general({&a, &b}, Search::kIndex));
}

Pip interpolate_general_brute_force(const Polyhedron& a, const Polyhedron& b) {
  return as_pip(combine_general({&a, &b}, Search::kAll));
}

Pip interpolate_convex(const Polyhedron& a, const Polyhedron& b) {
  // Checked here only to name the operands A and B in the message.
  if (!a.is_convex()) throw GeometryError(GeometryProblem::kNotConvex, "A is not convex");
  if (!b.is_convex()) throw GeometryError(GeometryProblem::kNotConvex, "B is not convex");
  return as_pip(combine({&a, &b}));
}

Pip interpolate(const Polyhedron& a, const Polyhedron& b, Method method) {
  if (method == Method::kConvex) return interpolate_convex(a, b);
  return as_pip(combine({&a, &b}, method));
}

Pip::Pip(Combination c) : c_(std::move(c)) {}

std::vector<glm::dvec3> positions(const Pip& pip, double t) {
  const Span<glm::dvec3> v0 = pip.v0(), v1 = pip.v1();
  std::vector<glm::dvec3> p(v0.size());
  for (size_t i = 0; i < p.size(); ++i) p[i] = (1 - t) * v0[i] + t * v1[i];
  return p;
}

}  // namespace pip
