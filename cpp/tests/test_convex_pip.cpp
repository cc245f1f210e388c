#include <gtest/gtest.h>

#include <set>

#include "pip/pip.hpp"
#include "shapes.hpp"

namespace pip::test {
namespace {

// Checks the structure every convex PIP must have and returns nothing; failures name the property.
void expect_closed_sphere(const Pip& pip) {
  std::set<std::pair<int, int>> directed;
  size_t at = 0, corners = 0;
  for (int n : pip.face_sizes()) {
    for (int k = 0; k < n; ++k) {
      const int u = pip.face_indices()[at + k], v = pip.face_indices()[at + (k + 1) % n];
      EXPECT_TRUE(directed.insert({u, v}).second) << "directed edge used twice " << u << "->" << v;
    }
    at += n, corners += n;
  }
  for (auto [u, v] : directed) EXPECT_TRUE(directed.count({v, u})) << "open edge " << u << "->" << v;
  const long V = pip.num_vertices(), E = static_cast<long>(corners / 2), F = pip.num_faces();
  EXPECT_EQ(V - E + F, 2);
  std::set<std::array<int, 2>> pairs;
  for (int v = 0; v < pip.num_vertices(); ++v) pairs.insert(pip.source(v));
  EXPECT_EQ(static_cast<int>(pairs.size()), pip.num_vertices()) << "duplicate vertex pairs";
}

Pip run(const Shape& a, const Shape& b) { return interpolate(a.build(), b.build()); }

TEST(ConvexPip, CubeCubeIsACube) {
  const Pip p = run(box(), box());
  EXPECT_EQ(p.v0().size(), 8u);
  EXPECT_EQ(p.face_sizes(), std::vector<int>(6, 4));
  expect_closed_sphere(p);
  for (int f = 0; f < p.num_faces(); ++f) EXPECT_EQ(p.face_kind(f), FaceKind::kFF);
}

TEST(ConvexPip, CubeOctahedron) {
  const Pip p = run(box(), octahedron());
  expect_closed_sphere(p);
}

TEST(ConvexPip, TriangulatedCubeActsAsCube) {
  const Pip p = run(triangulated(box()), box());
  EXPECT_EQ(p.v0().size(), 8u);
  EXPECT_EQ(p.face_sizes().size(), 6u);
}

TEST(ConvexPip, RotatedTriangulatedCubeConditioned) {
  const Polyhedron c = rotated(triangulated(box()), 0.7, {1, 2, 3}).build();
  EXPECT_EQ(c.num_faces(), 6);
  EXPECT_EQ(c.num_vertices(), 8);
}

TEST(ConvexPip, CubeRotated90FloatIsACube) {
  const Pip p = run(box(), rotated(box(), M_PI / 2, {1, 0, 0}));
  EXPECT_EQ(p.v0().size(), 8u);
  EXPECT_EQ(p.face_sizes().size(), 6u);
  expect_closed_sphere(p);
}

TEST(ConvexPip, CubeRotatedGeneric) {
  const Pip p = run(box(), rotated(box(), 0.5, {1, 1, 0}));
  expect_closed_sphere(p);
}

TEST(ConvexPip, TetrahedronAndReflection) {
  const Pip p = run(tetrahedron(), reflected(tetrahedron()));
  // tetrahedron ⊕ its reflection is a cuboctahedron: 12 vertices, 8 triangles + 6 squares.
  EXPECT_EQ(p.v0().size(), 12u);
  EXPECT_EQ(p.face_sizes().size(), 14u);
  expect_closed_sphere(p);
}

TEST(ConvexPip, CubeCylinderKeepsCaps) {
  const Pip p = run(box(), cylinder(32));
  expect_closed_sphere(p);
  int big = 0;
  for (int n : p.face_sizes()) big += n >= 32;
  EXPECT_EQ(big, 2);
}

TEST(ConvexPip, IcosphereUvSphere) {
  const Pip p = run(icosphere(2), rotated(uv_sphere(16, 8), 0.3, {1, 0.2, 0.1}));
  expect_closed_sphere(p);
}

TEST(ConvexPip, ConeBlock) {
  const Pip p = run(box({-1, -0.5, -0.3}, {1, 0.5, 0.3}), cone(32));
  expect_closed_sphere(p);
}

}  // namespace
}  // namespace pip::test
