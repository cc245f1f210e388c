// k-way combinations: closed forms for degenerate families, the weights, and agreement with the PIP.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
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
  EXPECT_EQ(s.num_vertices(), static_cast<int>(p.v0().size()));
  EXPECT_EQ(s.face_sizes.size(), p.face_sizes().size());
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

// General combinations: the support function of any set sum is the weighted sum of the shapes' (the faces
// lie in the sum and cover its boundary, so its extreme points are vertices of the faces); the index finds
// what testing every candidate finds; on convex shapes the exact structure.
double support(const std::vector<glm::dvec3>& points, const glm::dvec3& d) {
  double h = -1e300;
  for (const auto& p : points) h = std::max(h, glm::dot(p, d));
  return h;
}

TEST(CombineGeneral, SupportFunctionsAddOnNonConvexShapes) {
  const Polyhedron l = l_prism().build(), c = rotated(box(), 0.7, {0.3, -0.5, 0.8}).build();
  const Polyhedron m = translated(rotated(l_prism(), 1.1, {1, 2, 0.5}), {0.5, 0, 0}).build();
  const std::vector<const Polyhedron*> shapes = {&l, &c, &m};
  const Combination s = combine_general(shapes, Search::kAll);
  EXPECT_FALSE(s.exact);
  const Combination indexed = combine_general(shapes, Search::kIndex);
  EXPECT_EQ(indexed.face_indices, s.face_indices);
  EXPECT_EQ(indexed.sources, s.sources);
  for (double t : {0.25, 0.5, 0.8}) {
    const auto w = bernstein_weights(2, t);
    const auto x = positions(s, w);
    for (int i = 0; i < 200; ++i) {
      const glm::dvec3 d = glm::normalize(glm::dvec3(std::sin(1.3 * i), std::cos(2.1 * i + 0.4), std::sin(0.7 * i + 1)));
      double expected = 0;
      for (int k = 0; k < 3; ++k) {
        std::vector<glm::dvec3> v;
        for (int j = 0; j < shapes[k]->num_vertices(); ++j) v.push_back(shapes[k]->vertex(j));
        expected += w[k] * support(v, d);
      }
      EXPECT_NEAR(support(x, d), expected, 1e-12) << "t " << t << " direction " << i;
    }
  }
}

TEST(CombineGeneral, ConvexShapesGiveTheExactStructure) {
  const Polyhedron a = box().build(), b = octahedron().build(), c = cylinder(12).build();
  const Combination exact = combine({&a, &b, &c}), general = combine({&a, &b, &c}, Method::kGeneral);
  EXPECT_TRUE(exact.exact);
  EXPECT_EQ(general.num_vertices(), exact.num_vertices());
  EXPECT_EQ(general.face_sizes.size(), exact.face_sizes.size());
  const Polyhedron l = l_prism().build();
  EXPECT_THROW(combine({&a, &l}, Method::kConvex), GeometryError);
  EXPECT_FALSE(combine({&a, &l}, Method::kAuto).exact);
}

}  // namespace
}  // namespace pip::test
