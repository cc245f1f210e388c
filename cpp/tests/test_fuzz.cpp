// The fuzz target's decoder and invariants (cpp/fuzz/fuzz_input.hpp) on 4,000 pseudo-random byte strings,
// deterministically: every build and the sanitizer build replay the same cases. A failure aborts with the
// invariant's name; the case number and bytes are printed first so it can be replayed.
#include <gtest/gtest.h>

#include <random>

#include "../fuzz/fuzz_input.hpp"

namespace pip::fuzz {
namespace {

TEST(Fuzz, RandomShapePairsKeepTheInvariants) {
  std::mt19937 rng(20261213);
  std::uint8_t bytes[48];
  for (int i = 0; i < 4000; ++i) {
    for (auto& b : bytes) b = static_cast<std::uint8_t>(rng());
    SCOPED_TRACE(i);
    EXPECT_NO_THROW(run_one(bytes, sizeof bytes));
  }
}

}  // namespace
}  // namespace pip::fuzz
