// The exact boundary of a convex combination at given weights (boundary.hpp): the family's faces, less the ones
// a zero weight collapses, over its vertices merged by the vertices of the shapes that keep a weight.
#include "pip/boundary.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <unordered_map>

#include <boost/multiprecision/cpp_int.hpp>

#include "orient.hpp"
#include "pip/errors.hpp"
#include "tuple_ids.hpp"

namespace pip {
namespace detail {
namespace {

void check_weights(const Combination& c, const std::vector<double>& weights) {
  if (!c.exact)
    throw std::invalid_argument("boundary needs an exact (convex) combination: the boundary of a superset is not "
                                "implemented yet");
  if (static_cast<int>(weights.size()) != c.k)
    throw std::invalid_argument("boundary needs " + std::to_string(c.k) + " weights, got " +
                                std::to_string(weights.size()));
  bool some = false;
  for (size_t i = 0; i < weights.size(); ++i) {
    if (!std::isfinite(weights[i]) || weights[i] < 0)
      throw std::invalid_argument("weight " + std::to_string(i) + " must be a finite number >= 0");
    some = some || weights[i] > 0;
  }
  if (!some) throw std::invalid_argument("boundary needs a weight > 0: with all of them 0 the sum is a point");
}

/// Whether the differences q1 - p1 and q2 - p2 of exact doubles are parallel (their cross product is 0), exactly:
/// the twelve coordinates as integers on one grid (orient.hpp), in unbounded integers (only faces made of edges
/// of several shapes with a zero weight among the others come here: rare, so speed does not matter).
bool parallel(const glm::dvec3& p1, const glm::dvec3& q1, const glm::dvec3& p2, const glm::dvec3& q2) {
  using boost::multiprecision::cpp_int;
  const double x[12] = {p1.x, p1.y, p1.z, q1.x, q1.y, q1.z, p2.x, p2.y, p2.z, q2.x, q2.y, q2.z};
  int lo = 0, hi = 0;
  exponent_range(x, lo, hi);
  if (lo == INT_MAX) return true;  // all zero: both differences vanish
  cpp_int v[12];
  to_common_grid(x, v, lo);
  const cpp_int ax = v[3] - v[0], ay = v[4] - v[1], az = v[5] - v[2];
  const cpp_int bx = v[9] - v[6], by = v[10] - v[7], bz = v[11] - v[8];
  return ay * bz == az * by && az * bx == ax * bz && ax * by == ay * bx;
}

/// The family's vertices at the given weights, merged by their shapes' vertices where the weight is > 0.
class Merged {
 public:
  Merged(const Combination& c, const std::vector<double>& w) : c_(c), ids_(0) {
    for (int i = 0; i < c.k; ++i)
      if (w[i] > 0) kept_.push_back(i);
    ids_ = TupleIds(static_cast<int>(kept_.size()));
    tuple_.resize(kept_.size());
  }

  /// The merged id of family vertex v, new ids numbered as they come. Expected O(k).
  int id(int v) {
    for (size_t j = 0; j < kept_.size(); ++j) tuple_[j] = c_.sources[static_cast<size_t>(v) * c_.k + kept_[j]];
    const int id = ids_.id(tuple_.data());
    if (id == static_cast<int>(origins_.size())) origins_.push_back(v);
    return id;
  }

  /// Whether face f (its loop at `loop`, n corners) keeps an area: a kept shape gives it a face, or two kept
  /// shapes give it non-parallel edges.
  bool keeps_area(int f, const int* loop, int n) const {
    std::vector<int> edges;  // kept shapes that give an edge
    for (int i : kept_) {
      const int dim = c_.face_dims[static_cast<size_t>(f) * c_.k + i];
      if (dim == 2) return true;
      if (dim == 1) edges.push_back(i);
    }
    if (edges.size() < 2) return false;
    glm::dvec3 p0, q0;
    edge_of(edges[0], loop, n, p0, q0);
    for (size_t j = 1; j < edges.size(); ++j) {
      glm::dvec3 p, q;
      edge_of(edges[j], loop, n, p, q);
      if (!parallel(p0, q0, p, q)) return true;
    }
    return false;
  }

  const std::vector<int>& origins() const { return origins_; }
  const std::vector<int>& kept() const { return kept_; }

 private:
  /// Shape i's edge behind a face: the controls of the first two consecutive corners where its vertex changes.
  void edge_of(int i, const int* loop, int n, glm::dvec3& p, glm::dvec3& q) const {
    const size_t m = static_cast<size_t>(c_.num_vertices());
    for (int j = 0; j < n; ++j) {
      const int u = loop[j], w = loop[(j + 1) % n];
      if (c_.sources[static_cast<size_t>(u) * c_.k + i] != c_.sources[static_cast<size_t>(w) * c_.k + i]) {
        p = c_.controls[i * m + u], q = c_.controls[i * m + w];
        return;
      }
    }
    p = q = c_.controls[i * m + loop[0]];  // an edge with one corner: cannot happen, and counts as parallel
  }

  const Combination& c_;
  std::vector<int> kept_, tuple_, origins_;
  TupleIds ids_;
};

/// Throws unless every directed edge of b is used once and its reverse once, and no face repeats a vertex.
void check_closed_manifold(const Boundary& b) {
  std::unordered_map<std::uint64_t, int> directed;
  auto key = [](int u, int w) { return (static_cast<std::uint64_t>(u) << 32) | static_cast<std::uint32_t>(w); };
  size_t at = 0;
  for (int n : b.face_sizes) {
    for (int j = 0; j < n; ++j) {
      const int u = b.face_indices[at + j], w = b.face_indices[at + (j + 1) % n];
      if (++directed[key(u, w)] > 1 || u == w)
        throw GeometryError(GeometryProblem::kUnresolvable, "the boundary is not a 2-manifold at vertex " +
                                                                std::to_string(u));
    }
    at += n;
  }
  for (const auto& [k, count] : directed)
    if (!directed.count(key(static_cast<int>(k & 0xffffffffu), static_cast<int>(k >> 32))))
      throw GeometryError(GeometryProblem::kUnresolvable, "the boundary is not closed");
}

}  // namespace
}  // namespace detail

Boundary boundary(const Combination& c, const std::vector<double>& weights) {
  using namespace detail;
  check_weights(c, weights);
  Merged merged(c, weights);
  Boundary b;
  std::vector<int> loop, corner;
  size_t at = 0;
  for (size_t f = 0; f < c.face_sizes.size(); ++f) {
    const int n = c.face_sizes[f];
    const int* corners = &c.face_indices[at];
    at += n;
    if (!merged.keeps_area(static_cast<int>(f), corners, n)) continue;
    loop.clear(), corner.clear();
    for (int j = 0; j < n; ++j)  // consecutive corners that merge are one
      if (const int id = merged.id(corners[j]); loop.empty() || loop.back() != id)
        loop.push_back(id), corner.push_back(static_cast<int>(at) - n + j);
    if (loop.size() > 1 && loop.back() == loop.front())  // a run that wraps round starts at its last part
      loop.pop_back(), corner.front() = corner.back(), corner.pop_back();
    if (loop.size() < 3)
      throw GeometryError(GeometryProblem::kUnresolvable, "face " + std::to_string(f) + " keeps an area but fewer "
                                                          "than 3 corners");
    b.face_sizes.push_back(static_cast<int>(loop.size()));
    b.face_indices.insert(b.face_indices.end(), loop.begin(), loop.end());
    b.corner_origins.insert(b.corner_origins.end(), corner.begin(), corner.end());
    b.face_normals.push_back(c.face_normals[f]);
    b.face_origins.push_back(static_cast<int>(f));
  }
  b.vertex_origins = merged.origins();
  const size_t m = static_cast<size_t>(c.num_vertices());
  b.vertices.assign(b.vertex_origins.size(), glm::dvec3(0.0));
  for (size_t v = 0; v < b.vertices.size(); ++v)  // only kept shapes: every merged vertex gets the same sum
    for (int i : merged.kept()) b.vertices[v] += weights[i] * c.controls[i * m + b.vertex_origins[v]];
  check_closed_manifold(b);
  return b;
}

}  // namespace pip
