// Polygons with straight corners cut into convex pieces with none (pip/measures.hpp, #12): what the add-on
// writes for an exact solid, so that Blender's own tessellation of it has no zero-area triangle.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "pip/measures.hpp"
#include "polygon_plane.hpp"

namespace pip {
namespace {

double cross(const glm::dvec2& a, const glm::dvec2& b) { return a.x * b.y - a.y * b.x; }

/// Ears above this many corners are taken as found, not the best of all (O(n²) rather than O(n³)).
constexpr int kBestEarCorners = 64;

/// One polygon in its plane: its corners as points counter-clockwise seen from its Newell normal, and the two
/// tolerances of a straight corner.
class PlanePolygon {
 public:
  /// Empty (points().empty()) when the polygon has no area.
  PlanePolygon(const LoopMesh& m, int start, int size, double sin_angle) : sin_angle_(sin_angle) {
    auto at = [&](int j) {
      const int v = m.face_indices[start + j];
      return glm::dvec3(m.vertices[3 * v], m.vertices[3 * v + 1], m.vertices[3 * v + 2]);
    };
    const glm::dvec3 normal = detail::newell_sum(size, at), first = at(0);
    const double length = glm::length(normal);
    if (!(length > 0.0)) return;
    const auto [u, v] = detail::plane_basis(normal / length);
    double largest = 0.0;
    for (int j = 0; j < size; ++j) {
      for (int k = 0; k < 3; ++k) largest = std::max(largest, std::abs(at(j)[k]));
      points_.emplace_back(glm::dot(at(j) - first, u), glm::dot(at(j) - first, v));
    }
    height_ = 0x1p-22 * largest;  // twice float32's rounding of the coordinates, which Blender stores
  }

  const std::vector<glm::dvec2>& points() const { return points_; }

  /// Whether corner j between a and b turns left by more than both tolerances.
  bool convex(int a, int j, int b) const {
    const glm::dvec2 in = points_[j] - points_[a], out = points_[b] - points_[j];
    const double turn = cross(in, out);  // = the height of j over the line ab times |ab|
    return turn > sin_angle_ * glm::length(in) * glm::length(out) && turn > height_ * glm::length(out + in);
  }

  /// Whether corner j between a and b is straight: neither side of the line by more than a tolerance, and not
  /// a spike (its sides going on, not back).
  bool straight(int a, int j, int b) const {
    const glm::dvec2 in = points_[j] - points_[a], out = points_[b] - points_[j];
    const double turn = std::abs(cross(in, out));
    return glm::dot(in, out) > 0.0 &&
           (turn <= sin_angle_ * glm::length(in) * glm::length(out) || turn <= height_ * glm::length(out + in));
  }

  /// Whether point k is inside the triangle (a, j, b) or on one of its sides as straight() has it (a corner
  /// between the side's ends), so that no diagonal passes through a corner.
  bool in_triangle(int k, int a, int j, int b) const {
    const int corners[3] = {a, j, b};
    for (int e = 0; e < 3; ++e) {
      const glm::dvec2 from = points_[corners[e]], to = points_[corners[(e + 1) % 3]];
      const double off = -cross(to - from, points_[k] - from);  // > 0 outside
      if (off > height_ * glm::length(to - from) &&
          off > sin_angle_ * glm::length(points_[k] - from) * glm::length(to - points_[k]))
        return false;
    }
    return true;
  }

  /// The same polygon with no tolerance: convex means turning left at all, straight exactly straight.
  PlanePolygon exact() const {
    PlanePolygon r(*this);
    r.sin_angle_ = r.height_ = 0.0;
    return r;
  }

  /// The smallest angle of the triangle (a, j, b), the ear's quality.
  double smallest_angle(int a, int j, int b) const {
    const int corners[3] = {a, j, b};
    double smallest = M_PI;
    for (int e = 0; e < 3; ++e) {
      const glm::dvec2 p = points_[corners[e]];
      const glm::dvec2 x = points_[corners[(e + 1) % 3]] - p, y = points_[corners[(e + 2) % 3]] - p;
      smallest = std::min(smallest, std::atan2(std::abs(cross(x, y)), glm::dot(x, y)));
    }
    return smallest;
  }

 private:
  std::vector<glm::dvec2> points_;
  double sin_angle_, height_ = 0.0;
};

struct Triangulation {
  std::vector<int> triangles;                  // 3 corners each, counter-clockwise
  std::vector<std::pair<int, int>> diagonals;  // each shared by two triangles
};

/// Ear clipping that clips at a convex corner whose triangle holds no other corner, the ear of the largest
/// smallest angle. Where the tolerances leave no ear (corners 1e-6 apart, each within float32 rounding of the
/// others' lines), an ear blocked only within the tolerances, else one of the exact predicates (a sliver, as
/// Blender's own tessellation would make there). False when even that finds none (not simple in its plane).
bool clipped(const PlanePolygon& p, Triangulation& t) {
  const PlanePolygon exact = p.exact();
  const int n = static_cast<int>(p.points().size());
  std::vector<int> prev(n), next(n);
  for (int j = 0; j < n; ++j) prev[j] = (j + n - 1) % n, next[j] = (j + 1) % n;
  auto is_ear = [&](int j, const PlanePolygon& tip, const PlanePolygon& block) {
    const int a = prev[j], b = next[j];
    if (!tip.convex(a, j, b)) return false;
    for (int k = next[b]; k != a; k = next[k])
      if (block.in_triangle(k, a, j, b)) return false;
    return true;
  };
  int cursor = 0;
  for (int left = n; left > 3; --left) {
    int ear = -1;
    for (int level = 0; level < 3 && ear < 0; ++level) {
      double best = -1.0;
      for (int j = cursor, seen = 0; seen < left; j = next[j], ++seen) {
        if (!is_ear(j, level < 2 ? p : exact, level < 1 ? p : exact)) continue;
        const double quality = left > kBestEarCorners ? 1.0 : p.smallest_angle(prev[j], j, next[j]);
        if (quality > best) ear = j, best = quality;
        if (left > kBestEarCorners) break;
      }
    }
    if (ear < 0) return false;
    const int a = prev[ear], b = next[ear];
    t.triangles.insert(t.triangles.end(), {a, ear, b});
    t.diagonals.emplace_back(a, b);
    next[a] = b, prev[b] = a, cursor = b;
  }
  const int a = prev[cursor], b = next[cursor];
  if (!exact.convex(a, cursor, b) || !exact.convex(cursor, b, a) || !exact.convex(b, a, cursor)) return false;
  t.triangles.insert(t.triangles.end(), {a, cursor, b});
  return true;
}

/// Hertel–Mehlhorn: the triangles merged across every diagonal whose two ends stay convex, longest diagonals
/// first; the pieces' corners as local corner numbers, counter-clockwise.
std::vector<std::vector<int>> merged(const PlanePolygon& p, const Triangulation& t, int n) {
  std::vector<std::vector<int>> pieces;
  std::unordered_map<int64_t, int> piece_of;  // directed edge u·n + v -> the piece it runs along
  for (std::size_t i = 0; i < t.triangles.size(); i += 3) {
    pieces.push_back({t.triangles[i], t.triangles[i + 1], t.triangles[i + 2]});
    for (int e = 0; e < 3; ++e)
      piece_of[int64_t{t.triangles[i + e]} * n + t.triangles[i + (e + 1) % 3]] = static_cast<int>(pieces.size()) - 1;
  }
  std::vector<std::pair<int, int>> diagonals = t.diagonals;
  auto length = [&](const std::pair<int, int>& d) { return glm::length(p.points()[d.first] - p.points()[d.second]); };
  std::stable_sort(diagonals.begin(), diagonals.end(), [&](auto& x, auto& y) { return length(x) > length(y); });
  auto from = [](const std::vector<int>& loop, int corner) {  // the loop rotated to begin at corner
    std::vector<int> r(loop);
    std::rotate(r.begin(), std::find(r.begin(), r.end(), corner), r.end());
    return r;
  };
  for (const auto& [a, b] : diagonals) {
    const int pa = piece_of.at(int64_t{a} * n + b), pb = piece_of.at(int64_t{b} * n + a);
    const std::vector<int> x = from(pieces[pa], b), y = from(pieces[pb], a);  // x: b … a, y: a … b
    if (!p.convex(x[x.size() - 2], a, y[1]) || !p.convex(y[y.size() - 2], b, x[1])) continue;
    std::vector<int> joined(x);
    joined.insert(joined.end(), y.begin() + 1, y.end() - 1);
    for (std::size_t e = 0; e < y.size(); ++e) piece_of[int64_t{y[e]} * n + y[(e + 1) % y.size()]] = pa;
    piece_of.erase(int64_t{a} * n + b), piece_of.erase(int64_t{b} * n + a);
    pieces[pa] = std::move(joined);
    pieces[pb].clear();
  }
  pieces.erase(std::remove_if(pieces.begin(), pieces.end(), [](auto& q) { return q.empty(); }), pieces.end());
  return pieces;
}

/// The pieces of polygon (start, size), or none when it is kept whole.
std::vector<std::vector<int>> pieces_of(const LoopMesh& m, int start, int size, double sin_angle) {
  if (size <= 3) return {};
  std::vector<int> seen(m.face_indices.begin() + start, m.face_indices.begin() + start + size);
  std::sort(seen.begin(), seen.end());
  if (std::adjacent_find(seen.begin(), seen.end()) != seen.end()) return {};  // passes a vertex twice
  const PlanePolygon p(m, start, size, sin_angle);
  if (p.points().empty()) return {};
  bool any = false;
  for (int j = 0; j < size && !any; ++j) any = p.straight((j + size - 1) % size, j, (j + 1) % size);
  Triangulation t;
  if (!any || !clipped(p, t)) return {};
  return merged(p, t, size);
}

}  // namespace

ConvexPieces convex_pieces(const LoopMesh& m, double angle) {
  const int nf = static_cast<int>(m.face_sizes.size());
  const double sin_angle = std::sin(std::clamp(angle, 0.0, M_PI / 4));
  std::vector<std::vector<std::vector<int>>> split(nf);
  ConvexPieces r;
  for (int f = 0, start = 0; f < nf; start += m.face_sizes[f++]) {
    split[f] = pieces_of(m, start, m.face_sizes[f], sin_angle);
    r.split += !split[f].empty();
  }
  if (r.split == 0) return r;
  for (int f = 0, start = 0; f < nf; start += m.face_sizes[f++]) {
    if (split[f].empty()) {
      r.face_sizes.push_back(m.face_sizes[f]);
      for (int j = 0; j < m.face_sizes[f]; ++j) r.corners.push_back(start + j);
      r.owners.push_back(f);
      continue;
    }
    for (const std::vector<int>& piece : split[f]) {
      r.face_sizes.push_back(static_cast<int>(piece.size()));
      for (int j : piece) r.corners.push_back(start + j);
      r.owners.push_back(f);
    }
  }
  return r;
}

}  // namespace pip
