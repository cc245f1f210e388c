// The split of bent polygons into the triangles Blender draws them with (pip/measures.hpp), one pass over
// the loops: the add-on did it in numpy with a dozen temporary arrays per source (#13).
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include "pip/measures.hpp"
#include "polygon_plane.hpp"

namespace pip {
namespace {

glm::dvec3 point(const LoopMesh& m, int v) {
  return {m.vertices[3 * v], m.vertices[3 * v + 1], m.vertices[3 * v + 2]};
}

// Bent as core/solids.py's _bent has it: corners relative to the first, so a polygon far from the origin
// loses no digits; a degenerate polygon (zero normal) is never bent (pipcore refuses or merges it).
bool is_bent(const LoopMesh& m, int start, int size, double sin_tolerance) {
  if (size <= 3) return false;
  const glm::dvec3 first = point(m, m.face_indices[start]);
  const glm::dvec3 normal = detail::newell_sum(size, [&](int j) { return point(m, m.face_indices[start + j]); });
  const double length = glm::length(normal);
  if (!(length > 0.0)) return false;
  const glm::dvec3 unit = normal / length;
  double off = 0.0, extent = 0.0;
  for (int j = 0; j < size; ++j) {
    const glm::dvec3 r = point(m, m.face_indices[start + j]) - first;
    off = std::max(off, std::abs(glm::dot(r, unit)));
    extent = std::max(extent, glm::length(r));
  }
  return off > sin_tolerance * extent;
}

void check_triangles(const LoopMesh& m, const std::vector<int>& triangles, const std::vector<int>& polygons) {
  if (triangles.size() != 3 * polygons.size())
    throw std::invalid_argument("triangles must have 3 indices per entry of triangle_polygons");
  const int nv = m.num_vertices(), nf = static_cast<int>(m.face_sizes.size());
  for (int v : triangles)
    if (v < 0 || v >= nv) throw std::invalid_argument("a triangle's vertex index is out of range");
  for (int p : polygons)
    if (p < 0 || p >= nf) throw std::invalid_argument("a triangle's polygon index is out of range");
}

}  // namespace

BentSplit split_bent_polygons(const LoopMesh& m, const std::vector<int>& triangles,
                              const std::vector<int>& triangle_polygons, double angle) {
  check_triangles(m, triangles, triangle_polygons);
  const int nf = static_cast<int>(m.face_sizes.size()), nt = static_cast<int>(triangle_polygons.size());
  const double sin_tolerance = std::sin(std::max(angle, 1e-12));
  std::vector<int> starts(nf + 1, 0);
  for (int f = 0; f < nf; ++f) starts[f + 1] = starts[f] + m.face_sizes[f];
  std::vector<uint8_t> bent(nf, 0);
  BentSplit r;
  for (int f = 0; f < nf; ++f) {
    bent[f] = is_bent(m, starts[f], m.face_sizes[f], sin_tolerance);
    r.bent += bent[f];
  }
  if (r.bent == 0) return r;
  // each polygon's triangles in their order (a counting sort: the input is grouped, but need not be)
  std::vector<int> first(nf + 1, 0), order(nt);
  for (int t = 0; t < nt; ++t) ++first[triangle_polygons[t] + 1];
  for (int f = 0; f < nf; ++f) first[f + 1] += first[f];
  std::vector<int> fill(first.begin(), first.end() - 1);
  for (int t = 0; t < nt; ++t) order[fill[triangle_polygons[t]]++] = t;
  r.triangle_polygons.assign(nt, -1);
  for (int f = 0; f < nf; ++f) {
    if (!bent[f]) {
      for (int t = first[f]; t < first[f + 1]; ++t) r.triangle_polygons[order[t]] = static_cast<int>(r.owners.size());
      r.owners.push_back(f);
      r.face_sizes.push_back(m.face_sizes[f]);
      r.face_indices.insert(r.face_indices.end(), m.face_indices.begin() + starts[f],
                            m.face_indices.begin() + starts[f + 1]);
      continue;
    }
    for (int t = first[f]; t < first[f + 1]; ++t) {
      r.owners.push_back(f);
      r.face_sizes.push_back(3);
      r.face_indices.insert(r.face_indices.end(), triangles.begin() + 3 * order[t],
                            triangles.begin() + 3 * order[t] + 3);
    }
  }
  return r;
}

}  // namespace pip
