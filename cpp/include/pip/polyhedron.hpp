// A closed, oriented 2-manifold polyhedron: validated, conditioned, with half-edge adjacency (OpenMesh, which
// this header does not expose: the kernel reaches it through src/mesh.hpp).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "pip/errors.hpp"

namespace pip {

/// Default angular tolerance (radians) under which two neighbouring faces count as coplanar and are merged.
/// float32 coordinates carry a relative error of 6e-8; a face whose size is 1/100 of the coordinates'
/// magnitude therefore has a normal known to about 6e-6 rad. 2e-5 rad (0.001°) covers that with a margin
/// while staying far below the angle between faces of any tessellation a user makes by hand
/// (a 10,000-face sphere has about 3e-2 rad between neighbours).
inline constexpr double kCoplanarAngle = 2e-5;

/// Vertices closer than this fraction of the bounding-box diagonal are welded. It is twice float32's
/// relative precision, so only vertices that are the same point up to float32 rounding are merged.
inline constexpr double kWeldDistance = 1.2e-7;

/// The half-edge mesh of a Polyhedron, an OpenMesh PolyMesh defined in src/mesh.hpp for the kernel only.
class Mesh;

struct PolyhedronOptions {
  /// Radians. Faces coplanar up to double rounding (1e-12 rad) are merged even at 0: one plane, one face.
  double coplanar_angle = kCoplanarAngle;
  double weld_distance = kWeldDistance;  ///< fraction of the bounding-box diagonal; 0 turns welding off
  /// Split faces bent beyond coplanar_angle into triangles (then face_map names one of the triangles).
  bool split_bent_faces = true;
  /// Take a closed mesh that is convex up to float32 rounding for its exact convex hull (docs/design.md, Numbers).
  bool hull_within_rounding = true;
};

/// A validated polyhedron. Construction welds coincident vertices, merges neighbouring faces that are
/// coplanar within `coplanar_angle`, drops vertices left in the middle of straight edges, and checks that
/// the result is a closed, consistently outward-oriented 2-manifold with positive volume.
class Polyhedron {
 public:
  /// Builds from raw arrays.
  /// @param vertices      #V by 3, row-major (x0 y0 z0 x1 ...), finite
  /// @param face_sizes    #F, each >= 3
  /// @param face_indices  sum(face_sizes), polygons counter-clockwise seen from outside
  /// @throws GeometryError naming the problem (GeometryProblem) and its size
  /// Complexity: expected O(V + sum(face_sizes)) (hashing).
  Polyhedron(const std::vector<double>& vertices, const std::vector<int>& face_sizes,
             const std::vector<int>& face_indices, const PolyhedronOptions& options = {});

  /// The half-edge mesh (complete type in src/mesh.hpp); vertex, edge and face ids are its handles' indices.
  const Mesh& mesh() const { return *mesh_; }
  /// The same mesh, for a structure that reads it after the Polyhedron is gone (the Gauss map of a partial sum).
  const std::shared_ptr<const Mesh>& shared_mesh() const { return mesh_; }
  int num_vertices() const { return num_vertices_; }
  int num_faces() const { return num_faces_; }
  int num_edges() const { return num_edges_; }

  glm::dvec3 vertex(int v) const;
  /// Unit outward normal of face f (Newell's method over its polygon).
  const glm::dvec3& face_normal(int f) const { return normals_[f]; }

  /// Conditioned faces as Blender-style loops.
  std::vector<int> face_sizes() const;
  std::vector<int> face_indices() const;
  /// #E by 2, row-major: the two vertices of edge e (its first half-edge's from and to vertex).
  std::vector<int> edges() const;

  /// Input vertex -> conditioned vertex (-1 when the vertex was dropped), input face -> conditioned face.
  const std::vector<int>& vertex_map() const { return vertex_map_; }
  const std::vector<int>& face_map() const { return face_map_; }

  bool is_convex() const { return convex_; }
  /// The mesh was convex only up to float32 rounding and was replaced by its exact convex hull; hull_dropped()
  /// input vertices are not on it, and its surface lay at most hull_deviation() inside it (all 0 otherwise).
  bool replaced_by_hull() const { return from_hull_; }
  int hull_dropped() const { return hull_dropped_; }
  double hull_deviation() const { return hull_deviation_; }
  double volume() const { return volume_; }
  /// Length of the bounding-box diagonal (the scale every distance tolerance is relative to).
  double diagonal() const { return diagonal_; }

 private:
  std::shared_ptr<const Mesh> mesh_;  // shared by copies: it never changes after construction
  int num_vertices_ = 0, num_faces_ = 0, num_edges_ = 0;
  std::vector<glm::dvec3> normals_;
  std::vector<int> vertex_map_;
  std::vector<int> face_map_;
  bool convex_ = false;
  bool from_hull_ = false;
  int hull_dropped_ = 0;
  double hull_deviation_ = 0.0;
  double volume_ = 0.0;
  double diagonal_ = 0.0;
};

}  // namespace pip
