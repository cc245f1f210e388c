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

// Bent faces and parts of very different sizes in one mesh (#11): a result or a GeometryError, never a crash
// or a part dropped without a word.
TEST(Fuzz, BentAndMultiScaleMeshesKeepTheInvariants) {
  std::mt19937 rng(20261217);
  std::uint8_t bytes[48];
  for (int i = 0; i < 1500; ++i) {
    for (auto& b : bytes) b = static_cast<std::uint8_t>(rng());
    SCOPED_TRACE(i);
    EXPECT_NO_THROW(run_bent_multiscale(bytes, sizeof bytes));
  }
}

// Inputs the coverage-guided fuzzer found, kept so they stay fixed.
TEST(Fuzz, FoundByTheFuzzer) {
  // A triangulated box ~1e-6 across with one corner pulled out sideways (a spike whose tip has a reflex
  // edge) ⊕ the box with that corner pushed in: the tip supports directions whose projected star does not
  // go around it, which a winding-number test rejected, leaving the general PIP without the faces at the
  // tip (support functions off by 18% of the size).
  const std::uint8_t sideways_spike[] = {0xaf, 0x4d, 0x11, 0x00, 0x00, 0x08, 0x91, 0x6e, 0x9f, 0x6e, 0x11, 0x00, 0x00,
                                         0x4d, 0x11, 0x00, 0x00, 0x08, 0x91, 0x6e, 0x6e, 0x6e, 0x96, 0x96, 0x96};
  EXPECT_NO_THROW(run_one(sideways_spike, sizeof sideways_spike));
  // A cube ⊕ a 14-sided cylinder ~1e-6 across whose cap corner was pushed across its neighbours' chord and off
  // the cap's plane: the fan that split the bent cap turned one triangle over (into the solid), and the
  // general PIP lost the faces at that corner.
  const std::uint8_t folded_cap[] = {0x40, 0x46, 0x3e, 0xba, 0xfb, 0xff, 0xff, 0xff, 0x00, 0x00, 0x00, 0x00,
                                     0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,
                                     0x00, 0x00, 0x00, 0x00, 0x00, 0x0c};
  EXPECT_NO_THROW(run_one(folded_cap, sizeof folded_cap));
}

}  // namespace
}  // namespace pip::fuzz
