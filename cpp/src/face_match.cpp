#include "pip/face_match.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <tuple>
#include <utility>

#include <glm/geometric.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "grid.hpp"
#include "in_threads.hpp"
#include "polygon_plane.hpp"

namespace pip {
namespace {

using glm::dvec2;
using glm::dvec3;

constexpr double kInfinity = std::numeric_limits<double>::infinity();

dvec3 point(const std::vector<double>& xyz, int v) { return {xyz[3 * v], xyz[3 * v + 1], xyz[3 * v + 2]}; }

std::vector<int> first_corners(const std::vector<int>& sizes) {
  std::vector<int> starts(sizes.size());
  int start = 0;
  for (size_t f = 0; f < sizes.size(); ++f) starts[f] = start, start += sizes[f];
  return starts;
}

/// The unit Newell normal of a polygon (corners loop[0..n) of xyz), or the Newell sum itself where its length is
/// `area` or less (a face of no area, parallel to nothing).
std::pair<dvec3, bool> unit_normal(const std::vector<double>& xyz, const int* loop, int n, double area) {
  dvec3 sum(0.0);
  for (int i = 0; i < n; ++i) sum += glm::cross(point(xyz, loop[i]), point(xyz, loop[i + 1 < n ? i + 1 : 0]));
  const double length = glm::length(sum);
  return length > area ? std::pair{sum / length, true} : std::pair{sum, false};
}

/// A polygon seen along its normal, in a basis (u, v) of its plane: how deep a point lies inside it.
class PlanePolygon {
 public:
  /// u ⟂ normal and the axis along which the normal is smallest; both zero for a zero normal.
  void set(const std::vector<double>& xyz, const int* loop, int n, const dvec3& normal) {
    std::tie(u_, v_) = detail::plane_basis(normal);
    corners_.clear();
    for (int i = 0; i < n; ++i) corners_.push_back(project(point(xyz, loop[i])));
  }

  dvec2 project(const dvec3& p) const { return {glm::dot(p, u_), glm::dot(p, v_)}; }

  /// The distance from x to the polygon's edges, negative outside (even-odd rule); -inf for no corners.
  double depth(const dvec2& x) const {
    double nearest = kInfinity;
    bool inside = false;
    const size_t n = corners_.size();
    for (size_t i = 0; i < n; ++i) {
      const dvec2 a = corners_[i], b = corners_[i + 1 < n ? i + 1 : 0], edge = b - a, offset = x - a;
      const double length2 = glm::dot(edge, edge);
      const double along = std::clamp(glm::dot(offset, edge) / (length2 > 0.0 ? length2 : 1.0), 0.0, 1.0);
      nearest = std::min(nearest, glm::length(offset - along * edge));
      if ((a.y > x.y) != (b.y > x.y) && x.x < a.x + (x.y - a.y) * edge.x / edge.y) inside = !inside;
    }
    return inside ? nearest : -nearest;
  }

 private:
  dvec3 u_{0.0}, v_{0.0};
  std::vector<dvec2> corners_;
};

/// The family with what every solid face's search reads: each face's first corner, unit normal and dimension
/// sum, and the faces of some area hashed by normal.
struct Family {
  const LoopMesh& mesh;
  std::vector<int> starts, dims;  // #G
  std::vector<dvec3> normals;     // #G
  std::vector<int> planar;        // the faces of some area, ascending
  std::vector<std::pair<std::uint64_t, int>> cells;  // (cell key of the normal, face), sorted
  double cell = 0.0;

  const std::vector<double>& xyz() const { return mesh.vertices; }
  const int* loop(int g) const { return mesh.face_indices.data() + starts[g]; }
  int size(int g) const { return mesh.face_sizes[g]; }
};

Family family_of(const LoopMesh& mesh, const std::vector<int>& face_dims, double size, double cell) {
  Family family{mesh, first_corners(mesh.face_sizes), {}, {}, {}, {}, cell};
  const int faces = static_cast<int>(mesh.face_sizes.size());
  const size_t k = faces > 0 ? face_dims.size() / faces : 0;
  family.dims.assign(faces, 0), family.normals.resize(faces);
  for (int g = 0; g < faces; ++g) {
    for (size_t c = 0; c < k; ++c) family.dims[g] += face_dims[g * k + c];
    const auto [normal, planar] = unit_normal(mesh.vertices, family.loop(g), family.size(g), 1e-24 * size * size);
    family.normals[g] = normal;
    if (planar) family.planar.push_back(g), family.cells.emplace_back(detail::cell_key(normal, cell, 0, 0, 0), g);
  }
  std::sort(family.cells.begin(), family.cells.end());
  return family;
}

/// One family face as a solid face's home: lexicographic, the best first.
struct Candidate {
  bool inside = false;
  double depth = -kInfinity, plane = kInfinity;
  int dims = 0, face = -1;

  bool before(const Candidate& o) const {
    if (inside != o.inside) return inside;
    if (depth != o.depth) return depth > o.depth;
    if (plane != o.plane) return plane < o.plane;
    if (dims != o.dims) return dims < o.dims;
    return face < o.face;
  }
  double distance() const { return std::hypot(plane, std::max(-depth, 0.0)); }
};

/// What one thread reuses from face to face.
struct Scratch {
  PlanePolygon polygon;
};

/// The deepest of the centroid of corners loop[0..n) and the centroids of their ears (previous, corner, next):
/// a simple polygon has two ears, whose centroids are inside. Ties go to the first.
dvec3 interior_point(const std::vector<double>& xyz, const int* loop, int n, const dvec3& normal, Scratch& s) {
  s.polygon.set(xyz, loop, n, normal);
  dvec3 best(0.0);
  for (int i = 0; i < n; ++i) best += point(xyz, loop[i]);
  best /= static_cast<double>(n);
  double deepest = s.polygon.depth(s.polygon.project(best));
  for (int i = 0; i < n; ++i) {
    const dvec3 ear = (point(xyz, loop[(i + n - 1) % n]) + point(xyz, loop[i]) + point(xyz, loop[(i + 1) % n])) / 3.0;
    const double depth = s.polygon.depth(s.polygon.project(ear));
    if (depth > deepest) deepest = depth, best = ear;
  }
  return best;
}

/// The family face of a solid face (interior point p, normal n) by the rule of match_family_faces, and whether
/// it fell back. O(c·n): the family faces of a parallel normal and their corners.
std::pair<int, bool> best_face(const Family& family, const dvec3& p, const dvec3& n, double tolerance, double size,
                               Scratch& s) {
  Candidate best, nearest;
  bool any = false;
  detail::for_neighbour_cells(n, family.cell, [&](std::uint64_t key) {
    auto it = std::lower_bound(family.cells.begin(), family.cells.end(), std::pair{key, -1});
    for (; it != family.cells.end() && it->first == key; ++it) {
      const int g = it->second;
      if (glm::length(n - family.normals[g]) > tolerance) continue;
      Candidate c;
      c.face = g, c.dims = family.dims[g];
      c.plane = std::abs(glm::dot(p - point(family.xyz(), family.loop(g)[0]), family.normals[g]));
      s.polygon.set(family.xyz(), family.loop(g), family.size(g), family.normals[g]);
      c.depth = s.polygon.depth(s.polygon.project(p));
      c.inside = c.plane <= tolerance * size && c.depth >= -tolerance * size;
      if (!any || c.before(best)) best = c;
      const double d = c.distance(), e = nearest.distance();
      if (!any || d < e || (d == e && g < nearest.face)) nearest = c;
      any = true;
    }
  });
  if (any) return {best.inside ? best.face : nearest.face, !best.inside};
  int chosen = family.planar.front();  // no parallel face at all: the nearest normal (O(G), a face of no area)
  for (int g : family.planar)
    if (glm::dot(n, family.normals[g]) > glm::dot(n, family.normals[chosen])) chosen = g;
  return {chosen, true};
}

void check(const LoopMesh& solid, const LoopMesh& family, const std::vector<int>& face_dims, double match_tolerance,
           double on_edge_tolerance) {
  check_loops(solid);
  for (size_t s = 0; s < solid.face_sizes.size(); ++s)
    if (solid.face_sizes[s] < 3)
      throw std::invalid_argument("solid face " + std::to_string(s) + " has " + std::to_string(solid.face_sizes[s]) +
                                  " corners; a face needs 3");
  try {
    check_loops(family);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("family ") + e.what());
  }
  const size_t faces = family.face_sizes.size();
  if (faces > 0 ? face_dims.size() % faces != 0 : !face_dims.empty())
    throw std::invalid_argument("face_dims has " + std::to_string(face_dims.size()) + " values, not a row for each of "
                                "the " + std::to_string(faces) + " family faces");
  if (!(match_tolerance > 0.0) || !std::isfinite(match_tolerance) || !(on_edge_tolerance >= 0.0) ||
      !std::isfinite(on_edge_tolerance))
    throw std::invalid_argument("match_tolerance must be finite and > 0, on_edge_tolerance finite and >= 0");
}

double bounding_diagonal(const std::vector<double>& xyz) {
  if (xyz.empty()) return 1.0;
  dvec3 lo(kInfinity), hi(-kInfinity);
  for (size_t v = 0; v < xyz.size() / 3; ++v) {
    const dvec3 p = point(xyz, static_cast<int>(v));
    lo = glm::min(lo, p), hi = glm::max(hi, p);
  }
  return std::max(glm::length(hi - lo), 1e-300);
}

}  // namespace

FaceMatch match_family_faces(const LoopMesh& solid, const LoopMesh& mesh, const std::vector<int>& face_dims,
                             double match_tolerance, double on_edge_tolerance) {
  check(solid, mesh, face_dims, match_tolerance, on_edge_tolerance);
  const double size = bounding_diagonal(solid.vertices);
  const Family family = family_of(mesh, face_dims, size, match_tolerance);
  const int faces = static_cast<int>(solid.face_sizes.size());
  if (faces > 0 && family.planar.empty())
    throw std::invalid_argument("no family face has an area at the weights: nothing to match the solid's faces to");
  const std::vector<int> starts = first_corners(solid.face_sizes);
  FaceMatch r;
  r.face_origins.assign(faces, -1), r.corner_origins.assign(solid.face_indices.size(), -1);
  std::vector<std::uint8_t> fell_back(faces, 0), exact(solid.face_indices.size(), 0);
  detail::in_threads(
      faces, 16, detail::worker_threads(faces, 256), [] { return Scratch{}; },
      [&](size_t f, Scratch& s) {
        const int* loop = solid.face_indices.data() + starts[f];
        const int n = solid.face_sizes[f];
        const dvec3 normal = unit_normal(solid.vertices, loop, n, 1e-24 * size * size).first;
        const dvec3 p = interior_point(solid.vertices, loop, n, normal, s);
        const auto [g, fallback] = best_face(family, p, normal, match_tolerance, size, s);
        r.face_origins[f] = g, fell_back[f] = fallback;
        for (int i = 0; i < n; ++i) {  // the nearest corner of g, the first of equals
          const dvec3 q = point(solid.vertices, loop[i]);
          double gap = kInfinity;
          for (int j = 0; j < family.size(g); ++j) {
            const double d = glm::length(point(family.xyz(), family.loop(g)[j]) - q);
            if (d < gap) gap = d, r.corner_origins[starts[f] + i] = family.starts[g] + j;
          }
          exact[starts[f] + i] = gap <= on_edge_tolerance * size;
        }
      });
  r.vertex_origins.assign(solid.num_vertices(), -1);
  for (size_t l = 0; l < exact.size(); ++l)  // in corner order: the last corner at a vertex names it
    if (exact[l]) r.vertex_origins[solid.face_indices[l]] = mesh.face_indices[r.corner_origins[l]];
  for (std::uint8_t b : fell_back) r.fallbacks += b;
  return r;
}

}  // namespace pip
