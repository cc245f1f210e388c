// The general method for every k: the locally supporting tentative faces of Σ wᵢ·Pᵢ for k closed oriented
// 2-manifolds, convex or not (paper section 4.1 for k = 2, a PIP; see combine.hpp for the semantics).
//
// A feature x (face, edge or vertex) supports direction n locally when n lies in the relative interior of
// x's locally supporting set (local_support.hpp). A flat piece of ∂(Σ wᵢ·Pᵢ) with outward normal n is a sum
// of one feature xᵢ of every operand, each supporting n locally, with Σ dim xᵢ >= 2. Its normal n is then a
// face normal of some operand, or a proper crossing of the arcs of two operands' convex edges (a sum of edges
// and vertices only has area when two of the edges are not parallel, and their arcs then cross at n). So the
// faces are found from two kinds of events, each completed with every locally supporting feature of the
// other operands at n:
//   - every face f of every operand i, at n = N_f (for a PIP: F⊕V, F⊕E, F⊕F from A's faces, V⊕F, E⊕F
//     from B's);
//   - every proper crossing of a convex edge arc of operand i with one of operand j > i, at the exact
//     crossing point (exact_big.hpp): the E⊕E faces.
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
#include <optional>
#include <stdexcept>
#include <type_traits>
#include <unordered_map>

#include <glm/geometric.hpp>

#include "angle_order.hpp"
#include "controls.hpp"
#include "exact.hpp"
#include "exact_big.hpp"
#include "gauss_map.hpp"
#include "local_support.hpp"
#include "overlay.hpp"
#include "pip/combine.hpp"
#include "pip/progress.hpp"
#include "pip/errors.hpp"
#include "pip/pip.hpp"
#include "plane.hpp"
#include "sphere_index.hpp"
#include "tuple_ids.hpp"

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
  std::vector<Loop> convex;  // of a non-convex face: filled only where it is summed with edges (cut_up)
  Loop whole;
  bool has_edges = false;  // a segment or a polygon
  bool cut = false;        // convex holds the triangles of whole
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
  auto convex = [&](size_t a, size_t b, size_t c) { return turn(n, minus(at[b], at[a]), minus(at[c], at[b])) > 0; };
  while (left.size() >= 3) {
    const size_t s = left.size();
    if (const int i = find_ear(left, 0, convex, inside); i >= 0) {
      const size_t a = left[(i + s - 1) % s], b = left[i], c = left[(i + 1) % s];
      out.push_back({{face.ids[a], face.ids[b], face.ids[c]}, {minus(at[b], at[a]), minus(at[c], at[b]), minus(at[a], at[c])}});
      left.erase(left.begin() + i);
      continue;
    }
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

class Builder {
 public:
  explicit Builder(const std::vector<const Polyhedron*>& shapes)
      : shapes_(shapes), k_(static_cast<int>(shapes.size())), seen_(k_), ids_(k_) {}

  /// Whether no event has found this tuple of features before (a face is made once, however many find it).
  /// Two shapes' events never meet a tuple twice (a face event pairs its face with the other shape's
  /// features, faces from A's side only; each crossing is its own pair of edges), so a PIP keeps no set.
  bool first_time(const std::vector<Feature>& tuple) {
    if (k_ == 2) return true;
    key_.resize(k_);
    for (int i = 0; i < k_; ++i) key_[i] = tuple[i].id * 3 + tuple[i].dim;  // ids below 2^29
    const int before = static_cast<int>(seen_.tuples().size()) / k_;
    return seen_.id(key_.data()) == before;
  }

  /// The sum of one feature per operand (their pieces), all supporting the plane with normal n, whose unit
  /// normal is `unit`.
  /// A non-convex face is cut into triangles here, when first summed with edges (exact ear clipping is the
  /// dearest step; a face summed with points is used whole).
  void add(const std::vector<Feature>& tuple, std::vector<Pieces>& pieces, const IVec3& n, const glm::dvec3& unit) {
    int with_edges = 0;
    for (const Pieces& p : pieces) with_edges += p.has_edges;
    if (with_edges == 1)  // a polygon and points: a translated copy, of the whole face if it is not convex
      for (int i = 0; i < k_; ++i)
        if (pieces[i].has_edges) return translated(pieces, i, tuple, unit);
    if (with_edges == 2 && parallelogram(tuple, pieces, n, unit)) return;
    for (Pieces& p : pieces)
      if (p.is_whole() && !p.cut) p.convex = triangles(p.whole, n), p.cut = true;
    for (const Pieces& p : pieces)
      if (p.convex.empty()) return;  // a face of no area
    std::vector<size_t>& pick = pick_;
    pick.assign(k_, 0);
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
    c.sources = std::move(ids_.tuples());
    fill_controls(shapes_, c);
    c.face_sizes = std::move(face_sizes_);
    c.face_indices = std::move(face_indices_);
    c.face_normals = std::move(face_normals_);
    c.face_dims = std::move(face_dims_);
    c.face_features = std::move(face_features_);
    return c;
  }

 private:
  /// The polygon (or segment) of operand `with_edges` translated by the points of the others: a non-convex face whole.
  /// (The merge by angle in sum() gives the same corners in the same order for a convex one, with work.)
  void translated(const std::vector<Pieces>& pieces, int with_edges, const std::vector<Feature>& tuple,
                  const glm::dvec3& unit) {
    loop_.clear();
    const Pieces& p = pieces[with_edges];
    for (int v : p.is_whole() ? p.whole.ids : p.convex[0].ids)
      for (int i = 0; i < k_; ++i) loop_.push_back(i == with_edges ? v : pieces[i].convex[0].ids[0]);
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
    const CounterClockwiseFrom order(n, first->dirs[0], CounterClockwiseFrom::Along::kTangent);
    offset_.resize(k_), halves_.clear();  // every edge's half turn, found once
    for (int i = 0; i < k_; ++i) {
      offset_[i] = halves_.size();
      for (const IVec3& d : loops_[i]->dirs) halves_.push_back(order.half(d));
    }
    auto before = [&](int i, size_t a, int j, size_t b) {  // edge a of loop i comes before edge b of loop j
      return order.before(loops_[i]->dirs[a], halves_[offset_[i] + a], loops_[j]->dirs[b], halves_[offset_[j] + b]);
    };
    std::vector<size_t>&start = start_, &step = step_;
    start.assign(k_, 0), step.assign(k_, 0);
    for (int i = 0; i < k_; ++i)
      for (size_t j = 1; j < loops_[i]->dirs.size(); ++j)
        if (before(i, j, i, start[i])) start[i] = j;
    auto at = [&](int i) { return (start[i] + step[i]) % loops_[i]->dirs.size(); };  // loop i's next edge
    for (;;) {
      for (int i = 0; i < k_; ++i) loop_.push_back(loops_[i]->ids[(start[i] + step[i]) % loops_[i]->ids.size()]);
      int next = -1;  // the operand whose next edge comes first
      for (int i = 0; i < k_; ++i)
        if (step[i] < loops_[i]->dirs.size() && (next < 0 || before(i, at(i), next, at(next)))) next = i;
      if (next < 0) break;
      const size_t d = at(next);
      for (int i = 0; i < k_; ++i)
        if (step[i] < loops_[i]->dirs.size() && (i == next || !before(next, d, i, at(i)))) ++step[i];
    }
    loop_.resize(loop_.size() - k_);  // back at the start
    emit(tuple, unit);
  }

  /// Two edges (of operands i < j, each a segment a0 -> a1, b0 -> b1) and points: the parallelogram, with
  /// the corners sum() would give, written out (the E⊕E faces are most faces of two non-convex shapes).
  /// The merge by angle from a's direction starts at (a0, b0) when b turns left of a about n, else at
  /// (a0, b1). A PIP's parallelogram starts at (a0, b0) either way, as PIPs were made before one method
  /// served every k (tests/python/test_golden.py). False if the edges are parallel (no area: sum() decides).
  bool parallelogram(const std::vector<Feature>& tuple, const std::vector<Pieces>& pieces, const IVec3& n,
                     const glm::dvec3& unit) {
    int i = -1, j = -1;
    for (int l = 0; l < k_; ++l)
      if (pieces[l].has_edges) (i < 0 ? i : j) = l;
    if (pieces[i].is_whole() || pieces[j].is_whole()) return false;  // a non-convex face
    const Loop &a = pieces[i].convex[0], &b = pieces[j].convex[0];
    if (a.ids.size() != 2 || b.ids.size() != 2) return false;  // a polygon
    const int o = orient(n, a.dirs[0], b.dirs[0]);
    if (o == 0) return false;
    const int a0 = a.ids[0], a1 = a.ids[1], b0 = b.ids[0], b1 = b.ids[1];
    const int left[4][2] = {{a0, b0}, {a1, b0}, {a1, b1}, {a0, b1}};
    const int right[4][2] = {{a0, b1}, {a1, b1}, {a1, b0}, {a0, b0}};
    const int right_pip[4][2] = {{a0, b0}, {a0, b1}, {a1, b1}, {a1, b0}};
    const int(*corners)[2] = o > 0 ? left : k_ == 2 ? right_pip : right;
    loop_.clear();
    for (int c = 0; c < 4; ++c)
      for (int l = 0; l < k_; ++l) loop_.push_back(l == i ? corners[c][0] : l == j ? corners[c][1] : pieces[l].convex[0].ids[0]);
    emit(tuple, unit);
    return true;
  }


  /// The face whose corners are the k-tuples in loop_; vertices are made here, so none is left unused.
  void emit(const std::vector<Feature>& tuple, const glm::dvec3& unit) {
    const int corners = static_cast<int>(loop_.size()) / k_;
    if (corners < 3) return;  // parallel segments: no area
    progress_tick();
    face_sizes_.push_back(corners);
    for (int c = 0; c < corners; ++c)
      face_indices_.push_back(ids_.id(&loop_[c * k_]));
    face_normals_.push_back(unit);
    for (const Feature& f : tuple) face_dims_.push_back(static_cast<std::int8_t>(f.dim)), face_features_.push_back(f.id);
  }

  const std::vector<const Polyhedron*>& shapes_;
  const int k_;
  TupleIds seen_;  // the tuples of features made (or found empty), each feature as 3·id + dim
  std::vector<int> key_;
  TupleIds ids_;
  std::vector<int> face_sizes_, face_indices_, face_features_;
  std::vector<glm::dvec3> face_normals_;
  std::vector<std::int8_t> face_dims_;
  std::vector<const Loop*> loops_;
  std::vector<size_t> pick_, start_, step_, offset_;  // add's and sum's, kept to spare allocations per face
  std::vector<int> halves_;
  std::vector<int> loop_;  // the k-tuples of the corners of the face being made, one after the other
};

/// The faces of operand o whose normal is n's direction, among its candidates near n.
template <class Candidates, class Dir>
void faces(const Operand<Candidates>& o, const Dir& n, std::vector<Feature>& out, std::vector<int>& scratch) {
  o.near->faces_near(n, scratch);
  for (int g : scratch)
    if (same_point(o.map.normal[g], n)) out.push_back({2, g});
}

/// Which of an operand's features an event asks for. Faces of operands whose face events came earlier are
/// not asked for: every tuple with such a face was found in that face's event (the supporting sets at
/// N_f are those at any positive multiple of N_f), so they would all be duplicates.
enum class Asked { kAll, kNoFaces };

/// Every feature of operand o that supports n locally, among its candidates near n: vertices, edges and
/// faces for two operands, faces, edges and vertices for more. Any order gives the same faces; these keep
/// the order of the PIP and of the combination from before one method served every k, which
/// tests/python/test_golden.py compares face for face.
template <class Candidates, class Dir>
void supporting(const Operand<Candidates>& o, const Dir& n, Asked asked, bool vertices_first, std::vector<Feature>& out,
                std::vector<int>& scratch) {
  out.clear();
  auto vertices = [&] {
    o.near->vertices_near(n, scratch);
    for (int v : scratch)
      if (in_open_cone(o.map, o.features, v, n)) out.push_back({0, v});
  };
  if (vertices_first) vertices();
  if (!vertices_first && asked == Asked::kAll) faces(o, n, out, scratch);
  o.near->edges_near(n, scratch);
  for (int e : scratch)
    if (on_open_arc(o.map, o.features, e, n)) out.push_back({1, e});
  if (vertices_first && asked == Asked::kAll) faces(o, n, out, scratch);
  if (!vertices_first) vertices();
}

/// Operand o's feature x as pieces, written over p (reusing its storage: this runs for every tuple).
template <class Candidates>
void pieces_of(const Operand<Candidates>& o, const Feature& x, Pieces& p) {
  p.has_edges = x.dim > 0, p.cut = false;
  p.whole.ids.clear(), p.whole.dirs.clear();
  p.convex.resize(1);
  if (x.dim == 0) point_loop(x.id, p.convex[0]);
  if (x.dim == 1) edge_loop(o.map, x.id, p.convex[0]);
  if (x.dim == 2 && o.features.convex_face[x.id]) face_loop(o.map, x.id, p.convex[0]);
  if (x.dim == 2 && !o.features.convex_face[x.id]) face_loop(o.map, x.id, p.whole), p.convex.clear();
}

/// Whether the face of a tuple is covered, for every weights, by the face of another tuple the superset also
/// makes, so that it may be left out (k >= 3, Weights::kAny only; see Events::complete). Rule: some operand's
/// feature is a vertex v that is a corner of one of its own faces g whose exact normal is the event's
/// direction n.
///
/// Proof that dropping such a tuple T keeps guarantees (a) and (b). (a): dropping faces never puts one
/// outside. (b): let T' be T with v replaced by g. (i) T' is made: g supports n locally (a face supports its
/// own normal), the other features of T do already, and Σ dim grows, so T' is a tuple of locally supporting
/// features at n with area. It is found in the face event at n of the first operand with a face in T' (that
/// face's normal is n too, as a face supports only its own normal): that event asks every later operand for
/// all its supporting features, faces included, and every earlier one for all but faces, of which T' has
/// none. (ii) For every weights w >= 0, Σ wᵢ·xᵢ over T is a subset of the same sum over T', as v ∈ g: the
/// point sets, not just their planes (a non-convex g is made as triangles whose union is g ⊕ the rest). So
/// every point of ∂C on T's face is on T''s. If T' is dropped too, by another of its vertices, the same holds
/// for T'' and so on: each step turns a vertex into a face, so the chain ends at a tuple that is kept, and
/// containment is transitive. For k = 2 nothing is dropped, so that PIPs stay as they were (a PIP's v ⊕ f faces
/// are few; tests/python/test_golden.py compares them face for face). Not for Weights::kNeighbours: there
/// the others take one vertex and never a face, so T' would not be made.
///
/// Where it matters: k copies of one torus side by side (the case). At its top normal each torus
/// supports the direction with its 8 coplanar top quads and the 8 corners of the inner top ring (reflex
/// there, local_support.hpp), so the superset makes every tuple of 16 features but the 8^k of vertices only,
/// 2·(16^k - 8^k) faces at the two poles, where the rule keeps the 2·8^k tuples of faces.
template <class Dir>
bool covered_by_a_face(const GaussMap& m, const Feature& x, const Dir& n) {
  if (x.dim != 0) return false;
  return !around_vertex(m, x.id, [&](int h, int) { return m.face(h) < 0 || !same_point(m.normal[m.face(h)], n); });
}

template <class Candidates>
class Events {
 public:
  Events(std::vector<Operand<Candidates>>& ops, Builder& out, bool drop_covered)
      : ops_(ops), out_(out), k_(static_cast<int>(ops.size())), drop_covered_(drop_covered) {}

  /// A vertex of feature x: x if it is one (the first of the lowest dimension in supporting()'s order).
  static Feature a_vertex(const GaussMap& m, const Feature& x) {
    if (x.dim == 0) return x;
    return {0, m.from(x.dim == 1 ? 2 * x.id : m.face_first(x.id))};
  }

  /// Completes the features fixed by an event (dims >= 0 at the operands in `fixed`) with every choice of
  /// locally supporting features of the other operands at the event's direction n = direction() (asked
  /// for only if some operand is not fixed: a crossing point costs 512-bit products), and adds their sums,
  /// which lie in the plane with exact normal `plane` and unit normal `normal`. Faces are asked for from the
  /// operands after `faces_from` only (see Asked). An operand i with !every(i) takes one point instead of
  /// every supporting feature, a vertex of its first supporting one: for neighbour weights its weight is zero
  /// wherever the event's face has area, and elsewhere any point of it keeps the face in the combination
  /// (see general_with). A point adds no edges, so a non-convex face there is not cut into triangles.
  template <class Direction, class Every>
  void complete(const std::vector<Feature>& fixed, Direction&& direction, const IVec3& plane, const glm::dvec3& normal,
                int faces_from, Every&& every) {
    lists_.resize(k_), pieces_.resize(k_), tuple_.resize(k_), pick_.assign(k_, 0);
    for (int i = 0; i < k_; ++i) {
      lists_[i].clear();
      if (fixed[i].dim >= 0) {
        lists_[i].push_back(fixed[i]);
        pieces_of(ops_[i], fixed[i], pieces_[i]);  // once for all the tuples below
      } else if (every(i)) {
        supporting(ops_[i], direction(), i > faces_from ? Asked::kAll : Asked::kNoFaces, k_ == 2, lists_[i], scratch_);
      } else {
        supporting(ops_[i], direction(), Asked::kAll, true, lists_[i], scratch_);
        if (!lists_[i].empty()) lists_[i] = {a_vertex(ops_[i].map, lists_[i][0])};
      }
      if (lists_[i].empty()) return;  // operand i has no locally supporting feature at n
    }
    // Tuples covered by another one for all weights (covered_by_a_face): only the unfixed operands' features
    // are looked at (a fixed face or crossing edge is never a vertex).
    const bool drop_covered = k_ >= 3 && drop_covered_;
    for (;;) {
      for (int i = 0; i < k_; ++i) tuple_[i] = lists_[i][pick_[i]];
      bool covered = false;
      for (int i = 0; i < k_ && drop_covered && !covered; ++i)
        covered = fixed[i].dim < 0 && covered_by_a_face(ops_[i].map, tuple_[i], direction());
      if (!covered && out_.first_time(tuple_)) {
        for (int i = 0; i < k_; ++i)
          if (fixed[i].dim < 0) pieces_of(ops_[i], tuple_[i], pieces_[i]);
        out_.add(tuple_, pieces_, plane, normal);
      }
      int i = 0;
      while (i < k_ && ++pick_[i] == lists_[i].size()) pick_[i++] = 0;
      if (i == k_) break;
    }
  }

 private:
  std::vector<Operand<Candidates>>& ops_;
  Builder& out_;
  const int k_;
  const bool drop_covered_;  // leave out the tuples covered_by_a_face
  std::vector<std::vector<Feature>> lists_;  // per operand: its features at n
  std::vector<Pieces> pieces_;
  std::vector<Feature> tuple_;
  std::vector<size_t> pick_;
  std::vector<int> scratch_;
};

/// Every operand's map (parallel normals welded to the earlier operands'), features and candidate search.
/// The first operand's faces are never asked for (see Asked): its index holds none.
template <class Candidates>
std::vector<Operand<Candidates>> operands(const std::vector<const Polyhedron*>& shapes) {
  const int k = static_cast<int>(shapes.size());
  std::vector<Operand<Candidates>> ops(k);
  for (int i = 0; i < k; ++i) {
    ops[i].map = build_gauss_map(*shapes[i]);
    // Parallel within kParallelAngle: exactly, so that they give one F⊕F face (no validity check, unlike the
    // convex method's weld_parallel: the maps of non-convex polyhedra overlap themselves anyway).
    for (int j = 0; j < i; ++j) snap_parallel(ops[j].map, ops[i].map, kParallelAngle);
    ops[i].features = classify(ops[i].map);
    if constexpr (std::is_same_v<Candidates, SphereIndex>)
      ops[i].near = std::make_unique<SphereIndex>(ops[i].map, ops[i].features, cell_size(ops[i].map, ops[i].features), i > 0);
    else
      ops[i].near = std::make_unique<AllCandidates>(ops[i].map);
  }
  return ops;
}

/// The faces at every face normal of every operand. O(Σ F_i · q) for q the cost of a candidate query. For
/// Weights::kNeighbours only one neighbour, i - 1 or i + 1, of the face's operand i at a time takes every
/// supporting feature.
template <class Candidates>
void face_events(const std::vector<Operand<Candidates>>& ops, Weights weights, Events<Candidates>& events) {
  const int k = static_cast<int>(ops.size());
  std::vector<Feature> fixed(k);
  for (int i = 0; i < k; ++i) {
    const GaussMap& m = ops[i].map;
    for (int f = 0; f < m.num_faces(); ++f) {
      std::fill(fixed.begin(), fixed.end(), Feature{-1, -1});
      fixed[i] = {2, f};
      auto normal = [&]() -> const IVec3& { return m.normal[f]; };
      if (weights == Weights::kAny) {
        events.complete(fixed, normal, m.normal[f], m.unit[f], i, [](int) { return true; });
        continue;
      }
      // The faces of the pair (i - 1, i), then of (i, i + 1): each with one feature of the other neighbour,
      // which has weight zero there (every supporting feature of both would make their product).
      for (const int side : {i - 1, i + 1})
        if (side >= 0 && side < k)
          events.complete(fixed, normal, m.normal[f], m.unit[f], i, [side](int j) { return j == side; });
    }
  }
}

/// The faces at the crossing of convex edge ea of operand i with convex edge eb of operand j, if their arcs
/// cross properly.
template <class Candidates>
void crossing_event(const std::vector<const Polyhedron*>& shapes, const std::vector<Operand<Candidates>>& ops, int i,
                    int ea, int j, int eb, Weights weights, Events<Candidates>& events, std::vector<Feature>& fixed) {
  const GaussMap &ma = ops[i].map, &mb = ops[j].map;
  const IVec3 &p = ma.normal[ma.face(2 * ea)], &q = ma.normal[ma.across(2 * ea)];
  const IVec3 &r = mb.normal[mb.face(2 * eb)], &s = mb.normal[mb.across(2 * eb)];
  if (!proper_crossing(p, q, r, s)) return;
  // The crossing lies inside A's arc, which is shorter than a half circle: the arc's middle tells its side.
  const glm::dvec3 mid = ma.unit[ma.face(2 * ea)] + ma.unit[ma.across(2 * ea)];
  // The plane of the sum is spanned by the two edges: their exact cross product (below 2^55), turned to
  // face n, orders the edges of the sum by angle. Edges parallel within kParallelAngle (a model and its
  // copy turned in float32) would give a sliver of no area, which adds nothing to the covering: none is made.
  IVec3 plane = ivec(cross(ma.dir[2 * ea], mb.dir[2 * eb]));
  const glm::dvec3 da = to_dvec(ma.dir[2 * ea]), db = to_dvec(mb.dir[2 * eb]);
  if (glm::length(to_dvec(plane)) <= std::sin(kParallelAngle) * glm::length(da) * glm::length(db)) return;
  if (glm::dot(to_dvec(plane), mid) < 0) plane = neg(plane);
  // The face's normal from the input edges, as precise as the coordinates (the crossing point of the arcs
  // carries the snapping of the normals, 2^-25 of the extent).
  const glm::dvec3 ua = shapes[i]->vertex(ma.to(2 * ea)) - shapes[i]->vertex(ma.from(2 * ea));
  const glm::dvec3 ub = shapes[j]->vertex(mb.to(2 * eb)) - shapes[j]->vertex(mb.from(2 * eb));
  glm::dvec3 normal = glm::normalize(glm::cross(ua, ub));
  if (glm::dot(normal, mid) < 0) normal = -normal;
  std::fill(fixed.begin(), fixed.end(), Feature{-1, -1});
  fixed[i] = {1, ea}, fixed[j] = {1, eb};
  std::optional<BigDir> n;
  auto direction = [&]() -> const BigDir& {
    if (!n) n = crossing_point(p, q, r, s);
    return *n;
  };
  // Every face of an operand at n was found in its face event.
  events.complete(fixed, direction, plane, normal, static_cast<int>(ops.size()),
                  [&](int) { return weights == Weights::kAny; });
}

/// The E⊕E faces: every proper crossing of two operands' convex edge arcs, each A arc walked through the
/// cells of B's index it passes. O(Σ E_i · (s + r) + X · q) for X crossings (edges_along in sphere_index.hpp).
/// For Weights::kNeighbours, of neighbouring operands only, the others taking one feature each.
template <class Candidates>
void crossing_events(const std::vector<const Polyhedron*>& shapes, const std::vector<Operand<Candidates>>& ops,
                     Weights weights, Events<Candidates>& events) {
  const int k = static_cast<int>(ops.size());
  std::vector<Feature> fixed(k);
  std::vector<int> found;
  for (int i = 0; i < k; ++i)
    for (int j = i + 1; j < (weights == Weights::kAny ? k : std::min(k, i + 2)); ++j) {
      const GaussMap& ma = ops[i].map;
      for (int ea = 0; ea < ma.num_halfedges() / 2; ++ea) {
        if (!ops[i].features.convex_edge[ea]) continue;
        ops[j].near->edges_along(ma.normal[ma.face(2 * ea)], ma.normal[ma.across(2 * ea)], found);
        for (int eb : found)
          if (ops[j].features.convex_edge[eb]) crossing_event(shapes, ops, i, ea, j, eb, weights, events, fixed);
      }
    }
}

/// Weights::kNeighbours (a PIP sequence: only w_i and w_(i+1) non-zero at a time) needs, for each i, the faces
/// of the two-shape superset of P_i and P_(i+1) only: a face with area there is a sum of features of those two
/// alone, found in a face event of one of them (with every supporting feature of the other, its neighbour) or
/// in a crossing of their arcs. The other operands have weight zero on that segment, so one point of each
/// completes the tuple (a vertex of its support at n, so the extra faces stay near the boundary), and any point
/// keeps the face in the combination on the other segments too (guarantee a). So the faces grow as the sum of
/// the pairs' supersets, not as their product.
template <class Candidates>
Combination general_with(const std::vector<const Polyhedron*>& shapes, Weights weights, Tuples tuples) {
  std::vector<Operand<Candidates>> ops = operands<Candidates>(shapes);
  Builder out(shapes);
  Events<Candidates> events(ops, out, weights == Weights::kAny && tuples == Tuples::kDropCovered);
  face_events(ops, weights, events);
  crossing_events(shapes, ops, weights, events);
  return out.take();
}

/// Candidate pairs the exhaustive search tests: every face of an operand against every vertex and edge of
/// the others, every pair of faces and every pair of edges of two operands once.
double candidate_pairs(const std::vector<const Polyhedron*>& shapes) {
  double pairs = 0;
  for (size_t i = 0; i < shapes.size(); ++i)
    for (size_t j = 0; j < shapes.size(); ++j) {
      const Polyhedron &p = *shapes[i], &q = *shapes[j];
      if (i != j) pairs += double(p.num_faces()) * (q.num_vertices() + q.num_edges());
      if (i < j) pairs += double(p.num_faces()) * q.num_faces() + double(p.num_edges()) * q.num_edges();
    }
  return pairs;
}

}  // namespace
}  // namespace detail

Combination combine_general(const std::vector<const Polyhedron*>& shapes, Search search, Weights weights,
                            Tuples tuples) {
  if (shapes.empty()) throw std::invalid_argument("combine needs at least one shape");
  // Below some 30,000 candidate pairs, testing them all is faster than building the index (kIndexAbovePairs).
  if (search == Search::kAuto) search = detail::candidate_pairs(shapes) < kIndexAbovePairs ? Search::kAll : Search::kIndex;
  return search == Search::kIndex ? detail::general_with<detail::SphereIndex>(shapes, weights, tuples)
                                  : detail::general_with<detail::AllCandidates>(shapes, weights, tuples);
}

Combination combine(const std::vector<const Polyhedron*>& shapes, Method method, Weights weights) {
  if (method == Method::kGeneral) return combine_general(shapes, Search::kAuto, weights);
  if (method == Method::kConvex) return combine(shapes);
  for (const Polyhedron* p : shapes)
    if (!p->is_convex()) return combine_general(shapes, Search::kAuto, weights);
  try {
    return combine(shapes);
  } catch (const GeometryError& e) {
    // A partial sum with faces too thin for its normals ("convex only within tolerance"): the general
    // method needs no partial sum, so it still finds the faces, as a superset.
    if (e.problem() != GeometryProblem::kUnresolvable) throw;
    return combine_general(shapes, Search::kAuto, weights);
  }
}

}  // namespace pip
