// A randomized incremental convex hull (Clarkson and Shor) with exact orientation predicates (orient.hpp), and the
// rule that takes a mesh convex up to float rounding for its hull.
//
// Every decision is orient3d's exact sign, so the hull is the exact hull of the doubles: a point is outside a
// facet only when orient3d > 0; points on a facet, on an edge or at a corner are inside. Each point outside the
// hull so far waits in the outside set of one facet it is above (Quickhull's bookkeeping, Barber et al. 1996).
// The points are added in a random order, not Quickhull's furthest-first: on a cylinder, furthest-first refines
// one ring before the other and joins each vertex of the coarse ring to a long fan of the fine one, which every
// later point sees whole (1.2 million facets made for 12,000 points); in random order a point sees O(1) facets
// on average, O(n log n) in all.
#include "hull.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <unordered_set>

#include <glm/geometric.hpp>

#include "orient.hpp"
#include "snap_grid.hpp"

namespace pip::detail {
namespace {

struct Facet {
  std::array<int, 3> v;   // counter-clockwise seen from outside
  std::array<int, 3> nb;  // nb[k]: the facet across the edge v[k] -> v[k + 1]
  int outside = -1;       // the first point of its outside set, a list through Quickhull::next_
  bool alive = true;
};

class Quickhull {
 public:
  explicit Quickhull(const std::vector<glm::dvec3>& p)
      : p_(p), owner_(p.size(), -1), next_(p.size(), -1), start_(p.size()), end_(p.size()) {}

  std::vector<std::array<int, 3>> run() {
    if (!simplex()) return {};
    facets_.reserve(4 * p_.size()), mark_.reserve(4 * p_.size());
    for (int q : insertion_order())
      if (owner_[q] >= 0) add_point(owner_[q], q);
    std::vector<std::array<int, 3>> out;
    for (const Facet& f : facets_)
      if (f.alive) out.push_back(f.v);
    return out;
  }

 private:
  bool above(const Facet& f, int q) const { return orient3d(p_[f.v[0]], p_[f.v[1]], p_[f.v[2]], p_[q]) > 0; }

  int new_facet(int a, int b, int c) {
    Facet f;
    f.v = {a, b, c};
    f.nb = {-1, -1, -1};
    facets_.push_back(std::move(f));
    mark_.push_back(0);
    return static_cast<int>(facets_.size()) - 1;
  }

  // Four points not in one plane, the first two far apart along the longest axis of the bounding box, the third
  // far from their line, the fourth far from their plane (chosen in double, checked exactly); their tetrahedron
  // with outward faces, and every other point in the outside set of the first face it is above. O(n).
  bool simplex() {
    const int n = static_cast<int>(p_.size());
    if (n < 4) return false;
    glm::dvec3 lo = p_[0], hi = p_[0];
    for (const auto& q : p_) lo = glm::min(lo, q), hi = glm::max(hi, q);
    const glm::dvec3 extent = hi - lo;
    const int axis = extent.x >= extent.y && extent.x >= extent.z ? 0 : extent.y >= extent.z ? 1 : 2;
    int a = 0, b = 0;
    for (int i = 0; i < n; ++i) {
      if (p_[i][axis] < p_[a][axis]) a = i;
      if (p_[i][axis] > p_[b][axis]) b = i;
    }
    if (a == b) return false;
    auto off_line = [&](int i) { return glm::length(glm::cross(p_[b] - p_[a], p_[i] - p_[a])); };
    auto collinear = [&](int i) {
      return orient2d(p_[a], p_[b], p_[i], 0) == 0 && orient2d(p_[a], p_[b], p_[i], 1) == 0 &&
             orient2d(p_[a], p_[b], p_[i], 2) == 0;
    };
    const int c = best(n, off_line, collinear);
    if (c < 0) return false;
    const glm::dvec3 normal = glm::cross(p_[b] - p_[a], p_[c] - p_[a]);
    auto off_plane = [&](int i) { return std::abs(glm::dot(normal, p_[i] - p_[a])); };
    auto coplanar = [&](int i) { return orient3d(p_[a], p_[b], p_[c], p_[i]) == 0; };
    const int d = best(n, off_plane, coplanar);
    if (d < 0) return false;
    std::array<int, 4> t = {a, b, c, d};
    if (orient3d(p_[a], p_[b], p_[c], p_[d]) > 0) std::swap(t[1], t[2]);  // d below the face t0 t1 t2
    const int f0 = new_facet(t[0], t[1], t[2]), f1 = new_facet(t[0], t[3], t[1]);
    const int f2 = new_facet(t[1], t[3], t[2]), f3 = new_facet(t[2], t[3], t[0]);
    facets_[f0].nb = {f1, f2, f3}, facets_[f1].nb = {f3, f2, f0};
    facets_[f2].nb = {f1, f3, f0}, facets_[f3].nb = {f2, f1, f0};
    for (int i = 0; i < n; ++i) {
      if (i == t[0] || i == t[1] || i == t[2] || i == t[3]) continue;
      for (int f : {f0, f1, f2, f3})
        if (above(facets_[f], i)) {
          next_[i] = facets_[f].outside, facets_[f].outside = i, owner_[i] = f;
          break;
        }
    }
    return true;
  }

  // The point with the largest score that is not degenerate; if the largest is (all points nearly in a line or
  // a plane, in double), any point that is not. -1 when none is.
  template <class Score, class Degenerate>
  int best(int n, Score score, Degenerate degenerate) const {
    int k = 0;
    for (int i = 1; i < n; ++i)
      if (score(i) > score(k)) k = i;
    if (!degenerate(k)) return k;
    for (int i = 0; i < n; ++i)
      if (!degenerate(i)) return i;
    return -1;
  }

  // A biased randomized insertion order (Amenta, Choi, Rote 2003): every point draws a round, round k with
  // probability 2^-(k+1), the rounds go from the sparsest to the densest, and within a round the points follow a
  // Morton curve. The rounds keep the random order's O(n log n); the curve keeps consecutive points, and the
  // facets they reach, near each other in memory (in plain random order cache misses cost 90 % of the time).
  // The same on every platform: a 64-bit linear congruential generator (Knuth's MMIX constants), its high bits.
  std::vector<int> insertion_order() const {
    const int n = static_cast<int>(p_.size());
    glm::dvec3 lo = p_[0], hi = p_[0];
    for (const auto& q : p_) lo = glm::min(lo, q), hi = glm::max(hi, q);
    std::vector<std::pair<std::uint64_t, int>> key(n);
    std::uint64_t state = 0x853c49e6748fea9bull;
    for (int i = 0; i < n; ++i) {
      state = state * 6364136223846793005ull + 1442695040888963407ull;
      const std::uint64_t round = std::min(__builtin_ctzll((state >> 32) | (1ull << 20)), 20);
      std::uint64_t morton = 0;
      for (int k = 0; k < 3; ++k) {
        const double span = hi[k] > lo[k] ? hi[k] - lo[k] : 1.0;
        const auto cell = static_cast<std::uint64_t>(std::min(1.0, (p_[i][k] - lo[k]) / span) * 131071.0);  // 17 bits
        for (int b = 0; b < 17; ++b) morton |= ((cell >> b) & 1ull) << (3 * b + k);
      }
      key[i] = {((20 - round) << 51) | morton, i};  // the sparsest round first
    }
    std::sort(key.begin(), key.end());
    std::vector<int> order(n);
    for (int i = 0; i < n; ++i) order[i] = key[i].second;
    return order;
  }

  // Adds the point q, which is above facet f: the facets q sees go, a cone of new facets from q to their horizon
  // comes, and their outside points move to the new facets they are above. A point above a removed facet that is
  // outside the new hull is above a new facet: the facets it sees form a disk holding the removed one, so they
  // reach one beyond the horizon, across an edge e between facets g (removed) and h (kept) that it sees both;
  // the new facet on e lies between their planes, in the pencil of planes through e, so it sees that one too.
  // O(visible facets + moved points · new facets).
  void add_point(int f, int q) {
    ++stamp_;
    std::vector<int> visible{f};
    std::vector<std::array<int, 2>> horizon;  // (visible facet, edge) with a facet q does not see beyond it
    mark_[f] = 2 * stamp_;
    for (size_t k = 0; k < visible.size(); ++k) {
      const int g = visible[k];
      for (int e = 0; e < 3; ++e) {
        const int h = facets_[g].nb[e];
        if (mark_[h] == 2 * stamp_) continue;
        if (mark_[h] != 2 * stamp_ + 1) {
          if (above(facets_[h], q)) {
            mark_[h] = 2 * stamp_, visible.push_back(h);
            continue;
          }
          mark_[h] = 2 * stamp_ + 1;
        }
        horizon.push_back({g, e});
      }
    }
    const std::vector<int> cone = make_cone(q, horizon);
    for (int g : visible) {
      facets_[g].alive = false;
      for (int i = facets_[g].outside, after = 0; i >= 0; i = after) {
        after = next_[i];
        if (i == q) continue;
        owner_[i] = -1;  // inside, unless a new facet has it
        for (int c : cone)
          if (above(facets_[c], i)) {
            next_[i] = facets_[c].outside, facets_[c].outside = i, owner_[i] = c;
            break;
          }
      }
    }
    owner_[q] = -1;
  }

  // One facet (u, w, q) per horizon edge u -> w, linked to the facet beyond the edge and to its two neighbours
  // in the cone (the horizon is one cycle: the facets a point sees form a disk).
  std::vector<int> make_cone(int q, const std::vector<std::array<int, 2>>& horizon) {
    std::vector<int> cone;
    cone.reserve(horizon.size());
    for (const auto& [g, e] : horizon) {
      const int u = facets_[g].v[e], w = facets_[g].v[(e + 1) % 3], beyond = facets_[g].nb[e];
      const int c = new_facet(u, w, q);
      facets_[c].nb[0] = beyond;
      for (int k = 0; k < 3; ++k)
        if (facets_[beyond].v[k] == w && facets_[beyond].v[(k + 1) % 3] == u) facets_[beyond].nb[k] = c;
      start_[u] = c, end_[w] = c;
      cone.push_back(c);
    }
    for (int c : cone) {
      const auto& v = facets_[c].v;
      facets_[c].nb[1] = start_[v[1]];  // across w -> q: the cone facet that starts at w
      facets_[c].nb[2] = end_[v[0]];    // across q -> u: the cone facet that ends at u
    }
    return cone;
  }

  const std::vector<glm::dvec3>& p_;
  std::vector<Facet> facets_;
  std::vector<int> mark_;  // 2·stamp: seen from the current point; 2·stamp + 1: tested, not seen
  int stamp_ = 0;
  std::vector<int> owner_;  // point -> the facet whose outside set holds it, -1 when inside or on the hull
  std::vector<int> next_;   // point -> the next point of its outside set, -1 at the end
  std::vector<int> start_, end_;  // horizon vertex -> cone facet starting / ending there (valid for one cone)
};

}  // namespace

std::vector<std::array<int, 3>> convex_hull(const std::vector<glm::dvec3>& p) { return Quickhull(p).run(); }

// Rounding moves every float32 coordinate by at most half an ulp, 2^-24 of the largest magnitude, so a vertex by
// at most e = sqrt(3)·2^-24·R for vertex norms up to R. Each vertex of a convex solid was on a supporting plane of
// it (normal n); after rounding it lies at most e below where that plane was, and the hull of the rounded
// vertices reaches at most e beyond it: no vertex is deeper than 2e ≈ 3.5·2^-24·R inside the rounded hull.
// 8·2^-24·R (4 ulps) leaves a margin for one more float32 rounding (a world transform) and for the double
// arithmetic that measures the depth. A dent a user made is far deeper: a 24,000-segment cylinder's ring bulges
// out by 8.6e-9 between two vertices, and every visible dent is many times the bound.
double rounding_bound(double radius) { return std::ldexp(8.0 * radius, -24); }

namespace {

// Compressed adjacency of the mesh's vertices along its face loops' edges (each edge in both directions).
void vertex_neighbours(size_t n, const std::vector<int>& offset, const std::vector<int>& index,
                       std::vector<int>& start, std::vector<int>& to) {
  start.assign(n + 1, 0);
  for (size_t f = 0; f + 1 < offset.size(); ++f)
    for (int k = offset[f]; k < offset[f + 1]; ++k) start[index[k] + 1] += 2;
  for (size_t v = 0; v < n; ++v) start[v + 1] += start[v];
  to.resize(start[n]);
  std::vector<int> at(start.begin(), start.end() - 1);
  for (size_t f = 0; f + 1 < offset.size(); ++f)
    for (int k = offset[f]; k < offset[f + 1]; ++k) {
      const int u = index[k], w = index[k + 1 < offset[f + 1] ? k + 1 : offset[f]];
      to[at[u]++] = w, to[at[w]++] = u;
    }
}

// Every vertex's nearest hull corner in edge steps (breadth first from all corners at once). O(V + E).
std::vector<int> nearest_corner(const std::vector<char>& corner, const std::vector<int>& start,
                                const std::vector<int>& to) {
  std::vector<int> nearest(corner.size(), -1), queue;
  for (size_t v = 0; v < corner.size(); ++v)
    if (corner[v]) nearest[v] = static_cast<int>(v), queue.push_back(static_cast<int>(v));
  for (size_t k = 0; k < queue.size(); ++k)
    for (int j = start[queue[k]]; j < start[queue[k] + 1]; ++j)
      if (nearest[to[j]] < 0) nearest[to[j]] = nearest[queue[k]], queue.push_back(to[j]);
  return nearest;
}

struct HullMesh {
  const std::vector<glm::dvec3>& p;
  const std::vector<std::array<int, 3>>& tri;
  std::vector<glm::dvec3> unit;          // outward unit normals
  std::vector<std::array<int, 3>> nb;    // the triangle across each edge
  std::vector<int> at_corner;            // vertex -> a triangle at it (-1 off the hull)
  std::vector<int> star_start, star;     // vertex -> the triangles at it (compressed rows)

  HullMesh(const std::vector<glm::dvec3>& points, const std::vector<std::array<int, 3>>& triangles)
      : p(points), tri(triangles), unit(tri.size()), nb(tri.size()), at_corner(points.size(), -1) {
    std::vector<std::array<int, 3>> half;  // (from, to, triangle · 3 + edge), sorted to pair twins
    for (size_t t = 0; t < tri.size(); ++t) {
      const auto& v = tri[t];
      const glm::dvec3 n = glm::cross(p[v[1]] - p[v[0]], p[v[2]] - p[v[0]]);
      unit[t] = glm::length(n) > 0 ? n / glm::length(n) : glm::dvec3(0.0);  // a sliver faces nowhere: never met
      for (int e = 0; e < 3; ++e) {
        at_corner[v[e]] = static_cast<int>(t);
        half.push_back({std::min(v[e], v[(e + 1) % 3]), std::max(v[e], v[(e + 1) % 3]), static_cast<int>(3 * t + e)});
      }
    }
    star_start.assign(p.size() + 1, 0);
    for (const auto& v : tri)
      for (int c : v) star_start[c + 1]++;
    for (size_t v = 0; v < p.size(); ++v) star_start[v + 1] += star_start[v];
    star.resize(3 * tri.size());
    std::vector<int> at(star_start.begin(), star_start.end() - 1);
    for (size_t t = 0; t < tri.size(); ++t)
      for (int c : tri[t]) star[at[c]++] = static_cast<int>(t);
    std::sort(half.begin(), half.end());
    for (size_t k = 0; k + 1 < half.size(); k += 2) {  // a closed 2-manifold: every edge exactly twice
      nb[half[k][2] / 3][half[k][2] % 3] = half[k + 1][2] / 3;
      nb[half[k + 1][2] / 3][half[k + 1][2] % 3] = half[k][2] / 3;
    }
  }

  static constexpr double kFar = std::numeric_limits<double>::infinity();
  double facing(int t, const glm::dvec3& u) const { return glm::dot(unit[t], u); }

  // How far the ray from point x along direction u runs inside triangle t's plane (infinity when it does not
  // meet the plane ahead: the plane faces away from u, or nearly: within 1e-3 of a right angle).
  double exit(int t, const glm::dvec3& x, const glm::dvec3& u) const {
    const double along = glm::dot(unit[t], u);
    return along > 1e-3 ? glm::dot(unit[t], p[tri[t][0]] - x) / along : kFar;
  }

  // The triangle nearest to t in steps across edges that faces u (exit() is finite there), or -1 if none within
  // 4096 triangles (breadth first).
  int nearest_facing(int t, const glm::dvec3& u) const {
    std::vector<int> queue{t};
    std::unordered_set<int> seen{t};
    for (size_t k = 0; k < queue.size() && k < 4096; ++k) {
      if (facing(queue[k], u) > 1e-3) return queue[k];
      for (int w : nb[queue[k]])
        if (seen.insert(w).second) queue.push_back(w);
    }
    return -1;
  }

  // Where the ray from x along u leaves the hull: the nearest plane it meets, found by a walk from the triangle at
  // `corner` that is best, stepping to a neighbour that is better while there is one. The walk ends at a local
  // minimum: an upper bound of the distance, exact when the walk reaches the facet the ray leaves by. Capped,
  // since it only has to be good for meshes near their hull, where the walk is a few steps. When no triangle at
  // the corner faces u (the nearest corner of a vertex on a cylinder's top cap may be on the bottom ring, found
  // down a side edge), the walk starts from the nearest one that does: a climb towards u would stop in the
  // side's band of triangles, whose normals' tilt towards u is float noise.
  double walk(int corner, const glm::dvec3& x, const glm::dvec3& u) const {
    int t = at_corner[corner];
    double d = exit(t, x, u);
    for (int k = star_start[corner]; k < star_start[corner + 1]; ++k)
      if (const double dk = exit(star[k], x, u); dk < d) d = dk, t = star[k];
    if (!(d < kFar)) t = nearest_facing(t, u), d = t < 0 ? kFar : exit(t, x, u);
    if (t < 0) return kFar;
    for (int step = 0; step < 4096; ++step) {
      int next = -1;
      for (int w : nb[t])
        if (const double dw = exit(w, x, u); dw < d) d = dw, next = w;
      if (next < 0) break;
      t = next;
    }
    return d;
  }
};

// The hull's triangles merged into its faces: neighbours exactly coplanar on the grid g join one face (the
// orientation is exact on the grid's integers); each face's boundary runs counter-clockwise without the points
// that lie on an edge of the hull, which are points of only two faces. A convex polytope's faces are convex
// polygons, so each face's boundary is one cycle, and every point of it starts one boundary edge of the face.
// corner[v]: v is a vertex of three faces or more, a corner of the hull. O(T log T) for T triangles.
struct HullFaces {
  std::vector<int> offset{0}, index;
  std::vector<char> corner;
};

HullFaces merge_faces(const std::vector<glm::dvec3>& g, const HullMesh& hull) {
  const auto& tri = hull.tri;
  const int n = static_cast<int>(tri.size());
  std::vector<int> region(n, -1), stack;
  int regions = 0;
  for (int t0 = 0; t0 < n; ++t0) {
    if (region[t0] >= 0) continue;
    const auto& v0 = tri[t0];
    region[t0] = regions, stack.assign(1, t0);
    while (!stack.empty()) {
      const int t = stack.back();
      stack.pop_back();
      for (int u : hull.nb[t]) {
        if (region[u] >= 0) continue;
        bool coplanar = true;
        for (int w : tri[u]) coplanar = coplanar && orient3d(g[v0[0]], g[v0[1]], g[v0[2]], g[w]) == 0;
        if (coplanar) region[u] = regions, stack.push_back(u);
      }
    }
    ++regions;
  }
  std::vector<std::array<int, 3>> edge;  // (face, from, to) of the faces' boundary edges
  HullFaces out;
  out.corner.assign(g.size(), 0);
  std::vector<int> faces_at(g.size(), 0);
  for (int t = 0; t < n; ++t)
    for (int e = 0; e < 3; ++e)
      if (region[hull.nb[t][e]] != region[t])
        edge.push_back({region[t], tri[t][e], tri[t][(e + 1) % 3]}), ++faces_at[tri[t][e]];
  for (size_t v = 0; v < g.size(); ++v) out.corner[v] = faces_at[v] >= 3;
  std::sort(edge.begin(), edge.end());
  for (size_t first = 0; first < edge.size();) {
    const int f = edge[first][0];
    size_t last = first;
    while (last < edge.size() && edge[last][0] == f) ++last;
    size_t k = first;
    for (size_t step = first; step < last; ++step) {  // one cycle through the face's boundary edges
      if (out.corner[edge[k][1]]) out.index.push_back(edge[k][1]);
      const std::array<int, 3> key{f, edge[k][2], -1};
      k = std::lower_bound(edge.begin() + first, edge.begin() + last, key) - edge.begin();
    }
    out.offset.push_back(static_cast<int>(out.index.size()));
    first = last;
  }
  return out;
}

}  // namespace

NearHull near_convex_hull(const std::vector<glm::dvec3>& p, const std::vector<int>& offset,
                          const std::vector<int>& index, double volume, double bound, const SnapGrid& grid) {
  NearHull out;
  std::vector<glm::dvec3> g(p.size());
  for (size_t v = 0; v < p.size(); ++v) g[v] = to_dvec(snap_point(p[v], grid));  // integers below 2^26: exact
  std::vector<std::array<int, 3>> tri = convex_hull(g);
  if (tri.empty()) return out;
  const HullMesh hull(p, tri);  // the depths below are measured in the original coordinates
  HullFaces faces = merge_faces(g, hull);
  const std::vector<char>& corner = faces.corner;
  for (size_t v = 0; v < p.size(); ++v) out.dropped += !corner[v];
  std::vector<int> start, to;
  vertex_neighbours(p.size(), offset, index, start, to);
  out.nearest = nearest_corner(corner, start, to);
  // Every vertex that is not a corner, seen from each of its faces: how far it lies inside the hull along the
  // face's normal. A dent in a side of a cylinder next to its cap is on the cap's plane, at distance 0 from the
  // hull; along the side's normal it is as deep as the dent.
  for (size_t f = 0; f + 1 < offset.size(); ++f) {
    const int* v = index.data() + offset[f];
    const int n = offset[f + 1] - offset[f];
    glm::dvec3 normal(0.0);  // Newell's
    for (int k = 0; k < n; ++k) normal += glm::cross(p[v[k]] - p[v[0]], p[v[(k + 1) % n]] - p[v[0]]);
    if (!(glm::length(normal) > 0)) return {};
    normal = glm::normalize(normal);
    for (int k = 0; k < n; ++k) {
      if (corner[v[k]]) continue;
      if (out.nearest[v[k]] < 0) return {};  // a part with no hull corner: not one near-convex solid
      out.deviation = std::max(out.deviation, hull.walk(out.nearest[v[k]], p[v[k]], normal));
      if (!(out.deviation <= bound)) return {};
    }
  }
  // Faces cutting through the hull between vertices on it (a fold, Schönhardt's prism) take volume: a surface
  // within `bound` of the hull's leaves at most bound · area between them.
  double hull_volume = 0, area = 0;
  for (const auto& t : tri) {
    const glm::dvec3 a = p[t[0]] - p[tri[0][0]], b = p[t[1]] - p[tri[0][0]], c = p[t[2]] - p[tri[0][0]];
    hull_volume += glm::dot(a, glm::cross(b, c)) / 6, area += glm::length(glm::cross(b - a, c - a)) / 2;
  }
  if (!(hull_volume - volume <= bound * area)) return {};
  out.volume = hull_volume;
  out.offset = std::move(faces.offset), out.index = std::move(faces.index);
  for (size_t f = 0; f + 1 < out.offset.size(); ++f) {  // Newell's, on integers: planar, and rounded only once
    glm::dvec3 n(0.0);
    const glm::dvec3& o = g[out.index[out.offset[f]]];
    for (int k = out.offset[f]; k < out.offset[f + 1]; ++k)
      n += glm::cross(g[out.index[k]] - o, g[out.index[k + 1 < out.offset[f + 1] ? k + 1 : out.offset[f]]] - o);
    out.normals.push_back(glm::normalize(n));
  }
  return out;
}

}  // namespace pip::detail
