// The Gauss map (normal fan) of a convex polyhedron, on the sphere of directions.
//
// Faces of the polyhedron are points (their normals), edges are great arcs between the normals of the two
// faces they join, vertices are convex spherical polygons (their normal cones). Adjacency is kept as flat
// halfedge arrays copied from OpenMesh's ArrayKernel, where opposite(h) = h ^ 1 and edge(h) = h / 2.
#pragma once

#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "exact.hpp"
#include "pip/polyhedron.hpp"

namespace pip::detail {

struct GaussMap {
  // Per halfedge h (from(h) -> to(h), bounding face(h) counter-clockwise seen from outside).
  std::vector<int> to, face, next, prev;
  std::vector<int> vertex_out;  ///< per vertex: one outgoing halfedge
  std::vector<int> face_first;  ///< per face: its first halfedge
  std::vector<IVec3> normal;    ///< per face: exact outward normal (the face's point on the sphere)
  std::vector<glm::dvec3> unit; ///< per face: unit normal in double, for geometry that decides nothing
  std::vector<IVec3> dir;       ///< per halfedge: exact direction from(h) -> to(h), components below 2^27
  std::vector<glm::dvec3> point;  ///< per vertex: a position, for normals in double (decides nothing)

  static int opposite(int h) { return h ^ 1; }
  static int edge(int h) { return h >> 1; }
  int from(int h) const { return to[h ^ 1]; }
  /// Next outgoing halfedge counter-clockwise around from(h); its face follows face(h) around the vertex,
  /// so the corners face(h0), face(h1), ... of a vertex region run counter-clockwise.
  int rotate(int h) const { return prev[h] ^ 1; }
  /// The face across the arc of h: the arc of h runs from normal[face(h)] to normal[face(h ^ 1)].
  int across(int h) const { return face[h ^ 1]; }
  int num_faces() const { return static_cast<int>(normal.size()); }
  int num_vertices() const { return static_cast<int>(vertex_out.size()); }
  int num_halfedges() const { return static_cast<int>(to.size()); }
};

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

/// Builds the map of a mesh from its exact face normals, unit normals, halfedge directions and vertex
/// positions. O(V + E + F).
GaussMap build_gauss_map(const Mesh& mesh, std::vector<IVec3> normals, std::vector<glm::dvec3> units,
                         std::vector<IVec3> dirs, std::vector<glm::dvec3> points);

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
