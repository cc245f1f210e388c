// The grid over the sphere of directions (see sphere_index.hpp).
#include "sphere_index.hpp"

#include <algorithm>
#include <array>
#include <iterator>

#include <glm/geometric.hpp>

#include "grid.hpp"

namespace pip::detail {
namespace {

constexpr std::int64_t kKeyOffset = std::int64_t{1} << 20;  // cell indices in (-2^20, 2^20): 21 bits each

glm::dvec3 to_double(const ICross& c) {
  return {static_cast<double>(c.x), static_cast<double>(c.y), static_cast<double>(c.z)};
}

// Squared distance from the origin to the nearest and to the farthest point of [lo, hi] on one axis.
double near2(double lo, double hi) { return lo > 0 ? lo * lo : hi < 0 ? hi * hi : 0.0; }
double far2(double lo, double hi) { return std::max(lo * lo, hi * hi); }

}  // namespace

void CellLists::finish() {
  const std::size_t n = keys_.size();
  std::size_t cap = 2;
  int bits = 1;
  while (cap < 2 * n) cap <<= 1, ++bits;
  mask_ = cap - 1, shift_ = 64 - bits;
  slot_key_.assign(cap, kEmpty);
  slot_cell_.assign(cap, 0);
  std::vector<int> cell_of(n), count;
  for (std::size_t i = 0; i < n; ++i) {
    std::size_t s = slot(keys_[i]);
    while (slot_key_[s] != kEmpty && slot_key_[s] != keys_[i]) s = (s + 1) & mask_;
    if (slot_key_[s] == kEmpty) slot_key_[s] = keys_[i], slot_cell_[s] = static_cast<int>(count.size()), count.push_back(0);
    cell_of[i] = slot_cell_[s];
    ++count[cell_of[i]];
  }
  start_.assign(count.size() + 1, 0);
  for (std::size_t c = 0; c < count.size(); ++c) start_[c + 1] = start_[c] + count[c];
  std::vector<int> pos(start_.begin(), start_.end() - 1), lists(n);
  for (std::size_t i = 0; i < n; ++i) lists[pos[cell_of[i]]++] = ids_[i];  // in add order: ascending per cell
  ids_ = std::move(lists);
  keys_.clear(), keys_.shrink_to_fit();
}

SphereIndex::SphereIndex(const GaussMap& m, const Features& f, double cell) : cell_(cell) {
  std::vector<std::uint64_t> keys;
  for (int v = 0; v < m.num_vertices(); ++v)
    if (f.convex_corner[v]) insert_cone(m, f, v, keys);  // without convex corners in_open_cone never passes
  for (int e = 0; e < m.num_halfedges() / 2; ++e) {
    if (!f.convex_edge[e]) continue;  // on_open_arc passes only convex edges
    keys.clear();
    arc_cells(m.normal[m.face[2 * e]], m.normal[m.across(2 * e)], keys);
    for (std::uint64_t k : keys) arcs_.add(k, e);
  }
  for (int g = 0; g < m.num_faces(); ++g) {
    const glm::dvec3 x = unit_of(m.normal[g]);
    keys.clear();
    box_cells(x - kMargin, x + kMargin, keys);
    for (std::uint64_t k : keys) points_.add(k, g);  // distinct: box_cells visits each cell once
  }
  cones_.finish(), arcs_.finish(), points_.finish();
}

std::uint64_t SphereIndex::key(std::int64_t x, std::int64_t y, std::int64_t z) const {
  auto part = [](std::int64_t i) {
    return static_cast<std::uint64_t>(std::clamp<std::int64_t>(i, 1 - kKeyOffset, kKeyOffset - 1) + kKeyOffset);
  };
  return part(x) << 42 | part(y) << 21 | part(z);
}

std::uint64_t SphereIndex::key_of(const glm::dvec3& x) const {
  return key(cell_index(x.x, cell_), cell_index(x.y, cell_), cell_index(x.z, cell_));
}

// The cell (i, j, k) holds the points whose coordinates round down to it, all within kMargin of the box
// [i·cell, (i+1)·cell] × ...; a cell is kept if that widened box meets the shell of radii 1 ± kMargin
// (every query is a unit vector to ~1e-16).
void SphereIndex::box_cells(const glm::dvec3& lo, const glm::dvec3& hi, std::vector<std::uint64_t>& keys) const {
  const std::int64_t x0 = cell_index(lo.x, cell_), x1 = cell_index(hi.x, cell_);
  const std::int64_t y0 = cell_index(lo.y, cell_), y1 = cell_index(hi.y, cell_);
  const std::int64_t z0 = cell_index(lo.z, cell_), z1 = cell_index(hi.z, cell_);
  const double inner = (1 - kMargin) * (1 - kMargin), outer = (1 + kMargin) * (1 + kMargin);
  for (auto x = x0; x <= x1; ++x) {
    const double ax = x * cell_ - kMargin, bx = (x + 1) * cell_ + kMargin;
    for (auto y = y0; y <= y1; ++y) {
      const double ay = y * cell_ - kMargin, by = (y + 1) * cell_ + kMargin;
      for (auto z = z0; z <= z1; ++z) {
        const double az = z * cell_ - kMargin, bz = (z + 1) * cell_ + kMargin;
        if (near2(ax, bx) + near2(ay, by) + near2(az, bz) > outer) continue;
        if (far2(ax, bx) + far2(ay, by) + far2(az, bz) < inner) continue;
        keys.push_back(key(x, y, z));
      }
    }
  }
}

// The great circle through p and q has the normal g = p × q (exact, then rounded: ~1e-16), and the arc runs
// from p̂ along s = g × p̂ through the angle θ = atan2(s·q̂, p̂·q̂) < π: every computed point is within ~1e-15
// of the exact arc. Samples x_0 = p̂, ..., x_k at steps h = θ/k <= cell: the arc between x_i and x_{i+1}
// lies within the sagitta 1 - cos(h/2) <= h²/8 of their chord, so in their bounding box widened by
// h²/8 + kMargin on every side.
void SphereIndex::arc_cells(const IVec3& p, const IVec3& q, std::vector<std::uint64_t>& keys) const {
  const std::size_t first = keys.size();
  const glm::dvec3 ph = unit_of(p), qh = unit_of(q);
  const glm::dvec3 g = glm::normalize(to_double(cross(p, q)));
  const glm::dvec3 s = glm::cross(g, ph);
  const double theta = std::atan2(glm::dot(s, qh), glm::dot(ph, qh));
  const int k = std::max(1, static_cast<int>(std::ceil(theta / cell_)));
  const double h = theta / k, pad = h * h / 8 + kMargin;
  glm::dvec3 prev = ph;
  for (int i = 1; i <= k; ++i) {
    const double a = theta * i / k;
    const glm::dvec3 x = i == k ? qh : std::cos(a) * ph + std::sin(a) * s;
    box_cells(glm::min(prev, x) - pad, glm::max(prev, x) + pad, keys);
    prev = x;
  }
  std::sort(keys.begin() + first, keys.end());
  keys.erase(std::unique(keys.begin() + first, keys.end()), keys.end());
}

// The cells of box_cells that also meet the ball of radius reach + kMargin around c: every point of the cap
// (a point of the sphere within chord reach of c) is in one of them.
void SphereIndex::cap_cells(const glm::dvec3& c, double reach, std::vector<std::uint64_t>& keys) const {
  const std::size_t first = keys.size();
  box_cells(c - reach, c + reach, keys);
  const double r2 = (reach + kMargin) * (reach + kMargin);
  auto away = [&](double lo, double hi, double t) { const double d = t < lo ? lo - t : t > hi ? t - hi : 0.0; return d * d; };
  keys.erase(std::remove_if(keys.begin() + first, keys.end(), [&](std::uint64_t k) {
               const auto index = [&](int sh) { return static_cast<std::int64_t>((k >> sh) & ((1u << 21) - 1)) - kKeyOffset; };
               const std::int64_t x = index(42), y = index(21), z = index(0);
               return away(x * cell_, (x + 1) * cell_, c.x) + away(y * cell_, (y + 1) * cell_, c.y) +
                          away(z * cell_, (z + 1) * cell_, c.z) > r2;
             }), keys.end());
  std::sort(keys.begin() + first, keys.end());
}

void SphereIndex::insert_cone(const GaussMap& m, const Features& f, int v, std::vector<std::uint64_t>& keys) {
  const int h0 = m.vertex_out[v];
  std::vector<glm::dvec3> rays;  // unit vectors whose spherical convex hull holds every n in_open_cone passes
  if (f.convex_vertex[v]) {
    // The open cone in_open_cone tests is the interior of the convex spherical polygon of the corner
    // normals (a locally convex vertex: convex edges and corners, normals winding once).
    for (int h = h0;;) {
      rays.push_back(unit_of(m.normal[m.face[h]]));
      if ((h = m.rotate(h)) == h0) break;
    }
  } else {
    // in_open_cone passes only n with n·d <= 0 for every edge direction d at v: n in the polar cone P.
    std::vector<IVec3> d;
    for (int h = h0;;) {
      d.push_back(m.dir[h]);
      if ((h = m.rotate(h)) == h0) break;
    }
    if (d.size() > 32) return big_cones_.push_back(v);  // O(degree³) below: not worth it
    // Directions below 2^27: cross products below 2^55 (exact in 64 bits), their dots with d below 2^83.
    auto dot = [](const IVec3& a, const IVec3& b) {
      return static_cast<i128>(a.x) * b.x + static_cast<i128>(a.y) * b.y + static_cast<i128>(a.z) * b.z;
    };
    bool spans = false;  // rank 3: P is pointed
    std::vector<IVec3> extreme;
    for (std::size_t i = 0; i < d.size(); ++i)
      for (std::size_t j = i + 1; j < d.size(); ++j) {
        const IVec3 c{d[i].y * d[j].z - d[i].z * d[j].y, d[i].z * d[j].x - d[i].x * d[j].z,
                      d[i].x * d[j].y - d[i].y * d[j].x};
        if (c.x == 0 && c.y == 0 && c.z == 0) continue;
        bool le = true, ge = true;  // c·d_k <= 0 for all k; >= 0 for all k (then -c is in P)
        for (const IVec3& e : d) {
          const i128 s = dot(c, e);
          le = le && s <= 0, ge = ge && s >= 0;
          spans = spans || s != 0;
        }
        if (le) extreme.push_back(c);
        if (ge) extreme.push_back(neg(c));
      }
    if (!spans) return big_cones_.push_back(v);  // edges in one plane: P holds a line, no cap bounds it
    if (extreme.empty()) return;                 // P = {0}: no n passes
    for (const IVec3& c : extreme) rays.push_back(unit_of(c));
  }
  glm::dvec3 centre(0.0);
  for (const glm::dvec3& r : rays) centre += r;
  if (!(glm::length(centre) > 1e-6)) return big_cones_.push_back(v);
  centre = glm::normalize(centre);
  double reach = 0;
  for (const glm::dvec3& r : rays) reach = std::max(reach, glm::distance(centre, r));
  reach += kMargin;  // rounding of the unit vectors and of the centre
  // The cap {x : |x - centre| <= reach} is convex (holds the hull of the rays) only below chord √2 (90°).
  if (reach > std::min(1.4, kMaxReachCells * cell_)) return big_cones_.push_back(v);
  keys.clear();
  cap_cells(centre, reach, keys);
  for (std::uint64_t k : keys) cones_.add(k, v);
}

void SphereIndex::vertices_near(const IVec3& n, std::vector<int>& out) const {
  const auto [first, last] = cones_.find(key_of(unit_of(n)));
  out.clear();
  if (big_cones_.empty()) out.assign(first, last);
  else std::merge(big_cones_.begin(), big_cones_.end(), first, last, std::back_inserter(out));
}

void SphereIndex::edges_near(const IVec3& n, std::vector<int>& out) const {
  const auto [first, last] = arcs_.find(key_of(unit_of(n)));
  out.assign(first, last);
}

void SphereIndex::faces_near(const IVec3& n, std::vector<int>& out) const {
  const auto [first, last] = points_.find(key_of(unit_of(n)));
  out.assign(first, last);
}

void SphereIndex::edges_along(const IVec3& p, const IVec3& q, std::vector<int>& out) const {
  scratch_.clear();
  arc_cells(p, q, scratch_);
  out.clear();
  int lists = 0;
  for (std::uint64_t k : scratch_) {
    const auto [first, last] = arcs_.find(k);
    if (first != last) out.insert(out.end(), first, last), ++lists;
  }
  if (lists > 1) {
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
  }
}

double cell_size(const GaussMap& m, const Features& f) {
  std::vector<double> chords;
  for (int e = 0; e < m.num_halfedges() / 2; ++e)
    if (f.convex_edge[e]) chords.push_back(glm::distance(m.unit[m.face[2 * e]], m.unit[m.across(2 * e)]));
  if (chords.empty()) return 0.25;
  std::nth_element(chords.begin(), chords.begin() + chords.size() / 2, chords.end());
  return std::clamp(chords[chords.size() / 2], 1e-3, 0.5);
}

}  // namespace pip::detail
