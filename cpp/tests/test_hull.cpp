// The exact convex hull (src/hull.cpp): closed, every point on or below every facet (exact orient3d, a brute force
// over all pairs), and exactly the volume of closed forms on degenerate input (a grid of points, a cylinder's rings).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>

#include "hull.hpp"
#include "orient.hpp"
#include "snap_grid.hpp"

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

// A closed mesh as compressed rows (near_convex_hull's input) with its volume (divergence theorem, fans).
struct Rows {
  std::vector<glm::dvec3> p;
  std::vector<int> offset{0}, index;
  void face(std::initializer_list<int> v) { index.insert(index.end(), v), offset.push_back(int(index.size())); }
  double volume() const {
    double v = 0;
    for (size_t f = 0; f + 1 < offset.size(); ++f)
      for (int k = offset[f] + 1; k + 1 < offset[f + 1]; ++k)
        v += glm::dot(p[index[offset[f]]], glm::cross(p[index[k]], p[index[k + 1]])) / 6;
    return v;
  }
  pip::detail::NearHull hull() const {
    glm::dvec3 lo = p[0], hi = p[0];
    for (const auto& q : p) lo = glm::min(lo, q), hi = glm::max(hi, q);
    return pip::detail::near_convex_hull(p, offset, index, volume(), 1e-9, pip::detail::snap_grid(lo, hi));
  }
};

// Face sizes of a hull, sorted.
std::vector<int> sizes(const pip::detail::NearHull& h) {
  std::vector<int> out;
  for (size_t f = 0; f + 1 < h.offset.size(); ++f) out.push_back(h.offset[f + 1] - h.offset[f]);
  std::sort(out.begin(), out.end());
  return out;
}

TEST(NearConvexHull, SubdividedCubeIsSixQuadsOfItsCorners) {
  // Each side of [0, 4]^3 is a 4x4 grid of quads: 98 vertices, of which the 8 corners are the hull's; those on
  // the cube's edges are points of two faces and go, those inside a side are points of one.
  Rows m;
  std::map<std::array<int, 3>, int> id;
  auto at = [&](std::array<int, 3> q) {
    auto [it, fresh] = id.emplace(q, int(m.p.size()));
    if (fresh) m.p.push_back({q[0], q[1], q[2]});
    return it->second;
  };
  for (int axis = 0; axis < 3; ++axis)
    for (int side : {0, 4})
      for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j) {
          const int u = (axis + 1) % 3, w = (axis + 2) % 3;
          std::array<int, 4> v;
          const int di[4] = {0, 1, 1, 0}, dj[4] = {0, 0, 1, 1};
          for (int k = 0; k < 4; ++k) {
            std::array<int, 3> q;
            q[axis] = side, q[u] = i + di[k], q[w] = j + dj[k];
            v[k] = at(q);
          }
          if (side == 0) m.face({v[0], v[3], v[2], v[1]}); else m.face({v[0], v[1], v[2], v[3]});
        }
  ASSERT_EQ(m.p.size(), 98u);
  ASSERT_NEAR(m.volume(), 64.0, 1e-12);  // the mesh is closed and outward
  const auto h = m.hull();
  EXPECT_EQ(sizes(h), std::vector<int>(6, 4));
  EXPECT_EQ(h.dropped, 90);
  EXPECT_EQ(h.deviation, 0.0);
  EXPECT_NEAR(h.volume, 64.0, 1e-12);
}

TEST(NearConvexHull, CylinderKeepsItsCapsAndSideQuadsAsSingleFaces) {
  Rows m;
  const int n = 64;
  for (double z : {-1.0, 1.0})
    for (int i = 0; i < n; ++i) m.p.push_back({std::cos(2 * M_PI * i / n), std::sin(2 * M_PI * i / n), z});
  for (int i = 0; i < n; ++i) m.face({i, (i + 1) % n, n + (i + 1) % n, n + i});
  std::vector<int> bottom, top;
  for (int i = 0; i < n; ++i) bottom.push_back(n - 1 - i), top.push_back(n + i);
  m.index.insert(m.index.end(), bottom.begin(), bottom.end()), m.offset.push_back(int(m.index.size()));
  m.index.insert(m.index.end(), top.begin(), top.end()), m.offset.push_back(int(m.index.size()));
  const auto h = m.hull();
  std::vector<int> expect(n, 4);
  expect.insert(expect.end(), {n, n});
  EXPECT_EQ(sizes(h), expect);  // not triangle fans: the caps' grid points are exactly coplanar
  EXPECT_EQ(h.dropped, 0);
  EXPECT_NEAR(h.volume, 2 * 0.5 * n * std::sin(2 * M_PI / n), 1e-12);  // the regular prism's closed form
  for (const auto& u : h.normals) EXPECT_NEAR(glm::length(u), 1.0, 1e-15);
}

TEST(NearConvexHull, ADentBeyondTheBoundGivesNoHull) {
  Rows m;  // a tetrahedron with one face split at a point pushed inward by 1e-6 (the bound is 1e-9)
  m.p = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1.0 / 3 + 1e-6, 1.0 / 3 + 1e-6, 1.0 / 3 + 1e-6}};
  m.p[4] = (m.p[1] + m.p[2] + m.p[3]) / 3.0 - 1e-6 * glm::normalize(glm::dvec3(1, 1, 1));
  m.face({0, 2, 1}), m.face({0, 1, 3}), m.face({0, 3, 2});
  m.face({1, 2, 4}), m.face({2, 3, 4}), m.face({3, 1, 4});
  EXPECT_TRUE(m.hull().index.empty());
}

}  // namespace
