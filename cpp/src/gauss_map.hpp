// The Gauss map (normal fan) of a convex polyhedron, on the sphere of directions.
//
// Faces of the polyhedron are points (their normals), edges are great arcs between the normals of the two
// faces they join, vertices are convex spherical polygons (their normal cones). The adjacency is the
// Polyhedron's own OpenMesh mesh, read in place through its handles' indices (ArrayKernel: opposite(h) = h ^ 1,
// edge(h) = h / 2): there is one definition of next, twin and face of a half-edge, and the map adds only the
// geometry (exact normals and directions) on top of it.
#pragma once

#include <cmath>
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include "exact.hpp"
#include "mesh.hpp"
#include "pip/polyhedron.hpp"

namespace pip::detail {

struct GaussMap {
  /// The topology, shared with the Polyhedron the map was built from (so the map may outlive it). Each
  /// accessor below is one read of OpenMesh's connectivity arrays, as fast as a copy of them would be.
  std::shared_ptr<const Mesh> mesh;
  std::vector<IVec3> normal;    ///< per face: exact outward normal (the face's point on the sphere)
  std::vector<glm::dvec3> unit; ///< per face: unit normal in double, for geometry that decides nothing
  std::vector<IVec3> dir;       ///< per halfedge: exact direction from(h) -> to(h), components below 2^27
  std::vector<glm::dvec3> point;  ///< per vertex: a position, for normals in double (decides nothing)

  // Per halfedge h (from(h) -> to(h), bounding face(h) counter-clockwise seen from outside).
  int to(int h) const { return mesh->to_vertex_handle(Mesh::HalfedgeHandle(h)).idx(); }
  int face(int h) const { return mesh->face_handle(Mesh::HalfedgeHandle(h)).idx(); }
  int next(int h) const { return mesh->next_halfedge_handle(Mesh::HalfedgeHandle(h)).idx(); }
  int prev(int h) const { return mesh->prev_halfedge_handle(Mesh::HalfedgeHandle(h)).idx(); }
  /// Per vertex: one outgoing halfedge; per face: its first halfedge.
  int vertex_out(int v) const { return mesh->halfedge_handle(Mesh::VertexHandle(v)).idx(); }
  int face_first(int f) const { return mesh->halfedge_handle(Mesh::FaceHandle(f)).idx(); }

  static int opposite(int h) { return h ^ 1; }
  static int edge(int h) { return h >> 1; }
  int from(int h) const { return to(h ^ 1); }
  /// Next outgoing halfedge counter-clockwise around from(h); its face follows face(h) around the vertex,
  /// so the corners face(h0), face(h1), ... of a vertex region run counter-clockwise.
  int rotate(int h) const { return prev(h) ^ 1; }
  /// The face across the arc of h: the arc of h runs from normal[face(h)] to normal[face(h ^ 1)].
  int across(int h) const { return face(h ^ 1); }
  int num_faces() const { return static_cast<int>(normal.size()); }
  int num_vertices() const { return static_cast<int>(point.size()); }
  int num_halfedges() const { return static_cast<int>(dir.size()); }
};

/// Signed angle about the unit vector c from direction a to direction b, both projected on the plane normal
/// to c: summed around a cycle of directions, the turning (2π times the number of turns about c).
inline double turn_about(const glm::dvec3& c, const glm::dvec3& a, const glm::dvec3& b) {
  const glm::dvec3 ta = a - glm::dot(a, c) * c, tb = b - glm::dot(b, c) * c;
  return std::atan2(glm::dot(glm::cross(ta, tb), c), glm::dot(ta, tb));
}

/// A total turning that is one turn counter-clockwise: it is a multiple of 2π, so a margin of one radian
/// decides it safely in double.
inline bool turns_once(double total) { return std::abs(total - 2 * M_PI) < 1.0; }

/// Calls visit(h, g) for h = h0, step(h0), ... until h0 comes round again, with g = step(h); visit may
/// return false to stop. Returns whether the walk went all the way round.
template <class Step, class Visit>
bool circulate(int h0, Step&& step, Visit&& visit) {
  for (int h = h0;;) {
    const int g = step(h);
    if constexpr (std::is_same_v<decltype(visit(h, g)), bool>) {
      if (!visit(h, g)) return false;
    } else {
      visit(h, g);
    }
    if ((h = g) == h0) return true;
  }
}

/// The halfedges h out of vertex v, counter-clockwise from m.vertex_out(v), with g = m.rotate(h) the next
/// (the corners face(h), face(g) are consecutive around v's region): see circulate.
template <class Visit>
bool around_vertex(const GaussMap& m, int v, Visit&& visit) {
  return circulate(m.vertex_out(v), [&m](int h) { return m.rotate(h); }, visit);
}

/// The halfedges h of face f in order from m.face_first(f), with g = m.next(h): see circulate.
template <class Visit>
bool around_face(const GaussMap& m, int f, Visit&& visit) {
  return circulate(m.face_first(f), [&m](int h) { return m.next(h); }, visit);
}

/// Exact normals of every face of p and directions of every halfedge: Newell's sum over the vertices
/// snapped to a grid centred on p, with a step of 2^-25 of the power of two above p's half extent (as fine
/// as float32 for an object near the origin, and the same snapping for equal coordinates, so axis-aligned
/// and other exactly degenerate input stays so). For a planar face the normal is an exact multiple of its
/// true normal and is exactly perpendicular to its edges. Normals stay below 2^56, directions below 2^27.
struct Snapped {
  std::vector<IVec3> normals;  ///< per face
  std::vector<IVec3> dirs;     ///< per halfedge
};
Snapped snap(const Polyhedron& p);

/// The map of a convex polyhedron with its own snapped normals.
GaussMap build_gauss_map(const Polyhedron& p);

/// The map of a convex polyhedron whose faces are sums rather than input (see combine.cpp): unit normals
/// from the double coordinates, rounded to 29-bit integers. Exact parallelism of the input is not kept
/// this way (weld_parallel restores parallel faces), but thin faces keep accurate normals, which a grid
/// of the coordinates would not give them.
GaussMap build_rounded_gauss_map(const Polyhedron& p);

/// The halfedge of m from vertex u to vertex w, or -1. O(degree of u).
int find_halfedge(const GaussMap& m, int u, int w);

/// Empty when every vertex region and every face star is strictly convex and winds once around the sphere
/// (exactly, on the snapped normals); otherwise a sentence naming the first vertex or face that is not.
std::string check_gauss_map(const GaussMap& m);

}  // namespace pip::detail
