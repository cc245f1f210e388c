#include "gauss_map.hpp"
#include "mesh.hpp"
#include "snap_grid.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>

#include <glm/geometric.hpp>

namespace pip::detail {

Snapped snap(const Polyhedron& p) {
  glm::dvec3 lo(p.vertex(0)), hi(lo);
  for (int v = 1; v < p.num_vertices(); ++v) lo = glm::min(lo, p.vertex(v)), hi = glm::max(hi, p.vertex(v));
  const SnapGrid g = snap_grid(lo, hi);
  std::vector<IVec3> grid(p.num_vertices());
  for (int v = 0; v < p.num_vertices(); ++v) grid[v] = snap_point(p.vertex(v), g);
  const Mesh& mesh = p.mesh();
  Snapped out;
  out.normals.reserve(p.num_faces());
  for (auto f : mesh.faces()) {
    // Relative to the first vertex: differences below 2^27, each term below 2^55, and the sum is twice the
    // projected area, below 2^56 on every axis.
    const IVec3& o = grid[mesh.from_vertex_handle(mesh.halfedge_handle(f)).idx()];
    i128 n[3] = {0, 0, 0};
    for (auto h : mesh.fh_range(f)) {
      const IVec3& a = grid[mesh.from_vertex_handle(h).idx()];
      const IVec3& b = grid[mesh.to_vertex_handle(h).idx()];
      const i128 ax = a.x - o.x, ay = a.y - o.y, az = a.z - o.z;
      const i128 bx = b.x - o.x, by = b.y - o.y, bz = b.z - o.z;
      n[0] += ay * bz - az * by, n[1] += az * bx - ax * bz, n[2] += ax * by - ay * bx;
    }
    out.normals.push_back({static_cast<std::int64_t>(n[0]), static_cast<std::int64_t>(n[1]), static_cast<std::int64_t>(n[2])});
  }
  out.dirs.resize(mesh.n_halfedges());
  for (auto h : mesh.halfedges()) {
    const IVec3& a = grid[mesh.from_vertex_handle(h).idx()];
    const IVec3& b = grid[mesh.to_vertex_handle(h).idx()];
    out.dirs[h.idx()] = {b.x - a.x, b.y - a.y, b.z - a.z};
  }
  return out;
}

GaussMap build_gauss_map(const Polyhedron& p) {
  Snapped s = snap(p);
  std::vector<glm::dvec3> units(p.num_faces());
  for (int f = 0; f < p.num_faces(); ++f) units[f] = p.face_normal(f);
  std::vector<glm::dvec3> points(p.num_vertices());
  for (int v = 0; v < p.num_vertices(); ++v) points[v] = p.vertex(v);
  return GaussMap{p.shared_mesh(), std::move(s.normals), std::move(units), std::move(s.dirs), std::move(points)};
}

GaussMap build_rounded_gauss_map(const Polyhedron& p) {
  GaussMap m = build_gauss_map(p);
  // 2^29: a rounding error of 1e-9 rad, and the degree-4 predicates far inside 256 bits.
  const double scale = std::ldexp(1.0, 29);
  for (int f = 0; f < p.num_faces(); ++f) {
    const glm::dvec3 n = p.face_normal(f) * scale;
    m.normal[f] = {std::llround(n.x), std::llround(n.y), std::llround(n.z)};
  }
  return m;
}

int find_halfedge(const GaussMap& m, int u, int w) {
  int found = -1;
  around_vertex(m, u, [&](int h, int) { return m.to(h) == w ? (found = h, false) : true; });
  return found;
}

namespace {

// A cyclic sequence of points must turn strictly left at every point (exact) and wind once around its
// centre (the winding number is an integer, so double angles decide it safely).
bool convex_cycle(const std::vector<int>& ids, const GaussMap& m, const glm::dvec3& centre) {
  const size_t k = ids.size();
  if (k < 2) return false;
  double total = 0;
  for (size_t i = 0; i < k; ++i) {
    const int a = ids[i], b = ids[(i + 1) % k], c = ids[(i + 2) % k];
    if (k > 2 && orient(m.normal[a], m.normal[b], m.normal[c]) <= 0) return false;
    total += turn_about(centre, m.unit[a], m.unit[b]);
  }
  return turns_once(total);
}

}  // namespace

std::string check_gauss_map(const GaussMap& m) {
  std::vector<int> ids;
  for (int v = 0; v < m.num_vertices(); ++v) {
    ids.clear();
    glm::dvec3 centre(0.0);
    // The count bounds a walk that does not come round (this check runs before the map is trusted).
    around_vertex(m, v, [&](int h, int) {
      ids.push_back(m.face(h)), centre += m.unit[m.face(h)];
      return ids.size() <= static_cast<size_t>(m.num_halfedges());
    });
    if (ids.size() < 3 || glm::length(centre) == 0 || !convex_cycle(ids, m, glm::normalize(centre))) {
      std::ostringstream s;
      s << "the normal cone of vertex " << v << " is not strictly convex";
      return s.str();
    }
  }
  for (int f = 0; f < m.num_faces(); ++f) {
    // Around the point of f, the arcs towards its neighbours must turn left all the way round: with f's
    // normal as the centre, consecutive neighbours make a left turn seen from f.
    ids.clear();
    around_face(m, f, [&](int h, int) {
      ids.push_back(m.across(h));
      return ids.size() <= static_cast<size_t>(m.num_halfedges());
    });
    bool ok = ids.size() >= 3;
    double total = 0;
    for (size_t i = 0; ok && i < ids.size(); ++i) {
      const int a = ids[i], b = ids[(i + 1) % ids.size()];
      ok = orient(m.normal[f], m.normal[a], m.normal[b]) > 0 && !same_point(m.normal[f], m.normal[a]);
      total += turn_about(m.unit[f], m.unit[a], m.unit[b]);
    }
    if (!ok || !turns_once(total)) {
      std::ostringstream s;
      s << "face " << f << " is not a strictly convex polygon";
      return s.str();
    }
  }
  return {};
}

}  // namespace pip::detail
