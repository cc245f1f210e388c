// The general exact boundary's input in the kernel's own order (canonical_order.hpp). The solid depends on the
// order it is given in wherever a step reads it: a bent face (float32 data bends faces by 1e-8; A's and B's as
// well as the family's) is triangulated from its loop's first corner, so rotating the loop moves the surface; in
// a flat stack the lower-numbered triangle covers the others, and each triangle is cut by the planes of the
// others in their numbers' order (solid.cpp, plan_cuts), so permuting faces moves cut points. Making each step
// decide geometrically would touch most of solid.cpp; instead the steps get one order that depends on the
// coordinates alone.
#include "canonical_order.hpp"

#include <algorithm>
#include <cstdint>
#include <numeric>
#include <tuple>
#include <utility>

namespace pip::detail {
namespace {

bool less(const glm::dvec3& p, const glm::dvec3& q) { return std::tie(p.x, p.y, p.z) < std::tie(q.x, q.y, q.z); }

// The ids 0..n-1 sorted by `before`; ties keep their order.
template <class Before>
std::vector<int> sorted_ids(size_t n, Before before) {
  std::vector<int> ids(n);
  std::iota(ids.begin(), ids.end(), 0);
  std::stable_sort(ids.begin(), ids.end(), before);
  return ids;
}

std::vector<int> inverse(const std::vector<int>& of) {
  std::vector<int> out(of.size());
  for (size_t i = 0; i < of.size(); ++i) out[of[i]] = static_cast<int>(i);
  return out;
}

// Faces as Blender-style loops in new vertex numbers, each from its smallest rotation, in canonical_loops' order,
// with the old face and corner of each.
struct Loops {
  std::vector<int> sizes, index;
  std::vector<int> face_of, corner_of;
};

// The rotation of loop[0..n) that is smallest as a sequence: one of those that start at its smallest vertex
// (the only one unless the loop passes that vertex twice).
int smallest_rotation(const int* loop, int n) {
  auto before = [&](int r, int s) {
    for (int i = 0; i < n; ++i)
      if (loop[(r + i) % n] != loop[(s + i) % n]) return loop[(r + i) % n] < loop[(s + i) % n];
    return false;
  };
  int best = 0;
  for (int r = 1; r < n; ++r)
    if (loop[r] <= loop[best] && before(r, best)) best = r;
  return best;
}

// Faces ordered by key(f) (the family's dims), then by their loops.
template <class Key>
Loops canonical_loops(const std::vector<int>& sizes, const std::vector<int>& index, const std::vector<int>& new_of,
                      Key key) {
  const size_t faces = sizes.size();
  std::vector<int> first(faces + 1, 0), start(faces), renamed(index.size());
  for (size_t f = 0; f < faces; ++f) first[f + 1] = first[f] + sizes[f];
  for (size_t k = 0; k < index.size(); ++k) renamed[k] = new_of[index[k]];
  for (size_t f = 0; f < faces; ++f) start[f] = smallest_rotation(renamed.data() + first[f], sizes[f]);
  auto corner = [&](int f, int i) { return first[f] + (start[f] + i) % sizes[f]; };
  auto before = [&](int f, int g) {
    if (key(f) != key(g)) return key(f) < key(g);
    for (int i = 0; i < std::min(sizes[f], sizes[g]); ++i)
      if (const int p = renamed[corner(f, i)], q = renamed[corner(g, i)]; p != q) return p < q;
    return sizes[f] < sizes[g];
  };
  Loops out;
  out.face_of = sorted_ids(faces, before);
  for (const int f : out.face_of) {
    out.sizes.push_back(sizes[f]);
    for (int i = 0; i < sizes[f]; ++i) out.corner_of.push_back(corner(f, i));
  }
  for (const int k : out.corner_of) out.index.push_back(renamed[k]);
  return out;
}

// The shape's loops in canonical order, and the new number of each of its vertices.
ShapeLoops canonical_shape(const Polyhedron& p, std::vector<int>& new_of) {
  const ShapeLoops given = loops_of(p);
  const std::vector<glm::dvec3>& at = given.points;
  const std::vector<int> old_of = sorted_ids(at.size(), [&](int u, int v) { return less(at[u], at[v]); });
  new_of = inverse(old_of);
  Loops loops = canonical_loops(given.sizes, given.index, new_of, [](int) { return 0; });
  ShapeLoops out{{}, std::move(loops.sizes), std::move(loops.index)};
  out.points.reserve(at.size());
  for (const int v : old_of) out.points.push_back(at[v]);
  return out;
}

}  // namespace

CanonicalInput canonical_input(const Polyhedron& a, const Polyhedron& b, const Combination& family) {
  CanonicalInput in;
  std::vector<int> new_a, new_b;  // the caller's vertex of A, B -> its canonical number
  in.a = canonical_shape(a, new_a), in.b = canonical_shape(b, new_b);
  const Combination& c = family;
  const int m = c.num_vertices();
  auto source = [&](int v, int s) {  // v's vertex of shape s in its canonical number (as it is when out of range)
    const int id = c.sources[2 * v + s];
    const std::vector<int>& new_of = s ? new_b : new_a;
    return id >= 0 && id < static_cast<int>(new_of.size()) ? new_of[id] : id;
  };
  auto vertex_before = [&](int u, int v) {
    for (int s = 0; s < 2; ++s) {
      const glm::dvec3 &p = c.controls[s * m + u], &q = c.controls[s * m + v];
      if (less(p, q) || less(q, p)) return less(p, q);
    }
    return std::pair(source(u, 0), source(u, 1)) < std::pair(source(v, 0), source(v, 1));
  };
  in.vertex_of = sorted_ids(m, vertex_before);
  // Faces by their dims first: in an order of faces in which flat stacks (a cube's faces ⊕ the other shape's
  // vertices) are cut as cheaply as in the general method's (torus 24×12 ⊕ cube: by loops alone took 12% longer).
  auto dims = [&](int f) { return std::pair(c.face_dims[2 * f], c.face_dims[2 * f + 1]); };
  Loops loops = canonical_loops(c.face_sizes, c.face_indices, inverse(in.vertex_of), dims);
  Combination& out = in.family;
  out.k = c.k, out.exact = c.exact;
  out.controls.resize(c.controls.size());
  for (int s = 0; s < 2; ++s)
    for (int i = 0; i < m; ++i) out.controls[s * m + i] = c.controls[s * m + in.vertex_of[i]];
  for (const int v : in.vertex_of) out.sources.push_back(source(v, 0)), out.sources.push_back(source(v, 1));
  const size_t faces = c.face_sizes.size();
  for (const int f : loops.face_of) {
    out.face_dims.push_back(c.face_dims[2 * f]), out.face_dims.push_back(c.face_dims[2 * f + 1]);
    if (c.face_normals.size() == faces) out.face_normals.push_back(c.face_normals[f]);
  }
  // face_features are left out (as general_family_boundary's arrays leave them): they name features of the
  // caller's A and B, and the solid does not read them.
  out.face_sizes = std::move(loops.sizes), out.face_indices = std::move(loops.index);
  in.face_of = std::move(loops.face_of), in.corner_of = std::move(loops.corner_of);
  return in;
}

void to_caller(const CanonicalInput& in, Boundary& out) {
  auto back = [](std::vector<int>& ids, const std::vector<int>& of) {
    for (int& i : ids)
      if (i >= 0 && i < static_cast<int>(of.size())) i = of[i];
  };
  back(out.face_origins, in.face_of), back(out.corner_origins, in.corner_of), back(out.vertex_origins, in.vertex_of);
}

}  // namespace pip::detail
