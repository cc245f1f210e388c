// The exact solid of a PIP of any two closed shapes at one t: the superset cut where its faces meet, and the
// pieces with the outside in front kept (docs/design.md, "Non-convex families").
#pragma once

#include "pip/boundary.hpp"
#include "pip/pip.hpp"
#include "pip/polyhedron.hpp"

namespace pip {

/// The boundary of C(t) = (1-t)·A ⊕ t·B for closed shapes a and b, from their PIP p (any method: the convex
/// one's faces are the boundary already), as a closed, oriented 2-manifold. The faces of p at t (positions
/// (1-t)·v0 + t·v1 in double, each polygon taken as the triangles self_intersections uses) are cut along the
/// planes of the faces they meet, with every cut point kept implicit (three planes through double points) and
/// every decision an exact sign; each piece is kept when a point in front of it, reached from inside the piece
/// by a segment that meets no other face, lies outside C(t) by an exact test ((x - t·B) meets (1-t)·A); pieces
/// are then joined at every vertex that lies on another piece's edge. Last, points closer than 1e-11 of the
/// size are welded (and joined to edges they lie that near) and slivers that the weld closes are dropped: a face
/// bent by rounding (merged within the coplanar tolerance) leaves the superset without the strips, 1e-16 wide,
/// that the exact sum of its triangles would have, and the weld closes those cracks. When the welded pieces do
/// not close (float32 data: faces bent by ~1e-8, features parallel only within the general method's tolerance),
/// a second pass remakes the faces that are not exactly planar, and those whose features have a neighbour near
/// their plane, from exact vertex ⊕ triangle, triangle ⊕ vertex and edge ⊕ edge sums (near_sums.hpp), and joins
/// the pieces exactly, with no weld; those faces name the PIP face they stand for. The kept pieces of one PIP
/// face that share edges and a plane are merged into one polygon where their union has a single boundary loop
/// (faces may be non-convex; a union with a hole stays in convex pieces); face_origins names the PIP face of each,
/// vertex_origins is -1 at a cut point, and a cut point's corners take the first corner of their PIP face as
/// corner_origins.
/// Vertices are the exact points rounded to double.
/// @pre 0 < t < 1, p = interpolate(a, b, ...) (std::invalid_argument for t outside; GeometryError kUnresolvable
///      when a piece cannot be classified or the pieces do not close, which an exact superset never gives)
/// Complexity: O(F log F + K) to find the K pairs of meeting triangles among the F of the superset, the cuts
/// (each triangle by the planes of those it meets, where they reach: O(c²) pieces for c cuts at worst), and for
/// every piece a segment test against the triangles near it and a membership test over the edges and triangles
/// of (1-t)·A and x - t·B near each other (box trees).
/// Threads: the triangles are cut, the near pairs tested and the pieces classified in threads (PIPCORE_THREADS
/// if set, 1 for the caller's alone; else the machine's cores up to 8; fewer for small solids); the solid is
/// the same with any number. Progress (progress.hpp) counts the triangles cut and the pieces classified, on
/// the calling thread only; Cancelled stops every thread at its next chunk of pieces.
Boundary general_boundary(const Polyhedron& a, const Polyhedron& b, const Pip& p, double t);

/// The same from the PIP's family (k = 2; as combination_from_arrays reads one back from a mesh): its faces
/// must be a superset of the boundary of (1-t)·a ⊕ t·b, as the general method's are.
Boundary general_boundary(const Polyhedron& a, const Polyhedron& b, const Combination& family, double t);

}  // namespace pip
