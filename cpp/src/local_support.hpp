// What of a polyhedron supports a direction locally (paper section 4.1), decided by exact predicates on
// the snapped normals and edge directions of its Gauss map: the vocabulary of the general method
// (general.cpp) and of the sphere index (sphere_index.hpp).
//
// A feature x (face, edge or vertex) supports direction n locally when n lies in the relative interior of
// x's locally supporting set: the point N_f of a face, the open arc between the two face normals of a
// convex edge, the open normal cone of a vertex whose star bends outward.
#pragma once

#include <cmath>
#include <vector>

#include <glm/geometric.hpp>

#include "exact.hpp"
#include "exact_big.hpp"
#include "gauss_map.hpp"

namespace pip::detail {

/// What of a polyhedron can support a direction locally.
struct Features {
  std::vector<char> convex_edge;    // per edge: its two faces bend outward (and are not parallel)
  std::vector<char> flat_edge;      // per edge: its two faces have one normal (a flat annulus left unmerged)
  std::vector<char> convex_corner;  // per vertex: every face corner at it is convex
  std::vector<char> convex_vertex;  // per vertex: locally convex (convex edges and corners, normals wind once)
  std::vector<char> convex_face;    // per face: every corner is convex (a convex polygon)
  std::vector<ICross> link_area;    // per vertex: Σ dᵢ × dᵢ₊₁ of its edge directions in rotate order (in_open_cone)
};

/// Classifies every edge, corner, vertex and face of m. O(V + E + F).
Features classify(const GaussMap& m);

/// n lies in the locally supporting cone of vertex v. For a locally convex vertex that is the convex
/// spherical polygon of the normals of its faces, and n must lie strictly inside it: decided with the same
/// normals as the edges' arcs, so that vertex and edge tests agree where rounding left faces a hair off
/// planar. A vertex with a reflex edge can still support an open set of directions (the top ring of a
/// torus supports up, tilted outward; the tip of a dented spike sideways); there no edge may leave v above
/// the plane with normal n (edges in the plane are allowed: the ring's own edges are horizontal), and the
/// solid's cone at v must be the side of the star below the plane, not the side that reaches above it (a
/// pit, or a spike-shaped hole): the star's link, projected on the plane, then runs counter-clockwise about
/// n, which the sign of its projected area (an exact integer) says whether or not the projection goes
/// around v. (A winding number about v, used before, misses spikes that point sideways: their link
/// projects beside v, winding 0; the fuzzer found one.)
/// Dir is an IVec3 (a face normal) or a BigDir (a crossing of two arcs, exact_big.hpp).
template <class Dir>
bool in_open_cone(const GaussMap& m, const Features& f, int v, const Dir& n);

/// n lies inside the open arc of convex edge e.
template <class Dir>
bool on_open_arc(const GaussMap& m, const Features& f, int e, const Dir& n);

/// A convex polygon (or a segment, or a point) in a plane with normal n, as vertex ids with the exact
/// direction of each edge (empty for a point).
struct Loop {
  std::vector<int> ids;
  std::vector<IVec3> dirs;  // dirs[i] runs from ids[i] to ids[i + 1]
};

/// The loops of a face, an edge and a vertex, written over l (reusing its storage: the general method makes
/// one for every candidate sum). Face f's boundary runs counter-clockwise seen from outside; edge e is a
/// two-vertex loop, there and back; a vertex has no edges.
void face_loop(const GaussMap& m, int f, Loop& l);
void edge_loop(const GaussMap& m, int e, Loop& l);
void point_loop(int v, Loop& l);


/// Two face normals less than 1e-6 rad apart (in double: a doubtful case either way is a short arc).
inline bool hair_arc(const IVec3& a, const IVec3& b) {
  const glm::dvec3 x = to_dvec(a), y = to_dvec(b);
  return glm::length(glm::cross(x, y)) < 1e-6 * glm::length(x) * glm::length(y);
}

template <class Dir>
bool in_open_cone(const GaussMap& m, const Features& f, int v, const Dir& n) {
  if (!f.convex_corner[v]) return false;
  if (f.convex_vertex[v])
    return around_vertex(m, v, [&](int h, int g) {
      const IVec3 &a = m.normal[m.face(h)], &b = m.normal[m.face(g)];
      if (same_point(a, b)) return true;  // a flat edge is no side of the cone
      // Normals a hair apart (coplanar float32 quads left unmerged, snapped): the snapping turns their great
      // circle anyhow, and it can cut the polygon through the middle, leaving directions far inside the cone
      // (a turned torus's top vertex, straight up) to no feature: the superset then lacks the face there.
      // For planar faces that side is the side of their common edge g (the arc is perpendicular to it, from b
      // to a for a convex edge): n·dir(g) < 0, which the edge's length decides well.
      if (hair_arc(a, b)) return sign_dot(n, m.dir[g]) < 0;
      return orient(a, b, n) > 0;
    });
  bool below = false;
  const bool none_above = around_vertex(m, v, [&](int h, int) {
    const int s = sign_dot(n, m.dir[h]);
    below = below || s < 0;
    return s <= 0;
  });
  if (!none_above || !below) return false;  // an edge above, or the whole star in the plane: its faces cover it
  // The solid is below when the star's link, seen from n, runs counter-clockwise around the solid's cone:
  // the vector area Σ dᵢ × dᵢ₊₁ of the link (edge directions in rotate order) points along n. (Its
  // projection on the plane of n is the link's projected area: the parts along n drop out.)
  return sign_dot(f.link_area[v], n) > 0;
}

template <class Dir>
bool on_open_arc(const GaussMap& m, const Features& f, int e, const Dir& n) {
  const int h = 2 * e;
  return f.convex_edge[e] && strictly_between(m.normal[m.face(h)], m.normal[m.across(h)], n);
}

}  // namespace pip::detail
