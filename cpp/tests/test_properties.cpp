// Properties every convex PIP must have, checked against references independent of the construction:
// support functions of the inputs (h_C = (1-t)·h_A + t·h_B), Newell normals of the output polygons, and
// closed forms for the face and vertex counts of degenerate pairs.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <set>

#include <glm/geometric.hpp>

#include "pip/pip.hpp"
#include "shapes.hpp"

namespace pip::test {
namespace {

double support(const std::vector<glm::dvec3>& pts, const glm::dvec3& n) {
  double h = -1e300;
  for (const auto& p : pts) h = std::max(h, glm::dot(p, n));
  return h;
}

std::vector<glm::dvec3> points(const Shape& s) {
  std::vector<glm::dvec3> p;
  for (size_t i = 0; i < s.xyz.size(); i += 3) p.emplace_back(s.xyz[i], s.xyz[i + 1], s.xyz[i + 2]);
  return p;
}

struct Pair {
  const char* name;
  Shape a, b;
};

/// A cube whose corner (1,1,1) is pulled out along the diagonal: its three quads there are bent.
Shape pulled_corner_cube() {
  Shape s = box();
  for (int k = 0; k < 3; ++k) s.xyz[3 * 7 + k] = 1.4;
  return s;
}

std::vector<Pair> pairs() {
  return {
      {"cube+cube", box(), box()},
      {"cube+rotated cube", box(), rotated(box(), 0.6, {1, 2, 3})},
      {"cube+cube rotated 90 about x (float32)", box(), rotated(box(), M_PI / 2, {1, 0, 0})},
      {"cube+octahedron", box(), octahedron()},
      {"tetrahedron+reflection", tetrahedron(), reflected(tetrahedron())},
      {"cube+cylinder", box(), cylinder(32)},
      {"cube+cylinder lying", box(), rotated(cylinder(24), M_PI / 2, {0, 1, 0})},
      {"block+cone", box({-1, -0.5, -0.3}, {1, 0.5, 0.3}), cone(32)},
      {"icosphere+uv sphere", icosphere(2), rotated(uv_sphere(16, 8), 0.3, {1, 0.2, 0.1})},
      {"uv sphere+uv sphere", uv_sphere(12, 6), uv_sphere(12, 6)},
      {"cylinder+cone same axis", cylinder(16), cone(16)},
      {"cylinder+cone offset axis", cylinder(16), translated(cone(12), {3, 2, 1})},
      {"triangulated cube+cube", triangulated(box()), box()},
      {"octahedron+tetrahedron", octahedron(), tetrahedron()},
      // Side edges parallel to the cube's y faces, side faces planar only up to double rounding.
      {"cube+prism rotated about y", box(), rotated(cylinder(3), 1.0, {0, 1, 0}, false)},
      {"cube with a pulled corner (bent quads)+cone", pulled_corner_cube(), cone(12)},
      {"far from the origin", translated(box(), {1e6, 1e6, -1e6}), translated(rotated(box(), 0.6, {1, 2, 3}, false), {1e6, 0, 1e6})},
  };
}

class EveryPair : public ::testing::TestWithParam<int> {};

// Support function additivity in 300 random directions, at three t. Tolerance: coordinates are O(1) and
// the sums are exact up to a few double roundings, so 1e-12 absolute.
TEST_P(EveryPair, SupportFunctionsAdd) {
  const Pair p = pairs()[GetParam()];
  const Pip pip = interpolate(p.a.build(), p.b.build());
  const auto pa = points(p.a), pb = points(p.b);
  std::mt19937 rng(GetParam());
  double scale = 1;  // sums of coordinates of this size are exact up to a few roundings of their ulp
  for (const auto& q : pa) scale = std::max({scale, std::abs(q.x), std::abs(q.y), std::abs(q.z)});
  std::normal_distribution<double> g;
  for (double t : {0.25, 0.5, 0.75}) {
    const auto x = positions(pip, t);
    for (int k = 0; k < 300; ++k) {
      const glm::dvec3 n = glm::normalize(glm::dvec3(g(rng), g(rng), g(rng)));
      EXPECT_NEAR(support(x, n), (1 - t) * support(pa, n) + t * support(pb, n), 1e-12 * scale) << p.name;
    }
  }
}

// Closed, Euler characteristic 2, each pair once, and every face's stored normal agrees with the Newell
// normal of its polygon at t = 0.5 (outward) and with all of t in (0, 1) (constant orientation).
TEST_P(EveryPair, ClosedOutwardPlanar) {
  const Pair p = pairs()[GetParam()];
  const Pip pip = interpolate(p.a.build(), p.b.build());
  std::set<std::pair<int, int>> directed;
  size_t at = 0, corners = 0;
  for (size_t f = 0; f < pip.face_sizes().size(); ++f) {
    const int n = pip.face_sizes()[f];
    for (double t : {0.1, 0.5, 0.9}) {
      const auto x = positions(pip, t);
      glm::dvec3 newell(0.0);
      double size = 0;
      for (int k = 0; k < n; ++k) {
        const glm::dvec3 a = x[pip.face_indices()[at + k]] - x[pip.face_indices()[at]];
        const glm::dvec3 b = x[pip.face_indices()[at + (k + 1) % n]] - x[pip.face_indices()[at]];
        newell += glm::cross(a, b), size = std::max(size, glm::length(a));
      }
      ASSERT_GT(glm::length(newell), 1e-9) << p.name << ": face " << f << " has no area at t=" << t;
      // Planar faces: the Newell normal equals the stored one up to the float32 input noise (1e-6).
      EXPECT_GT(glm::dot(glm::normalize(newell), pip.face_normals()[f]), 1 - 1e-6) << p.name << " face " << f;
      for (int k = 0; k < n; ++k)  // every vertex on the face's plane, relative to the face's size
        EXPECT_NEAR(glm::dot(x[pip.face_indices()[at + k]] - x[pip.face_indices()[at]], pip.face_normals()[f]), 0,
                    1e-6 * size);
    }
    for (int k = 0; k < n; ++k)
      EXPECT_TRUE(directed.insert({pip.face_indices()[at + k], pip.face_indices()[at + (k + 1) % n]}).second) << p.name;
    at += n, corners += n;
  }
  for (auto [u, v] : directed) EXPECT_TRUE(directed.count({v, u})) << p.name << " open edge";
  EXPECT_EQ(pip.num_vertices() - static_cast<long>(corners / 2) + pip.num_faces(), 2) << p.name;
  std::set<std::array<int, 2>> unique;
  for (int v = 0; v < pip.num_vertices(); ++v) unique.insert(pip.source(v));
  EXPECT_EQ(static_cast<int>(unique.size()), pip.num_vertices()) << p.name;
}

// No two faces share a normal: coplanar faces are merged.
TEST_P(EveryPair, NoTwoFacesCoplanar) {
  const Pair p = pairs()[GetParam()];
  const Pip pip = interpolate(p.a.build(), p.b.build());
  for (size_t i = 0; i < pip.face_normals().size(); ++i)
    for (size_t j = i + 1; j < pip.face_normals().size(); ++j)
      EXPECT_LT(glm::dot(pip.face_normals()[i], pip.face_normals()[j]), 1 - 1e-12)
          << p.name << " faces " << i << ", " << j;
}

// Swapping A and B gives C(1 - t): the same set of points.
TEST_P(EveryPair, SwapIsReverse) {
  const Pair p = pairs()[GetParam()];
  const Pip ab = interpolate(p.a.build(), p.b.build()), ba = interpolate(p.b.build(), p.a.build());
  ASSERT_EQ(ab.v0().size(), ba.v0().size()) << p.name;
  ASSERT_EQ(ab.face_sizes().size(), ba.face_sizes().size()) << p.name;
  double scale = 1;  // quantise at 1e-9 of the coordinates' size: far below any edge, above rounding
  for (const auto& q : ab.v0()) scale = std::max({scale, std::abs(q.x), std::abs(q.y), std::abs(q.z)});
  auto key = [&](const glm::dvec3& q) {
    return std::array<long, 3>{std::lround(q.x / scale * 1e9), std::lround(q.y / scale * 1e9), std::lround(q.z / scale * 1e9)};
  };
  std::multiset<std::array<long, 3>> x, y;
  for (const auto& q : positions(ab, 0.3)) x.insert(key(q));
  for (const auto& q : positions(ba, 0.7)) y.insert(key(q));
  EXPECT_EQ(x, y) << p.name;
}

INSTANTIATE_TEST_SUITE_P(Convex, EveryPair, ::testing::Range(0, static_cast<int>(pairs().size())));

// Closed forms for degenerate pairs.
TEST(ConvexCounts, CubeOctahedronIsTruncatedOctahedronLike) {
  // cube ⊕ octahedron: 6 FV faces (squares) + 8 VF (triangles) + 12 EE faces (the cube's edges are not
  // parallel to any octahedron edge): 26 faces; vertices 8·3 = 24 (each cube vertex with 3 octahedron
  // vertices)... counted independently: V - E + F = 2 with E = (6·4 + 8·3 + 12·4) / 2 = 48, so V = 24.
  const Pip p = interpolate(box().build(), octahedron().build());
  EXPECT_EQ(p.face_sizes().size(), 26u);
  EXPECT_EQ(p.v0().size(), 24u);
}

int cap_sizes(const Pip& p, int expected) {
  int caps = 0;
  for (size_t f = 0; f < p.face_sizes().size(); ++f)
    if (std::abs(p.face_normals()[f].z) > 1 - 1e-9) {
      ++caps;
      EXPECT_EQ(p.face_sizes()[f], expected);
    }
  return caps;
}

TEST(ConvexCounts, CubeCylinderKeepsCapsWhole) {
  // The caps are parallel to two cube faces: one F⊕F polygon each. The 32-gon's edge normals point at odd
  // multiples of π/32, never along an axis, so no cap edge is parallel to a square edge: 32 + 4 edges.
  EXPECT_EQ(cap_sizes(interpolate(box().build(), cylinder(32).build()), 36), 2);
  // Turned by π/32 (in float32), four cap edges become parallel to the square's and merge: 32 edges (and
  // four side faces become parallel to cube faces: F⊕F rectangles, not slivers).
  EXPECT_EQ(cap_sizes(interpolate(box().build(), rotated(cylinder(32), M_PI / 32, {0, 0, 1}).build()), 32), 2);
}

TEST(ConvexCounts, EdgeParallelToFaceGivesOneFaceEdgeFace) {
  // Each of the prism's 3 side edges is parallel to the cube's faces y = ±1 (the rotation about y keeps
  // their y exactly), so those two faces are F⊕E hexagons, not an F⊕V square with E⊕E strips.
  const Pip p = interpolate(box().build(), rotated(cylinder(3), 1.0, {0, 1, 0}, false).build());
  int fe = 0;
  for (int f = 0; f < p.num_faces(); ++f)
    if (std::abs(p.face_normals()[f].y) > 1 - 1e-9) {
      EXPECT_EQ(p.face_kind(f), FaceKind::kFE);
      ++fe;
    }
  EXPECT_EQ(fe, 2);
}

TEST(ConvexCounts, BentQuadsAreSplitAlongTheConvexFold) {
  const Polyhedron p = pulled_corner_cube().build();
  EXPECT_TRUE(p.is_convex());
  EXPECT_EQ(p.num_faces(), 3 + 6);  // three flat quads, three bent quads split in two
  // 9.6: the volume of the convex hull of the eight corners (Qhull gives the same). A quad split along the
  // other diagonal would fold inward and the solid would be smaller and not convex.
  EXPECT_NEAR(p.volume(), 9.6, 1e-12);
}

TEST(ConvexCounts, BoxBoxIsBox) {
  const Pip p = interpolate(box({0, 0, 0}, {1, 2, 3}).build(), translated(box({0, 0, 0}, {3, 1, 0.5}), {5, 5, 5}).build());
  EXPECT_EQ(p.v0().size(), 8u);
  EXPECT_EQ(p.face_sizes(), std::vector<int>(6, 4));
}

TEST(ConvexCounts, PrismEdgeParallelToFace) {
  // A cube ⊕ a tetrahedron whose edge (±k,±k) pairs are parallel to cube faces: every tetrahedron edge is
  // parallel to one cube face (the edge from (1,1,1) to (1,-1,-1) lies in the plane x = 1), so the cube's
  // faces become E⊕F faces (F⊕E from A's side): hexagons, none split.
  const Pip p = interpolate(box().build(), tetrahedron().build());
  int fe = 0;
  for (int f = 0; f < p.num_faces(); ++f) fe += p.face_kind(f) == FaceKind::kFE;
  EXPECT_EQ(fe, 6);
}

}  // namespace
}  // namespace pip::test
