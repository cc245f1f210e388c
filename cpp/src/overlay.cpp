// Overlay of two Gauss maps (see overlay.hpp).
#include "overlay.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <optional>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <unordered_map>

#include <glm/geometric.hpp>

#include "angle_order.hpp"
#include "exact.hpp"
#include "grid.hpp"
#include "pip/progress.hpp"
#include "tuple_ids.hpp"

namespace pip::detail {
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
    if (strictly_between(m.normal[m.face(h)], m.normal[m.across(h)], q)) return {Location::kArc, h};
  for (int v = 0; v < m.num_vertices(); ++v) {
    const bool inside =
        around_vertex(m, v, [&](int h, int g) { return orient(m.normal[m.face(h)], m.normal[m.face(g)], q) > 0; });
    if (inside) return {Location::kRegion, v};
  }
  inconsistent("locate");
}

/// Walks the short arc p -> q through map m, from the location of p to that of q, one feature at a time:
/// along an arc of m, at a point of m, or through a vertex region. Calls cross(h) for every arc of m
/// crossed properly, with h oriented so that the walk crosses it from its left (region to(h)) to its right.
/// Cost: O(sum of the degrees of the regions and faces passed).
template <class OnCross>
class Walk {
 public:
  Walk(const GaussMap& m, const IVec3& p, const IVec3& q, OnCross& cross) : m_(m), p_(p), q_(q), cross_(cross) {}

  Location from(const Location& at) {
    start(at);
    for (size_t steps = 0; steps <= 4 * static_cast<size_t>(m_.num_halfedges()) + 8; ++steps) {
      std::optional<Location> end = state_ == kAlong ? along() : state_ == kPoint ? point() : region();
      if (end) return *end;
    }
    inconsistent("walk does not end");
  }

 private:
  void start(const Location& at) {
    id_ = at.id;
    if (at.type == Location::kPoint) { state_ = kPoint; return; }
    if (at.type == Location::kRegion) { state_ = kRegion; return; }
    const int h = at.id;
    const int s = orient(m_.normal[m_.face(h)], m_.normal[m_.across(h)], q_);
    if (s != 0) state_ = kRegion, id_ = s > 0 ? m_.to(h) : m_.from(h), skip_edge_ = GaussMap::edge(h);
    else state_ = kAlong, id_ = same_direction(p_, m_.normal[m_.across(h)], q_) ? h : h ^ 1;
  }

  /// Along the arc of halfedge id_, towards its end.
  std::optional<Location> along() {
    const IVec3& end = m_.normal[m_.across(id_)];
    if (same_point(end, q_)) return Location{Location::kPoint, m_.across(id_)};
    if (strictly_between(m_.normal[m_.face(id_)], end, q_)) return Location{Location::kArc, id_};
    state_ = kPoint, id_ = m_.across(id_);
    return std::nullopt;
  }

  /// At the point of face id_: leave along one of its arcs, or into the region between two.
  std::optional<Location> point() {
    const IVec3& n = m_.normal[id_];
    if (same_point(n, q_)) return Location{Location::kPoint, id_};
    const int f = id_;
    const bool left = !around_face(m_, f, [&](int h, int g) {
      const IVec3& a = m_.normal[m_.across(h)];
      const int s = orient(n, a, q_);
      if (s == 0 && same_direction(n, a, q_)) return state_ = kAlong, id_ = h, false;
      if (s > 0 && orient(n, q_, m_.normal[m_.across(g)]) > 0)
        return state_ = kRegion, skip_face_ = f, skip_edge_ = -1, id_ = m_.to(h), false;
      return true;
    });
    if (!left) inconsistent("point");
    return std::nullopt;
  }

  /// In the region of vertex id_ (corners c_i = face(h_i) counter-clockwise, arc i from c_i to c_{i+1}):
  /// q is inside, or the walk leaves through an arc or a corner.
  std::optional<Location> region() {
    const int v = id_;
    bool closed = true;
    int zeros = 0, zero_h = -1, at_q = -1;
    around_vertex(m_, v, [&](int h, int g) {
      const IVec3& c = m_.normal[m_.face(h)];
      if (same_point(c, q_)) return at_q = m_.face(h), false;
      const int s = orient(c, m_.normal[m_.face(g)], q_);
      if (s < 0) closed = false;
      if (s == 0) ++zeros, zero_h = g ^ 1;  // the arc from c_i to c_{i+1} is that of opposite(h_{i+1})
      return true;
    });
    if (at_q >= 0) return Location{Location::kPoint, at_q};
    if (closed) {
      if (zeros == 0) return Location{Location::kRegion, v};
      if (zeros == 1) return Location{Location::kArc, zero_h};
      inconsistent("region corner");
    }
    int exit = -1;
    around_vertex(m_, v, [&](int h, int g) {
      if (GaussMap::edge(g) != skip_edge_ && proper_crossing(p_, q_, m_.normal[m_.face(h)], m_.normal[m_.face(g)]))
        return exit = g, false;
      return true;
    });
    if (exit >= 0) {
      cross_(exit ^ 1);
      skip_edge_ = GaussMap::edge(exit), skip_face_ = -1, id_ = m_.to(exit);
      return std::nullopt;
    }
    int corner = -1;
    around_vertex(m_, v, [&](int h, int) {
      if (m_.face(h) != skip_face_ && strictly_between(p_, q_, m_.normal[m_.face(h)]))
        return corner = m_.face(h), false;
      return true;
    });
    if (corner < 0) inconsistent("region exit");
    state_ = kPoint, id_ = corner;
    return std::nullopt;
  }

  const GaussMap& m_;
  const IVec3 &p_, &q_;
  OnCross& cross_;
  enum { kRegion, kPoint, kAlong } state_ = kRegion;
  int id_ = -1;
  int skip_edge_ = -1, skip_face_ = -1;  // the feature through which the walk entered the current region
};

template <class OnCross>
Location walk(const GaussMap& m, const Location& at, const IVec3& p, const IVec3& q, OnCross&& cross) {
  return Walk<std::remove_reference_t<OnCross>>(m, p, q, cross).from(at);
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
    around_face(from, f, [&](int h, int) {
      if (walked[GaussMap::edge(h)]) return;
      walked[GaussMap::edge(h)] = 1;
      const int g = from.across(h);
      const Location at = walk(in, loc[f], from.normal[f], from.normal[g], [&](int hb) { on_cross(h, hb); });
      if (!seen[g]) seen[g] = 1, loc[g] = at, queue.push_back(g);
      else if (!(loc[g] == at)) inconsistent("two walks disagree");
    });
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
      out.push_back({m.normal[m.across(at.id)], side, m.to(at.id)});
      out.push_back({m.normal[m.face(at.id)], side, m.from(at.id)});
      return -1;
    case Location::kPoint: {
      around_face(m, at.id, [&](int h, int) { out.push_back({m.normal[m.across(h)], side, m.to(h)}); });
      return -1;
    }
  }
  return -1;
}

/// Sorts spokes counter-clockwise around n starting from the first one, exactly.
void sort_around(const IVec3& n, std::vector<Spoke>& s) {
  const CounterClockwiseFrom before(n, s[0].towards, CounterClockwiseFrom::Along::kSphere);
  // Ties (parallel edges) are grouped later.
  std::sort(s.begin(), s.end(), [&](const Spoke& a, const Spoke& b) { return before(a.towards, b.towards); });
}

class Assembler {
 public:

  /// The face of C at overlay point n: the cells around n, counter-clockwise.
  void add_point_face(const IVec3& n, const GaussMap& ma, const Location& la, const GaussMap& mb,
                      const Location& lb, FaceKind kind, std::array<int, 2> src, const glm::dvec3& unit) {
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
    emit(kind, src, n, unit);
  }

  void add_edge_edge(const GaussMap& ma, const GaussMap& mb, const Crossing& c) {
    const int ta = ma.to(c.ha), fa = ma.from(c.ha), tb = mb.to(c.hb), fb = mb.from(c.hb);
    loop_ = {vertex(ta, fb), vertex(ta, tb), vertex(fa, tb), vertex(fa, fb)};
    // The normal is the crossing point, exactly da × db for planar faces (components below 2^55). It lies
    // inside the A arc, which is shorter than a half circle: that fixes its sign.
    IVec3 n = ivec(cross(ma.dir[c.ha], mb.dir[c.hb]));
    if (glm::dot(to_dvec(n), ma.unit[ma.face(c.ha)] + ma.unit[ma.across(c.ha)]) < 0) n = neg(n);
    // The unit normal from the unsnapped positions: as accurate as the input, so faces split by rounding
    // (see convex_pip.cpp) have normals that agree to the last bits.
    glm::dvec3 unit = glm::normalize(glm::cross(ma.point[ta] - ma.point[fa], mb.point[tb] - mb.point[fb]));
    if (glm::dot(unit, to_dvec(n)) < 0) unit = -unit;
    emit(FaceKind::kEE, {GaussMap::edge(c.ha), GaussMap::edge(c.hb)}, n, unit);
  }

  Overlay take() {
    out_.pairs = std::move(ids_.tuples());
    return std::move(out_);
  }

 private:
  int vertex(int va, int vb) { return ids_.id(va, vb); }

  void emit(FaceKind kind, std::array<int, 2> src, const IVec3& normal, const glm::dvec3& unit) {
    if (loop_.size() < 3) inconsistent("face with fewer than three cells");
    progress_tick();
    out_.face_sizes.push_back(static_cast<int>(loop_.size()));
    out_.face_indices.insert(out_.face_indices.end(), loop_.begin(), loop_.end());
    out_.kinds.push_back(kind);
    out_.sources.push_back(src);
    out_.normals.push_back(normal);
    out_.units.push_back(unit);
  }

  Overlay out_;
  TupleIds ids_{2};
  std::vector<Spoke> spokes_;
  std::vector<int> loop_;
};

FaceKind kind_of(int dim_a, int dim_b) { return static_cast<FaceKind>(3 * dim_a + dim_b); }
int dim_of(Location::Type t) { return t == Location::kRegion ? 0 : t == Location::kArc ? 1 : 2; }
int feature_id(const Location& l) { return l.type == Location::kArc ? GaussMap::edge(l.id) : l.id; }

}  // namespace

Overlay overlay(const GaussMap& ma, const GaussMap& mb) {
  std::vector<Crossing> crossings;
  const std::vector<Location> a_in_b = locate_all(ma, mb, [&](int ha, int hb) { crossings.push_back({ha, hb}); });
  size_t b_crossings = 0;
  const std::vector<Location> b_in_a = locate_all(mb, ma, [&](int, int) { ++b_crossings; });
  if (b_crossings != crossings.size()) inconsistent("crossing counts differ");

  Assembler out;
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
  return out.take();
}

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

void snap_parallel(const GaussMap& a, GaussMap& b, double angle) {
  const std::vector<int> match = parallel_to(a.unit, b.unit, angle);
  for (size_t g = 0; g < match.size(); ++g)
    if (match[g] >= 0) b.normal[g] = a.normal[match[g]];
}

GaussMap weld_parallel(const GaussMap& a, GaussMap b, double angle) {
  std::vector<IVec3> own = b.normal;  // only the normals change: the rest of the map is not copied
  snap_parallel(a, b, angle);
  if (!check_gauss_map(b).empty()) b.normal = std::move(own);
  return b;
}

void require_valid(const GaussMap& m, const std::string& what) {
  const std::string problem = check_gauss_map(m);
  if (!problem.empty())
    throw GeometryError(GeometryProblem::kUnresolvable, what + " is convex only within tolerance: " + problem);
}

}  // namespace pip::detail
