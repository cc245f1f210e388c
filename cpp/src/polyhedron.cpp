// Validation and conditioning of input polyhedra.
//
// The pipeline runs on plain index arrays and only hands the final polygons to OpenMesh, because OpenMesh's
// add_face() rejects bad input silently (an invalid handle) where the user needs to know what is wrong and
// where: check_arrays -> loose parts -> weld (per part) -> check_areas -> split_bent -> check_topology
// -> check_part_volumes -> merge_coplanar -> dissolve_straight -> compact -> OpenMesh.
//
// Polygons live in one flat array (no allocation per face), and every corner doubles as the half-edge that
// leaves it, so that edge matching is a linear-time sort and adjacency afterwards is plain array indexing:
// hash maps and per-face vectors used to dominate the cost on large meshes.
#include "pip/polyhedron.hpp"
#include "pip/self_intersection.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <unordered_map>
#include <unordered_set>

#include <glm/geometric.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "grid.hpp"
#include "hull.hpp"
#include "mesh.hpp"
#include "plane.hpp"
#include "self_intersection.hpp"
#include "snap_grid.hpp"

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
// This is conditioning's scratch view of the raw polygons, not a second topology of the Polyhedron: it exists
// before there is a valid mesh, to find and name what is wrong (open, non-manifold, inconsistent edges) and to
// merge coplanar faces. The Polyhedron's one topology is the OpenMesh mesh built from the result, which the
// Gauss map reads in place. OpenMesh cannot take this job: add_face refuses a bad polygon with an invalid
// handle and no reason, where the checks must count every problem and name an example.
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

// Every failure names the input vertices and faces it is about (the caller's numbering), so they can be selected.
[[noreturn]] void fail(GeometryProblem problem, const std::string& message, std::vector<int> vertices = {},
                       std::vector<int> faces = {}) {
  throw GeometryError(problem, message, std::move(vertices), std::move(faces));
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
      fail(GeometryProblem::kNonFinite, s.str(), {static_cast<int>(i)});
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
        fail(GeometryProblem::kIndexOutOfRange, s.str(), {}, {static_cast<int>(f)});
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
      fail(GeometryProblem::kDegenerateFace, s.str(),
           std::vector<int>(indices.begin() + at, indices.begin() + at + sizes[f]), {static_cast<int>(f)});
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

// Loose parts: vertices joined by faces, or within `near` of each other (so that a triangle soup, whose corners
// meet only up to float noise, is one part). part[v] in [0, n_parts), numbered by their smallest vertex; a vertex
// no face uses is a part of its own. `near` is the weld distance of the whole mesh: a part much smaller than that
// keeps its own vertices apart, since its corners are joined by its faces, not by proximity to another part.
struct LooseParts {
  std::vector<int> part;
  int n_parts = 0;
};

std::vector<int> weld(const std::vector<glm::dvec3>& p, const LooseParts& parts, const std::vector<double>& tol);

LooseParts loose_parts(const std::vector<glm::dvec3>& p, const std::vector<int>& sizes, const std::vector<int>& indices,
                       double near) {
  const int n = static_cast<int>(p.size());
  UnionFind uf(n);
  std::vector<char> used(n, 0);
  size_t at = 0;
  for (size_t f = 0; f < sizes.size(); at += sizes[f++])
    for (size_t k = at; k < at + sizes[f]; ++k) uf.unite(indices[at], indices[k]), used[indices[k]] = 1;
  int roots = 0;
  for (int v = 0; v < n; ++v) roots += used[v] && uf.find(v) == v;
  if (roots > 1) {  // several index-connected parts: join those that meet within `near` (O(V) expected)
    const std::vector<int> rep = weld(p, LooseParts{std::vector<int>(n, 0), 1}, {near});
    for (int v = 0; v < n; ++v) uf.unite(v, rep[v]);
  }
  LooseParts parts{std::vector<int>(n, -1), 0};
  for (int v = 0; v < n; ++v) {
    const int r = uf.find(v);
    if (parts.part[r] < 0) parts.part[r] = parts.n_parts++;
    parts.part[v] = parts.part[r];
  }
  return parts;
}

// Bounding-box diagonal of every part.
std::vector<double> part_diagonals(const std::vector<glm::dvec3>& p, const LooseParts& parts) {
  std::vector<glm::dvec3> lo(parts.n_parts, glm::dvec3(INFINITY)), hi(parts.n_parts, glm::dvec3(-INFINITY));
  for (size_t v = 0; v < p.size(); ++v) {
    const int k = parts.part[v];
    lo[k] = glm::min(lo[k], p[v]), hi[k] = glm::max(hi[k], p[v]);
  }
  std::vector<double> diagonal(parts.n_parts);
  for (int k = 0; k < parts.n_parts; ++k) diagonal[k] = glm::length(hi[k] - lo[k]);
  return diagonal;
}

// Greedy grid welding within each loose part, at that part's own tolerance `tol[part]` (a small part beside a
// large one keeps its shape): each vertex joins the first earlier representative of its part within the
// tolerance. One grid for all parts, its keys salted by the part. Returns for every input vertex the index of
// its representative (an input index). Expected O(V).
std::vector<int> weld(const std::vector<glm::dvec3>& p, const LooseParts& parts, const std::vector<double>& tol) {
  std::vector<int> rep(p.size());
  std::iota(rep.begin(), rep.end(), 0);
  CellTable grid(p.size());
  for (size_t i = 0; i < p.size(); ++i) {
    const int k = parts.part[i];
    const double t = tol[k];
    if (!(t > 0.0)) continue;  // welding off, or a part of one point
    const std::uint64_t salt = static_cast<std::uint64_t>(k) * 0xd6e8feb86659fd93ull;
    int found = -1;
    detail::for_neighbour_cells(p[i], t, [&](std::uint64_t key) {
      for (int r = grid.newest(key ^ salt); r >= 0 && found < 0; r = grid.older(r))
        if (parts.part[r] == k && glm::distance(p[r], p[i]) <= t) found = r;
    });
    if (found >= 0) rep[i] = found;
    else grid.insert(detail::cell_key(p[i], t, 0, 0, 0) ^ salt, static_cast<int>(i));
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

// Blender's rule for a quad's triangles (mesh_tessellate.cc, with is_quad_flip_v3_first_third_fast of
// math_geom.c, in float as Blender computes it): the diagonal 0-2, unless the triangles 0 1 2 and 0 2 3 face
// apart (a reflex corner at 0 or 2), then 1-3. Returns the corner the diagonal starts from, 0 or 1.
int blender_quad_diagonal(const std::vector<glm::dvec3>& p, const int* v) {
  const glm::vec3 a(p[v[0]]), b(p[v[1]]), c(p[v[2]]), d(p[v[3]]);
  const glm::vec3 ab = b - a, ac = c - a, ad = d - a;
  return glm::dot(glm::cross(ab, ac), glm::cross(ad, ac)) > 0.0f ? 1 : 0;
}

// A polygon whose corners stray from its plane by more than `angle` (relative to its size) is not one face:
// it is split into triangles, so that each face has a normal that fits it, and the solid is the one Blender
// draws. A bent quad is split as Blender splits it (blender_quad_diagonal), unless that diagonal is an edge
// already (two quads sharing two edges, at the chin of Blender's Suzanne): the triangles would then be shared
// by four faces, so the other diagonal is taken. A longer bent polygon is clipped into ears (a fan from its
// first corner when it is convex). `kept` follows the faces. O(sum of face sizes) for quads and convex polygons.
Polygons split_bent(const std::vector<glm::dvec3>& p, const Polygons& in, std::vector<int>& kept, double angle) {
  const double sin_tol = std::sin(std::max(angle, 1e-12));
  Polygons out;
  std::vector<int> out_kept;
  out.index.reserve(in.index.size());
  std::unordered_set<std::uint64_t> edges;  // undirected, filled at the first bent quad
  auto undirected = [](int a, int b) { return edge_key(std::min(a, b), std::max(a, b)); };
  for (int f = 0; f < in.size(); ++f) {
    const int* v = in.begin(f);
    const int n = in.count(f);
    if (n > 3 && bent(p, v, n, sin_tol)) {
      std::vector<int> tris;
      if (n == 4) {
        if (edges.empty())
          for (int g = 0; g < in.size(); ++g)
            for (int k = 0; k < in.count(g); ++k)
              edges.insert(undirected(in.begin(g)[k], in.begin(g)[(k + 1) % in.count(g)]));
        int a = blender_quad_diagonal(p, v);  // the quad a, a+1, a+2, a+3 folds along a - a+2
        if (edges.count(undirected(v[a], v[a + 2])) && !edges.count(undirected(v[1 - a], v[3 - a]))) a = 1 - a;
        edges.insert(undirected(v[a], v[a + 2]));
        tris = {v[a], v[a + 1], v[a + 2], v[a], v[a + 2], v[(a + 3) % 4]};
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

// The input faces (through `kept`) that use the undirected edge u-v, or with `v` < 0 the vertex u.
std::vector<int> faces_at(const Polygons& faces, const std::vector<int>& kept, int u, int v) {
  std::vector<int> out;
  for (int f = 0; f < faces.size(); ++f) {
    const int n = faces.count(f);
    for (int i = 0; i < n; ++i) {
      const int a = faces.begin(f)[i], b = faces.begin(f)[(i + 1) % n];
      if (v < 0 ? a == u : (a == u && b == v) || (a == v && b == u)) {
        out.push_back(kept[f]);
        break;
      }
    }
  }
  return out;
}

// The edge problems of a mesh that has some. The counts come from hash maps; the example each message names
// is the first such edge in face order, whatever the maps' order. Only runs when check_edges found a problem.
[[noreturn]] void report_edge_problem(const Polygons& faces, const std::vector<int>& kept) {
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
    fail(GeometryProblem::kNotClosed, s.str(), {bu, bv}, faces_at(faces, kept, bu, bv));
  }
  if (crowded) {
    s << "the polyhedron is not 2-manifold: " << crowded << " edge" << (crowded > 1 ? "s" : "")
      << " shared by more than two faces, e.g. between vertices " << cu << " and " << cv;
    fail(GeometryProblem::kNotManifold, s.str(), {cu, cv}, faces_at(faces, kept, cu, cv));
  }
  if (same_direction) {
    s << "the faces are inconsistently oriented: " << same_direction << " edge" << (same_direction > 1 ? "s" : "")
      << " traversed twice in the same direction, e.g. from vertex " << example_u << " to " << example_v
      << " (recalculate normals)";
    fail(GeometryProblem::kInconsistentOrientation, s.str(), {example_u, example_v},
         faces_at(faces, kept, example_u, example_v));
  }
  throw std::logic_error("report_edge_problem: the edge check and the report disagree");
}

// Pairs every half-edge with its twin. Each undirected edge must be used by exactly two faces, once in each
// direction; otherwise the mesh is open, non-manifold or inconsistently oriented, reported in that order
// (an open mesh is the most common problem). Sorting the half-edges by (min, max) vertex with two counting
// sorts puts the two uses of an edge side by side: O(sum of face sizes + V), no hashing.
HalfEdges check_edges(const Polygons& faces, size_t n_vertices, const std::vector<int>& kept) {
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
    if (!pair || third) report_edge_problem(faces, kept);
    he.twin[a] = b, he.twin[b] = a;
  }
  return he;
}

// Every vertex's faces must form one fan (a disk around the vertex). O(sum of face sizes).
void check_fans(const Polygons& faces, const HalfEdges& he, size_t n_vertices, const std::vector<int>& kept) {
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
    fail(GeometryProblem::kNotManifold, s.str(), {example}, faces_at(faces, kept, example, -1));
  }
}

// Signed volume of every part, each summed about the first corner of its first face (relative coordinates keep
// the sum accurate far from the origin).
std::vector<double> signed_volumes(const std::vector<glm::dvec3>& p, const Polygons& faces, const LooseParts& parts) {
  std::vector<double> six_v(parts.n_parts, 0.0);
  std::vector<int> origin(parts.n_parts, -1);
  for (int f = 0; f < faces.size(); ++f) {
    const int* loop = faces.begin(f);
    const int k = parts.part[loop[0]];
    if (origin[k] < 0) origin[k] = loop[0];
    const glm::dvec3 o = p[origin[k]], a = p[loop[0]] - o;
    for (int i = 1; i + 1 < faces.count(f); ++i)
      six_v[k] += glm::dot(a, glm::cross(p[loop[i]] - o, p[loop[i + 1]] - o));
  }
  for (double& v : six_v) v /= 6.0;
  return six_v;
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
  std::unordered_set<std::uint64_t> edges;  // undirected edges (min, max), filled at the first candidate
  auto undirected = [](int a, int b) { return edge_key(std::min(a, b), std::max(a, b)); };
  for (size_t v = 0; v < p.size(); ++v) {
    if (uses[v] != 2) continue;
    bool ok = true;
    for (int c : {corner[2 * v], corner[2 * v + 1]})
      ok = ok && live[he.face[c]] > 3 && straight(faces.index[prev[c]], static_cast<int>(v), faces.index[next[c]]);
    if (!ok) continue;
    // The dissolve joins u and w by an edge; if they already have one (the chin of Blender's Suzanne), it would be
    // shared by four faces, and a valid mesh would become an invalid one: keep the vertex then.
    const int u = faces.index[prev[corner[2 * v]]], w = faces.index[next[corner[2 * v]]];
    if (edges.empty())
      for (int c = 0; c < n_corners; ++c) edges.insert(undirected(faces.index[c], faces.index[next[c]]));
    if (edges.count(undirected(u, w))) continue;
    const int vi = static_cast<int>(v);
    edges.erase(undirected(u, vi)), edges.erase(undirected(vi, w)), edges.insert(undirected(u, w));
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

// The number x as a message writes it: 3 significant digits.
std::string short_number(double x) {
  std::ostringstream s;
  s.precision(3);
  s << x;
  return s.str();
}

// Coordinates this large give volumes (the cube of the size) beyond double's range.
void check_size(double diagonal) {
  if (std::isfinite(diagonal * diagonal * diagonal)) return;
  fail(GeometryProblem::kNonFinite, "the polyhedron is too large: its size (bounding-box diagonal " +
                                        short_number(diagonal) +
                                        ") overflows double precision, its volume would be infinite; scale it down");
}

// A welded face whose corners lie on one line: narrower than 1e-9 of its length, far below float32's rounding
// (6e-8), so only a face that is flat in any precision (a hole filled across a straight edge). It has no normal
// and would give the exact predicates a face of no direction. Slivers that float32 rounding makes merely thin
// stay: the weld removes those whose corners meet.
void check_areas(const std::vector<glm::dvec3>& p, const Polygons& welded, const std::vector<int>& kept,
                 const std::vector<int>& sizes, const std::vector<int>& indices, const std::vector<int>& offsets) {
  for (int f = 0; f < welded.size(); ++f) {
    const int* v = welded.begin(f);
    const int n = welded.count(f);
    const double area2 = glm::length(newell(p, v, n));
    double longest = 0;
    for (int k = 0; k < n; ++k) longest = std::max(longest, glm::distance(p[v[k]], p[v[(k + 1) % n]]));
    if (area2 > 1e-9 * longest * longest) continue;  // area2 / longest is its width
    const int face = kept[f];
    std::ostringstream s;
    s << "face " << face << " has zero area: its corners lie on one line (it is " << short_number(area2 / longest)
      << " wide and " << short_number(longest) << " long); dissolve it (Mesh > Clean Up > Degenerate Dissolve) or "
      << "move its vertices apart";
    fail(GeometryProblem::kDegenerateFace, s.str(),
         std::vector<int>(indices.begin() + offsets[face], indices.begin() + offsets[face] + sizes[face]), {face});
  }
}

// Each part must enclose volume: flat up to double rounding (relative 1e-9 of its diagonal³) it is no solid. A
// part whose faces the weld collapsed is thinner than the weld distance: the message says so, since that is
// what the user can change. The faces named are the part's input faces.
void check_part_volumes(const std::vector<double>& volume, const std::vector<double>& diagonal, const LooseParts& parts,
                        const std::vector<int>& part_of_face, const std::vector<int>& collapsed_faces,
                        double weld_fraction) {
  std::vector<int> n_faces(parts.n_parts, 0);
  int n_solid_parts = 0;
  for (int k : part_of_face) n_faces[k]++;
  for (int k = 0; k < parts.n_parts; ++k) n_solid_parts += n_faces[k] > 0;
  for (int k = 0; k < parts.n_parts; ++k) {
    const double d = diagonal[k];
    if (!n_faces[k] || std::abs(volume[k]) > 1e-9 * d * d * d) continue;
    std::vector<int> faces;
    for (size_t f = 0; f < part_of_face.size(); ++f)
      if (part_of_face[f] == k) faces.push_back(static_cast<int>(f));
    std::ostringstream s;
    if (n_solid_parts > 1) {
      s << "the loose part of face" << (faces.size() > 1 ? "s " : " ") << faces[0];
      if (faces.size() > 1) s << ", " << faces[1] << (faces.size() > 2 ? ", ..." : "");
      s << " (" << faces.size() << " faces, one of " << n_solid_parts << " parts)";
    } else {
      s << "the polyhedron";
    }
    const int collapsed = collapsed_faces[k];
    if (collapsed > 0) {
      s << " has zero volume: it is thinner than the weld tolerance, " << short_number(weld_fraction)
        << " of its size (" << short_number(weld_fraction * d) << "), and collapses when coincident vertices are "
        << "welded (" << collapsed << " of its " << n_faces[k] << " faces collapse); make it thicker";
    } else {
      s << " has zero volume (" << volume[k] << ")";
    }
    fail(GeometryProblem::kZeroVolume, s.str(), {}, faces);
  }
}

void check_orientation(double volume) {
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

// `index` with every vertex replaced by the first one at exactly its position. O(n) expected.
std::vector<int> same_position(const std::vector<glm::dvec3>& p, const std::vector<int>& index) {
  struct Hash {
    size_t operator()(const glm::dvec3& v) const {
      const std::hash<double> h;
      return h(v.x) ^ (h(v.y) * 0x9e3779b97f4a7c15ULL) ^ (h(v.z) * 0xc2b2ae3d27d4eb4fULL);
    }
  };
  std::unordered_map<glm::dvec3, int, Hash> first;
  std::vector<int> out(index.size());
  for (size_t k = 0; k < index.size(); ++k) out[k] = first.emplace(p[index[k]], index[k]).first->second;
  return out;
}

Conditioned condition_welded(const std::vector<glm::dvec3>& input, const std::vector<int>& sizes,
                             const std::vector<int>& indices, const PolyhedronOptions& options, bool dissolve) {
  Conditioned c;
  const LooseParts parts = loose_parts(input, sizes, indices, options.weld_distance * bbox_diagonal(input));
  const std::vector<double> diagonal = part_diagonals(input, parts);
  std::vector<double> tol(diagonal.size());
  for (size_t k = 0; k < tol.size(); ++k) tol[k] = options.weld_distance * diagonal[k];
  c.rep = weld(input, parts, tol);
  Polygons welded = apply_weld(sizes, indices, c.rep, c.kept);
  std::vector<int> offsets(sizes.size() + 1, 0), part_of_face(sizes.size());
  std::partial_sum(sizes.begin(), sizes.end(), offsets.begin() + 1);
  for (size_t f = 0; f < sizes.size(); ++f) part_of_face[f] = parts.part[indices[offsets[f]]];
  std::vector<int> collapsed(parts.n_parts, 0);  // faces the weld collapsed, by part
  for (int k : part_of_face) collapsed[k]++;
  for (int f : c.kept) collapsed[part_of_face[f]]--;
  if (welded.empty()) {
    check_part_volumes(std::vector<double>(parts.n_parts, 0.0), diagonal, parts, part_of_face, collapsed,
                       options.weld_distance);
    fail(GeometryProblem::kZeroVolume, "the polyhedron has zero volume (every face collapsed)");
  }
  check_areas(input, welded, c.kept, sizes, indices, offsets);
  if (options.split_bent_faces) welded = split_bent(input, welded, c.kept, options.coplanar_angle);
  const HalfEdges he = check_edges(welded, input.size(), c.kept);
  check_fans(welded, he, input.size(), c.kept);
  const std::vector<double> volumes = signed_volumes(input, welded, parts);
  check_part_volumes(volumes, diagonal, parts, part_of_face, collapsed, options.weld_distance);
  c.volume = std::accumulate(volumes.begin(), volumes.end(), 0.0);
  check_orientation(c.volume);
  // Unwelded (the retry in condition()), vertices at one exact position count as one here: faces that meet
  // only there touch (Suzanne's lips, kept apart because welding them pinches the surface); they do not cross.
  const std::vector<int> shared = options.weld_distance > 0 ? welded.index : same_position(input, welded.index);
  detail::check_self_intersection({input, welded.offset, shared, c.kept});  // faces named as the caller's
  c.polygons = merge_coplanar(input, welded, he, options.coplanar_angle, c.into);
  if (dissolve) dissolve_straight(input, c.polygons, options.coplanar_angle);
  return c;
}

// Welding must not make a valid mesh invalid: Blender's Suzanne has two pairs of vertices at one position where
// its lips touch, distinct vertices of a valid mesh, and welding them gives vertices where two fans of faces meet.
// A mesh that welding makes open, non-manifold or inconsistent is therefore taken unwelded when it is valid so.
Conditioned condition(const std::vector<glm::dvec3>& input, const std::vector<int>& sizes,
                      const std::vector<int>& indices, const PolyhedronOptions& options, bool dissolve) {
  try {
    return condition_welded(input, sizes, indices, options, dissolve);
  } catch (const GeometryError& e) {
    const GeometryProblem k = e.problem();
    const bool topology = k == GeometryProblem::kNotClosed || k == GeometryProblem::kNotManifold ||
                          k == GeometryProblem::kInconsistentOrientation;
    if (!topology || !(options.weld_distance > 0)) throw;
    PolyhedronOptions unwelded = options;
    unwelded.weld_distance = 0;
    try {
      return condition_welded(input, sizes, indices, unwelded, dissolve);
    } catch (const GeometryError&) {
      throw e;  // invalid either way: the welded mesh's problem is the one to report
    }
  }
}

// The conditioned polygons as an OpenMesh mesh (vertices compacted in input order), or null when OpenMesh refuses
// a polygon; `compact` maps input vertices to the mesh's.
std::shared_ptr<Mesh> build_mesh(const std::vector<glm::dvec3>& input, const Polygons& polygons,
                                 std::vector<int>& compact) {
  auto mesh = std::make_shared<Mesh>();
  compact.assign(input.size(), -1);
  for (int v : polygons.index) compact[v] = 0;
  mesh->reserve(std::count(compact.begin(), compact.end(), 0), polygons.index.size() / 2, polygons.size());
  for (size_t v = 0; v < input.size(); ++v)
    if (compact[v] == 0)
      compact[v] = static_cast<int>(mesh->add_vertex(Mesh::Point(input[v].x, input[v].y, input[v].z)).idx());
  std::vector<Mesh::VertexHandle> handles;
  for (int f = 0; f < polygons.size(); ++f) {
    handles.clear();
    for (const int* v = polygons.begin(f); v != polygons.end(f); ++v) handles.emplace_back(compact[*v]);
    if (!mesh->add_face(handles.data(), handles.size()).is_valid()) return nullptr;
  }
  return mesh;
}

// docs/design.md, Numbers: a closed mesh of sphere topology whose surface lies within float32 rounding of its
// hull (detail::rounding_bound) is the hull, exactly convex on the grid its Gauss map snaps to: the hull's faces
// on that grid, on the kept vertices' own coordinates, with `c` and `compact` following (every input face goes
// to the hull face nearest to it in direction), or nothing.
struct HullSwap {
  Conditioned c;
  std::shared_ptr<Mesh> mesh;
  std::vector<int> compact;
  double deviation = 0;
  int dropped = 0;  // input vertices of faces that are not on the hull
  std::vector<glm::dvec3> normals;  // per face, on the grid
};

// The grid of the points `id` picks from `input` (gauss_map.cpp's snap of a Polyhedron holding them).
detail::SnapGrid grid_of(const std::vector<glm::dvec3>& input, const std::vector<int>& id) {
  glm::dvec3 lo = input[id[0]], hi = lo;
  for (int v : id) lo = glm::min(lo, input[v]), hi = glm::max(hi, input[v]);
  return detail::snap_grid(lo, hi);
}

std::optional<HullSwap> near_convex_hull(const std::vector<glm::dvec3>& input, const std::vector<int>& face_indices,
                                         const Conditioned& c, const Mesh& mesh) {
  if (mesh.n_vertices() - mesh.n_edges() + mesh.n_faces() != 2 || count_components(c.polygons, input.size()) != 1)
    return std::nullopt;
  std::vector<int> local(input.size(), -1), id;  // the welded vertices (those dissolved too) <-> input vertices
  for (int v : face_indices)
    if (local[c.rep[v]] < 0) local[c.rep[v]] = static_cast<int>(id.size()), id.push_back(c.rep[v]);
  std::vector<glm::dvec3> points(id.size());
  double radius = 0;
  for (size_t k = 0; k < id.size(); ++k) points[k] = input[id[k]], radius = std::max(radius, glm::length(points[k]));
  std::vector<int> corners(c.polygons.index.size());
  for (size_t k = 0; k < corners.size(); ++k) corners[k] = local[c.polygons.index[k]];
  // The hull keeps a point of each extreme coordinate on the grid, but not always the one of the input that is
  // extreme in double (two may snap to one grid coordinate): then its own grid (snap of the Polyhedron) differs
  // from the input's, and the hull is built again on that one. Twice is always enough in practice.
  detail::SnapGrid grid = grid_of(input, id);
  for (int attempt = 0; attempt < 2; ++attempt) {
    const detail::NearHull near = detail::near_convex_hull(points, c.polygons.offset, corners, c.volume,
                                                           detail::rounding_bound(radius), grid);
    if (near.index.empty()) return std::nullopt;
    HullSwap out{c, nullptr, {}, near.deviation};
    out.c.polygons = Polygons{};
    for (size_t f = 0; f + 1 < near.offset.size(); ++f) {
      for (int k = near.offset[f]; k < near.offset[f + 1]; ++k) out.c.polygons.index.push_back(id[near.index[k]]);
      out.c.polygons.close_face();
    }
    out.c.volume = near.volume, out.normals = near.normals;
    std::vector<int> kept;
    for (int v : out.c.polygons.index) kept.push_back(v);
    const detail::SnapGrid own = grid_of(input, kept);
    if (own != grid) {
      grid = own;
      continue;
    }
    out.mesh = build_mesh(input, out.c.polygons, out.compact);
    if (!out.mesh) return std::nullopt;
    for (size_t v = 0; v < input.size(); ++v) out.dropped += local[c.rep[v]] >= 0 && out.compact[c.rep[v]] < 0;
    // Old polygon -> the new face at its corners' nearest hull corners whose normal is nearest to its own.
    std::vector<int> to_new(c.polygons.size(), -1);
    for (int f = 0; f < c.polygons.size(); ++f) {
      const glm::dvec3 n = newell(input, c.polygons.begin(f), c.polygons.count(f));
      double best = -INFINITY;
      for (const int* v = c.polygons.begin(f); v != c.polygons.end(f); ++v)
        for (auto g : out.mesh->vf_range(Mesh::VertexHandle(out.compact[id[near.nearest[local[*v]]]]))) {
          const double d = glm::dot(n, near.normals[g.idx()]);  // not Newell's again: a cap has 10^4 corners
          if (d > best) best = d, to_new[f] = g.idx();
        }
    }
    for (int& f : out.c.into) f = to_new[f];
    return out;
  }
  return std::nullopt;
}

}  // namespace

Polyhedron::Polyhedron(const std::vector<double>& xyz, const std::vector<int>& face_sizes,
                       const std::vector<int>& face_indices, const PolyhedronOptions& options) {
  const std::vector<glm::dvec3> input = read_points(xyz);
  check_faces(face_sizes, face_indices, static_cast<int>(input.size()));
  check_distinct(face_sizes, face_indices);
  diagonal_ = bbox_diagonal(input);
  if (!(diagonal_ > 0)) fail(GeometryProblem::kZeroVolume, "the polyhedron has zero volume (all vertices coincide)");
  check_size(diagonal_);
  Conditioned c = condition(input, face_sizes, face_indices, options, true);
  std::vector<int> compact;
  std::shared_ptr<Mesh> mesh = build_mesh(input, c.polygons, compact);
  // The input passed every check, so conditioning made OpenMesh refuse it: a valid mesh must stay valid, so it
  // is conditioned again without dissolving the vertices in the middle of straight edges.
  if (!mesh) {
    c = condition(input, face_sizes, face_indices, options, false);
    mesh = build_mesh(input, c.polygons, compact);
  }
  if (!mesh) fail(GeometryProblem::kNotManifold, "the polyhedron is not 2-manifold after merging coplanar faces");
  auto classify = [&] {
    normals_.clear(), normals_.reserve(c.polygons.size());
    for (int f = 0; f < c.polygons.size(); ++f) {
      const glm::dvec3 n = newell(input, c.polygons.begin(f), c.polygons.count(f));  // same points as the mesh's
      normals_.push_back(glm::length(n) > 0 ? glm::normalize(n) : n);
    }
    convex_ = is_convex_mesh(*mesh, normals_, c.polygons, input.size(), options.coplanar_angle);
  };
  classify();
  if (!convex_ && options.hull_within_rounding)
    if (auto swap = near_convex_hull(input, face_indices, c, *mesh)) {
      hull_dropped_ = swap->dropped;
      c = std::move(swap->c), mesh = std::move(swap->mesh), compact = std::move(swap->compact);
      from_hull_ = true, hull_deviation_ = swap->deviation;
      // Exactly convex on the Gauss map's grid, whose normals the faces take: in the original coordinates faces
      // bend by rounding, and the normals of nearly coplanar neighbours would be noise (the Gauss map's turns
      // about a face, gauss_map.cpp, take its neighbours' unit normals).
      normals_ = std::move(swap->normals), convex_ = true;
    }
  volume_ = c.volume;
  vertex_map_.resize(input.size());
  for (size_t v = 0; v < input.size(); ++v) vertex_map_[v] = compact[c.rep[v]];
  face_map_.assign(face_sizes.size(), -1);
  for (size_t k = 0; k < c.kept.size(); ++k) face_map_[c.kept[k]] = c.into[k];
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
  const LooseParts whole{std::vector<int>(input.size(), 0), 1};  // one weld distance for the whole mesh
  const std::vector<int> rep = weld(input, whole, {options.weld_distance * bbox_diagonal(input)});
  Polygons welded = apply_weld(face_sizes, face_indices, rep, kept);
  welded = split_bent(input, welded, kept, options.coplanar_angle);
  auto pairs = detail::self_intersections({input, welded.offset, welded.index, kept});
  if (pairs.size() > limit) pairs.resize(limit);
  return pairs;
}

}  // namespace pip
