// The general exact boundary does not depend on how its input is numbered (#12): the family's faces reversed,
// their loops started one corner later and its vertices numbered backwards give the same polygons, each the
// cyclic sequence of its exact corner coordinates from its smallest, with its origin mapped back to the same
// family face. The shapes are rounded to float32 after a turn, so their faces are bent (by ~1e-8), which is where
// the triangulation from a loop's first corner moved the surface before the kernel renumbered its input.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <map>
#include <numeric>
#include <vector>

#include "pip/pip.hpp"
#include "pip/solid.hpp"
#include "shapes.hpp"

namespace pip::test {
namespace {

using Corners = std::vector<std::array<double, 3>>;

// Each polygon from its smallest corner, with the family face it came from (through face_of), and how many.
std::map<std::pair<Corners, int>, int> polygons(const Boundary& b, const std::vector<int>& face_of) {
  std::map<std::pair<Corners, int>, int> out;
  for (size_t f = 0, at = 0; f < b.face_sizes.size(); at += b.face_sizes[f++]) {
    Corners c;
    for (int k = 0; k < b.face_sizes[f]; ++k) {
      const glm::dvec3& p = b.vertices[b.face_indices[at + k]];
      c.push_back({p.x, p.y, p.z});
    }
    std::rotate(c.begin(), std::min_element(c.begin(), c.end()), c.end());
    ++out[{c, face_of[b.face_origins[f]]}];
  }
  return out;
}

// The family with its faces in reverse order, each loop started one corner later, its vertices numbered
// backwards; face_of[new face] is the old face.
Combination renumbered(const Combination& c, std::vector<int>& face_of) {
  const int m = c.num_vertices(), faces = static_cast<int>(c.face_sizes.size());
  Combination out = c;
  for (int s = 0; s < 2; ++s)
    for (int v = 0; v < m; ++v) out.controls[s * m + v] = c.controls[s * m + m - 1 - v];
  for (int v = 0; v < m; ++v)
    out.sources[2 * v] = c.sources[2 * (m - 1 - v)], out.sources[2 * v + 1] = c.sources[2 * (m - 1 - v) + 1];
  std::vector<int> first(faces + 1, 0);
  for (int f = 0; f < faces; ++f) first[f + 1] = first[f] + c.face_sizes[f];
  out.face_sizes.clear(), out.face_indices.clear(), out.face_dims.clear(), out.face_normals.clear();
  out.face_features.clear();
  face_of.clear();
  for (int f = faces - 1; f >= 0; --f) {
    const int n = c.face_sizes[f];
    out.face_sizes.push_back(n);
    for (int k = 0; k < n; ++k) out.face_indices.push_back(m - 1 - c.face_indices[first[f] + (k + 1) % n]);
    out.face_dims.push_back(c.face_dims[2 * f]), out.face_dims.push_back(c.face_dims[2 * f + 1]);
    out.face_normals.push_back(c.face_normals[f]);
    face_of.push_back(f);
  }
  return out;
}

TEST(SolidOrder, RenumberedFamilyGivesTheSamePolygons) {
  const Polyhedron a = rotated(l_prism(), 0.4, {1, 2, 3}).build();
  const Polyhedron b = rotated(box({-0.3, -0.2, -0.25}, {0.3, 0.2, 0.25}), 0.7, {0.3, -0.5, 0.8}).build();
  const Pip pip = interpolate_general(a, b);
  const Combination& family = pip.combination();
  std::vector<int> same(family.face_sizes.size()), face_of;
  std::iota(same.begin(), same.end(), 0);
  const Combination other = renumbered(family, face_of);
  for (const double t : {0.3, 0.5}) {
    const Boundary given = general_boundary(a, b, family, t), again = general_boundary(a, b, other, t);
    EXPECT_GT(given.face_sizes.size(), 8u);
    EXPECT_EQ(polygons(given, same), polygons(again, face_of)) << "t = " << t;
    // vertex_origins name the caller's vertices: each at its vertex's place at t (within the rounding to double)
    for (size_t v = 0; v < again.vertices.size(); ++v)
      if (const int o = again.vertex_origins[v]; o >= 0) {
        const int m = other.num_vertices();
        const glm::dvec3 at = (1 - t) * other.controls[o] + t * other.controls[m + o];
        EXPECT_LT(glm::length(at - again.vertices[v]), 1e-14) << "vertex " << v;
      }
  }
}

}  // namespace
}  // namespace pip::test
