// Local support of features (see local_support.hpp).
#include "local_support.hpp"

#include <cmath>

#include <glm/geometric.hpp>

#include "overlay.hpp"
#include "pip/pip.hpp"

namespace pip::detail {
namespace {

IVec3 ivec(const ICross& c) {
  return {static_cast<std::int64_t>(c.x), static_cast<std::int64_t>(c.y), static_cast<std::int64_t>(c.z)};
}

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

}  // namespace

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
  f.link_area.assign(m.num_vertices(), ICross{0, 0, 0});
  for (int v = 0; v < m.num_vertices(); ++v) {
    if (f.convex_vertex[v] || !f.convex_corner[v]) continue;  // only the second branch of in_open_cone asks
    ICross& area = f.link_area[v];
    const int h0 = m.vertex_out[v];
    for (int h = h0;;) {
      const int g = m.rotate(h);
      const ICross c = cross(m.dir[h], m.dir[g]);
      area.x += c.x, area.y += c.y, area.z += c.z;
      if ((h = g) == h0) break;
    }
  }
  return f;
}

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

void weld_to(const GaussMap& a, GaussMap& b) {
  const std::vector<int> match = parallel_to(a.unit, b.unit, kParallelAngle);
  for (size_t g = 0; g < match.size(); ++g)
    if (match[g] >= 0) b.normal[g] = a.normal[match[g]];
}

}  // namespace pip::detail
