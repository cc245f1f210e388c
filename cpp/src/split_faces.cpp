#include "split_faces.hpp"

#include <cmath>
#include <cstdint>
#include <unordered_map>

#include <glm/geometric.hpp>

namespace pip::detail {
namespace {

bool has_split_faces(const std::vector<int>& face_sizes, const std::vector<int>& face_indices,
                     const std::vector<glm::dvec3>& face_normals) {
  std::unordered_map<std::uint64_t, int> face_of;  // directed edge -> face
  face_of.reserve(face_indices.size());
  const double chord = 2 * std::sin(kSplitFaceAngle / 2);
  for (int pass = 0; pass < 2; ++pass) {
    size_t at = 0;
    for (size_t f = 0; f < face_sizes.size(); ++f) {
      const int n = face_sizes[f];
      for (int k = 0; k < n; ++k) {
        const std::uint64_t u = face_indices[at + k], v = face_indices[at + (k + 1) % n];
        if (pass == 0) {
          face_of[u << 32 | v] = static_cast<int>(f);
        } else if (u < v) {
          const int g = face_of.at(v << 32 | u);
          if (glm::distance(face_normals[f], face_normals[g]) <= chord) return true;
        }
      }
      at += n;
    }
  }
  return false;
}

}  // namespace

std::optional<Polyhedron> merge_split_faces(const std::vector<glm::dvec3>& points, const std::vector<int>& face_sizes,
                                            const std::vector<int>& face_indices,
                                            const std::vector<glm::dvec3>& face_normals) {
  if (!has_split_faces(face_sizes, face_indices, face_normals)) return std::nullopt;
  std::vector<double> xyz;
  xyz.reserve(3 * points.size());
  for (const auto& q : points) xyz.insert(xyz.end(), {q.x, q.y, q.z});
  // No welding (close vertices are distinct pairs), no splitting and no hull (docs/design.md, Numbers): every
  // face and vertex keeps one preimage.
  return Polyhedron(xyz, face_sizes, face_indices, PolyhedronOptions{kSplitFaceAngle, 0.0, false, false});
}

}  // namespace pip::detail
