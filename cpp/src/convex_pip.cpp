// Convex PIP: the overlay of the two Gauss maps, as a PIP (see pip.hpp for the contract and complexity).
#include <cmath>
#include <unordered_map>

#include <glm/geometric.hpp>

#include "gauss_map.hpp"
#include "overlay.hpp"
#include "split_faces.hpp"
#include "pip/pip.hpp"

namespace pip {
namespace detail {
namespace {

/// Merges the faces that rounding split (split_faces.hpp) and carries the PIP's attributes over.
Pip merge_split_faces(Pip pip) {
  const auto merged = detail::merge_split_faces(positions(pip, 0.5), pip.face_sizes, pip.face_indices, pip.face_normals);
  if (!merged) return pip;
  const Polyhedron& c = *merged;
  Pip out;
  out.v0.resize(c.num_vertices()), out.v1.resize(c.num_vertices()), out.sources.resize(c.num_vertices());
  for (size_t i = 0; i < pip.v0.size(); ++i) {
    const int j = c.vertex_map()[i];
    if (j >= 0) out.v0[j] = pip.v0[i], out.v1[j] = pip.v1[i], out.sources[j] = pip.sources[i];
  }
  out.face_sizes = c.face_sizes();
  out.face_indices = c.face_indices();
  // Each merged face takes, per operand, the largest feature among its pieces (F⊕V + E⊕E = F⊕E).
  std::vector<int> best_a(c.num_faces(), -1), best_b(c.num_faces(), -1);
  for (size_t f = 0; f < pip.face_kinds.size(); ++f) {
    const int g = c.face_map()[f];
    if (best_a[g] < 0 || dim_a(pip.face_kinds[f]) > dim_a(pip.face_kinds[best_a[g]])) best_a[g] = static_cast<int>(f);
    if (best_b[g] < 0 || dim_b(pip.face_kinds[f]) > dim_b(pip.face_kinds[best_b[g]])) best_b[g] = static_cast<int>(f);
  }
  for (int g = 0; g < c.num_faces(); ++g) {
    const FaceKind ka = pip.face_kinds[best_a[g]], kb = pip.face_kinds[best_b[g]];
    out.face_kinds.push_back(static_cast<FaceKind>(3 * dim_a(ka) + dim_b(kb)));
    out.face_sources.push_back({pip.face_sources[best_a[g]][0], pip.face_sources[best_b[g]][1]});
    out.face_normals.push_back(pip.face_normals[dim_a(ka) >= dim_b(kb) ? best_a[g] : best_b[g]]);
  }
  return out;
}

}  // namespace
}  // namespace detail

Pip interpolate_convex(const Polyhedron& a, const Polyhedron& b) {
  using namespace detail;
  if (!a.is_convex()) throw GeometryError(GeometryProblem::kNotConvex, "A is not convex");
  if (!b.is_convex()) throw GeometryError(GeometryProblem::kNotConvex, "B is not convex");
  const GaussMap ma = build_gauss_map(a);
  require_valid(ma, "A");
  GaussMap own_b = build_gauss_map(b);
  require_valid(own_b, "B");
  // Normals of B within kParallelAngle of one of A take A's exact normal, unless that bends B's map.
  const GaussMap mb = weld_parallel(ma, std::move(own_b), kParallelAngle);
  Overlay o = overlay(ma, mb);
  Pip pip;
  for (const auto& [va, vb] : o.pairs) {
    pip.v0.push_back(a.vertex(va)), pip.v1.push_back(b.vertex(vb));
    pip.sources.push_back({va, vb});
  }
  pip.face_sizes = std::move(o.face_sizes);
  pip.face_indices = std::move(o.face_indices);
  pip.face_normals = std::move(o.units);
  pip.face_kinds = std::move(o.kinds);
  pip.face_sources = std::move(o.sources);
  pip = merge_split_faces(std::move(pip));
  pip.exact = true;
  pip.method = Method::kConvex;
  return pip;
}

}  // namespace pip
