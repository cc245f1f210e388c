// General combinations Σ wᵢ·Pᵢ of k closed oriented 2-manifolds, convex or not: the k-operand form of the
// locally supporting tentative faces of general_pip.cpp (see combine.hpp for the semantics).
//
// A flat piece of ∂(Σ wᵢ·Pᵢ) with outward normal n is a sum of one feature xᵢ of every operand, each
// supporting n locally, with Σ dim xᵢ >= 2. Its normal n is then a face normal of some operand, or a
// proper crossing of the arcs of two operands' convex edges (a sum of edges and vertices only has area when
// two of the edges are not parallel, and their arcs then cross at n). So the faces are found from two kinds
// of events, each completed with every locally supporting feature of the other operands at n:
//   - every face f of every operand i, at n = N_f;
//   - every proper crossing of a convex edge arc of operand i with one of operand j > i, at the exact
//     crossing point (exact_big.hpp).
// A face found from several events (two parallel faces, three concurrent arcs) is made once: the tuples of
// features are kept in a set. Every face is a sum of points of the operands' boundaries, so it lies in the
// combination for every positive weights (guarantee a); every flat piece of its boundary is such a sum
// (guarantee b). The supporting sets do not depend on the weights, so neither does the structure.
//
// A sum of convex features is one convex polygon (edges merged by angle about n). A non-convex face summed
// with anything that has edges is cut into triangles first (ear clipping with exact orientations), and
// every combination of pieces is summed: their union is the sum of the faces.
#include <algorithm>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <type_traits>
#include <unordered_map>
#include <unordered_set>

#include <glm/geometric.hpp>

#include "exact.hpp"
#include "exact_big.hpp"
#include "gauss_map.hpp"
#include "local_support.hpp"
#include "pip/combine.hpp"
#include "pip/errors.hpp"
#include "pip/pip.hpp"
#include "sphere_index.hpp"

namespace pip {
namespace detail {
namespace {

/// One operand's feature: a vertex (dim 0), an edge (1) or a face (2).
struct Feature {
  int dim, id;
};

/// One operand's feature as convex loops: a point, a segment, a convex face, or the triangles of a
/// non-convex face (then `whole` is the face itself, used whole where the other features are points).
struct Pieces {
  std::vector<Loop> convex;
  Loop whole;
  bool has_edges = false;  // a segment or a polygon
  bool is_whole() const { return !whole.ids.empty(); }
};

IVec3 minus(const IVec3& a, const IVec3& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }

/// u turns left into v about n: sign(n · (u × v)), exact (u, v below 2^40 as sums of face edges).
int turn(const IVec3& n, const IVec3& u, const IVec3& v) { return exact_sign_dot(n, cross(u, v)); }

/// The triangles of a simple polygon `face` (counter-clockwise about n) by ear clipping on exact relative
/// coordinates (prefix sums of its edge directions, so diagonals are exact too). Corners on a straight line
/// are dropped when no ear is left: they bound no area. O(m³) for m corners; faces are short.
std::vector<Loop> triangles(const Loop& face, const IVec3& n) {
  const size_t m = face.ids.size();
  std::vector<IVec3> at(m);
  for (size_t i = 1; i < m; ++i) {
    const IVec3& d = face.dirs[i - 1];
    at[i] = {at[i - 1].x + d.x, at[i - 1].y + d.y, at[i - 1].z + d.z};
  }
  std::vector<size_t> left(m);
  for (size_t i = 0; i < m; ++i) left[i] = i;
  std::vector<Loop> out;
  auto inside = [&](size_t p, size_t a, size_t b, size_t c) {  // closed triangle a, b, c
    return turn(n, minus(at[b], at[a]), minus(at[p], at[a])) >= 0 && turn(n, minus(at[c], at[b]), minus(at[p], at[b])) >= 0 &&
           turn(n, minus(at[a], at[c]), minus(at[p], at[c])) >= 0;
  };
  while (left.size() >= 3) {
    bool clipped = false;
    const size_t s = left.size();
    for (size_t i = 0; i < s && !clipped; ++i) {
      const size_t a = left[(i + s - 1) % s], b = left[i], c = left[(i + 1) % s];
      if (turn(n, minus(at[b], at[a]), minus(at[c], at[b])) <= 0) continue;
      bool empty = true;
      for (size_t j : left)
        if (j != a && j != b && j != c && inside(j, a, b, c)) empty = false;
      if (!empty) continue;
      out.push_back({{face.ids[a], face.ids[b], face.ids[c]}, {minus(at[b], at[a]), minus(at[c], at[b]), minus(at[a], at[c])}});
      left.erase(left.begin() + static_cast<std::ptrdiff_t>(i));
      clipped = true;
    }
    if (clipped) continue;
    // No ear: drop a corner on a straight line (or the whole rest, if none is: it has no area).
    size_t drop = s;
    for (size_t i = 0; i < s && drop == s; ++i)
      if (turn(n, minus(at[left[i]], at[left[(i + s - 1) % s]]), minus(at[left[(i + 1) % s]], at[left[i]])) == 0) drop = i;
    if (drop == s) break;
    left.erase(left.begin() + static_cast<std::ptrdiff_t>(drop));
  }
  return out;
}

/// One operand's map, features and candidate search.
template <class Candidates>
struct Operand {
  GaussMap map;
  Features features;
  std::unique_ptr<Candidates> near;
};

/// FNV-1a over the ints of a tuple.
struct TupleHash {
  size_t operator()(const std::vector<int>& v) const {
    std::uint64_t h = 1469598103934665603ull;
    for (int x : v) h = (h ^ static_cast<std::uint32_t>(x)) * 1099511628211ull;
    return static_cast<size_t>(h);
  }
};

class Builder {
 public:
  Builder(const std::vector<const Polyhedron*>& shapes) : shapes_(shapes), k_(static_cast<int>(shapes.size())) {}

  /// Whether no event has found this tuple of features before (a face is made once, however many find it).
  bool first_time(const std::vector<Feature>& tuple) {
    std::vector<int> key(2 * k_);
    for (int i = 0; i < k_; ++i) key[2 * i] = tuple[i].dim, key[2 * i + 1] = tuple[i].id;
    return seen_.insert(std::move(key)).second;
  }

  /// The sum of one feature per operand (their pieces), all supporting the plane with normal n, whose unit
  /// normal is `unit`.
  void add(const std::vector<Feature>& tuple, const std::vector<Pieces>& pieces, const IVec3& n, const glm::dvec3& unit) {
    int with_edges = 0;
    for (const Pieces& p : pieces) with_edges += p.has_edges;
    if (with_edges == 1)  // a polygon and points: a translated copy, of the whole face if it is not convex
      for (int i = 0; i < k_; ++i)
        if (pieces[i].is_whole()) return translated(pieces, i, tuple, unit);
    for (const Pieces& p : pieces)
      if (p.convex.empty()) return;  // a face of no area
    std::vector<size_t> pick(k_, 0);
    for (;;) {  // every combination of convex pieces
      loops_.clear();
      for (int i = 0; i < k_; ++i) loops_.push_back(&pieces[i].convex[pick[i]]);
      sum(tuple, n, unit);
      int i = 0;
      while (i < k_ && ++pick[i] == pieces[i].convex.size()) pick[i++] = 0;
      if (i == k_) break;
    }
  }

  Combination take() {
    Combination c;
    c.k = k_;
    c.exact = false;
    const int m = static_cast<int>(tuples_.size()) / k_;
    c.sources = std::move(tuples_);
    c.controls.resize(static_cast<size_t>(k_) * m);
    for (int i = 0; i < k_; ++i)
      for (int v = 0; v < m; ++v) c.controls[static_cast<size_t>(i) * m + v] = shapes_[i]->vertex(c.sources[v * k_ + i]);
    c.face_sizes = std::move(face_sizes_);
    c.face_indices = std::move(face_indices_);
    c.face_normals = std::move(face_normals_);
    c.face_dims = std::move(face_dims_);
    c.face_features = std::move(face_features_);
    return c;
  }

 private:
  /// The non-convex face of operand `whole` translated by the points of the others.
  void translated(const std::vector<Pieces>& pieces, int whole, const std::vector<Feature>& tuple, const glm::dvec3& unit) {
    loop_.clear();
    for (int v : pieces[whole].whole.ids)
      for (int i = 0; i < k_; ++i) loop_.push_back(i == whole ? v : pieces[i].convex[0].ids[0]);
    emit(tuple, unit);
  }

  /// The sum of the convex loops in loops_.
  void sum(const std::vector<Feature>& tuple, const IVec3& n, const glm::dvec3& unit) {
    loop_.clear();
    // Edges of all loops merged by angle about n, counter-clockwise from the first loop's first edge r;
    // parallel edges of several loops make one edge of the sum.
    const Loop* first = nullptr;
    for (const Loop* l : loops_)
      if (!l->dirs.empty()) { first = l; break; }
    const IVec3 r = first->dirs[0];
    auto half = [&](const IVec3& d) {
      const int o = orient(n, r, d);
      return (o > 0 || (o == 0 && sign_dot(r, d) > 0)) ? 0 : 1;
    };
    auto before = [&](const IVec3& x, const IVec3& y) {
      const int hx = half(x), hy = half(y);
      return hx != hy ? hx < hy : orient(n, x, y) > 0;
    };
    std::vector<size_t> start(k_, 0), step(k_, 0);
    for (int i = 0; i < k_; ++i) {
      const Loop& l = *loops_[i];
      for (size_t j = 1; j < l.dirs.size(); ++j)
        if (before(l.dirs[j], l.dirs[start[i]])) start[i] = j;
    }
    for (;;) {
      for (int i = 0; i < k_; ++i) {
        const Loop& l = *loops_[i];
        loop_.push_back(l.ids[(start[i] + step[i]) % l.ids.size()]);
      }
      int next = -1;  // the operand whose next edge comes first
      for (int i = 0; i < k_; ++i) {
        const Loop& l = *loops_[i];
        if (step[i] >= l.dirs.size()) continue;
        if (next < 0 || before(l.dirs[(start[i] + step[i]) % l.dirs.size()],
                               loops_[next]->dirs[(start[next] + step[next]) % loops_[next]->dirs.size()]))
          next = i;
      }
      if (next < 0) break;
      const IVec3 d = loops_[next]->dirs[(start[next] + step[next]) % loops_[next]->dirs.size()];
      for (int i = 0; i < k_; ++i) {
        const Loop& l = *loops_[i];
        if (step[i] < l.dirs.size() && !before(d, l.dirs[(start[i] + step[i]) % l.dirs.size()])) ++step[i];
      }
    }
    loop_.resize(loop_.size() - k_);  // back at the start
    emit(tuple, unit);
  }

  int vertex(const std::vector<int>& ids) {
    auto [it, fresh] = ids_.emplace(ids, static_cast<int>(tuples_.size()) / k_);
    if (fresh) tuples_.insert(tuples_.end(), ids.begin(), ids.end());
    return it->second;
  }

  /// The face whose corners are the k-tuples in loop_; vertices are made here, so none is left unused.
  void emit(const std::vector<Feature>& tuple, const glm::dvec3& unit) {
    const int corners = static_cast<int>(loop_.size()) / k_;
    if (corners < 3) return;  // parallel segments: no area
    face_sizes_.push_back(corners);
    for (int c = 0; c < corners; ++c)
      face_indices_.push_back(vertex(std::vector<int>(loop_.begin() + c * k_, loop_.begin() + (c + 1) * k_)));
    face_normals_.push_back(unit);
    for (const Feature& f : tuple) face_dims_.push_back(static_cast<std::int8_t>(f.dim)), face_features_.push_back(f.id);
  }

  const std::vector<const Polyhedron*>& shapes_;
  const int k_;
  std::unordered_set<std::vector<int>, TupleHash> seen_;
  std::unordered_map<std::vector<int>, int, TupleHash> ids_;
  std::vector<int> tuples_, face_sizes_, face_indices_, face_features_;
  std::vector<glm::dvec3> face_normals_;
  std::vector<std::int8_t> face_dims_;
  std::vector<const Loop*> loops_;
  std::vector<int> loop_;  // the k-tuples of the corners of the face being made, one after the other
};

/// Every feature of operand o that supports n locally, among its candidates near n.
template <class Candidates, class Dir>
void supporting(const Operand<Candidates>& o, const Dir& n, std::vector<Feature>& out, std::vector<int>& scratch) {
  out.clear();
  o.near->faces_near(n, scratch);
  for (int g : scratch)
    if (same_point(o.map.normal[g], n)) out.push_back({2, g});
  o.near->edges_near(n, scratch);
  for (int e : scratch)
    if (on_open_arc(o.map, o.features, e, n)) out.push_back({1, e});
  o.near->vertices_near(n, scratch);
  for (int v : scratch)
    if (in_open_cone(o.map, o.features, v, n)) out.push_back({0, v});
}

template <class Candidates>
Pieces pieces_of(const Operand<Candidates>& o, const Feature& x, const IVec3& n) {
  Pieces p;
  if (x.dim == 0) p.convex.push_back(point_loop(x.id));
  if (x.dim == 1) p.convex.push_back(edge_loop(o.map, x.id)), p.has_edges = true;
  if (x.dim == 2) {
    Loop face = face_loop(o.map, x.id);
    if (o.features.convex_face[x.id]) p.convex.push_back(std::move(face));
    else p.convex = triangles(face, n), p.whole = std::move(face);
    p.has_edges = true;
  }
  return p;
}

template <class Candidates>
class Events {
 public:
  Events(std::vector<Operand<Candidates>>& ops, Builder& out) : ops_(ops), out_(out), k_(static_cast<int>(ops.size())) {}

  /// Completes the features fixed by an event (dims >= 0 at the operands in `fixed`) with every choice of
  /// locally supporting features of the other operands at n, and adds their sums, which lie in the plane
  /// with exact normal `plane` and unit normal `normal`.
  template <class Dir>
  void complete(const std::vector<Feature>& fixed, const Dir& n, const IVec3& plane, const glm::dvec3& normal) {
    lists_.assign(k_, {});
    for (int i = 0; i < k_; ++i) {
      if (fixed[i].dim >= 0) lists_[i] = {fixed[i]};
      else supporting(ops_[i], n, lists_[i], scratch_);
      if (lists_[i].empty()) return;  // operand i has no locally supporting feature at n
    }
    std::vector<size_t> pick(k_, 0);
    std::vector<Feature> tuple(k_);
    std::vector<Pieces> pieces(k_);
    for (;;) {
      for (int i = 0; i < k_; ++i) tuple[i] = lists_[i][pick[i]];
      if (out_.first_time(tuple)) {
        for (int i = 0; i < k_; ++i) pieces[i] = pieces_of(ops_[i], tuple[i], plane);
        out_.add(tuple, pieces, plane, normal);
      }
      int i = 0;
      while (i < k_ && ++pick[i] == lists_[i].size()) pick[i++] = 0;
      if (i == k_) break;
    }
  }

 private:
  std::vector<Operand<Candidates>>& ops_;
  Builder& out_;
  const int k_;
  std::vector<std::vector<Feature>> lists_;
  std::vector<int> scratch_;
};

template <class Candidates>
Combination general_with(const std::vector<const Polyhedron*>& shapes) {
  const int k = static_cast<int>(shapes.size());
  std::vector<Operand<Candidates>> ops(k);
  for (int i = 0; i < k; ++i) {
    ops[i].map = build_gauss_map(*shapes[i]);
    for (int j = 0; j < i; ++j) weld_to(ops[j].map, ops[i].map);  // parallel within kParallelAngle: exactly
    ops[i].features = classify(ops[i].map);
    if constexpr (std::is_same_v<Candidates, SphereIndex>)
      ops[i].near = std::make_unique<SphereIndex>(ops[i].map, ops[i].features, cell_size(ops[i].map, ops[i].features));
    else
      ops[i].near = std::make_unique<AllCandidates>(ops[i].map);
  }
  Builder out(shapes);
  Events<Candidates> events(ops, out);
  std::vector<Feature> fixed(k);
  for (int i = 0; i < k; ++i) {  // faces of every operand
    const GaussMap& m = ops[i].map;
    for (int f = 0; f < m.num_faces(); ++f) {
      std::fill(fixed.begin(), fixed.end(), Feature{-1, -1});
      fixed[i] = {2, f};
      events.complete(fixed, m.normal[f], m.normal[f], m.unit[f]);
    }
  }
  std::vector<int> found;
  for (int i = 0; i < k; ++i)  // crossings of convex edge arcs of two operands
    for (int j = i + 1; j < k; ++j) {
      const GaussMap &ma = ops[i].map, &mb = ops[j].map;
      for (int ea = 0; ea < ma.num_halfedges() / 2; ++ea) {
        if (!ops[i].features.convex_edge[ea]) continue;
        const IVec3 &p = ma.normal[ma.face[2 * ea]], &q = ma.normal[ma.across(2 * ea)];
        ops[j].near->edges_along(p, q, found);
        for (int eb : found) {
          if (!ops[j].features.convex_edge[eb]) continue;
          const IVec3 &r = mb.normal[mb.face[2 * eb]], &s = mb.normal[mb.across(2 * eb)];
          if (!proper_crossing(p, q, r, s)) continue;
          const BigDir n = crossing_point(p, q, r, s);
          const glm::dvec3 unit = glm::normalize(n.approx);
          // The plane of the sum is spanned by the two edges: their exact cross product (below 2^55),
          // turned to face n, orders the edges of the sum by angle.
          // Edges parallel within kParallelAngle (a model and its copy turned in float32) would give a sliver
          // of no area, which adds nothing to the covering: none is made (as in general_pip.cpp).
          const ICross c = cross(ma.dir[2 * ea], mb.dir[2 * eb]);
          IVec3 plane = {static_cast<std::int64_t>(c.x), static_cast<std::int64_t>(c.y), static_cast<std::int64_t>(c.z)};
          const glm::dvec3 da = to_dvec(ma.dir[2 * ea]), db = to_dvec(mb.dir[2 * eb]);
          if (glm::length(to_dvec(plane)) <= std::sin(kParallelAngle) * glm::length(da) * glm::length(db)) continue;
          if (glm::dot(to_dvec(plane), unit) < 0) plane = neg(plane);
          // The face's normal from the input edges, as precise as the coordinates (the crossing point of the
          // arcs carries the snapping of the normals, 2^-25 of the extent).
          const glm::dvec3 ua = shapes[i]->vertex(ma.to[2 * ea]) - shapes[i]->vertex(ma.from(2 * ea));
          const glm::dvec3 ub = shapes[j]->vertex(mb.to[2 * eb]) - shapes[j]->vertex(mb.from(2 * eb));
          glm::dvec3 normal = glm::normalize(glm::cross(ua, ub));
          if (glm::dot(normal, unit) < 0) normal = -normal;
          std::fill(fixed.begin(), fixed.end(), Feature{-1, -1});
          fixed[i] = {1, ea}, fixed[j] = {1, eb};
          events.complete(fixed, n, plane, normal);
        }
      }
    }
  return out.take();
}

}  // namespace
}  // namespace detail

Combination combine_general(const std::vector<const Polyhedron*>& shapes, Search search) {
  if (shapes.empty()) throw std::invalid_argument("combine needs at least one shape");
  if (search == Search::kAuto) {
    double pairs = 0;
    for (size_t i = 0; i < shapes.size(); ++i)
      for (size_t j = 0; j < shapes.size(); ++j)
        if (i != j)
          pairs += double(shapes[i]->num_faces()) * (shapes[j]->num_vertices() + shapes[j]->num_edges() + shapes[j]->num_faces()) +
                   (i < j ? double(shapes[i]->num_edges()) * shapes[j]->num_edges() : 0.0);
    search = pairs < kIndexAbovePairs ? Search::kAll : Search::kIndex;
  }
  return search == Search::kIndex ? detail::general_with<detail::SphereIndex>(shapes)
                                  : detail::general_with<detail::AllCandidates>(shapes);
}

Combination combine(const std::vector<const Polyhedron*>& shapes, Method method) {
  if (method == Method::kGeneral) return combine_general(shapes);
  if (method == Method::kConvex) return combine(shapes);
  for (const Polyhedron* p : shapes)
    if (!p->is_convex()) return combine_general(shapes);
  try {
    return combine(shapes);
  } catch (const GeometryError& e) {
    // A partial sum with faces too thin for its normals ("convex only within tolerance"): the general
    // method needs no partial sum, so it still finds the faces, as a superset.
    if (e.problem() != GeometryProblem::kUnresolvable) throw;
    return combine_general(shapes);
  }
}

}  // namespace pip
