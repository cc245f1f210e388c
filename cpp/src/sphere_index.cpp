// The grid over the sphere of directions (see sphere_index.hpp).
#include "sphere_index.hpp"

#include <algorithm>

#include <glm/geometric.hpp>

namespace pip::detail {

double cell_size(const GaussMap& m, const Features& f) {
  std::vector<double> chords;
  for (int e = 0; e < m.num_halfedges() / 2; ++e)
    if (f.convex_edge[e]) chords.push_back(glm::distance(m.unit[m.face[2 * e]], m.unit[m.across(2 * e)]));
  if (chords.empty()) return 0.25;
  std::nth_element(chords.begin(), chords.begin() + chords.size() / 2, chords.end());
  return std::clamp(chords[chords.size() / 2], 1e-3, 0.5);
}

}  // namespace pip::detail
