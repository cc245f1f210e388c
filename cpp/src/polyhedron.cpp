// Validation and conditioning of input polyhedra.
//
// The pipeline runs on plain index arrays and only hands the final polygons to OpenMesh, because OpenMesh's
// add_face() rejects bad input silently (an invalid handle) where the user needs to know what is wrong and
// where: check_arrays -> weld -> check_topology -> check_volume -> merge_coplanar -> dissolve_straight
// -> compact -> OpenMesh.
//
// Polygons live in one flat array (no allocation per face), and every corner doubles as the half-edge that
// leaves it, so that edge matching is a linear-time sort and adjacency afterwards is plain array indexing:
// hash maps and per-face vectors used to dominate the cost on large meshes.
#include "pip/polyhedron.hpp"
#include "pip/self_intersection.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>
#include <stdexcept>
#include <unordered_map>
#include <unordered_set>

#include <glm/geometric.hpp>
#include <glm/vec2.hpp>

#include "grid.hpp"
#include "mesh.hpp"
#include "plane.hpp"
#include "self_intersection.hpp"

namespace pip {
namespace {

// Polygons as compressed rows: face f is index[offset[f]] .. index[offset[f + 1] - 1].
struct Polygons {
  std::vector<int> offset{0};
  std::vector<int> index;

  int size() const { return static_cast<int>(offset.size()) - 1; }
  bool empty() const { return size() == 0; }
  int count(int f) const { return offset[f + 1] - offset[f]; }
  const int* begin(int f) const { return index.data() + offset[f]; }
  const int* end(int f) const { return index.data() + offset[f + 1]; }
  // Faces are built in place at the end of `index`: push the corners, then close (or drop) the face.
  void close_face() { offset.push_back(static_cast<int>(index.size())); }
  void drop_open_face() { index.resize(offset.back()); }
  void append(const int* first, const int* last) { index.insert(index.end(), first, last), close_face(); }
};

// Half-edge h is corner h of `polygons`: the edge from index[h] to the next corner of the same face.
struct HalfEdges {
  const Polygons& polygons;
  std::vector<int> face;  // h -> the face it belongs to
  std::vector<int> twin;  // h -> the half-edge running the other way along the same edge (closed meshes)

  int next(int h) const { return h + 1 < polygons.offset[face[h] + 1] ? h + 1 : polygons.offset[face[h]]; }
  int from(int h) const { return polygons.index[h]; }
  int to(int h) const { return polygons.index[next(h)]; }
};

std::uint64_t edge_key(int u, int v) {
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(u)) << 32) | static_cast<std::uint32_t>(v);
}

[[noreturn]] void fail(GeometryProblem problem, const std::string& message) {
  throw GeometryError(problem, message);
}

struct UnionFind {
  explicit UnionFind(int n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int find(int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  }
  // The smaller root wins, so a set's root is always its smallest member, whatever the order of unions.
  void unite(int a, int b) {
    a = find(a), b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
  std::vector<int> parent;
};

// Newell's method: exact for planar polygons, the least-squares plane normal otherwise; length = 2·area.
glm::dvec3 newell(const std::vector<glm::dvec3>& p, const int* loop, int n) {
  glm::dvec3 sum(0.0);
  const glm::dvec3 o = p[loop[0]];  // relative coordinates keep the sum accurate far from the origin
  for (int i = 0; i < n; ++i) {
    const glm::dvec3 a = p[loop[i]] - o, b = p[loop[(i + 1) % n]] - o;
    sum += glm::cross(a, b);
  }
  return sum;
}

// Some corner of the polygon lies off its Newell plane by more than sin_tol times the polygon's size.
bool bent(const std::vector<glm::dvec3>& p, const int* v, int n, double sin_tol) {
  const glm::dvec3 normal = newell(p, v, n);
  const double area2 = glm::length(normal);
  if (area2 == 0) return false;
  const glm::dvec3 unit = normal / area2;
  double size = 0, off = 0;
  for (int k = 0; k < n; ++k) {
    size = std::max(size, glm::distance(p[v[k]], p[v[0]]));
    off = std::max(off, std::abs(glm::dot(p[v[k]] - p[v[0]], unit)));
  }
  return off > sin_tol * size;
}

std::vector<glm::dvec3> read_points(const std::vector<double>& xyz) {
  if (xyz.empty() || xyz.size() % 3 != 0) fail(GeometryProblem::kEmpty, "the polyhedron has no vertices");
  std::vector<glm::dvec3> p(xyz.size() / 3);
  for (size_t i = 0; i < p.size(); ++i) {
    p[i] = {xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]};
    if (!std::isfinite(p[i].x) || !std::isfinite(p[i].y) || !std::isfinite(p[i].z)) {
      std::ostringstream s;
      s << "vertex " << i << " has a NaN or infinite coordinate";
      fail(GeometryProblem::kNonFinite, s.str());
    }
  }
  return p;
}

void check_faces(const std::vector<int>& sizes, const std::vector<int>& indices, int n_vertices) {
  if (sizes.empty()) fail(GeometryProblem::kEmpty, "the polyhedron has no faces");
  size_t at = 0;
  for (size_t f = 0; f < sizes.size(); ++f) {
    if (sizes[f] < 0 || at + sizes[f] > indices.size()) fail(GeometryProblem::kIndexOutOfRange, "face sizes do not match the index array");
    for (int k = 0; k < sizes[f]; ++k) {
      const int v = indices[at++];
      if (v < 0 || v >= n_vertices) {
        std::ostringstream s;
        s << "face " << f << " refers to vertex " << v << ", out of range for " << n_vertices << " vertices";
        fail(GeometryProblem::kIndexOutOfRange, s.str());
      }
    }
  }
  if (at != indices.size()) fail(GeometryProblem::kIndexOutOfRange, "face sizes do not match the index array");
}

// Removes cyclically repeated indices (a,a) from loop[0..n) in place; returns the new length, or -1 unless at
// least 3 vertices remain, all distinct.
int squeeze(int* loop, int n) {
  int m = 0;
  for (int i = 0; i < n; ++i)
    if (loop[i] != loop[(i + 1) % n]) loop[m++] = loop[i];
  if (m < 3) return -1;
  if (m <= 16) {  // the usual polygon: a quadratic scan beats sorting a copy
    for (int i = 0; i < m; ++i)
      for (int j = i + 1; j < m; ++j)
        if (loop[i] == loop[j]) return -1;
    return m;
  }
  std::vector<int> sorted(loop, loop + m);
  std::sort(sorted.begin(), sorted.end());
  return std::adjacent_find(sorted.begin(), sorted.end()) == sorted.end() ? m : -1;
}

// The squeezed faces are not kept: apply_weld squeezes again after welding, which gives the same loops.
void check_distinct(const std::vector<int>& sizes, const std::vector<int>& indices) {
  std::vector<int> loop;
  size_t at = 0;
  for (size_t f = 0; f < sizes.size(); at += sizes[f++]) {
    loop.assign(indices.begin() + at, indices.begin() + at + sizes[f]);
    if (squeeze(loop.data(), sizes[f]) < 0) {
      std::ostringstream s;
      s << "face " << f << " has fewer than 3 distinct vertices (or repeats a vertex)";
      fail(GeometryProblem::kDegenerateFace, s.str());
    }
  }
}

double bbox_diagonal(const std::vector<glm::dvec3>& p) {
  glm::dvec3 lo(p[0]), hi(p[0]);
  for (const auto& q : p) lo = glm::min(lo, q), hi = glm::max(hi, q);
  return glm::length(hi - lo);
}

// Grid cell key -> the points filed under it, newest first: what std::unordered_multimap's equal_range
// gives (libstdc++ puts a new equal key in front), in one open-addressed table with chains through the
// points instead of one allocation per point.
class CellTable {
 public:
  explicit CellTable(size_t n_points) : older_(n_points, -1) {
    while ((size_t{1} << bits_) < 2 * n_points) ++bits_;  // load factor <= 1/2
    keys_.resize(size_t{1} << bits_), newest_.assign(size_t{1} << bits_, -1);
  }
  int newest(std::uint64_t key) const { return newest_[find(key)]; }
  int older(int point) const { return older_[point]; }
  void insert(std::uint64_t key, int point) {
    const size_t s = find(key);
    keys_[s] = key, older_[point] = newest_[s], newest_[s] = point;
  }

 private:
  // The slot holding `key`, or the empty slot where it would go (linear probing).
  size_t find(std::uint64_t key) const {
    const size_t mask = (size_t{1} << bits_) - 1;
    size_t s = (key * 0x9e3779b97f4a7c15ull) >> (64 - bits_);  // Fibonacci hashing: the product's top bits
    while (newest_[s] >= 0 && keys_[s] != key) s = (s + 1) & mask;
    return s;
  }
  int bits_ = 1;
  std::vector<std::uint64_t> keys_;
  std::vector<int> newest_, older_;
};

// Greedy grid welding: each vertex joins the first earlier representative within `tol`. Returns for every
// input vertex the index of its representative (an input index). Expected O(V).
std::vector<int> weld(const std::vector<glm::dvec3>& p, double tol) {
  std::vector<int> rep(p.size());
  std::iota(rep.begin(), rep.end(), 0);
  if (!(tol > 0.0)) return rep;  // welding off
  CellTable grid(p.size());
  for (size_t i = 0; i < p.size(); ++i) {
    int found = -1;
    detail::for_neighbour_cells(p[i], tol, [&](std::uint64_t key) {
      for (int r = grid.newest(key); r >= 0 && found < 0; r = grid.older(r))
        if (glm::distance(p[r], p[i]) <= tol) found = r;
    });
    if (found >= 0) rep[i] = found;
    else grid.insert(detail::cell_key(p[i], tol, 0, 0, 0), static_cast<int>(i));
  }
  return rep;
}

// Applies the weld and drops the faces it collapsed (slivers thinner than the weld distance); `kept` maps
// each remaining face to its input face.
Polygons apply_weld(const std::vector<int>& sizes, const std::vector<int>& indices, const std::vector<int>& rep,
                    std::vector<int>& kept) {
  Polygons welded;
  welded.offset.reserve(sizes.size() + 1);
  welded.index.reserve(indices.size());
  kept.reserve(sizes.size());
  size_t at = 0;
  for (size_t f = 0; f < sizes.size(); at += sizes[f++]) {
    for (size_t k = at; k < at + sizes[f]; ++k) welded.index.push_back(rep[indices[k]]);
    const int n = squeeze(welded.index.data() + welded.offset.back(), sizes[f]);
    if (n < 0) {
      welded.drop_open_face();
    } else {
      welded.index.resize(welded.offset.back() + n);
      welded.close_face(), kept.push_back(static_cast<int>(f));
    }
  }
  return welded;
}

// Triangles of the polygon v[0..n) seen along its Newell normal, by ear clipping, each corner tried from the
// second on, so that a convex polygon gives the fan from its first corner. A non-convex polygon gets no
// triangle outside it (a fan would give one, turned over, where a corner was pushed across its neighbours'
// chord). Corners on a line are clipped without a triangle when no ear is left, and a polygon whose
// projection is not simple ends as a fan of what is left. O(n³) for n corners; bent long faces are rare.
void ear_clip(const std::vector<glm::dvec3>& p, const int* v, int n, std::vector<int>& out) {
  const glm::dvec3 normal = newell(p, v, n);
  const glm::dvec3 u = glm::normalize(glm::abs(normal.x) < 0.6 * glm::length(normal) ? glm::cross(normal, {1, 0, 0})
                                                                                      : glm::cross(normal, {0, 1, 0}));
  const glm::dvec3 w = glm::normalize(glm::cross(normal, u));
  std::vector<glm::dvec2> q(n);
  for (int k = 0; k < n; ++k) q[k] = {glm::dot(p[v[k]] - p[v[0]], u), glm::dot(p[v[k]] - p[v[0]], w)};
  auto turn = [&](int a, int b, int c) {
    const glm::dvec2 x = q[b] - q[a], y = q[c] - q[b];
    return x.x * y.y - x.y * y.x;
  };
  std::vector<int> left(n);
  for (int k = 0; k < n; ++k) left[k] = k;
  // Not turn > 0: a NaN turn (a polygon with no normal) is tried as an ear too.
  auto convex = [&](int a, int b, int c) { return !(turn(a, b, c) <= 0); };
  auto inside = [&](int j, int a, int b, int c) {  // corners at a, b or c's point do not block the ear
    return q[j] != q[a] && q[j] != q[b] && q[j] != q[c] && turn(a, b, j) >= 0 && turn(b, c, j) >= 0 && turn(c, a, j) >= 0;
  };
  while (left.size() > 3) {
    const int s = static_cast<int>(left.size());
    const int ear = detail::find_ear(left, 1, convex, inside);
    if (ear < 0) break;  // no ear: not simple in projection
    out.insert(out.end(), {v[left[(ear + s - 1) % s]], v[left[ear]], v[left[(ear + 1) % s]]});
    left.erase(left.begin() + ear);
  }
  for (size_t k = 1; k + 1 < left.size(); ++k) out.insert(out.end(), {v[left[0]], v[left[k]], v[left[k + 1]]});
}

// A polygon whose corners stray from its plane by more than `angle` (relative to its size) is not one face:
// it is split into triangles, so that each face has a normal that fits it. A bent quad is split along the
// diagonal that folds outward (the convex fold: a convex solid stays convex) unless that diagonal runs outside
// it (a reflex corner in its plane); a longer bent polygon is clipped into ears (a fan from its first corner
// when it is convex). `kept` follows the faces. O(sum of face sizes) for quads and convex polygons.
Polygons split_bent(const std::vector<glm::dvec3>& p, const Polygons& in, std::vector<int>& kept, double angle) {
  const double sin_tol = std::sin(std::max(angle, 1e-12));
  Polygons out;
  std::vector<int> out_kept;
  out.index.reserve(in.index.size());
  for (int f = 0; f < in.size(); ++f) {
    const int* v = in.begin(f);
    const int n = in.count(f);
    if (n > 3 && bent(p, v, n, sin_tol)) {
      std::vector<int> tris;
      if (n == 4) {
        int a = 0;  // the quad a, a+1, a+2, a+3 folds along a - a+2
        if (glm::dot(glm::cross(p[v[1]] - p[v[0]], p[v[2]] - p[v[0]]), p[v[3]] - p[v[0]]) > 0) a = 1;
        const glm::dvec3 normal = newell(p, v, n);
        auto facing = [&](int i, int j, int k) {  // triangle v[i] v[j] v[k] turns with the quad
          return glm::dot(glm::cross(p[v[j]] - p[v[i]], p[v[k]] - p[v[i]]), normal) > 0;
        };
        if (!facing(a, a + 1, (a + 2) % 4) || !facing(a, (a + 2) % 4, (a + 3) % 4)) a = 1 - a;
        tris = {v[a], v[a + 1], v[(a + 2) % 4], v[a], v[(a + 2) % 4], v[(a + 3) % 4]};
      } else {
        ear_clip(p, v, n, tris);
      }
      for (size_t k = 0; k < tris.size(); k += 3) out.append(&tris[k], &tris[k] + 3), out_kept.push_back(kept[f]);
    } else {
      out.append(v, v + n), out_kept.push_back(kept[f]);
    }
  }
  kept.swap(out_kept);
  return out;
}

// 0 .. n-1 stably sorted by key(i) in [0, n_keys): one pass of a radix sort (counting sort). O(n + n_keys).
template <class Key>
std::vector<int> sort_by(size_t n, size_t n_keys, Key key) {
  std::vector<int> start(n_keys + 1, 0);
  for (size_t i = 0; i < n; ++i) ++start[key(i) + 1];
  std::partial_sum(start.begin(), start.end(), start.begin());
  std::vector<int> out(n);
  for (size_t i = 0; i < n; ++i) out[start[key(i)]++] = static_cast<int>(i);
  return out;
}

// Which face every half-edge belongs to; twins are left to check_edges.
HalfEdges link_corners(const Polygons& faces) {
  HalfEdges he{faces, std::vector<int>(faces.index.size()), {}};
  for (int f = 0; f < faces.size(); ++f)
    std::fill(he.face.begin() + faces.offset[f], he.face.begin() + faces.offset[f + 1], f);
  return he;
}

// The edge problems of a mesh that has some. The counts come from hash maps; the example each message names
// is the first such edge in face order, whatever the maps' order. Only runs when check_edges found a problem.
[[noreturn]] void report_edge_problem(const Polygons& faces) {
  std::unordered_set<std::uint64_t> directed;
  std::unordered_map<std::uint64_t, int> uses;  // undirected edge (min, max) -> number of faces
  size_t same_direction = 0;
  int example_u = -1, example_v = -1;
  for (int f = 0; f < faces.size(); ++f) {
    const int* loop = faces.begin(f);
    const int n = faces.count(f);
    for (int i = 0; i < n; ++i) {
      const int u = loop[i], v = loop[(i + 1) % n];
      if (!directed.insert(edge_key(u, v)).second) {
        ++same_direction;
        example_u = u, example_v = v;
      }
      ++uses[edge_key(std::min(u, v), std::max(u, v))];
    }
  }
  size_t boundary = 0, crowded = 0;
  for (const auto& entry : uses) boundary += entry.second == 1, crowded += entry.second > 2;
  int bu = -1, bv = -1, cu = -1, cv = -1;
  for (int f = 0; f < faces.size(); ++f) {
    for (int i = 0; i < faces.count(f); ++i) {
      const int a = faces.begin(f)[i], b = faces.begin(f)[(i + 1) % faces.count(f)];
      const int u = std::min(a, b), v = std::max(a, b), n = uses[edge_key(u, v)];
      if (n == 1 && bu < 0) bu = u, bv = v;
      if (n > 2 && cu < 0) cu = u, cv = v;
    }
  }
  std::ostringstream s;
  if (boundary) {
    s << "the polyhedron is not closed: " << boundary << " boundary edge" << (boundary > 1 ? "s" : "")
      << " (used by only one face), e.g. between vertices " << bu << " and " << bv;
    fail(GeometryProblem::kNotClosed, s.str());
  }
  if (crowded) {
    s << "the polyhedron is not 2-manifold: " << crowded << " edge" << (crowded > 1 ? "s" : "")
      << " shared by more than two faces, e.g. between vertices " << cu << " and " << cv;
    fail(GeometryProblem::kNotManifold, s.str());
  }
  if (same_direction) {
    s << "the faces are inconsistently oriented: " << same_direction << " edge" << (same_direction > 1 ? "s" : "")
      << " traversed twice in the same direction, e.g. from vertex " << example_u << " to " << example_v
      << " (recalculate normals)";
    fail(GeometryProblem::kInconsistentOrientation, s.str());
  }
  throw std::logic_error("report_edge_problem: the edge check and the report disagree");
}

// Pairs every half-edge with its twin. Each undirected edge must be used by exactly two faces, once in each
// direction; otherwise the mesh is open, non-manifold or inconsistently oriented, reported in that order
// (an open mesh is the most common problem). Sorting the half-edges by (min, max) vertex with two counting
// sorts puts the two uses of an edge side by side: O(sum of face sizes + V), no hashing.
HalfEdges check_edges(const Polygons& faces, size_t n_vertices) {
  HalfEdges he = link_corners(faces);
  const size_t n = faces.index.size();
  auto lo = [&](int h) { return std::min(he.from(h), he.to(h)); };
  auto hi = [&](int h) { return std::max(he.from(h), he.to(h)); };
  std::vector<int> order = sort_by(n, n_vertices, hi);
  {
    const std::vector<int> by_lo = sort_by(n, n_vertices, [&](size_t k) { return lo(order[k]); });
    std::vector<int> both(n);
    for (size_t k = 0; k < n; ++k) both[k] = order[by_lo[k]];
    order.swap(both);
  }
  he.twin.assign(n, -1);
  for (size_t k = 0; k < order.size(); k += 2) {
    const int a = order[k], b = k + 1 < order.size() ? order[k + 1] : -1;
    const bool pair = b >= 0 && lo(a) == lo(b) && hi(a) == hi(b) && he.from(a) != he.from(b);
    const bool third = k + 2 < order.size() && lo(order[k + 2]) == lo(a) && hi(order[k + 2]) == hi(a);
    if (!pair || third) report_edge_problem(faces);
    he.twin[a] = b, he.twin[b] = a;
  }
  return he;
}

// Every vertex's faces must form one fan (a disk around the vertex). O(sum of face sizes).
void check_fans(const Polygons& faces, const HalfEdges& he, size_t n_vertices) {
  std::vector<int> degree(n_vertices, 0), first_edge(n_vertices, -1);
  for (size_t h = 0; h < faces.index.size(); ++h)
    if (degree[faces.index[h]]++ == 0) first_edge[faces.index[h]] = static_cast<int>(h);
  size_t bad = 0;
  int example = -1;
  for (size_t v = 0; v < n_vertices; ++v) {
    if (!degree[v]) continue;
    // next(twin(h)) is the next edge out of v around it: the walk stays in v's fan, so it returns to the
    // first edge after exactly degree[v] steps when the faces around v form one fan.
    int h = first_edge[v], steps = 0;
    do {
      h = he.next(he.twin[h]);
      ++steps;
    } while (h != first_edge[v] && steps <= degree[v]);
    if (steps != degree[v]) ++bad, example = static_cast<int>(v);
  }
  if (bad) {
    std::ostringstream s;
    s << "the polyhedron is not 2-manifold: " << bad << " vertex" << (bad > 1 ? "es" : "")
      << " where separate fans of faces touch, e.g. vertex " << example;
    fail(GeometryProblem::kNotManifold, s.str());
  }
}

double signed_volume(const std::vector<glm::dvec3>& p, const Polygons& faces, const glm::dvec3& origin) {
  double six_v = 0.0;
  for (int f = 0; f < faces.size(); ++f) {
    const int* loop = faces.begin(f);
    const glm::dvec3 a = p[loop[0]] - origin;
    for (int i = 1; i + 1 < faces.count(f); ++i)
      six_v += glm::dot(a, glm::cross(p[loop[i]] - origin, p[loop[i + 1]] - origin));
  }
  return six_v / 6.0;
}

// Boundary loop of a group of faces, or empty when the group is not a disk with one boundary loop.
// `next` holds only the group's boundary, small next to the group's interior.
//
// The loop starts at next.begin(): libstdc++'s iteration order of this unordered_map (usually, not always, the
// tail of the last boundary half-edge inserted; 387 of the 390 merged polygons of tests/python's polyhedron,
// convex-PIP and degenerate-pair tests). What depends on it: the first corner of every merged polygon, so
// Polyhedron.face_indices and the half-edge and edge ids OpenMesh numbers from it (the edge ids of
// face_sources), and, because combine() makes each partial sum a Polyhedron again, the face order and the last
// bits of face_normals of combinations of three or more shapes (bezier([icosphere(k), UV sphere, icosphere(k)])
// for k = 1..3 changes when the loop starts at that last tail instead). interpolate() on the benchmark pairs
// merges no faces and does not depend on it. Starting anywhere else changes those outputs, so it is kept.
std::vector<int> group_loop(const int* members, int n_members, const Polygons& faces, const HalfEdges& he,
                            const std::vector<int>& group, int g) {
  std::unordered_map<int, int> next;  // boundary edge u -> v, keyed by u
  for (const int* f = members; f != members + n_members; ++f) {
    for (int h = faces.offset[*f]; h < faces.offset[*f + 1]; ++h) {
      if (group[he.face[he.twin[h]]] == g) continue;                               // interior edge of the group
      if (!next.emplace(he.from(h), he.to(h)).second) return {};                 // the region is pinched
    }
  }
  if (next.size() < 3) return {};
  std::vector<int> loop{next.begin()->first};
  while (loop.size() <= next.size()) {
    const int v = next.at(loop.back());
    if (v == loop.front()) break;
    loop.push_back(v);
  }
  return loop.size() == next.size() ? loop : std::vector<int>{};  // several loops: an annulus or worse
}

// Angles are compared as chords |a - b| = 2·sin(angle/2), which keep their precision for tiny angles
// where cos(angle) rounds to 1.
bool close_normals(const glm::dvec3& a, const glm::dvec3& b, double within) {
  return glm::length(a - b) <= 2 * std::sin(within / 2);
}

// Unites neighbouring faces whose unit normals are within `angle`, and returns one outgoing half-edge of
// every vertex the star pass must look at (-1 elsewhere): the ends of edges that were not merged but bend
// by less than twice the star tolerance. A star flat within 2·angle has every pair of its faces within 4·angle
// (triangle inequality, with a margin for rounding), so a vertex with no such edge either has its whole star
// united already or has a pair of neighbours too far apart to be flat; skipping it changes nothing.
std::vector<int> unite_neighbours(const HalfEdges& he, const std::vector<glm::dvec3>& unit, double angle,
                                  size_t n_vertices, UnionFind& uf) {
  std::vector<int> star_edge(n_vertices, -1);
  const double star_chord = 2 * (2 * std::sin(angle)) * (1 + 1e-6);
  for (size_t h = 0; h < he.face.size(); ++h) {
    const int f = he.face[h], g = he.face[he.twin[h]];
    if (f > g) continue;  // each edge once, from the side of its smaller face
    if (close_normals(unit[f], unit[g], angle)) uf.unite(f, g);
    else if (glm::length(unit[f] - unit[g]) <= star_chord)
      star_edge[he.from(h)] = static_cast<int>(h), star_edge[he.to(h)] = he.twin[h];
  }
  return star_edge;
}

// A vertex whose whole star is flat within twice the tolerance joins all its faces, even where a pair of
// them is just over the tolerance: merging only some of them would leave a reflex corner at the vertex.
void unite_flat_stars(const HalfEdges& he, const std::vector<glm::dvec3>& unit, double angle,
                      const std::vector<int>& star_edge, UnionFind& uf) {
  std::vector<int> around;
  for (int first : star_edge) {
    if (first < 0) continue;
    around.clear();
    int h = first;
    do around.push_back(he.face[h]), h = he.next(he.twin[h]);  // the faces around the vertex, in fan order
    while (h != first);
    glm::dvec3 sum(0.0);
    for (int f : around) sum += unit[f];
    if (glm::length(sum) == 0) continue;
    const glm::dvec3 mean = glm::normalize(sum);
    bool flat = true;
    for (int f : around) flat = flat && close_normals(unit[f], mean, 2 * angle);
    if (flat)
      for (int f : around) uf.unite(around[0], f);
  }
}

// One merged polygon per group that is flat and a disk; the group's faces unchanged otherwise.
// `members` lists the faces by group, a group's faces next to each other in ascending order.
Polygons collect_groups(const std::vector<glm::dvec3>& p, const std::vector<glm::dvec3>& unit,
                        const Polygons& faces, const HalfEdges& he, const std::vector<int>& group,
                        const std::vector<int>& members, double angle, std::vector<int>& into) {
  const int n = faces.size();
  Polygons out;
  out.offset.reserve(faces.offset.size());
  out.index.reserve(faces.index.size());
  into.assign(n, -1);
  for (size_t k = 0; k < members.size();) {
    const int g = group[members[k]];
    size_t end = k;
    while (end < members.size() && group[members[end]] == g) ++end;
    std::vector<int> loop;
    if (end - k > 1) {
      // A chain of small bends can join faces that are far from coplanar: keep such a group apart.
      glm::dvec3 sum(0.0);
      for (size_t m = k; m < end; ++m) sum += newell(p, faces.begin(members[m]), faces.count(members[m]));
      const glm::dvec3 mean = glm::normalize(sum);
      bool flat = true;
      for (size_t m = k; m < end; ++m) flat = flat && close_normals(unit[members[m]], mean, 2 * angle);
      if (flat) loop = group_loop(&members[k], static_cast<int>(end - k), faces, he, group, g);
    }
    if (loop.empty()) {
      for (size_t m = k; m < end; ++m)
        into[members[m]] = out.size(), out.append(faces.begin(members[m]), faces.end(members[m]));
    } else {
      for (size_t m = k; m < end; ++m) into[members[m]] = out.size();
      out.append(loop.data(), loop.data() + loop.size());
    }
    k = end;
  }
  return out;
}

// Merges each set of neighbouring faces whose normals agree within `angle` into one polygon.
// Returns the new polygons and, for every old face, the index of the polygon it went into.
Polygons merge_coplanar(const std::vector<glm::dvec3>& p, const Polygons& faces, const HalfEdges& he,
                        double angle, std::vector<int>& into) {
  const int n = faces.size();
  std::vector<glm::dvec3> unit(n);
  for (int f = 0; f < n; ++f) {
    const glm::dvec3 normal = newell(p, faces.begin(f), faces.count(f));
    unit[f] = glm::length(normal) > 0 ? glm::normalize(normal) : glm::dvec3(0.0);
  }
  // Below 1e-12 rad faces are coplanar up to double rounding: those are always merged, since two faces
  // with one normal are one face of the solid.
  angle = std::max(angle, 1e-12);
  UnionFind uf(n);
  unite_flat_stars(he, unit, angle, unite_neighbours(he, unit, angle, p.size(), uf), uf);
  for (int f = 0; f < n; ++f) uf.parent[f] = uf.find(f);  // now parent[f] is f's group, its smallest face
  const std::vector<int>& group = uf.parent;
  // Faces by group in ascending order of the group's root, ascending within a group.
  const std::vector<int> members = sort_by(n, n, [&](size_t f) { return group[f]; });
  return collect_groups(p, unit, faces, he, group, members, angle, into);
}

// Drops vertices shared by exactly two faces that sit on a straight line between their neighbours: such a
// vertex is no corner of the solid, and would otherwise give degenerate (zero-angle) features.
// Vertices are taken in index order and each drop is seen by the later tests, so the corners of every face
// form a doubly linked list that a drop unlinks in O(1).
void dissolve_straight(const std::vector<glm::dvec3>& p, Polygons& faces, double angle) {
  const int n_corners = static_cast<int>(faces.index.size());
  std::vector<int> uses(p.size(), 0), corner(2 * p.size(), -1);  // the first two corners of each vertex
  for (int c = 0; c < n_corners; ++c) {
    int& u = uses[faces.index[c]];
    if (u < 2) corner[2 * faces.index[c] + u] = c;
    ++u;
  }
  if (std::find(uses.begin(), uses.end(), 2) == uses.end()) return;  // the common case: nothing to test
  const HalfEdges he = link_corners(faces);
  std::vector<int> prev(n_corners), next(n_corners), live(faces.size());
  for (int c = 0; c < n_corners; ++c) next[c] = he.next(c), prev[next[c]] = c;
  for (int f = 0; f < faces.size(); ++f) live[f] = faces.count(f);
  const double sin_tol = std::sin(std::max(angle, 1e-12));
  auto straight = [&](int u, int v, int w) {
    const glm::dvec3 a = p[v] - p[u], b = p[w] - p[v];
    return glm::dot(a, b) > 0 && glm::length(glm::cross(a, b)) <= sin_tol * glm::length(a) * glm::length(b);
  };
  std::vector<char> dropped(n_corners, 0);
  for (size_t v = 0; v < p.size(); ++v) {
    if (uses[v] != 2) continue;
    bool ok = true;
    for (int c : {corner[2 * v], corner[2 * v + 1]})
      ok = ok && live[he.face[c]] > 3 && straight(faces.index[prev[c]], static_cast<int>(v), faces.index[next[c]]);
    if (!ok) continue;
    for (int c : {corner[2 * v], corner[2 * v + 1]})
      next[prev[c]] = next[c], prev[next[c]] = prev[c], --live[he.face[c]], dropped[c] = 1;
  }
  Polygons kept;
  for (int f = 0; f < faces.size(); ++f) {
    for (int c = faces.offset[f]; c < faces.offset[f + 1]; ++c)
      if (!dropped[c]) kept.index.push_back(faces.index[c]);
    kept.close_face();
  }
  faces = std::move(kept);
}

size_t count_components(const Polygons& faces, size_t n_vertices) {
  UnionFind uf(static_cast<int>(n_vertices));
  std::vector<char> used(n_vertices, 0);
  for (int f = 0; f < faces.size(); ++f)
    for (const int* v = faces.begin(f); v != faces.end(f); ++v) uf.unite(*faces.begin(f), *v), used[*v] = 1;
  size_t n = 0;
  for (size_t v = 0; v < n_vertices; ++v) n += used[v] && uf.find(static_cast<int>(v)) == static_cast<int>(v);
  return n;
}

void check_volume(double volume, double diagonal) {
  // Below this the solid is flat up to double rounding of the coordinates (relative 1e-9 of diagonal³).
  const double flat = 1e-9 * diagonal * diagonal * diagonal;
  if (std::abs(volume) <= flat) {
    std::ostringstream s;
    s << "the polyhedron has zero volume (" << volume << ")";
    fail(GeometryProblem::kZeroVolume, s.str());
  }
  if (volume < 0) {
    std::ostringstream s;
    s << "the polyhedron is inside-out: its faces are clockwise seen from outside (signed volume " << volume
      << "); flip its normals";
    fail(GeometryProblem::kInsideOut, s.str());
  }
}

// Convex: one component of sphere topology whose edges and face corners all bend outward (or are flat
// within the coplanar tolerance). The Gauss map checks the same exactly before the convex PIP uses it.
bool is_convex_mesh(const Mesh& mesh, const std::vector<glm::dvec3>& normals, const Polygons& faces,
                    size_t n_vertices, double coplanar_angle) {
  const double sin_tol = std::sin(std::max(coplanar_angle, 1e-12));
  const long euler = static_cast<long>(mesh.n_vertices()) - static_cast<long>(mesh.n_edges()) + static_cast<long>(mesh.n_faces());
  bool convex = euler == 2 && count_components(faces, n_vertices) == 1;
  auto point = [&](Mesh::VertexHandle v) {
    const Mesh::Point& q = mesh.point(v);
    return glm::dvec3(q[0], q[1], q[2]);
  };
  for (auto h : mesh.halfedges()) {
    if (!convex) break;
    const glm::dvec3 a = point(mesh.from_vertex_handle(h)), b = point(mesh.to_vertex_handle(h));
    const glm::dvec3 nf = normals[mesh.face_handle(h).idx()];
    const glm::dvec3 ng = normals[mesh.opposite_face_handle(h).idx()];
    convex = glm::dot(glm::cross(nf, ng), b - a) >= -sin_tol * glm::length(b - a);
    const glm::dvec3 c = point(mesh.to_vertex_handle(mesh.next_halfedge_handle(h)));
    convex = convex && glm::dot(glm::cross(b - a, c - b), nf) >= -sin_tol * glm::length(b - a) * glm::length(c - b);
  }
  return convex;
}

// What conditioning makes of the input, before OpenMesh; its temporaries are freed before the mesh is built,
// so that the mesh reuses their memory instead of touching fresh pages.
struct Conditioned {
  std::vector<int> rep;   // input vertex -> its weld representative (an input vertex)
  std::vector<int> kept;  // welded face -> input face
  std::vector<int> into;  // welded face -> conditioned polygon
  Polygons polygons;      // the conditioned polygons, in input vertex indices
  double volume = 0.0;
};

Conditioned condition(const std::vector<glm::dvec3>& input, const std::vector<int>& sizes,
                      const std::vector<int>& indices, const PolyhedronOptions& options, double diagonal) {
  Conditioned c;
  c.rep = weld(input, options.weld_distance * diagonal);
  Polygons welded = apply_weld(sizes, indices, c.rep, c.kept);
  if (options.split_bent_faces) welded = split_bent(input, welded, c.kept, options.coplanar_angle);
  if (welded.empty()) fail(GeometryProblem::kZeroVolume, "the polyhedron has zero volume (every face collapsed)");
  const HalfEdges he = check_edges(welded, input.size());
  check_fans(welded, he, input.size());
  c.volume = signed_volume(input, welded, input[welded.index[0]]);
  check_volume(c.volume, diagonal);
  detail::check_self_intersection({input, welded.offset, welded.index, c.kept});  // faces named as the caller's
  c.polygons = merge_coplanar(input, welded, he, options.coplanar_angle, c.into);
  dissolve_straight(input, c.polygons, options.coplanar_angle);
  return c;
}

}  // namespace

Polyhedron::Polyhedron(const std::vector<double>& xyz, const std::vector<int>& face_sizes,
                       const std::vector<int>& face_indices, const PolyhedronOptions& options) {
  const std::vector<glm::dvec3> input = read_points(xyz);
  check_faces(face_sizes, face_indices, static_cast<int>(input.size()));
  check_distinct(face_sizes, face_indices);
  diagonal_ = bbox_diagonal(input);
  if (!(diagonal_ > 0)) fail(GeometryProblem::kZeroVolume, "the polyhedron has zero volume (all vertices coincide)");
  const Conditioned c = condition(input, face_sizes, face_indices, options, diagonal_);
  volume_ = c.volume;

  // Compact the vertices that remain, in input order.
  auto mesh = std::make_shared<Mesh>();
  std::vector<int> compact(input.size(), -1);
  for (int v : c.polygons.index) compact[v] = 0;
  mesh->reserve(std::count(compact.begin(), compact.end(), 0), c.polygons.index.size() / 2, c.polygons.size());
  for (size_t v = 0; v < input.size(); ++v)
    if (compact[v] == 0) compact[v] = static_cast<int>(mesh->add_vertex(Mesh::Point(input[v].x, input[v].y, input[v].z)).idx());
  vertex_map_.resize(input.size());
  for (size_t v = 0; v < input.size(); ++v) vertex_map_[v] = compact[c.rep[v]];
  face_map_.assign(face_sizes.size(), -1);
  for (size_t k = 0; k < c.kept.size(); ++k) face_map_[c.kept[k]] = c.into[k];

  normals_.reserve(c.polygons.size());
  std::vector<Mesh::VertexHandle> handles;
  for (int f = 0; f < c.polygons.size(); ++f) {
    handles.clear();
    for (const int* v = c.polygons.begin(f); v != c.polygons.end(f); ++v) handles.emplace_back(compact[*v]);
    if (!mesh->add_face(handles.data(), handles.size()).is_valid())
      fail(GeometryProblem::kNotManifold, "the polyhedron is not 2-manifold after merging coplanar faces");
    const glm::dvec3 n = newell(input, c.polygons.begin(f), c.polygons.count(f));  // same points as the mesh's
    normals_.push_back(glm::length(n) > 0 ? glm::normalize(n) : n);
  }
  convex_ = is_convex_mesh(*mesh, normals_, c.polygons, input.size(), options.coplanar_angle);
  num_vertices_ = static_cast<int>(mesh->n_vertices());
  num_faces_ = static_cast<int>(mesh->n_faces());
  num_edges_ = static_cast<int>(mesh->n_edges());
  mesh_ = std::move(mesh);
}

glm::dvec3 Polyhedron::vertex(int v) const {
  const auto& q = mesh_->point(Mesh::VertexHandle(v));
  return {q[0], q[1], q[2]};
}

std::vector<int> Polyhedron::face_sizes() const {
  std::vector<int> sizes;
  sizes.reserve(num_faces_);
  for (auto f : mesh_->faces()) sizes.push_back(static_cast<int>(mesh_->valence(f)));
  return sizes;
}

std::vector<int> Polyhedron::face_indices() const {
  std::vector<int> out;
  for (auto f : mesh_->faces()) {
    // Start at the face's first halfedge and follow next(): the loop order of the face as it was added.
    auto h0 = mesh_->halfedge_handle(f), h = h0;
    do {
      out.push_back(mesh_->from_vertex_handle(h).idx());
      h = mesh_->next_halfedge_handle(h);
    } while (h != h0);
  }
  return out;
}

std::vector<int> Polyhedron::edges() const {
  std::vector<int> out;
  out.reserve(2 * static_cast<size_t>(num_edges_));
  for (auto e : mesh_->edges()) {
    const auto h = mesh_->halfedge_handle(e, 0);
    out.push_back(mesh_->from_vertex_handle(h).idx()), out.push_back(mesh_->to_vertex_handle(h).idx());
  }
  return out;
}

// The faces the constructor's check tests: welded and with bent faces split the same way, named as the input's.
std::vector<std::array<int, 2>> self_intersections(const std::vector<double>& xyz, const std::vector<int>& face_sizes,
                                                   const std::vector<int>& face_indices, std::size_t limit) {
  const std::vector<glm::dvec3> input = read_points(xyz);
  check_faces(face_sizes, face_indices, static_cast<int>(input.size()));
  const PolyhedronOptions options;
  std::vector<int> kept;
  const std::vector<int> rep = weld(input, options.weld_distance * bbox_diagonal(input));
  Polygons welded = apply_weld(face_sizes, face_indices, rep, kept);
  welded = split_bent(input, welded, kept, options.coplanar_angle);
  auto pairs = detail::self_intersections({input, welded.offset, welded.index, kept});
  if (pairs.size() > limit) pairs.resize(limit);
  return pairs;
}

}  // namespace pip
