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
#include "grid.hpp"
#include "overlay.hpp"
#include "pip/pip.hpp"

namespace pip {
namespace detail {
namespace {

IVec3 neg(const IVec3& v) { return {-v.x, -v.y, -v.z}; }

IVec3 ivec(const ICross& c) {
  return {static_cast<std::int64_t>(c.x), static_cast<std::int64_t>(c.y), static_cast<std::int64_t>(c.z)};
}

/// What of a polyhedron can support a direction locally.
struct Features {
  std::vector<char> convex_edge;    // per edge: its two faces bend outward (and are not parallel)
  std::vector<char> flat_edge;      // per edge: its two faces have one normal (a flat annulus left unmerged)
  std::vector<char> convex_corner;  // per vertex: every face corner at it is convex
  std::vector<char> convex_vertex;  // per vertex: locally convex (convex edges and corners, normals wind once)
  std::vector<char> convex_face;    // per face: every corner is convex (a convex polygon)
};

// Corner of face(h) at from(h): the incoming edge prev(h) and the outgoing h turn left about the normal.
bool corner_convex(const GaussMap& m, int h) {
  return sign_dot(ivec(cross(m.dir[m.prev[h]], m.dir[h])), m.normal[m.face[h]]) > 0;
}

/// All edges at v convex (or flat) and the face normals around v turning once, counter-clockwise, about their mean
/// (the turning is an integer number of turns: double angles decide it safely).
bool normals_wind_once(const GaussMap& m, const Features& f, int v) {
  glm::dvec3 mean(0.0);
  const int h0 = m.vertex_out[v];
  for (int h = h0;;) {
    if (!f.convex_edge[h / 2] && !f.flat_edge[h / 2]) return false;
    mean += m.unit[m.face[h]];
    if ((h = m.rotate(h)) == h0) break;
  }
  if (glm::length(mean) == 0) return false;
  mean = glm::normalize(mean);
  double turn = 0;
  for (int h = h0;;) {
    const int g = m.rotate(h);
    const glm::dvec3 a = m.unit[m.face[h]] - glm::dot(m.unit[m.face[h]], mean) * mean;
    const glm::dvec3 b = m.unit[m.face[g]] - glm::dot(m.unit[m.face[g]], mean) * mean;
    turn += std::atan2(glm::dot(glm::cross(a, b), mean), glm::dot(a, b));
    if ((h = g) == h0) break;
  }
  return std::abs(turn - 2 * M_PI) < 1.0;
}

Features classify(const GaussMap& m) {
  Features f;
  f.convex_edge.resize(m.num_halfedges() / 2);
  f.flat_edge.resize(m.num_halfedges() / 2);
  for (int h = 0; h < m.num_halfedges(); h += 2) {
    const IVec3 &nf = m.normal[m.face[h]], &ng = m.normal[m.across(h)];
    const ICross c = cross(nf, ng);
    f.convex_edge[h / 2] = !is_zero(c) && exact_sign_dot(m.dir[h], c) > 0;
    f.flat_edge[h / 2] = same_point(nf, ng);
  }
  f.convex_corner.assign(m.num_vertices(), 1);
  f.convex_face.assign(m.num_faces(), 1);
  for (int h = 0; h < m.num_halfedges(); ++h)
    if (!corner_convex(m, h)) f.convex_corner[m.from(h)] = 0, f.convex_face[m.face[h]] = 0;
  f.convex_vertex.resize(m.num_vertices());
  for (int v = 0; v < m.num_vertices(); ++v) f.convex_vertex[v] = f.convex_corner[v] && normals_wind_once(m, f, v);
  return f;
}

/// n lies in the locally supporting cone of vertex v. For a locally convex vertex that is the convex
/// spherical polygon of the normals of its faces, and n must lie strictly inside it: decided with the same
/// normals as the edges' arcs, so that vertex and edge tests agree where rounding left faces a hair off
/// planar. A vertex with a reflex edge can still support an open set of directions (the top ring of a
/// torus supports up, tilted outward); there no edge may leave v above the plane with normal n (edges in
/// the plane are allowed: the ring's own edges are horizontal) and the star must wind counter-clockwise
/// about n seen from outside, so that the solid is below (a pit's star winds the other way). The winding
/// is an integer, so double angles decide it safely; an edge along n projects to nothing and is left out.
bool in_open_cone(const GaussMap& m, const Features& f, int v, const IVec3& n) {
  if (!f.convex_corner[v]) return false;
  const int h0 = m.vertex_out[v];
  if (f.convex_vertex[v]) {
    for (int h = h0;;) {
      const int g = m.rotate(h);
      const IVec3 &a = m.normal[m.face[h]], &b = m.normal[m.face[g]];
      if (!same_point(a, b) && orient(a, b, n) <= 0) return false;  // a flat edge is no side of the cone
      if ((h = g) == h0) return true;
    }
  }
  bool below = false;
  for (int h = h0;;) {
    const int s = sign_dot(n, m.dir[h]);
    if (s > 0) return false;
    below = below || s < 0;
    if ((h = m.rotate(h)) == h0) break;
  }
  if (!below) return false;  // the whole star in the plane: its faces cover it
  const glm::dvec3 axis = glm::normalize(glm::dvec3(double(n.x), double(n.y), double(n.z)));
  std::vector<glm::dvec3> flat;
  for (int h = h0;;) {
    const glm::dvec3 d(double(m.dir[h].x), double(m.dir[h].y), double(m.dir[h].z));
    const glm::dvec3 q = d - glm::dot(d, axis) * axis;
    if (glm::length(q) > 1e-12 * glm::length(d)) flat.push_back(q);
    if ((h = m.rotate(h)) == h0) break;
  }
  double turn = 0;
  for (size_t i = 0; i < flat.size(); ++i) {
    const glm::dvec3 &a = flat[i], &b = flat[(i + 1) % flat.size()];
    turn += std::atan2(glm::dot(glm::cross(a, b), axis), glm::dot(a, b));
  }
  return turn > M_PI;  // +2π: the solid is inside the cone
}

/// n lies inside the open arc of convex edge e.
bool on_open_arc(const GaussMap& m, const Features& f, int e, const IVec3& n) {
  const int h = 2 * e;
  return f.convex_edge[e] && strictly_between(m.normal[m.face[h]], m.normal[m.across(h)], n);
}

/// A convex polygon (or a segment, or a point) in a plane with normal n, as vertex ids with the exact
/// direction of each edge (empty for a point).
struct Loop {
  std::vector<int> ids;
  std::vector<IVec3> dirs;  // dirs[i] runs from ids[i] to ids[i + 1]
};

Loop face_loop(const GaussMap& m, int f) {
  Loop l;
  const int h0 = m.face_first[f];
  for (int h = h0;;) {
    l.ids.push_back(m.from(h)), l.dirs.push_back(m.dir[h]);
    if ((h = m.next[h]) == h0) break;
  }
  return l;
}

Loop edge_loop(const GaussMap& m, int e) {
  const int h = 2 * e;
  return {{m.from(h), m.to[h]}, {m.dir[h], neg(m.dir[h])}};
}

Loop point_loop(int v) { return {{v}, {}}; }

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

/// Every feature of the other side is a candidate: the brute-force enumeration, kept as the test oracle of
/// SphereIndex. O(V + E + F) per query.
class AllCandidates {
 public:
  explicit AllCandidates(const GaussMap& m) : m_(m) {}
  void vertices_near(const glm::dvec3&, std::vector<int>& out) const { all(m_.num_vertices(), out); }
  void edges_near(const glm::dvec3&, std::vector<int>& out) const { all(m_.num_halfedges() / 2, out); }
  void faces_near(const glm::dvec3&, std::vector<int>& out) const { all(m_.num_faces(), out); }
  void edges_along(const glm::dvec3&, const glm::dvec3&, std::vector<int>& out) const { all(m_.num_halfedges() / 2, out); }

 private:
  static void all(int n, std::vector<int>& out) {
    out.resize(n);
    for (int i = 0; i < n; ++i) out[i] = i;
  }
  const GaussMap& m_;
};

/// The locally supporting sets of one polyhedron's features hashed on a grid over the unit sphere, so
/// that a query only tests the features near a direction. A convex vertex's cone goes into every cell of
/// the box around its bounding cap (cones much larger than a cell, and the cones of vertices with a reflex
/// edge, go on a list tested always), an edge's arc
/// into the cells of points sampled along it every half cell, a face's point into its cell. A direction on
/// an arc is within a quarter cell of a sample, and two crossing arcs have samples within half a cell of
/// each other, so the (at most 8) cells within half a cell of a query hold every feature the exact test
/// could accept. Candidates
/// come out sorted, so the faces are made in the same order as by AllCandidates.
class SphereIndex {
 public:
  SphereIndex(const GaussMap& m, const Features& f, double cell) : cell_(cell) {
    for (int v = 0; v < m.num_vertices(); ++v)
      if (f.convex_vertex[v]) insert_cone(m, v);
      else if (f.convex_corner[v]) big_cones_.push_back(v);  // no cap bounds its cone cheaply: always tested
    for (int e = 0; e < m.num_halfedges() / 2; ++e)
      if (f.convex_edge[e]) for_samples(m.unit[m.face[2 * e]], m.unit[m.across(2 * e)], [&](const glm::dvec3& x) {
          auto& bucket = arcs_[cell_key(x, cell_, 0, 0, 0)];
          if (bucket.empty() || bucket.back() != e) bucket.push_back(e);
        });
    for (int g = 0; g < m.num_faces(); ++g) points_[cell_key(m.unit[g], cell_, 0, 0, 0)].push_back(g);
  }

  void vertices_near(const glm::dvec3& n, std::vector<int>& out) const {
    out = big_cones_;
    if (auto it = cones_.find(cell_key(n, cell_, 0, 0, 0)); it != cones_.end()) out.insert(out.end(), it->second.begin(), it->second.end());
    tidy(out);
  }
  void edges_near(const glm::dvec3& n, std::vector<int>& out) const { around(arcs_, n, out), tidy(out); }
  void faces_near(const glm::dvec3& n, std::vector<int>& out) const { around(points_, n, out), tidy(out); }
  void edges_along(const glm::dvec3& p, const glm::dvec3& q, std::vector<int>& out) const {
    out.clear();
    std::vector<int> here;
    std::uint64_t last = 0;
    bool first = true;
    for_samples(p, q, [&](const glm::dvec3& x) {
      const std::uint64_t key = cell_key(x, cell_, 0, 0, 0);
      if (!first && key == last) return;  // same cell, same neighbourhood
      first = false, last = key;
      around(arcs_, x, here);
      out.insert(out.end(), here.begin(), here.end());
    });
    tidy(out);
  }

 private:
  using Buckets = std::unordered_map<std::uint64_t, std::vector<int>>;

  // The cone of v lies in the cap around the mean of its corner normals that reaches the farthest corner.
  void insert_cone(const GaussMap& m, int v) {
    glm::dvec3 centre(0.0);
    const int h0 = m.vertex_out[v];
    for (int h = h0;;) {
      centre += m.unit[m.face[h]];
      if ((h = m.rotate(h)) == h0) break;
    }
    centre = glm::normalize(centre);
    double reach = 0;
    for (int h = h0;;) {
      reach = std::max(reach, glm::distance(centre, m.unit[m.face[h]]));
      if ((h = m.rotate(h)) == h0) break;
    }
    reach += 1e-9;  // rounding of the unit normals
    if (reach > 4 * cell_) return big_cones_.push_back(v);
    const auto lo = [&](double c) { return cell_index(c - reach, cell_); };
    const auto hi = [&](double c) { return cell_index(c + reach, cell_); };
    for (auto x = lo(centre.x); x <= hi(centre.x); ++x)
      for (auto y = lo(centre.y); y <= hi(centre.y); ++y)
        for (auto z = lo(centre.z); z <= hi(centre.z); ++z)
          cones_[cell_key(glm::dvec3((x + 0.5) * cell_, (y + 0.5) * cell_, (z + 0.5) * cell_), cell_, 0, 0, 0)].push_back(v);
  }

  // Points along the great arc p -> q (unit vectors, less than a half circle apart), half a cell apart.
  template <class Visit>
  void for_samples(const glm::dvec3& p, const glm::dvec3& q, Visit&& visit) const {
    const double angle = std::acos(std::clamp(glm::dot(p, q), -1.0, 1.0));
    const int steps = std::max(1, static_cast<int>(std::ceil(angle / (0.5 * cell_))));
    const glm::dvec3 side = glm::length(q - glm::dot(p, q) * p) > 0 ? glm::normalize(q - glm::dot(p, q) * p) : p;
    for (int i = 0; i <= steps; ++i) {
      const double a = angle * i / steps;
      visit(std::cos(a) * p + std::sin(a) * side);
    }
  }

  void around(const Buckets& b, const glm::dvec3& n, std::vector<int>& out) const {
    out.clear();
    for_box_cells(n, 0.5 * cell_ + 1e-9, cell_, [&](std::uint64_t key) {
      if (auto it = b.find(key); it != b.end()) out.insert(out.end(), it->second.begin(), it->second.end());
    });
  }

  static void tidy(std::vector<int>& v) {
    std::sort(v.begin(), v.end());
    v.erase(std::unique(v.begin(), v.end()), v.end());
  }

  double cell_;
  Buckets cones_, arcs_, points_;
  std::vector<int> big_cones_;
};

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
    near.vertices_near(unit, found);
    for (int v : found)
      if (in_open_cone(o, fo, v, n))
        out.add_convex_sum(n, lf, point_loop(v), is_a, is_a ? FaceKind::kFV : FaceKind::kVF, src(v), unit);
    near.edges_near(unit, found);
    for (int e : found)
      if (on_open_arc(o, fo, e, n))
        add_parallel_sum(out, n, lf, fm.convex_face[f], edge_loop(o, e), true, is_a, is_a ? FaceKind::kFE : FaceKind::kEF,
                         src(e), unit);
    if (!is_a) continue;  // F⊕F once, from A's side
    near.faces_near(unit, found);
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
    near.edges_along(ma.unit[ma.face[ha]], ma.unit[ma.across(ha)], found);
    for (int eb : found) {
      if (!fb.convex_edge[eb]) continue;
      const int hb = 2 * eb;
      if (!proper_crossing(p, q, mb.normal[mb.face[hb]], mb.normal[mb.across(hb)])) continue;
      // The face's normal is the crossing point, which lies on A's arc (shorter than a half circle).
      out.add_parallelogram(ma.from(ha), ma.to[ha], mb.from(hb), mb.to[hb], FaceKind::kEE, {ea, eb}, mid);
    }
  }
}

/// An index's cell: the median chord of its own convex edges' arcs, so that its arcs span a few cells
/// and its cones a few more; at least 1e-3 (shorter chords are rare and only cost samples).
double cell_size(const GaussMap& m, const Features& f) {
  std::vector<double> chords;
  for (int e = 0; e < m.num_halfedges() / 2; ++e)
    if (f.convex_edge[e]) chords.push_back(glm::distance(m.unit[m.face[2 * e]], m.unit[m.across(2 * e)]));
  if (chords.empty()) return 0.25;
  std::nth_element(chords.begin(), chords.begin() + chords.size() / 2, chords.end());
  return std::clamp(chords[chords.size() / 2], 1e-3, 0.5);
}

/// B's normals within kParallelAngle of one of A's take A's exactly, so that faces meant to be parallel
/// give one F⊕F face (no validity check: the maps of non-convex polyhedra overlap themselves anyway).
void weld_to(const GaussMap& a, GaussMap& b) {
  const std::vector<int> match = parallel_to(a.unit, b.unit, kParallelAngle);
  for (size_t g = 0; g < match.size(); ++g)
    if (match[g] >= 0) b.normal[g] = a.normal[match[g]];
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
    const SphereIndex in_a(ma, fa, cell_size(ma, fa)), in_b(mb, fb, cell_size(mb, fb));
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
  // Below a few million candidate pairs, testing them all is faster than building the index (torus 24×12
  // ⊕ torus: 6 ms against 16 ms); above, the index wins (10,000 ⊕ 250 faces: 97 ms against 210 ms).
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
