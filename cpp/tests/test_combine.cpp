// k-way combinations: closed forms for degenerate families, the weights, and agreement with the PIP.
#include <gtest/gtest.h>

#include <numeric>

#include "pip/combine.hpp"
#include "pip/pip.hpp"
#include "shapes.hpp"

namespace pip::test {
namespace {

TEST(Combine, ThreeCubesAreACube) {
  const Polyhedron a = box().build(), b = box({0, 0, 0}, {1, 2, 3}).build(), c = translated(box(), {5, 0, 0}).build();
  const Combination s = combine({&a, &b, &c});
  EXPECT_EQ(s.num_vertices(), 8);
  EXPECT_EQ(s.face_sizes, std::vector<int>(6, 4));
  for (auto d : s.face_dims) EXPECT_EQ(d, 2);
}

TEST(Combine, DegreeOneIsThePip) {
  const Polyhedron a = box().build(), b = cylinder(32).build();
  const Combination s = combine({&a, &b});
  const Pip p = interpolate(a, b);
  EXPECT_EQ(s.num_vertices(), static_cast<int>(p.v0.size()));
  EXPECT_EQ(s.face_sizes.size(), p.face_sizes.size());
}

TEST(Combine, CubeOctahedronCylinderCounts) {
  // Each operand's faces appear once (no two are parallel except the cube's and cylinder's z faces, which
  // merge): the count is checked against Qhull in tests/python; here that every face has positive area.
  const Polyhedron a = box().build(), b = octahedron().build(), c = cylinder(12).build();
  const Combination s = combine({&a, &b, &c});
  const auto x = positions(s, {0.2, 0.3, 0.5});
  size_t at = 0;
  for (int n : s.face_sizes) {
    glm::dvec3 area(0.0);
    for (int k = 0; k < n; ++k) area += glm::cross(x[s.face_indices[at + k]], x[s.face_indices[at + (k + 1) % n]]);
    EXPECT_GT(glm::length(area), 1e-9);
    at += n;
  }
}

TEST(Combine, Weights) {
  for (int n : {1, 2, 3, 6})
    for (double t : {0.0, 0.3, 1.0}) {
      const auto w = bernstein_weights(n, t);
      EXPECT_NEAR(std::accumulate(w.begin(), w.end(), 0.0), 1.0, 1e-15);
      EXPECT_NEAR(w[0], std::pow(1 - t, n), 1e-15);
      EXPECT_NEAR(w[n], std::pow(t, n), 1e-15);
    }
  const auto b = bilinear_weights(0.25, 0.5);
  EXPECT_DOUBLE_EQ(b[0], 0.375);
  EXPECT_DOUBLE_EQ(b[1], 0.375);
  EXPECT_DOUBLE_EQ(b[2], 0.125);
  EXPECT_DOUBLE_EQ(b[3], 0.125);
}

TEST(Combine, Errors) {
  EXPECT_THROW(combine({}), std::invalid_argument);
  Shape l;  // an L-shaped prism
  const double xs[6][2] = {{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}};
  for (int z = 0; z < 2; ++z)
    for (auto& p : xs) l.add_vertex({p[0], p[1], double(z)});
  l.add_face({5, 4, 3, 2, 1, 0}), l.add_face({6, 7, 8, 9, 10, 11});
  for (int i = 0; i < 6; ++i) l.add_face({i, (i + 1) % 6, (i + 1) % 6 + 6, i + 6});
  const Polyhedron a = box().build(), b = l.build();
  EXPECT_THROW(combine({&a, &b}), GeometryError);
}

}  // namespace
}  // namespace pip::test
