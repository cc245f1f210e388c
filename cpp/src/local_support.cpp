// Local support of features (see local_support.hpp).
#include "local_support.hpp"

#include <cmath>

#include <glm/geometric.hpp>


namespace pip::detail {
namespace {

// Corner of face(h) at from(h): the incoming edge prev(h) and the outgoing h turn left about the normal.
bool corner_convex(const GaussMap& m, int h) {
  return sign_dot(ivec(cross(m.dir[m.prev(h)], m.dir[h])), m.normal[m.face(h)]) > 0;
}

/// All edges at v convex (or flat) and the face normals around v turning once, counter-clockwise, about their mean
/// (the turning is an integer number of turns: double angles decide it safely).
bool normals_wind_once(const GaussMap& m, const Features& f, int v) {
  glm::dvec3 mean(0.0);
  const bool edges_convex = around_vertex(m, v, [&](int h, int) {
    mean += m.unit[m.face(h)];
    return f.convex_edge[h / 2] || f.flat_edge[h / 2];
  });
  if (!edges_convex || glm::length(mean) == 0) return false;
  mean = glm::normalize(mean);
  double turn = 0;
  around_vertex(m, v, [&](int h, int g) { turn += turn_about(mean, m.unit[m.face(h)], m.unit[m.face(g)]); });
  return turns_once(turn);
}

}  // namespace

Features classify(const GaussMap& m) {
  Features f;
  f.convex_edge.resize(m.num_halfedges() / 2);
  f.flat_edge.resize(m.num_halfedges() / 2);
  for (int h = 0; h < m.num_halfedges(); h += 2) {
    const IVec3 &nf = m.normal[m.face(h)], &ng = m.normal[m.across(h)];
    const ICross c = cross(nf, ng);
    f.convex_edge[h / 2] = !is_zero(c) && exact_sign_dot(m.dir[h], c) > 0;
    f.flat_edge[h / 2] = same_point(nf, ng);
  }
  f.convex_corner.assign(m.num_vertices(), 1);
  f.convex_face.assign(m.num_faces(), 1);
  for (int h = 0; h < m.num_halfedges(); ++h)
    if (!corner_convex(m, h)) f.convex_corner[m.from(h)] = 0, f.convex_face[m.face(h)] = 0;
  f.convex_vertex.resize(m.num_vertices());
  for (int v = 0; v < m.num_vertices(); ++v) f.convex_vertex[v] = f.convex_corner[v] && normals_wind_once(m, f, v);
  f.link_area.assign(m.num_vertices(), ICross{0, 0, 0});
  for (int v = 0; v < m.num_vertices(); ++v) {
    if (f.convex_vertex[v] || !f.convex_corner[v]) continue;  // only the second branch of in_open_cone asks
    ICross& area = f.link_area[v];
    around_vertex(m, v, [&](int h, int g) {
      const ICross c = cross(m.dir[h], m.dir[g]);
      area.x += c.x, area.y += c.y, area.z += c.z;
    });
  }
  return f;
}

void face_loop(const GaussMap& m, int f, Loop& l) {
  l.ids.clear(), l.dirs.clear();
  around_face(m, f, [&](int h, int) { l.ids.push_back(m.from(h)), l.dirs.push_back(m.dir[h]); });
}

void edge_loop(const GaussMap& m, int e, Loop& l) {
  const int h = 2 * e;
  l.ids = {m.from(h), m.to(h)}, l.dirs = {m.dir[h], neg(m.dir[h])};
}

void point_loop(int v, Loop& l) { l.ids.assign(1, v), l.dirs.clear(); }


}  // namespace pip::detail
