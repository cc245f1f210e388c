#include "pip/measures.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>
#include <unordered_map>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include "mesh.hpp"

namespace pip {
namespace {

glm::dvec3 point(const LoopMesh& m, int v) {
  return {m.vertices[3 * v], m.vertices[3 * v + 1], m.vertices[3 * v + 2]};
}

glm::dvec3 vertex_mean(const LoopMesh& m) {
  glm::dvec3 sum(0.0);
  for (int v = 0; v < m.num_vertices(); ++v) sum += point(m, v);
  return m.num_vertices() > 0 ? sum / static_cast<double>(m.num_vertices()) : sum;
}

// Accumulators of Σ det, Σ det·s and Σ det·(Σ vᵢvᵢᵀ + s sᵀ) over fan tetrahedra (s = Σ vᵢ).
struct Integrals {
  double det = 0.0;
  glm::dvec3 first{0.0};
  std::array<double, 9> second{};

  void add(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c) {
    const double d = glm::dot(a, glm::cross(b, c));
    const glm::dvec3 s = a + b + c;
    det += d;
    first += d * s;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        second[3 * i + j] += d * (a[i] * a[j] + b[i] * b[j] + c[i] * c[j] + s[i] * s[j]);
  }
};

int find(std::vector<int>& parent, int v) {
  while (parent[v] != v) v = parent[v] = parent[parent[v]];
  return v;
}

// Newell normal of every polygon, unit length (zero for a degenerate polygon).
std::vector<glm::dvec3> unit_normals(const LoopMesh& m) {
  std::vector<glm::dvec3> normals(m.face_sizes.size(), glm::dvec3(0.0));
  size_t start = 0;
  for (size_t f = 0; f < m.face_sizes.size(); ++f) {
    const int n = m.face_sizes[f];
    glm::dvec3 sum(0.0);
    for (int i = 0; i < n; ++i)
      sum += glm::cross(point(m, m.face_indices[start + i]), point(m, m.face_indices[start + (i + 1) % n]));
    const double length = glm::length(sum);
    if (length > 0.0) normals[f] = sum / length;
    start += static_cast<size_t>(n);
  }
  return normals;
}

}  // namespace

void check_loops(const LoopMesh& m) {
  if (m.vertices.size() % 3 != 0) throw std::invalid_argument("vertices must have shape (N, 3)");
  size_t loops = 0;
  for (size_t f = 0; f < m.face_sizes.size(); ++f) {
    if (m.face_sizes[f] < 0)
      throw std::invalid_argument("face_sizes[" + std::to_string(f) + "] is negative");
    loops += static_cast<size_t>(m.face_sizes[f]);
  }
  if (loops != m.face_indices.size())
    throw std::invalid_argument("face_sizes add up to " + std::to_string(loops) + " loops but face_indices has " +
                                std::to_string(m.face_indices.size()));
  for (size_t i = 0; i < m.face_indices.size(); ++i)
    if (m.face_indices[i] < 0 || m.face_indices[i] >= m.num_vertices())
      throw std::invalid_argument("face_indices[" + std::to_string(i) + "] = " + std::to_string(m.face_indices[i]) +
                                  " is out of range for " + std::to_string(m.num_vertices()) + " vertices");
}

Moments mesh_moments(const LoopMesh& m) {
  const glm::dvec3 origin = vertex_mean(m);
  Integrals sum;
  size_t start = 0;
  for (const int n : m.face_sizes) {
    const glm::dvec3 first = point(m, m.face_indices[start]) - origin;
    for (int i = 1; i + 1 < n; ++i)
      sum.add(first, point(m, m.face_indices[start + i]) - origin, point(m, m.face_indices[start + i + 1]) - origin);
    start += static_cast<size_t>(n);
  }
  Moments out;
  out.volume = sum.det / 6.0;
  if (std::abs(out.volume) < 1e-300) {
    out.volume = 0.0;
    for (int i = 0; i < 3; ++i) out.centroid[i] = origin[i];
    return out;
  }
  const glm::dvec3 centroid = sum.first / 24.0 / out.volume;
  for (int i = 0; i < 3; ++i) {
    out.centroid[i] = centroid[i] + origin[i];
    for (int j = 0; j < 3; ++j)
      out.covariance[3 * i + j] = sum.second[3 * i + j] / 120.0 / out.volume - centroid[i] * centroid[j];
  }
  return out;
}

Parts mesh_parts(const LoopMesh& m) {
  const int nv = m.num_vertices();
  std::vector<int> parent(static_cast<size_t>(nv));
  std::iota(parent.begin(), parent.end(), 0);
  size_t start = 0;
  for (const int n : m.face_sizes) {
    for (int i = 1; i < n; ++i) {
      const int a = find(parent, m.face_indices[start]), b = find(parent, m.face_indices[start + i]);
      if (a != b) parent[std::max(a, b)] = std::min(a, b);  // the root stays the lowest vertex
    }
    start += static_cast<size_t>(n);
  }
  Parts out;
  out.vertex_part.assign(static_cast<size_t>(nv), -1);
  std::vector<char> used(static_cast<size_t>(nv), 0);
  for (const int v : m.face_indices) used[v] = 1;
  std::vector<int> number(static_cast<size_t>(nv), -1);
  for (int v = 0; v < nv; ++v) {
    if (!used[v]) continue;
    const int root = find(parent, v);
    if (number[root] < 0) number[root] = out.count++;  // roots are met in order of their lowest vertex
    out.vertex_part[v] = number[root];
  }
  out.face_part.resize(m.face_sizes.size());
  start = 0;
  for (size_t f = 0; f < m.face_sizes.size(); ++f) {
    out.face_part[f] = m.face_sizes[f] > 0 ? out.vertex_part[m.face_indices[start]] : -1;
    start += static_cast<size_t>(m.face_sizes[f]);
  }
  return out;
}

double gauss_arc_length(const LoopMesh& m) {
  const std::vector<glm::dvec3> normals = unit_normals(m);
  const int nv = m.num_vertices();
  // outgoing loops of every vertex (CSR): target vertex and polygon
  std::vector<int> first(static_cast<size_t>(nv) + 1, 0);
  for (const int v : m.face_indices) ++first[v + 1];
  std::partial_sum(first.begin(), first.end(), first.begin());
  std::vector<int> fill(first.begin(), first.end() - 1), target(m.face_indices.size()), face(m.face_indices.size());
  size_t start = 0;
  for (size_t f = 0; f < m.face_sizes.size(); ++f) {
    const int n = m.face_sizes[f];
    for (int i = 0; i < n; ++i) {
      const int slot = fill[m.face_indices[start + i]]++;
      target[slot] = m.face_indices[start + (i + 1) % n];
      face[slot] = static_cast<int>(f);
    }
    start += static_cast<size_t>(n);
  }
  double total = 0.0;
  for (int u = 0; u < nv; ++u)
    for (int s = first[u]; s < first[u + 1]; ++s) {
      const int v = target[s];
      if (u >= v) continue;  // each undirected edge once, from its lower vertex
      for (int r = first[v]; r < first[v + 1]; ++r)
        if (target[r] == u) {
          total += std::acos(std::clamp(glm::dot(normals[face[s]], normals[face[r]]), -1.0, 1.0));
          break;
        }
    }
  return total;
}

namespace {

/// A polygon's loops read as a cycle from its lowest vertex (the first place it occurs), forward or backward,
/// without copying them.
struct Cycle {
  const int* loops;
  int n, lowest;
  bool forward;

  Cycle(const LoopMesh& m, int start, int size, bool ahead)
      : loops(m.face_indices.data() + start), n(size),
        lowest(static_cast<int>(std::min_element(loops, loops + size) - loops)), forward(ahead) {}
  int operator[](int j) const { return loops[((forward ? lowest + j : lowest - j) % n + n) % n]; }
  uint64_t hash() const {
    uint64_t h = static_cast<uint64_t>(n);
    for (int j = 0; j < n; ++j) h = (h ^ static_cast<uint32_t>((*this)[j])) * 0x100000001B3ULL;  // FNV-1a
    return h;
  }
  bool operator==(const Cycle& o) const {
    if (n != o.n) return false;
    for (int j = 0; j < n; ++j)
      if ((*this)[j] != o[j]) return false;
    return true;
  }
};

}  // namespace

std::vector<uint8_t> opposite_faces(const LoopMesh& m) {
  const int count = static_cast<int>(m.face_sizes.size());
  std::vector<int> starts(count);
  for (int f = 0, at = 0; f < count; at += m.face_sizes[f], ++f) starts[f] = at;
  std::unordered_multimap<uint64_t, int> by_hash;  // hash of the forward cycle → polygons, lowest first
  by_hash.reserve(count);
  for (int f = count - 1; f >= 0; --f)  // a multimap hands out equal keys newest first: insert from the top
    if (m.face_sizes[f] > 0) by_hash.emplace(Cycle(m, starts[f], m.face_sizes[f], true).hash(), f);
  std::vector<uint8_t> dropped(count, 0);
  std::vector<int> partners;
  for (int f = 0; f < count; ++f) {
    if (dropped[f] || m.face_sizes[f] == 0) continue;
    const Cycle back(m, starts[f], m.face_sizes[f], false);
    const auto range = by_hash.equal_range(back.hash());
    partners.clear();
    for (auto it = range.first; it != range.second; ++it) partners.push_back(it->second);
    std::sort(partners.begin(), partners.end());  // the lowest-numbered partner, whatever the table's order
    for (int g : partners)
      if (!dropped[g] && g != f && Cycle(m, starts[g], m.face_sizes[g], true) == back) {
        dropped[f] = dropped[g] = 1;
        break;
      }
  }
  return dropped;
}

std::vector<int> edge_faces(const Polyhedron& p) {
  const Mesh& mesh = p.mesh();
  std::vector<int> out;
  out.reserve(static_cast<size_t>(p.num_edges()));
  for (auto e : mesh.edges())
    out.push_back(std::min(mesh.face_handle(mesh.halfedge_handle(e, 0)).idx(),
                           mesh.face_handle(mesh.halfedge_handle(e, 1)).idx()));
  return out;
}

}  // namespace pip
