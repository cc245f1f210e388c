// The exact convex hull (src/hull.cpp): closed, every point on or below every facet (exact orient3d, a brute force
// over all pairs), and exactly the volume of closed forms on degenerate input (a grid of points, a cylinder's rings).
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <random>

#include "hull.hpp"
#include "orient.hpp"

namespace {

using pip::detail::convex_hull;
using Tris = std::vector<std::array<int, 3>>;

void expect_hull_of(const std::vector<glm::dvec3>& p, const Tris& tri) {
  ASSERT_FALSE(tri.empty());
  std::map<std::pair<int, int>, int> edges;
  for (const auto& t : tri)
    for (int k = 0; k < 3; ++k) edges[{t[k], t[(k + 1) % 3]}]++;
  for (const auto& [e, count] : edges) {  // closed and oriented: each edge once each way
    EXPECT_EQ(count, 1);
    EXPECT_TRUE(edges.count({e.second, e.first}));
  }
  for (const auto& t : tri)
    for (const auto& q : p) ASSERT_LE(pip::detail::orient3d(p[t[0]], p[t[1]], p[t[2]], q), 0);
}

double volume(const std::vector<glm::dvec3>& p, const Tris& tri) {
  double v = 0;
  for (const auto& t : tri) v += glm::dot(p[t[0]], glm::cross(p[t[1]], p[t[2]])) / 6;
  return v;
}

TEST(ConvexHull, RandomPointsInABallAndOnASphere) {
  std::mt19937 rng(7);
  std::normal_distribution<double> g;
  for (bool on_sphere : {false, true}) {
    std::vector<glm::dvec3> p;
    for (int i = 0; i < 800; ++i) {
      glm::dvec3 v(g(rng), g(rng), g(rng));
      p.push_back(on_sphere ? v / glm::length(v) : v);
    }
    const Tris tri = convex_hull(p);
    expect_hull_of(p, tri);
    if (on_sphere) EXPECT_EQ(tri.size(), 2 * p.size() - 4);  // every point a corner: Euler's formula
  }
}

TEST(ConvexHull, GridOfPointsHasTheCubesVolume) {
  std::vector<glm::dvec3> p;
  for (int x = 0; x < 5; ++x)
    for (int y = 0; y < 5; ++y)
      for (int z = 0; z < 5; ++z) p.push_back({x, y, z});
  const Tris tri = convex_hull(p);
  expect_hull_of(p, tri);
  EXPECT_DOUBLE_EQ(volume(p, tri), 64.0);  // integer corners: only the division by 6 rounds
}

TEST(ConvexHull, Float32CylinderRingsGiveAClosedPrism) {
  std::vector<glm::dvec3> p;
  const int n = 3000;
  for (int z : {-1, 1})
    for (int i = 0; i < n; ++i) {
      const double a = 2 * M_PI * i / n;
      p.push_back({static_cast<float>(std::cos(a)), static_cast<float>(std::sin(a)), static_cast<double>(z)});
    }
  const Tris tri = convex_hull(p);
  expect_hull_of(p, tri);
  const double area = 0.5 * n * std::sin(2 * M_PI / n);  // the regular polygon's, up to float32 rounding
  EXPECT_NEAR(volume(p, tri), 2 * area, 1e-6);
}

TEST(ConvexHull, CoplanarPointsGiveNoHull) {
  EXPECT_TRUE(convex_hull({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}, {0.5, 0.2, 0}}).empty());
  EXPECT_TRUE(convex_hull({{0, 0, 0}, {1, 1, 1}, {2, 2, 2}, {3, 3, 3}}).empty());
}

}  // namespace
