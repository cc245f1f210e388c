// Weighted Minkowski combinations Σ wᵢ·Pᵢ of k convex polyhedra, the same structure for all wᵢ > 0:
// Bézier PIPs of any degree and bilinear patches (paper section 5.1).
#pragma once

#include <cstdint>
#include <vector>

#include <glm/vec3.hpp>

#include "pip/polyhedron.hpp"

namespace pip {

/// How a PIP or combination is built: kConvex overlays Gauss maps (exact), kGeneral gives the locally
/// supporting faces of any shapes, kAuto picks (see combine(shapes, method)).
enum class Method { kAuto, kConvex, kGeneral };

/// The structure of Σ wᵢ·Pᵢ. Vertex v sits at Σ wᵢ·controls[i·M + v]; controls[i·M + v] is vertex
/// sources[v·k + i] of operand i.
struct Combination {
  int k = 0;                               ///< number of operands
  std::vector<glm::dvec3> controls;        ///< k by #M, operand-major
  std::vector<int> sources;                ///< #M by k
  std::vector<int> face_sizes;             ///< #F
  std::vector<int> face_indices;           ///< sum(face_sizes), counter-clockwise seen from outside
  std::vector<glm::dvec3> face_normals;    ///< #F unit outward normals, the same for all weights
  std::vector<std::int8_t> face_dims;      ///< #F by k: dimension of operand i's feature (0, 1 or 2)
  std::vector<int> face_features;          ///< #F by k: its vertex, edge or face id in operand i (-1 where
                                           ///< merging coplanar faces of a partial sum blurred it)
  bool exact = true;                       ///< the faces are exactly the boundary (convex operands)
  int num_vertices() const { return k ? static_cast<int>(controls.size()) / k : 0; }
};

/// Combines convex polyhedra by overlaying their Gauss maps one after the other: the sum of the first
/// i operands is itself a map (exact normals, exact edge directions), overlaid with operand i+1, with
/// vertices labelled by their k-tuples. No k-tuple is enumerated. For two shapes this is the PIP
/// (interpolate_convex): the one overlay is the sum, and it gives each face's features directly.
/// @pre every shape is convex (GeometryError kNotConvex otherwise), 1 <= shapes.size()
/// Complexity: Σ over the k-1 overlays of O(input + output) as for interpolate_convex (pip.hpp).
Combination combine(const std::vector<const Polyhedron*>& shapes);

/// For which weights a general combination is made: any positive weights (a Bézier PIP, a patch), or
/// neighbours, where at most two operands with neighbouring indices, i and i + 1, are non-zero at a time (a PIP
/// sequence's hat weights), for which the faces of each neighbouring pair's superset suffice (general.cpp).
/// The convex method is exact for any weights and does not look at it.
enum class Weights { kAny, kNeighbours };

/// How combine_general finds the candidate features: through a grid over the sphere of directions
/// (SphereIndex), by testing them all (the test oracle), or by the number of candidate pairs.
enum class Search { kAuto, kIndex, kAll };

/// Which tuples of features combine_general makes faces of: see there.
enum class Tuples { kDropCovered, kAll };

/// The locally supporting tentative faces of Σ wᵢ·Pᵢ for any closed oriented 2-manifolds (the direct
/// form: for a Bézier PIP of degree 2, (1-t)²A ⊕ 2t(1-t)B ⊕ t²C, not the nested PIP(PIP(A,B), PIP(B,C)),
/// which differs when B is not convex). Every face is a sum of one feature per shape, each supporting the
/// face's normal locally, with dimensions summing to 2 or more. For all positive weights the faces lie in
/// the combination and cover its boundary; the extra faces lie inside (exact is false). On convex shapes
/// the faces are the exact boundary, split where the sum of two faces was triangulated: none is.
/// Complexity: every face of every shape and every crossing of two shapes' edge arcs (found as in
/// interpolate_general) is completed with the locally supporting features of the other shapes at its
/// normal: O(Σ F_i · q + X · q + output) with q the cost of a candidate query, X the number of crossings.
/// With Weights::kNeighbours the guarantees hold for neighbour weights only, and the faces are those of the
/// pairs' supersets, each completed with one supporting feature of every other shape: O(Σ pairs), not their
/// product.
/// Tuples::kDropCovered (the default) leaves out, for k >= 3 and Weights::kAny, a tuple whose face another
/// tuple's face contains for all weights (a vertex that is a corner of its own face at the same normal;
/// general.cpp, covered_by_a_face); kAll keeps every tuple (the test reference of that rule).
Combination combine_general(const std::vector<const Polyhedron*>& shapes, Search search = Search::kAuto,
                            Weights weights = Weights::kAny, Tuples tuples = Tuples::kDropCovered);

/// kConvex: combine(shapes) (GeometryError if a shape is not convex); kGeneral: combine_general(shapes);
/// kAuto: kConvex when every shape is convex, else kGeneral; and kGeneral where kConvex finds a partial sum
/// convex only within tolerance (GeometryProblem::kUnresolvable), so that the result is then not exact.
Combination combine(const std::vector<const Polyhedron*>& shapes, Method method, Weights weights = Weights::kAny);

/// Σ weights[i]·controls[i]. @pre weights.size() == c.k
std::vector<glm::dvec3> positions(const Combination& c, const std::vector<double>& weights);

/// Bernstein weights of degree n at t: C(n, i)·tⁱ·(1-t)ⁿ⁻ⁱ, i = 0..n.
std::vector<double> bernstein_weights(int n, double t);

/// Weights of the patch S(u, v) of shapes (a, b, c, d) with S(0,0)=a, S(0,1)=b, S(1,0)=c, S(1,1)=d:
/// (1-u)(1-v), (1-u)v, u(1-v), uv.
std::vector<double> bilinear_weights(double u, double v);

}  // namespace pip
