// Tests of rng.hpp, the generator under the tests' random scenes.
#include "finst/rng.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <limits>

namespace {

// integer() over the widest ranges (a span that does not fit an int) stays inside them.
TEST(Rng, IntegerCoversAnyRangeWithoutOverflow) {
  finst::Rng rng(5);
  const int lo = std::numeric_limits<int>::min(), hi = std::numeric_limits<int>::max();
  bool negative = false, positive = false;
  for (int k = 0; k < 1000; ++k) {
    const int full = rng.integer(lo, hi);
    negative |= full < 0;
    positive |= full > 0;
    const int upper = rng.integer(0, hi);
    EXPECT_GE(upper, 0);
    const int one = rng.integer(7, 7);
    EXPECT_EQ(one, 7);
  }
  EXPECT_TRUE(negative && positive);
  // Small ranges: every value, about equally often.
  std::array<int, 6> seen{};
  for (int k = 0; k < 6000; ++k) ++seen[static_cast<std::size_t>(rng.integer(-2, 3) + 2)];
  for (const int n : seen) EXPECT_NEAR(n, 1000, 5 * std::sqrt(1000.0));
}

}  // namespace
