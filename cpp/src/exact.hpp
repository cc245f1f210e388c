// Exact predicates on directions (points of the Gauss sphere) given as integer vectors.
//
// Every combinatorial decision of the convex PIP is one of these predicates, evaluated exactly, so the
// decisions are consistent with each other and degenerate positions stay degenerate: face normals are
// computed exactly from coordinates snapped to an integer grid (exact_normals in gauss_map.hpp), so two faces that are
// parallel in the input have normals that are exact multiples of each other, and an edge that is parallel
// to a face gives an arc that passes exactly through the face's point.
//
// Normals have components below 2^62 (exact_normals keeps them below 2^56), cross products of two of them below 2^125 (exact
// in __int128), and the degree-3 and degree-4 predicates below 2^252 (exact in a 256-bit integer). A
// double-precision filter decides the sign first and the 256-bit evaluation runs only when the double
// result is within its error bound of zero.
#pragma once

#include <cmath>
#include <cstdint>

#include <boost/multiprecision/cpp_int.hpp>

namespace pip::detail {

using i128 = __int128;
using i256 = boost::multiprecision::int256_t;

struct IVec3 {
  std::int64_t x, y, z;
};

/// Exact cross product of two normals.
struct ICross {
  i128 x, y, z;
};

inline ICross cross(const IVec3& a, const IVec3& b) {
  return {static_cast<i128>(a.y) * b.z - static_cast<i128>(a.z) * b.y,
          static_cast<i128>(a.z) * b.x - static_cast<i128>(a.x) * b.z,
          static_cast<i128>(a.x) * b.y - static_cast<i128>(a.y) * b.x};
}

/// Rounding each factor to double and each product and sum in double errs by at most 5·2^-53 of the sum
/// of the absolute products; 1e-14 (about 18 times that) leaves a safe margin.
inline constexpr double kFilterBound = 1e-14;

template <class A, class B>
int filtered_sign(const A& a, const B& b) {
  const double px = static_cast<double>(a.x) * static_cast<double>(b.x);
  const double py = static_cast<double>(a.y) * static_cast<double>(b.y);
  const double pz = static_cast<double>(a.z) * static_cast<double>(b.z);
  const double v = px + py + pz, bound = (std::abs(px) + std::abs(py) + std::abs(pz)) * kFilterBound;
  if (v > bound) return 1;
  if (v < -bound) return -1;
  const i256 e = i256(a.x) * i256(b.x) + i256(a.y) * i256(b.y) + i256(a.z) * i256(b.z);
  return e.sign();
}

/// sign(a · b).
inline int sign_dot(const IVec3& a, const IVec3& b) { return filtered_sign(a, b); }
inline int sign_dot(const IVec3& a, const ICross& b) { return filtered_sign(a, b); }
inline int sign_dot(const ICross& a, const ICross& b) { return filtered_sign(a, b); }

inline bool is_zero(const ICross& c) { return c.x == 0 && c.y == 0 && c.z == 0; }

/// det[a, b, c]: > 0 when c lies to the left of the great arc a -> b (counter-clockwise seen from outside).
inline int orient(const IVec3& a, const IVec3& b, const IVec3& c) { return sign_dot(a, cross(b, c)); }

/// a and b are the same point of the sphere.
inline bool same_point(const IVec3& a, const IVec3& b) { return is_zero(cross(a, b)) && sign_dot(a, b) > 0; }

/// With orient(n, m1, m2) == 0: the arcs from n towards m1 and towards m2 leave n in the same direction.
inline bool same_direction(const IVec3& n, const IVec3& m1, const IVec3& m2) {
  return sign_dot(cross(n, m1), cross(n, m2)) > 0;
}

/// m lies strictly inside the short arc p -> q (p, q neither equal nor antipodal).
inline bool strictly_between(const IVec3& p, const IVec3& q, const IVec3& m) {
  if (orient(p, q, m) != 0) return false;
  const ICross pq = cross(p, q);
  return sign_dot(cross(p, m), pq) > 0 && sign_dot(cross(m, q), pq) > 0;
}

/// The short arcs a -> b and c -> d cross at one point interior to both (no endpoint on the other arc).
inline bool proper_crossing(const IVec3& a, const IVec3& b, const IVec3& c, const IVec3& d) {
  const int acb = -orient(a, b, c);
  if (acb == 0 || orient(a, b, d) != acb) return false;
  return -orient(c, d, b) == acb && orient(c, d, a) == acb;
}

}  // namespace pip::detail
