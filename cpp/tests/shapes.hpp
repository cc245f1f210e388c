// Small convex test shapes as raw arrays (vertices row-major, polygons counter-clockwise from outside).
#pragma once

#include <cmath>
#include <vector>

#include <glm/glm.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include "pip/polyhedron.hpp"

namespace pip::test {

struct Shape {
  std::vector<double> xyz;
  std::vector<int> sizes, indices;

  void add_face(std::initializer_list<int> loop) {
    sizes.push_back(static_cast<int>(loop.size()));
    indices.insert(indices.end(), loop);
  }
  void add_face(const std::vector<int>& loop) {
    sizes.push_back(static_cast<int>(loop.size()));
    indices.insert(indices.end(), loop.begin(), loop.end());
  }
  int add_vertex(glm::dvec3 p) {
    xyz.insert(xyz.end(), {p.x, p.y, p.z});
    return static_cast<int>(xyz.size() / 3 - 1);
  }
  Polyhedron build(PolyhedronOptions o = {}) const { return Polyhedron(xyz, sizes, indices, o); }
};

inline Shape box(glm::dvec3 lo = glm::dvec3(-1), glm::dvec3 hi = glm::dvec3(1)) {
  Shape s;
  for (int i = 0; i < 8; ++i) s.add_vertex({i & 1 ? hi.x : lo.x, i & 2 ? hi.y : lo.y, i & 4 ? hi.z : lo.z});
  s.add_face({0, 2, 3, 1});  // z = lo
  s.add_face({4, 5, 7, 6});  // z = hi
  s.add_face({0, 1, 5, 4});  // y = lo
  s.add_face({2, 6, 7, 3});  // y = hi
  s.add_face({0, 4, 6, 2});  // x = lo
  s.add_face({1, 3, 7, 5});  // x = hi
  return s;
}

/// An L-shaped prism of volume 3: the union of the boxes [0,2]×[0,1]×[0,1] and [0,1]×[1,2]×[0,1], as one
/// closed surface whose caps are non-convex hexagons.
inline Shape l_prism() {
  Shape l;
  const double xs[6][2] = {{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}};
  for (int z = 0; z < 2; ++z)
    for (auto& p : xs) l.add_vertex({p[0], p[1], double(z)});
  l.add_face({5, 4, 3, 2, 1, 0}), l.add_face({6, 7, 8, 9, 10, 11});
  for (int i = 0; i < 6; ++i) l.add_face({i, (i + 1) % 6, (i + 1) % 6 + 6, i + 6});
  return l;
}

/// Every polygon split into a triangle fan.
inline Shape triangulated(const Shape& in) {
  Shape s;
  s.xyz = in.xyz;
  size_t at = 0;
  for (int n : in.sizes) {
    for (int k = 1; k + 1 < n; ++k) s.add_face({in.indices[at], in.indices[at + k], in.indices[at + k + 1]});
    at += n;
  }
  return s;
}

/// Rotated by `angle` about `axis`, then rounded to float32 as Blender stores coordinates.
inline Shape rotated(Shape s, double angle, glm::dvec3 axis, bool float32 = true) {
  const glm::dmat4 r = glm::rotate(glm::dmat4(1.0), angle, glm::normalize(axis));
  for (size_t i = 0; i < s.xyz.size(); i += 3) {
    glm::dvec4 p = r * glm::dvec4(s.xyz[i], s.xyz[i + 1], s.xyz[i + 2], 1.0);
    for (int k = 0; k < 3; ++k) s.xyz[i + k] = float32 ? static_cast<double>(static_cast<float>(p[k])) : p[k];
  }
  return s;
}

inline Shape translated(Shape s, glm::dvec3 d) {
  for (size_t i = 0; i < s.xyz.size(); i += 3) s.xyz[i] += d.x, s.xyz[i + 1] += d.y, s.xyz[i + 2] += d.z;
  return s;
}

inline Shape scaled(Shape s, double k) {
  for (double& c : s.xyz) c *= k;
  return s;
}

/// Point reflection through the origin; the loops are reversed so that the faces stay outward.
inline Shape reflected(const Shape& in) {
  Shape s;
  s.xyz = in.xyz;
  for (double& c : s.xyz) c = -c;
  size_t at = 0;
  for (int n : in.sizes) {
    s.add_face(std::vector<int>(in.indices.rbegin() + (in.indices.size() - at - n), in.indices.rbegin() + (in.indices.size() - at)));
    at += n;
  }
  return s;
}

/// A prism over a regular n-gon (radius r, z from -h to h): a cylinder with polygon caps.
inline Shape cylinder(int n, double r = 1, double h = 1) {
  Shape s;
  for (int i = 0; i < n; ++i) {
    const double a = 2 * M_PI * i / n;
    s.add_vertex({r * std::cos(a), r * std::sin(a), -h});
    s.add_vertex({r * std::cos(a), r * std::sin(a), h});
  }
  std::vector<int> bottom, top;
  for (int i = 0; i < n; ++i) bottom.push_back(2 * (n - 1 - i)), top.push_back(2 * i + 1);
  s.add_face(bottom), s.add_face(top);
  for (int i = 0; i < n; ++i) {
    const int j = (i + 1) % n;
    s.add_face({2 * i, 2 * j, 2 * j + 1, 2 * i + 1});
  }
  return s;
}

/// A cone over a regular n-gon base at z = -h with apex at z = h.
inline Shape cone(int n, double r = 1, double h = 1) {
  Shape s;
  for (int i = 0; i < n; ++i) s.add_vertex({r * std::cos(2 * M_PI * i / n), r * std::sin(2 * M_PI * i / n), -h});
  const int apex = s.add_vertex({0, 0, h});
  std::vector<int> base;
  for (int i = 0; i < n; ++i) base.push_back(n - 1 - i);
  s.add_face(base);
  for (int i = 0; i < n; ++i) s.add_face({i, (i + 1) % n, apex});
  return s;
}

inline Shape octahedron(double r = 1) {
  Shape s;
  s.add_vertex({r, 0, 0}), s.add_vertex({-r, 0, 0}), s.add_vertex({0, r, 0});
  s.add_vertex({0, -r, 0}), s.add_vertex({0, 0, r}), s.add_vertex({0, 0, -r});
  s.add_face({0, 2, 4}), s.add_face({2, 1, 4}), s.add_face({1, 3, 4}), s.add_face({3, 0, 4});
  s.add_face({2, 0, 5}), s.add_face({1, 2, 5}), s.add_face({3, 1, 5}), s.add_face({0, 3, 5});
  return s;
}

inline Shape tetrahedron(double k = 1) {
  Shape s;
  s.add_vertex({k, k, k}), s.add_vertex({k, -k, -k}), s.add_vertex({-k, k, -k}), s.add_vertex({-k, -k, k});
  s.add_face({0, 1, 2}), s.add_face({0, 3, 1}), s.add_face({0, 2, 3}), s.add_face({1, 3, 2});
  return s;
}

/// UV sphere: `segments` around, `rings` from pole to pole; quads and pole triangles.
inline Shape uv_sphere(int segments, int rings, double r = 1) {
  Shape s;
  const int south = s.add_vertex({0, 0, -r});
  for (int j = 1; j < rings; ++j)
    for (int i = 0; i < segments; ++i) {
      const double th = M_PI * j / rings - M_PI / 2, ph = 2 * M_PI * i / segments;
      s.add_vertex({r * std::cos(th) * std::cos(ph), r * std::cos(th) * std::sin(ph), r * std::sin(th)});
    }
  const int north = s.add_vertex({0, 0, r});
  auto at = [&](int j, int i) { return 1 + (j - 1) * segments + (i % segments); };
  for (int i = 0; i < segments; ++i) s.add_face({south, at(1, i + 1), at(1, i)});
  for (int j = 1; j + 1 < rings; ++j)
    for (int i = 0; i < segments; ++i) s.add_face({at(j, i), at(j, i + 1), at(j + 1, i + 1), at(j + 1, i)});
  for (int i = 0; i < segments; ++i) s.add_face({at(rings - 1, i), at(rings - 1, i + 1), north});
  return s;
}

/// Icosphere with `k` subdivisions (20·4^k triangles), vertices on the unit sphere.
Shape icosphere(int k, double r = 1);

}  // namespace pip::test
