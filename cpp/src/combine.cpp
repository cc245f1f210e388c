// The convex method for every k: the overlay of the shapes' Gauss maps, one after the other (see combine.hpp;
// for k = 2, a PIP, see interpolate_convex in pip.hpp).
#include "pip/combine.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <stdexcept>
#include <string>

#include <glm/geometric.hpp>

#include "controls.hpp"
#include "gauss_map.hpp"
#include "overlay.hpp"
#include "pip/pip.hpp"
#include "split_faces.hpp"

namespace pip {
namespace detail {
namespace {

/// Weld distances (fractions of the diagonal) tried in turn on a sum whose thin faces keep it from being a
/// valid map: float32 noise first, then slivers up to 1e-5 of the diagonal (0.01 mm on a 1 m model).
constexpr double kSliverWeld[] = {kWeldDistance, 1e-6, 1e-5};

/// A partial sum P₀ ⊕ … ⊕ P_{k-1} as a map of its own, with the k-tuple of every vertex.
struct Operand {
  GaussMap map;
  int k = 1;
  std::vector<int> labels;  // #V by k
  std::vector<int> face_sizes, face_indices;  // of a sum (add); empty for a single shape
};

Operand single(const Polyhedron& p, int index) {
  if (!p.is_convex()) throw GeometryError(GeometryProblem::kNotConvex, "shape " + std::to_string(index) + " is not convex");
  Operand o;
  o.map = build_gauss_map(p);
  require_valid(o.map, "shape " + std::to_string(index));
  o.labels.resize(p.num_vertices());
  for (int v = 0; v < p.num_vertices(); ++v) o.labels[v] = v;
  return o;
}

/// (a ⊕ b) as an operand. The overlay is made a polyhedron again at weights (1, 1), with its own snapped
/// normals: the structure is the same for all weights, and a polyhedron of its own keeps the next overlay
/// as robust as interpolate_convex (normals derived from the operands' edges would be exact too, but not
/// consistent with the operands' face normals where rounding left those faces a hair off planar).
Operand add(const Operand& a, const Operand& b_in) {
  const GaussMap b = weld_parallel(a.map, b_in.map, kParallelAngle);  // as in from_overlay
  Overlay o = overlay(a.map, b);
  std::vector<double> xyz;
  for (size_t v = 0; 2 * v < o.pairs.size(); ++v) {
    const glm::dvec3 q = a.map.point[o.pairs[2 * v]] + b.point[o.pairs[2 * v + 1]];
    xyz.insert(xyz.end(), {q.x, q.y, q.z});
  }
  // Faces within the coplanar tolerance are merged, as in any input: the angle between two faces of a sum
  // does not depend on the weights, so faces that are parallel within kParallelAngle at weights (1, 1)
  // are so for all weights, and interpolate_convex treats them as one all the same. Welding removes the
  // slivers that edges parallel up to float noise leave (their width is a fixed fraction of the edges at
  // all weights): their normals are noise, and the next overlay would see a non-convex cone. Each weld
  // distance in kSliverWeld is tried in turn until the sum is a valid map.
  std::optional<Polyhedron> sum;
  Operand c;
  std::string problem;
  for (double weld : kSliverWeld) {
    // Not its hull (docs/design.md, Numbers): a sum's faces and vertices must stay those of the operands'.
    sum.emplace(xyz, o.face_sizes, o.face_indices, PolyhedronOptions{kCoplanarAngle, weld, true, false});
    // Normals from the snapped coordinates keep exact degeneracies (parallel edges of axis-aligned
    // shapes) exact; where thin faces leave that map a hair off convex, rounded double normals do.
    c.map = build_gauss_map(*sum);
    if ((problem = check_gauss_map(c.map)).empty()) break;
    c.map = build_rounded_gauss_map(*sum);
    if ((problem = check_gauss_map(c.map)).empty()) break;
  }
  if (!problem.empty())
    throw GeometryError(GeometryProblem::kUnresolvable, "the sum of the first " + std::to_string(a.k + b_in.k) +
                                                            " shapes is convex only within tolerance: " + problem);
  c.k = a.k + b_in.k;
  c.labels.resize(static_cast<size_t>(sum->num_vertices()) * c.k);
  for (size_t v = 0; 2 * v < o.pairs.size(); ++v) {
    const int j = sum->vertex_map()[v];
    if (j < 0) continue;
    const int va = o.pairs[2 * v], vb = o.pairs[2 * v + 1];
    std::copy(a.labels.begin() + va * a.k, a.labels.begin() + (va + 1) * a.k, c.labels.begin() + j * c.k);
    std::copy(b_in.labels.begin() + vb * b_in.k, b_in.labels.begin() + (vb + 1) * b_in.k, c.labels.begin() + j * c.k + a.k);
  }
  c.face_sizes = sum->face_sizes();
  c.face_indices = sum->face_indices();
  return c;
}

/// A halfedge out of u on a face of m that also has vertex w, or -1. O(degree of u · face sizes).
int halfedge_of_face_with(const GaussMap& m, int u, int w) {
  int found = -1;
  around_vertex(m, u, [&](int h, int) {
    around_face(m, m.face(h), [&](int g, int) { return m.to(g) == w && g != h ? (found = h, false) : true; });
    return found < 0;
  });
  return found;
}

/// Operand i's feature behind one face of the sum, from the labels of the face's vertices: one distinct
/// label is a vertex, two an edge, more a face (the sum's boundary runs along the operand's face boundary
/// in the same direction, so any two consecutive distinct labels are a halfedge of that face).
void face_feature(const GaussMap& m, const int* loop, int n, const std::vector<int>& sources, int k, int i,
                  std::int8_t& dim, int& feature) {
  int hu = -1, hw = -1;
  std::vector<int> seen;  // the distinct labels (faces of a sum are short)
  for (int j = 0; j < n; ++j) {
    const int u = sources[loop[j] * k + i], w = sources[loop[(j + 1) % n] * k + i];
    if (u != w && hu < 0) hu = u, hw = w;
    if (std::find(seen.begin(), seen.end(), u) == seen.end()) seen.push_back(u);
  }
  const int distinct = static_cast<int>(seen.size()), first = seen[0];
  dim = static_cast<std::int8_t>(std::min(distinct, 3) - 1);
  if (distinct == 1) {
    feature = first;
    return;
  }
  // Where a sum's conditioning dissolved a vertex, consecutive labels may skip an operand vertex: then
  // the feature is found as the operand's face around hu that also holds hw, and is -1 if there is none.
  int h = find_halfedge(m, hu, hw);
  if (h < 0) h = halfedge_of_face_with(m, hu, hw);
  feature = h < 0 ? -1 : distinct == 2 ? GaussMap::edge(h) : m.face(h);
}


/// The sum with equal weights, on which faces split by rounding are judged.
std::vector<glm::dvec3> mean(const std::vector<const Polyhedron*>& shapes, const Combination& c) {
  const int m = static_cast<int>(c.sources.size()) / c.k;
  std::vector<glm::dvec3> p(m, glm::dvec3(0.0));
  for (int v = 0; v < m; ++v)
    for (int i = 0; i < c.k; ++i) p[v] += shapes[i]->vertex(c.sources[v * c.k + i]) / double(c.k);
  return p;
}

/// c's sources, faces and face normals replaced by those of `merged`, its faces split by rounding merged
/// back (split_faces.hpp). Each merged face takes the normal of its last piece.
void take_merged(const Polyhedron& merged, Combination& c) {
  std::vector<int> sources(static_cast<size_t>(merged.num_vertices()) * c.k);
  for (size_t v = 0; v < merged.vertex_map().size(); ++v)
    if (const int j = merged.vertex_map()[v]; j >= 0)
      std::copy(c.sources.begin() + v * c.k, c.sources.begin() + (v + 1) * c.k, sources.begin() + j * c.k);
  std::vector<glm::dvec3> normals(merged.num_faces());
  for (size_t f = 0; f < c.face_normals.size(); ++f) normals[merged.face_map()[f]] = c.face_normals[f];
  c.sources = std::move(sources);
  c.face_sizes = merged.face_sizes();
  c.face_indices = merged.face_indices();
  c.face_normals = std::move(normals);
}

/// Two shapes: the overlay is the sum, and it knows each face's features (the point's location in each map).
/// Where faces split by rounding are merged, each merged face takes, per shape, the largest feature among
/// its pieces (F⊕V + E⊕E = F⊕E) and the normal of the piece with the largest feature, A's on a tie. O(output).
Combination from_overlay(const std::vector<const Polyhedron*>& shapes, const Operand& a, Operand b_in) {
  // Normals of B within kParallelAngle of one of A take A's exact normal, unless that bends B's map.
  Overlay o = overlay(a.map, weld_parallel(a.map, std::move(b_in.map), kParallelAngle));
  Combination c;
  c.k = 2;
  c.sources = std::move(o.pairs);
  c.face_sizes = std::move(o.face_sizes);
  c.face_indices = std::move(o.face_indices);
  c.face_normals = std::move(o.units);
  for (size_t f = 0; f < o.kinds.size(); ++f) {
    c.face_dims.insert(c.face_dims.end(), {static_cast<std::int8_t>(dim_a(o.kinds[f])), static_cast<std::int8_t>(dim_b(o.kinds[f]))});
    c.face_features.insert(c.face_features.end(), {o.sources[f][0], o.sources[f][1]});
  }
  if (const auto merged = merge_split_faces(mean(shapes, c), c.face_sizes, c.face_indices, c.face_normals)) {
    std::vector<int> best(2 * merged->num_faces(), -1);  // per merged face and shape: the piece with the largest feature
    for (size_t f = 0; f < o.kinds.size(); ++f)
      for (int i = 0; i < 2; ++i) {
        int& p = best[2 * merged->face_map()[f] + i];
        if (p < 0 || c.face_dims[2 * f + i] > c.face_dims[2 * p + i]) p = static_cast<int>(f);
      }
    std::vector<std::int8_t> dims;
    std::vector<int> features;
    std::vector<glm::dvec3> normals;
    for (int g = 0; g < merged->num_faces(); ++g) {
      const int pa = best[2 * g], pb = best[2 * g + 1];
      dims.insert(dims.end(), {c.face_dims[2 * pa], c.face_dims[2 * pb + 1]});
      features.insert(features.end(), {c.face_features[2 * pa], c.face_features[2 * pb + 1]});
      normals.push_back(c.face_normals[c.face_dims[2 * pa] >= c.face_dims[2 * pb + 1] ? pa : pb]);
    }
    take_merged(*merged, c);
    c.face_dims = std::move(dims), c.face_features = std::move(features), c.face_normals = std::move(normals);
  }
  fill_controls(shapes, c);
  return c;
}

/// Three shapes or more (or one): the last partial sum was conditioned as a polyhedron (coplanar faces merged,
/// slivers welded), which blurs which overlay faces make each of its faces, so each shape's feature is read
/// back from the vertex labels (face_feature). O(output · face size).
Combination from_labels(const std::vector<const Polyhedron*>& shapes, const std::vector<Operand>& single_maps,
                        Operand sum) {
  Combination c;
  c.k = sum.k;
  c.sources = std::move(sum.labels);
  c.face_sizes = std::move(sum.face_sizes);
  c.face_indices = std::move(sum.face_indices);
  c.face_normals = sum.map.unit;
  if (const auto merged = merge_split_faces(mean(shapes, c), c.face_sizes, c.face_indices, c.face_normals))
    take_merged(*merged, c);
  fill_controls(shapes, c);
  size_t at = 0;
  c.face_dims.resize(c.face_sizes.size() * c.k);
  c.face_features.resize(c.face_sizes.size() * c.k);
  for (size_t f = 0; f < c.face_sizes.size(); ++f) {
    for (int i = 0; i < c.k; ++i)
      face_feature(single_maps[i].map, &c.face_indices[at], c.face_sizes[f], c.sources, c.k, i,
                   c.face_dims[f * c.k + i], c.face_features[f * c.k + i]);
    at += c.face_sizes[f];
  }
  return c;
}

}  // namespace
}  // namespace detail

Combination combine(const std::vector<const Polyhedron*>& shapes) {
  using namespace detail;
  if (shapes.empty()) throw std::invalid_argument("combine needs at least one shape");
  std::vector<Operand> single_maps;
  for (size_t i = 0; i < shapes.size(); ++i) single_maps.push_back(single(*shapes[i], static_cast<int>(i)));
  // The one per-k branch: a sum that no overlay follows need not be a map again, so two shapes' sum (a PIP)
  // is the overlay itself. Three or more have their last sum conditioned like every partial sum (add): its
  // thin faces then raise kUnresolvable, which sends "auto" to the general method. Treating the last sum
  // alike for every k would change the output of one of the two (tests/python/test_golden.py).
  if (shapes.size() == 2) return from_overlay(shapes, single_maps[0], std::move(single_maps[1]));
  Operand sum = single_maps[0];
  if (shapes.size() == 1) sum.face_sizes = shapes[0]->face_sizes(), sum.face_indices = shapes[0]->face_indices();
  for (size_t i = 1; i < shapes.size(); ++i) sum = add(sum, single_maps[i]);
  return from_labels(shapes, single_maps, std::move(sum));
}

std::vector<glm::dvec3> positions(const Combination& c, const std::vector<double>& weights) {
  if (static_cast<int>(weights.size()) != c.k) throw std::invalid_argument("positions needs one weight per shape");
  const int m = c.num_vertices();
  std::vector<glm::dvec3> p(m, glm::dvec3(0.0));
  for (int i = 0; i < c.k; ++i)
    for (int v = 0; v < m; ++v) p[v] += weights[i] * c.controls[static_cast<size_t>(i) * m + v];
  return p;
}

std::vector<double> bernstein_weights(int n, double t) {
  std::vector<double> w(n + 1);
  double binomial = 1;  // C(n, i), built up one factor at a time
  for (int i = 0; i <= n; ++i) {
    w[i] = binomial * std::pow(t, i) * std::pow(1 - t, n - i);
    binomial = binomial * (n - i) / (i + 1);
  }
  return w;
}

std::vector<double> bilinear_weights(double u, double v) {
  return {(1 - u) * (1 - v), (1 - u) * v, u * (1 - v), u * v};
}

}  // namespace pip
