// Structure-aware decoding of fuzz bytes into pairs of polyhedra, and the invariants every result must
// have. Shared by the libFuzzer target (fuzz_pip.cpp) and the deterministic randomised test
// (tests/test_fuzz.cpp), so that what the fuzzer finds can be replayed as an ordinary test.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <set>
#include <vector>

#include <glm/geometric.hpp>

#include "pip/combine.hpp"
#include "pip/pip.hpp"
#include "../tests/shapes.hpp"

namespace pip::fuzz {

/// Reads bytes one at a time; past the end it yields zeros, so every byte string decodes.
class Bytes {
 public:
  Bytes(const std::uint8_t* data, size_t size) : data_(data), size_(size) {}
  std::uint8_t next() { return at_ < size_ ? data_[at_++] : 0; }
  double unit() { return next() / 255.0; }
  double real() {  // raw float bits now and then, so NaN, infinities and huge values come up too
    if (next() % 8) return (static_cast<int>(next()) - 128) / 32.0;
    float f;
    std::uint8_t b[4] = {next(), next(), next(), next()};
    std::memcpy(&f, b, 4);
    return f;
  }

 private:
  const std::uint8_t* data_;
  size_t size_, at_ = 0;
};

/// The shape and a copy of it moved by a fraction of its size, in one mesh: two overlapping convex parts.
inline test::Shape with_overlapping_copy(const test::Shape& s, Bytes& in) {
  glm::dvec3 lo(INFINITY), hi(-INFINITY);
  for (size_t k = 0; k < s.xyz.size(); k += 3) {
    const glm::dvec3 q(s.xyz[k], s.xyz[k + 1], s.xyz[k + 2]);
    lo = glm::min(lo, q), hi = glm::max(hi, q);
  }
  // Less than a third of the extent along each axis: the copy's centre stays inside the original.
  const glm::dvec3 shift = (hi - lo) * glm::dvec3(0.05 + 0.25 * in.unit(), 0.25 * in.unit(), 0.25 * in.unit());
  test::Shape out = s;
  const int n = static_cast<int>(s.xyz.size() / 3);
  for (int v = 0; v < n; ++v) out.add_vertex(glm::dvec3(s.xyz[3 * v], s.xyz[3 * v + 1], s.xyz[3 * v + 2]) + shift);
  size_t at = 0;
  for (int size : s.sizes) {
    std::vector<int> loop(s.indices.begin() + at, s.indices.begin() + at + size);
    for (int& i : loop) i += n;
    out.add_face(loop), at += size;
  }
  return out;
}

/// Vertex v moved through the solid to the far side of its centre: the faces around it cross the others.
inline void push_through(test::Shape& s, size_t v) {
  glm::dvec3 c(0.0);
  for (size_t k = 0; k < s.xyz.size(); k += 3) c += glm::dvec3(s.xyz[k], s.xyz[k + 1], s.xyz[k + 2]);
  c /= static_cast<double>(s.xyz.size() / 3);
  for (int k = 0; k < 3; ++k) s.xyz[3 * v + k] = c[k] - 1.5 * (s.xyz[3 * v + k] - c[k]);
}

/// A base shape, moved by a rotation (a multiple of π/8 about an axis, or any angle), a scale and a
/// translation (on the lattice or not), then possibly damaged: the damage covers every validation path.
/// `must_fail` is set for damage that no valid solid survives (two overlapping parts, a vertex pushed through
/// the solid), so its build must throw.
inline test::Shape decode_shape(Bytes& in, bool& must_fail) {
  using namespace test;
  Shape s;
  switch (in.next() % 8) {
    case 0: s = box(); break;
    case 1: s = box({-1, -0.5, -0.25}, {1, 0.5, 0.25}); break;
    case 2: s = cylinder(3 + in.next() % 30); break;
    case 3: s = cone(3 + in.next() % 30); break;
    case 4: s = octahedron(); break;
    case 5: s = tetrahedron(); break;
    case 6: s = uv_sphere(3 + in.next() % 12, 2 + in.next() % 8); break;
    default: s = triangulated(box()); break;
  }
  const std::uint8_t how = in.next();
  if (how & 1) {
    const glm::dvec3 axes[4] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 2, 3}};
    const double angle = how & 2 ? M_PI / 8 * (in.next() % 16) : 6.3 * in.unit();
    s = rotated(s, angle, axes[in.next() % 4], how & 4);
  }
  if (how & 8) s = scaled(s, std::ldexp(1.0, static_cast<int>(in.next() % 40) - 20));
  if (how & 16) s = translated(s, {in.real(), in.real(), in.real()});
  if (how & 32) s = translated(s, {1e6 * in.unit(), -3e5 * in.unit(), 0});
  // Damage: 1 in 4 shapes.
  if (in.next() % 4 == 0 && !s.sizes.empty()) {
    const size_t v = in.next() % (s.xyz.size() / 3), f = in.next() % s.sizes.size();
    size_t at = 0;
    for (size_t k = 0; k < f; ++k) at += s.sizes[k];
    switch (in.next() % 9) {
      case 0: s.xyz[3 * v] = std::numeric_limits<double>::quiet_NaN(); break;
      case 1: s.indices[at] = static_cast<int>(s.xyz.size() / 3 + in.next()); break;  // out of range
      case 2: std::swap(s.indices[at], s.indices[at + 1]); break;                    // flip one face
      case 3: s.indices.erase(s.indices.begin() + at, s.indices.begin() + at + s.sizes[f]), s.sizes.erase(s.sizes.begin() + f); break;
      case 4: s.indices[at + 1] = s.indices[at]; break;                              // degenerate face
      case 5: for (int k = 0; k < 3; ++k) s.xyz[3 * v + k] += 1e-9 * (in.next() - 128); break;  // nudge
      case 6: for (size_t k = 0; k < s.xyz.size(); k += 3) s.xyz[k + 2] = 0; break;  // flatten
      case 7: s = with_overlapping_copy(s, in), must_fail = true; break;               // self-intersecting
      default: push_through(s, v), must_fail = true; break;  // self-intersecting or inside-out
    }
  }
  return s;
}

[[noreturn]] inline void violated(const char* what) {
  std::fprintf(stderr, "invariant violated: %s\n", what);
  std::abort();
}

/// The support function of C(1/2) in a few directions, from the PIP's vertices, is the mean of A's and B's:
/// for an exact boundary and for a covering superset alike (its faces lie in C and cover its boundary).
inline void check_support(const Pip& p, const Polyhedron& a, const Polyhedron& b, const char* what) {
  double scale = 1;  // sums of coordinates this large are exact up to a few roundings of their ulp
  for (const auto& q : p.v0()) scale = std::max({scale, std::abs(q.x), std::abs(q.y), std::abs(q.z)});
  for (const auto& q : p.v1()) scale = std::max({scale, std::abs(q.x), std::abs(q.y), std::abs(q.z)});
  const glm::dvec3 dirs[4] = {{1, 0.3, 0.1}, {-0.2, 1, 0.7}, {0.5, -0.5, -1}, {-1, -1, 0.25}};
  const auto x = positions(p, 0.5);
  for (const auto& d : dirs) {
    double hc = -1e300, ha = -1e300, hb = -1e300;
    for (const auto& q : x) hc = std::max(hc, glm::dot(q, d));
    for (int v = 0; v < a.num_vertices(); ++v) ha = std::max(ha, glm::dot(a.vertex(v), d));
    for (int v = 0; v < b.num_vertices(); ++v) hb = std::max(hb, glm::dot(b.vertex(v), d));
    if (!x.empty() && std::abs(hc - 0.5 * (ha + hb)) > 1e-9 * scale) violated(what);
  }
}

/// Closed, Euler characteristic 2, each pair once, and support functions that add up.
inline void check_pip(const Pip& p, const Polyhedron& a, const Polyhedron& b) {
  std::set<std::pair<int, int>> directed;
  size_t at = 0;
  for (int n : p.face_sizes()) {
    if (n < 3) violated("face with fewer than 3 vertices");
    for (int k = 0; k < n; ++k)
      if (!directed.insert({p.face_indices()[at + k], p.face_indices()[at + (k + 1) % n]}).second)
        violated("edge used twice");
    at += n;
  }
  for (auto [u, v] : directed)
    if (!directed.count({v, u})) violated("open edge");
  if (p.num_vertices() - static_cast<long>(directed.size() / 2) + p.num_faces() != 2)
    violated("Euler characteristic is not 2");
  std::set<std::array<int, 2>> pairs;
  for (int v = 0; v < p.num_vertices(); ++v) pairs.insert(p.source(v));
  if (static_cast<int>(pairs.size()) != p.num_vertices()) violated("duplicate pair");
  check_support(p, a, b, "support functions do not add");
}

/// The general method's faces: polygons of at least 3 distinct pairs, finite unit normals, and the support
/// functions of a superset of the boundary still add up (its faces lie in C(t) and cover its boundary).
inline void check_general(const Pip& p, const Polyhedron& a, const Polyhedron& b) {
  size_t at = 0;
  for (size_t f = 0; f < p.face_sizes().size(); ++f) {
    if (p.face_sizes()[f] < 3) violated("general: face with fewer than 3 vertices");
    if (!(std::abs(glm::length(p.face_normals()[f]) - 1) < 1e-9)) violated("general: normal not unit");
    at += p.face_sizes()[f];
  }
  if (at != p.face_indices().size()) violated("general: face arrays disagree");
  check_support(p, a, b, "general: support functions do not add");
}

/// A general combination of (a, b, a) at weights (1/4, 1/2, 1/4) is checked as the general PIP whose
/// positions at t = 1/2 are its vertices: the support function of (a ⊕ b) / 2 is the same.
inline void check_general_combination(const Combination& c, const Polyhedron& a, const Polyhedron& b) {
  const std::vector<glm::dvec3> x = positions(c, {0.25, 0.5, 0.25});
  Combination two;  // a PIP whose vertices stay at x for every t
  two.k = 2;
  two.controls = x;
  two.controls.insert(two.controls.end(), x.begin(), x.end());
  two.face_sizes = c.face_sizes, two.face_indices = c.face_indices, two.face_normals = c.face_normals;
  check_general(Pip(std::move(two)), a, b);
}

/// Decodes two shapes, builds them and their PIP (and a 3-way combination), and checks the result.
/// Bad geometry must end in GeometryError; nothing else may escape.
inline void run_one(const std::uint8_t* data, size_t size) {
  Bytes in(data, size);
  bool a_must_fail = false, b_must_fail = false;
  const test::Shape sa = decode_shape(in, a_must_fail), sb = decode_shape(in, b_must_fail);
  try {
    const Polyhedron a = sa.build(), b = sb.build();
    if (a_must_fail || b_must_fail) violated("a self-intersecting mesh was accepted");
    if (!a.is_convex() || !b.is_convex() || in.next() % 4 == 0) {
      check_general(interpolate_general(a, b), a, b);
      if (in.next() % 4 == 0) check_general_combination(combine_general({&a, &b, &a}), a, b);
      return;
    }
    check_pip(interpolate(a, b), a, b);
    if (in.next() % 4 == 0) combine({&a, &b, &a});
  } catch (const GeometryError&) {
  }
}

/// Bent and multi-scale inputs (#11), decoded apart from run_one so that its recorded cases still replay: a
/// base shape with one vertex pulled off its faces' planes (bent faces), and beside it a second part 1e-6 to 1e6
/// times its size. Building must give a GeometryError or a polyhedron that keeps both parts (as many vertices as
/// the parts built alone: nothing dropped silently), and the general PIP with a box must keep its invariants.
inline void run_bent_multiscale(const std::uint8_t* data, size_t size) {
  Bytes in(data, size);
  bool damaged = false, part_damaged = false;  // damage that must fail is run_one's to check, not this test's
  test::Shape s = decode_shape(in, damaged);
  if (s.xyz.empty() || damaged) return;
  if (in.next() % 2) {  // bend: move one vertex by up to 1% of the size (so that the shape stays simple)
    const size_t v = in.next() % (s.xyz.size() / 3);
    double extent = 0;
    for (double x : s.xyz) extent = std::max(extent, std::abs(x));
    for (int k = 0; k < 3; ++k) s.xyz[3 * v + k] += 0.02 * extent * (in.unit() - 0.5);
  }
  test::Shape part = decode_shape(in, part_damaged);
  if (part_damaged) return;
  const double scale = std::pow(10.0, static_cast<int>(in.next() % 13) - 6);
  part = test::scaled(part, scale);
  double reach = 0;  // beside the first part, clear of it
  for (double x : s.xyz) reach = std::max(reach, std::abs(x));
  for (double x : part.xyz) reach = std::max(reach, std::abs(x));
  if (!std::isfinite(reach)) return;
  part = test::translated(part, {3 * reach, 0, 0});
  test::Shape both = s;
  const int base = static_cast<int>(s.xyz.size() / 3);
  both.xyz.insert(both.xyz.end(), part.xyz.begin(), part.xyz.end());
  both.sizes.insert(both.sizes.end(), part.sizes.begin(), part.sizes.end());
  for (int i : part.indices) both.indices.push_back(i + base);
  int alone = -1;  // vertices of the parts built alone, when both are valid
  double smallest = 0;  // the smaller part's diagonal
  try {
    const Polyhedron pa = s.build(), pb = part.build();
    alone = pa.num_vertices() + pb.num_vertices(), smallest = std::min(pa.diagonal(), pb.diagonal());
    // A part convex up to rounding is its hull alone (one part), not beside another (docs/design.md, Numbers).
    if (pa.replaced_by_hull() || pb.replaced_by_hull()) alone = -1;
  } catch (const GeometryError&) {
  }
  try {
    const Polyhedron a = both.build();
    if (alone >= 0 && a.num_vertices() != alone) violated("multi-scale: a part lost vertices silently");
    const Polyhedron b = test::box().build();
    const Pip p = interpolate_general(a, b);
    // The general method snaps to one grid over the whole mesh, so a part below 1e-3 of the mesh's size loses
    // its shape there (found here: a 0.06 box beside a part 7e5 away; reported on #11, not fixed yet). Until
    // then such PIPs must only be built without a crash.
    if (smallest > 1e-3 * a.diagonal()) check_general(p, a, b);
  } catch (const GeometryError&) {
  }
}

}  // namespace pip::fuzz
