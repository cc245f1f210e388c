// Convex PIP by overlay of two Gauss maps (see pip.hpp for the contract and complexity).
//
// Faces of C are points of the overlay: A face normals, B face normals, and crossings of an A arc with a
// B arc. Vertices of C are the cells of the overlay: pairs (a, b) whose normal cones overlap in an open
// set. Walking the A arcs through B's map visits exactly the crossings, so the work follows the output.
#include <algorithm>
#include <cmath>
#include <deque>
#include <sstream>
#include <stdexcept>
#include <unordered_map>

#include <glm/geometric.hpp>

#include "exact.hpp"
#include "gauss_map.hpp"
#include "grid.hpp"
#include "pip/pip.hpp"

namespace pip {
namespace detail {
namespace {

/// Where a point of the sphere lies in a map: inside a vertex region, strictly inside an edge's arc
/// (id = a halfedge of that edge), or on a face's point.
struct Location {
  enum Type : std::uint8_t { kRegion, kArc, kPoint } type;
  int id;
  bool operator==(const Location& o) const {
    return type == o.type && (type == kArc ? GaussMap::edge(id) == GaussMap::edge(o.id) : id == o.id);
  }
};

[[noreturn]] void inconsistent(const char* where) {
  throw std::logic_error(std::string("convex PIP: inconsistent Gauss map walk (") + where +
                         "); please report this input");
}

/// Brute-force location of q, used once per map to seed the walks. O(V + E + F).
Location locate(const GaussMap& m, const IVec3& q) {
  for (int f = 0; f < m.num_faces(); ++f)
    if (same_point(m.normal[f], q)) return {Location::kPoint, f};
  for (int h = 0; h < m.num_halfedges(); h += 2)
    if (strictly_between(m.normal[m.face[h]], m.normal[m.across(h)], q)) return {Location::kArc, h};
  for (int v = 0; v < m.num_vertices(); ++v) {
    bool inside = true;
    const int h0 = m.vertex_out[v];
    for (int h = h0, g = m.rotate(h0); inside; h = g, g = m.rotate(g)) {
      inside = orient(m.normal[m.face[h]], m.normal[m.face[g]], q) > 0;
      if (g == h0) break;
    }
    if (inside) return {Location::kRegion, v};
  }
  inconsistent("locate");
}

/// Walks the short arc p -> q through map m, starting at the location of p, and returns the location of
/// q. Calls cross(h) for every arc of m crossed properly, with h oriented so that the walk crosses it from
/// its left (region to(h)) to its right. Cost: O(sum of the degrees of the regions and faces passed).
template <class OnCross>
Location walk(const GaussMap& m, Location at, const IVec3& p, const IVec3& q, OnCross&& cross) {
  int skip_edge = -1, skip_face = -1;  // the feature through which the walk entered the current region
  enum { kRegion, kPoint, kAlong } state;
  int id = at.id;
  switch (at.type) {
    case Location::kPoint: state = kPoint; break;
    case Location::kRegion: state = kRegion; break;
    case Location::kArc: {
      const int h = at.id;
      const int s = orient(m.normal[m.face[h]], m.normal[m.across(h)], q);
      if (s != 0) {
        state = kRegion, id = s > 0 ? m.to[h] : m.from(h), skip_edge = GaussMap::edge(h);
      } else {
        state = kAlong, id = same_direction(p, m.normal[m.across(h)], q) ? h : h ^ 1;
      }
      break;
    }
  }
  for (size_t steps = 0; steps <= 4 * m.to.size() + 8; ++steps) {
    if (state == kAlong) {
      const IVec3& end = m.normal[m.across(id)];
      if (same_point(end, q)) return {Location::kPoint, m.across(id)};
      if (strictly_between(m.normal[m.face[id]], end, q)) return {Location::kArc, id};
      state = kPoint, id = m.across(id);
    } else if (state == kPoint) {
      const IVec3& n = m.normal[id];
      if (same_point(n, q)) return {Location::kPoint, id};
      const int h0 = m.face_first[id];
      int next_state = -1;
      for (int h = h0;;) {
        const int g = m.next[h];
        const IVec3& a = m.normal[m.across(h)];
        const int s = orient(n, a, q);
        if (s == 0 && same_direction(n, a, q)) { next_state = kAlong, id = h; break; }
        if (s > 0 && orient(n, q, m.normal[m.across(g)]) > 0) {
          next_state = kRegion, skip_face = id, skip_edge = -1, id = m.to[h];
          break;
        }
        if ((h = g) == h0) break;
      }
      if (next_state < 0) inconsistent("point");
      state = next_state == kAlong ? kAlong : kRegion;
    } else {  // kRegion: corners c_i = face(h_i) counter-clockwise, arc i from c_i to c_{i+1}
      const int v = id, h0 = m.vertex_out[v];
      bool closed = true;
      int zeros = 0, zero_h = -1;
      for (int h = h0;;) {
        const int g = m.rotate(h);
        const IVec3& c = m.normal[m.face[h]];
        if (same_point(c, q)) return {Location::kPoint, m.face[h]};
        const int s = orient(c, m.normal[m.face[g]], q);
        if (s < 0) closed = false;
        if (s == 0) ++zeros, zero_h = g ^ 1;  // the arc from c_i to c_{i+1} is that of opposite(h_{i+1})
        if ((h = g) == h0) break;
      }
      if (closed) {
        if (zeros == 0) return {Location::kRegion, v};
        if (zeros == 1) return {Location::kArc, zero_h};
        inconsistent("region corner");
      }
      int exit = -1;
      for (int h = h0;;) {
        const int g = m.rotate(h);
        if (GaussMap::edge(g) != skip_edge &&
            proper_crossing(p, q, m.normal[m.face[h]], m.normal[m.face[g]])) {
          exit = g;
          break;
        }
        if ((h = g) == h0) break;
      }
      if (exit >= 0) {
        cross(exit ^ 1);
        skip_edge = GaussMap::edge(exit), skip_face = -1, id = m.to[exit];
        continue;
      }
      int corner = -1;
      for (int h = h0;;) {
        if (m.face[h] != skip_face && strictly_between(p, q, m.normal[m.face[h]])) { corner = m.face[h]; break; }
        if ((h = m.rotate(h)) == h0) break;
      }
      if (corner < 0) inconsistent("region exit");
      state = kPoint, id = corner;
    }
  }
  inconsistent("walk does not end");
}

struct Crossing {
  int ha, hb;  // the A arc of ha crosses the B arc of hb from hb's left to its right
};

/// Locates every face normal of `from` in map `in` by a breadth-first walk over the faces of `from`,
/// each edge's arc walked once. Reports every crossing (halfedge of from, halfedge of in).
template <class OnCross>
std::vector<Location> locate_all(const GaussMap& from, const GaussMap& in, OnCross&& on_cross) {
  std::vector<Location> loc(from.num_faces(), Location{Location::kRegion, -1});
  std::vector<char> walked(from.num_halfedges() / 2, 0), seen(from.num_faces(), 0);
  std::deque<int> queue{0};
  loc[0] = locate(in, from.normal[0]);
  seen[0] = 1;
  while (!queue.empty()) {
    const int f = queue.front();
    queue.pop_front();
    const int h0 = from.face_first[f];
    for (int h = h0;;) {
      if (!walked[GaussMap::edge(h)]) {
        walked[GaussMap::edge(h)] = 1;
        const int g = from.across(h);
        const Location at = walk(in, loc[f], from.normal[f], from.normal[g], [&](int hb) { on_cross(h, hb); });
        if (!seen[g]) seen[g] = 1, loc[g] = at, queue.push_back(g);
        else if (!(loc[g] == at)) inconsistent("two walks disagree");
      }
      if ((h = from.next[h]) == h0) break;
    }
  }
  return loc;
}

/// One direction leaving an overlay point, from side 0 (A) or 1 (B), and the region that follows it
/// counter-clockwise.
struct Spoke {
  IVec3 towards;
  int side, region_after;
};

/// The arcs of map m leaving point n where n has location `at`, appended to `out`. Returns the region of n
/// when no arc leaves it (n inside a region), else -1.
int spokes(const GaussMap& m, const Location& at, int side, std::vector<Spoke>& out) {
  switch (at.type) {
    case Location::kRegion: return at.id;
    case Location::kArc:
      out.push_back({m.normal[m.across(at.id)], side, m.to[at.id]});
      out.push_back({m.normal[m.face[at.id]], side, m.from(at.id)});
      return -1;
    case Location::kPoint: {
      const int h0 = m.face_first[at.id];
      for (int h = h0;;) {
        out.push_back({m.normal[m.across(h)], side, m.to[h]});
        if ((h = m.next[h]) == h0) break;
      }
      return -1;
    }
  }
  return -1;
}

/// Sorts spokes counter-clockwise around n starting from the first one, exactly.
void sort_around(const IVec3& n, std::vector<Spoke>& s) {
  const IVec3 r = s[0].towards;
  auto half = [&](const IVec3& m) {
    const int o = orient(n, r, m);
    return (o > 0 || (o == 0 && same_direction(n, r, m))) ? 0 : 1;
  };
  std::sort(s.begin(), s.end(), [&](const Spoke& a, const Spoke& b) {  // ties (parallel edges) are grouped later
    const int ha = half(a.towards), hb = half(b.towards);
    if (ha != hb) return ha < hb;
    return orient(n, a.towards, b.towards) > 0;
  });
}

class Assembler {
 public:
  Assembler(const Polyhedron& a, const Polyhedron& b) : a_(a), b_(b) {}

  /// The face of C at overlay point n: the cells around n, counter-clockwise.
  void add_point_face(const IVec3& n, const GaussMap& ma, const Location& la, const GaussMap& mb,
                      const Location& lb, FaceKind kind, std::array<int, 2> src, const glm::dvec3& normal) {
    spokes_.clear();
    int cur[2] = {spokes(ma, la, 0, spokes_), spokes(mb, lb, 1, spokes_)};
    sort_around(n, spokes_);
    for (const Spoke& s : spokes_) cur[s.side] = s.region_after;  // the regions just before the first spoke
    loop_.clear();
    for (size_t i = 0; i < spokes_.size();) {
      size_t j = i;
      for (; j < spokes_.size(); ++j) {  // spokes leaving in the same direction (parallel edges) are one
        if (j > i && !(orient(n, spokes_[i].towards, spokes_[j].towards) == 0 &&
                       same_direction(n, spokes_[i].towards, spokes_[j].towards)))
          break;
        cur[spokes_[j].side] = spokes_[j].region_after;
      }
      loop_.push_back(vertex(cur[0], cur[1]));
      i = j;
    }
    emit(kind, src, normal);
  }

  void add_edge_edge(const GaussMap& ma, const GaussMap& mb, const Crossing& c) {
    const int ta = ma.to[c.ha], fa = ma.from(c.ha), tb = mb.to[c.hb], fb = mb.from(c.hb);
    loop_ = {vertex(ta, fb), vertex(ta, tb), vertex(fa, tb), vertex(fa, fb)};
    const glm::dvec3 da = a_.vertex(ta) - a_.vertex(fa), db = b_.vertex(tb) - b_.vertex(fb);
    glm::dvec3 n = glm::normalize(glm::cross(da, db));
    // The walk crosses hb from left to right, which puts the A edge's direction before the B edge's.
    if (glm::dot(n, ma.unit[ma.face[c.ha]] + ma.unit[ma.across(c.ha)]) < 0) n = -n;
    emit(FaceKind::kEE, {GaussMap::edge(c.ha), GaussMap::edge(c.hb)}, n);
  }

  Pip take() { return std::move(out_); }

 private:
  int vertex(int va, int vb) {
    const std::uint64_t key = (static_cast<std::uint64_t>(va) << 32) | static_cast<std::uint32_t>(vb);
    auto [it, fresh] = ids_.emplace(key, static_cast<int>(out_.v0.size()));
    if (fresh) {
      out_.v0.push_back(a_.vertex(va));
      out_.v1.push_back(b_.vertex(vb));
      out_.sources.push_back({va, vb});
    }
    return it->second;
  }

  void emit(FaceKind kind, std::array<int, 2> src, const glm::dvec3& normal) {
    if (loop_.size() < 3) inconsistent("face with fewer than three cells");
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
  std::vector<Spoke> spokes_;
  std::vector<int> loop_;
};

FaceKind kind_of(int dim_a, int dim_b) { return static_cast<FaceKind>(3 * dim_a + dim_b); }
int dim_of(Location::Type t) { return t == Location::kRegion ? 0 : t == Location::kArc ? 1 : 2; }
int feature_id(const Location& l) { return l.type == Location::kArc ? GaussMap::edge(l.id) : l.id; }

/// For each normal of b, the index of a normal of a within `angle` of it (the nearest), or -1.
/// Expected O(F_A + F_B) by hashing the unit normals on a grid of the angle's chord.
std::vector<int> parallel_to(const std::vector<glm::dvec3>& a, const std::vector<glm::dvec3>& b, double angle) {
  const double cell = 2 * std::sin(angle / 2);
  std::unordered_multimap<std::uint64_t, int> grid;
  for (size_t i = 0; i < a.size(); ++i) grid.emplace(cell_key(a[i], cell, 0, 0, 0), static_cast<int>(i));
  std::vector<int> pick(b.size(), -1);
  for (size_t j = 0; j < b.size(); ++j) {
    double best = cell;
    for_neighbour_cells(b[j], cell, [&](std::uint64_t key) {
      auto range = grid.equal_range(key);
      for (auto it = range.first; it != range.second; ++it) {
        const double dist = glm::distance(a[it->second], b[j]);
        if (dist <= best) best = dist, pick[j] = it->second;
      }
    });
  }
  return pick;
}

std::vector<glm::dvec3> unit_normals(const Polyhedron& p) {
  std::vector<glm::dvec3> n(p.num_faces());
  for (int f = 0; f < p.num_faces(); ++f) n[f] = p.face_normal(f);
  return n;
}

GaussMap checked_map(const Polyhedron& p, const std::vector<IVec3>& normals, const char* name) {
  GaussMap m = build_gauss_map(p, normals);
  const std::string problem = check_gauss_map(m);
  if (!problem.empty())
    throw GeometryError(GeometryProblem::kUnresolvable,
                        std::string(name) + " is convex only within tolerance: " + problem);
  return m;
}

/// Two adjacent output faces whose normals agree within this angle are one face of C split by rounding:
/// an edge of one operand parallel to a face of the other whose faces are planar only up to rounding
/// (a prism rotated about an axis in double) leaves the face's point a hair off the edge's arc, and the
/// overlay then cuts the F⊕E face into an F⊕V and E⊕E pieces. The pieces' normals agree to double rounding
/// (1e-16 rad), while true neighbours differ at least by the float32 noise of the input (1e-7 rad).
constexpr double kSplitFaceAngle = 1e-10;

bool has_split_faces(const Pip& pip) {
  std::unordered_map<std::uint64_t, int> face_of;  // directed edge -> face
  face_of.reserve(pip.face_indices.size());
  const double chord = 2 * std::sin(kSplitFaceAngle / 2);
  for (int pass = 0; pass < 2; ++pass) {
    size_t at = 0;
    for (size_t f = 0; f < pip.face_sizes.size(); ++f) {
      const int n = pip.face_sizes[f];
      for (int k = 0; k < n; ++k) {
        const std::uint64_t u = pip.face_indices[at + k], v = pip.face_indices[at + (k + 1) % n];
        if (pass == 0) {
          face_of[u << 32 | v] = static_cast<int>(f);
        } else if (u < v) {
          const int g = face_of.at(v << 32 | u);
          if (glm::distance(pip.face_normals[f], pip.face_normals[g]) <= chord) return true;
        }
      }
      at += n;
    }
  }
  return false;
}

/// Merges the split faces back (see kSplitFaceAngle) with the polyhedron conditioning, applied to C(0.5):
/// the merge keeps for all t, since the pieces' normals do not depend on t. O(output) when nothing is
/// split, which is the common case.
Pip merge_split_faces(Pip pip) {
  if (!has_split_faces(pip)) return pip;
  std::vector<double> xyz;
  for (const auto& q : positions(pip, 0.5)) xyz.insert(xyz.end(), {q.x, q.y, q.z});
  const Polyhedron c(xyz, pip.face_sizes, pip.face_indices, PolyhedronOptions{kSplitFaceAngle, 0.0});
  Pip out;
  out.v0.resize(c.num_vertices()), out.v1.resize(c.num_vertices()), out.sources.resize(c.num_vertices());
  for (size_t i = 0; i < pip.v0.size(); ++i) {
    const int j = c.vertex_map()[i];
    if (j >= 0) out.v0[j] = pip.v0[i], out.v1[j] = pip.v1[i], out.sources[j] = pip.sources[i];
  }
  out.face_sizes = c.face_sizes();
  out.face_indices = c.face_indices();
  // Each merged face takes, per operand, the largest feature among its pieces (F⊕V + E⊕E = F⊕E).
  std::vector<int> best_a(c.num_faces(), -1), best_b(c.num_faces(), -1);
  for (size_t f = 0; f < pip.face_kinds.size(); ++f) {
    const int g = c.face_map()[f];
    if (best_a[g] < 0 || dim_a(pip.face_kinds[f]) > dim_a(pip.face_kinds[best_a[g]])) best_a[g] = static_cast<int>(f);
    if (best_b[g] < 0 || dim_b(pip.face_kinds[f]) > dim_b(pip.face_kinds[best_b[g]])) best_b[g] = static_cast<int>(f);
  }
  for (int g = 0; g < c.num_faces(); ++g) {
    const FaceKind ka = pip.face_kinds[best_a[g]], kb = pip.face_kinds[best_b[g]];
    out.face_kinds.push_back(static_cast<FaceKind>(3 * dim_a(ka) + dim_b(kb)));
    out.face_sources.push_back({pip.face_sources[best_a[g]][0], pip.face_sources[best_b[g]][1]});
    out.face_normals.push_back(pip.face_normals[dim_a(ka) >= dim_b(kb) ? best_a[g] : best_b[g]]);
  }
  return out;
}

}  // namespace
}  // namespace detail

Pip interpolate_convex(const Polyhedron& a, const Polyhedron& b) {
  using namespace detail;
  if (!a.is_convex()) throw GeometryError(GeometryProblem::kNotConvex, "A is not convex");
  if (!b.is_convex()) throw GeometryError(GeometryProblem::kNotConvex, "B is not convex");
  const GaussMap ma = checked_map(a, exact_normals(a), "A");
  // Normals of B within kParallelAngle of one of A take A's exact normal, unless that bends B's map.
  const std::vector<IVec3> own_b = exact_normals(b);
  std::vector<IVec3> nb = own_b;
  const std::vector<int> match = parallel_to(unit_normals(a), unit_normals(b), kParallelAngle);
  for (size_t g = 0; g < nb.size(); ++g)
    if (match[g] >= 0) nb[g] = ma.normal[match[g]];
  GaussMap mb = build_gauss_map(b, nb);
  if (!check_gauss_map(mb).empty()) mb = checked_map(b, own_b, "B");

  std::vector<Crossing> crossings;
  const std::vector<Location> a_in_b = locate_all(ma, mb, [&](int ha, int hb) { crossings.push_back({ha, hb}); });
  size_t b_crossings = 0;
  const std::vector<Location> b_in_a = locate_all(mb, ma, [&](int, int) { ++b_crossings; });
  if (b_crossings != crossings.size()) inconsistent("crossing counts differ");

  Assembler out(a, b);
  for (int f = 0; f < ma.num_faces(); ++f) {
    const Location self{Location::kPoint, f};
    const Location& l = a_in_b[f];
    out.add_point_face(ma.normal[f], ma, self, mb, l, kind_of(2, dim_of(l.type)), {f, feature_id(l)}, ma.unit[f]);
  }
  for (int g = 0; g < mb.num_faces(); ++g) {
    const Location& l = b_in_a[g];
    if (l.type == Location::kPoint) continue;  // F⊕F, made from A's side
    const Location self{Location::kPoint, g};
    out.add_point_face(mb.normal[g], ma, l, mb, self, kind_of(dim_of(l.type), 2), {feature_id(l), g}, mb.unit[g]);
  }
  for (const Crossing& c : crossings) out.add_edge_edge(ma, mb, c);
  Pip pip = merge_split_faces(out.take());
  pip.exact = true;
  pip.method = Method::kConvex;
  return pip;
}

}  // namespace pip
