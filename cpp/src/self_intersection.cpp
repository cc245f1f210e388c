#include "self_intersection.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <sstream>
#include <string>

#include <glm/geometric.hpp>
#include <glm/vec2.hpp>

#include "orient.hpp"
#include "pip/errors.hpp"

namespace pip::detail {
namespace {

struct Triangle {
  std::array<int, 3> v;
  int face;       // the caller's name of its polygon
  int boundary;   // bit k: the edge v[k] -> v[k + 1] is an edge of the polygon (not a diagonal)
};

// ---- exact tests on triangles of points ----

// The projection along which the triangle a b c keeps its area: the axis of the largest component of its normal
// in double, confirmed exactly (a triangle that is not collinear has a non-zero component somewhere).
int projection_axis(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c) {
  const glm::dvec3 n = glm::abs(glm::cross(b - a, c - a));
  std::array<int, 3> axes{0, 1, 2};
  std::sort(axes.begin(), axes.end(), [&](int i, int j) { return n[i] > n[j]; });
  for (int axis : axes)
    if (orient2d(a, b, c, axis) != 0) return axis;
  return -1;  // collinear
}

// Closed segments p q and a b, all four points in one plane, seen along `axis`.
bool segments_meet_2d(const glm::dvec3& p, const glm::dvec3& q, const glm::dvec3& a, const glm::dvec3& b, int axis) {
  const int d1 = orient2d(p, q, a, axis), d2 = orient2d(p, q, b, axis);
  if (d1 * d2 > 0) return false;
  const int d3 = orient2d(a, b, p, axis), d4 = orient2d(a, b, q, axis);
  if (d3 * d4 > 0) return false;
  if (d1 != 0 || d2 != 0) return true;
  // Collinear: along the line, the projected points are ordered lexicographically; the ranges must overlap.
  const int i = (axis + 1) % 3, j = (axis + 2) % 3;
  auto less = [&](const glm::dvec3& x, const glm::dvec3& y) { return x[i] < y[i] || (x[i] == y[i] && x[j] < y[j]); };
  const glm::dvec3 lo1 = less(q, p) ? q : p, hi1 = less(q, p) ? p : q;
  const glm::dvec3 lo2 = less(b, a) ? b : a, hi2 = less(b, a) ? a : b;
  return !less(hi1, lo2) && !less(hi2, lo1);
}

// The point p in the closed triangle a b c, all in one plane, seen along `axis` (where a b c is not collinear).
bool in_triangle_2d(const glm::dvec3& p, const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c, int axis) {
  const int d1 = orient2d(a, b, p, axis), d2 = orient2d(b, c, p, axis), d3 = orient2d(c, a, p, axis);
  return (d1 >= 0 && d2 >= 0 && d3 >= 0) || (d1 <= 0 && d2 <= 0 && d3 <= 0);
}

struct Corners {
  const glm::dvec3 *a, *b, *c;
};

// The closed segment p q meets the closed triangle t.
bool segment_meets_triangle(const glm::dvec3& p, const glm::dvec3& q, const Corners& t) {
  const glm::dvec3 &a = *t.a, &b = *t.b, &c = *t.c;
  if (strictly_one_side(a, b, c, {&p, &q})) return false;
  if (orient3d(a, b, c, p) == 0 && orient3d(a, b, c, q) == 0) {
    const int axis = projection_axis(a, b, c);
    return in_triangle_2d(p, a, b, c, axis) || segments_meet_2d(p, q, a, b, axis) ||
           segments_meet_2d(p, q, b, c, axis) || segments_meet_2d(p, q, c, a, axis);
  }
  // The segment reaches the plane at one point; the line p q passes through the closed triangle when it turns
  // the same way (or not at all) about its three edges.
  const int s1 = orient3d(p, q, a, b), s2 = orient3d(p, q, b, c), s3 = orient3d(p, q, c, a);
  return (s1 >= 0 && s2 >= 0 && s3 >= 0) || (s1 <= 0 && s2 <= 0 && s3 <= 0);
}

// Closed triangles t and u with no corner in common meet. Their intersection, when not empty, is convex and
// has a point on the boundary of one of them, so some edge of one meets the other.
bool triangles_meet(const Corners& t, const Corners& u) {
  if (either_one_side(*t.a, *t.b, *t.c, {u.a, u.b, u.c}, *u.a, *u.b, *u.c, {t.a, t.b, t.c})) return false;
  return segment_meets_triangle(*t.a, *t.b, u) || segment_meets_triangle(*t.b, *t.c, u) ||
         segment_meets_triangle(*t.c, *t.a, u) || segment_meets_triangle(*u.a, *u.b, t) ||
         segment_meets_triangle(*u.b, *u.c, t) || segment_meets_triangle(*u.c, *u.a, t);
}

// With x in the plane of the triangle a d e: the edge from a towards x starts inside it (x - a lies in the closed
// cone of d - a and e - a, which is less than a half-plane).
bool leaves_into(const glm::dvec3& a, const glm::dvec3& x, const glm::dvec3& d, const glm::dvec3& e) {
  const int axis = projection_axis(a, d, e), s = orient2d(a, d, e, axis);
  return orient2d(a, d, x, axis) * s >= 0 && orient2d(a, x, e, axis) * s >= 0;
}

// Triangles a b c and a d e sharing only the corner a meet elsewhere. Past a, their intersection (convex, with a
// in it) has a point on the boundary of one of them: on the far edge b c or d e, or on an edge out of a, which
// then runs in the other's plane and into its corner at a.
bool meet_past_corner(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c, const glm::dvec3& d,
                      const glm::dvec3& e) {
  if (either_one_side(a, d, e, {&b, &c}, a, b, c, {&d, &e})) return false;  // they touch at a only
  if (segment_meets_triangle(b, c, {&a, &d, &e}) || segment_meets_triangle(d, e, {&a, &b, &c})) return true;
  return (orient3d(a, d, e, b) == 0 && leaves_into(a, b, d, e)) ||
         (orient3d(a, d, e, c) == 0 && leaves_into(a, c, d, e)) ||
         (orient3d(a, b, c, d) == 0 && leaves_into(a, d, b, c)) ||
         (orient3d(a, b, c, e) == 0 && leaves_into(a, e, b, c));
}

// Triangles a b c and a b d sharing the edge a b overlap beyond it: only when coplanar, with c and d on one side.
// The sides are compared first, seen along an axis where a b c keeps its area: on opposite sides there (the
// usual neighbours, coplanar or not) they cannot overlap, and d on the line a b there is off the plane (the
// triangle a b d has an area), which leaves the exact coplanarity test to the folded pairs.
bool overlap_past_edge(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c, const glm::dvec3& d) {
  const int axis = projection_axis(a, b, c);
  return orient2d(a, b, c, axis) * orient2d(a, b, d, axis) > 0 && orient3d(a, b, c, d) == 0;
}

// Whether the edge of t from corner i to corner j (adjacent) is an edge of its polygon.
bool on_boundary(const Triangle& t, int i, int j) {
  const int k = (j == (i + 1) % 3) ? i : j;  // the edge v[k] -> v[k + 1]
  return (t.boundary >> k) & 1;
}

// The narrow phase: the triangles t and u of different faces meet other than along what their faces share.
bool intersect(const std::vector<glm::dvec3>& p, const Triangle& t, const Triangle& u) {
  int ti[3], ui[3], shared = 0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      if (t.v[i] == u.v[j]) ti[shared] = i, ui[shared] = j, ++shared;
  const auto P = [&](const Triangle& x, int i) -> const glm::dvec3& { return p[x.v[i]]; };
  if (shared == 0) return triangles_meet({&P(t, 0), &P(t, 1), &P(t, 2)}, {&P(u, 0), &P(u, 1), &P(u, 2)});
  if (shared == 1) {
    const int i = ti[0], j = ui[0];
    return meet_past_corner(P(t, i), P(t, (i + 1) % 3), P(t, (i + 2) % 3), P(u, (j + 1) % 3), P(u, (j + 2) % 3));
  }
  if (shared == 2) {
    const int tc = 3 - ti[0] - ti[1], uc = 3 - ui[0] - ui[1];  // the corners that are not shared
    if (overlap_past_edge(P(t, ti[0]), P(t, ti[1]), P(t, tc), P(u, uc))) return true;
    // They meet along the edge: allowed when it is an edge of both faces, not a diagonal of either.
    return !(on_boundary(t, ti[0], ti[1]) && on_boundary(u, ui[0], ui[1]));
  }
  return true;  // one triangle in two faces
}

// ---- triangulation ----

// A strictly convex polygon (in projection) in a balanced triangulation: every other corner is clipped, then
// every other of those left, ..., so that the triangles of a long cap are small near its rim. O(n).
void balanced_triangles(std::vector<int> left, std::vector<std::array<int, 3>>& out) {
  while (left.size() > 3) {
    std::vector<int> next;
    size_t i = 0;
    for (; i + 2 < left.size(); i += 2) out.push_back({left[i], left[i + 1], left[i + 2]}), next.push_back(left[i]);
    next.insert(next.end(), left.begin() + i, left.end());
    left.swap(next);
  }
  out.push_back({left[0], left[1], left[2]});
}

// Whether the polygon's corners q[0..n) turn strictly the same way (`turn`) and its projection winds once: with
// every turn to one side the direction rotates one way, and the projected y rises and falls once per turn.
bool strictly_convex(const std::vector<const glm::dvec3*>& q, int axis, int turn) {
  const int n = static_cast<int>(q.size()), j = (axis + 2) % 3;
  int changes = 0, last = 0;
  for (int k = 0; k < n; ++k) {
    if (orient2d(*q[(k + n - 1) % n], *q[k], *q[(k + 1) % n], axis) != turn) return false;
    const double dy = (*q[(k + 1) % n])[j] - (*q[k])[j];
    const int s = (dy > 0) - (dy < 0);
    if (s != 0 && s != last) changes += last != 0, last = s;
  }
  return changes <= 2;
}

// The corners of q that are not strictly convex, bucketed by their projected coordinates (those other than
// `axis`) in a uniform grid of about one corner per cell: an ear's triangle is only tested against the corners
// in the cells its bounding box covers, which hold every corner inside it (floor of a monotone division is
// monotone, so a point within the box falls in a cell within the box's cells).
class ReflexGrid {
 public:
  ReflexGrid(const std::vector<const glm::dvec3*>& q, const std::vector<int>& corners, int axis)
      : q_(q), i_((axis + 1) % 3), j_((axis + 2) % 3) {
    lo_ = hi_ = glm::dvec2(0.0);
    for (size_t k = 0; k < corners.size(); ++k) {
      const glm::dvec2 p = at(corners[k]);
      lo_ = k ? glm::min(lo_, p) : p, hi_ = k ? glm::max(hi_, p) : p;
    }
    side_ = std::max(1, static_cast<int>(std::sqrt(static_cast<double>(corners.size()))));
    const glm::dvec2 span = hi_ - lo_;
    cell_ = glm::dvec2(span.x > 0 ? span.x / side_ : 1.0, span.y > 0 ? span.y / side_ : 1.0);
    start_.assign(static_cast<size_t>(side_) * side_ + 1, 0);
    for (int c : corners) ++start_[cell_of(at(c)) + 1];
    std::partial_sum(start_.begin(), start_.end(), start_.begin());
    items_.resize(corners.size());
    std::vector<int> fill(start_.begin(), start_.end() - 1);
    for (int c : corners) items_[fill[cell_of(at(c))]++] = c;
  }

  /// Calls visit(corner) for every bucketed corner whose cell meets the box of a, b, c, until visit returns true;
  /// returns whether one did.
  template <class Visit>
  bool any_near(int a, int b, int c, Visit&& visit) const {
    const glm::dvec2 pa = at(a), pb = at(b), pc = at(c);
    const glm::dvec2 lo = glm::max(glm::min(pa, glm::min(pb, pc)), lo_);
    const glm::dvec2 hi = glm::min(glm::max(pa, glm::max(pb, pc)), hi_);
    if (lo.x > hi.x || lo.y > hi.y) return false;
    const int x0 = axis_cell(lo.x, 0), x1 = axis_cell(hi.x, 0), y0 = axis_cell(lo.y, 1), y1 = axis_cell(hi.y, 1);
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x)
        for (int k = start_[y * side_ + x]; k < start_[y * side_ + x + 1]; ++k)
          if (visit(items_[k])) return true;
    return false;
  }

 private:
  glm::dvec2 at(int k) const { return {(*q_[k])[i_], (*q_[k])[j_]}; }
  int axis_cell(double x, int d) const {
    return std::clamp(static_cast<int>(std::floor((x - lo_[d]) / cell_[d])), 0, side_ - 1);
  }
  int cell_of(const glm::dvec2& p) const { return axis_cell(p.y, 1) * side_ + axis_cell(p.x, 0); }

  const std::vector<const glm::dvec3*>& q_;
  int i_, j_, side_ = 1;
  glm::dvec2 lo_, hi_, cell_;
  std::vector<int> start_, items_;
};

// Ear clipping of the polygon q[0..n) seen along `axis` (its corners turning `turn` where convex), in out. An
// ear's triangle is tested only against corners that are not strictly convex: in a simple polygon, if the closed
// triangle a b c holds any other corner, the one nearest b (sweeping a line parallel to a c from b) has the
// polygon's inside on b's side and both its edges on the other, so it is not strictly convex. A corner never turns
// from convex to reflex as ears are clipped, so the grid of the corners that were not convex at the start holds
// every candidate. The walk goes on past each ear instead of back to the start, so a long near-convex cap (float32
// rounding makes a 24,000-gon's rim wobble) is clipped in rounds of small triangles like balanced_triangles, each
// with a small box: about O(n log n), where testing every corner for every ear was O(n²). A walk once around
// without an ear (a projection that is not simple) ends with a fan of what is left.
//: Of the coordinates' magnitude: how far off the line through its neighbours a polygon's corner may lie and
//: count as straight in clip_ears (float32 rounds by up to 6e-8 of it).
constexpr double kStraight = 4e-7;

void clip_ears(const std::vector<const glm::dvec3*>& q, int axis, int turn, std::vector<std::array<int, 3>>& out) {
  const int n = static_cast<int>(q.size());
  std::vector<int> prev(n), next(n), reflex;
  for (int k = 0; k < n; ++k) prev[k] = (k + n - 1) % n, next[k] = (k + 1) % n;
  // A corner on a straight run (within kStraight of the coordinates' magnitude of the line through its
  // neighbours: float32 rounding of collinear points) is an ear tip only when a walk once around finds no other
  // (`lenient`; a dense polygon, a 24,000-gon's rim, is straight everywhere by that measure): its ear is a sliver
  // that the face on the run's other side may clip too (the same three corners, which read as one triangle in two
  // faces), so it is clipped from a corner off the run instead. The grid holds the straight corners too.
  bool lenient = false;
  auto convex = [&](int b) {
    const glm::dvec3 &a = *q[prev[b]], &x = *q[b], &c = *q[next[b]];
    if (orient2d(a, x, c, axis) != turn) return false;
    if (lenient) return true;
    const glm::dvec3 m = glm::max(glm::abs(a), glm::max(glm::abs(x), glm::abs(c)));
    return glm::length(glm::cross(x - a, c - a)) > kStraight * std::max({m.x, m.y, m.z}) * glm::length(c - a);
  };
  for (int k = 0; k < n; ++k)
    if (!convex(k)) reflex.push_back(k);
  const ReflexGrid grid(q, reflex, axis);
  std::vector<char> gone(n, 0);
  auto blocks = [&](int x, int a, int b, int c) {  // as polyhedron.cpp's ear_clip: corners at a, b, c do not block
    if (gone[x] || x == a || x == b || x == c || *q[x] == *q[a] || *q[x] == *q[b] || *q[x] == *q[c]) return false;
    return orient2d(*q[a], *q[b], *q[x], axis) * turn >= 0 && orient2d(*q[b], *q[c], *q[x], axis) * turn >= 0 &&
           orient2d(*q[c], *q[a], *q[x], axis) * turn >= 0;
  };
  int left = n, b = 1 % n, misses = 0;
  while (left > 3 && misses < left) {
    const int a = prev[b], c = next[b];
    if (convex(b) && !grid.any_near(a, b, c, [&](int x) { return blocks(x, a, b, c); })) {
      out.push_back({a, b, c});
      gone[b] = 1, next[a] = c, prev[c] = a, --left, misses = 0;
      b = next[c];  // past the ear: the next round's triangles are built on what this one leaves
    } else {
      b = c, ++misses;
      if (misses == left && !lenient) lenient = true, misses = 0;
    }
  }
  const int first = b;
  for (int k = next[first]; next[k] != first; k = next[k]) out.push_back({first, k, next[k]});
}

// Triangles (corner positions in the polygon) of the polygon q[0..n), n > 3, seen along its Newell normal, in out.
void triangulate(const std::vector<const glm::dvec3*>& q, std::vector<std::array<int, 3>>& out) {
  const int n = static_cast<int>(q.size());
  glm::dvec3 normal(0.0);
  for (int k = 0; k < n; ++k) normal += glm::cross(*q[k] - *q[0], *q[(k + 1) % n] - *q[0]);
  const glm::dvec3 size = glm::abs(normal);
  const int axis = size.x >= size.y && size.x >= size.z ? 0 : size.y >= size.z ? 1 : 2;
  const int turn = normal[axis] >= 0 ? 1 : -1;
  out.clear();
  if (strictly_convex(q, axis, turn)) {
    if (n == 4) {  // the usual polygon, without allocating
      out.push_back({0, 1, 2}), out.push_back({0, 2, 3});
      return;
    }
    std::vector<int> left(n);
    std::iota(left.begin(), left.end(), 0);
    balanced_triangles(std::move(left), out);
    return;
  }
  clip_ears(q, axis, turn, out);
}

// The triangles of every polygon, in mesh vertex indices, those of zero area left out.
std::vector<Triangle> triangles_of(const PolygonMesh& mesh) {
  std::vector<Triangle> out;
  out.reserve(mesh.index.size());
  std::vector<int> loop;
  std::vector<const glm::dvec3*> q;
  std::vector<std::array<int, 3>> corners;
  for (size_t f = 0; f + 1 < mesh.offset.size(); ++f) {
    loop.clear();
    for (int k = mesh.offset[f]; k < mesh.offset[f + 1]; ++k)
      if (loop.empty() || mesh.index[k] != loop.back()) loop.push_back(mesh.index[k]);
    while (loop.size() > 1 && loop.back() == loop.front()) loop.pop_back();
    const int n = static_cast<int>(loop.size());
    if (n < 3) continue;
    auto add = [&](int i, int j, int k) {
      const glm::dvec3 &a = mesh.points[loop[i]], &b = mesh.points[loop[j]], &c = mesh.points[loop[k]];
      if (projection_axis(a, b, c) < 0) return;  // zero area
      auto edge = [n](int x, int y) { return (y - x + n) % n == 1 || (x - y + n) % n == 1; };
      const int boundary = edge(i, j) | edge(j, k) << 1 | edge(k, i) << 2;
      out.push_back({{loop[i], loop[j], loop[k]}, mesh.face[f], boundary});
    };
    if (n == 3) {
      add(0, 1, 2);
      continue;
    }
    q.clear();
    for (int v : loop) q.push_back(&mesh.points[v]);
    triangulate(q, corners);
    for (const auto& t : corners) add(t[0], t[1], t[2]);
  }
  return out;
}

// ---- broad phase ----

// A box in float, rounded outward: it holds the double box, so overlapping double boxes overlap in float too
// (the broad phase may only add candidates), at half the memory, which the first touch of pages dominates.
struct Box {
  glm::vec3 lo, hi;
  static float down(double x) {
    const float f = static_cast<float>(x);
    return f <= x ? f : std::nextafter(f, -INFINITY);
  }
  static float up(double x) {
    const float f = static_cast<float>(x);
    return f >= x ? f : std::nextafter(f, INFINITY);
  }
  static Box of(const glm::dvec3& lo, const glm::dvec3& hi) {
    return {{down(lo.x), down(lo.y), down(lo.z)}, {up(hi.x), up(hi.y), up(hi.z)}};
  }
  bool overlaps(const Box& b) const {
    return lo.x <= b.hi.x && b.lo.x <= hi.x && lo.y <= b.hi.y && b.lo.y <= hi.y && lo.z <= b.hi.z && b.lo.z <= hi.z;
  }
};

// A bounding-box hierarchy over the triangles in Morton order; nodes are stored in depth-first order (a node's
// left child follows it), leaves hold up to kLeaf triangles.
// Long thin triangles (the sides of a 24,000-segment cylinder) and wide ones (its cap) sit at their own
// levels, so neither makes the others compare with everything, as a sweep or a uniform grid would.
class BoxTree {
 public:
  BoxTree(const std::vector<glm::dvec3>& p, const std::vector<Triangle>& tris) : order_(tris.size()) {
    auto lo_of = [&](const Triangle& t) { return glm::min(p[t.v[0]], glm::min(p[t.v[1]], p[t.v[2]])); };
    auto hi_of = [&](const Triangle& t) { return glm::max(p[t.v[0]], glm::max(p[t.v[1]], p[t.v[2]])); };
    glm::dvec3 lo(INFINITY), hi(-INFINITY);
    for (const Triangle& t : tris) lo = glm::min(lo, lo_of(t)), hi = glm::max(hi, hi_of(t));
    // The triangles in Morton order of their box centres (21 bits per axis): one sort, and every contiguous
    // range is a compact cluster, so the tree is the ranges' halving.
    std::vector<std::pair<std::uint64_t, int>> keyed(tris.size());
    const glm::dvec3 scale = glm::dvec3(2097151.0) / glm::max(hi - lo, glm::dvec3(1e-300));
    for (size_t i = 0; i < tris.size(); ++i) {
      const glm::dvec3 q = glm::clamp((0.5 * (lo_of(tris[i]) + hi_of(tris[i])) - lo) * scale, 0.0, 2097151.0);
      keyed[i] = {interleave(static_cast<std::uint32_t>(q.x)) | interleave(static_cast<std::uint32_t>(q.y)) << 1 |
                      interleave(static_cast<std::uint32_t>(q.z)) << 2,
                  static_cast<int>(i)};
    }
    std::sort(keyed.begin(), keyed.end());
    box_.resize(tris.size());  // box_[k] is the box of triangle order_[k]: the leaves read it in sequence
    for (size_t k = 0; k < tris.size(); ++k) {
      order_[k] = keyed[k].second;
      box_[k] = Box::of(lo_of(tris[order_[k]]), hi_of(tris[order_[k]]));
    }
    nodes_.reserve(2 * tris.size() / kLeaf + 2);
    if (!tris.empty()) build(0, static_cast<int>(tris.size()));
  }

  // Calls visit(i, j) once for every pair of triangles whose closed boxes overlap.
  template <class Visit>
  void self_pairs(Visit&& visit) const {
    if (!nodes_.empty()) within(0, visit);
  }

 private:
  static constexpr int kLeaf = 8;
  struct Node {
    Box box;
    int first, last;  // triangles order_[first, last)
    int right;        // the right child's index; -1 for a leaf (the left child is the next node)
  };

  // The 21 low bits of x spread to every third bit.
  static std::uint64_t interleave(std::uint32_t x) {
    std::uint64_t v = x & 0x1fffff;
    v = (v | v << 32) & 0x1f00000000ffffull, v = (v | v << 16) & 0x1f0000ff0000ffull;
    v = (v | v << 8) & 0x100f00f00f00f00full, v = (v | v << 4) & 0x10c30c30c30c30c3ull;
    return (v | v << 2) & 0x1249249249249249ull;
  }

  // The node over order_[first, last) and its subtree; boxes bottom-up. O(last - first).
  int build(int first, int last) {
    const int id = static_cast<int>(nodes_.size());
    nodes_.push_back({{}, first, last, -1});
    Box b{glm::vec3(INFINITY), glm::vec3(-INFINITY)};
    if (last - first <= kLeaf) {
      for (int k = first; k < last; ++k) b.lo = glm::min(b.lo, box_[k].lo), b.hi = glm::max(b.hi, box_[k].hi);
    } else {
      const int mid = (first + last) / 2;
      build(first, mid);
      const int right = build(mid, last);
      nodes_[id].right = right;
      const Box &l = nodes_[id + 1].box, &r = nodes_[right].box;
      b = {glm::min(l.lo, r.lo), glm::max(l.hi, r.hi)};
    }
    nodes_[id].box = b;
    return id;
  }

  template <class Visit>
  void within(int n, Visit& visit) const {
    const Node& node = nodes_[n];
    if (node.right < 0) {
      for (int k = node.first; k < node.last; ++k)
        for (int m = k + 1; m < node.last; ++m)
          if (box_[k].overlaps(box_[m])) visit(order_[k], order_[m]);
      return;
    }
    within(n + 1, visit), within(node.right, visit), across(n + 1, node.right, visit);
  }

  template <class Visit>
  void across(int a, int b, Visit& visit) const {
    const Node &na = nodes_[a], &nb = nodes_[b];
    if (!na.box.overlaps(nb.box)) return;
    if (na.right < 0 && nb.right < 0) {
      for (int k = na.first; k < na.last; ++k) {
        if (!box_[k].overlaps(nb.box)) continue;
        for (int m = nb.first; m < nb.last; ++m)
          if (box_[k].overlaps(box_[m])) visit(order_[k], order_[m]);
      }
      return;
    }
    // Descend the larger node (by triangle count), or the one that is not a leaf.
    if (nb.right < 0 || (na.right >= 0 && na.last - na.first >= nb.last - nb.first)) {
      across(a + 1, b, visit), across(na.right, b, visit);
    } else {
      across(a, b + 1, visit), across(a, nb.right, visit);
    }
  }

  std::vector<Box> box_;
  std::vector<int> order_;
  std::vector<Node> nodes_;
};

}  // namespace

std::vector<std::array<int, 2>> self_intersections(const PolygonMesh& mesh) {
  const std::vector<Triangle> tris = triangles_of(mesh);
  std::vector<std::array<int, 2>> pairs;
  BoxTree(mesh.points, tris).self_pairs([&](int i, int j) {
    if (tris[i].face == tris[j].face) return;
    const int f = std::min(tris[i].face, tris[j].face), g = std::max(tris[i].face, tris[j].face);
    if (!pairs.empty() && pairs.back() == std::array<int, 2>{f, g}) return;  // a neighbour of the last pair
    if (intersect(mesh.points, tris[i], tris[j])) pairs.push_back({f, g});
  });
  std::sort(pairs.begin(), pairs.end());
  pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
  return pairs;
}

std::vector<MeshTriangle> polygon_triangles(const PolygonMesh& mesh) {
  std::vector<MeshTriangle> out;
  for (const Triangle& t : triangles_of(mesh)) out.push_back({t.v, t.face});
  return out;
}

std::vector<MeshTriangle> overlapping_triangles(const PolygonMesh& mesh, std::vector<std::array<int, 2>>& pairs) {
  const std::vector<Triangle> tris = triangles_of(mesh);
  pairs.clear();
  BoxTree(mesh.points, tris).self_pairs([&](int i, int j) {
    if (tris[i].face != tris[j].face) pairs.push_back({std::min(i, j), std::max(i, j)});
  });
  std::vector<MeshTriangle> out;
  out.reserve(tris.size());
  for (const Triangle& t : tris) out.push_back({t.v, t.face});
  return out;
}

void check_self_intersection(const PolygonMesh& mesh) {
  const std::vector<std::array<int, 2>> pairs = self_intersections(mesh);
  if (pairs.empty()) return;
  std::ostringstream s;
  s << "the polyhedron intersects itself: ";
  if (pairs.size() == 1) s << "1 pair of faces crosses, faces " << pairs[0][0] << " and " << pairs[0][1];
  else s << pairs.size() << " pairs of faces cross, e.g. faces " << pairs[0][0] << " and " << pairs[0][1];
  std::vector<int> faces;
  for (const auto& p : pairs) faces.insert(faces.end(), {p[0], p[1]});
  std::sort(faces.begin(), faces.end());
  faces.erase(std::unique(faces.begin(), faces.end()), faces.end());
  throw GeometryError(GeometryProblem::kSelfIntersecting, s.str(), {}, faces);
}

}  // namespace pip::detail
