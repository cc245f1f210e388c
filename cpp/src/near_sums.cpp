// The exact sums the exact solid needs where the general method decided within a tolerance (near_sums.hpp).
//
// Why. general.cpp decides which features support a direction on a Gauss map whose normals are snapped (2^-26 of
// the extent) and welded where parallel within kParallelAngle, and a Polyhedron merges faces coplanar within
// kCoplanarAngle. On float32 data (every Blender mesh) this matters: a torus's quads are bent by ~1e-8, its
// rings' edges tilted by ~1e-8 against a cube's faces, and the superset then holds an edge ⊕ face where the exact
// sum has a vertex ⊕ face and strips edge ⊕ edge 1e-8 wide, far above the weld. Cutting is exact, so the solid
// needs only that the superset cover ∂C(t) with sums of points of the two boundaries; near such a tie it is
// covered by the sums of the features involved and their neighbours near the face's plane:
//   ∂(A ⊕ B) ⊆ ∪ over triangles T, U of ∂A, ∂B of ∂(T ⊕ U), and ∂(T ⊕ U) is covered by the sums
//   vertex ⊕ triangle, triangle ⊕ vertex and edge ⊕ edge (a flat T ⊕ U, or segment ⊕ triangle, is the union of
//   the copies at its ends and the sweeps of its edges);
// a boundary point near the face lies in such a sum of features that support a direction near the face's normal.
#include "near_sums.hpp"

#include <algorithm>
#include <array>
#include <cstdint>
#include <glm/geometric.hpp>
#include <map>
#include <stdexcept>
#include <unordered_map>

#include "self_intersection.hpp"

namespace pip::detail {
namespace {

/// A point is clearly in front of a plane through a feature when it is farther than this fraction of its distance
/// from the feature (double rounding of float data is near 1e-16 of it).
constexpr double kClearly = 1e-9;

bool clearly_in_front(const glm::dvec3& d, const glm::dvec3& m) {
  const double lm = glm::length(m);
  return lm > 0 && glm::dot(d, m) > kClearly * glm::length(d) * lm;
}

/// A neighbour within this angle of a face's plane (seen from a vertex of its feature) may support the face's
/// normal exactly: five times the general method's tolerances (kParallelAngle, kCoplanarAngle).
constexpr double kNearAngle = 1e-4;

/// One shape as the triangles of its faces (polygon_triangles: those the membership test uses), with each
/// vertex's neighbours along their edges (diagonals too) and the triangles at each vertex.
struct Side {
  std::vector<glm::dvec3> points;
  std::vector<std::array<int, 3>> triangles;
  std::vector<int> triangle_face;
  std::vector<std::vector<int>> neighbours, triangles_at;
  std::vector<std::vector<int>> face_vertices;  // sorted

  explicit Side(const Polyhedron& p)
      : points(p.num_vertices()),
        neighbours(p.num_vertices()),
        triangles_at(p.num_vertices()),
        face_vertices(p.num_faces()) {
    for (int v = 0; v < p.num_vertices(); ++v) points[v] = p.vertex(v);
    const std::vector<int> sizes = p.face_sizes(), index = p.face_indices();
    std::vector<int> offset{0}, names;
    for (size_t f = 0; f < sizes.size(); ++f) {
      offset.push_back(offset.back() + sizes[f]), names.push_back(static_cast<int>(f));
      face_vertices[f].assign(index.begin() + offset[f], index.begin() + offset[f + 1]);
      std::sort(face_vertices[f].begin(), face_vertices[f].end());
    }
    for (const MeshTriangle& t : polygon_triangles({points, offset, index, names})) {
      for (int k = 0; k < 3; ++k) {
        neighbours[t.v[k]].push_back(t.v[(k + 1) % 3]), neighbours[t.v[k]].push_back(t.v[(k + 2) % 3]);
        triangles_at[t.v[k]].push_back(static_cast<int>(triangles.size()));
      }
      triangles.push_back(t.v), triangle_face.push_back(t.face);
    }
    for (auto& n : neighbours) std::sort(n.begin(), n.end()), n.erase(std::unique(n.begin(), n.end()), n.end());
  }

  /// The vertices of the face holding all of `vs` (sorted), or none.
  const std::vector<int>* face_with(const std::vector<int>& vs) const {
    for (int t : triangles_at[vs.front()]) {
      const std::vector<int>& f = face_vertices[triangle_face[t]];
      if (std::includes(f.begin(), f.end(), vs.begin(), vs.end())) return &f;
    }
    return nullptr;
  }

  /// The feature `vs` (a vertex, an edge's ends or a face's corners; all of the face when dim is 2) and the
  /// neighbours of its vertices within kNearAngle of the plane of normal n or in front of it; `grown` tells
  /// whether there were such neighbours. Sorted.
  std::vector<int> near(std::vector<int> vs, int dim, const glm::dvec3& n, bool& grown) const {
    if (dim == 2)
      if (const std::vector<int>* f = face_with(vs)) vs = *f;
    std::vector<int> out = vs;
    for (int v : vs)
      for (int w : neighbours[v]) {
        const glm::dvec3 d = points[w] - points[v];
        const double along = glm::dot(d, n), length = glm::length(d);
        // Exactly in the plane is a tie the general method saw too (its normals are exact for planar input);
        // within 1e-12 is rounding of n.
        if (along >= -kNearAngle * length && std::abs(along) > 1e-12 * length) out.push_back(w), grown = true;
      }
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
    return out;
  }

  /// The triangles with all corners in `vs` (sorted) and the edges (ends in order) of all triangles at them
  /// with both ends in `vs`.
  void features(const std::vector<int>& vs, std::vector<int>& tris, std::vector<std::array<int, 2>>& edges) const {
    tris.clear(), edges.clear();
    auto in = [&](int v) { return std::binary_search(vs.begin(), vs.end(), v); };
    for (int v : vs)
      for (int t : triangles_at[v]) {
        const std::array<int, 3>& c = triangles[t];
        if (in(c[0]) && in(c[1]) && in(c[2])) tris.push_back(t);
      }
    std::sort(tris.begin(), tris.end());
    tris.erase(std::unique(tris.begin(), tris.end()), tris.end());
    for (int v : vs)
      for (int w : neighbours[v])
        if (v < w && in(w)) edges.push_back({v, w});
  }

  /// Whether the vertex may support direction m locally: no neighbour clearly in front of it (by more than
  /// kClearly of their distance: a doubtful one keeps the sum).
  bool vertex_supports(int v, const glm::dvec3& m) const {
    for (int w : neighbours[v])
      if (clearly_in_front(points[w] - points[v], m)) return false;
    return true;
  }

  /// Whether the edge v w may support direction m locally: the third corners of the triangles at it not clearly
  /// in front.
  bool edge_supports(int v, int w, const glm::dvec3& m) const {
    for (int t : triangles_at[v])
      for (int c : triangles[t])
        if (c != v && c != w && std::count(triangles[t].begin(), triangles[t].end(), w) &&
            clearly_in_front(points[c] - points[v], m))
          return false;
    return true;
  }

  glm::dvec3 triangle_normal(int t) const {
    const std::array<int, 3>& c = triangles[t];
    return glm::cross(points[c[1]] - points[c[0]], points[c[2]] - points[c[0]]);
  }
};

/// Builds the family with the added faces: vertices by their pair of sources, faces once each.
class Builder {
 public:
  Builder(const Combination& family, const Side& a, const Side& b) : a_(a), b_(b), m_(family.num_vertices()) {
    out_.family = family;
    out_.family.controls.clear();
    out_.family.exact = false;
    for (int v = 0; v < m_; ++v) {
      a_controls_.push_back(family.controls[v]), b_controls_.push_back(family.controls[m_ + v]);
      pair_.emplace(key(family.sources[2 * v], family.sources[2 * v + 1]), v);
    }
    for (int f = 0; f < static_cast<int>(family.face_sizes.size()); ++f) out_.parent.push_back(f);
  }

  /// A face of vertex pairs (a's vertex, b's vertex), corners counter-clockwise about `normal`.
  template <size_t N>
  void add(const std::array<std::array<int, 2>, N>& corners, const glm::dvec3& normal, std::int8_t da, std::int8_t db,
           int parent) {
    std::array<int, N> ids;
    for (size_t i = 0; i < N; ++i) ids[i] = vertex(corners[i][0], corners[i][1]);
    std::vector<int> canonical(ids.begin(), ids.end());
    std::rotate(canonical.begin(), std::min_element(canonical.begin(), canonical.end()), canonical.end());
    if (!made_.emplace(canonical, parent).second) return;
    Combination& c = out_.family;
    c.face_sizes.push_back(static_cast<int>(N));
    c.face_indices.insert(c.face_indices.end(), ids.begin(), ids.end());
    c.face_normals.push_back(glm::length(normal) > 0 ? glm::normalize(normal) : c.face_normals[parent]);
    c.face_dims.insert(c.face_dims.end(), {da, db});
    c.face_features.insert(c.face_features.end(), {-1, -1});
    out_.parent.push_back(parent);
  }

  NearSums take() {
    Combination& c = out_.family;
    c.controls = std::move(a_controls_);
    c.controls.insert(c.controls.end(), b_controls_.begin(), b_controls_.end());
    return std::move(out_);
  }

 private:
  std::int64_t key(int va, int vb) const { return static_cast<std::int64_t>(va) * (1 << 30) + vb; }

  int vertex(int va, int vb) {
    auto [it, fresh] = pair_.emplace(key(va, vb), static_cast<int>(a_controls_.size()));
    if (fresh) {
      a_controls_.push_back(a_.points[va]), b_controls_.push_back(b_.points[vb]);
      out_.family.sources.insert(out_.family.sources.end(), {va, vb});
    }
    return it->second;
  }

  const Side &a_, &b_;
  const int m_;
  NearSums out_;
  std::vector<glm::dvec3> a_controls_, b_controls_;
  std::unordered_map<std::int64_t, int> pair_;
  std::map<std::vector<int>, int> made_;
};

/// The sums of the near features of face f (vertex ⊕ triangle, triangle ⊕ vertex, edge ⊕ edge) into `out`.
/// An edge ⊕ edge parallelogram faces the way of f's normal; when its plane is far from that (nearly parallel
/// edges: a strip whose normal the edges hardly fix), it is added facing both ways, and classifying keeps the
/// one whose front is outside.
void add_sums(const Side& a, const Side& b, const std::vector<int>& na, const std::vector<int>& nb, const glm::dvec3& n,
              int f, Builder& out) {
  std::vector<int> ta, tb;
  std::vector<std::array<int, 2>> ea, eb;
  a.features(na, ta, ea), b.features(nb, tb, eb);
  // A sum can be on ∂C(t) facing m only where both features support m locally; those that clearly do not are
  // left out (a point in front of one lies inside the sum of its feature and that neighbour's edge, in C(t)).
  for (int v : na)
    for (int t : tb)
      if (const glm::dvec3 m = b.triangle_normal(t); a.vertex_supports(v, m)) {
        const std::array<int, 3>& c = b.triangles[t];
        out.add<3>({{{v, c[0]}, {v, c[1]}, {v, c[2]}}}, m, 0, 2, f);
      }
  for (int t : ta)
    for (int w : nb)
      if (const glm::dvec3 m = a.triangle_normal(t); b.vertex_supports(w, m)) {
        const std::array<int, 3>& c = a.triangles[t];
        out.add<3>({{{c[0], w}, {c[1], w}, {c[2], w}}}, m, 2, 0, f);
      }
  for (const auto& [a0, a1] : ea)
    for (const auto& [b0, b1] : eb) {
      const glm::dvec3 normal = glm::cross(a.points[a1] - a.points[a0], b.points[b1] - b.points[b0]);
      const double along = glm::dot(normal, n), length = glm::length(normal);
      auto supports = [&](const glm::dvec3& m) { return a.edge_supports(a0, a1, m) && b.edge_supports(b0, b1, m); };
      if (along >= -0.5 * length && supports(normal))
        out.add<4>({{{a0, b0}, {a1, b0}, {a1, b1}, {a0, b1}}}, normal, 1, 1, f);
      if (along <= 0.5 * length && supports(-normal))
        out.add<4>({{{a0, b0}, {a0, b1}, {a1, b1}, {a1, b0}}}, -normal, 1, 1, f);
    }
}

}  // namespace

NearSums with_near_sums(const Polyhedron& a_shape, const Polyhedron& b_shape, const Combination& family,
                        const std::vector<char>& planar) {
  if (family.k != 2) throw std::invalid_argument("with_near_sums: the family must be of two shapes");
  const Side a(a_shape), b(b_shape);
  const int m = family.num_vertices(), faces = static_cast<int>(family.face_sizes.size());
  for (int s : family.sources)
    if (s < 0) return Builder(family, a, b).take();  // sources unknown: the family as it is
  for (int v = 0; v < m; ++v)
    if (family.sources[2 * v] >= a_shape.num_vertices() || family.sources[2 * v + 1] >= b_shape.num_vertices())
      throw std::invalid_argument("with_near_sums: a source is not a vertex of its shape");
  Builder out(family, a, b);
  std::vector<char> replaced(faces, 0);
  std::vector<int> va, vb;
  for (int f = 0, first = 0; f < faces; first += family.face_sizes[f++]) {
    va.clear(), vb.clear();
    for (int k = first; k < first + family.face_sizes[f]; ++k)
      va.push_back(family.sources[2 * family.face_indices[k]]),
          vb.push_back(family.sources[2 * family.face_indices[k] + 1]);
    for (auto* vs : {&va, &vb})
      std::sort(vs->begin(), vs->end()), vs->erase(std::unique(vs->begin(), vs->end()), vs->end());
    const glm::dvec3& n = family.face_normals[f];
    bool grown = false;
    const std::vector<int> na = a.near(va, family.face_dims[2 * f], n, grown);
    const std::vector<int> nb = b.near(vb, family.face_dims[2 * f + 1], n, grown);
    if (planar[f] && !grown) continue;
    replaced[f] = !planar[f];
    add_sums(a, b, na, nb, n, f, out);
  }
  NearSums sums = out.take();
  // The faces replaced keep their places (numbers) with no corners: callers skip faces of fewer than 3.
  Combination& c = sums.family;
  std::vector<int> sizes, index;
  for (int f = 0, first = 0; f < static_cast<int>(c.face_sizes.size()); first += c.face_sizes[f++]) {
    const bool gone = f < faces && replaced[f];
    sizes.push_back(gone ? 0 : c.face_sizes[f]);
    if (!gone)
      index.insert(index.end(), c.face_indices.begin() + first, c.face_indices.begin() + first + c.face_sizes[f]);
  }
  c.face_sizes = std::move(sizes), c.face_indices = std::move(index);
  return sums;
}

}  // namespace pip::detail
