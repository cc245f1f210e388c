// Candidate features near a direction: the grid over the sphere of directions that lets the general PIP
// test only the features whose locally supporting sets pass near a face normal or an arc, and the
// exhaustive enumeration kept as its test oracle. Both give candidates sorted, so the faces come out in
// the same order whichever is used.
#pragma once

#include <cstdint>
#include <algorithm>
#include <cmath>
#include <unordered_map>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include "gauss_map.hpp"
#include "grid.hpp"
#include "local_support.hpp"

namespace pip::detail {

/// Every feature of the other side is a candidate: the brute-force enumeration, kept as the test oracle of
/// SphereIndex. O(V + E + F) per query.
class AllCandidates {
 public:
  explicit AllCandidates(const GaussMap& m) : m_(m) {}
  void vertices_near(const glm::dvec3&, std::vector<int>& out) const { all(m_.num_vertices(), out); }
  void edges_near(const glm::dvec3&, std::vector<int>& out) const { all(m_.num_halfedges() / 2, out); }
  void faces_near(const glm::dvec3&, std::vector<int>& out) const { all(m_.num_faces(), out); }
  void edges_along(const glm::dvec3&, const glm::dvec3&, std::vector<int>& out) const { all(m_.num_halfedges() / 2, out); }

 private:
  static void all(int n, std::vector<int>& out) {
    out.resize(n);
    for (int i = 0; i < n; ++i) out[i] = i;
  }
  const GaussMap& m_;
};

/// The locally supporting sets of one polyhedron's features hashed on a grid over the unit sphere, so
/// that a query only tests the features near a direction. A convex vertex's cone goes into every cell of
/// the box around its bounding cap (cones much larger than a cell, and the cones of vertices with a reflex
/// edge, go on a list tested always), an edge's arc
/// into the cells of points sampled along it every half cell, a face's point into its cell. A direction on
/// an arc is within a quarter cell of a sample, and two crossing arcs have samples within half a cell of
/// each other, so the (at most 8) cells within half a cell of a query hold every feature the exact test
/// could accept. Candidates
/// come out sorted, so the faces are made in the same order as by AllCandidates.
class SphereIndex {
 public:
  SphereIndex(const GaussMap& m, const Features& f, double cell) : cell_(cell) {
    for (int v = 0; v < m.num_vertices(); ++v)
      if (f.convex_vertex[v]) insert_cone(m, v);
      else if (f.convex_corner[v]) big_cones_.push_back(v);  // no cap bounds its cone cheaply: always tested
    for (int e = 0; e < m.num_halfedges() / 2; ++e)
      if (f.convex_edge[e]) for_samples(m.unit[m.face[2 * e]], m.unit[m.across(2 * e)], [&](const glm::dvec3& x) {
          auto& bucket = arcs_[cell_key(x, cell_, 0, 0, 0)];
          if (bucket.empty() || bucket.back() != e) bucket.push_back(e);
        });
    for (int g = 0; g < m.num_faces(); ++g) points_[cell_key(m.unit[g], cell_, 0, 0, 0)].push_back(g);
  }

  void vertices_near(const glm::dvec3& n, std::vector<int>& out) const {
    out = big_cones_;
    if (auto it = cones_.find(cell_key(n, cell_, 0, 0, 0)); it != cones_.end()) out.insert(out.end(), it->second.begin(), it->second.end());
    tidy(out);
  }
  void edges_near(const glm::dvec3& n, std::vector<int>& out) const { around(arcs_, n, out), tidy(out); }
  void faces_near(const glm::dvec3& n, std::vector<int>& out) const { around(points_, n, out), tidy(out); }
  void edges_along(const glm::dvec3& p, const glm::dvec3& q, std::vector<int>& out) const {
    out.clear();
    std::vector<int> here;
    std::uint64_t last = 0;
    bool first = true;
    for_samples(p, q, [&](const glm::dvec3& x) {
      const std::uint64_t key = cell_key(x, cell_, 0, 0, 0);
      if (!first && key == last) return;  // same cell, same neighbourhood
      first = false, last = key;
      around(arcs_, x, here);
      out.insert(out.end(), here.begin(), here.end());
    });
    tidy(out);
  }

 private:
  using Buckets = std::unordered_map<std::uint64_t, std::vector<int>>;

  // The cone of v lies in the cap around the mean of its corner normals that reaches the farthest corner.
  void insert_cone(const GaussMap& m, int v) {
    glm::dvec3 centre(0.0);
    const int h0 = m.vertex_out[v];
    for (int h = h0;;) {
      centre += m.unit[m.face[h]];
      if ((h = m.rotate(h)) == h0) break;
    }
    centre = glm::normalize(centre);
    double reach = 0;
    for (int h = h0;;) {
      reach = std::max(reach, glm::distance(centre, m.unit[m.face[h]]));
      if ((h = m.rotate(h)) == h0) break;
    }
    reach += 1e-9;  // rounding of the unit normals
    if (reach > 4 * cell_) return big_cones_.push_back(v);
    const auto lo = [&](double c) { return cell_index(c - reach, cell_); };
    const auto hi = [&](double c) { return cell_index(c + reach, cell_); };
    for (auto x = lo(centre.x); x <= hi(centre.x); ++x)
      for (auto y = lo(centre.y); y <= hi(centre.y); ++y)
        for (auto z = lo(centre.z); z <= hi(centre.z); ++z)
          cones_[cell_key(glm::dvec3((x + 0.5) * cell_, (y + 0.5) * cell_, (z + 0.5) * cell_), cell_, 0, 0, 0)].push_back(v);
  }

  // Points along the great arc p -> q (unit vectors, less than a half circle apart), half a cell apart.
  template <class Visit>
  void for_samples(const glm::dvec3& p, const glm::dvec3& q, Visit&& visit) const {
    const double angle = std::acos(std::clamp(glm::dot(p, q), -1.0, 1.0));
    const int steps = std::max(1, static_cast<int>(std::ceil(angle / (0.5 * cell_))));
    const glm::dvec3 side = glm::length(q - glm::dot(p, q) * p) > 0 ? glm::normalize(q - glm::dot(p, q) * p) : p;
    for (int i = 0; i <= steps; ++i) {
      const double a = angle * i / steps;
      visit(std::cos(a) * p + std::sin(a) * side);
    }
  }

  void around(const Buckets& b, const glm::dvec3& n, std::vector<int>& out) const {
    out.clear();
    for_box_cells(n, 0.5 * cell_ + 1e-9, cell_, [&](std::uint64_t key) {
      if (auto it = b.find(key); it != b.end()) out.insert(out.end(), it->second.begin(), it->second.end());
    });
  }

  static void tidy(std::vector<int>& v) {
    std::sort(v.begin(), v.end());
    v.erase(std::unique(v.begin(), v.end()), v.end());
  }

  double cell_;
  Buckets cones_, arcs_, points_;
  std::vector<int> big_cones_;
};

/// An index's cell: the median chord of its own convex edges' arcs, so that its arcs span a few cells
/// and its cones a few more; at least 1e-3 (shorter chords are rare and only cost samples).
double cell_size(const GaussMap& m, const Features& f);

}  // namespace pip::detail
