// Exact self-intersection: the orientation predicates on doubles near and at degeneracy, the pairs of faces
// found on meshes whose intersections are known by construction, and Polyhedron's refusal of them.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "orient.hpp"
#include "pip/pip.hpp"
#include "pip/self_intersection.hpp"
#include "shapes.hpp"

namespace pip::test {
namespace {

using Pairs = std::vector<std::array<int, 2>>;

Pairs pairs_of(const Shape& s) { return self_intersections(s.xyz, s.sizes, s.indices, 1000); }

/// Two shapes as one mesh, the second's faces numbered after the first's.
Shape joined(const Shape& a, const Shape& b) {
  Shape s = a;
  const int n = static_cast<int>(a.xyz.size() / 3);
  s.xyz.insert(s.xyz.end(), b.xyz.begin(), b.xyz.end());
  for (int v : b.indices) s.indices.push_back(v + n);
  s.sizes.insert(s.sizes.end(), b.sizes.begin(), b.sizes.end());
  return s;
}

GeometryError error_of(const Shape& s) {
  try {
    s.build();
  } catch (const GeometryError& e) {
    return e;
  }
  ADD_FAILURE() << "no GeometryError";
  return GeometryError(GeometryProblem::kEmpty, "");
}

// orient3d on points whose side is known by construction: on the plane z = 0, then the smallest step off it
// (the least denormal), far from the origin, and with exponents 1e-300 apart (the unbounded-integer path).
TEST(Orient, ExactAtAndNearDegeneracy) {
  using detail::orient3d;
  const glm::dvec3 a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
  const double tiny = std::numeric_limits<double>::denorm_min();
  EXPECT_EQ(orient3d(a, b, c, {0.3, 0.7, 0}), 0);
  EXPECT_EQ(orient3d(a, b, c, {0.3, 0.7, tiny}), 1);
  EXPECT_EQ(orient3d(a, b, c, {0.3, 0.7, -tiny}), -1);
  // The plane x + y + z = 1 through points exact in binary; one ulp up from a coplanar point is above it.
  const glm::dvec3 p(1, 0, 0), q(0, 1, 0), r(0, 0, 1), s(0.25, 0.25, 0.5);
  EXPECT_EQ(orient3d(p, q, r, s), 0);
  EXPECT_EQ(orient3d(p, q, r, {0.25, 0.25, std::nextafter(0.5, 1.0)}), 1);
  EXPECT_EQ(orient3d(p, q, r, {0.25, std::nextafter(0.25, 0.0), 0.5}), -1);
  // Translated by 2^40: the differences stay exact, the double filter cannot decide a one-ulp offset.
  const glm::dvec3 far(1099511627776.0);
  EXPECT_EQ(orient3d(p + far, q + far, r + far, s + far), 0);
  const glm::dvec3 up = s + far + glm::dvec3(0, 0, std::nextafter(1099511627776.5, 2e12) - 1099511627776.5);
  EXPECT_EQ(orient3d(p + far, q + far, r + far, up), 1);
  // A coordinate of 1e-300 beside ones of order 1: exponents 1000 apart.
  EXPECT_EQ(orient3d(a, b, c, {1e-300, 1, 1e-300}), 1);
  EXPECT_EQ(orient3d(a, b, c, {0.5, 1, -1e-300}), -1);
  EXPECT_EQ(detail::orient2d({0, 0, 0}, {1, 1, 0}, {1e-300, 1e-300, 5}, 2), 0);
  EXPECT_EQ(detail::orient2d({0, 0, 0}, {1, 1, 0}, {1e-300, 2e-300, 5}, 2), 1);
}

TEST(SelfIntersection, ConvexAndNonConvexSolidsHaveNone) {
  for (const Shape& s : {box(), triangulated(box()), l_prism(), cylinder(64), cone(32), octahedron(), tetrahedron(),
                         uv_sphere(32, 16), icosphere(3), rotated(uv_sphere(24, 12), 0.7, {1, 2, 3}),
                         rotated(cylinder(2400), 0.3, {1, 1, 0})}) {
    EXPECT_TRUE(pairs_of(s).empty());
    EXPECT_NO_THROW(s.build());
  }
}

// Two unit boxes overlapping in [0, 1]³ ∩ shifted: each box's faces cross the other's, known face by face.
TEST(SelfIntersection, OverlappingBoxesAreRefused) {
  const Shape s = joined(box(), box(glm::dvec3(0.0, -0.5, -0.25), glm::dvec3(2.0, 0.5, 0.75)));
  const Pairs pairs = pairs_of(s);
  ASSERT_FALSE(pairs.empty());
  for (const auto& p : pairs) EXPECT_TRUE(p[0] < 6 && p[1] >= 6) << p[0] << " " << p[1];  // never within one box
  const GeometryError e = error_of(s);
  EXPECT_EQ(e.problem(), GeometryProblem::kSelfIntersecting);
  const std::string expected = "the polyhedron intersects itself: " + std::to_string(pairs.size()) +
                               " pairs of faces cross, e.g. faces " + std::to_string(pairs[0][0]) + " and " +
                               std::to_string(pairs[0][1]);
  EXPECT_EQ(e.what(), expected);
}

// A box whose corner (1, 1, 1) is pushed to below the bottom face z = -1: the three faces around it now reach
// through the bottom.
TEST(SelfIntersection, VertexPushedThroughTheOppositeFace) {
  Shape s = triangulated(box());
  for (size_t v = 0; v < s.xyz.size(); v += 3)
    if (s.xyz[v] == 1 && s.xyz[v + 1] == 1 && s.xyz[v + 2] == 1) s.xyz[v] = s.xyz[v + 1] = 0.9, s.xyz[v + 2] = -1.5;
  EXPECT_FALSE(pairs_of(s).empty());
  EXPECT_EQ(error_of(s).problem(), GeometryProblem::kSelfIntersecting);
}

// A prism over a heptagram {7/2}: every corner and edge is convex (it was taken as convex), but the cap winds
// twice and side faces k and k + 3 cross.
TEST(SelfIntersection, DoublyWoundPrismIsNotConvex) {
  Shape s;
  for (int k = 0; k < 7; ++k) {
    const double a = 2 * M_PI * (2 * k % 7) / 7;
    s.add_vertex({std::cos(a), std::sin(a), -1}), s.add_vertex({std::cos(a), std::sin(a), 1});
  }
  std::vector<int> bottom, top;
  for (int k = 0; k < 7; ++k) bottom.push_back(2 * (6 - k)), top.push_back(2 * k + 1);
  s.add_face(bottom), s.add_face(top);
  for (int k = 0; k < 7; ++k) s.add_face({2 * k, 2 * ((k + 1) % 7), 2 * ((k + 1) % 7) + 1, 2 * k + 1});
  const Pairs pairs = pairs_of(s);
  for (int k = 0; k < 7; ++k) {  // side face k (face 2 + k) crosses side face k + 3
    const int f = 2 + k, g = 2 + (k + 3) % 7;
    EXPECT_TRUE(std::count(pairs.begin(), pairs.end(), std::array<int, 2>{std::min(f, g), std::max(f, g)}));
  }
  EXPECT_EQ(error_of(s).problem(), GeometryProblem::kSelfIntersecting);
}

// Touching is intersecting: two boxes sharing the square x = 1, with vertices of their own (welded into one).
TEST(SelfIntersection, BoxesTouchingAlongAFace) {
  const Shape s = joined(box(), box(glm::dvec3(1, -1, -1), glm::dvec3(3, 1, 1)));
  const Pairs pairs = pairs_of(s);
  ASSERT_FALSE(pairs.empty());
  // Welding makes the shared square's edges used by four faces: the union is not a manifold solid.
  EXPECT_EQ(error_of(s).problem(), GeometryProblem::kNotManifold);
  // Moved apart by 1e-6 (beyond the weld distance, 1.2e-7 of the 4.9 diagonal), they do not touch.
  EXPECT_TRUE(pairs_of(joined(box(), box(glm::dvec3(1 + 1e-6, -1, -1), glm::dvec3(3, 1, 1)))).empty());
}

// A vertex of one box touching the middle of a face of another: a contact at one point.
TEST(SelfIntersection, CornerOnAFace) {
  const Shape tip = translated(octahedron(0.5), {0, 0, 1.5});  // its lowest vertex at (0, 0, 1): the top face
  EXPECT_FALSE(pairs_of(joined(box(), tip)).empty());
  const Shape off = translated(octahedron(0.5), {0, 0, std::nextafter(1.5, 2.0)});
  EXPECT_TRUE(pairs_of(joined(box(), off)).empty());
}

TEST(SelfIntersection, LimitKeepsTheSmallestPairs) {
  const Shape s = joined(box(), box(glm::dvec3(0.0, -0.5, -0.25), glm::dvec3(2.0, 0.5, 0.75)));
  const Pairs all = pairs_of(s), two = self_intersections(s.xyz, s.sizes, s.indices, 2);
  ASSERT_GE(all.size(), 2u);
  EXPECT_EQ(two, Pairs(all.begin(), all.begin() + 2));
}

}  // namespace
}  // namespace pip::test
