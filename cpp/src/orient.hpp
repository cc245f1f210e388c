// Exact orientation of points given by double coordinates: the signs of the 3D and 2D orientation
// determinants, with no tolerance, for the tests on input geometry (self_intersection.cpp) where exact.hpp's
// predicates work on snapped normals.
//
// A double filter decides first (the same kFilterBound as exact.hpp: Shewchuk's bound for orient3d with
// rounded differences is 7.8e-16 of the permanent, 1e-14 is thirteen times that). Otherwise the coordinates
// become integers on the grid of the smallest exponent among them (every double is an integer times a power of
// two): with exponents at most 100 apart they are below 2^154, their differences below 2^155 and the degree-3
// determinant below 2^468, exact in 512 bits; wider spreads (coordinates near 1e-30 beside ones near 1) take
// unbounded integers.
#pragma once

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdint>

#include <boost/multiprecision/cpp_int.hpp>
#include <glm/vec3.hpp>

#include "exact_big.hpp"

namespace pip::detail {

/// The integers m·2^(e - e_min) of n doubles m·2^e (m a 53-bit integer), in Int.
template <class Int, int N>
void to_common_grid(const double (&x)[N], Int (&out)[N], int e_min) {
  for (int i = 0; i < N; ++i) {
    if (x[i] == 0) {
      out[i] = 0;
      continue;
    }
    int e = 0;
    const auto m = static_cast<std::int64_t>(std::ldexp(std::frexp(std::abs(x[i]), &e), 53));  // exact: 53 bits
    out[i] = Int(m);
    out[i] <<= static_cast<unsigned>(e - 53 - e_min);  // the magnitude is shifted: no shift of a negative
    if (x[i] < 0) out[i] = -out[i];
  }
}

/// The smallest and largest binary exponent of the non-zero values (both INT_MAX when all are zero).
template <int N>
void exponent_range(const double (&x)[N], int& lo, int& hi) {
  lo = INT_MAX, hi = INT_MIN;
  for (double v : x) {
    if (v == 0) continue;
    int e = 0;
    std::frexp(v, &e);
    lo = std::min(lo, e - 53), hi = std::max(hi, e - 53);
  }
}

template <class Int>
int exact_orient3d(const double (&x)[12], int e_min) {
  Int v[12];
  to_common_grid(x, v, e_min);
  const Int bx = v[3] - v[0], by = v[4] - v[1], bz = v[5] - v[2];
  const Int cx = v[6] - v[0], cy = v[7] - v[1], cz = v[8] - v[2];
  const Int dx = v[9] - v[0], dy = v[10] - v[1], dz = v[11] - v[2];
  const Int det = bx * (cy * dz - cz * dy) + by * (cz * dx - cx * dz) + bz * (cx * dy - cy * dx);
  return det.sign();
}

template <class Int>
int exact_orient2d(const double (&x)[6], int e_min) {
  Int v[6];
  to_common_grid(x, v, e_min);
  const Int det = (v[2] - v[0]) * (v[5] - v[1]) - (v[3] - v[1]) * (v[4] - v[0]);
  return det.sign();
}

/// A permanent in the range where the filter's products neither underflow nor overflow.
inline bool filter_applies(double permanent) { return permanent > 1e-280 && permanent < 1e280; }

/// What orient3d_filter returns when double precision cannot decide.
inline constexpr int kUndecided = 2;

/// orient3d decided in double (1 or -1), or kUndecided: a few nanoseconds, for the tests that need no exact
/// answer when the sign is clear (are these corners all on one side?).
inline int orient3d_filter(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c, const glm::dvec3& d) {
  const glm::dvec3 u = b - a, v = c - a, w = d - a;
  const double p1 = v.y * w.z, p2 = v.z * w.y, p3 = v.z * w.x, p4 = v.x * w.z, p5 = v.x * w.y, p6 = v.y * w.x;
  const double det = u.x * (p1 - p2) + u.y * (p3 - p4) + u.z * (p5 - p6);
  const double permanent = std::abs(u.x) * (std::abs(p1) + std::abs(p2)) +
                           std::abs(u.y) * (std::abs(p3) + std::abs(p4)) +
                           std::abs(u.z) * (std::abs(p5) + std::abs(p6));
  if (filter_applies(permanent)) {
    if (det > permanent * kFilterBound) return 1;
    if (det < -permanent * kFilterBound) return -1;
  }
  return kUndecided;
}

/// x - y when double computes it exactly (the usual case for nearby points: Sterbenz), through Knuth's TwoSum.
inline bool exact_difference(double x, double y, double& d) {
  d = x - y;
  const double yv = x - d, dv = d + yv;  // TwoSum(x, -y), whose error term (x - dv) + (yv - y) is exact
  return (x - dv) + (yv - y) == 0;
}

/// The sign of det[u, v, w] for exact doubles whose integers on the grid of their lowest set bit stay below 2^Bits
/// (products of three below 2^(3·Bits), six of them summed: Int holds 3·Bits + 3 bits).
template <class Int>
int det_sign_on_grid(const double (&x)[9], int grid) {
  Int v[9];
  for (int i = 0; i < 9; ++i) {
    int e = 0;
    auto m = static_cast<std::int64_t>(std::ldexp(std::frexp(std::abs(x[i]), &e), 53));  // |x| = m·2^(e - 53)
    const int shift = e - 53 - grid;
    if (m == 0) {  // a zero coordinate: frexp's exponent is 0, and shifting by -shift may pass 63 bits
      v[i] = Int(0);
      continue;
    }
    if (shift < 0) m >>= -shift;  // drops only zero bits: grid is at or below x's lowest set bit
    v[i] = Int(m);
    if (shift > 0) v[i] <<= shift;
    if (x[i] < 0) v[i] = -v[i];
  }
  const Int det =
      v[0] * (v[4] * v[8] - v[5] * v[7]) + v[1] * (v[5] * v[6] - v[3] * v[8]) + v[2] * (v[3] * v[7] - v[4] * v[6]);
  return (det > 0) - (det < 0);
}

/// det[u, v, w] of exact differences in the narrowest integers that hold it: 128 bits for float32 models (their
/// differences need few bits), 256 for most doubles; 0 when the bits run past that (the caller goes wider).
inline int det_sign_small(const double (&x)[9], bool& done) {
  int grid = INT_MAX, top = INT_MIN;
  for (double value : x) {
    if (value == 0) continue;
    int e = 0;
    const auto m = static_cast<std::uint64_t>(std::ldexp(std::frexp(std::abs(value), &e), 53));
    const int low = e - 53 + __builtin_ctzll(m);  // the lowest set bit (m > 0: value is not zero)
    grid = std::min(grid, low), top = std::max(top, e);
  }
  done = true;
  if (grid == INT_MAX) return 0;
  const int bits = top - grid;  // every |integer| < 2^bits
  if (bits <= 40) return det_sign_on_grid<i128>(x, grid);
  if (bits <= 82) return det_sign_on_grid<i256>(x, grid);
  done = false;
  return 0;
}

/// orient3d in exact arithmetic. Four points with one coordinate equal (a face in an axis plane, the usual case of
/// coplanar points in a model) or projecting to two points along an axis are coplanar without arithmetic; exact
/// differences (nearby points) take narrow integers; the rest the grid of all twelve coordinates.
inline int orient3d_exact(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c, const glm::dvec3& d) {
  for (int k = 0; k < 3; ++k) {
    if (a[k] == b[k] && a[k] == c[k] && a[k] == d[k]) return 0;
    // Seen along axis k the four points fall on at most two places: they lie in a plane parallel to the axis
    // (an extrusion along it: the sides of a cylinder, of any prism).
    const int i = (k + 1) % 3, j = (k + 2) % 3;
    auto same = [i, j](const glm::dvec3& x, const glm::dvec3& y) { return x[i] == y[i] && x[j] == y[j]; };
    if ((same(a, b) && (same(c, d) || same(a, c) || same(a, d))) || (same(a, c) && (same(b, d) || same(a, d))) ||
        (same(a, d) && same(b, c)) || (same(b, c) && same(b, d)))
      return 0;
  }
  double diff[9];
  bool exact = true;
  for (int k = 0; k < 3 && exact; ++k)
    exact = exact_difference(b[k], a[k], diff[k]) && exact_difference(c[k], a[k], diff[3 + k]) &&
            exact_difference(d[k], a[k], diff[6 + k]);
  if (exact) {
    bool done = false;
    const int s = det_sign_small(diff, done);
    if (done) return s;
  }
  const double x[12] = {a.x, a.y, a.z, b.x, b.y, b.z, c.x, c.y, c.z, d.x, d.y, d.z};
  int lo = 0, hi = 0;
  exponent_range(x, lo, hi);
  if (lo == INT_MAX) return 0;
  if (hi - lo <= 100) return exact_orient3d<i512>(x, lo);
  return exact_orient3d<boost::multiprecision::cpp_int>(x, lo);
}

/// sign(((b - a) × (c - a)) · (d - a)): > 0 when d lies on the side that the counter-clockwise triangle a b c
/// faces. Exact.
inline int orient3d(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c, const glm::dvec3& d) {
  const int s = orient3d_filter(a, b, c, d);
  return s != kUndecided ? s : orient3d_exact(a, b, c, d);
}

/// Whether the points q[0..N) all lie strictly on one side of the plane of a b c: 1 yes, 0 no, kUndecided when
/// double precision cannot tell. A sign known to differ from another answers no without exact arithmetic.
/// The plane's normal n = (b - a) × (c - a) is formed once: orient3d(a, b, c, q) = n · (q - a), and the
/// filter's permanent is the same sum of absolute products as orient3d_filter's.
template <size_t N>
int one_side_filter(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c, const glm::dvec3* const (&q)[N]) {
  const glm::dvec3 u = b - a, v = c - a;
  const glm::dvec3 n(u.y * v.z - u.z * v.y, u.z * v.x - u.x * v.z, u.x * v.y - u.y * v.x);
  const glm::dvec3 m(std::abs(u.y * v.z) + std::abs(u.z * v.y), std::abs(u.z * v.x) + std::abs(u.x * v.z),
                     std::abs(u.x * v.y) + std::abs(u.y * v.x));
  int known = 0;
  bool undecided = false;
  for (size_t k = 0; k < N; ++k) {
    const glm::dvec3 w = *q[k] - a;
    const double det = n.x * w.x + n.y * w.y + n.z * w.z;
    const double permanent = m.x * std::abs(w.x) + m.y * std::abs(w.y) + m.z * std::abs(w.z);
    int s = kUndecided;
    if (filter_applies(permanent)) s = det > permanent * kFilterBound ? 1 : det < -permanent * kFilterBound ? -1 : s;
    if (s == kUndecided) undecided = true;
    else if (known != 0 && s != known) return 0;
    else known = s;
  }
  return undecided ? kUndecided : 1;
}

/// The same, exact.
template <size_t N>
bool strictly_one_side(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c, const glm::dvec3* const (&q)[N]) {
  const int f = one_side_filter(a, b, c, q);
  if (f != kUndecided) return f == 1;
  const int s = orient3d(a, b, c, *q[0]);
  if (s == 0) return false;
  for (size_t k = 1; k < N; ++k)
    if (orient3d(a, b, c, *q[k]) != s) return false;
  return true;
}

/// Either of two one-side tests holds; both are tried in double before either is decided exactly.
template <size_t N>
bool either_one_side(const glm::dvec3& a1, const glm::dvec3& b1, const glm::dvec3& c1, const glm::dvec3* const (&q1)[N],
                     const glm::dvec3& a2, const glm::dvec3& b2, const glm::dvec3& c2,
                     const glm::dvec3* const (&q2)[N]) {
  const int f1 = one_side_filter(a1, b1, c1, q1);
  if (f1 == 1) return true;
  const int f2 = one_side_filter(a2, b2, c2, q2);
  if (f2 == 1) return true;
  return (f1 == kUndecided && strictly_one_side(a1, b1, c1, q1)) ||
         (f2 == kUndecided && strictly_one_side(a2, b2, c2, q2));
}

/// orient2d of a, b, c projected along `axis` (0, 1, 2: the coordinates (y, z), (z, x), (x, y)): > 0 when they
/// turn counter-clockwise seen from the positive axis, the sign of the axis component of (b - a) × (c - a).
inline int orient2d(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c, int axis) {
  const int i = (axis + 1) % 3, j = (axis + 2) % 3;
  const double ux = b[i] - a[i], uy = b[j] - a[j], vx = c[i] - a[i], vy = c[j] - a[j];
  const double l = ux * vy, r = uy * vx, det = l - r, permanent = std::abs(l) + std::abs(r);
  if (filter_applies(permanent)) {
    if (det > permanent * kFilterBound) return 1;
    if (det < -permanent * kFilterBound) return -1;
  }
  const double x[6] = {a[i], a[j], b[i], b[j], c[i], c[j]};
  int lo = 0, hi = 0;
  exponent_range(x, lo, hi);
  if (lo == INT_MAX) return 0;
  if (hi - lo <= 200) return exact_orient2d<i512>(x, lo);  // products below 2^(2·255): exact in 512 bits
  return exact_orient2d<boost::multiprecision::cpp_int>(x, lo);
}

}  // namespace pip::detail
