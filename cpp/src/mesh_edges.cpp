// The edges of a polygon mesh in the order the add-on writes them into a new Blender mesh (pip/measures.hpp):
// one counting sort by lower vertex, then each vertex's few higher neighbours sorted in place. The add-on did
// this in numpy with two radix sorts and a dozen temporaries (1.4-2.3 ms per 22,712 corners, #13).
#include <algorithm>
#include <stdexcept>
#include <string>
#include <utility>

#include "pip/measures.hpp"

namespace pip {

std::optional<MeshEdges> mesh_edges(const std::vector<int>& face_sizes, const std::vector<int>& face_indices,
                                    int vertex_count) {
  const size_t loops = face_indices.size();
  std::vector<int> low(loops), high(loops);
  size_t start = 0;
  for (size_t f = 0; f < face_sizes.size(); ++f) {
    const int size = face_sizes[f];
    if (size < 0 || start + static_cast<size_t>(size) > loops)
      throw std::invalid_argument("face_sizes[" + std::to_string(f) + "] = " + std::to_string(size) +
                                  " does not fit the " + std::to_string(loops) + " face_indices");
    for (int j = 0; j < size; ++j) {
      const int a = face_indices[start + j], b = face_indices[start + (j + 1) % size];
      if (a == b) return std::nullopt;  // a zero-length edge: Blender's own calc_edges decides then
      low[start + j] = std::min(a, b);
      high[start + j] = std::max(a, b);
    }
    start += static_cast<size_t>(size);
  }
  if (start != loops)
    throw std::invalid_argument("face_sizes add up to " + std::to_string(start) + " loops but face_indices has " +
                                std::to_string(loops));
  for (size_t i = 0; i < loops; ++i)
    if (face_indices[i] < 0 || face_indices[i] >= vertex_count)
      throw std::invalid_argument("face_indices[" + std::to_string(i) + "] = " + std::to_string(face_indices[i]) +
                                  " is out of range for " + std::to_string(vertex_count) + " vertices");
  // corners bucketed by their lower vertex (counting sort), each bucket then by the higher one
  std::vector<int> offsets(static_cast<size_t>(vertex_count) + 1, 0);
  for (size_t i = 0; i < loops; ++i) ++offsets[low[i] + 1];
  for (int v = 0; v < vertex_count; ++v) offsets[v + 1] += offsets[v];
  std::vector<std::pair<int, int>> bucket(loops);  // (higher vertex, corner)
  std::vector<int> fill(offsets.begin(), offsets.end() - 1);
  for (size_t i = 0; i < loops; ++i) bucket[fill[low[i]]++] = {high[i], static_cast<int>(i)};
  MeshEdges out;
  out.loop_edges.resize(loops);
  for (int v = 0; v < vertex_count; ++v) {
    const auto first = bucket.begin() + offsets[v], last = bucket.begin() + offsets[v + 1];
    std::sort(first, last);  // a vertex has a handful of neighbours
    for (auto it = first; it != last; ++it) {
      if (it == first || it->first != (it - 1)->first) {
        out.vertices.push_back(v);
        out.vertices.push_back(it->first);
      }
      out.loop_edges[it->second] = static_cast<int>(out.vertices.size() / 2) - 1;
    }
  }
  return out;
}

}  // namespace pip
