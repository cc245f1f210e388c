// Progress reports and cancellation from inside the kernel's loops (pip/progress.hpp, issue #13).
#include <gtest/gtest.h>

#include <atomic>
#include <vector>

#include "pip/pip.hpp"
#include "pip/progress.hpp"
#include "shapes.hpp"

namespace pip::test {
namespace {

// icosphere(3) ⊕ a turned UV sphere 40 × 20: a few thousand faces, so more than one report at every = 256
Pip sum() {
  const Polyhedron a = icosphere(3).build(), b = rotated(uv_sphere(40, 20), 0.7, {0.3, -0.5, 0.8}).build();
  return interpolate(a, b);
}

TEST(Progress, ReportsGrowingCountsAndChangesNothing) {
  const Pip plain = sum();
  std::vector<std::size_t> seen;
  Progress progress{[&](std::size_t faces) { return seen.push_back(faces), true; }, nullptr, 256};
  ProgressScope scope(progress);
  const Pip watched = sum();
  ASSERT_GE(seen.size(), 2u);
  for (size_t i = 1; i < seen.size(); ++i) EXPECT_GE(seen[i] - seen[i - 1], 256u);
  EXPECT_LE(seen.back(), 2 * plain.face_sizes().size());  // the faces made, at most twice the output here
  EXPECT_EQ(watched.face_sizes(), plain.face_sizes());
  EXPECT_EQ(watched.face_indices(), plain.face_indices());
}

TEST(Progress, ReportReturningFalseCancels) {
  int calls = 0;
  Progress progress{[&](std::size_t) { return ++calls, false; }, nullptr, 256};
  ProgressScope scope(progress);
  EXPECT_THROW(sum(), Cancelled);
  EXPECT_EQ(calls, 1);
}

TEST(Progress, FlagSetCancelsAtTheNextCheck) {
  std::atomic<bool> flag{true};
  Progress progress{{}, &flag, 256};
  ProgressScope scope(progress);
  EXPECT_THROW(sum(), Cancelled);
  flag = false;
  EXPECT_NO_THROW(sum());
}

TEST(Progress, ScopesNestAndEndWithTheirBlock) {
  int outer = 0, inner = 0;
  Progress a{[&](std::size_t) { return ++outer, true; }, nullptr, 256};
  Progress b{[&](std::size_t) { return ++inner, false; }, nullptr, 256};
  ProgressScope first(a);
  {
    ProgressScope second(b);
    EXPECT_THROW(sum(), Cancelled);
  }
  EXPECT_EQ(inner, 1);
  EXPECT_NO_THROW(sum());  // the outer scope again: it goes on
  EXPECT_GT(outer, 0);
}

TEST(Progress, NoScopeNoReports) { EXPECT_NO_THROW(sum()); }

}  // namespace
}  // namespace pip::test
