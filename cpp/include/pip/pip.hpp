// PIP(A, B): the faces of C(t) = (1-t)·A ⊕ t·B over vertex pairs, the same for every t in (0, 1).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "pip/combine.hpp"
#include "pip/polyhedron.hpp"

namespace pip {

/// Which features of A and B a face comes from; the value is 3·dim(feature of A) + dim(feature of B).
enum class FaceKind : std::int8_t { kVF = 2, kEE = 4, kEF = 5, kFV = 6, kFE = 7, kFF = 8 };

/// Dimension of the A (first) and B (second) feature of a face of this kind: 0 vertex, 1 edge, 2 face.
inline int dim_a(FaceKind k) { return static_cast<int>(k) / 3; }
inline int dim_b(FaceKind k) { return static_cast<int>(k) % 3; }

/// A read-only run of `size` values that another object owns (C++17 has no std::span).
template <class T>
class Span {
 public:
  Span(const T* data, size_t size) : data_(data), size_(size) {}
  const T* data() const { return data_; }
  size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  const T& operator[](size_t i) const { return data_[i]; }
  const T* begin() const { return data_; }
  const T* end() const { return data_ + size_; }

 private:
  const T* data_;
  size_t size_;
};

/// A PIP: the combination of A and B (combine.hpp, k = 2), read with names for two shapes. It holds the
/// combination itself and copies nothing: vertex i sits at (1-t)·v0()[i] + t·v1()[i], where v0() is
/// controls[0..M) and v1() is controls[M..2M); v0()[i] is vertex source(i)[0] of A and v1()[i] vertex
/// source(i)[1] of B (indices into the conditioned Polyhedron vertices). face_kind(f) is
/// 3·face_dims[2f] + face_dims[2f+1], face_source(f) the pair face_features[2f], face_features[2f+1].
class Pip {
 public:
  Pip() = default;
  /// @pre c.k == 2
  explicit Pip(Combination c);

  /// The combination this PIP is a view of.
  const Combination& combination() const { return c_; }
  int num_vertices() const { return c_.num_vertices(); }
  int num_faces() const { return static_cast<int>(c_.face_sizes.size()); }

  Span<glm::dvec3> v0() const { return {c_.controls.data(), static_cast<size_t>(num_vertices())}; }  ///< #M, t = 0
  Span<glm::dvec3> v1() const {  ///< #M positions at t = 1
    return {c_.controls.data() + num_vertices(), static_cast<size_t>(num_vertices())};
  }
  /// (A vertex, B vertex) of vertex v.
  std::array<int, 2> source(int v) const { return {c_.sources[2 * v], c_.sources[2 * v + 1]}; }

  const std::vector<int>& face_sizes() const { return c_.face_sizes; }      ///< #F
  const std::vector<int>& face_indices() const { return c_.face_indices; }  ///< counter-clockwise from outside
  const std::vector<glm::dvec3>& face_normals() const { return c_.face_normals; }  ///< #F unit, constant in t
  FaceKind face_kind(int f) const {
    return static_cast<FaceKind>(3 * c_.face_dims[2 * f] + c_.face_dims[2 * f + 1]);
  }
  /// (A feature, B feature) of face f: vertex, edge or face ids according to face_kind(f).
  std::array<int, 2> face_source(int f) const { return {c_.face_features[2 * f], c_.face_features[2 * f + 1]}; }

  /// The faces are exactly the boundary of C(t), 0 < t < 1.
  bool exact() const { return c_.exact; }
  /// Only the convex method is exact, so the method is read from exact().
  Method method() const { return c_.exact ? Method::kConvex : Method::kGeneral; }

 private:
  Combination c_;
};

/// Normals of A and B closer than this (radians) are taken as parallel, so that faces meant to be
/// parallel (a model and its copy rotated by 90° in float32) give one F⊕F face and not two slivers.
/// It equals the coplanar tolerance of Polyhedron: the same "flat within float noise" in both places.
inline constexpr double kParallelAngle = kCoplanarAngle;

/// Exact PIP of two convex polyhedra by overlaying their Gauss maps: combine({&a, &b}) (combine.cpp).
///
/// Every A face normal is located in B's map (and every B face normal in A's) by walking along the great
/// arcs of the edges, which also finds each crossing of an A arc with a B arc (an E⊕E face). Each face of
/// C is then F_A(n) ⊕ F_B(n), assembled from the arcs around n in angular order. All decisions are exact
/// predicates on snapped normals (src/exact.hpp), so degenerate positions (parallel faces, an edge parallel
/// to a face, parallel edges) come out merged, never as holes or slivers.
/// @pre a.is_convex() and b.is_convex(), else GeometryError(kNotConvex)
/// Complexity: O((V_A + V_B + E_A + E_B + F_A + F_B) + K·d + Σ_f k_f log k_f), where K is the number of
/// arc crossings plus located normals (output size), d the largest vertex degree walked through and k_f
/// the number of arcs around output face f; no enumeration of vertex or edge pairs.
Pip interpolate_convex(const Polyhedron& a, const Polyhedron& b);

/// The locally supporting tentative faces of PIP(A, B) for any closed oriented 2-manifolds A and B (paper
/// section 4.1, in any position): for every t in [0, 1] the faces lie in C(t) and cover its boundary; the
/// extra faces lie inside, so a depth buffer draws the right picture. exact is false. It is
/// combine_general({&a, &b}) (general.cpp, the one general method for every k).
/// Large inputs (kIndexAbovePairs candidate pairs or more) find their candidates on a grid over the sphere of
/// directions (interpolate_general_indexed), small ones test them all (interpolate_general_brute_force):
/// both give the same faces in the same order.
Pip interpolate_general(const Polyhedron& a, const Polyhedron& b);

/// Candidate pairs (every face of a shape against every vertex and edge of the others, every pair of faces
/// and of edges of two shapes) from which the general method, for any k, uses the index: testing every pair
/// is faster below
/// (torus 24×12 ⊕ cube, 20,000 pairs: 0.35 ms against 0.42 ms; torus 12×8 ⊕ torus 8×6, 51,000 pairs:
/// 0.44 ms against 0.26 ms).
inline constexpr double kIndexAbovePairs = 3e4;

/// Candidates are found on a grid over the sphere of directions (SphereIndex in src/sphere_index.hpp):
/// every locally supporting set is put into the cells its bounding region meets, so each face normal reads
/// the one cell it falls in and each arc the few cells along it, and a candidate reaches the exact test
/// only if its region passes a double-precision check. Complexity: O((V + E + F)·c + K·d) expected, with c
/// the cells per feature (a few: each side's cell is its median arc chord), K the candidates that pass the
/// check (about the output size) and d the largest vertex degree; plus, for the rare vertices whose cone
/// no cap under 90° and six cells bounds (edges all in one plane, degree above 32, very wide cones), a
/// test against every face normal of the other side.
Pip interpolate_general_indexed(const Polyhedron& a, const Polyhedron& b);

/// The same faces, in the same order, by testing every candidate pair: O(F_A·(V_B + E_B + F_B)·d +
/// F_B·(V_A + E_A)·d + E_A·E_B). The test oracle of the index.
Pip interpolate_general_brute_force(const Polyhedron& a, const Polyhedron& b);

/// combine({&a, &b}, method): kAuto is kConvex when both are convex, else kGeneral, and kGeneral where
/// kConvex finds a shape convex only within tolerance. kConvex names the operands A and B in its errors.
Pip interpolate(const Polyhedron& a, const Polyhedron& b, Method method = Method::kAuto);

/// Positions at t: (1-t)·v0() + t·v1().
std::vector<glm::dvec3> positions(const Pip& pip, double t);

}  // namespace pip
