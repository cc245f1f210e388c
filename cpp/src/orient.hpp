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
                           std::abs(u.y) * (std::abs(p3) + std::abs(p4)) + std::abs(u.z) * (std::abs(p5) + std::abs(p6));
  if (filter_applies(permanent)) {
    if (det > permanent * kFilterBound) return 1;
    if (det < -permanent * kFilterBound) return -1;
  }
  return kUndecided;
}

/// orient3d in exact arithmetic. Four points with one coordinate equal (a face in an axis plane, the usual case of
/// coplanar points in a model) are coplanar without arithmetic.
inline int orient3d_exact(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c, const glm::dvec3& d) {
  for (int k = 0; k < 3; ++k)
    if (a[k] == b[k] && a[k] == c[k] && a[k] == d[k]) return 0;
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
template <size_t N>
int one_side_filter(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c, const glm::dvec3* const (&q)[N]) {
  int known = 0;
  bool undecided = false;
  for (size_t k = 0; k < N; ++k) {
    const int s = orient3d_filter(a, b, c, *q[k]);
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
                     const glm::dvec3& a2, const glm::dvec3& b2, const glm::dvec3& c2, const glm::dvec3* const (&q2)[N]) {
  const int f1 = one_side_filter(a1, b1, c1, q1);
  if (f1 == 1) return true;
  const int f2 = one_side_filter(a2, b2, c2, q2);
  if (f2 == 1) return true;
  return (f1 == kUndecided && strictly_one_side(a1, b1, c1, q1)) || (f2 == kUndecided && strictly_one_side(a2, b2, c2, q2));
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
