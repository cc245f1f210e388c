// The exact solid of a PIP of any two closed shapes (solid.hpp): cut the superset where its faces meet, keep
// the pieces with the outside in front.
//
// Numbers. The superset's corners at t are doubles, so they are integers on the grid of their smallest binary
// exponent; every plane is spanned by three integer points (its normal and offset are integers), and every cut
// point is the meeting point of three such planes, kept as integer homogeneous coordinates (Cramer's rule). A
// point's side of a plane is then the sign of an integer, decided in double first with a bound far above the
// rounding of the approximations (1e-12 of the magnitudes against errors below 1e-15: side()) and exactly
// otherwise.
//
// Classifying a piece: a point x with integer coordinates is chosen in front of the piece; the line from x
// back along the piece's normal meets the piece's plane at c (a rational point); when c is strictly inside the
// piece and the segment c..x meets no other triangle, x lies in the region of space just in front of the
// piece, which is either wholly inside C(t) or wholly outside it (the boundary of C(t) lies in the superset).
// x is outside C(t) exactly when x - t·B and (1-t)·A do not meet, which is decided on integers too: the two
// solids are then apart by a positive distance (x is not on the boundary), so touching never has to be told
// from crossing.
//
// Cutting: a triangle is split along another's plane only where that triangle may cross it (reaches(): the
// chord of a piece along the plane against the other triangle, in doubles with a margin, so a doubtful case
// splits); a piece that nothing crosses inside has one region in front of it however large it is.
//
// Threads (in_threads.hpp): each triangle is cut on its own (the points it makes kept apart in a TriangleCuts and
// numbered in the triangles' order afterwards), and the near pairs are tested and the pieces classified on their
// own (each thread with its own Probe of the membership), so the solid is the same with any number of threads.
//
// The one tolerance: the superset is exact only for exactly planar faces. Faces merged within the coplanar
// tolerance are bent by rounding, and the general method leaves out the strips (about 1e-16 wide) that the
// exact sum of their triangles would add; the pieces then meet across cracks that narrow. join() welds points
// closer than 1e-11 of the size and drops the slivers this closes (without it, a Blender torus ⊕ cube does not
// close: test_general_boundary.py). For the same reason triangles within that distance of each other's planes
// are taken as one plane (flat_pair): a flat-topped torus ⊕ a parallel cube makes stacks of faces coplanar but
// for the last bit, which cutting along each other's planes would shred into slivers. Float32 data bends faces by
// far more (1e-8): when the welded pass does not close, a second one makes the superset exact there
// (near_sums.hpp) and runs with a hair weld (1e-15 of the size), then with none (general_boundary).
#include "pip/solid.hpp"

#include <algorithm>
#include <array>
#include <boost/multiprecision/cpp_int.hpp>
#include <climits>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <glm/geometric.hpp>
#include <initializer_list>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <vector>

#include "pip/combine.hpp"
#include "pip/errors.hpp"
#include "pip/progress.hpp"
#include "in_threads.hpp"
#include "near_sums.hpp"
#include "self_intersection.hpp"

namespace pip {
namespace detail {
namespace {

// Integers of any length, the first 512 bits inside the object: after the common powers of two are gone (point,
// plane) nearly every number here is shorter, and cpp_int's heap blocks were a fifth of the time.
using Int = boost::multiprecision::number<boost::multiprecision::cpp_int_backend<
    512, 0, boost::multiprecision::signed_magnitude, boost::multiprecision::unchecked,
    std::allocator<boost::multiprecision::limb_type>>>;

/// Points closer than this fraction of the size are welded at the end (see the top of the file).
constexpr double kWeld = 1e-11;
/// The exact pass's last resort (general_boundary).
constexpr double kHairWeld = 1e-15;

// ---- integers on a binary grid ----

int low_exponent(double v) {  // v = m·2^e with m an integer of at most 53 bits
  int e = 0;
  std::frexp(v, &e);
  return e - 53;
}

std::int64_t mantissa(double v, int& e) {
  const double m = std::frexp(std::abs(v), &e);
  e -= 53;
  return static_cast<std::int64_t>(std::ldexp(m, 53));
}

// u·v / 2^e, exact. @pre e <= low_exponent(u) + low_exponent(v) (or v == 1)
Int product_on_grid(double u, double v, int e) {
  if (u == 0 || v == 0) return Int(0);
  int eu = 0, ev = 0;
  Int r = Int(mantissa(u, eu)) * mantissa(v, ev);
  const int shift = eu + ev - e;
  if (shift >= 0) {
    r <<= static_cast<unsigned>(shift);
  } else {  // the mantissas' low bits are zero (an integer on a coarser grid)
    const Int kept = r >> static_cast<unsigned>(-shift);
    if (Int(kept << static_cast<unsigned>(-shift)) != r) throw std::logic_error("product_on_grid: not on the grid");
    r = kept;
  }
  return (u < 0) != (v < 0) ? Int(-r) : r;
}
Int on_grid(double v, int e) { return product_on_grid(v, 1.0, e); }

// The number of bits of |v| (0 for 0), from its limbs (msb(abs(v)) copies the number).
int bits(const Int& v) {
  const auto& b = v.backend();
  const unsigned n = b.size();
  const auto top = static_cast<std::uint64_t>(b.limbs()[n - 1]);
  return top == 0 ? 0 : static_cast<int>(64 * (n - 1)) + 64 - __builtin_clzll(top);
}

// v / 2^shift rounded once to the nearest double, from its top 64 bits and a sticky bit for the rest (Boost's
// conversion scales each limb by a long-double ldexp: a twentieth of the time went there).
double to_double(const Int& v, int shift) {
  static_assert(sizeof(boost::multiprecision::limb_type) == 8, "64-bit limbs");
  const auto& b = v.backend();
  const auto* limb = b.limbs();
  const int n = bits(v);
  if (n == 0) return 0.0;
  double r;
  if (n <= 64) {
    r = static_cast<double>(static_cast<std::uint64_t>(limb[0]));
    if (shift != 0) r = std::ldexp(r, -shift);
  } else {
    const int low = n - 64, i = low / 64, off = low % 64;  // the top 64 bits start at bit `low`
    std::uint64_t top = static_cast<std::uint64_t>(limb[i]) >> off;
    if (off != 0) top |= static_cast<std::uint64_t>(limb[i + 1]) << (64 - off);
    bool rest = off != 0 && (static_cast<std::uint64_t>(limb[i]) << (64 - off)) != 0;
    for (int k = 0; k < i && !rest; ++k) rest = limb[k] != 0;
    r = std::ldexp(static_cast<double>(top | (rest ? 1u : 0u)), low - shift);  // 64 > 53 + 1 bits: one rounding
  }
  return v.sign() < 0 ? -r : r;
}

struct IVec {
  Int x, y, z;
};
IVec operator-(const IVec& a, const IVec& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
IVec operator+(const IVec& a, const IVec& b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
IVec operator*(const Int& s, const IVec& a) { return {s * a.x, s * a.y, s * a.z}; }
IVec cross(const IVec& a, const IVec& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
Int dot(const IVec& a, const IVec& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
int max_bits(const IVec& a) { return std::max({bits(a.x), bits(a.y), bits(a.z)}); }
IVec on_grid(const glm::dvec3& v, int e) { return {on_grid(v.x, e), on_grid(v.y, e), on_grid(v.z, e)}; }
Int nearest_integer(double v) {
  const double r = std::nearbyint(v);
  if (std::abs(r) < 0x1p62) return Int(static_cast<std::int64_t>(r));  // one machine word: at once
  int e = 0;
  const Int m(mantissa(r, e));  // |r| = m·2^e, e > 0
  return r < 0 ? Int(-(m << static_cast<unsigned>(e))) : Int(m << static_cast<unsigned>(e));
}
IVec rounded(const glm::dvec3& v) {  // the nearest integer point
  return {nearest_integer(v.x), nearest_integer(v.y), nearest_integer(v.z)};
}

// ---- points and planes ----

struct HPoint {  // the point p / w, w > 0, with its approximation
  IVec p;
  Int w;
  glm::dvec3 approx;
};

// The common power of two of some integers' non-zero ones (their lowest set bit), 0 when all are zero.
unsigned common_twos(std::initializer_list<const Int*> values) {
  unsigned low = ~0u;
  for (const Int* v : values) {
    if (*v != 0) low = std::min(low, static_cast<unsigned>(boost::multiprecision::lsb(abs(*v))));
    if (low == 0) return 0;  // an odd one (a grid point's w = 1)
  }
  return low == ~0u ? 0 : low;
}

HPoint point(IVec p, Int w) {
  if (w < 0) p = Int(-1) * p, w = -w;
  // Cramer's rule leaves large powers of two in common (the grid's step is one): without them every later
  // product is shorter.
  if (const unsigned twos = common_twos({&w, &p.x, &p.y, &p.z}); twos > 0)
    p.x >>= twos, p.y >>= twos, p.z >>= twos, w >>= twos;  // exact: every one is a multiple of 2^twos
  const int shift = std::max(0, std::max(max_bits(p), bits(w)) - 900);  // keep the doubles finite
  const double wd = to_double(w, shift);
  HPoint h{std::move(p), std::move(w), {}};
  h.approx = {to_double(h.p.x, shift) / wd, to_double(h.p.y, shift) / wd, to_double(h.p.z, shift) / wd};
  return h;
}
HPoint point(const IVec& p) { return point(p, Int(1)); }
HPoint point(Int x, Int y, Int z, Int w) { return point(IVec{std::move(x), std::move(y), std::move(z)}, std::move(w)); }

struct Plane {  // side(x) = n·x + d
  IVec n;
  Int d;
  glm::dvec3 unit;  // n / |n| in double
  double offset;    // d / |n| in double
};

// The plane n·x + d with normal n through p, without the powers of two n and d have in common, approximated.
Plane plane_through(IVec normal, const IVec& p) {
  Plane h{std::move(normal), {}, {}, 0.0};
  h.d = -dot(h.n, p);
  if (const unsigned twos = common_twos({&h.n.x, &h.n.y, &h.n.z, &h.d}); twos > 0)  // as in point()
    h.n.x >>= twos, h.n.y >>= twos, h.n.z >>= twos, h.d >>= twos;
  const int shift = std::max(0, std::max(max_bits(h.n), bits(h.d)) - 900);
  const glm::dvec3 n{to_double(h.n.x, shift), to_double(h.n.y, shift), to_double(h.n.z, shift)};
  const double len = glm::length(n);
  h.unit = n / len, h.offset = to_double(h.d, shift) / len;
  return h;
}

Plane plane(const IVec& p, const IVec& q, const IVec& r) { return plane_through(cross(q - p, r - p), p); }

// The plane through the edge p q that holds the direction of axis `axis` (not in the edge's triangle's plane):
// normal (q - p) × e_axis, whose coordinates are those of q - p, not their products with a normal's as a plane
// across the triangle at right angles would have. In the triangle's plane it is the edge's line all the same,
// and every cut point made on it is a third shorter.
Plane plane_along(const IVec& p, const IVec& q, int axis) {
  const IVec e = q - p;
  return plane_through(axis == 0   ? IVec{Int(0), e.z, -e.y}
                       : axis == 1 ? IVec{-e.z, Int(0), e.x}
                                   : IVec{e.y, -e.x, Int(0)},
                       p);
}

int sign(const Int& v) { return v.sign(); }

// The side of the plane the point is on: 1 in front (along n), -1 behind, 0 on it. In double first: x's
// approximation and the plane's unit normal and offset are each within a few roundings (2^-53) of the exact
// values scaled by one factor, so f is within about 10·2^-53 of `size` of the exact value's scaled sign; the
// bound is a thousand times that. (1e-9 before: float32 data's pieces, 1e-8 wide, then fell to integers.)
int side(const Plane& h, const HPoint& x) {
  const glm::dvec3 u = h.unit * x.approx;
  const double f = u.x + u.y + u.z + h.offset;
  const double size = std::abs(u.x) + std::abs(u.y) + std::abs(u.z) + std::abs(h.offset);
  if (f > 1e-12 * size) return 1;
  if (f < -1e-12 * size) return -1;
  return sign(dot(h.n, x.p) + h.d * x.w);
}

// The line where planes a and b meet, for its points on other planes (meet_on): its direction a.n × b.n and
// q = a.d·b.n - b.d·a.n, so that Cramer's rule for the point on plane c, a.d·(b.n × c.n) + b.d·(c.n × a.n) +
// c.d·(a.n × b.n) over a.n·(b.n × c.n), is q × c.n + c.d·dir over dir·c.n: 12 products instead of 30.
struct Line {
  IVec dir, q;
};
Line line_of(const Plane& a, const Plane& b) { return {cross(a.n, b.n), a.d * b.n - b.d * a.n}; }

// The point where the line meets plane c. @pre they meet in one point
HPoint meet_on(const Line& l, const Plane& c) {
  return point(Int(-1) * (cross(l.q, c.n) + c.d * l.dir), dot(l.dir, c.n));
}

//: Integer points of at most this many bits take orient3d in fixed-width integers.
constexpr int kSmallBits = 168;

// orient3d of integer points: the sign of (b - a)·((c - a) × (d - a)), in double first.
int orient(const IVec& a, const IVec& b, const IVec& c, const IVec& d) {
  if (std::max({max_bits(a), max_bits(b), max_bits(c), max_bits(d)}) <= kSmallBits) {
    // The common case on the superset's grid: fixed-width integers, no allocation (differences below 2^169,
    // so the determinant is below 6·2^507 < 2^512).
    using Small = boost::multiprecision::int512_t;
    auto small = [](const IVec& p) { return std::array<Small, 3>{Small(p.x), Small(p.y), Small(p.z)}; };
    const auto A = small(a), B = small(b), C = small(c), D = small(d);
    const Small ux = B[0] - A[0], uy = B[1] - A[1], uz = B[2] - A[2], vx = C[0] - A[0], vy = C[1] - A[1],
                vz = C[2] - A[2], wx = D[0] - A[0], wy = D[1] - A[1], wz = D[2] - A[2];
    const Small det = ux * (vy * wz - vz * wy) + uy * (vz * wx - vx * wz) + uz * (vx * wy - vy * wx);
    return det.sign();
  }
  const IVec u = b - a, v = c - a, w = d - a;
  const int shift = std::max({0, max_bits(u) - 300, max_bits(v) - 300, max_bits(w) - 300});
  auto dv = [shift](const IVec& x) {
    return glm::dvec3{to_double(x.x, shift), to_double(x.y, shift), to_double(x.z, shift)};
  };
  const glm::dvec3 ud = dv(u), vd = dv(v), wd = dv(w);
  const double det = glm::dot(ud, glm::cross(vd, wd));
  const glm::dvec3 au = glm::abs(ud), av = glm::abs(vd), aw = glm::abs(wd);
  const double perm = glm::dot(
      au, glm::vec<3, double>(av.y * aw.z + av.z * aw.y, av.z * aw.x + av.x * aw.z, av.x * aw.y + av.y * aw.x));
  if (det > 1e-12 * perm) return 1;
  if (det < -1e-12 * perm) return -1;
  return sign(dot(u, cross(v, w)));
}

// ---- membership: x in (1-t)·A ⊕ t·B ----

struct Box3 {
  glm::dvec3 lo{INFINITY}, hi{-INFINITY};
  void add(const glm::dvec3& p) { lo = glm::min(lo, p), hi = glm::max(hi, p); }
  bool meets(const Box3& o, double margin) const {
    return lo.x <= o.hi.x + margin && o.lo.x <= hi.x + margin && lo.y <= o.hi.y + margin && o.lo.y <= hi.y + margin &&
           lo.z <= o.hi.z + margin && o.lo.z <= hi.z + margin;
  }
};

glm::dvec3 approx(const IVec& v, int e) {
  return {std::ldexp(v.x.convert_to<double>(), e), std::ldexp(v.y.convert_to<double>(), e),
          std::ldexp(v.z.convert_to<double>(), e)};
}

// A closed triangle mesh as integer points, its triangles and its edges, with boxes (in the grid's units).
struct Solid {
  std::vector<IVec> points;
  std::vector<glm::dvec3> approx;
  std::vector<std::array<int, 3>> triangles;
  std::vector<std::array<int, 2>> edges;
};

Solid triangulated(const Polyhedron& s) {
  std::vector<glm::dvec3> pts(s.num_vertices());
  for (int v = 0; v < s.num_vertices(); ++v) pts[v] = s.vertex(v);
  const std::vector<int> sizes = s.face_sizes(), index = s.face_indices();
  std::vector<int> offset{0}, face;
  for (size_t f = 0; f < sizes.size(); ++f)
    offset.push_back(offset.back() + sizes[f]), face.push_back(static_cast<int>(f));
  Solid out;
  for (const MeshTriangle& t : polygon_triangles({pts, offset, index, face})) {
    out.triangles.push_back(t.v);
    for (int k = 0; k < 3; ++k)
      out.edges.push_back({std::min(t.v[k], t.v[(k + 1) % 3]), std::max(t.v[k], t.v[(k + 1) % 3])});
  }
  std::sort(out.edges.begin(), out.edges.end());
  out.edges.erase(std::unique(out.edges.begin(), out.edges.end()), out.edges.end());
  return out;
}

// The closed segment p q meets the closed triangle a b c, all in one plane, seen along `axis` (where the plane's
// normal is largest), in integers of type N (Int, or fixed-width ones when the points are small).
template <class N>
bool segment_meets_triangle_2d(int axis, const IVec& p, const IVec& q, const IVec& a, const IVec& b, const IVec& c) {
  using P2 = std::array<N, 2>;
  auto uv = [axis](const IVec& v) -> P2 {
    return axis == 0 ? P2{N(v.y), N(v.z)} : axis == 1 ? P2{N(v.z), N(v.x)} : P2{N(v.x), N(v.y)};
  };
  const P2 P = uv(p), Q = uv(q), A = uv(a), B = uv(b), C = uv(c);
  auto o2 = [](const P2& r, const P2& s, const P2& u) {
    const N d = (s[0] - r[0]) * (u[1] - r[1]) - (s[1] - r[1]) * (u[0] - r[0]);
    return d > 0 ? 1 : d < 0 ? -1 : 0;
  };
  auto inside = [&](const P2& x) {
    const int d1 = o2(A, B, x), d2 = o2(B, C, x), d3 = o2(C, A, x);
    return (d1 >= 0 && d2 >= 0 && d3 >= 0) || (d1 <= 0 && d2 <= 0 && d3 <= 0);
  };
  if (inside(P) || inside(Q)) return true;
  auto crosses = [&](const P2& r, const P2& s) {  // closed segments P Q and r s
    const int d1 = o2(P, Q, r), d2 = o2(P, Q, s), d3 = o2(r, s, P), d4 = o2(r, s, Q);
    if (d1 * d2 > 0 || d3 * d4 > 0) return false;
    if (d1 != 0 || d2 != 0 || d3 != 0 || d4 != 0) return true;
    auto lo = [](const N& x, const N& y) { return x < y ? x : y; };
    auto hi = [](const N& x, const N& y) { return x < y ? y : x; };
    for (int k = 0; k < 2; ++k)  // collinear: the ranges overlap on both axes
      if (hi(P[k], Q[k]) < lo(r[k], s[k]) || hi(r[k], s[k]) < lo(P[k], Q[k])) return false;
    return true;
  };
  return crosses(A, B) || crosses(B, C) || crosses(C, A);
}

// segment_meets_triangle_2d in fixed-width integers where the points are small.
bool meets_2d(int axis, const IVec& p, const IVec& q, const IVec& a, const IVec& b, const IVec& c) {
  if (std::max({max_bits(p), max_bits(q), max_bits(a), max_bits(b), max_bits(c)}) <= kSmallBits)
    return segment_meets_triangle_2d<boost::multiprecision::int512_t>(axis, p, q, a, b, c);
  return segment_meets_triangle_2d<Int>(axis, p, q, a, b, c);
}

// The axis along which triangle a b c's normal is largest, exactly.
int largest_axis(const IVec& a, const IVec& b, const IVec& c) {
  const IVec n = cross(b - a, c - a);
  const Int ax = abs(n.x), ay = abs(n.y), az = abs(n.z);
  return ax >= ay && ax >= az ? 0 : ay >= az ? 1 : 2;
}

// The closed segment p q meets the closed triangle a b c (all integer points).
bool segment_meets_triangle(const IVec& p, const IVec& q, const IVec& a, const IVec& b, const IVec& c) {
  const int op = orient(a, b, c, p), oq = orient(a, b, c, q);
  if (op * oq > 0) return false;
  if (op != 0 || oq != 0) {
    const int s1 = orient(p, q, a, b), s2 = orient(p, q, b, c), s3 = orient(p, q, c, a);
    return (s1 >= 0 && s2 >= 0 && s3 >= 0) || (s1 <= 0 && s2 <= 0 && s3 <= 0);
  }
  return meets_2d(largest_axis(a, b, c), p, q, a, b, c);  // in the triangle's plane
}

// A point of the membership test: exact integers and their approximation (each coordinate rounded once from the
// exact value, so within 2^-53 of its magnitude).
// Its integers may be made only when a sign needs them (`lazy`: most tests are decided on the approximations).
struct LazyPoints {
  virtual const IVec& make(int j) const = 0;
};
struct MPoint {
  const IVec* exact;  // or null: made by lazy->make(j)
  glm::dvec3 approx;
  const LazyPoints* lazy = nullptr;
  int j = 0;
  const IVec& value() const { return exact != nullptr ? *exact : lazy->make(j); }
};

// orient3d decided on the approximations when they are far from zero. Every coordinate is below `m` in
// magnitude and within three roundings of it (the membership's x - t·B_j is a sum of two rounded doubles), so
// each difference is within e = 1e-15·m of the exact one, and the determinant within 2·e·(|v||w| + |u||w| +
// |u||v|) (one difference's error times the other two's lengths, to first order; 9·e² and 21·e³ times the
// lengths for the rest) plus its own rounding (below 1e-15·|u||v||w|): at most 1.2e-13·m³ for any points (the
// differences are below 3.5·m), so 1e-12·m³ decides most at once. Near zero, ten times the bound from the
// lengths (small triangles, as in the membership's rays, have far smaller ones), then exactly.
int orient(const MPoint& a, const MPoint& b, const MPoint& c, const MPoint& d, double m) {
  const glm::dvec3 u = b.approx - a.approx, v = c.approx - a.approx, w = d.approx - a.approx;
  const double det = glm::dot(u, glm::cross(v, w)), bound = 1e-12 * m * m * m;
  if (det > bound) return 1;
  if (det < -bound) return -1;
  const double lu = glm::length(u), lv = glm::length(v), lw = glm::length(w), e = 1e-15 * m;
  const double tight = 10 * (2 * e * (lv * lw + lu * lw + lu * lv) + 9 * e * e * (lu + lv + lw) + 21 * e * e * e +
                             1e-15 * lu * lv * lw);
  if (det > tight) return 1;
  if (det < -tight) return -1;
  return orient(a.value(), b.value(), c.value(), d.value());
}

bool segment_meets_triangle(const MPoint& p, const MPoint& q, const MPoint& a, const MPoint& b, const MPoint& c,
                            double m) {
  const int op = orient(a, b, c, p, m), oq = orient(a, b, c, q, m);
  if (op * oq > 0) return false;
  if (op == 0 && oq == 0) return segment_meets_triangle(p.value(), q.value(), a.value(), b.value(), c.value());
  const int s1 = orient(p, q, a, b, m), s2 = orient(p, q, b, c, m), s3 = orient(p, q, c, a, m);
  return (s1 >= 0 && s2 >= 0 && s3 >= 0) || (s1 <= 0 && s2 <= 0 && s3 <= 0);
}

// Boxes in a bounding-volume tree (halved at the median of their centres along the longest axis), to visit only
// the boxes near a box or a segment.
class BoxIndex {
 public:
  BoxIndex() = default;
  explicit BoxIndex(std::vector<Box3> boxes) : boxes_(std::move(boxes)), order_(boxes_.size()) {
    for (size_t i = 0; i < order_.size(); ++i) order_[i] = static_cast<int>(i);
    if (!order_.empty()) build(0, static_cast<int>(order_.size()));
  }

  /// Calls visit(i) for the boxes within `margin` of q (and maybe a few more) until one returns true; whether
  /// one did.
  template <class Visit>
  bool find(const Box3& q, double margin, Visit&& visit) const {
    return !nodes_.empty() && walk(
                                  0, [&](const Box3& b) { return b.meets(q, margin); }, visit);
  }

  /// The same for the boxes within `margin` of the segment p q.
  template <class Visit>
  bool find_on_segment(const glm::dvec3& p, const glm::dvec3& q, double margin, Visit&& visit) const {
    const glm::dvec3 d = q - p;
    const glm::dvec3 inverse = 1.0 / d;  // (a node's six divisions were a visible part of a walk)
    auto near = [&](const Box3& b) {  // the slabs of the box grown by margin against p + s·d, 0 <= s <= 1
      double lo = 0, hi = 1;
      for (int k = 0; k < 3; ++k) {
        const double l = b.lo[k] - margin, h = b.hi[k] + margin;
        if (d[k] == 0) {
          if (p[k] < l || p[k] > h) return false;
          continue;
        }
        double s0 = (l - p[k]) * inverse[k], s1 = (h - p[k]) * inverse[k];
        if (s0 > s1) std::swap(s0, s1);
        lo = std::max(lo, s0), hi = std::min(hi, s1);
        if (lo > hi) return false;
      }
      return true;
    };
    return !nodes_.empty() && walk(0, near, visit);
  }

  /// Calls visit(i, j) for the pairs of a box i of this index and a box j of `other` moved by `by` that are
  /// within `margin` of each other (and maybe a few more) until one returns true; whether one did. Both trees
  /// are walked together, the larger node split first: a small mesh's boxes against a large one's prune each
  /// other (one tree's walk per box of the other visited most of its nodes for boxes inside it).
  template <class Visit>
  bool find_pairs(const BoxIndex& other, const glm::dvec3& by, double margin, Visit&& visit) const {
    return !nodes_.empty() && !other.nodes_.empty() && walk_pairs(0, other, 0, by, margin, visit);
  }

 private:
  static constexpr int kLeaf = 6;

  template <class Visit>
  bool walk_pairs(int a, const BoxIndex& o, int b, const glm::dvec3& by, double margin, Visit& visit) const {
    const Node &na = nodes_[a], &nb = o.nodes_[b];
    auto moved = [&by](const Box3& x) { return Box3{x.lo + by, x.hi + by}; };
    if (!na.box.meets(moved(nb.box), margin)) return false;
    if (na.right < 0 && nb.right < 0) {
      for (int i = na.first; i < na.last; ++i)
        for (int j = nb.first; j < nb.last; ++j)
          if (boxes_[order_[i]].meets(moved(o.boxes_[o.order_[j]]), margin) && visit(order_[i], o.order_[j]))
            return true;
      return false;
    }
    const double da = glm::length(na.box.hi - na.box.lo), db = glm::length(nb.box.hi - nb.box.lo);
    if (nb.right < 0 || (na.right >= 0 && da >= db))
      return walk_pairs(a + 1, o, b, by, margin, visit) || walk_pairs(na.right, o, b, by, margin, visit);
    return walk_pairs(a, o, b + 1, by, margin, visit) || walk_pairs(a, o, nb.right, by, margin, visit);
  }
  struct Node {
    Box3 box;
    int first, last, right;  // boxes order_[first, last); right child (-1 for a leaf; the left is the next node)
  };

  int build(int first, int last) {
    const int id = static_cast<int>(nodes_.size());
    nodes_.push_back({{}, first, last, -1});
    Box3 box, centres;
    for (int i = first; i < last; ++i) {
      const Box3& b = boxes_[order_[i]];
      box.add(b.lo), box.add(b.hi), centres.add(0.5 * (b.lo + b.hi));
    }
    nodes_[id].box = box;
    if (last - first <= kLeaf) return id;
    const glm::dvec3 extent = centres.hi - centres.lo;
    const int axis = extent.x >= extent.y && extent.x >= extent.z ? 0 : extent.y >= extent.z ? 1 : 2;
    const int mid = (first + last) / 2;
    std::nth_element(order_.begin() + first, order_.begin() + mid, order_.begin() + last, [&](int i, int j) {
      return boxes_[i].lo[axis] + boxes_[i].hi[axis] < boxes_[j].lo[axis] + boxes_[j].hi[axis];
    });
    build(first, mid);
    const int right = build(mid, last);
    nodes_[id].right = right;
    return id;
  }

  template <class Near, class Visit>
  bool walk(int id, const Near& near, Visit& visit) const {
    const Node& n = nodes_[id];
    if (!near(n.box)) return false;
    if (n.right < 0) {
      for (int i = n.first; i < n.last; ++i)
        if (near(boxes_[order_[i]]) && visit(order_[i])) return true;
      return false;
    }
    return walk(id + 1, near, visit) || walk(n.right, near, visit);
  }

  std::vector<Box3> boxes_;
  std::vector<int> order_;
  std::vector<Node> nodes_;
};

Box3 box_of(const std::vector<glm::dvec3>& p, std::initializer_list<int> corners) {
  Box3 b;
  for (int v : corners) b.add(p[v]);
  return b;
}

Box3 shifted(const Box3& b, const glm::dvec3& by) { return {b.lo + by, b.hi + by}; }

// A closed mesh's triangles and edges in box trees, over approximations in some frame.
struct MeshIndex {
  BoxIndex triangles, edges;
  Box3 box;
  MeshIndex() = default;
  MeshIndex(const Solid& s, const std::vector<glm::dvec3>& p) {
    std::vector<Box3> t, e;
    for (const auto& tri : s.triangles) t.push_back(box_of(p, {tri[0], tri[1], tri[2]}));
    for (const auto& edge : s.edges) e.push_back(box_of(p, {edge[0], edge[1]}));
    for (const glm::dvec3& q : p) box.add(q);
    triangles = BoxIndex(std::move(t)), edges = BoxIndex(std::move(e));
  }
};

// What one thread's membership tests write: the current x, its points x - t·B (made exactly only when a sign
// needs them) and the supports of beyond_support. Membership itself is only read, so threads share it.
class Probe : public LazyPoints {
 public:
  explicit Probe(const std::vector<IVec>& tb)
      : tb_(tb), pb_(tb.size()), exact_made_(tb.size(), 0), mb_(tb.size()), made_(tb.size(), 0) {}

  /// x - t·B_j exactly, for the x of the current contains().
  const IVec& make(int j) const override {
    if (exact_made_[j] != stamp_) pb_[j] = *w_ == 1 ? xs_ - tb_[j] : xs_ - *w_ * tb_[j], exact_made_[j] = stamp_;
    return pb_[j];
  }

 private:
  friend class Membership;
  const std::vector<IVec>& tb_;
  mutable std::vector<IVec> pb_;  // x - t·B for the current x, where exact_made_ is stamp_
  mutable std::vector<unsigned> exact_made_;
  std::vector<MPoint> mb_;  // their approximations, where made_ is stamp_
  std::vector<unsigned> made_;
  std::vector<double> support_;  // of beyond_support's keys (NaN: not computed yet)
  std::array<int, 3> last_meeting_{-1, 0, 0};  // the last pair contains() found meeting: A edge (0) or B edge (1)
  IVec xs_;                 // the current x times w on A's and B's grid
  const Int* w_ = nullptr;  // its denominator
  unsigned stamp_ = 0;
};

// (1-t)·A and t·B on one integer grid, and the test whether a point of the superset's grid is in C(t). B's
// points are x - t·B for each x: kept in the frame of -t·B (its trees built once) and made exact only when a
// sign needs them (in a Probe, one per thread).
class Membership {
 public:
  Membership(const Polyhedron& a, const Polyhedron& b, double t, int superset_exponent)
      : a_(triangulated(a)), b_(triangulated(b)) {
    int lo = superset_exponent;
    auto low = [&](const Polyhedron& s) {
      for (int v = 0; v < s.num_vertices(); ++v)
        for (int k = 0; k < 3; ++k)
          if (const double x = s.vertex(v)[k]; x != 0)
            lo = std::min({lo, low_exponent(x), low_exponent(x) + low_exponent(t)});
    };
    low(a), low(b);
    e_ = lo, shift_ = superset_exponent - lo;
    for (int v = 0; v < a.num_vertices(); ++v) {
      const glm::dvec3 x = a.vertex(v);
      a_.points.push_back(on_grid(x, e_) -
                          IVec{product_on_grid(t, x.x, e_), product_on_grid(t, x.y, e_), product_on_grid(t, x.z, e_)});
      a_.approx.push_back(approx(a_.points.back(), e_));
    }
    std::vector<glm::dvec3> minus_tb;
    for (int v = 0; v < b.num_vertices(); ++v) {
      const glm::dvec3 x = b.vertex(v);
      tb_.push_back({product_on_grid(t, x.x, e_), product_on_grid(t, x.y, e_), product_on_grid(t, x.z, e_)});
      minus_tb.push_back(-(t * x));
      tb_max_ = std::max({tb_max_, std::abs(t * x.x), std::abs(t * x.y), std::abs(t * x.z)});
    }
    for (const glm::dvec3& p : a_.approx) a_max_ = std::max({a_max_, std::abs(p.x), std::abs(p.y), std::abs(p.z)});
    for (size_t i = 0; i < a_.points.size(); ++i) ma_.push_back({&a_.points[i], a_.approx[i]});
    a_index_ = MeshIndex(a_, a_.approx);
    b_index_ = MeshIndex(b_, minus_tb);
    minus_tb_ = std::move(minus_tb);
  }

  /// A probe for one thread's tests.
  Probe probe() const { return Probe(tb_); }

  /// Whether x (on the superset's grid) is in C(t). @pre x is not on the boundary of C(t)
  // (Over 60 lines: the two edge-against-triangle searches and the parity share the per-x points.)
  bool contains(const HPoint& x, const glm::dvec3& x_world, Probe& q) const {
    // Everything times x's denominator w: (1-t)·A·w and x·w - t·B·w.
    const bool whole = x.w == 1;
    std::vector<IVec> scaled_a;
    std::vector<MPoint> scaled_ma;
    if (!whole) {
      scaled_a.reserve(a_.points.size());
      for (const IVec& p : a_.points) scaled_a.push_back(x.w * p);
      for (size_t i = 0; i < scaled_a.size(); ++i) scaled_ma.push_back({&scaled_a[i], a_.approx[i]});
    }
    const std::vector<MPoint>& ma = whole ? ma_ : scaled_ma;  // built once for the usual integer x
    q.xs_ = {x.p.x << shift_, x.p.y << shift_, x.p.z << shift_}, q.w_ = &x.w;
    ++q.stamp_;
    auto mb = [&](int j) -> const MPoint& {  // x - t·B_j, its integers made when a sign needs them (make)
      if (q.made_[j] != q.stamp_) q.mb_[j] = {nullptr, x_world + minus_tb_[j], &q, j}, q.made_[j] = q.stamp_;
      return q.mb_[j];
    };
    const Box3 pb_box = shifted(b_index_.box, x_world);
    const double margin = 1e-9 * (glm::length(pb_box.hi - pb_box.lo) + glm::length(x_world) + 1e-300);
    const double m = std::max(a_max_, std::max({std::abs(x_world.x), std::abs(x_world.y), std::abs(x_world.z)}) +
                                          tb_max_);  // above every coordinate of both
    // An edge of one solid meeting a triangle of the other (B's tree is in the frame of -t·B: x away). Two
    // large meshes: both trees walked together; one small one (a cube): each edge of the other near its box
    // against its few triangles, which visits fewer nodes (torus ⊕ cube: 7% fewer instructions).
    // A pair that meets is kept in the probe and tried first at the next x: the pieces a thread classifies
    // come a triangle at a time, and the points in front of neighbours inside C(t) often share it.
    auto a_edge_b_triangle = [&](int i, int k) {
      const auto& e = a_.edges[i];
      const auto& tri = b_.triangles[k];
      if (!segment_meets_triangle(ma[e[0]], ma[e[1]], mb(tri[0]), mb(tri[1]), mb(tri[2]), m)) return false;
      q.last_meeting_ = {0, i, k};
      return true;
    };
    auto b_edge_a_triangle = [&](int i, int k) {
      const auto& e = b_.edges[i];
      const auto& tri = a_.triangles[k];
      if (!segment_meets_triangle(mb(e[0]), mb(e[1]), ma[tri[0]], ma[tri[1]], ma[tri[2]], m)) return false;
      q.last_meeting_ = {1, i, k};
      return true;
    };
    if (const auto [which, i, k] = q.last_meeting_; which >= 0)
      if (which == 0 ? a_edge_b_triangle(i, k) : b_edge_a_triangle(i, k)) return true;
    constexpr size_t kSmall = 64;  // triangles
    const bool small = std::min(a_.triangles.size(), b_.triangles.size()) <= kSmall;
    const bool meet =
        small ? a_index_.edges.find(pb_box, margin, [&](int i) {
          const Box3 eb = shifted(box_of(a_.approx, {a_.edges[i][0], a_.edges[i][1]}), -x_world);
          return b_index_.triangles.find(eb, margin, [&](int k) { return a_edge_b_triangle(i, k); });
        }) || b_index_.edges.find(shifted(a_index_.box, -x_world), margin, [&](int i) {
          const Box3 eb = shifted(box_of(minus_tb_, {b_.edges[i][0], b_.edges[i][1]}), x_world);
          return a_index_.triangles.find(eb, margin, [&](int k) { return b_edge_a_triangle(i, k); });
        })
              : a_index_.edges.find_pairs(b_index_.triangles, x_world, margin, a_edge_b_triangle) ||
                    b_index_.edges.find_pairs(a_index_.triangles, -x_world, margin, b_edge_a_triangle);
    if (meet) return true;
    // Apart, or one inside the other (then inside the other's box too).
    auto in_box = [margin](const glm::dvec3& p, const Box3& b) { return Box3{p, p}.meets(b, margin); };
    if (in_box(a_.approx[0], pb_box)) {
      auto point = [&](int j) -> const MPoint& { return mb(j); };
      if (inside(ma[0], pb_box, b_.triangles, b_index_.triangles, -x_world, point, m, x.w, margin)) return true;
    }
    const MPoint& b0 = mb(0);
    if (!in_box(b0.approx, a_index_.box)) return false;
    auto point = [&](int i) -> const MPoint& { return ma[i]; };
    return inside(b0, a_index_.box, a_.triangles, a_index_.triangles, glm::dvec3(0.0), point, m, x.w, margin);
  }

  /// Whether x (in world units) is beyond C(t)'s support along the unit direction n, so outside C(t): n·x above
  /// the largest n·y over (1-t)·A plus the largest over t·B, by more than their rounding. `key` names n (the
  /// superset triangle whose normal it is: two triangles in one plane may face opposite ways): the support is
  /// computed once for each. (A piece on the convex hull of C(t) has its point in front beyond the support of
  /// its own plane: 60% of the kept pieces of torus ⊕ cube, 86% of torus ⊕ W prism, each a full search of
  /// contains() otherwise.)
  bool beyond_support(int key, const glm::dvec3& n, const glm::dvec3& x_world, Probe& q) const {
    if (key >= static_cast<int>(q.support_.size())) q.support_.resize(key + 1, std::nan(""));
    double& h = q.support_[key];
    if (std::isnan(h)) {
      double ha = -HUGE_VAL, hb = -HUGE_VAL;
      for (const glm::dvec3& p : a_.approx) ha = std::max(ha, glm::dot(n, p));
      for (const glm::dvec3& p : minus_tb_) hb = std::max(hb, -glm::dot(n, p));
      h = ha + hb;
    }
    // Each coordinate is within 2^-52 of its magnitude (one rounding: a_'s approximations, t·B's products, x's),
    // each dot product and the sum add a few more: 1e-13 of the magnitudes is far above all of it.
    const double m = a_max_ + tb_max_ + std::max({std::abs(x_world.x), std::abs(x_world.y), std::abs(x_world.z)});
    return glm::dot(n, x_world) > h + 1e-13 * m;
  }


 private:
  // Whether the point p, on no triangle, is inside the closed mesh (triangles over point(i), in a box `box`,
  // their tree in a frame `frame` away): the parity of the crossings of a segment from p to beyond the mesh, in a
  // direction that meets no edge or corner.
  template <class Point>
  bool inside(const MPoint& p, const Box3& box, const std::vector<std::array<int, 3>>& tris, const BoxIndex& index,
              const glm::dvec3& frame, const Point& point, double m, const Int& w, double margin) const {
    double reach = 0;
    for (int k = 0; k < 8; ++k) {
      const glm::dvec3 corner{k & 1 ? box.hi.x : box.lo.x, k & 2 ? box.hi.y : box.lo.y, k & 4 ? box.hi.z : box.lo.z};
      reach = std::max(reach, glm::length(corner - p.approx));
    }
    static const int kDirections[][3] = {{7919, 10472, 12997},
                                         {-15485, 32452, 49979},
                                         {86028, -17942, 20380},
                                         {-27560, -37358, 47288},
                                         {96174, 11904, -14003}};
    for (const auto& d : kDirections) {
      const glm::dvec3 dir(d[0], d[1], d[2]);
      const double scale = std::ceil(2 * reach / glm::length(dir)) + 1;
      const glm::dvec3 grid_step = glm::round(std::ldexp(scale, -e_) * dir);  // in the grid's units (times w)
      const IVec far_exact = p.value() + w * rounded(grid_step);
      const MPoint far{&far_exact, p.approx + std::ldexp(1.0, e_) * grid_step};
      const double mf = m + 2 * std::ldexp(1.0, e_) * glm::length(grid_step);
      int crossings = 0;
      const bool blocked = index.find_on_segment(p.approx + frame, far.approx + frame, margin, [&](int i) {
        const auto& t = tris[i];
        const MPoint &a = point(t[0]), &b = point(t[1]), &c = point(t[2]);
        const int op = orient(a, b, c, p, mf), of = orient(a, b, c, far, mf);
        if (of == 0) return true;
        if (op == 0 || op == of) return false;  // p off every triangle: on its plane it starts beside it
        const int s1 = orient(p, far, a, b, mf), s2 = orient(p, far, b, c, mf), s3 = orient(p, far, c, a, mf);
        if (s1 == 0 || s2 == 0 || s3 == 0) return (s1 >= 0 && s2 >= 0 && s3 >= 0) || (s1 <= 0 && s2 <= 0 && s3 <= 0);
        if ((s1 > 0) == (s2 > 0) && (s2 > 0) == (s3 > 0)) ++crossings;
        return false;
      });
      if (!blocked) return crossings % 2 == 1;
    }
    throw GeometryError(GeometryProblem::kUnresolvable, "no ray direction avoids the mesh's edges");
  }

  Solid a_, b_;
  std::vector<IVec> tb_;
  std::vector<glm::dvec3> minus_tb_;  // -t·B in double: the frame of b_index_
  MeshIndex a_index_, b_index_;
  std::vector<MPoint> ma_;  // (1-t)·A's points for an x with denominator 1
  double a_max_ = 0, tb_max_ = 0;
  int e_ = 0, shift_ = 0;
};

// ---- cutting the superset ----

// The points the cutting of one triangle makes, while it is cut (in a thread of its own: solve): numbered on
// from the cutter's points, and kept apart until Cutter::append_cuts adds them in the triangles' order, so that
// the numbering is the same with any number of threads.
struct TriangleCuts {
  std::vector<HPoint> points;
  std::vector<std::array<int, 3>> on;   // the planes each was made on
  std::unordered_map<int, Line> lines;  // of the triangle's plane with others (Cutter::line)
};

struct Piece {  // a convex polygon in its triangle's plane
  int triangle;
  std::vector<int> v;    // points, counter-clockwise seen from the front
  std::vector<int> sup;  // sup[i]: the plane that holds the edge v[i] -> v[i + 1] (with the triangle's plane)
  TriangleCuts* cuts = nullptr;  // while the triangle is cut: where the points past the cutter's are
};

class Cutter {
 public:
  /// planes, plane_no: each triangle's plane and its number (numbered_triangles); weld: the fraction of the size
  /// welded (kWeld, or less with exact sums: see solve)
  Cutter(std::vector<IVec> grid, int exponent, const std::vector<MeshTriangle>& tris, std::vector<Plane> planes,
         std::vector<int> plane_no, double weld)
      : grid_(std::move(grid)), planes_(std::move(planes)), tris_(tris), plane_no_(std::move(plane_no)),
        exponent_(exponent) {
    Box3 all;
    // Points and planes are large (four integers of 512 bits inside): reserved, not copied as the vectors grow
    // (that and the fresh pages it touched were a tenth of the time), the cut points (append_cuts) by a guess of
    // 8 a triangle: reserving them only once append_cuts knows their number made the float32 torus ⊕ cube 25%
    // slower (measured, in one thread and two; not understood).
    planes_.reserve(4 * tris_.size()), points_.reserve(grid_.size() + 8 * tris_.size());
    if (planes_.size() != tris_.size()) throw std::logic_error("Cutter: one plane per triangle");
    for (const IVec& p : grid_) points_.push_back(point(p)), all.add(points_.back().approx);
    weld_ = weld * glm::length(all.hi - all.lo), margin_ = 1e-9 * glm::length(all.hi - all.lo);
    for (const MeshTriangle& t : tris_) {
      Box3 box;
      for (int v : t.v) box.add(points_[v].approx);
      boxes_.push_back(box);
    }
    index_ = BoxIndex(boxes_);
    corner_planes_.resize(grid_.size());
    for (size_t i = 0; i < tris_.size(); ++i)
      for (int v : tris_[i].v) corner_planes_[v].push_back(plane_no_[i]);
    for (auto& c : corner_planes_) std::sort(c.begin(), c.end()), c.erase(std::unique(c.begin(), c.end()), c.end());
    // The planes through each edge, across the triangle's plane along the normal's largest axis (by the
    // doubles: it is at least 1/√3 of the unit normal, far from 0); each triangle's on its own, in threads.
    const size_t n = tris_.size();
    planes_.resize(4 * n), edge_planes_.resize(3 * n), in_plane_.resize(3 * n);
    in_threads(n, 64, 512, [&](size_t i) {
      const glm::dvec3 u = glm::abs(planes_[i].unit);
      const int axis = u.x >= u.y && u.x >= u.z ? 0 : u.y >= u.z ? 1 : 2;
      for (size_t k = 0; k < 3; ++k) {
        const size_t e = 3 * i + k;
        edge_planes_[e] = static_cast<int>(n + e);
        planes_[n + e] = plane_along(grid_[tris_[i].v[k]], grid_[tris_[i].v[(k + 1) % 3]], axis);
        // its distances, seen in the triangle's plane, are shorter by the sine of the angle between the two
        const double cosine = glm::dot(planes_[n + e].unit, planes_[i].unit);
        in_plane_[e] = 1 / std::sqrt(std::max(1 - cosine * cosine, 1e-300));
      }
    });
  }

  int exponent() const { return exponent_; }
  double weld() const { return weld_; }  ///< in the grid's units
  double margin() const { return margin_; }  ///< 1e-9 of the size, in the grid's units
  const Plane& plane_of(int id) const { return planes_[id]; }
  /// Point `id`, of the cutter or (while a triangle is cut) of the triangle's `cuts`.
  const HPoint& point_of(int id, const TriangleCuts* cuts = nullptr) const {
    const int own = static_cast<int>(points_.size());
    return cuts == nullptr || id < own ? points_[id] : cuts->points[id - own];
  }
  int edge_plane(int t, int k) const { return edge_planes_[3 * t + k]; }
  /// Triangles t and u lie in one plane (exactly).
  bool same_plane(int t, int u) const { return plane_no_[t] == plane_no_[u]; }
  size_t num_points() const { return points_.size(); }

  /// Adds the points of each triangle's cutting (in the triangles' order) and renumbers its pieces' points.
  void append_cuts(std::vector<TriangleCuts>& made, std::vector<std::vector<Piece>>& pieces) {
    const int grid = static_cast<int>(grid_.size());
    size_t total = points_.size();
    for (const TriangleCuts& m : made) total += m.points.size();
    points_.reserve(total), on_.reserve(total - grid);
    for (size_t t = 0; t < made.size(); ++t) {
      const int shift = static_cast<int>(points_.size()) - grid;
      for (Piece& piece : pieces[t]) {
        for (int& v : piece.v)
          if (v >= grid) v += shift;
        piece.cuts = nullptr;
      }
      for (HPoint& p : made[t].points) points_.push_back(std::move(p));
      on_.insert(on_.end(), made[t].on.begin(), made[t].on.end());
      made[t] = {};
    }
  }

  /// Triangle t as one piece.
  std::vector<Piece> whole(int t, TriangleCuts* cuts = nullptr) const {
    return {{t,
             {tris_[t].v[0], tris_[t].v[1], tris_[t].v[2]},
             {edge_plane(t, 0), edge_plane(t, 1), edge_plane(t, 2)},
             cuts}};
  }

  /// The pieces (of one triangle) cut by the planes `cuts` (plane ids); `made` holds the points made on the
  /// triangle's edges so far, (edge plane, cut plane) -> point, so that neighbouring pieces share them.
  std::vector<Piece> cut(std::vector<Piece> pieces, const std::vector<int>& cuts,
                         std::map<std::array<int, 2>, int>& made) const {
    std::vector<int> s;  // the sides of one piece's points
    std::vector<Piece> next;
    for (int c : cuts) {
      progress_tick(pieces.size());  // a unit: one piece against one plane
      next.clear(), next.reserve(pieces.size() + 1);
      for (Piece& piece : pieces) {
        s.resize(piece.v.size());
        bool pos = false, neg = false;
        for (size_t i = 0; i < s.size(); ++i)
          s[i] = side_of(c, piece.v[i], piece.cuts), pos |= s[i] > 0, neg |= s[i] < 0;
        if (!pos || !neg || thin_side(piece, s, c) || !reaches(piece, s, c)) {
          next.push_back(std::move(piece));
          continue;
        }
        for (int keep : {1, -1}) {
          Piece part = clip(piece, s, keep, c, made);
          if (part.v.size() >= 3) next.push_back(std::move(part));
        }
      }
      std::swap(pieces, next);
    }
    return pieces;
  }

  // side(plane c, point v), 0 without arithmetic when v is known to be on c: a corner of the triangle or edge
  // that c is the plane of or of a triangle in the same plane, or a point made on c or on such a triangle's plane.
  int side_of(int c, int v, const TriangleCuts* cuts = nullptr) const {
    const int grid = static_cast<int>(grid_.size()), tri_planes = static_cast<int>(tris_.size());
    if (v < grid) {
      if (c < tri_planes) {
        if (std::binary_search(corner_planes_[v].begin(), corner_planes_[v].end(), plane_no_[c])) return 0;
      } else {
        const auto& t = tris_[(c - tri_planes) / 3].v;
        const int k = (c - tri_planes) % 3;
        if (v == t[k] || v == t[(k + 1) % 3]) return 0;
      }
    } else {
      const int own = static_cast<int>(points_.size());
      const auto& on = cuts == nullptr || v < own ? on_[v - grid] : cuts->on[v - own];
      if (on[0] == c || on[1] == c || on[2] == c) return 0;
      if (c < tri_planes)
        for (int k : on)
          if (k < tri_planes && plane_no_[k] == plane_no_[c]) return 0;
    }
    return side(planes_[c], point_of(v, cuts));
  }

 private:
  // One side of plane c holds only points within the weld of it: the part there would be a sliver that join()
  // welds away (see sliver()), so the piece is not split.
  bool thin_side(const Piece& piece, const std::vector<int>& s, int c) const {
    const Plane& h = planes_[c];
    const int tri_planes = static_cast<int>(tris_.size());
    const double scale = c < tri_planes ? 1.0 : in_plane_[c - tri_planes];  // distances in the piece's plane
    double above = 0, below = 0;
    for (size_t i = 0; i < s.size(); ++i) {
      const double d = scale * (glm::dot(h.unit, point_of(piece.v[i], piece.cuts).approx) + h.offset);
      if (s[i] > 0) above = std::max(above, d);
      if (s[i] < 0) below = std::max(below, -d);
    }
    return weld_ > 0 && (above <= weld_ || below <= weld_);
  }

  // Whether what plane c stands for in the piece's plane may cross the piece: the triangle whose plane c is, or
  // the edge whose edge plane it is, may meet the piece's chord along c (s: the piece's points' sides of c). A
  // piece that nothing crosses inside has one region in front of it, so only those pieces are split: the
  // others are left whole (decided on the approximations, with a margin, so that a doubtful case splits).
  bool reaches(const Piece& piece, const std::vector<int>& s, int c) const {
    const Plane& h = planes_[c];
    glm::dvec3 end[2];
    int ends = 0;
    const size_t n = piece.v.size();
    for (size_t i = 0; i < n && ends < 2; ++i) {
      const glm::dvec3& p = point_of(piece.v[i], piece.cuts).approx;
      if (s[i] == 0) {
        end[ends++] = p;
        continue;
      }
      const size_t j = (i + 1) % n;
      if (s[i] * s[j] >= 0) continue;
      const glm::dvec3& q = point_of(piece.v[j], piece.cuts).approx;
      const double dp = glm::dot(h.unit, p) + h.offset, dq = glm::dot(h.unit, q) + h.offset;
      // Clamped: near the plane the doubles' signs may differ from the exact ones, the point stays on the edge.
      const double f = dp != dq ? dp / (dp - dq) : 0.5;
      end[ends++] = p + std::clamp(f, 0.0, 1.0) * (q - p);
    }
    if (ends < 2) return true;
    const int tri_planes = static_cast<int>(tris_.size());
    if (c >= tri_planes) {  // an edge plane: the chord and the edge on one line
      const auto& t = tris_[(c - tri_planes) / 3].v;
      const int k = (c - tri_planes) % 3;
      const glm::dvec3 &a = points_[t[k]].approx, &b = points_[t[(k + 1) % 3]].approx;
      if (!(glm::length(b - a) > 0)) return true;
      const glm::dvec3 u = glm::normalize(b - a);
      const double e0 = glm::dot(end[0] - a, u), e1 = glm::dot(end[1] - a, u), len = glm::dot(b - a, u);
      return !(std::max(e0, e1) < -margin_ || std::min(e0, e1) > len + margin_);  // NaN: split
    }
    // A triangle's plane: the chord and the triangle in it, apart along one of the four in-plane axes.
    const auto& t = tris_[c].v;
    const glm::dvec3 tri[3] = {points_[t[0]].approx, points_[t[1]].approx, points_[t[2]].approx};
    const glm::dvec3 axes[4] = {glm::cross(h.unit, tri[1] - tri[0]), glm::cross(h.unit, tri[2] - tri[1]),
                                glm::cross(h.unit, tri[0] - tri[2]), glm::cross(h.unit, end[1] - end[0])};
    for (const glm::dvec3& axis : axes) {
      const double len = glm::length(axis);
      if (len == 0) continue;
      const glm::dvec3 w = axis / len;
      const double t0 = glm::dot(w, tri[0]), t1 = glm::dot(w, tri[1]), t2 = glm::dot(w, tri[2]);
      const double c0 = glm::dot(w, end[0]), c1 = glm::dot(w, end[1]);
      if (std::min(c0, c1) > std::max({t0, t1, t2}) + margin_ || std::max(c0, c1) < std::min({t0, t1, t2}) - margin_)
        return false;
    }
    return true;
  }

  // The line of triangle t's plane and plane `sup` (made once for all the points on it).
  const Line& line(int t, int sup, TriangleCuts& cuts) const {
    auto& lines = cuts.lines;
    auto it = lines.find(sup);
    if (it == lines.end()) it = lines.emplace(sup, line_of(planes_[t], planes_[sup])).first;
    return it->second;
  }

  // The part of `piece` on side `keep` of plane c (s: its points' sides).
  Piece clip(const Piece& piece, const std::vector<int>& s, int keep, int c,
             std::map<std::array<int, 2>, int>& made) const {
    Piece out{piece.triangle, {}, {}, piece.cuts};
    const size_t n = piece.v.size();
    out.v.reserve(n + 1), out.sup.reserve(n + 1);
    for (size_t i = 0; i < n; ++i) {
      const size_t j = (i + 1) % n;
      const int si = s[i] * keep, sj = s[j] * keep;
      if (si >= 0) out.v.push_back(piece.v[i]), out.sup.push_back(si == 0 && sj < 0 ? c : piece.sup[i]);
      if (si * sj < 0) {  // the edge crosses the plane: its point there
        const std::array<int, 2> key{piece.sup[i], c};
        auto it = made.find(key);
        if (it == made.end()) {
          TriangleCuts& cuts = *piece.cuts;
          cuts.points.push_back(meet_on(line(piece.triangle, piece.sup[i], cuts), planes_[c]));
          cuts.on.push_back({piece.triangle, piece.sup[i], c});
          it = made.emplace(key, static_cast<int>(points_.size() + cuts.points.size()) - 1).first;
        }
        out.v.push_back(it->second), out.sup.push_back(si > 0 ? c : piece.sup[i]);
      }
    }
    return out;
  }

 public:
  std::vector<IVec> grid_;
  std::vector<HPoint> points_;
  std::vector<std::array<int, 3>> on_;  // the planes each point past the grid's was made on
  std::vector<Plane> planes_;
  std::vector<Box3> boxes_;
  BoxIndex index_;  // of boxes_
  std::vector<int> edge_planes_;
  std::vector<double> in_plane_;  // of each edge plane: 1 / the sine of its angle with its triangle's plane
  const std::vector<MeshTriangle>& tris_;
  std::vector<int> plane_no_;                   // of each triangle (numbered_triangles)
  std::vector<std::vector<int>> corner_planes_;  // of each grid point: the plane numbers of its triangles, sorted
  int exponent_ = 0;
  double margin_ = 0;  // for reaches(): far above the approximations' errors, far below any face
  double weld_ = 0;    // for thin_side(): kWeld of the size
};

// The superset's corners at t exactly, (1-t)·v0 + t·v1 = v0 - t·v0 + t·v1, as integers on the grid of 2^exponent.
std::vector<IVec> exact_positions(const Combination& c, double t, int& exponent) {
  const int m = c.num_vertices();
  exponent = 0;
  bool any = false;
  auto lower = [&](int e) { exponent = any ? std::min(exponent, e) : e, any = true; };
  for (int v = 0; v < m; ++v)
    for (int k = 0; k < 3; ++k) {
      if (const double x = c.controls[v][k]; x != 0) lower(low_exponent(x)), lower(low_exponent(x) + low_exponent(t));
      if (const double y = c.controls[m + v][k]; y != 0) lower(low_exponent(y) + low_exponent(t));
    }
  std::vector<IVec> out(m);
  in_threads(m, 64, 512, [&](size_t v) {
    const glm::dvec3 &a = c.controls[v], &b = c.controls[m + v];
    for (int k = 0; k < 3; ++k) {
      Int& o = k == 0 ? out[v].x : k == 1 ? out[v].y : out[v].z;
      o = on_grid(a[k], exponent) - product_on_grid(t, a[k], exponent) + product_on_grid(t, b[k], exponent);
    }
  });
  return out;
}

// The axis along which the (non-degenerate) triangle a b c is seen in 2D: where its normal is largest, from
// the doubles when they tell (any axis within a factor of the largest one will do), exactly otherwise.
int plane_axis(const MPoint& a, const MPoint& b, const MPoint& c) {
  const glm::dvec3 e = b.approx - a.approx, f = c.approx - a.approx, n = glm::abs(glm::cross(e, f));
  if (std::max({n.x, n.y, n.z}) > 1e-6 * glm::length(e) * glm::length(f))
    return n.x >= n.y && n.x >= n.z ? 0 : n.y >= n.z ? 1 : 2;
  return largest_axis(a.value(), b.value(), c.value());
}

// Closed triangles meet: they have a corner in common, or an edge of one meets the other (orientations decided
// on the approximations first, every coordinate below m in magnitude: see orient(MPoint)). One's corners all
// strictly on one side of the other's plane is the common answer, found first; each corner's side of the other's
// plane is found once and used for its edges. A pair in one plane counts as meeting without a look in the plane:
// such pairs are flat (flat_pair) and cut by the flat rules whether they meet or not (plan_cuts).
bool triangles_meet(const std::vector<MPoint>& p, const std::array<int, 3>& t, const std::array<int, 3>& u, double m) {
  for (int i : t)  // a corner in common: they meet there (neighbours in the mesh, most pairs)
    if (i == u[0] || i == u[1] || i == u[2]) return true;
  int of_t[3], of_u[3];  // t's corners about u's plane, u's about t's
  auto apart = [&](const std::array<int, 3>& of, const std::array<int, 3>& by, int* s) {
    for (int k = 0; k < 3; ++k) {
      s[k] = orient(p[by[0]], p[by[1]], p[by[2]], p[of[k]], m);
      if (s[k] == 0 || (k > 0 && s[k] != s[0])) {
        for (int r = k + 1; r < 3; ++r) s[r] = orient(p[by[0]], p[by[1]], p[by[2]], p[of[r]], m);
        return false;
      }
    }
    return true;
  };
  if (apart(u, t, of_u) || apart(t, u, of_t)) return false;
  if (of_u[0] == 0 && of_u[1] == 0 && of_u[2] == 0) return true;  // (meeting_pairs finds most such pairs first)
  // Edge r s (its ends' sides sr, ss of the other's plane) against triangle `by`.
  auto edge_meets = [&](int r, int s, int sr, int ss, const std::array<int, 3>& by) {
    if (sr * ss > 0) return false;
    const MPoint &a = p[by[0]], &b = p[by[1]], &c = p[by[2]];
    if (sr == 0 && ss == 0)
      return meets_2d(plane_axis(a, b, c), p[r].value(), p[s].value(), a.value(), b.value(), c.value());
    const int s1 = orient(p[r], p[s], a, b, m), s2 = orient(p[r], p[s], b, c, m), s3 = orient(p[r], p[s], c, a, m);
    return (s1 >= 0 && s2 >= 0 && s3 >= 0) || (s1 <= 0 && s2 <= 0 && s3 <= 0);
  };
  for (int k = 0; k < 3; ++k)
    if (edge_meets(t[k], t[(k + 1) % 3], of_t[k], of_t[(k + 1) % 3], u) ||
        edge_meets(u[k], u[(k + 1) % 3], of_u[k], of_u[(k + 1) % 3], t))
      return true;
  return false;
}

// ---- which pieces are on the boundary ----

// The exact mean of a convex piece's corners, when three of them are not on one line (false when none are).
bool mean_point(const Cutter& cut, const Piece& piece, HPoint& out) {
  const size_t n = piece.v.size();
  const HPoint& a = cut.point_of(piece.v[0], piece.cuts);
  for (size_t j = 1; j + 1 < n; ++j) {
    const HPoint& b = cut.point_of(piece.v[j], piece.cuts);
    const IVec ab = a.w * b.p - b.w * a.p;
    for (size_t k = j + 1; k < n; ++k) {
      const HPoint& c = cut.point_of(piece.v[k], piece.cuts);
      const IVec x = cross(ab, a.w * c.p - c.w * a.p);
      if (x.x == 0 && x.y == 0 && x.z == 0) continue;
      IVec sum = a.p;
      Int w = a.w;
      for (size_t i = 1; i < n; ++i) {
        const HPoint& q = cut.point_of(piece.v[i], piece.cuts);
        sum = q.w * sum + w * q.p, w *= q.w;
      }
      out = point(sum, Int(static_cast<long>(n)) * w);
      return true;
    }
  }
  return false;
}

// Whether x is strictly inside the convex piece (x on its plane): on the inner side of the plane through each
// edge, the side its other corners are on.
bool strictly_inside(const Cutter& cut, const Piece& piece, const HPoint& x) {
  const size_t n = piece.v.size();
  for (size_t i = 0; i < n; ++i) {
    const Plane& edge = cut.plane_of(piece.sup[i]);
    int inner = 0;
    for (size_t k = 2; k < n && inner == 0; ++k) inner = side(edge, cut.point_of(piece.v[(i + k) % n], piece.cuts));
    if (inner == 0 || side(edge, x) != inner) return false;
  }
  return true;
}

// A point strictly inside the piece, exactly on its plane, with a small denominator: the mean of the corners'
// approximations with its two coordinates across the normal's largest one rounded to the grid, the third solved
// from the plane (denominator that normal coordinate). Every piece wider than a few grid steps has one; for
// the others, the exact mean of the corners (whose denominator is the product of the corners'). False when the
// piece has no area.
bool interior_point(const Cutter& cut, const Piece& piece, HPoint& out) {
  const Plane& h = cut.plane_of(piece.triangle);
  glm::dvec3 mean(0.0);
  for (int v : piece.v) mean += cut.point_of(v, piece.cuts).approx;
  mean /= static_cast<double>(piece.v.size());
  const glm::dvec3 u = glm::abs(h.unit);
  const int k = u.x >= u.y && u.x >= u.z ? 0 : u.y >= u.z ? 1 : 2, i = (k + 1) % 3, j = (k + 2) % 3;
  const Int* n[3] = {&h.n.x, &h.n.y, &h.n.z};
  Int xi = nearest_integer(mean[i]), xj = nearest_integer(mean[j]);
  Int xk = -(h.d + *n[i] * xi + *n[j] * xj);
  const Int w = *n[k];
  IVec p;
  Int* q[3] = {&p.x, &p.y, &p.z};
  *q[i] = w * xi, *q[j] = w * xj, *q[k] = std::move(xk);
  out = point(std::move(p), w);
  if (strictly_inside(cut, piece, out)) return true;
  return mean_point(cut, piece, out);
}

// The sign of d·(a × b) for vectors known to within absolute errors ed, ea, eb, or 0 when the double product
// cannot tell (errors bounded to first order, times 4 for the rest and the products' rounding).
int filtered_det(const glm::dvec3& d, const glm::dvec3& a, const glm::dvec3& b, double ed, double ea, double eb) {
  const double det = glm::dot(d, glm::cross(a, b));
  const double ld = glm::length(d), la = glm::length(a), lb = glm::length(b);
  const double err = 4 * (ed * la * lb + ld * ea * lb + ld * la * eb + ed * ea * lb + ed * la * eb + ld * ea * eb +
                          ed * ea * eb + 1e-15 * ld * la * lb);
  return det > err ? 1 : det < -err ? -1 : 0;
}

double rounding_of(const glm::dvec3& p) { return 1e-15 * (std::abs(p.x) + std::abs(p.y) + std::abs(p.z)); }

// The segment from c (inside the piece) to x (in front of its plane) meets no other triangle but at c.
// Triangles flat with the piece's (`flat`, sorted) are the piece's plane: they do not count. When one is in the
// way, `at` gets about where along the segment its plane crosses it (from the doubles: a hint, not a decision).
bool clear_between(const Cutter& cut, const Piece& piece, const HPoint& c, const HPoint& x, double slack,
                   const std::vector<int>& flat, double& at) {
  const glm::dvec3 dd = x.approx - c.approx;
  const double ec = rounding_of(c.approx), ed = rounding_of(x.approx) + ec;
  IVec d;  // along the segment, times c.w·x.w: made when a sign needs it
  bool have_d = false;
  return !cut.index_.find_on_segment(c.approx, x.approx, slack, [&](int u) {  // true: u is in the way
    if (u == piece.triangle || std::binary_search(flat.begin(), flat.end(), u)) return false;
    const Plane& other = cut.plane_of(u);
    const int sx = side(other, x), sc = side(other, c);
    if (sx == 0) return true;
    if (sc == 0 || sc == sx) return false;  // on it only at c, or not at all
    const auto& t = cut.tris_[u].v;
    int s[3];
    for (int k = 0; k < 3; ++k) {  // the line through c along d about the triangle's edges
      const glm::dvec3 &pa = cut.point_of(t[k]).approx, &pb = cut.point_of(t[(k + 1) % 3]).approx;
      s[k] = filtered_det(dd, pa - c.approx, pb - c.approx, ed, rounding_of(pa) + ec, rounding_of(pb) + ec);
      if (s[k] != 0) continue;
      if (!have_d) d = c.w * x.p - x.w * c.p, have_d = true;
      const IVec a = c.w * cut.grid_[t[k]] - c.p, b = c.w * cut.grid_[t[(k + 1) % 3]] - c.p;
      s[k] = sign(dot(d, cross(a, b)));
    }
    const bool in_the_way = (s[0] >= 0 && s[1] >= 0 && s[2] >= 0) || (s[0] <= 0 && s[1] <= 0 && s[2] <= 0);
    if (in_the_way) {
      const double dc = glm::dot(other.unit, c.approx) + other.offset;
      const double dx = glm::dot(other.unit, x.approx) + other.offset;
      at = dc != dx ? std::clamp(dc / (dc - dx), 0.0, 1.0) : 1.0;
    }
    return in_the_way;
  });
}

// Whether the region of space just in front of the piece is inside C(t) (see the top of the file): x = c + λ·n
// for the piece's interior point c and its plane's normal n, with λ = 2^-j made smaller until the segment c..x
// meets no other triangle but at c: halved, or at once to half of where what was in the way crossed it (on
// float32 data, faces 1e-8 of the size in front of a piece took 27 halvings, two segment tests each).
bool front_inside(const Cutter& cut, const Piece& piece, const HPoint& c, const Membership& member, Probe& probe,
                  const std::vector<int>& flat) {
  const Plane& own = cut.plane_of(piece.triangle);
  double size = 0;
  for (int v : piece.v) size = std::max(size, glm::length(cut.point_of(v).approx - c.approx));
  size = std::max(size, 1e-15 * glm::length(c.approx) + 1e-300);  // a piece narrower than the rounding of doubles
  const int shift = std::max(0, max_bits(own.n) - 900);  // n·2^-shift fits a double (n itself may not)
  const glm::dvec3 normal{to_double(own.n.x, shift), to_double(own.n.y, shift), to_double(own.n.z, shift)};
  const double length = std::ldexp(glm::length(normal), shift);
  const double slack = 1e-12 * glm::length(c.approx) + 1e-9 * size;  // of the approximations, for the boxes
  // The doubles' resolution at c in grid units: a grid point found from them may be that far from x. (Float32
  // data's exact sums put points 1e48 grid steps from the origin: a blocked grid point sent h below what the
  // doubles resolve, and x itself, tried only within 1024 grid steps, never was.)
  const double resolution =
      std::max(1.0, 0x1p-52 * std::max({std::abs(c.approx.x), std::abs(c.approx.y), std::abs(c.approx.z)}));
  auto inside = [&](const HPoint& x) {  // the first test settles most points on the convex hull of C(t)
    const glm::dvec3 world = std::ldexp(1.0, cut.exponent()) * x.approx;
    return !member.beyond_support(piece.triangle, own.unit, world, probe) &&
           member.contains(x, world, probe);
  };
  double h = 0.5 * size;
  for (int attempt = 0; attempt < 80; ++attempt) {
    const int j = static_cast<int>(std::ceil(std::log2(length / h)));
    // A grid point near x = c + 2^-j·n is cheaper to test than x itself: try it first (found from the doubles:
    // any grid point will do that is ahead and clear); x only where rounding to the grid moves it by a visible
    // part of h (within 1024 times the resolution), or puts it behind the plane.
    const HPoint xi = point(rounded(c.approx + std::ldexp(1.0, shift - j) * normal));
    double at = 1;
    const bool ahead = side(own, xi) > 0;
    if (ahead && clear_between(cut, piece, c, xi, slack, flat, at)) return inside(xi);
    if (!ahead || h < 1024 * resolution) {
      const HPoint x = j >= 0 ? point(Int(c.p.x << j) + c.w * own.n.x, Int(c.p.y << j) + c.w * own.n.y,
                                      Int(c.p.z << j) + c.w * own.n.z, Int(c.w << j))
                              : point(c.p + Int(c.w << -j) * own.n, c.w);
      if (clear_between(cut, piece, c, x, slack, flat, at)) return inside(x);
    }
    h *= std::clamp(0.5 * at, 0x1p-40, 0.5);
    if (!(h > 1e-60 * size)) break;  // (the halvings alone stopped at 2^-80)
  }
  throw GeometryError(GeometryProblem::kUnresolvable,
                      "a piece of the superset could not be classified (no clear point in front of it)");
}

bool same_point(const HPoint& a, const HPoint& b) {
  // Each approximation is within a few roundings (1e-16) of its own coordinate: apart by far more, not equal.
  for (int k = 0; k < 3; ++k)
    if (std::abs(a.approx[k] - b.approx[k]) > 1e-13 * (std::abs(a.approx[k]) + std::abs(b.approx[k]))) return false;
  return a.p.x * b.w == b.p.x * a.w && a.p.y * b.w == b.p.y * a.w && a.p.z * b.w == b.p.z * a.w;
}

// c strictly between a and b on the segment a b.
bool strictly_between(const HPoint& a, const HPoint& b, const HPoint& c) {
  const IVec ab = a.w * b.p - b.w * a.p, ac = a.w * c.p - c.w * a.p;
  // ab × ac = 0, one coordinate at a time (the numbers are long: most points off the line fail the first)
  if (ab.y * ac.z != ab.z * ac.y || ab.z * ac.x != ab.x * ac.z || ab.x * ac.y != ab.y * ac.x) return false;
  return sign(dot(ab, ac)) > 0 && sign(dot(ab, c.w * b.p - b.w * c.p)) > 0;
}

// The sign of (q - p)·(b - a): 1 when q is farther than p along the direction from a to b.
int farther_along(const HPoint& a, const HPoint& b, const HPoint& p, const HPoint& q) {
  return sign(dot(a.w * b.p - b.w * a.p, p.w * q.p - q.w * p.p));
}

// Two ends as one key (from in the high half).
std::uint64_t edge_key(int from, int to) { return std::uint64_t(from) << 32 | std::uint32_t(to); }

// The kept pieces as one mesh: equal points merged (exactly), every point that lies inside another piece's edge
// put into that edge, so that pieces meet edge to edge.
struct Joined {
  std::vector<int> points;              // merged point -> a point of the cutter
  std::vector<std::vector<int>> faces;  // merged points
  std::vector<int> triangles;           // the superset triangle of each face
};

// Equal points (exactly) as one: `reps` gets one point of the cutter per place; the result sends each of `used`
// (sorted) to its place, indexed by the cutter's point (-1 for the others). Points are bucketed by their
// approximations in cells of `cell` and compared exactly with the points of their cell, and of a neighbouring
// cell only where they lie within the approximations' rounding (far below a cell: 1e-12 of the magnitudes) of
// the side between: equal points' approximations are no farther apart.
std::vector<int> merge_equal(const Cutter& cut, const std::vector<int>& used, const Box3& all, double cell,
                             std::vector<int>& reps) {
  using Key = std::array<std::int64_t, 3>;
  struct Hash {
    size_t operator()(const Key& k) const {
      return static_cast<size_t>(k[0] * 73856093 ^ k[1] * 19349663 ^ k[2] * 83492791);
    }
  };
  std::unordered_map<Key, std::vector<int>, Hash> cells;
  std::vector<int> merged(used.empty() ? 0 : used.back() + 1, -1);  // used is sorted
  for (int v : used) {
    const HPoint& p = cut.point_of(v);
    const glm::dvec3 q = (p.approx - all.lo) / cell;
    const Key home{static_cast<std::int64_t>(q.x), static_cast<std::int64_t>(q.y), static_cast<std::int64_t>(q.z)};
    const double near = 1e-6 + 1e-12 * (std::abs(p.approx.x) + std::abs(p.approx.y) + std::abs(p.approx.z)) / cell;
    int lo[3], hi[3];  // the cells to look in along each axis: home, and a neighbour where p is near its side
    for (int k = 0; k < 3; ++k) {
      const double f = q[k] - static_cast<double>(home[k]);
      lo[k] = f < near ? -1 : 0, hi[k] = f > 1 - near ? 1 : 0;
    }
    int found = -1;
    for (int dx = lo[0]; dx <= hi[0] && found < 0; ++dx)
      for (int dy = lo[1]; dy <= hi[1] && found < 0; ++dy)
        for (int dz = lo[2]; dz <= hi[2] && found < 0; ++dz) {
          auto it = cells.find({home[0] + dx, home[1] + dy, home[2] + dz});
          if (it == cells.end()) continue;
          for (int m : it->second)
            if (same_point(cut.point_of(reps[m]), p)) {
              found = m;
              break;
            }
        }
    if (found < 0) {
      found = static_cast<int>(reps.size());
      reps.push_back(v);
      cells[home].push_back(found);
    }
    merged[v] = found;
  }
  return merged;
}

// Whether a polygon (corners in order, convex up to its points on straight sides) is no wider than `tol`
// somewhere across: all its corners within tol of the line of one of its sides. The weld then puts its far
// corners on that side (join's points on an edge), and it closes up.
bool narrower_than(const std::vector<glm::dvec3>& corners, double tol) {
  const size_t n = corners.size();
  for (size_t i = 0; i < n; ++i) {
    const glm::dvec3 &a = corners[i], d = corners[(i + 1) % n] - a;
    const double length = glm::length(d);
    if (!(length > tol)) continue;
    double widest = 0;
    for (const glm::dvec3& c : corners) widest = std::max(widest, glm::length(glm::cross(c - a, d)) / length);
    if (widest <= tol) return true;
  }
  return false;
}

// The loop without its spikes: where it runs out to a point and straight back (a, b, a), b dropped (and the
// second a). The weld makes them at the tip of a needle narrower than it: the points near the tip are within the
// weld of both of its sides, so both take them. Each spike is one use of an edge either way, in one face.
std::vector<int> without_spikes(const std::vector<int>& loop) {
  std::vector<int> out;
  for (int v : loop) {
    if (!out.empty() && out.back() == v) continue;
    if (out.size() >= 2 && out[out.size() - 2] == v) {
      out.pop_back();
      continue;
    }
    out.push_back(v);
  }
  size_t first = 0;  // and where the loop closes: out[first..] is the loop
  while (out.size() - first >= 3) {
    if (out.back() == out[first] || out[out.size() - 2] == out[first]) out.pop_back();
    else if (out[first + 1] == out.back()) ++first;
    else break;
  }
  return {out.begin() + static_cast<std::ptrdiff_t>(first), out.end()};
}

// (Over 60 lines: the weld, the joining of edges and the sliver test share one numbering of the points.)
Joined join(const Cutter& cut, const std::vector<Piece>& kept, double tol) {
  std::vector<char> in_use(cut.num_points(), 0);
  for (const Piece& piece : kept)
    for (int v : piece.v) in_use[v] = 1;
  std::vector<int> used;  // sorted
  for (size_t v = 0; v < in_use.size(); ++v)
    if (in_use[v]) used.push_back(static_cast<int>(v));
  Box3 all;
  for (int v : used) all.add(cut.point_of(v).approx);
  const double cell = std::max(1e-7 * glm::length(all.hi - all.lo), 1e-300);
  Joined out;
  std::vector<int> merged = merge_equal(cut, used, all, cell, out.points);
  // Points closer than `tol` welded (see general_boundary: the cracks of faces bent by rounding); none at 0.
  std::vector<int> root(out.points.size());
  for (size_t i = 0; i < root.size(); ++i) root[i] = static_cast<int>(i);
  auto find = [&](int i) {
    while (root[i] != i) i = root[i] = root[root[i]];
    return i;
  };
  if (tol > 0) {
    std::vector<int> order(out.points.size());
    for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
    auto PX = [&](int m) { return cut.point_of(out.points[m]).approx; };
    std::sort(order.begin(), order.end(), [&](int i, int j) { return PX(i).x < PX(j).x; });
    for (size_t i = 0; i < order.size(); ++i)
      for (size_t j = i + 1; j < order.size() && PX(order[j]).x - PX(order[i]).x <= tol; ++j)
        if (glm::length(PX(order[j]) - PX(order[i])) <= tol) root[find(order[j])] = find(order[i]);
  }
  for (int v : used) merged[v] = find(merged[v]);
  // The points left after the weld sorted by x, with their approximations beside them, for the points near an
  // edge (the sweep read them from the large points, far apart in memory: a tenth of the wall time was join's).
  struct Spot {
    glm::dvec3 p;
    int m;
  };
  std::vector<Spot> by_x;
  for (size_t i = 0; i < out.points.size(); ++i)
    if (find(static_cast<int>(i)) == static_cast<int>(i))
      by_x.push_back({cut.point_of(out.points[i]).approx, static_cast<int>(i)});
  std::sort(by_x.begin(), by_x.end(), [](const Spot& i, const Spot& j) { return i.p.x < j.p.x; });
  // The points on the edge key[0] key[1] (between its ends, or within tol of it). `plane` and `triangle`: two
  // planes the edge lies on (the piece's edge and its triangle's), so that without a weld a point is on its line
  // when it is on both: most such points were made on them (side_of says so at once).
  auto points_on = [&](const std::array<int, 2>& key, int plane, int triangle) {
    const HPoint &a = cut.point_of(out.points[key[0]]), &b = cut.point_of(out.points[key[1]]);
    Box3 box;
    box.add(a.approx), box.add(b.approx);
    const double margin = cell;
    auto lo = std::lower_bound(by_x.begin(), by_x.end(), box.lo.x - margin,
                               [](const Spot& m, double x) { return m.p.x < x; });
    std::vector<int> on;
    for (auto it = lo; it != by_x.end() && it->p.x <= box.hi.x + margin; ++it) {
      const glm::dvec3& q = it->p;
      if (it->m == key[0] || it->m == key[1] || q.y < box.lo.y - margin || q.y > box.hi.y + margin ||
          q.z < box.lo.z - margin || q.z > box.hi.z + margin)
        continue;
      const HPoint& c = cut.point_of(out.points[it->m]);
      const glm::dvec3 ab = b.approx - a.approx, ac = c.approx - a.approx;
      const double s = glm::dot(ac, ab) / glm::dot(ab, ab);
      const bool near = tol > 0 && s > 0 && s < 1 && glm::length(ac - s * ab) <= tol && glm::length(ac) > tol &&
                        glm::length(c.approx - b.approx) > tol;
      // Exactly only where the doubles cannot rule it out: off the line or past an end by far more than the
      // approximations' rounding (1e-16 of the magnitudes). An edge shorter than that may have ends with one
      // approximation (s is then 0/0): the test is written so that NaN leaves it to the exact one.
      const double len = glm::length(ab), round = 1e-10 * (glm::length(a.approx) + glm::length(ac) + len);
      const bool possible = !(glm::length(ac - s * ab) > round || s * len < -round || (s - 1) * len > round);
      auto on_line = [&] {
        if (tol > 0) return strictly_between(a, b, c);  // welded points need not be on the pieces' planes
        const int id = out.points[it->m];
        if (cut.side_of(plane, id) != 0 || cut.side_of(triangle, id) != 0) return false;
        return (s * len > round && (1 - s) * len > round) || strictly_between(a, b, c);
      };
      if (near || (possible && on_line())) on.push_back(it->m);
    }
    return on;
  };
  // Each piece's merged points, and the plane of the piece's edge from each to the next; each edge once (with
  // the planes of the first piece that has it), for its two faces: their points are found in threads.
  std::vector<std::vector<int>> corners(kept.size()), alongs(kept.size()), edge_nos(kept.size());
  struct Side {
    std::uint64_t ends;  // the smaller first, as one key
    int piece, i;        // piece's corners i and i + 1
  };
  std::vector<Side> sides;
  for (size_t p = 0; p < kept.size(); ++p) {
    const Piece& piece = kept[p];
    std::vector<int>& f = corners[p];
    std::vector<int>& along = alongs[p];
    f.reserve(piece.v.size()), along.reserve(piece.v.size());
    for (size_t k = 0; k < piece.v.size(); ++k) {
      const int m = merged[piece.v[k]];
      if (!f.empty() && f.back() == m) {
        along.back() = piece.sup[k];
        continue;
      }
      f.push_back(m), along.push_back(piece.sup[k]);
    }
    while (f.size() > 1 && f.back() == f.front()) f.pop_back(), along.pop_back();
    if (f.size() < 3) continue;
    edge_nos[p].resize(f.size());
    for (size_t i = 0; i < f.size(); ++i) {
      const int a = f[i], b = f[(i + 1) % f.size()];
      sides.push_back({edge_key(std::min(a, b), std::max(a, b)), static_cast<int>(p), static_cast<int>(i)});
    }
  }
  // Sorted, the sides of one edge are side by side, the first piece's first.
  std::sort(sides.begin(), sides.end(), [](const Side& x, const Side& y) {
    return x.ends != y.ends ? x.ends < y.ends : x.piece != y.piece ? x.piece < y.piece : x.i < y.i;
  });
  std::vector<std::array<int, 4>> edges;  // its ends (the smaller first), plane and triangle
  for (size_t k = 0; k < sides.size(); ++k) {
    const Side& side = sides[k];
    if (k == 0 || side.ends != sides[k - 1].ends)
      edges.push_back({static_cast<int>(side.ends >> 32), static_cast<int>(side.ends & 0xffffffffu),
                       alongs[side.piece][side.i], kept[side.piece].triangle});
    edge_nos[side.piece][side.i] = static_cast<int>(edges.size()) - 1;
  }
  std::vector<std::vector<int>> on_edge(edges.size());
  in_threads(edges.size(), 32, 512, [&](size_t e) {
    on_edge[e] = points_on({edges[e][0], edges[e][1]}, edges[e][2], edges[e][3]);
  });
  // Each piece's face: its corners with the points on its edges, in threads (empty for none).
  std::vector<std::vector<int>> faces(kept.size());
  in_threads(kept.size(), 16, 256, [&](size_t p) {
    const std::vector<int>& f = corners[p];
    if (f.size() < 3) return;
    std::vector<int> full;
    for (size_t i = 0; i < f.size(); ++i) {
      const HPoint &a = cut.point_of(out.points[f[i]]), &b = cut.point_of(out.points[f[(i + 1) % f.size()]]);
      full.push_back(f[i]);
      std::vector<std::pair<double, int>> on;
      for (int c : on_edge[edge_nos[p][i]])
        on.push_back({glm::length(cut.point_of(out.points[c]).approx - a.approx), c});
      // In order along the edge: by the doubles where they tell, exactly where points are closer than their
      // rounding (cut points 1e-17 apart, in the wrong order, give a face that runs back along its own edge).
      // The distances from a are differences of approximations, each coordinate within a few roundings
      // (~3e-16) of its magnitude: they can be wrong by ~1e-15 of the edge's ends' magnitudes however short they
      // are (cut points 1e-17 apart near a), so that absolute error (times 100) is in the bound too.
      const double rounding = 1e-13 * (glm::length(a.approx) + glm::length(b.approx));
      std::sort(on.begin(), on.end(), [&](const std::pair<double, int>& p, const std::pair<double, int>& q) {
        if (std::abs(p.first - q.first) > 1e-12 * (p.first + q.first) + rounding) return p.first < q.first;
        const int s = farther_along(a, b, cut.point_of(out.points[p.second]), cut.point_of(out.points[q.second]));
        return s != 0 ? s > 0 : p.second < q.second;
      });
      for (const auto& o : on) full.push_back(o.second);
    }
    if (tol > 0) full = without_spikes(full);
    if (full.size() < 3) return;
    // A sliver narrower than the weld (two of its sides welded together) is no face: drop it.
    std::vector<glm::dvec3> at;
    for (int m : full) at.push_back(cut.point_of(out.points[m]).approx);
    if (!(tol > 0 && narrower_than(at, tol))) faces[p] = std::move(full);
  });
  for (size_t p = 0; p < kept.size(); ++p)
    if (!faces[p].empty()) out.faces.push_back(std::move(faces[p])), out.triangles.push_back(kept[p].triangle);
  return out;
}

// Each directed edge of some faces with its face, sorted by the edge (its ends as one key: edge_key).
using DirectedEdges = std::vector<std::pair<std::uint64_t, int>>;

DirectedEdges directed_edges(const std::vector<std::vector<int>>& faces) {
  DirectedEdges out;
  size_t corners = 0;
  for (const auto& f : faces) corners += f.size();
  out.reserve(corners);
  for (size_t k = 0; k < faces.size(); ++k)
    for (size_t i = 0; i < faces[k].size(); ++i)
      out.push_back({edge_key(faces[k][i], faces[k][(i + 1) % faces[k].size()]), static_cast<int>(k)});
  std::sort(out.begin(), out.end());
  return out;
}

// The copies of the edge from -> to in `edges`: [first, last).
std::pair<DirectedEdges::const_iterator, DirectedEdges::const_iterator> copies(const DirectedEdges& edges, int from,
                                                                               int to) {
  const std::uint64_t k = edge_key(from, to);
  const auto first = std::lower_bound(edges.begin(), edges.end(), std::pair<std::uint64_t, int>{k, INT_MIN});
  auto last = first;
  while (last != edges.end() && last->first == k) ++last;
  return {first, last};
}

// Each directed edge once and its reverse once: a closed, oriented 2-manifold's edges (vertices may still be
// pinched). The number of edges that are not so, and one of them in `example`.
int unmatched_edges(const DirectedEdges& edges, std::array<int, 2>& example) {
  int bad = 0;
  for (size_t i = 0; i < edges.size();) {
    size_t j = i;
    while (j < edges.size() && edges[j].first == edges[i].first) ++j;
    const int from = static_cast<int>(edges[i].first >> 32), to = static_cast<int>(edges[i].first & 0xffffffffu);
    const auto reverse = copies(edges, to, from);
    if (j - i != 1 || reverse.second - reverse.first != 1) example = {from, to}, ++bad;
    i = j;
  }
  return bad;
}

int unmatched_edges(const std::vector<std::vector<int>>& faces, std::array<int, 2>& example) {
  return unmatched_edges(directed_edges(faces), example);
}

// A piece narrower than `weld` (narrower_than, from its corners' approximations, which are within 1e-16 of the
// coordinates: far below the weld): join() would weld its long sides together and drop it, so it is not
// classified. (By its area against its extent, pieces up to four welds wide went, and left needle holes.)
bool sliver(const Cutter& cut, const Piece& piece, double weld) {
  std::vector<glm::dvec3> corners;
  for (int v : piece.v) corners.push_back(cut.point_of(v).approx);
  return narrower_than(corners, weld);
}

// The triangles with an area (renumbered: `index` sends the old numbers to the new, -1 for none); in `plane_of`
// each one's plane (for the Cutter), in `plane_no` the number of that plane, the same for triangles in one plane
// (facing either way): its integer equation n·x + d divided by the gcd of n and d, signed so that its first
// non-zero coefficient is positive. Flat stacks make most pairs coplanar, and the numbers tell them without a
// determinant (every one an exact zero).
std::vector<MeshTriangle> numbered_triangles(const std::vector<IVec>& grid, std::vector<MeshTriangle> tris,
                                             std::vector<int>& index, std::vector<Plane>& plane_of,
                                             std::vector<int>& plane_no) {
  // Each triangle's plane and its reduced equation in threads (the gcds are most of the cost), then numbered;
  // plane_of is filled in place and closed up over the triangles without an area.
  plane_of.assign(tris.size(), Plane{});
  std::vector<std::array<Int, 4>> key_of(tris.size());
  in_threads(tris.size(), 32, 256, [&](size_t i) {
    Plane& h = plane_of[i];
    h = plane(grid[tris[i].v[0]], grid[tris[i].v[1]], grid[tris[i].v[2]]);
    if (h.n.x == 0 && h.n.y == 0 && h.n.z == 0) return;
    const IVec& n = h.n;
    const Int& d = h.d;
    using boost::multiprecision::gcd;
    Int g = gcd(abs(n.x), abs(n.y));  // one at a time: once it is small, each next one is a single division
    if (g != 1) g = gcd(g, abs(n.z));
    if (g != 1) g = gcd(g, abs(d));
    std::array<Int, 4>& key = key_of[i];
    key = {n.x / g, n.y / g, n.z / g, d / g};
    if ((key[0] != 0 ? key[0] : key[1] != 0 ? key[1] : key[2]) < 0)
      for (Int& k : key) k = -k;
  });
  index.assign(tris.size(), -1);
  std::vector<MeshTriangle> kept;
  kept.reserve(tris.size()), plane_no.clear(), plane_no.reserve(tris.size());
  std::map<std::array<Int, 4>, int> planes;
  for (size_t i = 0; i < tris.size(); ++i) {
    const IVec& n = plane_of[i].n;
    if (n.x == 0 && n.y == 0 && n.z == 0) continue;
    if (kept.size() != i) plane_of[kept.size()] = std::move(plane_of[i]);
    index[i] = static_cast<int>(kept.size()), kept.push_back(tris[i]);
    const int next = static_cast<int>(planes.size());
    plane_no.push_back(planes.emplace(std::move(key_of[i]), next).first->second);
  }
  plane_of.resize(kept.size());
  return kept;
}

// Triangles i and j lie in one plane up to `tol`: in one plane exactly (tol 0), or one's corners within tol of
// the other's plane (a thin triangle's own plane says little: an edge ⊕ edge near sum of nearly parallel edges
// lies within 1e-17 of a flat bottom but turns by 1e-9 about its length, far from the bottom's corners; taken as
// not flat, it stood in front of the bottom's pieces, whose points in front then went below the hair, inside).
// Faces merged within the coplanar tolerance are bent by rounding (a Blender torus's flat top: sin 60° and
// sin 120° differ in the last bit), so the superset holds stacks of faces that are coplanar in all but the last
// bits; cutting them along each other's planes (lines at angles near 1e-16) gives slivers anywhere along them.
bool flat_pair(const Cutter& cut, int i, int j, double tol) {
  if (cut.same_plane(i, j)) return true;
  if (tol == 0) return false;
  auto near = [&](int of, int by) {
    const Plane& h = cut.plane_of(by);
    for (int v : cut.tris_[of].v)
      if (std::abs(glm::dot(h.unit, cut.point_of(v).approx) + h.offset) > tol) return false;
    return true;
  };
  return near(i, j) || near(j, i);
}

// The pairs of `near` (renumbered by `index`) that are flat (flat_pair) and, for each triangle, those it is flat with.
std::vector<std::array<int, 2>> flat_pairs(const Cutter& cut, const std::vector<std::array<int, 2>>& near,
                                           const std::vector<int>& index, double tol,
                                           std::vector<std::vector<int>>& flat_with) {
  std::vector<std::array<int, 2>> out;
  flat_with.assign(cut.tris_.size(), {});
  for (const auto& [i, j] : near)
    if (index[i] >= 0 && index[j] >= 0 && flat_pair(cut, index[i], index[j], tol)) {
      out.push_back({index[i], index[j]});
      flat_with[index[i]].push_back(index[j]), flat_with[index[j]].push_back(index[i]);
    }
  for (auto& f : flat_with) std::sort(f.begin(), f.end());
  return out;
}

// The `near` pairs (renumbered by `index`) that meet, closed, exactly, but for the flat ones (flat_pair within the
// weld, as flat_pairs finds them): plan_cuts cuts those by the flat rules whether they meet or not, so they are left
// out untested. (With a weld, nearly all near pairs of a stack of near sums are flat: 1.4 M of 1.5 M on a float32
// torus ⊕ torus, where their triangles_meet, nearly all exact orientations, was two thirds of the pass.)
std::vector<std::array<int, 2>> meeting_pairs(const Cutter& cut, const std::vector<std::array<int, 2>>& near,
                                              const std::vector<int>& index) {
  const std::vector<IVec>& grid = cut.grid_;
  std::vector<MPoint> points(grid.size());
  double m = 0;
  for (size_t v = 0; v < grid.size(); ++v) {
    points[v] = {&grid[v], approx(grid[v], 0)};
    m = std::max({m, std::abs(points[v].approx.x), std::abs(points[v].approx.y), std::abs(points[v].approx.z)});
  }
  std::vector<char> meet(near.size(), 0);  // the pairs are independent: tested in threads
  in_threads(near.size(), 64, 2048, [&](size_t k) {
    const int i = index[near[k][0]], j = index[near[k][1]];
    meet[k] = i >= 0 && j >= 0 && !flat_pair(cut, i, j, cut.weld()) &&
              triangles_meet(points, cut.tris_[i].v, cut.tris_[j].v, m);
  });
  std::vector<std::array<int, 2>> pairs;
  for (size_t k = 0; k < near.size(); ++k)
    if (meet[k]) pairs.push_back({index[near[k][0]], index[near[k][1]]});
  return pairs;
}

// Whether more than a tenth of the `near` pairs (renumbered by `index`) are flat within `hair` (flat_pair) but not
// in one plane. The exact sums of float32 tori against tori make stacks of such faces: 1.2-2.4 M of 1.5-2.8 M
// pairs in the random search's seeds 0, 17 and 104, at most 1.2% in its other seeds. Without a weld every one of
// them is tested for meeting exactly (5-10 s) and cut along the other's plane into slivers far below the hair,
// and those passes failed: a piece with no clear point in front of it (where the search went on, 1e-50 of the size
// away, it took minutes and left 28-59 edges open).
bool stacked_within(const Cutter& cut, const std::vector<std::array<int, 2>>& near, const std::vector<int>& index,
                    double hair) {
  size_t pairs = 0, stacked = 0;
  for (const auto& [i, j] : near) {
    if (index[i] < 0 || index[j] < 0) continue;
    ++pairs;
    if (!cut.same_plane(index[i], index[j]) && flat_pair(cut, index[i], index[j], hair)) ++stacked;
  }
  return stacked > pairs / 10;
}

// For each triangle, the planes that cut it: the plane of every triangle it meets that has its corners on both
// sides, and the edge planes of every one it is flat with (flat_pair, meeting or not: near-coplanar faces are
// taken as coplanar) that faces the other way; and the flat ones facing the same way with a lower index
// (`covered_by`), whose copies it does not keep: it is cut along their edges as it drops them (solve). The
// lower one is not cut along the higher one's edges: the space in front of both is the same, so that split
// would tell nothing (in a stack of k translated copies of a face, it made O(k²) pieces of each). `mutual`: cut
// both along each other's edges all the same (the way of sessions before, general_boundary's fallback: on
// float32 data with sub-double slivers the finer partition closes some cases the other does not).
void plan_cuts(const Cutter& cut, const std::vector<std::array<int, 2>>& pairs,
               const std::vector<std::array<int, 2>>& flat, bool mutual, std::vector<std::vector<int>>& cuts,
               std::vector<std::vector<int>>& covered_by) {
  const size_t n = cut.tris_.size();
  cuts.assign(n, {}), covered_by.assign(n, {});
  auto coplanar = [&](int i, int j) {
    const bool same_way = glm::dot(cut.plane_of(i).unit, cut.plane_of(j).unit) > 0;
    if (same_way) covered_by[std::max(i, j)].push_back(std::min(i, j));
    if (same_way && !mutual) return;
    for (int k = 0; k < 3; ++k) cuts[i].push_back(cut.edge_plane(j, k)), cuts[j].push_back(cut.edge_plane(i, k));
  };
  for (const auto& [i, j] : flat) coplanar(i, j);
  std::vector<std::array<int, 2>> sorted_flat = flat;
  std::sort(sorted_flat.begin(), sorted_flat.end());
  auto sides = [&](int of, int by, bool& pos, bool& neg) {
    pos = neg = false;
    for (int v : cut.tris_[of].v) {
      const int s = cut.side_of(by, v);  // 0 at once for a corner of `by` (most pairs are neighbours)
      pos |= s > 0, neg |= s < 0;
    }
  };
  // Which pair cuts which way, in threads (the sides are exact); applied in the pairs' order.
  enum : char { kFlat = 1, kCoplanar = 2, kCutsI = 4, kCutsJ = 8 };
  std::vector<char> verdict(pairs.size());
  in_threads(pairs.size(), 64, 512, [&](size_t k) {
    const auto [i, j] = pairs[k];
    if (std::binary_search(sorted_flat.begin(), sorted_flat.end(), std::array<int, 2>{i, j})) {
      verdict[k] = kFlat;
      return;
    }
    bool ip, in, jp, jn;
    sides(i, j, ip, in), sides(j, i, jp, jn);
    verdict[k] = !ip && !in ? kCoplanar : (ip && in ? kCutsI : 0) | (jp && jn ? kCutsJ : 0);
  });
  for (size_t k = 0; k < pairs.size(); ++k) {
    const auto [i, j] = pairs[k];
    if (verdict[k] == kCoplanar) coplanar(i, j);  // (and so flat, unless `near` missed it)
    if (verdict[k] & kCutsI) cuts[i].push_back(j);
    if (verdict[k] & kCutsJ) cuts[j].push_back(i);
  }
  for (auto& c : cuts) std::sort(c.begin(), c.end()), c.erase(std::unique(c.begin(), c.end()), c.end());
  for (auto& c : covered_by) std::sort(c.begin(), c.end()), c.erase(std::unique(c.begin(), c.end()), c.end());
}

// The point m (in triangle k's plane) lies strictly inside k.
bool covered(const Cutter& cut, const HPoint& m, int k) {
  for (int e = 0; e < 3; ++e) {
    const Plane& edge = cut.plane_of(cut.edge_plane(k, e));
    if (side(edge, m) != side(edge, cut.point_of(cut.tris_[k].v[(e + 2) % 3]))) return false;
  }
  return true;
}

// Whether a piece (cut along the edge planes of triangle k, coplanar with it) lies in k: no corner outside
// an edge of k, or where a corner is on each side of one (the cut was not made there: reaches()), its interior
// point inside k.
bool inside_triangle(const Cutter& cut, const Piece& piece, int k) {
  bool mixed = false;
  for (int e = 0; e < 3; ++e) {
    const int edge = cut.edge_plane(k, e);
    const int inner = side(cut.plane_of(edge), cut.point_of(cut.tris_[k].v[(e + 2) % 3]));
    bool in = false, out = false;
    for (int v : piece.v) {
      const int s = cut.side_of(edge, v, piece.cuts) * inner;
      in |= s > 0, out |= s < 0;
    }
    if (out && !in) return false;
    mixed |= out;
  }
  HPoint m;
  return !mixed || (interior_point(cut, piece, m) && covered(cut, m, k));
}

// The pieces of one PIP face that share edges, as one polygon where their union is bounded by a single loop
// that passes each corner once (it may be non-convex; a union with a hole, or one pinched at a corner, stays in
// pieces). Corners on a straight side stay: the neighbours' edges end there. `edge_face`: directed_edges of the
// faces, each edge once (they close: unmatched_edges).
void merge_pieces(const Cutter& cut, const std::vector<int>& parent, double weld, Joined& joined,
                  const DirectedEdges& edge_face) {
  const size_t n = joined.faces.size();
  std::vector<int> root(n);
  for (size_t f = 0; f < n; ++f) root[f] = static_cast<int>(f);
  auto find = [&](int f) {
    while (root[f] != f) f = root[f] = root[root[f]];
    return f;
  };
  auto origin = [&](size_t f) { return parent[cut.tris_[joined.triangles[f]].face]; };
  auto face_of = [&](int a, int b) {  // the face with the directed edge a b, or -1 (the pieces close: one)
    const auto [first, last] = copies(edge_face, a, b);
    return first != last ? first->second : -1;
  };
  for (const auto& [ab, f] : edge_face) {
    // Of one PIP face and one plane: the sums near_sums adds for a face stand in for it on several planes.
    const int g = face_of(static_cast<int>(ab & 0xffffffffu), static_cast<int>(ab >> 32));
    if (g >= 0 && origin(f) == origin(g) && flat_pair(cut, joined.triangles[f], joined.triangles[g], weld))
      root[find(f)] = find(g);
  }
  // The faces by root, in their order: those of root r are members[start[r]] to members[start[r + 1]].
  std::vector<int> start(n + 1, 0), members(n);
  for (size_t f = 0; f < n; ++f) ++start[find(static_cast<int>(f)) + 1];
  for (size_t r = 0; r < n; ++r) start[r + 1] += start[r];
  std::vector<int> filled(start.begin(), start.end() - 1);
  for (size_t f = 0; f < n; ++f) members[filled[find(static_cast<int>(f))]++] = static_cast<int>(f);
  Joined out{std::move(joined.points), {}, {}};
  for (size_t r = 0; r < n; ++r) {
    const auto first = members.begin() + start[r], last = members.begin() + start[r + 1];
    if (first == last) continue;
    std::vector<int> loop;
    if (last - first > 1) {
      std::map<int, int> next;  // the union's sides: edges whose reverse is not in it
      bool pinched = false;
      for (auto f = first; f != last; ++f)
        for (size_t i = 0; i < joined.faces[*f].size(); ++i) {
          const int a = joined.faces[*f][i], b = joined.faces[*f][(i + 1) % joined.faces[*f].size()];
          if (const int g = face_of(b, a); g >= 0 && find(g) == static_cast<int>(r)) continue;
          pinched |= !next.emplace(a, b).second;
        }
      for (int v = next.begin()->first; !pinched && loop.size() <= next.size();) {
        loop.push_back(v);
        v = next[v];
        if (v == loop.front()) break;
      }
      if (pinched || loop.size() != next.size()) loop.clear();
    }
    if (loop.empty()) {
      for (auto f = first; f != last; ++f)
        out.faces.push_back(std::move(joined.faces[*f])), out.triangles.push_back(joined.triangles[*f]);
    } else {
      out.faces.push_back(std::move(loop)), out.triangles.push_back(joined.triangles[*first]);
    }
  }
  joined = std::move(out);
}

// How far the family's polygons at t (positions `at`) are from planar: the largest distance of a corner from
// the plane through its polygon's centre along its Newell normal. Float32 data (Blender's) bends quads by
// about 1e-8 of their size, far more than the weld closes: named when the pieces do not close.
double bend(const Combination& family, const std::vector<int>& offset, const std::vector<glm::dvec3>& at) {
  double out = 0;
  for (size_t f = 0; f + 1 < offset.size(); ++f) {
    const int first = offset[f], n = offset[f + 1] - offset[f];
    if (n <= 3) continue;
    glm::dvec3 c(0.0), normal(0.0);
    for (int k = 0; k < n; ++k) c += at[family.face_indices[first + k]];
    c /= static_cast<double>(n);
    for (int k = 0; k < n; ++k)
      normal += glm::cross(at[family.face_indices[first + k]] - c, at[family.face_indices[first + (k + 1) % n]] - c);
    if (glm::length(normal) == 0) continue;
    normal = glm::normalize(normal);
    for (int k = 0; k < n; ++k) out = std::max(out, std::abs(glm::dot(normal, at[family.face_indices[first + k]] - c)));
  }
  return out;
}

// Whether each face's corners at t (`grid`, exact) lie in one plane.
std::vector<char> planar_faces(const Combination& family, const std::vector<int>& offset,
                               const std::vector<IVec>& grid) {
  std::vector<char> out(offset.size() - 1, 1);
  for (size_t f = 0; f + 1 < offset.size(); ++f) {
    const int first = offset[f], n = offset[f + 1] - first;
    auto at = [&](int k) -> const IVec& { return grid[family.face_indices[first + k]]; };
    int k = 1;  // at(0), at(k), at(k + 1) not on one line
    for (; k + 1 < n; ++k) {
      const IVec c = cross(at(k) - at(0), at(k + 1) - at(0));
      if (c.x != 0 || c.y != 0 || c.z != 0) break;
    }
    for (int j = k + 2; j < n && out[f]; ++j) out[f] = orient(at(0), at(k), at(k + 1), at(j)) == 0;
  }
  return out;
}

// The joined pieces as a Boundary, with only the points its faces use: each face named by the family's face it
// stands for (`parent` of the face its triangle came from), the points the family does not have as cut points.
Boundary to_boundary(const Combination& family, const std::vector<int>& offset, const std::vector<int>& parent,
                     const Cutter& cut, const Joined& joined) {
  Boundary out;
  const double scale = std::ldexp(1.0, cut.exponent());
  const int m = family.num_vertices();
  std::vector<int> number(joined.points.size(), -1);
  for (size_t f = 0; f < joined.faces.size(); ++f) {
    const int origin = parent[cut.tris_[joined.triangles[f]].face];
    out.face_sizes.push_back(static_cast<int>(joined.faces[f].size()));
    out.face_normals.push_back(family.face_normals[origin]);
    out.face_origins.push_back(origin);
    for (int v : joined.faces[f]) {
      if (number[v] < 0) {
        number[v] = static_cast<int>(out.vertices.size());
        out.vertices.push_back(scale * cut.point_of(joined.points[v]).approx);
        out.vertex_origins.push_back(joined.points[v] < m ? joined.points[v] : -1);
      }
      out.face_indices.push_back(number[v]);
      int corner = offset[origin];
      for (int k = offset[origin]; k < offset[origin + 1]; ++k)
        if (family.face_indices[k] == joined.points[v]) corner = k;
      out.corner_origins.push_back(corner);
    }
  }
  return out;
}

std::vector<int> face_offsets(const Combination& c) {
  std::vector<int> offset{0};
  for (int size : c.face_sizes) offset.push_back(offset.back() + size);
  return offset;
}

// A Boundary made anew from b's vertices: each face added (of b's face f: b's vertex numbers, the corners'
// origins) keeps f's normal and origin, and the vertices it uses are numbered in the order first used.
struct Remade {
  explicit Remade(const Boundary& b) : from(b), number(b.vertices.size(), -1) {}

  void add(size_t f, std::vector<int> face, const std::vector<int>& corners) {
    for (int& v : face) {
      if (number[v] < 0) {
        number[v] = static_cast<int>(out.vertices.size());
        out.vertices.push_back(from.vertices[v]), out.vertex_origins.push_back(from.vertex_origins[v]);
      }
      v = number[v];
    }
    out.face_sizes.push_back(static_cast<int>(face.size()));
    out.face_indices.insert(out.face_indices.end(), face.begin(), face.end());
    out.corner_origins.insert(out.corner_origins.end(), corners.begin(), corners.end());
    out.face_normals.push_back(from.face_normals[f]), out.face_origins.push_back(from.face_origins[f]);
    faces.push_back(std::move(face));
  }

  const Boundary& from;
  Boundary out;
  std::vector<int> number;              // of each of b's vertices in out, -1 for none yet
  std::vector<std::vector<int>> faces;  // out's, as lists
};

// `b` with its vertices closer than `fraction` of the size merged (points doubles cannot hold apart, for one),
// corners that then repeat dropped and faces left with fewer than three dropped. False when that result is not
// closed and oriented or a face of it passes a vertex twice: then `b` is unchanged.
bool welded_close_vertices(Boundary& b, double fraction) {
  const size_t n = b.vertices.size();
  Box3 all;
  for (const glm::dvec3& p : b.vertices) all.add(p);
  const double tol = fraction * glm::length(all.hi - all.lo);
  std::vector<int> order(n), root(n);
  for (size_t i = 0; i < n; ++i) order[i] = root[i] = static_cast<int>(i);
  auto find = [&](int i) {
    while (root[i] != i) i = root[i] = root[root[i]];
    return i;
  };
  std::sort(order.begin(), order.end(), [&](int i, int j) { return b.vertices[i].x < b.vertices[j].x; });
  bool any = false;
  for (size_t i = 0; i < n; ++i)
    for (size_t j = i + 1; j < n && b.vertices[order[j]].x - b.vertices[order[i]].x <= tol; ++j)
      if (glm::length(b.vertices[order[j]] - b.vertices[order[i]]) <= tol) {
        const int u = find(order[i]), v = find(order[j]);
        if (u != v) root[std::max(u, v)] = std::min(u, v), any = true;
      }
  if (!any) return true;
  Remade remade(b);
  auto add = [&](size_t f, std::vector<int> face, const std::vector<int>& corners) {
    if (face.size() >= 3) remade.add(f, std::move(face), corners);  // else its two edges pair with each other
  };
  for (size_t f = 0, start = 0; f < b.face_sizes.size(); start += b.face_sizes[f++]) {
    // Corners that repeat are dropped; a face that now passes a vertex twice (a notch narrower than the hair) is
    // split there into loops, which keeps its directed edges.
    std::vector<int> path, corners;
    for (int k = 0; k < b.face_sizes[f]; ++k) {
      const int v = find(b.face_indices[start + k]);
      if (!path.empty() && path.back() == v) continue;
      const auto seen = std::find(path.begin(), path.end(), v);
      if (seen == path.end()) {
        path.push_back(v), corners.push_back(b.corner_origins[start + k]);
        continue;
      }
      const auto from = seen - path.begin();
      add(f, {seen, path.end()}, {corners.begin() + from, corners.end()});
      path.resize(from + 1), corners.resize(from + 1);
    }
    add(f, path, corners);
  }
  std::array<int, 2> edge{};
  if (unmatched_edges(remade.faces, edge) > 0) return false;
  b = std::move(remade.out);
  return true;
}

// `b` without its needles: faces narrower than `fraction` of the size in doubles (narrower_than). The weld-free
// pass leaves a few (3 of 121 random pairs, none of the benchmark's): slivers ~1e-17 wide whose long side meets a
// neighbour's edge that join did not cut at the needle's other corners, which lie off that edge's line by less
// than doubles tell. Each is dropped and its corners put into its neighbours' edges between them, in order; an
// inserted corner's origin is its face's corner at that family vertex, or its face's first (as to_boundary).
// False, `b` unchanged, where there is none or the result would not be closed and oriented or a face would pass
// a vertex twice.
bool without_needles(Boundary& b, const Combination& family, double fraction) {
  Box3 all;
  for (const glm::dvec3& p : b.vertices) all.add(p);
  const double tol = fraction * glm::length(all.hi - all.lo);
  std::vector<int> start{0};
  for (int size : b.face_sizes) start.push_back(start.back() + size);
  const size_t n = b.face_sizes.size();
  std::vector<char> needle(n, 0);
  std::unordered_map<std::uint64_t, int> needle_with;  // a needle's directed edge -> the needle
  for (size_t f = 0; f < n; ++f) {
    std::vector<glm::dvec3> corners;
    for (int k = start[f]; k < start[f + 1]; ++k) corners.push_back(b.vertices[b.face_indices[k]]);
    if (!narrower_than(corners, tol)) continue;
    needle[f] = 1;
    for (int k = start[f]; k < start[f + 1]; ++k)
      needle_with[edge_key(b.face_indices[k], b.face_indices[k + 1 < start[f + 1] ? k + 1 : start[f]])] =
          static_cast<int>(f);
  }
  if (needle_with.empty()) return false;
  const std::vector<int> offset = face_offsets(family);
  auto origin_of = [&](int face, int v) {  // the family corner behind vertex v in a face of origin `face`
    int corner = offset[face];
    for (int k = offset[face]; k < offset[face + 1]; ++k)
      if (family.face_indices[k] == b.vertex_origins[v]) corner = k;
    return corner;
  };
  Remade remade(b);
  for (size_t f = 0; f < n; ++f) {
    if (needle[f]) continue;
    std::vector<int> face, origins;
    for (int k = start[f]; k < start[f + 1]; ++k) {
      const int u = b.face_indices[k], v = b.face_indices[k + 1 < start[f + 1] ? k + 1 : start[f]];
      face.push_back(u), origins.push_back(b.corner_origins[k]);
      const auto twin = needle_with.find(edge_key(v, u));
      if (twin == needle_with.end()) continue;
      std::vector<std::pair<double, int>> between;  // the needle's corners strictly between u and v
      const glm::dvec3 &a = b.vertices[u], d = b.vertices[v] - a;
      for (int j = start[twin->second]; j < start[twin->second + 1]; ++j) {
        const int c = b.face_indices[j];
        const double along = glm::dot(b.vertices[c] - a, d) / glm::dot(d, d);
        if (c != u && c != v && along > 0 && along < 1) between.push_back({along, c});
      }
      std::sort(between.begin(), between.end());
      for (const auto& [along, c] : between) face.push_back(c), origins.push_back(origin_of(b.face_origins[f], c));
    }
    remade.add(f, std::move(face), origins);
  }
  for (std::vector<int> face : remade.faces) {  // a corner put in twice would pinch its face
    std::sort(face.begin(), face.end());
    if (std::adjacent_find(face.begin(), face.end()) != face.end()) return false;
  }
  std::array<int, 2> edge{};
  if (unmatched_edges(remade.faces, edge) > 0) return false;
  b = std::move(remade.out);
  return true;
}

// Which pieces have the outside in front (solve keeps them). Pieces of no area are not (interior_point), nor,
// with a weld, pieces narrower than it. The pieces are independent: threads take them 16 at a time, each with its
// own Probe of the one Membership (the cutter is only read). On the benchmarks this is a third of the time, on
// large pairs two thirds.
std::vector<char> outside_in_front(const Cutter& cut, const std::vector<Piece>& pieces, const Membership& member,
                                   const std::vector<std::vector<int>>& flat_with, double weld) {
  std::vector<char> keep(pieces.size(), 0);
  in_threads(
      pieces.size(), 16, worker_threads(pieces.size(), 256), [&] { return member.probe(); },
      [&](size_t k, Probe& probe) {
        const Piece& piece = pieces[k];
        HPoint m;
        if ((weld > 0 && sliver(cut, piece, weld)) || !interior_point(cut, piece, m)) return;
        keep[k] = !front_inside(cut, piece, m, member, probe, flat_with[piece.triangle]);
      });
  return keep;
}

// The family with the exact sums of near_sums where the general method rounded it (planarity decided at t).
NearSums exact_sums(const Polyhedron& a, const Polyhedron& b, const Combination& family, double t) {
  int exponent = 0;
  return with_near_sums(a, b, family, planar_faces(family, face_offsets(family), exact_positions(family, t, exponent)));
}

// The solid from the family as it is (sums null), or from it with the exact sums of near_sums, welding
// `weld_fraction` of the size. `stacks_later`: a pass without a weld on a superset of stacks flat within the hair
// (stacked_within) returns nothing at once, to be run after the others (general_boundary). (Over 60 lines: one
// pass from the superset to the boundary, whose steps share the cutter and the pieces.)
std::optional<Boundary> solve(const Polyhedron& a, const Polyhedron& b, const Combination& family,
                              const NearSums* sums, double t, double weld_fraction, bool mutual, bool stacks_later) {
  const bool near = sums != nullptr;
  const std::vector<int> family_offset = face_offsets(family);
  const std::vector<glm::dvec3> family_at = positions(family, {1 - t, t});
  std::vector<int> identity;
  if (!near)
    for (size_t f = 0; f < family.face_sizes.size(); ++f) identity.push_back(static_cast<int>(f));
  const Combination& all = near ? sums->family : family;
  const std::vector<int>& parent = near ? sums->parent : identity;
  const std::vector<glm::dvec3> at = positions(all, {1 - t, t});
  const std::vector<int> offset = face_offsets(all);
  std::vector<int> names(all.face_sizes.size());
  for (size_t f = 0; f < names.size(); ++f) names[f] = static_cast<int>(f);
  std::vector<std::array<int, 2>> overlapping, pairs;
  std::vector<MeshTriangle> tris = overlapping_triangles({at, offset, all.face_indices, names}, overlapping);
  int exponent = 0;
  std::vector<IVec> grid = exact_positions(all, t, exponent);
  std::vector<int> index, plane_no;
  std::vector<Plane> planes;
  tris = numbered_triangles(grid, std::move(tris), index, planes, plane_no);
  // The weld closes the cracks of faces bent in the last bits. With the exact sums of near_sums the pieces close
  // without it, and it could weld real features (on float32 data some are 1e-10 wide): a hair weld or none.
  Cutter cut(std::move(grid), exponent, tris, std::move(planes), std::move(plane_no), weld_fraction);
  const double weld = cut.weld();
  if (stacks_later && weld == 0) {
    Box3 box;
    for (const glm::dvec3& p : at) box.add(p);
    if (stacked_within(cut, overlapping, index, std::ldexp(kHairWeld * glm::length(box.hi - box.lo), -exponent)))
      return std::nullopt;
  }
  std::vector<std::vector<int>> cuts, covered_by, flat_with;
  const std::vector<std::array<int, 2>> flat = flat_pairs(cut, overlapping, index, weld, flat_with);
  pairs = meeting_pairs(cut, overlapping, index);
  plan_cuts(cut, pairs, flat, mutual, cuts, covered_by);
  // Each triangle is cut on its own (in threads: its points are kept apart until append_cuts numbers them).
  std::vector<std::vector<Piece>> cut_pieces(tris.size());
  std::vector<TriangleCuts> cut_points(tris.size());
  in_threads(tris.size(), 4, 64, [&](size_t i) {
    // First the lower flat triangles facing the same way, one at a time: cut along one's edges, the pieces
    // inside it are dropped before they are cut further. Then the edge planes of the flat triangles facing
    // the other way (cuts is sorted: the triangles' planes come first), then the planes of those that cross.
    std::map<std::array<int, 2>, int> made;
    std::vector<Piece> open = cut.whole(static_cast<int>(i), &cut_points[i]);
    for (int k : covered_by[i]) {
      open = cut.cut(std::move(open), {cut.edge_plane(k, 0), cut.edge_plane(k, 1), cut.edge_plane(k, 2)}, made);
      auto inside = [&](const Piece& p) { return inside_triangle(cut, p, k); };
      open.erase(std::remove_if(open.begin(), open.end(), inside), open.end());
      if (open.empty()) break;
    }
    const auto first_edge = std::lower_bound(cuts[i].begin(), cuts[i].end(), static_cast<int>(tris.size()));
    open = cut.cut(std::move(open), {first_edge, cuts[i].end()}, made);
    cut_pieces[i] = cut.cut(std::move(open), {cuts[i].begin(), first_edge}, made);
    cut_points[i].lines = {};
  });
  cut.append_cuts(cut_points, cut_pieces);
  std::vector<Piece> pieces;
  size_t piece_count = 0;
  for (const std::vector<Piece>& of : cut_pieces) piece_count += of.size();
  pieces.reserve(piece_count);
  for (std::vector<Piece>& of : cut_pieces)
    for (Piece& piece : of) pieces.push_back(std::move(piece));
  const std::vector<char> keep = outside_in_front(cut, pieces, Membership(a, b, t, cut.exponent()), flat_with, weld);
  std::vector<Piece> kept;
  for (size_t k = 0; k < pieces.size(); ++k)
    if (keep[k]) kept.push_back(std::move(pieces[k]));
  Joined joined = join(cut, kept, weld);
  std::array<int, 2> edge{};
  const DirectedEdges edges = directed_edges(joined.faces);
  if (const int bad = unmatched_edges(edges, edge); bad > 0) {
    auto where = [&](int v) {
      const glm::dvec3 p = std::ldexp(1.0, cut.exponent()) * cut.point_of(joined.points[v]).approx;
      return "(" + std::to_string(p.x) + ", " + std::to_string(p.y) + ", " + std::to_string(p.z) + ")";
    };
    std::string why;  // only the last attempt's error reaches the caller (general_boundary)
    if (const double bent = bend(family, family_offset, family_at); near && bent > 0) {
      char text[200];
      std::snprintf(text, sizeof text, "; faces bent by up to %.2g (float32 rounding?) were remade from exact sums",
                    bent);
      why = text;
    }
    throw GeometryError(GeometryProblem::kUnresolvable,
                        "the exact solid's pieces do not close: " + std::to_string(bad) +
                            " edges are not shared by exactly two pieces facing opposite ways, e.g. " + where(edge[0]) +
                            " to " + where(edge[1]) + why);
  }
  merge_pieces(cut, parent, weld, joined, edges);
  return to_boundary(family, family_offset, parent, cut, joined);
}

}  // namespace
}  // namespace detail

Boundary general_boundary(const Polyhedron& a, const Polyhedron& b, const Pip& p, double t) {
  return general_boundary(a, b, p.combination(), t);
}

Boundary general_boundary(const Polyhedron& a, const Polyhedron& b, const Combination& family, double t) {
  if (!(t > 0 && t < 1)) throw std::invalid_argument("general_boundary: t must be strictly between 0 and 1");
  if (family.k != 2) throw std::invalid_argument("general_boundary: the family must be of two shapes");
  // Faces the general method rounded (float32 data) leave the superset short of the exact sum: remade exactly
  // below. Where faces are bent by more than the rounding of doubles (1e-12 of the size; float32 data bends
  // them by about 1e-8) the welded pass rarely closes (2 of 15 float32 tori in the tests) and costs as much as
  // the exact one, so it is the last resort there, not the first.
  const std::vector<glm::dvec3> at = positions(family, {1 - t, t});
  detail::Box3 box;
  for (const glm::dvec3& p : at) box.add(p);
  const bool bent = detail::bend(family, detail::face_offsets(family), at) > 1e-12 * glm::length(box.hi - box.lo);
  std::optional<detail::NearSums> sums;
  std::optional<GeometryError> last;  // for the caller when none closes: the last exact pass's (it names the bend)
  std::vector<bool> later;  // the `mutual` of each weld-free pass left for last (solve's stacks_later)
  auto pass = [&](bool exact_sums, double weld, bool mutual, bool stacks_later = false) -> std::optional<Boundary> {
    try {
      if (exact_sums && !sums) sums = detail::exact_sums(a, b, family, t);
      std::optional<Boundary> done =
          detail::solve(a, b, family, exact_sums ? &*sums : nullptr, t, weld, mutual, stacks_later);
      if (!done) later.push_back(mutual);
      return done;
    } catch (const GeometryError& e) {
      if (e.problem() != GeometryProblem::kUnresolvable) throw;
      if (exact_sums || !last) last = e;
    }
    return std::nullopt;
  };
  // With no weld at all (after the welded pass where faces are not bent): the pieces are exact and close
  // whenever the superset holds the boundary, but points of it may be closer than doubles tell apart (cut points
  // 1e-17 apart) and flat stacks are cut into slivers. The solid is returned in doubles, so points within a hair
  // (1e-15 of the size, far below float32's features, 1e-8) are merged where the mesh stays closed; where it does
  // not, or the pieces do not close, the pass runs again welding that hair while cutting (it closes less often:
  // its welds decide in doubles). All of it with flat stacks cut the short way, then the mutual way (plan_cuts).
  // Where the exact sums make stacks of faces flat within the hair but not in one plane, the weld-free pass costs
  // the most and closes the least (stacked_within): it runs last.
  for (const bool mutual : {false, true}) {
    if (!bent)
      if (std::optional<Boundary> done = pass(false, detail::kWeld, mutual)) return *done;
    std::optional<Boundary> exact = pass(true, 0.0, mutual, true);
    if (exact && detail::welded_close_vertices(*exact, detail::kHairWeld)) {
      detail::without_needles(*exact, family, detail::kHairWeld);  // unchanged where that does not stay closed
      return *exact;
    }
    if (std::optional<Boundary> done = pass(true, detail::kHairWeld, mutual)) return *done;
    if (exact) {
      detail::without_needles(*exact, family, detail::kHairWeld);
      return *exact;
    }
    if (bent)
      if (std::optional<Boundary> done = pass(false, detail::kWeld, mutual)) return *done;
  }
  for (const bool mutual : std::vector<bool>(later))
    if (std::optional<Boundary> exact = pass(true, 0.0, mutual)) {
      detail::welded_close_vertices(*exact, detail::kHairWeld);  // each unchanged where it does not stay closed
      detail::without_needles(*exact, family, detail::kHairWeld);
      return *exact;
    }
  throw *last;
}

}  // namespace pip
