#include "pip/looks.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <cstring>
#include <string>
#include <unordered_map>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

namespace pip {
namespace {

/// Cosine above which an edge's two shaded normals at one end count as one (looks.SMOOTH_EDGE_COSINE).
constexpr double kSmoothEdgeCosine = 1.0 - 1e-5;

glm::dvec3 row(const double* xyz, int i) { return {xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]}; }

void put(std::vector<double>& xyz, int i, const glm::dvec3& v) {
  xyz[3 * i] = v.x, xyz[3 * i + 1] = v.y, xyz[3 * i + 2] = v.z;
}

/// v scaled to unit length; a zero vector stays zero (looks._unit).
glm::dvec3 unit(const glm::dvec3& v) {
  const double length = std::sqrt(v.x * v.x + v.y * v.y + v.z * v.z);
  return length > 0.0 ? v / length : v;
}

[[noreturn]] void fail(const std::string& what) { throw std::invalid_argument("corner_looks: " + what); }

// A plain message, so that the check costs nothing when it passes (these run once per corner and loop).
void check(bool ok, const char* what) {
  if (!ok) fail(what);
}

/// The face, next and previous corner of every corner of the family's faces.
struct Ring {
  std::vector<int> face, next, previous;
};

Ring ring_of(const FamilyCorners& f) {
  Ring r{std::vector<int>(f.num_corners), std::vector<int>(f.num_corners), std::vector<int>(f.num_corners)};
  int start = 0;
  for (int face = 0; face < f.num_faces; ++face) {
    const int n = f.face_sizes[face];
    if (n < 3 || start + n > f.num_corners) fail("face " + std::to_string(face) + " has a bad size");
    for (int j = 0; j < n; ++j) {
      r.face[start + j] = face;
      r.next[start + j] = start + (j + 1) % n;
      r.previous[start + j] = start + (j + n - 1) % n;
    }
    start += n;
  }
  check(start == f.num_corners, "face_sizes do not add up to the corners");
  return r;
}

/// #F by 3 unit Newell normals of the faces at the middle positions.
std::vector<double> newell(const FamilyCorners& f, const Ring& r) {
  std::vector<double> normals(3 * static_cast<size_t>(f.num_faces), 0.0);
  for (int c = 0; c < f.num_corners; ++c) {
    const glm::dvec3 p = row(f.middle, f.face_indices[c]), q = row(f.middle, f.face_indices[r.next[c]]);
    double* n = &normals[3 * static_cast<size_t>(r.face[c])];
    n[0] += p.y * q.z - p.z * q.y, n[1] += p.z * q.x - p.x * q.z, n[2] += p.x * q.y - p.y * q.x;
  }
  for (int face = 0; face < f.num_faces; ++face) put(normals, face, unit(row(normals.data(), face)));
  return normals;
}

/// A source's loops grouped by vertex, each group in increasing loop order (so "first" = lowest loop index).
struct LoopsAt {
  std::vector<int> start, loops;

  explicit LoopsAt(const SourceCorners& s)
      : start(static_cast<size_t>(s.num_vertices) + 1, 0), loops(s.num_loops) {
    for (int l = 0; l < s.num_loops; ++l) ++start[s.loop_vertex[l] + 1];
    std::partial_sum(start.begin(), start.end(), start.begin());
    std::vector<int> fill(start.begin(), start.end() - 1);
    for (int l = 0; l < s.num_loops; ++l) loops[fill[s.loop_vertex[l]]++] = l;
  }
  const int* begin(int v) const { return loops.data() + start[v]; }
  const int* end(int v) const { return loops.data() + start[v + 1]; }
};

void check_source(const SourceCorners& s, int index) {
  const auto in = [](int32_t x, int n) { return x >= 0 && x < n; };
  for (int l = 0; l < s.num_loops; ++l) {
    const char* bad = !in(s.loop_vertex[l], s.num_vertices)   ? "loop_vertex"
                      : !in(s.loop_polygon[l], s.num_polygons) ? "loop_polygon"
                      : !in(s.loop_next[l], s.num_loops)       ? "loop_next"
                      : !in(s.loop_edge[l], s.num_edges)       ? "loop_edge"
                                                               : nullptr;
    if (bad) fail("source " + std::to_string(index) + " " + bad + " out of range");
  }
}

/// The loop at vertex v in polygon p (p >= 0) if there is one, else the loop at v whose polygon normal is
/// nearest `normal` (the first on ties): looks.match_loops and _best_loop_at.
int match_loop(const SourceCorners& s, const LoopsAt& at, int v, int p, const glm::dvec3& normal) {
  check(at.begin(v) != at.end(v), "a PIP vertex ends on a source vertex no loop uses");
  if (p >= 0)
    for (const int* l = at.begin(v); l != at.end(v); ++l)
      if (s.loop_polygon[*l] == p) return *l;
  int best = *at.begin(v);
  double best_score = -INFINITY;
  for (const int* l = at.begin(v); l != at.end(v); ++l) {
    const double score = glm::dot(row(s.polygon_normals, s.loop_polygon[*l]), normal);
    if (score > best_score) best = *l, best_score = score;
  }
  return best;
}

/// The first loop of s running a → b, or -1.
int loop_from_to(const SourceCorners& s, const LoopsAt& at, int a, int b) {
  for (const int* l = at.begin(a); l != at.end(a); ++l)
    if (s.loop_vertex[s.loop_next[*l]] == b) return *l;
  return -1;
}

/// The shaded normal of source i's edge at the end where PIP corner c lies (looks._edge_normals): the edge
/// from that corner's source vertex to its neighbour corner's other one; zero when the edge is sharp there,
/// not smooth on both sides, or not found.
glm::dvec3 edge_normal(const FamilyCorners& f, const Ring& r, const SourceCorners& s, const LoopsAt& at, int i,
                       int c) {
  const int32_t* ends = f.ends[i];
  const int here = ends[f.face_indices[c]], after = ends[f.face_indices[r.next[c]]];
  const int other = after != here ? after : ends[f.face_indices[r.previous[c]]];
  const int forward = loop_from_to(s, at, here, other), backward = loop_from_to(s, at, other, here);
  if (forward < 0 || backward < 0) return glm::dvec3(0.0);
  const glm::dvec3 one = row(s.corner_normals, forward), two = row(s.corner_normals, s.loop_next[backward]);
  const bool smooth = glm::dot(one, two) > kSmoothEdgeCosine && s.smooth[s.loop_polygon[forward]] &&
                      s.smooth[s.loop_polygon[backward]];
  return smooth ? unit(one + two) : glm::dvec3(0.0);
}

bool from_face(const FamilyCorners& f, int face) {
  for (int i = 0; i < f.k; ++i)
    if (f.face_dims[f.k * face + i] == 2) return true;
  return false;
}

/// Normals and smooth flags of the edge ⊕ edge faces (from_face false), the module docstring's blend: per
/// corner, the sum of its face's smooth edges' normals, only those of sources with a face at its vertex
/// when some such edge gave one; the face's own normal when none did.
void blend_edge_faces(const FamilyCorners& f, const Ring& r, const std::vector<SourceCorners>& sources,
                      const std::vector<LoopsAt>& at, CornerLooks& out) {
  // touched[i·M + v]: a face of source i has a corner at PIP vertex v
  std::vector<uint8_t> touched(static_cast<size_t>(f.k) * f.num_vertices, 0);
  for (int c = 0; c < f.num_corners; ++c)
    if (from_face(f, r.face[c])) touched[static_cast<size_t>(f.face_shape[r.face[c]]) * f.num_vertices +
                                         f.face_indices[c]] = 1;
  std::vector<glm::dvec3> parts(f.k);
  for (int c = 0; c < f.num_corners; ++c) {
    const int face = r.face[c];
    if (from_face(f, face)) continue;
    bool any_given = false, any_near = false;
    for (int i = 0; i < f.k; ++i) {
      parts[i] = f.face_dims[f.k * face + i] == 1 ? edge_normal(f, r, sources[i], at[i], i, c) : glm::dvec3(0.0);
      const bool given = glm::length(parts[i]) > 0.0;
      any_given |= given;
      any_near |= given && touched[static_cast<size_t>(i) * f.num_vertices + f.face_indices[c]];
    }
    glm::dvec3 total(0.0);
    for (int i = 0; i < f.k; ++i)
      if (!any_near || touched[static_cast<size_t>(i) * f.num_vertices + f.face_indices[c]]) total += parts[i];
    put(out.normals, c, any_given ? unit(total) : row(out.face_normals.data(), face));
    if (any_given) out.smooth[face] = 1;
  }
}

/// Edges whose two faces have different face_dims rows, as (S,2) PIP vertex pairs (looks._kind_borders): the
/// corners ordered by their undirected edge (a counting sort on the lower vertex, then each vertex's few
/// corners by the upper one and the corner: O(C)), each neighbouring pair of one edge compared.
void kind_borders(const FamilyCorners& f, const Ring& r, std::vector<int32_t>& pairs) {
  const auto low = [&](int c) { return std::min(f.face_indices[c], f.face_indices[r.next[c]]); };
  const auto high = [&](int c) { return std::max(f.face_indices[c], f.face_indices[r.next[c]]); };
  std::vector<int> start(static_cast<size_t>(f.num_vertices) + 1, 0), order(f.num_corners);
  for (int c = 0; c < f.num_corners; ++c) ++start[low(c) + 1];
  std::partial_sum(start.begin(), start.end(), start.begin());
  std::vector<int> fill(start.begin(), start.end() - 1);
  for (int c = 0; c < f.num_corners; ++c) order[fill[low(c)]++] = c;
  for (int v = 0; v < f.num_vertices; ++v) {
    const auto first = order.begin() + start[v], last = order.begin() + start[v + 1];
    std::sort(first, last, [&](int x, int y) { return std::make_pair(high(x), x) < std::make_pair(high(y), y); });
    for (auto j = first; j != last && j + 1 != last; ++j) {
      const int c = *j, d = *(j + 1);
      if (high(c) != high(d)) continue;
      const int32_t* left = f.face_dims + static_cast<size_t>(f.k) * r.face[c];
      const int32_t* right = f.face_dims + static_cast<size_t>(f.k) * r.face[d];
      if (!std::equal(left, left + f.k, right))
        pairs.insert(pairs.end(), {f.face_indices[c], f.face_indices[r.next[c]]});
    }
  }
}

void check_family(const FamilyCorners& f, size_t sources) {
  check(f.k >= 1 && sources == static_cast<size_t>(f.k) && f.ends.size() == sources, "need one source and one "
        "ends array per control");
  for (int c = 0; c < f.num_corners; ++c)
    check(f.face_indices[c] >= 0 && f.face_indices[c] < f.num_vertices, "face_indices out of range");
  for (int face = 0; face < f.num_faces; ++face)
    check(f.face_shape[face] >= 0 && f.face_shape[face] < f.k, "face_shape out of range");
  for (int face = 0; face < f.num_faces * f.k; ++face) check(f.face_polygons[face] >= -1, "face_polygons below -1");
}

}  // namespace

CornerLooks corner_looks(const FamilyCorners& f, const std::vector<SourceCorners>& sources) {
  check_family(f, sources.size());
  std::vector<LoopsAt> at;
  for (int i = 0; i < f.k; ++i) {
    check_source(sources[i], i);
    for (int v = 0; v < f.num_vertices; ++v)
      check(f.ends[i][v] >= 0 && f.ends[i][v] < sources[i].num_vertices, "ends out of range");
    at.emplace_back(sources[i]);
  }
  const Ring r = ring_of(f);
  CornerLooks out;
  out.face_normals = newell(f, r);
  out.loops.resize(f.num_corners);
  out.normals.resize(3 * static_cast<size_t>(f.num_corners));
  out.smooth.assign(f.num_faces, 0);
  bool any_smooth = false;
  for (const SourceCorners& s : sources)
    any_smooth |= std::any_of(s.smooth, s.smooth + s.num_polygons, [](uint8_t x) { return x != 0; });
  for (int c = 0; c < f.num_corners; ++c) {
    const int face = r.face[c], i = f.face_shape[face];
    const SourceCorners& s = sources[i];
    const glm::dvec3 face_normal = row(out.face_normals.data(), face);
    const int loop = out.loops[c] = match_loop(s, at[i], f.ends[i][f.face_indices[c]],
                                               f.face_polygons[f.k * face + i], face_normal);
    put(out.normals, c, face_normal);
    if (any_smooth && from_face(f, face)) {
      put(out.normals, c, row(s.corner_normals, loop));
      out.smooth[face] = s.smooth[s.loop_polygon[loop]];  // the face's last corner decides, as in looks.py
    }
  }
  if (any_smooth) blend_edge_faces(f, r, sources, at, out);
  kind_borders(f, r, out.sharp);
  for (int c = 0; c < f.num_corners; ++c) {  // source edge flags along edges the PIP edge runs along
    const SourceCorners& s = sources[f.face_shape[r.face[c]]];
    const int loop = out.loops[c];
    if (s.loop_next[loop] != out.loops[r.next[c]]) continue;
    const int edge = s.loop_edge[loop], a = f.face_indices[c], b = f.face_indices[r.next[c]];
    if (s.edge_sharp[edge]) out.sharp.insert(out.sharp.end(), {a, b});
    if (s.edge_seam[edge]) out.seam.insert(out.seam.end(), {a, b});
  }
  return out;
}

namespace {

/// The bits of a point's three coordinates, and splitmix64's mixer over them (as looks._position_keys).
struct Bits {
  std::array<uint64_t, 3> words;
  bool operator==(const Bits& o) const { return words == o.words; }
};

Bits bits_of(const double* xyz) {
  Bits b;
  std::memcpy(b.words.data(), xyz, sizeof(b.words));
  return b;
}

struct HashBits {
  size_t operator()(const Bits& b) const {
    uint64_t h = 0;
    for (uint64_t w : b.words) {
      h += w;
      h = (h ^ (h >> 30)) * 0xBF58476D1CE4E5B9ULL;
      h = (h ^ (h >> 27)) * 0x94D049BB133111EBULL;
      h ^= h >> 31;
    }
    return static_cast<size_t>(h);
  }
};

}  // namespace

std::vector<int32_t> exact_vertices(const double* positions, int num_vertices, const int32_t* loop_vertex,
                                    int num_loops, const double* points, int num_points) {
  std::vector<uint8_t> used(num_vertices, 0);
  for (int l = 0; l < num_loops; ++l) {
    check(loop_vertex[l] >= 0 && loop_vertex[l] < num_vertices, "loop_vertex out of range");
    used[loop_vertex[l]] = 1;
  }
  std::unordered_map<Bits, int32_t, HashBits> at;
  at.reserve(num_vertices);
  std::vector<int32_t> found(num_points, -1);
  for (int v = 0; v < num_vertices; ++v)
    if (used[v] && !at.emplace(bits_of(positions + 3 * static_cast<size_t>(v)), v).second) return found;
  for (int p = 0; p < num_points; ++p) {
    const auto hit = at.find(bits_of(points + 3 * static_cast<size_t>(p)));
    if (hit != at.end()) found[p] = hit->second;
  }
  return found;
}

}  // namespace pip
