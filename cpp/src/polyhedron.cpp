// Validation and conditioning of input polyhedra.
//
// The pipeline runs on plain index arrays and only hands the final polygons to OpenMesh, because OpenMesh's
// add_face() rejects bad input silently (an invalid handle) where the user needs to know what is wrong and
// where: check_arrays -> weld -> check_topology -> check_volume -> merge_coplanar -> dissolve_straight
// -> compact -> OpenMesh.
#include "pip/polyhedron.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>
#include <unordered_map>

#include <glm/geometric.hpp>

#include "grid.hpp"

namespace pip {
namespace {

using Polygons = std::vector<std::vector<int>>;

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
  void unite(int a, int b) {
    a = find(a), b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
  std::vector<int> parent;
};

// Newell's method: exact for planar polygons, the least-squares plane normal otherwise; length = 2·area.
glm::dvec3 newell(const std::vector<glm::dvec3>& p, const std::vector<int>& loop) {
  glm::dvec3 n(0.0);
  const glm::dvec3 o = p[loop[0]];  // relative coordinates keep the sum accurate far from the origin
  for (size_t i = 0; i < loop.size(); ++i) {
    const glm::dvec3 a = p[loop[i]] - o, b = p[loop[(i + 1) % loop.size()]] - o;
    n += glm::cross(a, b);
  }
  return n;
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

Polygons read_faces(const std::vector<int>& sizes, const std::vector<int>& indices, int n_vertices) {
  if (sizes.empty()) fail(GeometryProblem::kEmpty, "the polyhedron has no faces");
  Polygons faces(sizes.size());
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
      faces[f].push_back(v);
    }
  }
  if (at != indices.size()) fail(GeometryProblem::kIndexOutOfRange, "face sizes do not match the index array");
  return faces;
}

// Removes cyclically repeated indices (a,a) and reports whether at least 3 vertices remain, all distinct.
bool squeeze(std::vector<int>& loop) {
  size_t n = 0;
  for (size_t i = 0; i < loop.size(); ++i)
    if (loop[i] != loop[(i + 1) % loop.size()]) loop[n++] = loop[i];
  loop.resize(n);
  if (n < 3) return false;
  if (n <= 16) {  // the usual polygon: a quadratic scan beats sorting a copy
    for (size_t i = 0; i < n; ++i)
      for (size_t j = i + 1; j < n; ++j)
        if (loop[i] == loop[j]) return false;
    return true;
  }
  std::vector<int> sorted = loop;
  std::sort(sorted.begin(), sorted.end());
  return std::adjacent_find(sorted.begin(), sorted.end()) == sorted.end();
}

void check_distinct(Polygons& faces) {
  for (size_t f = 0; f < faces.size(); ++f) {
    if (!squeeze(faces[f])) {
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

// Greedy grid welding: each vertex joins the first earlier representative within `tol`. Returns for every
// input vertex the index of its representative (an input index). Expected O(V).
std::vector<int> weld(const std::vector<glm::dvec3>& p, double tol) {
  std::vector<int> rep(p.size());
  std::iota(rep.begin(), rep.end(), 0);
  if (!(tol > 0.0)) return rep;  // welding off
  std::unordered_multimap<std::uint64_t, int> grid;
  grid.reserve(p.size() * 2);
  for (size_t i = 0; i < p.size(); ++i) {
    int found = -1;
    detail::for_neighbour_cells(p[i], tol, [&](std::uint64_t key) {
      auto range = grid.equal_range(key);
      for (auto it = range.first; it != range.second && found < 0; ++it)
        if (glm::distance(p[it->second], p[i]) <= tol) found = it->second;
    });
    if (found >= 0) rep[i] = found;
    else grid.emplace(detail::cell_key(p[i], tol, 0, 0, 0), static_cast<int>(i));
  }
  return rep;
}

// Maps every directed edge (u -> v) to (face, position of u in the face). Fails on non-manifold edges,
// inconsistent orientation and boundary edges, in that order of precedence reversed for the user's sake:
// an open mesh is the most common problem and is reported first.
std::unordered_map<std::uint64_t, std::pair<int, int>> check_edges(const Polygons& faces) {
  std::unordered_map<std::uint64_t, std::pair<int, int>> directed;
  std::unordered_map<std::uint64_t, int> uses;  // undirected edge (min, max) -> number of faces
  size_t same_direction = 0;
  int example_u = -1, example_v = -1;
  for (size_t f = 0; f < faces.size(); ++f) {
    const auto& loop = faces[f];
    for (size_t i = 0; i < loop.size(); ++i) {
      const int u = loop[i], v = loop[(i + 1) % loop.size()];
      if (!directed.emplace(edge_key(u, v), std::make_pair(static_cast<int>(f), static_cast<int>(i))).second) {
        ++same_direction;
        example_u = u, example_v = v;
      }
      ++uses[edge_key(std::min(u, v), std::max(u, v))];
    }
  }
  size_t boundary = 0, crowded = 0;
  int bu = -1, bv = -1, cu = -1, cv = -1;
  for (const auto& [key, n] : uses) {
    const int u = static_cast<int>(key >> 32), v = static_cast<int>(key & 0xffffffffu);
    if (n == 1) ++boundary, bu = u, bv = v;
    if (n > 2) ++crowded, cu = u, cv = v;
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
  return directed;
}

// Every vertex's faces must form one fan (a disk around the vertex). O(sum of face sizes).
void check_fans(const Polygons& faces, const std::unordered_map<std::uint64_t, std::pair<int, int>>& directed,
                size_t n_vertices) {
  std::vector<int> degree(n_vertices, 0), start(n_vertices, -1);
  std::vector<std::uint64_t> first_edge(n_vertices);
  for (const auto& loop : faces)
    for (size_t i = 0; i < loop.size(); ++i) {
      const int v = loop[i];
      if (degree[v]++ == 0) first_edge[v] = edge_key(v, loop[(i + 1) % loop.size()]);
    }
  size_t bad = 0;
  int example = -1;
  for (size_t v = 0; v < n_vertices; ++v) {
    if (!degree[v]) continue;
    // Walk outgoing edges around v: (v->w) in face f, whose corner before v is u; next outgoing is (v->u).
    std::uint64_t e = first_edge[v];
    int steps = 0;
    do {
      const auto& [f, i] = directed.at(e);
      const auto& loop = faces[f];
      const int u = loop[(i + loop.size() - 1) % loop.size()];
      e = edge_key(static_cast<int>(v), u);
      ++steps;
    } while (e != first_edge[v] && steps <= degree[v]);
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
  for (const auto& loop : faces) {
    const glm::dvec3 a = p[loop[0]] - origin;
    for (size_t i = 1; i + 1 < loop.size(); ++i)
      six_v += glm::dot(a, glm::cross(p[loop[i]] - origin, p[loop[i + 1]] - origin));
  }
  return six_v / 6.0;
}

// Boundary loop of a group of faces, or empty when the group is not a disk with one boundary loop.
std::vector<int> group_loop(const std::vector<int>& members, const Polygons& faces, const std::vector<int>& group,
                            const std::unordered_map<std::uint64_t, std::pair<int, int>>& directed, int g) {
  std::unordered_map<int, int> next;  // boundary edge u -> v, keyed by u
  for (int f : members) {
    const auto& loop = faces[f];
    for (size_t i = 0; i < loop.size(); ++i) {
      const int u = loop[i], v = loop[(i + 1) % loop.size()];
      if (group[directed.at(edge_key(v, u)).first] == g) continue;  // interior edge of the group
      if (!next.emplace(u, v).second) return {};                  // the region is pinched at u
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

// Merges each set of neighbouring faces whose normals agree within `angle` into one polygon.
// Returns the new polygons and, for every old face, the index of the polygon it went into.
Polygons merge_coplanar(const std::vector<glm::dvec3>& p, const Polygons& faces,
                        const std::unordered_map<std::uint64_t, std::pair<int, int>>& directed, double angle,
                        std::vector<int>& into) {
  const int n = static_cast<int>(faces.size());
  std::vector<glm::dvec3> normal(n);
  for (int f = 0; f < n; ++f) normal[f] = newell(p, faces[f]);
  // Angles are compared as chords |a - b| = 2·sin(angle/2), which keep their precision for tiny angles
  // where cos(angle) rounds to 1. Below 1e-12 rad faces are coplanar up to double rounding: those are
  // always merged, since two faces with one normal are one face of the solid.
  angle = std::max(angle, 1e-12);
  auto close = [](const glm::dvec3& a, const glm::dvec3& b, double within) {
    return glm::length(a - b) <= 2 * std::sin(within / 2);
  };
  auto unit = [&](int f) { return glm::length(normal[f]) > 0 ? glm::normalize(normal[f]) : glm::dvec3(0.0); };
  UnionFind uf(n);
  {
    for (const auto& [key, fi] : directed) {
      const int u = static_cast<int>(key >> 32), v = static_cast<int>(key & 0xffffffffu);
      const int g = directed.at(edge_key(v, u)).first;
      if (fi.first < g && close(unit(fi.first), unit(g), angle)) uf.unite(fi.first, g);
    }
  }
  // A vertex whose whole star is flat within twice the tolerance joins all its faces, even where a pair of
  // them is just over the tolerance: merging only some of them would leave a reflex corner at the vertex.
  {
    std::unordered_map<int, std::vector<int>> star;
    for (const auto& [key, fi] : directed) star[static_cast<int>(key >> 32)].push_back(fi.first);
    for (const auto& [v, around] : star) {
      glm::dvec3 sum(0.0);
      for (int f : around) sum += unit(f);
      if (glm::length(sum) == 0) continue;
      const glm::dvec3 mean = glm::normalize(sum);
      bool flat = true;
      for (int f : around) flat = flat && close(unit(f), mean, 2 * angle);
      if (flat)
        for (int f : around) uf.unite(around[0], f);
    }
  }
  std::vector<int> group(n);
  std::vector<std::vector<int>> members(n);
  for (int f = 0; f < n; ++f) members[group[f] = uf.find(f)].push_back(f);
  Polygons out;
  into.assign(n, -1);
  for (int g = 0; g < n; ++g) {
    if (members[g].empty()) continue;
    std::vector<int> loop;
    if (members[g].size() > 1) {
      // A chain of small bends can join faces that are far from coplanar: keep such a group apart.
      glm::dvec3 sum(0.0);
      for (int f : members[g]) sum += normal[f];
      const glm::dvec3 mean = glm::normalize(sum);
      bool flat = true;
      for (int f : members[g]) flat = flat && close(unit(f), mean, 2 * angle);
      if (flat) loop = group_loop(members[g], faces, group, directed, g);
    }
    if (loop.empty()) {
      for (int f : members[g]) into[f] = static_cast<int>(out.size()), out.push_back(faces[f]);
    } else {
      for (int f : members[g]) into[f] = static_cast<int>(out.size());
      out.push_back(std::move(loop));
    }
  }
  return out;
}

// Drops vertices shared by exactly two faces that sit on a straight line between their neighbours: such a
// vertex is no corner of the solid, and would otherwise give degenerate (zero-angle) features.
void dissolve_straight(const std::vector<glm::dvec3>& p, Polygons& faces, double angle) {
  std::vector<std::vector<int>> around(p.size());
  for (size_t f = 0; f < faces.size(); ++f)
    for (int v : faces[f]) around[v].push_back(static_cast<int>(f));
  const double sin_tol = std::sin(std::max(angle, 1e-12));
  auto straight = [&](int u, int v, int w) {
    const glm::dvec3 a = p[v] - p[u], b = p[w] - p[v];
    return glm::dot(a, b) > 0 && glm::length(glm::cross(a, b)) <= sin_tol * glm::length(a) * glm::length(b);
  };
  for (size_t v = 0; v < p.size(); ++v) {
    if (around[v].size() != 2) continue;
    bool ok = true;
    for (int f : around[v]) {
      const auto& loop = faces[f];
      const size_t i = std::find(loop.begin(), loop.end(), static_cast<int>(v)) - loop.begin();
      ok = ok && loop.size() > 3 &&
           straight(loop[(i + loop.size() - 1) % loop.size()], static_cast<int>(v), loop[(i + 1) % loop.size()]);
    }
    if (!ok) continue;
    for (int f : around[v]) faces[f].erase(std::find(faces[f].begin(), faces[f].end(), static_cast<int>(v)));
    around[v].clear();
  }
}

size_t count_components(const Polygons& faces, size_t n_vertices) {
  UnionFind uf(static_cast<int>(n_vertices));
  std::vector<char> used(n_vertices, 0);
  for (const auto& loop : faces)
    for (int v : loop) uf.unite(loop[0], v), used[v] = 1;
  size_t n = 0;
  for (size_t v = 0; v < n_vertices; ++v) n += used[v] && uf.find(static_cast<int>(v)) == static_cast<int>(v);
  return n;
}

}  // namespace

Polyhedron::Polyhedron(const std::vector<double>& xyz, const std::vector<int>& face_sizes,
                       const std::vector<int>& face_indices, const PolyhedronOptions& options) {
  const std::vector<glm::dvec3> input = read_points(xyz);
  Polygons faces = read_faces(face_sizes, face_indices, static_cast<int>(input.size()));
  check_distinct(faces);
  diagonal_ = bbox_diagonal(input);
  if (!(diagonal_ > 0)) fail(GeometryProblem::kZeroVolume, "the polyhedron has zero volume (all vertices coincide)");

  // Weld, then drop faces that welding collapsed (slivers thinner than the weld distance).
  const std::vector<int> rep = weld(input, options.weld_distance * diagonal_);
  std::vector<int> kept;  // kept face -> input face
  Polygons welded;
  for (size_t f = 0; f < faces.size(); ++f) {
    std::vector<int> loop = faces[f];
    for (int& v : loop) v = rep[v];
    if (squeeze(loop)) welded.push_back(std::move(loop)), kept.push_back(static_cast<int>(f));
  }
  if (welded.empty()) fail(GeometryProblem::kZeroVolume, "the polyhedron has zero volume (every face collapsed)");

  const auto directed = check_edges(welded);
  check_fans(welded, directed, input.size());
  const glm::dvec3 origin = input[welded[0][0]];
  const double volume = signed_volume(input, welded, origin);
  // Below this the solid is flat up to double rounding of the coordinates (relative 1e-9 of diagonal³).
  const double flat = 1e-9 * diagonal_ * diagonal_ * diagonal_;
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
  volume_ = volume;

  std::vector<int> into;
  Polygons merged = merge_coplanar(input, welded, directed, options.coplanar_angle, into);
  dissolve_straight(input, merged, options.coplanar_angle);

  // Compact the vertices that remain, in input order.
  std::vector<int> compact(input.size(), -1);
  for (const auto& loop : merged)
    for (int v : loop) compact[v] = 0;
  for (size_t v = 0; v < input.size(); ++v)
    if (compact[v] == 0) compact[v] = static_cast<int>(mesh_.add_vertex(Mesh::Point(input[v].x, input[v].y, input[v].z)).idx());
  vertex_map_.resize(input.size());
  for (size_t v = 0; v < input.size(); ++v) vertex_map_[v] = compact[rep[v]];
  face_map_.assign(faces.size(), -1);
  for (size_t k = 0; k < kept.size(); ++k) face_map_[kept[k]] = into[k];

  std::vector<glm::dvec3> points(mesh_.n_vertices());
  for (size_t v = 0; v < input.size(); ++v)
    if (compact[v] >= 0) points[compact[v]] = input[v];
  for (auto& loop : merged) {
    std::vector<Mesh::VertexHandle> handles;
    for (int& v : loop) v = compact[v], handles.emplace_back(v);
    if (!mesh_.add_face(handles).is_valid())
      fail(GeometryProblem::kNotManifold, "the polyhedron is not 2-manifold after merging coplanar faces");
    const glm::dvec3 n = newell(points, loop);
    normals_.push_back(glm::length(n) > 0 ? glm::normalize(n) : n);
  }

  // Convex: one component of sphere topology whose edges and face corners all bend outward (or are flat
  // within the coplanar tolerance). The Gauss map checks the same exactly before the convex PIP uses it.
  const double sin_tol = std::sin(std::max(options.coplanar_angle, 1e-12));
  const long euler = static_cast<long>(mesh_.n_vertices()) - static_cast<long>(mesh_.n_edges()) + static_cast<long>(mesh_.n_faces());
  convex_ = euler == 2 && count_components(merged, points.size()) == 1;
  for (auto h : mesh_.halfedges()) {
    if (!convex_) break;
    const glm::dvec3 a = points[mesh_.from_vertex_handle(h).idx()], b = points[mesh_.to_vertex_handle(h).idx()];
    const glm::dvec3 nf = normals_[mesh_.face_handle(h).idx()];
    const glm::dvec3 ng = normals_[mesh_.opposite_face_handle(h).idx()];
    convex_ = glm::dot(glm::cross(nf, ng), b - a) >= -sin_tol * glm::length(b - a);
    const glm::dvec3 c = points[mesh_.to_vertex_handle(mesh_.next_halfedge_handle(h)).idx()];
    convex_ = convex_ && glm::dot(glm::cross(b - a, c - b), nf) >= -sin_tol * glm::length(b - a) * glm::length(c - b);
  }
}

glm::dvec3 Polyhedron::vertex(int v) const {
  const auto& q = mesh_.point(Mesh::VertexHandle(v));
  return {q[0], q[1], q[2]};
}

std::vector<int> Polyhedron::face_sizes() const {
  std::vector<int> sizes;
  for (auto f : mesh_.faces()) sizes.push_back(static_cast<int>(mesh_.valence(f)));
  return sizes;
}

std::vector<int> Polyhedron::face_indices() const {
  std::vector<int> out;
  for (auto f : mesh_.faces()) {
    // Start at the face's first halfedge and follow next(): the loop order of the face as it was added.
    auto h0 = mesh_.halfedge_handle(f), h = h0;
    do {
      out.push_back(mesh_.from_vertex_handle(h).idx());
      h = mesh_.next_halfedge_handle(h);
    } while (h != h0);
  }
  return out;
}

}  // namespace pip
