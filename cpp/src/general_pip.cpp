// General PIP: the locally supporting tentative faces L of paper section 4.1, in any position.
//
// A feature x of A (face, edge or vertex) supports direction n locally when n lies in the relative
// interior of x's locally supporting set: the point N_f of a face, the open arc between the two face normals
// of a convex edge, the open normal cone of a vertex whose star bends outward. The faces of L are the sums
// x ⊕ y of features of A and B that support one common n, with dim x + dim y >= 2: F⊕V, V⊕F, F⊕E, E⊕F,
// F⊕F and the E⊕E faces of crossing arcs. Every sum of boundary features lies in C(t) (guarantee a); a
// flat piece of ∂C(t) with normal n is a sum of points of A and B at which n supports A and B locally,
// and those lie in the closures of such features (guarantee b).
//
// Faces of two parallel polygons, or of a polygon and a parallel edge, are one polygon (a 2D Minkowski sum)
// when both are convex, and a covering set of pieces otherwise (translated copies and edge parallelograms).
// All decisions are exact predicates on the snapped normals and edge directions (exact.hpp).
#include <algorithm>
#include <cmath>
#include <type_traits>
#include <unordered_map>

#include <glm/geometric.hpp>

#include "exact.hpp"
#include "gauss_map.hpp"
#include "local_support.hpp"
#include "sphere_index.hpp"
#include "pip/pip.hpp"

namespace pip {
namespace detail {
namespace {

class Builder {
 public:
  Builder(const Polyhedron& a, const Polyhedron& b) : a_(a), b_(b) {}

  /// The 2D Minkowski sum of two convex loops in the plane with normal n: their edges merged by angle
  /// about n (exact), parallel edges merged into one. `a_first` says which loop holds A's vertices.
  void add_convex_sum(const IVec3& n, const Loop& p, const Loop& q, bool a_first, FaceKind kind,
                      std::array<int, 2> src, const glm::dvec3& normal) {
    const Loop& la = a_first ? p : q;
    const Loop& lb = a_first ? q : p;
    if (la.dirs.empty() || lb.dirs.empty()) {  // a polygon and a point: a translated copy
      loop_.clear();
      const Loop& poly = la.dirs.empty() ? lb : la;
      for (int v : poly.ids) loop_.push_back(la.dirs.empty() ? vertex(la.ids[0], v) : vertex(v, lb.ids[0]));
      return emit(kind, src, normal);
    }
    const IVec3 r = la.dirs[0];
    auto half = [&](const IVec3& d) {
      const int o = orient(n, r, d);
      return (o > 0 || (o == 0 && sign_dot(r, d) > 0)) ? 0 : 1;
    };
    auto before = [&](const IVec3& x, const IVec3& y) {  // x comes strictly before y, counter-clockwise from r
      const int hx = half(x), hy = half(y);
      return hx != hy ? hx < hy : orient(n, x, y) > 0;
    };
    size_t j0 = 0;  // B's edge that comes first from r
    for (size_t j = 1; j < lb.dirs.size(); ++j)
      if (before(lb.dirs[j], lb.dirs[j0])) j0 = j;
    const size_t na = la.dirs.size(), nb = lb.dirs.size();
    size_t i = 0, j = 0;
    loop_.clear();
    while (i < na || j < nb) {
      loop_.push_back(vertex(la.ids[i % na], lb.ids[(j0 + j) % nb]));
      const IVec3& da = la.dirs[i % na];
      const IVec3& db = lb.dirs[(j0 + j) % nb];
      if (j >= nb || (i < na && before(da, db))) ++i;
      else if (i >= na || before(db, da)) ++j;
      else ++i, ++j;  // parallel edges: one edge of the sum
    }
    emit(kind, src, normal);
  }

  /// A parallelogram a_edge ⊕ b_edge, oriented to agree with `toward`. Edges parallel within
  /// kParallelAngle (a model and its copy turned by 90° in float32) make a sliver of no area, which adds
  /// nothing to the covering: none is made.
  void add_parallelogram(int fa, int ta, int fb, int tb, FaceKind kind, std::array<int, 2> src,
                         const glm::dvec3& toward) {
    const glm::dvec3 da = a_.vertex(ta) - a_.vertex(fa), db = b_.vertex(tb) - b_.vertex(fb);
    glm::dvec3 n = glm::cross(da, db);
    if (glm::length(n) <= std::sin(kParallelAngle) * glm::length(da) * glm::length(db)) return;
    n = glm::normalize(n);
    if (glm::dot(n, toward) >= 0) loop_ = {vertex(fa, fb), vertex(ta, fb), vertex(ta, tb), vertex(fa, tb)};
    else loop_ = {vertex(fa, fb), vertex(fa, tb), vertex(ta, tb), vertex(ta, fb)}, n = -n;
    emit(kind, src, n);
  }

  Pip take() { return std::move(out_); }

 private:
  int vertex(int va, int vb) {
    const std::uint64_t key = (static_cast<std::uint64_t>(va) << 32) | static_cast<std::uint32_t>(vb);
    auto [it, fresh] = ids_.emplace(key, static_cast<int>(out_.v0.size()));
    if (fresh) out_.v0.push_back(a_.vertex(va)), out_.v1.push_back(b_.vertex(vb)), out_.sources.push_back({va, vb});
    return it->second;
  }

  void emit(FaceKind kind, std::array<int, 2> src, const glm::dvec3& normal) {
    if (loop_.size() < 3) return;  // a degenerate sum (parallel segments): no area
    out_.face_sizes.push_back(static_cast<int>(loop_.size()));
    out_.face_indices.insert(out_.face_indices.end(), loop_.begin(), loop_.end());
    out_.face_kinds.push_back(kind);
    out_.face_sources.push_back(src);
    out_.face_normals.push_back(normal);
  }

  const Polyhedron& a_;
  const Polyhedron& b_;
  Pip out_;
  std::unordered_map<std::uint64_t, int> ids_;
  std::vector<int> loop_;
};

/// The sum of a face (loop p, of side `p_is_a`) and a parallel feature q: one polygon when both are convex,
/// else covering pieces: p ⊕ each vertex of q, each vertex of p ⊕ q when q is a face, and the
/// parallelograms of every pair of non-parallel edges.
void add_parallel_sum(Builder& out, const IVec3& n, const Loop& p, bool p_convex, const Loop& q, bool q_convex,
                      bool p_is_a, FaceKind kind, std::array<int, 2> src, const glm::dvec3& normal) {
  if (p_convex && q_convex) return out.add_convex_sum(n, p, q, p_is_a, kind, src, normal);
  for (int v : q.ids) out.add_convex_sum(n, p, point_loop(v), p_is_a, kind, src, normal);
  if (q.ids.size() > 2)
    for (int v : p.ids) out.add_convex_sum(n, point_loop(v), q, p_is_a, kind, src, normal);
  const size_t np = p.ids.size(), nq = q.ids.size();
  for (size_t i = 0; i < np; ++i)
    for (size_t j = 0; j < (nq == 2 ? 1 : nq); ++j) {
      const int p0 = p.ids[i], p1 = p.ids[(i + 1) % np], q0 = q.ids[j], q1 = q.ids[(j + 1) % nq];
      if (p_is_a) out.add_parallelogram(p0, p1, q0, q1, kind, src, normal);
      else out.add_parallelogram(q0, q1, p0, p1, kind, src, normal);
    }
}

/// Faces of one side: every face f of `m` (side `is_a`) with the features of `o` that support N_f, among
/// the candidates `near` gives.
template <class Candidates>
void faces_of_side(Builder& out, const GaussMap& m, const Features& fm, const GaussMap& o, const Features& fo,
                   const Candidates& near, bool is_a) {
  std::vector<int> found;
  for (int f = 0; f < m.num_faces(); ++f) {
    const IVec3& n = m.normal[f];
    const glm::dvec3& unit = m.unit[f];
    const Loop lf = face_loop(m, f);
    auto src = [&](int other) { return is_a ? std::array<int, 2>{f, other} : std::array<int, 2>{other, f}; };
    near.vertices_near(n, found);
    for (int v : found)
      if (in_open_cone(o, fo, v, n))
        out.add_convex_sum(n, lf, point_loop(v), is_a, is_a ? FaceKind::kFV : FaceKind::kVF, src(v), unit);
    near.edges_near(n, found);
    for (int e : found)
      if (on_open_arc(o, fo, e, n))
        add_parallel_sum(out, n, lf, fm.convex_face[f], edge_loop(o, e), true, is_a, is_a ? FaceKind::kFE : FaceKind::kEF,
                         src(e), unit);
    if (!is_a) continue;  // F⊕F once, from A's side
    near.faces_near(n, found);
    for (int g : found)
      if (same_point(o.normal[g], n))
        add_parallel_sum(out, n, lf, fm.convex_face[f], face_loop(o, g), fo.convex_face[g], true, FaceKind::kFF, src(g), unit);
  }
}

/// E⊕E faces of convex edges whose arcs cross, among the candidates `near` gives.
template <class Candidates>
void edge_edge_faces(Builder& out, const GaussMap& ma, const Features& fa, const GaussMap& mb, const Features& fb,
                     const Candidates& near) {
  std::vector<int> found;
  for (int ea = 0; ea < ma.num_halfedges() / 2; ++ea) {
    if (!fa.convex_edge[ea]) continue;
    const int ha = 2 * ea;
    const IVec3 &p = ma.normal[ma.face[ha]], &q = ma.normal[ma.across(ha)];
    const glm::dvec3 mid = ma.unit[ma.face[ha]] + ma.unit[ma.across(ha)];
    near.edges_along(p, q, found);
    for (int eb : found) {
      if (!fb.convex_edge[eb]) continue;
      const int hb = 2 * eb;
      if (!proper_crossing(p, q, mb.normal[mb.face[hb]], mb.normal[mb.across(hb)])) continue;
      // The face's normal is the crossing point, which lies on A's arc (shorter than a half circle).
      out.add_parallelogram(ma.from(ha), ma.to[ha], mb.from(hb), mb.to[hb], FaceKind::kEE, {ea, eb}, mid);
    }
  }
}

}  // namespace
}  // namespace detail

namespace {

template <class Index>
Pip general_with(const Polyhedron& a, const Polyhedron& b, bool indexed) {
  using namespace detail;
  const GaussMap ma = build_gauss_map(a);
  GaussMap mb = build_gauss_map(b);
  weld_to(ma, mb);
  const Features fa = classify(ma), fb = classify(mb);
  Builder out(a, b);
  if constexpr (std::is_same_v<Index, SphereIndex>) {
    const SphereIndex in_a(ma, fa, cell_size(ma, fa), false), in_b(mb, fb, cell_size(mb, fb));
    faces_of_side(out, ma, fa, mb, fb, in_b, true);
    faces_of_side(out, mb, fb, ma, fa, in_a, false);
    edge_edge_faces(out, ma, fa, mb, fb, in_b);
  } else {
    faces_of_side(out, ma, fa, mb, fb, AllCandidates(mb), true);
    faces_of_side(out, mb, fb, ma, fa, AllCandidates(ma), false);
    edge_edge_faces(out, ma, fa, mb, fb, AllCandidates(mb));
  }
  (void)indexed;
  Pip pip = out.take();
  pip.exact = false;
  pip.method = Method::kGeneral;
  return pip;
}

}  // namespace

Pip interpolate_general(const Polyhedron& a, const Polyhedron& b) {
  // Below some 30,000 candidate pairs, testing them all is faster than building the index (torus 24×12 ⊕
  // cube: 0.35 ms against 0.42 ms); above, the index wins, more and more (torus 24×12 ⊕ torus 24×12: 1.4 ms
  // against 6.6 ms; 10,000 ⊕ 504 faces: 21 ms against 470 ms).
  const double pairs = double(a.num_faces()) * (b.num_vertices() + b.num_edges() + b.num_faces()) +
                       double(b.num_faces()) * (a.num_vertices() + a.num_edges()) + double(a.num_edges()) * b.num_edges();
  return pairs < kIndexAbovePairs ? interpolate_general_brute_force(a, b) : interpolate_general_indexed(a, b);
}

Pip interpolate_general_indexed(const Polyhedron& a, const Polyhedron& b) {
  return general_with<detail::SphereIndex>(a, b, true);
}

Pip interpolate_general_brute_force(const Polyhedron& a, const Polyhedron& b) {
  return general_with<detail::AllCandidates>(a, b, false);
}

}  // namespace pip
