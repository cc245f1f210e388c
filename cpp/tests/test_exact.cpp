// The filtered predicates against plain 256-bit evaluation, on exactly degenerate and nearly degenerate
// input of the largest size the kernel produces (56-bit normals), where the double filter must defer.
#include <gtest/gtest.h>

#include <random>

#include "exact.hpp"
#include "exact_big.hpp"

namespace pip::detail {
namespace {

int reference_det(const IVec3& a, const IVec3& b, const IVec3& c) {
  const i256 v = i256(a.x) * (i256(b.y) * c.z - i256(b.z) * c.y) + i256(a.y) * (i256(b.z) * c.x - i256(b.x) * c.z) +
                 i256(a.z) * (i256(b.x) * c.y - i256(b.y) * c.x);
  return v.sign();
}

struct Random {
  std::mt19937_64 rng{42};
  std::int64_t big() { return static_cast<std::int64_t>(rng() >> 8) - (std::int64_t(1) << 55); }  // |x| < 2^55
  std::int64_t small() { return static_cast<std::int64_t>(rng() % 7) - 3; }
  IVec3 vec() { return {big(), big(), big()}; }
};

TEST(Exact, DetOnDegenerateAndNearlyDegenerateInput) {
  Random r;
  int zeros = 0;
  for (int i = 0; i < 20000; ++i) {
    // c = (a + b) / 2 scaled so it stays an integer: exactly coplanar with a and b, then nudged by -3..3.
    const IVec3 a{r.big() / 2 * 2, r.big() / 2 * 2, r.big() / 2 * 2}, b{r.big() / 2 * 2, r.big() / 2 * 2, r.big() / 2 * 2};
    IVec3 c{(a.x + b.x) / 2, (a.y + b.y) / 2, (a.z + b.z) / 2};
    if (i % 2) c.x += r.small(), c.y += r.small(), c.z += r.small();
    const int want = reference_det(a, b, c);
    zeros += want == 0;
    ASSERT_EQ(orient(a, b, c), want) << i;
    ASSERT_EQ(orient(b, c, a), want) << i;
    ASSERT_EQ(orient(b, a, c), -want) << i;
  }
  EXPECT_GT(zeros, 10000);  // every even case is exactly degenerate
}

TEST(Exact, CrossDotOnParallelDirections) {
  Random r;
  for (int i = 0; i < 20000; ++i) {
    const IVec3 n = r.vec(), m = r.vec();
    // m2 = m + k·n leaves n in the same direction as m (k small); m3 = -m + k·n in the opposite one.
    const std::int64_t k = r.small();
    const IVec3 m2{m.x + k * (n.x >> 8), m.y + k * (n.y >> 8), m.z + k * (n.z >> 8)};
    const i256 want = [&] {
      const ICross p = cross(n, m), q = cross(n, m2);
      return i256(p.x) * i256(q.x) + i256(p.y) * i256(q.y) + i256(p.z) * i256(q.z);
    }();
    ASSERT_EQ(sign_cross_dot(n, m, n, m2), want.sign()) << i;
    ASSERT_TRUE(same_direction(n, m, m));
    ASSERT_FALSE(same_direction(n, m, IVec3{-m.x, -m.y, -m.z}));
  }
}

TEST(Exact, BetweenAndCrossing) {
  const IVec3 x{1, 0, 0}, y{0, 1, 0}, z{0, 0, 1}, xy{1, 1, 0}, mxy{-1, -1, 0};
  EXPECT_TRUE(strictly_between(x, y, xy));
  EXPECT_FALSE(strictly_between(x, y, mxy));   // on the great circle, but on the other side
  EXPECT_FALSE(strictly_between(x, y, x));     // an end point is not strictly inside
  EXPECT_TRUE(proper_crossing(x, y, z, IVec3{1, 1, -1}));
  EXPECT_FALSE(proper_crossing(x, y, IVec3{0, 0, -1}, IVec3{-1, -1, 1}));  // the antipodal crossing
  EXPECT_FALSE(proper_crossing(x, y, z, xy));  // touches at xy only
  EXPECT_TRUE(same_point(IVec3{2, 4, 6}, IVec3{1, 2, 3}));
  EXPECT_FALSE(same_point(IVec3{-1, -2, -3}, IVec3{1, 2, 3}));
}

// The crossing point of two arcs, exactly: on both arcs, on the side of the arcs and not its antipode, and
// exactly on a third arc through it (three concurrent arcs, as three copies of one edge direction give),
// with 56-bit normals where the double filter cannot decide.
TEST(Exact, CrossingPointOfArcs) {
  const IVec3 x{1, 0, 0}, y{0, 1, 0}, z{0, 0, 1};
  const BigDir n = crossing_point(x, y, z, IVec3{1, 1, -1});
  EXPECT_TRUE(strictly_between(x, y, n));
  EXPECT_TRUE(strictly_between(z, IVec3{1, 1, -1}, n));
  EXPECT_TRUE(same_point(IVec3{1, 1, 0}, n));
  EXPECT_FALSE(same_point(IVec3{-1, -1, 0}, n));
  EXPECT_GT(n.approx.x, 0);
  // Arcs m - u -> m + u and m - v -> m + v cross exactly at m (their midpoint), with 55-bit normals.
  Random r;
  int crossed = 0;
  for (int i = 0; i < 300; ++i) {
    const IVec3 m = r.vec(), u{r.big() / 4, r.big() / 4, r.big() / 4}, v{r.big() / 4, r.big() / 4, r.big() / 4};
    const IVec3 a{m.x - u.x, m.y - u.y, m.z - u.z}, b{m.x + u.x, m.y + u.y, m.z + u.z};
    const IVec3 c{m.x - v.x, m.y - v.y, m.z - v.z}, d{m.x + v.x, m.y + v.y, m.z + v.z};
    ASSERT_TRUE(proper_crossing(a, b, c, d) || proper_crossing(a, b, d, c)) << i;
    const BigDir n = proper_crossing(a, b, c, d) ? crossing_point(a, b, c, d) : crossing_point(a, b, d, c);
    ASSERT_TRUE(same_point(m, n)) << i;
    ASSERT_TRUE(strictly_between(a, b, n)) << i;
    ASSERT_TRUE(strictly_between(c, d, n)) << i;
    // A third arc through m (three concurrent arcs): exactly on it; a hair off m: on neither side exactly 0.
    const IVec3 w{r.big() / 4, r.big() / 4, r.big() / 4};
    ASSERT_EQ(orient(IVec3{m.x - w.x, m.y - w.y, m.z - w.z}, IVec3{m.x + w.x, m.y + w.y, m.z + w.z}, n), 0) << i;
    ASSERT_NE(orient(IVec3{m.x - w.x + 1, m.y - w.y, m.z - w.z}, IVec3{m.x + w.x, m.y + w.y, m.z + w.z}, n), 0) << i;
    ASSERT_FALSE(same_point(IVec3{m.x + 1, m.y, m.z}, n)) << i;
    ASSERT_FALSE(same_point(IVec3{-m.x, -m.y, -m.z}, n)) << i;
    ++crossed;
  }
  EXPECT_EQ(crossed, 300);
}

}  // namespace
}  // namespace pip::detail
