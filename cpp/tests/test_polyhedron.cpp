// Validation and conditioning: one test per error path, and the conditioning that makes near-degenerate
// input (float32 noise) behave like the exact shape.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "pip/pip.hpp"
#include "shapes.hpp"

namespace pip::test {
namespace {

GeometryProblem problem_of(const Shape& s) {
  try {
    s.build();
  } catch (const GeometryError& e) {
    return e.problem();
  }
  ADD_FAILURE() << "no GeometryError";
  return GeometryProblem::kEmpty;
}

std::string message_of(const Shape& s) {
  try {
    s.build();
  } catch (const GeometryError& e) {
    return e.what();
  }
  return "";
}

Shape without_last_face(Shape s) {
  s.indices.resize(s.indices.size() - s.sizes.back());
  s.sizes.pop_back();
  return s;
}

TEST(PolyhedronErrors, Open) {
  EXPECT_EQ(problem_of(without_last_face(box())), GeometryProblem::kNotClosed);
  EXPECT_NE(message_of(without_last_face(box())).find("4 boundary edges"), std::string::npos);
}

TEST(PolyhedronErrors, NonManifoldEdge) {
  Shape s = box();
  Shape t = translated(box(), {2, 2, 0});  // shares the edge x = y = 1 with s
  const int base = static_cast<int>(s.xyz.size() / 3);
  for (size_t i = 0; i < t.xyz.size(); i += 3) s.add_vertex({t.xyz[i], t.xyz[i + 1], t.xyz[i + 2]});
  size_t at = 0;
  auto same_vertex = [&](int v) {  // t's vertex v, or s's vertex at its position: the edge is shared by index
    for (int u = 0; u < base; ++u)
      if (s.xyz[3 * u] == t.xyz[3 * v] && s.xyz[3 * u + 1] == t.xyz[3 * v + 1] && s.xyz[3 * u + 2] == t.xyz[3 * v + 2])
        return u;
    return v + base;
  };
  for (int n : t.sizes) {
    std::vector<int> loop;
    for (int k = 0; k < n; ++k) loop.push_back(same_vertex(t.indices[at + k]));
    s.add_face(loop), at += n;
  }
  // The two cubes share an edge: four faces on it. (Coincident but distinct vertices would stay unwelded:
  // welding must not make a valid mesh invalid.)
  EXPECT_EQ(problem_of(s), GeometryProblem::kNotManifold);
}

TEST(PolyhedronErrors, FlippedFace) {
  Shape s = box();
  std::reverse(s.indices.begin(), s.indices.begin() + 4);
  EXPECT_EQ(problem_of(s), GeometryProblem::kInconsistentOrientation);
}

TEST(PolyhedronErrors, InsideOut) {
  Shape s = box();
  std::reverse(s.indices.begin(), s.indices.end());  // every loop reversed (and the loop order too)
  std::reverse(s.sizes.begin(), s.sizes.end());
  EXPECT_EQ(problem_of(s), GeometryProblem::kInsideOut);
}

TEST(PolyhedronErrors, NonFinite) {
  Shape s = box();
  s.xyz[4] = std::nan("");
  EXPECT_EQ(problem_of(s), GeometryProblem::kNonFinite);
  s.xyz[4] = INFINITY;
  EXPECT_EQ(problem_of(s), GeometryProblem::kNonFinite);
}

TEST(PolyhedronErrors, IndexOutOfRange) {
  Shape s = box();
  s.indices[3] = 8;
  EXPECT_EQ(problem_of(s), GeometryProblem::kIndexOutOfRange);
  s.indices[3] = -1;
  EXPECT_EQ(problem_of(s), GeometryProblem::kIndexOutOfRange);
}

TEST(PolyhedronErrors, DegenerateFace) {
  Shape s = box();
  s.add_face({0, 1, 0});
  EXPECT_EQ(problem_of(s), GeometryProblem::kDegenerateFace);
}

TEST(PolyhedronErrors, Empty) {
  EXPECT_EQ(problem_of(Shape{}), GeometryProblem::kEmpty);
  Shape s;
  s.add_vertex({0, 0, 0});
  EXPECT_EQ(problem_of(s), GeometryProblem::kEmpty);
}

TEST(PolyhedronErrors, ZeroVolume) {
  Shape s;  // a square, both sides: closed, manifold, flat
  s.add_vertex({0, 0, 0}), s.add_vertex({1, 0, 0}), s.add_vertex({1, 1, 0}), s.add_vertex({0, 1, 0});
  s.add_face({0, 1, 2, 3}), s.add_face({3, 2, 1, 0});
  EXPECT_EQ(problem_of(s), GeometryProblem::kZeroVolume);
}

TEST(PolyhedronErrors, ConvexMethodOnNonConvex) {
  const Polyhedron p = l_prism().build();
  EXPECT_FALSE(p.is_convex());
  EXPECT_DOUBLE_EQ(p.volume(), 3.0);
  EXPECT_THROW(interpolate_convex(p, box().build()), GeometryError);
  const Pip general = interpolate(p, box().build());  // auto picks the general method
  EXPECT_EQ(general.method(), Method::kGeneral);
  EXPECT_FALSE(general.exact());
}

// A bent cap whose corner was pushed inward across its neighbours' chord (and lifted off the plane): split
// into triangles inside the polygon, none turned over (a fan from the first corner made one, facing into the
// solid, and the general PIP then lost the faces at that corner: found by the fuzzer).
TEST(PolyhedronConditioning, SplitsABentNonConvexCapInsideIt) {
  Shape s = cylinder(14);
  // The top cap is polygon 1: move its second corner toward the axis, past the chord of its two neighbours,
  // and up off the cap's plane (the fan from the first corner ran through the notch).
  const int corner = s.indices[s.sizes[0] + 1];
  s.xyz[3 * corner] *= 0.9, s.xyz[3 * corner + 1] *= 0.9, s.xyz[3 * corner + 2] += 0.05;
  const Polyhedron p = s.build();
  int pieces = 0, at = 0;
  for (int f = 0; f < p.num_faces(); at += p.face_sizes()[f++]) {
    bool top = true;  // every corner on the top cap (z near h = 1)
    for (int k = 0; k < p.face_sizes()[f]; ++k) top = top && p.vertex(p.face_indices()[at + k]).z > 0.5;
    if (!top) continue;
    ++pieces;
    EXPECT_GT(p.face_normal(f).z, 0.0) << "piece " << f << " of the top cap turned over";
  }
  EXPECT_GE(pieces, 2);  // the cap was split (its flat part merged back into one polygon)
}

TEST(PolyhedronConditioning, WeldsCoincidentVertices) {
  // Every face with its own copy of its vertices, as an STL file stores them.
  const Shape b = box();
  Shape s;
  size_t at = 0;
  for (int n : b.sizes) {
    std::vector<int> loop;
    for (int k = 0; k < n; ++k) {
      const int v = b.indices[at + k];
      loop.push_back(s.add_vertex({b.xyz[3 * v], b.xyz[3 * v + 1], b.xyz[3 * v + 2]}));
    }
    s.add_face(loop), at += n;
  }
  const Polyhedron p = s.build();
  EXPECT_EQ(p.num_vertices(), 8);
  EXPECT_EQ(p.num_faces(), 6);
  EXPECT_TRUE(p.is_convex());
}

TEST(PolyhedronConditioning, MergesCoplanarTrianglesOfRotatedCube) {
  for (double angle : {0.1, 0.7, M_PI / 2, 2.0}) {
    const Polyhedron p = rotated(triangulated(box()), angle, {1, 2, 3}).build();
    EXPECT_EQ(p.num_faces(), 6) << angle;
    EXPECT_EQ(p.face_sizes(), std::vector<int>(6, 4)) << angle;
    EXPECT_NEAR(p.volume(), 8.0, 1e-5) << angle;  // float32 coordinates: relative 1e-6
    EXPECT_TRUE(p.is_convex());
  }
}

TEST(PolyhedronConditioning, ToleranceZeroStillMergesExactlyCoplanar) {
  const Polyhedron p = triangulated(box()).build({0.0});
  EXPECT_EQ(p.num_faces(), 6);
}

TEST(PolyhedronConditioning, DissolvesVertexInTheMiddleOfAnEdge) {
  // A cube whose front edge has a midpoint vertex shared by the top and front faces.
  Shape s = box();
  const int m = s.add_vertex({0, -1, 1});
  s = Shape{s.xyz, {}, {}};
  s.add_face({0, 2, 3, 1}), s.add_face({4, m, 5, 7, 6}), s.add_face({0, 1, 5, m, 4});
  s.add_face({2, 6, 7, 3}), s.add_face({0, 4, 6, 2}), s.add_face({1, 3, 7, 5});
  const Polyhedron p = s.build();
  EXPECT_EQ(p.num_vertices(), 8);
  EXPECT_EQ(p.vertex_map()[m], -1);
  EXPECT_TRUE(p.is_convex());
}

TEST(PolyhedronConditioning, VolumeAndMaps) {
  const Polyhedron p = triangulated(cylinder(16, 1, 2)).build();
  // Regular 16-gon area = 16/2·sin(2π/16), height 4.
  EXPECT_NEAR(p.volume(), 8 * std::sin(2 * M_PI / 16) * 4, 1e-12);
  EXPECT_EQ(p.num_faces(), 18);
  for (int f : p.face_map()) EXPECT_GE(f, 0);
}

}  // namespace
}  // namespace pip::test
