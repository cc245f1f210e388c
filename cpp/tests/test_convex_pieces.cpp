// pip::convex_pieces (pip/measures.hpp): polygons with straight corners cut into convex pieces without one,
// checked by measures of its own output: shoelace areas adding up, left turns at every corner, each side once
// and each diagonal twice; run under ASan by the cpp-asan suite (tests/python/test_convex_pieces.py has more).
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>
#include <utility>
#include <vector>

#include "pip/measures.hpp"

namespace pip::test {
namespace {

struct Plane {
  std::vector<double> xyz;  // z = 0
  std::vector<int> sizes, indices;
};

// A regular n-gon of radius 1 with `per_side` points spread evenly on each side, as one polygon.
Plane polygon_with_side_points(int n, int per_side) {
  Plane p;
  for (int i = 0; i < n; ++i) {
    const double a0 = 2 * M_PI * i / n, a1 = 2 * M_PI * (i + 1) / n;
    for (int s = 0; s <= per_side; ++s) {
      const double f = static_cast<double>(s) / (per_side + 1);
      p.xyz.insert(p.xyz.end(), {(1 - f) * std::cos(a0) + f * std::cos(a1), (1 - f) * std::sin(a0) + f * std::sin(a1),
                                 0.0});
    }
  }
  const int count = static_cast<int>(p.xyz.size() / 3);
  p.sizes = {count};
  for (int j = 0; j < count; ++j) p.indices.push_back(j);
  return p;
}

double shoelace(const Plane& p, const std::vector<int>& loop) {
  double twice = 0.0;
  for (std::size_t j = 0; j < loop.size(); ++j) {
    const int a = loop[j], b = loop[(j + 1) % loop.size()];
    twice += p.xyz[3 * a] * p.xyz[3 * b + 1] - p.xyz[3 * b] * p.xyz[3 * a + 1];
  }
  return twice / 2;
}

TEST(ConvexPieces, ANGonWithSidePointsIsCutIntoConvexPiecesThatTileIt) {
  for (int n : {3, 4, 7}) {
    for (int per_side : {1, 3}) {
      const Plane p = polygon_with_side_points(n, per_side);
      const ConvexPieces r = convex_pieces(LoopMesh{p.xyz, p.sizes, p.indices}, 1e-5);
      ASSERT_EQ(r.split, 1);
      double area = 0.0;
      std::set<std::pair<int, int>> edges;
      for (std::size_t f = 0, start = 0; f < r.face_sizes.size(); start += r.face_sizes[f++]) {
        std::vector<int> loop(r.corners.begin() + start, r.corners.begin() + start + r.face_sizes[f]);
        area += shoelace(p, loop);
        for (std::size_t j = 0; j < loop.size(); ++j) {
          const int a = loop[(j + loop.size() - 1) % loop.size()], b = loop[j], c = loop[(j + 1) % loop.size()];
          const double ux = p.xyz[3 * b] - p.xyz[3 * a], uy = p.xyz[3 * b + 1] - p.xyz[3 * a + 1];
          const double vx = p.xyz[3 * c] - p.xyz[3 * b], vy = p.xyz[3 * c + 1] - p.xyz[3 * b + 1];
          EXPECT_GT(ux * vy - uy * vx, 1e-5 * std::hypot(ux, uy) * std::hypot(vx, vy)) << "a straight corner";
          EXPECT_TRUE(edges.emplace(b, c).second) << "an edge twice in one direction";
        }
      }
      const int count = p.sizes[0];
      EXPECT_NEAR(area, shoelace(p, p.indices), 1e-12);
      for (const auto& [a, b] : edges)
        EXPECT_TRUE(b == (a + 1) % count || edges.count({b, a})) << "a diagonal used once";
    }
  }
}

TEST(ConvexPieces, PolygonsWithoutStraightCornersAreKeptWhole) {
  const Plane p = polygon_with_side_points(6, 0);
  EXPECT_EQ(convex_pieces(LoopMesh{p.xyz, p.sizes, p.indices}, 1e-5).split, 0);
}

TEST(ConvexPieces, APolygonPassingAVertexTwiceIsKeptWhole) {
  const std::vector<double> xyz = {0, 0, 0, 1, 0, 0, 2, 0, 0, 2, 1, 0, 0, 1, 0};
  const std::vector<int> sizes = {6}, indices = {0, 1, 2, 3, 4, 1};
  EXPECT_EQ(convex_pieces(LoopMesh{xyz, sizes, indices}, 1e-5).split, 0);
}

}  // namespace
}  // namespace pip::test
