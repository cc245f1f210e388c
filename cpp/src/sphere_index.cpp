// The grid over the sphere of directions (see sphere_index.hpp).
#include "sphere_index.hpp"

#include <algorithm>

#include <glm/geometric.hpp>

namespace pip::detail {
namespace {

constexpr std::int64_t kKeyOffset = std::int64_t{1} << 20;  // cell indices in (-2^20, 2^20): 21 bits each

// Squared distance from the origin to the nearest and to the farthest point of [lo, hi] on one axis.
double near2(double lo, double hi) { return lo > 0 ? lo * lo : hi < 0 ? hi * hi : 0.0; }
double far2(double lo, double hi) { return std::max(lo * lo, hi * hi); }

}  // namespace

void CellLists::rehash(int bits) {
  mask_ = (std::size_t{1} << bits) - 1, shift_ = 64 - bits;
  slot_key_.assign(mask_ + 1, kEmpty);
  slot_cell_.assign(mask_ + 1, 0);
  for (std::size_t c = 0; c < cell_key_.size(); ++c) {
    std::size_t s = slot(cell_key_[c]);
    while (slot_key_[s] != kEmpty) s = (s + 1) & mask_;
    slot_key_[s] = cell_key_[c], slot_cell_[s] = static_cast<int>(c);
  }
}

void CellLists::finish() {
  // Counts to starts (a prefix sum), then every id to its cell's next place: in add order, so ascending.
  int total = 0;
  for (int& s : start_) {
    const int count = s;
    s = total, total += count;
  }
  start_.push_back(total);
  std::vector<int> lists(ids_.size());
  std::vector<int> pos(start_.begin(), start_.end() - 1);
  for (std::size_t i = 0; i < ids_.size(); ++i) lists[pos[cell_of_[i]]++] = ids_[i];
  ids_ = std::move(lists);
  cell_of_.clear(), cell_of_.shrink_to_fit();
}

SphereIndex::SphereIndex(const GaussMap& m, const Features& f, double cell, bool with_faces)
    : m_(m), cell_(cell), inverse_(1 / cell), unit_(m.num_faces()), circle_(m.num_halfedges() / 2), cap_(m.num_vertices()) {
  std::vector<std::uint64_t> keys;
  for (int g = 0; g < m.num_faces(); ++g) unit_[g] = unit_of(m.normal[g]);
  cones_.reserve(4 * static_cast<std::size_t>(m.num_vertices()));  // a guess: a few cells per feature
  arcs_.reserve(static_cast<std::size_t>(m.num_halfedges()));
  if (with_faces) points_.reserve(static_cast<std::size_t>(m.num_faces()));
  for (int v = 0; v < m.num_vertices(); ++v)
    if (f.convex_corner[v]) insert_cone(m, f, v, keys);  // without convex corners in_open_cone never passes
  for (int e = 0; e < m.num_halfedges() / 2; ++e) {
    if (!f.convex_edge[e]) continue;  // on_open_arc passes only convex edges
    const IVec3 &p = m.normal[m.face(2 * e)], &q = m.normal[m.across(2 * e)];
    circle_[e] = glm::normalize(to_dvec(cross(p, q)));
    keys.clear();
    arc_cells(p, q, keys);
    for (std::uint64_t k : keys) arcs_.add(k, e);
  }
  for (int g = 0; with_faces && g < m.num_faces(); ++g) {
    keys.clear();
    box_cells(unit_[g] - kMargin, unit_[g] + kMargin, keys);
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
  return key(index(x.x), index(x.y), index(x.z));
}

// The cell (i, j, k) holds the points whose coordinates round down to it, all within kMargin of the box
// [i·cell, (i+1)·cell] × ...; a cell is kept if that widened box meets the shell of radii 1 ± kMargin
// (every query is a unit vector to ~1e-16) and, when ball_r2 >= 0, the ball of squared radius ball_r2
// around ball. Each cell is visited once: the keys come out distinct and ascending.
void SphereIndex::box_cells(const glm::dvec3& lo, const glm::dvec3& hi, std::vector<std::uint64_t>& keys,
                            const glm::dvec3& ball, double ball_r2) const {
  const std::int64_t x0 = index(lo.x), x1 = index(hi.x), y0 = index(lo.y), y1 = index(hi.y);
  const std::int64_t z0 = index(lo.z), z1 = index(hi.z);
  const double inner = (1 - kMargin) * (1 - kMargin), outer = (1 + kMargin) * (1 + kMargin);
  auto away2 = [](double a, double b, double t) { const double d = t < a ? a - t : t > b ? t - b : 0.0; return d * d; };
  for (auto x = x0; x <= x1; ++x) {
    const double ax = x * cell_ - kMargin, bx = (x + 1) * cell_ + kMargin;
    const double nx = near2(ax, bx), fx = far2(ax, bx), bdx = ball_r2 >= 0 ? away2(ax, bx, ball.x) : 0.0;
    for (auto y = y0; y <= y1; ++y) {
      const double ay = y * cell_ - kMargin, by = (y + 1) * cell_ + kMargin;
      const double ny = nx + near2(ay, by), fy = fx + far2(ay, by), bdy = ball_r2 >= 0 ? bdx + away2(ay, by, ball.y) : 0.0;
      if (ny > outer || bdy > ball_r2 + (ball_r2 < 0)) continue;
      for (auto z = z0; z <= z1; ++z) {
        const double az = z * cell_ - kMargin, bz = (z + 1) * cell_ + kMargin;
        if (ny + near2(az, bz) > outer || fy + far2(az, bz) < inner) continue;
        if (ball_r2 >= 0 && bdy + away2(az, bz, ball.z) > ball_r2) continue;
        keys.push_back(key(x, y, z));
      }
    }
  }
}

// The arc of an edge is the short arc between the directions of its exact normals p and q (neither equal
// nor antipodal); p̂ and q̂ are within ~1e-16 of them, and every point computed below within ~1e-15 of the
// exact arc. A short arc of chord c lies within its sagitta 1 - cos(θ/2) = 1 - sqrt(1 - c²/4) of its
// chord, so in the bounding box of its ends widened by that (and kMargin) on every side: one box when the
// chord is at most a cell. A longer arc is cut at samples x_0 = p̂, ..., x_k, h = θ/k <= cell apart along
// the great circle with normal g = p × q (exact, then rounded), from p̂ along s = g × p̂ through
// θ = atan2(s·q̂, p̂·q̂) < π; the sagitta of each piece is 1 - cos(h/2) <= h²/8.
void SphereIndex::arc_cells(const IVec3& p, const IVec3& q, std::vector<std::uint64_t>& keys) const {
  const glm::dvec3 ph = unit_of(p), qh = unit_of(q);
  const double c2 = glm::dot(qh - ph, qh - ph) / 4;
  if (c2 <= cell_ * cell_ / 4) {
    const double pad = c2 / (1 + std::sqrt(1 - c2)) + kMargin;  // the sagitta, without cancellation
    return box_cells(glm::min(ph, qh) - pad, glm::max(ph, qh) + pad, keys);
  }
  const std::size_t first = keys.size();
  const glm::dvec3 g = glm::normalize(to_dvec(cross(p, q)));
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

namespace {

/// The extreme rays of the polar cone P = {n : n·d <= 0 for every d in dirs} appended to `extreme`: the
/// cross products of two directions (turned as needed) on which every direction is on P's side. Returns
/// whether the directions span space (P is pointed). O(degree³); exact (directions below 2^27: cross products
/// below 2^55, exact in 64 bits, their dots with a direction below 2^83).
bool polar_extremes(const std::vector<IVec3>& d, std::vector<IVec3>& extreme) {
  auto dot = [](const IVec3& a, const IVec3& b) {
    return static_cast<i128>(a.x) * b.x + static_cast<i128>(a.y) * b.y + static_cast<i128>(a.z) * b.z;
  };
  bool spans = false;  // rank 3: P is pointed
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
  return spans;
}

}  // namespace

SphereIndex::Rays SphereIndex::cone_rays(const GaussMap& m, const Features& f, int v) {
  rays_.clear();
  if (f.convex_vertex[v]) {
    // The open cone in_open_cone tests is the interior of the convex spherical polygon of the corner
    // normals (a locally convex vertex: convex edges and corners, normals winding once).
    around_vertex(m, v, [&](int h, int) { rays_.push_back(unit_of(m.normal[m.face(h)])); });
    return Rays::kFound;
  }
  // in_open_cone passes only n with n·d <= 0 for every edge direction d at v: n in the polar cone P.
  dirs_.clear();
  around_vertex(m, v, [&](int h, int) { dirs_.push_back(m.dir[h]); });
  if (dirs_.size() > 32) return Rays::kTooWide;  // O(degree³) below: not worth it
  extreme_.clear();
  if (!polar_extremes(dirs_, extreme_)) return Rays::kTooWide;  // edges in one plane: P holds a line, no cap bounds it
  if (extreme_.empty()) return Rays::kNone;                     // P = {0}: no n passes
  for (const IVec3& c : extreme_) rays_.push_back(unit_of(c));
  return Rays::kFound;
}

void SphereIndex::insert_cone(const GaussMap& m, const Features& f, int v, std::vector<std::uint64_t>& keys) {
  const Rays found = cone_rays(m, f, v);
  if (found == Rays::kNone) return;
  if (found == Rays::kTooWide) return big_cones_.push_back(v);
  const std::vector<glm::dvec3>& rays = rays_;
  glm::dvec3 centre(0.0);
  for (const glm::dvec3& r : rays) centre += r;
  if (!(glm::length(centre) > 1e-6)) return big_cones_.push_back(v);
  centre = glm::normalize(centre);
  double reach = 0;
  for (const glm::dvec3& r : rays) reach = std::max(reach, glm::distance(centre, r));
  reach += kMargin;  // rounding of the unit vectors and of the centre
  // The cap {x : |x - centre| <= reach} is convex (holds the hull of the rays) only below chord √2 (90°).
  if (reach > std::min(1.4, kMaxReachCells * cell_)) return big_cones_.push_back(v);
  // Every unit vector within chord reach of centre lies in the box around it and in the ball.
  cap_[v] = glm::dvec4(centre, reach * reach);
  keys.clear();
  box_cells(centre - reach, centre + reach, keys, centre, reach * reach);
  for (std::uint64_t k : keys) cones_.add(k, v);
}

// Each list is filtered by the region it was rasterised from, in double: x is within ~1e-15 of the exact
// direction and the regions carry kMargin, so nothing the exact tests can accept is dropped.
void SphereIndex::vertices_near_unit(const glm::dvec3& x, std::vector<int>& out) const {
  const auto [first, last] = cones_.find(key_of(x));
  out.clear();
  auto in_cap = [&](int v) {
    const glm::dvec3 d = x - glm::dvec3(cap_[v]);
    return glm::dot(d, d) <= cap_[v].w;
  };
  auto b = big_cones_.begin();
  for (const int* it = first; it != last; ++it) {
    if (!in_cap(*it)) continue;
    for (; b != big_cones_.end() && *b < *it; ++b) out.push_back(*b);
    out.push_back(*it);
  }
  out.insert(out.end(), b, big_cones_.end());
}

// on_open_arc needs orient(p, q, n) == 0: n on the great circle with normal p × q.
void SphereIndex::edges_near_unit(const glm::dvec3& x, std::vector<int>& out) const {
  const auto [first, last] = arcs_.find(key_of(x));
  out.clear();
  for (const int* it = first; it != last; ++it)
    if (std::abs(glm::dot(circle_[*it], x)) <= kMargin) out.push_back(*it);
}

// same_point needs the same direction.
void SphereIndex::faces_near_unit(const glm::dvec3& x, std::vector<int>& out) const {
  const auto [first, last] = points_.find(key_of(x));
  out.clear();
  for (const int* it = first; it != last; ++it) {
    const glm::dvec3 d = x - unit_[*it];
    if (glm::dot(d, d) <= kMargin * kMargin) out.push_back(*it);
  }
}

// proper_crossing needs each arc's ends strictly on opposite sides of the other's great circle: an arc
// whose ends are both clearly on one side (beyond kMargin) is dropped.
void SphereIndex::edges_along(const IVec3& p, const IVec3& q, std::vector<int>& out) const {
  const glm::dvec3 ph = unit_of(p), qh = unit_of(q), g = glm::normalize(to_dvec(cross(p, q)));
  auto one_side = [](double a, double b) { return (a > kMargin && b > kMargin) || (a < -kMargin && b < -kMargin); };
  scratch_.clear();
  arc_cells(p, q, scratch_);
  out.clear();
  if (seen_.empty()) seen_.assign(m_.num_halfedges() / 2, 0);
  if (++stamp_ == 0) std::fill(seen_.begin(), seen_.end(), 0), stamp_ = 1;
  for (std::uint64_t k : scratch_) {
    const auto [first, last] = arcs_.find(k);
    for (const int* it = first; it != last; ++it) {
      const int e = *it;
      if (seen_[e] == stamp_) continue;  // from another cell along the arc
      seen_[e] = stamp_;
      if (one_side(glm::dot(circle_[e], ph), glm::dot(circle_[e], qh))) continue;
      if (one_side(glm::dot(g, unit_[m_.face(2 * e)]), glm::dot(g, unit_[m_.face(2 * e + 1)]))) continue;
      out.push_back(e);
    }
  }
  std::sort(out.begin(), out.end());  // a few: the arcs that cross, and near misses
}

double cell_size(const GaussMap& m, const Features& f) {
  std::vector<double> chords;
  for (int e = 0; e < m.num_halfedges() / 2; ++e)
    if (f.convex_edge[e]) chords.push_back(glm::distance(m.unit[m.face(2 * e)], m.unit[m.across(2 * e)]));
  if (chords.empty()) return 0.25;
  std::nth_element(chords.begin(), chords.begin() + chords.size() / 2, chords.end());
  return std::clamp(chords[chords.size() / 2], 1e-3, 0.5);
}

}  // namespace pip::detail
